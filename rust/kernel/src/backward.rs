//! The paper's adaptive backward difference (its section 2, steps 1-5, with
//! the estimator rule of docs/method.rst, "Discrete-time semantics").

use crate::real::{positive_finite, Real};
use crate::ring::{Entry, History, MonotoneDeque};
use crate::Error;

/// Longest search done by the plain scan: at these lengths a predictable
/// linear scan beats keeping and searching the deques.
pub const LINEAR_SCAN: u64 = 16;

/// The backward difference in storage of `M` counts and `2 M` deque
/// entries, inline: `max_steps` up to `M - 1`, `M` a power of two.
///
/// `core::mem::size_of::<BackwardDifference<f64, M>>()` is `40 M` bytes plus
/// a constant (see the crate's documentation).
pub type BackwardDifference<F, const M: usize> = Backward<F, [i64; M], [Entry; M]>;

/// The adaptive backward difference over caller-provided storage: `H` holds
/// the count history (`[i64; N]`, `&mut [i64]`, a heap slice), `D` each of
/// the two monotone deques (`[Entry; N]`, ...); see [`BackwardDifference`]
/// for the inline form.
///
/// At sample `k` with `h = min(k, m)` samples behind it, the window `j` is the
/// first in `1..=h` with `|c(k) - c(k-j)| >= s` or `j == h`, and
/// `vhat = (c(k) - c(k-j)) R / (jT)`, computed as `((c(k) - c(k-j)) R) (1/(jT))`;
/// `k = 0` gives `vhat = 0, j = 0`. The certified bound is `2R (1/(jT))`
/// (`inf` at `j = 0`).
///
/// The backward search costs `O(log j)` per sample, not `O(j)`. In slow
/// motion two monotone deques hold the running maxima and minima of the
/// window (the only samples that can be the most recent one above
/// `c(k) + s` or below `c(k) - s`), searched by galloping binary search from
/// the present; keeping them costs amortised `O(1)` per sample. In fast
/// motion (`j <= 16`) a plain scan is cheaper and the deques are dropped; they
/// are rebuilt from the history when the motion slows down and then kept for
/// at least `m` samples, so the rebuild is amortised `O(1)` too.
///
/// Worst case of one update: the rebuild, `m` pushes into each deque (each
/// push pops at most what earlier pushes put in, so at most `2 m` steps per
/// deque), plus two searches of `2 log2(m) + 6` probes each.
#[derive(Debug, Clone)]
pub struct Backward<F, H, D> {
    resolution: F,
    period: F,
    min_pulses: u64,
    max_steps: usize,
    history: History<H>,
    /// Running maxima of the window (strictly decreasing counts).
    maxima: MonotoneDeque<true, D>,
    /// Running minima of the window (strictly increasing counts).
    minima: MonotoneDeque<false, D>,
    /// Whether the deques are kept (slow motion); in fast motion the search
    /// ends within [`LINEAR_SCAN`] steps and they are not needed.
    deques_live: bool,
    /// The deques stay live at least until this sample index.
    live_until: u64,
    /// Index of the most recent sample outside the band of the last search,
    /// if it was in the window (`u64::MAX` when there was none).
    last_out_of_band: u64,
    /// Index of the next sample.
    next: u64,
    velocity: F,
    window: usize,
}

/// `(c_now - c_old) R (1/(jT))`, exact in the count difference.
#[inline(always)]
fn backward_velocity<F: Real>(c_now: i64, c_old: i64, inv_window_time: F, resolution: F) -> F {
    // i64 -> float is one instruction; i128 -> float is a library call, so
    // the wide path is taken only when the difference overflows i64.
    let pulses = match c_now.checked_sub(c_old) {
        Some(d) => F::from_i64(d),
        None => F::from_i128(c_now as i128 - c_old as i128),
    };
    pulses * resolution * inv_window_time
}

/// `1 / (jT)`: every estimate and bound is formed with this factor
/// (`inf` at `j = 0`).
#[inline(always)]
pub fn inverse_window_time<F: Real>(window: usize, period: F) -> F {
    F::ONE / (F::from_u64(window as u64) * period)
}

impl<F: Real, const M: usize> Backward<F, [i64; M], [Entry; M]> {
    /// The estimator with inline storage ([`BackwardDifference`]).
    ///
    /// * `resolution` — `R` \[rad\], finite, > 0;
    /// * `period` — `T` \[s\], finite, > 0;
    /// * `min_pulses` — `s >= 1`, the pulses that end the search;
    /// * `max_steps` — `m` in `[1, M - 1]`, the largest window;
    ///
    /// and `M` a power of two ([`Error::Storage`] otherwise).
    pub fn new(resolution: F, period: F, min_pulses: u64, max_steps: usize) -> Result<Self, Error> {
        Self::with_storage(
            resolution,
            period,
            min_pulses,
            max_steps,
            [0; M],
            [Entry::EMPTY; M],
            [Entry::EMPTY; M],
        )
    }
}

impl<F: Real, H, D> Backward<F, H, D>
where
    H: AsRef<[i64]> + AsMut<[i64]>,
    D: AsRef<[Entry]> + AsMut<[Entry]>,
{
    /// The estimator over the given storage: `history` of a power-of-two
    /// length `>= max_steps`, `maxima` and `minima` each of a power-of-two
    /// length `>= max_steps + 1` (their contents do not matter). The other
    /// parameters as [`Backward::new`].
    pub fn with_storage(
        resolution: F,
        period: F,
        min_pulses: u64,
        max_steps: usize,
        history: H,
        maxima: D,
        minima: D,
    ) -> Result<Self, Error> {
        if !positive_finite(resolution) {
            return Err(Error::Resolution);
        }
        if !positive_finite(period) {
            return Err(Error::Period);
        }
        if min_pulses == 0 {
            return Err(Error::MinPulses);
        }
        if max_steps == 0 || max_steps >= usize::MAX / 2 {
            return Err(Error::MaxSteps);
        }
        let fits = |len: usize, need: usize| len.is_power_of_two() && len >= need;
        let history = History::new(history);
        let maxima = MonotoneDeque::new(maxima);
        let minima = MonotoneDeque::new(minima);
        if !(fits(history.len(), max_steps)
            && fits(maxima.capacity(), max_steps + 1)
            && fits(minima.capacity(), max_steps + 1))
        {
            return Err(Error::Storage);
        }
        Ok(Backward {
            resolution,
            period,
            min_pulses,
            max_steps,
            history,
            maxima,
            minima,
            deques_live: false,
            live_until: 0,
            last_out_of_band: u64::MAX,
            next: 0,
            velocity: F::ZERO,
            window: 0,
        })
    }

    /// Fill the deques with samples `k - h ..= k - 1` from the history.
    fn rebuild_deques(&mut self, k: u64, h: u64) {
        self.maxima.clear();
        self.minima.clear();
        for i in k - h..k {
            let c = self.history.get(i);
            self.maxima.push(i, c, k - h);
            self.minima.push(i, c, k - h);
        }
        self.deques_live = true;
    }

    /// Window and old count by the deques: the most recent sample at or above
    /// `c + s`, or at or below `c - s`; `h` if there is none.
    #[inline]
    fn search_deques(&mut self, k: u64, h: u64, count: i64) -> (u64, i64) {
        let (c, s) = (count as i128, self.min_pulses as i128);
        let above = self.maxima.last_where(|x| x as i128 - c >= s);
        let below = self.minima.last_where(|x| c - x as i128 >= s);
        let j = match above.max(below) {
            Some(i) => k - i,
            None => h,
        };
        (j, self.history.get(k - j))
    }

    /// Feed the count `c(k)` of the next sample; returns the estimate
    /// `vhat(k)` [rad/s].
    #[inline(always)]
    pub fn update(&mut self, count: i64) -> F {
        let k = self.next;
        let m = self.max_steps as u64;
        if k == 0 {
            self.velocity = F::ZERO;
            self.window = 0;
        } else {
            let h = k.min(m);
            let s = self.min_pulses;
            let (j, old) = if count == self.history.get(k - 1) {
                // Same count as before, so the same band: the most recent
                // sample outside it is the one found last time, if it is
                // still in the window (slow motion: about every other sample).
                let i = self.last_out_of_band;
                if i != u64::MAX && k - i <= h {
                    (k - i, self.history.get(i))
                } else {
                    self.last_out_of_band = u64::MAX;
                    (h, self.history.get(k - h))
                }
            } else {
                let (j, old) = if self.deques_live {
                    self.search_deques(k, h, count)
                } else {
                    // Fast motion: the plain scan over the recent past suffices.
                    let near = h.min(LINEAR_SCAN);
                    let mut j = 1;
                    let mut old = self.history.get(k - 1);
                    while j < near && count.abs_diff(old) < s {
                        j += 1;
                        old = self.history.get(k - j);
                    }
                    if count.abs_diff(old) < s && j < h {
                        // Slowed down: bring the deques up from the history and
                        // keep them for at least m samples (amortised O(1)).
                        self.rebuild_deques(k, h);
                        self.live_until = k + m;
                        self.search_deques(k, h, count)
                    } else {
                        (j, old)
                    }
                };
                self.last_out_of_band = if count.abs_diff(old) >= s {
                    k - j
                } else {
                    u64::MAX
                };
                (j, old)
            };
            if self.deques_live && k >= self.live_until && j <= LINEAR_SCAN {
                self.deques_live = false;
            }
            self.window = j as usize;
            self.velocity = backward_velocity(
                count,
                old,
                inverse_window_time(self.window, self.period),
                self.resolution,
            );
        }
        self.history.set(k, count);
        if self.deques_live {
            // Push c(k) and drop what leaves the next window [k + 1 - m, k].
            let oldest = (k + 1).saturating_sub(m);
            self.maxima.push(k, count, oldest);
            self.minima.push(k, count, oldest);
        }
        self.next = k + 1;
        self.velocity
    }

    /// The last estimate [rad/s] (0 before any sample).
    #[inline]
    pub fn velocity(&self) -> F {
        self.velocity
    }

    /// Window `j` of the last estimate (0 on the first sample and before any).
    #[inline]
    pub fn window(&self) -> usize {
        self.window
    }

    /// Certified absolute error bound `2R (1/(jT))` of the last estimate
    /// (the paper's eq. 6); `inf` when `j = 0`.
    #[inline]
    pub fn bound(&self) -> F {
        F::TWO * self.resolution * inverse_window_time(self.window, self.period)
    }

    /// Encoder resolution `R` \[rad\].
    pub fn resolution(&self) -> F {
        self.resolution
    }

    /// Sampling period `T` \[s\].
    pub fn period(&self) -> F {
        self.period
    }

    /// Pulse threshold `s`.
    pub fn min_pulses(&self) -> u64 {
        self.min_pulses
    }

    /// Largest window `m`.
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }

    /// Forget all history (the storage is kept).
    pub fn reset(&mut self) {
        self.maxima.clear();
        self.minima.clear();
        self.deques_live = false;
        self.live_until = 0;
        self.last_out_of_band = u64::MAX;
        self.next = 0;
        self.velocity = F::ZERO;
        self.window = 0;
    }
}

#[cfg(test)]
#[path = "backward_tests.rs"]
mod tests;
