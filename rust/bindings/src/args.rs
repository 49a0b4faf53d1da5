//! Strict argument types: what Python's loose conversions would let through
//! (a bool as a number, an int beyond 64 bits as an `OverflowError` that
//! names nothing) is refused with a message saying what is accepted.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt};

/// A Python int as `i64`: a bool is refused (`TypeError`), an int outside
/// `[-2**63, 2**63)` is a `ValueError` that gives the range (pyo3 names the
/// argument in the exception's note).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Int(pub i64);

impl<'a, 'py> FromPyObject<'a, 'py> for Int {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if obj.is_instance_of::<PyBool>() {
            return Err(PyTypeError::new_err(format!(
                "expected an int, got the bool {}",
                obj.repr()?
            )));
        }
        match obj.extract::<i64>() {
            Ok(v) => Ok(Int(v)),
            Err(e) if obj.is_instance_of::<PyInt>() => {
                let _ = e;
                Err(PyValueError::new_err(format!(
                    "must be an integer in [-2**63, 2**63), got {}",
                    obj.repr()?
                )))
            }
            Err(e) => Err(e),
        }
    }
}
