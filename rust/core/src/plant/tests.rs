//! Tests of the public API: construction, validation, numerical failure.

use super::*;
pub(crate) use crate::config::{IntegratorConfig, PlantConfig, Rk4Config, TaylorConfig};

/// Deterministic numbers in `[0, 1)` (splitmix64).
pub(crate) struct Numbers(pub(crate) u64);

impl Numbers {
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Log-uniform in `[lo, hi]`.
    pub(crate) fn log(&mut self, lo: f64, hi: f64) -> f64 {
        lo * (hi / lo).powf(self.next())
    }
    pub(crate) fn sign(&mut self) -> f64 {
        if self.next() < 0.5 {
            -1.0
        } else {
            1.0
        }
    }
    pub(crate) fn pick(&mut self, values: &[f64]) -> f64 {
        values[((self.next() * values.len() as f64) as usize).min(values.len() - 1)]
    }
}

/// Table 1's joint without the position-dependent friction, built from
/// `config` (its inertia and friction replaced).
pub(crate) fn paper_plant(config: PlantConfig) -> Plant {
    build_plant(preset::INERTIA, FrictionParams::paper(), config).unwrap()
}

/// The plant of `config` with inertia `M` and the static friction `params`.
pub(crate) fn build_plant(
    inertia: f64,
    params: FrictionParams,
    config: PlantConfig,
) -> CoreResult<Plant> {
    PlantConfig {
        inertia,
        friction: params.config(),
        ..config
    }
    .build("")
}

/// The defaults of a plant section without the position-dependent friction.
pub(crate) fn plant_config() -> PlantConfig {
    PlantConfig {
        ripple_amplitude: Some(0.0),
        ..PlantConfig::default()
    }
}

/// RK4 on the preset's sub-steps.
pub(crate) fn rk4_integrator() -> IntegratorConfig {
    IntegratorConfig::Rk4(Rk4Config::default())
}

/// The Taylor integrator at the preset's tolerance.
pub(crate) fn taylor_integrator() -> IntegratorConfig {
    IntegratorConfig::Taylor(TaylorConfig::default())
}

/// `integrator` with `substeps` if it is RK4 (the Taylor integrator has none).
pub(crate) fn with_substeps(integrator: IntegratorConfig, substeps: i64) -> IntegratorConfig {
    match integrator {
        IntegratorConfig::Rk4(_) => IntegratorConfig::Rk4(Rk4Config { substeps }),
        taylor => taylor,
    }
}

/// `integrator` with `tolerance` if it is the Taylor series (RK4 has none).
pub(crate) fn with_tolerance(integrator: IntegratorConfig, tolerance: f64) -> IntegratorConfig {
    match integrator {
        IntegratorConfig::Taylor(_) => IntegratorConfig::Taylor(TaylorConfig {
            tolerance: Some(tolerance),
        }),
        rk4 => rk4,
    }
}

#[test]
fn bad_input() {
    let f = FrictionParams::paper();
    let e = build_plant(-1.0, f, plant_config()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "Plant: inertia must be a finite number > 0, got -1.0"
    );
    for integrator in [
        with_substeps(rk4_integrator(), 0),
        with_tolerance(taylor_integrator(), 0.0),
    ] {
        let o = PlantConfig {
            integrator,
            ..plant_config()
        };
        assert!(build_plant(1.0, f, o).is_err());
    }
    let o = PlantConfig {
        ripple_amplitude: Some(Ripple::new(f.coulomb(), 1e-3, 0.0).unwrap().amplitude()),
        ripple_period: Ripple::new(f.coulomb(), 1e-3, 0.0).unwrap().period(),
        ripple_phase: Ripple::new(f.coulomb(), 1e-3, 0.0).unwrap().phase(),
        ..plant_config()
    };
    assert!(build_plant(1.0, f, o).is_err());
    let mut p = paper_plant(plant_config());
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
    let mut p = paper_plant(plant_config());
    let r = (0..100).try_for_each(|_| p.step(1e308, 1.0));
    assert!(matches!(r, Err(CoreError::Numerical { .. })));
    assert!(p.position().is_finite());
}

#[test]
fn parts_of_a_rigid_and_a_flexible_plant() {
    let f = FrictionParams::paper();
    let ripple = Ripple::new(0.2, 1e-3, 0.1).unwrap();
    let rigid = paper_plant(PlantConfig {
        integrator: with_substeps(rk4_integrator(), 7),
        ripple_amplitude: Some(ripple.amplitude()),
        ripple_period: ripple.period(),
        ripple_phase: ripple.phase(),
        ..plant_config()
    });
    assert_eq!(rigid.inertia(), 0.76);
    assert_eq!(rigid.friction_params(), &f);
    assert_eq!(rigid.ripple().amplitude(), 0.2);
    assert_eq!(
        rigid.integrator().config(),
        with_substeps(rk4_integrator(), 7)
    );
    assert_eq!(rigid.substeps, 7);
    assert!(rigid.flexible().is_none());
    assert_eq!((rigid.motor_inertia(), rigid.link_inertia()), (0.76, 0.0));
    assert_eq!(
        (rigid.stiffness(), rigid.damping(), rigid.spring_torque()),
        (0.0, 0.0, 0.0)
    );
    // Jm = (1 - beta) M, Jl = beta M, K = Jl (2 pi f)^2, D = 2 zeta sqrt(K Jl).
    let mode = FlexibleMode::new(0.25, 40.0, 0.1).unwrap();
    let flex = build_plant(
        0.8,
        f,
        PlantConfig {
            flexible: Some(mode.config()),
            ..plant_config()
        },
    )
    .unwrap();
    assert_eq!(flex.flexible(), Some(&mode));
    assert_eq!(
        (
            mode.link_fraction(),
            mode.frequency_hz(),
            mode.damping_ratio()
        ),
        (0.25, 40.0, 0.1)
    );
    // The free-free frequency f / sqrt(1 - beta).
    assert!((mode.free_frequency_hz() - 40.0 / 0.75f64.sqrt()).abs() < 1e-12);
    let (jm, jl) = (0.75 * 0.8, 0.25 * 0.8);
    let k = jl * (std::f64::consts::TAU * 40.0).powi(2);
    let d = 2.0 * 0.1 * (k * jl).sqrt();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs();
    assert!(close(flex.motor_inertia(), jm) && close(flex.link_inertia(), jl));
    assert!(close(flex.stiffness(), k) && close(flex.damping(), d));
}

#[test]
fn set_state_holds_only_at_rest() {
    let mut p = paper_plant(plant_config());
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
    let mut p = paper_plant(plant_config());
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
    let p = paper_plant(PlantConfig {
        integrator: with_substeps(rk4_integrator(), 10),
        flexible: Some(mode.config()),
        ..plant_config()
    });
    let max_dt = 2.0 * 10.0 / (std::f64::consts::TAU * mode.free_frequency_hz());
    assert!((max_dt - 20.0 * 0.8 / (std::f64::consts::TAU * 100.0)).abs() < 1e-16);
    assert!(p.check_dt("t", max_dt).is_ok());
    assert!(p.check_dt("t", max_dt * (1.0 + 1e-12)).is_err());
    assert!(p.check_dt("t", 0.5 * max_dt).is_ok());
    let e = p.check_dt("t", 2.0 * max_dt).unwrap_err().to_string();
    assert!(e.contains("10 substeps"), "{e}");
    // The Taylor integrator has no such limit.
    let t = paper_plant(PlantConfig {
        integrator: taylor_integrator(),
        flexible: Some(mode.config()),
        ..plant_config()
    });
    assert!(t.check_dt("t", 10.0 * max_dt).is_ok());
}

/// One classical RK4 step of length `h` of `y' = f(y)`: the plant tests'
/// independent reference integrator.
pub(super) fn rk4<const N: usize>(
    y: [f64; N],
    h: f64,
    f: impl Fn([f64; N]) -> [f64; N],
) -> [f64; N] {
    let add = |c: f64, d: [f64; N]| std::array::from_fn::<f64, N, _>(|i| y[i] + c * d[i]);
    let k1 = f(y);
    let k2 = f(add(0.5 * h, k1));
    let k3 = f(add(0.5 * h, k2));
    let k4 = f(add(h, k3));
    std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]))
}

/// One classical RK4 step of `q' = v`, `v' = accel(q, v)` of length `h`.
fn rk4_step(q: f64, v: f64, h: f64, accel: &dyn Fn(f64, f64) -> f64) -> (f64, f64) {
    let [q1, v1] = rk4([q, v], h, |[q, v]| [v, accel(q, v)]);
    (q1, v1)
}

/// `M v' = tau - friction_torque(v, q)` (eq. 13 as `friction.rs` writes it)
/// by classical RK4 on steps of `h`, for a motion that keeps sliding: the
/// independent reference of the plant's own friction evaluation.
fn sliding_reference(
    params: &FrictionParams,
    ripple: &Ripple,
    (q0, v0): (f64, f64),
    tau: f64,
    t_end: f64,
    h: f64,
) -> (f64, f64) {
    let m = 0.76;
    let accel = |q: f64, v: f64| (tau - friction_torque(v, q, params, ripple)) / m;
    let (mut q, mut v) = (q0, v0);
    let n = (t_end / h).round() as usize;
    for _ in 0..n {
        (q, v) = rk4_step(q, v, h, &accel);
    }
    (q, v)
}

#[test]
fn sliding_with_stribeck_and_ripple_matches_a_fine_rk4_reference() {
    let params = FrictionParams::paper();
    let ripple = Ripple::new(0.1, 1e-3, 0.3).unwrap();
    for (v0, tau) in [(0.05, 8.5), (-0.05, -8.5), (0.2, 6.0), (-0.02, -9.0)] {
        for integrator in [rk4_integrator(), taylor_integrator()] {
            let mut p = paper_plant(PlantConfig {
                integrator: integrator.clone(),
                velocity: v0,
                position: 0.0123,
                ripple_amplitude: Some(ripple.amplitude()),
                ripple_period: ripple.period(),
                ripple_phase: ripple.phase(),
                ..plant_config()
            });
            let mut state = (0.0123, v0);
            let mut worst = (0.0f64, 0.0f64);
            for _ in 0..40 {
                p.step(tau, 1e-3).unwrap();
                state = sliding_reference(&params, &ripple, state, tau, 1e-3, 1e-6);
                assert!(!p.stuck() && p.velocity() * v0 > 0.0, "keeps sliding");
                worst.0 = worst.0.max((p.position() - state.0).abs());
                worst.1 = worst.1.max((p.velocity() - state.1).abs());
                // The friction reported is eq. 13 at the state reached.
                let f = friction_torque(p.velocity(), p.position(), &params, &ripple);
                assert!((p.friction() - f).abs() <= 1e-12, "{integrator:?}");
            }
            eprintln!("SLIDE {integrator:?} {v0} {tau} {worst:?}");
            assert!(
                worst.0 <= 1e-12 && worst.1 <= 1e-9,
                "{integrator:?} {v0}: {worst:?}"
            );
        }
    }
}

/// The flexible joint sliding with friction (eq. 13 on the motor side), by
/// classical RK4 on steps of `h`: `y = (qm, vm, ql, vl)`.
fn flexible_sliding_reference(p: &Plant, y0: [f64; 4], tau: f64, t_end: f64, h: f64) -> [f64; 4] {
    let (jm, jl, k, d) = (
        p.motor_inertia(),
        p.link_inertia(),
        p.stiffness(),
        p.damping(),
    );
    let (params, ripple) = (*p.friction_params(), *p.ripple());
    let deriv = |y: [f64; 4]| {
        let spring = k * (y[0] - y[2]) + d * (y[1] - y[3]);
        let f = friction_torque(y[1], y[0], &params, &ripple);
        [y[1], (tau - f - spring) / jm, y[3], spring / jl]
    };
    let add = |y: [f64; 4], s: f64, k: [f64; 4]| std::array::from_fn(|i| y[i] + s * k[i]);
    let mut y = y0;
    for _ in 0..(t_end / h).round() as usize {
        let k1 = deriv(y);
        let k2 = deriv(add(y, 0.5 * h, k1));
        let k3 = deriv(add(y, 0.5 * h, k2));
        let k4 = deriv(add(y, h, k3));
        y = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
    }
    y
}

#[test]
fn flexible_sliding_with_stribeck_and_ripple_matches_a_fine_rk4_reference() {
    let ripple = Ripple::new(0.1, 1e-3, 0.3).unwrap();
    for (v0, tau) in [(0.05, 8.5), (-0.05, -8.5)] {
        for integrator in [rk4_integrator(), taylor_integrator()] {
            let mut p = paper_plant(PlantConfig {
                integrator: integrator.clone(),
                velocity: v0,
                position: 0.0123,
                flexible: Some(FlexibleMode::new(0.3, 40.0, 0.05).unwrap().config()),
                ripple_amplitude: Some(ripple.amplitude()),
                ripple_period: ripple.period(),
                ripple_phase: ripple.phase(),
                ..plant_config()
            });
            let mut y = [0.0123, v0, 0.0123, v0];
            let mut worst = [0.0f64; 4];
            for _ in 0..40 {
                p.step(tau, 1e-3).unwrap();
                y = flexible_sliding_reference(&p, y, tau, 1e-3, 1e-6);
                assert!(!p.stuck() && p.velocity() * v0 > 0.0, "keeps sliding");
                let got = [
                    p.position(),
                    p.velocity(),
                    p.link_position(),
                    p.link_velocity(),
                ];
                for i in 0..4 {
                    worst[i] = worst[i].max((got[i] - y[i]).abs());
                }
            }
            // Measured over the 40 ms: RK4 (10 sub-steps, w h = 0.03) up to
            // 7.0e-13 rad and 2.1e-10 rad/s, Taylor 5.0e-14 rad and
            // 2.5e-12 rad/s; the bounds are about three times those.
            let (q_tol, v_tol) = match integrator {
                IntegratorConfig::Rk4(_) => (2e-12, 6e-10),
                IntegratorConfig::Taylor(_) => (1.5e-13, 8e-12),
            };
            let within = worst[0].max(worst[2]) <= q_tol && worst[1].max(worst[3]) <= v_tol;
            assert!(within, "{integrator:?} {v0}: {worst:?}");
        }
    }
}

#[test]
fn exactly_at_the_friction_at_rest_the_joint_holds_and_just_above_it_slips() {
    // |tau| <= Fc + Fs + w sin(2 pi q / L + phi) holds (docs/method.rst, "Discrete-time
    // semantics"), at the limit itself too, at any position.
    let params = FrictionParams::paper();
    let ripple = Ripple::new(0.4, 1e-3, 0.3).unwrap();
    for integrator in [rk4_integrator(), taylor_integrator()] {
        for q in [0.0, 1.3e-4, 0.77e-3, -2.2e-3] {
            let rest = params.breakaway() + ripple.value(q);
            for sign in [1.0, -1.0] {
                let mut p = paper_plant(PlantConfig {
                    integrator: integrator.clone(),
                    position: q,
                    ripple_amplitude: Some(ripple.amplitude()),
                    ripple_period: ripple.period(),
                    ripple_phase: ripple.phase(),
                    ..plant_config()
                });
                for _ in 0..3 {
                    p.step(sign * rest, 1e-3).unwrap();
                    assert_eq!(
                        (p.position(), p.velocity()),
                        (q, 0.0),
                        "{integrator:?} q {q}"
                    );
                    assert!(p.stuck() && p.friction() == sign * rest);
                }
                p.step(sign * rest * (1.0 + 1e-9), 1e-3).unwrap();
                assert!(
                    !p.stuck() && sign * p.velocity() > 0.0,
                    "{integrator:?} q {q}"
                );
            }
        }
    }
}

#[test]
fn a_stop_with_stribeck_and_ripple_lands_where_a_fine_reference_stops() {
    // Coasting (tau = 0) from 0.02 rad/s against Stribeck friction and a
    // ripple: the stop position against RK4 on 1e-7 s steps, the last one
    // cut at the sign change by linear interpolation (error ~ a h^2).
    let params = FrictionParams::paper();
    let ripple = Ripple::new(0.4, 1e-3, 0.3).unwrap();
    for v0 in [0.02f64, -0.015] {
        let (mut q, mut v, h) = (0.0, v0, 1e-7);
        // Eq. 13 with sgn(v) frozen at sgn(v0) until the stop, so that
        // the stages near it do not flip the friction.
        let s = v0.signum();
        let accel = |q: f64, v: f64| {
            -(params.viscous() * v + s * (params.dry_magnitude(v) + ripple.value(q))) / 0.76
        };
        let q_stop = loop {
            let (q1, v1) = rk4_step(q, v, h, &accel);
            if v1 * v0 <= 0.0 {
                break q + (q1 - q) * v / (v - v1);
            }
            (q, v) = (q1, v1);
        };
        for integrator in [rk4_integrator(), taylor_integrator()] {
            let mut p = paper_plant(PlantConfig {
                integrator: integrator.clone(),
                velocity: v0,
                ripple_amplitude: Some(ripple.amplitude()),
                ripple_period: ripple.period(),
                ripple_phase: ripple.phase(),
                ..plant_config()
            });
            for _ in 0..10 {
                p.step(0.0, 1e-3).unwrap();
            }
            assert!(p.stuck() && p.velocity() == 0.0 && p.friction() == 0.0);
            // Measured: 4e-15 to 1.4e-14 rad, the two integrators within
            // 1e-15 of each other (the rest is the reference's rounding over
            // its 20,000 steps); the bound is 5e-14.
            assert!(
                (p.position() - q_stop).abs() <= 5e-14,
                "{integrator:?} {v0}: {:e}",
                p.position() - q_stop
            );
        }
    }
}

#[path = "closed_form_tests.rs"]
mod closed_form;
