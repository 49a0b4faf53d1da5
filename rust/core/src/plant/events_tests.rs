//! The event search against closed-form event times.

use super::*;
use std::cell::Cell;

/// `M v' = tau - B v - Fc` from `v0 > 0`: `v(t) = (v0 - v_inf) e^{-t B/M} +
/// v_inf` with `v_inf = (tau - Fc) / B < 0`, zero at `t1` (the reversal
/// test's numbers: the paper's inertia and friction under -6 N m).
struct Decay {
    v0: f64,
    v_inf: f64,
    rate: f64,
}

impl Decay {
    fn paper() -> Self {
        let (m, b, fc, tau) = (0.76, 3.67, 2.64, -6.0);
        Decay {
            v0: 0.01,
            v_inf: (tau - fc) / b,
            rate: b / m,
        }
    }
    fn v(&self, t: f64) -> f64 {
        (self.v0 - self.v_inf) * (-self.rate * t).exp() + self.v_inf
    }
    fn t_stop(&self) -> f64 {
        ((self.v0 - self.v_inf) / -self.v_inf).ln() / self.rate
    }
    fn slope_at_stop(&self) -> f64 {
        self.rate * self.v_inf
    }
}

#[test]
fn located_stop_is_the_closed_form_time_to_its_tolerance() {
    let d = Decay::paper();
    let (h, t1) = (1e-3, d.t_stop());
    assert!(0.0 < t1 && t1 < h);
    let evals = Cell::new(0u32);
    let eval = |t: f64| {
        evals.set(evals.get() + 1);
        (d.v(t), t)
    };
    let (t, y) = locate_stop(eval, d.v0, h, d.v(h), h).unwrap();
    // The event has happened at the returned time, and it carries that
    // time's state.
    assert!(d.v(t) <= 0.0 && y == t);
    // Stopped where |v| <= 1e-12 (v0 - v(h)) or within 1e-12 h: the time
    // error is at most the larger of the two over the slope, here 3e-17 s
    // (a looser search, e.g. 1e-4 of either, is 1e-9 s off or more).
    let tol_t = EVENT_TIME_RTOL * h;
    let tol_v = EVENT_VELOCITY_RTOL * (d.v0 - d.v(h)) / d.slope_at_stop().abs();
    // `v` itself is rounded near its zero: 4 ulp of |v_inf| over the slope
    // (1e-16 s) either side.
    let rounding = 4.0 * f64::EPSILON * d.v_inf.abs() / d.slope_at_stop().abs();
    let err = t - t1;
    assert!(
        err >= -rounding && err <= tol_t.max(tol_v) + rounding,
        "t - t1 = {err:e}"
    );
    // Illinois converges superlinearly: a handful of evaluations (4 here).
    assert!(evals.get() <= 8, "{} evaluations", evals.get());
}

#[test]
fn a_stop_only_an_rk4_stage_saw_is_found_in_the_first_half() {
    // v > 0 at both ends of the sub-step, < 0 in the middle: the stop at
    // 0.3 h is found through the midpoint.
    let h = 1e-3;
    let f = |t: f64| (t - 0.3 * h) * (t - 0.8 * h) * 1e6;
    let (t, y) = locate_stop(|t| (f(t), t), f(0.0), h, f(h), h).unwrap();
    assert!((t - 0.3 * h).abs() <= 2e-12 * h, "{t:e}");
    assert!(f(t) <= 0.0 && y == t);
    // Positive at the end and the midpoint: no stop.
    let g = |t: f64| (t - 0.6 * h).powi(2) + 1e-9;
    assert!(locate_stop(|t| (g(t), t), g(0.0), h, g(h), h).is_none());
}

#[test]
fn a_slip_from_rest_that_stops_again_is_located_after_leaving_zero() {
    // f(0) = 0 (slip onset), f > 0 until 0.6 h, then <= 0.
    let h = 2e-4;
    let f = |t: f64| t * (0.6 * h - t);
    let (t, _) = locate_stop(|t| (f(t), t), 0.0, h, f(h), h).unwrap();
    assert!((t - 0.6 * h).abs() <= 2e-12 * h, "{:e}", t - 0.6 * h);
    // A velocity that never leaves zero measurably before the end stops there.
    let (t, y) = locate_stop(|_| (0.0, 7), 0.0, h, -1.0, 9).unwrap();
    assert_eq!((t, y), (h, 9));
    // An exact zero at the end is the stop itself.
    let (t, y) = locate_stop(|t| (1.0 - t / h, 1), 1.0, h, 0.0, 2).unwrap();
    assert_eq!((t, y), (h, 2));
}

#[test]
fn first_event_samples_then_refines_to_its_tolerance() {
    // phi(theta) over the step (0, 1]: the event at 0.4137 lies between
    // samples 3/8 and 4/8.
    let root = 0.4137;
    let phi = |th: f64| (root - th) * (1.0 + th);
    for strict in [false, true] {
        let evals = Cell::new(0u32);
        let eval = |th: f64| {
            evals.set(evals.get() + 1);
            (phi(th), th)
        };
        let (th, y) = first_event(eval, strict, phi(0.0), phi(1.0), 1.0).unwrap();
        assert!(phi(th) <= 0.0 && y == th);
        if strict {
            assert!(phi(th) < 0.0);
        }
        assert!(
            (th - root).abs() <= 2e-12,
            "strict {strict}: {:e}",
            th - root
        );
        assert!(evals.get() <= 7 + 8, "{} evaluations", evals.get());
    }
    // The first of two events is the one found.
    let two = |th: f64| (th - 0.2) * (th - 0.3) * (th - 0.9);
    let (th, _) = first_event(|t| (-two(t), t), false, -two(0.0), -two(1.0), 1.0).unwrap();
    assert!((th - 0.2).abs() <= 2e-12, "{th}");
    // No sample with an event: none, even if phi dips between samples.
    assert!(first_event(|t| (1.0 + t, t), false, 1.0, 2.0, 1.0).is_none());
    // Strict: phi = 0 is not an event; non-strict: it is, exactly there.
    let flat = |th: f64| if th >= 0.5 { 0.0 } else { 0.5 - th };
    assert!(first_event(|t| (flat(t), t), true, 0.5, 0.0, 1.0).is_none());
    let (th, _) = first_event(|t| (flat(t), t), false, 0.5, 0.0, 1.0).unwrap();
    assert_eq!(th, 0.5);
}

#[test]
fn first_event_from_zero_moves_its_start_forward() {
    // phi(0) = 0 (breakaway at the start of a step), > 0 until 0.7, then < 0.
    let phi = |th: f64| th * (0.7 - th);
    let (th, _) = first_event(|t| (phi(t), t), true, 0.0, phi(1.0), 1.0).unwrap();
    assert!((th - 0.7).abs() <= 2e-12 && phi(th) < 0.0, "{th}");
    // Never measurably positive before the bracket: the bracket's end.
    let (th, y) = first_event(|t| (-t, t), false, 0.0, -1.0, 1.0).unwrap();
    assert_eq!((th, y), (0.125, 0.125));
}

#[test]
fn illinois_halves_the_stalled_side_of_a_strongly_curved_phi() {
    // phi falling through zero at 0.4, convex (the end before the event
    // stalls) or concave (the end after it stalls). Plain regula falsi
    // moves only one end and stops 0.6 away after 200 evaluations; with
    // the Illinois halving either end converges in under 40.
    let (root, k) = (0.4, 30.0);
    let convex = |th: f64| (-k * th).exp() - (-k * root).exp();
    let concave = |th: f64| (k * root).exp() - (k * th).exp();
    for (name, phi, slope) in [
        (
            "convex",
            &convex as &dyn Fn(f64) -> f64,
            k * (-k * root).exp(),
        ),
        ("concave", &concave, k * (k * root).exp()),
    ] {
        let evals = Cell::new(0u32);
        let eval = |th: f64| {
            evals.set(evals.get() + 1);
            (phi(th), th)
        };
        let (fa, fb) = (phi(0.0), phi(1.0));
        let tol_f = 1e-12 * (fa - fb);
        let (th, y) = locate(eval, false, 0.0, fa, 1.0, fb, 1.0, 1e-12, tol_f);
        assert!(phi(th) <= 0.0 && y == th, "{name}");
        // |phi| <= tol_f at the end found, so the time is off by at most
        // tol_f over the slope there (1e-12 of the step at the least).
        let bound = (tol_f / slope).max(1e-12) * 1.01;
        assert!(
            (th - root).abs() <= bound,
            "{name}: {:e} > {bound:e}",
            th - root
        );
        assert!(evals.get() < 40, "{name}: {} evaluations", evals.get());
    }
}

#[test]
fn a_stop_soon_after_a_slip_from_rest_needs_the_halving_search() {
    // f(0) = 0, > 0 until 0.3 h, then < 0: the first try at h / 2 is past
    // the stop, so the search halves to h / 4 before bracketing.
    let h = 1e-4;
    let f = |t: f64| t * (0.3 * h - t);
    let (t, _) = locate_stop(|t| (f(t), t), 0.0, h, f(h), h).unwrap();
    assert!((t - 0.3 * h).abs() <= 2e-12 * h, "{:e}", t - 0.3 * h);
    // The same for a breakaway found by first_event (theta in (0, 1]):
    // inside the first of its 8 samples, at 0.05, below its first try
    // 1/16.
    let phi = |th: f64| th * (0.05 - th);
    for strict in [false, true] {
        let (th, _) = first_event(|t| (phi(t), t), strict, 0.0, phi(1.0), 1.0).unwrap();
        assert!((th - 0.05).abs() <= 2e-12, "strict {strict}: {th}");
    }
}

#[test]
fn a_step_like_phi_is_bisected_where_the_secant_lands_on_the_end() {
    // phi = 1 before 0.3, -1e-300 after: the secant from (a, 1) to
    // (b, -1e-300) rounds to b itself, so the search must bisect.
    let phi = |t: f64| if t < 0.3 { 1.0 } else { -1e-300 };
    let (b, y) = locate(
        |t| (phi(t), t),
        false,
        0.0,
        1.0,
        1.0,
        -1e-300,
        1.0,
        1e-12,
        0.0,
    );
    assert!(phi(b) <= 0.0 && y == b);
    assert!((b - 0.3).abs() <= 2e-12, "{b}");
}
