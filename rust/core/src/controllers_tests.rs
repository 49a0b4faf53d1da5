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

/// The paper's loop (as [`crate::simulation::Simulation::step`] runs it)
/// with the estimate and the torque computed by `law(count, theta, t,
/// reference)`; returns the RMS of the true position error in counts.
fn paper_loop(mut law: impl FnMut(i64, f64, &RefSample) -> f64) -> f64 {
    use crate::config::{AnyReference, Config};
    use crate::references::Reference as _;
    let parts = Config::paper().build().unwrap();
    let (encoder, mut plant, period) = (parts.encoder, parts.plant, parts.period);
    let steps = (crate::preset::DURATION / period).round() as u64;
    let mut origin = None;
    let mut sum_sq = 0.0;
    for k in 0..steps {
        let t = k as f64 * period;
        let position = plant.position();
        let count = encoder.count(position).unwrap();
        let theta = count as f64 * encoder.resolution();
        let reference = match &parts.reference {
            AnyReference::Cosine(c) => c.at_from(t, &mut origin),
            other => other.at(t),
        };
        let torque = law(count, theta, &reference);
        plant.step_in_loop(torque, period).unwrap();
        sum_sq += (position - reference.position).powi(2);
    }
    (sum_sq / steps as f64).sqrt() / encoder.resolution()
}

#[test]
fn the_f32_kernel_closes_the_paper_loop_within_a_percent_of_f64() {
    use crate::config::{AnyController, AnyEstimator, Config};
    use crate::estimators::VelocityEstimator;
    use encoder_ctrl_kernel::{BackwardDifference as Kernel, Libm};
    let parts = Config::paper().build().unwrap();
    let (AnyEstimator::Backward(est), AnyController::Decomposition(law)) =
        (&parts.estimator, &parts.controller)
    else {
        panic!("the paper preset is the backward difference and the decomposition law");
    };
    // The f64 loop through the core's estimator and law: the preset's figure.
    let (mut e64, mut c64) = (est.clone(), law.clone());
    let mut counts = Vec::new();
    let rms64 = paper_loop(|count, theta, r| {
        counts.push(count);
        let v = e64.update(count);
        c64.update(theta, v, r)
    });
    assert!(
        (rms64 - 10.283725236454757).abs() <= 1e-12 * rms64,
        "{rms64}"
    );
    // The same loop with the kernel in f32 (libm's expf), the plant in f64.
    let (r, t) = (est.resolution() as f32, est.period() as f32);
    let f = |x: f64| x as f32;
    let n = law.nominal();
    let nominal = encoder_ctrl_kernel::StaticFriction::<f32, Libm>::new(
        f(n.viscous()),
        f(n.coulomb()),
        f(n.static_friction()),
        f(n.stribeck()),
    )
    .unwrap();
    let g = law.gains();
    let gains = encoder_ctrl_kernel::Gains {
        error_pole: f(g.error_pole),
        adaptation_gain: f(g.adaptation_gain),
        boundary_layer: f(g.boundary_layer),
        param_boundary_layers: g.param_boundary_layers.map(f),
        nonparametric_bound: f(g.nonparametric_bound),
        variation_bounds: law.variation_bounds().map(f),
        adaptive: g.adaptive,
        robust: g.robust,
        torque_limit: g.torque_limit.map(f),
    };
    let mut c32 = DecompositionLaw::new(f(law.inertia()), nominal, f(law.period()), gains).unwrap();
    // On the paper motion's counts the f32 estimator's windows are the f64
    // one's and its estimates within 3 f32 epsilons (relative) of them.
    let mut e32 = Kernel::<f32, 256>::new(r, t, est.min_pulses(), est.max_steps()).unwrap();
    let mut e64 = est.clone();
    e64.reset();
    let mut worst = 0.0f64;
    for &c in &counts {
        let (a, b) = (e64.update(c), f64::from(e32.update(c)));
        assert_eq!(e64.window(), e32.window());
        if a != 0.0 {
            worst = worst.max((b - a).abs() / a.abs());
        }
    }
    println!("paper motion, f32 vs f64 estimate: worst relative difference {worst:.3e}");
    assert!(
        worst > 0.0 && worst <= 3.0 * f64::from(f32::EPSILON),
        "{worst:e}"
    );
    let reference32 = |rf: &RefSample| Reference {
        position: f(rf.position),
        velocity: f(rf.velocity),
        acceleration: f(rf.acceleration),
    };
    // The f32 estimator into the f64 law: the estimator's rounding alone.
    let mut e32 = Kernel::<f32, 256>::new(r, t, est.min_pulses(), est.max_steps()).unwrap();
    let mut c64 = law.clone();
    let estimator_only = paper_loop(|count, theta, rf| {
        let v = f64::from(e32.update(count));
        c64.update(theta, v, rf)
    });
    // Both in f32, the position error formed once (in counts against the
    // reference, as a drive with an integer or wide reference does) and
    // rounded to f32: the law's `update_error`.
    let mut e32 = Kernel::<f32, 256>::new(r, t, est.min_pulses(), est.max_steps()).unwrap();
    let mut law32 = c32.clone();
    let rms32 = paper_loop(|count, theta, rf| {
        let v = e32.update(count);
        f64::from(law32.update_error(f(theta - rf.position), v, &reference32(rf)))
    });
    // Both in f32 with the error as the difference of two f32 angles.
    let mut e32 = Kernel::<f32, 256>::new(r, t, est.min_pulses(), est.max_steps()).unwrap();
    let angles32 = paper_loop(|count, _, rf| {
        let v = e32.update(count);
        f64::from(c32.update(count as f32 * r, v, &reference32(rf)))
    });
    let rel = |x: f64| (x - rms64).abs() / rms64;
    println!(
        "paper loop RMS error [counts]: f64 {rms64}; f32 estimator, f64 law {estimator_only} \
         ({:.2e}); f32 both, error in counts {rms32} ({:.2e}); f32 both, error of f32 \
         angles {angles32} ({:.2e})",
        rel(estimator_only),
        rel(rms32),
        rel(angles32)
    );
    assert!(rel(estimator_only) <= 1e-4, "{estimator_only} vs {rms64}");
    assert!(rel(rms32) <= 0.01, "f32 {rms32} vs f64 {rms64}");
    assert!(rms32 != rms64 && estimator_only != rms64);
}
