//! The joint under LuGre friction: an error-controlled, linearly implicit
//! (Rosenbrock) integration of the motion and the bristle deflection
//! together (docs/method.rst, "Dynamic friction").
//!
//! # The equations
//!
//! With `g(v) = Fc + Fs exp(-Ft v^2)` and the sign `s = sgn(v)` frozen over a
//! step (so `|v| = s v` and the right-hand side is smooth):
//!
//! ```text
//! dq/dt = v
//! dz/dt = v - sigma0 s v z / g(v)
//! F     = sigma0 z + sigma1 dz/dt + B v + w sin(2 pi q / L + phi)
//! Jm dv/dt = tau - F - tau_s            (tau_s = 0 for a rigid joint)
//! ```
//!
//! and, with a flexible mode, the link `Jl dvl/dt = tau_s`,
//! `tau_s = K (q - ql) + D (v - vl)`. The state is `(q, v, z)` (rigid) or
//! `(q, v, ql, vl, z)` (flexible).
//!
//! # Why a Rosenbrock method
//!
//! For a fixed `v` the deflection relaxes to `sgn(v) g(v) / sigma0` at the
//! rate `sigma0 |v| / g(v)`: 1e5 1/s at `sigma0 = 1e5` in fast sliding, a
//! 10 us time constant against a 1 ms period, and the term `sigma1 dz/dt`
//! feeds that fast mode straight into the acceleration. An explicit method
//! is stable there only on steps of a few microseconds; in presliding the
//! same equations are a lightly damped oscillator (`sqrt(sigma0 / M)`,
//! 363 rad/s at the preset) that must be followed to 1e-3 of a count. A
//! linearly implicit method with the exact Jacobian is stable at any step
//! on the fast mode (L-stable: the transient is damped, not rung) and of
//! high order on the slow motion.
//!
//! The method is RODAS4 (Hairer & Wanner, *Solving Ordinary Differential
//! Equations II*, 2nd ed., Springer 1996, section VI.4; the coefficients of
//! their code `rodas`): six stages, order 4, stiffly accurate, with an
//! embedded order-3 solution whose difference is the error estimate. One LU
//! factorisation of `I/(gamma h) - J` serves the six stages. The step length
//! is controlled so that every component's local error stays below the
//! plant's `tolerance` (positions and `z` in rad; velocities in rad/s
//! scaled by the period, `tolerance / dt`): the usual controller
//! `h_new = h min(5, max(0.2, 0.9 err^(-1/4)))`, the step carried from one
//! period to the next.
//!
//! # Reversals
//!
//! `|v|` has a kink at `v = 0`. A step that ends with the velocity of the
//! other sign is not accepted as it is: the instant of the sign change is
//! located by the Illinois regula falsi on the step length (each trial one
//! RODAS4 step of that length from the start of the step), to `1e-12` of
//! the velocity change or of the step, the state is put there with `v = 0`
//! exactly, and the integration continues with the sign of the acceleration
//! at rest (`tau - sigma0 z - w sin(...) - tau_s`). So no step integrates
//! across the kink.

#![allow(clippy::needless_range_loop)] // index loops over the small state vectors

use super::events::{locate, EVENT_TIME_RTOL, EVENT_VELOCITY_RTOL};
use super::rigid::{exp_series, EXP_SERIES_MAX};
use super::{Plant, State};
use crate::error::{CoreError, CoreResult};
use crate::friction::sgn;

// RODAS4 (Hairer & Wanner 1996), autonomous form.
const GAMMA: f64 = 0.25;
const A21: f64 = 1.544;
const A31: f64 = 0.946_678_528_081_582_6;
const A32: f64 = 0.255_701_169_898_328_4;
const A41: f64 = 3.314_825_187_068_521;
const A42: f64 = 2.896_124_015_972_201;
const A43: f64 = 0.998_641_913_997_781_7;
const A51: f64 = 1.221_224_509_226_641;
const A52: f64 = 6.019_134_481_288_629;
const A53: f64 = 12.537_083_329_320_87;
const A54: f64 = -0.687_886_036_105_895;
const C21: f64 = -5.6688;
const C31: f64 = -2.430_093_356_833_875;
const C32: f64 = -0.206_359_915_709_191_5;
const C41: f64 = -0.107_352_905_815_137_5;
const C42: f64 = -9.594_562_251_023_355;
const C43: f64 = -20.470_286_148_096_16;
const C51: f64 = 7.496_443_313_967_647;
const C52: f64 = -10.246_804_314_643_52;
const C53: f64 = -33.999_903_528_199_05;
const C54: f64 = 11.708_908_932_061_6;
const C61: f64 = 8.083_246_795_921_522;
const C62: f64 = -7.981_132_988_064_893;
const C63: f64 = -31.521_594_328_743_71;
const C64: f64 = 16.319_305_431_231_36;
const C65: f64 = -6.058_818_238_834_054;

/// Steps (accepted, rejected and event trials) allowed in one period
/// before the step is refused as not integrable at this tolerance.
const MAX_STEPS_PER_PERIOD: u32 = 100_000;

/// The coefficients of the LuGre joint, read by the integrator.
#[derive(Debug, Clone, Copy)]
pub(super) struct Bristles {
    /// `sigma0` [N m/rad].
    pub(super) stiffness: f64,
    /// `sigma1` [N m s/rad] (resolved).
    pub(super) damping: f64,
}

impl Plant {
    /// The state after holding `tau` over `dt` under LuGre friction.
    pub(super) fn advance_lugre(&self, tau: f64, dt: f64) -> CoreResult<State> {
        if self.flex.is_some() {
            self.advance_lugre_n::<5>(tau, dt)
        } else {
            self.advance_lugre_n::<3>(tau, dt)
        }
    }

    fn advance_lugre_n<const N: usize>(&self, tau: f64, dt: f64) -> CoreResult<State> {
        let y = self.state.y;
        let mut x = [0.0; N];
        x[0] = y[0];
        x[1] = y[1];
        if N == 5 {
            x[2] = y[2];
            x[3] = y[3];
        }
        x[N - 1] = self.state.z;
        let tol = self.tolerance;
        let mut scale = [1.0 / tol; N];
        scale[1] = dt / tol;
        if N == 5 {
            scale[3] = dt / tol;
        }
        let mut t = 0.0;
        let mut h = if self.state.h > 0.0 { self.state.h } else { dt };
        let mut proposal = h;
        let mut steps = 0u32;
        while t < dt {
            steps += 1;
            if steps > MAX_STEPS_PER_PERIOD {
                return Err(too_many_steps(tol));
            }
            let remaining = dt - t;
            let last = h >= remaining;
            let hs = if last { remaining } else { h };
            let s = self.direction(&x, tau);
            let (x1, err) = self.rodas(&x, s, tau, hs);
            let e = error_norm(&err, &scale);
            if e.is_nan() || e > 1.0 {
                // Rejected (or not finite): shorter, and again.
                let factor = if e.is_finite() {
                    (0.9 / e.sqrt().sqrt()).max(0.2)
                } else {
                    0.1
                };
                h = hs * factor;
                if h <= dt * 1e-15 {
                    return Err(too_many_steps(tol));
                }
                continue;
            }
            if s * x1[1] < 0.0 {
                if x[1] == 0.0 {
                    // Out and back within one step from rest: shorter.
                    h = 0.25 * hs;
                    continue;
                }
                // A reversal inside the step: put the joint there, at v = 0.
                let (tc, mut xc) = locate(
                    |theta: f64| {
                        let (xt, _) = self.rodas(&x, s, tau, theta);
                        (s * xt[1], xt)
                    },
                    false,
                    0.0,
                    s * x[1],
                    hs,
                    s * x1[1],
                    x1,
                    EVENT_TIME_RTOL * hs,
                    EVENT_VELOCITY_RTOL * (x[1] - x1[1]).abs(),
                );
                xc[1] = 0.0;
                x = xc;
                t = if last && tc >= hs { dt } else { t + tc };
                continue;
            }
            x = x1;
            let grow = (0.9 / e.max(1e-30).sqrt().sqrt()).min(5.0);
            if last {
                t = dt;
                // Keep the unclipped proposal for the next period.
                proposal = if hs < h { h } else { hs * grow };
            } else {
                t += hs;
                h = hs * grow;
                proposal = h;
            }
        }
        let (q, v, z) = (x[0], x[1], x[N - 1]);
        let link = if N == 5 { (x[2], x[3]) } else { (q, v) };
        Ok(State {
            y: [q, v, link.0, link.1],
            stuck: false,
            friction: self.lugre_friction(q, v, z),
            rest: f64::NAN,
            anchor: None,
            origin: None,
            z,
            h: proposal.min(dt),
        })
    }

    /// [`Plant::set_state_with`] under LuGre friction, `bound` the bound on
    /// `|z|`.
    pub(super) fn set_lugre_state(
        &mut self,
        position: f64,
        velocity: f64,
        bristle_deflection: f64,
        bound: f64,
    ) -> CoreResult<()> {
        if bristle_deflection.abs() > bound {
            return Err(CoreError::invalid(
                "Plant",
                "bristle_deflection",
                format!(
                    "within (coulomb + static) / bristle_stiffness = {bound:e} rad in magnitude"
                ),
                crate::error::Real(bristle_deflection),
            ));
        }
        self.state = State {
            y: [position, velocity, position, velocity],
            stuck: false,
            friction: self.lugre_friction(position, velocity, bristle_deflection),
            rest: f64::NAN,
            anchor: None,
            origin: None,
            z: bristle_deflection,
            h: 0.0,
        };
        Ok(())
    }

    /// The direction of motion over the next step: the velocity's sign, or
    /// at rest that of the net torque (`dz/dt = 0` there, so
    /// `F = sigma0 z + w sin(...)`); 1 at an equilibrium.
    fn direction<const N: usize>(&self, x: &[f64; N], tau: f64) -> f64 {
        if x[1] != 0.0 {
            return sgn(x[1]);
        }
        let spring = if N == 5 {
            self.model.stiffness * (x[0] - x[2]) + self.model.damping * (x[1] - x[3])
        } else {
            0.0
        };
        let net = tau - self.bristles.stiffness * x[N - 1] - self.ripple.value(x[0]) - spring;
        if net < 0.0 {
            -1.0
        } else {
            1.0
        }
    }

    /// The friction torque `sigma0 z + sigma1 dz/dt + B v + w sin(...)` at
    /// `(q, v, z)`.
    pub(super) fn lugre_friction(&self, q: f64, v: f64, z: f64) -> f64 {
        let m = &self.model;
        let b = &self.bristles;
        let g = m.coulomb + m.static_friction * (-m.stribeck * v * v).exp();
        let zdot = v - b.stiffness * v.abs() * z / g;
        b.stiffness * z + b.damping * zdot + m.viscous * v + self.ripple.value(q)
    }

    /// `exp(-Ft v^2)` by libm (0 without static friction).
    #[inline(always)]
    fn stribeck_exp(&self, v: f64) -> f64 {
        let m = &self.model;
        if m.static_friction == 0.0 {
            0.0
        } else {
            (-m.stribeck * v * v).exp()
        }
    }

    /// `exp(-Ft v^2)` at `v` from its value `e0` at `v0`: `e0` times a short
    /// series in `-Ft (v - v0)(v + v0)` where that is exact to rounding
    /// (the velocity changes little over a step), else libm.
    #[inline(always)]
    fn stribeck_exp_near(&self, v0: f64, e0: f64, v: f64) -> f64 {
        let m = &self.model;
        if m.static_friction == 0.0 {
            return 0.0;
        }
        let dx = -m.stribeck * (v - v0) * (v + v0);
        if dx.abs() <= EXP_SERIES_MAX {
            e0 * exp_series(dx)
        } else {
            (-m.stribeck * v * v).exp()
        }
    }

    /// The right-hand side with sign `s` (`e = exp(-Ft v^2)` at `x`), and
    /// optionally its Jacobian.
    #[inline(always)]
    fn rhs<const N: usize>(
        &self,
        x: &[f64; N],
        s: f64,
        tau: f64,
        e: f64,
        jac: Option<&mut [[f64; N]; N]>,
    ) -> [f64; N] {
        let m = &self.model;
        let (s0, s1) = (self.bristles.stiffness, self.bristles.damping);
        let (q, v, z) = (x[0], x[1], x[N - 1]);
        let g = m.coulomb + m.static_friction * e;
        let inv_g = 1.0 / g;
        let c = s0 * s * v * inv_g;
        let zdot = v - c * z;
        let angle = m.wavenumber * q + m.ripple_phase;
        let (sin, cos) = if m.ripple_amplitude == 0.0 {
            (0.0, 0.0)
        } else {
            angle.sin_cos()
        };
        let friction = s0 * z + s1 * zdot + m.viscous * v + m.ripple_amplitude * sin;
        let spring = if N == 5 {
            m.stiffness * (x[0] - x[2]) + m.damping * (x[1] - x[3])
        } else {
            0.0
        };
        let mut f = [0.0; N];
        f[0] = v;
        f[1] = (tau - friction - spring) * m.inv_motor;
        if N == 5 {
            f[2] = x[3];
            f[3] = spring * m.inv_link;
        }
        f[N - 1] = zdot;
        if let Some(j) = jac {
            // g'(v) = -2 Ft v Fs exp(-Ft v^2); c'(v) = sigma0 s (g - v g') / g^2.
            let dg = -2.0 * m.stribeck * v * m.static_friction * e;
            let dc = s0 * s * (g - v * dg) * inv_g * inv_g;
            let dzdot_dv = 1.0 - dc * z;
            let dzdot_dz = -c;
            let df_dq = m.ripple_amplitude * m.wavenumber * cos;
            let df_dv = s1 * dzdot_dv + m.viscous;
            let df_dz = s0 + s1 * dzdot_dz;
            *j = [[0.0; N]; N];
            j[0][1] = 1.0;
            j[1][0] = -df_dq * m.inv_motor;
            j[1][1] = -df_dv * m.inv_motor;
            j[1][N - 1] = -df_dz * m.inv_motor;
            if N == 5 {
                let (k, d) = (m.stiffness, m.damping);
                j[1][0] -= k * m.inv_motor;
                j[1][1] -= d * m.inv_motor;
                j[1][2] = k * m.inv_motor;
                j[1][3] = d * m.inv_motor;
                j[2][3] = 1.0;
                j[3][0] = k * m.inv_link;
                j[3][1] = d * m.inv_link;
                j[3][2] = -k * m.inv_link;
                j[3][3] = -d * m.inv_link;
            }
            j[N - 1][1] = dzdot_dv;
            j[N - 1][N - 1] = dzdot_dz;
        }
        f
    }

    /// One RODAS4 step of length `h` from `x` with sign `s`: the end state
    /// and the error estimate (the difference to the embedded solution).
    #[inline(always)]
    fn rodas<const N: usize>(
        &self,
        x: &[f64; N],
        s: f64,
        tau: f64,
        h: f64,
    ) -> ([f64; N], [f64; N]) {
        let mut jac = [[0.0; N]; N];
        let e0 = self.stribeck_exp(x[1]);
        let f0 = self.rhs(x, s, tau, e0, Some(&mut jac));
        let lu = Lu::new(&jac, 1.0 / (h * GAMMA));
        let ih = 1.0 / h;
        let stage = |y: &[f64; N], c: [f64; 5], k: [&[f64; N]; 5], n: usize| {
            let e = self.stribeck_exp_near(x[1], e0, y[1]);
            let mut r = self.rhs(y, s, tau, e, None);
            for i in 0..N {
                let mut acc = 0.0;
                for j in 0..n {
                    acc += c[j] * k[j][i];
                }
                r[i] += acc * ih;
            }
            lu.solve(r)
        };
        let point = |a: [f64; 4], k: [&[f64; N]; 4], n: usize| {
            let mut y = *x;
            for i in 0..N {
                let mut acc = 0.0;
                for j in 0..n {
                    acc += a[j] * k[j][i];
                }
                y[i] += acc;
            }
            y
        };
        let z = [0.0; N];
        let k1 = lu.solve(f0);
        let y2 = point([A21, 0.0, 0.0, 0.0], [&k1, &z, &z, &z], 1);
        let k2 = stage(&y2, [C21, 0.0, 0.0, 0.0, 0.0], [&k1, &z, &z, &z, &z], 1);
        let y3 = point([A31, A32, 0.0, 0.0], [&k1, &k2, &z, &z], 2);
        let k3 = stage(&y3, [C31, C32, 0.0, 0.0, 0.0], [&k1, &k2, &z, &z, &z], 2);
        let y4 = point([A41, A42, A43, 0.0], [&k1, &k2, &k3, &z], 3);
        let k4 = stage(&y4, [C41, C42, C43, 0.0, 0.0], [&k1, &k2, &k3, &z, &z], 3);
        let mut y5 = point([A51, A52, A53, A54], [&k1, &k2, &k3, &k4], 4);
        let k5 = stage(&y5, [C51, C52, C53, C54, 0.0], [&k1, &k2, &k3, &k4, &z], 4);
        for i in 0..N {
            y5[i] += k5[i];
        }
        let k6 = stage(&y5, [C61, C62, C63, C64, C65], [&k1, &k2, &k3, &k4, &k5], 5);
        let mut x1 = y5;
        for i in 0..N {
            x1[i] += k6[i];
        }
        (x1, k6)
    }
}

/// `max_i |err_i| scale_i` (NaN if any is).
fn error_norm<const N: usize>(err: &[f64; N], scale: &[f64; N]) -> f64 {
    let mut e = 0.0f64;
    for i in 0..N {
        let v = (err[i] * scale[i]).abs();
        if v.is_nan() {
            return f64::NAN;
        }
        e = e.max(v);
    }
    e
}

fn too_many_steps(tol: f64) -> CoreError {
    CoreError::Numerical {
        context: "Plant.step",
        message: format!(
            "the LuGre friction could not be integrated to the tolerance {tol:e} rad \
             within {MAX_STEPS_PER_PERIOD} steps of one period"
        ),
    }
}

/// The factorised iteration matrix `fac I - J`, `fac = 1/(gamma h)`.
///
/// Rigid joint: `J` has the rows `(0, 1, 0)`, `(j10, j11, j12)` and
/// `(0, j21, j22)`, so the system is solved by eliminating the first and
/// last unknowns into the middle one (`fac - j22 = fac + sigma0 |v| / g > 0`);
/// with a flexible mode by Gaussian elimination with partial pivoting.
struct Lu<const N: usize> {
    a: [[f64; N]; N],
    perm: [usize; N],
    /// Rigid: `1/fac`, `j21 / (fac - j22)`, `1/(fac - j22)`, `j10`, `j12`,
    /// and `1/` the reduced middle pivot.
    rigid: [f64; 6],
}

impl<const N: usize> Lu<N> {
    #[inline(always)]
    fn new(jac: &[[f64; N]; N], fac: f64) -> Self {
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        if N == 3 {
            let (j10, j11, j12) = (jac[1][0], jac[1][1], jac[1][2]);
            let (j21, j22) = (jac[2][1], jac[2][2]);
            let inv_fac = 1.0 / fac;
            let inv_z = 1.0 / (fac - j22);
            let d = j21 * inv_z;
            let pivot = fac - j11 - j10 * inv_fac - j12 * d;
            return Lu {
                a: [[0.0; N]; N],
                perm,
                rigid: [inv_fac, d, inv_z, j10, j12, 1.0 / pivot],
            };
        }
        let mut a = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                a[i][j] = -jac[i][j];
            }
            a[i][i] += fac;
        }
        for k in 0..N {
            let mut p = k;
            for i in k + 1..N {
                if a[i][k].abs() > a[p][k].abs() {
                    p = i;
                }
            }
            a.swap(k, p);
            perm.swap(k, p);
            let pivot = a[k][k];
            for i in k + 1..N {
                let l = a[i][k] / pivot;
                a[i][k] = l;
                for j in k + 1..N {
                    a[i][j] -= l * a[k][j];
                }
            }
        }
        Lu {
            a,
            perm,
            rigid: [0.0; 6],
        }
    }

    #[inline(always)]
    fn solve(&self, b: [f64; N]) -> [f64; N] {
        if N == 3 {
            // fac kq - kv = b0; -j10 kq + (fac - j11) kv - j12 kz = b1;
            // -j21 kv + (fac - j22) kz = b2.
            let [inv_fac, d, inv_z, j10, j12, inv_pivot] = self.rigid;
            let kv = (b[1] + j10 * b[0] * inv_fac + j12 * b[2] * inv_z) * inv_pivot;
            let mut k = [0.0; N];
            k[0] = (b[0] + kv) * inv_fac;
            k[1] = kv;
            k[2] = b[2] * inv_z + d * kv;
            return k;
        }
        let mut y = [0.0; N];
        for i in 0..N {
            let mut acc = b[self.perm[i]];
            for j in 0..i {
                acc -= self.a[i][j] * y[j];
            }
            y[i] = acc;
        }
        for i in (0..N).rev() {
            let mut acc = y[i];
            for j in i + 1..N {
                acc -= self.a[i][j] * y[j];
            }
            y[i] = acc / self.a[i][i];
        }
        y
    }
}

#[cfg(test)]
#[path = "lugre_tests.rs"]
mod tests;
