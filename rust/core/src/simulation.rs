//! The whole 1 kHz loop: encoder -> estimator -> controller -> plant, with
//! the timing of SPEC section 6.
//!
//! Control step `k` at `t_k = k T`: read `c(k)` from the plant position,
//! `theta = c(k) R`, estimate `v`, evaluate the law with `q = theta`,
//! `qd = v` against the reference at `t_k`, then hold `tau` over
//! `[t_k, t_k + T)` while the plant integrates.

pub use crate::config::{AnyController, AnyEstimator, AnyReference};
use crate::config::{Config, IntegratorConfig, Rk4Config};
use crate::controllers::Controller;
use crate::encoder::Encoder;
use crate::error::{
    require_int_in, require_nonnegative, require_positive_finite, CoreError, CoreResult,
};
use crate::estimators::VelocityEstimator;
use crate::plant::Plant;
use crate::references::Reference;
use crate::summary::Summary;

/// The step-record columns, written once: each column's doc, name and
/// type. `step_columns!(callback)` hands the list to `callback!`, which
/// defines what it needs from it: [`StepRecord`], [`Records`] and
/// [`STEP_COLUMNS`] here, the Python `StepRecord` class in the binding.
#[macro_export]
macro_rules! step_columns {
    ($callback:ident) => {
        $callback! {
            /// `t_k = k T` [s].
            t: f64,
            /// True motor-side position at `t_k` [rad].
            position: f64,
            /// True motor-side velocity at `t_k` [rad/s].
            velocity: f64,
            /// Encoder count `c(k)`.
            count: i64,
            /// Estimated velocity `v(k)` [rad/s].
            velocity_estimate: f64,
            /// Estimator window `j` [samples].
            window: i64,
            /// Torque held over `[t_k, t_k + T)` [N m].
            torque: f64,
            /// `q_ref(t_k)` [rad].
            ref_position: f64,
            /// `qd_ref(t_k)` [rad/s].
            ref_velocity: f64,
            /// `theta - q_ref` [rad], the tracking error the controller sees (`theta = c R`).
            error: f64,
            /// Whether the joint was stuck at `t_k`.
            stuck: bool,
            /// Link position at `t_k` [rad] (the position for a rigid joint).
            link_position: f64,
            /// Link velocity at `t_k` [rad/s] (the velocity for a rigid joint).
            link_velocity: f64,
        }
    };
}

/// One column of a run's records.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    F64(Vec<f64>),
    I64(Vec<i64>),
    Bool(Vec<bool>),
}

impl From<Vec<f64>> for Column {
    fn from(v: Vec<f64>) -> Self {
        Column::F64(v)
    }
}
impl From<Vec<i64>> for Column {
    fn from(v: Vec<i64>) -> Self {
        Column::I64(v)
    }
}
impl From<Vec<bool>> for Column {
    fn from(v: Vec<bool>) -> Self {
        Column::Bool(v)
    }
}

/// A column's name, numpy dtype and doc.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ColumnSchema {
    pub name: &'static str,
    pub dtype: &'static str,
    pub doc: &'static str,
}

/// numpy dtype name of a column type, and its value as the 8 bytes of a
/// [`RecordBlock`] slot.
pub trait ColumnType {
    const DTYPE: &'static str;
    fn to_bits(self) -> u64;
}
impl ColumnType for f64 {
    const DTYPE: &'static str = "float64";
    #[inline(always)]
    fn to_bits(self) -> u64 {
        f64::to_bits(self)
    }
}
impl ColumnType for i64 {
    const DTYPE: &'static str = "int64";
    #[inline(always)]
    fn to_bits(self) -> u64 {
        self as u64
    }
}
impl ColumnType for bool {
    const DTYPE: &'static str = "bool";
    #[inline(always)]
    fn to_bits(self) -> u64 {
        u64::from(self)
    }
}

/// The records of a run in one allocation: column `i` of [`STEP_COLUMNS`]
/// is `data[i * steps..(i + 1) * steps]`, each value in the 8 bytes of a
/// slot (`f64` and `i64` as their bit patterns, `bool` as 0 or 1).
///
/// One block instead of a vector per column: repeated runs of the same
/// length then reuse the same memory instead of asking the kernel for fresh
/// zeroed pages each time (13 separate columns of the paper's 8000 steps
/// are each small enough for the allocator to hand back to the kernel when
/// freed, and cost about 160 page faults per run).
#[derive(Debug, Clone, PartialEq)]
pub struct RecordBlock {
    pub steps: usize,
    pub data: Vec<u64>,
}

macro_rules! define_records {
    ($( $(#[doc = $doc:literal])* $name:ident : $ty:ty ),* $(,)?) => {
        /// What one control step saw and did.
        #[derive(Debug, Clone, Copy, Default, PartialEq)]
        pub struct StepRecord {
            $( $(#[doc = $doc])* pub $name: $ty, )*
        }

        /// Columns of a run, one entry per step.
        #[derive(Debug, Clone, Default, PartialEq)]
        pub struct Records {
            $( $(#[doc = $doc])* pub $name: Vec<$ty>, )*
        }

        /// Every column, in record order.
        pub const STEP_COLUMNS: &[ColumnSchema] = &[$(
            ColumnSchema {
                name: stringify!($name),
                dtype: <$ty as ColumnType>::DTYPE,
                doc: concat!($($doc),*),
            }
        ),*];

        impl Records {
            pub fn with_capacity(n: usize) -> Self {
                Records { $( $name: Vec::with_capacity(n), )* }
            }

            #[inline]
            pub fn push(&mut self, r: &StepRecord) {
                $( self.$name.push(r.$name); )*
            }

            fn try_reserve_columns(&mut self, n: usize) -> Result<(), std::collections::TryReserveError> {
                $( self.$name.try_reserve_exact(n)?; )*
                Ok(())
            }

            /// The columns by name, in [`STEP_COLUMNS`] order.
            pub fn into_columns(self) -> Vec<(&'static str, Column)> {
                vec![$( (stringify!($name), Column::from(self.$name)) ),*]
            }
        }

        impl Simulation {
            /// [`Simulation::run`] into one [`RecordBlock`].
            pub fn run_block(&mut self, steps: u64) -> CoreResult<RecordBlock> {
                let n = Self::checked_steps(steps.min(i64::MAX as u64) as i64)? as usize;
                let mut data = vec![0u64; STEP_COLUMNS.len() * n];
                if n > 0 {
                    let mut columns = data.chunks_exact_mut(n);
                    $( let $name = columns.next().expect("one slot per column"); )*
                    for k in 0..n {
                        let r = self.step()?;
                        $( $name[k] = ColumnType::to_bits(r.$name); )*
                    }
                }
                Ok(RecordBlock { steps: n, data })
            }
        }
    };
}

step_columns!(define_records);

impl Records {
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Room for `n` more records, or [`CoreError::OutOfMemory`] (nothing is
    /// half-reserved that matters: the records stay empty and valid).
    pub fn try_reserve(&mut self, n: usize) -> CoreResult<()> {
        let bytes_per_record = std::mem::size_of::<StepRecord>();
        self.try_reserve_columns(n)
            .map_err(|_| CoreError::OutOfMemory {
                context: "Simulation.run",
                bytes: n as u128 * bytes_per_record as u128,
            })
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Steps between two `keep_going` checks of [`Simulation::run_with`]
/// (about 0.4 ms of the paper loop).
pub const CHECK_EVERY: u64 = 1024;

/// Which steps a run records (every step is summarised either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recording {
    /// Every step.
    All,
    /// No step: only the summary (constant memory).
    None,
    /// Steps `0, n, 2n, ...` of the run.
    Every(u64),
}

/// What a run produced: its records and the summary of all its steps.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunOutput {
    pub records: Records,
    pub summary: Summary,
}

/// A run that stopped early: why, and what it completed.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFailure {
    pub output: RunOutput,
    pub error: CoreError,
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
    /// The cosine reference's last libm angle and values
    /// ([`CosineReference::at_from`](crate::references::CosineReference::at_from)).
    reference_origin: Option<(f64, f64, f64)>,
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
            reference_origin: None,
        })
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
        )
    }

    /// The paper's experiment ([`Config::paper`]), with the preset's
    /// integrator.
    pub fn paper() -> CoreResult<Self> {
        Simulation::from_config(&Config::paper())
    }

    /// The paper's experiment with RK4 on `substeps` sub-steps per period
    /// (SPEC section 6).
    pub fn paper_rk4(substeps: i64) -> CoreResult<Self> {
        let mut config = Config::paper();
        config.plant.integrator = IntegratorConfig::Rk4(Rk4Config { substeps });
        Simulation::from_config(&config)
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
        let reference = match &self.reference {
            AnyReference::Cosine(c) => c.at_from(t, &mut self.reference_origin),
            other => other.at(t),
        };
        let torque = self.controller.update(theta, v, &reference);
        let stepped = if torque.is_finite() {
            self.plant.step_in_loop(torque, self.period)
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
        self.run_with(steps, Recording::All, &mut || true)
            .map(|out| out.records)
            .map_err(|failure| failure.error)
    }

    /// `steps` control steps recording as `recording` says, with every
    /// metric summarised over all of them whatever is recorded (constant
    /// memory with [`Recording::None`]). `keep_going` is asked between
    /// chunks of [`CHECK_EVERY`] steps (a Python caller checks for Ctrl-C
    /// there); when it says no, the run stops with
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
        let mut out = RunOutput::default();
        let fail = |out: RunOutput, error: CoreError| Box::new(RunFailure { output: out, error });
        let steps = match Self::checked_steps(steps.min(i64::MAX as u64) as i64) {
            Ok(n) => n,
            Err(e) => return Err(fail(out, e)),
        };
        let every = match recording {
            Recording::All => Some(1),
            Recording::None => None,
            Recording::Every(n) if n >= 1 => Some(n),
            Recording::Every(n) => {
                let e = CoreError::invalid("Simulation.run", "record", "an integer >= 1", n);
                return Err(fail(out, e));
            }
        };
        if let Some(n) = every {
            let kept = steps.div_ceil(n) as usize;
            if let Err(e) = out.records.try_reserve(kept) {
                return Err(fail(out, e));
            }
        }
        let mut done = 0u64;
        // Steps until the next kept record: a countdown, not a division per step.
        let mut until_record = 0u64;
        while done < steps {
            if done > 0 && !keep_going() {
                let e = CoreError::Interrupted {
                    context: "Simulation.run",
                    done,
                };
                return Err(fail(out, e));
            }
            let chunk_end = (done + CHECK_EVERY).min(steps);
            while done < chunk_end {
                let r = match self.step() {
                    Ok(r) => r,
                    Err(e) => return Err(fail(out, e)),
                };
                out.summary.add(&r);
                if let Some(n) = every {
                    if until_record == 0 {
                        out.records.push(&r);
                        until_record = n;
                    }
                    until_record -= 1;
                }
                done += 1;
            }
        }
        Ok(out)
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
                format!("at most {} s", MAX_RUN_STEPS as f64 * self.period),
                seconds,
            ));
        }
        Ok(steps as u64)
    }
}

#[cfg(test)]
#[path = "simulation_tests.rs"]
mod tests;
