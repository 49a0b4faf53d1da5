//! Tests of the RK4 flexible joint (`Model::rk4_flex`, `Plant::advance_flex`)
//! against independent references: a transcription of the RK4 stages, the
//! closed forms of a constant deceleration and of the ringing link, and a
//! much finer integration with its own stick/slip event handling.

use super::*;

use crate::friction::FrictionParams;
use crate::plant::tests::rk4;
use crate::plant::tests::{build_plant, plant_config, rk4_integrator, with_substeps, PlantConfig};

/// A model with the sliding acceleration `(tau - B v - K (qm - ql)) / 1`
/// (no dry friction, no damper, `Jm = Jl = 1`): every quantity below is a
/// short sum of dyadic numbers.
fn linear_model(viscous: f64, stiffness: f64) -> Model {
    Model {
        viscous,
        coulomb: 0.0,
        static_friction: 0.0,
        stribeck: 0.0,
        ripple_amplitude: 0.0,
        wavenumber: 0.0,
        ripple_phase: 0.0,
        inv_motor: 1.0,
        inv_link: 1.0,
        stiffness,
        damping: 0.0,
    }
}

/// The motor velocities at the three later RK4 stages of `linear_model`,
/// transcribed from the classical scheme (`y2 = y + h/2 k1`,
/// `y3 = y + h/2 k2`, `y4 = y + h k3`), and the full step.
fn stage_velocities(b: f64, k: f64, y: [f64; 4], tau: f64, h: f64) -> ([f64; 3], [f64; 4]) {
    let f = |y: [f64; 4]| {
        [
            y[1],
            tau - b * y[1] - k * (y[0] - y[2]),
            y[3],
            k * (y[0] - y[2]),
        ]
    };
    let at = |c: f64, d: [f64; 4]| std::array::from_fn::<f64, 4, _>(|i| y[i] + c * d[i]);
    let k1 = f(y);
    let y2 = at(0.5 * h, k1);
    let k2 = f(y2);
    let y3 = at(0.5 * h, k2);
    let k3 = f(y3);
    let y4 = at(h, k3);
    let k4 = f(y4);
    let end = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
    ([y2[1], y3[1], y4[1]], end)
}

#[test]
fn the_stage_flag_says_whether_a_stage_velocity_crossed_zero() {
    // (B, K, [qm, vm, ql, vl], tau, s, the stage signs of s v wanted:
    // +1 on the sliding side, -1 crossed, 0 exactly at zero). Each case
    // has one stage alone on the far side (or exactly at zero), with
    // |v| < 1 there, so that a flag that misses one stage, or reads
    // `s + v` for `s v`, or `<=` for `<`, gives another answer. Found by
    // a search over dyadic values; the signs are checked below on the
    // transcription, not taken from the code under test.
    type Case = (f64, f64, [f64; 4], f64, f64, [i8; 3]);
    let cases: [Case; 7] = [
        (0.0, 1.0, [0.0, 0.0, 0.5, 1.625], -1.125, 1.0, [-1, 1, 1]),
        (0.75, 0.0, [0.0, -2.9375, 0.0, 0.0], 4.0, 1.0, [1, -1, 1]),
        (0.25, 0.0, [0.0, 0.0625, 0.0, 0.0], -0.0625, 1.0, [1, 1, -1]),
        (0.25, 0.0, [0.0, -0.9375, 0.0, 0.0], 1.9375, 1.0, [1, 1, 1]),
        // Moving backwards (s = -1), a stage exactly at +0.0.
        (
            0.0,
            7.3125,
            [0.0, -1.798828125, 0.3125, -1.875],
            1.3125,
            -1.0,
            [0, 1, 1],
        ),
        (4.0, 0.0, [0.0, -0.125, 0.0, 0.0], -0.75, -1.0, [1, 0, 1]),
        (0.0, 0.0, [0.0, -1.9375, 0.0, 0.0], 1.9375, -1.0, [1, 1, 0]),
    ];
    for (b, k, y, tau, s, signs) in cases {
        let m = linear_model(b, k);
        let (v, end) = stage_velocities(b, k, y, tau, 1.0);
        for i in 0..3 {
            let sv = s * v[i];
            let sign = if sv > 0.0 {
                1
            } else if sv < 0.0 {
                -1
            } else {
                0
            };
            assert_eq!(sign, signs[i], "case {y:?} stage {i}: {v:?}");
            assert!(v[i].abs() < 1.0 || sign == 1, "{v:?}");
        }
        let crossed = signs.contains(&-1);
        let (out, stage) = m.rk4_flex(&y, s, tau, 1.0);
        assert_eq!(stage, crossed, "case {y:?}: stages {v:?}");
        // The step itself is the transcription's, to rounding (a few ulps
        // of the values, all below 10).
        for i in 0..4 {
            assert!((out[i] - end[i]).abs() <= 1e-14, "{out:?} {end:?}");
        }
    }
}

/// A flexible plant integrated by RK4 with `substeps` sub-steps.
fn rk4_plant(inertia: f64, friction: FrictionParams, mode: FlexibleMode, substeps: i64) -> Plant {
    build_plant(
        inertia,
        friction,
        PlantConfig {
            integrator: with_substeps(rk4_integrator(), substeps),
            flexible: Some(mode.config()),
            ..plant_config()
        },
    )
    .unwrap()
}

#[test]
fn a_stop_exactly_at_the_end_of_the_sub_step_leaves_the_motor_there_about_to_slip() {
    // Spring and damper switched off (K = D = 0), M = 1, beta = 1/2: the
    // motor (Jm = 1/2) slides backwards against Fc = 2 under tau = 6, a
    // constant acceleration a = (6 + 2) / (1/2) = 16, from v0 = -16 h: by
    // the closed form it stops exactly at t = h, at q = v0 h + a h^2 / 2,
    // and with tau = 6 > Fc it is about to slip forwards (docs/method.rst, "Discrete-time
    // semantics"): not stuck, friction at rest +Fc. h = 6 / 1024 makes every number
    // dyadic, so RK4 (exact on a constant acceleration) lands on v = 0.
    let f = FrictionParams::new(0.0, 2.0, 0.0, 0.0).unwrap();
    let mut p = rk4_plant(1.0, f, FlexibleMode::new(0.5, 10.0, 0.0).unwrap(), 1);
    p.model.stiffness = 0.0;
    p.model.damping = 0.0;
    let (h, a) = (6.0 / 1024.0, 16.0);
    let v0 = -a * h;
    p.state.y = [0.0, v0, 0.0, 0.25];
    p.step(6.0, h).unwrap();
    let q = v0 * h + 0.5 * a * h * h;
    // The closed form and RK4 are both exact here (dyadic, 20 bits); the
    // bound allows one rounding of |q| ~ 3e-4.
    assert!((p.position() - q).abs() <= 1e-19, "{}", p.position() - q);
    assert_eq!(p.velocity(), 0.0);
    // The link is a free mass (K = D = 0): ql = vl h.
    assert!((p.link_position() - 0.25 * h).abs() <= 1e-19);
    assert_eq!(p.link_velocity(), 0.25);
    assert!(!p.stuck());
    assert_eq!(p.friction(), 2.0);
}

/// The flexible joint of `p` (its inertias, spring, damper and friction)
/// with `tau` held over `t_end` from `y0`, by classical RK4 on `n` equal
/// steps, each stop and breakaway located by bisection (on a step length
/// from the start of the step, 60 halvings) and the stick/slip rule of
/// docs/method.rst ("Discrete-time semantics") applied there: the motor sticks at `v = 0`
/// while `|tau - tau_s| <= Fc + Fs (+ ripple)`, otherwise slips in the direction
/// of the net torque. Returns the state and whether the motor is stuck.
fn fine_reference(p: &Plant, y0: [f64; 4], tau: f64, t_end: f64, n: usize) -> ([f64; 4], bool) {
    let (jm, jl, k, d) = (
        p.motor_inertia(),
        p.link_inertia(),
        p.stiffness(),
        p.damping(),
    );
    let (fr, ripple) = (*p.friction_params(), *p.ripple());
    let rest = |q: f64| fr.breakaway() + ripple.value(q);
    let net = |y: &[f64; 4]| tau - (k * (y[0] - y[2]) - d * y[3]);
    // Sliding with sgn(v) frozen at s (so a step can reach past the stop).
    let slide = |y: [f64; 4], s: f64, h: f64| {
        let f = |y: [f64; 4]| {
            let spring = k * (y[0] - y[2]) + d * (y[1] - y[3]);
            let friction = fr.viscous() * y[1] + s * (fr.dry_magnitude(y[1]) + ripple.value(y[0]));
            [y[1], (tau - friction - spring) / jm, y[3], spring / jl]
        };
        rk4(y, h, f)
    };
    // The motor held at y[0]: only the link moves.
    let held = |y: [f64; 4], h: f64| {
        let f = |z: [f64; 4]| [0.0, 0.0, z[3], (k * (z[0] - z[2]) - d * z[3]) / jl];
        rk4(y, h, f)
    };
    let h = t_end / n as f64;
    let mut y = y0;
    for _ in 0..n {
        let mut left = h;
        for event in 0.. {
            assert!(event < 100, "reference: too many events");
            // The first t in (0, left] where `happened` holds, by bisection.
            let first = |happened: &dyn Fn(f64) -> bool| {
                let (mut lo, mut hi) = (0.0, left);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if happened(mid) {
                        hi = mid
                    } else {
                        lo = mid
                    }
                }
                hi
            };
            if y[1] == 0.0 && net(&y).abs() <= rest(y[0]) {
                let y1 = held(y, left);
                if net(&y1).abs() <= rest(y[0]) {
                    y = y1;
                    break;
                }
                let t = first(&|t| net(&held(y, t)).abs() > rest(y[0]));
                y = held(y, t);
                left -= t;
                continue;
            }
            let s = if y[1] == 0.0 {
                net(&y).signum()
            } else {
                y[1].signum()
            };
            let y1 = slide(y, s, left);
            if s * y1[1] > 0.0 {
                y = y1;
                break;
            }
            let t = first(&|t| s * slide(y, s, t)[1] <= 0.0);
            y = slide(y, s, t);
            y[1] = 0.0;
            left -= t;
        }
    }
    let stuck = y[1] == 0.0 && net(&y).abs() <= rest(y[0]);
    (y, stuck)
}

/// The link ringing against the held motor at `qm = 0` from
/// `x = ql - qm = x0`, `x' = 0` at `t = 0`, in closed form:
/// `x'' + 2 a x' + (K / Jl) x = 0`, `a = D / (2 Jl)`. Returns `(x, x')`.
fn ringing(p: &Plant, x0: f64, t: f64) -> (f64, f64) {
    let (jl, k, d) = (p.link_inertia(), p.stiffness(), p.damping());
    let a = d / (2.0 * jl);
    let wd = (k / jl - a * a).sqrt();
    let (e, c, s) = ((-a * t).exp(), (wd * t).cos(), (wd * t).sin());
    (
        e * (x0 * c + a * x0 / wd * s),
        e * (-(k / jl) * x0 / wd * s),
    )
}

#[test]
fn a_ringing_link_breaks_the_motor_away_where_the_closed_form_says() {
    // The motor held at 0 (Fc = Fs = 5 N m) by a link let go at
    // x0 = -6e-4 rad: tau - tau_s = tau + K x + D x' swings from
    // tau - 8.6 N m up to tau + 8.1 N m half a period later, so with
    // tau = 2.05 N m it first exceeds the friction at rest (10 N m) at a
    // t_b found on the closed form. The run starts at t_b - (2 + frac) h
    // (closed-form state), so the breakaway falls at `frac` of the third
    // sub-step; then the motor slips, stops, sticks and breaks away again
    // as the link rings on. Each step (one sub-step) is compared with the
    // fine reference from the same start: a late or early breakaway
    // changes the motor's velocity at the end of that step by order one
    // (it grows as (t - t_b)^2 from zero).
    let f = FrictionParams::new(0.0, 5.0, 5.0, 0.0).unwrap();
    let mode = FlexibleMode::new(0.3, 40.0, 0.02).unwrap();
    let (x0, tau, rest) = (-6e-4, 2.05, 10.0);
    // (sub-step h, fraction of the third sub-step where t_b falls, steps,
    // reference steps per step, tolerances on qm, vm, ql, vl). Measured
    // differences from the reference: with h = 1e-4 (w h = 0.03) up to
    // 2.8e-13 rad and 1.5e-10 rad/s on the motor, 3.8e-12 rad and
    // 1.4e-9 rad/s on the link (RK4's error on the ringing); with
    // h = 5e-7, 1.9e-25 rad and 2.1e-20 rad/s (motor speeds of 1e-11
    // rad/s), 3.3e-19 rad and 2.1e-17 rad/s (the rounding of ql ~ 6e-4).
    // The bounds are about three to five times those. A breakaway moved
    // to the end of its sub-step leaves the motor at rest there instead
    // (1e-6 rad/s with h = 1e-4); the small sub-step is where a time
    // tolerance of 1e-12 / h instead of 1e-12 h would be the whole step.
    let runs = [
        (1e-4, 0.3, 120, 100, [1e-12, 5e-10, 1.2e-11, 4.5e-9]),
        (1e-4, 0.8, 120, 100, [1e-12, 5e-10, 1.2e-11, 4.5e-9]),
        (5e-7, 0.6, 12, 20, [1e-24, 1e-19, 1e-18, 7e-17]),
    ];
    for (h, frac, steps, fine, tol) in runs {
        let mut p = rk4_plant(0.76, f, mode, 1);
        let (k, d) = (p.stiffness(), p.damping());
        let net = |t: f64| {
            let (x, xv) = ringing(&p, x0, t);
            tau + k * x + d * xv
        };
        let (mut lo, mut hi) = (0.0, 0.0);
        while net(hi) <= rest {
            lo = hi;
            hi += 1e-5;
            assert!(hi < 0.05, "no breakaway");
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if net(mid) <= rest {
                lo = mid
            } else {
                hi = mid
            }
        }
        let t0 = hi - (2.0 + frac) * h;
        let (x, xv) = ringing(&p, x0, t0);
        let start = [0.0, 0.0, x, xv];
        p.state.y = start;
        let mut want = start;
        let (mut changes, mut was_stuck) = (0, true);
        for n in 0..steps {
            p.step(tau, h).unwrap();
            let stuck;
            (want, stuck) = fine_reference(&p, want, tau, h, fine);
            let got = [
                p.position(),
                p.velocity(),
                p.link_position(),
                p.link_velocity(),
            ];
            assert_eq!(
                p.stuck(),
                stuck,
                "h {h} frac {frac} step {n}: {got:?} {want:?}"
            );
            assert_eq!(got[1] == 0.0, want[1] == 0.0, "h {h} step {n}");
            changes += (stuck != was_stuck) as usize;
            was_stuck = stuck;
            if n == 2 {
                assert!(!stuck && want[1] > 0.0, "breaks away in step 2");
            }
            if n < 2 {
                assert!(stuck && got[0] == 0.0 && got[1] == 0.0, "held before");
            }
            for i in 0..4 {
                assert!(
                    (got[i] - want[i]).abs() <= tol[i],
                    "h {h} frac {frac} step {n} y{i}: {:e}",
                    got[i] - want[i]
                );
            }
        }
        // The run covers the breakaway and a stop (stuck -> sliding ->
        // stuck) with h = 1e-4, the breakaway with h = 5e-7.
        assert!(changes >= if h < 1e-6 { 1 } else { 2 }, "{changes}");
    }
}

#[path = "flexible_sub_step_tests.rs"]
mod sub_step;
