//! Unit tests of `taylor.rs`.

use super::*;
use crate::friction::{FrictionParams, Ripple};
use crate::plant::{Integrator, PlantOptions};

fn model(params: FrictionParams, ripple: Ripple) -> Model {
    Plant::new(
        0.76,
        params,
        PlantOptions {
            ripple,
            integrator: Integrator::Taylor,
            ..PlantOptions::default()
        },
    )
    .unwrap()
    .model
}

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
