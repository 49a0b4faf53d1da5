//! The configuration across the boundary: a Python dict becomes the core's
//! [`Config`] by serde (pythonize), once; the schema and the preset go the
//! other way.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use pythonize::{pythonize, Depythonizer};

use crate::BindResult;
use encoder_ctrl::config::Config;
use encoder_ctrl::error::CoreError;
use encoder_ctrl::preset::{self, PresetValue};
use encoder_ctrl::simulation::STEP_COLUMNS;

/// The core's configuration from a dict (missing keys take the preset), or
/// the one a [`PyCoreConfig`] holds (read once, when it was made).
pub fn to_config(data: &Bound<'_, PyAny>) -> BindResult<Config> {
    if let Ok(read) = data.cast::<PyCoreConfig>() {
        return Ok(read.get().inner.clone());
    }
    Config::deserialize(&mut Depythonizer::from_object(data))
        .map_err(|e| named_overflow(data, "", e).into())
}

/// A configuration dict read once into the core's own form, so that every
/// object built from it (``Simulation(config)``, a batch) skips reading the
/// dict again. Made by ``SimConfig`` for itself (cached, as the section is
/// immutable); its ranges are checked where it is built into a loop.
#[pyclass(name = "CoreConfig", module = "encoder_ctrl._core", frozen)]
pub struct PyCoreConfig {
    inner: Config,
}

#[pymethods]
impl PyCoreConfig {
    #[new]
    fn new(data: &Bound<'_, PyAny>) -> BindResult<Self> {
        Ok(PyCoreConfig {
            inner: to_config(data)?,
        })
    }

    fn __reduce__(&self) -> PyResult<()> {
        Err(pyo3::exceptions::PyTypeError::new_err(
            "cannot pickle 'CoreConfig': pickle the SimConfig it was made from",
        ))
    }
}

/// A value the reader could not fit (an int beyond 64 bits for an integer
/// field, or too large for a float) refused at its path with what is
/// accepted, never as Python's `OverflowError` text. `data` is the tree the
/// path is read in, under `prefix`.
fn named_overflow(data: &Bound<'_, PyAny>, prefix: &str, err: CoreError) -> CoreError {
    let CoreError::Schema {
        path,
        message,
        wrong_type,
    } = err
    else {
        return err;
    };
    if !message.starts_with("OverflowError") {
        return CoreError::Schema {
            path,
            message,
            wrong_type,
        };
    }
    let expected = if message.contains("float") {
        "a finite number (within about 1.8e308)"
    } else {
        "an integer in [-2**63, 2**63)"
    };
    let relative = path
        .strip_prefix(prefix)
        .unwrap_or(&path)
        .trim_start_matches('.');
    let mut value = Some(data.clone());
    for key in relative.split('.').filter(|k| !k.is_empty()) {
        value = value.and_then(|v| v.get_item(key).ok());
    }
    let got = match value {
        Some(v) if v.is_instance_of::<pyo3::types::PyInt>() => crate::args::int_repr(&v),
        _ => "a value beyond that".to_string(),
    };
    CoreError::Schema {
        path,
        message: format!("must be {expected}, got {got}"),
        wrong_type: false,
    }
}

/// ``data`` read as the core reads it: every key checked against the
/// schema (``ValueError``/``TypeError`` naming the field path) and every
/// missing key filled with its default. Returns the whole tree as a dict.
/// Ranges are not checked here; see ``validate_config``.
#[pyfunction]
pub fn normalize_config<'py>(data: &Bound<'py, PyAny>) -> BindResult<Bound<'py, PyAny>> {
    let config = to_config(data)?;
    Ok(pythonize(data.py(), &config).map_err(PyErr::from)?)
}

/// Check every value of ``data`` by building the loop in the core; raises
/// ``ValueError``/``TypeError`` naming the first bad field's path.
#[pyfunction]
pub fn validate_config(data: &Bound<'_, PyAny>) -> BindResult<()> {
    Ok(to_config(data)?.validate()?)
}

/// The schema of every configuration section and kind (field names, Rust
/// types, docs) with the paper preset, as dicts.
#[pyfunction]
pub fn config_schema(py: Python<'_>) -> BindResult<Bound<'_, PyAny>> {
    Ok(pythonize(py, &Config::full_schema()).map_err(PyErr::from)?)
}

/// The paper preset as a dict keyed by the constants'
/// names in lower case, read from the core's one list.
#[pyfunction]
pub fn paper_preset(py: Python<'_>) -> BindResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for entry in preset::entries() {
        let key = entry.key();
        match entry.value {
            PresetValue::Float(v) => d.set_item(key, v)?,
            PresetValue::Int(v) => d.set_item(key, v)?,
            PresetValue::Floats(v) => d.set_item(key, v)?,
            PresetValue::Str(v) => d.set_item(key, v)?,
        }
    }
    Ok(d)
}

/// The docs of the preset constants (their provenance), keyed as ``paper_preset``.
#[pyfunction]
pub fn preset_docs(py: Python<'_>) -> BindResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for entry in preset::entries() {
        d.set_item(entry.key(), entry.doc.trim())?;
    }
    Ok(d)
}

/// The step-record columns ``(name, dtype, doc)`` in record order.
#[pyfunction]
pub fn step_columns(py: Python<'_>) -> BindResult<Bound<'_, PyList>> {
    let items: Vec<(&str, &str, &str)> = STEP_COLUMNS
        .iter()
        .map(|c| (c.name, c.dtype, c.doc.trim()))
        .collect();
    Ok(PyList::new(py, items)?)
}

/// A configuration section from Python: a configuration dataclass of
/// `encoder_ctrl.config` (read through its ``to_dict()``) or a dict. Errors
/// name the field under `path` (``plant.friction.coulomb``).
pub fn section_from_py<T>(obj: &Bound<'_, PyAny>, path: &str) -> BindResult<T>
where
    T: for<'de> serde::Deserialize<'de>,
{
    let data = if obj.is_instance_of::<PyDict>() {
        obj.clone()
    } else if obj.hasattr("to_dict")? {
        obj.call_method0("to_dict")?
    } else {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{}: must be a configuration section or a dict, got {}",
            if path.is_empty() { "section" } else { path },
            obj.get_type().name()?
        ))
        .into());
    };
    encoder_ctrl::config::deserialize_section(&mut Depythonizer::from_object(&data), path)
        .map_err(|e| named_overflow(&data, path, e).into())
}

/// A configuration section to Python: the dataclass `class_name` of
/// `encoder_ctrl.config` holding `value`.
pub fn section_to_py<'py, T: serde::Serialize>(
    py: Python<'py>,
    class_name: &str,
    value: &T,
) -> BindResult<Bound<'py, PyAny>> {
    let data = pythonize(py, value).map_err(PyErr::from)?;
    let module = py.import("encoder_ctrl.config")?;
    Ok(module
        .getattr("section_from_core")?
        .call1((class_name, data))?)
}
