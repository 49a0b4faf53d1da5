//! The whole 1 kHz loop: encoder -> estimator -> controller -> plant, with
//! the timing of SPEC section 6.
//!
//! Control step `k` at `t_k = k T`: read `c(k)` from the plant position,
//! `theta = c(k) R`, estimate `v`, evaluate the law with `q = theta`,
//! `qd = v` against the reference at `t_k`, then hold `tau` over
//! `[t_k, t_k + T)` while the plant integrates.

use crate::controllers::{Controller, DecompositionController, NominalController, PdController};
use crate::encoder::Encoder;
use crate::error::{require_positive_finite, CoreError, CoreResult};
use crate::estimators::{
    BackwardDifference, Differentiator, Euler, FixedWindow, VelocityEstimator,
};
use crate::plant::Plant;
use crate::references::{CosineReference, RampReference, RefSample, Reference, SampledReference};

/// Any of the estimators, dispatched without a virtual call.
#[derive(Debug, Clone)]
pub enum AnyEstimator {
    Backward(BackwardDifference),
    Euler(Euler),
    Fixed(FixedWindow),
    Differentiator(Differentiator),
}

macro_rules! each_estimator {
    ($self:expr, $e:ident => $body:expr) => {
        match $self {
            AnyEstimator::Backward($e) => $body,
            AnyEstimator::Euler($e) => $body,
            AnyEstimator::Fixed($e) => $body,
            AnyEstimator::Differentiator($e) => $body,
        }
    };
}

impl VelocityEstimator for AnyEstimator {
    #[inline]
    fn update(&mut self, count: i64) -> f64 {
        each_estimator!(self, e => e.update(count))
    }
    fn velocity(&self) -> f64 {
        each_estimator!(self, e => e.velocity())
    }
    #[inline]
    fn window(&self) -> usize {
        each_estimator!(self, e => e.window())
    }
    fn resolution(&self) -> f64 {
        each_estimator!(self, e => e.resolution())
    }
    fn period(&self) -> f64 {
        each_estimator!(self, e => e.period())
    }
    fn reset(&mut self) {
        each_estimator!(self, e => e.reset())
    }
    fn bound(&self) -> f64 {
        each_estimator!(self, e => e.bound())
    }
}

/// Any of the controllers.
// One per simulation; boxing the large variant would cost an indirection per step.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AnyController {
    Decomposition(DecompositionController),
    Pd(PdController),
    Nominal(NominalController),
}

impl Controller for AnyController {
    #[inline]
    fn update(&mut self, position: f64, velocity: f64, reference: &RefSample) -> f64 {
        match self {
            AnyController::Decomposition(c) => c.update(position, velocity, reference),
            AnyController::Pd(c) => c.update(position, velocity, reference),
            AnyController::Nominal(c) => c.update(position, velocity, reference),
        }
    }
    fn reset(&mut self) {
        match self {
            AnyController::Decomposition(c) => c.reset(),
            AnyController::Pd(c) => c.reset(),
            AnyController::Nominal(c) => c.reset(),
        }
    }
}

/// Any of the references.
#[derive(Debug, Clone)]
pub enum AnyReference {
    Cosine(CosineReference),
    Ramp(RampReference),
    Sampled(SampledReference),
}

impl Reference for AnyReference {
    #[inline]
    fn at(&self, t: f64) -> RefSample {
        match self {
            AnyReference::Cosine(r) => r.at(t),
            AnyReference::Ramp(r) => r.at(t),
            AnyReference::Sampled(r) => r.at(t),
        }
    }
}

/// What one control step saw and did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepRecord {
    /// `t_k = k T` [s].
    pub t: f64,
    /// True motor-side position at `t_k` [rad].
    pub position: f64,
    /// True motor-side velocity at `t_k` [rad/s].
    pub velocity: f64,
    /// Encoder count `c(k)`.
    pub count: i64,
    /// Estimated velocity `v(k)` [rad/s].
    pub velocity_estimate: f64,
    /// Estimator window `j` [samples].
    pub window: i64,
    /// Torque held over `[t_k, t_k + T)` [N m].
    pub torque: f64,
    /// `q_ref(t_k)` [rad].
    pub ref_position: f64,
    /// `qd_ref(t_k)` [rad/s].
    pub ref_velocity: f64,
    /// `theta - q_ref` [rad], the tracking error the controller sees.
    pub error: f64,
    /// Whether the joint was stuck at `t_k`.
    pub stuck: bool,
    /// Link position at `t_k` [rad] (the position for a rigid joint).
    pub link_position: f64,
    /// Link velocity at `t_k` [rad/s].
    pub link_velocity: f64,
}

/// Columns of a run, one entry per step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Records {
    pub t: Vec<f64>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub count: Vec<i64>,
    pub velocity_estimate: Vec<f64>,
    pub window: Vec<i64>,
    pub torque: Vec<f64>,
    pub ref_position: Vec<f64>,
    pub ref_velocity: Vec<f64>,
    pub error: Vec<f64>,
    pub stuck: Vec<bool>,
    pub link_position: Vec<f64>,
    pub link_velocity: Vec<f64>,
}

impl Records {
    pub fn with_capacity(n: usize) -> Self {
        Records {
            t: Vec::with_capacity(n),
            position: Vec::with_capacity(n),
            velocity: Vec::with_capacity(n),
            count: Vec::with_capacity(n),
            velocity_estimate: Vec::with_capacity(n),
            window: Vec::with_capacity(n),
            torque: Vec::with_capacity(n),
            ref_position: Vec::with_capacity(n),
            ref_velocity: Vec::with_capacity(n),
            error: Vec::with_capacity(n),
            stuck: Vec::with_capacity(n),
            link_position: Vec::with_capacity(n),
            link_velocity: Vec::with_capacity(n),
        }
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    #[inline]
    pub fn push(&mut self, r: &StepRecord) {
        self.t.push(r.t);
        self.position.push(r.position);
        self.velocity.push(r.velocity);
        self.count.push(r.count);
        self.velocity_estimate.push(r.velocity_estimate);
        self.window.push(r.window);
        self.torque.push(r.torque);
        self.ref_position.push(r.ref_position);
        self.ref_velocity.push(r.ref_velocity);
        self.error.push(r.error);
        self.stuck.push(r.stuck);
        self.link_position.push(r.link_position);
        self.link_velocity.push(r.link_velocity);
    }
}

/// Largest number of steps one `run` accepts (10^9: 11.6 days at 1 kHz and
/// about 90 GB of records; the memory runs out first on most machines).
pub const MAX_RUN_STEPS: u64 = 1_000_000_000;

/// The closed loop.
#[derive(Debug, Clone)]
pub struct Simulation {
    encoder: Encoder,
    estimator: AnyEstimator,
    controller: AnyController,
    plant: Plant,
    reference: AnyReference,
    period: f64,
    step: u64,
    /// Set when a step failed; the loop does not go on after it.
    failed: Option<String>,
}

impl Simulation {
    /// Compose the loop. The estimator must use the encoder's resolution and
    /// the loop period (a mismatch is almost always a configuration error).
    pub fn new(
        encoder: Encoder,
        estimator: AnyEstimator,
        controller: AnyController,
        plant: Plant,
        reference: AnyReference,
        period: f64,
    ) -> CoreResult<Self> {
        const CTX: &str = "Simulation";
        require_positive_finite(CTX, "period", period)?;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
        if !close(estimator.resolution(), encoder.resolution()) {
            return Err(CoreError::invalid(
                CTX,
                "estimator.resolution",
                format!("the encoder's resolution {:e} rad", encoder.resolution()),
                estimator.resolution(),
            ));
        }
        if !close(estimator.period(), period) {
            return Err(CoreError::invalid(
                CTX,
                "estimator.period",
                format!("the loop period {period} s"),
                estimator.period(),
            ));
        }
        if let AnyController::Decomposition(c) = &controller {
            if !close(c.period(), period) {
                return Err(CoreError::invalid(
                    CTX,
                    "controller.period",
                    format!("the loop period {period} s"),
                    c.period(),
                ));
            }
        }
        Ok(Simulation {
            encoder,
            estimator,
            controller,
            plant,
            reference,
            period,
            step: 0,
            failed: None,
        })
    }

    /// The paper's experiment with the SPEC section 7 preset (decomposition
    /// controller, backward estimator with `s = 100`, `m = 200`, Table 1
    /// plant with the position-dependent friction, the cosine reference),
    /// with `substeps` RK4 sub-steps per period.
    pub fn paper(substeps: i64) -> CoreResult<Self> {
        use crate::friction::{FrictionParams, Ripple};
        use crate::plant::PlantOptions;
        use crate::preset as p;
        let enc = Encoder::ideal(p::PULSES_PER_REV as i64)?;
        let est = BackwardDifference::new(
            enc.resolution(),
            p::PERIOD,
            p::MIN_PULSES as i64,
            p::MAX_STEPS as i64,
        )?;
        let plant = Plant::new(
            p::INERTIA,
            FrictionParams::paper(),
            PlantOptions {
                ripple: Ripple::paper(),
                substeps,
                ..PlantOptions::default()
            },
        )?;
        Simulation::new(
            enc,
            AnyEstimator::Backward(est),
            AnyController::Decomposition(DecompositionController::paper()),
            plant,
            AnyReference::Cosine(CosineReference::paper()),
            p::PERIOD,
        )
    }

    /// Index of the next step.
    pub fn step_index(&self) -> u64 {
        self.step
    }

    /// Time of the next step `k T` [s].
    pub fn time(&self) -> f64 {
        self.step as f64 * self.period
    }

    pub fn period(&self) -> f64 {
        self.period
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    pub fn controller(&self) -> &AnyController {
        &self.controller
    }

    pub fn estimator(&self) -> &AnyEstimator {
        &self.estimator
    }

    pub fn encoder(&self) -> &Encoder {
        &self.encoder
    }

    /// One control step. A numerical failure (the loop went unstable)
    /// ends the simulation: every later call returns the same error.
    #[inline]
    pub fn step(&mut self) -> CoreResult<StepRecord> {
        if let Some(message) = &self.failed {
            return Err(CoreError::Numerical {
                context: "Simulation.step",
                message: message.clone(),
            });
        }
        let t = self.step as f64 * self.period;
        let (position, velocity) = (self.plant.position(), self.plant.velocity());
        let count = self
            .encoder
            .count(position)
            .map_err(|_| CoreError::Numerical {
                context: "Simulation.step",
                message: format!(
                    "the joint left the encoder's range at t = {t} s (position {position} rad)"
                ),
            })?;
        let stuck = self.plant.stuck();
        let (link_position, link_velocity) =
            (self.plant.link_position(), self.plant.link_velocity());
        let theta = count as f64 * self.encoder.resolution();
        let v = self.estimator.update(count);
        let reference = self.reference.at(t);
        let torque = self.controller.update(theta, v, &reference);
        let stepped = if torque.is_finite() {
            self.plant.step(torque, self.period)
        } else {
            Err(CoreError::Numerical {
                context: "Simulation.step",
                message: format!("the controller gave a non-finite torque {torque}"),
            })
        };
        if let Err(e) = stepped {
            let message = format!("at t = {t} s: {e}; the simulation cannot go on");
            self.failed = Some(message.clone());
            return Err(CoreError::Numerical {
                context: "Simulation.step",
                message,
            });
        }
        self.step += 1;
        Ok(StepRecord {
            t,
            position,
            velocity,
            count,
            velocity_estimate: v,
            window: self.estimator.window() as i64,
            torque,
            ref_position: reference.position,
            ref_velocity: reference.velocity,
            error: theta - reference.position,
            stuck,
            link_position,
            link_velocity,
        })
    }

    /// `steps` control steps, continuing from the present state; returns
    /// their records. Stops at the first failing step with its error (the
    /// steps before it stay done).
    pub fn run(&mut self, steps: u64) -> CoreResult<Records> {
        if steps > MAX_RUN_STEPS {
            return Err(CoreError::invalid(
                "Simulation.run",
                "steps",
                format!("at most {MAX_RUN_STEPS}"),
                steps,
            ));
        }
        let mut out = Records::with_capacity(steps as usize);
        for _ in 0..steps {
            let r = self.step()?;
            out.push(&r);
        }
        Ok(out)
    }

    /// Steps needed for `seconds` of simulated time: `round(seconds / T)`.
    pub fn steps_for(&self, seconds: f64) -> CoreResult<u64> {
        if !(seconds.is_finite() && seconds >= 0.0) {
            return Err(CoreError::invalid(
                "Simulation.run",
                "seconds",
                "a finite number >= 0",
                seconds,
            ));
        }
        let steps = (seconds / self.period).round();
        if steps > MAX_RUN_STEPS as f64 {
            return Err(CoreError::invalid(
                "Simulation.run",
                "seconds",
                format!("at most {} s", MAX_RUN_STEPS as f64 * self.period),
                seconds,
            ));
        }
        Ok(steps as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::FrictionParams;
    use crate::plant::PlantOptions;
    use crate::preset as p;

    fn paper() -> Simulation {
        Simulation::paper(p::SUBSTEPS as i64).unwrap()
    }

    #[test]
    fn paper_preset_tracks_within_counts() {
        let mut sim = paper();
        let rec = sim.run(8000).unwrap();
        let r = 2.0 * std::f64::consts::PI / p::PULSES_PER_REV as f64;
        let rms = (rec.error.iter().map(|e| e * e).sum::<f64>() / rec.len() as f64).sqrt() / r;
        let max = rec.error.iter().fold(0.0f64, |m, e| m.max(e.abs())) / r;
        eprintln!("paper preset: rms {rms:.2} counts, max {max:.2} counts");
        // A reference implementation of the preset gives ~10 RMS, ~50 max.
        assert!(rms < 15.0 && max < 80.0, "rms {rms} max {max} counts");
    }

    #[test]
    fn step_equals_run() {
        let mut a = paper();
        let mut b = paper();
        let bulk = b.run(500).unwrap();
        let mut one = Records::default();
        for _ in 0..500 {
            one.push(&a.step().unwrap());
        }
        assert_eq!(bulk, one);
    }

    #[test]
    fn mismatched_period_is_refused() {
        let enc = Encoder::ideal(1000).unwrap();
        let est = Euler::new(enc.resolution(), 2e-3).unwrap();
        let plant = Plant::new(1.0, FrictionParams::paper(), PlantOptions::default()).unwrap();
        let e = Simulation::new(
            enc,
            AnyEstimator::Euler(est),
            AnyController::Pd(PdController::new(1.0, 200.0, None).unwrap()),
            plant,
            AnyReference::Ramp(RampReference::new(0.1, 0.0).unwrap()),
            1e-3,
        )
        .unwrap_err();
        assert!(e.to_string().contains("estimator.period"), "{e}");
    }
}
