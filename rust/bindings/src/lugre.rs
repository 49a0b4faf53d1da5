use pyo3::prelude::*;
use pyo3::types::PyType;

use super::plant::{hash_floats, PyFrictionParams};
use crate::args::{n, Real};
use crate::config::{section_from_py, section_to_py};
use crate::BindResult;
use encoder_ctrl::config::{AnyFriction, FrictionConfig};
use encoder_ctrl::friction::{FrictionParams, LuGre, DEFAULT_BRISTLE_STIFFNESS};

/// LuGre dynamic friction (Canudas de Wit et al. 1995; docs/method.rst,
/// "Dynamic friction"), immutable.
///
/// One internal state, the bristle deflection ``z`` [rad]:
/// ``dz/dt = v - sigma0 |v| z / g(v)`` with the Stribeck curve
/// ``g(v) = Fc + Fs exp(-Ft v^2)``, and the friction torque
/// ``F = sigma0 z + sigma1 dz/dt + B v``. In steady sliding ``F`` is eq. 13's
/// map; at rest the joint deflects elastically (presliding) instead of
/// sticking exactly.
///
/// Parameters
/// ----------
/// viscous, coulomb, static, stribeck : float
///     ``B, Fc, Fs, Ft`` of eq. 13, as for :class:`FrictionParams` (finite,
///     >= 0; ``coulomb > 0`` unless ``stribeck == 0`` and ``static > 0``, so
///     that ``g(v)`` stays > 0).
/// bristle_stiffness : float, default 1e5
///     ``sigma0`` [N m/rad], finite, > 0.
/// bristle_damping : float or None, default None
///     ``sigma1`` [N m s/rad], finite, >= 0. ``None``: ``sqrt(sigma0 M)``
///     with the plant's inertia ``M`` (the bristle mode at half critical
///     damping), resolved when the plant is built.
///
/// Notes
/// -----
/// ``LuGre.paper()`` is Table 1 with ``sigma0 = 1e5`` and the default damping.
/// Accepted wherever friction is (``Plant(M, LuGre(...))``,
/// ``PlantConfig(friction=...)``); a controller given it as its nominal
/// model takes its static map.
#[pyclass(name = "LuGre", module = "encoder_ctrl._core", subclass, frozen, eq)]
#[derive(PartialEq)]
pub struct PyLuGre {
    pub(crate) inner: LuGre,
}

type Args = (f64, f64, f64, f64, f64, Option<f64>);

fn args(l: &LuGre) -> Args {
    let p = l.static_map();
    (
        p.viscous(),
        p.coulomb(),
        p.static_friction(),
        p.stribeck(),
        l.bristle_stiffness(),
        l.bristle_damping(),
    )
}

#[pymethods]
impl PyLuGre {
    #[new]
    #[pyo3(signature = (
        viscous,
        coulomb,
        r#static,
        stribeck,
        bristle_stiffness = Real::new(DEFAULT_BRISTLE_STIFFNESS),
        bristle_damping = None,
    ))]
    fn new(
        viscous: Real<n::viscous>,
        coulomb: Real<n::coulomb>,
        r#static: Real<n::static_friction>,
        stribeck: Real<n::stribeck>,
        bristle_stiffness: Real<n::bristle_stiffness>,
        bristle_damping: Option<Real<n::bristle_damping>>,
    ) -> BindResult<Self> {
        let map = FrictionParams::new(viscous.0, coulomb.0, r#static.0, stribeck.0)?;
        Ok(PyLuGre {
            inner: LuGre::new(map, bristle_stiffness.0, bristle_damping.map(|d| d.0))?,
        })
    }

    /// Table 1 of the paper with ``sigma0 = 1e5`` and the default damping.
    #[classmethod]
    fn paper<'py>(cls: &Bound<'py, PyType>) -> BindResult<Bound<'py, PyAny>> {
        let l = LuGre::new(FrictionParams::paper(), DEFAULT_BRISTLE_STIFFNESS, None)?;
        Ok(cls.call1(args(&l))?)
    }

    /// The model a :class:`~encoder_ctrl.FrictionConfig` of kind ``"lugre"``
    /// (or its dict) builds; errors name the field.
    #[classmethod]
    fn from_config<'py>(
        cls: &Bound<'py, PyType>,
        section: &Bound<'py, PyAny>,
    ) -> BindResult<Bound<'py, PyAny>> {
        let config: FrictionConfig = section_from_py(section, "")?;
        match config.build(&(), "")? {
            AnyFriction::LuGre(l) => Ok(cls.call1(args(&l))?),
            _ => Err(pyo3::exceptions::PyValueError::new_err(format!(
                "LuGre.from_config: kind must be 'lugre', got {:?}",
                config.kind()
            ))
            .into()),
        }
    }

    /// The :class:`~encoder_ctrl.FrictionConfig` (kind ``"lugre"``) this
    /// model is built from: ``LuGre.from_config(m.config()) == m``.
    fn config<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
        section_to_py(py, "FrictionConfig", &self.inner.config())
    }

    /// Viscous coefficient ``B`` [N m s/rad].
    #[getter]
    fn viscous(&self) -> f64 {
        self.inner.static_map().viscous()
    }

    /// Coulomb friction ``Fc`` [N m].
    #[getter]
    fn coulomb(&self) -> f64 {
        self.inner.static_map().coulomb()
    }

    /// Static (breakaway excess) friction ``Fs`` [N m].
    #[getter(r#static)]
    fn static_friction(&self) -> f64 {
        self.inner.static_map().static_friction()
    }

    /// Stribeck shape ``Ft`` [s^2/rad^2].
    #[getter]
    fn stribeck(&self) -> f64 {
        self.inner.static_map().stribeck()
    }

    /// Bristle stiffness ``sigma0`` [N m/rad].
    #[getter]
    fn bristle_stiffness(&self) -> f64 {
        self.inner.bristle_stiffness()
    }

    /// Bristle damping ``sigma1`` [N m s/rad], or ``None`` (the plant's
    /// ``sqrt(sigma0 M)``).
    #[getter]
    fn bristle_damping(&self) -> Option<f64> {
        self.inner.bristle_damping()
    }

    /// Breakaway torque of the static map, ``Fc + Fs`` [N m].
    #[getter]
    fn breakaway(&self) -> f64 {
        self.inner.static_map().breakaway()
    }

    /// The bound ``(Fc + Fs) / sigma0`` on ``|z|`` [rad].
    #[getter]
    fn deflection_bound(&self) -> f64 {
        self.inner.deflection_bound()
    }

    /// The static map of eq. 13 (the steady state), a :class:`FrictionParams`.
    #[getter]
    fn static_map(&self) -> PyFrictionParams {
        PyFrictionParams {
            inner: *self.inner.static_map(),
        }
    }

    fn __hash__(&self) -> u64 {
        let (b, fc, fs, ft, s0, s1) = args(&self.inner);
        hash_floats(&[b, fc, fs, ft, s0, s1.unwrap_or(f64::NAN)])
    }

    fn __getnewargs__(&self) -> Args {
        args(&self.inner)
    }

    fn __repr__(&self) -> String {
        let (b, fc, fs, ft, s0, s1) = args(&self.inner);
        let damping = s1.map_or("None".to_string(), |d| format!("{d:?}"));
        format!(
            "LuGre(viscous={b:?}, coulomb={fc:?}, static={fs:?}, stribeck={ft:?}, \
             bristle_stiffness={s0:?}, bristle_damping={damping})"
        )
    }
}
