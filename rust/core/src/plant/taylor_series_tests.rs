//! Unit tests of `taylor_series.rs`: the expansion against closed forms,
//! finer expansions and a fine reference integration, and the contracts of
//! its evaluation, error control and shortening on crafted inputs.

use super::*;
use crate::friction::{FrictionParams, Ripple};
use crate::plant::taylor::piece;
use crate::plant::taylor::tests::{model, rk4_reference};

#[test]
fn linear_joint_matches_the_exponential() {
    // M v' = tau - B v (no dry friction): v = v_inf + (v0 - v_inf) e^{-t/T}.
    let params = FrictionParams::new(3.67, 0.0, 0.0, 0.0).unwrap();
    let m = model(params, Ripple::none());
    let (tau, v0, h) = (2.0, 0.3, 1e-3);
    let a = m.anchor(0.0, v0);
    let x = m.expand_fast(0.0, v0, &a, 1.0, tau, h, 1e-13).unwrap();
    let (tm, v_inf) = (0.76 / 3.67, tau / 3.67);
    let decay = (-h / tm).exp();
    let v = v_inf + (v0 - v_inf) * decay;
    // 1 - e^{-h/T} without cancellation.
    let q = v_inf * h - (v0 - v_inf) * tm * (-h / tm).exp_m1();
    let (q1, v1) = x.end();
    assert!((v1 - v).abs() < 4.0 * f64::EPSILON * v.abs(), "{v1} {v}");
    assert!((q1 - q).abs() < 4.0 * f64::EPSILON * q.abs(), "{q1} {q}");
}

#[test]
fn series_reproduce_stribeck_and_ripple() {
    // The expansions of E = exp(-Ft v^2) and (S, C) = (sin, cos)(k q)
    // enter the velocity; compare one step of the full model with a
    // much finer one (the same recurrences at a hundredth of the step,
    // a hundred times): the truncation falls as h^8, the rest is
    // rounding.
    let m = model(FrictionParams::paper(), Ripple::paper());
    let (q0, v0, tau, h) = (1.3e-4, 0.02, 8.5, 1e-3);
    let a = m.anchor(q0, v0);
    let coarse = m.expand_fast(q0, v0, &a, 1.0, tau, h, 1e-13).unwrap().end();
    let (mut q, mut v) = (q0, v0);
    for _ in 0..100 {
        let a = m.anchor(q, v);
        (q, v) = m
            .expand_fast(q, v, &a, 1.0, tau, h / 100.0, 1e-13)
            .unwrap()
            .end();
    }
    assert!((coarse.0 - q).abs() < 1e-15, "{} {q}", coarse.0);
    assert!((coarse.1 - v).abs() < 1e-13, "{} {v}", coarse.1);
}

#[test]
fn a_long_step_is_shortened_not_inaccurate() {
    // 0.5 rad/s across a 1e-3 rad ripple: 80 ripple periods in 0.1 s.
    let m = model(FrictionParams::paper(), Ripple::paper());
    let a = m.anchor(0.0, 0.5);
    let x = m.expand_full(0.0, 0.5, &a, 1.0, 8.0, 0.1, 1e-13);
    assert!(x.h < 0.1 && x.h > 0.0);
}

/// `sum_i c_i theta^i` by powers (an evaluation independent of Horner).
fn poly(c: &[f64], theta: f64) -> f64 {
    c.iter()
        .enumerate()
        .map(|(i, ci)| ci * theta.powi(i as i32))
        .sum()
}

/// An expansion with velocity terms `v` (the rest zero) and the position
/// terms that go with them, `Q_0 = q0`, `Q_{i+1} = h V_i / (i + 1)`.
fn crafted<const N: usize>(q0: f64, v: &[f64], h: f64) -> Expansion<N> {
    let mut x = Expansion {
        q: [0.0; N],
        v: [0.0; N],
        h,
        top: N - 1,
    };
    x.q[0] = q0;
    for (i, vi) in v.iter().enumerate() {
        x.v[i] = *vi;
        x.q[i + 1] = h * vi / (i + 1) as f64;
    }
    x
}

#[test]
fn position_and_velocity_are_the_polynomials_of_every_term() {
    // Every term non-zero (velocity terms 0..=N-2, position 0..=N-1, as an
    // expansion of the largest order has them), both array sizes.
    fn check<const N: usize>() {
        let mut x = Expansion::<N> {
            q: [0.0; N],
            v: [0.0; N],
            h: 1.0,
            top: N - 1,
        };
        for i in 0..N {
            x.q[i] = (-1.0f64).powi(i as i32) * (1.0 + i as f64).recip();
            if i + 1 < N {
                x.v[i] = 0.5 + 0.1 * i as f64;
            }
        }
        // Horner, the sums of end() and the powers here each round about
        // once per term: 4 N ulps of the sum of the terms' magnitudes.
        let ulps = 4.0 * N as f64 * f64::EPSILON;
        let mag = |c: &[f64]| c.iter().map(|t| t.abs()).sum::<f64>();
        let (eq, ev) = (ulps * mag(&x.q), ulps * mag(&x.v));
        for theta in [0.3, 0.77, 1.0] {
            let (p, v) = (poly(&x.q, theta), poly(&x.v[..N - 1], theta));
            assert!((x.position(theta) - p).abs() <= eq, "{N} {theta}");
            assert!((x.velocity(theta) - v).abs() <= ev, "{N} {theta}");
        }
        let (q1, v1) = x.end();
        assert!((q1 - poly(&x.q, 1.0)).abs() <= eq);
        assert!((v1 - poly(&x.v, 1.0)).abs() <= ev);
    }
    check::<FAST>();
    check::<FULL>();
}

/// The order of an expansion: its last non-zero velocity term.
fn order<const N: usize>(x: &Expansion<N>) -> usize {
    (0..N).rev().find(|&i| x.v[i] != 0.0).unwrap()
}

/// The position terms are `Q_{i+1} = h V_i / (i + 1)` up to one past the
/// order and zero beyond (module docs), to 8 ulps: `h INV[i] V` rounds
/// three times against two here, and a shortened series scales `Q_i` and
/// `V_{i-1}` by powers of sigma built one rounding apart.
fn assert_position_terms<const N: usize>(x: &Expansion<N>) {
    let n = order(x);
    for i in 1..=n + 1 {
        let want = x.h * x.v[i - 1] / i as f64;
        assert!(
            (x.q[i] - want).abs() <= 8.0 * f64::EPSILON * want.abs(),
            "Q_{i} = {} vs h V_{}/{i} = {want} (order {n})",
            x.q[i],
            i - 1
        );
    }
    assert!(x.q[n + 2..].iter().all(|&t| t == 0.0));
}

#[test]
fn position_terms_follow_the_recurrence_converged_or_shortened() {
    let m = model(FrictionParams::paper(), Ripple::paper());
    // (v0, h): a fast expansion that converges, a full one that converges
    // above the fast order, and one that reaches MAX_ORDER and is shortened.
    let a = m.anchor(1e-4, 0.02);
    let fast = m
        .expand_fast(1e-4, 0.02, &a, 1.0, 8.5, 1e-4, 1e-13)
        .unwrap();
    assert_position_terms(&fast);
    let mut seen = [false; 2];
    for h in [2e-4, 5e-4, 1e-3, 3e-3, 1e-2] {
        let a = m.anchor(1e-4, 0.5);
        let x = m.expand_full(1e-4, 0.5, &a, 1.0, 8.0, h, 1e-13);
        assert_position_terms(&x);
        let shortened = x.h < h;
        seen[shortened as usize] = true;
        if shortened {
            assert_eq!(order(&x), MAX_ORDER);
            // Shortened so that the last two terms meet the tolerance.
            assert!(x.h * (x.v[MAX_ORDER - 1].abs() + x.v[MAX_ORDER].abs()) <= 1e-13);
        } else {
            assert!(order(&x) < MAX_ORDER, "{h}");
        }
    }
    assert_eq!(seen, [true, true]);
}

#[test]
fn a_shortened_series_is_the_series_of_the_shorter_step() {
    // Term i of the series over sigma h is sigma^i times term i over h:
    // the expansion shortened from 10 ms equals the one computed afresh
    // over its step, and its end the motion there (fine RK4 reference).
    let m = model(FrictionParams::paper(), Ripple::paper());
    let (q0, v0, tau, tol) = (1e-4, 0.5, 8.0, 1e-13);
    let a = m.anchor(q0, v0);
    let x = m.expand_full(q0, v0, &a, 1.0, tau, 1e-2, tol);
    assert!(x.h < 1e-2 && x.h > 1e-4);
    let mut r = Recurrence::<FULL>::new(&m, q0, v0, &a, 1.0, tau, x.h);
    for n in 1..MAX_ORDER {
        r.term(n);
    }
    let fresh = r.finish(MAX_ORDER);
    let scale = x.v.iter().map(|t| t.abs()).fold(0.0, f64::max);
    for i in 0..=MAX_ORDER {
        // Both are rounded once per product of the recurrences, some 3 i
        // of them per term, against the largest term: 1e-14 of it.
        assert!(
            (x.v[i] - fresh.v[i]).abs() <= 1e-14 * scale,
            "V_{i}: {} {}",
            x.v[i],
            fresh.v[i]
        );
        assert!(
            (x.q[i + 1] - fresh.q[i + 1]).abs() <= 1e-14 * scale * x.h,
            "Q_{}",
            i + 1
        );
    }
    let (q1, v1) = x.end();
    let (qr, vr) = rk4_reference(&m, q0, v0, tau, x.h, 2000);
    // The step's error is held to tol in position; the velocity's is that
    // over the step, tol / h (1.2e-10 here), and the reference's own error
    // at 2000 steps is below 1e-16 rad (ripple phase 5e-3 rad per step).
    assert!((q1 - qr).abs() <= tol, "{:e}", q1 - qr);
    assert!((v1 - vr).abs() <= tol / x.h, "{:e}", v1 - vr);
}

#[test]
fn shortening_brings_the_last_two_terms_under_the_tolerance() {
    // Crafted last terms (a series is whatever the motion makes it): large
    // over a long step, small, and a vanishing last term. The shortened
    // series must scale term i by sigma^i, sigma = h'/h in (0, 1), and
    // meet the tolerance.
    // The factor is the documented one, 0.8 (tol / last)^(1/20), or the
    // Stribeck rule's if smaller (paper friction; without the Stribeck term
    // the velocity's alone).
    let no_stribeck = FrictionParams::new(3.67, 2.64, 0.0, 0.0).unwrap();
    let tol = 1e-13;
    for (params, (h, v19, v20)) in [FrictionParams::paper(), no_stribeck]
        .into_iter()
        .flat_map(|p| [(1e3, 1e6, -1e6), (1.0, 1e-3, 1e-3), (1.0, 1.0, 0.0)].map(|c| (p, c)))
    {
        let m = model(params, Ripple::paper());
        let a = m.anchor(0.0, 0.5);
        let mut r = Recurrence::<FULL>::new(&m, 0.0, 0.5, &a, 1.0, 8.0, h);
        for i in 2..=MAX_ORDER {
            r.x.v[i] = if i == 19 {
                v19
            } else if i == 20 {
                v20
            } else {
                1e-3 / i as f64
            };
        }
        for i in 1..=MAX_ORDER {
            r.x.q[i] = h * r.x.v[i - 1] / i as f64;
        }
        let before = r.x;
        let last = h * (before.v[19].abs() + before.v[20].abs());
        let mut want = 0.8 * (tol / last).powf(1.0 / 20.0);
        if params.static_friction() != 0.0 {
            want = want.min(stribeck_sigma(m.stribeck, &before.v));
        }
        r.shorten(tol);
        let x = r.finish(MAX_ORDER);
        let sigma = x.h / h;
        assert!(sigma > 0.0 && sigma < 1.0, "{sigma}");
        assert!(
            (sigma - want).abs() <= 4.0 * f64::EPSILON * want,
            "{sigma} {want}"
        );
        for i in 1..=MAX_ORDER {
            // sigma^i by i products, against powi: 2 i ulps of rounding.
            let f = sigma.powi(i as i32);
            let ulps = 2.0 * i as f64 * f64::EPSILON;
            assert!((x.v[i] - before.v[i] * f).abs() <= ulps * (before.v[i] * f).abs());
            assert!((x.q[i] - before.q[i] * f).abs() <= ulps * (before.q[i] * f).abs());
        }
        assert_position_terms(&x);
        let last = x.h * (x.v[19].abs() + x.v[20].abs());
        assert!(last <= tol, "{h} {v19} {v20}: {last:e}");
    }
}

/// Whether `c_0 + c_1 theta + ...` has `s p(theta) <= 0` somewhere on
/// `(0, 1]` (a dense grid of direct evaluations).
fn reaches_zero(c: &[f64], s: f64) -> bool {
    (1..=4096).any(|k| s * poly(c, k as f64 / 4096.0) <= 0.0)
}

#[test]
fn may_stop_never_rules_out_a_zero_and_rules_out_what_its_bound_does() {
    // Velocities that dip through zero inside the step: one ending far on
    // its side (a small start), one starting far on it (a last term of
    // degree 20 pulling the end back up), one scaled up a hundredfold.
    let dips: [&[f64]; 3] = [
        &[0.1, -1.0, 1.0],
        &[10.0, -100.0, 100.0],
        &[
            2.05, -2.0, -0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.5,
        ],
    ];
    // Both ends on their side by more than twice r = sum_{n >= 2} |V_n|
    // (r = 1, ends 2.5): documented to need no search.
    let clear: [&[f64]; 1] = [&[2.5, 0.0, -0.5, 0.5]];
    for s in [1.0, -1.0] {
        for (c, dip) in dips
            .iter()
            .map(|c| (c, true))
            .chain(clear.iter().map(|c| (c, false)))
        {
            let c: Vec<f64> = c.iter().map(|t| s * t).collect();
            assert_eq!(reaches_zero(&c, s), dip);
            let (may, v1) = if c.len() < FAST {
                let x = crafted::<FAST>(0.0, &c, 1e-3);
                (x.may_stop(s, x.end().1), x.end().1)
            } else {
                let x = crafted::<FULL>(0.0, &c, 1e-3);
                (x.may_stop(s, x.end().1), x.end().1)
            };
            assert_eq!(may, dip, "s {s} {c:?} (v1 {v1})");
        }
    }
}

#[test]
fn a_stop_is_located_to_its_tolerance_at_any_velocity_scale() {
    // v = lambda (c - theta): the stop at theta = c, in the first eighth,
    // the middle and the last eighth of the step, at the scale of a joint
    // in motion and at 1e-12 rad/s (the search's tolerances are relative:
    // 1e-12 of the step, or of the velocity change over its bracket).
    let h = 1e-3;
    for lambda in [1.0, 1e-12] {
        for c in [0.05, 0.3, 0.95] {
            let v = [lambda * c, -lambda];
            let x = crafted::<FAST>(0.2, &v, h);
            let p = piece(&x, 1.0, v[0]);
            assert!(p.stopped && p.v == 0.0);
            // Time to 1e-12 of the step plus a few ulps of theta.
            let theta = p.length / h;
            assert!((theta - c).abs() <= 2e-12, "{lambda} {c}: {:e}", theta - c);
            // The position there, q0 + h lambda (c theta - theta^2 / 2):
            // to its rounding, plus the time error times the (vanishing)
            // velocity near the stop.
            let q = 0.2 + h * lambda * (c * c - 0.5 * c * c);
            assert!((p.q - q).abs() <= 4.0 * f64::EPSILON * 0.2, "{lambda} {c}");
            // Backwards, sliding with s = -1.
            let xn = crafted::<FAST>(0.2, &[-v[0], -v[1]], h);
            let pn = piece(&xn, -1.0, -v[0]);
            assert!(pn.stopped && (pn.length / h - c).abs() <= 2e-12);
        }
    }
}

#[test]
fn the_end_of_a_fast_expansion_of_order_6_or_7_is_the_sum_of_all_its_terms() {
    // `end` starts the sums at the last term that can be nonzero; adding
    // the +0 terms past it first (as the full sums do) gives the same bits,
    // a -0 last term included (0 + -0 is +0 either way).
    let mut numbers = crate::plant::tests::Numbers(7);
    for n in [6, 7] {
        for case in 0..2000 {
            let mut x = Expansion::<FAST> {
                q: [0.0; FAST],
                v: [0.0; FAST],
                h: 1e-3,
                top: n,
            };
            for i in 0..=n {
                let scale = 10f64.powi(-(i as i32) * 2);
                x.v[i] = scale * (2.0 * numbers.next() - 1.0);
                x.q[i + 1] = scale * (2.0 * numbers.next() - 1.0);
            }
            x.q[0] = numbers.next();
            if case % 3 == 0 {
                x.v[n] = -0.0;
            }
            if case % 5 == 0 {
                x.q[n + 1] = -0.0;
            }
            let (q, v) = x.end();
            let (q_all, v_all) = x.sums(FAST - 1, FAST - 1);
            assert_eq!(
                (q.to_bits(), v.to_bits()),
                (q_all.to_bits(), v_all.to_bits()),
                "order {n}, case {case}"
            );
        }
    }
}
