use numpy::{PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::args::Int;
use crate::BindResult;

use super::{empty, head, interruptible, stopped_error, with_slice, Array1};
use encoder_ctrl::estimators::{
    BackwardDifference, Differentiator, Euler, FixedWindow, VelocityEstimator,
};

type EstimateArrays<'py> = (Array1<'py, f64>, Array1<'py, i64>, Array1<'py, f64>);

/// The methods every estimator class shares, generated for each core type.
macro_rules! estimator_methods {
    ($py_type:ident, $core:ty, { $($extra:tt)* }) => {
        #[pymethods]
        impl $py_type {
            /// Feed the next count ``c(k)``; returns the estimate [rad/s].
            fn update(&mut self, count: Int) -> f64 {
                self.inner.update(count.0)
            }

            /// Estimates of a 1-D int64 array of counts, equal to calling
            /// ``update`` on each element in turn (continuing from the present
            /// state). Returns ``(velocity, window, bound)`` arrays. Runs
            /// without the GIL; Ctrl-C stops it within a chunk, raising
            /// ``KeyboardInterrupt`` whose ``partial`` holds the arrays of the
            /// samples done (the state has advanced by exactly those).
            fn process<'py>(
                &mut self,
                py: Python<'py>,
                counts: PyReadonlyArray1<'py, i64>,
            ) -> BindResult<EstimateArrays<'py>> {
                // numpy allocates the outputs (with transparent huge pages,
                // so filling 24 MB costs one fault per 2 MB, not per 4 kB);
                // Rust writes into them in place with the GIL released.
                const CTX: &str = concat!(stringify!($core), ".process");
                let n = counts.len();
                let velocity = empty::<f64>(py, CTX, n)?;
                let window = empty::<i64>(py, CTX, n)?;
                let bound = empty::<f64>(py, CTX, n)?;
                let (result, raised) = {
                    let mut v = velocity.try_readwrite()?;
                    let mut w = window.try_readwrite()?;
                    let mut b = bound.try_readwrite()?;
                    let (vs, ws, bs) = (v.as_slice_mut()?, w.as_slice_mut()?, b.as_slice_mut()?);
                    let inner: &mut $core = &mut self.inner;
                    with_slice(&counts, |c| {
                        interruptible(py, |keep_going| {
                            inner.process_into_slices_with(c, vs, ws, bs, keep_going)
                        })
                    })
                };
                match result {
                    Ok(()) => Ok((velocity, window, bound)),
                    Err(stopped) => Err(stopped_error(py, stopped, raised, |done| {
                        Ok((head(&velocity, done)?, head(&window, done)?, head(&bound, done)?)
                            .into_pyobject(py)?
                            .into_any())
                    })),
                }
            }

            /// Forget all history; the next sample is sample 0 again.
            fn reset(&mut self) {
                self.inner.reset()
            }

            /// The last estimate [rad/s] (0 before any sample).
            #[getter]
            fn velocity(&self) -> f64 {
                self.inner.velocity()
            }

            /// Window ``j`` of the last estimate [samples]; 0 on the first sample.
            #[getter]
            fn window(&self) -> usize {
                self.inner.window()
            }

            /// Certified absolute error bound ``2R/(jT)`` of the last estimate
            /// [rad/s] (eq. 6); ``inf`` when ``j = 0``.
            #[getter]
            fn bound(&self) -> f64 {
                self.inner.bound()
            }

            /// Encoder resolution ``R`` [rad].
            #[getter]
            fn resolution(&self) -> f64 {
                self.inner.resolution()
            }

            /// Sampling period ``T`` [s].
            #[getter]
            fn period(&self) -> f64 {
                self.inner.period()
            }

            $($extra)*
        }
    };
}

/// The paper's adaptive backward difference (SPEC section 2, steps 1-5;
/// discrete rule of section 6).
///
/// At sample ``k`` with ``h = min(k, max_steps)`` samples behind it, the
/// window ``j`` is the first in ``1..=h`` with ``|c(k) - c(k-j)| >= s`` or
/// ``j == h``, and ``vhat = (c(k) - c(k-j)) R / (j T)`` (eq. 5). Give exactly
/// one of ``rel_accuracy`` (``r``; then ``s = ceil(2/r)``) or ``min_pulses``
/// (``s``).
#[pyclass(name = "BackwardDifference", module = "encoder_ctrl._core", subclass)]
pub struct PyBackwardDifference {
    pub(crate) inner: BackwardDifference,
}

estimator_methods!(PyBackwardDifference, BackwardDifference, {
    #[new]
    #[pyo3(signature = (resolution, period, *, rel_accuracy=None, min_pulses=None, max_steps))]
    fn new(
        resolution: f64,
        period: f64,
        rel_accuracy: Option<f64>,
        min_pulses: Option<Int>,
        max_steps: Int,
    ) -> BindResult<Self> {
        Ok(PyBackwardDifference {
            inner: BackwardDifference::from_options(
                resolution,
                period,
                rel_accuracy,
                min_pulses.map(|s| s.0),
                max_steps.0,
            )?,
        })
    }

    /// Pulse threshold ``s`` that ends the backward search.
    #[getter]
    fn min_pulses(&self) -> u64 {
        self.inner.min_pulses()
    }

    /// Largest window ``m`` [samples].
    #[getter]
    fn max_steps(&self) -> usize {
        self.inner.max_steps()
    }

    /// Guaranteed relative accuracy ``2/s`` when the search ends on the
    /// threshold (eq. 12).
    #[getter]
    fn rel_accuracy(&self) -> f64 {
        self.inner.rel_accuracy()
    }

    fn __repr__(&self) -> String {
        format!(
            "BackwardDifference(resolution={:?}, period={:?}, min_pulses={}, max_steps={})",
            self.inner.resolution(),
            self.inner.period(),
            self.inner.min_pulses(),
            self.inner.max_steps()
        )
    }
});

/// One-step (Euler) difference ``(c(k) - c(k-1)) R / T``; outputs only
/// multiples of ``v_R = R/T`` (eq. 7).
#[pyclass(name = "Euler", module = "encoder_ctrl._core", subclass)]
pub struct PyEuler {
    pub(crate) inner: Euler,
}

estimator_methods!(PyEuler, Euler, {
    #[new]
    fn new(resolution: f64, period: f64) -> BindResult<Self> {
        Ok(PyEuler {
            inner: Euler::new(resolution, period)?,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Euler(resolution={:?}, period={:?})",
            self.inner.resolution(),
            self.inner.period()
        )
    }
});

/// Fixed ``steps``-step backward difference; ``min(k, steps)`` steps at start-up.
#[pyclass(name = "FixedWindow", module = "encoder_ctrl._core", subclass)]
pub struct PyFixedWindow {
    pub(crate) inner: FixedWindow,
}

estimator_methods!(PyFixedWindow, FixedWindow, {
    #[new]
    fn new(resolution: f64, period: f64, steps: Int) -> BindResult<Self> {
        Ok(PyFixedWindow {
            inner: FixedWindow::new(resolution, period, steps.0)?,
        })
    }

    /// Window ``n`` [samples].
    #[getter]
    fn steps(&self) -> usize {
        self.inner.steps()
    }

    fn __repr__(&self) -> String {
        format!(
            "FixedWindow(resolution={:?}, period={:?}, steps={})",
            self.inner.resolution(),
            self.inner.period(),
            self.inner.steps()
        )
    }
});

/// The motor drive's electronic differentiator (SPEC section 6):
/// ``v(k) = a v(k-1) + (1 - a) (theta(k) - theta(k-1)) / T``,
/// ``a = exp(-2 pi cutoff_hz T)``. No certified bound (``bound`` is ``inf``).
#[pyclass(name = "Differentiator", module = "encoder_ctrl._core", subclass)]
pub struct PyDifferentiator {
    pub(crate) inner: Differentiator,
}

estimator_methods!(PyDifferentiator, Differentiator, {
    #[new]
    #[pyo3(signature = (resolution, period, cutoff_hz = encoder_ctrl::preset::DIFFERENTIATOR_CUTOFF_HZ))]
    fn new(resolution: f64, period: f64, cutoff_hz: f64) -> BindResult<Self> {
        Ok(PyDifferentiator {
            inner: Differentiator::new(resolution, period, cutoff_hz)?,
        })
    }

    /// Cut-off ``fc`` [Hz].
    #[getter]
    fn cutoff_hz(&self) -> f64 {
        self.inner.cutoff_hz()
    }

    fn __repr__(&self) -> String {
        format!(
            "Differentiator(resolution={:?}, period={:?}, cutoff_hz={:?})",
            self.inner.resolution(),
            self.inner.period(),
            self.inner.cutoff_hz()
        )
    }
});
