//! Tests of the RK4 flexible joint's events inside a sub-step: a brief
//! excursion over the friction at rest, a dip of the motor velocity
//! through zero, a peak just below the friction at rest, a stop only the
//! end of the sub-step shows, and a slow reversal.

use super::*;

/// `K x + D x'` of `ringing`: the spring and damper torque's swing, whose
/// first maximum after `t = 0` (half a period on) is found by bisection on
/// its derivative `K x' + D x''`, `x'' = -2 a x' - (K / Jl) x`.
fn first_peak(p: &Plant, x0: f64) -> f64 {
    let (jl, k, d) = (p.link_inertia(), p.stiffness(), p.damping());
    let a = d / (2.0 * jl);
    let period = std::f64::consts::TAU / (k / jl - a * a).sqrt();
    let slope = |t: f64| {
        let (x, xv) = ringing(p, x0, t);
        k * xv + d * (-2.0 * a * xv - k / jl * x)
    };
    let (mut lo, mut hi) = (0.25 * period, 0.75 * period);
    assert!(slope(lo) > 0.0 && slope(hi) < 0.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if slope(mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

/// The torque `tau` that brings `tau - tau_s` of the ringing link (from
/// `x0`) to `peak` at its first maximum, and the start `t0` of a sub-step
/// of `h` centred on that maximum: `(tau, t0)`.
fn peak_in_the_middle(p: &Plant, x0: f64, peak: f64, h: f64) -> (f64, f64) {
    let tp = first_peak(p, x0);
    let (x, xv) = ringing(p, x0, tp);
    (peak - (p.stiffness() * x + p.damping() * xv), tp - 0.5 * h)
}

#[test]
fn a_brief_excursion_over_the_friction_at_rest_inside_a_sub_step_still_breaks_away() {
    // The ringing link of the test above, the torque set so that
    // tau - tau_s peaks 3e-4 N m (3e-5, 3e-6) over the friction at rest
    // (10 N m) at the middle of a sub-step of 1e-4 s, and is back below it
    // at both ends (closed form): the excursion, about 7e-5 s (2e-5,
    // 7e-6) wide, is seen only inside the sub-step. By the discrete-time semantics the
    // motor slips while |tau - tau_s| > rest: it creeps forward and stops again. Checked
    // against the fine reference (1e-6 s steps see the whole excursion).
    let f = FrictionParams::new(0.0, 5.0, 5.0, 0.0).unwrap();
    let mode = FlexibleMode::new(0.3, 40.0, 0.02).unwrap();
    let (x0, rest, h) = (-6e-4, 10.0, 1e-4);
    for excess in [3e-4, 3e-5, 3e-6] {
        let mut p = rk4_plant(0.76, f, mode, 1);
        let (tau, t0) = peak_in_the_middle(&p, x0, rest + excess, h);
        let swing = |t: f64| {
            let (x, xv) = ringing(&p, x0, t);
            p.stiffness() * x + p.damping() * xv
        };
        assert!(tau + swing(t0) < rest && tau + swing(t0 + h) < rest);
        let (x, xv) = ringing(&p, x0, t0);
        let start = [0.0, 0.0, x, xv];
        p.state.y = start;
        let mut want = start;
        for n in 0..3 {
            p.step(tau, h).unwrap();
            let stuck;
            (want, stuck) = fine_reference(&p, want, tau, h, 100);
            if n == 0 {
                assert!(want[0] > 0.0, "the reference slips: {want:?}");
            }
            eprintln!(
                "EXC {excess} {n} {:e} {:e} {:e} {:e} | {want:?}",
                p.position() - want[0],
                p.velocity() - want[1],
                p.link_position() - want[2],
                p.link_velocity() - want[3]
            );
            assert_eq!((p.stuck(), p.velocity() == 0.0), (stuck, want[1] == 0.0));
            // The creep is 1.5e-12 rad, at up to 2.1e-8 rad/s; measured
            // differences from the reference up to 4.8e-16 rad (3e-4 of it),
            // 3.1e-12 rad/s, and 7.7e-15 rad, 2.3e-11 rad/s on the link; the
            // bounds are about three to ten times those. Missing the
            // excursion (no creep at all) is off by the whole creep.
            assert!(
                (p.position() - want[0]).abs() <= 3e-3 * want[0].abs(),
                "step {n}: {:e} vs {:e}",
                p.position(),
                want[0]
            );
            assert!((p.velocity() - want[1]).abs() <= 3e-11, "step {n}");
            assert!((p.link_position() - want[2]).abs() <= 3e-14, "step {n}");
            assert!((p.link_velocity() - want[3]).abs() <= 1e-10, "step {n}");
        }
    }
}

#[test]
fn a_dip_of_the_motor_velocity_through_zero_inside_a_sub_step_is_a_stop() {
    // The motor slides forward slowly (Fc = 0.1 N m, tau = 0) while the
    // link, 0.1 rad/s faster, slackens the spring: the motor's velocity
    // has a trough at the middle of the sub-step, 1e-6 rad/s below zero,
    // and is positive at both ends. It must stop there (docs/method.rst, "Discrete-time
    // semantics"), stick while |tau - tau_s| <= Fc, and slip forward again when the
    // spring has slackened past -Fc: at the end of the sub-step its
    // velocity is about 1e-6 rad/s above what sliding through the trough
    // would give. Compared with the fine reference.
    let f = FrictionParams::new(0.0, 0.1, 0.0, 0.0).unwrap();
    let mode = FlexibleMode::new(0.3, 40.0, 0.02).unwrap();
    let mut p = rk4_plant(0.76, f, mode, 1);
    let (jm, k, d) = (p.motor_inertia(), p.stiffness(), p.damping());
    let (h, vl, v_min, tau, fc) = (1e-4, 0.1, -1e-6, 0.0, 0.1);
    // v(t) ~ v_min + c (t - h/2)^2 with c = K (vl - vm) / (2 Jm); the
    // spring torque reaches tau - Fc at t = h/2.
    let c = k * vl / (2.0 * jm);
    let v0 = v_min + c * 0.25 * h * h;
    let ts0 = tau - fc + k * (vl - v0) * 0.5 * h;
    let ql = -(ts0 - d * (v0 - vl)) / k;
    let start = [0.0, v0, ql, vl];
    // The scenario, on the reference in steps of h / 100: the motor is at
    // rest somewhere inside the first sub-step, moving at both ends.
    let mut y = start;
    let mut rested = false;
    for _ in 0..100 {
        y = fine_reference(&p, y, tau, 0.01 * h, 1).0;
        rested |= y[1] == 0.0;
    }
    assert!(rested && y[1] > 0.0, "{y:?}");
    p.state.y = start;
    let mut want = start;
    for n in 0..5 {
        p.step(tau, h).unwrap();
        let stuck;
        (want, stuck) = fine_reference(&p, want, tau, h, 100);
        assert_eq!((p.stuck(), p.velocity() == 0.0), (stuck, want[1] == 0.0));
        // Measured differences from the reference over the five steps
        // (the motor speeding up to 2.7e-4 rad/s): up to 8.0e-14 rad and
        // 5.4e-12 rad/s, the link 1.9e-13 rad and 1.3e-11 rad/s; the bounds
        // are about three times those, far below the 1e-6 rad/s of
        // sliding through the trough.
        let got = [
            p.position(),
            p.velocity(),
            p.link_position(),
            p.link_velocity(),
        ];
        for (i, tol) in [(0, 2.5e-13), (1, 1.6e-11), (2, 6e-13), (3, 4e-11)] {
            assert!(
                (got[i] - want[i]).abs() <= tol,
                "step {n} y{i}: {:e}",
                got[i] - want[i]
            );
        }
    }
}

#[test]
fn a_peak_just_below_the_friction_at_rest_inside_a_sub_step_holds() {
    // As above with tau - tau_s peaking 1e-4 N m *below* the friction at
    // rest at the middle of the sub-step (closed form): the motor must
    // hold (docs/method.rst, "Discrete-time semantics"), however an RK4 stage estimates
    // the net torque on the way (the Euler half step overshoots the link's position at a
    // peak by about K (h/2)^2 |x''| / 2 ~ 7e-4 N m). The link rings on as
    // the damped oscillator of the closed form.
    let f = FrictionParams::new(0.0, 5.0, 5.0, 0.0).unwrap();
    let mode = FlexibleMode::new(0.3, 40.0, 0.02).unwrap();
    let (x0, rest, h, excess) = (-6e-4, 10.0, 1e-4, -1e-4);
    let mut p = rk4_plant(0.76, f, mode, 1);
    let (tau, t0) = peak_in_the_middle(&p, x0, rest + excess, h);
    let (x, xv) = ringing(&p, x0, t0);
    p.state.y = [0.0, 0.0, x, xv];
    for n in 1..=3 {
        p.step(tau, h).unwrap();
        assert!(p.stuck() && p.position() == 0.0 && p.velocity() == 0.0);
        let (x, xv) = ringing(&p, x0, t0 + n as f64 * h);
        // RK4 on the ringing (w h = 0.025; x ~ 6e-4 rad, x' up to
        // 0.15 rad/s): measured after steps 1, 2, 3 1.5e-15, 5.3e-15,
        // 1.2e-14 rad and 1.2e-11, 2.4e-11, 3.5e-11 rad/s, about linear in
        // n; the bounds are three times 1.2e-14 n / 3 rad and 1.2e-11 n
        // rad/s.
        let (q_tol, v_tol) = (1.2e-14 * n as f64, 3.6e-11 * n as f64);
        assert!(
            (p.link_position() - x).abs() <= q_tol,
            "{n}: {:e}",
            p.link_position() - x
        );
        assert!(
            (p.link_velocity() - xv).abs() <= v_tol,
            "{n}: {:e}",
            p.link_velocity() - xv
        );
    }
}

#[test]
fn a_stop_that_only_the_end_of_the_sub_step_shows_is_a_stop() {
    // The motor slides forward into a stop just before the end of the
    // sub-step (Fc = 5 N m, the spring at -1.4 N m, the link nearly at
    // rest): one RK4 step ends 4e-10 rad/s past zero while its stages y2,
    // y3, y4 all stay forward (y4 by about 8e-10 rad/s: a stage is only an
    // estimate; such a window was found by a search over start states).
    // The stop is real (the end has crossed), and there
    // |tau - tau_s| ~ 1.4 N m <= Fc: the motor sticks, velocity exactly 0
    // (docs/method.rst, "Discrete-time semantics"), as the fine reference says.
    let f = FrictionParams::new(0.0, 5.0, 0.0, 0.0).unwrap();
    let mode = FlexibleMode::new(0.3, 40.0, 0.02).unwrap();
    let mut p = rk4_plant(0.76, f, mode, 1);
    let (jm, jl, k, d) = (
        p.motor_inertia(),
        p.link_inertia(),
        p.stiffness(),
        p.damping(),
    );
    let (h, vl, ts0, tau) = (1e-4, 0.01, -1.4, 0.0);
    let start = |v0: f64| [0.0, v0, -(ts0 - d * (v0 - vl)) / k, vl];
    // RK4 with the friction frozen forward, transcribed: the stage
    // velocities and the end velocity.
    let frozen = |y: [f64; 4]| {
        let f = |y: [f64; 4]| {
            let spring = k * (y[0] - y[2]) + d * (y[1] - y[3]);
            [y[1], (tau - 5.0 - spring) / jm, y[3], spring / jl]
        };
        let at = |c: f64, dy: [f64; 4]| std::array::from_fn::<f64, 4, _>(|i| y[i] + c * dy[i]);
        let y2 = at(0.5 * h, f(y));
        let y3 = at(0.5 * h, f(y2));
        let y4 = at(h, f(y3));
        ([y2[1], y3[1], y4[1]], rk4(y, h, f)[1])
    };
    // The start speed where that step ends at -4e-10 rad/s, by bisection
    // (the end velocity grows with the start one).
    let (mut lo, mut hi) = (0.0, 1e-3);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if frozen(start(mid)).1 < -4e-10 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let y0 = start(hi);
    let (stages, end) = frozen(y0);
    assert!(
        stages.iter().all(|&v| v > 0.0) && end < 0.0,
        "{stages:?} {end:e}"
    );
    let (want, stuck) = fine_reference(&p, y0, tau, h, 100);
    assert!(stuck && want[1] == 0.0, "{want:?}");
    p.state.y = y0;
    p.step(tau, h).unwrap();
    assert!(p.stuck() && p.velocity() == 0.0, "{}", p.velocity());
    // The motor moves 3.4e-8 rad, the link 1e-4 rad; measured differences
    // from the reference 1.9e-15 rad, 4.5e-15 rad and 1.6e-13 rad/s on the
    // link; the bounds are about three times those.
    assert!(
        (p.position() - want[0]).abs() <= 6e-15,
        "{:e}",
        p.position() - want[0]
    );
    assert!((p.link_position() - want[2]).abs() <= 1.5e-14);
    assert!((p.link_velocity() - want[3]).abs() <= 5e-13);
}

#[test]
fn a_slow_reversal_is_timed_to_its_relative_tolerance() {
    // The motor at v0 = 1e-9 rad/s with the link along (spring relaxed,
    // 20 Hz), Coulomb Fc such that -2 Fc of torque stops it at about 0.6 h,
    // then slides it back; one sub-step of h = 1 ms. The spring curves the
    // velocity over the sub-step. Reference: the same classical RK4 step
    // transcribed here (`rk4`, eq. 13 with the two masses), its stop
    // bisected to the last bit, then RK4 from rest backwards over the rest.
    // Measured: bit-equal (the same operations); the bound is 1e-9 of the
    // end velocity, for the stop's time tolerance. The stop's velocity
    // tolerance is relative (1e-12 of the bracket's velocities, 1e-21 rad/s
    // here); an absolute 1e-12 rad/s (a start value s + v0) gives 1.2e-5.
    let (h, v0) = (1e-3, 1e-9);
    let jm = 0.38;
    let fc = v0 * jm / (3.0 * 0.6 * h);
    let f = FrictionParams::new(0.0, fc, 0.0, 0.0).unwrap();
    let mut p = rk4_plant(0.76, f, FlexibleMode::new(0.5, 20.0, 0.1).unwrap(), 1);
    let tau = -2.0 * fc;
    let y0 = [0.0, v0, 0.0, v0];
    p.state.y = y0;
    let (k, d, jl) = (p.stiffness(), p.damping(), p.link_inertia());
    assert_eq!(p.motor_inertia(), jm);
    let deriv = |s: f64| {
        move |y: [f64; 4]| {
            let spring = k * (y[0] - y[2]) + d * (y[1] - y[3]);
            [y[1], (tau - s * fc - spring) / jm, y[3], spring / jl]
        }
    };
    let (mut lo, mut hi) = (0.0, h);
    assert!(rk4(y0, h, deriv(1.0))[1] < 0.0);
    loop {
        let t = 0.5 * (lo + hi);
        if t <= lo || t >= hi {
            break;
        }
        if rk4(y0, t, deriv(1.0))[1] <= 0.0 {
            hi = t;
        } else {
            lo = t;
        }
    }
    assert!(hi > 0.5 * h && hi < 0.7 * h, "{hi}");
    let mut y_stop = rk4(y0, hi, deriv(1.0));
    y_stop[1] = 0.0;
    let want = rk4(y_stop, h - hi, deriv(-1.0));
    p.step(tau, h).unwrap();
    let got = [
        p.position(),
        p.velocity(),
        p.link_position(),
        p.link_velocity(),
    ];
    let err = (got[1] - want[1]).abs() / want[1].abs();
    assert!(err <= 1e-9, "{err:e}: {got:?} {want:?}");
}
