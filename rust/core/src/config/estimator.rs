//! Estimator kinds: one registration line each, its section and its build arm.

use super::{Build, BuildContext};
use crate::error::CoreResult;
use crate::estimators::{
    BackwardDifference, Differentiator, Euler, FixedWindow, VelocityEstimator,
};
use crate::preset as p;

kinds! {
    $
    /// The velocity estimator, chosen by `kind`.
    config EstimatorConfig, built AnyEstimator, dispatch each_estimator, default Backward;
    /// The paper's adaptive backward difference (SPEC sections 2 and 6).
    "backward" => Backward(BackwardConfig, BackwardDifference),
    /// The one-step difference `(c(k) - c(k-1)) R / T` (eq. 7).
    "euler" => Euler(EulerConfig, Euler),
    /// A fixed `steps`-step backward difference.
    "fixed" => Fixed(FixedConfig, FixedWindow),
    /// The drive's filtered derivative (SPEC section 6).
    "differentiator" => Differentiator(DifferentiatorConfig, Differentiator),
}

section! {
    /// Backward difference: give `min_pulses` or `rel_accuracy`, or neither
    /// for the preset's `s = 100` (`r = 2 %`).
    BackwardConfig {
        /// Pulse threshold `s >= 1` that ends the backward search.
        min_pulses: Option<i64> = None,
        /// Relative accuracy `r`, a fraction in `(0, 1]` (0.02 for 2 %); then `s = ceil(2/r)` (eq. 12).
        /// Exclusive with `min_pulses`.
        rel_accuracy: Option<f64> = None,
        /// Largest window `m` [samples], in `[1, 2^20]`.
        max_steps: i64 = p::MAX_STEPS as i64,
    }
}

impl Build for BackwardConfig {
    type Output = BackwardDifference;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<BackwardDifference> {
        let min_pulses = match (self.min_pulses, self.rel_accuracy) {
            (None, None) => Some(p::MIN_PULSES as i64),
            (s, _) => s,
        };
        BackwardDifference::from_options(
            c.resolution,
            c.period,
            self.rel_accuracy,
            min_pulses,
            self.max_steps,
        )
        .map_err(|e| e.at(path))
    }
}

section! {
    /// Euler difference: no parameters.
    EulerConfig {}
}

impl Build for EulerConfig {
    type Output = Euler;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<Euler> {
        Euler::new(c.resolution, c.period).map_err(|e| e.at(path))
    }
}

section! {
    /// Fixed-window difference.
    FixedConfig {
        /// Window `n` [samples], in `[1, 2^20]`.
        steps: i64 = p::FIXED_WINDOW_STEPS as i64,
    }
}

impl Build for FixedConfig {
    type Output = FixedWindow;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<FixedWindow> {
        FixedWindow::new(c.resolution, c.period, self.steps).map_err(|e| e.at(path))
    }
}

section! {
    /// The drive's electronic differentiator.
    DifferentiatorConfig {
        /// Cut-off `fc` [Hz], > 0.
        cutoff_hz: f64 = p::DIFFERENTIATOR_CUTOFF_HZ,
    }
}

impl Build for DifferentiatorConfig {
    type Output = Differentiator;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<Differentiator> {
        Differentiator::new(c.resolution, c.period, self.cutoff_hz).map_err(|e| e.at(path))
    }
}

impl VelocityEstimator for AnyEstimator {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        each_estimator!(self, e => e.update(count))
    }
    fn velocity(&self) -> f64 {
        each_estimator!(self, e => e.velocity())
    }
    #[inline]
    fn window(&self) -> usize {
        each_estimator!(self, e => e.window())
    }
    fn resolution(&self) -> f64 {
        each_estimator!(self, e => e.resolution())
    }
    fn period(&self) -> f64 {
        each_estimator!(self, e => e.period())
    }
    fn reset(&mut self) {
        each_estimator!(self, e => e.reset())
    }
    fn bound(&self) -> f64 {
        each_estimator!(self, e => e.bound())
    }
}
