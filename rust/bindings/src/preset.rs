use pyo3::prelude::*;

use crate::BindResult;
use pyo3::types::PyDict;

use encoder_ctrl::preset as p;

/// The paper preset (SPEC section 7) as a dict, read from the core's single
/// source of truth.
#[pyfunction]
pub fn paper_preset(py: Python<'_>) -> BindResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("pulses_per_rev", p::PULSES_PER_REV)?;
    d.set_item("period", p::PERIOD)?;
    d.set_item("inertia", p::INERTIA)?;
    d.set_item("static_friction", p::STATIC_FRICTION)?;
    d.set_item("coulomb_friction", p::COULOMB_FRICTION)?;
    d.set_item("viscous_friction", p::VISCOUS_FRICTION)?;
    d.set_item("stribeck", p::STRIBECK)?;
    d.set_item("error_pole", p::ERROR_POLE)?;
    d.set_item("adaptation_gain", p::ADAPTATION_GAIN)?;
    d.set_item("boundary_layer", p::BOUNDARY_LAYER)?;
    d.set_item("param_boundary_layers", p::PARAM_BOUNDARY_LAYERS)?;
    d.set_item("nonparametric_bound", p::NONPARAMETRIC_BOUND)?;
    d.set_item("param_variation_bounds", p::PARAM_VARIATION_BOUNDS)?;
    d.set_item("reference_amplitude", p::REFERENCE_AMPLITUDE)?;
    d.set_item(
        "reference_angular_frequency",
        p::REFERENCE_ANGULAR_FREQUENCY,
    )?;
    d.set_item("duration", p::DURATION)?;
    d.set_item("min_pulses", p::MIN_PULSES)?;
    d.set_item("rel_accuracy", p::REL_ACCURACY)?;
    d.set_item("max_steps", p::MAX_STEPS)?;
    d.set_item("ripple_amplitude", p::RIPPLE_AMPLITUDE)?;
    d.set_item("ripple_period", p::RIPPLE_PERIOD)?;
    d.set_item("ripple_phase", p::RIPPLE_PHASE)?;
    d.set_item("encoder_phase", p::ENCODER_PHASE)?;
    d.set_item("edge_tolerance", p::EDGE_TOLERANCE)?;
    d.set_item("substeps", p::SUBSTEPS)?;
    d.set_item("link_fraction", p::LINK_FRACTION)?;
    d.set_item("flex_frequency_hz", p::FLEX_FREQUENCY_HZ)?;
    d.set_item("flex_damping_ratio", p::FLEX_DAMPING_RATIO)?;
    d.set_item("differentiator_cutoff_hz", p::DIFFERENTIATOR_CUTOFF_HZ)?;
    Ok(d)
}
