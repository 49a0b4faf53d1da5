//! Estimator kinds: one registration line each, its section and its build arm.

use super::{locate, Build, BuildContext};
use crate::error::{CoreError, CoreResult, Real};
use crate::estimators::{
    resolve_min_pulses, BackwardDifference, Differentiator, Euler, FixedWindow, Foaw, KalmanFilter,
    Sample, TrackingLoop, VelocityEstimator,
};
use crate::friction::FrictionParams;
use crate::preset as p;

/// The smallest relative accuracy `r` of a backward difference, `2**-62`:
/// its threshold `s = ceil(2/r) = 2**63` still fits 64 bits.
pub const MIN_REL_ACCURACY: f64 = 1.0 / (1u64 << 62) as f64;

kinds! {
    $
    /// The velocity estimator, chosen by `kind`.
    config EstimatorConfig, built AnyEstimator, dispatch each_estimator, default Backward;
    /// The paper's adaptive backward difference (section 2, Fig. 1; the
    /// discrete rule of docs/method.rst).
    "backward" => Backward(BackwardConfig, BackwardDifference),
    /// The one-step difference `(c(k) - c(k-1)) R / T` (eq. 7).
    "euler" => Euler(EulerConfig, Euler),
    /// A fixed `steps`-step backward difference.
    "fixed" => Fixed(FixedConfig, FixedWindow),
    /// The drive's filtered derivative, the velocity output the paper
    /// compares against (Fig. 3).
    "differentiator" => Differentiator(DifferentiatorConfig, Differentiator),
    /// First-order adaptive windowing (Janabi-Sharifi, Hayward & Chen 2000).
    "foaw" => Foaw(FoawConfig, Foaw),
    /// Kalman filter, constant velocity and white-noise acceleration (Belanger 1992).
    "kalman" => Kalman(KalmanConfig, KalmanFilter),
    /// The ODrive/moteus tracking loop (a critically damped PLL).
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
        /// Largest window `m` \[samples\], in `[1, 2^20]`.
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
        // `s = ceil(2/r)` must fit 64 bits: a smaller `r` is refused, never
        // saturated.
        if let Some(r) = self.rel_accuracy {
            if r > 0.0 && r < MIN_REL_ACCURACY {
                let e = CoreError::invalid(
                    "BackwardDifference",
                    "rel_accuracy",
                    "in [2**-62, 1] (min_pulses = ceil(2/r) must fit 64 bits)",
                    Real(r),
                );
                return Err(locate(e, path));
            }
        }
        BackwardDifference::from_options(
            c.resolution,
            c.period,
            self.rel_accuracy,
            min_pulses,
            self.max_steps,
        )
        .map_err(|e| locate(e, path))
    }
}

section! {
    /// Euler difference: no parameters.
    EulerConfig {}
}

impl Build for EulerConfig {
    type Output = Euler;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<Euler> {
        Euler::new(c.resolution, c.period).map_err(|e| locate(e, path))
    }
}

section! {
    /// Fixed-window difference.
    FixedConfig {
        /// Window `n` \[samples\], in `[1, 2^20]`.
        steps: i64 = p::FIXED_WINDOW_STEPS as i64,
    }
}

impl Build for FixedConfig {
    type Output = FixedWindow;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<FixedWindow> {
        FixedWindow::new(c.resolution, c.period, self.steps).map_err(|e| locate(e, path))
    }
}

section! {
    /// The drive's electronic differentiator.
    DifferentiatorConfig {
        /// Cut-off `fc` \[Hz\], > 0.
        cutoff_hz: f64 = p::DIFFERENTIATOR_CUTOFF_HZ,
        /// Standard deviation `sigma` [rad/s], >= 0, of additive Gaussian
        /// noise on the drive's analogue output (the filter state stays
        /// noise-free), drawn from the configuration's `seed` in a stream of
        /// its own; 0: none.
        noise: f64 = 0.0,
    }
}

impl Build for DifferentiatorConfig {
    type Output = Differentiator;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<Differentiator> {
        Differentiator::with_noise(c.resolution, c.period, self.cutoff_hz, self.noise, 0)
            .map_err(|e| locate(e, path))
    }
}

section! {
    /// First-order adaptive windowing: the longest window whose samples lie
    /// within the noise band of a line through the newest one.
    FoawConfig {
        /// Largest window `m` \[samples\], in `[1, 2^20]`.
        max_steps: i64 = p::MAX_STEPS as i64,
        /// Noise band `delta` \[counts\], >= 0 (1 is the quantisation step).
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
        .map_err(|e| locate(e, path))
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
        .map_err(|e| locate(e, path))
    }
}

section! {
    /// The tracking loop (PLL) of ODrive and moteus.
    TrackingLoopConfig {
        /// Bandwidth `f_bw` \[Hz\], > 0 and below `(sqrt 2 - 1)/(pi T)`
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
            .map_err(|e| locate(e, path))
    }
}

impl BackwardConfig {
    /// The section of the direct constructor's arguments, which asks for
    /// exactly one of `rel_accuracy` and `min_pulses` (the section alone
    /// takes the preset's `s` for neither); errors name the parameter.
    pub fn of_arguments(
        rel_accuracy: Option<f64>,
        min_pulses: Option<i64>,
        max_steps: i64,
    ) -> CoreResult<Self> {
        if rel_accuracy.is_none() && min_pulses.is_none() {
            resolve_min_pulses(None, None)?;
        }
        Ok(BackwardConfig {
            min_pulses,
            rel_accuracy,
            max_steps,
        })
    }
}

impl BackwardDifference {
    /// The configuration section this estimator is built from, its
    /// threshold written out as `min_pulses` (as `rel_accuracy = 2/s` for
    /// an `s` beyond `i64`, which only an absurdly small accuracy gives).
    pub fn config(&self) -> EstimatorConfig {
        let (min_pulses, rel_accuracy) = match i64::try_from(self.min_pulses()) {
            Ok(s) => (Some(s), None),
            Err(_) => (None, Some(self.rel_accuracy())),
        };
        EstimatorConfig::Backward(BackwardConfig {
            min_pulses,
            rel_accuracy,
            max_steps: self.max_steps() as i64,
        })
    }
}

impl Euler {
    /// The configuration section this estimator is built from.
    pub fn config(&self) -> EstimatorConfig {
        EstimatorConfig::Euler(EulerConfig {})
    }
}

impl FixedWindow {
    /// The configuration section this estimator is built from.
    pub fn config(&self) -> EstimatorConfig {
        EstimatorConfig::Fixed(FixedConfig {
            steps: self.steps() as i64,
        })
    }
}

impl Differentiator {
    /// The configuration section this estimator is built from.
    pub fn config(&self) -> EstimatorConfig {
        EstimatorConfig::Differentiator(DifferentiatorConfig {
            cutoff_hz: self.cutoff_hz(),
            noise: self.noise(),
        })
    }
}

impl Foaw {
    /// The configuration section this estimator is built from.
    pub fn config(&self) -> EstimatorConfig {
        EstimatorConfig::Foaw(FoawConfig {
            max_steps: self.max_steps() as i64,
            noise_band: self.noise_band(),
            fit: self.fit().name().to_string(),
        })
    }
}

impl KalmanFilter {
    /// The configuration section this estimator is built from, the
    /// variances in use written out (`R^2/12` and `(R/T)^2` when the section
    /// gave none).
    pub fn config(&self) -> EstimatorConfig {
        EstimatorConfig::Kalman(KalmanConfig {
            accel_noise: self.accel_noise(),
            meas_var: Some(self.meas_var()),
            init_vel_var: Some(self.init_vel_var()),
        })
    }
}

impl TrackingLoop {
    /// The configuration section this estimator is built from.
    pub fn config(&self) -> EstimatorConfig {
        EstimatorConfig::TrackingLoop(TrackingLoopConfig {
            bandwidth_hz: self.bandwidth_hz(),
            snap_to_zero: self.snap_to_zero(),
        })
    }
}

impl AnyEstimator {
    /// The configuration section of the built estimator: building it at the
    /// same resolution and period gives an estimator that behaves exactly as
    /// this one did when built.
    pub fn config(&self) -> EstimatorConfig {
        each_estimator!(self, e => e.config())
    }
}

impl EstimatorConfig {
    /// Build the estimator outside a whole configuration, from the two
    /// quantities of the loop an estimator reads: the encoder resolution
    /// `R` \[rad\] and the period `T` \[s\]. Errors as [`EstimatorConfig::build`].
    pub fn build_alone(
        &self,
        resolution: f64,
        period: f64,
        path: &str,
    ) -> CoreResult<AnyEstimator> {
        self.build(&BuildContext::for_estimator(resolution, period), path)
    }
}

impl BuildContext {
    /// The context of an estimator built alone: the encoder resolution `R`
    /// \[rad\] and the period `T` \[s\], all an estimator reads (no estimator
    /// reads the plant, left undefined here).
    pub fn for_estimator(resolution: f64, period: f64) -> Self {
        BuildContext {
            resolution,
            period,
            plant_inertia: f64::NAN,
            plant_friction: FrictionParams::paper(),
        }
    }
}

impl VelocityEstimator for AnyEstimator {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        each_estimator!(self, e => e.update(count))
    }
    #[inline(always)]
    fn update_sample(&mut self, sample: &Sample) -> f64 {
        each_estimator!(self, e => e.update_sample(sample))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimators::Estimates;

    const R: f64 = 2.0 * std::f64::consts::PI / 4096.0;
    const T: f64 = 1e-3;

    /// Counts of a slow, reversing motion with bursts: every window length
    /// and threshold is reached.
    fn counts() -> Vec<i64> {
        (0..3000)
            .map(|k| {
                let t = k as f64 * T;
                (400.0 * (3.0 * t).sin() + 30.0 * (40.0 * t).sin() * t).floor() as i64
            })
            .collect()
    }

    fn bits(e: &Estimates) -> (Vec<u64>, Vec<i64>, Vec<u64>) {
        let b = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        (b(&e.velocity), e.window.clone(), b(&e.bound))
    }

    /// One section of every kind, away from its defaults.
    fn sections() -> Vec<EstimatorConfig> {
        vec![
            EstimatorConfig::Backward(BackwardConfig {
                min_pulses: Some(7),
                rel_accuracy: None,
                max_steps: 37,
            }),
            EstimatorConfig::Euler(EulerConfig {}),
            EstimatorConfig::Fixed(FixedConfig { steps: 11 }),
            EstimatorConfig::Differentiator(DifferentiatorConfig {
                cutoff_hz: 37.5,
                noise: 0.0,
            }),
            EstimatorConfig::Foaw(FoawConfig {
                max_steps: 23,
                noise_band: 1.7,
                fit: "best".to_string(),
            }),
            EstimatorConfig::Kalman(KalmanConfig {
                accel_noise: 3e-4,
                meas_var: Some(2.5e-7),
                init_vel_var: Some(0.3),
            }),
            EstimatorConfig::TrackingLoop(TrackingLoopConfig {
                bandwidth_hz: 42.0,
                snap_to_zero: true,
            }),
        ]
    }

    #[test]
    fn every_kind_gives_back_its_section_and_rebuilds_to_the_same_estimates() {
        let counts = counts();
        let kinds: Vec<&str> = sections().iter().map(|s| s.kind()).collect();
        assert_eq!(kinds, EstimatorConfig::KINDS);
        for section in sections() {
            let mut built = section.build_alone(R, T, "estimator").unwrap();
            assert_eq!(built.config(), section);
            let mut again = built.config().build_alone(R, T, "").unwrap();
            let (a, b) = (built.process(&counts), again.process(&counts));
            assert_eq!(bits(&a), bits(&b), "{}", section.kind());
            // The section is what was built: a default one estimates otherwise.
            let default_kind = EstimatorConfig::schema()
                .into_iter()
                .find(|k| k.kind == section.kind())
                .unwrap()
                .default;
            if !matches!(section, EstimatorConfig::Euler(_)) {
                let mut other = default_kind.build_alone(R, T, "").unwrap();
                assert_ne!(
                    bits(&other.process(&counts)),
                    bits(&a),
                    "{}",
                    section.kind()
                );
            }
        }
    }

    #[test]
    fn the_written_out_section_holds_what_the_build_chose() {
        // A relative accuracy is written out as its threshold s = ceil(2/r).
        let by_accuracy = EstimatorConfig::Backward(BackwardConfig {
            min_pulses: None,
            rel_accuracy: Some(0.05),
            max_steps: 50,
        });
        let built = by_accuracy.build_alone(R, T, "").unwrap();
        assert_eq!(
            built.config(),
            EstimatorConfig::Backward(BackwardConfig {
                min_pulses: Some(40),
                rel_accuracy: None,
                max_steps: 50,
            })
        );
        // Neither: the preset's s.
        let preset = EstimatorConfig::default().build_alone(R, T, "").unwrap();
        match preset.config() {
            EstimatorConfig::Backward(c) => {
                assert_eq!(c.min_pulses, Some(crate::preset::MIN_PULSES as i64));
                assert_eq!(c.rel_accuracy, None);
            }
            other => panic!("{other:?}"),
        }
        // A threshold beyond i64 (the smallest accuracy, 2**-62) goes back
        // as the accuracy that gives it; a smaller one is refused.
        let tiny = EstimatorConfig::Backward(BackwardConfig {
            min_pulses: None,
            rel_accuracy: Some(MIN_REL_ACCURACY),
            max_steps: 5,
        });
        for r in [5e-324, 1e-300, MIN_REL_ACCURACY / 2.0] {
            let too_small = EstimatorConfig::Backward(BackwardConfig {
                min_pulses: None,
                rel_accuracy: Some(r),
                max_steps: 5,
            });
            let e = too_small.build_alone(R, T, "estimator").unwrap_err();
            assert_eq!(e.path(), Some("estimator.rel_accuracy"), "{e}");
            assert!(e.to_string().contains("2**-62"), "{e}");
        }
        let config = tiny.build_alone(R, T, "").unwrap().config();
        let EstimatorConfig::Backward(c) = &config else {
            panic!("{config:?}")
        };
        assert_eq!(c.min_pulses, None);
        assert_eq!(c.rel_accuracy, Some(MIN_REL_ACCURACY));
        match config.build_alone(R, T, "").unwrap() {
            AnyEstimator::Backward(b) => assert_eq!(b.min_pulses(), 1 << 63),
            other => panic!("{other:?}"),
        }
        // The Kalman filter's variances in use: R^2/12 and (R/T)^2.
        let kalman = EstimatorConfig::Kalman(KalmanConfig::default());
        let config = kalman.build_alone(R, T, "").unwrap().config();
        assert_eq!(
            config,
            EstimatorConfig::Kalman(KalmanConfig {
                accel_noise: crate::preset::KALMAN_ACCEL_NOISE,
                meas_var: Some(R * R / 12.0),
                init_vel_var: Some((R / T) * (R / T)),
            })
        );
    }

    #[test]
    fn built_alone_errors_name_the_parameter_or_the_field() {
        let bad = EstimatorConfig::Fixed(FixedConfig { steps: 0 });
        let e = bad.build_alone(R, T, "").unwrap_err().to_string();
        assert!(e.starts_with("FixedWindow: steps must be"), "{e}");
        let e = bad.build_alone(R, T, "estimator").unwrap_err().to_string();
        assert!(e.starts_with("estimator.steps: must be"), "{e}");
        let e = EstimatorConfig::Euler(EulerConfig {})
            .build_alone(R, 0.0, "")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("Euler: period must be"), "{e}");
        // What the estimator reads is the given resolution and period.
        let e = EstimatorConfig::default().build_alone(R, 2e-3, "").unwrap();
        assert_eq!((e.resolution(), e.period()), (R, 2e-3));
    }

    #[test]
    fn direct_arguments_ask_for_exactly_one_threshold() {
        let e = BackwardConfig::of_arguments(None, None, 10).unwrap_err();
        assert!(e.to_string().contains("exactly one"), "{e}");
        assert!(e.to_string().contains("neither"), "{e}");
        assert_eq!(
            BackwardConfig::of_arguments(None, Some(3), 10).unwrap(),
            BackwardConfig {
                min_pulses: Some(3),
                rel_accuracy: None,
                max_steps: 10,
            }
        );
        assert_eq!(
            BackwardConfig::of_arguments(Some(0.1), None, 12).unwrap(),
            BackwardConfig {
                min_pulses: None,
                rel_accuracy: Some(0.1),
                max_steps: 12,
            }
        );
        // Both pass here and are refused by the build.
        let both = BackwardConfig::of_arguments(Some(0.1), Some(3), 10).unwrap();
        let e = both.build(&context(), "").unwrap_err().to_string();
        assert!(e.contains("both"), "{e}");
    }

    fn context() -> BuildContext {
        BuildContext {
            resolution: R,
            period: T,
            plant_inertia: 1.0,
            plant_friction: FrictionParams::paper(),
        }
    }

    #[test]
    fn any_estimator_forwards_a_sample_to_its_kind() {
        // Through the enum and through update: the same estimates, windows
        // and bounds for every kind, with and without an edge time.
        for section in sections() {
            let mut by_count = section.build_alone(R, T, "").unwrap();
            let mut by_sample = section.build_alone(R, T, "").unwrap();
            for (k, c) in counts().into_iter().enumerate() {
                let edge_time = (k % 3 == 0).then_some(k as f64 * T - 0.3 * T);
                let a = by_count.update(c);
                let b = by_sample.update_sample(&Sample {
                    count: c,
                    edge_time,
                });
                assert_eq!(a.to_bits(), b.to_bits(), "{section:?} at {k}");
                assert_eq!(by_count.window(), by_sample.window());
            }
        }
    }
}
