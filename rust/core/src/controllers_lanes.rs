//! The decomposition laws of up to `K` runs side by side (the batch's
//! packs): each lane is one run's [`DecompositionController`], its gains
//! and adaptive integral held as lanes, and one update of all of them does
//! the kernel law's operations ([`encoder_ctrl_kernel::DecompositionLaw`],
//! eq. 24-29) in the same order in every lane, its branches (`sgn`, the
//! boundary-layer saturations, the torque limit) as lane-wise selects. So
//! each lane's torque is the one its controller would give, to the bit.

use super::DecompositionController;
use crate::lanes::{add, clamp_symmetric, mul, saturate, select, sgn, sub};
use crate::references::RefSample;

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
/// keeps no controller after its runs).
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
    /// others are left out, and `joined[l]` says which lanes hold theirs.
    /// `None` when no lane holds a law.
    pub(crate) fn of(controllers: [Option<&DecompositionController>; K]) -> Option<Self> {
        let first = controllers.iter().flatten().next()?.law().gains();
        let (adaptive, robust) = (first.adaptive, first.robust);
        let mut lanes = DecompositionLanes {
            active: [false; K],
            adaptive,
            robust,
            lambda: [0.0; K],
            two_lambda: [0.0; K],
            lambda_squared: [0.0; K],
            inertia: [0.0; K],
            viscous: [0.0; K],
            coulomb: [0.0; K],
            static_friction: [0.0; K],
            minus_static_friction: [0.0; K],
            minus_stribeck: [0.0; K],
            period: [0.0; K],
            minus_kappa: [0.0; K],
            boundary_layer: [1.0; K],
            minus_rho: [0.0; K],
            param_boundary_layers: [[1.0; K]; 4],
            minus_variation_bounds: [[0.0; K]; 4],
            torque_limit: [f64::INFINITY; K],
            integral: [[0.0; K]; 4],
            exp_velocity: [f64::NAN; K],
            exp_value: [0.0; K],
        };
        for (l, c) in controllers.iter().enumerate() {
            let Some(c) = c else { continue };
            let law = c.law();
            let g = law.gains();
            if (g.adaptive, g.robust) != (adaptive, robust) {
                continue;
            }
            let nominal = law.nominal();
            lanes.active[l] = true;
            lanes.lambda[l] = g.error_pole;
            lanes.two_lambda[l] = 2.0 * g.error_pole;
            lanes.lambda_squared[l] = g.error_pole * g.error_pole;
            lanes.inertia[l] = law.inertia();
            lanes.viscous[l] = nominal.viscous();
            lanes.coulomb[l] = nominal.coulomb();
            lanes.static_friction[l] = nominal.static_friction();
            lanes.minus_static_friction[l] = -nominal.static_friction();
            lanes.minus_stribeck[l] = -nominal.stribeck();
            lanes.period[l] = law.period();
            lanes.minus_kappa[l] = -g.adaptation_gain;
            lanes.boundary_layer[l] = g.boundary_layer;
            lanes.minus_rho[l] = -g.nonparametric_bound;
            for i in 0..4 {
                lanes.param_boundary_layers[i][l] = g.param_boundary_layers[i];
                lanes.minus_variation_bounds[i][l] = -g.variation_bounds[i];
                lanes.integral[i][l] = law.integral()[i];
            }
            lanes.torque_limit[l] = g.torque_limit.unwrap_or(f64::INFINITY);
        }
        Some(lanes)
    }

    /// Whether lane `l` holds a law.
    #[inline(always)]
    pub(crate) fn holds(&self, l: usize) -> bool {
        self.active[l]
    }

    /// Lane `l`'s law leaves (its run ended).
    pub(crate) fn leave(&mut self, l: usize) {
        self.active[l] = false;
    }

    /// One update of every lane's law for `inputs`: the torques (those of
    /// lanes without a law are not meaningful). Compiled for AVX2 where the
    /// CPU has it, else for the baseline; the same IEEE operations either
    /// way (no fused multiply-add), so the same bits.
    pub(crate) fn update(&mut self, inputs: &LawInputs<K>) -> [f64; K] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.update_avx(inputs) };
        }
        self.update_in(inputs)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn update_avx(&mut self, inputs: &LawInputs<K>) -> [f64; K] {
        self.update_in(inputs)
    }

    /// The kernel's `update` (`update_error` of `theta - q_ref`), lane by
    /// lane in its order of operations.
    #[inline(always)]
    fn update_in(&mut self, inputs: &LawInputs<K>) -> [f64; K] {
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
