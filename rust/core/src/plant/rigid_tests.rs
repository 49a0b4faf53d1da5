//! The rigid joint's sub-step against a plain transcription of RK4 with the
//! transcendentals from libm, the carried transcendentals against libm, and
//! stops that land exactly on a sub-step's end.

use super::*;

use crate::friction::FrictionParams;
use crate::plant::tests::{
    build_plant, plant_config, rk4_integrator, taylor_integrator, with_substeps, IntegratorConfig,
    Numbers, PlantConfig,
};

/// A model from `M, B, Fc, Fs, Ft, w, k = 2 pi / L, phi`.
#[allow(clippy::too_many_arguments)]
fn model(m: f64, b: f64, fc: f64, fs: f64, ft: f64, w: f64, k: f64, phi: f64) -> Model {
    Model {
        viscous: b,
        coulomb: fc,
        static_friction: fs,
        stribeck: ft,
        ripple_amplitude: w,
        wavenumber: k,
        ripple_phase: phi,
        inv_motor: 1.0 / m,
        inv_link: 0.0,
        stiffness: 0.0,
        damping: 0.0,
    }
}

/// A random model over the ranges the sub-step's shortcuts switch in:
/// ripple angles per sub-step from 1e-9 to 1e3 rad (series and libm),
/// Stribeck exponent changes from 0 to far past `EXP_SERIES_MAX`.
fn random_model(n: &mut Numbers) -> Model {
    let fc = n.log(0.1, 3.0);
    let fs = n.log(0.1, 3.0);
    let fs = n.pick(&[0.0, fs]);
    let w = n.sign() * n.next() * 0.9 * fc;
    let w = n.pick(&[0.0, w]);
    let mass = n.log(0.05, 2.0);
    let b = n.log(0.01, 50.0);
    let b = n.pick(&[0.0, b]);
    model(
        mass,
        b,
        fc,
        fs,
        n.log(1e-3, 1e6),
        w,
        n.log(1e-4, 1e4),
        n.sign() * n.next() * 4.0,
    )
}

/// Plain RK4 on `M v' = tau - B v - s (Fc + Fs exp(-Ft v^2) + w sin(k q +
/// phi))` (eq. 13 with `sgn(v)` frozen), libm for every transcendental.
/// Returns the end `(q, v)` and the stage velocities `v2, v3, v4`.
fn reference_rk4(m: &Model, q: f64, v: f64, s: f64, tau: f64, h: f64) -> ([f64; 2], [f64; 3]) {
    let accel = |q: f64, v: f64| {
        (tau - m.viscous * v
            - s * (m.coulomb
                + m.static_friction * (-m.stribeck * v * v).exp()
                + m.ripple_amplitude * (m.wavenumber * q + m.ripple_phase).sin()))
            * m.inv_motor
    };
    let a1 = accel(q, v);
    let (q2, v2) = (q + 0.5 * h * v, v + 0.5 * h * a1);
    let a2 = accel(q2, v2);
    let (q3, v3) = (q + 0.5 * h * v2, v + 0.5 * h * a2);
    let a3 = accel(q3, v3);
    let (q4, v4) = (q + h * v3, v + h * a3);
    let a4 = accel(q4, v4);
    (
        [
            q + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4),
            v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
        ],
        [v2, v3, v4],
    )
}

/// Scale of the accelerations of `m` at velocities up to `v`, for the
/// rounding bounds below.
fn accel_scale(m: &Model, tau: f64, v: f64, theta: f64) -> f64 {
    (tau.abs()
        + m.viscous * v
        + m.coulomb
        + m.static_friction * (1.0 + m.stribeck * v * v)
        + m.ripple_amplitude.abs() * (1.0 + theta.abs()))
        * m.inv_motor
}

/// One sub-step of `rk4_rigid` against [`reference_rk4`]: the end state,
/// the end point's transcendentals and the stage-crossing flag. Returns the
/// error in `v` over its bound and, when no stage velocity is within
/// rounding of zero, which stages crossed (bit i for stage i + 2).
///
/// Bound: a few rounding errors of each term, 64 eps times its scale; the
/// series are exact to rounding (EXP_SERIES_MAX, ROTATION_SERIES_MAX), libm
/// is used beyond, and the ripple angle's rounding is eps |k q + phi| (in
/// accel_scale).
fn check_sub_step(m: &Model, q: f64, v: f64, s: f64, tau: f64, h: f64) -> (f64, Option<usize>) {
    let eps = f64::EPSILON;
    let p0 = m.point(q, v);
    let (end, stage) = m.rk4_rigid(&p0, s, tau, h);
    let ([q1, v1], stages) = reference_rk4(m, q, v, s, tau, h);
    let vmax = stages
        .iter()
        .fold(v.abs().max(v1.abs()), |a, x| a.max(x.abs()));
    let theta = m.wavenumber * (q.abs() + h * vmax) + m.ripple_phase.abs();
    let a = accel_scale(m, tau, vmax, theta);
    let tol_v = 64.0 * eps * (v.abs() + h * a);
    let tol_q = 64.0 * eps * (q.abs() + h * vmax + h * h * a);
    let ctx = format!("{m:?} q {q} v {v} s {s} tau {tau} h {h}");
    assert!((end.v - v1).abs() <= tol_v, "{ctx}: v {} vs {v1}", end.v);
    assert!((end.q - q1).abs() <= tol_q, "{ctx}: q {} vs {q1}", end.q);
    // The end point's transcendentals, carried for the next sub-step.
    let at = m.point(end.q, end.v);
    let theta1 = (m.wavenumber * end.q + m.ripple_phase).abs();
    let tol_angle = 16.0 * eps * (1.0 + theta + theta1);
    assert!((end.sin - at.sin).abs() <= tol_angle, "{ctx}: sin");
    assert!((end.cos - at.cos).abs() <= tol_angle, "{ctx}: cos");
    let tol_exp = 32.0 * eps * (1.0 + m.stribeck * vmax * vmax) * at.stribeck_exp + 1e-300;
    assert!(
        (end.stribeck_exp - at.stribeck_exp).abs() <= tol_exp,
        "{ctx}: exp {} vs {}",
        end.stribeck_exp,
        at.stribeck_exp
    );
    // The flag: a stage velocity strictly on the other side of zero.
    // Cases with a stage within rounding of 0 are not compared.
    let pattern = stages.iter().all(|x| x.abs() > tol_v).then(|| {
        let crossed = stages.map(|x| s * x < 0.0);
        assert_eq!(stage, crossed.iter().any(|&c| c), "{ctx}: {stages:?}");
        crossed[0] as usize | (crossed[1] as usize) << 1 | (crossed[2] as usize) << 2
    });
    ((end.v - v1).abs() / tol_v, pattern)
}

#[test]
fn sub_step_equals_plain_rk4_with_libm() {
    // Over 4000 random models and states the carried transcendentals
    // (series rotations, exp from the previous stage) give the plain RK4's
    // end state and the same stage-crossing flag (check_sub_step).
    let mut n = Numbers(20261216);
    let mut patterns = [0usize; 8];
    let mut worst = 0.0f64;
    for _ in 0..4000 {
        let m = random_model(&mut n);
        let h = n.log(1e-6, 0.1);
        let q = n.sign() * n.log(1e-3, 10.0);
        let v = n.sign() * n.log(1e-5, 30.0);
        let s = if n.next() < 0.9 { sgn(v) } else { -sgn(v) };
        let tau = n.sign() * n.log(1e-2, 30.0);
        let (err, pattern) = check_sub_step(&m, q, v, s, tau, h);
        worst = worst.max(err);
        if let Some(i) = pattern {
            patterns[i] += 1;
        }
    }
    // Every combination of crossing stages occurred, including a stage alone.
    assert!(patterns.iter().all(|&c| c > 0), "{patterns:?}");
    assert!(worst < 1.0, "{worst}");
}

#[test]
fn sub_step_with_half_step_angles_near_one_and_two() {
    // The half-step ripple angle e = k (h/2) v is large (libm), while the
    // stage-4 and end rotations from theta0 + 2e stay small (series): e
    // around 2/3, 1 and 2, where a wrong stage-4 angle (k (q4 - q) - 2 / e
    // or - 2 + e for - 2 e) would also land in the series range.
    let m = model(0.5, 0.3, 1.0, 0.5, 10.0, 0.8, 1000.0, 0.3);
    let h = 1e-3;
    for e in [
        0.5,
        0.665,
        0.668,
        1.0,
        1.003,
        1.006,
        2.0,
        2.0 + 1.0 / 128.0,
        2.0 - 1.0 / 128.0,
        3.0,
    ] {
        let v = e / (m.wavenumber * 0.5 * h);
        for tau in [-3.0, 0.2, 3.0] {
            check_sub_step(&m, 0.7, v, 1.0, tau, h);
            check_sub_step(&m, -0.7, -v, -1.0, tau, h);
        }
    }
}

#[test]
fn stribeck_exp_and_rotation_near_a_point_equal_libm() {
    // `stribeck_exp_near` and `rotate_to` against libm at the new point,
    // from a point a little or far away (series and libm branches both),
    // to a few ulps of the result plus the rounding of libm's own argument
    // (eps Ft v^2, eps |k q + phi|).
    let eps = f64::EPSILON;
    let mut n = Numbers(7);
    let (mut series, mut far) = ([0usize; 2], [0usize; 2]);
    for case in 0..20000 {
        let ft = n.log(1e-3, 1e6);
        let k = n.log(1e-4, 1e4);
        let m = model(1.0, 0.0, 1.0, 1.0, ft, 0.5, k, n.sign() * n.next() * 4.0);
        let qp = n.sign() * n.log(1e-3, 10.0);
        let vp = n.sign() * n.log(1e-6, 30.0);
        let dv = n.sign() * n.log(1e-12, 60.0);
        let dq = n.sign() * n.log(1e-12, 60.0);
        let (q, v) = (qp + dq, vp + dv);
        let p = m.point(qp, vp);
        let at = m.point(q, v);
        let near = m.stribeck_exp_near(&p, v);
        let x = ft * v * v;
        let tol = 8.0 * eps * (1.0 + x) * at.stribeck_exp + 1e-300;
        assert!(
            (near - at.stribeck_exp).abs() <= tol,
            "case {case}: Ft {ft} from {vp} to {v}: {near} vs {}",
            at.stribeck_exp
        );
        let dx = (-ft * (v - vp) * (v + vp)).abs();
        series[(dx <= EXP_SERIES_MAX) as usize] += 1;
        let e = k * (q - qp);
        let (sin, cos) = m.rotate_to(p.sin, p.cos, e, q);
        let theta = (k * q + m.ripple_phase).abs() + (k * qp + m.ripple_phase).abs();
        let tol = 8.0 * eps * (1.0 + theta);
        assert!(
            (sin - at.sin).abs() <= tol,
            "case {case}: sin k {k} {qp} -> {q}"
        );
        assert!(
            (cos - at.cos).abs() <= tol,
            "case {case}: cos k {k} {qp} -> {q}"
        );
        far[(e.abs() <= ROTATION_SERIES_MAX) as usize] += 1;
    }
    // Both branches of each were taken many times.
    assert!(
        series.iter().chain(&far).all(|&c| c > 1000),
        "{series:?} {far:?}"
    );
}

#[test]
fn stage_flag_is_strict() {
    // Constant deceleration, dyadic numbers, every operation exact:
    // M = 1, no viscous, Stribeck or ripple, a = tau - Fc = -2^11 rad/s^2,
    // h = 2^-10 s, v = 1 rad/s. Stages: v2 = v3 = 1 + 2^-11 a = 0 and
    // v4 = 1 + 2^-10 a = -1 (crossed). With v = 2 the stage-4 velocity is
    // exactly 0 (touched, not crossed) and v2 = v3 = 1.
    let m = model(1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0);
    let (tau, h) = (1.0 - 2048.0, 2f64.powi(-10));
    let (_, stage) = m.rk4_rigid(&m.point(0.0, 1.0), 1.0, tau, h);
    assert!(stage);
    let (end, stage) = m.rk4_rigid(&m.point(0.0, 2.0), 1.0, tau, h);
    assert!(!stage, "a stage at exactly 0 has not crossed");
    assert_eq!(end.v, 0.0);
    // Sliding backwards (s = -1) with all stages negative has not crossed.
    let (end, stage) = m.rk4_rigid(&m.point(0.0, -2.0), -1.0, -tau, h);
    assert!(!stage);
    assert_eq!(end.v, 0.0);
    let (end, stage) = m.rk4_rigid(&m.point(0.0, -3.0), -1.0, -tau, h);
    assert!(!stage);
    assert_eq!(end.v, -1.0);
}

/// A rigid plant `M = 1` with Coulomb friction `fc` only, one sub-step per
/// step.
fn coulomb_plant(fc: f64, velocity: f64, integrator: IntegratorConfig) -> Plant {
    let params = FrictionParams::new(0.0, fc, 0.0, 0.0).unwrap();
    build_plant(
        1.0,
        params,
        PlantConfig {
            integrator: with_substeps(integrator.clone(), 1),
            velocity,
            ..plant_config()
        },
    )
    .unwrap()
}

#[test]
fn stop_exactly_at_the_sub_step_end_then_stick_or_slip() {
    // Under constant deceleration a = tau - Fc (M = 1, Fc = 2), RK4's end
    // velocity is v0 + (h/6)(6a); with v0 = -(h/6)(6a) it is exactly 0 at
    // the end of the sub-step: the stop is the sub-step's end, and the rest
    // of the step is empty. The joint then holds (|tau| <= Fc, friction
    // tau) or slips back (|tau| > Fc, friction sgn(tau) Fc) from rest at
    // q = v0 h + a h^2/2, and in the next step slides back at (tau + Fc) h.
    let (h, fc) = (1e-3, 2.0);
    for (tau, holds) in [(1.0, true), (-5.0, false)] {
        let a = tau - fc;
        let v0 = -(h / 6.0) * (6.0 * a);
        let mut p = coulomb_plant(fc, v0, rk4_integrator());
        p.step(tau, h).unwrap();
        let q_stop = v0 * h + 0.5 * a * h * h;
        assert_eq!(p.velocity(), 0.0, "tau {tau}");
        assert!(
            (p.position() - q_stop).abs() <= 4.0 * f64::EPSILON * q_stop,
            "tau {tau}"
        );
        assert_eq!(p.stuck(), holds, "tau {tau}");
        assert_eq!(p.friction(), if holds { tau } else { -fc }, "tau {tau}");
        p.step(tau, h).unwrap();
        if holds {
            assert_eq!((p.position(), p.velocity()), (q_stop, 0.0));
        } else {
            let v = (tau + fc) * h;
            assert!((p.velocity() - v).abs() <= 8.0 * f64::EPSILON * v.abs());
            assert!((p.position() - (q_stop + 0.5 * v * h)).abs() <= 8.0 * f64::EPSILON * q_stop);
        }
    }
}

#[test]
fn a_slow_stop_is_located_to_its_relative_tolerance() {
    // From v0 = 1e-9 rad/s under a Coulomb deceleration of v0 / (0.6 h)
    // (no torque) the joint stops at t = 0.6 h, at q = 0.3 v0 h, and holds.
    // RK4 is exact for a constant deceleration and the stop's velocity
    // tolerance is relative (1e-12 of the velocities at the bracket's ends,
    // 1e-21 rad/s here), so the position is exact to rounding: 16 eps
    // relative. (Near the stop the position hardly depends on its time; the
    // time is checked by a_slow_reversal_is_timed_to_its_relative_tolerance.)
    let (h, v0) = (1e-3, 1e-9);
    let fc = v0 / (0.6 * h);
    for integrator in [rk4_integrator(), taylor_integrator()] {
        let mut p = coulomb_plant(fc, v0, integrator.clone());
        p.step(0.0, h).unwrap();
        let q_stop = v0 * v0 / (2.0 * fc);
        assert_eq!(p.velocity(), 0.0, "{integrator:?}");
        assert!(p.stuck(), "{integrator:?}");
        let err = (p.position() - q_stop).abs() / q_stop;
        assert!(err <= 16.0 * f64::EPSILON, "{integrator:?}: {err:e}");
    }
}

#[test]
fn a_stop_rk4_stages_alone_see_is_found() {
    // A stiff viscous joint: h B / M = 3 on the sub-step, past RK4's
    // stability limit on the real axis (2.79). Without torque, from
    // v0 = Fc / B towards v_inf = -Fc / B (u = v0 - v_inf = 2 Fc / B) the
    // exact motion stops at t = (M/B) ln 2 = 0.23 h and holds. RK4 over the
    // whole sub-step ends at v_inf + u P(3) = 1.75 v0 (P the degree-4
    // Taylor polynomial of exp(-x)), the wrong side, but its stages go
    // negative and its value at h/2 is v_inf + u P(1.5) = -0.45 v0: the stop
    // is located there and the joint held, short of v0 h.
    let (m, b, fc) = (1.0, 3e4, 1.0);
    let (h, v0) = (1e-4, fc / b);
    let mm = model(m, b, fc, 0.0, 1.0, 0.0, 1.0, 0.0);
    let (end, stage) = mm.rk4_rigid(&mm.point(0.0, v0), 1.0, 0.0, h);
    assert!(stage && (end.v - 1.75 * v0).abs() < 1e-12 * v0, "{end:?}");
    let (mid, _) = mm.rk4_rigid(&mm.point(0.0, v0), 1.0, 0.0, 0.5 * h);
    assert!(mid.v < 0.0, "{mid:?}");
    let params = FrictionParams::new(b, fc, 0.0, 0.0).unwrap();
    for integrator in [rk4_integrator(), taylor_integrator()] {
        let mut p = build_plant(
            m,
            params,
            PlantConfig {
                integrator: with_substeps(integrator.clone(), 1),
                velocity: v0,
                ..plant_config()
            },
        )
        .unwrap();
        p.step(0.0, h).unwrap();
        assert_eq!(p.velocity(), 0.0, "{integrator:?}: located, not slid past");
        assert!(p.stuck(), "{integrator:?}");
        assert!(
            p.position() > 0.0 && p.position() < v0 * h,
            "{integrator:?}"
        );
    }
}

#[test]
fn a_stop_rounding_hides_from_the_stages_is_found() {
    // Under constant deceleration a = -Fc / M = -1 from v0 = h the stage-4
    // velocity v0 + h a is exactly 0 (not crossed), but RK4's weighted end
    // v0 + (h/6)(6a) rounds to -1.1e-19: the end alone says the joint
    // stopped. This h was found by a search for that rounding; the test
    // checks it. The stop must be located (at h, to rounding) and the
    // joint held (|tau| = 0 <= Fc), not left sliding at -1e-19 rad/s.
    let h = 0.000_748_735_706_474_149_8;
    let m = model(1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0);
    let (end, stage) = m.rk4_rigid(&m.point(0.0, h), 1.0, 0.0, h);
    assert!(!stage && end.v < 0.0, "{end:?}");
    let mut p = coulomb_plant(1.0, h, rk4_integrator());
    p.step(0.0, h).unwrap();
    assert_eq!(p.velocity(), 0.0);
    assert!(p.stuck());
    assert_eq!(p.friction(), 0.0);
    // Stopped at q = h^2 / 2 (the exact stop time is h).
    assert!((p.position() - 0.5 * h * h).abs() <= 4.0 * f64::EPSILON * h * h);
}

/// The first `t` in `(0, h]` where the velocity of [`reference_rk4`] over
/// `t` reaches zero, by bisection to the last bit.
fn reference_stop(m: &Model, v: f64, s: f64, tau: f64, h: f64) -> f64 {
    let (mut a, mut b) = (0.0, h);
    assert!(s * reference_rk4(m, 0.0, v, s, tau, h).0[1] <= 0.0);
    loop {
        let t = 0.5 * (a + b);
        if t <= a || t >= b {
            return b;
        }
        if s * reference_rk4(m, 0.0, v, s, tau, t).0[1] <= 0.0 {
            b = t;
        } else {
            a = t;
        }
    }
}

#[test]
fn a_slow_reversal_is_timed_to_its_relative_tolerance() {
    // From v0 = 1e-9 rad/s against viscous friction (B h / M = 0.1, so the
    // velocity is curved over the sub-step) and a torque twice Coulomb's,
    // the joint stops at about 0.6 h and slides back. The end velocity
    // depends on the stop time: against the bisected zero of a plain RK4
    // over the first piece, then a plain RK4 from rest backwards over the
    // rest, it agrees to 1e-9 relative (measured 2.2e-13). The stop's
    // velocity tolerance is 1e-12 of the bracket's velocities (a time error
    // of about 1e-12 h, 3e-12 of the end velocity); an absolute 1e-12 rad/s
    // gives 2.3e-5.
    let (h, v0, b) = (1e-3, 1e-9, 100.0);
    let fc = v0 / (1.8 * h);
    let tau = -2.0 * fc;
    let m = model(1.0, b, fc, 0.0, 1.0, 0.0, 1.0, 0.0);
    let t_stop = reference_stop(&m, v0, 1.0, tau, h);
    assert!(t_stop > 0.5 * h && t_stop < 0.7 * h, "{t_stop}");
    let ([q_stop, _], _) = reference_rk4(&m, 0.0, v0, 1.0, tau, t_stop);
    let ([q1, v1], _) = reference_rk4(&m, q_stop, 0.0, -1.0, tau, h - t_stop);
    let params = FrictionParams::new(b, fc, 0.0, 0.0).unwrap();
    let mut p = build_plant(
        1.0,
        params,
        PlantConfig {
            integrator: with_substeps(rk4_integrator(), 1),
            velocity: v0,
            ..plant_config()
        },
    )
    .unwrap();
    p.step(tau, h).unwrap();
    let err = (p.velocity() - v1).abs() / v1.abs();
    assert!(err <= 1e-9, "{err:e}");
    assert!((p.position() - q1).abs() <= 1e-9 * q1.abs());
}
