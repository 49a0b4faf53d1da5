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

/// Points at which an expansion is sampled for an event when its bound
/// does not rule one out (`theta = k / EVENT_SAMPLES`).
pub(super) const EVENT_SAMPLES: u32 = 8;

/// The first event on `(0, 1]` of `phi(theta)` (`eval` gives `phi` and the
/// state), `phi(0) = f0 >= 0`: an event has happened where `phi <= 0`
/// (`strict`: `phi < 0`). `phi` is sampled at [`EVENT_SAMPLES`] points; the
/// first bracket found is refined by the Illinois iteration (as under RK4:
/// to `1e-12` of the change of `phi` over the bracket or `1e-12` of the
/// step). A start at `phi = 0` (slip from rest; not `strict`, where it is no
/// event) is moved to the last point before the bracket where `phi > 0`.
pub(super) fn first_event<Y: Copy>(
    eval: impl Fn(f64) -> (f64, Y),
    strict: bool,
    f0: f64,
    f1: f64,
    y1: Y,
) -> Option<(f64, Y)> {
    let event = |f: f64| if strict { f < 0.0 } else { f <= 0.0 };
    let mut a = 0.0;
    let mut fa = f0;
    let mut found = None;
    for k in 1..=EVENT_SAMPLES {
        let theta = k as f64 / EVENT_SAMPLES as f64;
        let (f, y) = if k == EVENT_SAMPLES {
            (f1, y1)
        } else {
            eval(theta)
        };
        if event(f) {
            found = Some((theta, f, y));
            break;
        }
        (a, fa) = (theta, f);
    }
    let (b, fb, yb) = found?; // None: no sample has an event.
    if fb == 0.0 {
        return Some((b, yb));
    }
    if !strict && fa <= 0.0 {
        // From phi = 0 at the start (a bracket as it is when strict): a time before b with phi > 0.
        let mut t = 0.5 * b;
        let mut moved = false;
        for _ in 0..64 {
            let (ft, _) = eval(t);
            if ft > 0.0 {
                (a, fa) = (t, ft);
                moved = true;
                break;
            }
            t *= 0.5;
        }
        if !moved {
            return Some((b, yb));
        }
    }
    let tol_f = if strict {
        0.0
    } else {
        EVENT_VELOCITY_RTOL * (fa - fb)
    };
    Some(locate(
        eval,
        strict,
        a,
        fa,
        b,
        fb,
        yb,
        EVENT_TIME_RTOL,
        tol_f,
    ))
}

#[cfg(test)]
#[path = "events_tests.rs"]
mod tests;
