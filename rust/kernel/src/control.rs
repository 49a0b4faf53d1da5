//! The paper's decomposition-based friction compensation (its section 3,
//! eq. 22-29, discretised as docs/method.rst says): one update per control
//! period, the adaptive integral inside.

use crate::friction::StaticFriction;
use crate::real::{clamp, nonnegative_finite, positive_finite, sgn, Exp, Libm, Real};
use crate::Error;

/// The reference at the present sample: position \[rad\], velocity [rad/s],
/// acceleration [rad/s^2].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Reference<F> {
    pub position: F,
    pub velocity: F,
    pub acceleration: F,
}

/// The gains of the law (the paper's Table 2 names in brackets).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<F> {
    /// `lambda` [1/s], finite, > 0.
    pub error_pole: F,
    /// `kappa`, finite, >= 0.
    pub adaptation_gain: F,
    /// `eps`, finite, > 0.
    pub boundary_layer: F,
    /// `eps_p1..4`, each finite, > 0.
    pub param_boundary_layers: [F; 4],
    /// `rho`, finite, >= 0.
    pub nonparametric_bound: F,
    /// `rho_1..4`, each finite, >= 0.
    pub variation_bounds: [F; 4],
    /// Whether the adaptive term acts.
    pub adaptive: bool,
    /// Whether the two robust terms act.
    pub robust: bool,
    /// `|tau|` limit [N m], > 0 (`inf` is no limit), if any.
    pub torque_limit: Option<F>,
}

/// The terms of the last update.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Terms<F> {
    /// `tau0`, the model-based part (eq. 24).
    pub nominal: F,
    /// `Y u_pc`, the adaptive compensation of the constant uncertainty.
    pub adaptive: F,
    /// `Y u_pv`, the robust compensation of the parameter variation.
    pub parametric_robust: F,
    /// `u_u`, the robust compensation of the non-parametric uncertainty.
    pub nonparametric_robust: F,
}

/// The tracking errors of eq. 22-23 and the reference acceleration of eq. 24
/// for the error pole `lambda`: `(r, a)` with `r = edot + lambda e`,
/// `a = qdd_ref - 2 lambda edot - lambda^2 e`, `e = q - q_ref`,
/// `edot = qd - qd_ref`.
#[inline(always)]
pub fn tracking_errors<F: Real>(
    lambda: F,
    position: F,
    velocity: F,
    reference: &Reference<F>,
) -> (F, F) {
    let e = position - reference.position;
    let edot = velocity - reference.velocity;
    (
        edot + lambda * e,
        reference.acceleration - F::TWO * lambda * edot - lambda * lambda * e,
    )
}

/// Boundary-layer saturation `f/|f|` if `|f| >= eps`, else `f/eps` (eq. 26, 27).
#[inline(always)]
pub fn saturate<F: Real>(f: F, eps: F) -> F {
    if f.abs() >= eps {
        sgn(f)
    } else {
        f / eps
    }
}

/// `a0 b0 + a1 b1 + a2 b2 + a3 b3`, summed as `(a0 b0 + a2 b2) + (a1 b1 + a3 b3)`.
#[inline(always)]
pub fn dot4<F: Real>(a: &[F; 4], b: &[F; 4]) -> F {
    let [a0, a1, a2, a3] = *a;
    let [b0, b1, b2, b3] = *b;
    (a0 * b0 + a2 * b2) + (a1 * b1 + a3 * b3)
}

/// The decomposition law
/// `tau = tau0 + Y(qd) (u_pc + u_pv) + u_u` (eq. 24-29), with
/// `tau0 = M a + F_nominal(qd)`, `r = edot + lambda e`,
/// `a = qdd_ref - 2 lambda edot - lambda^2 e`, the adaptive integral by the
/// rectangle rule including the present sample, `I(k) = I(k-1) + T Y(v)^T r`,
/// `u_pc(k) = -kappa I(k)`, `u_pv,i = -rho_i sat(Y_i r, eps_pi)`,
/// `u_u = -rho sat(r, eps)`, then the torque limit.
///
/// `O(1)` per update: at most one exponential (none when the velocity is
/// the last update's), about 50 multiplications and additions, no division
/// but the saturations' (at most five).
#[derive(Debug, Clone)]
pub struct DecompositionLaw<F, E = Libm> {
    inertia: F,
    nominal: StaticFriction<F, E>,
    period: F,
    gains: Gains<F>,
    integral: [F; 4],
    adaptive_estimate: [F; 4],
    terms: Terms<F>,
    /// The last velocity the Stribeck factor `exp(-Ftb v^2)` was taken at,
    /// and its value: a backward difference at its window cap repeats its
    /// estimate (about 4 samples in 10 of the paper's run), and the same
    /// velocity gives the same factor, so it is not taken again.
    stribeck_memo: Option<(F, F)>,
}

impl<F: Real, E: Exp<F>> DecompositionLaw<F, E> {
    /// The law on the model `inertia` `M` [kg m^2] (finite, > 0) and the
    /// `nominal` friction, at the control period `period` \[s\] (finite, > 0).
    pub fn new(
        inertia: F,
        nominal: StaticFriction<F, E>,
        period: F,
        gains: Gains<F>,
    ) -> Result<Self, Error> {
        if !positive_finite(inertia) {
            return Err(Error::Inertia);
        }
        if !positive_finite(period) {
            return Err(Error::Period);
        }
        let g = &gains;
        let checks = [
            (positive_finite(g.error_pole), Error::ErrorPole),
            (nonnegative_finite(g.adaptation_gain), Error::AdaptationGain),
            (positive_finite(g.boundary_layer), Error::BoundaryLayer),
            (
                g.param_boundary_layers.iter().all(|&x| positive_finite(x)),
                Error::ParamBoundaryLayers,
            ),
            (
                nonnegative_finite(g.nonparametric_bound),
                Error::NonparametricBound,
            ),
            (
                g.variation_bounds.iter().all(|&x| nonnegative_finite(x)),
                Error::VariationBounds,
            ),
            (
                g.torque_limit.is_none_or(|l| l > F::ZERO),
                Error::TorqueLimit,
            ),
        ];
        if let Some(&(_, e)) = checks.iter().find(|(ok, _)| !ok) {
            return Err(e);
        }
        Ok(DecompositionLaw {
            inertia,
            nominal,
            period,
            gains,
            integral: [F::ZERO; 4],
            adaptive_estimate: [F::ZERO; 4],
            terms: Terms::default_for(),
            stribeck_memo: None,
        })
    }

    /// Torque [N m] for the measured `position` \[rad\] and estimated
    /// `velocity` [rad/s] against `reference` at the present sample.
    #[inline(always)]
    pub fn update(&mut self, position: F, velocity: F, reference: &Reference<F>) -> F {
        self.update_error(position - reference.position, velocity, reference)
    }

    /// [`DecompositionLaw::update`] given the position error
    /// `e = q - q_ref` itself (`reference.position` is not read). In `f32`
    /// this is the better form: `q` and `q_ref` are angles of order 1 rad
    /// whose difference loses their ulp (1.2e-7 rad at 1 rad, 2 % of a count
    /// of a 1024000-count encoder) at every sample, while an error formed in
    /// counts or in wider arithmetic is rounded once.
    #[inline(always)]
    pub fn update_error(&mut self, error: F, velocity: F, reference: &Reference<F>) -> F {
        let g = &self.gains;
        let at_zero = Reference {
            position: F::ZERO,
            ..*reference
        };
        let (r, acceleration) = tracking_errors(g.error_pole, error, velocity, &at_zero);
        // `velocity == v0` only for the same value or both zeros, whose
        // exponents are both -0: the same factor either way.
        let e = match self.stribeck_memo {
            Some((v0, e0)) if v0 == velocity => e0,
            _ => {
                let e = self.nominal.stribeck_exp(velocity);
                self.stribeck_memo = Some((velocity, e));
                e
            }
        };
        let nominal = self.inertia * acceleration + self.nominal.sliding_given(velocity, e);
        let y = self.nominal.regressor_given(velocity, e);
        let mut terms = Terms {
            nominal,
            ..Terms::default_for()
        };
        // f = Y(v)^T r, shared by the adaptive and the parametric robust terms.
        let f = y.map(|yi| yi * r);
        if g.adaptive {
            for ((i, a), fi) in self
                .integral
                .iter_mut()
                .zip(self.adaptive_estimate.iter_mut())
                .zip(f)
            {
                *i += fi * self.period;
                *a = -g.adaptation_gain * *i;
            }
            terms.adaptive = dot4(&y, &self.adaptive_estimate);
        }
        if g.robust {
            let mut u_pv = [F::ZERO; 4];
            for (((u, fi), rho), eps) in u_pv
                .iter_mut()
                .zip(f)
                .zip(g.variation_bounds)
                .zip(g.param_boundary_layers)
            {
                *u = -rho * saturate(fi, eps);
            }
            terms.parametric_robust = dot4(&y, &u_pv);
            terms.nonparametric_robust = -g.nonparametric_bound * saturate(r, g.boundary_layer);
        }
        self.terms = terms;
        let tau =
            terms.nominal + terms.adaptive + terms.parametric_robust + terms.nonparametric_robust;
        match g.torque_limit {
            Some(l) => clamp(tau, -l, l),
            None => tau,
        }
    }

    /// `u_pc`, the adaptive estimate of the constant parameter error `-Pc`.
    pub fn adaptive_estimate(&self) -> [F; 4] {
        self.adaptive_estimate
    }

    /// The adaptive integral `I`.
    pub fn integral(&self) -> [F; 4] {
        self.integral
    }

    /// The terms of the last update.
    pub fn terms(&self) -> Terms<F> {
        self.terms
    }

    pub fn gains(&self) -> &Gains<F> {
        &self.gains
    }

    pub fn nominal(&self) -> &StaticFriction<F, E> {
        &self.nominal
    }

    pub fn inertia(&self) -> F {
        self.inertia
    }

    pub fn period(&self) -> F {
        self.period
    }

    /// Whether the adaptive state is finite.
    pub fn state_is_finite(&self) -> bool {
        self.integral
            .iter()
            .chain(&self.adaptive_estimate)
            .all(|x| x.is_finite())
    }

    /// Forget the adaptive integral and the terms.
    pub fn reset(&mut self) {
        self.integral = [F::ZERO; 4];
        self.adaptive_estimate = [F::ZERO; 4];
        self.terms = Terms::default_for();
    }
}

impl<F: Real> Terms<F> {
    fn default_for() -> Self {
        Terms {
            nominal: F::ZERO,
            adaptive: F::ZERO,
            parametric_robust: F::ZERO,
            nonparametric_robust: F::ZERO,
        }
    }
}
