use super::*;
use crate::config::controller::DecompositionConfig;
use crate::controllers::DecompositionController;
use crate::estimators::BackwardDifference;
use crate::plant::tests::{
    build_plant, plant_config, taylor_integrator, with_substeps, IntegratorConfig, PlantConfig,
};
use crate::references::{CosineReference, Reference};
use crate::simulation::Simulation;

fn from_json(text: &str) -> CoreResult<Config> {
    Config::deserialize(&mut serde_json::Deserializer::from_str(text))
}

fn error(text: &str) -> String {
    match from_json(text) {
        Ok(c) => c.validate().unwrap_err().to_string(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn paper_round_trips_through_json() {
    let text = serde_json::to_string(&Config::paper()).unwrap();
    assert!(
        text.starts_with(r#"{"encoder":{"pulses_per_rev":1024000"#),
        "{text}"
    );
    assert!(
        text.contains(r#""estimator":{"kind":"backward","#),
        "{text}"
    );
    assert_eq!(from_json(&text).unwrap(), Config::paper());
    assert_eq!(from_json("{}").unwrap(), Config::paper());
    Config::paper().validate().unwrap();
}

#[test]
fn range_errors_name_the_field_path() {
    let cases = [
        (
            r#"{"plant": {"friction": {"coulomb": -1.0}}}"#,
            "plant.friction.coulomb: must be a finite number >= 0, got -1.0",
        ),
        (
            r#"{"plant": {"inertia": 0.0}}"#,
            "plant.inertia: must be a finite number > 0, got 0.0",
        ),
        (
            r#"{"plant": {"flexible": {"link_fraction": 1.0}}}"#,
            "plant.flexible.link_fraction: must be",
        ),
        (
            r#"{"plant": {"ripple_period": 0.0}}"#,
            "plant.ripple_period: must be a finite number > 0, got 0.0",
        ),
        (
            r#"{"encoder": {"pulses_per_rev": 0}}"#,
            "encoder.pulses_per_rev: must be an integer >= 1, got 0",
        ),
        (
            r#"{"estimator": {"kind": "backward", "max_steps": 0}}"#,
            "estimator.max_steps: must be an integer in [1, 1048576], got 0",
        ),
        (
            r#"{"estimator": {"kind": "fixed", "steps": -2}}"#,
            "estimator.steps: must be an integer in [1, 1048576], got -2",
        ),
        (
            r#"{"estimator": {"kind": "foaw", "fit": "least"}}"#,
            "estimator.fit: must be one of \"end\", \"best\", got \"least\"",
        ),
        (
            r#"{"estimator": {"kind": "foaw", "noise_band": -1.0}}"#,
            "estimator.noise_band: must be a finite number >= 0, got -1",
        ),
        (
            r#"{"estimator": {"kind": "kalman", "accel_noise": 0.0}}"#,
            "estimator.accel_noise: must be a finite number > 0, got 0",
        ),
        (
            r#"{"estimator": {"kind": "tracking_loop", "bandwidth_hz": 200.0}}"#,
            "estimator.bandwidth_hz: must be in (0, 131.84",
        ),
        (
            r#"{"controller": {"kind": "decomposition", "nominal": {"stribeck": -1.0}}}"#,
            "controller.nominal.stribeck: must be a finite number >= 0",
        ),
        (
            r#"{"controller": {"kind": "pd", "error_pole": -5.0}}"#,
            "controller.error_pole: must be a finite number > 0, got -5.0",
        ),
        (
            r#"{"reference": {"kind": "sampled"}}"#,
            "reference.sampled_position: must be at least one sample",
        ),
        (
            r#"{"period": 0.0}"#,
            "period: must be a finite number > 0, got 0.0",
        ),
        (
            r#"{"duration": -1.0}"#,
            "duration: must be a finite number >= 0, got -1.0",
        ),
    ];
    for (text, want) in cases {
        let got = error(text);
        assert!(got.starts_with(want), "{text}: {got}");
    }
}

#[test]
fn schema_errors_name_the_field_path() {
    let cases = [
        (
            r#"{"estimator": {"kind": "backward", "max_steps": "x"}}"#,
            "estimator.max_steps",
            true,
        ),
        (
            r#"{"controller": {"kind": "pd", "inertia": true}}"#,
            "controller.inertia",
            true,
        ),
        (
            r#"{"plant": {"friction": {"coulomb": "a"}}}"#,
            "plant.friction.coulomb",
            true,
        ),
        (r#"{"plant": {"inertiaa": 1.0}}"#, "plant.inertiaa", false),
        (
            r#"{"estimator": {"kind": "kalmanx"}}"#,
            "estimator.kind",
            false,
        ),
        (r#"{"speed": 1.0}"#, "speed", false),
        (
            r#"{"controller": {"param_boundary_layers": [0.1, 0.1]}}"#,
            "controller.param_boundary_layers",
            false,
        ),
    ];
    for (text, path, wrong_type) in cases {
        match from_json(text) {
            Err(CoreError::Schema {
                path: p,
                wrong_type: w,
                message,
            }) => {
                assert_eq!((p.as_str(), w), (path, wrong_type), "{text}: {message}");
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    let e = from_json(r#"{"plant": {"inertiaa": 1.0}}"#).unwrap_err();
    assert!(e.to_string().contains("unknown field `inertiaa`"), "{e}");
}

#[test]
fn a_table_without_kind_is_the_default_kind() {
    let c = from_json(r#"{"estimator": {"max_steps": 50}}"#).unwrap();
    match c.estimator {
        EstimatorConfig::Backward(b) => assert_eq!(b.max_steps, 50),
        other => panic!("{other:?}"),
    }
    let c = from_json(r#"{"estimator": {"kind": "euler"}}"#).unwrap();
    assert_eq!(c.estimator.kind(), "euler");
}

#[test]
fn schema_lists_every_kind_with_docs() {
    let s = Config::full_schema();
    assert_eq!(
        s.estimator.iter().map(|k| k.kind).collect::<Vec<_>>(),
        EstimatorConfig::KINDS
    );
    assert_eq!(s.friction[0].kind, "static");
    assert_eq!(s.friction[0].section.fields[2].name, "static");
    assert_eq!(
        s.integrator.iter().map(|k| k.kind).collect::<Vec<_>>(),
        ["taylor", "rk4"]
    );
    for kind in &s.estimator {
        assert_eq!(kind.default.kind(), kind.kind);
        assert!(!kind.doc.trim().is_empty());
    }
    let kinds = s.friction.iter().map(|k| &k.section);
    let kinds = kinds.chain(s.integrator.iter().map(|k| &k.section));
    for section in [&s.config, &s.encoder, &s.flexible, &s.plant]
        .into_iter()
        .chain(kinds)
    {
        assert!(section.fields.iter().all(|f| !f.doc.trim().is_empty()));
    }
    // A field shared by several kinds has one default (Python's flat view).
    let text = serde_json::to_value(&s).unwrap();
    for group in ["estimator", "controller", "reference"] {
        let mut seen = std::collections::BTreeMap::new();
        for kind in text[group].as_array().unwrap() {
            for (name, value) in kind["default"].as_object().unwrap() {
                if name != "kind" {
                    let first = seen.entry(name.clone()).or_insert_with(|| value.clone());
                    assert_eq!(first, value, "{group}.{name}");
                }
            }
        }
    }
}

/// The paper experiment composed by hand from the preset constants: the
/// configuration's defaults must build exactly this.
fn paper_by_hand() -> Simulation {
    let enc = Encoder::ideal(p::PULSES_PER_REV as i64).unwrap();
    let est = BackwardDifference::new(
        enc.resolution(),
        p::PERIOD,
        p::MIN_PULSES as i64,
        p::MAX_STEPS as i64,
    )
    .unwrap();
    let friction = FrictionParams::new(
        p::VISCOUS_FRICTION,
        p::COULOMB_FRICTION,
        p::STATIC_FRICTION,
        p::STRIBECK,
    )
    .unwrap();
    let plant = build_plant(
        p::INERTIA,
        friction,
        PlantConfig {
            integrator: with_substeps(taylor_integrator(), p::SUBSTEPS as i64),
            ripple_amplitude: Some(
                crate::Ripple::new(p::RIPPLE_AMPLITUDE, p::RIPPLE_PERIOD, p::RIPPLE_PHASE)
                    .unwrap()
                    .amplitude(),
            ),
            ripple_period: crate::Ripple::new(
                p::RIPPLE_AMPLITUDE,
                p::RIPPLE_PERIOD,
                p::RIPPLE_PHASE,
            )
            .unwrap()
            .period(),
            ripple_phase: crate::Ripple::new(
                p::RIPPLE_AMPLITUDE,
                p::RIPPLE_PERIOD,
                p::RIPPLE_PHASE,
            )
            .unwrap()
            .phase(),
            ..plant_config()
        },
    )
    .unwrap();
    let controller = DecompositionController::new(
        p::INERTIA,
        friction,
        p::PERIOD,
        DecompositionConfig::default(),
    )
    .unwrap();
    let reference =
        CosineReference::new(p::REFERENCE_AMPLITUDE, p::REFERENCE_ANGULAR_FREQUENCY).unwrap();
    Simulation::new(
        enc,
        AnyEstimator::Backward(est),
        AnyController::Decomposition(controller),
        plant,
        AnyReference::Cosine(reference),
        p::PERIOD,
    )
    .unwrap()
}

#[test]
fn paper_config_builds_the_preset_experiment() {
    let mut a = Simulation::from_config(&Config::paper()).unwrap();
    let mut b = paper_by_hand();
    assert_eq!(a.run(3000).unwrap(), b.run(3000).unwrap());
    // The tolerance left to the plant is the static map's, the preset's.
    assert_eq!(
        a.plant().integrator().config(),
        IntegratorConfig::Taylor(TaylorConfig {
            tolerance: Some(p::TOLERANCE)
        })
    );
    assert_eq!(IntegratorConfig::default().kind(), p::INTEGRATOR);
    match a.estimator() {
        AnyEstimator::Backward(e) => {
            assert_eq!(
                (e.min_pulses(), e.max_steps()),
                (p::MIN_PULSES, p::MAX_STEPS)
            )
        }
        other => panic!("{other:?}"),
    }
}

fn decomposition(parts: &Parts) -> &DecompositionController {
    match &parts.controller {
        AnyController::Decomposition(c) => c,
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_nominal_model_defaults_to_the_plant() {
    let own = r#"{"plant": {"inertia": 0.05, "friction":
        {"viscous": 0.02, "coulomb": 0.3, "static": 0.15, "stribeck": 200.0}}}"#;
    let parts = from_json(own).unwrap().build().unwrap();
    let c = decomposition(&parts);
    assert_eq!(c.inertia(), 0.05);
    assert_eq!(
        *c.nominal(),
        FrictionParams::new(0.02, 0.3, 0.15, 200.0).unwrap()
    );
    // Given, the model is the user's, not the plant's.
    let given = r#"{"plant": {"inertia": 0.05}, "controller":
        {"kind": "decomposition", "inertia": 0.06, "nominal": {"coulomb": 0.2}}}"#;
    let parts = from_json(given).unwrap().build().unwrap();
    let c = decomposition(&parts);
    assert_eq!(c.inertia(), 0.06);
    assert_eq!(c.nominal().coulomb(), 0.2);
    assert_eq!(c.nominal().viscous(), p::VISCOUS_FRICTION);
    // A bad nominal value is named at the controller's path.
    let e = error(r#"{"controller": {"kind": "pd", "inertia": -1.0}}"#);
    assert!(e.starts_with("controller.inertia: "), "{e}");
}

#[test]
fn own_friction_has_no_ripple_unless_asked() {
    let ripple = |text: &str| {
        let parts = from_json(text).unwrap().build().unwrap();
        parts.plant.ripple().amplitude()
    };
    assert_eq!(ripple("{}"), p::RIPPLE_AMPLITUDE);
    assert_eq!(ripple(r#"{"plant": {"friction": {"coulomb": 0.3}}}"#), 0.0);
    assert_eq!(
        ripple(r#"{"plant": {"friction": {"coulomb": 0.3}, "ripple_amplitude": 0.05}}"#),
        0.05
    );
    assert_eq!(ripple(r#"{"plant": {"ripple_amplitude": 0.0}}"#), 0.0);
}

#[test]
fn sine_kind_builds_with_field_paths() {
    let c = from_json(r#"{"reference": {"kind": "sine", "amplitude": 0.02, "frequency_hz": 0.2}}"#)
        .unwrap();
    let parts = c.build().unwrap();
    let s = parts.reference.at(1.25);
    let w = 2.0 * std::f64::consts::PI * 0.2;
    assert!((s.position - 0.02 * (w * 1.25).sin()).abs() < 1e-15);
    let e = error(r#"{"reference": {"kind": "sine", "frequency_hz": -1.0}}"#);
    assert!(e.starts_with("reference.frequency_hz: "), "{e}");
}

#[test]
fn built_kinds_are_their_estimator_and_controller() {
    // AnyEstimator / AnyController only dispatch: every method of each
    // built kind gives what the estimator or controller inside gives, over
    // counts that move fast, slowly and stand still, and reset starts the
    // kind afresh.
    use crate::controllers::Controller;
    use crate::estimators::VelocityEstimator;
    use crate::references::RefSample;
    let counts: Vec<i64> = (0..400i64)
        .map(|k| {
            if k < 200 {
                k * k / 40
            } else {
                1000 - (k - 200) / 7
            }
        })
        .collect();
    for kind in EstimatorConfig::KINDS {
        let config = from_json(&format!(r#"{{"estimator": {{"kind": "{kind}"}}}}"#)).unwrap();
        let mut any = config.build().unwrap().estimator;
        let mut inner: Box<dyn VelocityEstimator> = match any.clone() {
            AnyEstimator::Backward(e) => Box::new(e),
            AnyEstimator::Euler(e) => Box::new(e),
            AnyEstimator::Fixed(e) => Box::new(e),
            AnyEstimator::Differentiator(e) => Box::new(e),
            AnyEstimator::Foaw(e) => Box::new(e),
            AnyEstimator::Kalman(e) => Box::new(e),
            AnyEstimator::TrackingLoop(e) => Box::new(e),
        };
        let (mut windows, mut velocities) = (Vec::new(), Vec::new());
        for &c in &counts {
            let v = any.update(c);
            assert_eq!(v.to_bits(), inner.update(c).to_bits(), "{kind}");
            assert_eq!(any.velocity().to_bits(), v.to_bits(), "{kind}");
            assert_eq!(
                any.velocity().to_bits(),
                inner.velocity().to_bits(),
                "{kind}"
            );
            assert_eq!(any.window(), inner.window(), "{kind}");
            assert_eq!(any.bound().to_bits(), inner.bound().to_bits(), "{kind}");
            windows.push(any.window());
            velocities.push(v);
        }
        assert_eq!(any.resolution(), inner.resolution(), "{kind}");
        assert_eq!(any.period(), inner.period(), "{kind}");
        // The sequence exercises more than the trivial values.
        assert!(
            velocities.iter().any(|v| *v != 0.0 && v.abs() != 1.0),
            "{kind}"
        );
        if !matches!(
            *kind,
            "euler" | "differentiator" | "kalman" | "tracking_loop"
        ) {
            assert!(windows.iter().any(|&w| w > 1), "{kind}");
            assert!(any.bound() > 0.0 && any.bound().is_finite(), "{kind}");
        }
        any.reset();
        let mut fresh = config.build().unwrap().estimator;
        for &c in &counts[..50] {
            assert_eq!(
                any.update(c).to_bits(),
                fresh.update(c).to_bits(),
                "{kind} reset"
            );
        }
    }
    let rf = RefSample {
        position: 1e-3,
        velocity: 2e-3,
        acceleration: 0.0,
    };
    for kind in ControllerConfig::KINDS {
        // The probe moves (the regressor, hence the adaptive term, is 0 at
        // rest); the decomposition law's integral changes it, and reset
        // forgets it.
        let probe = |c: &mut AnyController| c.update(1e-3, 2e-3, &rf).to_bits();
        let config = from_json(&format!(r#"{{"controller": {{"kind": "{kind}"}}}}"#)).unwrap();
        let mut any = config.build().unwrap().controller;
        let first = probe(&mut any.clone());
        for k in 1..20 {
            any.update(1e-2 * k as f64, 0.5, &rf);
        }
        let kept = probe(&mut any.clone());
        assert_eq!(kept != first, *kind == "decomposition", "{kind}");
        any.reset();
        assert_eq!(probe(&mut any), first, "{kind}");
    }
}

#[test]
fn the_integrator_is_a_kind_whose_other_fields_are_refused_at_their_path() {
    let c = from_json(r#"{"plant": {"integrator": {"kind": "rk4", "substeps": 7}}}"#).unwrap();
    assert_eq!(
        c.plant.integrator,
        IntegratorConfig::Rk4(Rk4Config { substeps: 7 })
    );
    assert_eq!(
        c.build().unwrap().plant.integrator().config(),
        IntegratorConfig::Rk4(Rk4Config { substeps: 7 })
    );
    // A field of the other kind is refused, never ignored.
    let e = error(r#"{"plant": {"integrator": {"kind": "taylor", "substeps": 5}}}"#);
    assert!(
        e.starts_with("plant.integrator.substeps: unknown field"),
        "{e}"
    );
    let e = error(r#"{"plant": {"integrator": {"kind": "rk4", "tolerance": 1e-9}}}"#);
    assert!(
        e.starts_with("plant.integrator.tolerance: unknown field"),
        "{e}"
    );
    // A bare tag is the kind with its defaults; an unknown tag is named.
    let c = from_json(r#"{"plant": {"integrator": "rk4"}}"#).unwrap();
    assert_eq!(
        c.plant.integrator,
        IntegratorConfig::Rk4(Rk4Config::default())
    );
    let e = error(r#"{"plant": {"integrator": "euler"}}"#);
    assert!(
        e.starts_with("plant.integrator: unknown variant `euler`"),
        "{e}"
    );
    // Ranges are checked at the integrator's own path.
    let e = error(r#"{"plant": {"integrator": {"kind": "rk4", "substeps": 0}}}"#);
    assert!(e.starts_with("plant.integrator.substeps: must be"), "{e}");
    let e = error(r#"{"plant": {"integrator": {"kind": "taylor", "tolerance": 1e-3}}}"#);
    assert!(e.starts_with("plant.integrator.tolerance: must be"), "{e}");
}

#[test]
fn friction_is_a_kind_defaulting_to_the_static_map_of_table_1() {
    let c = from_json(r#"{"plant": {"friction": {"coulomb": 2.0}}}"#).unwrap();
    let friction = c.plant.friction.params("plant.friction").unwrap();
    assert_eq!(friction.coulomb(), 2.0);
    assert_eq!(friction.viscous(), p::VISCOUS_FRICTION);
    let c = from_json(r#"{"plant": {"friction": {"kind": "static", "stribeck": 3.0}}}"#).unwrap();
    assert_eq!(c.plant.friction.kind(), "static");
    let e = error(r#"{"plant": {"friction": {"kind": "lumped"}}}"#);
    assert!(
        e.starts_with("plant.friction.kind: unknown variant `lumped`"),
        "{e}"
    );
    let e = error(r#"{"plant": {"friction": {"coulomb": -1.0}}}"#);
    assert!(e.starts_with("plant.friction.coulomb: must be"), "{e}");
    let e = error(r#"{"controller": {"nominal": {"static": -1.0}}}"#);
    assert!(e.starts_with("controller.nominal.static: must be"), "{e}");
    assert_eq!(
        FrictionParams::paper().config(),
        FrictionConfig::default(),
        "Table 1 is the default"
    );
}

#[test]
fn a_plant_says_what_it_is_built_from() {
    for text in [
        r#"{}"#,
        r#"{"plant": {"integrator": {"kind": "rk4", "substeps": 3}, "position": 0.5}}"#,
        r#"{"plant": {"friction": {"coulomb": 1.0}, "ripple_amplitude": 0.25,
             "ripple_phase": 0.3, "velocity": -0.2,
             "flexible": {"link_fraction": 0.4, "frequency_hz": 30.0}}}"#,
    ] {
        let config = from_json(text).unwrap().plant;
        let mut a = config.build("plant").unwrap();
        let described = a.config();
        // The ripple and the Taylor tolerance in force are written out;
        // every other field as given.
        assert_eq!(
            described.ripple_amplitude,
            Some(config.effective_ripple_amplitude())
        );
        let integrator = match &described.integrator {
            IntegratorConfig::Taylor(t) => {
                assert_eq!(t.tolerance, Some(p::TOLERANCE));
                config.integrator.clone()
            }
            rk4 => rk4.clone(),
        };
        assert_eq!(
            PlantConfig {
                ripple_amplitude: config.ripple_amplitude,
                integrator,
                ..described.clone()
            },
            config
        );
        let mut b = described.build("plant").unwrap();
        for k in 0..400 {
            let torque = 9.0 * (k as f64 * 0.02).sin();
            a.step(torque, 1e-3).unwrap();
            b.step(torque, 1e-3).unwrap();
            assert_eq!(
                (a.position(), a.velocity(), a.friction()),
                (b.position(), b.velocity(), b.friction())
            );
        }
        // As built, not as it stands now.
        assert_eq!(a.config(), described);
    }
}

#[test]
fn kind_may_come_anywhere_in_its_table() {
    // Each pair: the same configuration with `kind` first and later.
    let pairs = [
        (
            r#"{"estimator": {"kind": "fixed", "steps": 7}}"#,
            r#"{"estimator": {"steps": 7, "kind": "fixed"}}"#,
        ),
        (
            r#"{"plant": {"friction": {"kind": "static", "coulomb": 1.5, "viscous": 2.0}}}"#,
            r#"{"plant": {"friction": {"coulomb": 1.5, "viscous": 2.0, "kind": "static"}}}"#,
        ),
        (
            r#"{"plant": {"integrator": {"kind": "rk4", "substeps": 12}, "inertia": 0.5}}"#,
            r#"{"plant": {"inertia": 0.5, "integrator": {"substeps": 12, "kind": "rk4"}}}"#,
        ),
        (
            r#"{"controller": {"kind": "pd", "inertia": 0.7, "error_pole": 30.0}}"#,
            r#"{"controller": {"inertia": 0.7, "error_pole": 30.0, "kind": "pd"}}"#,
        ),
        (
            r#"{"reference": {"kind": "ramp", "velocity": 0.2}}"#,
            r#"{"reference": {"velocity": 0.2, "kind": "ramp"}}"#,
        ),
        (
            r#"{"controller": {"kind": "decomposition", "param_boundary_layers": [0.1, 0.1, 0.1, 0.1]}}"#,
            r#"{"controller": {"param_boundary_layers": [0.1, 0.1, 0.1, 0.1], "kind": "decomposition"}}"#,
        ),
    ];
    for (first, later) in pairs {
        let (a, b) = (from_json(first).unwrap(), from_json(later).unwrap());
        assert_eq!(a, b, "{later}");
        assert_ne!(a, Config::default(), "{first}");
    }
    // Errors in the entries before `kind` keep their exact path.
    let cases = [
        (
            r#"{"estimator": {"max_steps": "x", "kind": "backward"}}"#,
            "estimator.max_steps",
            true,
        ),
        (
            r#"{"estimator": {"foo": 1, "kind": "backward"}}"#,
            "estimator.foo",
            false,
        ),
        (
            r#"{"estimator": {"steps": 5, "kind": "backward"}}"#,
            "estimator.steps",
            false,
        ),
        (
            r#"{"plant": {"friction": {"coulomb": "a", "kind": "static"}}}"#,
            "plant.friction.coulomb",
            true,
        ),
        (
            r#"{"plant": {"integrator": {"substeps": 1.5, "kind": "rk4"}}}"#,
            "plant.integrator.substeps",
            true,
        ),
        (
            r#"{"estimator": {"max_steps": 5, "kind": "kalmanx"}}"#,
            "estimator.kind",
            false,
        ),
        (
            r#"{"controller": {"param_boundary_layers": [0.1], "kind": "decomposition"}}"#,
            "controller.param_boundary_layers",
            false,
        ),
    ];
    for (text, path, wrong_type) in cases {
        match from_json(text) {
            Err(CoreError::Schema {
                path: p,
                wrong_type: w,
                message,
            }) => {
                assert_eq!((p.as_str(), w), (path, wrong_type), "{text}: {message}");
                assert!(!message.contains('\u{1}'), "{message:?}");
            }
            other => panic!("{text}: {other:?}"),
        }
    }
}

#[test]
fn an_integer_beyond_64_bits_kept_before_the_kind_is_refused_with_the_range() {
    // JSON reads such an integer as a float; a Python int reaches the
    // kept entries as it is (tests/test_hardening3.py reads it end to end).
    use super::content::ContentDeserializer;
    use serde::Deserialize;
    type E = serde::de::value::Error;
    let big = || ContentDeserializer::<E>::new(Content::Big(-(1i128 << 70)));
    let e = i64::deserialize(big()).unwrap_err().to_string();
    assert_eq!(
        e,
        "must be an integer in [-2**63, 2**63), got -1180591620717411303424"
    );
    let e = u64::deserialize(big()).unwrap_err().to_string();
    assert!(e.starts_with("must be an integer in [0, 2**64)"), "{e}");
    let unreadable = || {
        ContentDeserializer::<E>::new(Content::Unreadable(
            "OverflowError: int too big to convert".into(),
        ))
    };
    let e = f64::deserialize(unreadable()).unwrap_err().to_string();
    assert_eq!(e, "OverflowError: int too large to convert to float");
    let e = i64::deserialize(unreadable()).unwrap_err().to_string();
    assert_eq!(e, "OverflowError: int too big to convert");
    let small = ContentDeserializer::<E>::new(Content::I64(-5));
    assert_eq!(i64::deserialize(small).unwrap(), -5);
}
