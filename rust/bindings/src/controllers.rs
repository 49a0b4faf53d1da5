use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyType;
use pyo3::PyTypeInfo;

use crate::config::{section_from_py, section_to_py};
use crate::estimators::{construct, fields_of, require_kind};
use crate::BindResult;

use super::plant::{friction_arg, PyFrictionParams};
use encoder_ctrl::config::controller::{DecompositionConfig, NominalConfig, PdConfig};
use encoder_ctrl::config::{Build, BuildContext, ControllerConfig};
use encoder_ctrl::controllers::{
    checked_update, Controller, DecompositionController, NominalController, PdController,
};
use encoder_ctrl::friction::FrictionParams;
use encoder_ctrl::references::RefSample;

fn reference(position: f64, velocity: f64, acceleration: f64) -> RefSample {
    RefSample {
        position,
        velocity,
        acceleration,
    }
}

/// The controller of class `T` (`name`, built from kind `kind`) a section
/// builds, as an instance of `cls`: the section is built by the core at
/// ``controller`` (the plant's model from `inertia`/`friction` where it
/// leaves its own unset) and handed, written out, to the class's one
/// constructor (with the period where it takes one).
#[allow(clippy::too_many_arguments)]
fn controller_from_config<'py, T: PyTypeInfo>(
    cls: &Bound<'py, PyType>,
    section: &Bound<'py, PyAny>,
    kind: &str,
    name: &str,
    period: f64,
    inertia: Option<f64>,
    friction: Option<&Bound<'py, PyAny>>,
    takes_period: bool,
) -> BindResult<Bound<'py, PyAny>> {
    let py = cls.py();
    let config: ControllerConfig = section_from_py(section, "controller")?;
    require_kind(config.kind(), kind, name, "controller")?;
    let friction = match friction {
        Some(f) => Some(friction_arg(f, &format!("{name}.from_config"))?),
        None => None,
    };
    let written = config
        .build_alone(period, inertia, friction, "controller")?
        .config();
    let fields = fields_of(py, &written)?;
    let nominal = match &written {
        ControllerConfig::Decomposition(c) => c.nominal.as_ref(),
        ControllerConfig::Nominal(c) => c.nominal.as_ref(),
        ControllerConfig::Pd(_) => None,
    };
    if let Some(nominal) = nominal {
        fields.set_item("nominal", section_to_py(py, "FrictionConfig", nominal)?)?;
    }
    if takes_period {
        fields.set_item("period", period)?;
    }
    construct::<T>(py, (cls,), &fields)
}

/// A `#[pymethods]` block with the shared `from_config`, `config`, `update`
/// and `reset` plus the given items (`$kind`: the configuration kind the
/// class is built from; `$takes_period`: whether its constructor takes the
/// period).
macro_rules! controller_methods {
    ($py_type:ident, $name:literal, $kind:literal, $takes_period:literal, { $($extra:tt)* }) => {
        #[pymethods]
        impl $py_type {
            /// The configuration kind this class is built from
            /// (``ControllerConfig.kind``).
            #[classattr]
            const KIND: &'static str = $kind;

            /// The law a :class:`~encoder_ctrl.ControllerConfig` of this
            /// class's kind (or its dict) builds at the control period
            /// ``period`` [s].
            ///
            /// ``inertia`` [kg m^2] and ``friction`` (a FrictionParams or a
            /// FrictionConfig) stand for the plant's: they are the model
            /// where the section leaves ``inertia`` or ``nominal`` unset
            /// (``None``), and a model given by neither is refused naming
            /// the field (``controller.inertia``). Another kind is refused
            /// naming ``controller.kind``. ``x.config()`` writes the model
            /// out, so ``X.from_config(x.config(), period=T)`` behaves
            /// exactly as ``x`` did when built.
            #[classmethod]
            #[pyo3(signature = (section, *, period, inertia = None, friction = None))]
            fn from_config<'py>(
                cls: &Bound<'py, PyType>,
                section: &Bound<'py, PyAny>,
                period: f64,
                inertia: Option<f64>,
                friction: Option<&Bound<'py, PyAny>>,
            ) -> BindResult<Bound<'py, PyAny>> {
                controller_from_config::<$py_type>(
                    cls, section, $kind, $name, period, inertia, friction, $takes_period,
                )
            }

            /// The :class:`~encoder_ctrl.ControllerConfig` this law is built
            /// from, its model (``inertia``, ``nominal``) written out.
            fn config<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
                section_to_py(py, "ControllerConfig", &self.inner.config())
            }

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

/// The paper's decomposition-based friction compensation (section 3 of the
/// paper, eq. 24-29; the discrete semantics of docs/method.rst), built on
/// the nominal friction ``nominal``.
#[pyclass(
    name = "DecompositionController",
    module = "encoder_ctrl._core",
    subclass
)]
pub struct PyDecompositionController {
    pub(crate) inner: DecompositionController,
}

controller_methods!(
    PyDecompositionController,
    "DecompositionController",
    "decomposition",
    true,
    {
        #[new]
        #[pyo3(signature = (
            inertia, nominal, period, *,
            error_pole = DecompositionConfig::default().error_pole,
            adaptation_gain = DecompositionConfig::default().adaptation_gain,
            boundary_layer = DecompositionConfig::default().boundary_layer,
            param_boundary_layers = DecompositionConfig::default().param_boundary_layers,
            nonparametric_bound = DecompositionConfig::default().nonparametric_bound,
            param_variation_bounds = None,
            torque_limit = None,
            adaptive = DecompositionConfig::default().adaptive,
            robust = DecompositionConfig::default().robust,
        ))]
        #[allow(clippy::too_many_arguments)]
        fn new(
            inertia: f64,
            nominal: &Bound<'_, PyAny>,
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
            let nominal = friction_arg(nominal, "DecompositionController (nominal)")?;
            let section = DecompositionConfig {
                inertia: Some(inertia),
                nominal: Some(nominal.config()),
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
            let context = BuildContext::for_controller(period, inertia, nominal);
            Ok(PyDecompositionController {
                inner: section.build(&context, "")?,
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
    }
);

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

controller_methods!(PyPdController, "PDController", "pd", false, {
    #[new]
    #[pyo3(signature = (inertia, *, error_pole = PdConfig::default().error_pole, torque_limit = None))]
    fn new(inertia: f64, error_pole: f64, torque_limit: Option<f64>) -> BindResult<Self> {
        let section = PdConfig {
            inertia: Some(inertia),
            error_pole,
            torque_limit,
        };
        // The law reads neither a period nor a friction model.
        let context = BuildContext::for_controller(f64::NAN, inertia, FrictionParams::paper());
        Ok(PyPdController {
            inner: section.build(&context, "")?,
        })
    }
});

/// Baseline: model-based friction feedforward alone, ``tau = tau0`` (eq. 24).
///
/// Parameters
/// ----------
/// inertia : float
///     ``M`` [kg m^2], > 0.
/// nominal : FrictionParams or FrictionConfig
///     Nominal friction ``Bb, Fcb, Fsb, Ftb``.
/// error_pole : float
///     ``lambda`` [1/s], > 0. Default: Table 2.
/// torque_limit : float, optional
///     Clip ``|tau|`` to this [N m].
#[pyclass(name = "NominalController", module = "encoder_ctrl._core", subclass)]
pub struct PyNominalController {
    pub(crate) inner: NominalController,
}

controller_methods!(
    PyNominalController,
    "NominalController",
    "nominal",
    false,
    {
        #[new]
        #[pyo3(signature = (
            inertia, nominal, *, error_pole = NominalConfig::default().error_pole, torque_limit = None,
        ))]
        fn new(
            inertia: f64,
            nominal: &Bound<'_, PyAny>,
            error_pole: f64,
            torque_limit: Option<f64>,
        ) -> BindResult<Self> {
            let nominal = friction_arg(nominal, "NominalController (nominal)")?;
            let section = NominalConfig {
                inertia: Some(inertia),
                nominal: Some(nominal.config()),
                error_pole,
                torque_limit,
            };
            // The law reads no period.
            let context = BuildContext::for_controller(f64::NAN, inertia, nominal);
            Ok(PyNominalController {
                inner: section.build(&context, "")?,
            })
        }

        /// The nominal friction the law is built on.
        #[getter]
        fn nominal(&self) -> PyFrictionParams {
            PyFrictionParams {
                inner: *self.inner.nominal(),
            }
        }
    }
);
