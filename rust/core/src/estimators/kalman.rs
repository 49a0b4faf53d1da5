//! Kalman filtering of positions (Belanger 1992; docs/method.rst, "Peer estimators"):
//! constant velocity driven by white-noise acceleration.

use nalgebra::Matrix2;

use encoder_ctrl_kernel::AlphaBeta;

use super::backward::kernel_error;
use super::{check_common, VelocityEstimator};
use crate::error::{require_nonnegative, require_positive_finite, CoreError, CoreResult, Real};

/// Kalman filter of the positions `theta(k) = (c(k) - c(0)) R` with state
/// `x = (p, v)`, constant velocity and white-noise acceleration of density
/// `q` (docs/method.rst, "Peer estimators").
///
/// At `k = 0`: `x = (theta(0), 0)`, `P = diag(r, p0)`. At `k >= 1`:
/// `x- = (p + T v, v)`, `P- = F P F^T + q [[T^3/3, T^2/2], [T^2/2, T]]`,
/// `e = theta(k) - p-`, `S = P-_11 + r`, `K = (P-_11, P-_21) / S`,
/// `x = x- + K e`, `P_ij = P-_ij - K_i P-_1j`. The estimate is `v`.
///
/// No certified bound (`bound` is `inf`); `window` is 1 (0 on the first
/// sample). `O(1)` per sample.
#[derive(Debug, Clone)]
pub struct KalmanFilter {
    resolution: f64,
    period: f64,
    accel_noise: f64,
    meas_var: f64,
    init_vel_var: f64,
    /// `q T^3/3`, `q T^2/2`, `q T`.
    q11: f64,
    q12: f64,
    q22: f64,
    origin: i64,
    started: bool,
    p: f64,
    v: f64,
    cov: [[f64; 2]; 2],
    window: usize,
}

impl KalmanFilter {
    /// * `accel_noise` — `q` [rad^2/s^3], finite, > 0.
    /// * `meas_var` — `r` [rad^2], finite, > 0; `None` for `R^2/12` (quantisation).
    /// * `init_vel_var` — `p0` [rad^2/s^2], finite, >= 0; `None` for `(R/T)^2`.
    pub fn new(
        resolution: f64,
        period: f64,
        accel_noise: f64,
        meas_var: Option<f64>,
        init_vel_var: Option<f64>,
    ) -> CoreResult<Self> {
        const CTX: &str = "KalmanFilter";
        check_common(CTX, resolution, period)?;
        require_positive_finite(CTX, "accel_noise", accel_noise)?;
        let meas_var = match meas_var {
            Some(r) => require_positive_finite(CTX, "meas_var", r)?,
            None => resolution * resolution / 12.0,
        };
        let init_vel_var = match init_vel_var {
            Some(p0) => require_nonnegative(CTX, "init_vel_var", p0)?,
            None => (resolution / period) * (resolution / period),
        };
        let t = period;
        let filter = KalmanFilter {
            resolution,
            period,
            accel_noise,
            meas_var,
            init_vel_var,
            q11: accel_noise * t * t * t / 3.0,
            q12: accel_noise * t * t / 2.0,
            q22: accel_noise * t,
            origin: 0,
            started: false,
            p: 0.0,
            v: 0.0,
            cov: [[meas_var, 0.0], [0.0, init_vel_var]],
            window: 0,
        };
        // Variances beyond 1e150 would overflow the covariance update.
        let huge = |x: f64| x >= 1e150;
        if huge(filter.q11) || huge(filter.q22) {
            return Err(CoreError::invalid(
                CTX,
                "accel_noise",
                "small enough that q T^3/3 and q T stay below 1e150",
                Real(accel_noise),
            ));
        }
        if huge(meas_var) || huge(init_vel_var) {
            let (name, value) = if huge(meas_var) {
                ("meas_var", meas_var)
            } else {
                ("init_vel_var", init_vel_var)
            };
            return Err(CoreError::invalid(CTX, name, "below 1e150", Real(value)));
        }
        Ok(filter)
    }

    pub fn accel_noise(&self) -> f64 {
        self.accel_noise
    }

    /// Measurement variance `r` [rad^2] in use.
    pub fn meas_var(&self) -> f64 {
        self.meas_var
    }

    /// Initial velocity variance `p0` [rad^2/s^2] in use.
    pub fn init_vel_var(&self) -> f64 {
        self.init_vel_var
    }

    /// The present covariance `P` (after the last update).
    pub fn covariance(&self) -> [[f64; 2]; 2] {
        self.cov
    }

    /// The gains `(alpha, beta)` of the equivalent alpha-beta filter: the
    /// steady-state Kalman gain is `K = (alpha, beta / T)`.
    ///
    /// From the stabilising solution `M` of the filter's discrete algebraic
    /// Riccati equation for the prior covariance,
    /// `M = F (M - M H^T (H M H^T + r)^-1 H M) F^T + Q`, by the doubling
    /// algorithm (quadratic convergence), `K = M H^T / (M_11 + r)`.
    pub fn steady_state_gains(&self) -> (f64, f64) {
        let m = self.steady_state_prior();
        let s = m[(0, 0)] + self.meas_var;
        (m[(0, 0)] / s, m[(1, 0)] / s * self.period)
    }

    /// The filter's steady-state form, the kernel's alpha-beta filter with
    /// the gains of [`KalmanFilter::steady_state_gains`]: the constant-gain
    /// loop a drive runs in place of the time-varying filter. Its estimates
    /// approach this filter's as the filter's gain converges.
    pub fn steady_state(&self) -> CoreResult<AlphaBeta<f64>> {
        let (alpha, beta) = self.steady_state_gains();
        AlphaBeta::steady_state(self.resolution, self.period, alpha, beta)
            .map_err(|e| kernel_error("KalmanFilter.steady_state", e))
    }

    /// Stabilising solution of `X = A^T X (I + G X)^-1 A + Q` with
    /// `A = F^T`, `G = H^T H / r` (the prior covariance), by the
    /// structure-preserving doubling algorithm.
    fn steady_state_prior(&self) -> Matrix2<f64> {
        let t = self.period;
        let mut a = Matrix2::new(1.0, 0.0, t, 1.0); // F^T
        let mut g = Matrix2::new(1.0 / self.meas_var, 0.0, 0.0, 0.0);
        let mut h = Matrix2::new(self.q11, self.q12, self.q12, self.q22);
        let eye = Matrix2::identity();
        for _ in 0..200 {
            let Some(w) = (eye + g * h).try_inverse() else {
                break;
            };
            let aw = a * w;
            let h_next = h + a.transpose() * h * w * a;
            let g_next = g + aw * g * a.transpose();
            let a_next = aw * a;
            let change = (h_next - h).abs().max() / h_next.abs().max();
            h = (h_next + h_next.transpose()) * 0.5;
            g = (g_next + g_next.transpose()) * 0.5;
            a = a_next;
            if change <= 1e-16 {
                break;
            }
        }
        h
    }
}

impl VelocityEstimator for KalmanFilter {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        if !self.started {
            self.started = true;
            self.origin = count;
            self.p = 0.0;
            self.v = 0.0;
            self.cov = [[self.meas_var, 0.0], [0.0, self.init_vel_var]];
            self.window = 0;
            return self.v;
        }
        let t = self.period;
        let theta = (count as i128 - self.origin as i128) as f64 * self.resolution;
        // Predict.
        let xp = self.p + t * self.v;
        let vp = self.v;
        let c = self.cov;
        let fp = [
            [c[0][0] + t * c[1][0], c[0][1] + t * c[1][1]],
            [c[1][0], c[1][1]],
        ];
        let pm = [
            [fp[0][0] + t * fp[0][1] + self.q11, fp[0][1] + self.q12],
            [fp[1][0] + t * fp[1][1] + self.q12, fp[1][1] + self.q22],
        ];
        // Update.
        let e = theta - xp;
        let s = pm[0][0] + self.meas_var;
        let k = [pm[0][0] / s, pm[1][0] / s];
        self.p = xp + k[0] * e;
        self.v = vp + k[1] * e;
        self.cov = [
            [pm[0][0] - k[0] * pm[0][0], pm[0][1] - k[0] * pm[0][1]],
            [pm[1][0] - k[1] * pm[0][0], pm[1][1] - k[1] * pm[0][1]],
        ];
        self.window = 1;
        self.v
    }
    fn velocity(&self) -> f64 {
        self.v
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
        self.started = false;
        self.p = 0.0;
        self.v = 0.0;
        self.cov = [[self.meas_var, 0.0], [0.0, self.init_vel_var]];
        self.window = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimators::tests::{random_counts, Rng, R, T};

    #[test]
    fn first_sample_and_origin() {
        let mut f = KalmanFilter::new(R, T, 1.0, None, None).unwrap();
        assert_eq!(f.update(1 << 50), 0.0);
        assert_eq!((f.window(), f.bound()), (0, f64::INFINITY));
        assert_eq!(
            f.covariance(),
            [[R * R / 12.0, 0.0], [0.0, (R / T) * (R / T)]]
        );
        // Counts relative to the first: a huge offset changes nothing.
        let mut g = KalmanFilter::new(R, T, 1.0, None, None).unwrap();
        g.update(0);
        for c in 1..50i64 {
            let a = f.update((1 << 50) + 3 * c);
            let b = g.update(3 * c);
            assert_eq!(a, b);
            assert_eq!(f.window(), 1);
        }
        f.reset();
        assert_eq!(f.update(7), 0.0);
    }

    #[test]
    fn gain_converges_to_the_steady_state() {
        for (q, r) in [
            (1e-3, None),
            (10.0, Some(1e-8)),
            (1e3, None),
            (1e-9, Some(1e-7)),
        ] {
            let mut f = KalmanFilter::new(R, T, q, r, None).unwrap();
            let (alpha, beta) = f.steady_state_gains();
            assert!(
                alpha > 0.0 && alpha < 1.0 && beta > 0.0 && beta < 2.0,
                "{alpha} {beta}"
            );
            let mut rng = Rng(5);
            let counts = random_counts(&mut rng, 200_000, 0);
            let (mut k1, mut k2) = (0.0, 0.0);
            for &c in &counts {
                f.update(c);
                let p = f.covariance();
                // The gain of the next update: K = P-_1 / (P-_11 + r), with
                // the prior P- = F P F^T + Q; both gains agree with the
                // Riccati solution to 1e-12 (measured: 0 to 1.7e-14).
                let pm11 = p[0][0] + 2.0 * T * p[0][1] + T * T * p[1][1] + q * T * T * T / 3.0;
                let pm21 = p[1][0] + T * p[1][1] + q * T * T / 2.0;
                k1 = pm11 / (pm11 + f.meas_var());
                k2 = pm21 / (pm11 + f.meas_var());
            }
            assert!(
                (k1 - alpha).abs() <= 1e-12 * alpha,
                "q {q}: {k1} vs {alpha}"
            );
            assert!(
                (k2 * T - beta).abs() <= 1e-12 * beta,
                "q {q}: {} vs {beta}",
                k2 * T
            );
        }
    }

    #[test]
    fn the_kernel_alpha_beta_form_is_the_steady_state() {
        // Fed the same counts, the kernel's constant-gain loop and the
        // time-varying filter give estimates that meet as the filter's
        // gain converges: at the start they differ, after the transient
        // they agree to rounding.
        for (q, r) in [(1e-3, None), (10.0, Some(1e-8)), (1e3, None)] {
            let mut f = KalmanFilter::new(R, T, q, r, None).unwrap();
            let mut ab = f.steady_state().unwrap();
            let (alpha, beta) = f.steady_state_gains();
            assert_eq!(ab.gains(), (alpha, beta / T));
            assert_eq!((ab.resolution(), ab.period(), ab.snap()), (R, T, None));
            let mut rng = Rng(11);
            // A ramp of 2 counts a sample, then the random walk from there.
            let ramp = (0..100).map(|k| 2 * k);
            let counts: Vec<i64> = ramp.chain(random_counts(&mut rng, 200_000, 200)).collect();
            let (mut early, mut late) = (0.0f64, 0.0f64);
            for (k, &c) in counts.iter().enumerate() {
                let (a, b) = (f.update(c), ab.update(c));
                assert_eq!(f.window(), ab.window());
                let scale = a.abs().max(R / T);
                let d = (a - b).abs() / scale;
                if (1..50).contains(&k) {
                    early = early.max(d);
                } else if k >= 100_000 {
                    late = late.max(d);
                }
            }
            assert!(early > 1e-6, "q {q}: {early:e}");
            assert!(late <= 1e-9, "q {q}: {late:e}");
        }
    }

    #[test]
    fn parts_and_their_defaults() {
        let f = KalmanFilter::new(R, T, 3.0, Some(2e-7), Some(0.5)).unwrap();
        assert_eq!(
            (f.accel_noise(), f.meas_var(), f.init_vel_var()),
            (3.0, 2e-7, 0.5)
        );
        // r = R^2 / 12 (quantisation), p0 = (R/T)^2 by default.
        let d = KalmanFilter::new(R, T, 3.0, None, None).unwrap();
        assert_eq!(d.meas_var(), R * R / 12.0);
        assert_eq!(d.init_vel_var(), (R / T) * (R / T));
        assert_eq!(
            d.covariance(),
            [[R * R / 12.0, 0.0], [0.0, (R / T) * (R / T)]]
        );
    }

    #[test]
    fn ramps_are_followed_without_lag() {
        let mut f = KalmanFilter::new(R, T, 1e-2, None, None).unwrap();
        let mut v = 0.0;
        for k in 0..20_000i64 {
            v = f.update(4 * k);
        }
        assert!((v - 4.0 * R / T).abs() < 1e-9 * v, "{v}");
    }

    #[test]
    fn bad_parameters() {
        assert!(KalmanFilter::new(R, T, 0.0, None, None).is_err());
        assert!(KalmanFilter::new(R, T, f64::NAN, None, None).is_err());
        assert!(KalmanFilter::new(R, T, 1.0, Some(0.0), None).is_err());
        assert!(KalmanFilter::new(R, T, 1.0, None, Some(-1.0)).is_err());
        assert!(KalmanFilter::new(R, T, 1.0, None, Some(0.0)).is_ok());
        assert!(KalmanFilter::new(R, T, 1e300, None, None).is_err());
        assert_eq!(
            KalmanFilter::new(R, T, -2.0, None, None)
                .unwrap_err()
                .to_string(),
            "KalmanFilter: accel_noise must be a finite number > 0, got -2.0"
        );
    }
}
