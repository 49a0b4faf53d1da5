use numpy::{PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::args::{n, Real};
use crate::shared::Shared;
use crate::BindResult;
use pyo3::types::PyType;

use super::{empty, head, interruptible, stopped_error, with_slice, Array1};
use crate::config::{section_from_py, section_to_py};
use encoder_ctrl::chunks::with_probe;
use encoder_ctrl::config::{FlexibleConfig, FrictionConfig, PlantConfig};
use encoder_ctrl::friction::{self, FrictionParams, Ripple};
use encoder_ctrl::plant::{FlexibleMode, Plant};

/// Hash of finite floats consistent with `==` (`-0.0` hashes as `0.0`).
pub(crate) fn hash_floats(values: &[f64]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for v in values {
        (v + 0.0).to_bits().hash(&mut h);
    }
    h.finish()
}

/// Friction coefficients of eq. 13 (immutable).
///
/// Parameters
/// ----------
/// viscous : float
///     Viscous coefficient ``B`` [N m s/rad], finite, >= 0.
/// coulomb : float
///     Coulomb friction ``Fc`` [N m], finite, >= 0.
/// static : float
///     Static friction ``Fs`` [N m], the breakaway excess over ``Fc``;
///     finite, >= 0. The breakaway torque is ``Fc + Fs``.
/// stribeck : float
///     Stribeck shape ``Ft`` [s^2/rad^2], finite, >= 0.
///
/// Notes
/// -----
/// ``FrictionParams.paper()`` gives Table 1 of the paper, read from the
/// preset in the Rust core (the project's single source of the numbers).
/// Instances compare equal when all four coefficients are equal.
#[pyclass(
    name = "FrictionParams",
    module = "encoder_ctrl._core",
    subclass,
    frozen,
    eq
)]
#[derive(PartialEq)]
pub struct PyFrictionParams {
    pub(crate) inner: FrictionParams,
}

#[pymethods]
impl PyFrictionParams {
    #[new]
    fn new(
        viscous: Real<n::viscous>,
        coulomb: Real<n::coulomb>,
        r#static: Real<n::static_friction>,
        stribeck: Real<n::stribeck>,
    ) -> BindResult<Self> {
        Ok(PyFrictionParams {
            inner: FrictionParams::new(viscous.0, coulomb.0, r#static.0, stribeck.0)?,
        })
    }

    /// Table 1 of the paper (read from the core preset).
    #[classmethod]
    fn paper<'py>(cls: &Bound<'py, PyType>) -> BindResult<Bound<'py, PyAny>> {
        let p = FrictionParams::paper();
        Ok(cls.call1((p.viscous(), p.coulomb(), p.static_friction(), p.stribeck()))?)
    }

    /// The coefficients a :class:`~encoder_ctrl.FrictionConfig` (or its dict)
    /// builds; errors name the field (``coulomb: must be ...``).
    #[classmethod]
    fn from_config<'py>(
        cls: &Bound<'py, PyType>,
        section: &Bound<'py, PyAny>,
    ) -> BindResult<Bound<'py, PyAny>> {
        let p = friction_from_section(section, "")?;
        Ok(cls.call1((p.viscous(), p.coulomb(), p.static_friction(), p.stribeck()))?)
    }

    /// The :class:`~encoder_ctrl.FrictionConfig` these coefficients are
    /// built from: ``FrictionParams.from_config(p.config()) == p``, and it
    /// goes wherever a configuration takes friction.
    fn config<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
        section_to_py(py, "FrictionConfig", &self.inner.config())
    }

    /// Viscous coefficient ``B`` [N m s/rad].
    #[getter]
    fn viscous(&self) -> f64 {
        self.inner.viscous()
    }

    /// Coulomb friction ``Fc`` [N m].
    #[getter]
    fn coulomb(&self) -> f64 {
        self.inner.coulomb()
    }

    /// Static (breakaway excess) friction ``Fs`` [N m].
    #[getter(r#static)]
    fn static_friction(&self) -> f64 {
        self.inner.static_friction()
    }

    /// Stribeck shape ``Ft`` [s^2/rad^2].
    #[getter]
    fn stribeck(&self) -> f64 {
        self.inner.stribeck()
    }

    /// Breakaway torque ``Fc + Fs`` [N m] (without position-dependent friction).
    #[getter]
    fn breakaway(&self) -> f64 {
        self.inner.breakaway()
    }

    fn __hash__(&self) -> u64 {
        let p = &self.inner;
        hash_floats(&[p.viscous(), p.coulomb(), p.static_friction(), p.stribeck()])
    }

    fn __getnewargs__(&self) -> (f64, f64, f64, f64) {
        let p = &self.inner;
        (p.viscous(), p.coulomb(), p.static_friction(), p.stribeck())
    }

    /// ``(type(p), p.__getnewargs__())``: pickle in any protocol.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> (Bound<'py, PyType>, (f64, f64, f64, f64)) {
        (slf.get_type(), slf.get().__getnewargs__())
    }

    fn __repr__(&self) -> String {
        let p = &self.inner;
        format!(
            "FrictionParams(viscous={:?}, coulomb={:?}, static={:?}, stribeck={:?})",
            p.viscous(),
            p.coulomb(),
            p.static_friction(),
            p.stribeck()
        )
    }
}

/// The static friction map of a friction section (a FrictionConfig or its
/// dict), errors at `path` (empty: named by field).
fn friction_from_section(section: &Bound<'_, PyAny>, path: &str) -> BindResult<FrictionParams> {
    let config: FrictionConfig = section_from_py(section, path)?;
    Ok(config.params(path)?)
}

/// A friction argument's static map: a FrictionParams, a LuGre (its static
/// map), or a FrictionConfig (or its dict) built by the core. Anything else
/// is a ``TypeError`` naming `name`.
pub(crate) fn friction_arg(obj: &Bound<'_, PyAny>, context: &str) -> BindResult<FrictionParams> {
    if let Ok(p) = obj.cast::<PyFrictionParams>() {
        return Ok(p.get().inner);
    }
    if let Ok(l) = obj.cast::<crate::lugre::PyLuGre>() {
        return Ok(*l.get().inner.static_map());
    }
    if obj.hasattr("to_dict")? {
        return friction_from_section(obj, "");
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "{context}: friction must be a FrictionParams or a FrictionConfig (or a LuGre), got {}",
        obj.get_type().name()?
    ))
    .into())
}

/// Unmodelled higher-order dynamics: a two-mass joint (docs/method.rst).
///
/// The inertia ``M`` splits into a motor side ``Jm = (1 - beta) M`` (encoder,
/// actuator torque and joint friction) and a link ``Jl = beta M``, joined by a
/// spring and damper ``tau_s = K (qm - ql) + D (qm_dot - ql_dot)`` with
/// ``K = Jl (2 pi f)^2`` and ``D = 2 zeta sqrt(K Jl)``. The total inertia is
/// unchanged.
///
/// Parameters
/// ----------
/// link_fraction : float
///     ``beta``, in ``(0, 1)``.
/// frequency_hz : float
///     Locked-rotor frequency ``f`` [Hz] (the link ringing while the motor
///     side is held), finite, > 0. The free-free frequency is
///     ``f / sqrt(1 - beta)`` (``free_frequency_hz``).
/// damping_ratio : float
///     ``zeta`` of the locked-rotor mode, finite, >= 0.
///
/// Notes
/// -----
/// ``FlexibleMode.paper()`` is the project's vibration-experiment preset
/// (the paper preset), read from the Rust core.
#[pyclass(
    name = "FlexibleMode",
    module = "encoder_ctrl._core",
    subclass,
    frozen,
    eq
)]
#[derive(PartialEq)]
pub struct PyFlexibleMode {
    pub(crate) inner: FlexibleMode,
}

#[pymethods]
impl PyFlexibleMode {
    #[new]
    fn new(
        link_fraction: Real<n::link_fraction>,
        frequency_hz: Real<n::frequency_hz>,
        damping_ratio: Real<n::damping_ratio>,
    ) -> BindResult<Self> {
        Ok(PyFlexibleMode {
            inner: FlexibleMode::new(link_fraction.0, frequency_hz.0, damping_ratio.0)?,
        })
    }

    /// The project's vibration-experiment preset (docs/method.rst).
    #[classmethod]
    fn paper<'py>(cls: &Bound<'py, PyType>) -> BindResult<Bound<'py, PyAny>> {
        let f = FlexibleMode::paper();
        Ok(cls.call1((f.link_fraction(), f.frequency_hz(), f.damping_ratio()))?)
    }

    /// The mode a :class:`~encoder_ctrl.FlexibleConfig` (or its dict) builds.
    #[classmethod]
    fn from_config<'py>(
        cls: &Bound<'py, PyType>,
        section: &Bound<'py, PyAny>,
    ) -> BindResult<Bound<'py, PyAny>> {
        let config: FlexibleConfig = section_from_py(section, "")?;
        let f = config.build("")?;
        Ok(cls.call1((f.link_fraction(), f.frequency_hz(), f.damping_ratio()))?)
    }

    /// The :class:`~encoder_ctrl.FlexibleConfig` this mode is built from.
    fn config<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
        section_to_py(py, "FlexibleConfig", &self.inner.config())
    }

    /// Link fraction ``beta`` of the total inertia, in (0, 1).
    #[getter]
    fn link_fraction(&self) -> f64 {
        self.inner.link_fraction()
    }

    /// Locked-rotor frequency ``f`` [Hz].
    #[getter]
    fn frequency_hz(&self) -> f64 {
        self.inner.frequency_hz()
    }

    /// Damping ratio ``zeta``.
    #[getter]
    fn damping_ratio(&self) -> f64 {
        self.inner.damping_ratio()
    }

    /// Free-free frequency ``f / sqrt(1 - beta)`` [Hz].
    #[getter]
    fn free_frequency_hz(&self) -> f64 {
        self.inner.free_frequency_hz()
    }

    fn __hash__(&self) -> u64 {
        let f = &self.inner;
        hash_floats(&[f.link_fraction(), f.frequency_hz(), f.damping_ratio()])
    }

    fn __getnewargs__(&self) -> (f64, f64, f64) {
        let f = &self.inner;
        (f.link_fraction(), f.frequency_hz(), f.damping_ratio())
    }

    /// ``(type(f), f.__getnewargs__())``: pickle in any protocol.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> (Bound<'py, PyType>, (f64, f64, f64)) {
        (slf.get_type(), slf.get().__getnewargs__())
    }

    fn __repr__(&self) -> String {
        let f = &self.inner;
        format!(
            "FlexibleMode(link_fraction={:?}, frequency_hz={:?}, damping_ratio={:?})",
            f.link_fraction(),
            f.frequency_hz(),
            f.damping_ratio()
        )
    }
}

/// Sliding friction torque of eq. 13 of 1-D float64 arrays of velocities and
/// positions (same length); 0 where the velocity is 0.
#[pyfunction]
#[pyo3(signature = (velocity, position, params, ripple_amplitude, ripple_period, ripple_phase))]
pub fn friction_torque<'py>(
    py: Python<'py>,
    velocity: PyReadonlyArray1<'py, f64>,
    position: PyReadonlyArray1<'py, f64>,
    params: &Bound<'py, PyAny>,
    ripple_amplitude: Real<n::ripple_amplitude>,
    ripple_period: Real<n::ripple_period>,
    ripple_phase: Real<n::ripple_phase>,
) -> BindResult<Array1<'py, f64>> {
    let params = friction_arg(params, "friction_torque")?;
    let ripple = Ripple::new_in(
        "friction_torque",
        ripple_amplitude.0,
        ripple_period.0,
        ripple_phase.0,
    )?;
    let out = empty::<f64>(py, "friction_torque", velocity.len())?;
    let (result, raised) = {
        let mut guard = out.try_readwrite()?;
        let slots = guard.as_slice_mut()?;
        with_slice(&velocity, |v| {
            with_slice(&position, |q| {
                interruptible(py, |keep_going| {
                    friction::friction_torque_into_with(v, q, &params, &ripple, slots, keep_going)
                })
            })
        })
    };
    match result {
        Ok(()) => Ok(out),
        Err(stopped) => Err(stopped_error(py, stopped, raised, |done| head(&out, done))),
    }
}

/// The joint of eq. 13 with exact stick/slip, built from its
/// :class:`~encoder_ctrl.PlantConfig` by the core.
///
/// Safe to share between threads: calls are serialised, a call waiting
/// (GIL released, Ctrl-C still heard) for the ``step()`` or ``simulate()``
/// in progress in another thread.
#[pyclass(name = "Plant", module = "encoder_ctrl._core", subclass, frozen)]
pub struct PyPlant {
    pub(crate) inner: Shared<Plant>,
}

#[pymethods]
impl PyPlant {
    /// The plant a :class:`~encoder_ctrl.PlantConfig` (or its dict)
    /// builds; errors name the parameter (``Plant: inertia must be ...``).
    #[new]
    fn new(config: &Bound<'_, PyAny>) -> BindResult<Self> {
        let config: PlantConfig = section_from_py(config, "")?;
        Ok(PyPlant {
            inner: Shared::new("Plant", config.build("")?),
        })
    }

    /// The plant a :class:`~encoder_ctrl.PlantConfig` (or its dict) builds.
    #[classmethod]
    fn from_config<'py>(
        cls: &Bound<'py, PyType>,
        section: &Bound<'py, PyAny>,
    ) -> BindResult<Bound<'py, PyAny>> {
        // ``Plant.__new__(cls, section)``: an instance of ``cls``, a Python
        // subclass too, built by the one constructor.
        let base = cls.py().get_type::<PyPlant>();
        Ok(base.call_method1("__new__", (cls, section))?)
    }

    /// The :class:`~encoder_ctrl.PlantConfig` this plant was built from (its
    /// initial state; the ripple amplitude in force):
    /// ``Plant.from_config(p.config())`` behaves exactly as ``p`` did.
    fn config<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
        let config = self.inner.lock(py)?.config();
        section_to_py(py, "PlantConfig", &config)
    }

    /// Hold ``torque`` [N m] over ``dt`` [s]. A long step (RK4 with at
    /// least 4096 sub-steps) runs without the GIL and Ctrl-C stops it
    /// midway, the plant left as before the step.
    fn step(&self, py: Python<'_>, torque: Real<n::torque>, dt: Real<n::dt>) -> BindResult<()> {
        let mut held = self.inner.lock(py)?;
        if !held.stops_midway() {
            return Ok(held.step(torque.0, dt.0)?);
        }
        let plant = &mut *held;
        let (result, raised) = interruptible(py, |keep_going| {
            with_probe(keep_going, || plant.step(torque.0, dt.0))
        });
        match (result, raised) {
            (Ok(()), _) => Ok(()),
            (Err(_), Some(raised)) => Err(raised.into()),
            (Err(e), None) => Err(e.into()),
        }
    }

    /// Hold each torque of a 1-D float64 array over ``dt`` in turn; returns
    /// ``(positions, velocities)`` after each interval. Runs without the GIL.
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        torques: PyReadonlyArray1<'py, f64>,
        dt: Real<n::dt>,
    ) -> BindResult<(Array1<'py, f64>, Array1<'py, f64>)> {
        let dt = dt.0;
        const CTX: &str = "Plant.simulate";
        let n = torques.len();
        let positions = empty::<f64>(py, CTX, n)?;
        let velocities = empty::<f64>(py, CTX, n)?;
        let (result, raised) = {
            let mut q = positions.try_readwrite()?;
            let mut v = velocities.try_readwrite()?;
            let (qs, vs) = (q.as_slice_mut()?, v.as_slice_mut()?);
            let mut held = self.inner.lock(py)?;
            let plant = &mut *held;
            with_slice(&torques, |t| {
                interruptible(py, |keep_going| {
                    plant.simulate_into_with(t, dt, qs, vs, keep_going)
                })
            })
        };
        match result {
            Ok(()) => Ok((positions, velocities)),
            Err(stopped) => Err(stopped_error(py, stopped, raised, |done| {
                Ok((head(&positions, done)?, head(&velocities, done)?)
                    .into_pyobject(py)?
                    .into_any())
            })),
        }
    }

    /// Put motor and link at ``position`` [rad] with ``velocity`` [rad/s]
    /// and the LuGre bristle deflection at ``bristle_deflection`` [rad]
    /// (within ``(Fc + Fs) / sigma0``; 0 under the static map).
    #[pyo3(signature = (position, velocity, bristle_deflection = Real::new(0.0)))]
    fn set_state(
        &self,
        py: Python<'_>,
        position: Real<n::position>,
        velocity: Real<n::velocity>,
        bristle_deflection: Real<n::bristle_deflection>,
    ) -> BindResult<()> {
        Ok(self
            .inner
            .lock(py)?
            .set_state_with(position.0, velocity.0, bristle_deflection.0)?)
    }

    /// The torque acting on the joint at the end of the last step [N m]: the
    /// output ``tau_a`` of the torque loop (``torque_bandwidth_hz``), the
    /// last commanded torque when the loop is ideal; 0 after ``set_state``.
    #[getter]
    fn applied_torque(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.applied_torque())
    }

    /// Bandwidth ``f`` [Hz] of the first-order torque loop, ``None`` when ideal.
    #[getter]
    fn torque_bandwidth_hz(&self, py: Python<'_>) -> BindResult<Option<f64>> {
        Ok(self.inner.lock(py)?.torque_bandwidth_hz())
    }

    /// Bristle deflection ``z`` [rad] of LuGre friction (0.0 under the static map).
    #[getter]
    fn bristle_deflection(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.bristle_deflection())
    }

    /// Position ``q`` [rad] (motor side, where the encoder is).
    #[getter]
    fn position(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.position())
    }

    /// Velocity ``qd`` [rad/s] (motor side).
    #[getter]
    fn velocity(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.velocity())
    }

    /// Link position [rad] (the position for a rigid joint).
    #[getter]
    fn link_position(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.link_position())
    }

    /// Link velocity [rad/s] (the velocity for a rigid joint).
    #[getter]
    fn link_velocity(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.link_velocity())
    }

    /// True while the motor side is at rest and holding.
    #[getter]
    fn stuck(&self, py: Python<'_>) -> BindResult<bool> {
        Ok(self.inner.lock(py)?.stuck())
    }

    /// Friction torque [N m] acting on the motor side at the end of the last step.
    #[getter]
    fn friction(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.friction())
    }

    /// Spring and damper torque ``tau_s`` [N m] (0 for a rigid joint).
    #[getter]
    fn spring_torque(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.spring_torque())
    }

    /// Total inertia ``M`` [kg m^2].
    #[getter]
    fn inertia(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.inertia())
    }

    /// Motor-side inertia ``Jm`` [kg m^2] (``M`` for a rigid joint).
    #[getter]
    fn motor_inertia(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.motor_inertia())
    }

    /// Link inertia ``Jl`` [kg m^2] (0 for a rigid joint).
    #[getter]
    fn link_inertia(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.link_inertia())
    }

    /// Spring stiffness ``K`` [N m/rad] (0 for a rigid joint).
    #[getter]
    fn stiffness(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.stiffness())
    }

    /// Damper coefficient ``D`` [N m s/rad] (0 for a rigid joint).
    #[getter]
    fn damping(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.damping())
    }

    /// The friction coefficients (the static map of the friction model).
    #[getter]
    fn friction_params(&self, py: Python<'_>) -> BindResult<PyFrictionParams> {
        Ok(PyFrictionParams {
            inner: *self.inner.lock(py)?.friction_params(),
        })
    }

    /// The flexible mode, or ``None``.
    #[getter]
    fn flexible(&self, py: Python<'_>) -> BindResult<Option<PyFlexibleMode>> {
        Ok(self
            .inner
            .lock(py)?
            .flexible()
            .map(|f| PyFlexibleMode { inner: *f }))
    }

    /// Position-dependent friction amplitude ``w`` [N m].
    #[getter]
    fn ripple_amplitude(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.ripple().amplitude())
    }

    /// Position-dependent friction period ``L`` [rad].
    #[getter]
    fn ripple_period(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.ripple().period())
    }

    /// Position-dependent friction phase ``phi`` [rad].
    #[getter]
    fn ripple_phase(&self, py: Python<'_>) -> BindResult<f64> {
        Ok(self.inner.lock(py)?.ripple().phase())
    }

    /// The integrator, an :class:`~encoder_ctrl.IntegratorConfig`
    /// (``kind`` ``"taylor"`` with ``tolerance``, or ``"rk4"`` with ``substeps``).
    #[getter]
    fn integrator<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
        let integrator = self.inner.lock(py)?.integrator().config();
        section_to_py(py, "IntegratorConfig", &integrator)
    }

    /// A copy with the same state (a Python subclass's attributes copied
    /// too): it goes on exactly as this plant would.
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
        Err(crate::shared::refuse_pickle(
            "Plant",
            "Plant.from_config(p.config())",
        ))
    }

    fn __repr__(&self, py: Python<'_>) -> BindResult<String> {
        let config = self.config(py)?.repr()?;
        let p = self.inner.lock(py)?;
        Ok(format!(
            "Plant.from_config({config}); position={:?}, velocity={:?}",
            p.position(),
            p.velocity()
        ))
    }
}

// A copy: a new plant of `slf`'s class from its configuration, given a
// copy of its state.
crate::shared::copied_with_state!(PyPlant, "PlantConfig");
