//! The whole 1 kHz loop: encoder -> estimator -> controller -> plant, with
//! the timing of docs/method.rst, "Discrete-time semantics".
//!
//! Control step `k` at `t_k = k T`: read `c(k)` from the plant position,
//! `theta = c(k) R`, estimate `v`, evaluate the law with `q = theta`,
//! `qd = v` against the reference at `t_k`, then hold `tau` over
//! `[t_k, t_k + T)` while the plant integrates.
//!
//! The drive model: with a delay of `d` samples ([`Simulation::with_delay`],
//! `Config::delay_steps`) the torque computed at step `k` is held over
//! `[t_{k+d}, t_{k+d} + T)` instead, and zero torque is held over the first
//! `d` periods; the plant's own torque loop
//! (`PlantConfig::torque_bandwidth_hz`) then shapes what acts on the joint.

use std::collections::VecDeque;

use crate::chunks::{midway_stop_heard, with_probe, Pacer};
pub use crate::config::{AnyController, AnyEstimator, AnyReference};
use crate::config::{Config, IntegratorConfig, Rk4Config, MAX_DELAY_STEPS};
use crate::controllers::Controller;
use crate::encoder::Encoder;
use crate::error::{
    require_int_in, require_nonnegative, require_positive_finite, CoreError, CoreResult, Real,
};
use crate::estimators::{Sample, VelocityEstimator};
use crate::plant::Plant;
pub use crate::records::{
    BlockKeeper, Column, ColumnSchema, ColumnType, Keep, RecordBlock, Recorder, Recording, Records,
    StepRecord, STEP_COLUMNS,
};
use crate::references::{CosineReference, RefSample, Reference};
use crate::summary::Summary;

/// Most steps between two `keep_going` checks of [`Simulation::run_with`]
/// (about 0.4 ms of the paper loop); slow steps (many RK4 sub-steps) are
/// checked more often, down to every step ([`crate::chunks::Pacer`]).
pub const CHECK_EVERY: u64 = 1024;

/// What a run produced: its records (the columns of [`Records`], or one
/// [`RecordBlock`]) and the summary of all its steps.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunOutput<R = Records> {
    pub records: R,
    pub summary: Summary,
}

/// A run that stopped early: why, and what it completed.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFailure<R = Records> {
    pub output: RunOutput<R>,
    pub error: CoreError,
}

/// Largest number of steps one `run` accepts (10^9: 11.6 days at 1 kHz and
/// about 90 GB of records; the memory runs out first on most machines).
pub const MAX_RUN_STEPS: u64 = 1_000_000_000;

/// A cosine reference's sample at step `step` of period `period` and the
/// origin it left (`after`): what [`Simulation::sense_sharing`] hands
/// from one loop of a pack to the next. A loop's origin before a step is a
/// function of its reference, period and step index alone (it starts at
/// none and only `at_from` moves it, once a step), so the same reference
/// at the same step of the same period has come from the same origin.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SharedReference {
    reference: CosineReference,
    step: u64,
    period: f64,
    sample: RefSample,
    after: Option<(f64, f64, f64)>,
}

/// The parts of a [`Simulation`] a step changes (to undo a step stopped
/// midway).
struct MutableState {
    estimator: AnyEstimator,
    controller: AnyController,
    plant: Plant,
    step: u64,
    failed: Option<String>,
    reference_origin: Option<(f64, f64, f64)>,
    pending: VecDeque<f64>,
}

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
    /// The cosine reference's last libm angle and values
    /// ([`CosineReference::at_from`](crate::references::CosineReference::at_from)).
    reference_origin: Option<(f64, f64, f64)>,
    /// Drive delay `d` \[samples\].
    delay_steps: usize,
    /// The torques computed but not yet applied (at most `d`, oldest first).
    pending: VecDeque<f64>,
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
        // Every step holds the torque over the period: checked once here.
        plant.check_period(CTX, period).map_err(|e| match e {
            CoreError::InvalidParameter { expected, got, .. } => {
                CoreError::invalid(CTX, "period", expected, got)
            }
            other => other,
        })?;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
        if !close(estimator.resolution(), encoder.resolution()) {
            return Err(CoreError::invalid(
                CTX,
                "estimator.resolution",
                format!("the encoder's resolution {:e} rad", encoder.resolution()),
                Real(estimator.resolution()),
            ));
        }
        if !close(estimator.period(), period) {
            return Err(CoreError::invalid(
                CTX,
                "estimator.period",
                format!("the loop period {period} s"),
                Real(estimator.period()),
            ));
        }
        if let AnyController::Decomposition(c) = &controller {
            if !close(c.period(), period) {
                return Err(CoreError::invalid(
                    CTX,
                    "controller.period",
                    format!("the loop period {period} s"),
                    Real(c.period()),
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
            reference_origin: None,
            delay_steps: 0,
            pending: VecDeque::new(),
        })
    }

    /// The same loop with a drive delay of `steps` samples, in
    /// `[0, MAX_DELAY_STEPS]`: the torque computed at step `k` is applied
    /// from step `k + steps` on, zero torque before the first one arrives.
    /// Only before the first step.
    pub fn with_delay(mut self, steps: i64) -> CoreResult<Self> {
        let d = require_int_in("Simulation", "delay_steps", steps, 0, MAX_DELAY_STEPS)?;
        if self.step != 0 {
            return Err(CoreError::invalid(
                "Simulation",
                "delay_steps",
                "set before the first step",
                format!("a loop at step {}", self.step),
            ));
        }
        self.delay_steps = d;
        self.pending = VecDeque::with_capacity(d);
        Ok(self)
    }

    /// Drive delay \[samples\].
    pub fn delay_steps(&self) -> usize {
        self.delay_steps
    }

    /// Build the whole loop from a configuration: encoder, estimator,
    /// plant, controller and reference, each from its section. The first
    /// invalid value is refused with its field path.
    pub fn from_config(config: &Config) -> CoreResult<Self> {
        let p = config.build()?;
        Simulation::new(
            p.encoder,
            p.estimator,
            p.controller,
            p.plant,
            p.reference,
            p.period,
        )?
        .with_delay(p.delay_steps as i64)
    }

    /// The paper's experiment ([`Config::paper`]), with the preset's
    /// integrator.
    pub fn paper() -> CoreResult<Self> {
        Simulation::from_config(&Config::paper())
    }

    /// The paper's experiment with RK4 on `substeps` sub-steps per period
    /// (docs/method.rst, "Discrete-time semantics").
    pub fn paper_rk4(substeps: i64) -> CoreResult<Self> {
        let mut config = Config::paper();
        config.plant.integrator = IntegratorConfig::Rk4(Rk4Config { substeps });
        Simulation::from_config(&config)
    }

    /// Index of the next step.
    pub fn step_index(&self) -> u64 {
        self.step
    }

    /// Time of the next step `k T` \[s\].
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
    pub fn step(&mut self) -> CoreResult<StepRecord> {
        self.advance()
    }

    /// [`Simulation::step`], inlined into the run loops: the record stays in
    /// registers and the failure paths are out of line.
    #[inline(always)]
    fn advance(&mut self) -> CoreResult<StepRecord> {
        let begun = self.begin_step()?;
        let stepped = if begun.torque.is_finite() {
            self.plant.step_in_loop(begun.torque, self.period)
        } else {
            Err(non_finite_torque(begun.torque))
        };
        self.end_step(begun, stepped)
    }

    /// A step up to the plant: the sample, the estimate, the reference and
    /// the torque the plant receives this period (the record of the step
    /// but for the plant's part, which [`Simulation::end_step`] takes).
    #[inline(always)]
    pub(crate) fn begin_step(&mut self) -> CoreResult<StepRecord> {
        let mut record = StepRecord::default();
        let (theta, reference) = self.sense_into(None, &mut record)?;
        record.torque = self.act(theta, &record, &reference);
        Ok(record)
    }

    /// The reference sample at `t`, from `shared` when it holds this
    /// loop's ([`Simulation::sense_sharing`]).
    #[inline(always)]
    fn reference_at(&mut self, t: f64, shared: Option<&mut Option<SharedReference>>) -> RefSample {
        let origin = &mut self.reference_origin;
        match (&self.reference, shared) {
            (AnyReference::Cosine(c), None) => c.at_from(t, origin),
            (AnyReference::Cosine(c), Some(shared)) => {
                let (step, period) = (self.step, self.period);
                if let Some(s) = shared.as_ref() {
                    if s.reference.same_bits(c) && s.step == step && s.period == period {
                        *origin = s.after;
                        return s.sample;
                    }
                }
                let sample = c.at_from(t, origin);
                *shared = Some(SharedReference {
                    reference: *c,
                    step,
                    period,
                    sample,
                    after: *origin,
                });
                sample
            }
            (other, _) => other.at(t),
        }
    }

    /// The torque the plant receives this period ([`Simulation::applied`])
    /// from this loop's law, for the step `sensed` up to it with the
    /// measured position `theta` and the `reference` sample.
    #[inline(always)]
    pub(crate) fn act(&mut self, theta: f64, sensed: &StepRecord, reference: &RefSample) -> f64 {
        let computed = self
            .controller
            .update(theta, sensed.velocity_estimate, reference);
        self.applied(computed)
    }

    /// [`Simulation::begin_step`] up to the law, for one loop of a pack
    /// stepped together: the record of the step but for its torque (0) into
    /// `record`, and the measured position `theta` \[rad\] the law reads
    /// and the reference sample; the torque the law computes goes through
    /// [`Simulation::applied`] (or [`Simulation::act`] computes it).
    ///
    /// A cosine reference the same to the bit as the one `shared` holds, at
    /// the same step of the same period, gives the same sample and moves
    /// the origin to the same place ([`SharedReference`]), so the first
    /// loop of the pack that evaluates it leaves its result in `shared` for
    /// the others (loops of one sweep mostly share their reference, period
    /// and step).
    #[inline(always)]
    pub(crate) fn sense_sharing(
        &mut self,
        shared: &mut Option<SharedReference>,
        record: &mut StepRecord,
    ) -> CoreResult<(f64, RefSample)> {
        self.sense_into(Some(shared), record)
    }

    /// The sample, the estimate and the reference of the present step, the
    /// record written into `record` (left as it was on an error).
    #[inline(always)]
    fn sense_into(
        &mut self,
        shared: Option<&mut Option<SharedReference>>,
        record: &mut StepRecord,
    ) -> CoreResult<(f64, RefSample)> {
        if let Some(message) = &self.failed {
            return Err(failed_again(message));
        }
        let t = self.step as f64 * self.period;
        let (position, velocity) = (self.plant.position(), self.plant.velocity());
        let count = match self.encoder.count_in_range(position) {
            Some(count) => count,
            None => return Err(left_the_encoder(t, position)),
        };
        let stuck = self.plant.stuck();
        let (link_position, link_velocity) =
            (self.plant.link_position(), self.plant.link_velocity());
        let theta = count as f64 * self.encoder.resolution();
        // The encoder reads the position at the sample instants only: the
        // time of an edge inside the period would need the plant's path
        // over it, so the sample carries the count alone.
        let sample = Sample {
            count,
            edge_time: None,
        };
        let v = self.estimator.update_sample(&sample);
        let reference = self.reference_at(t, shared);
        *record = StepRecord {
            t,
            position,
            velocity,
            count,
            velocity_estimate: v,
            window: self.estimator.window() as i64,
            torque: 0.0,
            ref_position: reference.position,
            ref_velocity: reference.velocity,
            error: theta - reference.position,
            stuck,
            link_position,
            link_velocity,
        };
        Ok((theta, reference))
    }

    /// What the plant receives this period when the law computed
    /// `computed`: the torque computed `delay_steps` samples ago (zero until
    /// the first one arrives). A non-finite torque fails the step where it
    /// is computed.
    #[inline(always)]
    pub(crate) fn applied(&mut self, computed: f64) -> f64 {
        if self.delay_steps == 0 || !computed.is_finite() {
            computed
        } else {
            self.delayed(computed)
        }
    }

    /// End the step `begun` by [`Simulation::begin_step`] once the plant
    /// stepped (`stepped`: its result under `begun.torque`, or the
    /// refusal of a non-finite torque).
    #[inline(always)]
    pub(crate) fn end_step(
        &mut self,
        begun: StepRecord,
        stepped: CoreResult<()>,
    ) -> CoreResult<StepRecord> {
        self.end_step_in_place(&begun, stepped)?;
        Ok(begun)
    }

    /// [`Simulation::end_step`], the record left where it is.
    #[inline(always)]
    pub(crate) fn end_step_in_place(
        &mut self,
        begun: &StepRecord,
        stepped: CoreResult<()>,
    ) -> CoreResult<()> {
        if let Err(e) = stepped {
            return Err(self.fail(begun.t, e));
        }
        self.step += 1;
        Ok(())
    }

    /// The plant, to step it between [`Simulation::begin_step`] and
    /// [`Simulation::end_step`].
    pub(crate) fn plant_mut(&mut self) -> &mut Plant {
        &mut self.plant
    }

    /// The torque the drive applies now, `computed` going into its queue.
    #[inline(never)]
    fn delayed(&mut self, computed: f64) -> f64 {
        self.pending.push_back(computed);
        if self.pending.len() > self.delay_steps {
            self.pending.pop_front().unwrap_or(0.0)
        } else {
            0.0
        }
    }

    /// End the loop at `t` with the plant's error `e`.
    #[cold]
    #[inline(never)]
    fn fail(&mut self, t: f64, e: CoreError) -> CoreError {
        let message = format!(
            "at t = {} s: {e}; the simulation cannot go on",
            seconds_shown(t)
        );
        self.failed = Some(message.clone());
        CoreError::Numerical {
            context: "Simulation.step",
            message,
        }
    }

    /// [`Simulation::run`] into one [`RecordBlock`].
    pub fn run_block(&mut self, steps: u64) -> CoreResult<RecordBlock> {
        let n = Self::checked_steps(steps.min(i64::MAX as u64) as i64)? as usize;
        RecordBlock::fill(n, || self.advance())
    }

    /// An empty summary of this loop's steps: it counts the steps with the
    /// backward difference's window at its cap `m` (`max_steps`).
    pub fn empty_summary(&self) -> Summary {
        Summary::with_window_cap(self.window_cap())
    }

    /// The backward difference's window cap `m` \[samples\] (`max_steps`);
    /// `None` for the other estimators.
    pub fn window_cap(&self) -> Option<i64> {
        match &self.estimator {
            AnyEstimator::Backward(b) => Some(b.max_steps() as i64),
            _ => None,
        }
    }

    /// `steps` control steps, continuing from the present state; returns
    /// their records. Stops at the first failing step with its error (the
    /// steps before it stay done).
    pub fn run(&mut self, steps: u64) -> CoreResult<Records> {
        self.run_with(steps, Recording::All, &mut || true)
            .map(|out| out.records)
            .map_err(|failure| failure.error)
    }

    /// `steps` control steps recording as `recording` says, with every
    /// metric summarised over all of them whatever is recorded (constant
    /// memory with [`Recording::None`]). `keep_going` is asked between
    /// chunks of at most [`CHECK_EVERY`] steps, about a millisecond each (a
    /// Python caller checks for Ctrl-C there); when it says no, the run stops with
    /// [`CoreError::Interrupted`].
    ///
    /// On any failure (a refused request, no memory for the records, a
    /// numerical failure, an interruption) the error comes with what was
    /// completed: the records and summary of the steps done, and the
    /// simulation stands after the last of them (`step_index` counts them).
    pub fn run_with(
        &mut self,
        steps: u64,
        recording: Recording,
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<RunOutput, Box<RunFailure>> {
        self.run_keeping::<Records>(steps, recording, keep_going)
    }

    /// [`Simulation::run_with`], the records kept straight into one
    /// [`RecordBlock`] (one allocation for every column: what Python's
    /// `Simulation.run` hands to numpy).
    pub fn run_with_block(
        &mut self,
        steps: u64,
        recording: Recording,
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<RunOutput<RecordBlock>, Box<RunFailure<RecordBlock>>> {
        self.run_keeping::<BlockKeeper>(steps, recording, keep_going)
    }

    /// [`Simulation::run_with`], the records kept by `K`.
    fn run_keeping<K: Keep>(
        &mut self,
        steps: u64,
        recording: Recording,
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<RunOutput<K::Kept>, Box<RunFailure<K::Kept>>> {
        let mut summary = self.empty_summary();
        let fail = |records: K::Kept, summary: Summary, error: CoreError| {
            Box::new(RunFailure {
                output: RunOutput { records, summary },
                error,
            })
        };
        let steps = match Self::checked_steps(steps.min(i64::MAX as u64) as i64) {
            Ok(n) => n,
            Err(e) => return Err(fail(K::Kept::default(), summary, e)),
        };
        let mut recorder = match Recorder::<K>::new(recording, steps) {
            Ok(recorder) => recorder,
            Err(e) => return Err(fail(K::Kept::default(), summary, e)),
        };
        let fail_kept =
            |recorder: Recorder<K>, summary, e| fail(recorder.into_records(), summary, e);
        let mut done = 0u64;
        let mut pacer = Pacer::new(CHECK_EVERY);
        let midway = self.plant.stops_midway();
        while done < steps {
            if done > 0 && !keep_going() {
                let e = CoreError::Interrupted {
                    context: "Simulation.run",
                    done,
                };
                return Err(fail_kept(recorder, summary, e));
            }
            let chunk_end = (done + pacer.size()).min(steps);
            // A long step asks `keep_going` midway too; one stopped there
            // is undone.
            let chunk = with_probe(keep_going, || {
                while done < chunk_end {
                    let before = midway.then(|| self.mutable_state());
                    let r = match self.advance() {
                        Ok(r) => r,
                        Err(e) => {
                            return Err(match before {
                                Some(state) if midway_stop_heard() => {
                                    self.restore(state);
                                    CoreError::Interrupted {
                                        context: "Simulation.run",
                                        done,
                                    }
                                }
                                _ => e,
                            })
                        }
                    };
                    summary.add(&r);
                    recorder.offer(&r);
                    done += 1;
                }
                Ok(())
            });
            if let Err(e) = chunk {
                return Err(fail_kept(recorder, summary, e));
            }
            pacer.chunk_done();
        }
        Ok(RunOutput {
            records: recorder.into_records(),
            summary,
        })
    }

    /// What a step changes: everything but the parts that never change.
    fn mutable_state(&self) -> MutableState {
        MutableState {
            estimator: self.estimator.clone(),
            controller: self.controller.clone(),
            plant: self.plant.clone(),
            step: self.step,
            failed: self.failed.clone(),
            reference_origin: self.reference_origin,
            pending: self.pending.clone(),
        }
    }

    /// Back to a state taken by [`Simulation::mutable_state`].
    fn restore(&mut self, s: MutableState) {
        self.estimator = s.estimator;
        self.controller = s.controller;
        self.plant = s.plant;
        self.step = s.step;
        self.failed = s.failed;
        self.reference_origin = s.reference_origin;
        self.pending = s.pending;
    }

    /// A step count as the user gave it, checked: in `[0, MAX_RUN_STEPS]`.
    pub fn checked_steps(steps: i64) -> CoreResult<u64> {
        require_int_in("Simulation.run", "steps", steps, 0, MAX_RUN_STEPS as i64).map(|n| n as u64)
    }

    /// Steps needed for `seconds` of simulated time: `round(seconds / T)`.
    pub fn steps_for(&self, seconds: f64) -> CoreResult<u64> {
        require_nonnegative("Simulation.run", "seconds", seconds)?;
        let steps = (seconds / self.period).round();
        if steps > MAX_RUN_STEPS as f64 {
            return Err(CoreError::invalid(
                "Simulation.run",
                "seconds",
                format!(
                    "at most {} s ({MAX_RUN_STEPS} steps)",
                    Real(MAX_RUN_STEPS as f64 * self.period)
                ),
                Real(seconds),
            ));
        }
        Ok(steps as u64)
    }
}

#[cold]
#[inline(never)]
fn failed_again(message: &str) -> CoreError {
    CoreError::Numerical {
        context: "Simulation.step",
        message: message.to_owned(),
    }
}

/// A sample instant `k T` \[s\] as a message shows it: to the nanosecond, without
/// the rounding noise of the product (`0.412`, not `0.41200000000000003`).
fn seconds_shown(t: f64) -> String {
    let s = format!("{t:.9}");
    let s = s.trim_end_matches('0');
    s.strip_suffix('.').unwrap_or(s).to_owned()
}

#[cold]
#[inline(never)]
fn left_the_encoder(t: f64, position: f64) -> CoreError {
    CoreError::Numerical {
        context: "Simulation.step",
        message: format!(
            "the joint left the encoder's range at t = {} s (position {position} rad)",
            seconds_shown(t)
        ),
    }
}

#[cold]
#[inline(never)]
pub(crate) fn non_finite_torque(torque: f64) -> CoreError {
    CoreError::Numerical {
        context: "Simulation.step",
        message: format!("the controller gave a non-finite torque {torque}"),
    }
}

#[cfg(test)]
#[path = "simulation_tests.rs"]
mod tests;
