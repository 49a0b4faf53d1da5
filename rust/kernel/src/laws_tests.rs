//! The alpha-beta loop and the decomposition law: their recursions by hand,
//! in both precisions, and the parameters they refuse.

use crate::*;

#[test]
fn alpha_beta_recursion_by_hand_and_its_ranges() {
    // Dyadic values: every operation exact. T = 1/16, alpha = 1/2,
    // beta = 1/8 (g_v = beta / T = 2), R = 1/1024.
    let (r, t) = (1.0 / 1024.0, 0.0625);
    let mut ab = AlphaBeta::<f64>::steady_state(r, t, 0.5, 0.125).unwrap();
    assert_eq!((ab.gains(), ab.snap()), ((0.5, 2.0), None));
    assert_eq!((ab.update(100), ab.window()), (0.0, 0));
    // theta = 4 R, p- = 0, e = 4 R: p = 2 R, v = 8 R.
    assert_eq!(ab.update(104), 8.0 * r);
    assert_eq!((ab.position(), ab.window()), (2.0 * r, 1));
    // A step with p and v both non-zero: theta = 10 R, p- = 2 R + T 8 R =
    // 2.5 R, e = 7.5 R: p = 2.5 R + 3.75 R, v = 8 R + 15 R (the prediction
    // and the innovation each enter with their sign).
    assert_eq!(ab.update(110), 23.0 * r);
    assert_eq!(ab.position(), 6.25 * r);
    // Backwards: theta = 6 R, p- = 6.25 R + 23 R / 16 = 7.6875 R,
    // e = -1.6875 R: p = 6.84375 R, v = 23 R - 3.375 R.
    assert_eq!(ab.update(106), 19.625 * r);
    assert_eq!(ab.position(), 6.84375 * r);
    let mut single = AlphaBeta::<f32>::steady_state(r as f32, t as f32, 0.5, 0.125).unwrap();
    single.update(100);
    assert_eq!(single.update(104), 8.0 * r as f32);
    ab.reset();
    assert_eq!((ab.update(7), ab.window(), ab.position()), (0.0, 0, 0.0));
    // Stable for 0 < alpha < 2, 0 < beta < 4 - 2 alpha.
    let ss = |a, b| AlphaBeta::<f64>::steady_state(r, t, a, b).err();
    assert_eq!(ss(0.0, 0.1), Some(Error::Alpha));
    assert_eq!(ss(2.0, 0.1), Some(Error::Alpha));
    assert_eq!(ss(1.0, 0.0), Some(Error::Beta));
    assert_eq!(ss(1.0, 2.0), Some(Error::Beta));
    assert_eq!(ss(1.0, 1.999), None);
    assert_eq!(
        AlphaBeta::<f64>::steady_state(0.0, t, 0.5, 0.1).err(),
        Some(Error::Resolution)
    );
    // The tracking loop: bandwidth in (0, (sqrt 2 - 1) / (pi T)).
    let limit = AlphaBeta::<f64>::max_bandwidth_hz(1e-3);
    assert!((limit - 131.8487).abs() < 1e-3, "{limit}");
    let tr = |f| AlphaBeta::<f64>::tracking(r, 1e-3, f, true).err();
    assert_eq!(tr(limit), Some(Error::Bandwidth));
    assert_eq!(tr(0.0), Some(Error::Bandwidth));
    assert_eq!(tr(f64::NAN), Some(Error::Bandwidth));
    assert_eq!(tr(0.99 * limit), None);
    let w = core::f64::consts::TAU * 5.0;
    let l = AlphaBeta::<f64>::tracking(r, 1e-3, 5.0, true).unwrap();
    assert_eq!(l.gains(), (1e-3 * (2.0 * w), 1e-3 * (w * w)));
    assert_eq!(l.snap(), Some(0.5 * 1e-3 * (w * w) * r));
}

fn paper_gains<F: Real>() -> Gains<F> {
    let f = F::from_f64;
    Gains {
        error_pole: f(200.0),
        adaptation_gain: f(160.0),
        boundary_layer: f(0.1),
        param_boundary_layers: [f(0.05); 4],
        nonparametric_bound: f(1.0),
        variation_bounds: [f(0.367), f(0.264), f(0.527), f(4.0)],
        adaptive: true,
        robust: true,
        torque_limit: None,
    }
}

#[test]
fn the_law_is_eq_24_29_by_hand_in_both_precisions() {
    fn step<F: Real>() -> (F, [F; 4])
    where
        Libm: Exp<F>,
    {
        let f = F::from_f64;
        let nominal = StaticFriction::<F, Libm>::new(f(3.67), f(2.64), f(5.27), f(40.0)).unwrap();
        let mut law = DecompositionLaw::new(f(0.76), nominal, f(1e-3), paper_gains()).unwrap();
        let reference = Reference {
            position: f(0.0),
            velocity: f(1e-3),
            acceleration: f(0.5),
        };
        let tau = law.update(f(1e-4), f(2e-3), &reference);
        (tau, law.adaptive_estimate())
    }
    // The same step written out in f64.
    let (q, v, lam, m) = (1e-4f64, 2e-3f64, 200.0, 0.76);
    let (e, ed) = (q, v - 1e-3);
    let r = ed + lam * e;
    let a = 0.5 - 2.0 * lam * ed - lam * lam * e;
    let ex = (-40.0 * v * v).exp();
    let y = [v, 1.0, ex, -5.27 * v * v * ex];
    let rho = [0.367, 0.264, 0.527, 4.0];
    let mut want = m * a + 3.67 * v + (2.64 + 5.27 * ex);
    let mut upc = [0.0; 4];
    for i in 0..4 {
        upc[i] = -160.0 * 1e-3 * y[i] * r;
        want += y[i] * upc[i];
        let fi = y[i] * r;
        let sat = if fi.abs() >= 0.05 {
            fi.signum()
        } else {
            fi / 0.05
        };
        want += y[i] * (-rho[i] * sat);
    }
    want -= if r.abs() >= 0.1 { r.signum() } else { r / 0.1 };
    let (tau64, u64_) = step::<f64>();
    assert!(
        (tau64 - want).abs() <= 1e-12 * want.abs(),
        "{tau64} vs {want}"
    );
    let (tau32, u32_) = step::<f32>();
    assert!(
        (f64::from(tau32) - want).abs() <= 1e-5 * want.abs(),
        "{tau32} vs {want}"
    );
    for i in 0..4 {
        assert!((u64_[i] - upc[i]).abs() <= 1e-12 * upc[i].abs());
        assert!((f64::from(u32_[i]) - upc[i]).abs() <= 1e-5 * upc[i].abs());
    }
}

#[test]
fn the_law_refuses_each_parameter_by_name() {
    let nominal = StaticFriction::<f64>::new(1.0, 1.0, 1.0, 1.0).unwrap();
    let build = |inertia, period, g| DecompositionLaw::new(inertia, nominal, period, g).err();
    let g = paper_gains::<f64>();
    assert_eq!(build(1.0, 1e-3, g), None);
    assert_eq!(build(0.0, 1e-3, g), Some(Error::Inertia));
    assert_eq!(build(1.0, f64::INFINITY, g), Some(Error::Period));
    let cases: [(Gains<f64>, Error); 7] = [
        (
            Gains {
                error_pole: 0.0,
                ..g
            },
            Error::ErrorPole,
        ),
        (
            Gains {
                adaptation_gain: -1.0,
                ..g
            },
            Error::AdaptationGain,
        ),
        (
            Gains {
                boundary_layer: f64::NAN,
                ..g
            },
            Error::BoundaryLayer,
        ),
        (
            Gains {
                param_boundary_layers: [0.1, 0.1, 0.0, 0.1],
                ..g
            },
            Error::ParamBoundaryLayers,
        ),
        (
            Gains {
                nonparametric_bound: -0.1,
                ..g
            },
            Error::NonparametricBound,
        ),
        (
            Gains {
                variation_bounds: [0.1, f64::INFINITY, 0.1, 0.1],
                ..g
            },
            Error::VariationBounds,
        ),
        (
            Gains {
                torque_limit: Some(0.0),
                ..g
            },
            Error::TorqueLimit,
        ),
    ];
    for (gains, error) in cases {
        assert_eq!(
            build(1.0, 1e-3, gains),
            Some(error),
            "{}",
            error.parameter()
        );
    }
    // An infinite limit is no limit; a finite one clips.
    let unlimited = Gains {
        torque_limit: Some(f64::INFINITY),
        ..g
    };
    assert_eq!(build(1.0, 1e-3, unlimited), None);
    let mut clipped = DecompositionLaw::new(
        1.0,
        nominal,
        1e-3,
        Gains {
            torque_limit: Some(0.5),
            ..g
        },
    )
    .unwrap();
    let far = Reference {
        position: 1.0,
        velocity: 0.0,
        acceleration: 0.0,
    };
    assert_eq!(clipped.update(0.0, 0.0, &far), 0.5);
    assert!(clipped.state_is_finite());
    clipped.reset();
    assert_eq!(clipped.integral(), [0.0; 4]);
    assert_eq!(
        StaticFriction::<f32>::new(1.0, -1.0, 0.0, 0.0).err(),
        Some(Error::Friction)
    );
    // sgn(0) = 0 (eq. 14): no friction at rest.
    assert_eq!(nominal.sliding(0.0), 0.0);
    assert_eq!(nominal.sliding(-0.0), 0.0);
    assert_eq!(sgn(f32::NAN), 0.0);
}

#[test]
fn clamp_limits_both_sides_and_keeps_what_is_inside() {
    assert_eq!(clamp(-5.0f64, -1.0, 1.0), -1.0);
    assert_eq!(clamp(5.0f64, -1.0, 1.0), 1.0);
    assert_eq!(clamp(0.25f64, -1.0, 1.0), 0.25);
    assert_eq!(clamp(-1.0f32, -1.0, 1.0), -1.0);
    assert_eq!(clamp(-0.5f32, -1.0, 1.0), -0.5);
}

#[test]
fn the_torque_limit_clips_either_sign() {
    // A large error either way: the law asks for far more than 2 N m.
    let nominal = StaticFriction::<f64, Libm>::new(3.67, 2.64, 5.27, 40.0).unwrap();
    let gains = Gains {
        torque_limit: Some(2.0),
        ..paper_gains()
    };
    let reference = Reference {
        position: 0.0,
        velocity: 0.0,
        acceleration: 0.0,
    };
    let mut law = DecompositionLaw::new(0.76, nominal, 1e-3, gains).unwrap();
    assert_eq!(law.update(0.5, 0.0, &reference), -2.0); // ahead: pushed back
    law.reset();
    assert_eq!(law.update(-0.5, 0.0, &reference), 2.0); // behind: pushed on
    law.reset();
    let small = law.update(1e-7, 0.0, &reference);
    assert!(small.abs() < 2.0 && small != 0.0, "{small}"); // inside: not clipped
}

/// `libm::exp`, counting its calls (one test uses it).
#[derive(Debug, Clone, Copy)]
struct CountingExp;

static EXP_CALLS: core::sync::atomic::AtomicUsize = core::sync::atomic::AtomicUsize::new(0);

impl Exp<f64> for CountingExp {
    fn exp(x: f64) -> f64 {
        EXP_CALLS.fetch_add(1, core::sync::atomic::Ordering::Relaxed);
        libm::exp(x)
    }
}

#[test]
fn a_repeated_velocity_reuses_its_stribeck_factor_and_gives_the_same_torque() {
    // Without the adaptive term the torque depends on the present inputs
    // alone, so each update must give, bit for bit, what a fresh law (no
    // factor kept) gives for the same inputs; the factor is taken once per
    // change of velocity (+0 and -0 are one velocity: both exponents are -0).
    let nominal = StaticFriction::<f64, CountingExp>::new(3.67, 2.64, 5.27, 40.0).unwrap();
    let gains = Gains {
        adaptive: false,
        ..paper_gains()
    };
    let fresh = DecompositionLaw::new(0.76, nominal, 1e-3, gains).unwrap();
    let mut law = fresh.clone();
    let reference = Reference {
        position: 1e-4,
        velocity: 1e-3,
        acceleration: 0.5,
    };
    let velocities = [
        2e-3, 2e-3, 5e-3, 5e-3, 5e-3, 2e-3, 0.0, -0.0, 0.0, 2e-3, -2e-3,
    ];
    let mut taken = 0;
    for (k, &v) in velocities.iter().enumerate() {
        let q = 1e-4 * k as f64;
        let before = EXP_CALLS.load(core::sync::atomic::Ordering::Relaxed);
        let tau = law.update(q, v, &reference);
        taken += EXP_CALLS.load(core::sync::atomic::Ordering::Relaxed) - before;
        let want = fresh.clone().update(q, v, &reference);
        assert_eq!(tau.to_bits(), want.to_bits(), "step {k}: {tau} vs {want}");
    }
    // 2e-3, 5e-3, 2e-3, 0, 2e-3, -2e-3: six changes.
    assert_eq!(taken, 6);
}
