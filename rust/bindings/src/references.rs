use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::BindResult;

use super::{empty, head, interruptible, stopped_error, with_slice};
use encoder_ctrl::preset as p;
use encoder_ctrl::references::{
    checked_at, sample_into_with, CosineReference, RampReference, Reference, SampledReference,
    SineReference,
};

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

/// A `#[pymethods]` block with `at` and `sample` plus the given items.
macro_rules! reference_methods {
    ($py_type:ident, $name:literal, { $($extra:tt)* }) => {
        #[pymethods]
        impl $py_type {
        /// ``(q, qd, qdd)`` at time ``t`` [s]; ``t`` must be finite, and a
        /// non-finite value of the reference is an error, never a result.
        fn at(&self, t: f64) -> BindResult<(f64, f64, f64)> {
            let s = checked_at(&self.inner, concat!($name, ".at"), t)?;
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

        $($extra)*
        }
    };
}

/// The paper's reference ``q = A (1 - cos(w t))`` (section 4, Fig. 5).
#[pyclass(
    name = "CosineReference",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PyCosineReference {
    pub(crate) inner: CosineReference,
}

reference_methods!(PyCosineReference, "CosineReference", {
    #[new]
    #[pyo3(signature = (amplitude = p::REFERENCE_AMPLITUDE, angular_frequency = p::REFERENCE_ANGULAR_FREQUENCY))]
    fn new(amplitude: f64, angular_frequency: f64) -> BindResult<Self> {
        Ok(PyCosineReference {
            inner: CosineReference::new(amplitude, angular_frequency)?,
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
});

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

reference_methods!(PySineReference, "SineReference", {
    #[new]
    #[pyo3(signature = (amplitude, frequency_hz, phase = 0.0, offset = 0.0))]
    fn new(amplitude: f64, frequency_hz: f64, phase: f64, offset: f64) -> BindResult<Self> {
        Ok(PySineReference {
            inner: SineReference::new(amplitude, frequency_hz, phase, offset)?,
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
#[pyclass(
    name = "RampReference",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PyRampReference {
    pub(crate) inner: RampReference,
}

reference_methods!(PyRampReference, "RampReference", {
    #[new]
    #[pyo3(signature = (velocity, *, start = 0.0))]
    fn new(velocity: f64, start: f64) -> BindResult<Self> {
        Ok(PyRampReference {
            inner: RampReference::new(velocity, start)?,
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

/// A reference from arrays sampled every ``period`` (linear interpolation
/// between samples; outside them a standstill: the first or last position
/// with zero velocity and acceleration).
#[pyclass(
    name = "SampledReference",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PySampledReference {
    pub(crate) inner: SampledReference,
}

reference_methods!(PySampledReference, "SampledReference", {
    #[new]
    fn new(
        position: PyReadonlyArray1<'_, f64>,
        velocity: PyReadonlyArray1<'_, f64>,
        acceleration: PyReadonlyArray1<'_, f64>,
        period: f64,
    ) -> BindResult<Self> {
        let v = |a: &PyReadonlyArray1<'_, f64>| with_slice(a, |s| s.to_vec());
        Ok(PySampledReference {
            inner: SampledReference::new(v(&position), v(&velocity), v(&acceleration), period)?,
        })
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
