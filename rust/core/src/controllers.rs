//! Decomposition-based friction compensation (section 3 of the paper, eq.
//! 22-29, discretised as docs/method.rst says) and plain baselines with the
//! same interface. Each law is built from its configuration section
//! ([`crate::config::controller`]), the one declaration of its gains.
//!
//! Paper symbols: `lambda` error pole, `kappa` adaptation gain, `eps` and
//! `eps_p1..4` boundary layers, `rho` and `rho_1..4` bounds, `Y(qd)` the
//! regressor of eq. 16-18, `u_pc`, `u_pv`, `u_u` the adaptive, parametric
//! robust and non-parametric robust terms of eq. 24-29.

use encoder_ctrl_kernel::{DecompositionLaw, Exp, Gains, Reference, StaticFriction};
use nalgebra::Vector4;

use crate::config::controller::DecompositionConfig;
use crate::error::{
    require_finite, require_nonnegative, require_positive_finite, require_positive_or_none,
    CoreError, CoreResult,
};
use crate::friction::FrictionParams;
use crate::references::RefSample;

pub use crate::friction::sgn;

/// The platform's `f64::exp`, for the kernel's friction map and law: the
/// simulation's results are those of `std`'s exponential.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StdExp;

impl Exp<f64> for StdExp {
    #[inline(always)]
    fn exp(x: f64) -> f64 {
        x.exp()
    }
}

/// The kernel's friction map of `params`, with [`StdExp`].
#[inline]
pub fn kernel_friction(params: &FrictionParams) -> StaticFriction<f64, StdExp> {
    // Every `FrictionParams` holds finite coefficients >= 0, which the
    // kernel accepts; the fallback is never taken.
    StaticFriction::new(
        params.viscous(),
        params.coulomb(),
        params.static_friction(),
        params.stribeck(),
    )
    .unwrap_or_else(|_| kernel_no_friction())
}

fn kernel_no_friction() -> StaticFriction<f64, StdExp> {
    match StaticFriction::new(0.0, 0.0, 0.0, 0.0) {
        Ok(f) => f,
        Err(_) => unreachable!("zero friction is valid"),
    }
}

/// The regressor `Y(v)` of eq. 16-18 at the nominal values (a row of the
/// paper; returned as a column): `[v, sgn v, e sgn v, -Fsb v^2 e sgn v]`
/// with `e = exp(-Ftb v^2)`.
#[inline]
pub fn regressor(nominal: &FrictionParams, velocity: f64) -> Vector4<f64> {
    Vector4::from(kernel_friction(nominal).regressor(velocity))
}

/// 10 % of the magnitudes `|Bb|, |Fcb|, |Fsb|, |Ftb|`: the default variation
/// bounds `rho_1..4` of the paper preset.
pub fn default_variation_bounds(nominal: &FrictionParams) -> [f64; 4] {
    [
        0.1 * nominal.viscous().abs(),
        0.1 * nominal.coulomb().abs(),
        0.1 * nominal.static_friction().abs(),
        0.1 * nominal.stribeck().abs(),
    ]
}

/// Check the gains of a decomposition section (the fields other than the
/// model `inertia` and `nominal`); errors name the parameter under `context`.
fn validate_gains(context: &'static str, g: &DecompositionConfig) -> CoreResult<()> {
    require_positive_finite(context, "error_pole", g.error_pole)?;
    require_nonnegative(context, "adaptation_gain", g.adaptation_gain)?;
    require_positive_finite(context, "boundary_layer", g.boundary_layer)?;
    for v in g.param_boundary_layers {
        require_positive_finite(context, "param_boundary_layers", v)?;
    }
    require_nonnegative(context, "nonparametric_bound", g.nonparametric_bound)?;
    for v in g.param_variation_bounds.into_iter().flatten() {
        require_nonnegative(context, "param_variation_bounds", v)?;
    }
    require_positive_or_none(context, "torque_limit", g.torque_limit)?;
    Ok(())
}

#[inline]
fn clip(torque: f64, limit: Option<f64>) -> f64 {
    match limit {
        Some(l) => torque.clamp(-l, l),
        None => torque,
    }
}

/// The reference acceleration `a = qdd_ref - 2 lambda edot - lambda^2 e`
/// of eq. 24 (the kernel's [`encoder_ctrl_kernel::tracking_errors`]).
#[inline]
fn reference_acceleration(lambda: f64, position: f64, velocity: f64, reference: &RefSample) -> f64 {
    let reference = Reference {
        position: reference.position,
        velocity: reference.velocity,
        acceleration: reference.acceleration,
    };
    encoder_ctrl_kernel::tracking_errors(lambda, position, velocity, &reference).1
}

/// Boundary-layer saturation `f/|f|` if `|f| >= eps`, else `f/eps` (eq. 26, 27).
#[inline]
pub fn saturate(f: f64, eps: f64) -> f64 {
    encoder_ctrl_kernel::saturate(f, eps)
}

/// A feedback law with the common interface of this module.
pub trait Controller {
    /// Torque [N m] for the measured `position` \[rad\] and estimated
    /// `velocity` [rad/s] against `reference` at the present sample.
    fn update(&mut self, position: f64, velocity: f64, reference: &RefSample) -> f64;
    /// Forget all state (the adaptive integral).
    fn reset(&mut self);
    /// Whether the internal state is finite (the adaptive integral).
    fn state_is_finite(&self) -> bool {
        true
    }
}

/// [`Controller::update`] for callers outside the loop: non-finite inputs
/// are refused, and an update whose torque or state would not be finite
/// (the law overflowed) is refused too; either way the controller is left
/// exactly as it was.
pub fn checked_update<C: Controller + Clone>(
    controller: &mut C,
    context: &'static str,
    position: f64,
    velocity: f64,
    reference: &RefSample,
) -> CoreResult<f64> {
    require_finite(context, "position", position)?;
    require_finite(context, "velocity", velocity)?;
    require_finite(context, "ref_position", reference.position)?;
    require_finite(context, "ref_velocity", reference.velocity)?;
    require_finite(context, "ref_acceleration", reference.acceleration)?;
    let mut next = controller.clone();
    let torque = next.update(position, velocity, reference);
    if torque.is_finite() && next.state_is_finite() {
        *controller = next;
        Ok(torque)
    } else {
        Err(CoreError::Numerical {
            context,
            message: format!(
                "the law gave a non-finite torque or state ({torque}) for these inputs; \
                 the controller is unchanged"
            ),
        })
    }
}

/// The terms of the last decomposition update, for analysis.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Terms {
    /// `tau0`, the model-based part (eq. 24).
    pub nominal: f64,
    /// `Y u_pc`, the adaptive compensation of the constant uncertainty.
    pub adaptive: f64,
    /// `Y u_pv`, the robust compensation of the parameter variation.
    pub parametric_robust: f64,
    /// `u_u`, the robust compensation of the non-parametric uncertainty.
    pub nonparametric_robust: f64,
}

/// The paper's decomposition-based friction compensation (eq. 24-29).
///
/// `tau = tau0 + Y(qd) (u_pc + u_pv) + u_u`, with the adaptive integral by
/// the rectangle rule including the present sample:
/// `I(k) = I(k-1) + T Y(v)^T r`, `u_pc(k) = -kappa I(k)` (docs/method.rst).
///
/// The law is the firmware kernel's ([`DecompositionLaw`]) in `f64`; this
/// adds its configuration section and the checks with their messages.
#[derive(Debug, Clone)]
pub struct DecompositionController {
    inertia: f64,
    nominal: FrictionParams,
    period: f64,
    /// The section the law is built from, its model written out.
    gains: DecompositionConfig,
    /// `rho_1..4` in force (the given ones or the nominal-based default).
    variation_bounds: [f64; 4],
    law: DecompositionLaw<f64, StdExp>,
}

impl DecompositionController {
    /// The law with the gains of `gains` on the model `inertia` `M`
    /// [kg m^2] and `nominal` friction, at the control period `period` \[s\].
    ///
    /// The model replaces the section's `inertia` and `nominal` (its build
    /// arm resolves them, from the plant where the section gives none), so
    /// that [`DecompositionController::gains`] is the section written out.
    /// Errors name the parameter (`DecompositionController: error_pole must
    /// be ...`).
    pub fn new(
        inertia: f64,
        nominal: FrictionParams,
        period: f64,
        gains: DecompositionConfig,
    ) -> CoreResult<Self> {
        const CTX: &str = "DecompositionController";
        require_positive_finite(CTX, "inertia", inertia)?;
        require_positive_finite(CTX, "period", period)?;
        validate_gains(CTX, &gains)?;
        let variation_bounds = gains
            .param_variation_bounds
            .unwrap_or_else(|| default_variation_bounds(&nominal));
        let law = DecompositionLaw::new(
            inertia,
            kernel_friction(&nominal),
            period,
            Gains {
                error_pole: gains.error_pole,
                adaptation_gain: gains.adaptation_gain,
                boundary_layer: gains.boundary_layer,
                param_boundary_layers: gains.param_boundary_layers,
                nonparametric_bound: gains.nonparametric_bound,
                variation_bounds,
                adaptive: gains.adaptive,
                robust: gains.robust,
                torque_limit: gains.torque_limit,
            },
        )
        .map_err(|e| {
            CoreError::invalid(
                CTX,
                e.parameter(),
                "a value the kernel accepts",
                e.to_string(),
            )
        })?;
        Ok(DecompositionController {
            inertia,
            nominal,
            period,
            gains: DecompositionConfig {
                inertia: Some(inertia),
                nominal: Some(nominal.config()),
                ..gains
            },
            variation_bounds,
            law,
        })
    }

    /// The paper's controller: Table 1 nominal model, Table 2 gains, 1 ms.
    pub fn paper() -> Self {
        Self::new(
            crate::preset::INERTIA,
            FrictionParams::paper(),
            crate::preset::PERIOD,
            DecompositionConfig::default(),
        )
        .expect("the paper preset is valid")
    }

    /// `u_pc`, the adaptive estimate of the constant parameter error `-Pc`.
    pub fn adaptive_estimate(&self) -> Vector4<f64> {
        Vector4::from(self.law.adaptive_estimate())
    }

    pub fn terms(&self) -> Terms {
        let t = self.law.terms();
        Terms {
            nominal: t.nominal,
            adaptive: t.adaptive,
            parametric_robust: t.parametric_robust,
            nonparametric_robust: t.nonparametric_robust,
        }
    }

    /// The kernel law this wraps.
    pub fn law(&self) -> &DecompositionLaw<f64, StdExp> {
        &self.law
    }

    /// The section the law is built from, with its model written out.
    pub fn gains(&self) -> &DecompositionConfig {
        &self.gains
    }

    /// `rho_1..4` in force.
    pub fn variation_bounds(&self) -> [f64; 4] {
        self.variation_bounds
    }

    pub fn nominal(&self) -> &FrictionParams {
        &self.nominal
    }

    pub fn inertia(&self) -> f64 {
        self.inertia
    }

    pub fn period(&self) -> f64 {
        self.period
    }
}

impl Controller for DecompositionController {
    #[inline(always)]
    fn update(&mut self, position: f64, velocity: f64, reference: &RefSample) -> f64 {
        let reference = Reference {
            position: reference.position,
            velocity: reference.velocity,
            acceleration: reference.acceleration,
        };
        self.law.update(position, velocity, &reference)
    }

    fn state_is_finite(&self) -> bool {
        self.law.state_is_finite()
    }

    fn reset(&mut self) {
        self.law.reset();
    }
}

/// Baseline: the same `lambda`-based law without friction terms, `tau = M a`.
#[derive(Debug, Clone)]
pub struct PdController {
    inertia: f64,
    error_pole: f64,
    torque_limit: Option<f64>,
}

impl PdController {
    pub fn new(inertia: f64, error_pole: f64, torque_limit: Option<f64>) -> CoreResult<Self> {
        const CTX: &str = "PDController";
        require_positive_finite(CTX, "inertia", inertia)?;
        require_positive_finite(CTX, "error_pole", error_pole)?;
        require_positive_or_none(CTX, "torque_limit", torque_limit)?;
        Ok(PdController {
            inertia,
            error_pole,
            torque_limit,
        })
    }

    /// Nominal inertia `M` [kg m^2].
    pub fn inertia(&self) -> f64 {
        self.inertia
    }

    /// Error pole `lambda` [1/s].
    pub fn error_pole(&self) -> f64 {
        self.error_pole
    }

    /// The torque limit [N m], if any.
    pub fn torque_limit(&self) -> Option<f64> {
        self.torque_limit
    }
}

impl Controller for PdController {
    #[inline]
    fn update(&mut self, position: f64, velocity: f64, reference: &RefSample) -> f64 {
        let a = reference_acceleration(self.error_pole, position, velocity, reference);
        clip(self.inertia * a, self.torque_limit)
    }

    fn reset(&mut self) {}
}

/// Baseline: model-based friction feedforward alone, `tau = tau0`.
#[derive(Debug, Clone)]
pub struct NominalController {
    inertia: f64,
    nominal: FrictionParams,
    error_pole: f64,
    torque_limit: Option<f64>,
}

impl NominalController {
    pub fn new(
        inertia: f64,
        nominal: FrictionParams,
        error_pole: f64,
        torque_limit: Option<f64>,
    ) -> CoreResult<Self> {
        const CTX: &str = "NominalController";
        require_positive_finite(CTX, "inertia", inertia)?;
        require_positive_finite(CTX, "error_pole", error_pole)?;
        require_positive_or_none(CTX, "torque_limit", torque_limit)?;
        Ok(NominalController {
            inertia,
            nominal,
            error_pole,
            torque_limit,
        })
    }

    /// Nominal inertia `M` [kg m^2].
    pub fn inertia(&self) -> f64 {
        self.inertia
    }

    /// The nominal friction `Bb, Fcb, Fsb, Ftb`.
    pub fn nominal(&self) -> &FrictionParams {
        &self.nominal
    }

    /// Error pole `lambda` [1/s].
    pub fn error_pole(&self) -> f64 {
        self.error_pole
    }

    /// The torque limit [N m], if any.
    pub fn torque_limit(&self) -> Option<f64> {
        self.torque_limit
    }
}

impl Controller for NominalController {
    #[inline]
    fn update(&mut self, position: f64, velocity: f64, reference: &RefSample) -> f64 {
        let a = reference_acceleration(self.error_pole, position, velocity, reference);
        clip(
            self.inertia * a + self.nominal.sliding(velocity),
            self.torque_limit,
        )
    }

    fn reset(&mut self) {}
}

#[path = "controllers_lanes.rs"]
pub(crate) mod lanes;

#[cfg(test)]
#[path = "controllers_tests.rs"]
mod tests;
