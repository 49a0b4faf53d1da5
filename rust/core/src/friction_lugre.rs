//! Dynamic friction: the LuGre model (Canudas de Wit, Olsson, Åström and
//! Lischinsky, IEEE TAC 40(3), 1995; docs/method.rst, "Dynamic friction").
//!
//! One internal state, the mean bristle deflection `z` \[rad\], added to the
//! static map of eq. 13 (which it keeps as its steady state):
//!
//! ```text
//! g(v)   = Fc + Fs exp(-Ft v^2)                      (the Stribeck curve, > 0)
//! dz/dt  = v - sigma0 |v| z / g(v)
//! F      = sigma0 z + sigma1 dz/dt + B v + w sin(2 pi q / L + phi)
//! ```
//!
//! At constant `v != 0` the deflection settles at `z = sgn(v) g(v) / sigma0`,
//! where `F = g(v) sgn(v) + B v` (plus the ripple): eq. 13's map. At rest the
//! friction is elastic, `F = sigma0 z`, and `|z| <= g(0) / sigma0` holds for
//! all time once it holds. The [`Plant`](crate::plant::Plant) integrates `z`
//! with the motion (no stuck mode: `v` and `z` are continuous states).

use crate::error::{CoreError, CoreResult, Real};
use crate::friction::{FrictionParams, MAX_COEFFICIENT};

/// Suggested bristle stiffness `sigma0` [N m/rad]: 1e5, the usual order
/// for a metal contact (Canudas de Wit et al. 1995); at Table 1's breakaway
/// the presliding range `(Fc + Fs)/sigma0` is 7.9e-5 rad, 12.9 counts of the
/// paper's encoder.
pub const DEFAULT_BRISTLE_STIFFNESS: f64 = 1e5;

/// The LuGre model: the static map of eq. 13 (`B, Fc, Fs, Ft`), the bristle
/// stiffness `sigma0` and the bristle damping `sigma1`.
///
/// The damping may be left to the plant (`None`): it then takes
/// `sigma1 = sqrt(sigma0 M)`, the bristle mode `sqrt(sigma0 / M)` at half
/// critical damping, resolved against the plant's inertia `M` when the
/// plant is built ([`LuGre::resolved`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGre {
    map: FrictionParams,
    bristle_stiffness: f64,
    bristle_damping: Option<f64>,
}

impl LuGre {
    /// Build the model; `bristle_stiffness` `sigma0` [N m/rad] finite and
    /// `> 0`, `bristle_damping` `sigma1` [N m s/rad] finite and `>= 0` (or
    /// `None`, see the type's docs), each at most
    /// [`MAX_COEFFICIENT`]. The static map's checks are
    /// [`FrictionParams::new`]'s.
    pub fn new(
        map: FrictionParams,
        bristle_stiffness: f64,
        bristle_damping: Option<f64>,
    ) -> CoreResult<Self> {
        const CTX: &str = "LuGre";
        if !(bristle_stiffness > 0.0 && bristle_stiffness <= MAX_COEFFICIENT) {
            return Err(CoreError::invalid(
                CTX,
                "bristle_stiffness",
                format!("a finite number in (0, {MAX_COEFFICIENT:e}]"),
                Real(bristle_stiffness),
            ));
        }
        if let Some(d) = bristle_damping {
            if !(0.0..=MAX_COEFFICIENT).contains(&d) {
                return Err(CoreError::invalid(
                    CTX,
                    "bristle_damping",
                    format!("a finite number in [0, {MAX_COEFFICIENT:e}]"),
                    Real(d),
                ));
            }
        }
        // g(v) divides dz/dt: it must stay away from 0 at every speed.
        let floor = if map.stribeck() == 0.0 {
            map.breakaway()
        } else {
            map.coulomb()
        };
        if floor <= 0.0 {
            return Err(CoreError::invalid(
                CTX,
                "coulomb",
                "> 0, or static > 0 with stribeck = 0 (the Stribeck curve \
                 g(v) = Fc + Fs exp(-Ft v^2) divides dz/dt and must stay > 0)",
                Real(map.coulomb()),
            ));
        }
        Ok(LuGre {
            map,
            bristle_stiffness,
            bristle_damping,
        })
    }

    /// The static map of eq. 13 (the steady state of the model).
    pub fn static_map(&self) -> &FrictionParams {
        &self.map
    }

    /// Bristle stiffness `sigma0` [N m/rad].
    pub fn bristle_stiffness(&self) -> f64 {
        self.bristle_stiffness
    }

    /// Bristle damping `sigma1` [N m s/rad] as given (`None`: the plant's
    /// default, [`LuGre::default_damping`]).
    pub fn bristle_damping(&self) -> Option<f64> {
        self.bristle_damping
    }

    /// The default bristle damping for inertia `M`: `sqrt(sigma0 M)`, the
    /// bristle mode at half critical damping (`2 zeta sqrt(sigma0 M)` with
    /// `zeta = 0.5`).
    pub fn default_damping(&self, inertia: f64) -> f64 {
        (self.bristle_stiffness * inertia).sqrt()
    }

    /// This model with its damping resolved against the inertia `M` (the
    /// given damping when there is one).
    pub fn resolved(&self, inertia: f64) -> LuGre {
        LuGre {
            bristle_damping: Some(
                self.bristle_damping
                    .unwrap_or_else(|| self.default_damping(inertia)),
            ),
            ..*self
        }
    }

    /// The Stribeck curve `g(v) = Fc + Fs exp(-Ft v^2)` [N m].
    #[inline]
    pub fn stribeck_curve(&self, velocity: f64) -> f64 {
        self.map.dry_magnitude(velocity)
    }

    /// The steady deflection at constant `velocity`: `sgn(v) g(v) / sigma0`.
    pub fn steady_deflection(&self, velocity: f64) -> f64 {
        crate::friction::sgn(velocity) * self.stribeck_curve(velocity) / self.bristle_stiffness
    }

    /// The bound `g(0) / sigma0 = (Fc + Fs) / sigma0` on `|z|` \[rad\].
    pub fn deflection_bound(&self) -> f64 {
        self.map.breakaway() / self.bristle_stiffness
    }

    /// `dz/dt` at velocity `v` and deflection `z`.
    #[inline]
    pub fn deflection_rate(&self, velocity: f64, deflection: f64) -> f64 {
        velocity
            - self.bristle_stiffness * velocity.abs() * deflection / self.stribeck_curve(velocity)
    }

    /// The friction torque `sigma0 z + sigma1 dz/dt + B v` at velocity `v`
    /// and deflection `z` (without the ripple) with damping `sigma1`.
    #[inline]
    pub fn torque(&self, velocity: f64, deflection: f64, damping: f64) -> f64 {
        self.bristle_stiffness * deflection
            + damping * self.deflection_rate(velocity, deflection)
            + self.map.viscous() * velocity
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_state_is_the_static_map() {
        let l = LuGre::new(FrictionParams::paper(), 1e5, Some(300.0)).unwrap();
        for v in [-3.0, -0.2, -1e-4, 1e-6, 0.05, 0.3, 2.0] {
            let z = l.steady_deflection(v);
            assert!(l.deflection_rate(v, z).abs() <= 1e-12 * v.abs(), "v {v}");
            let f = l.torque(v, z, 300.0);
            let map = l.static_map().sliding(v);
            assert!((f - map).abs() <= 1e-9 * map.abs(), "v {v}: {f} vs {map}");
            assert!(z.abs() <= l.deflection_bound());
        }
        assert_eq!(
            l.deflection_bound(),
            FrictionParams::paper().breakaway() / 1e5
        );
    }

    #[test]
    fn damping_defaults_to_half_critical() {
        let l = LuGre::new(FrictionParams::paper(), 1e5, None).unwrap();
        assert_eq!(l.bristle_damping(), None);
        let r = l.resolved(0.76);
        let sigma1 = r.bristle_damping().unwrap();
        assert_eq!(sigma1, (1e5f64 * 0.76).sqrt());
        // zeta = sigma1 / (2 sqrt(sigma0 M)) = 0.5
        assert!((sigma1 / (2.0 * (1e5f64 * 0.76).sqrt()) - 0.5).abs() < 1e-15);
        let given = LuGre::new(FrictionParams::paper(), 1e5, Some(7.0)).unwrap();
        assert_eq!(given.resolved(0.76).bristle_damping(), Some(7.0));
    }

    #[test]
    fn bad_parameters_name_themselves() {
        let p = FrictionParams::paper();
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e16] {
            let e = LuGre::new(p, bad, None).unwrap_err().to_string();
            assert!(e.starts_with("LuGre: bristle_stiffness must be"), "{e}");
        }
        for bad in [-1e-9, f64::NAN, f64::NEG_INFINITY] {
            let e = LuGre::new(p, 1e5, Some(bad)).unwrap_err().to_string();
            assert!(e.starts_with("LuGre: bristle_damping must be"), "{e}");
        }
        assert!(LuGre::new(p, 1e5, Some(0.0)).is_ok());
        let e = LuGre::new(FrictionParams::none(), 1e5, None).unwrap_err();
        assert!(
            e.to_string().starts_with("LuGre: coulomb must be > 0"),
            "{e}"
        );
        let stribeck_only = FrictionParams::new(1.0, 0.0, 2.0, 40.0).unwrap();
        assert!(LuGre::new(stribeck_only, 1e5, None).is_err());
        let flat = FrictionParams::new(1.0, 0.0, 2.0, 0.0).unwrap();
        assert!(LuGre::new(flat, 1e5, None).is_ok());
    }
}
