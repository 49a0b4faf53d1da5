//! The core's batch call ([`encoder_ctrl::batch`]): configurations cross
//! as dicts, metrics come back as one numpy array.

use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::args::{n, Int};
use crate::config::to_config;
use crate::{BindResult, Error};
use encoder_ctrl::batch::{self, BatchRow};
use encoder_ctrl::error::CoreError;

/// The configurations of ``configs`` (dicts), the first bad one refused
/// with its index (``ConfigError.run``) and field path.
fn read_configs(configs: &Bound<'_, PyList>) -> BindResult<Vec<encoder_ctrl::config::Config>> {
    configs
        .iter()
        .enumerate()
        .map(|(i, c)| to_config(&c).map_err(|e| at_index(e, i)))
        .collect()
}

/// An error of configuration ``i``: [`CoreError::InRun`].
fn at_index(err: Error, i: usize) -> Error {
    match err {
        Error::Core(e) => Error::Core(e.in_run(i)),
        other => other,
    }
}

fn threads_or_all(threads: Option<Int<n::threads>>) -> BindResult<usize> {
    match threads.map(|t| t.0) {
        None => Ok(batch::available_threads()),
        Some(n) if (1..=batch::MAX_THREADS as i64).contains(&n) => Ok(n as usize),
        Some(n) => Err(CoreError::invalid(
            "run_batch",
            "threads",
            format!("an integer in [1, {}] or None", batch::MAX_THREADS),
            n,
        )
        .into()),
    }
}

/// The metric names of ``run_batch``'s columns, in order.
#[pyfunction]
pub fn batch_metric_names() -> Vec<&'static str> {
    batch::metric_names()
}

/// Check every configuration (dicts) in the core, running none; raises
/// ``ConfigError`` (a ``ConfigTypeError`` for a wrong type) naming the first
/// bad one's index (``run``) and field path.
#[pyfunction]
#[pyo3(signature = (configs, threads=None))]
pub fn validate_configs(
    configs: &Bound<'_, PyList>,
    threads: Option<Int<n::threads>>,
) -> BindResult<()> {
    let threads = threads_or_all(threads)?;
    let py = configs.py();
    let configs = read_configs(configs)?;
    Ok(py.detach(|| batch::validate(&configs, threads))?)
}

/// Check every configuration (dicts) as ``validate_configs`` does, then
/// run each for its ``duration`` on ``threads`` threads (default: every
/// core) with the GIL released, keeping no step record; nothing runs when
/// one is invalid. Returns ``{"names": [...], "metrics": float64 array (runs x
/// metrics, NaN where a run gave none), "steps": int64 array, "errors":
/// [str | None]}`` in input order; a run that fails fails its row only. ``progress(done)`` (optional) is called every few milliseconds on
/// this thread; Ctrl-C or an exception it raises stops every run promptly.
#[pyfunction]
#[pyo3(signature = (configs, threads=None, progress=None))]
pub fn run_batch<'py>(
    configs: &Bound<'py, PyList>,
    threads: Option<Int<n::threads>>,
    progress: Option<Bound<'py, PyAny>>,
) -> BindResult<Bound<'py, PyDict>> {
    let py = configs.py();
    let threads = threads_or_all(threads)?;
    let configs = read_configs(configs)?;
    let progress = progress.map(Bound::unbind);
    let mut raised: Option<PyErr> = None;
    let rows = py.detach(|| {
        batch::run_batch(&configs, threads, &mut |done| {
            Python::attach(|py| {
                let checked = py.check_signals().and_then(|()| match &progress {
                    Some(f) => f.call1(py, (done,)).map(|_| ()),
                    None => Ok(()),
                });
                match checked {
                    Ok(()) => true,
                    Err(e) => {
                        raised = Some(e);
                        false
                    }
                }
            })
        })
    });
    let rows = match (rows, raised) {
        (Ok(rows), None) => rows,
        (_, Some(e)) => return Err(Error::Py(e)),
        (Err(e), None) => return Err(e.into()),
    };
    to_dict(py, rows)
}

fn to_dict(py: Python<'_>, rows: Vec<BatchRow>) -> BindResult<Bound<'_, PyDict>> {
    let names = batch::metric_names();
    let mut metrics = Vec::with_capacity(rows.len() * names.len());
    let mut steps = Vec::with_capacity(rows.len());
    let mut errors: Vec<Option<String>> = Vec::with_capacity(rows.len());
    for row in &rows {
        match &row.metrics {
            Some(m) => metrics.extend_from_slice(m),
            None => metrics.extend(std::iter::repeat_n(f64::NAN, names.len())),
        }
        steps.push(row.steps as i64);
        errors.push(row.error.as_ref().map(|e| e.to_string()));
    }
    let metrics: Bound<'_, PyArray1<f64>> = metrics.into_pyarray(py);
    let d = PyDict::new(py);
    d.set_item("names", PyList::new(py, &names)?)?;
    d.set_item("metrics", metrics.reshape([rows.len(), names.len()])?)?;
    d.set_item("steps", steps.into_pyarray(py))?;
    d.set_item("errors", errors)?;
    Ok(d)
}
