//! The rigid joint: RK4 sub-steps with `sgn(qd)` frozen, their
//! transcendentals carried from stage to stage (see the `plant` module
//! docs, "Cost"), and the step of a rigid joint.

use super::events::{locate_stop, zeno_error, MAX_EVENTS_PER_SUBSTEP};
use super::model::Model;
use super::{Plant, State};
use crate::chunks::{keep_going_inside, INSIDE_EVERY};
use crate::config::AnyIntegrator;
use crate::error::{CoreError, CoreResult};
use crate::friction::{friction_torque, sgn};

impl Model {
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
pub(super) const EXP_SERIES_MAX: f64 = 1.0 / 256.0;
/// Largest `|e|` for [`sin_cos_series`] (`2^-6`): the first omitted terms,
/// `e^9/9! < 1.6e-22` and `e^8/8! < 9.0e-20`, are far below an ulp.
pub(super) const ROTATION_SERIES_MAX: f64 = 1.0 / 64.0;

/// `exp(x)` for `|x| <= EXP_SERIES_MAX`: Taylor polynomial of degree 5.
#[inline(always)]
pub(super) fn exp_series(x: f64) -> f64 {
    // Estrin: (1 + x) + x^2 (1/2 + x/6) + x^4 (1/24 + x/120).
    let x2 = x * x;
    (1.0 + x) + x2 * ((0.5 + x * (1.0 / 6.0)) + x2 * (1.0 / 24.0 + x * (1.0 / 120.0)))
}

/// `(sin e, cos e)` for `|e| <= ROTATION_SERIES_MAX`: Taylor polynomials of
/// degree 7 and 6.
#[inline(always)]
pub(super) fn sin_cos_series(e: f64) -> (f64, f64) {
    let e2 = e * e;
    let s = e * (1.0 + e2 * (-1.0 / 6.0 + e2 * (1.0 / 120.0 - e2 * (1.0 / 5040.0))));
    let c = 1.0 + e2 * (-0.5 + e2 * (1.0 / 24.0 - e2 * (1.0 / 720.0)));
    (s, c)
}

/// The error of a step stopped midway by the bulk call's `keep_going`
/// ([`keep_going_inside`]); the step's state is never committed.
pub(super) fn interrupted_midway() -> CoreError {
    CoreError::Interrupted {
        context: "Plant.step",
        done: 0,
    }
}

/// Whether sub-step `i` (from 0) of an RK4 step is where the step asks
/// [`keep_going_inside`] (every [`INSIDE_EVERY`] sub-steps) and hears stop.
#[inline(always)]
pub(super) fn stop_midway(i: usize) -> bool {
    i % INSIDE_EVERY == INSIDE_EVERY - 1 && !keep_going_inside()
}

impl Plant {
    /// True when a step can stop midway ([`CoreError::Interrupted`], the
    /// state as before it): RK4 with at least [`INSIDE_EVERY`] sub-steps.
    /// Other steps always run to their end.
    pub fn stops_midway(&self) -> bool {
        matches!(self.integrator, AnyIntegrator::Rk4(_)) && self.substeps >= INSIDE_EVERY
    }

    pub(super) fn advance_rigid(&self, tau: f64, h: f64) -> CoreResult<State> {
        let m = &self.model;
        let [mut q, mut v, _, _] = self.state.y;
        // Friction at rest at q, valid while v == 0.
        let mut rest = self.state.rest;
        if v == 0.0 && tau.abs() <= rest {
            // Stuck and held for the whole step: the loop below would stop at
            // its first test and end with exactly this state.
            return Ok(State {
                y: [q, v, q, v],
                stuck: true,
                friction: tau,
                rest,
                anchor: None,
                origin: None,
                z: 0.0,
                h: 0.0,
            });
        }
        // Transcendentals at (q, v), computed once sliding starts.
        let mut anchor: Option<Point> = None;
        'substeps: for i in 0..self.substeps {
            if stop_midway(i) {
                return Err(interrupted_midway());
            }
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
                _ => friction_torque(v, q, self.friction_params(), &self.ripple),
            };
            (false, friction, f64::NAN)
        };
        Ok(State {
            y: [q, v, q, v],
            stuck,
            friction,
            rest,
            anchor: None,
            origin: None,
            z: 0.0,
            h: 0.0,
        })
    }
}

#[cfg(test)]
#[path = "rigid_tests.rs"]
mod reference_tests;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::FrictionParams;
    use crate::plant::tests::paper_plant;
    use crate::plant::tests::{
        build_plant, plant_config, rk4_integrator, taylor_integrator, IntegratorConfig, PlantConfig,
    };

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
        for integrator in [rk4_integrator(), taylor_integrator()] {
            let mut p = build_plant(
                m,
                params,
                PlantConfig {
                    integrator: integrator.clone(),
                    velocity: v0,
                    ..plant_config()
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
            // RK4 with 10 sub-steps: 7e-14 rad; Taylor at 1e-13 per step.
            assert!(
                (p.position() - q_stop).abs() < 1e-12,
                "{integrator:?}: {}",
                p.position() - q_stop
            );
            assert!(t_stop < 1.0);
        }
    }

    #[test]
    fn below_breakaway_no_motion_above_moves_at_once() {
        for integrator in [rk4_integrator(), taylor_integrator()] {
            below_breakaway(integrator);
        }
    }

    fn below_breakaway(integrator: IntegratorConfig) {
        let mut p = paper_plant(PlantConfig {
            integrator: integrator.clone(),
            ..plant_config()
        });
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
        for integrator in [rk4_integrator(), taylor_integrator()] {
            let mut p = paper_plant(PlantConfig {
                integrator: integrator.clone(),
                velocity: 1e-3,
                ..plant_config()
            });
            p.step(-20.0, 1e-3).unwrap();
            assert!(p.velocity() < 0.0);
        }
    }
}
