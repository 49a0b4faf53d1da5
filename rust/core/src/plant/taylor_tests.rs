//! Unit tests of `taylor.rs`.

use super::*;

use crate::friction::{FrictionParams, Ripple};
use crate::plant::tests::rk4;
use crate::plant::tests::{
    build_plant, plant_config, taylor_integrator, with_tolerance, PlantConfig,
};

pub(super) fn model(params: FrictionParams, ripple: Ripple) -> Model {
    build_plant(
        0.76,
        params,
        PlantConfig {
            integrator: taylor_integrator(),
            ripple_amplitude: Some(ripple.amplitude()),
            ripple_period: ripple.period(),
            ripple_phase: ripple.phase(),
            ..plant_config()
        },
    )
    .unwrap()
    .model
}

#[test]
fn stops_are_found_inside_the_step() {
    // Decelerating from 1e-3 rad/s under -20 N m: stops after ~ 3e-5 s.
    let m = model(FrictionParams::paper(), Ripple::none());
    let a = m.anchor(0.0, 1e-3);
    let x = m.expand_full(0.0, 1e-3, &a, 1.0, -20.0, 1e-3, 1e-13);
    let p = piece(&x, 1.0, 1e-3);
    assert!(p.stopped && p.v == 0.0);
    let t_stop = 1e-3 * 0.76 / (20.0 + 7.91);
    assert!(
        (p.length - t_stop).abs() < 1e-3 * t_stop,
        "{} {t_stop}",
        p.length
    );
    assert!(x.velocity(p.length / x.h) <= 1e-12);
}

// ---------------------------------------------------------------------
// Contracts of the pieces of the integrator, on crafted inputs, and the
// plant's period against closed forms and a fine reference integration.
// ---------------------------------------------------------------------

use crate::friction::friction_torque;

/// Eq. 13 as `friction_torque` writes it, by classical RK4 with `steps`
/// equal steps over `t` from `(q0, v0)` (sliding throughout).
pub(super) fn rk4_reference(
    m: &Model,
    q0: f64,
    v0: f64,
    tau: f64,
    t: f64,
    steps: usize,
) -> (f64, f64) {
    let params = FrictionParams::new(m.viscous, m.coulomb, m.static_friction, m.stribeck).unwrap();
    let ripple = if m.ripple_amplitude == 0.0 {
        Ripple::none()
    } else {
        Ripple::new(
            m.ripple_amplitude,
            std::f64::consts::TAU / m.wavenumber,
            m.ripple_phase,
        )
        .unwrap()
    };
    let accel = |q: f64, v: f64| (tau - friction_torque(v, q, &params, &ripple)) * m.inv_motor;
    let h = t / steps as f64;
    let (mut q, mut v) = (q0, v0);
    for _ in 0..steps {
        [q, v] = rk4([q, v], h, |[q, v]| [v, accel(q, v)]);
    }
    (q, v)
}

#[test]
fn anchor_from_is_libm_inside_its_ranges_and_none_outside() {
    // Documented: within |k (q - q0)| <= 1/2 and |Ft (v^2 - v0^2)| <= 1/16
    // the anchor is one short series from the origin's libm values, a few
    // ulps from libm at (q, v); outside them, None.
    let m = model(FrictionParams::paper(), Ripple::paper());
    // Ripple angles below 1 rad, so that libm's own rounding of its argument
    // k q + phi stays below an ulp of the result; q0 != 0 and v0 != 0 so
    // that the origin enters the differences.
    let (q0, v0) = (3e-5, 0.1);
    let origin = (q0, v0, m.anchor(q0, v0));
    let (de, dx) = (0.5 / m.wavenumber, 1.0 / 16.0 / m.stribeck);
    let mut inside = 0;
    for i in -12i32..=12 {
        for j in -12i32..=12 {
            // Up to 0.98 of either range inside, 1.1 and 1.2 of it outside
            // (off the edges, where rounding decides).
            let frac = |k: i32| k as f64 / 10.0 * if k.abs() <= 10 { 0.98 } else { 1.0 };
            let q = q0 + de * frac(i);
            let v = (v0 * v0 + dx * frac(j)).sqrt();
            let got = m.anchor_from(&origin, q, v);
            if i.abs() > 10 || j.abs() > 10 {
                assert!(got.is_none(), "{i} {j}");
                continue;
            }
            inside += 1;
            let a = got.unwrap_or_else(|| panic!("{i} {j}"));
            let libm = m.anchor(q, v);
            // "A few ulps": the series' own error (below an ulp), the
            // rotation's products and sum (an ulp or two) and libm's (under
            // an ulp), 4 ulps of 1 for sin and cos (magnitude <= 1) and 4
            // ulps of the Stribeck factor (seen: 0.5 and 0.8).
            let e = f64::EPSILON;
            assert!((a.sin - libm.sin).abs() <= 4.0 * e, "{i} {j} sin");
            assert!((a.cos - libm.cos).abs() <= 4.0 * e, "{i} {j} cos");
            assert!(
                (a.stribeck_exp - libm.stribeck_exp).abs() <= 4.0 * e * libm.stribeck_exp,
                "{i} {j} exp"
            );
        }
    }
    assert_eq!(inside, 21 * 21);
}

/// A Taylor plant of inertia `inertia` with `params`, no ripple, at
/// velocity `v0`.
fn plant(inertia: f64, params: FrictionParams, v0: f64) -> Plant {
    build_plant(
        inertia,
        params,
        PlantConfig {
            integrator: taylor_integrator(),
            velocity: v0,
            ..plant_config()
        },
    )
    .unwrap()
}

#[test]
fn a_stop_and_a_slip_back_in_one_period_match_the_closed_form() {
    // M v' = tau - B v - Fc sgn(v) from v0 > 0 under tau < -Fc: decays to
    // v = 0 at t1 = T ln((v0 - u1) / -u1), u1 = (tau - Fc)/B, T = M/B, then
    // slips back, v = u2 (1 - e^{-(t - t1)/T}), u2 = (tau + Fc)/B.
    let (m, b, fc, tau, v0, dt) = (0.76, 3.67, 2.64, -20.0, 1e-2, 1e-3);
    let mut p = plant(m, FrictionParams::new(b, fc, 0.0, 0.0).unwrap(), v0);
    let t = m / b;
    let (u1, u2) = ((tau - fc) / b, (tau + fc) / b);
    let t1 = t * ((v0 - u1) / -u1).ln();
    assert!(t1 > 0.0 && t1 < dt);
    let q1 = u1 * t1 + (v0 - u1) * t * -(-t1 / t).exp_m1();
    let r = dt - t1;
    let v = u2 * -(-r / t).exp_m1();
    let q = q1 + u2 * r + u2 * t * (-r / t).exp_m1();
    p.step(tau, dt).unwrap();
    // Linear motion: the series' terms fall as (dt/T)^n / n!, dt/T = 5e-3,
    // so both pieces are exact to rounding, and what is left is the stop
    // time's error, 1e-12 of the step (1e-15 s): times the velocities
    // (below 2e-2 rad/s) 2e-17 rad, times the acceleration (below 30
    // rad/s^2) 3e-14 rad/s. Seen: 1e-19 and 2e-16.
    assert!((p.position() - q).abs() <= 1e-16, "{:e}", p.position() - q);
    assert!((p.velocity() - v).abs() <= 5e-14, "{:e}", p.velocity() - v);
    assert!(!p.stuck());
    let friction = b * p.velocity() - fc;
    assert!((p.friction() - friction).abs() <= 1e-14 * fc);
}

#[test]
fn a_stop_that_sticks_holds_the_torque_from_that_period_on() {
    // M v' = -B v - Fc from v0 = 0.1: stops at t1 = T ln(1 + B v0/Fc) (27
    // ms) at q1 = T v0 - Fc t1/B, inside the first period of 0.1 s, and
    // holds there: stuck, the friction the torque it holds.
    let (m, b, fc, v0) = (0.76, 3.67, 2.64, 0.1);
    let mut p = plant(m, FrictionParams::new(b, fc, 0.0, 0.0).unwrap(), v0);
    let t = m / b;
    let t1 = t * (b * v0 / fc).ln_1p();
    let q1 = t * v0 - fc / b * t1;
    for tau in [0.0, 1.5] {
        p.step(tau, 0.1).unwrap();
        assert!(p.stuck() && p.velocity() == 0.0);
        assert_eq!(p.friction(), tau);
        // The documented local error, tol = 1e-13 on each of a few pieces
        // (the stop time's error, 1e-12 of a piece, meets a velocity near
        // zero and adds less); seen 1.5e-18.
        assert!(
            (p.position() - q1).abs() <= 1e-12,
            "{:e}",
            p.position() - q1
        );
    }
}

#[test]
fn a_stop_at_the_very_end_of_the_period_is_about_to_slip() {
    // M v' = tau - Fc (no viscous friction) with every number a power of
    // two: v = v0 + (tau - Fc) t / M reaches 0 exactly at dt = 1/16, where
    // |tau| > Fc: the joint is at rest, not stuck, and the friction is the
    // friction at rest in the direction it is about to slip, -Fc.
    let (m, fc, tau, v0, dt) = (1.0, 4.0, -12.0, 1.0, 0.0625);
    let mut p = plant(m, FrictionParams::new(0.0, fc, 0.0, 0.0).unwrap(), v0);
    p.step(tau, dt).unwrap();
    assert_eq!(p.velocity(), 0.0);
    assert_eq!(p.position(), v0 * dt + 0.5 * (tau - fc) / m * dt * dt);
    assert!(!p.stuck());
    assert_eq!(p.friction(), -fc);
    // The next period slips backwards from there.
    p.step(tau, dt).unwrap();
    assert!(p.velocity() < 0.0 && !p.stuck());
}

#[test]
fn a_long_period_across_the_ripple_matches_a_fine_reference() {
    // 0.5 to 1.1 rad/s for 10 ms across the paper's ripple (1e-3 rad): some
    // 50 radians of ripple phase, many shortened steps in one period.
    let mut p = build_plant(
        0.76,
        FrictionParams::paper(),
        PlantConfig {
            integrator: taylor_integrator(),
            velocity: 0.5,
            ripple_amplitude: Some(Ripple::paper().amplitude()),
            ripple_period: Ripple::paper().period(),
            ripple_phase: Ripple::paper().phase(),
            ..plant_config()
        },
    )
    .unwrap();
    let (tau, dt) = (8.0, 1e-2);
    let m = p.model;
    let (q, v) = rk4_reference(&m, 0.0, 0.5, tau, dt, 20_000);
    // The reference at half its steps agrees to 1e-15 rad and 1e-12 rad/s
    // (ripple phase 3e-3 rad per step): converged far below what follows.
    let (qh, vh) = rk4_reference(&m, 0.0, 0.5, tau, dt, 10_000);
    assert!((q - qh).abs() <= 1e-15 && (v - vh).abs() <= 1e-12);
    p.step(tau, dt).unwrap();
    // At most some 50 pieces (shortened to below a millisecond), each
    // within the tolerance 1e-13 rad in position and tol / h (h above
    // 5e-4 s) in velocity: 5e-12 rad and 1e-8 rad/s; seen 3e-16 and 6e-13.
    assert!((p.position() - q).abs() <= 5e-12, "{:e}", p.position() - q);
    assert!((p.velocity() - v).abs() <= 1e-8, "{:e}", p.velocity() - v);
}

#[test]
fn a_period_of_too_many_pieces_is_refused_and_leaves_the_state() {
    // 1 kN m for 1 s across the paper ripple (L = 1e-3 rad): the joint
    // reaches ~1e3 rad/s and each Taylor step covers a fraction of a ripple
    // period, far more than MAX_PIECES_PER_PERIOD pieces in the period. It
    // is refused with the documented error, and the plant keeps its state.
    let mut p = crate::plant::tests::paper_plant(PlantConfig {
        integrator: taylor_integrator(),
        ripple_amplitude: Some(
            Ripple::new(
                crate::preset::RIPPLE_AMPLITUDE,
                crate::preset::RIPPLE_PERIOD,
                crate::preset::RIPPLE_PHASE,
            )
            .unwrap()
            .amplitude(),
        ),
        ripple_period: Ripple::new(
            crate::preset::RIPPLE_AMPLITUDE,
            crate::preset::RIPPLE_PERIOD,
            crate::preset::RIPPLE_PHASE,
        )
        .unwrap()
        .period(),
        ripple_phase: Ripple::new(
            crate::preset::RIPPLE_AMPLITUDE,
            crate::preset::RIPPLE_PERIOD,
            crate::preset::RIPPLE_PHASE,
        )
        .unwrap()
        .phase(),
        ..plant_config()
    });
    p.step(1.0, 1e-3).unwrap();
    let before = (p.position(), p.velocity(), p.stuck(), p.friction());
    let e = p.step(1e3, 1.0).unwrap_err();
    assert_eq!(e, too_many_pieces());
    assert!(e.to_string().contains("more than 100000 steps"), "{e}");
    assert_eq!(
        (p.position(), p.velocity(), p.stuck(), p.friction()),
        before
    );
}

/// The rigid joint braked by `tau` from `v0` for `dt` (one period, the
/// paper's friction with its Stribeck term, no ripple) by the Taylor plant
/// at `tol`: its error against the fine RK4 reference of eq. 13.
fn braking_error(tau: f64, v0: f64, dt: f64, tol: f64) -> (f64, f64) {
    let mut p = build_plant(
        0.76,
        FrictionParams::paper(),
        PlantConfig {
            integrator: with_tolerance(taylor_integrator(), tol),
            velocity: v0,
            ..plant_config()
        },
    )
    .unwrap();
    let m = p.model;
    p.step(tau, dt).unwrap();
    let (q, v) = rk4_reference(&m, 0.0, v0, tau, dt, 40_000);
    assert!(p.velocity() > 0.0 && v > 0.0 && v < 0.05, "{v}");
    (p.position() - q, p.velocity() - v)
}

#[test]
fn a_hard_braking_from_fast_sliding_sees_the_stribeck_rise() {
    // -900 N m from 5 rad/s: about -1200 rad/s^2, to 0.02 rad/s in 4.1 ms.
    // At 5 rad/s exp(-Ft v^2) = exp(-1000) underflows to 0, so the series
    // of E over a step from there is all zeros, yet E rises to ~1 below
    // 0.2 rad/s: a Stribeck torque of up to Fs = 5.27 N m for the last
    // 0.2 ms, some 1e-3 rad/s and 1e-7 rad if it is missed. The
    // reference: RK4 steps of 1e-7 s (the Stribeck factor changes over
    // 0.1 rad/s, 8e-5 s; its error ~ (1e-7/8e-5)^4 of the motion, far
    // below what follows). Each of the pieces of the period meets `tol`
    // in position and tol / h in velocity; the period is some tens of
    // pieces of at least ~1e-5 s: 100 tol in position, 1e7 tol in
    // velocity, plus the rounding of a 1e-2 rad position (1e-17) and of
    // the velocity's fall of 5 rad/s (1e-15 per piece). Measured 1.2e-12
    // rad, 1.3e-7 rad/s at 1e-9 and 2e-17 rad, 1.3e-11 rad/s at 1e-13;
    // blind to E (E's series all zeros from 5 rad/s), 4.8e-8 rad and
    // 7.0e-4 rad/s at both.
    let (tau, v0, dt) = (-900.0, 5.0, 4.15e-3);
    let mut errs = [(0.0, 0.0); 2];
    for (k, tol) in [1e-9, 1e-13].into_iter().enumerate() {
        let (eq, ev) = braking_error(tau, v0, dt, tol);
        errs[k] = (eq, ev);
        assert!(
            eq.abs() <= 100.0 * tol + 1e-16 && ev.abs() <= 1e7 * tol + 1e-13,
            "tol {tol:e}: {eq:e} rad {ev:e} rad/s"
        );
    }
    // The error falls with the tolerance (a blind spot of the error
    // control would leave it the same at both).
    assert!(errs[1].0.abs() < errs[0].0.abs().max(1e-15), "{errs:?}");
}

#[test]
fn the_stribeck_sigma_brings_the_swing_within_its_room_and_no_further() {
    // Documented: sigma < 1 with Ft S(sigma) (2 |V_0| + S(sigma)) within
    // 0.8 of the room, S(sigma) = sum |V_i| sigma^i, the largest such to
    // the bisection's 1e-6 or so; infinity if the swing is within the room.
    // Velocity terms dominated by the first (a near-linear slowdown from
    // 5 rad/s, and from 1 rad/s where the room is n/4), by the last (a
    // series far from converged), and a swing within the room.
    let ft = 40.0;
    let swing = |v: &[f64], sigma: f64| {
        let s: f64 = (1..=MAX_ORDER)
            .map(|i| v[i].abs() * sigma.powi(i as i32))
            .sum();
        ft * s * (2.0 * v[0].abs() + s)
    };
    let mut cases = Vec::new();
    for (v0, v1, v20) in [(5.0, -5.0, 1e-9), (1.0, -1.0, 0.0), (1.0, 0.01, 1e6)] {
        let mut v = [0.0; FULL];
        v[0] = v0;
        v[1] = v1;
        v[2] = 1e-3;
        v[MAX_ORDER] = v20;
        cases.push(v);
    }
    for v in &cases {
        let room = stribeck_room(ft, v[0], MAX_ORDER);
        assert!(swing(v, 1.0) > room);
        let sigma = stribeck_sigma(ft, v);
        assert!(sigma > 0.0 && sigma < 1.0, "{sigma}");
        // Rounding of the sums: a few ulps of the bound.
        assert!(swing(v, sigma) <= 0.8 * room * (1.0 + 1e-12), "{v:?}");
        assert!(swing(v, sigma * 1.001) > 0.8 * room, "{v:?} {sigma}");
    }
    let mut slow = [0.0; FULL];
    (slow[0], slow[1], slow[2]) = (1e-3, 1e-4, 1e-6);
    assert_eq!(stribeck_sigma(ft, &slow), f64::INFINITY);
}

/// The rigid joint under `tau` from `v0` for `t` with the stick/slip rules
/// (no ripple), integrated independently: classical RK4 on a grid of `h`
/// with the friction's sign `s` frozen while sliding, a stop (`s v <= 0`
/// at the end of a grid step) bisected on the step length to 1e-15 s, then
/// a slip the way of the torque if it exceeds the friction at rest.
fn rk4_stick_slip(p: &FrictionParams, m: f64, tau: f64, v0: f64, t: f64, h: f64) -> (f64, f64) {
    let accel = |v: f64, s: f64| (tau - p.viscous() * v - s * p.dry_magnitude(v)) / m;
    // One RK4 step with the friction's sign frozen at s.
    let frozen = |(q, v): (f64, f64), s: f64, h: f64| {
        let [q1, v1] = rk4([q, v], h, |[_, v]| [v, accel(v, s)]);
        (q1, v1)
    };
    let mut y = (0.0, v0);
    for _ in 0..(t / h).round() as usize {
        let mut left = h;
        while left > 0.0 {
            let s = if y.1 != 0.0 {
                y.1.signum()
            } else if tau.abs() > p.breakaway() {
                tau.signum()
            } else {
                return y;
            };
            let y1 = frozen(y, s, left);
            if s * y1.1 > 0.0 {
                y = y1;
                break;
            }
            let (mut lo, mut hi) = (0.0, left);
            while hi - lo > 1e-15 {
                let mid = 0.5 * (lo + hi);
                if s * frozen(y, s, mid).1 <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            y = (frozen(y, s, hi).0, 0.0);
            left -= hi;
        }
    }
    y
}

#[test]
fn a_hard_braking_through_a_stop_and_a_slip_back_matches_a_fine_reference() {
    // The braking above for 5 ms: from 5 rad/s to a stop at 4.17 ms (the
    // Stribeck factor from exp(-1000) = 0 to 1 within the expansion that
    // ends there), then, 900 N m being far above the friction at rest, a
    // slip back to about -1 rad/s (E from 1 to 4e-18). Reference: RK4
    // steps of 1e-7 s as above, the stop to 1e-15 s. Bounds as above for
    // the pieces, plus the stop's location (1e-12 of a piece of ~1e-5 s,
    // times the acceleration 1200 rad/s^2: 1e-14 rad/s). Measured 1.1e-11
    // rad, 1.7e-8 rad/s at 1e-9 and 3e-16 rad, 4.3e-13 rad/s at 1e-13;
    // blind to E, 7.3e-7 rad and 8.1e-4 rad/s.
    let params = FrictionParams::paper();
    let (tau, v0, dt) = (-900.0, 5.0, 5e-3);
    let (q, v) = rk4_stick_slip(&params, 0.76, tau, v0, dt, 1e-7);
    assert!(v < -0.5, "{v}");
    let mut errs = [(0.0f64, 0.0f64); 2];
    for (k, tol) in [1e-9, 1e-13].into_iter().enumerate() {
        let mut p = plant(0.76, params, v0);
        p.tolerance = tol;
        p.step(tau, dt).unwrap();
        errs[k] = (p.position() - q, p.velocity() - v);
        let (eq, ev) = errs[k];
        assert!(
            eq.abs() <= 100.0 * tol + 1e-16 && ev.abs() <= 1e7 * tol + 1e-12,
            "tol {tol:e}: {eq:e} rad {ev:e} rad/s"
        );
    }
    assert!(errs[1].0.abs() < errs[0].0.abs().max(1e-15), "{errs:?}");
}

#[test]
fn the_stribeck_swing_bounds_the_exponents_change_and_is_tight() {
    // D = Ft S (2 |V_0| + S), S = sum_{i=1..=n} |V_i| bounds
    // |Ft (v(theta)^2 - v0^2)| over theta in [0, 1] for v(theta) = sum V_i
    // theta^i (|v - v0| <= S, |v + v0| <= 2 |v0| + S), and equals it at
    // theta = 1 when every term has v0's sign. Terms past n do not count.
    let ft = 40.0;
    let mut v = [0.0; FULL];
    for (i, t) in v.iter_mut().enumerate().take(9) {
        *t = if i % 3 == 1 { -1.0 } else { 0.5 } / (i + 1) as f64;
    }
    for n in [1, 4, 8] {
        let s: f64 = v[1..=n].iter().map(|x| x.abs()).sum();
        let d = stribeck_swing(ft, &v, n);
        assert!(
            (d - ft * s * (2.0 * v[0].abs() + s)).abs() <= 4.0 * f64::EPSILON * d,
            "{n}"
        );
        for k in 0..=100 {
            let theta = k as f64 / 100.0;
            let vt: f64 = (0..=n).rev().fold(0.0, |p, i| p * theta + v[i]);
            assert!(
                ft * (vt * vt - v[0] * v[0]).abs() <= d * (1.0 + 1e-12),
                "{n} {theta}"
            );
        }
    }
    let same_sign = [2.0, 0.5, 0.25, 0.125];
    let end: f64 = same_sign.iter().sum();
    assert_eq!(
        stribeck_swing(ft, &same_sign, 3),
        ft * (end * end - 4.0),
        "tight at theta = 1"
    );
    assert_eq!(stribeck_swing(ft, &[-2.0, -0.5, 9.0], 1), ft * 0.5 * 4.5);
}

#[test]
fn the_stribeck_room_is_a_quarter_per_order_or_up_to_a_negligible_factor() {
    // n / 4, or Ft v0^2 - 40 where E = exp(-Ft v^2) stays below e^-40 over
    // any swing up to it; the larger of the two. resolved: swing <= room.
    let ft = 40.0;
    for n in [3, 8, 20] {
        assert_eq!(stribeck_room(ft, 0.0, n), n as f64 / 4.0);
        assert_eq!(stribeck_room(ft, -0.5, n), n as f64 / 4.0);
    }
    // Ft v0^2 = 1000 at 5 rad/s: the room is 960.
    assert_eq!(stribeck_room(ft, 5.0, 20), 960.0);
    assert_eq!(stribeck_room(ft, -5.0, 8), 960.0);
    // Ft v0^2 = 42.5 (v0^2 = 1.0625): 2.5, below a quarter of 20, above 3/4.
    assert_eq!(stribeck_room(ft, 1.030_776_406_404_415, 20), 5.0);
    let r = stribeck_room(ft, 1.030_776_406_404_415, 3);
    assert!((r - 2.5).abs() < 1e-12, "{r}");
    // Resolved exactly up to the room, from either limit.
    let v = |v0: f64, v1: f64| {
        let mut v = [0.0; FULL];
        (v[0], v[1]) = (v0, v1);
        v
    };
    // v0 = 0, v1 = 0.25: D = Ft v1^2 = 2.5, over 8/4, exactly 10/4.
    assert!(!stribeck_resolved(ft, &v(0.0, 0.25), 8));
    assert!(stribeck_resolved(ft, &v(0.0, 0.25), 10));
    assert!(stribeck_resolved(ft, &v(0.0, 0.125), 3));
    // From 5 rad/s a swing of about 959 is within the room, 961 is not.
    let s_for = |d: f64| -5.0 + (25.0 + d / ft).sqrt();
    assert!(stribeck_resolved(ft, &v(5.0, -s_for(959.0)), 20));
    assert!(!stribeck_resolved(ft, &v(5.0, -s_for(961.0)), 20));
}
