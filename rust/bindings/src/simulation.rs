use numpy::{Element, IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use std::sync::{Mutex, MutexGuard, TryLockError};

use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};

use super::config::to_config;
use super::{interruptible, stopped_error};
use crate::args::Int;
use crate::{BindResult, Error};
use encoder_ctrl::chunks::Stopped;
use encoder_ctrl::config::Config;
use encoder_ctrl::error::CoreError;
use encoder_ctrl::records::{Column, Recording, Records, StepRecord};
use encoder_ctrl::simulation::{RunOutput, Simulation};
use encoder_ctrl::summary::Summary;

/// How a record field prints in `StepRecord.__repr__`.
trait ReprValue {
    fn repr(&self) -> String;
}
impl ReprValue for f64 {
    fn repr(&self) -> String {
        format!("{self:?}")
    }
}
impl ReprValue for i64 {
    fn repr(&self) -> String {
        self.to_string()
    }
}
impl ReprValue for bool {
    fn repr(&self) -> String {
        if *self { "True" } else { "False" }.to_string()
    }
}

/// The Python `StepRecord` from the core's one list of step columns.
macro_rules! py_step_record {
    ($( $(#[doc = $doc:literal])* $name:ident : $ty:ty ),* $(,)?) => {
        /// What one control step saw and did (the timing of docs/method.rst,
        /// "Discrete-time semantics").
        #[pyclass(name = "StepRecord", module = "encoder_ctrl._core", frozen, get_all)]
        pub struct PyStepRecord {
            $( $(#[doc = $doc])* $name: $ty, )*
        }

        impl From<StepRecord> for PyStepRecord {
            fn from(r: StepRecord) -> Self {
                PyStepRecord { $( $name: r.$name, )* }
            }
        }

        #[pymethods]
        impl PyStepRecord {
            fn __repr__(&self) -> String {
                let fields = [$( format!("{}={}", stringify!($name), self.$name.repr()) ),*];
                format!("StepRecord({})", fields.join(", "))
            }
        }
    };
}

encoder_ctrl::step_columns!(py_step_record);

/// Column `name` of `columns` as a vector: a 1-D array of the column's dtype.
fn column<'py, T: Element + Clone>(
    columns: &Bound<'py, PyDict>,
    name: &str,
    dtype: &str,
) -> BindResult<Vec<T>> {
    let Some(item) = columns.get_item(name)? else {
        return Err(Error::Py(PyValueError::new_err(format!(
            "SimResult: the column {name} is missing"
        ))));
    };
    let array = item.extract::<PyReadonlyArray1<'py, T>>().map_err(|_| {
        Error::Py(PyTypeError::new_err(format!(
            "SimResult: the column {name} must be a 1-D numpy array of {dtype}"
        )))
    })?;
    Ok(array.as_array().to_vec())
}

/// The core's records of `{name: array}`, every column of the core's list.
macro_rules! records_of_columns {
    ($( $(#[doc = $doc:literal])* $name:ident : $ty:ty ),* $(,)?) => {
        fn records_of(columns: &Bound<'_, PyDict>) -> BindResult<Records> {
            use encoder_ctrl::records::ColumnType;
            Ok(Records {
                $( $name: column::<$ty>(columns, stringify!($name), <$ty as ColumnType>::DTYPE)?, )*
            })
        }
    };
}

encoder_ctrl::step_columns!(records_of_columns);

/// The summary of a run: every metric over all its steps, whatever was
/// recorded (``SimResult.metrics()`` reads it).
#[pyclass(name = "RunSummary", module = "encoder_ctrl._core", frozen)]
pub struct PyRunSummary {
    inner: Summary,
    resolution: f64,
}

#[pymethods]
impl PyRunSummary {
    /// Steps summarised.
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps
    }

    /// The summary of the records ``columns`` (``{name: array}``, every
    /// column of ``step_columns()``) at encoder resolution ``resolution``
    /// [rad], the window counted against ``window_cap``.
    #[staticmethod]
    #[pyo3(signature = (columns, resolution, window_cap=None))]
    fn _from_columns(
        columns: &Bound<'_, PyDict>,
        resolution: f64,
        window_cap: Option<i64>,
    ) -> BindResult<PyRunSummary> {
        let records = records_of(columns)?;
        Ok(PyRunSummary {
            inner: Summary::of_records(&records, window_cap)?,
            resolution,
        })
    }

    /// The estimator's window cap ``m`` the steps are counted against (the
    /// backward difference's ``max_steps``); ``None`` for other estimators.
    #[getter]
    fn window_cap(&self) -> Option<i64> {
        self.inner.window_cap
    }

    /// Steps with the estimator's window at its cap ``m``.
    #[getter]
    fn window_at_cap(&self) -> u64 {
        self.inner.window_at_cap
    }

    /// The summary of this run followed by ``later``, the next steps of the
    /// same simulation.
    fn then(&self, later: &PyRunSummary) -> PyRunSummary {
        PyRunSummary {
            inner: self.inner.then(&later.inner),
            resolution: self.resolution,
        }
    }

    /// The metrics by name (``SimResult.metrics()``), or ``None`` for no steps.
    fn metrics<'py>(&self, py: Python<'py>) -> BindResult<Option<Bound<'py, PyDict>>> {
        match self.inner.metrics(self.resolution) {
            None => Ok(None),
            Some(items) => {
                let d = PyDict::new(py);
                for (name, value) in items {
                    d.set_item(name, value)?;
                }
                Ok(Some(d))
            }
        }
    }
}

/// ``{"columns": {name: array}, "summary": RunSummary}`` of a run's output.
fn run_dict<'py>(py: Python<'py>, out: RunOutput, resolution: f64) -> PyResult<Bound<'py, PyAny>> {
    let columns = PyDict::new(py);
    for (name, column) in out.records.into_columns() {
        match column {
            Column::F64(v) => columns.set_item(name, v.into_pyarray(py))?,
            Column::I64(v) => columns.set_item(name, v.into_pyarray(py))?,
            Column::Bool(v) => columns.set_item(name, v.into_pyarray(py))?,
        }
    }
    let d = PyDict::new(py);
    d.set_item("columns", columns)?;
    let summary = PyRunSummary {
        inner: out.summary,
        resolution,
    };
    d.set_item("summary", Bound::new(py, summary)?)?;
    Ok(d.into_any())
}

/// The closed loop: encoder -> estimator -> controller -> plant (the
/// timing of docs/method.rst, "Discrete-time semantics"), built in the core from one
/// configuration dict (the tree of ``SimConfig.to_dict()``; missing keys take the paper
/// preset).
///
/// One thread at a time: a call while a ``run()`` or ``step()`` is in
/// progress in another thread raises ``RuntimeError`` (busy); ``period``
/// and ``resolution`` stay readable.
#[pyclass(name = "Simulation", module = "encoder_ctrl._core", subclass, frozen)]
pub struct PySimulation {
    inner: Mutex<Simulation>,
    /// What the loop was built from: a numerical failure names its likely cause.
    config: Config,
    period: f64,
    resolution: f64,
}

impl PySimulation {
    fn lock(&self) -> BindResult<MutexGuard<'_, Simulation>> {
        match self.inner.try_lock() {
            Ok(guard) => Ok(guard),
            Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
            Err(TryLockError::WouldBlock) => Err(Error::Py(PyRuntimeError::new_err(
                "Simulation: busy in another thread (a run() or step() is in progress \
                 there); wait for it to end, or give each thread its own Simulation",
            ))),
        }
    }
}

#[pymethods]
impl PySimulation {
    #[new]
    fn new(config: &Bound<'_, PyAny>) -> BindResult<Self> {
        let config = to_config(config)?;
        let sim = Simulation::from_config(&config)?;
        Ok(PySimulation {
            period: sim.period(),
            resolution: sim.encoder().resolution(),
            inner: Mutex::new(sim),
            config,
        })
    }

    /// One control step; a numerical failure raises ``DivergenceError``.
    fn step(&self) -> BindResult<PyStepRecord> {
        let record = self.lock()?.step();
        Ok(record.map_err(|e| self.config.diverged(e))?.into())
    }

    /// ``steps`` control steps in Rust with the GIL released, recording
    /// every step (``every = 1``), every ``every``-th, or none (``0``);
    /// every metric is summarised over all steps either way. Returns
    /// ``{"columns": {name: array}, "summary": RunSummary}``. Ctrl-C stops
    /// it within about a millisecond; on any stop the exception's
    /// ``partial`` is that dict for the steps done, and ``step_index``
    /// counts them.
    fn _run<'py>(&self, py: Python<'py>, steps: Int, every: Int) -> BindResult<Bound<'py, PyAny>> {
        let steps = Simulation::checked_steps(steps.0)?;
        let every = every.0;
        let recording = match every {
            0 => Recording::None,
            1 => Recording::All,
            n if n > 1 => Recording::Every(n as u64),
            n => {
                return Err(CoreError::invalid(
                    "Simulation.run",
                    "record",
                    "\"all\", \"none\" or an integer >= 1",
                    n,
                )
                .into())
            }
        };
        let mut sim = self.lock()?;
        let sim = &mut *sim;
        let (result, raised) =
            interruptible(py, |keep_going| sim.run_with(steps, recording, keep_going));
        let resolution = self.resolution;
        match result {
            Ok(out) => Ok(run_dict(py, out, resolution)?),
            Err(failure) => {
                let failure = *failure;
                let stopped = Stopped {
                    done: failure.output.summary.steps as usize,
                    error: self.config.diverged(failure.error),
                };
                let output = failure.output;
                Err(stopped_error(py, stopped, raised, move |_| {
                    run_dict(py, output, resolution)
                }))
            }
        }
    }

    /// ``steps`` checked by the core: an integer in ``[0, 10**9]``.
    #[staticmethod]
    fn _steps(steps: Int) -> BindResult<u64> {
        Ok(Simulation::checked_steps(steps.0)?)
    }

    /// Steps for ``seconds`` of simulated time: ``round(seconds / period)``.
    fn _steps_for(&self, seconds: f64) -> BindResult<u64> {
        Ok(self.lock()?.steps_for(seconds)?)
    }

    /// Time of the next step [s].
    #[getter]
    fn time(&self) -> BindResult<f64> {
        Ok(self.lock()?.time())
    }

    /// Index of the next step.
    #[getter]
    fn step_index(&self) -> BindResult<u64> {
        Ok(self.lock()?.step_index())
    }

    /// Control period ``T`` [s].
    #[getter]
    fn period(&self) -> f64 {
        self.period
    }

    /// Encoder resolution ``R`` [rad].
    #[getter]
    fn resolution(&self) -> f64 {
        self.resolution
    }
}

/// The likeliest cause of a divergence of the configuration ``config`` (a
/// dict), as ``(tag, sentence)``: what ``DivergenceError`` says.
#[pyfunction]
pub fn likely_cause(config: &Bound<'_, PyAny>) -> BindResult<(&'static str, String)> {
    Ok(to_config(config)?.likely_cause())
}
