//! Python binding (`encoder_ctrl._core`), the crate maturin builds.
//!
//! This crate converts types and errors and holds no logic: every rule
//! lives in the core. Bulk work runs with the GIL released (`py.detach`),
//! in the core's chunks, with a check for Ctrl-C between chunks
//! (`interruptible`); arrays go to numpy without copies (`into_pyarray`
//! moves the `Vec`) or are allocated by numpy and filled in place
//! (`empty`, a `MemoryError` when they do not fit). A call that stops
//! early raises with what it completed as the exception's `partial`.

use numpy::{Element, PyArray1, PyArrayDescrMethods, PyReadonlyArray1};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;

use encoder_ctrl::chunks::Stopped;
use encoder_ctrl::error::CoreError;

mod args;
mod batch;
mod config;
mod controllers;
mod encoder;
mod errors;
mod estimators;
mod logs;
mod lugre;
mod plant;
mod references;
mod shared;
mod simulation;

/// The binding's error: a core error or a Python one. `CoreError` becomes
/// `ConfigError`, `ParameterError` or `ValueError` (invalid input),
/// `DivergenceError` or `RuntimeError` (a failed computation), with its parts
/// as attributes; `errors::to_pyerr` is the one place that mapping is written.
pub enum Error {
    Core(CoreError),
    Py(PyErr),
}

impl From<CoreError> for Error {
    fn from(err: CoreError) -> Self {
        Error::Core(err)
    }
}

impl From<PyErr> for Error {
    fn from(err: PyErr) -> Self {
        Error::Py(err)
    }
}

/// numpy's borrow and slice errors become Python errors.
macro_rules! py_error_from {
    ($($t:ty),*) => {$(
        impl From<$t> for Error {
            fn from(err: $t) -> Self {
                Error::Py(err.into())
            }
        }
    )*};
}
py_error_from!(numpy::BorrowError, numpy::AsSliceError);

impl From<Error> for PyErr {
    fn from(err: Error) -> PyErr {
        match err {
            Error::Py(e) => e,
            Error::Core(e) => Python::attach(|py| errors::to_pyerr(py, e)),
        }
    }
}

/// Result of every binding function.
pub type BindResult<T> = Result<T, Error>;

/// Run `work` with the GIL released, handing it a `keep_going` that takes
/// the GIL back for a moment to run Python's signal handlers (Ctrl-C).
/// Returns what `work` returned and the exception a handler raised, if any.
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&mut dyn FnMut() -> bool) -> T + Send,
) -> (T, Option<PyErr>) {
    let mut raised: Option<PyErr> = None;
    let out = py.detach(|| {
        let mut keep_going = || {
            Python::attach(|py| match py.check_signals() {
                Ok(()) => true,
                Err(e) => {
                    raised = Some(e);
                    false
                }
            })
        };
        work(&mut keep_going)
    });
    (out, raised)
}

/// The exception of a call that stopped early: the signal handler's own
/// (KeyboardInterrupt) if one raised, else the core's error; `partial`,
/// what the call completed, is set on it.
fn stopped_error<'py>(
    py: Python<'py>,
    stopped: Stopped,
    raised: Option<PyErr>,
    partial: impl FnOnce(usize) -> PyResult<Bound<'py, PyAny>>,
) -> Error {
    let err = raised.unwrap_or_else(|| Error::Core(stopped.error).into());
    match partial(stopped.done) {
        Ok(p) => {
            if let Err(e) = err.value(py).setattr("partial", p) {
                return Error::Py(e);
            }
            Error::Py(err)
        }
        Err(e) => Error::Py(e),
    }
}

/// A numpy array of `n` uninitialised elements, allocated by numpy (huge
/// pages for large arrays); `MemoryError` naming the size if it does not fit.
fn empty<'py, T: Element>(
    py: Python<'py>,
    context: &str,
    n: usize,
) -> BindResult<Bound<'py, PyArray1<T>>> {
    let numpy = py.import("numpy")?;
    let array = match numpy
        .getattr("empty")?
        .call1((n, T::get_dtype(py).typeobj()))
    {
        Ok(a) => a,
        Err(e) if e.is_instance_of::<PyMemoryError>(py) => {
            return Err(Error::Py(PyMemoryError::new_err(format!(
                "{context}: cannot allocate {} bytes ({:.3} GB) for the result ({e})",
                n * std::mem::size_of::<T>(),
                (n * std::mem::size_of::<T>()) as f64 / 1e9
            ))))
        }
        Err(e) => return Err(e.into()),
    };
    Ok(array.cast_into::<PyArray1<T>>().map_err(PyErr::from)?)
}

/// The first `n` elements of `array` (a view, no copy).
fn head<'py, T: Element>(array: &Bound<'py, PyArray1<T>>, n: usize) -> PyResult<Bound<'py, PyAny>> {
    let slice = pyo3::types::PySlice::new(array.py(), 0, n as isize, 1);
    array.as_any().get_item(slice)
}

/// Borrow a 1-D numpy array as a slice, copying only if it is not contiguous.
fn with_slice<T, R>(array: &PyReadonlyArray1<'_, T>, f: impl FnOnce(&[T]) -> R) -> R
where
    T: numpy::Element + Clone,
{
    match array.as_slice() {
        Ok(slice) => f(slice),
        Err(_) => {
            let owned: Vec<T> = array.as_array().iter().cloned().collect();
            f(&owned)
        }
    }
}

type Array1<'py, T> = Bound<'py, PyArray1<T>>;

/// Load NumPy's C API (its capsule, version check and the dtypes the
/// binding hands over) once, at import. Loaded lazily instead, a Ctrl-C that
/// lands while the first call loads it makes rust-numpy panic; here an
/// interrupted load is an `ImportError` and the next import tries again.
fn load_numpy_api(py: Python<'_>) -> PyResult<()> {
    let loaded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        PyArray1::<f64>::zeros(py, 0, false);
        PyArray1::<i64>::zeros(py, 0, false);
        PyArray1::<bool>::zeros(py, 0, false);
        PyArray1::<u64>::zeros(py, 0, false);
    }));
    loaded.map_err(|_| {
        pyo3::exceptions::PyImportError::new_err(
            "encoder_ctrl: loading NumPy's C API failed or was interrupted; import again",
        )
    })
}

#[pymodule(name = "_core")]
mod _core {
    use super::errors;
    use pyo3::prelude::*;

    /// The exception classes (``ConfigError``, ``ConfigTypeError``,
    /// ``ParameterError``, ``DivergenceError``, ``Cancelled``).
    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        let py = m.py();
        super::load_numpy_api(py)?;
        m.add("ConfigError", errors::config_error(py)?)?;
        m.add("ConfigTypeError", errors::config_type_error(py)?)?;
        m.add("ParameterError", errors::parameter_error(py)?)?;
        m.add("DivergenceError", errors::divergence_error(py)?)?;
        m.add("Cancelled", errors::cancelled_error(py)?)?;
        Ok(())
    }

    #[pymodule_export]
    use super::batch::{batch_metric_names, run_batch, validate_configs};
    #[pymodule_export]
    use super::config::{
        config_schema, normalize_config, paper_preset, preset_docs, step_columns, validate_config,
        PyCoreConfig,
    };
    #[pymodule_export]
    use super::controllers::{PyDecompositionController, PyNominalController, PyPdController};
    #[pymodule_export]
    use super::encoder::{unwrap_counts, PyEncoder};
    #[pymodule_export]
    use super::estimators::{
        PyBackwardDifference, PyDifferentiator, PyEuler, PyFixedWindow, PyFoaw, PyKalmanFilter,
        PyTrackingLoop,
    };
    #[pymodule_export]
    use super::logs::read_integer_column;
    #[pymodule_export]
    use super::lugre::PyLuGre;
    #[pymodule_export]
    use super::plant::{friction_torque, PyFlexibleMode, PyFrictionParams, PyPlant};
    #[pymodule_export]
    use super::references::{
        PyCosineReference, PyMinJerkReference, PyRampReference, PySampledReference, PySineReference,
    };
    #[pymodule_export]
    use super::simulation::{likely_cause, PyRunSummary, PySimulation, PyStepRecord};
}
