//! The decomposition laws of up to `K` runs side by side (the batch's
//! packs): each lane is one run's [`DecompositionController`], its gains
//! and adaptive integral held as lanes, and one update of all of them does
//! the kernel law's operations ([`encoder_ctrl_kernel::DecompositionLaw`],
//! eq. 24-29) in the same order in every lane, its branches (`sgn`, the
//! boundary-layer saturations, the torque limit) as lane-wise selects. So
//! each lane's torque is the one its controller would give, to the bit.

use super::{DecompositionController, StdExp};
use crate::lanes::{add, clamp_symmetric, mul, saturate, select, sgn, sub};
use crate::references::RefSample;
use encoder_ctrl_kernel::DecompositionLaw;

/// One update's inputs, lane by lane: the measured position `theta` \[rad\],
/// the velocity estimate [rad/s] and the reference sample.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LawInputs<const K: usize> {
    pub(crate) position: [f64; K],
    pub(crate) velocity: [f64; K],
    pub(crate) ref_position: [f64; K],
    pub(crate) ref_velocity: [f64; K],
    pub(crate) ref_acceleration: [f64; K],
}

impl<const K: usize> Default for LawInputs<K> {
    fn default() -> Self {
        LawInputs {
            position: [0.0; K],
            velocity: [0.0; K],
            ref_position: [0.0; K],
            ref_velocity: [0.0; K],
            ref_acceleration: [0.0; K],
        }
    }
}

impl<const K: usize> LawInputs<K> {
    /// Lane `l`'s inputs.
    #[inline(always)]
    pub(crate) fn set(&mut self, l: usize, position: f64, velocity: f64, reference: &RefSample) {
        self.position[l] = position;
        self.velocity[l] = velocity;
        self.ref_position[l] = reference.position;
        self.ref_velocity[l] = reference.velocity;
        self.ref_acceleration[l] = reference.acceleration;
    }
}

/// The laws of the lanes that hold one: their gains, written as the
/// kernel's update uses them (negated or squared once, which gives the
/// same values it forms at every update), and their adaptive integrals.
///
/// The lanes take the laws over: from the first update on, a lane's
/// integral lives here and its controller's stays as it was built, so a
/// loop whose law is in the lanes takes every torque from them (the batch
/// keeps no controller after its runs). A lane whose run ended goes on
/// from its last inputs, and its torques are not read.
#[derive(Debug, Clone)]
pub(crate) struct DecompositionLanes<const K: usize> {
    /// Lanes holding a law (the others compute nothing that is used).
    active: [bool; K],
    /// Whether the adaptive and the robust terms act (the same for every
    /// lane).
    adaptive: bool,
    robust: bool,
    /// `lambda`, `2 lambda`, `lambda^2`.
    lambda: [f64; K],
    two_lambda: [f64; K],
    lambda_squared: [f64; K],
    inertia: [f64; K],
    /// The nominal friction `Bb, Fcb, Fsb`, `-Fsb` and `-Ftb`.
    viscous: [f64; K],
    coulomb: [f64; K],
    static_friction: [f64; K],
    minus_static_friction: [f64; K],
    minus_stribeck: [f64; K],
    period: [f64; K],
    minus_kappa: [f64; K],
    boundary_layer: [f64; K],
    minus_rho: [f64; K],
    param_boundary_layers: [[f64; K]; 4],
    minus_variation_bounds: [[f64; K]; 4],
    /// `|tau|` limits (`inf`: none).
    torque_limit: [f64; K],
    integral: [[f64; K]; 4],
    /// The last velocity each lane's `exp(-Ftb v^2)` was taken at (NaN:
    /// none), and its value: a window at its cap in slow motion repeats
    /// the estimate (about 4 steps in 10 of the paper's run), and the same
    /// velocity gives the same exponential.
    exp_velocity: [f64; K],
    exp_value: [f64; K],
}

impl<const K: usize> DecompositionLanes<K> {
    /// The laws of `controllers` (`None`: no law in that lane) that act as
    /// the first one's does (the same adaptive and robust switches); the
    /// others are left out ([`DecompositionLanes::holds`] says which lanes
    /// hold one). `None` when no lane holds a law.
    pub(crate) fn of(controllers: [Option<&DecompositionController>; K]) -> Option<Self> {
        let first = controllers.iter().flatten().next()?.law().gains();
        let switches = (first.adaptive, first.robust);
        let laws = controllers.map(|c| {
            c.map(DecompositionController::law)
                .filter(|law| (law.gains().adaptive, law.gains().robust) == switches)
        });
        // Each lane's `f` of its law; `idle` in a lane without one (values
        // that keep its arithmetic finite; its results are not used).
        let lane = |idle: f64, f: &dyn Fn(&DecompositionLaw<f64, StdExp>) -> f64| -> [f64; K] {
            std::array::from_fn(|l| laws[l].map_or(idle, f))
        };
        Some(DecompositionLanes {
            active: laws.map(|law| law.is_some()),
            adaptive: switches.0,
            robust: switches.1,
            lambda: lane(0.0, &|law| law.gains().error_pole),
            two_lambda: lane(0.0, &|law| 2.0 * law.gains().error_pole),
            lambda_squared: lane(0.0, &|law| law.gains().error_pole * law.gains().error_pole),
            inertia: lane(0.0, &|law| law.inertia()),
            viscous: lane(0.0, &|law| law.nominal().viscous()),
            coulomb: lane(0.0, &|law| law.nominal().coulomb()),
            static_friction: lane(0.0, &|law| law.nominal().static_friction()),
            minus_static_friction: lane(0.0, &|law| -law.nominal().static_friction()),
            minus_stribeck: lane(0.0, &|law| -law.nominal().stribeck()),
            period: lane(0.0, &|law| law.period()),
            minus_kappa: lane(0.0, &|law| -law.gains().adaptation_gain),
            boundary_layer: lane(1.0, &|law| law.gains().boundary_layer),
            minus_rho: lane(0.0, &|law| -law.gains().nonparametric_bound),
            param_boundary_layers: std::array::from_fn(|i| {
                lane(1.0, &|law| law.gains().param_boundary_layers[i])
            }),
            minus_variation_bounds: std::array::from_fn(|i| {
                lane(0.0, &|law| -law.gains().variation_bounds[i])
            }),
            torque_limit: lane(f64::INFINITY, &|law| {
                law.gains().torque_limit.unwrap_or(f64::INFINITY)
            }),
            integral: std::array::from_fn(|i| lane(0.0, &|law| law.integral()[i])),
            exp_velocity: [f64::NAN; K],
            exp_value: [0.0; K],
        })
    }

    /// Whether lane `l` holds a law.
    #[inline(always)]
    pub(crate) fn holds(&self, l: usize) -> bool {
        self.active[l]
    }

    /// One update of every lane's law for `inputs`: the torques (those of
    /// lanes without a law are not meaningful), the kernel's `update`
    /// (`update_error` of `theta - q_ref`) lane by lane in its order of
    /// operations. Inlined into the batch's pack, it is compiled as the pack
    /// is (AVX2 where the CPU has it); the same IEEE operations either way
    /// (no fused multiply-add), so the same bits.
    #[inline(always)]
    pub(crate) fn update(&mut self, inputs: &LawInputs<K>) -> [f64; K] {
        let v = inputs.velocity;
        // tracking_errors: e = q - q_ref, edot = v - qd_ref, r = edot + lambda e,
        // a = qdd_ref - (2 lambda) edot - (lambda lambda) e.
        let e = sub(inputs.position, inputs.ref_position);
        let edot = sub(v, inputs.ref_velocity);
        let r = add(edot, mul(self.lambda, e));
        let acceleration = sub(
            sub(inputs.ref_acceleration, mul(self.two_lambda, edot)),
            mul(self.lambda_squared, e),
        );
        // The nominal map and the regressor share sgn v and exp(-Ftb v^2).
        let s = sgn(v);
        let exponent = mul(mul(self.minus_stribeck, v), v);
        // `v == v0` only for the same velocity or both zeros, whose
        // exponents are both -0: the same exponential either way.
        for l in 0..K {
            if self.active[l] && v[l] != self.exp_velocity[l] {
                self.exp_value[l] = exponent[l].exp();
                self.exp_velocity[l] = v[l];
            }
        }
        let ex = self.exp_value;
        let dry = add(self.coulomb, mul(self.static_friction, ex));
        let sliding = add(mul(self.viscous, v), mul(dry, s));
        let nominal = add(mul(self.inertia, acceleration), sliding);
        let y = [
            v,
            s,
            mul(ex, s),
            mul(mul(mul(mul(self.minus_static_friction, v), v), ex), s),
        ];
        let f = y.map(|yi| mul(yi, r));
        let mut adaptive = [0.0; K];
        if self.adaptive {
            let mut a = [[0.0; K]; 4];
            for i in 0..4 {
                let next = add(self.integral[i], mul(f[i], self.period));
                self.integral[i] = select(self.active, next, self.integral[i]);
                a[i] = mul(self.minus_kappa, self.integral[i]);
            }
            adaptive = dot4(&y, &a);
        }
        let (mut parametric, mut nonparametric) = ([0.0; K], [0.0; K]);
        if self.robust {
            let u: [[f64; K]; 4] = std::array::from_fn(|i| {
                mul(
                    self.minus_variation_bounds[i],
                    saturate(f[i], self.param_boundary_layers[i]),
                )
            });
            parametric = dot4(&y, &u);
            nonparametric = mul(self.minus_rho, saturate(r, self.boundary_layer));
        }
        let tau = add(add(add(nominal, adaptive), parametric), nonparametric);
        clamp_symmetric(tau, self.torque_limit)
    }
}

/// The kernel's `dot4` in each lane: `(a0 b0 + a2 b2) + (a1 b1 + a3 b3)`.
#[inline(always)]
fn dot4<const K: usize>(a: &[[f64; K]; 4], b: &[[f64; K]; 4]) -> [f64; K] {
    add(
        add(mul(a[0], b[0]), mul(a[2], b[2])),
        add(mul(a[1], b[1]), mul(a[3], b[3])),
    )
}

#[cfg(test)]
#[path = "controllers_lanes_tests.rs"]
mod tests;
