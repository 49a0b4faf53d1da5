//! Strict argument types: what Python's loose conversions would let through
//! (a bool as a number, an int beyond 64 bits as an `OverflowError` that
//! names nothing, an int too large for a float) is refused with a message
//! that names the parameter and says what is accepted.
//!
//! Each type carries the parameter's name as a marker type of [`n`]
//! (`Real<n::viscous>`), so the conversion can name it in its own message
//! (`viscous must be a real number, got the bool True`); pyo3 adds the
//! same name only as a note.

use std::marker::PhantomData;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyString};

/// A parameter's name, carried by a marker type.
pub trait Name {
    const NAME: &'static str;
    /// The integers the parameter accepts, for the message refusing an int
    /// beyond 64 bits (the core checks the range itself).
    const INT_RANGE: &'static str = "an integer in [-2**63, 2**63)";
}

/// The marker types of the parameters' names.
#[allow(non_camel_case_types)]
pub mod n {
    macro_rules! names {
        ($($marker:ident $(= $text:literal)? $(in $range:literal)?),* $(,)?) => {$(
            pub struct $marker;
            impl super::Name for $marker {
                const NAME: &'static str = names!(@text $marker $($text)?);
                $(const INT_RANGE: &'static str = $range;)?
            }
        )*};
        (@text $marker:ident $text:literal) => { $text };
        (@text $marker:ident) => { stringify!($marker) };
    }

    names!(
        accel_noise,
        adaptation_gain,
        amplitude,
        angular_frequency,
        bandwidth_hz,
        bits in "one of 8, 16, 32",
        boundary_layer,
        bristle_damping,
        bristle_deflection,
        bristle_stiffness,
        count,
        coulomb,
        cutoff_hz,
        damping_ratio,
        dt,
        dwell,
        edge_tolerance,
        error_pole,
        every in "an integer in [0, 2**63)",
        frequency_hz,
        index,
        inertia,
        init_vel_var,
        link_fraction,
        max_steps in "an integer in [1, 2**20]",
        meas_var,
        min_pulses in "an integer in [1, 2**63)",
        move_time,
        noise,
        noise_band,
        nonparametric_bound,
        offset,
        param_boundary_layers,
        param_variation_bounds,
        period,
        phase,
        position,
        pulses_per_rev in "an integer in [1, 2**63)",
        ref_acceleration,
        ref_position,
        ref_velocity,
        rel_accuracy,
        resolution,
        ripple_amplitude,
        ripple_period,
        ripple_phase,
        seconds,
        seed,
        start,
        static_friction = "static",
        steps in "an integer in [0, 10**9]",
        window_steps = "steps" in "an integer in [1, 2**20]",
        stribeck,
        t,
        threads in "an integer in [1, 1024]",
        torque,
        torque_limit,
        velocity,
        viscous,
        window_cap,
        adaptive,
        robust,
        snap_to_zero,
    );
}

/// The type of `obj` for a message: `bool`, `str`, `numpy.bool`.
fn type_name(obj: &Borrowed<'_, '_, PyAny>) -> String {
    let ty = obj.get_type();
    let name = ty.name().map(|n| n.to_string()).unwrap_or_default();
    match ty.module() {
        Ok(m) if m != "builtins" => format!("{m}.{name}"),
        _ => name,
    }
}

/// True for Python's bool and numpy's (which converts to a number silently).
fn is_bool(obj: &Borrowed<'_, '_, PyAny>) -> bool {
    if obj.is_instance_of::<PyBool>() {
        return true;
    }
    let ty = obj.get_type();
    let module = ty.module().map(|m| m.to_string()).unwrap_or_default();
    let name = ty.name().map(|n| n.to_string()).unwrap_or_default();
    module == "numpy" && (name == "bool" || name == "bool_")
}

/// An int as the message shows it: in full up to 30 digits, else its
/// leading digits and its size.
fn int_text(obj: &Borrowed<'_, '_, PyAny>) -> String {
    let text = obj
        .str()
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "?".into());
    let digits = text.trim_start_matches('-').len();
    if digits <= 30 {
        text
    } else {
        let sign = if text.starts_with('-') { "-" } else { "" };
        let lead = &text.trim_start_matches('-')[..6];
        format!("{sign}{lead}... (an integer of {digits} digits)")
    }
}

/// An int as a message shows it (see [`int_text`]).
pub fn int_repr(obj: &Bound<'_, PyAny>) -> String {
    int_text(&obj.as_borrowed())
}

/// What was given, for a type error: `the bool True`, `str '1.0'`.
fn given(obj: &Borrowed<'_, '_, PyAny>) -> String {
    let repr = if obj.is_instance_of::<PyString>() {
        obj.repr().map(|r| {
            let r = r.to_string();
            if r.chars().count() > 42 {
                format!("{}...'", r.chars().take(40).collect::<String>())
            } else {
                r
            }
        })
    } else {
        obj.repr().map(|r| r.to_string())
    }
    .unwrap_or_else(|_| "?".into());
    if is_bool(obj) {
        format!("the bool {repr}")
    } else {
        format!("{} {repr}", type_name(obj))
    }
}

/// A Python real number as `f64`, named `N`: a bool is a `TypeError`, as is
/// anything that is not a number; an int too large for a float is a
/// `ValueError` giving the range. The value's own range is the core's to
/// check (it names the function too).
pub struct Real<N>(pub f64, PhantomData<N>);

impl<N> Real<N> {
    pub const fn new(value: f64) -> Self {
        Real(value, PhantomData)
    }
}

impl<N> Clone for Real<N> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<N> Copy for Real<N> {}

/// `obj` as an `f64` named `name`.
pub fn real(obj: Borrowed<'_, '_, PyAny>, name: &str) -> PyResult<f64> {
    // The common cases first, without looking at the type's name.
    if let Ok(f) = obj.cast_exact::<PyFloat>() {
        return Ok(f.value());
    }
    if obj.is_exact_instance_of::<PyInt>() {
        if let Ok(v) = obj.extract::<f64>() {
            return Ok(v);
        }
    }
    if is_bool(&obj) {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a real number, got {}",
            given(&obj)
        )));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(f.value());
    }
    match obj.extract::<f64>() {
        Ok(v) => Ok(v),
        Err(_) if obj.is_instance_of::<PyInt>() => Err(PyValueError::new_err(format!(
            "{name} must be a finite real number (an int within about 1.8e308), got {}",
            int_text(&obj)
        ))),
        Err(_) => Err(PyTypeError::new_err(format!(
            "{name} must be a real number, got {}",
            given(&obj)
        ))),
    }
}

impl<'a, 'py, N: Name> FromPyObject<'a, 'py> for Real<N> {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        real(obj, N::NAME).map(Real::new)
    }
}

/// A Python int as `i64`, named `N`: a bool or a float is a `TypeError`, an
/// int outside `[-2**63, 2**63)` a `ValueError` giving the parameter's own
/// range ([`Name::INT_RANGE`]; the core checks that range itself).
pub struct Int<N>(pub i64, PhantomData<N>);

impl<N> Int<N> {
    pub const fn new(value: i64) -> Self {
        Int(value, PhantomData)
    }
}

impl<N> Clone for Int<N> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<N> Copy for Int<N> {}

/// `obj` as an `i64` named `name`, which accepts `range` (`an integer in
/// [1, 2**20]`).
pub fn int(obj: Borrowed<'_, '_, PyAny>, name: &str, range: &str) -> PyResult<i64> {
    if obj.is_exact_instance_of::<PyInt>() {
        if let Ok(v) = obj.extract::<i64>() {
            return Ok(v);
        }
    }
    if is_bool(&obj) {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an int, got {}",
            given(&obj)
        )));
    }
    match obj.extract::<i64>() {
        Ok(v) => Ok(v),
        Err(_) if obj.is_instance_of::<PyInt>() || obj.hasattr("__index__").unwrap_or(false) => {
            Err(PyValueError::new_err(format!(
                "{name} must be {range}, got {}",
                int_text(&obj)
            )))
        }
        Err(_) => Err(PyTypeError::new_err(format!(
            "{name} must be an int, got {}",
            given(&obj)
        ))),
    }
}

impl<'a, 'py, N: Name> FromPyObject<'a, 'py> for Int<N> {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        int(obj, N::NAME, N::INT_RANGE).map(Int::new)
    }
}

/// A Python bool (or numpy's), named `N`: anything else, an int included,
/// is a `TypeError`.
pub struct Flag<N>(pub bool, PhantomData<N>);

impl<N> Flag<N> {
    pub const fn new(value: bool) -> Self {
        Flag(value, PhantomData)
    }
}

impl<'a, 'py, N: Name> FromPyObject<'a, 'py> for Flag<N> {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if is_bool(&obj) {
            return Ok(Flag::new(obj.is_truthy()?));
        }
        Err(PyTypeError::new_err(format!(
            "{} must be a bool (True or False), got {}",
            N::NAME,
            given(&obj)
        )))
    }
}

/// Four real numbers (a sequence of four), named `N`, each as [`Real`].
pub struct Reals4<N>(pub [f64; 4], PhantomData<N>);

impl<N> Reals4<N> {
    pub const fn new(values: [f64; 4]) -> Self {
        Reals4(values, PhantomData)
    }
}

impl<'a, 'py, N: Name> FromPyObject<'a, 'py> for Reals4<N> {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let bad = || {
            PyTypeError::new_err(format!(
                "{} must be a sequence of 4 real numbers, got {}",
                N::NAME,
                given(&obj)
            ))
        };
        if obj.is_instance_of::<PyString>() {
            return Err(bad());
        }
        let items: Vec<Bound<'py, PyAny>> = obj
            .try_iter()
            .map_err(|_| bad())?
            .collect::<PyResult<_>>()
            .map_err(|_| bad())?;
        if items.len() != 4 {
            return Err(PyValueError::new_err(format!(
                "{} must be a sequence of 4 real numbers, got {} items",
                N::NAME,
                items.len()
            )));
        }
        let mut out = [0.0; 4];
        for (i, item) in items.iter().enumerate() {
            out[i] = real(item.as_borrowed(), &format!("{}[{i}]", N::NAME))?;
        }
        Ok(Reals4(out, PhantomData))
    }
}
