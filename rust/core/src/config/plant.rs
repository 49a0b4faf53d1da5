//! The plant's sections: the joint, its friction (a kind), its integrator
//! (a kind) and its optional flexible mode.
//!
//! A new friction model is its section, its built type and one line in the
//! `kinds!` registration of [`FrictionConfig`]; the plant dispatches its
//! step on [`AnyFriction`] (the seam for a model with internal state).

use super::{locate, subpath, Build};
use crate::error::{require_in_closed, require_int_in, CoreResult};
use crate::friction::{FrictionParams, LuGre, Ripple, DEFAULT_BRISTLE_STIFFNESS};
use crate::plant::{FlexibleMode, Plant, MAX_SUBSTEPS, TOLERANCE_RANGE};
use crate::preset as p;

kinds! {
    $
    /// The joint's friction model, chosen by `kind`.
    config FrictionConfig, built AnyFriction, dispatch each_friction, default Static, context ();
    /// The static map of eq. 13, `B qd + (Fc + Fs exp(-Ft qd^2)) sgn(qd)`,
    /// with exact stick below the friction at rest (Table 1 by default).
    "static" => Static(StaticFrictionConfig, FrictionParams),
    /// The LuGre model (Canudas de Wit et al. 1995): the static map of
    /// eq. 13 as its steady state and a bristle deflection `z` with
    /// stiffness `sigma0` and damping `sigma1`; presliding instead of exact
    /// stick.
    "lugre" => LuGre(LuGreFrictionConfig, LuGre),
}

section! {
    /// Friction coefficients of eq. 13, `B qd + (Fc + Fs exp(-Ft qd^2)) sgn(qd)`
    /// (Table 1 by default).
    StaticFrictionConfig {
        /// Viscous coefficient `B` [N m s/rad], >= 0.
        viscous: f64 = p::VISCOUS_FRICTION,
        /// Coulomb friction `Fc` [N m], >= 0.
        coulomb: f64 = p::COULOMB_FRICTION,
        /// Static friction `Fs` [N m], >= 0: the breakaway excess over `Fc`.
        r#static: f64 = p::STATIC_FRICTION,
        /// Stribeck shape `Ft` [s^2/rad^2], >= 0.
        stribeck: f64 = p::STRIBECK,
    }
}

section! {
    /// The LuGre model: `dz/dt = v - sigma0 |v| z / g(v)`,
    /// `F = sigma0 z + sigma1 dz/dt + B v` with `g(v) = Fc + Fs exp(-Ft v^2)`
    /// (the static map of eq. 13 in steady state; Table 1 by default).
    LuGreFrictionConfig {
        /// Viscous coefficient `B` [N m s/rad], >= 0.
        viscous: f64 = p::VISCOUS_FRICTION,
        /// Coulomb friction `Fc` [N m], >= 0 (> 0 unless `stribeck` is 0).
        coulomb: f64 = p::COULOMB_FRICTION,
        /// Static friction `Fs` [N m], >= 0: the breakaway excess over `Fc`.
        r#static: f64 = p::STATIC_FRICTION,
        /// Stribeck shape `Ft` [s^2/rad^2], >= 0.
        stribeck: f64 = p::STRIBECK,
        /// Bristle stiffness `sigma0` [N m/rad], finite, > 0.
        bristle_stiffness: f64 = DEFAULT_BRISTLE_STIFFNESS,
        /// Bristle damping `sigma1` [N m s/rad], finite, >= 0. None:
        /// `sqrt(sigma0 M)` with the plant's inertia `M` (the bristle mode at
        /// half critical damping).
        bristle_damping: Option<f64> = None,
    }
}

impl Build<()> for LuGreFrictionConfig {
    type Output = LuGre;
    fn build(&self, _: &(), path: &str) -> CoreResult<LuGre> {
        let map = FrictionParams::new(self.viscous, self.coulomb, self.r#static, self.stribeck)
            .map_err(|e| locate(e, path))?;
        LuGre::new(map, self.bristle_stiffness, self.bristle_damping).map_err(|e| locate(e, path))
    }
}

impl LuGre {
    /// The configuration section this model is built from.
    pub fn config(&self) -> FrictionConfig {
        let map = self.static_map();
        FrictionConfig::LuGre(LuGreFrictionConfig {
            viscous: map.viscous(),
            coulomb: map.coulomb(),
            r#static: map.static_friction(),
            stribeck: map.stribeck(),
            bristle_stiffness: self.bristle_stiffness(),
            bristle_damping: self.bristle_damping(),
        })
    }
}

impl Build<()> for StaticFrictionConfig {
    type Output = FrictionParams;
    fn build(&self, _: &(), path: &str) -> CoreResult<FrictionParams> {
        FrictionParams::new(self.viscous, self.coulomb, self.r#static, self.stribeck)
            .map_err(|e| locate(e, path))
    }
}

impl FrictionConfig {
    /// The static coefficients of eq. 13 this model is built on (the
    /// controller's nominal model and the plant's friction at rest), checked;
    /// errors name the field under `path`.
    pub fn params(&self, path: &str) -> CoreResult<FrictionParams> {
        self.build(&(), path).map(|f| *f.static_map())
    }
}

impl AnyFriction {
    /// The configuration section this model is built from.
    pub fn config(&self) -> FrictionConfig {
        match self {
            AnyFriction::Static(params) => params.config(),
            AnyFriction::LuGre(model) => model.config(),
        }
    }

    /// The static map of eq. 13 of this model.
    pub fn static_map(&self) -> &FrictionParams {
        match self {
            AnyFriction::Static(params) => params,
            AnyFriction::LuGre(model) => model.static_map(),
        }
    }

    /// The LuGre model, if this is one.
    pub fn lugre(&self) -> Option<&LuGre> {
        match self {
            AnyFriction::LuGre(model) => Some(model),
            AnyFriction::Static(_) => None,
        }
    }
}

impl FrictionParams {
    /// The configuration section these coefficients are built from.
    pub fn config(&self) -> FrictionConfig {
        FrictionConfig::Static(StaticFrictionConfig {
            viscous: self.viscous(),
            coulomb: self.coulomb(),
            r#static: self.static_friction(),
            stribeck: self.stribeck(),
        })
    }
}

kinds! {
    $
    /// How the plant integrates eq. 13 while sliding, chosen by `kind`.
    config IntegratorConfig, built AnyIntegrator, dispatch each_integrator, default Taylor, context ();
    /// Error-controlled Taylor series: one step per period while the motion
    /// is smooth, shorter steps where it is not, its local error below
    /// `tolerance`.
    "taylor" => Taylor(TaylorConfig, TaylorIntegrator),
    /// Classical RK4 on `substeps` equal sub-steps per period, with
    /// `sgn(qd)` frozen over each and every stop located (the method's
    /// discrete-time semantics, docs/method.rst).
    "rk4" => Rk4(Rk4Config, Rk4Integrator),
}

section! {
    /// The error-controlled Taylor integrator.
    TaylorConfig {
        /// Local error allowed per step \[rad\], in [1e-16, 1e-6]. None:
        /// the friction kind's default, 1e-13 for the static map of eq. 13
        /// and 2e-10 for LuGre (its RODAS4 bristle integrator, where 2e-10
        /// keeps every accuracy bound of docs/method.rst, *Dynamic
        /// friction*, at about two fifths of the cost of 1e-13).
        tolerance: Option<f64> = None,
    }
}

section! {
    /// Classical RK4 on equal sub-steps.
    Rk4Config {
        /// Sub-steps per control period, in [1, 2^20].
        substeps: i64 = p::SUBSTEPS as i64,
    }
}

/// The Taylor integrator's checked settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorIntegrator {
    /// Local error allowed per step \[rad\]; None: the friction kind's
    /// default, resolved when the plant is built (a plant's integrator
    /// always has it).
    pub tolerance: Option<f64>,
}

/// The RK4 integrator's checked settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4Integrator {
    /// Sub-steps per step.
    pub substeps: usize,
}

impl AnyIntegrator {
    /// The configuration section this integrator is built from.
    pub fn config(&self) -> IntegratorConfig {
        match self {
            AnyIntegrator::Taylor(t) => IntegratorConfig::Taylor(TaylorConfig {
                tolerance: t.tolerance,
            }),
            AnyIntegrator::Rk4(r) => IntegratorConfig::Rk4(Rk4Config {
                substeps: r.substeps as i64,
            }),
        }
    }
}

impl Build<()> for TaylorConfig {
    type Output = TaylorIntegrator;
    fn build(&self, _: &(), path: &str) -> CoreResult<TaylorIntegrator> {
        let (lo, hi) = TOLERANCE_RANGE;
        let tolerance = match self.tolerance {
            Some(t) => Some(
                require_in_closed("Plant", "tolerance", t, lo, hi).map_err(|e| locate(e, path))?,
            ),
            None => None,
        };
        Ok(TaylorIntegrator { tolerance })
    }
}

impl Build<()> for Rk4Config {
    type Output = Rk4Integrator;
    fn build(&self, _: &(), path: &str) -> CoreResult<Rk4Integrator> {
        let substeps = require_int_in("Plant", "substeps", self.substeps, 1, MAX_SUBSTEPS)
            .map_err(|e| locate(e, path))?;
        Ok(Rk4Integrator { substeps })
    }
}

section! {
    /// Unmodelled two-mass dynamics: the link takes a fraction `beta` of
    /// `M`, joined by a spring and damper.
    FlexibleConfig {
        /// Link fraction `beta` of the total inertia, in `(0, 1)`.
        link_fraction: f64 = p::LINK_FRACTION,
        /// Locked-rotor frequency `f` \[Hz\], > 0.
        frequency_hz: f64 = p::FLEX_FREQUENCY_HZ,
        /// Damping ratio `zeta` of the locked-rotor mode, >= 0.
        damping_ratio: f64 = p::FLEX_DAMPING_RATIO,
    }
}

impl FlexibleConfig {
    pub fn build(&self, path: &str) -> CoreResult<FlexibleMode> {
        FlexibleMode::new(self.link_fraction, self.frequency_hz, self.damping_ratio)
            .map_err(|e| locate(e, path))
    }
}

impl FlexibleMode {
    /// The configuration section this mode is built from.
    pub fn config(&self) -> FlexibleConfig {
        FlexibleConfig {
            link_fraction: self.link_fraction(),
            frequency_hz: self.frequency_hz(),
            damping_ratio: self.damping_ratio(),
        }
    }
}

section! {
    /// The true joint of eq. 13, which may differ from the controller's model.
    PlantConfig {
        /// Inertia `M` [kg m^2], > 0.
        inertia: f64 = p::INERTIA,
        /// The true friction (a kind; `"static"`: `B, Fc, Fs, Ft` of eq. 13;
        /// `"lugre"`: those and the bristle stiffness and damping).
        friction: FrictionConfig = FrictionConfig::default(),
        /// Amplitude `w` [N m] of the position-dependent friction
        /// `w sin(2 pi q / L + phi) sgn(qd)`; 0 or `|w| < Fc`. None: the
        /// paper preset's 0.1 N m if `friction` is the paper's (Table 1),
        /// else 0, so a joint with its own friction has no ripple unless
        /// asked for.
        ripple_amplitude: Option<f64> = None,
        /// Spatial period `L` \[rad\] of the position-dependent friction, > 0.
        ripple_period: f64 = p::RIPPLE_PERIOD,
        /// Phase `phi` \[rad\] of the position-dependent friction.
        ripple_phase: f64 = p::RIPPLE_PHASE,
        /// The integrator (a kind): `"taylor"` (error-controlled Taylor
        /// series, `tolerance`; by default the friction kind's: 1e-13 rad
        /// for the static map, 2e-10 rad for LuGre) or `"rk4"` (classical
        /// RK4, `substeps`).
        integrator: IntegratorConfig = IntegratorConfig::default(),
        /// Initial position \[rad\].
        position: f64 = 0.0,
        /// Initial velocity [rad/s].
        velocity: f64 = 0.0,
        /// The flexible mode; none for a rigid joint.
        flexible: Option<FlexibleConfig> = None,
        /// Bandwidth `f` \[Hz\], > 0, of the drive's first-order current
        /// (torque) loop `d tau_a/dt = 2 pi f (tau_c - tau_a)` between the
        /// commanded torque `tau_c` and the torque `tau_a` acting on the
        /// joint. None: ideal (the command acts at once).
        torque_bandwidth_hz: Option<f64> = None,
    }
}

impl PlantConfig {
    /// The ripple amplitude in force: the given one, else the paper's for
    /// the paper's friction and 0 for any other.
    pub fn effective_ripple_amplitude(&self) -> f64 {
        match self.ripple_amplitude {
            Some(w) => w,
            None if self.friction == FrictionConfig::default() => p::RIPPLE_AMPLITUDE,
            None => 0.0,
        }
    }

    /// Build the plant; errors name the field under `path` (under an empty
    /// path, the parameter of the constructor: `Plant: inertia must be ...`).
    pub fn build(&self, path: &str) -> CoreResult<Plant> {
        let friction = self.friction.build(&(), &subpath(path, "friction"))?;
        let integrator = self.integrator.build(&(), &subpath(path, "integrator"))?;
        let flexible = match &self.flexible {
            Some(f) => Some(f.build(&subpath(path, "flexible"))?),
            None => None,
        };
        let ripple = Ripple::new_in(
            "Plant",
            self.effective_ripple_amplitude(),
            self.ripple_period,
            self.ripple_phase,
        )
        .map_err(|e| locate(e, path))?;
        Plant::from_parts(
            self.inertia,
            friction,
            ripple,
            integrator,
            flexible,
            (self.position, self.velocity),
        )
        .and_then(|plant| plant.with_torque_bandwidth(self.torque_bandwidth_hz))
        .map_err(|e| locate(e, path))
    }
}

impl Plant {
    /// The configuration section this plant is built from, as built (its
    /// initial state; the ripple amplitude and the Taylor tolerance in
    /// force).
    /// `PlantConfig::build(&plant.config())` is a plant equal to this one as
    /// it was built.
    pub fn config(&self) -> PlantConfig {
        let integrator = self.integrator().config();
        let ripple = self.ripple();
        let (position, velocity) = self.initial_state();
        PlantConfig {
            inertia: self.inertia(),
            friction: self.friction_model().config(),
            ripple_amplitude: Some(ripple.amplitude()),
            ripple_period: ripple.period(),
            ripple_phase: ripple.phase(),
            integrator,
            position,
            velocity,
            flexible: self.flexible().map(FlexibleMode::config),
            torque_bandwidth_hz: self.torque_bandwidth_hz(),
        }
    }
}
