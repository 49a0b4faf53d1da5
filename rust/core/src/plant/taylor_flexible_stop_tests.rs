//! Tests of the flexible Taylor plant's stops and breakaways inside a
//! period: a spring-driven stop about to slip, breakaways from exactly the
//! friction at rest, by spring and damper together and of a fast undamped
//! link, and stops timed to their tolerance.

use super::*;

/// The spring-driven stop: the motor at 5 rad/s, the link behind it by
/// 20 / w rad on a stiff 400 Hz spring (B = 3.67, Fc = 7.91 N m, no
/// Stribeck term), pulled back to a stop about 0.15 ms in. The start state,
/// and the plant after a period of `dt` without torque from there.
fn spring_driven_stop() -> ([f64; 4], impl Fn(f64) -> Plant) {
    let params = FrictionParams::new(3.67, 7.91, 0.0, 0.0).unwrap();
    let mode = FlexibleMode::new(0.5, 400.0, 0.0).unwrap();
    let w = std::f64::consts::TAU * mode.free_frequency_hz();
    let y0 = [0.0, 5.0, -20.0 / w, 5.0];
    let run = move |dt: f64| {
        let mut p = plant(params, mode, 1e-13);
        put(&mut p, y0);
        p.step(0.0, dt).unwrap();
        p
    };
    (y0, run)
}

#[test]
fn a_period_ending_at_a_stop_about_to_slip_reports_the_friction_at_rest() {
    // Plant::friction at zero velocity about to slip is the friction at
    // rest in the direction of the net torque. The spring-driven stop of
    // the test above (5 rad/s pulled back, 0.15 ms in) with the period
    // ending at the stop: its length is found by halving between a period
    // still sliding forward at its end and one past the stop (slipping
    // back); a stop located at the very end leaves the motor at rest.
    let (_, run) = spring_driven_stop();
    let (mut lo, mut hi) = (1e-4, 2e-4);
    assert!(run(lo).velocity() > 0.0 && run(hi).velocity() < 0.0);
    let mut at_rest = None;
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        let p = run(mid);
        if p.velocity() == 0.0 {
            at_rest = Some(p);
            break;
        } else if p.velocity() > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let p = at_rest.expect("a period ending exactly at the stop");
    let net = 0.0 - p.spring_torque();
    assert!(net.abs() > 7.91 && !p.stuck());
    assert_eq!(p.friction(), net.signum() * 7.91);
}

#[test]
fn a_breakaway_from_exactly_the_friction_at_rest_is_at_once() {
    // Held at exactly the friction at rest (tau = Fc + Fs, the spring
    // relaxed) while the link moves ahead at 1e-3 rad/s: the spring adds
    // to the torque from the first instant, so the motor breaks away at
    // once (|tau - tau_s| > rest right after 0), as the fine reference
    // and the RK4 integrator have it. Located at the first of the eight
    // samples instead (1/8 of the period held), the motor is 2e-7 rad/s
    // (1.5 %) slow at the end of the 1 ms.
    let params = FrictionParams::paper();
    let mode = FlexibleMode::new(0.3, 40.0, 0.0).unwrap();
    let mut p = plant(params, mode, 1e-13);
    let y0 = [0.0, 0.0, 0.0, 1e-3];
    put(&mut p, y0);
    let tau = params.breakaway();
    assert_eq!((tau - p.model.spring(&y0)).abs(), p.model.rest(0.0));
    p.step(tau, 1e-3).unwrap();
    let got = state(&p);
    let want = reference(&p, y0, tau, 1e-3, 1e-7);
    // RK4 with 10 sub-steps agrees with the reference to 2e-15 rad and
    // 4e-13 rad/s; the bounds are 1e-13 rad and 1e-10 rad/s as above.
    assert_near(&got, &want, 1e-13, 1e-10, "");
}

#[test]
fn a_breakaway_driven_by_spring_and_damper_together_is_found() {
    // Critically damped link (zeta 1) moving at 1e-2 rad/s with the
    // deflection chosen so that its acceleration is K vl / D: the spring
    // and damper torques K vl and D al then change at the same rate, the
    // net torque rises at 2 K vl = 288 N m/s from 0.06 N m below the
    // friction at rest, and the motor breaks away 0.2 ms into the period
    // of 0.5 ms.
    let params = FrictionParams::paper();
    let mode = FlexibleMode::new(0.3, 40.0, 1.0).unwrap();
    let mut p = plant(params, mode, 1e-13);
    let (k, d, jl) = (p.stiffness(), p.damping(), p.link_inertia());
    let vl = 1e-2;
    // Jl al = K (qm - ql) - D vl = K vl Jl / D, qm = 0.
    let ql = -(vl * jl / d + d * vl / k);
    let y0 = [0.0, 0.0, ql, vl];
    let rest = params.breakaway();
    let tau = rest - 0.06 + p.model.spring(&y0);
    put(&mut p, y0);
    p.step(tau, 5e-4).unwrap();
    let got = state(&p);
    let want = reference(&p, y0, tau, 5e-4, 1e-7);
    assert!(
        want[0] > 0.0 && want[1] > 0.0,
        "the reference slips: {want:?}"
    );
    // The bounds of the breakaway tests above; missing the breakaway
    // leaves the motor at rest for the whole period instead.
    assert_near(&got, &want, 1e-13, 1e-10, "");
}

#[test]
fn a_breakaway_of_an_undamped_link_moving_fast_is_found() {
    // Undamped link at 0.1 rad/s, deflected by Jl vl (its acceleration
    // -K vl = -1440 rad/s^2): the net torque K (ql - qm) + tau rises by
    // K (vl t - 720 t^2) from 0.03 N m below the friction at rest, a
    // breakaway 26 us into the period of 50 us (the net torque's first
    // two terms K h vl = 0.072 N m and -0.026 N m).
    let params = FrictionParams::paper();
    let mode = FlexibleMode::new(0.3, 40.0, 0.0).unwrap();
    let mut p = plant(params, mode, 1e-13);
    let (vl, jl) = (0.1, p.link_inertia());
    let y0 = [0.0, 0.0, jl * vl, vl];
    let rest = params.breakaway();
    let tau = rest - 0.03 + p.model.spring(&y0);
    put(&mut p, y0);
    p.step(tau, 5e-5).unwrap();
    let got = state(&p);
    let want = reference(&p, y0, tau, 5e-5, 1e-8);
    assert!(
        want[0] > 0.0 && want[1] > 0.0,
        "the reference slips: {want:?}"
    );
    // As above.
    assert_near(&got, &want, 1e-13, 1e-10, "");
}

#[test]
fn a_stop_just_before_the_end_of_the_period_is_located_to_its_tolerance() {
    // The spring-driven stop above (0.15 ms into the period) with the
    // period a hundred-millionth longer than the one ending exactly at
    // the stop: the motor's velocity at the end is only -5e-8 rad/s, the
    // stop is in the last of the eight samples and the rest of the period
    // is a slip back of 1.5 ps. Reference: the fine integration.
    let (y0, run) = spring_driven_stop();
    let (mut lo, mut hi) = (1e-4, 2e-4);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if run(mid).velocity() > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let dt = hi * (1.0 + 1e-8);
    let p = run(dt);
    let got = state(&p);
    let want = reference(&p, y0, 0.0, dt, dt / 20000.0);
    // Measured 1.3e-17 rad and 2e-11 rad/s (the velocity's error is the
    // located stop's, 1e-12 of the velocity change over the bracket, 0.5
    // rad/s, times the slope ratio); the bounds are 1e-13 rad and 1e-10
    // rad/s. A stop located only to 1e-12 of 1/|v(1)| (a bracket value
    // of s/v) is 1.5e-9 rad/s off.
    assert_near(&got, &want, 1e-13, 1e-10, "");
}

#[test]
fn a_slow_stop_early_in_an_expansion_is_timed_to_its_relative_tolerance() {
    // The motor at v0 = 1e-6 rad/s (spring relaxed, link along) under a
    // torque of -2 Fc with Fc = 2e-3 N m: it stops at about 0.06 ms, in the
    // first eighth of the period's one expansion, and slips back for the
    // rest of the 1 ms period. The end state carries the stop's time:
    // against the fine reference (RK4 on 5e-8 s, the stop bisected to
    // 1e-15 s) measured 4e-20 rad and 1e-15 rad/s; the bounds are 1e-18 rad
    // and 2e-14 rad/s. The stop's velocity tolerance is relative, 1e-12 of
    // the bracket's velocities (~1e-18 rad/s); an absolute 1e-12 rad/s (a
    // start value 1 + v0) gives 1.2e-16 rad and 1.7e-13 rad/s, one relative
    // to 1/|v0| = 1e6 gives 5e-11 rad and 7e-8 rad/s.
    let params = FrictionParams::new(0.0, 2e-3, 0.0, 0.0).unwrap();
    let mode = FlexibleMode::new(0.5, 400.0, 0.2).unwrap();
    let (v0, tau, dt) = (1e-6, -4e-3, 1e-3);
    let y0 = [0.0, v0, 0.0, v0];
    let mut p = plant(params, mode, 1e-16);
    put(&mut p, y0);
    p.step(tau, dt).unwrap();
    let got = state(&p);
    let want = reference(&p, y0, tau, dt, dt / 20000.0);
    assert!(got[1] < -1e-6, "slides back: {got:?}");
    assert_near(&got, &want, 1e-18, 2e-14, "");
}

#[test]
fn a_spring_driven_stop_from_fast_sliding_sees_the_stribeck_rise() {
    // The spring-driven stop above (the motor at 5 rad/s pulled back by a
    // stiff 400 Hz spring, stopping 0.15 ms in and slipping back) with the
    // paper's friction and its Stribeck term: at 5 rad/s exp(-Ft v^2)
    // underflows to 0, so the series of E over the expansion from there is
    // all zeros, yet E rises to 1 as the motor stops (about -3e4 rad/s^2).
    // Missed, the Stribeck torque of up to 5.27 N m over the last few
    // microseconds before the stop is some 5e-5 rad/s and 2e-8 rad.
    // Reference: the fine integration (RK4 steps of 1e-8 s on a motion of
    // 3550 rad/s and a Stribeck factor that changes over 0.1 rad/s, 3 us:
    // converged to 1e-14 rad and 1e-11 rad/s, as halving its step shows).
    // Bounds: each of the some tens of pieces meets `tol` in position
    // (module docs), the velocities w = 3550 rad/s times that, plus the
    // stop's location (1e-12 of the velocity change over the bracket).
    // Measured (motor) 3.9e-12 rad, 8.9e-8 rad/s at 1e-9 and 8.5e-16 rad,
    // 1.7e-11 rad/s at 1e-13; blind to E, 3.5e-9 rad and 6.2e-5 rad/s at
    // both.
    let params = FrictionParams::paper();
    let mode = FlexibleMode::new(0.5, 400.0, 0.0).unwrap();
    let w = std::f64::consts::TAU * mode.free_frequency_hz();
    let y0 = [0.0, 5.0, -20.0 / w, 5.0];
    let dt = 2e-4;
    let mut worst = [[0.0f64; 4]; 2];
    for (k, tol) in [1e-9, 1e-13].into_iter().enumerate() {
        let mut p = plant(params, mode, tol);
        put(&mut p, y0);
        p.step(0.0, dt).unwrap();
        let got = state(&p);
        let want = reference(&p, y0, 0.0, dt, dt / 20000.0);
        assert!(want[1] < 0.0, "the reference slips back: {want:?}");
        for i in 0..4 {
            worst[k][i] = (got[i] - want[i]).abs();
        }
        let q_tol = 100.0 * tol + 1e-14;
        assert!(
            worst[k][0].max(worst[k][2]) <= q_tol && worst[k][1].max(worst[k][3]) <= 1e4 * q_tol,
            "tol {tol:e}: {:?}",
            worst[k]
        );
    }
    // The error falls with the tolerance.
    assert!(worst[1][1] < worst[0][1].max(1e-11), "{worst:?}");
}
