//! Event location: the instant a sliding velocity reaches zero (a stop) or
//! a stuck motor's net torque leaves the friction at rest (a breakaway), by
//! the Illinois variant of regula falsi (see the `plant` module docs).

use crate::error::CoreError;

/// Stop/breakaway events allowed inside one sub-step before the step is
/// refused as Zeno-like (never reached by a physical motion).
pub(super) const MAX_EVENTS_PER_SUBSTEP: u32 = 1000;

/// Relative tolerances of the event location (see the module docs).
pub(super) const EVENT_VELOCITY_RTOL: f64 = 1e-12;
pub(super) const EVENT_TIME_RTOL: f64 = 1e-12;

/// Illinois regula falsi for the first event on `(a, b]`.
///
/// `eval(t)` returns `(phi(t), state(t))`; an event has happened at `t` when
/// `phi(t) <= 0` (`strict = false`) or `phi(t) < 0` (`strict = true`).
/// Requires no event at `a` and one at `b`. Returns the smallest bracket
/// end `b` found, with its state: the event has certainly happened there,
/// and `b - a <= tol_t` or `|phi(b)| <= tol_f`.
#[allow(clippy::too_many_arguments)]
pub(super) fn locate<Y: Copy>(
    eval: impl Fn(f64) -> (f64, Y),
    strict: bool,
    mut a: f64,
    fa: f64,
    mut b: f64,
    fb: f64,
    mut yb: Y,
    tol_t: f64,
    tol_f: f64,
) -> (f64, Y) {
    let event = |f: f64| if strict { f < 0.0 } else { f <= 0.0 };
    // Function values used for the secant (halved by the Illinois rule).
    let (mut ga, mut gb) = (fa, fb);
    let mut fb_true = fb;
    let mut last_side = 0i8;
    for _ in 0..200 {
        if b - a <= tol_t || fb_true.abs() <= tol_f {
            break;
        }
        let mut t = b - gb * (b - a) / (gb - ga);
        if !(t > a && t < b) {
            t = 0.5 * (a + b);
        }
        let (ft, yt) = eval(t);
        if event(ft) {
            b = t;
            gb = ft;
            fb_true = ft;
            yb = yt;
            if last_side == 1 {
                ga *= 0.5;
            }
            last_side = 1;
        } else {
            a = t;
            ga = ft;
            if last_side == -1 {
                gb *= 0.5;
            }
            last_side = -1;
        }
    }
    (b, yb)
}

/// Locate a velocity sign change inside a sliding sub-step of length `h`.
///
/// `eval(t)` gives `(s v(t), state(t))` after one RK4 step of length `t`;
/// `f0 = s v(0) >= 0`, `(f1, y1)` the full step, `stage` whether an RK4 stage
/// velocity crossed zero. Returns `None` when there is no sign change (the
/// full step stands), else the time of the stop and the state there.
pub(super) fn locate_stop<Y: Copy>(
    eval: impl Fn(f64) -> (f64, Y),
    f0: f64,
    h: f64,
    f1: f64,
    y1: Y,
) -> Option<(f64, Y)> {
    let (b, fb, yb) = if f1 <= 0.0 {
        (h, f1, y1)
    } else {
        // Only an RK4 stage crossed zero: look at the middle of the sub-step.
        let (fm, ym) = eval(0.5 * h);
        if fm <= 0.0 {
            (0.5 * h, fm, ym)
        } else {
            return None;
        }
    };
    if fb == 0.0 {
        return Some((b, yb));
    }
    let (a, fa) = if f0 > 0.0 {
        (0.0, f0)
    } else {
        // Starting from rest (slip onset): the velocity leaves zero in the
        // direction s; find a time before b where it is still on that side.
        let mut t = 0.5 * b;
        let mut found = None;
        for _ in 0..64 {
            let (ft, _) = eval(t);
            if ft > 0.0 {
                found = Some((t, ft));
                break;
            }
            t *= 0.5;
        }
        match found {
            Some(p) => p,
            // No measurable motion before b: stop at b.
            None => return Some((b, yb)),
        }
    };
    let tol_f = EVENT_VELOCITY_RTOL * (fa - fb);
    Some(locate(
        eval,
        false,
        a,
        fa,
        b,
        fb,
        yb,
        EVENT_TIME_RTOL * h,
        tol_f,
    ))
}

pub(super) fn zeno_error() -> CoreError {
    CoreError::Numerical {
        context: "Plant.step",
        message: format!(
            "more than {MAX_EVENTS_PER_SUBSTEP} stick/slip events in one sub-step \
             (Zeno-like motion); use more substeps"
        ),
    }
}
