//! The feedback laws against hand computation.

use super::*;
use crate::config::controller::DecompositionConfig;

fn reference(q: f64, qd: f64, qdd: f64) -> RefSample {
    RefSample {
        position: q,
        velocity: qd,
        acceleration: qdd,
    }
}

#[test]
fn default_variation_bounds_are_the_preset() {
    let c = DecompositionController::paper();
    for (a, b) in c
        .variation_bounds()
        .iter()
        .zip(crate::preset::PARAM_VARIATION_BOUNDS)
    {
        assert!((a - b).abs() < 1e-15);
    }
}

#[test]
fn sgn_of_zero_is_zero() {
    assert_eq!(sgn(0.0), 0.0);
    assert_eq!(sgn(-0.0), 0.0);
    assert_eq!(sgn(1e-300), 1.0);
    assert_eq!(sgn(-2.0), -1.0);
}

#[test]
fn at_rest_on_reference_only_nothing_acts() {
    let mut c = DecompositionController::paper();
    let tau = c.update(0.0, 0.0, &reference(0.0, 0.0, 0.0));
    assert_eq!(tau, 0.0);
    assert_eq!(c.terms(), Terms::default());
}

#[test]
fn hand_computed_step() {
    let mut c = DecompositionController::paper();
    let (q, v) = (1e-4, 2e-3);
    let rf = reference(0.0, 1e-3, 0.5);
    let tau = c.update(q, v, &rf);
    let (lam, m) = (200.0, 0.76);
    let (e, ed) = (q - rf.position, v - rf.velocity);
    let r = ed + lam * e;
    let a = rf.acceleration - 2.0 * lam * ed - lam * lam * e;
    let ex = (-40.0 * v * v).exp();
    let tau0 = m * a + 3.67 * v + (2.64 + 5.27 * ex);
    let y = [v, 1.0, ex, -5.27 * v * v * ex];
    let rho = [0.367, 0.264, 0.527, 4.0];
    let mut adaptive = 0.0;
    let mut robust = 0.0;
    for i in 0..4 {
        let upc = -160.0 * 1e-3 * y[i] * r;
        adaptive += y[i] * upc;
        let f = y[i] * r;
        let sat = if f.abs() >= 0.05 {
            f.signum()
        } else {
            f / 0.05
        };
        robust += y[i] * (-rho[i] * sat);
    }
    let uu = -(if r.abs() >= 0.1 { r.signum() } else { r / 0.1 });
    let expect = tau0 + adaptive + robust + uu;
    assert!(
        (tau - expect).abs() < 1e-12 * expect.abs().max(1.0),
        "{tau} vs {expect}"
    );
}

#[test]
fn switches_and_limit() {
    let gains = DecompositionConfig {
        adaptive: false,
        robust: false,
        torque_limit: Some(1.0),
        ..DecompositionConfig::default()
    };
    let mut c = DecompositionController::new(0.76, FrictionParams::paper(), 1e-3, gains).unwrap();
    let mut n = NominalController::new(0.76, FrictionParams::paper(), 200.0, None).unwrap();
    let rf = reference(0.01, 0.0, 0.0);
    let tau = c.update(0.0, 0.0, &rf);
    assert_eq!(tau, 1.0);
    assert_eq!(c.terms().nominal, n.update(0.0, 0.0, &rf));
    let mut pd = PdController::new(0.76, 200.0, Some(5.0)).unwrap();
    assert_eq!(pd.update(0.0, 0.0, &rf), 5.0);
}

#[test]
fn bad_gains() {
    let g = DecompositionConfig {
        boundary_layer: 0.0,
        ..DecompositionConfig::default()
    };
    let err = DecompositionController::new(0.76, FrictionParams::paper(), 1e-3, g);
    assert!(err.unwrap_err().to_string().contains("boundary_layer"));
    let g = DecompositionConfig {
        torque_limit: Some(-1.0),
        ..DecompositionConfig::default()
    };
    assert!(DecompositionController::new(0.76, FrictionParams::paper(), 1e-3, g).is_err());
    assert!(PdController::new(0.0, 200.0, None).is_err());
}

#[test]
fn regressor_is_eq_16_18_at_either_sign() {
    let nominal = FrictionParams::new(3.67, 2.64, 5.27, 40.0).unwrap();
    for v in [0.3f64, -0.3, 0.05, -2.0] {
        let e = (-40.0 * v * v).exp();
        let s: f64 = if v > 0.0 { 1.0 } else { -1.0 };
        let y = regressor(&nominal, v);
        let expect = [v, s, e * s, -5.27 * v * v * e * s];
        for i in 0..4 {
            assert!(
                (y[i] - expect[i]).abs() <= 1e-15 * expect[i].abs(),
                "v {v} y{i}"
            );
        }
    }
    assert_eq!(regressor(&nominal, 0.0), Vector4::new(0.0, 0.0, 0.0, 0.0));
}

#[test]
fn torque_limit_clips_both_ways_and_passes_what_is_within() {
    let mut pd = PdController::new(0.76, 200.0, Some(5.0)).unwrap();
    // e = -1e-5: a = -lambda^2 e = 0.4, tau = M a = 0.304, within the limit.
    let rf = reference(1e-5, 0.0, 0.0);
    let tau = pd.update(0.0, 0.0, &rf);
    assert!((tau - 0.76 * 200.0 * 200.0 * 1e-5).abs() < 1e-15, "{tau}");
    assert_eq!(pd.update(0.0, 0.0, &reference(0.01, 0.0, 0.0)), 5.0);
    assert_eq!(pd.update(0.0, 0.0, &reference(-0.01, 0.0, 0.0)), -5.0);
    let mut n = NominalController::new(0.76, FrictionParams::paper(), 200.0, Some(2.0)).unwrap();
    assert_eq!(n.update(0.0, 0.0, &reference(-0.01, 0.0, 0.0)), -2.0);
    let small = n.update(0.0, 0.0, &rf);
    assert!((small - 0.304).abs() < 1e-12, "{small}");
}

/// A law whose torque and state finiteness are set by the test.
#[derive(Clone)]
struct Scripted {
    torque: f64,
    state_finite: bool,
    updates: u32,
}

impl Controller for Scripted {
    fn update(&mut self, _: f64, _: f64, _: &RefSample) -> f64 {
        self.updates += 1;
        self.torque
    }
    fn reset(&mut self) {}
    fn state_is_finite(&self) -> bool {
        self.state_finite
    }
}

#[test]
fn checked_update_needs_a_finite_torque_and_a_finite_state() {
    let rf = reference(0.0, 0.0, 0.0);
    for (torque, state_finite, ok) in [
        (1.5, true, true),
        (1.5, false, false),
        (f64::INFINITY, true, false),
        (f64::NAN, false, false),
    ] {
        let mut c = Scripted {
            torque,
            state_finite,
            updates: 0,
        };
        let out = checked_update(&mut c, "t", 0.0, 0.0, &rf);
        assert_eq!(out.is_ok(), ok, "{torque} {state_finite}");
        // Refused: the controller is as it was (no update counted).
        assert_eq!(c.updates, u32::from(ok));
        if ok {
            assert_eq!(out.unwrap(), 1.5);
        }
    }
    // The stateless laws have a finite state, so checked updates pass.
    let mut pd = PdController::new(0.76, 200.0, None).unwrap();
    assert!(pd.state_is_finite());
    assert!(checked_update(&mut pd, "t", 1e-3, 0.0, &rf).is_ok());
    let mut n = NominalController::new(0.76, FrictionParams::paper(), 200.0, None).unwrap();
    assert!(n.state_is_finite());
    assert!(checked_update(&mut n, "t", 1e-3, 0.0, &rf).is_ok());
}

#[test]
fn adaptive_state_finiteness_and_reset() {
    let mut c = DecompositionController::paper();
    assert!(c.state_is_finite());
    let rf = reference(0.0, 0.0, 0.0);
    c.update(1e-3, 2e-3, &rf);
    assert!(c.state_is_finite() && c.adaptive_estimate() != Vector4::zeros());
    // reset forgets the integral: the next update is the first one again.
    let mut fresh = DecompositionController::paper();
    c.reset();
    assert_eq!(c.adaptive_estimate(), Vector4::zeros());
    assert_eq!(c.terms(), Terms::default());
    assert_eq!(c.update(1e-3, 2e-3, &rf), fresh.update(1e-3, 2e-3, &rf));
    // An overflowing update (unchecked) leaves a non-finite state, which
    // the controller reports: the integral overflows first (1e300 * 1e300
    // * T), then the estimate from it.
    let mut big = DecompositionController::paper();
    big.update(1e300, 1e300, &rf);
    assert!(!big.state_is_finite());
    assert!(!big.adaptive_estimate().iter().all(|x| x.is_finite()));
    // A finite integral whose estimate overflows (gain 1e300) is not finite
    // either: both parts of the state must be.
    let gains = DecompositionConfig {
        adaptation_gain: 1e300,
        ..DecompositionConfig::default()
    };
    let mut c = DecompositionController::new(0.76, FrictionParams::paper(), 1e-3, gains).unwrap();
    c.update(0.0, 1e6, &rf); // f = v r = 1e12, integral 1e9, estimate -1e309
    assert!(!c.adaptive_estimate()[0].is_finite());
    assert!(!c.state_is_finite());
}

#[test]
fn nominal_law_is_inertia_times_acceleration_plus_sliding_friction() {
    let p = FrictionParams::paper();
    let mut n = NominalController::new(0.76, p, 200.0, None).unwrap();
    let (q, v) = (1e-4, 2e-3);
    let rf = reference(0.0, 1e-3, 0.5);
    let (e, ed) = (q - rf.position, v - rf.velocity);
    let a = rf.acceleration - 2.0 * 200.0 * ed - 200.0 * 200.0 * e;
    let expect = 0.76 * a + p.sliding(v);
    let tau = n.update(q, v, &rf);
    assert!(
        (tau - expect).abs() <= 1e-15 * expect.abs(),
        "{tau} vs {expect}"
    );
    assert!(p.sliding(v) > 1.0);
}
