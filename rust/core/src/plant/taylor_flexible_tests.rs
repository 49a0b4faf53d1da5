//! Unit tests of `taylor_flexible.rs`: the documented contracts of the
//! expansion's helpers on crafted terms, and long steps (shortened, with
//! stops and breakaways inside) against closed forms and a fine reference.

use super::*;

use crate::friction::FrictionParams;
use crate::plant::tests::rk4;
use crate::plant::tests::{
    build_plant, plant_config, taylor_integrator, with_tolerance, PlantConfig,
};
use crate::plant::FlexibleMode;

/// A flexible Taylor plant of total inertia 0.76 with `params`, `mode`.
fn plant(params: FrictionParams, mode: FlexibleMode, tolerance: f64) -> Plant {
    build_plant(
        0.76,
        params,
        PlantConfig {
            integrator: with_tolerance(taylor_integrator(), tolerance),
            flexible: Some(mode.config()),
            ..plant_config()
        },
    )
    .unwrap()
}

/// Put the plant at `y = [qm, vm, ql, vl]` (the spring as given, not
/// relaxed as `set_state` leaves it).
fn put(p: &mut Plant, y: [f64; 4]) {
    p.state.y = y;
    p.state.anchor = None;
    p.state.origin = None;
}

fn state(p: &Plant) -> [f64; 4] {
    p.state.y
}

/// `got` within `tol_q` of `want` in the positions (`y[0]`, `y[2]`) and
/// within `tol_v` in the velocities (`y[1]`, `y[3]`).
fn assert_near(got: &[f64; 4], want: &[f64; 4], tol_q: f64, tol_v: f64, what: &str) {
    for i in 0..4 {
        let tol = if i % 2 == 0 { tol_q } else { tol_v };
        assert!(
            (got[i] - want[i]).abs() <= tol,
            "{what} y{i}: {} {} ({:e})",
            got[i],
            want[i],
            got[i] - want[i]
        );
    }
}

/// Terms that are all non-zero and of mixed signs and sizes.
fn crafted(h: f64) -> FlexExpansion {
    let mut x = FlexExpansion {
        y: [[0.0; FULL]; 4],
        h,
    };
    for (c, terms) in x.y.iter_mut().enumerate() {
        for (i, t) in terms.iter_mut().enumerate() {
            let sign = if (i + c) % 3 == 0 { -1.0 } else { 1.0 };
            *t = sign * (1.0 + 0.1 * c as f64) * 0.7f64.powi(i as i32) * (1.0 + 0.01 * i as f64);
        }
    }
    x
}

#[test]
fn at_is_the_polynomial_of_every_term() {
    // FlexExpansion::at evaluates sum_i y[c][i] theta^i over all FULL
    // terms (index FULL - 1 = MAX_ORDER + 1 is the last position term of
    // a shortened step). Reference: the plain sum of powers; both are
    // sums of 22 terms of size <= 1.1, so they agree to 1e-14.
    let x = crafted(1e-3);
    for theta in [0.0, 0.3, 0.77, 1.0] {
        let got = x.at(theta);
        for (c, (g, terms)) in got.iter().zip(&x.y).enumerate() {
            let want: f64 = (0..FULL).map(|i| terms[i] * theta.powi(i as i32)).sum();
            assert!(
                (g - want).abs() <= 1e-14,
                "theta {theta} component {c}: {g} {want}"
            );
        }
    }
    // The highest term alone: its polynomial is t theta^(FULL - 1).
    let mut y = FlexExpansion {
        y: [[0.0; FULL]; 4],
        h: 1.0,
    };
    y.y[0][FULL - 1] = 1.0;
    assert_eq!(y.at(1.0)[0], 1.0);
    assert_eq!(y.at(0.5)[0], 0.5f64.powi(FULL as i32 - 1));
}

#[test]
fn curvature_sums_the_terms_from_the_second() {
    // The documented sum_{n >= 2} |terms_n|, summed here directly (22
    // terms below 1.1: 1e-14 covers the rounding of either order).
    let x = crafted(1e-3);
    for c in 0..4 {
        let want: f64 = (2..FULL).map(|i| x.y[c][i].abs()).sum();
        assert!((x.curvature(c) - want).abs() <= 1e-14, "{c}");
        assert!(want > 1.0);
    }
}

#[test]
fn finish_sets_the_last_position_terms() {
    // "The last position terms h V_n / (n + 1)", for each order n.
    for n in [MIN_ORDER, 7, MAX_ORDER] {
        let mut x = crafted(2.5e-3);
        finish(&mut x, n);
        for (q, v) in [(0, 1), (2, 3)] {
            let want = 2.5e-3 * x.y[v][n] / (n + 1) as f64;
            // One rounding each of h / (n + 1) and of the product.
            assert!(
                (x.y[q][n + 1] - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
                "n {n}: {} {want}",
                x.y[q][n + 1]
            );
        }
    }
}

/// Check the contract of `shorten` on `x`: term `i` of every component
/// scaled by `sigma^i`, `h` by `sigma < 1`, and the last two terms of both
/// velocities then within `tol`.
fn check_shorten(x: FlexExpansion, tol: f64) -> f64 {
    let mut s = x;
    s.shorten(tol);
    let sigma = s.h / x.h;
    assert!(sigma > 0.0 && sigma < 1.0, "sigma {sigma}");
    for c in 0..4 {
        assert_eq!(s.y[c][0], x.y[c][0]);
        for i in 1..FULL {
            let want = x.y[c][i] * sigma.powi(i as i32);
            // sigma^i by i multiplications, each within an ulp, against
            // powi: a few ulps of the term in all.
            assert!(
                (s.y[c][i] - want).abs() <= 1e-13 * want.abs(),
                "component {c} term {i}: {} {want}",
                s.y[c][i]
            );
        }
    }
    let n = MAX_ORDER;
    for v in [1, 3] {
        let last = s.h * (s.y[v][n - 1].abs() + s.y[v][n].abs());
        assert!(last <= tol, "velocity {v}: {last:e} > {tol:e}");
    }
    sigma
}

#[test]
fn shorten_scales_term_i_by_sigma_to_the_i_until_both_velocities_meet_tol() {
    // Last two terms of order 1 and the step of 1e-3: h (|V19| + |V20|)
    // is about 1e-6 and 1e-13 asks for a shorter step.
    let x = crafted(1e-3);
    check_shorten(x, 1e-13);
    // A long step whose tail exceeds 1 rad (last two terms of 2e3 and a
    // step of 1 s).
    let mut big = crafted(1.0);
    for c in 0..4 {
        for i in 0..FULL {
            big.y[c][i] *= 1e4;
        }
    }
    check_shorten(big, 1e-13);
    // A period of 1000 s whose last two velocity terms are about 1e6: the
    // tail h (|V19| + |V20|) is 1e9 rad, far more than h + |V19| + |V20|.
    let mut long = crafted(1e3);
    for c in 0..4 {
        for i in 0..FULL {
            long.y[c][i] *= 1e9;
        }
    }
    check_shorten(long, 1e-13);
    // Only the link velocity is large: it sets sigma.
    let mut link = crafted(1e-3);
    for i in 1..FULL {
        link.y[1][i] *= 1e-9;
    }
    check_shorten(link, 1e-13);
    // A velocity series with only odd terms (V20 = 0), and one with only
    // even terms (V19 = 0): a harmonic from a pure velocity or a pure
    // position. The other velocity is zero (a stuck motor).
    for parity in [0, 1] {
        let mut x = crafted(1e-3);
        for i in 1..FULL {
            x.y[1][i] = 0.0;
            if i % 2 == parity {
                x.y[3][i] = 0.0;
            }
        }
        check_shorten(x, 1e-13);
    }
}

/// The two-mass joint without friction under a constant motor torque
/// `tau`, in closed form from `(qm, vm, ql, vl) = (0, v0, -d0, v0)`: the
/// centre of mass `x` moves at `x'' = tau / M`; the deflection
/// `d = qm - ql` obeys `d'' + c d' + w^2 d = tau / Jm`, `w^2 = K (1/Jm +
/// 1/Jl)`, `c = D (1/Jm + 1/Jl)`, so with `a = c/2`, `w_d = sqrt(w^2 -
/// a^2)`, `u = d - d_inf`, `d_inf = tau / (Jm w^2)`:
/// `u = e^{-a t} (u0 cos(w_d t) + (u0' + a u0)/w_d sin(w_d t))`.
fn two_mass(p: &Plant, tau: f64, v0: f64, d0: f64, t: f64) -> [f64; 4] {
    let (jm, jl, k, d) = (
        p.motor_inertia(),
        p.link_inertia(),
        p.stiffness(),
        p.damping(),
    );
    let m = jm + jl;
    let inv = 1.0 / jm + 1.0 / jl;
    let (w2, a) = (k * inv, 0.5 * d * inv);
    let wd = (w2 - a * a).sqrt();
    let u0 = d0 - tau / (jm * w2);
    let (e, c, s) = ((-a * t).exp(), (wd * t).cos(), (wd * t).sin());
    let u = e * (u0 * c + a * u0 / wd * s);
    let du = e * (-u0 * (a * a + wd * wd) / wd * s);
    let defl = u + tau / (jm * w2);
    // The centre of mass starts at -Jl d0 / M.
    let x0 = -jl / m * d0;
    let (x, xv) = (x0 + v0 * t + 0.5 * tau / m * t * t, v0 + tau / m * t);
    [
        x + jl / m * defl,
        xv + jl / m * du,
        x - jm / m * defl,
        xv - jm / m * du,
    ]
}

#[test]
fn a_long_sliding_step_is_shortened_and_keeps_the_two_mass_closed_form() {
    // One period of 30 ms, 5.7 periods of the 160 Hz free-free mode: the
    // series over the whole period does not converge, so it is cut into
    // shortened pieces. Without friction the motion is the closed form
    // above; 4 rad/s keeps the motor sliding forward (the ringing's
    // velocity amplitude is under 1 rad/s).
    let none = FrictionParams::new(0.0, 0.0, 0.0, 0.0).unwrap();
    for zeta in [0.0, 0.05] {
        let mode = FlexibleMode::new(0.5, 113.0, zeta).unwrap();
        for tol in [1e-13, 1e-9] {
            let mut p = plant(none, mode, tol);
            let (v0, d0, tau) = (4.0, 1e-3, 3.0);
            put(&mut p, [0.0, v0, -d0, v0]);
            let mut worst = [0.0f64; 4];
            for n in 1..=3 {
                p.step(tau, 0.03).unwrap();
                let want = two_mass(&p, tau, v0, d0, 0.03 * n as f64);
                let got = state(&p);
                assert!(got[1] > 0.0);
                for i in 0..4 {
                    worst[i] = worst[i].max((got[i] - want[i]).abs());
                }
            }
            // Each piece meets `tol` on the position (module docs); the
            // 0.09 s are under 150 pieces of at least 0.6 ms, so the
            // positions within 150 tol plus the rounding of a 0.4 rad
            // position over them (1e-13). The velocities: the same
            // relative accuracy on a motion of w = 1000 rad/s, 1000 times
            // the position error.
            let q_tol = 150.0 * tol + 1e-13;
            assert!(
                worst[0].max(worst[2]) <= q_tol && worst[1].max(worst[3]) <= 1e3 * q_tol,
                "zeta {zeta} tol {tol:e}: {worst:?}"
            );
        }
    }
}

/// The link ringing about a stuck motor at `qm = 0`, undamped, from
/// `x = ql - qm = x0` at `vl = v0`: `x = x0 cos(w t) + v0/w sin(w t)`,
/// `w^2 = K / Jl`.
fn ringing(k: f64, jl: f64, x0: f64, v0: f64, t: f64) -> (f64, f64) {
    let w = (k / jl).sqrt();
    let (c, s) = ((w * t).cos(), (w * t).sin());
    (x0 * c + v0 / w * s, -x0 * w * s + v0 * c)
}

#[test]
fn a_long_stuck_step_rings_as_the_closed_form_from_a_pure_position_or_velocity() {
    // A stiff 200 Hz spring with the paper's friction at rest (7.91 N m):
    // a deflection of 1e-5 rad or a link velocity of 1.2e-2 rad/s is a
    // spring torque under 2 N m, so the motor holds while the link rings.
    // One period of 25 ms is 5 ring periods: shortened pieces. From a pure
    // position (or velocity) the first expansion's velocity terms are odd
    // (or even) only, so one of its last two vanishes exactly.
    let params = FrictionParams::paper();
    let mode = FlexibleMode::new(0.5, 200.0, 0.0).unwrap();
    for (x0, v0) in [(1e-5, 0.0), (0.0, 1.2e-2), (-7e-6, 5e-3)] {
        let mut p = plant(params, mode, 1e-13);
        put(&mut p, [0.0, 0.0, x0, v0]);
        let (k, jl) = (p.stiffness(), p.link_inertia());
        for n in 1..=2 {
            p.step(0.0, 0.025).unwrap();
            let (x, v) = ringing(k, jl, x0, v0, 0.025 * n as f64);
            let y = state(&p);
            assert!(p.stuck() && y[0] == 0.0 && y[1] == 0.0, "{x0} {v0}");
            // Each piece within 1e-13 rad (module docs); 50 ms of a
            // 1257 rad/s ringing are under 100 pieces (at least 0.5 ms
            // each, as the 20 terms of w h = 0.6 are below 1e-13):
            // 1e-11 rad, and w times that on the velocity.
            assert!(
                (y[2] - x).abs() <= 1e-11 && (y[3] - v).abs() <= 1.3e-8,
                "{x0} {v0} step {n}: {:e} {:e}",
                y[2] - x,
                y[3] - v
            );
        }
    }
}

/// The two-mass joint with the paper's stick/slip rules (docs/method.rst,
/// "Discrete-time semantics"; module docs) integrated independently: classical RK4 on a
/// fixed grid of `h`, the motor's friction `B v + (Fc + Fs exp(-Ft v^2)) s` with `s`
/// frozen while it slides; a stop (`s v <= 0` at the end of a grid step)
/// or a breakaway (`|tau - tau_s| > Fc + Fs` with the motor held) is
/// bisected on the step length to 1e-15 s and the rest of the step starts
/// from there. No ripple. Returns the state after `t_end`.
fn reference(p: &Plant, y0: [f64; 4], tau: f64, t_end: f64, h: f64) -> [f64; 4] {
    let (jm, jl, k, d) = (
        p.motor_inertia(),
        p.link_inertia(),
        p.stiffness(),
        p.damping(),
    );
    let f = *p.friction_params();
    let rest = f.breakaway();
    let spring = |y: &[f64; 4]| k * (y[0] - y[2]) + d * (y[1] - y[3]);
    // s = 0: the motor held (its velocity and acceleration zero).
    let deriv = |y: &[f64; 4], s: f64| {
        let ts = spring(y);
        let am = if s == 0.0 {
            0.0
        } else {
            (tau - f.viscous() * y[1] - s * f.dry_magnitude(y[1]) - ts) / jm
        };
        [y[1], am, y[3], ts / jl]
    };
    // One RK4 step with the friction's sign frozen at s.
    let frozen = |y: &[f64; 4], s: f64, h: f64| rk4(*y, h, |z| deriv(&z, s));
    let mut y = y0;
    for _ in 0..(t_end / h).round() as usize {
        let mut left = h;
        while left > 0.0 {
            let s = if y[1] != 0.0 {
                y[1].signum()
            } else {
                let net = tau - spring(&y);
                if net.abs() <= rest {
                    0.0
                } else {
                    net.signum()
                }
            };
            // Whether the piece of length t ends in an event.
            let event = |z: &[f64; 4]| {
                if s == 0.0 {
                    (tau - spring(z)).abs() > rest
                } else {
                    s * z[1] <= 0.0
                }
            };
            let y1 = frozen(&y, s, left);
            if !event(&y1) {
                y = y1;
                break;
            }
            let (mut lo, mut hi) = (0.0, left);
            while hi - lo > 1e-15 {
                let mid = 0.5 * (lo + hi);
                if event(&frozen(&y, s, mid)) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            y = frozen(&y, s, hi);
            if s != 0.0 {
                y[1] = 0.0;
            }
            left -= hi;
        }
    }
    y
}

#[test]
fn a_stop_inside_a_long_expansion_whose_ends_slide_fast_is_found() {
    // The paper's viscous friction and its breakaway 7.91 N m as Coulomb
    // friction (no Stribeck term: its series over a velocity swing of
    // 10 rad/s would cut the step short) and a stiff 400 Hz spring
    // (w = 3550 rad/s free free).
    // The motor at 5 rad/s with the link behind it by 5.6e-3 rad: the
    // spring pulls the motor back, its velocity about 5 - 10 sin(w t)
    // dips to -5 rad/s and is back above 3 rad/s 0.85 ms later. That
    // period is one expansion whose ends both slide
    // faster than 2 rad/s (its 20 terms of w h = 3 are 1e-11 rad, within
    // the tolerance 1e-9), with two stops inside (each followed by a slip
    // the other way, the spring torque being far above the friction at
    // rest). Reference: the fine integration with the stick/slip rules.
    let params = FrictionParams::new(3.67, 7.91, 0.0, 0.0).unwrap();
    let mode = FlexibleMode::new(0.5, 400.0, 0.0).unwrap();
    let mut p = plant(params, mode, 1e-9);
    let w = std::f64::consts::TAU * mode.free_frequency_hz();
    let d0 = 2.0 * 10.0 / w;
    let y0 = [0.0, 5.0, -d0, 5.0];
    put(&mut p, y0);
    let dt = 3.0 / w;
    p.step(0.0, dt).unwrap();
    let want = reference(&p, y0, 0.0, dt, dt / 20000.0);
    let got = state(&p);
    assert!(got[1] > 2.0 && got[3] > 2.0, "{got:?}");
    // Each of the three pieces (to the first stop, back to the second,
    // on to the end) within 1e-9 rad (module docs): 3e-9 rad; the
    // velocities w times that (the motion is a 3550 rad/s ringing).
    // Measured 1.3e-13 rad and 5e-9 rad/s; the reference (RK4 steps of
    // 4e-8 s) agrees with the integrator to 5e-15 rad and 1.2e-11 rad/s
    // at the tolerance 1e-13. Sliding through the stops instead, against a
    // friction of the wrong sign for about 0.5 ms, is some 1e-2 rad/s
    // and 1e-6 rad off.
    assert_near(&got, &want, 3e-9, 1e-5, "");
}

#[test]
fn a_breakaway_inside_a_long_step_lands_where_the_fine_reference_breaks_away() {
    // Stuck under 7 N m (friction at rest 7.91 N m) with the link 1e-4 rad
    // behind: the spring torque 1.4 N m against the torque swings to
    // -1 N m or so (with it) half a ring period (12 ms) later and the motor
    // breaks away inside the one period of 30 ms, slips forward and may
    // stick again. Undamped, and with a damper (zeta 0.1) adding to the
    // spring's part of the swing.
    let params = FrictionParams::paper();
    for zeta in [0.0, 0.1] {
        let mode = FlexibleMode::new(0.3, 40.0, zeta).unwrap();
        let mut p = plant(params, mode, 1e-13);
        let y0 = [0.0, 0.0, -1e-4, 0.0];
        put(&mut p, y0);
        let tau = 7.0;
        assert!((tau - p.model.spring(&y0)).abs() < params.breakaway());
        p.step(tau, 0.03).unwrap();
        let got = state(&p);
        let want = reference(&p, y0, tau, 0.03, 1e-6);
        assert!(want[0] > 1e-6, "the reference breaks away: {want:?}");
        // Measured within 1.2e-16 rad and 7e-14 rad/s; the bounds are a
        // thousand times those, far below a breakaway a fraction of a
        // ring period early or late (1e-8 rad, 1e-3 rad/s). The
        // reference: RK4 steps of 1e-6 s on a 250 rad/s ringing, events
        // to 1e-15 s.
        assert_near(&got, &want, 1e-13, 1e-10, &format!("zeta {zeta}"));
    }
}

#[test]
fn too_many_pieces_in_one_period_is_refused() {
    // A link ringing at 1 kHz about a stuck motor, undamped: each piece
    // covers about 1.5 rad of its phase, so a period of 100 s would take
    // some 4e5 pieces, past MAX_PIECES_PER_PERIOD.
    let mode = FlexibleMode::new(0.5, 1000.0, 0.0).unwrap();
    let mut p = plant(FrictionParams::paper(), mode, 1e-13);
    put(&mut p, [0.0, 0.0, 1e-7, 0.0]);
    let before = state(&p);
    let r = p.step(0.0, 100.0);
    assert!(
        matches!(r, Err(crate::error::CoreError::Numerical { .. })),
        "{r:?}"
    );
    assert_eq!(state(&p), before);
}

#[path = "taylor_flexible_stop_tests.rs"]
mod stops;
