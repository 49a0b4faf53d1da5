use numpy::{PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyType;

use crate::args::{n, Flag, Int, Real};
use crate::config::{section_from_py, section_to_py};
use crate::shared::{refuse_pickle, Shared};
use crate::BindResult;

use super::{empty, head, interruptible, stopped_error, with_slice, Array1};
use encoder_ctrl::config::estimator::{
    BackwardConfig, DifferentiatorConfig, EulerConfig, FixedConfig, FoawConfig, KalmanConfig,
    TrackingLoopConfig,
};
use encoder_ctrl::config::{Build, BuildContext, EstimatorConfig};
use encoder_ctrl::estimators::{
    BackwardDifference, Differentiator, Euler, FixedWindow, Foaw, KalmanFilter, TrackingLoop,
    VelocityEstimator,
};

mod sections;
pub(crate) use sections::{construct, fields_of, require_kind, wrong_kind};

type EstimateArrays<'py> = (Array1<'py, f64>, Array1<'py, i64>, Array1<'py, f64>);

/// A section's estimator, built alone at resolution `R` and period `T`;
/// errors name the constructor's parameter.
fn alone<S: Build>(section: S, resolution: f64, period: f64) -> BindResult<S::Output> {
    Ok(section.build(&BuildContext::for_estimator(resolution, period), "")?)
}

/// The methods every estimator class shares, generated for each core type
/// (`$kind`: the configuration kind it is built from).
macro_rules! estimator_methods {
    ($py_type:ident, $core:ty, $kind:literal, { $($extra:tt)* }) => {
        #[pymethods]
        impl $py_type {
            /// The configuration kind this class is built from
            /// (``EstimatorConfig.kind``).
            #[classattr]
            const KIND: &'static str = $kind;

            /// The estimator a section builds at ``resolution`` ``R`` [rad]
            /// and ``period`` ``T`` [s] (what the section does not hold).
            ///
            /// ``section`` is an :class:`~encoder_ctrl.EstimatorConfig` (or
            /// its dict) of this class's kind; another kind is refused naming
            /// ``estimator.kind``, a bad value naming its field
            /// (``estimator.max_steps: must be ...``).
            /// ``X.from_config(x.config(), resolution=x.resolution,
            /// period=x.period)`` behaves exactly as ``x`` did when built.
            #[classmethod]
            #[pyo3(signature = (section, *, resolution, period))]
            fn from_config<'py>(
                cls: &Bound<'py, PyType>,
                section: &Bound<'py, PyAny>,
                resolution: Real<n::resolution>,
                period: Real<n::period>,
            ) -> BindResult<Bound<'py, PyAny>> {
                const NAME: &str = stringify!($core);
                let (resolution, period) = (resolution.0, period.0);
                let config: EstimatorConfig = section_from_py(section, "estimator")?;
                require_kind(config.kind(), Self::KIND, NAME, "estimator")?;
                let built = config.build_alone(resolution, period, "estimator")?;
                let fields = fields_of(cls.py(), &built.config())?;
                construct::<Self>(cls.py(), (cls, resolution, period), &fields)
            }

            /// The :class:`~encoder_ctrl.EstimatorConfig` this estimator is
            /// built from, every choice of the build written out.
            fn config<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
                let config = self.inner.lock(py)?.config();
                section_to_py(py, "EstimatorConfig", &config)
            }

            /// Feed the next count ``c(k)``; returns the estimate [rad/s].
            fn update(&self, py: Python<'_>, count: Int<n::count>) -> BindResult<f64> {
                Ok(self.inner.lock(py)?.update(count.0))
            }

            /// Estimates of a 1-D int64 array of counts, equal to calling
            /// ``update`` on each element in turn (continuing from the present
            /// state). Returns ``(velocity, window, bound)`` arrays. Runs
            /// without the GIL; Ctrl-C stops it within a chunk, raising
            /// ``KeyboardInterrupt`` whose ``partial`` holds the arrays of the
            /// samples done (the state has advanced by exactly those).
            fn process<'py>(
                &self,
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
                    let mut held = self.inner.lock(py)?;
                    let inner: &mut $core = &mut held;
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
            fn reset(&self, py: Python<'_>) -> BindResult<()> {
                self.inner.lock(py)?.reset();
                Ok(())
            }

            /// The last estimate [rad/s] (0 before any sample).
            #[getter]
            fn velocity(&self, py: Python<'_>) -> BindResult<f64> {
                Ok(self.inner.lock(py)?.velocity())
            }

            /// Window ``j`` of the last estimate [samples]; 0 on the first sample.
            #[getter]
            fn window(&self, py: Python<'_>) -> BindResult<usize> {
                Ok(self.inner.lock(py)?.window())
            }

            /// Certified absolute error bound ``2R/(jT)`` of the last estimate
            /// [rad/s] (eq. 6); ``inf`` when ``j = 0``.
            #[getter]
            fn bound(&self, py: Python<'_>) -> BindResult<f64> {
                Ok(self.inner.lock(py)?.bound())
            }

            /// Encoder resolution ``R`` [rad].
            #[getter]
            fn resolution(&self, py: Python<'_>) -> BindResult<f64> {
                Ok(self.inner.lock(py)?.resolution())
            }

            /// Sampling period ``T`` [s].
            #[getter]
            fn period(&self, py: Python<'_>) -> BindResult<f64> {
                Ok(self.inner.lock(py)?.period())
            }

            /// A copy with the same state: it goes on exactly as this one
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
                Err(refuse_pickle(
                    stringify!($core),
                    concat!(stringify!($core), ".from_config(x.config(), resolution=x.resolution, period=x.period)"),
                ))
            }

            $($extra)*
        }

        $crate::shared::copied_with_state!(
            $py_type,
            "EstimatorConfig",
            "resolution" => |s| s.resolution(),
            "period" => |s| s.period(),
        );
    };
}

/// The paper's adaptive backward difference (section 2, steps 1-5, Fig. 1;
/// discrete rule of docs/method.rst, "Discrete-time semantics").
///
/// At sample ``k`` with ``h = min(k, max_steps)`` samples behind it, the
/// window ``j`` is the first in ``1..=h`` with ``|c(k) - c(k-j)| >= s`` or
/// ``j == h``, and ``vhat = (c(k) - c(k-j)) R / (j T)`` (eq. 5). Give exactly
/// one of ``rel_accuracy`` (``r``; then ``s = ceil(2/r)``) or ``min_pulses``
/// (``s``).
#[pyclass(
    name = "BackwardDifference",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PyBackwardDifference {
    pub(crate) inner: Shared<BackwardDifference>,
}

estimator_methods!(PyBackwardDifference, BackwardDifference, "backward", {
    #[new]
    #[pyo3(signature = (resolution, period, *, rel_accuracy=None, min_pulses=None, max_steps))]
    fn new(
        resolution: Real<n::resolution>,
        period: Real<n::period>,
        rel_accuracy: Option<Real<n::rel_accuracy>>,
        min_pulses: Option<Int<n::min_pulses>>,
        max_steps: Int<n::max_steps>,
    ) -> BindResult<Self> {
        let section = BackwardConfig::of_arguments(
            rel_accuracy.map(|r| r.0),
            min_pulses.map(|s| s.0),
            max_steps.0,
        )?;
        let inner = alone(section, resolution.0, period.0)?;
        Ok(PyBackwardDifference {
            inner: Shared::new("BackwardDifference", inner),
        })
    }

    /// Pulse threshold ``s`` that ends the backward search.
    #[getter]
    fn min_pulses(&self, py: Python<'_>) -> BindResult<u64> {
        Ok(self.inner.lock(py)?.min_pulses())
    }

    /// Largest window ``m`` [samples].
    #[getter]
    fn max_steps(&self, py: Python<'_>) -> BindResult<usize> {
        Ok(self.inner.lock(py)?.max_steps())
    }

    /// Guaranteed relative accuracy ``2/s`` when the search ends on the
    /// threshold (eq. 12).
    #[getter]
    fn rel_accuracy(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.rel_accuracy())
    }

    fn __repr__(&self, py: Python<'_>) -> BindResult<String> {
        let e = self.inner.lock(py)?;
        Ok(format!(
            "BackwardDifference(resolution={:?}, period={:?}, min_pulses={}, max_steps={})",
            e.resolution(),
            e.period(),
            e.min_pulses(),
            e.max_steps()
        ))
    }
});

/// One-step (Euler) difference ``(c(k) - c(k-1)) R / T``; outputs only
/// multiples of ``v_R = R/T`` (eq. 7).
#[pyclass(name = "Euler", module = "encoder_ctrl._core", subclass, frozen)]
pub struct PyEuler {
    pub(crate) inner: Shared<Euler>,
}

estimator_methods!(PyEuler, Euler, "euler", {
    #[new]
    fn new(resolution: Real<n::resolution>, period: Real<n::period>) -> BindResult<Self> {
        let inner = alone(EulerConfig {}, resolution.0, period.0)?;
        Ok(PyEuler {
            inner: Shared::new("Euler", inner),
        })
    }

    fn __repr__(&self, py: Python<'_>) -> BindResult<String> {
        let e = self.inner.lock(py)?;
        Ok(format!(
            "Euler(resolution={:?}, period={:?})",
            e.resolution(),
            e.period()
        ))
    }
});

/// Fixed ``steps``-step backward difference; ``min(k, steps)`` steps at start-up.
#[pyclass(name = "FixedWindow", module = "encoder_ctrl._core", subclass, frozen)]
pub struct PyFixedWindow {
    pub(crate) inner: Shared<FixedWindow>,
}

estimator_methods!(PyFixedWindow, FixedWindow, "fixed", {
    #[new]
    fn new(
        resolution: Real<n::resolution>,
        period: Real<n::period>,
        steps: Int<n::window_steps>,
    ) -> BindResult<Self> {
        let section = FixedConfig { steps: steps.0 };
        let inner = alone(section, resolution.0, period.0)?;
        Ok(PyFixedWindow {
            inner: Shared::new("FixedWindow", inner),
        })
    }

    /// Window ``n`` [samples].
    #[getter]
    fn steps(&self, py: Python<'_>) -> BindResult<usize> {
        Ok(self.inner.lock(py)?.steps())
    }

    fn __repr__(&self, py: Python<'_>) -> BindResult<String> {
        let e = self.inner.lock(py)?;
        Ok(format!(
            "FixedWindow(resolution={:?}, period={:?}, steps={})",
            e.resolution(),
            e.period(),
            e.steps()
        ))
    }
});

/// The motor drive's electronic differentiator (the velocity output the
/// paper compares against, Fig. 3):
/// ``v(k) = a v(k-1) + (1 - a) (theta(k) - theta(k-1)) / T``,
/// ``a = exp(-2 pi cutoff_hz T)``. No certified bound (``bound`` is ``inf``).
///
/// ``noise`` [rad/s], >= 0: the standard deviation of additive Gaussian
/// noise on the output (the drive's analogue output), ``v(k) + noise n(k)``
/// with ``n(k)`` standard normal, drawn from ``seed`` (reproducible; a
/// stream of its own, not the encoder's); the filter state stays
/// noise-free. ``reset()`` restarts the stream; 0 (the default) draws
/// nothing. ``from_config`` builds with seed 0 (a simulation draws from its
/// configuration's ``seed``).
#[pyclass(
    name = "Differentiator",
    module = "encoder_ctrl._core",
    subclass,
    frozen
)]
pub struct PyDifferentiator {
    pub(crate) inner: Shared<Differentiator>,
}

estimator_methods!(PyDifferentiator, Differentiator, "differentiator", {
    #[new]
    #[pyo3(signature = (
        resolution, period, cutoff_hz = Real::new(DifferentiatorConfig::default().cutoff_hz),
        noise = Real::new(DifferentiatorConfig::default().noise), seed = Int::new(0),
    ))]
    fn new(
        resolution: Real<n::resolution>,
        period: Real<n::period>,
        cutoff_hz: Real<n::cutoff_hz>,
        noise: Real<n::noise>,
        seed: Int<n::seed>,
    ) -> BindResult<Self> {
        let section = DifferentiatorConfig {
            cutoff_hz: cutoff_hz.0,
            noise: noise.0,
        };
        let inner = alone(section, resolution.0, period.0)?.reseeded(seed.0);
        Ok(PyDifferentiator {
            inner: Shared::new("Differentiator", inner),
        })
    }

    /// Cut-off ``fc`` [Hz].
    #[getter]
    fn cutoff_hz(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.cutoff_hz())
    }

    /// Standard deviation ``sigma`` [rad/s] of the additive Gaussian noise
    /// on the output (0: none).
    #[getter]
    fn noise(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.noise())
    }

    /// Seed of the output noise's stream.
    #[getter]
    fn seed(&self, py: Python<'_>) -> BindResult<i64> {
        Ok(self.inner.lock(py)?.seed())
    }

    fn __repr__(&self, py: Python<'_>) -> BindResult<String> {
        let e = self.inner.lock(py)?;
        let noise = if e.noise() > 0.0 {
            format!(", noise={:?}, seed={}", e.noise(), e.seed())
        } else {
            String::new()
        };
        Ok(format!(
            "Differentiator(resolution={:?}, period={:?}, cutoff_hz={:?}{noise})",
            e.resolution(),
            e.period(),
            e.cutoff_hz()
        ))
    }
});

/// First-order adaptive windowing, FOAW (Janabi-Sharifi, Hayward & Chen
/// 2000).
///
/// With ``h = min(k, max_steps)`` and ``D_j = c(k) - c(k-j)``, window ``n``
/// (``1..h``) has the slope ``b_n``: ``D_n / n`` for ``fit="end"``,
/// ``6 S_n / N_n`` for ``fit="best"`` (least squares over the ``n + 1``
/// samples, ``S_n = sum_l (n - 2l) c(k-l)``, ``N_n = n (n+1) (n+2)``). It is
/// accepted when every ``j < n`` has ``|D_j - b_n j| <= noise_band``; the
/// search stops at the first rejected ``n`` and the estimate is
/// ``b_n R / T`` of the last accepted one, whose ``n`` is ``window``. The
/// tests are decided on integers (``|n D_j - j D_n| <= n delta``), so no
/// rounding picks a window.
///
/// Parameters
/// ----------
/// resolution : float
///     Encoder resolution ``R`` [rad], > 0.
/// period : float
///     Sampling period ``T`` [s], > 0.
/// max_steps : int
///     Largest window ``m`` [samples], in ``[1, 2**20]``.
/// noise_band : float
///     Noise band ``delta`` [counts], finite, >= 0. Default 1, the
///     quantisation step.
/// fit : {"end", "best"}
///     The line through the window: through its two ends, or least squares.
///
/// Notes
/// -----
/// The slopes that keep the samples inside the band form an interval that
/// narrows as the window grows; keeping its two binding samples makes a
/// window ``O(1)`` and a sample ``O(window)``, at most ``O(m)``, ending at
/// the first rejected window. A standstill is ``O(1)``. Best-fit costs the
/// same order (``S_n`` is updated in ``O(1)`` per window; about twice the
/// time of end-fit), except that windows whose ``N_n delta`` rounds across
/// an integer are rescanned in ``O(n)`` beyond the range where the interval
/// decides them (from ``n = 262,145`` for ``delta = 1``, 7,533 for
/// ``delta = 0.7``). ``bound`` is ``2R/(nT)`` for end-fit (its estimate is
/// the ``n``-step backward difference, eq. 6) and ``inf`` for best-fit.
#[pyclass(name = "Foaw", module = "encoder_ctrl._core", subclass, frozen)]
pub struct PyFoaw {
    pub(crate) inner: Shared<Foaw>,
}

estimator_methods!(PyFoaw, Foaw, "foaw", {
    #[new]
    #[pyo3(signature = (
        resolution, period, max_steps,
        noise_band = Real::new(FoawConfig::default().noise_band),
        fit = FoawConfig::default().fit,
    ))]
    fn new(
        resolution: Real<n::resolution>,
        period: Real<n::period>,
        max_steps: Int<n::max_steps>,
        noise_band: Real<n::noise_band>,
        fit: String,
    ) -> BindResult<Self> {
        let section = FoawConfig {
            max_steps: max_steps.0,
            noise_band: noise_band.0,
            fit,
        };
        let inner = alone(section, resolution.0, period.0)?;
        Ok(PyFoaw {
            inner: Shared::new("Foaw", inner),
        })
    }

    /// Largest window ``m`` [samples].
    #[getter]
    fn max_steps(&self, py: Python<'_>) -> BindResult<usize> {
        Ok(self.inner.lock(py)?.max_steps())
    }

    /// Noise band ``delta`` [counts].
    #[getter]
    fn noise_band(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.noise_band())
    }

    /// ``"end"`` or ``"best"``.
    #[getter]
    fn fit(&self, py: Python<'_>) -> BindResult<&'static str> {
        Ok(self.inner.lock(py)?.fit().name())
    }

    fn __repr__(&self, py: Python<'_>) -> BindResult<String> {
        let e = self.inner.lock(py)?;
        Ok(format!(
            "Foaw(resolution={:?}, period={:?}, max_steps={}, noise_band={:?}, fit='{}')",
            e.resolution(),
            e.period(),
            e.max_steps(),
            e.noise_band(),
            e.fit().name()
        ))
    }
});

/// Kalman filter of the positions (Belanger 1992): constant
/// velocity driven by white-noise acceleration.
///
/// State ``x = (p, v)`` on ``theta(k) = (c(k) - c(0)) R``. At ``k = 0``:
/// ``x = (theta(0), 0)``, ``P = diag(r, p0)``. At ``k >= 1``:
/// ``x- = (p + T v, v)``, ``P- = F P F^T + q [[T^3/3, T^2/2], [T^2/2, T]]``,
/// ``e = theta(k) - p-``, ``S = P-_11 + r``, ``K = (P-_11, P-_21) / S``,
/// ``x = x- + K e``, ``P_ij = P-_ij - K_i P-_1j``. The estimate is ``v``.
///
/// Parameters
/// ----------
/// resolution : float
///     Encoder resolution ``R`` [rad], > 0.
/// period : float
///     Sampling period ``T`` [s], > 0.
/// accel_noise : float
///     Acceleration noise density ``q`` [rad^2/s^3], finite, > 0: the knob
///     (larger is faster and noisier). The lag it gives depends on the
///     resolution and the period: :func:`encoder_ctrl.suggest_kalman` gives
///     ``q`` for a joint and a delay budget (a configuration's default 1e-7
///     is sized for the paper's joint: 18 ms of lag there).
/// meas_var : float, optional
///     Measurement variance ``r`` [rad^2], > 0. Default ``R^2/12``, the
///     quantisation noise.
/// init_vel_var : float, optional
///     Initial velocity variance ``p0`` [rad^2/s^2], >= 0. Default ``(R/T)^2``.
///
/// Notes
/// -----
/// ``O(1)`` per sample. No certified bound (``bound`` is ``inf``);
/// ``window`` is 1 (0 on the first sample). ``steady_state_gains()`` gives
/// the equivalent alpha-beta filter, the limit of the gain.
#[pyclass(name = "KalmanFilter", module = "encoder_ctrl._core", subclass, frozen)]
pub struct PyKalmanFilter {
    pub(crate) inner: Shared<KalmanFilter>,
}

estimator_methods!(PyKalmanFilter, KalmanFilter, "kalman", {
    #[new]
    #[pyo3(signature = (resolution, period, accel_noise, meas_var = None, init_vel_var = None))]
    fn new(
        resolution: Real<n::resolution>,
        period: Real<n::period>,
        accel_noise: Real<n::accel_noise>,
        meas_var: Option<Real<n::meas_var>>,
        init_vel_var: Option<Real<n::init_vel_var>>,
    ) -> BindResult<Self> {
        let section = KalmanConfig {
            accel_noise: accel_noise.0,
            meas_var: meas_var.map(|v| v.0),
            init_vel_var: init_vel_var.map(|v| v.0),
        };
        let inner = alone(section, resolution.0, period.0)?;
        Ok(PyKalmanFilter {
            inner: Shared::new("KalmanFilter", inner),
        })
    }

    /// Acceleration noise density ``q`` [rad^2/s^3].
    #[getter]
    fn accel_noise(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.accel_noise())
    }

    /// Measurement variance ``r`` [rad^2] in use.
    #[getter]
    fn meas_var(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.meas_var())
    }

    /// Initial velocity variance ``p0`` [rad^2/s^2] in use.
    #[getter]
    fn init_vel_var(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.init_vel_var())
    }

    /// The covariance ``P`` after the last update, as ``((P11, P12), (P21, P22))``.
    #[getter]
    fn covariance(&self, py: Python<'_>) -> BindResult<((f64, f64), (f64, f64))> {
        let p = self.inner.lock(py)?.covariance();
        Ok(((p[0][0], p[0][1]), (p[1][0], p[1][1])))
    }

    /// ``(alpha, beta)`` of the equivalent alpha-beta filter: the
    /// steady-state gain is ``K = (alpha, beta / T)`` (from the filter's
    /// discrete algebraic Riccati equation).
    fn steady_state_gains(&self, py: Python<'_>) -> BindResult<(f64, f64)> {
        Ok(self.inner.lock(py)?.steady_state_gains())
    }

    fn __repr__(&self, py: Python<'_>) -> BindResult<String> {
        let e = self.inner.lock(py)?;
        Ok(format!(
            "KalmanFilter(resolution={:?}, period={:?}, accel_noise={:?}, meas_var={:?}, init_vel_var={:?})",
            e.resolution(),
            e.period(),
            e.accel_noise(),
            e.meas_var(),
            e.init_vel_var()
        ))
    }
});

/// The tracking loop (PLL) of ODrive and moteus firmware.
///
/// ``w = 2 pi bandwidth_hz``, ``kp = 2 w``, ``ki = w^2`` (critically
/// damped). At ``k = 0``: ``p = theta(0)``, ``v = 0``. At ``k >= 1``:
/// ``p- = p + T v``, ``e = theta(k) - p-``, ``p = p- + T kp e``,
/// ``v = v + T ki e``; with ``snap_to_zero``, ``v = 0`` when
/// ``|v| < 0.5 T ki R``. The estimate is ``v``.
///
/// Parameters
/// ----------
/// resolution : float
///     Encoder resolution ``R`` [rad], > 0.
/// period : float
///     Sampling period ``T`` [s], > 0.
/// bandwidth_hz : float
///     Loop bandwidth ``f_bw`` [Hz], > 0 and below the stability limit
///     ``(sqrt(2) - 1) / (pi T)`` (``w T < 2 (sqrt(2) - 1)``; 131.85 Hz at
///     1 kHz). A larger one raises ``ValueError`` stating the limit.
/// snap_to_zero : bool
///     ODrive's snap of small velocities to exactly 0. Default False.
///
/// Notes
/// -----
/// The loop is the alpha-beta filter with ``alpha = 2 w T`` and
/// ``beta = (w T)^2``; ``O(1)`` per sample. No certified bound (``bound``
/// is ``inf``); ``window`` is 1 (0 on the first sample).
#[pyclass(name = "TrackingLoop", module = "encoder_ctrl._core", subclass, frozen)]
pub struct PyTrackingLoop {
    pub(crate) inner: Shared<TrackingLoop>,
}

estimator_methods!(PyTrackingLoop, TrackingLoop, "tracking_loop", {
    #[new]
    #[pyo3(signature = (
        resolution, period, bandwidth_hz,
        snap_to_zero = Flag::new(TrackingLoopConfig::default().snap_to_zero),
    ))]
    fn new(
        resolution: Real<n::resolution>,
        period: Real<n::period>,
        bandwidth_hz: Real<n::bandwidth_hz>,
        snap_to_zero: Flag<n::snap_to_zero>,
    ) -> BindResult<Self> {
        let section = TrackingLoopConfig {
            bandwidth_hz: bandwidth_hz.0,
            snap_to_zero: snap_to_zero.0,
        };
        let inner = alone(section, resolution.0, period.0)?;
        Ok(PyTrackingLoop {
            inner: Shared::new("TrackingLoop", inner),
        })
    }

    /// Loop bandwidth ``f_bw`` [Hz].
    #[getter]
    fn bandwidth_hz(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.bandwidth_hz())
    }

    /// Whether small velocities snap to 0.
    #[getter]
    fn snap_to_zero(&self, py: Python<'_>) -> BindResult<bool> {
        Ok(self.inner.lock(py)?.snap_to_zero())
    }

    /// Proportional gain ``kp = 2 w`` [1/s].
    #[getter]
    fn kp(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.kp())
    }

    /// Integral gain ``ki = w^2`` [1/s^2].
    #[getter]
    fn ki(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.ki())
    }

    /// Largest stable bandwidth [Hz] at ``period``: ``(sqrt(2) - 1) / (pi period)``.
    #[staticmethod]
    fn max_bandwidth_hz(period: Real<n::period>) -> BindResult<f64> {
        Ok(TrackingLoop::checked_max_bandwidth_hz(period.0)?)
    }

    fn __repr__(&self, py: Python<'_>) -> BindResult<String> {
        let e = self.inner.lock(py)?;
        Ok(format!(
            "TrackingLoop(resolution={:?}, period={:?}, bandwidth_hz={:?}, snap_to_zero={})",
            e.resolution(),
            e.period(),
            e.bandwidth_hz(),
            if e.snap_to_zero() { "True" } else { "False" }
        ))
    }
});
