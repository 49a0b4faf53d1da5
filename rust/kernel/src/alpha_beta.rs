//! The alpha-beta filter: the tracking loop (PLL) of ODrive and moteus and
//! the Kalman filter's steady-state form (docs/method.rst, "Peer estimators").

use crate::real::{positive_finite, Real};
use crate::Error;

/// A critically damped or steady-state Kalman second-order loop locking a
/// position estimate onto the counts, with constant gains.
///
/// At `k = 0`: `p = theta(0)`, `v = 0`. At `k >= 1`: `p- = p + T v`,
/// `e = theta(k) - p-`, `p = p- + g_p e`, `v = v + g_v e`, then, with a snap
/// threshold, `v = 0` when `|v| <` it. Positions are relative to the first
/// sample. `g_p = alpha`, `g_v = beta / T`. `O(1)` per sample: one
/// conversion, four multiplications, five additions and a comparison.
#[derive(Debug, Clone)]
pub struct AlphaBeta<F> {
    resolution: F,
    period: F,
    gain_p: F,
    gain_v: F,
    snap: Option<F>,
    origin: i64,
    started: bool,
    p: F,
    v: F,
    window: usize,
}

impl<F: Real> AlphaBeta<F> {
    fn build(resolution: F, period: F, gain_p: F, gain_v: F, snap: Option<F>) -> Self {
        AlphaBeta {
            resolution,
            period,
            gain_p,
            gain_v,
            snap,
            origin: 0,
            started: false,
            p: F::ZERO,
            v: F::ZERO,
            window: 0,
        }
    }

    /// Largest stable tracking-loop bandwidth \[Hz\] at `period`:
    /// `w T < 2 (sqrt 2 - 1)`, i.e. `f_bw < (sqrt 2 - 1) / (pi T)`.
    pub fn max_bandwidth_hz(period: F) -> F {
        (F::SQRT_2 - F::ONE) / (F::PI * period)
    }

    /// The tracking loop of ODrive and moteus: `w = 2 pi f_bw`, `kp = 2 w`,
    /// `ki = w^2`, so `g_p = T kp`, `g_v = T ki`; with `snap_to_zero`
    /// (ODrive), `v = 0` when `|v| < 0.5 T ki R`.
    ///
    /// `bandwidth_hz` in `(0, max_bandwidth_hz(period))`
    /// ([`Error::Bandwidth`] otherwise).
    pub fn tracking(
        resolution: F,
        period: F,
        bandwidth_hz: F,
        snap_to_zero: bool,
    ) -> Result<Self, Error> {
        check_common(resolution, period)?;
        if !(bandwidth_hz > F::ZERO && bandwidth_hz < Self::max_bandwidth_hz(period)) {
            return Err(Error::Bandwidth);
        }
        let w = F::TAU * bandwidth_hz;
        let (kp, ki) = (F::TWO * w, w * w);
        let snap = F::HALF * period * ki * resolution;
        Ok(Self::build(
            resolution,
            period,
            period * kp,
            period * ki,
            snap_to_zero.then_some(snap),
        ))
    }

    /// The Kalman filter's steady state: the gain `K = (alpha, beta / T)`.
    /// The discrete loop is stable for `0 < alpha < 2`, `0 < beta < 4 - 2 alpha`
    /// ([`Error::Alpha`], [`Error::Beta`] otherwise).
    pub fn steady_state(resolution: F, period: F, alpha: F, beta: F) -> Result<Self, Error> {
        check_common(resolution, period)?;
        if !(alpha > F::ZERO && alpha < F::TWO) {
            return Err(Error::Alpha);
        }
        if !(beta > F::ZERO && beta < F::TWO + F::TWO - F::TWO * alpha) {
            return Err(Error::Beta);
        }
        Ok(Self::build(resolution, period, alpha, beta / period, None))
    }

    /// Feed the count `c(k)`; returns the estimate `v(k)` [rad/s].
    #[inline]
    pub fn update(&mut self, count: i64) -> F {
        if !self.started {
            self.started = true;
            self.origin = count;
            self.p = F::ZERO;
            self.v = F::ZERO;
            self.window = 0;
            return self.v;
        }
        let theta = F::from_i128(count as i128 - self.origin as i128) * self.resolution;
        let predicted = self.p + self.period * self.v;
        let e = theta - predicted;
        self.p = predicted + self.gain_p * e;
        self.v += self.gain_v * e;
        if let Some(snap) = self.snap {
            if self.v.abs() < snap {
                self.v = F::ZERO;
            }
        }
        self.window = 1;
        self.v
    }

    /// The last estimate [rad/s].
    pub fn velocity(&self) -> F {
        self.v
    }

    /// The position estimate `p` \[rad\], relative to the first sample.
    pub fn position(&self) -> F {
        self.p
    }

    /// 1 after the first sample, 0 on it and before.
    pub fn window(&self) -> usize {
        self.window
    }

    /// The gains `(g_p, g_v)` of the position and velocity corrections.
    pub fn gains(&self) -> (F, F) {
        (self.gain_p, self.gain_v)
    }

    /// The snap-to-zero threshold [rad/s], if any.
    pub fn snap(&self) -> Option<F> {
        self.snap
    }

    pub fn resolution(&self) -> F {
        self.resolution
    }

    pub fn period(&self) -> F {
        self.period
    }

    /// Forget all history.
    pub fn reset(&mut self) {
        self.started = false;
        self.p = F::ZERO;
        self.v = F::ZERO;
        self.window = 0;
    }
}

fn check_common<F: Real>(resolution: F, period: F) -> Result<(), Error> {
    if !positive_finite(resolution) {
        return Err(Error::Resolution);
    }
    if !positive_finite(period) {
        return Err(Error::Period);
    }
    Ok(())
}
