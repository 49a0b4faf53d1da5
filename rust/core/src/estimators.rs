//! Velocity estimators working on encoder counts (SPEC sections 2 and 6).
//!
//! All estimators share the [`VelocityEstimator`] interface: one `update` per
//! sample (streaming, inside a real-time loop) or `process` over a whole slice
//! (bulk, over logged counts); `process` equals `update` on each element in
//! turn, continuing from the present state. Memory is bounded by the largest
//! window, never by the run length.

use crate::error::{require_positive_finite, CoreError, CoreResult};

/// Largest window (`max_steps`, `steps`) accepted: 2^20 samples (17 min at
/// 1 kHz), about 80 MB of state at worst. Larger windows are refused, not
/// allocated.
pub const MAX_WINDOW: i64 = 1 << 20;

/// Velocity estimates of a bulk run: one entry per input count.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Estimates {
    /// Estimated velocity `vhat` [rad/s].
    pub velocity: Vec<f64>,
    /// Window `j` used for each estimate [samples]; 0 on the very first sample.
    pub window: Vec<i64>,
    /// Certified absolute error bound `2R/(jT)` [rad/s]; `inf` when `j = 0`.
    pub bound: Vec<f64>,
}

impl Estimates {
    pub fn with_capacity(n: usize) -> Self {
        Estimates {
            velocity: Vec::with_capacity(n),
            window: Vec::with_capacity(n),
            bound: Vec::with_capacity(n),
        }
    }

    pub fn len(&self) -> usize {
        self.velocity.len()
    }

    pub fn is_empty(&self) -> bool {
        self.velocity.is_empty()
    }
}

/// `1 / (jT)` [1/s]: every estimate and bound is formed with this factor, so
/// a table of it gives bit-identical results.
#[inline]
pub fn inverse_window_time(window: usize, period: f64) -> f64 {
    1.0 / (window as f64 * period)
}

/// The certified absolute error bound `2R/(jT)` of a `j`-step backward
/// difference (SPEC eq. 6), computed as `2 R * (1/(jT))`; `inf` for `j = 0`.
#[inline]
pub fn absolute_bound(resolution: f64, period: f64, window: usize) -> f64 {
    if window == 0 {
        f64::INFINITY
    } else {
        2.0 * resolution * inverse_window_time(window, period)
    }
}

/// `vhat = (c_now - c_old) R / (jT)` (SPEC eq. 5), computed as
/// `((c_now - c_old) * R) * (1/(jT))`, exact in the count difference.
#[inline]
fn backward_velocity(c_now: i64, c_old: i64, inv_window_time: f64, resolution: f64) -> f64 {
    // i64 -> f64 is one instruction; i128 -> f64 is a library call, so the
    // wide path is taken only when the difference overflows i64.
    let pulses = match c_now.checked_sub(c_old) {
        Some(d) => d as f64,
        None => (c_now as i128 - c_old as i128) as f64,
    };
    pulses * resolution * inv_window_time
}

/// Interface shared by every estimator.
pub trait VelocityEstimator {
    /// Feed the count `c(k)` of the next sample; returns the estimate `vhat(k)` [rad/s].
    fn update(&mut self, count: i64) -> f64;
    /// The last estimate [rad/s] (0 before any sample).
    fn velocity(&self) -> f64;
    /// Window `j` of the last estimate (0 on the first sample and before any).
    fn window(&self) -> usize;
    /// Encoder resolution `R` [rad].
    fn resolution(&self) -> f64;
    /// Sampling period `T` [s].
    fn period(&self) -> f64;
    /// Forget all history.
    fn reset(&mut self);

    /// Certified absolute error bound `2R/(jT)` of the last estimate (eq. 6).
    fn bound(&self) -> f64 {
        absolute_bound(self.resolution(), self.period(), self.window())
    }

    /// Append the estimates of `counts` to `out`, continuing from the present state.
    fn process_into(&mut self, counts: &[i64], out: &mut Estimates) {
        out.velocity.reserve(counts.len());
        out.window.reserve(counts.len());
        out.bound.reserve(counts.len());
        for &c in counts {
            out.velocity.push(self.update(c));
            out.window.push(self.window() as i64);
            out.bound.push(self.bound());
        }
    }

    /// Write the estimates of `counts` into caller-provided slices of the
    /// same length (e.g. numpy arrays), continuing from the present state.
    fn process_into_slices(
        &mut self,
        counts: &[i64],
        velocity: &mut [f64],
        window: &mut [i64],
        bound: &mut [f64],
    ) {
        let n = counts.len();
        debug_assert!(velocity.len() == n && window.len() == n && bound.len() == n);
        let slots = velocity
            .iter_mut()
            .zip(window.iter_mut())
            .zip(bound.iter_mut());
        for (&c, ((v, w), b)) in counts.iter().zip(slots) {
            *v = self.update(c);
            *w = self.window() as i64;
            *b = self.bound();
        }
    }

    /// Estimates of `counts`, continuing from the present state.
    fn process(&mut self, counts: &[i64]) -> Estimates {
        let mut out = Estimates::with_capacity(counts.len());
        self.process_into(counts, &mut out);
        out
    }
}

fn check_common(context: &'static str, resolution: f64, period: f64) -> CoreResult<()> {
    require_positive_finite(context, "resolution", resolution)?;
    require_positive_finite(context, "period", period)?;
    Ok(())
}

fn check_window(context: &'static str, name: &'static str, steps: i64) -> CoreResult<usize> {
    if (1..=MAX_WINDOW).contains(&steps) {
        Ok(steps as usize)
    } else {
        Err(CoreError::invalid(
            context,
            name,
            format!("an integer in [1, {MAX_WINDOW}]"),
            steps,
        ))
    }
}

/// Pulses `s = ceil(2 / r)` needed for a relative accuracy `r` (SPEC section 2,
/// step 3), with `r` in `(0, 2]`.
///
/// `2 / r` is rounded to the nearest integer first when it is within a few
/// ulps of it, so that decimal inputs such as `r = 0.02` give exactly `100`
/// rather than `101` from floating-point noise.
pub fn min_pulses_for(rel_accuracy: f64) -> CoreResult<u64> {
    if !(rel_accuracy.is_finite() && rel_accuracy > 0.0 && rel_accuracy <= 2.0) {
        return Err(CoreError::invalid(
            "BackwardDifference",
            "rel_accuracy",
            "in (0, 2]",
            rel_accuracy,
        ));
    }
    let x = 2.0 / rel_accuracy;
    let nearest = x.round();
    let s = if (x - nearest).abs() <= 4.0 * f64::EPSILON * nearest {
        nearest
    } else {
        x.ceil()
    };
    // `as` saturates: an absurdly small r gives a threshold no motion reaches.
    Ok(s as u64)
}

/// Resolve the user's choice of exactly one of `rel_accuracy` / `min_pulses`
/// into the pulse threshold `s`.
pub fn resolve_min_pulses(rel_accuracy: Option<f64>, min_pulses: Option<i64>) -> CoreResult<u64> {
    match (rel_accuracy, min_pulses) {
        (Some(r), None) => min_pulses_for(r),
        (None, Some(s)) if s >= 1 => Ok(s as u64),
        (None, Some(s)) => Err(CoreError::invalid(
            "BackwardDifference",
            "min_pulses",
            "an integer >= 1",
            s,
        )),
        (Some(r), Some(s)) => Err(CoreError::invalid(
            "BackwardDifference",
            "rel_accuracy/min_pulses",
            "exactly one of the two",
            format!("both (rel_accuracy={r}, min_pulses={s})"),
        )),
        (None, None) => Err(CoreError::invalid(
            "BackwardDifference",
            "rel_accuracy/min_pulses",
            "exactly one of the two",
            "neither",
        )),
    }
}

/// Ring buffer of the last `capacity` counts, addressed by absolute sample
/// index (a power-of-two size, so addressing is a mask, not a division).
#[derive(Debug, Clone)]
struct History {
    buf: Vec<i64>,
    mask: u64,
}

impl History {
    /// Holds at least the last `capacity` samples.
    fn new(capacity: usize) -> Self {
        let size = capacity.next_power_of_two();
        History {
            buf: vec![0; size],
            mask: size as u64 - 1,
        }
    }

    /// Count of sample `index` (one of the last `capacity` pushed).
    #[inline]
    fn get(&self, index: u64) -> i64 {
        self.buf[(index & self.mask) as usize]
    }

    #[inline]
    fn set(&mut self, index: u64, count: i64) {
        self.buf[(index & self.mask) as usize] = count;
    }
}

/// One entry of a monotone deque: sample index and its count.
#[derive(Debug, Clone, Copy, Default)]
struct Entry {
    index: u64,
    count: i64,
}

/// Monotone deque of the running extremes of a sliding window.
///
/// With `MAX = true` it keeps the samples that no later sample equals or
/// exceeds (counts strictly decreasing from front to back); with
/// `MAX = false`, those no later sample equals or undercuts. The most recent
/// sample at or above (below) a threshold is always among them, and the ones
/// that qualify form a prefix, so it is found by binary search. Fixed
/// power-of-two storage, addressed by masking running head/tail counters.
#[derive(Debug, Clone)]
struct MonotoneDeque<const MAX: bool> {
    buf: Vec<Entry>,
    mask: u64,
    head: u64,
    tail: u64,
    /// Absolute position of the last answer of `last_where`.
    hint: u64,
}

impl<const MAX: bool> MonotoneDeque<MAX> {
    /// Room for `capacity` entries.
    fn new(capacity: usize) -> Self {
        let size = capacity.next_power_of_two();
        MonotoneDeque {
            buf: vec![Entry::default(); size],
            mask: size as u64 - 1,
            head: 0,
            tail: 0,
            hint: 0,
        }
    }

    fn clear(&mut self) {
        self.head = 0;
        self.tail = 0;
        self.hint = 0;
    }

    /// Append sample `(index, count)`, dropping the entries it dominates, and
    /// drop from the front the entries older than `oldest`.
    #[inline]
    fn push(&mut self, index: u64, count: i64, oldest: u64) {
        while self.tail > self.head {
            let back = self.buf[((self.tail - 1) & self.mask) as usize].count;
            let dominated = if MAX { back <= count } else { back >= count };
            if !dominated {
                break;
            }
            self.tail -= 1;
        }
        self.buf[(self.tail & self.mask) as usize] = Entry { index, count };
        self.tail += 1;
        // One sample leaves the window per push, so one check suffices.
        if self.buf[(self.head & self.mask) as usize].index < oldest {
            self.head += 1;
        }
    }

    /// Entry at absolute position `pos` (`head <= pos < tail`).
    #[inline]
    fn get(&self, pos: u64) -> Entry {
        self.buf[(pos & self.mask) as usize]
    }

    /// Index of the most recent entry whose count satisfies `pred`, where
    /// `pred` holds on a prefix of the deque.
    ///
    /// Exponential search from the previous answer, then binary search: an
    /// answer `d` entries away from the last one costs `O(log d)`. Smooth
    /// motion moves the answer by an entry or two per sample, so it is found
    /// in a few probes; any answer costs at most `O(log m)`.
    #[inline]
    fn last_where(&mut self, pred: impl Fn(i64) -> bool) -> Option<u64> {
        let (head, tail) = (self.head, self.tail);
        if head == tail || !pred(self.get(head).count) {
            return None;
        }
        // Invariant: pred holds at `lo`; it fails at `hi` (or `hi == tail`).
        let start = self.hint.clamp(head, tail - 1);
        let (mut lo, mut hi);
        if pred(self.get(start).count) {
            // Smooth motion moves the answer by one entry at most: take that
            // step as a select rather than a branch, then confirm it.
            let next = (start + 1).min(tail - 1);
            lo = if pred(self.get(next).count) {
                next
            } else {
                start
            };
            if lo + 1 == tail || !pred(self.get(lo + 1).count) {
                self.hint = lo;
                return Some(self.get(lo).index);
            }
            hi = tail;
            let mut step = 1;
            while lo + step < tail {
                let probe = lo + step;
                if pred(self.get(probe).count) {
                    lo = probe;
                    step *= 2;
                } else {
                    hi = probe;
                    break;
                }
            }
        } else {
            lo = head;
            hi = start;
            let mut step = 1;
            while hi - head > step {
                let probe = hi - step;
                if pred(self.get(probe).count) {
                    lo = probe;
                    break;
                }
                hi = probe;
                step *= 2;
            }
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if pred(self.get(mid).count) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.hint = lo;
        Some(self.get(lo).index)
    }
}

/// Longest search done by the plain scan: at these lengths a predictable
/// linear scan beats keeping and searching the deques.
const LINEAR_SCAN: u64 = 16;

/// The paper's adaptive backward difference (SPEC section 2, steps 1-5, with
/// the discrete-time rule of section 6).
///
/// At sample `k` with `h = min(k, m)` samples behind it, the window `j` is the
/// first in `1..=h` with `|c(k) - c(k-j)| >= s` or `j == h`, and
/// `vhat = (c(k) - c(k-j)) R / (jT)`; `k = 0` gives `vhat = 0, j = 0`.
///
/// The backward search costs `O(log j)` per sample, not `O(j)`. In slow
/// motion two monotone deques hold the running maxima and minima of the
/// window (the only samples that can be the most recent one above
/// `c(k) + s` or below `c(k) - s`), searched by galloping binary search from
/// the present; keeping them costs amortised `O(1)` per sample. In fast
/// motion (`j <= 16`) a plain scan is cheaper and the deques are dropped; they
/// are rebuilt from the history when the motion slows down and then kept for
/// at least `m` samples, so the rebuild is amortised `O(1)` too.
#[derive(Debug, Clone)]
pub struct BackwardDifference {
    resolution: f64,
    period: f64,
    min_pulses: u64,
    max_steps: usize,
    history: History,
    /// Running maxima of the window (strictly decreasing counts).
    maxima: MonotoneDeque<true>,
    /// Running minima of the window (strictly increasing counts).
    minima: MonotoneDeque<false>,
    /// Whether the deques are kept (slow motion); in fast motion the search
    /// ends within [`LINEAR_SCAN`] steps and they are not needed.
    deques_live: bool,
    /// The deques stay live at least until this sample index.
    live_until: u64,
    /// Index of the most recent sample outside the band of the last search,
    /// if it was in the window.
    /// (`u64::MAX` when there was none.)
    last_out_of_band: u64,
    /// `1/(jT)` for `j = 0..=m` (`inf` at `j = 0`, so the bound is `inf` there).
    inv_window_time: Vec<f64>,
    /// Index of the next sample.
    next: u64,
    velocity: f64,
    window: usize,
}

impl BackwardDifference {
    /// * `resolution` — `R` [rad], > 0.
    /// * `period` — `T` [s], > 0.
    /// * `min_pulses` — `s >= 1`, pulses that end the search.
    /// * `max_steps` — `m` in `[1, 2^20]`, the largest window.
    pub fn new(resolution: f64, period: f64, min_pulses: i64, max_steps: i64) -> CoreResult<Self> {
        const CTX: &str = "BackwardDifference";
        check_common(CTX, resolution, period)?;
        let min_pulses = resolve_min_pulses(None, Some(min_pulses))?;
        let max_steps = check_window(CTX, "max_steps", max_steps)?;
        Ok(Self::from_parts(resolution, period, min_pulses, max_steps))
    }

    /// As [`BackwardDifference::new`] with `s = ceil(2 / rel_accuracy)`.
    pub fn with_rel_accuracy(
        resolution: f64,
        period: f64,
        rel_accuracy: f64,
        max_steps: i64,
    ) -> CoreResult<Self> {
        const CTX: &str = "BackwardDifference";
        check_common(CTX, resolution, period)?;
        let min_pulses = min_pulses_for(rel_accuracy)?;
        let max_steps = check_window(CTX, "max_steps", max_steps)?;
        Ok(Self::from_parts(resolution, period, min_pulses, max_steps))
    }

    /// Constructor taking exactly one of `rel_accuracy` / `min_pulses`, as
    /// the Python API does.
    pub fn from_options(
        resolution: f64,
        period: f64,
        rel_accuracy: Option<f64>,
        min_pulses: Option<i64>,
        max_steps: i64,
    ) -> CoreResult<Self> {
        const CTX: &str = "BackwardDifference";
        check_common(CTX, resolution, period)?;
        let min_pulses = resolve_min_pulses(rel_accuracy, min_pulses)?;
        let max_steps = check_window(CTX, "max_steps", max_steps)?;
        Ok(Self::from_parts(resolution, period, min_pulses, max_steps))
    }

    fn from_parts(resolution: f64, period: f64, min_pulses: u64, max_steps: usize) -> Self {
        BackwardDifference {
            resolution,
            period,
            min_pulses,
            max_steps,
            history: History::new(max_steps),
            maxima: MonotoneDeque::new(max_steps + 1),
            minima: MonotoneDeque::new(max_steps + 1),
            deques_live: false,
            live_until: 0,
            last_out_of_band: u64::MAX,
            inv_window_time: (0..=max_steps)
                .map(|j| inverse_window_time(j, period))
                .collect(),
            next: 0,
            velocity: 0.0,
            window: 0,
        }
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

    /// Pulse threshold `s`.
    pub fn min_pulses(&self) -> u64 {
        self.min_pulses
    }

    /// Largest window `m`.
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }

    /// Guaranteed relative accuracy `2/s` whenever the search ends on the
    /// threshold (SPEC eq. 12).
    pub fn rel_accuracy(&self) -> f64 {
        2.0 / self.min_pulses as f64
    }
}

impl VelocityEstimator for BackwardDifference {
    #[inline(always)]
    fn update(&mut self, count: i64) -> f64 {
        let k = self.next;
        let m = self.max_steps as u64;
        if k == 0 {
            self.velocity = 0.0;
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
                self.inv_window_time[self.window],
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

    fn velocity(&self) -> f64 {
        self.velocity
    }
    fn bound(&self) -> f64 {
        2.0 * self.resolution * self.inv_window_time[self.window]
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
    fn reset(&mut self) {
        self.maxima.clear();
        self.minima.clear();
        self.deques_live = false;
        self.live_until = 0;
        self.last_out_of_band = u64::MAX;
        self.next = 0;
        self.velocity = 0.0;
        self.window = 0;
    }
}

/// The same rule as [`BackwardDifference`] by the plain backward scan
/// (`O(j)` per sample). Kept as a readable reference for tests and as the
/// baseline of the benchmarks.
#[derive(Debug, Clone)]
pub struct NaiveBackwardDifference {
    resolution: f64,
    period: f64,
    min_pulses: u64,
    max_steps: usize,
    history: History,
    next: u64,
    velocity: f64,
    window: usize,
}

impl NaiveBackwardDifference {
    pub fn new(resolution: f64, period: f64, min_pulses: i64, max_steps: i64) -> CoreResult<Self> {
        const CTX: &str = "NaiveBackwardDifference";
        check_common(CTX, resolution, period)?;
        let min_pulses = resolve_min_pulses(None, Some(min_pulses))?;
        let max_steps = check_window(CTX, "max_steps", max_steps)?;
        Ok(NaiveBackwardDifference {
            resolution,
            period,
            min_pulses,
            max_steps,
            history: History::new(max_steps),
            next: 0,
            velocity: 0.0,
            window: 0,
        })
    }
}

impl VelocityEstimator for NaiveBackwardDifference {
    fn update(&mut self, count: i64) -> f64 {
        let k = self.next;
        if k == 0 {
            self.velocity = 0.0;
            self.window = 0;
        } else {
            let h = k.min(self.max_steps as u64);
            let mut j = 1;
            let mut old = self.history.get(k - 1);
            while j < h && count.abs_diff(old) < self.min_pulses {
                j += 1;
                old = self.history.get(k - j);
            }
            self.window = j as usize;
            let inv = inverse_window_time(self.window, self.period);
            self.velocity = backward_velocity(count, old, inv, self.resolution);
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
    fn reset(&mut self) {
        self.next = 0;
        self.velocity = 0.0;
        self.window = 0;
    }
}

/// Fixed `n`-step backward difference; `min(k, n)` steps at start-up.
#[derive(Debug, Clone)]
pub struct FixedWindow {
    resolution: f64,
    period: f64,
    steps: usize,
    history: History,
    next: u64,
    velocity: f64,
    window: usize,
}

impl FixedWindow {
    /// * `steps` — `n` in `[1, 2^20]`.
    pub fn new(resolution: f64, period: f64, steps: i64) -> CoreResult<Self> {
        const CTX: &str = "FixedWindow";
        check_common(CTX, resolution, period)?;
        let steps = check_window(CTX, "steps", steps)?;
        Ok(FixedWindow {
            resolution,
            period,
            steps,
            history: History::new(steps),
            next: 0,
            velocity: 0.0,
            window: 0,
        })
    }

    pub fn steps(&self) -> usize {
        self.steps
    }
}

impl VelocityEstimator for FixedWindow {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        let k = self.next;
        let j = k.min(self.steps as u64);
        if j == 0 {
            self.velocity = 0.0;
        } else {
            let old = self.history.get(k - j);
            let inv = inverse_window_time(j as usize, self.period);
            self.velocity = backward_velocity(count, old, inv, self.resolution);
        }
        self.window = j as usize;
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
    fn reset(&mut self) {
        self.next = 0;
        self.velocity = 0.0;
        self.window = 0;
    }
}

/// One-step (Euler) difference `(c(k) - c(k-1)) R / T`: outputs only
/// multiples of `v_R = R/T` (SPEC eq. 7). It is the fixed window of one step.
#[derive(Debug, Clone)]
pub struct Euler(FixedWindow);

impl Euler {
    pub fn new(resolution: f64, period: f64) -> CoreResult<Self> {
        check_common("Euler", resolution, period)?;
        Ok(Euler(FixedWindow::new(resolution, period, 1)?))
    }
}

impl VelocityEstimator for Euler {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        self.0.update(count)
    }
    fn velocity(&self) -> f64 {
        self.0.velocity()
    }
    fn window(&self) -> usize {
        self.0.window()
    }
    fn resolution(&self) -> f64 {
        self.0.resolution()
    }
    fn period(&self) -> f64 {
        self.0.period()
    }
    fn reset(&mut self) {
        self.0.reset()
    }
}

/// The motor drive's electronic differentiator (SPEC section 6): the
/// derivative of the quantised position through a first-order low-pass,
/// `v(k) = a v(k-1) + (1 - a) (theta(k) - theta(k-1)) / T`,
/// `a = exp(-2 pi fc T)`, `v(0) = 0`.
///
/// Not a backward difference: no certified bound, so `bound` is `inf`;
/// `window` is 1 (0 on the first sample).
#[derive(Debug, Clone)]
pub struct Differentiator {
    resolution: f64,
    period: f64,
    cutoff_hz: f64,
    alpha: f64,
    inv_period: f64,
    previous: Option<i64>,
    velocity: f64,
    window: usize,
}

impl Differentiator {
    /// * `cutoff_hz` — `fc` [Hz], finite, > 0 (the preset: 100 Hz).
    pub fn new(resolution: f64, period: f64, cutoff_hz: f64) -> CoreResult<Self> {
        const CTX: &str = "Differentiator";
        check_common(CTX, resolution, period)?;
        require_positive_finite(CTX, "cutoff_hz", cutoff_hz)?;
        Ok(Differentiator {
            resolution,
            period,
            cutoff_hz,
            alpha: (-std::f64::consts::TAU * cutoff_hz * period).exp(),
            inv_period: inverse_window_time(1, period),
            previous: None,
            velocity: 0.0,
            window: 0,
        })
    }

    /// Cut-off `fc` [Hz].
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// Filter pole `a = exp(-2 pi fc T)`.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
}

impl VelocityEstimator for Differentiator {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        if let Some(old) = self.previous {
            let raw = backward_velocity(count, old, self.inv_period, self.resolution);
            self.velocity = self.alpha * self.velocity + (1.0 - self.alpha) * raw;
            self.window = 1;
        } else {
            self.velocity = 0.0;
            self.window = 0;
        }
        self.previous = Some(count);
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
        f64::INFINITY
    }
    fn reset(&mut self) {
        self.previous = None;
        self.velocity = 0.0;
        self.window = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 0.001;
    const T: f64 = 0.01;

    /// Small deterministic generator for test sequences (xorshift64*).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }

    /// Random walk with stretches of standstill, slow and fast motion and reversals.
    fn random_counts(rng: &mut Rng, n: usize, start: i64) -> Vec<i64> {
        let mut c = start;
        let mut out = Vec::with_capacity(n);
        let mut step = 0i64;
        for _ in 0..n {
            if rng.below(50) == 0 {
                step = match rng.below(5) {
                    0 => 0,
                    1 => 1,
                    2 => -1,
                    3 => rng.below(40) as i64 - 20,
                    _ => rng.below(400) as i64 - 200,
                };
            }
            // Slow motion: move by `step` only some of the time.
            if step.abs() > 1 || rng.below(4) == 0 {
                c += step;
            }
            out.push(c);
        }
        out
    }

    #[test]
    fn hand_worked_example() {
        // s = 3, m = 4.
        let mut e = BackwardDifference::new(R, T, 3, 4).unwrap();
        let counts = [10, 11, 13, 13, 16, 16, 16, 16, 16, 16];
        let expect_j = [0, 1, 2, 3, 1, 2, 3, 4, 4, 4];
        let expect_d = [0, 1, 3, 3, 3, 3, 3, 3, 0, 0];
        for ((&c, &j), &d) in counts.iter().zip(&expect_j).zip(&expect_d) {
            let v = e.update(c);
            assert_eq!(e.window(), j, "count {c}");
            assert_eq!(v, d as f64 * R * (1.0 / (j.max(1) as f64 * T)), "count {c}");
        }
        assert_eq!(e.velocity(), 0.0);
        assert_eq!(e.bound(), 2.0 * R * (1.0 / (4.0 * T)));
    }

    #[test]
    fn first_sample_has_no_window() {
        let mut e = BackwardDifference::new(R, T, 5, 10).unwrap();
        assert_eq!(e.update(123), 0.0);
        assert_eq!(e.window(), 0);
        assert_eq!(e.bound(), f64::INFINITY);
    }

    #[test]
    fn deque_search_equals_naive_scan() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        for case in 0..200 {
            let s = 1 + rng.below(60) as i64;
            let m = 1 + rng.below(300) as i64;
            let start = [0, 1 << 40, -(1 << 40), i64::MAX / 4][case % 4];
            let counts = random_counts(&mut rng, 2000, start);
            let mut fast = BackwardDifference::new(R, T, s, m).unwrap();
            let mut slow = NaiveBackwardDifference::new(R, T, s, m).unwrap();
            for (k, &c) in counts.iter().enumerate() {
                let (a, b) = (fast.update(c), slow.update(c));
                assert_eq!(a.to_bits(), b.to_bits(), "case {case} k {k} s {s} m {m}");
                assert_eq!(fast.window(), slow.window(), "case {case} k {k}");
            }
        }
    }

    #[test]
    fn extreme_counts_do_not_overflow() {
        let mut e = BackwardDifference::new(R, T, 2, 3).unwrap();
        let mut n = NaiveBackwardDifference::new(R, T, 2, 3).unwrap();
        for c in [i64::MAX, i64::MIN, i64::MAX, 0, i64::MIN + 1] {
            assert_eq!(e.update(c).to_bits(), n.update(c).to_bits());
            assert_eq!(e.window(), n.window());
            assert!(e.velocity().is_finite());
        }
    }

    #[test]
    fn standstill_is_exact_zero_at_max_window() {
        let mut e = BackwardDifference::new(R, T, 100, 50).unwrap();
        for k in 0..500 {
            let v = e.update(-77);
            assert_eq!(v, 0.0);
            assert_eq!(e.window(), (k as usize).min(50));
        }
    }

    #[test]
    fn process_equals_update_and_continues() {
        let mut rng = Rng(99);
        let counts = random_counts(&mut rng, 3000, 5);
        let mut a = BackwardDifference::new(R, T, 7, 40).unwrap();
        let mut b = a.clone();
        let streamed: Vec<f64> = counts.iter().map(|&c| a.update(c)).collect();
        let first = b.process(&counts[..1234]);
        let rest = b.process(&counts[1234..]);
        let bulk: Vec<f64> = first
            .velocity
            .iter()
            .chain(&rest.velocity)
            .copied()
            .collect();
        assert_eq!(streamed, bulk);
        assert_eq!(rest.window.last().copied(), Some(a.window() as i64));
        assert_eq!(rest.bound.last().copied(), Some(a.bound()));
        // The slice variant writes the same values.
        let mut c = BackwardDifference::new(R, T, 7, 40).unwrap();
        let n = counts.len();
        let (mut v, mut w, mut b) = (vec![0.0; n], vec![0; n], vec![0.0; n]);
        c.process_into_slices(&counts, &mut v, &mut w, &mut b);
        assert_eq!(v, streamed);
        assert_eq!(*w.last().unwrap(), a.window() as i64);
    }

    #[test]
    fn reset_forgets_history() {
        let mut e = BackwardDifference::new(R, T, 3, 5).unwrap();
        for c in [0, 5, 10, 20] {
            e.update(c);
        }
        e.reset();
        assert_eq!(e.update(1000), 0.0);
        assert_eq!(e.window(), 0);
        assert_eq!(e.update(1000), 0.0);
        assert_eq!(e.window(), 1);
        let mut f = FixedWindow::new(R, T, 3).unwrap();
        f.update(1);
        f.update(2);
        f.reset();
        assert_eq!(f.update(9), 0.0);
        let mut u = Euler::new(R, T).unwrap();
        u.update(1);
        u.reset();
        assert_eq!(u.update(5), 0.0);
        assert_eq!(u.window(), 0);
    }

    #[test]
    fn fixed_window_and_euler() {
        let mut f = FixedWindow::new(R, T, 3).unwrap();
        let mut u = Euler::new(R, T).unwrap();
        let counts = [0, 2, 4, 7, 7, 7, 1];
        let expect_j = [0, 1, 2, 3, 3, 3, 3];
        for (k, &c) in counts.iter().enumerate() {
            let vf = f.update(c);
            let vu = u.update(c);
            let j = expect_j[k];
            assert_eq!(f.window(), j);
            assert_eq!(u.window(), k.min(1));
            if k > 0 {
                let old = counts[k - j];
                assert_eq!(vf, (c - old) as f64 * R * (1.0 / (j as f64 * T)));
                assert_eq!(vu, (c - counts[k - 1]) as f64 * R * (1.0 / T));
            } else {
                assert_eq!((vf, vu), (0.0, 0.0));
            }
        }
    }

    #[test]
    fn differentiator_filters_the_one_step_difference() {
        let mut d = Differentiator::new(R, T, 100.0).unwrap();
        let a = (-std::f64::consts::TAU * 100.0 * T).exp();
        assert_eq!(d.update(5), 0.0);
        assert_eq!(d.window(), 0);
        let v1 = d.update(8);
        assert_eq!(v1, (1.0 - a) * (3.0 * R * (1.0 / T)));
        let v2 = d.update(8);
        assert_eq!(v2, a * v1);
        assert_eq!(d.bound(), f64::INFINITY);
        d.reset();
        assert_eq!((d.update(1), d.window()), (0.0, 0));
        assert!(Differentiator::new(R, T, 0.0).is_err());
        assert!(Differentiator::new(R, T, f64::NAN).is_err());
    }

    #[test]
    fn rel_accuracy_to_pulses() {
        assert_eq!(min_pulses_for(0.02).unwrap(), 100);
        assert_eq!(min_pulses_for(0.1).unwrap(), 20);
        assert_eq!(min_pulses_for(0.05).unwrap(), 40);
        assert_eq!(min_pulses_for(0.01).unwrap(), 200);
        assert_eq!(min_pulses_for(0.03).unwrap(), 67);
        assert_eq!(min_pulses_for(2.0).unwrap(), 1);
        assert_eq!(min_pulses_for(1.5).unwrap(), 2);
        assert_eq!(min_pulses_for(1e-300).unwrap(), u64::MAX);
        for bad in [0.0, -0.1, 2.0000001, f64::NAN, f64::INFINITY] {
            assert!(min_pulses_for(bad).is_err(), "{bad}");
        }
        assert!(resolve_min_pulses(None, None).is_err());
        assert!(resolve_min_pulses(Some(0.1), Some(3)).is_err());
        assert!(resolve_min_pulses(None, Some(0)).is_err());
        assert_eq!(resolve_min_pulses(None, Some(3)).unwrap(), 3);
    }

    #[test]
    fn bad_parameters() {
        assert!(BackwardDifference::new(0.0, T, 1, 1).is_err());
        assert!(BackwardDifference::new(R, -T, 1, 1).is_err());
        assert!(BackwardDifference::new(R, T, 1, 0).is_err());
        assert!(BackwardDifference::new(R, T, 1, MAX_WINDOW + 1).is_err());
        assert!(BackwardDifference::with_rel_accuracy(R, T, 3.0, 1).is_err());
        assert!(FixedWindow::new(R, T, 0).is_err());
        assert!(Euler::new(f64::NAN, T).is_err());
        let msg = FixedWindow::new(R, T, -2).unwrap_err().to_string();
        assert_eq!(
            msg,
            "FixedWindow: steps must be an integer in [1, 1048576], got -2"
        );
    }
}
