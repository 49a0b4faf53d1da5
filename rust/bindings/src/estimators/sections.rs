//! Sections across the boundary, for every class built from one
//! (estimators, controllers, references, the encoder): the check of a
//! section's kind, a built section written out as keyword arguments, and
//! the instance those build.

use pyo3::call::PyCallArgs;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::PyTypeInfo;
use pythonize::pythonize;

use crate::BindResult;
use encoder_ctrl::error::CoreError;

/// A section of kind `got` handed to the class `class`, which is built
/// from kind `want`: refused at `{path}.kind`.
pub(crate) fn require_kind(got: &str, want: &str, class: &str, path: &str) -> BindResult<()> {
    if got == want {
        Ok(())
    } else {
        Err(wrong_kind(got, want, class, path))
    }
}

/// The error of a section of kind `got` for a class built from kind `want`.
pub(crate) fn wrong_kind(got: &str, want: &str, class: &str, path: &str) -> crate::Error {
    CoreError::Schema {
        path: format!("{path}.kind"),
        message: format!("{class} is built from kind '{want}', got '{got}'"),
        wrong_type: false,
    }
    .into()
}

/// The fields of a kind's section as keyword arguments (its `kind` tag left out).
pub(crate) fn fields_of<'py, T: serde::Serialize>(
    py: Python<'py>,
    section: &T,
) -> BindResult<Bound<'py, PyDict>> {
    let fields = pythonize(py, section)
        .map_err(PyErr::from)?
        .cast_into::<PyDict>()
        .map_err(PyErr::from)?;
    if fields.contains("kind")? {
        fields.del_item("kind")?;
    }
    Ok(fields)
}

/// An instance of the class `args.0` (a Python subclass too) built by the
/// compiled class `T`'s one constructor: `T.__new__(*args, **fields)`.
pub(crate) fn construct<'py, T: PyTypeInfo>(
    py: Python<'py>,
    args: impl PyCallArgs<'py>,
    fields: &Bound<'py, PyDict>,
) -> BindResult<Bound<'py, PyAny>> {
    let new = py.get_type::<T>().getattr("__new__")?;
    Ok(new.call(args, Some(fields))?)
}
