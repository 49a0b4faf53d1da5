//! The static friction map of the paper's eq. 13 (without the
//! position-dependent term): `F(v) = B v + (Fc + Fs exp(-Ft v^2)) sgn(v)`.

use core::marker::PhantomData;

use crate::real::{nonnegative_finite, sgn, Exp, Libm, Real};
use crate::Error;

/// Magnitude of the dry part while sliding, `Fc + Fs exp(-Ft v^2)`.
#[inline(always)]
pub fn dry_magnitude<F: Real, E: Exp<F>>(coulomb: F, static_friction: F, stribeck: F, v: F) -> F {
    coulomb + static_friction * E::exp(-stribeck * v * v)
}

/// Sliding friction `B v + (Fc + Fs exp(-Ft v^2)) sgn(v)`; 0 at `v = 0`
/// (`sgn(0) = 0`, eq. 14).
#[inline(always)]
pub fn sliding<F: Real, E: Exp<F>>(
    viscous: F,
    coulomb: F,
    static_friction: F,
    stribeck: F,
    v: F,
) -> F {
    viscous * v + dry_magnitude::<F, E>(coulomb, static_friction, stribeck, v) * sgn(v)
}

/// The coefficients `B, Fc, Fs, Ft` of eq. 13, each finite and `>= 0`, with
/// the exponential `E` ([`Libm`] by default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticFriction<F, E = Libm> {
    viscous: F,
    coulomb: F,
    static_friction: F,
    stribeck: F,
    exp: PhantomData<E>,
}

impl<F: Real, E: Exp<F>> StaticFriction<F, E> {
    /// `viscous` `B` [N m s/rad], `coulomb` `Fc` [N m], `static_friction`
    /// `Fs` [N m], `stribeck` `Ft` [s^2/rad^2]; [`Error::Friction`] unless
    /// each is finite and `>= 0`.
    pub fn new(viscous: F, coulomb: F, static_friction: F, stribeck: F) -> Result<Self, Error> {
        let all = [viscous, coulomb, static_friction, stribeck];
        if !all.iter().all(|&x| nonnegative_finite(x)) {
            return Err(Error::Friction);
        }
        Ok(StaticFriction {
            viscous,
            coulomb,
            static_friction,
            stribeck,
            exp: PhantomData,
        })
    }

    pub fn viscous(&self) -> F {
        self.viscous
    }
    pub fn coulomb(&self) -> F {
        self.coulomb
    }
    pub fn static_friction(&self) -> F {
        self.static_friction
    }
    pub fn stribeck(&self) -> F {
        self.stribeck
    }

    /// `Fc + Fs exp(-Ft v^2)`.
    #[inline(always)]
    pub fn dry_magnitude(&self, v: F) -> F {
        dry_magnitude::<F, E>(self.coulomb, self.static_friction, self.stribeck, v)
    }

    /// `B v + (Fc + Fs exp(-Ft v^2)) sgn(v)`.
    #[inline(always)]
    pub fn sliding(&self, v: F) -> F {
        self.sliding_given(v, self.stribeck_exp(v))
    }

    /// `e = exp(-Ft v^2)`, the Stribeck factor of the map and the regressor.
    #[inline(always)]
    pub fn stribeck_exp(&self, v: F) -> F {
        E::exp(-self.stribeck * v * v)
    }

    /// [`StaticFriction::sliding`] given `e = exp(-Ft v^2)`
    /// ([`StaticFriction::stribeck_exp`]), the same operations:
    /// `B v + (Fc + Fs e) sgn(v)`.
    #[inline(always)]
    pub fn sliding_given(&self, v: F, e: F) -> F {
        self.viscous * v + (self.coulomb + self.static_friction * e) * sgn(v)
    }

    /// The regressor `Y(v)` of eq. 16-18 at these values:
    /// `[v, sgn v, e sgn v, -Fs v^2 e sgn v]` with `e = exp(-Ft v^2)`.
    #[inline(always)]
    pub fn regressor(&self, v: F) -> [F; 4] {
        self.regressor_given(v, self.stribeck_exp(v))
    }

    /// [`StaticFriction::regressor`] given `e = exp(-Ft v^2)`.
    #[inline(always)]
    pub fn regressor_given(&self, v: F, e: F) -> [F; 4] {
        let s = sgn(v);
        [v, s, e * s, -self.static_friction * v * v * e * s]
    }
}
