//! The single joint of the paper's eq. 13 with the discrete-time semantics
//! of docs/method.rst: exact stick, exact breakaway, no chattering through
//! zero.
//!
//! ```text
//! M qdd + B qd + (Fc + Fs exp(-Ft qd^2)) sgn(qd) + w sin(2 pi q/L + phi) sgn(qd) = tau   (eq. 13)
//! ```
//!
//! # Integration
//!
//! The torque is held over each step `dt` (zero-order hold). Two integrators
//! ([`IntegratorConfig`](crate::config::IntegratorConfig), option
//! `integrator`) share everything below but the sliding motion:
//!
//! * `"taylor"` (the default, `taylor.rs`, `taylor_flexible.rs`): the Taylor
//!   series of the motion in time, by the recurrences of automatic
//!   differentiation, with its local error below `tolerance` (rad) per step:
//!   one step per period while the motion is smooth, shorter steps where it
//!   is not, no transcendental inside a step. The expansion is its own
//!   dense output: a stop is located on its velocity polynomial, sampled at
//!   8 points and refined by the same Illinois iteration as below.
//! * `"rk4"` (the method's own, `rigid.rs`, `flexible.rs`), described here.
//!
//! With RK4 the step is
//! cut into `substeps` equal sub-steps `h`. While the joint slides with
//! velocity sign `s`, the right-hand side is integrated by classical RK4 with
//! `sgn(qd)` *frozen at `s`*: the frozen vector field is smooth, so RK4 keeps
//! its fourth order right up to a stop. After each sub-step the velocity is
//! checked (at the end and at the RK4 stages); if `s * qd` has become `<= 0`
//! the instant of the sign change is located by the Illinois variant of
//! regula falsi *on the sub-step length* (each trial is one RK4 step of the
//! trial length from the start of the sub-step) until `|qd|` is below
//! `1e-12` of the velocity change over the bracket or the bracket is
//! `1e-12 h` wide. The joint is put there with `qd = 0` exactly, and the rest
//! of the sub-step starts from rest. Nothing is smoothed, no tolerance band
//! around zero velocity is used.
//!
//! # Stick and slip
//!
//! At `qd = 0` the joint sticks while the torque it must hold is within the
//! friction at rest, `|tau_net| <= Fc + Fs + w sin(2 pi q/L + phi)`, and
//! otherwise slips in the direction of `tau_net`. Rigid joint:
//! `tau_net = tau`, constant over the step, so a joint that sticks stays
//! stuck to the end of the step and position and velocity are left exactly
//! as they are (zero creep).
//!
//! Flexible joint ([`FlexibleMode`]): the motor side (encoder, actuator,
//! friction) and the link are joined by a spring and damper,
//! `tau_s = K (qm - ql) + D (qm_dot - ql_dot)`; the motor-side net torque is
//! `tau_net = tau - tau_s`. While the motor is stuck (`qm` fixed,
//! `qm_dot = 0` exactly) the link keeps moving (RK4 on the link alone) and
//! the breakaway instant, where `|tau - tau_s|` first exceeds the friction
//! at rest, is located in the same way as a stop. Explicit RK4 is stable on
//! the spring only for short sub-steps, so a flexible step needs
//! `2 pi f_free dt / substeps <= 2`.
//!
//! # Cost
//!
//! A sliding rigid sub-step needs `exp(-Ft qd^2)` and `sin(2 pi q/L + phi)`
//! at four RK4 stages. Each stage takes them from an earlier stage (the
//! Stribeck factor by a degree-5 series in the change of `-Ft qd^2`, the
//! ripple by rotating `(sin, cos)` through the change of angle, both exact to
//! rounding in the range where they are used, libm outside it), so a sub-step
//! costs at most one libm `sin_cos` and the latency chain holds only cheap
//! arithmetic. The end-of-step friction reuses the last sub-step's values,
//! and a stuck rigid step reuses the friction at rest kept from the step
//! that stopped it: no transcendental at all.
//!
//! # Example
//!
//! ```
//! use encoder_ctrl::config::{IntegratorConfig, PlantConfig, Rk4Config};
//!
//! // The paper's joint (Table 1, with its position-dependent friction),
//! // built from its section; any field can be given instead of its default.
//! let mut joint = PlantConfig::default().build("").unwrap();
//! let rk4 = PlantConfig {
//!     integrator: IntegratorConfig::Rk4(Rk4Config { substeps: 10 }),
//!     ..PlantConfig::default()
//! };
//! assert_eq!(rk4.build("").unwrap().config(), rk4.build("").unwrap().config());
//! joint.step(5.0, 1e-3).unwrap(); // below breakaway (Fc + Fs = 7.91 N m): no motion at all
//! assert!(joint.stuck() && joint.position() == 0.0);
//! joint.step(9.0, 1e-3).unwrap(); // above: slips at once, forward
//! assert!(joint.velocity() > 0.0 && !joint.stuck());
//! ```

mod events;
mod flexible;
mod lugre;
mod model;
mod rigid;
mod taylor;
mod taylor_flexible;
#[cfg(test)]
pub(crate) mod tests;
mod torque_loop;

pub use flexible::FlexibleMode;
pub use taylor::step_lanes;
pub(crate) use taylor::{step_lanes_in_loop, LaneScratch};

use crate::chunks::{in_chunks, Stopped, PLANT_CHUNK};
use crate::config::plant::TaylorIntegrator;
use crate::config::{AnyFriction, AnyIntegrator};
use crate::error::{
    require_all_finite, require_finite, require_positive_finite, CoreError, CoreResult, Real,
};
use crate::friction::{friction_torque, FrictionParams, Ripple};
use crate::preset;
use flexible::Flex;
use lugre::Bristles;
use model::Model;
use torque_loop::TorqueLoop;

/// Largest number of sub-steps per step accepted.
pub const MAX_SUBSTEPS: i64 = 1 << 20;

/// Largest `omega h` accepted with a flexible mode (see `Plant::check_dt`).
const MAX_FLEX_OMEGA_H: f64 = 2.0;

/// Smallest and largest Taylor tolerance accepted \[rad\]
/// ([`TaylorConfig::tolerance`](crate::config::TaylorConfig::tolerance)).
pub const TOLERANCE_RANGE: (f64, f64) = (1e-16, 1e-6);

/// The Taylor tolerance of a LuGre plant unless one is given \[rad\]: the
/// local error bound of its RODAS4 bristle integrator (`lugre.rs`). At
/// 2e-10 every accuracy bound against the stiff reference holds (positions
/// within 1e-3 counts in presliding and 1e-2 elsewhere, velocities within
/// `1e-6 + 1e-6 |v|`; docs/method.rst, *Dynamic friction*) and a
/// closed-loop step costs about three static ones (docs/performance.rst);
/// the static map keeps [`preset::TOLERANCE`].
pub const LUGRE_TOLERANCE: f64 = 2e-10;

/// Motor and link state.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    /// `[qm, qm_dot, ql, ql_dot]`; the link entries equal the motor ones for
    /// a rigid joint.
    y: [f64; 4],
    stuck: bool,
    friction: f64,
    /// Friction at rest at `y[0]` while `y[1] == 0` (NaN otherwise), kept so
    /// that a stuck step costs a comparison.
    rest: f64,
    /// The transcendentals at `(y[0], y[1])` while sliding, left by a Taylor
    /// step for the next one (`None`: to be computed).
    anchor: Option<Anchor>,
    /// The last state where they were computed by libm, and their values
    /// there: later anchors are one short series away from it.
    origin: Option<(f64, f64, Anchor)>,
    /// Bristle deflection `z` \[rad\] of the LuGre friction (0 under the
    /// static map).
    z: f64,
    /// The LuGre integrator's step length for the next period [s] (0: none
    /// yet, or the static map).
    h: f64,
}

/// `(sin, cos)(2 pi q/L + phi)` and `exp(-Ft v^2)` at a state `(q, v)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Anchor {
    sin: f64,
    cos: f64,
    stribeck_exp: f64,
}

/// The joint of eq. 13 (optionally with a flexible mode), integrated with
/// the stick/slip semantics of docs/method.rst (see the module docs).
#[derive(Debug, Clone)]
pub struct Plant {
    inertia: f64,
    /// The friction model (its kind).
    friction_model: AnyFriction,
    ripple: Ripple,
    integrator: AnyIntegrator,
    /// RK4 sub-steps per step (1 under the Taylor integrator), read in the
    /// inner loops.
    substeps: usize,
    /// Local error allowed per Taylor step [rad] (the preset's under RK4),
    /// read in the inner loops.
    tolerance: f64,
    flex: Option<Flex>,
    model: Model,
    /// The LuGre coefficients (zero under the static map).
    bristles: Bristles,
    state: State,
    /// Position and velocity the plant was built at.
    initial: (f64, f64),
    /// The first-order torque loop between the commanded and the applied
    /// torque; none: the command acts at once.
    torque_loop: Option<TorqueLoop>,
    /// The applied torque `tau_a` at the end of the last step [N m] (the
    /// command under an ideal loop).
    applied: f64,
}

impl Plant {
    /// The plant of its built parts: inertia `M` [kg m^2] (finite, `> 0`),
    /// the friction model, the position-dependent friction (checked against
    /// the friction), the integrator, the optional flexible mode and the
    /// initial state. [`PlantConfig::build`](crate::config::PlantConfig::build)
    /// is the one way to a plant: it builds each part from its section.
    pub(crate) fn from_parts(
        inertia: f64,
        friction: AnyFriction,
        ripple: Ripple,
        integrator: AnyIntegrator,
        flexible: Option<FlexibleMode>,
        (position, velocity): (f64, f64),
    ) -> CoreResult<Self> {
        const CTX: &str = "Plant";
        let params = *friction.static_map();
        require_positive_finite(CTX, "inertia", inertia)?;
        ripple.check_against(&params, CTX)?;
        // The LuGre damping left to the plant is resolved against M.
        let friction = match friction {
            AnyFriction::LuGre(model) => {
                if let AnyIntegrator::Rk4(_) = integrator {
                    return Err(CoreError::invalid(
                        CTX,
                        "integrator",
                        "the error-controlled kind 'taylor' with the friction kind 'lugre' \
                         (its tolerance bounds the local error of the LuGre integrator; \
                         explicit RK4 on fixed sub-steps is unstable where LuGre is stiff)",
                        "kind 'rk4'",
                    ));
                }
                AnyFriction::LuGre(model.resolved(inertia))
            }
            other => other,
        };
        let bristles = match friction.lugre() {
            Some(model) => Bristles {
                stiffness: model.bristle_stiffness(),
                damping: model.bristle_damping().unwrap_or(0.0),
            },
            None => Bristles {
                stiffness: 0.0,
                damping: 0.0,
            },
        };
        // The Taylor tolerance left to the plant is the friction kind's.
        let integrator = match integrator {
            AnyIntegrator::Taylor(t) => AnyIntegrator::Taylor(TaylorIntegrator {
                tolerance: Some(t.tolerance.unwrap_or(match friction {
                    AnyFriction::LuGre(_) => LUGRE_TOLERANCE,
                    AnyFriction::Static(_) => preset::TOLERANCE,
                })),
            }),
            other => other,
        };
        let (substeps, tolerance) = match integrator {
            AnyIntegrator::Taylor(t) => (1, t.tolerance.unwrap_or(preset::TOLERANCE)),
            AnyIntegrator::Rk4(r) => (r.substeps, preset::TOLERANCE),
        };
        let flex = flexible.map(|mode| {
            let link_inertia = mode.link_fraction * inertia;
            let omega = std::f64::consts::TAU * mode.frequency_hz;
            let stiffness = link_inertia * omega * omega;
            Flex {
                mode,
                motor_inertia: (1.0 - mode.link_fraction) * inertia,
                link_inertia,
                stiffness,
                damping: 2.0 * mode.damping_ratio * (stiffness * link_inertia).sqrt(),
            }
        });
        let model = Model {
            viscous: params.viscous(),
            coulomb: params.coulomb(),
            static_friction: params.static_friction(),
            stribeck: params.stribeck(),
            ripple_amplitude: ripple.amplitude(),
            wavenumber: ripple.wavenumber(),
            ripple_phase: ripple.phase(),
            inv_motor: 1.0 / flex.map_or(inertia, |f| f.motor_inertia),
            inv_link: flex.map_or(0.0, |f| 1.0 / f.link_inertia),
            stiffness: flex.map_or(0.0, |f| f.stiffness),
            damping: flex.map_or(0.0, |f| f.damping),
        };
        let mut plant = Plant {
            inertia,
            friction_model: friction,
            ripple,
            integrator,
            substeps,
            tolerance,
            flex,
            model,
            bristles,
            state: State {
                y: [0.0; 4],
                stuck: true,
                friction: 0.0,
                rest: f64::NAN,
                anchor: None,
                origin: None,
                z: 0.0,
                h: 0.0,
            },
            initial: (position, velocity),
            torque_loop: None,
            applied: 0.0,
        };
        plant.set_state(position, velocity)?;
        Ok(plant)
    }

    /// The same plant with a first-order torque loop of bandwidth
    /// `bandwidth_hz` [Hz] (finite, > 0) between the commanded and the
    /// applied torque; `None`: ideal (the command acts at once).
    pub(crate) fn with_torque_bandwidth(mut self, bandwidth_hz: Option<f64>) -> CoreResult<Self> {
        self.torque_loop = bandwidth_hz.map(TorqueLoop::new).transpose()?;
        Ok(self)
    }

    /// Bandwidth of the torque loop \[Hz\]; `None` when ideal.
    pub fn torque_bandwidth_hz(&self) -> Option<f64> {
        self.torque_loop.map(|l| l.bandwidth_hz)
    }

    /// The torque acting on the joint at the end of the last step [N m]:
    /// the torque loop's output `tau_a`, the last command under an ideal
    /// loop, 0 after `set_state`.
    pub fn applied_torque(&self) -> f64 {
        self.applied
    }

    /// Put motor and link at `position` \[rad\] with `velocity` [rad/s]
    /// (spring relaxed), as if no torque acted; the bristle deflection of
    /// LuGre friction at 0.
    pub fn set_state(&mut self, position: f64, velocity: f64) -> CoreResult<()> {
        self.set_state_with(position, velocity, 0.0)
    }

    /// [`Plant::set_state`] with the bristle deflection `z` \[rad\] of LuGre
    /// friction: within `(Fc + Fs) / sigma0` (the bound the model keeps
    /// once it holds); 0 under the static map.
    pub fn set_state_with(
        &mut self,
        position: f64,
        velocity: f64,
        bristle_deflection: f64,
    ) -> CoreResult<()> {
        const CTX: &str = "Plant";
        require_finite(CTX, "position", position)?;
        require_finite(CTX, "velocity", velocity)?;
        require_finite(CTX, "bristle_deflection", bristle_deflection)?;
        self.applied = 0.0;
        if let Some(model) = self.friction_model.lugre() {
            let bound = model.deflection_bound();
            return self.set_lugre_state(position, velocity, bristle_deflection, bound);
        }
        if bristle_deflection != 0.0 {
            return Err(CoreError::invalid(
                CTX,
                "bristle_deflection",
                "0 (the static friction map has no bristle state)",
                crate::error::Real(bristle_deflection),
            ));
        }
        let y = [position, velocity, position, velocity];
        self.state = State {
            y,
            stuck: velocity == 0.0,
            friction: friction_torque(velocity, position, self.friction_params(), &self.ripple),
            rest: if velocity == 0.0 {
                self.model.rest(position)
            } else {
                f64::NAN
            },
            anchor: None,
            origin: None,
            z: 0.0,
            h: 0.0,
        };
        Ok(())
    }

    /// Hold `torque` [N m] over `dt` \[s\] (both finite, `dt > 0`).
    ///
    /// Fails (state unchanged) on bad input, or with
    /// [`CoreError::Numerical`] if the state would stop being finite.
    pub fn step(&mut self, torque: f64, dt: f64) -> CoreResult<()> {
        const CTX: &str = "Plant.step";
        self.check_dt(CTX, dt)?;
        require_finite(CTX, "torque", torque)?;
        self.step_checked(CTX, torque, dt)
    }

    /// [`Plant::step`] for a caller that has checked `dt` once with
    /// [`Plant::check_period`] and the torque itself (the closed loop).
    #[inline(always)]
    pub(crate) fn step_in_loop(&mut self, torque: f64, dt: f64) -> CoreResult<()> {
        debug_assert!(torque.is_finite() && self.check_dt("Plant.step", dt).is_ok());
        self.step_checked("Plant.step", torque, dt)
    }

    /// Check once that every step of length `dt` will be accepted.
    pub(crate) fn check_period(&self, context: &'static str, dt: f64) -> CoreResult<()> {
        self.check_dt(context, dt)
    }

    /// Step after validation: the command `torque` through the torque loop
    /// (if any); refuses a non-finite result (the state then as it was).
    #[inline(always)]
    fn step_checked(&mut self, context: &'static str, torque: f64, dt: f64) -> CoreResult<()> {
        let Some(torque_loop) = self.torque_loop else {
            self.applied = torque;
            return self.hold(context, torque, dt);
        };
        let (state, applied) = (self.state, self.applied);
        let held = torque_loop.split(torque, applied - torque, dt, |mean, h| {
            self.hold(context, mean, h)
        });
        match held {
            Ok(deviation) => {
                self.applied = torque + deviation;
                Ok(())
            }
            Err(e) => {
                (self.state, self.applied) = (state, applied);
                Err(e)
            }
        }
    }

    /// Hold `torque` over `dt`; refuses a non-finite result.
    #[inline(always)]
    fn hold(&mut self, context: &'static str, torque: f64, dt: f64) -> CoreResult<()> {
        let next = self.advance(torque, dt);
        self.commit(context, torque, dt, next)
    }

    /// Take `next`, the state after holding `torque` over `dt`, if it was
    /// computed and is finite; else the error, the state as it was.
    #[inline(always)]
    fn commit(
        &mut self,
        context: &'static str,
        torque: f64,
        dt: f64,
        next: CoreResult<State>,
    ) -> CoreResult<()> {
        let next = next?;
        if next.y.iter().all(|x| x.is_finite()) && next.friction.is_finite() && next.z.is_finite() {
            self.state = next;
            Ok(())
        } else {
            Err(CoreError::Numerical {
                context,
                message: format!(
                    "the state stopped being finite under torque {torque} over dt {dt} \
                     (state left at the last finite step)"
                ),
            })
        }
    }

    /// Hold each of `torques` [N m] over `dt` \[s\] in turn; returns the
    /// position and velocity (motor side) after each interval.
    ///
    /// Every torque is checked before the first step, so bad input leaves
    /// the plant untouched. A numerical failure stops at the last finite
    /// step.
    pub fn simulate(&mut self, torques: &[f64], dt: f64) -> CoreResult<(Vec<f64>, Vec<f64>)> {
        let mut positions = vec![0.0; torques.len()];
        let mut velocities = vec![0.0; torques.len()];
        self.simulate_into(torques, dt, &mut positions, &mut velocities)?;
        Ok((positions, velocities))
    }

    /// [`Plant::simulate`] into caller-provided slices of the same length.
    pub fn simulate_into(
        &mut self,
        torques: &[f64],
        dt: f64,
        positions: &mut [f64],
        velocities: &mut [f64],
    ) -> CoreResult<()> {
        self.simulate_into_with(torques, dt, positions, velocities, &mut || true)
            .map_err(|s| s.error)
    }

    /// [`Plant::simulate_into`] in chunks, asking `keep_going` between them.
    /// Bad input is refused before the first step (the plant untouched);
    /// after an interruption or a numerical failure the outputs hold the
    /// `Stopped::done` completed steps and the plant stands after the last
    /// of them.
    pub fn simulate_into_with(
        &mut self,
        torques: &[f64],
        dt: f64,
        positions: &mut [f64],
        velocities: &mut [f64],
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<(), Stopped> {
        const CTX: &str = "Plant.simulate";
        let refuse = |error| Stopped { done: 0, error };
        self.check_dt(CTX, dt).map_err(refuse)?;
        if positions.len() != torques.len() || velocities.len() != torques.len() {
            return Err(refuse(CoreError::invalid(
                CTX,
                "positions/velocities",
                format!("of the length of torques ({})", torques.len()),
                format!("lengths {} and {}", positions.len(), velocities.len()),
            )));
        }
        require_all_finite(CTX, "torques", torques).map_err(refuse)?;
        in_chunks(torques.len(), PLANT_CHUNK, CTX, keep_going, |range| {
            for i in range {
                self.step_checked(CTX, torques[i], dt)
                    .map_err(|error| Stopped { done: i, error })?;
                positions[i] = self.state.y[0];
                velocities[i] = self.state.y[1];
            }
            Ok(())
        })
    }

    /// `dt` finite and `> 0`; with a flexible mode also small enough for
    /// explicit RK4 to stay stable on the spring: `omega h <= 2`, `omega`
    /// the free-free angular frequency, `h = dt / substeps` (RK4 is stable on
    /// an undamped oscillator up to `omega h = 2.83`).
    fn check_dt(&self, context: &'static str, dt: f64) -> CoreResult<()> {
        require_positive_finite(context, "dt", dt)?;
        // A step longer than the longest control period is refused, never
        // left to fail inside the integration.
        crate::error::require_in_open_closed(
            context,
            "dt",
            dt,
            0.0,
            crate::estimators::MAX_PERIOD,
        )?;
        if let (Some(f), AnyIntegrator::Rk4(_)) = (&self.flex, &self.integrator) {
            let omega = std::f64::consts::TAU * f.mode.free_frequency_hz();
            let max_dt = MAX_FLEX_OMEGA_H * self.substeps as f64 / omega;
            if dt > max_dt {
                return Err(CoreError::invalid(
                    context,
                    "dt",
                    format!(
                        "<= {max_dt:e} s with this flexible mode and {} substeps \
                         (RK4 stability: 2 pi f_free dt / substeps <= {MAX_FLEX_OMEGA_H})",
                        self.substeps
                    ),
                    Real(dt),
                ));
            }
        }
        Ok(())
    }

    /// The state after holding `tau` over `dt`: the friction model's own
    /// step (a model with internal state brings its own), then the
    /// integrator.
    fn advance(&self, tau: f64, dt: f64) -> CoreResult<State> {
        match self.friction_model {
            AnyFriction::Static(_) => self.advance_static(tau, dt),
            AnyFriction::LuGre(_) => self.advance_lugre(tau, dt),
        }
    }

    /// The state after holding `tau` over `dt` under the static friction
    /// map of eq. 13, with exact stick and slip.
    fn advance_static(&self, tau: f64, dt: f64) -> CoreResult<State> {
        match (&self.integrator, self.flex.is_some()) {
            (AnyIntegrator::Taylor(_), false) => self.advance_rigid_taylor(tau, dt),
            (AnyIntegrator::Taylor(_), true) => self.advance_flex_taylor(tau, dt),
            (AnyIntegrator::Rk4(_), flex) => {
                let h = dt / self.substeps as f64;
                if flex {
                    self.advance_flex(tau, h)
                } else {
                    self.advance_rigid(tau, h)
                }
            }
        }
    }

    /// Position \[rad\] and velocity [rad/s] the plant was built at.
    pub fn initial_state(&self) -> (f64, f64) {
        self.initial
    }

    /// Total inertia `M` [kg m^2].
    pub fn inertia(&self) -> f64 {
        self.inertia
    }

    /// The friction model.
    pub fn friction_model(&self) -> &AnyFriction {
        &self.friction_model
    }

    /// Friction coefficients (the static map of the friction model).
    pub fn friction_params(&self) -> &FrictionParams {
        self.friction_model.static_map()
    }

    /// Position-dependent friction.
    pub fn ripple(&self) -> &Ripple {
        &self.ripple
    }

    /// The integrator (its kind and settings).
    pub fn integrator(&self) -> &AnyIntegrator {
        &self.integrator
    }

    /// The flexible mode, if any.
    pub fn flexible(&self) -> Option<&FlexibleMode> {
        self.flex.as_ref().map(|f| &f.mode)
    }

    /// Motor-side inertia `Jm` [kg m^2] (`M` for a rigid joint).
    pub fn motor_inertia(&self) -> f64 {
        self.flex.map_or(self.inertia, |f| f.motor_inertia)
    }

    /// Link inertia `Jl` [kg m^2] (0 for a rigid joint).
    pub fn link_inertia(&self) -> f64 {
        self.flex.map_or(0.0, |f| f.link_inertia)
    }

    /// Spring stiffness `K` [N m/rad] (0 for a rigid joint).
    pub fn stiffness(&self) -> f64 {
        self.model.stiffness
    }

    /// Damper coefficient `D` [N m s/rad] (0 for a rigid joint).
    pub fn damping(&self) -> f64 {
        self.model.damping
    }

    /// Position `q` (motor side, where the encoder is) \[rad\].
    pub fn position(&self) -> f64 {
        self.state.y[0]
    }

    /// Velocity `qd` (motor side) [rad/s].
    pub fn velocity(&self) -> f64 {
        self.state.y[1]
    }

    /// Link position \[rad\] (the position for a rigid joint).
    pub fn link_position(&self) -> f64 {
        self.state.y[2]
    }

    /// Link velocity [rad/s] (the velocity for a rigid joint).
    pub fn link_velocity(&self) -> f64 {
        self.state.y[3]
    }

    /// Spring and damper torque `tau_s` [N m] (0 for a rigid joint).
    pub fn spring_torque(&self) -> f64 {
        if self.flex.is_some() {
            self.model.spring(&self.state.y)
        } else {
            0.0
        }
    }

    /// Bristle deflection `z` \[rad\] of LuGre friction (0.0 under the
    /// static map).
    pub fn bristle_deflection(&self) -> f64 {
        self.state.z
    }

    /// True when the motor side is at rest and holding: zero velocity and
    /// the net torque of the last step within the friction at rest. Always
    /// false under LuGre friction, which has no stuck mode (presliding).
    pub fn stuck(&self) -> bool {
        self.state.stuck
    }

    /// Friction torque acting on the motor side at the end of the last step
    /// [N m], as it enters eq. 13 (opposing motion): the sliding friction
    /// while moving, the holding torque `tau - tau_s` while stuck, and the
    /// friction at rest in the direction of slip when the joint is at zero
    /// velocity about to slip.
    pub fn friction(&self) -> f64 {
        self.state.friction
    }
}
