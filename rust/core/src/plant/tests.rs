//! Tests of the public API: construction, validation, numerical failure.

use super::*;

pub(super) fn paper_plant(options: PlantOptions) -> Plant {
    Plant::new(preset::INERTIA, FrictionParams::paper(), options).unwrap()
}

#[test]
fn bad_input() {
    let f = FrictionParams::paper();
    let e = Plant::new(-1.0, f, PlantOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "Plant: inertia must be a finite number > 0, got -1.0"
    );
    let o = PlantOptions {
        substeps: 0,
        ..PlantOptions::default()
    };
    assert!(Plant::new(1.0, f, o).is_err());
    let o = PlantOptions {
        ripple: Ripple::new(f.coulomb(), 1e-3, 0.0).unwrap(),
        ..PlantOptions::default()
    };
    assert!(Plant::new(1.0, f, o).is_err());
    let mut p = paper_plant(PlantOptions::default());
    assert!(p.step(1.0, 0.0).is_err());
    assert!(p.step(1.0, f64::NAN).is_err());
    assert!(p.step(f64::INFINITY, 1e-3).is_err());
    assert!(p.simulate(&[1.0, f64::NAN], 1e-3).is_err());
    assert!(FlexibleMode::new(1.0, 80.0, 0.0).is_err());
    assert!(FlexibleMode::new(0.5, 0.0, 0.0).is_err());
    assert!(FlexibleMode::new(0.5, 80.0, -0.1).is_err());
}

#[test]
fn huge_torque_is_a_numerical_error_not_a_panic() {
    let mut p = paper_plant(PlantOptions::default());
    let r = (0..100).try_for_each(|_| p.step(1e308, 1.0));
    assert!(matches!(r, Err(CoreError::Numerical { .. })));
    assert!(p.position().is_finite());
}
