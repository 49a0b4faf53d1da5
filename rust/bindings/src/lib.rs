//! Python binding (`encoder_ctrl._core`), compiled only with the `python`
//! feature that maturin enables.
//!
//! This module converts types and errors and holds no logic: every rule
//! lives in the core. Bulk work runs with the GIL released (`py.detach`);
//! arrays go to numpy without copies (`into_pyarray` moves the `Vec`).

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;

use encoder_ctrl::error::CoreError;

mod config;
mod controllers;
mod encoder;
mod estimators;
mod plant;
mod references;
mod simulation;

/// The binding's error: a core error or a Python one. `CoreError` becomes
/// `ValueError` (invalid input) or `RuntimeError` (a failed computation);
/// this is the one place that mapping is written.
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
            Error::Core(e) if e.is_wrong_type() => PyTypeError::new_err(e.to_string()),
            Error::Core(e) if e.is_invalid_input() => PyValueError::new_err(e.to_string()),
            Error::Core(e) => PyRuntimeError::new_err(e.to_string()),
        }
    }
}

/// Result of every binding function.
pub type BindResult<T> = Result<T, Error>;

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

#[pymodule(name = "_core")]
mod _core {
    #[pymodule_export]
    use super::config::{
        config_schema, normalize_config, paper_preset, preset_docs, step_columns, validate_config,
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
    use super::plant::{friction_torque, PyFlexibleMode, PyFrictionParams, PyPlant};
    #[pymodule_export]
    use super::references::{PyCosineReference, PyRampReference, PySampledReference};
    #[pymodule_export]
    use super::simulation::{PySimulation, PyStepRecord};
}
