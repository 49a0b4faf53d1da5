//! The coefficients the integrator works with and the friction terms
//! shared by the rigid and the flexible joint.

/// Coefficients used inside the integrator.
#[derive(Debug, Clone, Copy)]
pub(super) struct Model {
    pub(super) viscous: f64,
    pub(super) coulomb: f64,
    pub(super) static_friction: f64,
    pub(super) stribeck: f64,
    pub(super) ripple_amplitude: f64,
    pub(super) wavenumber: f64,
    pub(super) ripple_phase: f64,
    /// `1/M` (rigid) or `1/Jm` (flexible).
    pub(super) inv_motor: f64,
    pub(super) inv_link: f64,
    pub(super) stiffness: f64,
    pub(super) damping: f64,
}

impl Model {
    #[inline(always)]
    fn ripple(&self, q: f64) -> f64 {
        if self.ripple_amplitude == 0.0 {
            0.0
        } else {
            self.ripple_amplitude * (self.wavenumber * q + self.ripple_phase).sin()
        }
    }

    /// Friction at rest at `q`: `Fc + Fs + w sin(2 pi q/L + phi)`.
    #[inline(always)]
    pub(super) fn rest(&self, q: f64) -> f64 {
        self.coulomb + self.static_friction + self.ripple(q)
    }

    /// Friction with `sgn(v)` frozen at `s`.
    #[inline(always)]
    pub(super) fn friction(&self, q: f64, v: f64, s: f64) -> f64 {
        self.viscous * v
            + s * (self.coulomb
                + self.static_friction * (-self.stribeck * v * v).exp()
                + self.ripple(q))
    }
}
