use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::BindResult;

use super::plant::PyFrictionParams;
use encoder_ctrl::controllers::{
    checked_update, Controller, DecompositionController, DecompositionGains, NominalController,
    PdController,
};
use encoder_ctrl::preset as p;
use encoder_ctrl::references::RefSample;

fn reference(position: f64, velocity: f64, acceleration: f64) -> RefSample {
    RefSample {
        position,
        velocity,
        acceleration,
    }
}

/// A `#[pymethods]` block with the shared `update` and `reset` plus the
/// given items.
macro_rules! controller_methods {
    ($py_type:ident, $name:literal, { $($extra:tt)* }) => {
        #[pymethods]
        impl $py_type {
            /// Torque [N m] for the measured position [rad] and estimated
            /// velocity [rad/s] against the reference at the present sample.
            /// Non-finite inputs, or an update whose torque or state would
            /// not be finite, are refused (``ValueError``/``RuntimeError``)
            /// and leave the controller as it was.
            fn update(
                &mut self,
                position: f64,
                velocity: f64,
                ref_position: f64,
                ref_velocity: f64,
                ref_acceleration: f64,
            ) -> BindResult<f64> {
                Ok(checked_update(
                    &mut self.inner,
                    concat!($name, ".update"),
                    position,
                    velocity,
                    &reference(ref_position, ref_velocity, ref_acceleration),
                )?)
            }

            /// Forget all state (the adaptive integral).
            fn reset(&mut self) {
                self.inner.reset()
            }

            $($extra)*
        }
    };
}

/// The paper's decomposition-based friction compensation (SPEC section 4,
/// eq. 24-29; discrete semantics of section 6), built on the nominal
/// friction ``nominal``.
#[pyclass(
    name = "DecompositionController",
    module = "encoder_ctrl._core",
    subclass
)]
pub struct PyDecompositionController {
    pub(crate) inner: DecompositionController,
}

controller_methods!(PyDecompositionController, "DecompositionController", {
    #[new]
    #[pyo3(signature = (
        inertia, nominal, period, *,
        error_pole = p::ERROR_POLE,
        adaptation_gain = p::ADAPTATION_GAIN,
        boundary_layer = p::BOUNDARY_LAYER,
        param_boundary_layers = p::PARAM_BOUNDARY_LAYERS,
        nonparametric_bound = p::NONPARAMETRIC_BOUND,
        param_variation_bounds = None,
        torque_limit = None,
        adaptive = true,
        robust = true,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        inertia: f64,
        nominal: PyRef<'_, PyFrictionParams>,
        period: f64,
        error_pole: f64,
        adaptation_gain: f64,
        boundary_layer: f64,
        param_boundary_layers: [f64; 4],
        nonparametric_bound: f64,
        param_variation_bounds: Option<[f64; 4]>,
        torque_limit: Option<f64>,
        adaptive: bool,
        robust: bool,
    ) -> BindResult<Self> {
        let gains = DecompositionGains {
            error_pole,
            adaptation_gain,
            boundary_layer,
            param_boundary_layers,
            nonparametric_bound,
            param_variation_bounds,
            torque_limit,
            adaptive,
            robust,
        };
        Ok(PyDecompositionController {
            inner: DecompositionController::new(inertia, nominal.inner, period, gains)?,
        })
    }

    /// ``u_pc`` (eq. 25), the 4-vector adaptive estimate.
    #[getter]
    fn adaptive_estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let u = self.inner.adaptive_estimate();
        vec![u[0], u[1], u[2], u[3]].into_pyarray(py)
    }

    /// ``(tau0, Y u_pc, Y u_pv, u_u)`` of the last update.
    #[getter]
    fn terms(&self) -> (f64, f64, f64, f64) {
        let t = self.inner.terms();
        (
            t.nominal,
            t.adaptive,
            t.parametric_robust,
            t.nonparametric_robust,
        )
    }

    /// ``rho_1..4`` in force.
    #[getter]
    fn param_variation_bounds(&self) -> [f64; 4] {
        self.inner.variation_bounds()
    }

    /// The nominal friction the law is built on.
    #[getter]
    fn nominal(&self) -> PyFrictionParams {
        PyFrictionParams {
            inner: *self.inner.nominal(),
        }
    }
});

/// Baseline: the same ``lambda``-based law with no friction terms, ``tau = M a``.
///
/// Parameters
/// ----------
/// inertia : float
///     ``M`` [kg m^2], > 0.
/// error_pole : float
///     ``lambda`` [1/s], > 0. Default: Table 2.
/// torque_limit : float, optional
///     Clip ``|tau|`` to this [N m].
#[pyclass(name = "PDController", module = "encoder_ctrl._core", subclass)]
pub struct PyPdController {
    pub(crate) inner: PdController,
}

controller_methods!(PyPdController, "PDController", {
    #[new]
    #[pyo3(signature = (inertia, *, error_pole = p::ERROR_POLE, torque_limit = None))]
    fn new(inertia: f64, error_pole: f64, torque_limit: Option<f64>) -> BindResult<Self> {
        Ok(PyPdController {
            inner: PdController::new(inertia, error_pole, torque_limit)?,
        })
    }
});

/// Baseline: model-based friction feedforward alone, ``tau = tau0`` (eq. 24).
///
/// Parameters
/// ----------
/// inertia : float
///     ``M`` [kg m^2], > 0.
/// nominal : FrictionParams
///     Nominal friction ``Bb, Fcb, Fsb, Ftb``.
/// error_pole : float
///     ``lambda`` [1/s], > 0. Default: Table 2.
/// torque_limit : float, optional
///     Clip ``|tau|`` to this [N m].
#[pyclass(name = "NominalController", module = "encoder_ctrl._core", subclass)]
pub struct PyNominalController {
    pub(crate) inner: NominalController,
}

controller_methods!(PyNominalController, "NominalController", {
    #[new]
    #[pyo3(signature = (
        inertia, nominal, *, error_pole = p::ERROR_POLE, torque_limit = None,
    ))]
    fn new(
        inertia: f64,
        nominal: PyRef<'_, PyFrictionParams>,
        error_pole: f64,
        torque_limit: Option<f64>,
    ) -> BindResult<Self> {
        Ok(PyNominalController {
            inner: NominalController::new(inertia, nominal.inner, error_pole, torque_limit)?,
        })
    }
});
