//! The paper's adaptive backward difference and its plain-scan reference.

use encoder_ctrl_kernel::Entry;

use super::deque::History;
use super::{
    backward_velocity, check_common, check_window, inverse_window_time, VelocityEstimator,
};
use crate::error::{require_int_at_least, CoreError, CoreResult, Real};

/// Pulses `s = ceil(2 / r)` needed for a relative accuracy `r` (the paper's
/// section 2, step 3), with `r` a fraction in `(0, 1]` (0.02 for 2 %; above 1 the
/// bound `2/s` says nothing, and a value such as 2 is nearly always meant
/// as a percentage).
///
/// `2 / r` is rounded to the nearest integer first when it is within a few
/// ulps of it, so that decimal inputs such as `r = 0.02` give exactly `100`
/// rather than `101` from floating-point noise.
pub fn min_pulses_for(rel_accuracy: f64) -> CoreResult<u64> {
    if !(rel_accuracy.is_finite() && rel_accuracy > 0.0 && rel_accuracy <= 1.0) {
        return Err(CoreError::invalid(
            "BackwardDifference",
            "rel_accuracy",
            "a fraction in (0, 1] (0.02 means 2 %; did you pass a percentage?)",
            Real(rel_accuracy),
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
        (None, Some(s)) => require_int_at_least("BackwardDifference", "min_pulses", s, 1),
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

#[cfg(test)]
use encoder_ctrl_kernel::LINEAR_SCAN;

/// The kernel's estimator over heap storage sized for `m`.
type Kernel = encoder_ctrl_kernel::Backward<f64, Box<[i64]>, Box<[Entry]>>;

/// The paper's adaptive backward difference (the paper's section 2, steps
/// 1-5, with the estimator rule of docs/method.rst, "Discrete-time semantics").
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
///
/// The estimator is the firmware kernel's
/// ([`encoder_ctrl_kernel::Backward`]) in `f64`, over heap buffers of the
/// powers of two at or above `m` (history) and `m + 1` (each deque).
#[derive(Debug, Clone)]
pub struct BackwardDifference {
    kernel: Kernel,
}

impl BackwardDifference {
    /// * `resolution` — `R` \[rad\], > 0.
    /// * `period` — `T` \[s\], > 0.
    /// * `min_pulses` — `s >= 1`, pulses that end the search.
    /// * `max_steps` — `m` in `[1, 2^20]`, the largest window.
    pub fn new(resolution: f64, period: f64, min_pulses: i64, max_steps: i64) -> CoreResult<Self> {
        const CTX: &str = "BackwardDifference";
        check_common(CTX, resolution, period)?;
        let min_pulses = resolve_min_pulses(None, Some(min_pulses))?;
        let max_steps = check_window(CTX, "max_steps", max_steps)?;
        Self::from_parts(resolution, period, min_pulses, max_steps)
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
        Self::from_parts(resolution, period, min_pulses, max_steps)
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
        Self::from_parts(resolution, period, min_pulses, max_steps)
    }

    /// The kernel over fresh heap storage; the parameters are checked.
    fn from_parts(
        resolution: f64,
        period: f64,
        min_pulses: u64,
        max_steps: usize,
    ) -> CoreResult<Self> {
        let deque = || vec![Entry::EMPTY; (max_steps + 1).next_power_of_two()].into_boxed_slice();
        let history = vec![0; max_steps.next_power_of_two()].into_boxed_slice();
        let kernel = Kernel::with_storage(
            resolution,
            period,
            min_pulses,
            max_steps,
            history,
            deque(),
            deque(),
        )
        .map_err(|e| kernel_error("BackwardDifference", e))?;
        Ok(BackwardDifference { kernel })
    }

    /// The kernel estimator this wraps.
    pub fn kernel(&self) -> &encoder_ctrl_kernel::Backward<f64, Box<[i64]>, Box<[Entry]>> {
        &self.kernel
    }

    /// Pulse threshold `s`.
    pub fn min_pulses(&self) -> u64 {
        self.kernel.min_pulses()
    }

    /// Largest window `m`.
    pub fn max_steps(&self) -> usize {
        self.kernel.max_steps()
    }

    /// Guaranteed relative accuracy `2/s` whenever the search ends on the
    /// threshold (the paper's eq. 12).
    pub fn rel_accuracy(&self) -> f64 {
        2.0 / self.min_pulses() as f64
    }
}

/// A kernel constructor's refusal (the core checks every parameter first,
/// so this names a parameter the core let through).
pub(crate) fn kernel_error(context: &'static str, e: encoder_ctrl_kernel::Error) -> CoreError {
    CoreError::invalid(
        context,
        e.parameter(),
        "a value the kernel accepts",
        e.to_string(),
    )
}

impl VelocityEstimator for BackwardDifference {
    #[inline(always)]
    fn update(&mut self, count: i64) -> f64 {
        self.kernel.update(count)
    }

    fn velocity(&self) -> f64 {
        self.kernel.velocity()
    }
    fn bound(&self) -> f64 {
        self.kernel.bound()
    }
    fn window(&self) -> usize {
        self.kernel.window()
    }
    fn resolution(&self) -> f64 {
        self.kernel.resolution()
    }
    fn period(&self) -> f64 {
        self.kernel.period()
    }
    fn reset(&mut self) {
        self.kernel.reset();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimators::tests::{random_counts, Rng, R, T};
    use crate::estimators::MAX_WINDOW;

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
    fn slowing_down_after_fast_motion_equals_naive_scan() {
        // Fast stretches (the plain scan finds the window) followed by slow
        // ones (the deques are rebuilt from the history), with windows just
        // above the plain scan's reach and long after the start.
        let mut rng = Rng(0x5eed_0fde9e);
        for case in 0..120 {
            // Every fifth a power of two: the deques' buffers are then
            // exactly one longer than the window's m + 1 entries need.
            let m = if case % 5 == 0 {
                1 << (4 + case / 5 % 4)
            } else {
                LINEAR_SCAN as i64 + 1 + rng.below(48) as i64
            };
            let s = 2 + rng.below(40) as i64;
            let mut fast = BackwardDifference::new(R, T, s, m).unwrap();
            let mut slow = NaiveBackwardDifference::new(R, T, s, m).unwrap();
            let mut c = rng.below(1000) as i64 - 500;
            for k in 0..3000 {
                let phase = (k / (50 + case)) % 3;
                c += match phase {
                    0 => rng.below(2 * s as u64 + 1) as i64 - s / 2,
                    1 => i64::from(rng.below(9) == 0),
                    _ => -i64::from(rng.below(5) == 0),
                };
                let (a, b) = (fast.update(c), slow.update(c));
                assert_eq!(a.to_bits(), b.to_bits(), "case {case} k {k} s {s} m {m}");
                assert_eq!(fast.window(), slow.window(), "case {case} k {k}");
            }
        }
    }

    #[test]
    fn ramps_that_fill_the_deques_equal_naive_scan() {
        // One count per sample, up then down, with s never reached inside
        // the window: every sample stays in one deque or the other, which
        // then holds the m + 1 entries it has room for.
        for m in [16i64, 17, 32, 64, 100] {
            for s in [m / 2, m + 5] {
                let mut fast = BackwardDifference::new(R, T, s, m).unwrap();
                let mut slow = NaiveBackwardDifference::new(R, T, s, m).unwrap();
                let ramp = (0..4 * m).chain((0..4 * m).rev()).chain(0..4 * m);
                for (k, c) in ramp.enumerate() {
                    let (a, b) = (fast.update(c), slow.update(c));
                    assert_eq!(a.to_bits(), b.to_bits(), "m {m} s {s} k {k}");
                    assert_eq!(fast.window(), slow.window(), "m {m} s {s} k {k}");
                }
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
    }

    #[test]
    fn rel_accuracy_to_pulses() {
        assert_eq!(min_pulses_for(0.02).unwrap(), 100);
        assert_eq!(min_pulses_for(0.1).unwrap(), 20);
        assert_eq!(min_pulses_for(0.05).unwrap(), 40);
        assert_eq!(min_pulses_for(0.01).unwrap(), 200);
        assert_eq!(min_pulses_for(0.03).unwrap(), 67);
        assert_eq!(min_pulses_for(1.0).unwrap(), 2);
        assert_eq!(min_pulses_for(0.7).unwrap(), 3);
        assert_eq!(min_pulses_for(1e-300).unwrap(), u64::MAX);
        // 2 / (2/49) is 49 and 2 ulps in f64: the nearest integer, not 50;
        // 2 / 0.06 = 33.3...: rounded up to 34, never down.
        assert_eq!(2.0 / (2.0 / 49.0), 49.00000000000001);
        assert_eq!(min_pulses_for(2.0 / 49.0).unwrap(), 49);
        assert_eq!(min_pulses_for(0.06).unwrap(), 34);
        let e = BackwardDifference::with_rel_accuracy(R, T, 0.06, 10).unwrap();
        assert_eq!((e.min_pulses(), e.rel_accuracy()), (34, 2.0 / 34.0));
        for bad in [0.0, -0.1, 1.0000001, 2.0, f64::NAN, f64::INFINITY] {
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
    }
}
