//! First-order adaptive windowing, FOAW (Janabi-Sharifi, Hayward & Chen,
//! IEEE TCST 8(6), 2000), with the discrete semantics of docs/method.rst, "Peer estimators".
//!
//! With `h = min(k, m)` and `D_j = c(k) - c(k-j)`, window `n` (`1..=h`) has
//! the slope `b_n` (end-fit `D_n / n`, best-fit `6 S_n / N_n`) and is
//! accepted when every `j` in `1..n` has `|D_j - b_n j| <= delta`; the search
//! stops at the first rejected `n` and the estimate is `b_n R / T` of the last
//! accepted one. The tests are decided on integers: `|n D_j - j D_n| <= n delta`
//! (end-fit), `|N_n D_j - 6 j S_n| <= N_n delta` (best-fit), the right side
//! one `f64` product, exactly as written.
//!
//! # Cost
//!
//! Testing every `j` for every `n` is `O(n^2)` per sample. Here the slopes
//! that keep samples `1..n` inside the band form an interval
//! `[max_j (D_j - delta)/j, min_j (D_j + delta)/j]` that narrows as `n`
//! grows; only its two binding samples are kept, so each candidate window
//! costs `O(1)` and a sample costs `O(window)`, at most `O(m)`, ending at the
//! first rejected window. The binding samples are chosen by exact integer
//! comparisons (`floor(d delta)` is tabulated exactly from the bits of
//! `delta`), so the interval test equals the spec's test except where the
//! `f64` product `n delta` (`N_n delta`) rounds across an integer; there the
//! two agree as well while `n N_n delta < 2^51` (a crossing of two bounds
//! would have to fall between `delta` and the rounded band), and beyond that
//! such a window is decided by the plain `O(n)` scan of the spec. A standstill
//! (the count unchanged over the whole window) is recognised in `O(1)`, and a
//! run of equal counts is skipped at once.
//!
//! End-fit: `O(window)` per sample; the rounding case needs
//! `n^2 delta >= 2^51`, i.e. never for `delta < 2048` at `m <= 2^20`.
//! Best-fit: the same `O(window)`, `S_n` updated in `O(1)` per window, in
//! `i128`: about twice the time of end-fit (benches). Windows are rescanned
//! only where `fl(fl(N_n) delta)` rounds across an integer beyond the
//! crossing-free range: from `n = 262,145` for `delta = 1`, 7,533 for
//! `delta = 0.7`, 75,022 for `delta = 3.7`; there a sample can cost up to
//! `O(m^2)`.

use super::deque::History;
use super::{absolute_bound, check_common, check_window, inverse_window_time, VelocityEstimator};
use crate::error::{require_nonnegative, require_one_of, CoreResult};

/// The line fitted through a window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FoawFit {
    /// Through the newest and the oldest sample: `b_n = D_n / n`.
    End,
    /// Least squares over the `n + 1` samples: `b_n = 6 S_n / N_n`.
    Best,
}

impl FoawFit {
    /// The names accepted by [`FoawFit::parse`], in variant order.
    pub const NAMES: [&'static str; 2] = ["end", "best"];

    /// `"end"` or `"best"`; the error names `fit`.
    pub fn parse(context: &'static str, fit: &str) -> CoreResult<Self> {
        let i = require_one_of(context, "fit", fit, &Self::NAMES)?;
        Ok(if i == 0 { FoawFit::End } else { FoawFit::Best })
    }

    pub fn name(self) -> &'static str {
        match self {
            FoawFit::End => "end",
            FoawFit::Best => "best",
        }
    }
}

/// Saturation of the tabulated bands: above every left side the tests meet
/// (`|N_n D_j - 6 j S_n| < 2^126.1` for counts in `i64` and `n <= 2^20`).
const BAND_MAX: i128 = i128::MAX;

/// `floor(a * delta)` exactly, for an integer `a >= 0` and a finite
/// `delta >= 0` (`delta = M 2^e`, so the product is `a M 2^e`); saturates at
/// [`BAND_MAX`].
fn floor_times(a: u128, delta: f64) -> i128 {
    debug_assert!(delta.is_finite() && delta >= 0.0);
    let bits = delta.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1u64 << 52) - 1)) as u128;
    let (mantissa, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1u128 << 52), exp - 1075)
    };
    if a == 0 || mantissa == 0 {
        return 0;
    }
    let Some(product) = a.checked_mul(mantissa) else {
        return BAND_MAX;
    };
    let value = if e >= 0 {
        if product.leading_zeros() as i32 <= e {
            return BAND_MAX;
        }
        product << e
    } else if -e >= 128 {
        0
    } else {
        product >> (-e)
    };
    i128::try_from(value).unwrap_or(BAND_MAX)
}

/// `floor(x)` of a finite `x >= 0` as an integer, saturating at [`BAND_MAX`].
fn floor_f64(x: f64) -> i128 {
    if x >= 1.6e38 {
        BAND_MAX
    } else {
        x.floor() as i128
    }
}

/// `N_n = n (n + 1) (n + 2)`.
#[inline]
fn best_fit_norm(n: u64) -> i128 {
    let n = n as i128;
    n * (n + 1) * (n + 2)
}

/// Marks a window whose test the interval cannot decide: scan it.
const SCAN: i128 = i128::MIN;

/// First-order adaptive windowing (docs/method.rst, "Peer estimators"): the longest
/// window, up to `m`, whose samples all lie within `delta` counts of a line through the
/// newest sample, and the slope of that line.
///
/// `window` is the accepted `n`; `bound` is the backward difference's
/// certified `2R/(nT)` for end-fit (its estimate is the `n`-step difference)
/// and `inf` for best-fit. See the module docs for the cost.
#[derive(Debug, Clone)]
pub struct Foaw {
    resolution: f64,
    period: f64,
    max_steps: usize,
    noise_band: f64,
    fit: FoawFit,
    history: History,
    /// `floor(d delta)`, exact, for `d = 0..=m` (the binding-sample choice).
    gap: Vec<i128>,
    /// The spec's right side for window `n = 0..=m`, as the integer
    /// `floor(fl(n delta))` (end-fit) or `floor(fl(fl(N_n) delta))`
    /// (best-fit); [`SCAN`] where the window is decided by the plain scan.
    band: Vec<i128>,
    /// `1/(nT)` for `n = 0..=m`.
    inv_window_time: Vec<f64>,
    /// Samples before the present one with the same count, in a row (at most `m`).
    run: u64,
    next: u64,
    velocity: f64,
    window: usize,
}

impl Foaw {
    /// * `max_steps` — `m` in `[1, 2^20]`, the largest window.
    /// * `noise_band` — `delta` \[counts\], finite, `>= 0` (1 is the quantisation step).
    pub fn new(
        resolution: f64,
        period: f64,
        max_steps: i64,
        noise_band: f64,
        fit: FoawFit,
    ) -> CoreResult<Self> {
        const CTX: &str = "Foaw";
        check_common(CTX, resolution, period)?;
        let max_steps = check_window(CTX, "max_steps", max_steps)?;
        require_nonnegative(CTX, "noise_band", noise_band)?;
        Ok(Self::from_parts(
            resolution, period, max_steps, noise_band, fit, false,
        ))
    }

    /// As [`Foaw::new`] with `fit` given by name (`"end"` or `"best"`).
    pub fn with_fit_name(
        resolution: f64,
        period: f64,
        max_steps: i64,
        noise_band: f64,
        fit: &str,
    ) -> CoreResult<Self> {
        let fit = FoawFit::parse("Foaw", fit)?;
        Self::new(resolution, period, max_steps, noise_band, fit)
    }

    fn from_parts(
        resolution: f64,
        period: f64,
        max_steps: usize,
        noise_band: f64,
        fit: FoawFit,
        scan_all: bool,
    ) -> Self {
        let delta = noise_band;
        let gap: Vec<i128> = (0..=max_steps as u128)
            .map(|d| floor_times(d, delta))
            .collect();
        let band = (0..=max_steps as u64)
            .map(|n| {
                let (norm, spec) = match fit {
                    FoawFit::End => (n as i128, floor_f64(n as f64 * delta)),
                    FoawFit::Best => {
                        let norm = best_fit_norm(n);
                        (norm, floor_f64(norm as f64 * delta))
                    }
                };
                let exact = floor_times(norm as u128, delta);
                // The interval decides the spec's test when the rounded band
                // equals the exact one, or exceeds it by one while no two
                // bounds can cross in between (module docs).
                let crossing_free = (n as f64) * (norm as f64) * delta < (1u64 << 51) as f64;
                let decided = spec == exact || (spec == exact + 1 && crossing_free);
                if decided && !scan_all {
                    spec
                } else {
                    SCAN
                }
            })
            .collect();
        Foaw {
            resolution,
            period,
            max_steps,
            noise_band,
            fit,
            history: History::new(max_steps),
            gap,
            band,
            inv_window_time: (0..=max_steps)
                .map(|n| inverse_window_time(n, period))
                .collect(),
            run: 0,
            next: 0,
            velocity: 0.0,
            window: 0,
        }
    }

    /// Largest window `m`.
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }

    /// Noise band `delta` \[counts\].
    pub fn noise_band(&self) -> f64 {
        self.noise_band
    }

    /// The fitted line.
    pub fn fit(&self) -> FoawFit {
        self.fit
    }

    /// `D_j = c(k) - c(k-j)` of the present sample `k` with count `count`.
    #[inline(always)]
    fn diff(&self, k: u64, j: u64, count: i64) -> i128 {
        count as i128 - self.history.get(k - j) as i128
    }

    /// The spec's test of window `n` sample by sample: every `j < n` within
    /// the band of the line with slope numerator `slope` (`D_n` for end-fit,
    /// `6 S_n` for best-fit) over the norm `norm` (`n`, `N_n`).
    fn scan(&self, k: u64, n: u64, count: i64, slope: i128, norm: i128) -> bool {
        let band = match self.fit {
            FoawFit::End => floor_f64(n as f64 * self.noise_band),
            FoawFit::Best => floor_f64(norm as f64 * self.noise_band),
        };
        (1..n).all(|j| (norm * self.diff(k, j, count) - j as i128 * slope).abs() <= band)
    }

    /// End-fit's search in `i64` arithmetic, the same steps as
    /// [`Foaw::search`]: exact while every `|D_j| <= 2^40` (the products
    /// stay below `2^61` for `n <= 2^20`); `None` as soon as one is not.
    #[inline]
    fn search_end_i64(&self, k: u64, h: u64, count: i64) -> Option<(u64, i128)> {
        const LIMIT: u64 = 1 << 40;
        let diff = |j: u64| {
            count
                .checked_sub(self.history.get(k - j))
                .filter(|d| d.unsigned_abs() <= LIMIT)
        };
        let r = self.run;
        let mut n = r.max(1);
        let d_n = if r == 0 { diff(1)? } else { 0 };
        let (mut lo, mut d_lo, mut hi, mut d_hi) = (n as i64, d_n, n as i64, d_n);
        let mut last = d_n;
        let (band, gap) = (&self.band, &self.gap);
        while n < h {
            let cand = n + 1;
            let d_c = diff(cand)?;
            let c = cand as i64;
            let f = band[cand as usize];
            let accepted = if f == SCAN {
                self.scan(k, cand, count, d_c as i128, c as i128)
            } else {
                ((c * d_lo - lo * d_c) as i128) <= f && ((hi * d_c - c * d_hi) as i128) <= f
            };
            if !accepted {
                break;
            }
            n = cand;
            last = d_c;
            if ((c * d_lo - lo * d_c) as i128) <= gap[(c - lo) as usize] {
                lo = c;
                d_lo = d_c;
            }
            if ((hi * d_c - c * d_hi) as i128) <= gap[(c - hi) as usize] {
                hi = c;
                d_hi = d_c;
            }
        }
        Some((n, last as i128))
    }

    /// The accepted window and its slope numerator (`D_n`, or `6 S_n`), for
    /// a sample with `h` samples behind it, not all equal to it.
    #[inline]
    fn search(&self, k: u64, h: u64, count: i64) -> (u64, i128) {
        if self.fit == FoawFit::End {
            if let Some(found) = self.search_end_i64(k, h, count) {
                return found;
            }
        }
        // Windows 1..=r lie on the flat run: all accepted, slope 0; the
        // binding samples of the samples 1..=r are both r (the band +-delta
        // narrows with j). Without a run, window 1 is accepted as it is.
        let r = self.run;
        let mut n = r.max(1);
        let d_n = if r == 0 { self.diff(k, 1, count) } else { 0 };
        let (mut lo, mut d_lo, mut hi, mut d_hi) = (n, d_n, n, d_n);
        // Best-fit sums: S_n = -sum (n - 2l) D_l, Q_n = sum D_l (l = 0..=n).
        let (mut s, mut q) = (d_n, d_n);
        // Slope numerator of the last accepted window.
        let mut last = match self.fit {
            FoawFit::End => d_n,
            FoawFit::Best => 6 * s,
        };
        let band = &self.band;
        let gap = &self.gap;
        while n < h {
            let cand = n + 1;
            let d_c = self.diff(k, cand, count);
            let c = cand as i128;
            let (slope, norm, s_c) = match self.fit {
                FoawFit::End => (d_c, c, 0),
                FoawFit::Best => {
                    let s_c = s - q + c * d_c;
                    (6 * s_c, best_fit_norm(cand), s_c)
                }
            };
            let f = band[cand as usize];
            let accepted = if f == SCAN {
                self.scan(k, cand, count, slope, norm)
            } else {
                // Lower bound (D_lo - delta)/lo <= b, upper b <= (D_hi + delta)/hi.
                norm * d_lo - lo as i128 * slope <= f && hi as i128 * slope - norm * d_hi <= f
            };
            if !accepted {
                break;
            }
            n = cand;
            last = slope;
            s = s_c;
            q += d_c;
            // Sample n joins the band's constraints: it binds the lower
            // bound when (D_n - delta)/n >= (D_lo - delta)/lo, the upper when
            // (D_n + delta)/n <= (D_hi + delta)/hi (exact integer forms).
            if c * d_lo - lo as i128 * d_c <= gap[(cand - lo) as usize] {
                lo = cand;
                d_lo = d_c;
            }
            if hi as i128 * d_c - c * d_hi <= gap[(cand - hi) as usize] {
                hi = cand;
                d_hi = d_c;
            }
        }
        (n, last)
    }
}

impl VelocityEstimator for Foaw {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        let k = self.next;
        if k == 0 {
            self.velocity = 0.0;
            self.window = 0;
            self.run = 0;
        } else {
            let h = k.min(self.max_steps as u64);
            self.run = if count == self.history.get(k - 1) {
                (self.run + 1).min(self.max_steps as u64)
            } else {
                0
            };
            if self.run >= h {
                // Standstill over the whole window: every window accepted, slope 0.
                self.window = h as usize;
                self.velocity = 0.0;
            } else {
                let (n, slope) = self.search(k, h, count);
                self.window = n as usize;
                self.velocity = match self.fit {
                    FoawFit::End => {
                        slope as f64 * self.resolution * self.inv_window_time[n as usize]
                    }
                    FoawFit::Best => {
                        slope as f64 / best_fit_norm(n) as f64 * (self.resolution / self.period)
                    }
                };
            }
        }
        self.history.set(k, count);
        self.next = k + 1;
        self.velocity
    }
    fn velocity(&self) -> f64 {
        self.velocity
    }
    fn window(&self) -> usize {
        self.window
    }
    fn resolution(&self) -> f64 {
        self.resolution
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn bound(&self) -> f64 {
        match self.fit {
            FoawFit::End => absolute_bound(self.resolution, self.period, self.window),
            FoawFit::Best => f64::INFINITY,
        }
    }
    fn reset(&mut self) {
        self.run = 0;
        self.next = 0;
        self.velocity = 0.0;
        self.window = 0;
    }
}

/// FOAW by the literal rule of docs/method.rst ("Peer estimators"): every `j` tested for
/// every `n`, `O(n^2)` per sample. The readable reference of the tests and the
/// baseline of the benchmarks.
#[derive(Debug, Clone)]
pub struct NaiveFoaw {
    resolution: f64,
    period: f64,
    max_steps: usize,
    noise_band: f64,
    fit: FoawFit,
    history: History,
    next: u64,
    velocity: f64,
    window: usize,
}

impl NaiveFoaw {
    pub fn new(
        resolution: f64,
        period: f64,
        max_steps: i64,
        noise_band: f64,
        fit: FoawFit,
    ) -> CoreResult<Self> {
        const CTX: &str = "NaiveFoaw";
        check_common(CTX, resolution, period)?;
        let max_steps = check_window(CTX, "max_steps", max_steps)?;
        require_nonnegative(CTX, "noise_band", noise_band)?;
        Ok(NaiveFoaw {
            resolution,
            period,
            max_steps,
            noise_band,
            fit,
            history: History::new(max_steps),
            next: 0,
            velocity: 0.0,
            window: 0,
        })
    }
}

impl VelocityEstimator for NaiveFoaw {
    fn update(&mut self, count: i64) -> f64 {
        let k = self.next;
        if k == 0 {
            self.velocity = 0.0;
            self.window = 0;
        } else {
            let h = k.min(self.max_steps as u64);
            // D_j = c(k) - c(k-j); c(k) itself is not in the history yet.
            let d = |j: u64| {
                if j == 0 {
                    0
                } else {
                    count as i128 - self.history.get(k - j) as i128
                }
            };
            // (slope numerator, norm): b_n = numerator / norm.
            let slope = |n: u64| -> (i128, i128) {
                match self.fit {
                    FoawFit::End => (d(n), n as i128),
                    FoawFit::Best => {
                        let s: i128 = (0..=n).map(|l| -((n as i128 - 2 * l as i128) * d(l))).sum();
                        (6 * s, best_fit_norm(n))
                    }
                }
            };
            let mut best = (1, slope(1));
            for n in 2..=h {
                let (num, norm) = slope(n);
                let band = norm as f64 * self.noise_band;
                let ok = (1..n).all(|j| {
                    let lhs = (norm * d(j) - j as i128 * num).abs();
                    // An integer against an f64, exactly.
                    band >= 1.6e38 || lhs <= band.floor() as i128
                });
                if !ok {
                    break;
                }
                best = (n, (num, norm));
            }
            let (n, (num, norm)) = best;
            self.window = n as usize;
            self.velocity = num as f64 / norm as f64 * (self.resolution / self.period);
        }
        self.history.set(k, count);
        self.next = k + 1;
        self.velocity
    }
    fn velocity(&self) -> f64 {
        self.velocity
    }
    fn window(&self) -> usize {
        self.window
    }
    fn resolution(&self) -> f64 {
        self.resolution
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn bound(&self) -> f64 {
        match self.fit {
            FoawFit::End => absolute_bound(self.resolution, self.period, self.window),
            FoawFit::Best => f64::INFINITY,
        }
    }
    fn reset(&mut self) {
        self.next = 0;
        self.velocity = 0.0;
        self.window = 0;
    }
}

#[cfg(test)]
#[path = "foaw_tests.rs"]
mod tests;
