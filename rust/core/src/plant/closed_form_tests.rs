//! Tests of the flexible joint against closed forms: the two-mass joint
//! without friction, and the link ringing about a stuck motor until it
//! breaks the motor away.

use super::*;

use crate::plant::tests::{
    build_plant, plant_config, rk4_integrator, taylor_integrator, PlantConfig,
};

/// The two-mass joint without friction under a constant motor torque `tau`,
/// from rest with the spring relaxed, in closed form: the centre of mass
/// accelerates at `tau / M`; the deflection `d = qm - ql` obeys
/// `d'' + c d' + w^2 d = tau / Jm` with `w^2 = K (1/Jm + 1/Jl)`,
/// `c = D (1/Jm + 1/Jl)`, so `d = d_inf (1 - e^{-a t} (cos(w_d t) +
/// (a / w_d) sin(w_d t)))`, `a = c / 2`, `w_d = sqrt(w^2 - a^2)`,
/// `d_inf = tau / (Jm w^2)`. Returns `(qm, vm, ql, vl)` at `t`.
fn two_mass(jm: f64, jl: f64, k: f64, d: f64, tau: f64, v0: f64, t: f64) -> [f64; 4] {
    let m = jm + jl;
    let inv = 1.0 / jm + 1.0 / jl;
    let (w2, a) = (k * inv, 0.5 * d * inv);
    let wd = (w2 - a * a).sqrt();
    let d_inf = tau / (jm * w2);
    let (e, c, s) = ((-a * t).exp(), (wd * t).cos(), (wd * t).sin());
    let defl = d_inf * (1.0 - e * (c + a / wd * s));
    // d' = d_inf e^{-a t} (a^2 + w_d^2) / w_d sin(w_d t)
    let defl_rate = d_inf * e * (a * a + wd * wd) / wd * s;
    let (x, xv) = (v0 * t + 0.5 * tau / m * t * t, v0 + tau / m * t);
    [
        x + jl / m * defl,
        xv + jl / m * defl_rate,
        x - jm / m * defl,
        xv - jm / m * defl_rate,
    ]
}

#[test]
fn flexible_joint_without_friction_matches_the_two_mass_closed_form() {
    let none = FrictionParams::new(0.0, 0.0, 0.0, 0.0).unwrap();
    for (zeta, integrator) in [
        (0.0, rk4_integrator()),
        (0.05, rk4_integrator()),
        (0.0, taylor_integrator()),
        (0.05, taylor_integrator()),
    ] {
        let mode = FlexibleMode::new(0.3, 40.0, zeta).unwrap();
        let mut p = build_plant(
            0.76,
            none,
            PlantConfig {
                integrator: integrator.clone(),
                flexible: Some(mode.config()),
                velocity: 0.5,
                ..plant_config()
            },
        )
        .unwrap();
        let (jm, jl, k, d) = (
            p.motor_inertia(),
            p.link_inertia(),
            p.stiffness(),
            p.damping(),
        );
        let tau = 2.0;
        for step in 1..=200 {
            p.step(tau, 1e-3).unwrap();
            let want = two_mass(jm, jl, k, d, tau, 0.5, step as f64 * 1e-3);
            let got = [
                p.position(),
                p.velocity(),
                p.link_position(),
                p.link_velocity(),
            ];
            // Measured over the 0.2 s: RK4 on 10 sub-steps of 1e-4 s
            // (w h = 0.03) up to 1.1e-11 rad and 3.5e-9 rad/s, Taylor at
            // 1e-13 a step up to 6e-15 rad and 1.7e-12 rad/s; the bounds are
            // about three times those.
            let (q_tol, v_tol) = match integrator {
                IntegratorConfig::Rk4(_) => (3e-11, 1e-8),
                IntegratorConfig::Taylor(_) => (3e-14, 1e-11),
            };
            for (i, tol) in [(0, q_tol), (1, v_tol), (2, q_tol), (3, v_tol)] {
                assert!(
                    (got[i] - want[i]).abs() <= tol,
                    "{integrator:?} zeta {zeta} step {step} y{i}: {:e}",
                    got[i] - want[i]
                );
            }
            let spring = k * (want[0] - want[2]) + d * (want[1] - want[3]);
            // K times the position tolerances plus D times the velocity ones.
            let spring_tol = 2.0 * q_tol * k + 2.0 * v_tol * d;
            assert!(
                (p.spring_torque() - spring).abs() <= spring_tol,
                "{integrator:?} {step}: {:e}",
                p.spring_torque() - spring
            );
        }
    }
}

#[test]
fn a_stuck_motor_holds_while_the_link_rings_as_a_damped_oscillator() {
    // From 0.01 rad/s the motor stops within a few steps (Fc = Fs = 5 N m);
    // the spring torque (under 1 N m) stays within the friction at rest, so
    // it then holds while the link rings about it:
    // x = ql - qm, x'' + 2 a x' + (K / Jl) x = 0, a = D / (2 Jl).
    let f = FrictionParams::new(0.0, 5.0, 5.0, 0.0).unwrap();
    for (zeta, integrator) in [
        (0.0, rk4_integrator()),
        (0.1, rk4_integrator()),
        (0.0, taylor_integrator()),
        (0.1, taylor_integrator()),
    ] {
        let mut p = build_plant(
            0.76,
            f,
            PlantConfig {
                integrator: integrator.clone(),
                flexible: Some(FlexibleMode::new(0.3, 40.0, zeta).unwrap().config()),
                velocity: 0.01,
                ..plant_config()
            },
        )
        .unwrap();
        let mut steps = 0;
        while !p.stuck() {
            p.step(0.0, 1e-3).unwrap();
            steps += 1;
            assert!(steps < 20, "{integrator:?}: the motor never stopped");
        }
        let (jl, k, d) = (p.link_inertia(), p.stiffness(), p.damping());
        let (qm, x0, v0) = (
            p.position(),
            p.link_position() - p.position(),
            p.link_velocity(),
        );
        assert!(
            x0.abs() > 1e-7 || v0.abs() > 1e-5,
            "the link must be ringing"
        );
        let a = d / (2.0 * jl);
        let wd = (k / jl - a * a).sqrt();
        let mut worst = (0.0f64, 0.0f64);
        for n in 1..=300 {
            p.step(0.0, 1e-3).unwrap();
            let t = n as f64 * 1e-3;
            let (e, c, s) = ((-a * t).exp(), (wd * t).cos(), (wd * t).sin());
            let x = e * (x0 * c + (v0 + a * x0) / wd * s);
            let xv = e * (v0 * c - (a * v0 + k / jl * x0) / wd * s);
            assert!(
                p.stuck() && p.position() == qm && p.velocity() == 0.0,
                "{integrator:?} {n}"
            );
            worst.0 = worst.0.max((p.link_position() - qm - x).abs());
            worst.1 = worst.1.max((p.link_velocity() - xv).abs());
            // Holding: the friction is the net torque 0 - tau_s.
            let spring = k * (qm - p.link_position()) - d * p.link_velocity();
            assert!(
                (p.friction() - (0.0 - spring)).abs() <= 1e-9,
                "{integrator:?} {n}"
            );
        }
        // Measured over 0.3 s of a 4e-5 rad ringing: RK4 (10 sub-steps)
        // up to 9.9e-12 rad and 2.4e-9 rad/s, Taylor 1.6e-14 rad and
        // 4e-12 rad/s; the bounds are about three times those.
        let (q_tol, v_tol) = match integrator {
            IntegratorConfig::Rk4(_) => (3e-11, 8e-9),
            IntegratorConfig::Taylor(_) => (5e-14, 1.2e-11),
        };
        assert!(
            worst.0 <= q_tol && worst.1 <= v_tol,
            "{integrator:?} zeta {zeta}: {worst:?}"
        );
    }
}

#[test]
fn a_ringing_link_breaks_the_motor_away_in_the_step_the_closed_form_says() {
    // Stuck as above, then a torque of 9.7 N m against a friction at rest
    // of 10 N m: the motor breaks away at the first t where
    // tau - tau_s = tau + K x + D x' exceeds 10, x the damped ringing.
    let f = FrictionParams::new(0.0, 5.0, 5.0, 0.0).unwrap();
    for integrator in [rk4_integrator(), taylor_integrator()] {
        let mut p = build_plant(
            0.76,
            f,
            PlantConfig {
                integrator: integrator.clone(),
                flexible: Some(FlexibleMode::new(0.3, 40.0, 0.02).unwrap().config()),
                velocity: 0.01,
                ..plant_config()
            },
        )
        .unwrap();
        for _ in 0..20 {
            if !p.stuck() {
                p.step(0.0, 1e-3).unwrap();
            }
        }
        assert!(p.stuck(), "{integrator:?}: the motor never stopped");
        let (jl, k, d) = (p.link_inertia(), p.stiffness(), p.damping());
        let (x0, v0) = (p.link_position() - p.position(), p.link_velocity());
        let (a, tau) = (d / (2.0 * jl), 9.7);
        let wd = (k / jl - a * a).sqrt();
        let net = |t: f64| {
            let (e, c, s) = ((-a * t).exp(), (wd * t).cos(), (wd * t).sin());
            let x = e * (x0 * c + (v0 + a * x0) / wd * s);
            let xv = e * (v0 * c - (a * v0 + k / jl * x0) / wd * s);
            tau + k * x + d * xv
        };
        // The first crossing of 10 N m, on a 1 us grid then by bisection.
        let mut t = 0.0;
        while net(t + 1e-6) <= 10.0 {
            t += 1e-6;
            assert!(t < 0.1, "no breakaway");
        }
        let (mut lo, mut hi) = (t, t + 1e-6);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if net(mid) <= 10.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        let step_of_breakaway = (hi / 1e-3).floor() as usize;
        // Not within 1e-6 of a step boundary, so the step is unambiguous.
        let frac = hi / 1e-3 - step_of_breakaway as f64;
        assert!(frac > 1e-3 && frac < 1.0 - 1e-3, "{frac}");
        for n in 0..=step_of_breakaway {
            p.step(tau, 1e-3).unwrap();
            let held = n < step_of_breakaway;
            assert_eq!(
                p.stuck(),
                held,
                "{integrator:?} step {n} (breakaway at {hi:e} s)"
            );
        }
        assert!(p.velocity() > 0.0, "{integrator:?}: slips forward");
    }
}
