//! The binding's exception classes and the one mapping of a [`CoreError`]
//! onto them; the attributes are the error's own parts, never read back
//! from its message.
//!
//! * `ConfigError(ValueError)`: a configuration's field refused by the core
//!   (`path`, `expected`, `got`, `reason`; `run`, the index of the
//!   configuration in a batch). `ConfigTypeError(ConfigError, TypeError)`
//!   when the value has the wrong type, so `except TypeError` still holds.
//! * `ParameterError(ValueError)`: a parameter of a function or a
//!   constructor (`context`, `parameter`, `expected`, `got`, `reason`).
//! * `DivergenceError(RuntimeError)`: the closed loop went unstable
//!   (`cause`, the tag of the likeliest cause; `partial`, set by the call).

use pyo3::exceptions::{
    PyKeyboardInterrupt, PyMemoryError, PyRuntimeError, PyTypeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyInt, PyString, PyTuple, PyType};

use encoder_ctrl::error::CoreError;

const CONFIG_DOC: &str = "A configuration value refused by the core.

Attributes
----------
path : str or None
    Dotted path of the field (``\"plant.friction.coulomb\"``; ``\".\"`` for
    the root).
expected : str or None
    What is accepted (``\"a finite number >= 0\"``); None for an unknown or
    missing key, an unknown kind or a wrong type (then ``reason`` says it).
got : str or None
    The offending value as text, where ``expected`` is given.
reason : str or None
    What is wrong, without the path (``\"must be a finite number >= 0, got -1\"``).
run : int or None
    In a sweep or batch, the index of the run in the design; else None.
";

const CONFIG_TYPE_DOC: &str = "A configuration value of the wrong type: a \
:class:`ConfigError` that is also a ``TypeError``.";

const PARAMETER_DOC: &str = "A parameter of a function or constructor refused by the core.

Attributes
----------
context : str or None
    The function or class that refused it (``\"BackwardDifference\"``).
parameter : str or None
    The parameter's name (``\"min_pulses\"``).
expected : str or None
    What is accepted.
got : str or None
    The offending value as text.
reason : str or None
    What is wrong, without the context (``\"min_pulses must be ..., got 0\"``).
";

const DIVERGENCE_DOC: &str =
    "The closed loop went numerically unstable (a non-finite or runaway state).

The message names the likely cause among the error pole times the period
``lambda T``, the adaptation gain ``kappa``, the boundary layers ``eps`` and
the period ``T``, with their values. ``partial`` is a :class:`SimResult` of
the steps completed before the failure (``Simulation.run``), and ``cause`` a
short tag of the likeliest cause (``\"error_pole\"``, ``\"adaptation_gain\"``,
``\"boundary_layer\"`` or ``\"period\"``; ``\"unknown\"`` when each of them is
within its usual range).
";

static CONFIG_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static CONFIG_TYPE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static PARAMETER_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static DIVERGENCE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static CANCELLED: PyOnceLock<Py<PyType>> = PyOnceLock::new();

const CANCELLED_DOC: &str = "A run stopped by ``Simulation.cancel()`` (called from any thread).

``partial`` is a :class:`SimResult` of the steps completed before the stop;
the simulation stands after the last of them (``step_index`` counts them),
so a later ``run()`` goes on from there.
";

pub fn cancelled_error(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    let class = CANCELLED.get_or_try_init(py, || {
        let bases = PyTuple::new(py, [py.get_type::<PyRuntimeError>()])?;
        new_class(bases, "Cancelled", CANCELLED_DOC, &["partial"])
    })?;
    Ok(class.bind(py))
}

/// The exception of a run cancelled after `done` steps.
pub fn cancelled(py: Python<'_>, done: u64) -> PyResult<PyErr> {
    raise(
        cancelled_error(py)?,
        format!("Simulation.run: cancelled after {done} steps (Simulation.cancel())"),
        &[],
    )
}

/// A new exception class `name` of `encoder_ctrl._core` with `bases` and
/// the class attributes `attrs`, each `None` until an instance sets it.
fn new_class<'py>(
    bases: Bound<'py, PyTuple>,
    name: &str,
    doc: &str,
    attrs: &[&str],
) -> PyResult<Py<PyType>> {
    let py = bases.py();
    let dict = PyDict::new(py);
    dict.set_item("__module__", "encoder_ctrl._core")?;
    dict.set_item("__doc__", doc)?;
    for attr in attrs {
        dict.set_item(*attr, py.None())?;
    }
    let class = py.get_type::<PyType>().call1((name, bases, dict))?;
    Ok(class.cast_into::<PyType>()?.unbind())
}

const CONFIG_ATTRS: &[&str] = &["path", "expected", "got", "reason", "run"];

pub fn config_error(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    let class = CONFIG_ERROR.get_or_try_init(py, || {
        let bases = PyTuple::new(py, [py.get_type::<PyValueError>()])?;
        new_class(bases, "ConfigError", CONFIG_DOC, CONFIG_ATTRS)
    })?;
    Ok(class.bind(py))
}

pub fn config_type_error(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    let class = CONFIG_TYPE_ERROR.get_or_try_init(py, || {
        let bases = PyTuple::new(
            py,
            [config_error(py)?.clone(), py.get_type::<PyTypeError>()],
        )?;
        new_class(bases, "ConfigTypeError", CONFIG_TYPE_DOC, &[])
    })?;
    Ok(class.bind(py))
}

pub fn parameter_error(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    let class = PARAMETER_ERROR.get_or_try_init(py, || {
        let bases = PyTuple::new(py, [py.get_type::<PyValueError>()])?;
        new_class(
            bases,
            "ParameterError",
            PARAMETER_DOC,
            &["context", "parameter", "expected", "got", "reason"],
        )
    })?;
    Ok(class.bind(py))
}

pub fn divergence_error(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    let class = DIVERGENCE_ERROR.get_or_try_init(py, || {
        let bases = PyTuple::new(py, [py.get_type::<PyRuntimeError>()])?;
        new_class(
            bases,
            "DivergenceError",
            DIVERGENCE_DOC,
            &["partial", "cause"],
        )
    })?;
    Ok(class.bind(py))
}

/// An instance of `class` with `message`, its attributes set.
fn raise<'py>(
    class: &Bound<'py, PyType>,
    message: String,
    attrs: &[(&str, Option<Bound<'py, PyAny>>)],
) -> PyResult<PyErr> {
    let value = class.call1((message,))?;
    for (name, v) in attrs {
        if let Some(v) = v {
            value.setattr(*name, v)?;
        }
    }
    Ok(PyErr::from_value(value))
}

/// The Python exception of `err`: `MemoryError`, `KeyboardInterrupt`,
/// `DivergenceError`, `ConfigError`/`ConfigTypeError` (a field or a run of
/// a batch), `ParameterError`, `ValueError` (a malformed log) or
/// `RuntimeError`.
pub fn to_pyerr(py: Python<'_>, err: CoreError) -> PyErr {
    build(py, err).unwrap_or_else(|e| e)
}

fn build(py: Python<'_>, err: CoreError) -> PyResult<PyErr> {
    let text = |s: &str| Some(PyString::new(py, s).into_any());
    let message = err.to_string();
    let (expected, got) = err.expected_got().unzip();
    match err.innermost() {
        CoreError::OutOfMemory { .. } => return Ok(PyMemoryError::new_err(message)),
        CoreError::Interrupted { .. } => return Ok(PyKeyboardInterrupt::new_err(message)),
        CoreError::Diverged { cause, .. } => {
            return raise(divergence_error(py)?, message, &[("cause", text(cause))])
        }
        _ => {}
    }
    let reason = err.reason();
    if err.path().is_some() || (err.run().is_some() && err.is_invalid_input()) {
        let class = if err.is_wrong_type() {
            config_type_error(py)?
        } else {
            config_error(py)?
        };
        let run = err.run().map(|i| PyInt::new(py, i).into_any());
        return raise(
            class,
            message,
            &[
                ("path", err.path().and_then(text)),
                ("expected", expected.and_then(text)),
                ("got", got.and_then(text)),
                ("reason", text(&reason)),
                ("run", run),
            ],
        );
    }
    if let Some((context, parameter)) = err.parameter() {
        return raise(
            parameter_error(py)?,
            message,
            &[
                ("context", text(context)),
                ("parameter", text(parameter)),
                ("expected", expected.and_then(text)),
                ("got", got.and_then(text)),
                ("reason", text(&reason)),
            ],
        );
    }
    if err.is_wrong_type() {
        return Ok(PyTypeError::new_err(message));
    }
    if err.is_invalid_input() {
        return Ok(PyValueError::new_err(message));
    }
    Ok(PyRuntimeError::new_err(message))
}
