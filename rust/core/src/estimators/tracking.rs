//! The tracking loop (PLL) of ODrive and moteus firmware (docs/method.rst, "Peer
//! estimators").

use encoder_ctrl_kernel::AlphaBeta;

use super::backward::kernel_error;
use super::{check_common, VelocityEstimator};
use crate::error::{require_in_open, require_positive_finite, CoreResult};

/// The tracking loop of ODrive and moteus: a critically damped
/// second-order loop locking a position estimate onto the counts
/// (docs/method.rst, "Peer estimators").
///
/// `w = 2 pi f_bw`, `kp = 2 w`, `ki = w^2`. At `k = 0`: `p = theta(0)`,
/// `v = 0`. At `k >= 1`: `p- = p + T v`, `e = theta(k) - p-`,
/// `p = p- + T kp e`, `v = v + T ki e`; with `snap_to_zero` (ODrive),
/// `v = 0` when `|v| < 0.5 T ki R`. Positions are relative to the first
/// sample. The discrete loop is stable only for `w T < 2 (sqrt 2 - 1)`,
/// so `bandwidth_hz` must be below [`TrackingLoop::max_bandwidth_hz`].
///
/// It is the alpha-beta filter with `alpha = 2 w T`, `beta = (w T)^2`: the
/// kernel's [`AlphaBeta::tracking`] in `f64`, which this wraps.
/// No certified bound (`bound` is `inf`); `window` is 1 (0 on the first
/// sample). `O(1)` per sample.
#[derive(Debug, Clone)]
pub struct TrackingLoop {
    bandwidth_hz: f64,
    snap_to_zero: bool,
    kp: f64,
    ki: f64,
    /// `T kp`, `T ki` and the snap threshold `0.5 T ki R`, as the kernel has them.
    t_kp: f64,
    t_ki: f64,
    snap: f64,
    kernel: AlphaBeta<f64>,
}

impl TrackingLoop {
    /// Largest stable bandwidth \[Hz\] at `period`: `w T < 2 (sqrt 2 - 1)`,
    /// i.e. `f_bw < (sqrt 2 - 1) / (pi T)` (131.85 Hz at 1 kHz).
    pub fn max_bandwidth_hz(period: f64) -> f64 {
        AlphaBeta::max_bandwidth_hz(period)
    }

    /// [`TrackingLoop::max_bandwidth_hz`] of a checked `period` (finite, > 0).
    pub fn checked_max_bandwidth_hz(period: f64) -> CoreResult<f64> {
        require_positive_finite("TrackingLoop", "period", period)?;
        Ok(Self::max_bandwidth_hz(period))
    }

    /// * `bandwidth_hz` — `f_bw` \[Hz\] in `(0, max_bandwidth_hz(period))`.
    /// * `snap_to_zero` — ODrive's snap of small velocities to 0.
    pub fn new(
        resolution: f64,
        period: f64,
        bandwidth_hz: f64,
        snap_to_zero: bool,
    ) -> CoreResult<Self> {
        const CTX: &str = "TrackingLoop";
        check_common(CTX, resolution, period)?;
        let limit = Self::max_bandwidth_hz(period);
        require_in_open(CTX, "bandwidth_hz", bandwidth_hz, 0.0, limit)?;
        let w = std::f64::consts::TAU * bandwidth_hz;
        let (kp, ki) = (2.0 * w, w * w);
        let kernel = AlphaBeta::tracking(resolution, period, bandwidth_hz, snap_to_zero)
            .map_err(|e| kernel_error(CTX, e))?;
        let (t_kp, t_ki) = kernel.gains();
        Ok(TrackingLoop {
            bandwidth_hz,
            snap_to_zero,
            kp,
            ki,
            t_kp,
            t_ki,
            snap: 0.5 * period * ki * resolution,
            kernel,
        })
    }

    pub fn bandwidth_hz(&self) -> f64 {
        self.bandwidth_hz
    }

    pub fn snap_to_zero(&self) -> bool {
        self.snap_to_zero
    }

    /// Proportional gain `kp = 2 w` [1/s].
    pub fn kp(&self) -> f64 {
        self.kp
    }

    /// Integral gain `ki = w^2` [1/s^2].
    pub fn ki(&self) -> f64 {
        self.ki
    }

    /// The position estimate `p` \[rad\], relative to the first sample.
    pub fn position(&self) -> f64 {
        self.kernel.position()
    }

    /// The corrections' gains `(T kp, T ki)`.
    pub fn gains(&self) -> (f64, f64) {
        (self.t_kp, self.t_ki)
    }

    /// The snap-to-zero threshold `0.5 T ki R` [rad/s] (applied only with
    /// `snap_to_zero`).
    pub fn snap_threshold(&self) -> f64 {
        self.snap
    }

    /// The kernel loop this wraps.
    pub fn kernel(&self) -> &AlphaBeta<f64> {
        &self.kernel
    }
}

impl VelocityEstimator for TrackingLoop {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        self.kernel.update(count)
    }
    fn velocity(&self) -> f64 {
        self.kernel.velocity()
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
    fn bound(&self) -> f64 {
        f64::INFINITY
    }
    fn reset(&mut self) {
        self.kernel.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimators::tests::{R, T};

    #[test]
    fn spec_recursion_by_hand() {
        let mut l = TrackingLoop::new(R, T, 5.0, false).unwrap();
        let w = std::f64::consts::TAU * 5.0;
        assert_eq!((l.kp(), l.ki()), (2.0 * w, w * w));
        assert_eq!(l.update(100), 0.0);
        assert_eq!(l.window(), 0);
        let e = 2.0 * R;
        let v1 = l.update(102);
        assert_eq!(v1, T * (w * w) * e);
        assert_eq!(l.position(), T * (2.0 * w) * e);
        assert_eq!(l.bound(), f64::INFINITY);
        l.reset();
        assert_eq!((l.update(5), l.window()), (0.0, 0));
    }

    #[test]
    fn snap_to_zero_holds_a_standstill_at_zero() {
        let mut l = TrackingLoop::new(R, T, 10.0, true).unwrap();
        let mut plain = TrackingLoop::new(R, T, 10.0, false).unwrap();
        let counts: Vec<i64> = (0..3000).map(|k| if k < 100 { k } else { 100 }).collect();
        for &c in &counts {
            l.update(c);
            plain.update(c);
        }
        assert_eq!(l.velocity(), 0.0);
        assert!(plain.velocity() != 0.0);
        assert!(plain.velocity().abs() < 1e-6);
    }

    #[test]
    fn snap_is_strict_at_the_threshold() {
        // ODrive snaps |v| < 0.5 T ki R to 0, strictly. Dyadic parameters make
        // every operation exact: T = 1/16 s, w = 8 rad/s (T kp = 1, T ki = 4),
        // R = 2^-10 rad, so the threshold is 2 R rad/s. Counts 0, 2, 1 give
        // v = 8 R, then 8 R + 4 (R - 2.5 R) = 2 R: exactly at the threshold,
        // which is kept; one sample later at 1 count v = 2 R + 4 (R - 1.125 R)
        // = 1.5 R, below it, which snaps.
        let (r, t) = (2f64.powi(-10), 0.0625);
        let f = 8.0 / std::f64::consts::TAU;
        assert_eq!(std::f64::consts::TAU * f, 8.0);
        let mut l = TrackingLoop::new(r, t, f, true).unwrap();
        assert_eq!((l.t_kp, l.t_ki, l.snap), (1.0, 4.0, 2.0 * r));
        assert_eq!(l.update(0), 0.0);
        assert_eq!(l.update(2), 8.0 * r);
        assert_eq!(l.update(1), 2.0 * r);
        assert_eq!(l.update(1), 0.0);
    }

    #[test]
    fn ramps_settle_to_the_exact_speed() {
        let mut l = TrackingLoop::new(R, T, 10.0, false).unwrap();
        let mut v = 0.0;
        for k in 0..5000i64 {
            v = l.update(-3 * k);
        }
        assert!((v + 3.0 * R / T).abs() < 1e-9 * v.abs(), "{v}");
    }

    #[test]
    fn unstable_bandwidth_is_refused_with_the_limit() {
        let limit = TrackingLoop::max_bandwidth_hz(T);
        assert!((2.0 * std::f64::consts::PI * limit * T - 2.0 * (2f64.sqrt() - 1.0)).abs() < 1e-15);
        assert!(TrackingLoop::new(R, T, 0.999 * limit, false).is_ok());
        let e = TrackingLoop::new(R, T, limit, false)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("TrackingLoop: bandwidth_hz must be in (0, 13.18"),
            "{e}"
        );
        assert!(TrackingLoop::new(R, T, 0.0, false).is_err());
        assert!(TrackingLoop::new(R, T, f64::NAN, false).is_err());
        // Just below the limit the loop still converges; above it, it diverges.
        for (f, stable) in [(0.99 * limit, true), (1.01 * limit, false)] {
            let w = std::f64::consts::TAU * f;
            let (a, b) = (2.0 * w * T, (w * T) * (w * T));
            // Characteristic polynomial z^2 + (a + b - 2) z + (1 - a).
            let (c1, c0) = (a + b - 2.0, 1.0 - a);
            let disc: f64 = c1 * c1 - 4.0 * c0;
            let radius = if disc < 0.0 {
                c0.sqrt()
            } else {
                ((-c1).abs() + disc.sqrt()) / 2.0
            };
            assert_eq!(radius < 1.0, stable, "{f}: {radius}");
        }
    }
}
