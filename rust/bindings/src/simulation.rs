use numpy::{Element, IntoPyArray, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use std::sync::atomic::{AtomicBool, Ordering};

use pyo3::exceptions::{PyTypeError, PyValueError};

use super::config::to_config;
use super::{interruptible, stopped_error};
use crate::args::{n, Int, Real};
use crate::shared::{refuse_pickle, Shared};
use crate::{BindResult, Error};
use encoder_ctrl::chunks::Stopped;
use encoder_ctrl::config::Config;
use encoder_ctrl::error::CoreError;
use encoder_ctrl::records::{RecordBlock, Recording, Records, StepRecord, STEP_COLUMNS};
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

        impl PyStepRecord {
            /// The fields by name, in record order.
            fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                $( d.set_item(stringify!($name), self.$name)?; )*
                Ok(d)
            }

            /// The record of the fields `d` (every field of the record).
            fn of_fields(d: &Bound<'_, PyDict>) -> PyResult<Self> {
                let get = |name: &str| -> PyResult<Bound<'_, PyAny>> {
                    d.get_item(name)?.ok_or_else(|| {
                        PyValueError::new_err(format!("StepRecord: the field {name} is missing"))
                    })
                };
                Ok(PyStepRecord { $( $name: get(stringify!($name))?.extract()?, )* })
            }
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

            /// ``(StepRecord._of_fields, ({name: value},))``: pickle and
            /// ``copy`` rebuild the record from its fields.
            fn __reduce__<'py>(
                &self,
                py: Python<'py>,
            ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
                let rebuild = py.get_type::<PyStepRecord>().getattr("_of_fields")?;
                Ok((rebuild, (self.fields(py)?,)))
            }

            /// The record of ``fields`` (``{name: value}``, every field).
            #[staticmethod]
            fn _of_fields(fields: &Bound<'_, PyDict>) -> PyResult<Self> {
                Self::of_fields(fields)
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

/// What `__reduce__` gives: the callable that rebuilds, and its arguments.
type Reduced<'py, A> = (Bound<'py, PyAny>, A);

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

    /// ``(RunSummary._of_state, (state, resolution))``: pickle and ``copy``
    /// rebuild the summary from its state (a dict of its sums and counts).
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> BindResult<Reduced<'py, (Bound<'py, PyAny>, f64)>> {
        let rebuild = py.get_type::<PyRunSummary>().getattr("_of_state")?;
        let state = pythonize::pythonize(py, &self.inner).map_err(PyErr::from)?;
        Ok((rebuild, (state, self.resolution)))
    }

    /// The summary of ``state`` (what ``__reduce__`` gives) at ``resolution``.
    #[staticmethod]
    fn _of_state(state: &Bound<'_, PyAny>, resolution: f64) -> BindResult<PyRunSummary> {
        let inner: Summary = pythonize::depythonize(state).map_err(|e| {
            Error::Py(PyValueError::new_err(format!(
                "RunSummary: not the state of a summary ({e})"
            )))
        })?;
        Ok(PyRunSummary { inner, resolution })
    }

    /// The summary of the records ``columns`` (``{name: array}``, every
    /// column of ``step_columns()``) at encoder resolution ``resolution``
    /// [rad], the window counted against ``window_cap``.
    #[staticmethod]
    #[pyo3(signature = (columns, resolution, window_cap=None))]
    fn _from_columns(
        columns: &Bound<'_, PyDict>,
        resolution: Real<n::resolution>,
        window_cap: Option<Int<n::window_cap>>,
    ) -> BindResult<PyRunSummary> {
        let records = records_of(columns)?;
        Ok(PyRunSummary {
            inner: Summary::of_records(&records, window_cap.map(|m| m.0))?,
            resolution: resolution.0,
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

/// ``{"columns": {name: array}, "summary": RunSummary, "start": t}`` of a
/// run's output (``start``: the time of its first step).
fn run_dict<'py>(
    py: Python<'py>,
    out: RunOutput<RecordBlock>,
    resolution: f64,
    start: f64,
) -> PyResult<Bound<'py, PyAny>> {
    // One numpy array takes the block over without a copy; each column is
    // a view of its row, read as its dtype, except `bool` columns (stored
    // as 0 or 1 in 8 bytes), copied into arrays of their own (1 byte per
    // step). The block is read-only from the start, so that no view of it
    // can be made writeable again.
    let steps = out.records.steps;
    let bools: Vec<(usize, Vec<bool>)> = STEP_COLUMNS
        .iter()
        .enumerate()
        .filter(|(_, c)| c.dtype == "bool")
        .map(|(i, _)| {
            (
                i,
                out.records.column_bits(i).iter().map(|&b| b != 0).collect(),
            )
        })
        .collect();
    let block = out.records.data.into_pyarray(py);
    block.call_method1("setflags", (false,))?;
    let block = block.reshape([STEP_COLUMNS.len(), steps])?;
    let columns = PyDict::new(py);
    let mut bools = bools.into_iter();
    // The block read as each dtype once (a view each), its rows the columns.
    let mut views: Vec<(&str, Bound<'py, PyAny>)> = Vec::new();
    for (i, column) in STEP_COLUMNS.iter().enumerate() {
        let values = if column.dtype == "bool" {
            let (_, values) = bools.next().expect("one per bool column");
            values.into_pyarray(py).into_any()
        } else {
            let view = match views.iter().find(|(dtype, _)| *dtype == column.dtype) {
                Some((_, view)) => view,
                None => {
                    let view = block.call_method1("view", (column.dtype,))?;
                    views.push((column.dtype, view));
                    &views[views.len() - 1].1
                }
            };
            view.get_item(i)?
        };
        columns.set_item(column.name, values)?;
    }
    let d = PyDict::new(py);
    d.set_item("columns", columns)?;
    let summary = PyRunSummary {
        inner: out.summary,
        resolution,
    };
    d.set_item("summary", Bound::new(py, summary)?)?;
    d.set_item("start", start)?;
    Ok(d.into_any())
}

/// The closed loop: encoder -> estimator -> controller -> plant (the
/// timing of docs/method.rst, "Discrete-time semantics"), built in the core from one
/// configuration dict (the tree of ``SimConfig.to_dict()``; missing keys take the paper
/// preset).
///
/// Safe to share between threads: calls are serialised, a call waiting
/// (GIL released, Ctrl-C still heard) for the ``run()`` or ``step()`` in
/// progress in another thread; ``period``, ``resolution`` and ``cancel()``
/// never wait. ``cancel()``, from any thread, stops the run in progress.
#[pyclass(name = "Simulation", module = "encoder_ctrl._core", subclass, frozen)]
pub struct PySimulation {
    inner: Shared<Simulation>,
    /// Set by ``cancel()``; taken by the run it stops.
    cancel: AtomicBool,
    /// What the loop was built from: a numerical failure names its likely cause.
    config: Config,
    period: f64,
    resolution: f64,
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
            inner: Shared::new("Simulation", sim),
            cancel: AtomicBool::new(false),
            config,
        })
    }

    /// One control step; a numerical failure raises ``DivergenceError``.
    fn step(&self, py: Python<'_>) -> BindResult<PyStepRecord> {
        let record = self.inner.lock(py)?.step();
        Ok(record.map_err(|e| self.config.diverged(e))?.into())
    }

    /// Stop the ``run()`` in progress (in any thread) within about a
    /// millisecond: it raises :class:`Cancelled` with the steps done as
    /// ``partial``. With no run in progress, the next ``run()`` stops before
    /// its first step. Never waits.
    fn cancel(&self) {
        self.cancel.store(true, Ordering::SeqCst);
    }

    /// ``steps`` control steps in Rust with the GIL released, recording
    /// every step (``every = 1``), every ``every``-th, or none (``0``);
    /// every metric is summarised over all steps either way. Returns
    /// ``{"columns": {name: array}, "summary": RunSummary}``. Ctrl-C stops
    /// it within about a millisecond, as does ``cancel()`` (``Cancelled``);
    /// on any stop the exception's ``partial`` is that dict for the steps
    /// done, and ``step_index`` counts them.
    fn _run<'py>(
        &self,
        py: Python<'py>,
        steps: Int<n::steps>,
        every: Int<n::every>,
    ) -> BindResult<Bound<'py, PyAny>> {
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
        let mut sim = self.inner.lock(py)?;
        let sim = &mut *sim;
        let start = sim.time();
        let cancel = &self.cancel;
        if cancel.swap(false, Ordering::SeqCst) {
            // Cancelled before it began: no step runs.
            let empty = RunOutput {
                records: Default::default(),
                summary: sim
                    .run_with_block(0, recording, &mut || true)
                    .map_or_else(|failure| failure.output.summary, |out| out.summary),
            };
            let stopped = Stopped {
                done: 0,
                error: CoreError::Interrupted {
                    context: "Simulation.run",
                    done: 0,
                },
            };
            let raised = Some(crate::errors::cancelled(py, 0)?);
            return Err(stopped_error(py, stopped, raised, move |_| {
                run_dict(py, empty, self.resolution, start)
            }));
        }
        let mut cancelled = false;
        let (result, raised) = interruptible(py, |keep_going| {
            sim.run_with_block(steps, recording, &mut || {
                if cancel.swap(false, Ordering::SeqCst) {
                    cancelled = true;
                    return false;
                }
                keep_going()
            })
        });
        let resolution = self.resolution;
        match result {
            Ok(out) => Ok(run_dict(py, out, resolution, start)?),
            Err(failure) => {
                let failure = *failure;
                let raised = match raised {
                    Some(e) => Some(e),
                    None if cancelled => {
                        Some(crate::errors::cancelled(py, failure.output.summary.steps)?)
                    }
                    None => None,
                };
                let stopped = Stopped {
                    done: failure.output.summary.steps as usize,
                    error: self.config.diverged(failure.error),
                };
                let output = failure.output;
                Err(stopped_error(py, stopped, raised, move |_| {
                    run_dict(py, output, resolution, start)
                }))
            }
        }
    }

    /// The most steps one ``run()`` takes (``10**9``).
    #[classattr]
    const MAX_STEPS: u64 = encoder_ctrl::simulation::MAX_RUN_STEPS;

    /// ``steps`` checked by the core: an integer in ``[0, 10**9]``.
    #[staticmethod]
    fn _steps(steps: Int<n::steps>) -> BindResult<u64> {
        Ok(Simulation::checked_steps(steps.0)?)
    }

    /// Steps for ``seconds`` of simulated time: ``round(seconds / period)``.
    fn _steps_for(&self, py: Python<'_>, seconds: Real<n::seconds>) -> BindResult<u64> {
        Ok(self.inner.lock(py)?.steps_for(seconds.0)?)
    }

    /// Make this simulation's state a copy of ``other``'s (a simulation of
    /// the same configuration): it goes on exactly as ``other`` would.
    fn _copy_state(&self, py: Python<'_>, other: &Bound<'_, PySimulation>) -> BindResult<()> {
        let state = other.get().inner.cloned(py)?;
        *self.inner.lock(py)? = state;
        Ok(())
    }

    /// Refused: the state is not serialised (``TypeError`` naming the class).
    fn __reduce_ex__(&self, _protocol: &Bound<'_, PyAny>) -> BindResult<()> {
        Err(refuse_pickle("Simulation", "Simulation(sim.config)"))
    }

    /// Time of the next step [s].
    #[getter]
    fn time(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.time())
    }

    /// Index of the next step.
    #[getter]
    fn step_index(&self, py: Python<'_>) -> BindResult<u64> {
        Ok(self.inner.lock(py)?.step_index())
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
