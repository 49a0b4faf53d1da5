//! Controller kinds: one registration line each, its section and its build arm.

use super::{Build, BuildContext, FrictionConfig};
use crate::controllers::{
    Controller, DecompositionController, DecompositionGains, NominalController, PdController,
};
use crate::error::CoreResult;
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
    /// The decomposition law with its nominal model (Table 2 gains).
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
        let nominal = c.nominal_friction(self.nominal.as_ref(), &format!("{path}.nominal"))?;
        let gains = DecompositionGains {
            error_pole: self.error_pole,
            adaptation_gain: self.adaptation_gain,
            boundary_layer: self.boundary_layer,
            param_boundary_layers: self.param_boundary_layers,
            nonparametric_bound: self.nonparametric_bound,
            param_variation_bounds: self.param_variation_bounds,
            torque_limit: self.torque_limit,
            adaptive: self.adaptive,
            robust: self.robust,
        };
        DecompositionController::new(c.nominal_inertia(self.inertia), nominal, c.period, gains)
            .map_err(|e| e.at(path))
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
        .map_err(|e| e.at(path))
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
        let nominal = c.nominal_friction(self.nominal.as_ref(), &format!("{path}.nominal"))?;
        NominalController::new(
            c.nominal_inertia(self.inertia),
            nominal,
            self.error_pole,
            self.torque_limit,
        )
        .map_err(|e| e.at(path))
    }
}

impl Controller for AnyController {
    #[inline]
    fn update(&mut self, position: f64, velocity: f64, reference: &RefSample) -> f64 {
        each_controller!(self, c => c.update(position, velocity, reference))
    }
    fn reset(&mut self) {
        each_controller!(self, c => c.reset())
    }
}
