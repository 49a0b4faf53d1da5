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

#[test]
fn parts_of_a_rigid_and_a_flexible_plant() {
    let f = FrictionParams::paper();
    let ripple = Ripple::new(0.2, 1e-3, 0.1).unwrap();
    let rigid = Plant::new(
        0.76,
        f,
        PlantOptions {
            ripple,
            integrator: Integrator::Rk4,
            substeps: 7,
            tolerance: 3e-12,
            ..PlantOptions::default()
        },
    )
    .unwrap();
    assert_eq!(rigid.inertia(), 0.76);
    assert_eq!(rigid.friction_params(), &f);
    assert_eq!(rigid.ripple().amplitude(), 0.2);
    assert_eq!(rigid.integrator(), Integrator::Rk4);
    assert_eq!((rigid.substeps(), rigid.tolerance()), (7, 3e-12));
    assert!(rigid.flexible().is_none());
    assert_eq!((rigid.motor_inertia(), rigid.link_inertia()), (0.76, 0.0));
    assert_eq!(
        (rigid.stiffness(), rigid.damping(), rigid.spring_torque()),
        (0.0, 0.0, 0.0)
    );
    // Jm = (1 - beta) M, Jl = beta M, K = Jl (2 pi f)^2, D = 2 zeta sqrt(K Jl).
    let mode = FlexibleMode::new(0.25, 40.0, 0.1).unwrap();
    let flex = Plant::new(
        0.8,
        f,
        PlantOptions {
            flexible: Some(mode),
            ..PlantOptions::default()
        },
    )
    .unwrap();
    assert_eq!(flex.flexible(), Some(&mode));
    let (jm, jl) = (0.75 * 0.8, 0.25 * 0.8);
    let k = jl * (std::f64::consts::TAU * 40.0).powi(2);
    let d = 2.0 * 0.1 * (k * jl).sqrt();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs();
    assert!(close(flex.motor_inertia(), jm) && close(flex.link_inertia(), jl));
    assert!(close(flex.stiffness(), k) && close(flex.damping(), d));
}

#[test]
fn set_state_holds_only_at_rest() {
    let mut p = paper_plant(PlantOptions::default());
    p.set_state(0.3, 0.0).unwrap();
    assert!(p.stuck() && p.friction() == 0.0);
    p.set_state(0.3, -0.2).unwrap();
    assert!(!p.stuck());
    let f = FrictionParams::paper();
    assert_eq!(
        p.friction(),
        friction_torque(-0.2, 0.3, &f, &Ripple::none())
    );
    // A held joint stays put under a torque within the friction at rest.
    p.set_state(0.1, 0.0).unwrap();
    p.step(0.5 * f.breakaway(), 1e-3).unwrap();
    assert_eq!((p.position(), p.velocity()), (0.1, 0.0));
}

#[test]
fn simulate_needs_outputs_of_the_torques_length() {
    let mut p = paper_plant(PlantOptions::default());
    let torques = [1.0, 2.0, 3.0];
    let (mut q, mut v) = ([0.0; 3], [0.0; 3]);
    p.simulate_into(&torques, 1e-3, &mut q, &mut v).unwrap();
    let (mut q2, mut v2) = ([0.0; 2], [0.0; 2]);
    assert!(p.simulate_into(&torques, 1e-3, &mut q2, &mut v).is_err());
    assert!(p.simulate_into(&torques, 1e-3, &mut q, &mut v2).is_err());
    assert!(p.simulate_into(&torques, 1e-3, &mut q2, &mut v2).is_err());
}

#[test]
fn rk4_with_a_flexible_mode_takes_dt_up_to_its_stability_limit() {
    // omega h <= 2 with omega = 2 pi f / sqrt(1 - beta), h = dt / substeps.
    let mode = FlexibleMode::new(0.36, 100.0, 0.0).unwrap();
    let p = paper_plant(PlantOptions {
        flexible: Some(mode),
        integrator: Integrator::Rk4,
        substeps: 10,
        ..PlantOptions::default()
    });
    let max_dt = 2.0 * 10.0 / (std::f64::consts::TAU * mode.free_frequency_hz());
    assert!((max_dt - 20.0 * 0.8 / (std::f64::consts::TAU * 100.0)).abs() < 1e-16);
    assert!(p.check_dt("t", max_dt).is_ok());
    assert!(p.check_dt("t", max_dt * (1.0 + 1e-12)).is_err());
    assert!(p.check_dt("t", 0.5 * max_dt).is_ok());
    let e = p.check_dt("t", 2.0 * max_dt).unwrap_err().to_string();
    assert!(e.contains("10 substeps"), "{e}");
    // The Taylor integrator has no such limit.
    let t = paper_plant(PlantOptions {
        flexible: Some(mode),
        integrator: Integrator::Taylor,
        ..PlantOptions::default()
    });
    assert!(t.check_dt("t", 10.0 * max_dt).is_ok());
}
