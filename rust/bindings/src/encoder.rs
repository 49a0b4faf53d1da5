use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;

use pyo3::types::PyType;

use crate::args::{n, Int, Real};
use crate::config::{section_from_py, section_to_py};
use crate::estimators::{construct, fields_of};
use crate::BindResult;

use super::{empty, head, interruptible, stopped_error, with_slice, Array1};
use encoder_ctrl::config::EncoderConfig;
use encoder_ctrl::encoder::{self, Encoder};

/// Incremental encoder (eq. 1 and Remark 3 of the paper; docs/method.rst).
///
/// Edge ``i`` sits at ``(i + phase + d_i) * R`` with resolution
/// ``R = 2*pi/pulses_per_rev`` (eq. 1) and ``d_i`` in
/// ``[-edge_tolerance, edge_tolerance)``, a pure function of ``(seed, i)``.
/// The count of a position is the index of the last edge at or below it.
#[pyclass(name = "Encoder", module = "encoder_ctrl._core", subclass, frozen)]
pub struct PyEncoder {
    pub(crate) inner: Encoder,
}

#[pymethods]
impl PyEncoder {
    #[new]
    #[pyo3(signature = (
        pulses_per_rev, *,
        phase = Real::new(EncoderConfig::default().phase),
        edge_tolerance = Real::new(EncoderConfig::default().edge_tolerance),
        seed = Int::new(0),
    ))]
    fn new(
        pulses_per_rev: Int<n::pulses_per_rev>,
        phase: Real<n::phase>,
        edge_tolerance: Real<n::edge_tolerance>,
        seed: Int<n::seed>,
    ) -> BindResult<Self> {
        let (seed, phase, edge_tolerance) = (seed.0, phase.0, edge_tolerance.0);
        // Built from its section; built directly (an empty path), its errors
        // name the parameter (``Encoder: pulses_per_rev must be ...``).
        let section = EncoderConfig {
            pulses_per_rev: pulses_per_rev.0,
            phase,
            edge_tolerance,
        };
        Ok(PyEncoder {
            inner: section.build(seed, "")?,
        })
    }

    /// The encoder an :class:`~encoder_ctrl.EncoderConfig` (or its dict)
    /// builds with the edge errors of ``seed`` (the configuration's seed);
    /// a bad value is refused naming its field (``encoder.phase``).
    /// ``Encoder.from_config(e.config(), seed=e.seed)`` has the same edges.
    #[classmethod]
    #[pyo3(signature = (section, *, seed = Int::new(0)))]
    fn from_config<'py>(
        cls: &Bound<'py, PyType>,
        section: &Bound<'py, PyAny>,
        seed: Int<n::seed>,
    ) -> BindResult<Bound<'py, PyAny>> {
        let (py, seed) = (cls.py(), seed.0);
        let config: EncoderConfig = section_from_py(section, "encoder")?;
        let fields = fields_of(py, &config.build(seed, "encoder")?.config())?;
        fields.set_item("seed", seed)?;
        construct::<Self>(py, (cls,), &fields)
    }

    /// The :class:`~encoder_ctrl.EncoderConfig` this encoder is built from
    /// (its ``seed`` is the configuration's).
    fn config<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
        section_to_py(py, "EncoderConfig", &self.inner.config())
    }

    /// Pulses per revolution ``N``.
    #[getter]
    fn pulses_per_rev(&self) -> u64 {
        self.inner.pulses_per_rev()
    }

    /// Resolution ``R = 2*pi/N`` [rad] (eq. 1).
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.resolution()
    }

    /// Effective resolution ``R_w = (1 + 2*edge_tolerance) R`` [rad] (Remark 3).
    #[getter]
    fn effective_resolution(&self) -> f64 {
        self.inner.effective_resolution()
    }

    /// Offset of edge 0 [counts], in ``[0, 1)``.
    #[getter]
    fn phase(&self) -> f64 {
        self.inner.phase()
    }

    /// Bound of each edge's error [counts], in ``[0, 0.5)`` (Remark 3).
    #[getter]
    fn edge_tolerance(&self) -> f64 {
        self.inner.edge_tolerance()
    }

    /// The seed of the edge errors.
    #[getter]
    fn seed(&self) -> i64 {
        self.inner.seed()
    }

    /// Position [rad] of edge ``index``: ``(index + phase + d_index) R``.
    fn edge_position(&self, index: Int<n::index>) -> f64 {
        self.inner.edge_position(index.0)
    }

    /// Count of one position [rad].
    fn count(&self, position: Real<n::position>) -> BindResult<i64> {
        Ok(self.inner.count(position.0)?)
    }

    /// Counts of a 1-D float64 array of positions [rad].
    fn counts<'py>(
        &self,
        py: Python<'py>,
        positions: PyReadonlyArray1<'py, f64>,
    ) -> BindResult<Array1<'py, i64>> {
        // Written in place into a numpy-allocated array (huge pages), with
        // the GIL released; Ctrl-C stops it between chunks.
        let out = empty::<i64>(py, "Encoder.counts", positions.len())?;
        let (result, raised) = {
            let mut guard = out.try_readwrite()?;
            let slots = guard.as_slice_mut()?;
            let enc = &self.inner;
            with_slice(&positions, |q| {
                interruptible(py, |keep_going| enc.count_into_with(q, slots, keep_going))
            })
        };
        match result {
            Ok(()) => Ok(out),
            Err(stopped) => Err(stopped_error(py, stopped, raised, |done| head(&out, done))),
        }
    }

    /// ``(functools.partial(type(e), phase=..., edge_tolerance=..., seed=...),
    /// (pulses_per_rev,))``: what pickle (any protocol) and ``copy`` rebuild
    /// the encoder from (it has no other state).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> BindResult<(Bound<'py, PyAny>, (u64,))> {
        let py = slf.py();
        let e = &slf.get().inner;
        let kwargs = pyo3::types::PyDict::new(py);
        kwargs.set_item("phase", e.phase())?;
        kwargs.set_item("edge_tolerance", e.edge_tolerance())?;
        kwargs.set_item("seed", e.seed())?;
        let rebuild = py
            .import("functools")?
            .getattr("partial")?
            .call((slf.get_type(),), Some(&kwargs))?;
        Ok((rebuild, (e.pulses_per_rev(),)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Encoder(pulses_per_rev={}, phase={:?}, edge_tolerance={:?}, seed={})",
            self.inner.pulses_per_rev(),
            self.inner.phase(),
            self.inner.edge_tolerance(),
            self.inner.seed()
        )
    }
}

/// Unwrap readings of a wrapping ``bits``-bit counter (8, 16 or 32; signed
/// or unsigned) into continuous 64-bit counts. Assumes less than half a wrap
/// between consecutive samples; the first reading is kept.
#[pyfunction]
pub fn unwrap_counts<'py>(
    py: Python<'py>,
    raw: PyReadonlyArray1<'py, i64>,
    bits: Int<n::bits>,
) -> BindResult<Array1<'py, i64>> {
    let bits = bits.0;
    let (result, raised) = with_slice(&raw, |r| {
        interruptible(py, |keep_going| {
            encoder::unwrap_counts_with(r, bits, keep_going)
        })
    });
    match result {
        Ok(out) => Ok(out.into_pyarray(py)),
        Err(stopped) => Err(stopped_error(py, stopped, raised, |_| {
            Ok(py.None().into_bound(py))
        })),
    }
}
