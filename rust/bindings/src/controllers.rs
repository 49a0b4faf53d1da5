use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyType;
use pyo3::PyTypeInfo;

use crate::args::{n, Flag, Real, Reals4};
use crate::config::{section_from_py, section_to_py};
use crate::estimators::{construct, fields_of, require_kind};
use crate::shared::{refuse_pickle, Shared};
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
                period: Real<n::period>,
                inertia: Option<Real<n::inertia>>,
                friction: Option<&Bound<'py, PyAny>>,
            ) -> BindResult<Bound<'py, PyAny>> {
                controller_from_config::<$py_type>(
                    cls,
                    section,
                    $kind,
                    $name,
                    period.0,
                    inertia.map(|m| m.0),
                    friction,
                    $takes_period,
                )
            }

            /// The :class:`~encoder_ctrl.ControllerConfig` this law is built
            /// from, its model (``inertia``, ``nominal``) written out.
            fn config<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
                let config = self.inner.lock(py)?.config();
                section_to_py(py, "ControllerConfig", &config)
            }

            /// Torque [N m] for the measured position [rad] and estimated
            /// velocity [rad/s] against the reference at the present sample.
            /// Non-finite inputs, or an update whose torque or state would
            /// not be finite, are refused (``ValueError``/``RuntimeError``)
            /// and leave the controller as it was.
            #[allow(clippy::too_many_arguments)]
            fn update(
                &self,
                py: Python<'_>,
                position: Real<n::position>,
                velocity: Real<n::velocity>,
                ref_position: Real<n::ref_position>,
                ref_velocity: Real<n::ref_velocity>,
                ref_acceleration: Real<n::ref_acceleration>,
            ) -> BindResult<f64> {
                Ok(checked_update(
                    &mut *self.inner.lock(py)?,
                    concat!($name, ".update"),
                    position.0,
                    velocity.0,
                    &reference(ref_position.0, ref_velocity.0, ref_acceleration.0),
                )?)
            }

            /// Forget all state (the adaptive integral).
            fn reset(&self, py: Python<'_>) -> BindResult<()> {
                self.inner.lock(py)?.reset();
                Ok(())
            }

            /// A copy with the same state: it goes on exactly as this law
            /// would (a Python subclass's attributes copied too).
            fn __copy__<'py>(slf: &Bound<'py, Self>) -> BindResult<Bound<'py, PyAny>> {
                Self::copied(slf, None)
            }

            /// As ``__copy__``, the subclass's attributes deep-copied.
            fn __deepcopy__<'py>(
                slf: &Bound<'py, Self>,
                memo: &Bound<'py, PyAny>,
            ) -> BindResult<Bound<'py, PyAny>> {
                Self::copied(slf, Some(memo))
            }

            /// Refused: the state is not serialised (``TypeError`` naming the class).
            fn __reduce_ex__(&self, _protocol: &Bound<'_, PyAny>) -> BindResult<()> {
                Err(refuse_pickle($name, concat!($name, ".from_config(x.config(), period=T)")))
            }

            $($extra)*
        }

        // A copy: a new law of `slf`'s class from its section (the model
        // written out), given a copy of its state.
        $crate::shared::copied_with_state!($py_type, "ControllerConfig", "period" => |s| s.copy_period());
    };
}

/// The period a copy of a law is built with: the law's own, or (for a law
/// that reads none) NaN, which it does not read.
trait CopyPeriod {
    fn copy_period(&self) -> f64 {
        f64::NAN
    }
}
impl CopyPeriod for DecompositionController {
    fn copy_period(&self) -> f64 {
        self.period()
    }
}
impl CopyPeriod for PdController {}
impl CopyPeriod for NominalController {}

/// The paper's decomposition-based friction compensation (section 3 of the
/// paper, eq. 24-29; the discrete semantics of docs/method.rst), built on
/// the nominal friction ``nominal``.
#[pyclass(
    name = "DecompositionController",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PyDecompositionController {
    pub(crate) inner: Shared<DecompositionController>,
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
            error_pole = Real::new(DecompositionConfig::default().error_pole),
            adaptation_gain = Real::new(DecompositionConfig::default().adaptation_gain),
            boundary_layer = Real::new(DecompositionConfig::default().boundary_layer),
            param_boundary_layers = Reals4::new(DecompositionConfig::default().param_boundary_layers),
            nonparametric_bound = Real::new(DecompositionConfig::default().nonparametric_bound),
            param_variation_bounds = None,
            torque_limit = None,
            adaptive = Flag::new(DecompositionConfig::default().adaptive),
            robust = Flag::new(DecompositionConfig::default().robust),
        ))]
        #[allow(clippy::too_many_arguments)]
        fn new(
            inertia: Real<n::inertia>,
            nominal: &Bound<'_, PyAny>,
            period: Real<n::period>,
            error_pole: Real<n::error_pole>,
            adaptation_gain: Real<n::adaptation_gain>,
            boundary_layer: Real<n::boundary_layer>,
            param_boundary_layers: Reals4<n::param_boundary_layers>,
            nonparametric_bound: Real<n::nonparametric_bound>,
            param_variation_bounds: Option<Reals4<n::param_variation_bounds>>,
            torque_limit: Option<Real<n::torque_limit>>,
            adaptive: Flag<n::adaptive>,
            robust: Flag<n::robust>,
        ) -> BindResult<Self> {
            let nominal = friction_arg(nominal, "DecompositionController (nominal)")?;
            let section = DecompositionConfig {
                inertia: Some(inertia.0),
                nominal: Some(nominal.config()),
                error_pole: error_pole.0,
                adaptation_gain: adaptation_gain.0,
                boundary_layer: boundary_layer.0,
                param_boundary_layers: param_boundary_layers.0,
                nonparametric_bound: nonparametric_bound.0,
                param_variation_bounds: param_variation_bounds.map(|b| b.0),
                torque_limit: torque_limit.map(|t| t.0),
                adaptive: adaptive.0,
                robust: robust.0,
            };
            let context = BuildContext::for_controller(period.0, inertia.0, nominal);
            Ok(PyDecompositionController {
                inner: Shared::new("DecompositionController", section.build(&context, "")?),
            })
        }

        /// ``u_pc`` (eq. 25), the 4-vector adaptive estimate.
        #[getter]
        fn adaptive_estimate<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray1<f64>>> {
            let u = self.inner.lock(py)?.adaptive_estimate();
            Ok(vec![u[0], u[1], u[2], u[3]].into_pyarray(py))
        }

        /// ``(tau0, Y u_pc, Y u_pv, u_u)`` of the last update.
        #[getter]
        fn terms(&self, py: Python<'_>) -> BindResult<(f64, f64, f64, f64)> {
            let t = self.inner.lock(py)?.terms();
            Ok((
                t.nominal,
                t.adaptive,
                t.parametric_robust,
                t.nonparametric_robust,
            ))
        }

        /// ``rho_1..4`` in force.
        #[getter]
        fn param_variation_bounds(&self, py: Python<'_>) -> BindResult<[f64; 4]> {
            Ok(self.inner.lock(py)?.variation_bounds())
        }

        /// The nominal friction the law is built on.
        #[getter]
        fn nominal(&self, py: Python<'_>) -> BindResult<PyFrictionParams> {
            Ok(PyFrictionParams {
                inner: *self.inner.lock(py)?.nominal(),
            })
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
#[pyclass(name = "PDController", module = "encoder_ctrl._core", subclass, frozen)]
pub struct PyPdController {
    pub(crate) inner: Shared<PdController>,
}

controller_methods!(PyPdController, "PDController", "pd", false, {
    #[new]
    #[pyo3(signature = (
        inertia, *, error_pole = Real::new(PdConfig::default().error_pole), torque_limit = None,
    ))]
    fn new(
        inertia: Real<n::inertia>,
        error_pole: Real<n::error_pole>,
        torque_limit: Option<Real<n::torque_limit>>,
    ) -> BindResult<Self> {
        let section = PdConfig {
            inertia: Some(inertia.0),
            error_pole: error_pole.0,
            torque_limit: torque_limit.map(|t| t.0),
        };
        // The law reads neither a period nor a friction model.
        let context = BuildContext::for_controller(f64::NAN, inertia.0, FrictionParams::paper());
        Ok(PyPdController {
            inner: Shared::new("PDController", section.build(&context, "")?),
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
#[pyclass(
    name = "NominalController",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PyNominalController {
    pub(crate) inner: Shared<NominalController>,
}

controller_methods!(
    PyNominalController,
    "NominalController",
    "nominal",
    false,
    {
        #[new]
        #[pyo3(signature = (
            inertia, nominal, *,
            error_pole = Real::new(NominalConfig::default().error_pole),
            torque_limit = None,
        ))]
        fn new(
            inertia: Real<n::inertia>,
            nominal: &Bound<'_, PyAny>,
            error_pole: Real<n::error_pole>,
            torque_limit: Option<Real<n::torque_limit>>,
        ) -> BindResult<Self> {
            let nominal = friction_arg(nominal, "NominalController (nominal)")?;
            let section = NominalConfig {
                inertia: Some(inertia.0),
                nominal: Some(nominal.config()),
                error_pole: error_pole.0,
                torque_limit: torque_limit.map(|t| t.0),
            };
            // The law reads no period.
            let context = BuildContext::for_controller(f64::NAN, inertia.0, nominal);
            Ok(PyNominalController {
                inner: Shared::new("NominalController", section.build(&context, "")?),
            })
        }

        /// The nominal friction the law is built on.
        #[getter]
        fn nominal(&self, py: Python<'_>) -> BindResult<PyFrictionParams> {
            Ok(PyFrictionParams {
                inner: *self.inner.lock(py)?.nominal(),
            })
        }
    }
);
