use numpy::IntoPyArray;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::BindResult;

use super::controllers::{PyDecompositionController, PyNominalController, PyPdController};
use super::encoder::PyEncoder;
use super::estimators::{PyBackwardDifference, PyDifferentiator, PyEuler, PyFixedWindow};
use super::plant::PyPlant;
use super::references::{PyCosineReference, PyRampReference, PySampledReference};
use encoder_ctrl::simulation::{AnyController, AnyEstimator, AnyReference, Simulation, StepRecord};

/// What one control step saw and did (SPEC section 6 timing).
#[pyclass(name = "StepRecord", module = "encoder_ctrl._core", frozen, get_all)]
pub struct PyStepRecord {
    /// ``t_k = k T`` [s].
    t: f64,
    /// True position at ``t_k`` [rad].
    position: f64,
    /// True velocity at ``t_k`` [rad/s].
    velocity: f64,
    /// Encoder count ``c(k)``.
    count: i64,
    /// Estimated velocity [rad/s].
    velocity_estimate: f64,
    /// Estimator window ``j`` [samples].
    window: i64,
    /// Torque held over ``[t_k, t_k + T)`` [N m].
    torque: f64,
    /// ``q_ref(t_k)`` [rad].
    ref_position: f64,
    /// ``qd_ref(t_k)`` [rad/s].
    ref_velocity: f64,
    /// ``theta - q_ref`` [rad].
    error: f64,
    /// Whether the joint was stuck at ``t_k``.
    stuck: bool,
    /// Link position at ``t_k`` [rad].
    link_position: f64,
    /// Link velocity at ``t_k`` [rad/s].
    link_velocity: f64,
}

#[pymethods]
impl PyStepRecord {
    fn __repr__(&self) -> String {
        format!(
            "StepRecord(t={:?}, position={:?}, velocity={:?}, count={}, velocity_estimate={:?}, \
             window={}, torque={:?}, ref_position={:?}, ref_velocity={:?}, error={:?}, \
             stuck={}, link_position={:?}, link_velocity={:?})",
            self.t,
            self.position,
            self.velocity,
            self.count,
            self.velocity_estimate,
            self.window,
            self.torque,
            self.ref_position,
            self.ref_velocity,
            self.error,
            if self.stuck { "True" } else { "False" },
            self.link_position,
            self.link_velocity
        )
    }
}

impl From<StepRecord> for PyStepRecord {
    fn from(r: StepRecord) -> Self {
        PyStepRecord {
            t: r.t,
            position: r.position,
            velocity: r.velocity,
            count: r.count,
            velocity_estimate: r.velocity_estimate,
            window: r.window,
            torque: r.torque,
            ref_position: r.ref_position,
            ref_velocity: r.ref_velocity,
            error: r.error,
            stuck: r.stuck,
            link_position: r.link_position,
            link_velocity: r.link_velocity,
        }
    }
}

fn type_error(what: &str, accepted: &str, got: &Bound<'_, PyAny>) -> PyErr {
    let name = got
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    PyTypeError::new_err(format!("Simulation: {what} must be {accepted}, got {name}"))
}

fn to_estimator(obj: &Bound<'_, PyAny>) -> BindResult<AnyEstimator> {
    if let Ok(e) = obj.cast::<PyBackwardDifference>() {
        Ok(AnyEstimator::Backward(e.borrow().inner.clone()))
    } else if let Ok(e) = obj.cast::<PyEuler>() {
        Ok(AnyEstimator::Euler(e.borrow().inner.clone()))
    } else if let Ok(e) = obj.cast::<PyFixedWindow>() {
        Ok(AnyEstimator::Fixed(e.borrow().inner.clone()))
    } else if let Ok(e) = obj.cast::<PyDifferentiator>() {
        Ok(AnyEstimator::Differentiator(e.borrow().inner.clone()))
    } else {
        Err(crate::Error::Py(type_error(
            "estimator",
            "a BackwardDifference, Euler, FixedWindow or Differentiator",
            obj,
        )))
    }
}

fn to_controller(obj: &Bound<'_, PyAny>) -> BindResult<AnyController> {
    if let Ok(c) = obj.cast::<PyDecompositionController>() {
        Ok(AnyController::Decomposition(c.borrow().inner.clone()))
    } else if let Ok(c) = obj.cast::<PyPdController>() {
        Ok(AnyController::Pd(c.borrow().inner.clone()))
    } else if let Ok(c) = obj.cast::<PyNominalController>() {
        Ok(AnyController::Nominal(c.borrow().inner.clone()))
    } else {
        Err(crate::Error::Py(type_error(
            "controller",
            "a DecompositionController, PDController or NominalController",
            obj,
        )))
    }
}

fn to_reference(obj: &Bound<'_, PyAny>) -> BindResult<AnyReference> {
    if let Ok(r) = obj.cast::<PyCosineReference>() {
        Ok(AnyReference::Cosine(r.get().inner))
    } else if let Ok(r) = obj.cast::<PyRampReference>() {
        Ok(AnyReference::Ramp(r.get().inner))
    } else if let Ok(r) = obj.cast::<PySampledReference>() {
        Ok(AnyReference::Sampled(r.get().inner.clone()))
    } else {
        Err(crate::Error::Py(type_error(
            "reference",
            "a CosineReference, RampReference or SampledReference",
            obj,
        )))
    }
}

type Columns<'py> = Vec<Bound<'py, PyAny>>;

/// The closed loop: encoder -> estimator -> controller -> plant (SPEC
/// section 6). The components are copied in their present state.
#[pyclass(name = "Simulation", module = "encoder_ctrl._core", subclass)]
pub struct PySimulation {
    inner: Simulation,
}

#[pymethods]
impl PySimulation {
    #[new]
    fn new(
        encoder: PyRef<'_, PyEncoder>,
        estimator: &Bound<'_, PyAny>,
        controller: &Bound<'_, PyAny>,
        plant: PyRef<'_, PyPlant>,
        reference: &Bound<'_, PyAny>,
        period: f64,
    ) -> BindResult<Self> {
        Ok(PySimulation {
            inner: Simulation::new(
                encoder.inner.clone(),
                to_estimator(estimator)?,
                to_controller(controller)?,
                plant.inner.clone(),
                to_reference(reference)?,
                period,
            )?,
        })
    }

    /// One control step.
    fn step(&mut self) -> BindResult<PyStepRecord> {
        Ok(self.inner.step()?.into())
    }

    /// ``steps`` control steps in Rust with the GIL released; the columns
    /// (t, position, velocity, count, velocity_estimate, window, torque,
    /// ref_position, ref_velocity, error, stuck, link_position,
    /// link_velocity) as numpy arrays.
    fn _run<'py>(&mut self, py: Python<'py>, steps: u64) -> BindResult<Columns<'py>> {
        let sim = &mut self.inner;
        let r = py.detach(|| sim.run(steps))?;
        Ok(vec![
            r.t.into_pyarray(py).into_any(),
            r.position.into_pyarray(py).into_any(),
            r.velocity.into_pyarray(py).into_any(),
            r.count.into_pyarray(py).into_any(),
            r.velocity_estimate.into_pyarray(py).into_any(),
            r.window.into_pyarray(py).into_any(),
            r.torque.into_pyarray(py).into_any(),
            r.ref_position.into_pyarray(py).into_any(),
            r.ref_velocity.into_pyarray(py).into_any(),
            r.error.into_pyarray(py).into_any(),
            r.stuck.into_pyarray(py).into_any(),
            r.link_position.into_pyarray(py).into_any(),
            r.link_velocity.into_pyarray(py).into_any(),
        ])
    }

    /// Steps for ``seconds`` of simulated time: ``round(seconds / period)``.
    fn _steps_for(&self, seconds: f64) -> BindResult<u64> {
        Ok(self.inner.steps_for(seconds)?)
    }

    /// Time of the next step [s].
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Index of the next step.
    #[getter]
    fn step_index(&self) -> u64 {
        self.inner.step_index()
    }

    /// Control period ``T`` [s].
    #[getter]
    fn period(&self) -> f64 {
        self.inner.period()
    }

    /// Encoder resolution ``R`` [rad].
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.encoder().resolution()
    }
}
