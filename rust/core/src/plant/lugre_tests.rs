//! The LuGre joint: configuration, refusals and the model's steady state
//! (the stiff-reference comparison is tests/test_lugre_reference.py).

use crate::config::{
    AnyFriction, AnyIntegrator, FrictionConfig, IntegratorConfig, LuGreFrictionConfig, PlantConfig,
    Rk4Config, TaylorConfig,
};
use crate::friction::FrictionParams;
use crate::plant::{FlexibleMode, LUGRE_TOLERANCE};
use crate::preset;

const DT: f64 = 1e-3;

fn lugre(fields: LuGreFrictionConfig) -> PlantConfig {
    PlantConfig {
        friction: FrictionConfig::LuGre(fields),
        ..PlantConfig::default()
    }
}

#[test]
fn the_damping_left_to_the_plant_is_half_critical_for_its_inertia() {
    let plant = lugre(LuGreFrictionConfig::default())
        .build("plant")
        .unwrap();
    let model = plant.friction_model().lugre().unwrap();
    assert_eq!(model.bristle_stiffness(), 1e5);
    assert_eq!(model.bristle_damping(), Some((1e5f64 * 0.76).sqrt()));
    // The plant says what it was built from, the damping written out, and
    // that builds the same plant.
    let described = plant.config();
    let FrictionConfig::LuGre(f) = &described.friction else {
        panic!("kind")
    };
    assert_eq!(f.bristle_damping, Some((1e5f64 * 0.76).sqrt()));
    assert_eq!(described.build("").unwrap().config(), described);
    // The controller's nominal model is the static part.
    assert_eq!(plant.friction_params(), &FrictionParams::paper());
    assert_eq!(
        described.ripple_amplitude,
        Some(0.0),
        "no ripple unless asked"
    );
}

#[test]
fn bad_bristles_and_rk4_are_refused_at_their_paths() {
    let e = |c: PlantConfig| c.build("plant").unwrap_err().to_string();
    let stiff = |v| {
        lugre(LuGreFrictionConfig {
            bristle_stiffness: v,
            ..Default::default()
        })
    };
    for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let m = e(stiff(v));
        assert!(
            m.starts_with("plant.friction.bristle_stiffness: must be"),
            "{m}"
        );
    }
    for v in [-1.0, f64::NAN, f64::INFINITY] {
        let m = e(lugre(LuGreFrictionConfig {
            bristle_damping: Some(v),
            ..Default::default()
        }));
        assert!(
            m.starts_with("plant.friction.bristle_damping: must be"),
            "{m}"
        );
    }
    let m = e(lugre(LuGreFrictionConfig {
        coulomb: -1.0,
        ..Default::default()
    }));
    assert!(m.starts_with("plant.friction.coulomb: must be"), "{m}");
    let m = e(PlantConfig {
        integrator: IntegratorConfig::Rk4(Rk4Config { substeps: 10 }),
        ..lugre(LuGreFrictionConfig::default())
    });
    assert!(
        m.starts_with("plant.integrator: must be the error-controlled kind 'taylor'"),
        "{m}"
    );
    // From JSON: the kind's fields at their paths.
    let e: Result<crate::config::Config, _> = serde_json::from_str(
        r#"{"plant": {"friction": {"kind": "lugre", "bristle_stiffness": "x"}}}"#,
    );
    assert!(e.is_err());
}

#[test]
fn steady_sliding_is_the_static_map() {
    let base = lugre(LuGreFrictionConfig::default());
    let map = FrictionParams::paper();
    for v in [-2.5, -0.4, -0.01, 0.003, 0.05, 0.5, 3.0] {
        let mut p = PlantConfig {
            velocity: v,
            ..base.clone()
        }
        .build("")
        .unwrap();
        let model = *p.friction_model().lugre().unwrap();
        p.set_state_with(0.0, v, model.steady_deflection(v))
            .unwrap();
        let tau = map.sliding(v);
        assert!((p.friction() - tau).abs() <= 1e-12 * tau.abs(), "v {v}");
        for _ in 0..200 {
            p.step(tau, DT).unwrap();
        }
        assert!(
            (p.velocity() - v).abs() <= 1e-9 * v.abs(),
            "v {v}: {}",
            p.velocity()
        );
        assert!((p.position() - 0.2 * v).abs() <= 1e-9 * v.abs(), "v {v}");
        assert!((p.friction() - tau).abs() <= 1e-9 * tau.abs(), "v {v}");
        assert!(!p.stuck());
    }
}

#[test]
fn presliding_holds_below_breakaway_with_an_elastic_deflection() {
    let mut p = lugre(LuGreFrictionConfig::default()).build("").unwrap();
    assert_eq!(p.bristle_deflection(), 0.0);
    for _ in 0..3000 {
        p.step(5.0, DT).unwrap();
    }
    // Settled: the friction holds the torque, F = sigma0 z, z = tau/sigma0.
    assert!(
        (p.bristle_deflection() - 5e-5).abs() < 1e-12,
        "{}",
        p.bristle_deflection()
    );
    // The joint moved a little further than the bristles deflect (while
    // it moved, part of v went into sliding: dz/dt = v - sigma0 |v| z/g).
    let slid = p.position() - p.bristle_deflection();
    assert!(slid > 0.0 && slid < 1e-4, "{}", p.position());
    assert!(p.velocity().abs() < 1e-9);
    assert!((p.friction() - 5.0).abs() < 1e-6);
}

#[test]
fn bristle_state_is_set_within_its_bound_and_zero_for_the_static_map() {
    let mut p = lugre(LuGreFrictionConfig::default()).build("").unwrap();
    let bound = p.friction_model().lugre().unwrap().deflection_bound();
    p.set_state_with(0.1, 0.0, -bound).unwrap();
    assert_eq!((p.position(), p.bristle_deflection()), (0.1, -bound));
    assert!((p.friction() + 7.91).abs() < 1e-12);
    let e = p
        .set_state_with(0.0, 0.0, 1.01 * bound)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("Plant: bristle_deflection must be within"),
        "{e}"
    );
    assert!(p.set_state_with(0.0, 0.0, f64::NAN).is_err());
    assert_eq!(p.bristle_deflection(), -bound, "a refusal leaves the state");
    p.set_state(0.0, 0.0).unwrap();
    assert_eq!(p.bristle_deflection(), 0.0);
    let mut s = PlantConfig::default().build("").unwrap();
    assert!(s.set_state_with(0.0, 0.0, 0.0).is_ok());
    assert_eq!(s.bristle_deflection(), 0.0);
    let e = s.set_state_with(0.0, 0.0, 1e-6).unwrap_err().to_string();
    assert!(
        e.contains("static friction map has no bristle state"),
        "{e}"
    );
}

#[test]
fn flexible_lugre_joint_rings_and_settles() {
    let mut p = PlantConfig {
        flexible: Some(FlexibleMode::paper().config()),
        ..lugre(LuGreFrictionConfig::default())
    }
    .build("")
    .unwrap();
    for _ in 0..200 {
        p.step(20.0, DT).unwrap();
    }
    assert!(p.velocity() > 0.0 && p.link_velocity() > 0.0);
    for _ in 0..4000 {
        p.step(0.0, DT).unwrap();
    }
    // At rest again, the motor held by the bristles against the spring.
    assert!(p.velocity().abs() < 1e-8 && p.link_velocity().abs() < 1e-8);
    let bound = p.friction_model().lugre().unwrap().deflection_bound();
    assert!(p.bristle_deflection().abs() <= bound);
    assert!((p.spring_torque() + p.friction()).abs() < 1e-5);
    let AnyFriction::LuGre(_) = p.friction_model() else {
        panic!("kind")
    };
}

/// The Taylor integrator with the tolerance `tolerance` (None: the kind's).
fn taylor(tolerance: Option<f64>) -> IntegratorConfig {
    IntegratorConfig::Taylor(TaylorConfig { tolerance })
}

/// The positions, velocities and deflections of `config` under a torque
/// that presses into presliding, breaks away and reverses.
fn run(config: &PlantConfig) -> Vec<(f64, f64, f64)> {
    let mut p = config.build("").unwrap();
    (0..600)
        .map(|i| {
            let t = i as f64 * DT;
            p.step(15.0 * (std::f64::consts::TAU * 2.0 * t).sin(), DT)
                .unwrap();
            (p.position(), p.velocity(), p.bristle_deflection())
        })
        .collect()
}

#[test]
fn the_tolerance_left_to_the_plant_is_the_friction_kinds() {
    let resolved = |config: &PlantConfig| match config.build("").unwrap().integrator() {
        AnyIntegrator::Taylor(t) => t.tolerance,
        AnyIntegrator::Rk4(_) => panic!("kind"),
    };
    assert_eq!(TaylorConfig::default().tolerance, None);
    // LuGre: its own default; the static map: the preset's.
    let dynamic = lugre(LuGreFrictionConfig::default());
    assert_eq!(resolved(&dynamic), Some(LUGRE_TOLERANCE));
    assert_eq!(LUGRE_TOLERANCE, 2e-10);
    assert_eq!(resolved(&PlantConfig::default()), Some(preset::TOLERANCE));
    assert_eq!(preset::TOLERANCE, 1e-13);
    // A given tolerance is honoured by either kind.
    for tolerance in [1e-13, 1e-11] {
        let given = PlantConfig {
            integrator: taylor(Some(tolerance)),
            ..dynamic.clone()
        };
        assert_eq!(resolved(&given), Some(tolerance));
        let given_static = PlantConfig {
            integrator: taylor(Some(tolerance)),
            ..PlantConfig::default()
        };
        assert_eq!(resolved(&given_static), Some(tolerance));
    }
    // The plant says the tolerance in force; that builds the same plant,
    // step for step.
    let described = dynamic.build("").unwrap().config();
    assert_eq!(described.integrator, taylor(Some(LUGRE_TOLERANCE)));
    assert_eq!(described.build("").unwrap().config(), described);
    assert_eq!(run(&described), run(&dynamic));
    let described_static = PlantConfig::default().build("").unwrap().config();
    assert_eq!(described_static.integrator, taylor(Some(1e-13)));
    assert_eq!(run(&described_static), run(&PlantConfig::default()));
}

#[test]
fn the_lugre_default_is_its_own_tolerance_and_an_explicit_one_is_kept() {
    let default = run(&lugre(LuGreFrictionConfig::default()));
    let at = |tolerance: f64| {
        run(&PlantConfig {
            integrator: taylor(Some(tolerance)),
            ..lugre(LuGreFrictionConfig::default())
        })
    };
    assert_eq!(default, at(2e-10), "the default is 2e-10");
    let fine = at(1e-13);
    assert_ne!(default, fine, "an explicit 1e-13 is not the default");
    // The two agree to their tolerances' accuracy: well within 1e-3 of a
    // count of the paper's encoder (6.1e-9 rad) in position.
    let count = std::f64::consts::TAU / 1_024_000.0;
    let worst = default
        .iter()
        .zip(&fine)
        .map(|(a, b)| (a.0 - b.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3 * count, "{worst:e} rad");
    assert!(worst > 0.0);
}
