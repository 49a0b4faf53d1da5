//! Controller kinds: one registration line each, its section and its build arm.

use super::{locate, subpath, Build, BuildContext, FrictionConfig};
use crate::controllers::{Controller, DecompositionController, NominalController, PdController};
use crate::error::{CoreError, CoreResult};
use crate::friction::FrictionParams;
use crate::preset as p;
use crate::references::RefSample;

kinds! {
    $
    /// The control law and its model of the joint, chosen by `kind`.
    config ControllerConfig, built AnyController, dispatch each_controller, default Decomposition;
    /// The paper's adaptive + robust friction compensation (eq. 24-29).
    "decomposition" => Decomposition(DecompositionConfig, DecompositionController),
    /// Baseline: `tau = M a`, no friction terms.
    "pd" => Pd(PdConfig, PdController),
    /// Baseline: the model-based part `tau0` alone (eq. 24).
    "nominal" => Nominal(NominalConfig, NominalController),
}

section! {
    /// The decomposition law with its nominal model (Table 2 gains): the one
    /// declaration of the law's gains and their defaults.
    DecompositionConfig {
        /// The controller's nominal inertia `M` [kg m^2], > 0; none: the plant's.
        inertia: Option<f64> = None,
        /// The nominal friction `Bb, Fcb, Fsb, Ftb` the law is built on;
        /// none: the plant's friction.
        nominal: Option<FrictionConfig> = None,
        /// Error pole `lambda` [1/s], > 0 (eq. 23).
        error_pole: f64 = p::ERROR_POLE,
        /// Adaptation gain `kappa`, >= 0 (eq. 25).
        adaptation_gain: f64 = p::ADAPTATION_GAIN,
        /// Boundary layer `eps` of the non-parametric robust term, > 0 (eq. 27).
        boundary_layer: f64 = p::BOUNDARY_LAYER,
        /// Boundary layers `eps_p1..4` of the parametric robust terms, > 0 (eq. 26).
        param_boundary_layers: [f64; 4] = p::PARAM_BOUNDARY_LAYERS,
        /// Bound `rho` [N m] of the non-parametric friction, >= 0 (eq. 15).
        nonparametric_bound: f64 = p::NONPARAMETRIC_BOUND,
        /// Bounds `rho_1..4` of the parameter variation, >= 0 (eq. 21); none:
        /// 10 % of the nominal magnitudes.
        param_variation_bounds: Option<[f64; 4]> = None,
        /// Clip `|tau|` to this [N m], > 0; none: no limit.
        torque_limit: Option<f64> = None,
        /// Include the adaptive term `Y u_pc`.
        adaptive: bool = true,
        /// Include the robust terms `Y u_pv` and `u_u`.
        robust: bool = true,
    }
}

impl Build for DecompositionConfig {
    type Output = DecompositionController;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<DecompositionController> {
        let nominal = c.nominal_friction(self.nominal.as_ref(), &subpath(path, "nominal"))?;
        DecompositionController::new(
            c.nominal_inertia(self.inertia),
            nominal,
            c.period,
            self.clone(),
        )
        .map_err(|e| locate(e, path))
    }
}

section! {
    /// The PD baseline.
    PdConfig {
        /// Nominal inertia `M` [kg m^2], > 0; none: the plant's.
        inertia: Option<f64> = None,
        /// Error pole `lambda` [1/s], > 0.
        error_pole: f64 = p::ERROR_POLE,
        /// Clip `|tau|` to this [N m], > 0; none: no limit.
        torque_limit: Option<f64> = None,
    }
}

impl Build for PdConfig {
    type Output = PdController;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<PdController> {
        PdController::new(
            c.nominal_inertia(self.inertia),
            self.error_pole,
            self.torque_limit,
        )
        .map_err(|e| locate(e, path))
    }
}

section! {
    /// The nominal-feedforward baseline.
    NominalConfig {
        /// Nominal inertia `M` [kg m^2], > 0; none: the plant's.
        inertia: Option<f64> = None,
        /// Nominal friction `Bb, Fcb, Fsb, Ftb`; none: the plant's friction.
        nominal: Option<FrictionConfig> = None,
        /// Error pole `lambda` [1/s], > 0.
        error_pole: f64 = p::ERROR_POLE,
        /// Clip `|tau|` to this [N m], > 0; none: no limit.
        torque_limit: Option<f64> = None,
    }
}

impl Build for NominalConfig {
    type Output = NominalController;
    fn build(&self, c: &BuildContext, path: &str) -> CoreResult<NominalController> {
        let nominal = c.nominal_friction(self.nominal.as_ref(), &subpath(path, "nominal"))?;
        NominalController::new(
            c.nominal_inertia(self.inertia),
            nominal,
            self.error_pole,
            self.torque_limit,
        )
        .map_err(|e| locate(e, path))
    }
}

impl Controller for AnyController {
    #[inline(always)]
    fn update(&mut self, position: f64, velocity: f64, reference: &RefSample) -> f64 {
        each_controller!(self, c => c.update(position, velocity, reference))
    }
    fn reset(&mut self) {
        each_controller!(self, c => c.reset())
    }
}

impl DecompositionController {
    /// The configuration section this law is built from, its model
    /// (`inertia`, `nominal`) written out: building it at the same period
    /// gives a law that behaves exactly as this one did when built.
    pub fn config(&self) -> ControllerConfig {
        ControllerConfig::Decomposition(self.gains().clone())
    }
}

impl PdController {
    /// The configuration section this law is built from, its `inertia`
    /// written out.
    pub fn config(&self) -> ControllerConfig {
        ControllerConfig::Pd(PdConfig {
            inertia: Some(self.inertia()),
            error_pole: self.error_pole(),
            torque_limit: self.torque_limit(),
        })
    }
}

impl NominalController {
    /// The configuration section this law is built from, its model
    /// (`inertia`, `nominal`) written out.
    pub fn config(&self) -> ControllerConfig {
        ControllerConfig::Nominal(NominalConfig {
            inertia: Some(self.inertia()),
            nominal: Some(self.nominal().config()),
            error_pole: self.error_pole(),
            torque_limit: self.torque_limit(),
        })
    }
}

impl AnyController {
    /// The configuration section of the built controller.
    pub fn config(&self) -> ControllerConfig {
        each_controller!(self, c => c.config())
    }
}

impl BuildContext {
    /// The context of a controller built alone: the period `T` \[s\] and the
    /// plant's inertia [kg m^2] and friction, read where a section leaves its
    /// own model unset (no controller reads the encoder's resolution, left
    /// undefined here).
    pub fn for_controller(period: f64, plant_inertia: f64, plant_friction: FrictionParams) -> Self {
        BuildContext {
            resolution: f64::NAN,
            period,
            plant_inertia,
            plant_friction,
        }
    }
}

impl ControllerConfig {
    /// The section's own model: its inertia and nominal friction (`None`
    /// where it leaves them to the plant), and whether its law has a
    /// friction model at all.
    fn own_model(&self) -> (Option<f64>, Option<&FrictionConfig>, bool) {
        match self {
            ControllerConfig::Decomposition(c) => (c.inertia, c.nominal.as_ref(), true),
            ControllerConfig::Pd(c) => (c.inertia, None, false),
            ControllerConfig::Nominal(c) => (c.inertia, c.nominal.as_ref(), true),
        }
    }

    /// Build the controller outside a whole configuration, at the control
    /// period `period` \[s\]; `inertia` and `friction` stand for the plant's,
    /// taken where the section leaves its `inertia` or `nominal` unset.
    /// A model that neither gives is refused naming the field under `path`
    /// (`controller.inertia`); other errors as [`ControllerConfig::build`].
    pub fn build_alone(
        &self,
        period: f64,
        inertia: Option<f64>,
        friction: Option<FrictionParams>,
        path: &str,
    ) -> CoreResult<AnyController> {
        let missing = |field: &str, what: &str, keyword: &str| CoreError::InvalidField {
            path: if path.is_empty() {
                field.to_string()
            } else {
                format!("{path}.{field}")
            },
            expected: format!("given: the section's {what}, or {keyword}= for the plant's"),
            got: "none".to_string(),
        };
        let (own_inertia, own_nominal, needs_nominal) = self.own_model();
        let plant_inertia = inertia
            .or(own_inertia)
            .ok_or_else(|| missing("inertia", "inertia", "inertia"))?;
        let plant_friction = match (friction, own_nominal) {
            (Some(f), _) => f,
            (None, Some(own)) => own.params(&subpath(path, "nominal"))?,
            (None, None) if needs_nominal => {
                return Err(missing("nominal", "nominal friction", "friction"))
            }
            // A law without a friction model reads none.
            (None, None) => FrictionParams::paper(),
        };
        let context = BuildContext::for_controller(period, plant_inertia, plant_friction);
        self.build(&context, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::StaticFrictionConfig;

    const T: f64 = 1e-3;

    fn friction() -> FrictionConfig {
        FrictionConfig::Static(StaticFrictionConfig {
            viscous: 2.5,
            coulomb: 1.5,
            r#static: 3.0,
            stribeck: 25.0,
        })
    }

    /// Torques of a run over varied inputs, as bits.
    fn torques(c: &mut AnyController) -> Vec<u64> {
        (0..400)
            .map(|k| {
                let t = k as f64 * T;
                let rf = RefSample {
                    position: 0.003 * (1.0 - (1.5 * t).cos()),
                    velocity: 0.0045 * (1.5 * t).sin(),
                    acceleration: 0.00675 * (1.5 * t).cos(),
                };
                let q = rf.position + 2e-5 * (37.0 * t).sin();
                let v = rf.velocity + 3e-3 * (53.0 * t).cos();
                c.update(q, v, &rf).to_bits()
            })
            .collect()
    }

    /// One explicit section of every kind, away from its defaults.
    fn sections() -> Vec<ControllerConfig> {
        vec![
            ControllerConfig::Decomposition(DecompositionConfig {
                inertia: Some(0.9),
                nominal: Some(friction()),
                error_pole: 150.0,
                adaptation_gain: 90.0,
                boundary_layer: 0.05,
                param_boundary_layers: [0.02, 0.03, 0.04, 0.06],
                nonparametric_bound: 0.7,
                param_variation_bounds: Some([0.2, 0.1, 0.3, 2.0]),
                torque_limit: Some(8.0),
                adaptive: true,
                robust: true,
            }),
            ControllerConfig::Pd(PdConfig {
                inertia: Some(0.9),
                error_pole: 150.0,
                torque_limit: Some(8.0),
            }),
            ControllerConfig::Nominal(NominalConfig {
                inertia: Some(0.9),
                nominal: Some(friction()),
                error_pole: 150.0,
                torque_limit: Some(8.0),
            }),
        ]
    }

    #[test]
    fn every_kind_gives_back_its_section_and_rebuilds_to_the_same_torques() {
        let kinds: Vec<&str> = sections().iter().map(|s| s.kind()).collect();
        assert_eq!(kinds, ControllerConfig::KINDS);
        for section in sections() {
            let mut built = section.build_alone(T, None, None, "controller").unwrap();
            assert_eq!(built.config(), section);
            let mut again = built.config().build_alone(T, None, None, "").unwrap();
            let a = torques(&mut built);
            assert_eq!(a, torques(&mut again), "{}", section.kind());
            // The section is what was built: the default law differs.
            let mut other = ControllerConfig::schema()
                .into_iter()
                .find(|k| k.kind == section.kind())
                .unwrap()
                .default
                .build_alone(T, Some(0.76), Some(FrictionParams::paper()), "")
                .unwrap();
            assert_ne!(torques(&mut other), a, "{}", section.kind());
        }
    }

    #[test]
    fn the_plants_model_is_written_out() {
        let plant = FrictionParams::new(2.0, 1.0, 2.0, 30.0).unwrap();
        for kind in ControllerConfig::KINDS {
            let section = ControllerConfig::schema()
                .into_iter()
                .find(|k| k.kind == *kind)
                .unwrap()
                .default;
            let mut built = section
                .build_alone(T, Some(0.5), Some(plant), "controller")
                .unwrap();
            let config = built.config();
            let (inertia, nominal, _) = config.own_model();
            assert_eq!(inertia, Some(0.5), "{kind}");
            if *kind != "pd" {
                assert_eq!(nominal, Some(&plant.config()), "{kind}");
            }
            // Written out, it needs only the period.
            let mut again = config.build_alone(T, None, None, "").unwrap();
            assert_eq!(torques(&mut built), torques(&mut again), "{kind}");
        }
        // The decomposition law's rho_i left unset stay unset (10 % of the
        // nominal magnitudes at each build).
        let d = ControllerConfig::default()
            .build_alone(T, Some(0.5), Some(plant), "")
            .unwrap();
        match d.config() {
            ControllerConfig::Decomposition(c) => assert_eq!(c.param_variation_bounds, None),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_sections_own_model_wins_over_the_plants() {
        let plant = FrictionParams::paper();
        for section in sections() {
            let built = section
                .build_alone(T, Some(2.0), Some(plant), "controller")
                .unwrap();
            assert_eq!(built.config(), section);
        }
    }

    #[test]
    fn a_model_given_nowhere_is_refused_at_its_field() {
        let e = ControllerConfig::default()
            .build_alone(T, None, Some(FrictionParams::paper()), "controller")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "controller.inertia: must be given: the section's inertia, or inertia= for the \
             plant's, got none"
        );
        for kind in ["decomposition", "nominal"] {
            let section = ControllerConfig::schema()
                .into_iter()
                .find(|k| k.kind == kind)
                .unwrap()
                .default;
            let e = section
                .build_alone(T, Some(0.76), None, "controller")
                .unwrap_err()
                .to_string();
            assert_eq!(
                e,
                "controller.nominal: must be given: the section's nominal friction, or \
                 friction= for the plant's, got none",
                "{kind}"
            );
            let e = section.build_alone(T, Some(0.76), None, "").unwrap_err();
            assert!(e.to_string().starts_with("nominal: must be given"), "{e}");
        }
        let e = ControllerConfig::Pd(PdConfig::default())
            .build_alone(T, None, None, "")
            .unwrap_err();
        assert!(e.to_string().starts_with("inertia: must be given"), "{e}");
        // The PD law has no friction model: none is needed.
        let pd = ControllerConfig::Pd(PdConfig::default())
            .build_alone(T, Some(0.76), None, "")
            .unwrap();
        assert!(matches!(pd, AnyController::Pd(_)));
    }

    #[test]
    fn errors_name_the_parameter_alone_and_the_field_in_a_section() {
        let bad_nominal = ControllerConfig::Nominal(NominalConfig {
            nominal: Some(FrictionConfig::Static(StaticFrictionConfig {
                coulomb: -1.0,
                ..StaticFrictionConfig::default()
            })),
            ..NominalConfig::default()
        });
        let e = bad_nominal
            .build_alone(T, Some(0.76), None, "controller")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("controller.nominal.coulomb: must be"), "{e}");
        let e = bad_nominal
            .build_alone(T, Some(0.76), None, "")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("FrictionParams: coulomb must be"), "{e}");
        let bad_gain = ControllerConfig::Decomposition(DecompositionConfig {
            boundary_layer: 0.0,
            ..DecompositionConfig::default()
        });
        let plant = Some(FrictionParams::paper());
        let e = bad_gain
            .build_alone(T, Some(0.76), plant, "controller")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("controller.boundary_layer: must be"), "{e}");
        let e = bad_gain
            .build_alone(T, Some(0.76), plant, "")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("DecompositionController: boundary_layer must be"),
            "{e}"
        );
        let e = ControllerConfig::Pd(PdConfig::default())
            .build_alone(T, Some(-1.0), None, "")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("PDController: inertia must be"), "{e}");
    }
}
