//! Joint friction (the paper's eq. 13-15, and the position-dependent
//! term of docs/method.rst, "The friction plant").
//!
//! The sliding friction torque at velocity `v != 0` and position `q` is
//!
//! ```text
//! F(q, v) = B v + (Fc + Fs exp(-Ft v^2)) sgn(v) + w sin(2 pi q / L + phi) sgn(v)
//! ```
//!
//! (eq. 13 with `Fq` the position-dependent friction of docs/method.rst,
//! "The friction plant"). At `v = 0`, `sgn(0) = 0` (eq. 14) and the formula
//! gives 0: the model alone does not say what friction does at rest. There it
//! can hold any torque up to the friction at rest `Fc + Fs + w sin(2 pi q / L + phi)`; the
//! [`Plant`](crate::plant::Plant) decides stick and slip with that bound.

use crate::chunks::{in_chunks, Stopped, CHUNK};
use crate::error::{
    require_all_finite, require_finite, require_nonnegative, require_positive_finite, CoreError,
    CoreResult, Real,
};
use crate::preset;

#[path = "friction_lugre.rs"]
mod lugre;
pub use lugre::{LuGre, DEFAULT_BRISTLE_STIFFNESS};

/// Coefficients of the friction model of eq. 13: `B, Fc, Fs, Ft`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionParams {
    viscous: f64,
    coulomb: f64,
    static_friction: f64,
    stribeck: f64,
}

impl FrictionParams {
    /// Build the coefficients; each must be finite and `>= 0`.
    ///
    /// * `viscous` — `B` [N m s/rad];
    /// * `coulomb` — `Fc` [N m];
    /// * `static_friction` — `Fs` [N m], the breakaway excess over `Fc`;
    /// * `stribeck` — `Ft` [s^2/rad^2], the Stribeck shape.
    pub fn new(
        viscous: f64,
        coulomb: f64,
        static_friction: f64,
        stribeck: f64,
    ) -> CoreResult<Self> {
        const CTX: &str = "FrictionParams";
        let capped = |name, value: f64| {
            require_nonnegative(CTX, name, value)?;
            if value <= MAX_COEFFICIENT {
                Ok(value)
            } else {
                Err(CoreError::invalid(
                    CTX,
                    name,
                    format!("a finite number in [0, {MAX_COEFFICIENT:e}]"),
                    Real(value),
                ))
            }
        };
        Ok(FrictionParams {
            viscous: capped("viscous", viscous)?,
            coulomb: capped("coulomb", coulomb)?,
            static_friction: capped("static", static_friction)?,
            stribeck: capped("stribeck", stribeck)?,
        })
    }

    /// Table 1 of the paper, read from [`preset`].
    pub fn paper() -> Self {
        FrictionParams {
            viscous: preset::VISCOUS_FRICTION,
            coulomb: preset::COULOMB_FRICTION,
            static_friction: preset::STATIC_FRICTION,
            stribeck: preset::STRIBECK,
        }
    }

    /// No friction at all.
    pub fn none() -> Self {
        FrictionParams {
            viscous: 0.0,
            coulomb: 0.0,
            static_friction: 0.0,
            stribeck: 0.0,
        }
    }

    /// Viscous coefficient `B` [N m s/rad].
    pub fn viscous(&self) -> f64 {
        self.viscous
    }

    /// Coulomb friction `Fc` [N m].
    pub fn coulomb(&self) -> f64 {
        self.coulomb
    }

    /// Static (breakaway excess) friction `Fs` [N m].
    pub fn static_friction(&self) -> f64 {
        self.static_friction
    }

    /// Stribeck shape `Ft` [s^2/rad^2].
    pub fn stribeck(&self) -> f64 {
        self.stribeck
    }

    /// Breakaway torque without position-dependent friction: `Fc + Fs`.
    pub fn breakaway(&self) -> f64 {
        self.coulomb + self.static_friction
    }

    /// Magnitude of the dry part while sliding, `Fc + Fs exp(-Ft v^2)`.
    #[inline(always)]
    pub fn dry_magnitude(&self, velocity: f64) -> f64 {
        encoder_ctrl_kernel::dry_magnitude::<f64, crate::controllers::StdExp>(
            self.coulomb,
            self.static_friction,
            self.stribeck,
            velocity,
        )
    }

    /// Sliding friction of eq. 13 without the position-dependent term;
    /// 0 at `v = 0` (`sgn(0) = 0`, eq. 14).
    #[inline]
    pub fn sliding(&self, velocity: f64) -> f64 {
        encoder_ctrl_kernel::sliding::<f64, crate::controllers::StdExp>(
            self.viscous,
            self.coulomb,
            self.static_friction,
            self.stribeck,
            velocity,
        )
    }
}

/// Largest friction coefficient accepted (any unit of eq. 13): far above
/// any joint's, and low enough that every sum and product of the friction
/// law (the breakaway `Fc + Fs`, `B v` at the plant's speeds) stays finite.
pub const MAX_COEFFICIENT: f64 = 1e15;

/// `sgn(x)` of eq. 14: 1, 0, -1 for `x > 0`, `= 0`, `< 0` (and 0 for NaN).
#[inline(always)]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Position-dependent friction `w sin(2 pi q / L + phi) sgn(v)`
/// (docs/method.rst; part of `Fq` in eq. 13, bounded by `|w| <= rho`, eq. 15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ripple {
    amplitude: f64,
    period: f64,
    phase: f64,
    wavenumber: f64,
}

impl Ripple {
    /// `amplitude` `w` [N m] (finite), spatial `period` `L` \[rad\] (finite,
    /// `> 0`) and `phase` `phi` \[rad\] (finite). `|w| < Fc` is checked against
    /// the friction it is added to, by [`Ripple::check_against`].
    pub fn new(amplitude: f64, period: f64, phase: f64) -> CoreResult<Self> {
        Self::new_in("Ripple", amplitude, period, phase)
    }

    pub fn new_in(
        context: &'static str,
        amplitude: f64,
        period: f64,
        phase: f64,
    ) -> CoreResult<Self> {
        require_finite(context, "ripple_amplitude", amplitude)?;
        require_positive_finite(context, "ripple_period", period)?;
        require_finite(context, "ripple_phase", phase)?;
        Ok(Ripple {
            amplitude,
            period,
            phase,
            wavenumber: std::f64::consts::TAU / period,
        })
    }

    /// No position-dependent friction (`w = 0`; `L`, `phi` from the preset).
    pub fn none() -> Self {
        Ripple {
            amplitude: 0.0,
            period: preset::RIPPLE_PERIOD,
            phase: preset::RIPPLE_PHASE,
            wavenumber: std::f64::consts::TAU / preset::RIPPLE_PERIOD,
        }
    }

    /// The project's preset `w, L, phi` (see [`preset`]).
    pub fn paper() -> Self {
        Ripple {
            amplitude: preset::RIPPLE_AMPLITUDE,
            ..Self::none()
        }
    }

    /// Require `|w| < Fc` (or `w = 0`), so that the total dry friction
    /// `Fc + Fs exp(-Ft v^2) + w sin(...)` never changes sign.
    pub fn check_against(&self, params: &FrictionParams, context: &'static str) -> CoreResult<()> {
        if self.amplitude == 0.0 || self.amplitude.abs() < params.coulomb() {
            Ok(())
        } else {
            Err(CoreError::invalid(
                context,
                "ripple_amplitude",
                format!(
                    "0 or smaller in magnitude than coulomb (|w| < {})",
                    Real(params.coulomb())
                ),
                Real(self.amplitude),
            ))
        }
    }

    /// Amplitude `w` [N m].
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    /// Spatial period `L` \[rad\].
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Phase `phi` \[rad\].
    pub fn phase(&self) -> f64 {
        self.phase
    }

    /// `2 pi / L` [1/rad].
    pub fn wavenumber(&self) -> f64 {
        self.wavenumber
    }

    /// `w sin(2 pi q / L + phi)` [N m], without the `sgn(v)` factor.
    #[inline(always)]
    pub fn value(&self, position: f64) -> f64 {
        if self.amplitude == 0.0 {
            0.0
        } else {
            self.amplitude * (self.wavenumber * position + self.phase).sin()
        }
    }
}

/// Friction at rest at `position`: the largest torque the joint holds
/// without moving, `Fc + Fs + w sin(2 pi q / L + phi)`.
#[inline]
pub fn friction_at_rest(params: &FrictionParams, ripple: &Ripple, position: f64) -> f64 {
    params.breakaway() + ripple.value(position)
}

/// Sliding friction torque of eq. 13 at `velocity` [rad/s] and `position`
/// \[rad\]: `B v + (Fc + Fs exp(-Ft v^2) + w sin(2 pi q/L + phi)) sgn(v)`.
/// 0 at `v = 0` (eq. 14).
#[inline]
pub fn friction_torque(
    velocity: f64,
    position: f64,
    params: &FrictionParams,
    ripple: &Ripple,
) -> f64 {
    params.viscous() * velocity
        + (params.dry_magnitude(velocity) + ripple.value(position)) * sgn(velocity)
}

/// [`friction_torque`] of many `(velocity, position)` pairs into `out`.
///
/// `ripple` must satisfy [`Ripple::check_against`] `params`; `velocities`,
/// `positions` and `out` have the same length. Fails on a non-finite input
/// (naming its index).
pub fn friction_torque_into(
    velocities: &[f64],
    positions: &[f64],
    params: &FrictionParams,
    ripple: &Ripple,
    out: &mut [f64],
) -> CoreResult<()> {
    friction_torque_into_with(velocities, positions, params, ripple, out, &mut || true)
        .map_err(|s| s.error)
}

/// [`friction_torque_into`] in chunks, asking `keep_going` between them.
pub fn friction_torque_into_with(
    velocities: &[f64],
    positions: &[f64],
    params: &FrictionParams,
    ripple: &Ripple,
    out: &mut [f64],
    keep_going: &mut dyn FnMut() -> bool,
) -> Result<(), Stopped> {
    const CTX: &str = "friction_torque";
    let refuse = |error| Stopped { done: 0, error };
    ripple.check_against(params, CTX).map_err(refuse)?;
    if velocities.len() != positions.len() || velocities.len() != out.len() {
        return Err(refuse(CoreError::invalid(
            CTX,
            "position",
            format!("the same length as velocity ({})", velocities.len()),
            format!("length {}", positions.len()),
        )));
    }
    require_all_finite(CTX, "velocity", velocities).map_err(refuse)?;
    require_all_finite(CTX, "position", positions).map_err(refuse)?;
    in_chunks(velocities.len(), CHUNK, CTX, keep_going, |range| {
        for i in range {
            out[i] = friction_torque(velocities[i], positions[i], params, ripple);
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_values_come_from_the_preset() {
        let p = FrictionParams::paper();
        assert_eq!(p.viscous(), preset::VISCOUS_FRICTION);
        assert_eq!(p.coulomb(), preset::COULOMB_FRICTION);
        assert_eq!(p.static_friction(), preset::STATIC_FRICTION);
        assert_eq!(p.stribeck(), preset::STRIBECK);
        assert_eq!(
            p.breakaway(),
            preset::COULOMB_FRICTION + preset::STATIC_FRICTION
        );
    }

    #[test]
    fn sliding_formula_and_zero_at_rest() {
        let p = FrictionParams::new(2.0, 1.0, 3.0, 4.0).unwrap();
        let r = Ripple::none();
        let v: f64 = 0.5;
        let expect = 2.0 * v + 1.0 + 3.0 * (-4.0 * v * v).exp();
        assert!((friction_torque(v, 0.0, &p, &r) - expect).abs() < 1e-15);
        assert!((friction_torque(-v, 0.0, &p, &r) + expect).abs() < 1e-15);
        assert_eq!(friction_torque(0.0, 0.3, &p, &r), 0.0);
        let w = Ripple::new(0.5, 1.0, 0.0).unwrap();
        let q = 0.25; // sin(pi/2) = 1
        assert!((friction_torque(v, q, &p, &w) - expect - 0.5).abs() < 1e-14);
        assert!((friction_at_rest(&p, &w, q) - 4.5).abs() < 1e-14);
    }

    #[test]
    fn ripple_parts_and_value_at_a_phase() {
        use std::f64::consts::TAU;
        let w = Ripple::new(0.3, 0.5, 0.2).unwrap();
        assert_eq!(
            (w.amplitude(), w.period(), w.phase(), w.wavenumber()),
            (0.3, 0.5, 0.2, TAU / 0.5)
        );
        for q in [-0.7, 0.0, 0.1, 0.37, 2.0] {
            let expect = 0.3 * (TAU * q / 0.5 + 0.2).sin();
            assert!((w.value(q) - expect).abs() < 1e-15, "q {q}");
        }
        let none = Ripple::none();
        assert_eq!(
            (none.amplitude(), none.period(), none.phase()),
            (0.0, preset::RIPPLE_PERIOD, preset::RIPPLE_PHASE)
        );
        assert_eq!(none.wavenumber(), TAU / preset::RIPPLE_PERIOD);
        assert_eq!(none.value(0.25e-3), 0.0);
        let paper = Ripple::paper();
        assert_eq!(
            (paper.amplitude(), paper.period(), paper.phase()),
            (
                preset::RIPPLE_AMPLITUDE,
                preset::RIPPLE_PERIOD,
                preset::RIPPLE_PHASE
            )
        );
        assert_eq!(paper.wavenumber(), TAU / preset::RIPPLE_PERIOD);
    }

    #[test]
    fn friction_of_many_pairs_is_the_pointwise_one() {
        let p = FrictionParams::new(0.7, 1.0, 0.5, 3.0).unwrap();
        let w = Ripple::new(0.4, 0.3, 0.1).unwrap();
        let v = [-2.0, -0.1, 0.0, 0.2, 1.5];
        let q = [0.05, 1.0, 0.3, -0.4, 0.0];
        let mut out = [f64::NAN; 5];
        friction_torque_into(&v, &q, &p, &w, &mut out).unwrap();
        for i in 0..5 {
            assert_eq!(out[i], friction_torque(v[i], q[i], &p, &w), "{i}");
        }
        // Lengths must agree, pairwise.
        let mut short = [0.0; 4];
        assert!(friction_torque_into(&v, &q, &p, &w, &mut short).is_err());
        assert!(friction_torque_into(&v, &q[..4], &p, &w, &mut out).is_err());
        assert!(friction_torque_into(&v[..4], &q[..4], &p, &w, &mut out).is_err());
        // A ripple as large as coulomb is refused before anything is written.
        let big = Ripple::new(1.0, 0.3, 0.0).unwrap();
        let mut untouched = [7.0; 5];
        let e = friction_torque_into(&v, &q, &p, &big, &mut untouched).unwrap_err();
        assert!(e.to_string().contains("ripple_amplitude"), "{e}");
        assert_eq!(untouched, [7.0; 5]);
        // Non-finite inputs are refused, naming which.
        let e = friction_torque_into(&[0.0, f64::NAN], &[0.0, 0.0], &p, &w, &mut [0.0; 2]);
        assert!(e.unwrap_err().to_string().contains("velocity"));
        let e = friction_torque_into(&[0.0, 0.0], &[f64::INFINITY, 0.0], &p, &w, &mut [0.0; 2]);
        assert!(e.unwrap_err().to_string().contains("position"));
        // Stopped between chunks: the first chunk is done, the rest untouched.
        let n = CHUNK + 3;
        let (vs, qs) = (vec![0.5; n], vec![0.0; n]);
        let mut out = vec![0.0; n];
        let stopped =
            friction_torque_into_with(&vs, &qs, &p, &w, &mut out, &mut || false).unwrap_err();
        let k = stopped.done;
        assert!((1..n).contains(&k), "{k}");
        assert_eq!(out[k - 1], friction_torque(0.5, 0.0, &p, &w));
        assert_eq!(out[k], 0.0);
    }

    #[test]
    fn bad_parameters_name_themselves() {
        let e = FrictionParams::new(-1.0, 0.0, 0.0, 0.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "FrictionParams: viscous must be a finite number >= 0, got -1.0"
        );
        assert!(FrictionParams::new(0.0, f64::NAN, 0.0, 0.0).is_err());
        let e = FrictionParams::new(0.0, 0.0, -2.0, 0.0).unwrap_err();
        assert!(e.to_string().contains("static"), "{e}");
        assert!(FrictionParams::new(0.0, 0.0, 0.0, f64::INFINITY).is_err());
        assert!(Ripple::new(0.1, 0.0, 0.0).is_err());
        assert!(Ripple::new(f64::NAN, 1.0, 0.0).is_err());
        let p = FrictionParams::paper();
        assert!(Ripple::new(p.coulomb(), 1.0, 0.0)
            .unwrap()
            .check_against(&p, "t")
            .is_err());
        assert!(Ripple::new(-0.99 * p.coulomb(), 1.0, 0.0)
            .unwrap()
            .check_against(&p, "t")
            .is_ok());
        assert!(Ripple::new(0.0, 1.0, 0.0)
            .unwrap()
            .check_against(&FrictionParams::none(), "t")
            .is_ok());
    }
}
