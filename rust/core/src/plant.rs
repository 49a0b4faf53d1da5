//! The single joint of SPEC section 3 with the discrete-time semantics of
//! section 6: exact stick, exact breakaway, no chattering through zero.
//!
//! ```text
//! M qdd + B qd + (Fc + Fs exp(-Ft qd^2)) sgn(qd) + w sin(2 pi q/L + phi) sgn(qd) = tau   (eq. 13)
//! ```
//!
//! # Integration
//!
//! The torque is held over each step `dt` (zero-order hold) and the step is
//! cut into `substeps` equal sub-steps `h`. While the joint slides with
//! velocity sign `s`, the right-hand side is integrated by classical RK4 with
//! `sgn(qd)` *frozen at `s`*: the frozen vector field is smooth, so RK4 keeps
//! its fourth order right up to a stop. After each sub-step the velocity is
//! checked (at the end and at the RK4 stages); if `s * qd` has become `<= 0`
//! the instant of the sign change is located by the Illinois variant of
//! regula falsi *on the sub-step length* (each trial is one RK4 step of the
//! trial length from the start of the sub-step) until `|qd|` is below
//! `1e-12` of the velocity change over the bracket or the bracket is
//! `1e-12 h` wide. The joint is put there with `qd = 0` exactly, and the rest
//! of the sub-step starts from rest. Nothing is smoothed, no tolerance band
//! around zero velocity is used.
//!
//! # Stick and slip
//!
//! At `qd = 0` the joint sticks while the torque it must hold is within the
//! friction at rest, `|tau_net| <= Fc + Fs + w sin(2 pi q/L + phi)`, and
//! otherwise slips in the direction of `tau_net`. Rigid joint:
//! `tau_net = tau`, constant over the step, so a joint that sticks stays
//! stuck to the end of the step and position and velocity are left exactly
//! as they are (zero creep).
//!
//! Flexible joint ([`FlexibleMode`]): the motor side (encoder, actuator,
//! friction) and the link are joined by a spring and damper,
//! `tau_s = K (qm - ql) + D (qm_dot - ql_dot)`; the motor-side net torque is
//! `tau_net = tau - tau_s`. While the motor is stuck (`qm` fixed,
//! `qm_dot = 0` exactly) the link keeps moving (RK4 on the link alone) and
//! the breakaway instant, where `|tau - tau_s|` first exceeds the friction
//! at rest, is located in the same way as a stop. Explicit RK4 is stable on
//! the spring only for short sub-steps, so a flexible step needs
//! `2 pi f_free dt / substeps <= 2`.
//!
//! # Cost
//!
//! A sliding rigid sub-step needs `exp(-Ft qd^2)` and `sin(2 pi q/L + phi)`
//! at four RK4 stages. Each stage takes them from an earlier stage (the
//! Stribeck factor by a degree-5 series in the change of `-Ft qd^2`, the
//! ripple by rotating `(sin, cos)` through the change of angle, both exact to
//! rounding in the range where they are used, libm outside it), so a sub-step
//! costs at most one libm `sin_cos` and the latency chain holds only cheap
//! arithmetic. The end-of-step friction reuses the last sub-step's values,
//! and a stuck rigid step reuses the friction at rest kept from the step
//! that stopped it: no transcendental at all.
//!
//! # Example
//!
//! ```
//! use encoder_ctrl::{preset, FrictionParams, Plant, PlantOptions};
//!
//! let options = PlantOptions::default();
//! let mut joint = Plant::new(preset::INERTIA, FrictionParams::paper(), options).unwrap();
//! joint.step(5.0, 1e-3).unwrap(); // below breakaway (Fc + Fs = 7.91 N m): no motion at all
//! assert!(joint.stuck() && joint.position() == 0.0);
//! joint.step(9.0, 1e-3).unwrap(); // above: slips at once, forward
//! assert!(joint.velocity() > 0.0 && !joint.stuck());
//! ```

use crate::error::{require_positive_finite, CoreError, CoreResult};
use crate::friction::{friction_torque, sgn, FrictionParams, Ripple};
use crate::preset;

/// Largest number of sub-steps per step accepted.
pub const MAX_SUBSTEPS: i64 = 1 << 20;

/// Stop/breakaway events allowed inside one sub-step before the step is
/// refused as Zeno-like (never reached by a physical motion).
const MAX_EVENTS_PER_SUBSTEP: u32 = 1000;

/// Largest `omega h` accepted with a flexible mode (see `Plant::check_dt`).
const MAX_FLEX_OMEGA_H: f64 = 2.0;

/// Relative tolerances of the event location (see the module docs).
const EVENT_VELOCITY_RTOL: f64 = 1e-12;
const EVENT_TIME_RTOL: f64 = 1e-12;

/// Optional unmodelled higher-order dynamics (SPEC section 6): the inertia
/// `M` split into a motor side `Jm = (1 - beta) M` and a link `Jl = beta M`
/// joined by a spring `K = Jl (2 pi f)^2` and damper `D = 2 zeta sqrt(K Jl)`;
/// `f` is the locked-rotor frequency, the free-free one is
/// `f / sqrt(1 - beta)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexibleMode {
    link_fraction: f64,
    frequency_hz: f64,
    damping_ratio: f64,
}

impl FlexibleMode {
    /// `link_fraction` `beta` in `(0, 1)`, locked-rotor `frequency_hz` `f`
    /// (finite, `> 0`), `damping_ratio` `zeta` (finite, `>= 0`).
    pub fn new(link_fraction: f64, frequency_hz: f64, damping_ratio: f64) -> CoreResult<Self> {
        const CTX: &str = "FlexibleMode";
        if !(link_fraction.is_finite() && link_fraction > 0.0 && link_fraction < 1.0) {
            return Err(CoreError::invalid(
                CTX,
                "link_fraction",
                "in (0, 1)",
                link_fraction,
            ));
        }
        require_positive_finite(CTX, "frequency_hz", frequency_hz)?;
        if !(damping_ratio.is_finite() && damping_ratio >= 0.0) {
            return Err(CoreError::invalid(
                CTX,
                "damping_ratio",
                "a finite number >= 0",
                damping_ratio,
            ));
        }
        Ok(FlexibleMode {
            link_fraction,
            frequency_hz,
            damping_ratio,
        })
    }

    /// The project's vibration-experiment preset (SPEC section 7).
    pub fn paper() -> Self {
        FlexibleMode {
            link_fraction: preset::LINK_FRACTION,
            frequency_hz: preset::FLEX_FREQUENCY_HZ,
            damping_ratio: preset::FLEX_DAMPING_RATIO,
        }
    }

    /// Link fraction `beta` of the total inertia.
    pub fn link_fraction(&self) -> f64 {
        self.link_fraction
    }

    /// Locked-rotor frequency `f` [Hz].
    pub fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }

    /// Damping ratio `zeta` of the locked-rotor mode.
    pub fn damping_ratio(&self) -> f64 {
        self.damping_ratio
    }

    /// Free-free frequency `f / sqrt(1 - beta)` [Hz].
    pub fn free_frequency_hz(&self) -> f64 {
        self.frequency_hz / (1.0 - self.link_fraction).sqrt()
    }
}

/// Options of [`Plant::new`] beyond inertia and friction.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantOptions {
    /// Position-dependent friction (default: none).
    pub ripple: Ripple,
    /// RK4 sub-steps per step, `>= 1` (default: the preset).
    pub substeps: i64,
    /// Initial position [rad] (motor and link).
    pub position: f64,
    /// Initial velocity [rad/s] (motor and link).
    pub velocity: f64,
    /// Optional flexible mode (default: rigid joint).
    pub flexible: Option<FlexibleMode>,
}

impl Default for PlantOptions {
    fn default() -> Self {
        PlantOptions {
            ripple: Ripple::none(),
            substeps: preset::SUBSTEPS as i64,
            position: 0.0,
            velocity: 0.0,
            flexible: None,
        }
    }
}

/// Coefficients used inside the integrator.
#[derive(Debug, Clone, Copy)]
struct Model {
    viscous: f64,
    coulomb: f64,
    static_friction: f64,
    stribeck: f64,
    ripple_amplitude: f64,
    wavenumber: f64,
    ripple_phase: f64,
    /// `1/M` (rigid) or `1/Jm` (flexible).
    inv_motor: f64,
    inv_link: f64,
    stiffness: f64,
    damping: f64,
}

impl Model {
    #[inline(always)]
    fn ripple(&self, q: f64) -> f64 {
        if self.ripple_amplitude == 0.0 {
            0.0
        } else {
            self.ripple_amplitude * (self.wavenumber * q + self.ripple_phase).sin()
        }
    }

    /// Friction at rest at `q`: `Fc + Fs + w sin(2 pi q/L + phi)`.
    #[inline(always)]
    fn rest(&self, q: f64) -> f64 {
        self.coulomb + self.static_friction + self.ripple(q)
    }

    /// Friction with `sgn(v)` frozen at `s`.
    #[inline(always)]
    fn friction(&self, q: f64, v: f64, s: f64) -> f64 {
        self.viscous * v
            + s * (self.coulomb
                + self.static_friction * (-self.stribeck * v * v).exp()
                + self.ripple(q))
    }

    /// `exp(-Ft v^2)` and `(sin, cos)(2 pi q/L + phi)` at `(q, v)` by libm.
    #[inline(always)]
    fn point(&self, q: f64, v: f64) -> Point {
        let (sin, cos) = if self.ripple_amplitude == 0.0 {
            (0.0, 1.0)
        } else {
            (self.wavenumber * q + self.ripple_phase).sin_cos()
        };
        let stribeck_exp = if self.static_friction == 0.0 {
            0.0
        } else {
            (-self.stribeck * v * v).exp()
        };
        Point {
            q,
            v,
            sin,
            cos,
            stribeck_exp,
        }
    }

    /// `exp(-Ft v^2)` at `v` close to `p.v`, as
    /// `exp(-Ft v_p^2) exp(-Ft (v - v_p)(v + v_p))` by a short series when
    /// the second factor's argument is small enough for the series to be
    /// exact to rounding, else by libm.
    #[inline(always)]
    fn stribeck_exp_near(&self, p: &Point, v: f64) -> f64 {
        if self.static_friction == 0.0 {
            return 0.0;
        }
        let dx = -self.stribeck * (v - p.v) * (v + p.v);
        if dx.abs() <= EXP_SERIES_MAX {
            p.stribeck_exp * exp_series(dx)
        } else {
            (-self.stribeck * v * v).exp()
        }
    }

    /// `(sin, cos)(2 pi q/L + phi)` from `(sin, cos)` at `q_ref` and the
    /// angle `e = 2 pi (q - q_ref)/L`: rotation by a short series when `e`
    /// is small, else libm at `q`.
    #[inline(always)]
    fn rotate_to(&self, sin: f64, cos: f64, e: f64, q: f64) -> (f64, f64) {
        if self.ripple_amplitude == 0.0 {
            (0.0, 1.0)
        } else if e.abs() <= ROTATION_SERIES_MAX {
            let (se, ce) = sin_cos_series(e);
            (sin * ce + cos * se, cos * ce - sin * se)
        } else {
            (self.wavenumber * q + self.ripple_phase).sin_cos()
        }
    }

    /// One RK4 step of length `h` of the rigid joint sliding with sign `s`
    /// from the state of `p0`. Returns the end state as a [`Point`] and
    /// whether a stage velocity crossed zero.
    ///
    /// The transcendentals of the stages come from `p0`'s, not from libm:
    /// `exp(-Ft v^2)` of each stage from the previous stage's by
    /// [`Model::stribeck_exp_near`] (the velocity changes little over a
    /// stage), and the ripple angle by rotations: with `e = 2 pi (h/2) v/L`,
    /// stage 2 is at `theta0 + e`, stage 3 and stage 4 / the end are small
    /// rotations away from `theta0 + e` and `theta0 + 2e`. One `sin_cos(e)`
    /// (a series when `e` is small) serves the whole sub-step and lies off
    /// the velocity chain that bounds the latency. Every series is exact to
    /// rounding where used; outside that range libm is called instead.
    #[inline(always)]
    fn rk4_rigid(&self, p0: &Point, s: f64, tau: f64, h: f64) -> (Point, bool) {
        let (q, v) = (p0.q, p0.v);
        let k = self.wavenumber;
        let hh = 0.5 * h;
        // qdd = tau/M - B v/M - s (Fc + w sin + Fs exp(-Ft v^2))/M, grouped
        // so that the terms known early (torque, Coulomb, ripple) are off the
        // velocity -> exp -> acceleration chain that bounds the latency.
        let inv = self.inv_motor;
        let sm = s * inv;
        let base = tau * inv - sm * self.coulomb;
        let (bm, smw, smfs) = (
            self.viscous * inv,
            sm * self.ripple_amplitude,
            sm * self.static_friction,
        );
        let accel = |v: f64, stribeck_exp: f64, sin: f64| {
            ((base - smw * sin) - bm * v) - smfs * stribeck_exp
        };
        // Ripple angles (off the velocity chain).
        let q2 = q + hh * v;
        let e = k * (q2 - q);
        let (sin_e, cos_e) = if self.ripple_amplitude == 0.0 {
            (0.0, 1.0)
        } else if e.abs() <= ROTATION_SERIES_MAX {
            sin_cos_series(e)
        } else {
            e.sin_cos()
        };
        let (sin2, cos2) = (
            p0.sin * cos_e + p0.cos * sin_e,
            p0.cos * cos_e - p0.sin * sin_e,
        );
        let (sin_2e, cos_2e) = (sin2 * cos_e + cos2 * sin_e, cos2 * cos_e - sin2 * sin_e);
        // Stage 1.
        let a1 = accel(v, p0.stribeck_exp, p0.sin);
        // Stage 2 at (q2, v2).
        let v2 = v + hh * a1;
        let x2 = self.stribeck_exp_near(p0, v2);
        let a2 = accel(v2, x2, sin2);
        // Stage 3 at (q3, v3), close to stage 2.
        let q3 = q + hh * v2;
        let v3 = v + hh * a2;
        let p2 = Point {
            q: q2,
            v: v2,
            sin: sin2,
            cos: cos2,
            stribeck_exp: x2,
        };
        let x3 = self.stribeck_exp_near(&p2, v3);
        let (sin3, _) = self.rotate_to(sin2, cos2, k * (q3 - q2), q3);
        let a3 = accel(v3, x3, sin3);
        // Stage 4 at (q4, v4), a small rotation from theta0 + 2e.
        let q4 = q + h * v3;
        let v4 = v + h * a3;
        let p3 = Point {
            q: q3,
            v: v3,
            sin: sin3,
            cos: 0.0,
            stribeck_exp: x3,
        };
        let x4 = self.stribeck_exp_near(&p3, v4);
        let (sin4, _) = self.rotate_to(sin_2e, cos_2e, k * (q4 - q) - 2.0 * e, q4);
        let a4 = accel(v4, x4, sin4);
        let h6 = h / 6.0;
        let q1 = q + h6 * (v + 2.0 * (v2 + v3) + v4);
        let v1 = v + h6 * (a1 + 2.0 * (a2 + a3) + a4);
        let stage = s * v2 < 0.0 || s * v3 < 0.0 || s * v4 < 0.0;
        let p4 = Point {
            q: q4,
            v: v4,
            sin: sin4,
            cos: 0.0,
            stribeck_exp: x4,
        };
        let (sin1, cos1) = self.rotate_to(sin_2e, cos_2e, k * (q1 - q) - 2.0 * e, q1);
        let end = Point {
            q: q1,
            v: v1,
            sin: sin1,
            cos: cos1,
            stribeck_exp: self.stribeck_exp_near(&p4, v1),
        };
        (end, stage)
    }

    /// Spring and damper torque `K (qm - ql) + D (vm - vl)`.
    #[inline(always)]
    fn spring(&self, y: &[f64; 4]) -> f64 {
        self.stiffness * (y[0] - y[2]) + self.damping * (y[1] - y[3])
    }

    /// Flexible joint, motor sliding with sign `s`: `dy/dt`.
    #[inline(always)]
    fn flex_deriv(&self, y: &[f64; 4], s: f64, tau: f64) -> [f64; 4] {
        let ts = self.spring(y);
        [
            y[1],
            (tau - self.friction(y[0], y[1], s) - ts) * self.inv_motor,
            y[3],
            ts * self.inv_link,
        ]
    }

    /// One RK4 step of the flexible joint with the motor sliding with sign `s`.
    fn rk4_flex(&self, y: &[f64; 4], s: f64, tau: f64, h: f64) -> ([f64; 4], bool) {
        let hh = 0.5 * h;
        let k1 = self.flex_deriv(y, s, tau);
        let y2 = axpy(y, hh, &k1);
        let k2 = self.flex_deriv(&y2, s, tau);
        let y3 = axpy(y, hh, &k2);
        let k3 = self.flex_deriv(&y3, s, tau);
        let y4 = axpy(y, h, &k3);
        let k4 = self.flex_deriv(&y4, s, tau);
        let h6 = h / 6.0;
        let mut out = *y;
        for i in 0..4 {
            out[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        let stage = s * y2[1] < 0.0 || s * y3[1] < 0.0 || s * y4[1] < 0.0;
        (out, stage)
    }

    /// Link acceleration while the motor is stuck at `qm`.
    #[inline(always)]
    fn stuck_link_accel(&self, qm: f64, ql: f64, vl: f64) -> f64 {
        (self.stiffness * (qm - ql) - self.damping * vl) * self.inv_link
    }

    /// Motor-side net torque `tau - tau_s` while the motor is stuck at `qm`.
    #[inline(always)]
    fn stuck_net(&self, qm: f64, ql: f64, vl: f64, tau: f64) -> f64 {
        tau - (self.stiffness * (qm - ql) - self.damping * vl)
    }

    /// One RK4 step of the link with the motor stuck at `qm`; returns
    /// `[ql, vl]` and the smallest margin `rest - |tau_net|` over the stages
    /// (negative: the motor breaks away inside the step).
    fn rk4_stuck(&self, qm: f64, z: [f64; 2], tau: f64, rest: f64, h: f64) -> ([f64; 2], f64) {
        let hh = 0.5 * h;
        let (ql, vl) = (z[0], z[1]);
        let a1 = self.stuck_link_accel(qm, ql, vl);
        let (q2, v2) = (ql + hh * vl, vl + hh * a1);
        let a2 = self.stuck_link_accel(qm, q2, v2);
        let (q3, v3) = (ql + hh * v2, vl + hh * a2);
        let a3 = self.stuck_link_accel(qm, q3, v3);
        let (q4, v4) = (ql + h * v3, vl + h * a3);
        let a4 = self.stuck_link_accel(qm, q4, v4);
        let h6 = h / 6.0;
        let q1 = ql + h6 * (vl + 2.0 * (v2 + v3) + v4);
        let v1 = vl + h6 * (a1 + 2.0 * (a2 + a3) + a4);
        let margin = [(q2, v2), (q3, v3), (q4, v4), (q1, v1)]
            .iter()
            .map(|&(q, v)| rest - self.stuck_net(qm, q, v, tau).abs())
            .fold(f64::INFINITY, f64::min);
        ([q1, v1], margin)
    }
}

#[inline(always)]
fn axpy(y: &[f64; 4], h: f64, k: &[f64; 4]) -> [f64; 4] {
    [
        y[0] + h * k[0],
        y[1] + h * k[1],
        y[2] + h * k[2],
        y[3] + h * k[3],
    ]
}

/// A state `(q, v)` of the rigid joint with its transcendentals
/// `exp(-Ft v^2)` and `(sin, cos)(2 pi q/L + phi)`.
#[derive(Debug, Clone, Copy)]
struct Point {
    q: f64,
    v: f64,
    sin: f64,
    cos: f64,
    stribeck_exp: f64,
}

/// Largest `|x|` for [`exp_series`] (`2^-8`): the first omitted term,
/// `x^6/720 < 4.9e-18`, is below a twentieth of an ulp of the result.
const EXP_SERIES_MAX: f64 = 1.0 / 256.0;
/// Largest `|e|` for [`sin_cos_series`] (`2^-6`): the first omitted terms,
/// `e^9/9! < 1.6e-22` and `e^8/8! < 9.0e-20`, are far below an ulp.
const ROTATION_SERIES_MAX: f64 = 1.0 / 64.0;

/// `exp(x)` for `|x| <= EXP_SERIES_MAX`: Taylor polynomial of degree 5.
#[inline(always)]
fn exp_series(x: f64) -> f64 {
    // Estrin: (1 + x) + x^2 (1/2 + x/6) + x^4 (1/24 + x/120).
    let x2 = x * x;
    (1.0 + x) + x2 * ((0.5 + x * (1.0 / 6.0)) + x2 * (1.0 / 24.0 + x * (1.0 / 120.0)))
}

/// `(sin e, cos e)` for `|e| <= ROTATION_SERIES_MAX`: Taylor polynomials of
/// degree 7 and 6.
#[inline(always)]
fn sin_cos_series(e: f64) -> (f64, f64) {
    let e2 = e * e;
    let s = e * (1.0 + e2 * (-1.0 / 6.0 + e2 * (1.0 / 120.0 - e2 * (1.0 / 5040.0))));
    let c = 1.0 + e2 * (-0.5 + e2 * (1.0 / 24.0 - e2 * (1.0 / 720.0)));
    (s, c)
}

/// Illinois regula falsi for the first event on `(a, b]`.
///
/// `eval(t)` returns `(phi(t), state(t))`; an event has happened at `t` when
/// `phi(t) <= 0` (`strict = false`) or `phi(t) < 0` (`strict = true`).
/// Requires no event at `a` and one at `b`. Returns the smallest bracket
/// end `b` found, with its state: the event has certainly happened there,
/// and `b - a <= tol_t` or `|phi(b)| <= tol_f`.
#[allow(clippy::too_many_arguments)]
fn locate<Y: Copy>(
    eval: impl Fn(f64) -> (f64, Y),
    strict: bool,
    mut a: f64,
    fa: f64,
    mut b: f64,
    fb: f64,
    mut yb: Y,
    tol_t: f64,
    tol_f: f64,
) -> (f64, Y) {
    let event = |f: f64| if strict { f < 0.0 } else { f <= 0.0 };
    // Function values used for the secant (halved by the Illinois rule).
    let (mut ga, mut gb) = (fa, fb);
    let mut fb_true = fb;
    let mut last_side = 0i8;
    for _ in 0..200 {
        if b - a <= tol_t || fb_true.abs() <= tol_f {
            break;
        }
        let mut t = b - gb * (b - a) / (gb - ga);
        if !(t > a && t < b) {
            t = 0.5 * (a + b);
        }
        let (ft, yt) = eval(t);
        if event(ft) {
            b = t;
            gb = ft;
            fb_true = ft;
            yb = yt;
            if last_side == 1 {
                ga *= 0.5;
            }
            last_side = 1;
        } else {
            a = t;
            ga = ft;
            if last_side == -1 {
                gb *= 0.5;
            }
            last_side = -1;
        }
    }
    (b, yb)
}

/// Locate a velocity sign change inside a sliding sub-step of length `h`.
///
/// `eval(t)` gives `(s v(t), state(t))` after one RK4 step of length `t`;
/// `f0 = s v(0) >= 0`, `(f1, y1)` the full step, `stage` whether an RK4 stage
/// velocity crossed zero. Returns `None` when there is no sign change (the
/// full step stands), else the time of the stop and the state there.
fn locate_stop<Y: Copy>(
    eval: impl Fn(f64) -> (f64, Y),
    f0: f64,
    h: f64,
    f1: f64,
    y1: Y,
) -> Option<(f64, Y)> {
    let (b, fb, yb) = if f1 <= 0.0 {
        (h, f1, y1)
    } else {
        // Only an RK4 stage crossed zero: look at the middle of the sub-step.
        let (fm, ym) = eval(0.5 * h);
        if fm <= 0.0 {
            (0.5 * h, fm, ym)
        } else {
            return None;
        }
    };
    if fb == 0.0 {
        return Some((b, yb));
    }
    let (a, fa) = if f0 > 0.0 {
        (0.0, f0)
    } else {
        // Starting from rest (slip onset): the velocity leaves zero in the
        // direction s; find a time before b where it is still on that side.
        let mut t = 0.5 * b;
        let mut found = None;
        for _ in 0..64 {
            let (ft, _) = eval(t);
            if ft > 0.0 {
                found = Some((t, ft));
                break;
            }
            t *= 0.5;
        }
        match found {
            Some(p) => p,
            // No measurable motion before b: stop at b.
            None => return Some((b, yb)),
        }
    };
    let tol_f = EVENT_VELOCITY_RTOL * (fa - fb);
    Some(locate(
        eval,
        false,
        a,
        fa,
        b,
        fb,
        yb,
        EVENT_TIME_RTOL * h,
        tol_f,
    ))
}

/// Motor and link state.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    /// `[qm, qm_dot, ql, ql_dot]`; the link entries equal the motor ones for
    /// a rigid joint.
    y: [f64; 4],
    stuck: bool,
    friction: f64,
    /// Friction at rest at `y[0]` while `y[1] == 0` (NaN otherwise), kept so
    /// that a stuck step costs a comparison.
    rest: f64,
}

/// Derived flexible-mode quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Flex {
    mode: FlexibleMode,
    motor_inertia: f64,
    link_inertia: f64,
    stiffness: f64,
    damping: f64,
}

/// The joint of eq. 13 (optionally with a flexible mode), integrated with
/// the stick/slip semantics of SPEC section 6 (see the module docs).
#[derive(Debug, Clone)]
pub struct Plant {
    inertia: f64,
    params: FrictionParams,
    ripple: Ripple,
    substeps: usize,
    flex: Option<Flex>,
    model: Model,
    state: State,
}

impl Plant {
    /// Build a plant of inertia `M` [kg m^2] (finite, `> 0`) with friction
    /// `params` and `options`.
    pub fn new(inertia: f64, params: FrictionParams, options: PlantOptions) -> CoreResult<Self> {
        const CTX: &str = "Plant";
        require_positive_finite(CTX, "inertia", inertia)?;
        options.ripple.check_against(&params, CTX)?;
        if !(1..=MAX_SUBSTEPS).contains(&options.substeps) {
            return Err(CoreError::invalid(
                CTX,
                "substeps",
                format!("an integer in [1, {MAX_SUBSTEPS}]"),
                options.substeps,
            ));
        }
        let flex = options.flexible.map(|mode| {
            let link_inertia = mode.link_fraction * inertia;
            let omega = std::f64::consts::TAU * mode.frequency_hz;
            let stiffness = link_inertia * omega * omega;
            Flex {
                mode,
                motor_inertia: (1.0 - mode.link_fraction) * inertia,
                link_inertia,
                stiffness,
                damping: 2.0 * mode.damping_ratio * (stiffness * link_inertia).sqrt(),
            }
        });
        let model = Model {
            viscous: params.viscous(),
            coulomb: params.coulomb(),
            static_friction: params.static_friction(),
            stribeck: params.stribeck(),
            ripple_amplitude: options.ripple.amplitude(),
            wavenumber: options.ripple.wavenumber(),
            ripple_phase: options.ripple.phase(),
            inv_motor: 1.0 / flex.map_or(inertia, |f| f.motor_inertia),
            inv_link: flex.map_or(0.0, |f| 1.0 / f.link_inertia),
            stiffness: flex.map_or(0.0, |f| f.stiffness),
            damping: flex.map_or(0.0, |f| f.damping),
        };
        let mut plant = Plant {
            inertia,
            params,
            ripple: options.ripple,
            substeps: options.substeps as usize,
            flex,
            model,
            state: State {
                y: [0.0; 4],
                stuck: true,
                friction: 0.0,
                rest: f64::NAN,
            },
        };
        plant.set_state(options.position, options.velocity)?;
        Ok(plant)
    }

    /// Put motor and link at `position` [rad] with `velocity` [rad/s]
    /// (spring relaxed), as if no torque acted.
    pub fn set_state(&mut self, position: f64, velocity: f64) -> CoreResult<()> {
        const CTX: &str = "Plant";
        if !position.is_finite() {
            return Err(CoreError::invalid(CTX, "position", "finite", position));
        }
        if !velocity.is_finite() {
            return Err(CoreError::invalid(CTX, "velocity", "finite", velocity));
        }
        let y = [position, velocity, position, velocity];
        self.state = State {
            y,
            stuck: velocity == 0.0,
            friction: friction_torque(velocity, position, &self.params, &self.ripple),
            rest: if velocity == 0.0 {
                self.model.rest(position)
            } else {
                f64::NAN
            },
        };
        Ok(())
    }

    /// Hold `torque` [N m] over `dt` [s] (both finite, `dt > 0`).
    ///
    /// Fails (state unchanged) on bad input, or with
    /// [`CoreError::Numerical`] if the state would stop being finite.
    pub fn step(&mut self, torque: f64, dt: f64) -> CoreResult<()> {
        const CTX: &str = "Plant.step";
        self.check_dt(CTX, dt)?;
        if !torque.is_finite() {
            return Err(CoreError::invalid(CTX, "torque", "finite", torque));
        }
        self.step_checked(CTX, torque, dt)
    }

    /// Step after validation; refuses a non-finite result.
    #[inline]
    fn step_checked(&mut self, context: &'static str, torque: f64, dt: f64) -> CoreResult<()> {
        let next = self.advance(torque, dt)?;
        if next.y.iter().all(|x| x.is_finite()) && next.friction.is_finite() {
            self.state = next;
            Ok(())
        } else {
            Err(CoreError::Numerical {
                context,
                message: format!(
                    "the state stopped being finite under torque {torque} over dt {dt} \
                     (state left at the last finite step)"
                ),
            })
        }
    }

    /// Hold each of `torques` [N m] over `dt` [s] in turn; returns the
    /// position and velocity (motor side) after each interval.
    ///
    /// Every torque is checked before the first step, so bad input leaves
    /// the plant untouched. A numerical failure stops at the last finite
    /// step.
    pub fn simulate(&mut self, torques: &[f64], dt: f64) -> CoreResult<(Vec<f64>, Vec<f64>)> {
        let mut positions = vec![0.0; torques.len()];
        let mut velocities = vec![0.0; torques.len()];
        self.simulate_into(torques, dt, &mut positions, &mut velocities)?;
        Ok((positions, velocities))
    }

    /// [`Plant::simulate`] into caller-provided slices of the same length.
    pub fn simulate_into(
        &mut self,
        torques: &[f64],
        dt: f64,
        positions: &mut [f64],
        velocities: &mut [f64],
    ) -> CoreResult<()> {
        const CTX: &str = "Plant.simulate";
        self.check_dt(CTX, dt)?;
        if positions.len() != torques.len() || velocities.len() != torques.len() {
            return Err(CoreError::invalid(
                CTX,
                "positions/velocities",
                format!("of the length of torques ({})", torques.len()),
                format!("lengths {} and {}", positions.len(), velocities.len()),
            ));
        }
        if let Some(i) = torques.iter().position(|t| !t.is_finite()) {
            return Err(CoreError::invalid(
                CTX,
                "torques",
                "finite",
                format!("{} at index {i}", torques[i]),
            ));
        }
        for ((&tau, q), v) in torques.iter().zip(positions).zip(velocities) {
            self.step_checked(CTX, tau, dt)?;
            *q = self.state.y[0];
            *v = self.state.y[1];
        }
        Ok(())
    }

    /// `dt` finite and `> 0`; with a flexible mode also small enough for
    /// explicit RK4 to stay stable on the spring: `omega h <= 2`, `omega`
    /// the free-free angular frequency, `h = dt / substeps` (RK4 is stable on
    /// an undamped oscillator up to `omega h = 2.83`).
    fn check_dt(&self, context: &'static str, dt: f64) -> CoreResult<()> {
        require_positive_finite(context, "dt", dt)?;
        if let Some(f) = &self.flex {
            let omega = std::f64::consts::TAU * f.mode.free_frequency_hz();
            let max_dt = MAX_FLEX_OMEGA_H * self.substeps as f64 / omega;
            if dt > max_dt {
                return Err(CoreError::invalid(
                    context,
                    "dt",
                    format!(
                        "<= {max_dt:e} s with this flexible mode and {} substeps \
                         (RK4 stability: 2 pi f_free dt / substeps <= {MAX_FLEX_OMEGA_H})",
                        self.substeps
                    ),
                    dt,
                ));
            }
        }
        Ok(())
    }

    /// The state after holding `tau` over `dt`.
    fn advance(&self, tau: f64, dt: f64) -> CoreResult<State> {
        let h = dt / self.substeps as f64;
        if self.flex.is_some() {
            self.advance_flex(tau, h)
        } else {
            self.advance_rigid(tau, h)
        }
    }

    fn advance_rigid(&self, tau: f64, h: f64) -> CoreResult<State> {
        let m = &self.model;
        let [mut q, mut v, _, _] = self.state.y;
        // Friction at rest at q, valid while v == 0.
        let mut rest = self.state.rest;
        // Transcendentals at (q, v), computed once sliding starts.
        let mut anchor: Option<Point> = None;
        'substeps: for _ in 0..self.substeps {
            let mut left = h;
            let mut events = 0u32;
            while left > 0.0 {
                let s = if v == 0.0 {
                    if tau.abs() <= rest {
                        // Stuck; tau and q stay as they are to the end of
                        // the step, so nothing changes any more.
                        break 'substeps;
                    }
                    sgn(tau)
                } else {
                    sgn(v)
                };
                let a0 = *anchor.get_or_insert_with(|| m.point(q, v));
                let (p1, stage) = m.rk4_rigid(&a0, s, tau, left);
                let (q1, v1) = (p1.q, p1.v);
                if s * v1 > 0.0 && !stage {
                    (q, v) = (q1, v1);
                    anchor = Some(p1);
                    break;
                }
                let eval = |t: f64| {
                    let (pt, _) = m.rk4_rigid(&a0, s, tau, t);
                    (s * pt.v, pt.q)
                };
                match locate_stop(eval, s * v, left, s * v1, q1) {
                    None => {
                        (q, v) = (q1, v1);
                        anchor = Some(p1);
                        break;
                    }
                    Some((t, qt)) => {
                        q = qt;
                        v = 0.0;
                        anchor = None;
                        rest = m.rest(q);
                        left -= t;
                    }
                }
                events += 1;
                if events >= MAX_EVENTS_PER_SUBSTEP {
                    // Not seen for a rigid joint under constant torque (each
                    // stop is followed by a stick or a reversal that lasts);
                    // refuse rather than loop or drop time.
                    return Err(zeno_error());
                }
            }
        }
        let (stuck, friction, rest) = if v == 0.0 {
            if tau.abs() <= rest {
                (true, tau, rest)
            } else {
                (false, sgn(tau) * rest, rest)
            }
        } else {
            // Sliding friction (eq. 13) at the end, from the transcendentals
            // the last sub-step already produced there.
            let friction = match anchor {
                Some(a) if a.q == q && a.v == v => {
                    m.viscous * v
                        + sgn(v)
                            * (m.coulomb
                                + m.static_friction * a.stribeck_exp
                                + m.ripple_amplitude * a.sin)
                }
                _ => friction_torque(v, q, &self.params, &self.ripple),
            };
            (false, friction, f64::NAN)
        };
        Ok(State {
            y: [q, v, q, v],
            stuck,
            friction,
            rest,
        })
    }

    fn advance_flex(&self, tau: f64, h: f64) -> CoreResult<State> {
        let m = &self.model;
        let mut y = self.state.y;
        for _ in 0..self.substeps {
            let mut left = h;
            let mut events = 0u32;
            while left > 0.0 {
                events += 1;
                if events > MAX_EVENTS_PER_SUBSTEP {
                    return Err(zeno_error());
                }
                let s = if y[1] == 0.0 {
                    let qm = y[0];
                    let rest = m.rest(qm);
                    let net = m.stuck_net(qm, y[2], y[3], tau);
                    if net.abs() <= rest {
                        // Motor stuck: the link moves alone.
                        let z0 = [y[2], y[3]];
                        let (z1, margin) = m.rk4_stuck(qm, z0, tau, rest, left);
                        if margin >= 0.0 {
                            y[2] = z1[0];
                            y[3] = z1[1];
                            break;
                        }
                        let eval = |t: f64| {
                            let (z, _) = m.rk4_stuck(qm, z0, tau, rest, t);
                            (rest - m.stuck_net(qm, z[0], z[1], tau).abs(), z)
                        };
                        let f1 = rest - m.stuck_net(qm, z1[0], z1[1], tau).abs();
                        let (b, fb, zb) = if f1 < 0.0 {
                            (left, f1, z1)
                        } else {
                            let (fm, zm) = eval(0.5 * left);
                            if fm < 0.0 {
                                (0.5 * left, fm, zm)
                            } else {
                                // Only a stage grazed the bound.
                                y[2] = z1[0];
                                y[3] = z1[1];
                                break;
                            }
                        };
                        let f0 = rest - net.abs();
                        let (t, z) =
                            locate(eval, true, 0.0, f0, b, fb, zb, EVENT_TIME_RTOL * left, 0.0);
                        y[2] = z[0];
                        y[3] = z[1];
                        left -= t;
                        continue;
                    }
                    sgn(net)
                } else {
                    sgn(y[1])
                };
                let (y1, stage) = m.rk4_flex(&y, s, tau, left);
                if s * y1[1] > 0.0 && !stage {
                    y = y1;
                    break;
                }
                let y0 = y;
                let eval = |t: f64| {
                    let (yt, _) = m.rk4_flex(&y0, s, tau, t);
                    (s * yt[1], yt)
                };
                match locate_stop(eval, s * y0[1], left, s * y1[1], y1) {
                    None => {
                        y = y1;
                        break;
                    }
                    Some((t, yt)) => {
                        y = yt;
                        y[1] = 0.0;
                        left -= t;
                    }
                }
            }
        }
        let (stuck, friction, rest) = if y[1] == 0.0 {
            let rest = m.rest(y[0]);
            let net = m.stuck_net(y[0], y[2], y[3], tau);
            if net.abs() <= rest {
                (true, net, rest)
            } else {
                (false, sgn(net) * rest, rest)
            }
        } else {
            (
                false,
                friction_torque(y[1], y[0], &self.params, &self.ripple),
                f64::NAN,
            )
        };
        Ok(State {
            y,
            stuck,
            friction,
            rest,
        })
    }

    /// Total inertia `M` [kg m^2].
    pub fn inertia(&self) -> f64 {
        self.inertia
    }

    /// Friction coefficients.
    pub fn friction_params(&self) -> &FrictionParams {
        &self.params
    }

    /// Position-dependent friction.
    pub fn ripple(&self) -> &Ripple {
        &self.ripple
    }

    /// RK4 sub-steps per step.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// The flexible mode, if any.
    pub fn flexible(&self) -> Option<&FlexibleMode> {
        self.flex.as_ref().map(|f| &f.mode)
    }

    /// Motor-side inertia `Jm` [kg m^2] (`M` for a rigid joint).
    pub fn motor_inertia(&self) -> f64 {
        self.flex.map_or(self.inertia, |f| f.motor_inertia)
    }

    /// Link inertia `Jl` [kg m^2] (0 for a rigid joint).
    pub fn link_inertia(&self) -> f64 {
        self.flex.map_or(0.0, |f| f.link_inertia)
    }

    /// Spring stiffness `K` [N m/rad] (0 for a rigid joint).
    pub fn stiffness(&self) -> f64 {
        self.model.stiffness
    }

    /// Damper coefficient `D` [N m s/rad] (0 for a rigid joint).
    pub fn damping(&self) -> f64 {
        self.model.damping
    }

    /// Position `q` (motor side, where the encoder is) [rad].
    pub fn position(&self) -> f64 {
        self.state.y[0]
    }

    /// Velocity `qd` (motor side) [rad/s].
    pub fn velocity(&self) -> f64 {
        self.state.y[1]
    }

    /// Link position [rad] (the position for a rigid joint).
    pub fn link_position(&self) -> f64 {
        self.state.y[2]
    }

    /// Link velocity [rad/s] (the velocity for a rigid joint).
    pub fn link_velocity(&self) -> f64 {
        self.state.y[3]
    }

    /// Spring and damper torque `tau_s` [N m] (0 for a rigid joint).
    pub fn spring_torque(&self) -> f64 {
        if self.flex.is_some() {
            self.model.spring(&self.state.y)
        } else {
            0.0
        }
    }

    /// True when the motor side is at rest and holding: zero velocity and
    /// the net torque of the last step within the friction at rest.
    pub fn stuck(&self) -> bool {
        self.state.stuck
    }

    /// Friction torque acting on the motor side at the end of the last step
    /// [N m], as it enters eq. 13 (opposing motion): the sliding friction
    /// while moving, the holding torque `tau - tau_s` while stuck, and the
    /// friction at rest in the direction of slip when the joint is at zero
    /// velocity about to slip.
    pub fn friction(&self) -> f64 {
        self.state.friction
    }
}

fn zeno_error() -> CoreError {
    CoreError::Numerical {
        context: "Plant.step",
        message: format!(
            "more than {MAX_EVENTS_PER_SUBSTEP} stick/slip events in one sub-step \
             (Zeno-like motion); use more substeps"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_plant(options: PlantOptions) -> Plant {
        Plant::new(preset::INERTIA, FrictionParams::paper(), options).unwrap()
    }

    #[test]
    fn series_match_libm_to_a_few_ulps() {
        for i in -1000..=1000 {
            let x = EXP_SERIES_MAX * i as f64 / 1000.0;
            let (e, r) = (exp_series(x), x.exp());
            assert!(
                (e - r).abs() <= 2.0 * f64::EPSILON * r,
                "exp {x}: {e} vs {r}"
            );
            let d = ROTATION_SERIES_MAX * i as f64 / 1000.0;
            let (sd, cd) = sin_cos_series(d);
            assert!(
                (sd - d.sin()).abs() <= 2.0 * f64::EPSILON * d.abs(),
                "sin {d}"
            );
            assert!((cd - d.cos()).abs() <= 2.0 * f64::EPSILON, "cos {d}");
        }
    }

    #[test]
    fn coulomb_viscous_stop_matches_closed_form() {
        // M v' = -B v - Fc (v > 0): v(t) = (v0 + Fc/B) e^{-t B/M} - Fc/B.
        let (m, b, fc) = (0.76, 3.67, 2.64);
        let params = FrictionParams::new(b, fc, 0.0, 0.0).unwrap();
        let v0 = 0.5;
        let mut p = Plant::new(
            m,
            params,
            PlantOptions {
                velocity: v0,
                ..PlantOptions::default()
            },
        )
        .unwrap();
        let tau_m = m / b;
        let t_stop = tau_m * (1.0 + b * v0 / fc).ln();
        let q_stop = tau_m * v0 - fc / b * t_stop;
        for _ in 0..1000 {
            p.step(0.0, 1e-3).unwrap();
        }
        assert!(p.stuck());
        assert_eq!(p.velocity(), 0.0);
        assert!(
            (p.position() - q_stop).abs() < 1e-12,
            "{}",
            p.position() - q_stop
        );
        assert!(t_stop < 1.0);
    }

    #[test]
    fn below_breakaway_no_motion_above_moves_at_once() {
        let mut p = paper_plant(PlantOptions::default());
        let fb = FrictionParams::paper().breakaway();
        p.step(0.999_999 * fb, 1e-3).unwrap();
        assert_eq!((p.position(), p.velocity()), (0.0, 0.0));
        assert!(p.stuck());
        assert_eq!(p.friction(), 0.999_999 * fb);
        p.step(-1.000_001 * fb, 1e-3).unwrap();
        assert!(p.velocity() < 0.0 && p.position() < 0.0);
        assert!(!p.stuck());
    }

    #[test]
    fn reversal_within_a_step() {
        let mut p = paper_plant(PlantOptions {
            velocity: 1e-3,
            ..PlantOptions::default()
        });
        p.step(-20.0, 1e-3).unwrap();
        assert!(p.velocity() < 0.0);
    }

    #[test]
    fn bad_input() {
        let f = FrictionParams::paper();
        let e = Plant::new(-1.0, f, PlantOptions::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "Plant: inertia must be a finite number > 0, got -1"
        );
        let o = PlantOptions {
            substeps: 0,
            ..PlantOptions::default()
        };
        assert!(Plant::new(1.0, f, o).is_err());
        let o = PlantOptions {
            ripple: Ripple::new(f.coulomb(), 1e-3, 0.0).unwrap(),
            ..PlantOptions::default()
        };
        assert!(Plant::new(1.0, f, o).is_err());
        let mut p = paper_plant(PlantOptions::default());
        assert!(p.step(1.0, 0.0).is_err());
        assert!(p.step(1.0, f64::NAN).is_err());
        assert!(p.step(f64::INFINITY, 1e-3).is_err());
        assert!(p.simulate(&[1.0, f64::NAN], 1e-3).is_err());
        assert!(FlexibleMode::new(1.0, 80.0, 0.0).is_err());
        assert!(FlexibleMode::new(0.5, 0.0, 0.0).is_err());
        assert!(FlexibleMode::new(0.5, 80.0, -0.1).is_err());
    }

    #[test]
    fn huge_torque_is_a_numerical_error_not_a_panic() {
        let mut p = paper_plant(PlantOptions::default());
        let r = (0..100).try_for_each(|_| p.step(1e308, 1.0));
        assert!(matches!(r, Err(CoreError::Numerical { .. })));
        assert!(p.position().is_finite());
    }

    #[test]
    fn flexible_stuck_motor_link_rings() {
        let mut p = paper_plant(PlantOptions {
            velocity: 0.01,
            flexible: Some(FlexibleMode::paper()),
            ..PlantOptions::default()
        });
        for _ in 0..5 {
            p.step(0.0, 1e-3).unwrap();
        }
        assert!(p.stuck());
        let qm = p.position();
        let mut moved = false;
        for _ in 0..100 {
            p.step(0.0, 1e-3).unwrap();
            assert_eq!(p.position(), qm);
            moved |= p.link_velocity() != 0.0;
        }
        assert!(moved);
    }
}
