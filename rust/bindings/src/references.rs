use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};

use crate::args::{n, Real};
use crate::config::{section_from_py, section_to_py};
use crate::estimators::{construct, fields_of, require_kind, wrong_kind};
use crate::BindResult;

use super::{empty, head, interruptible, stopped_error, with_slice};
use encoder_ctrl::config::reference::{
    CosineConfig, MinJerkConfig, RampConfig, SampledConfig, SineConfig,
};
use encoder_ctrl::config::{AnyReference, Build, BuildContext, ReferenceConfig};
use encoder_ctrl::friction::FrictionParams;
use encoder_ctrl::references::{
    checked_at, sample_into_with, CosineReference, MinJerkReference, RampReference, Reference,
    SampledReference, SineReference,
};

/// The reference a section builds (at ``reference``), if of kind `kind`
/// (the class `name`'s).
fn built_from<'py>(
    section: &Bound<'py, PyAny>,
    kind: &str,
    name: &str,
) -> BindResult<AnyReference> {
    let config: ReferenceConfig = section_from_py(section, "reference")?;
    require_kind(config.kind(), kind, name, "reference")?;
    Ok(config.build_alone("reference")?)
}

/// The context of a reference built directly (a reference reads nothing of
/// the loop).
fn direct() -> BuildContext {
    BuildContext {
        resolution: f64::NAN,
        period: f64::NAN,
        plant_inertia: f64::NAN,
        plant_friction: FrictionParams::paper(),
    }
}

type Samples<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

fn sample_many<'py>(
    py: Python<'py>,
    reference: &(impl Reference + Sync),
    context: &'static str,
    times: &PyReadonlyArray1<'py, f64>,
) -> BindResult<Samples<'py>> {
    let n = times.len();
    let q = empty::<f64>(py, context, n)?;
    let qd = empty::<f64>(py, context, n)?;
    let qdd = empty::<f64>(py, context, n)?;
    let (result, raised) = {
        let (mut a, mut b, mut c) = (
            q.try_readwrite()?,
            qd.try_readwrite()?,
            qdd.try_readwrite()?,
        );
        let out = (a.as_slice_mut()?, b.as_slice_mut()?, c.as_slice_mut()?);
        with_slice(times, |t| {
            interruptible(py, |keep_going| {
                sample_into_with(reference, context, t, out, keep_going)
            })
        })
    };
    match result {
        Ok(()) => Ok((q, qd, qdd)),
        Err(stopped) => Err(stopped_error(py, stopped, raised, |done| {
            Ok((head(&q, done)?, head(&qd, done)?, head(&qdd, done)?)
                .into_pyobject(py)?
                .into_any())
        })),
    }
}

/// A `#[pymethods]` block with `config`, `at` and `sample` plus the given
/// items.
macro_rules! reference_methods {
    // The common `from_config`: the kind's section built, its fields handed
    // to the class's own constructor (so a Python subclass is built too).
    ($py_type:ident, $name:literal, $kind:literal, from_config, { $($extra:tt)* }) => {
        reference_methods!($py_type, $name, $kind, {
            /// The reference a :class:`~encoder_ctrl.ReferenceConfig` of this
            /// class's kind (or its dict) builds; another kind is refused naming
            /// ``reference.kind``, a bad value naming its field.
            #[classmethod]
            fn from_config<'py>(
                cls: &Bound<'py, PyType>,
                section: &Bound<'py, PyAny>,
            ) -> BindResult<Bound<'py, PyAny>> {
                let built = built_from(section, Self::KIND, $name)?;
                construct::<Self>(cls.py(), (cls,), &fields_of(cls.py(), &built.config())?)
            }

            $($extra)*
        });
    };
    ($py_type:ident, $name:literal, $kind:literal, { $($extra:tt)* }) => {
        #[pymethods]
        impl $py_type {
        /// The configuration kind this class is built from
        /// (``ReferenceConfig.kind``).
        #[classattr]
        const KIND: &'static str = $kind;

        /// The :class:`~encoder_ctrl.ReferenceConfig` this reference is
        /// built from: ``X.from_config(x.config())`` is the same trajectory.
        fn config<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
            section_to_py(py, "ReferenceConfig", &self.inner.config())
        }

        /// ``(q, qd, qdd)`` at time ``t`` [s]; ``t`` must be finite, and a
        /// non-finite value of the reference is an error, never a result.
        fn at(&self, t: Real<n::t>) -> BindResult<(f64, f64, f64)> {
            let s = checked_at(&self.inner, concat!($name, ".at"), t.0)?;
            Ok((s.position, s.velocity, s.acceleration))
        }

        /// ``(q, qd, qdd)`` arrays at each of ``times`` [s] (finite), in Rust
        /// without the GIL; Ctrl-C stops it with the samples done as the
        /// exception's ``partial``.
        fn sample<'py>(
            &self,
            py: Python<'py>,
            times: PyReadonlyArray1<'py, f64>,
        ) -> BindResult<Samples<'py>> {
            sample_many(py, &self.inner, concat!($name, ".sample"), &times)
        }

        /// ``(type(x).from_config, (x.config(),))``: pickle and ``copy``
        /// rebuild the reference from its section (it has no other state).
        fn __reduce__<'py>(
            slf: &Bound<'py, Self>,
        ) -> BindResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
            let py = slf.py();
            let rebuild = slf.get_type().getattr("from_config")?;
            Ok((rebuild, (section_to_py(py, "ReferenceConfig", &slf.get().inner.config())?,)))
        }

        $($extra)*
        }
    };
}

/// The paper's reference ``q = A (1 - cos(w t))`` (section 4, Fig. 5).
///
/// Parameters
/// ----------
/// amplitude : float
///     ``A`` [rad], finite. Default: the paper's.
/// angular_frequency : float
///     ``w`` [rad/s], finite. Default: the paper's.
#[pyclass(
    name = "CosineReference",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PyCosineReference {
    pub(crate) inner: CosineReference,
}

reference_methods!(
    PyCosineReference,
    "CosineReference",
    "cosine",
    from_config,
    {
        #[new]
        #[pyo3(signature = (
        amplitude = Real::new(CosineConfig::default().amplitude),
        angular_frequency = Real::new(CosineConfig::default().angular_frequency),
    ))]
        fn new(
            amplitude: Real<n::amplitude>,
            angular_frequency: Real<n::angular_frequency>,
        ) -> BindResult<Self> {
            let section = CosineConfig {
                amplitude: amplitude.0,
                angular_frequency: angular_frequency.0,
            };
            Ok(PyCosineReference {
                inner: section.build(&direct(), "")?,
            })
        }

        #[getter]
        fn amplitude(&self) -> f64 {
            self.inner.amplitude()
        }

        #[getter]
        fn angular_frequency(&self) -> f64 {
            self.inner.angular_frequency()
        }
    }
);

/// A general sinusoid ``q = offset + amplitude sin(2 pi frequency_hz t + phase)``.
///
/// Parameters
/// ----------
/// amplitude : float
///     Amplitude [rad], finite.
/// frequency_hz : float
///     Frequency [Hz], finite and >= 0.
/// phase : float
///     Phase at ``t = 0`` [rad], finite. Default 0.
/// offset : float
///     Offset added to the position [rad], finite. Default 0.
#[pyclass(
    name = "SineReference",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PySineReference {
    pub(crate) inner: SineReference,
}

reference_methods!(PySineReference, "SineReference", "sine", from_config, {
    #[new]
    #[pyo3(signature = (
        amplitude, frequency_hz,
        phase = Real::new(SineConfig::default().phase),
        offset = Real::new(SineConfig::default().offset),
    ))]
    fn new(
        amplitude: Real<n::amplitude>,
        frequency_hz: Real<n::frequency_hz>,
        phase: Real<n::phase>,
        offset: Real<n::offset>,
    ) -> BindResult<Self> {
        let section = SineConfig {
            amplitude: amplitude.0,
            frequency_hz: frequency_hz.0,
            phase: phase.0,
            offset: offset.0,
        };
        Ok(PySineReference {
            inner: section.build(&direct(), "")?,
        })
    }

    #[getter]
    fn amplitude(&self) -> f64 {
        self.inner.amplitude()
    }

    #[getter]
    fn frequency_hz(&self) -> f64 {
        self.inner.frequency_hz()
    }

    #[getter]
    fn phase(&self) -> f64 {
        self.inner.phase()
    }

    #[getter]
    fn offset(&self) -> f64 {
        self.inner.offset()
    }
});

/// Constant speed: ``q = start + velocity t``.
///
/// Parameters
/// ----------
/// velocity : float
///     Speed [rad/s], finite.
/// start : float
///     Position at ``t = 0`` [rad], finite. Default 0.
#[pyclass(
    name = "RampReference",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PyRampReference {
    pub(crate) inner: RampReference,
}

reference_methods!(PyRampReference, "RampReference", "ramp", from_config, {
    #[new]
    #[pyo3(signature = (velocity, *, start = Real::new(RampConfig::default().start)))]
    fn new(velocity: Real<n::velocity>, start: Real<n::start>) -> BindResult<Self> {
        let section = RampConfig {
            velocity: velocity.0,
            start: start.0,
        };
        Ok(PyRampReference {
            inner: section.build(&direct(), "")?,
        })
    }

    #[getter]
    fn velocity(&self) -> f64 {
        self.inner.velocity()
    }

    #[getter]
    fn start(&self) -> f64 {
        self.inner.start()
    }
});

/// A point-to-point move: the minimum-jerk curve
/// ``q = A (10 s^3 - 15 s^4 + 6 s^5)``, ``s = t / move_time``, a dwell at
/// ``A``, the same move back, a dwell at 0, repeated.
///
/// Parameters
/// ----------
/// amplitude : float
///     ``A`` [rad], finite.
/// move_time : float
///     Duration of one move [s], finite and > 0. Default 2.
/// dwell : float
///     Rest after each move [s], finite and >= 0. Default 0.5.
#[pyclass(
    name = "MinJerkReference",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PyMinJerkReference {
    pub(crate) inner: MinJerkReference,
}

reference_methods!(
    PyMinJerkReference,
    "MinJerkReference",
    "min_jerk",
    from_config,
    {
        #[new]
        #[pyo3(signature = (
        amplitude,
        move_time = Real::new(MinJerkConfig::default().move_time),
        dwell = Real::new(MinJerkConfig::default().dwell),
    ))]
        fn new(
            amplitude: Real<n::amplitude>,
            move_time: Real<n::move_time>,
            dwell: Real<n::dwell>,
        ) -> BindResult<Self> {
            let section = MinJerkConfig {
                amplitude: amplitude.0,
                move_time: move_time.0,
                dwell: dwell.0,
            };
            Ok(PyMinJerkReference {
                inner: section.build(&direct(), "")?,
            })
        }

        #[getter]
        fn amplitude(&self) -> f64 {
            self.inner.amplitude()
        }

        #[getter]
        fn move_time(&self) -> f64 {
            self.inner.move_time()
        }

        #[getter]
        fn dwell(&self) -> f64 {
            self.inner.dwell()
        }
    }
);

/// A reference from arrays sampled every ``period`` (linear interpolation
/// between samples; outside them a standstill: the first or last position
/// with zero velocity and acceleration).
///
/// Parameters
/// ----------
/// position, velocity, acceleration : numpy.ndarray of float64
///     Equal-length 1-D arrays [rad, rad/s, rad/s^2], finite, not empty.
/// period : float
///     Sample spacing [s], > 0. In a :class:`~encoder_ctrl.ReferenceConfig`
///     the fields are ``sampled_position``, ``sampled_velocity``,
///     ``sampled_acceleration`` and ``sampled_period``.
#[pyclass(
    name = "SampledReference",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PySampledReference {
    pub(crate) inner: SampledReference,
}

reference_methods!(PySampledReference, "SampledReference", "sampled", {
    #[new]
    fn new(
        position: PyReadonlyArray1<'_, f64>,
        velocity: PyReadonlyArray1<'_, f64>,
        acceleration: PyReadonlyArray1<'_, f64>,
        period: Real<n::period>,
    ) -> BindResult<Self> {
        let period = period.0;
        let v = |a: &PyReadonlyArray1<'_, f64>| with_slice(a, |s| s.to_vec());
        let section = SampledConfig {
            sampled_position: v(&position),
            sampled_velocity: v(&velocity),
            sampled_acceleration: v(&acceleration),
            sampled_period: period,
        };
        Ok(PySampledReference {
            inner: section.build(&direct(), "")?,
        })
    }

    /// The reference a :class:`~encoder_ctrl.ReferenceConfig` of kind
    /// ``"sampled"`` (or its dict) builds; another kind is refused naming
    /// ``reference.kind``, a bad value naming its field
    /// (``reference.sampled_velocity``).
    #[classmethod]
    fn from_config<'py>(
        cls: &Bound<'py, PyType>,
        section: &Bound<'py, PyAny>,
    ) -> BindResult<Bound<'py, PyAny>> {
        let py = cls.py();
        let built = match section_from_py(section, "reference")? {
            ReferenceConfig::Sampled(c) => c.build(&direct(), "reference")?,
            other => {
                return Err(wrong_kind(
                    other.kind(),
                    Self::KIND,
                    "SampledReference",
                    "reference",
                ))
            }
        };
        let fields = PyDict::new(py);
        fields.set_item("position", built.position().to_vec().into_pyarray(py))?;
        fields.set_item("velocity", built.velocity().to_vec().into_pyarray(py))?;
        fields.set_item(
            "acceleration",
            built.acceleration().to_vec().into_pyarray(py),
        )?;
        fields.set_item("period", built.period())?;
        construct::<Self>(py, (cls,), &fields)
    }

    #[getter]
    fn period(&self) -> f64 {
        self.inner.period()
    }

    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.position().to_vec().into_pyarray(py)
    }

    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.velocity().to_vec().into_pyarray(py)
    }

    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.acceleration().to_vec().into_pyarray(py)
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }
});
