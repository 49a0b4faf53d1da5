//! Estimator kinds: one registration line each, its section and its build arm.

use super::{Build, BuildContext};
use crate::error::CoreResult;
use crate::estimators::{
    BackwardDifference, Differentiator, Euler, FixedWindow, Foaw, KalmanFilter, TrackingLoop,
    VelocityEstimator,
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
    /// First-order adaptive windowing (SPEC section 8).
    "foaw" => Foaw(FoawConfig, Foaw),
    /// Kalman filter, constant velocity and white-noise acceleration (SPEC section 8).
    "kalman" => Kalman(KalmanConfig, KalmanFilter),
    /// The ODrive/moteus tracking loop (SPEC section 8).
    "tracking_loop" => TrackingLoop(TrackingLoopConfig, TrackingLoop),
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

section! {
    /// First-order adaptive windowing: the longest window whose samples lie
    /// within the noise band of a line through the newest one.
    FoawConfig {
        /// Largest window `m` [samples], in `[1, 2^20]`.
        max_steps: i64 = p::MAX_STEPS as i64,
        /// Noise band `delta` [counts], >= 0 (1 is the quantisation step).
        noise_band: f64 = p::FOAW_NOISE_BAND,
        /// The fitted line: `"end"` (through the window's ends) or `"best"`
        /// (least squares).
        fit: String = String::from("end"),
    }
}

impl Build for FoawConfig {
    type Output = Foaw;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<Foaw> {
        Foaw::with_fit_name(
            c.resolution,
            c.period,
            self.max_steps,
            self.noise_band,
            &self.fit,
        )
        .map_err(|e| e.at(path))
    }
}

section! {
    /// Kalman filter of the positions.
    KalmanConfig {
        /// Acceleration noise density `q` [rad^2/s^3], > 0.
        accel_noise: f64 = p::KALMAN_ACCEL_NOISE,
        /// Measurement variance `r` [rad^2], > 0; none for `R^2/12`.
        meas_var: Option<f64> = None,
        /// Initial velocity variance `p0` [rad^2/s^2], >= 0; none for `(R/T)^2`.
        init_vel_var: Option<f64> = None,
    }
}

impl Build for KalmanConfig {
    type Output = KalmanFilter;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<KalmanFilter> {
        KalmanFilter::new(
            c.resolution,
            c.period,
            self.accel_noise,
            self.meas_var,
            self.init_vel_var,
        )
        .map_err(|e| e.at(path))
    }
}

section! {
    /// The tracking loop (PLL) of ODrive and moteus.
    TrackingLoopConfig {
        /// Bandwidth `f_bw` [Hz], > 0 and below `(sqrt 2 - 1)/(pi T)`
        /// (131.85 Hz at 1 kHz), the stability limit.
        bandwidth_hz: f64 = p::TRACKING_BANDWIDTH_HZ,
        /// ODrive's snap to zero: `v = 0` when `|v| < 0.5 T ki R`.
        snap_to_zero: bool = false,
    }
}

impl Build for TrackingLoopConfig {
    type Output = TrackingLoop;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<TrackingLoop> {
        TrackingLoop::new(c.resolution, c.period, self.bandwidth_hz, self.snap_to_zero)
            .map_err(|e| e.at(path))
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
