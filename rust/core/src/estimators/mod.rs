//! Velocity estimators working on encoder counts (the paper's section 2;
//! docs/method.rst, "Discrete-time semantics" and "Peer estimators").
//!
//! All estimators share the [`VelocityEstimator`] interface: one `update` per
//! sample (streaming, inside a real-time loop) or `process` over a whole slice
//! (bulk, over logged counts); `process` equals `update` on each element in
//! turn, continuing from the present state. The closed loop feeds each
//! sample through `update_sample`, whose [`Sample`] can carry the time of
//! the last encoder edge beside the count (the count estimators ignore it).
//! Memory is bounded by the largest window, never by the run length.
//!
//! This module holds the interface, the shared output type [`Estimates`] and
//! the shared helpers; each estimator kind lives in its own file (the ring
//! buffers they share are in `deque`). A new kind is one new file here
//! implementing [`VelocityEstimator`], plus one `mod` and one `pub use` line
//! below.

use crate::error::{require_int_in, require_positive_finite, CoreError, CoreResult, Real};

mod backward;
mod deque;
mod foaw;
mod kalman;
mod simple;
mod tracking;

pub use backward::{
    min_pulses_for, resolve_min_pulses, BackwardDifference, NaiveBackwardDifference,
};
pub use foaw::{Foaw, FoawFit, NaiveFoaw};
pub use kalman::KalmanFilter;
pub use simple::{Differentiator, Euler, FixedWindow};
pub use tracking::TrackingLoop;

/// Largest window (`max_steps`, `steps`) accepted: 2^20 samples (17 min at
/// 1 kHz), about 80 MB of state at worst. Larger windows are refused, not
/// allocated.
pub const MAX_WINDOW: i64 = 1 << 20;

/// Velocity estimates of a bulk run: one entry per input count.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Estimates {
    /// Estimated velocity `vhat` [rad/s].
    pub velocity: Vec<f64>,
    /// Window `j` used for each estimate \[samples\]; 0 on the very first sample.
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
/// difference (the paper's eq. 6), computed as `2 R * (1/(jT))`; `inf` for `j = 0`.
#[inline]
pub fn absolute_bound(resolution: f64, period: f64, window: usize) -> f64 {
    if window == 0 {
        f64::INFINITY
    } else {
        2.0 * resolution * inverse_window_time(window, period)
    }
}

/// `vhat = (c_now - c_old) R / (jT)` (the paper's eq. 5), computed as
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

/// One encoder sample as an estimator takes it: the count and, where the
/// encoder knows it, when the last edge within the period came.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Count `c(k)`.
    pub count: i64,
    /// Time \[s\] of the last encoder edge in the period `(t_k - T, t_k]`
    /// that ends at this sample, on the loop's clock (`t_k = k T`); `None`
    /// when no edge came in it or the encoder does not time its edges.
    pub edge_time: Option<f64>,
}

impl Sample {
    /// A sample of the count alone (no edge time).
    #[inline]
    pub fn count(count: i64) -> Sample {
        Sample {
            count,
            edge_time: None,
        }
    }
}

/// Interface shared by every estimator.
pub trait VelocityEstimator {
    /// Feed the count `c(k)` of the next sample; returns the estimate `vhat(k)` [rad/s].
    fn update(&mut self, count: i64) -> f64;
    /// Feed the next sample; returns the estimate `vhat(k)` [rad/s]. The
    /// count estimators take the count alone: the default is
    /// `update(sample.count)`, whatever the edge time. An estimator that
    /// uses edge times (a time-stamp estimator) overrides it.
    #[inline]
    fn update_sample(&mut self, sample: &Sample) -> f64 {
        self.update(sample.count)
    }
    /// The last estimate [rad/s] (0 before any sample).
    fn velocity(&self) -> f64;
    /// Window `j` of the last estimate (0 on the first sample and before any).
    fn window(&self) -> usize;
    /// Encoder resolution `R` \[rad\].
    fn resolution(&self) -> f64;
    /// Sampling period `T` \[s\].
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

    /// [`VelocityEstimator::process_into_slices`] in chunks, asking
    /// `keep_going` between them. When it says no, the estimates of the
    /// samples done are in the slices and the state has advanced by exactly
    /// those samples (`Stopped::done`), as if `update` had been called on
    /// each of them.
    fn process_into_slices_with(
        &mut self,
        counts: &[i64],
        velocity: &mut [f64],
        window: &mut [i64],
        bound: &mut [f64],
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<(), crate::chunks::Stopped> {
        let n = counts.len();
        crate::chunks::in_chunks(n, crate::chunks::CHUNK, "process", keep_going, |r| {
            self.process_into_slices(
                &counts[r.clone()],
                &mut velocity[r.clone()],
                &mut window[r.clone()],
                &mut bound[r],
            );
            Ok(())
        })
    }

    /// Estimates of `counts`, continuing from the present state.
    fn process(&mut self, counts: &[i64]) -> Estimates {
        let mut out = Estimates::with_capacity(counts.len());
        self.process_into(counts, &mut out);
        out
    }
}

/// Shortest sampling period accepted \[s\]: 1 ns. With counts of 64 bits
/// and `R <= 2 pi` every estimate and bound stays finite down to it.
pub const MIN_PERIOD: f64 = 1e-9;
/// Longest sampling period accepted \[s\]: 10^4 s (2.8 hours), so that the
/// sample times `k T` of any run stay finite.
pub const MAX_PERIOD: f64 = 1e4;

/// `R` in `(0, 2 pi]` (one count's angle; a value above is almost always a
/// pulse count given where the resolution belongs) and `T` in
/// `[MIN_PERIOD, MAX_PERIOD]`.
pub(crate) fn check_common(context: &'static str, resolution: f64, period: f64) -> CoreResult<()> {
    require_positive_finite(context, "resolution", resolution)?;
    if resolution > std::f64::consts::TAU {
        return Err(CoreError::invalid(
            context,
            "resolution",
            "the angle of one count in (0, 2 pi] rad (did you pass pulses per revolution? \
             use Encoder(N).resolution)",
            Real(resolution),
        ));
    }
    if !(MIN_PERIOD..=MAX_PERIOD).contains(&period) {
        return Err(CoreError::invalid(
            context,
            "period",
            format!("in [{MIN_PERIOD:e}, {MAX_PERIOD:e}] s"),
            Real(period),
        ));
    }
    Ok(())
}

fn check_window(context: &'static str, name: &'static str, steps: i64) -> CoreResult<usize> {
    require_int_in(context, name, steps, 1, MAX_WINDOW)
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(super) const R: f64 = 0.001;
    pub(super) const T: f64 = 0.01;

    /// Small deterministic generator for test sequences (xorshift64*).
    pub(super) struct Rng(pub(super) u64);
    impl Rng {
        pub(super) fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
        }
        pub(super) fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }

    /// Random walk with stretches of standstill, slow and fast motion and reversals.
    pub(super) fn random_counts(rng: &mut Rng, n: usize, start: i64) -> Vec<i64> {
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
    fn estimates_and_backward_velocity_beyond_i64_differences() {
        let mut e = Estimates::with_capacity(3);
        assert!(e.is_empty() && e.velocity.capacity() >= 3);
        assert_eq!(e.len(), 0);
        assert!(e.window.capacity() >= 3 && e.bound.capacity() >= 3);
        e.velocity.push(1.0);
        assert!(!e.is_empty() && e.len() == 1);
        // (c_now - c_old) R / (jT), exact in the count difference, also
        // where the difference does not fit in i64 (2^64 - 1 counts).
        assert_eq!(backward_velocity(7, 3, 0.5, 0.25), 0.5);
        assert_eq!(backward_velocity(3, 7, 0.5, 0.25), -0.5);
        let wide = backward_velocity(i64::MAX, i64::MIN, 1.0, 1.0);
        assert_eq!(wide, 18_446_744_073_709_551_615.0);
        assert_eq!(backward_velocity(i64::MIN, i64::MAX, 2.0, 1.0), -2.0 * wide);
    }

    #[test]
    fn bound_slices_in_chunks_and_the_common_ranges() {
        let mut rng = Rng(5);
        let n = crate::chunks::CHUNK + 100;
        let counts = random_counts(&mut rng, n, 0);
        let mut a = BackwardDifference::new(R, T, 3, 30).unwrap();
        let mut b = a.clone();
        let whole = a.process(&counts);
        // The default bound is 2R/(jT) of the last window (`inf` before one).
        let mut fixed = FixedWindow::new(R, T, 4).unwrap();
        assert_eq!(fixed.bound(), f64::INFINITY);
        fixed.process(&counts[..10]);
        assert_eq!(fixed.window(), 4);
        assert_eq!(fixed.bound(), 2.0 * R * (1.0 / (4.0 * T)));
        let (mut v, mut w, mut bd) = (vec![0.0; n], vec![0; n], vec![0.0; n]);
        b.process_into_slices_with(&counts, &mut v, &mut w, &mut bd, &mut || true)
            .unwrap();
        assert_eq!((v, w, bd), (whole.velocity, whole.window, whole.bound));
        // Stopped after the first chunk (one item: chunks start at one and
        // grow with their time): that chunk's estimates, and the state
        // advanced by exactly them.
        let mut c = BackwardDifference::new(R, T, 3, 30).unwrap();
        let (mut v, mut w, mut bd) = (vec![0.0; n], vec![0; n], vec![0.0; n]);
        let stopped = c
            .process_into_slices_with(&counts, &mut v, &mut w, &mut bd, &mut || false)
            .unwrap_err();
        assert_eq!(stopped.done, 1);
        let mut d = BackwardDifference::new(R, T, 3, 30).unwrap();
        d.process(&counts[..1]);
        assert_eq!((c.velocity(), c.window()), (d.velocity(), d.window()));
        assert_eq!(v[1], 0.0);
        // R in (0, 2 pi], T in [1 ns, 1e4 s], both ends included.
        let tau = std::f64::consts::TAU;
        assert!(check_common("t", tau, T).is_ok());
        assert!(check_common("t", tau * (1.0 + f64::EPSILON), T).is_err());
        assert!(
            check_common("t", R, MIN_PERIOD).is_ok() && check_common("t", R, MAX_PERIOD).is_ok()
        );
        assert!(check_common("t", R, MIN_PERIOD * 0.999).is_err());
        assert!(check_common("t", R, MAX_PERIOD * 1.001).is_err());
    }

    /// One of every estimator, the naive references included.
    fn every_estimator() -> Vec<(&'static str, Box<dyn VelocityEstimator>)> {
        vec![
            (
                "backward",
                Box::new(BackwardDifference::new(R, T, 5, 30).unwrap()),
            ),
            (
                "naive backward",
                Box::new(NaiveBackwardDifference::new(R, T, 5, 30).unwrap()),
            ),
            (
                "foaw",
                Box::new(Foaw::new(R, T, 20, 1.0, FoawFit::End).unwrap()),
            ),
            (
                "naive foaw",
                Box::new(NaiveFoaw::new(R, T, 20, 1.0, FoawFit::End).unwrap()),
            ),
            (
                "foaw best",
                Box::new(Foaw::new(R, T, 20, 1.0, FoawFit::Best).unwrap()),
            ),
            (
                "naive foaw best",
                Box::new(NaiveFoaw::new(R, T, 20, 1.0, FoawFit::Best).unwrap()),
            ),
            (
                "kalman",
                Box::new(KalmanFilter::new(R, T, 50.0, None, None).unwrap()),
            ),
            ("fixed", Box::new(FixedWindow::new(R, T, 4).unwrap())),
            ("euler", Box::new(Euler::new(R, T).unwrap())),
            (
                "differentiator",
                Box::new(Differentiator::new(R, T, 5.0).unwrap()),
            ),
            (
                "tracking",
                Box::new(TrackingLoop::new(R, T, 5.0, false).unwrap()),
            ),
        ]
    }

    #[test]
    fn every_estimator_keeps_the_common_contract() {
        let counts: Vec<i64> = (0..80).map(|k| (33 * k) / 10).collect();
        for (name, mut e) in every_estimator() {
            assert_eq!((e.velocity(), e.window()), (0.0, 0), "{name}");
            assert_eq!((e.resolution(), e.period()), (R, T), "{name}");
            let first: Vec<f64> = counts.iter().map(|&c| e.update(c)).collect();
            let last = *first.last().unwrap();
            assert_eq!(e.velocity(), last, "{name}");
            // About 3 counts a sample: 0.3 rad/s.
            assert!(
                (last - 3.0 * R / T).abs() < 0.2 * 3.0 * R / T,
                "{name}: {last}"
            );
            assert!(e.bound() > 0.0, "{name}");
            if name.ends_with("best") {
                // No certified bound for the least-squares line.
                assert_eq!(e.bound(), f64::INFINITY, "{name}");
            } else if !matches!(name, "kalman" | "differentiator" | "tracking") {
                // The window estimators' certified bound 2R/(jT) (eq. 6).
                let j = e.window() as f64;
                let want = 2.0 * R / (j * T);
                assert!((e.bound() - want).abs() <= 1e-15 * want, "{name}: j {j}");
            }
            e.reset();
            assert_eq!((e.velocity(), e.window()), (0.0, 0), "{name}");
            let again: Vec<f64> = counts.iter().map(|&c| e.update(c)).collect();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&again), bits(&first), "{name}: reset is a fresh start");
        }
    }

    /// An estimator of its own: the last count times 2, and every count it was fed.
    struct Echo(Vec<i64>);
    impl VelocityEstimator for Echo {
        fn update(&mut self, count: i64) -> f64 {
            self.0.push(count);
            2.0 * count as f64
        }
        fn velocity(&self) -> f64 {
            self.0.last().map_or(0.0, |&c| 2.0 * c as f64)
        }
        fn window(&self) -> usize {
            self.0.len().min(1)
        }
        fn resolution(&self) -> f64 {
            R
        }
        fn period(&self) -> f64 {
            T
        }
        fn reset(&mut self) {
            self.0.clear()
        }
    }

    #[test]
    fn a_sample_with_an_edge_time_gives_the_estimate_of_its_count() {
        // The default `update_sample` is `update(sample.count)`.
        let mut echo = Echo(Vec::new());
        assert_eq!(echo.update_sample(&Sample::count(-4)), -8.0);
        let timed = Sample {
            count: 9,
            edge_time: Some(0.0125),
        };
        assert_eq!(echo.update_sample(&timed), 18.0);
        assert_eq!(echo.0, vec![-4, 9]);
        assert_eq!(
            Sample::count(5),
            Sample {
                count: 5,
                edge_time: None
            }
        );
        // Every estimator: the same estimates, bit for bit, whatever edge
        // time comes with each count (none, inside the period, anywhere).
        let mut rng = Rng(17);
        let counts = random_counts(&mut rng, 2000, -30);
        for (name, mut by_count) in every_estimator() {
            let (_, mut by_sample) = every_estimator()
                .into_iter()
                .find(|(n, _)| *n == name)
                .unwrap();
            for (k, &count) in counts.iter().enumerate() {
                let edge_time = match rng.below(3) {
                    0 => None,
                    1 => Some(k as f64 * T - 0.5 * T),
                    _ => Some(f64::from_bits(rng.next())),
                };
                let a = by_count.update(count);
                let b = by_sample.update_sample(&Sample { count, edge_time });
                assert_eq!(a.to_bits(), b.to_bits(), "{name} at {k}");
                assert_eq!(by_count.window(), by_sample.window(), "{name} at {k}");
                assert_eq!(
                    by_count.bound().to_bits(),
                    by_sample.bound().to_bits(),
                    "{name}"
                );
            }
        }
    }

    #[test]
    fn parts_of_each_kind() {
        assert_eq!(FixedWindow::new(R, T, 7).unwrap().steps(), 7);
        let mut d = Differentiator::new(R, T, 5.0).unwrap();
        assert_eq!(d.cutoff_hz(), 5.0);
        // a = exp(-2 pi fc T).
        assert_eq!(d.alpha(), (-std::f64::consts::TAU * 5.0 * T).exp());
        d.update(0);
        assert_eq!(d.window(), 0);
        let v = d.update(2);
        assert_eq!(d.window(), 1);
        assert_eq!(v, (1.0 - d.alpha()) * (2.0 * R * (1.0 / T)));
        for snap in [false, true] {
            let t = TrackingLoop::new(R, T, 5.0, snap).unwrap();
            assert_eq!((t.bandwidth_hz(), t.snap_to_zero()), (5.0, snap));
            let w = std::f64::consts::TAU * 5.0;
            assert_eq!((t.kp(), t.ki()), (2.0 * w, w * w));
            // Window 0 on the first sample, 1 after.
            let mut t = t;
            t.update(10);
            assert_eq!(t.window(), 0);
            t.update(12);
            assert_eq!(t.window(), 1);
        }
    }
}
