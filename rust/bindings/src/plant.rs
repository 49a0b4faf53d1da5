use numpy::{PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::args::Int;
use crate::BindResult;
use pyo3::types::PyType;

use super::{empty, head, interruptible, stopped_error, with_slice, Array1};
use encoder_ctrl::friction::{self, FrictionParams, Ripple};
use encoder_ctrl::plant::{FlexibleMode, Integrator, Plant, PlantOptions};
use encoder_ctrl::preset;

/// Hash of finite floats consistent with `==` (`-0.0` hashes as `0.0`).
fn hash_floats(values: &[f64]) -> u64 {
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
    fn new(viscous: f64, coulomb: f64, r#static: f64, stribeck: f64) -> BindResult<Self> {
        Ok(PyFrictionParams {
            inner: FrictionParams::new(viscous, coulomb, r#static, stribeck)?,
        })
    }

    /// Table 1 of the paper (read from the core preset).
    #[classmethod]
    fn paper<'py>(cls: &Bound<'py, PyType>) -> BindResult<Bound<'py, PyAny>> {
        let p = FrictionParams::paper();
        Ok(cls.call1((p.viscous(), p.coulomb(), p.static_friction(), p.stribeck()))?)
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

/// Unmodelled higher-order dynamics: a two-mass joint (SPEC section 6).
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
/// (SPEC section 7), read from the Rust core.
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
    fn new(link_fraction: f64, frequency_hz: f64, damping_ratio: f64) -> BindResult<Self> {
        Ok(PyFlexibleMode {
            inner: FlexibleMode::new(link_fraction, frequency_hz, damping_ratio)?,
        })
    }

    /// The project's vibration-experiment preset (SPEC section 7).
    #[classmethod]
    fn paper<'py>(cls: &Bound<'py, PyType>) -> BindResult<Bound<'py, PyAny>> {
        let f = FlexibleMode::paper();
        Ok(cls.call1((f.link_fraction(), f.frequency_hz(), f.damping_ratio()))?)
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
    params: PyRef<'py, PyFrictionParams>,
    ripple_amplitude: f64,
    ripple_period: f64,
    ripple_phase: f64,
) -> BindResult<Array1<'py, f64>> {
    let params = params.inner;
    let ripple = Ripple::new_in(
        "friction_torque",
        ripple_amplitude,
        ripple_period,
        ripple_phase,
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

/// The joint of eq. 13 with exact stick/slip (SPEC sections 3 and 6).
#[pyclass(name = "Plant", module = "encoder_ctrl._core", subclass)]
pub struct PyPlant {
    pub(crate) inner: Plant,
    friction_params: Py<PyFrictionParams>,
    flexible: Option<Py<PyFlexibleMode>>,
}

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (
        inertia,
        friction,
        *,
        ripple_amplitude = 0.0,
        ripple_period = preset::RIPPLE_PERIOD,
        ripple_phase = preset::RIPPLE_PHASE,
        integrator = preset::INTEGRATOR.name(),
        substeps = Int(preset::SUBSTEPS as i64),
        tolerance = preset::TOLERANCE,
        position = 0.0,
        velocity = 0.0,
        flexible = None,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        inertia: f64,
        friction: Bound<'_, PyFrictionParams>,
        ripple_amplitude: f64,
        ripple_period: f64,
        ripple_phase: f64,
        integrator: &str,
        substeps: Int,
        tolerance: f64,
        position: f64,
        velocity: f64,
        flexible: Option<Bound<'_, PyFlexibleMode>>,
    ) -> BindResult<Self> {
        let options = PlantOptions {
            ripple: Ripple::new_in("Plant", ripple_amplitude, ripple_period, ripple_phase)?,
            integrator: Integrator::from_name("Plant", integrator)?,
            substeps: substeps.0,
            tolerance,
            position,
            velocity,
            flexible: flexible.as_ref().map(|f| f.get().inner),
        };
        let inner = Plant::new(inertia, friction.get().inner, options)?;
        Ok(PyPlant {
            inner,
            friction_params: friction.unbind(),
            flexible: flexible.map(Bound::unbind),
        })
    }

    /// Hold ``torque`` [N m] over ``dt`` [s].
    fn step(&mut self, torque: f64, dt: f64) -> BindResult<()> {
        Ok(self.inner.step(torque, dt)?)
    }

    /// Hold each torque of a 1-D float64 array over ``dt`` in turn; returns
    /// ``(positions, velocities)`` after each interval. Runs without the GIL.
    fn simulate<'py>(
        &mut self,
        py: Python<'py>,
        torques: PyReadonlyArray1<'py, f64>,
        dt: f64,
    ) -> BindResult<(Array1<'py, f64>, Array1<'py, f64>)> {
        const CTX: &str = "Plant.simulate";
        let n = torques.len();
        let positions = empty::<f64>(py, CTX, n)?;
        let velocities = empty::<f64>(py, CTX, n)?;
        let (result, raised) = {
            let mut q = positions.try_readwrite()?;
            let mut v = velocities.try_readwrite()?;
            let (qs, vs) = (q.as_slice_mut()?, v.as_slice_mut()?);
            let plant = &mut self.inner;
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

    /// Put motor and link at ``position`` [rad] with ``velocity`` [rad/s].
    fn set_state(&mut self, position: f64, velocity: f64) -> BindResult<()> {
        Ok(self.inner.set_state(position, velocity)?)
    }

    /// Position ``q`` [rad] (motor side, where the encoder is).
    #[getter]
    fn position(&self) -> f64 {
        self.inner.position()
    }

    /// Velocity ``qd`` [rad/s] (motor side).
    #[getter]
    fn velocity(&self) -> f64 {
        self.inner.velocity()
    }

    /// Link position [rad] (the position for a rigid joint).
    #[getter]
    fn link_position(&self) -> f64 {
        self.inner.link_position()
    }

    /// Link velocity [rad/s] (the velocity for a rigid joint).
    #[getter]
    fn link_velocity(&self) -> f64 {
        self.inner.link_velocity()
    }

    /// True while the motor side is at rest and holding.
    #[getter]
    fn stuck(&self) -> bool {
        self.inner.stuck()
    }

    /// Friction torque [N m] acting on the motor side at the end of the last step.
    #[getter]
    fn friction(&self) -> f64 {
        self.inner.friction()
    }

    /// Spring and damper torque ``tau_s`` [N m] (0 for a rigid joint).
    #[getter]
    fn spring_torque(&self) -> f64 {
        self.inner.spring_torque()
    }

    /// Total inertia ``M`` [kg m^2].
    #[getter]
    fn inertia(&self) -> f64 {
        self.inner.inertia()
    }

    /// Motor-side inertia ``Jm`` [kg m^2] (``M`` for a rigid joint).
    #[getter]
    fn motor_inertia(&self) -> f64 {
        self.inner.motor_inertia()
    }

    /// Link inertia ``Jl`` [kg m^2] (0 for a rigid joint).
    #[getter]
    fn link_inertia(&self) -> f64 {
        self.inner.link_inertia()
    }

    /// Spring stiffness ``K`` [N m/rad] (0 for a rigid joint).
    #[getter]
    fn stiffness(&self) -> f64 {
        self.inner.stiffness()
    }

    /// Damper coefficient ``D`` [N m s/rad] (0 for a rigid joint).
    #[getter]
    fn damping(&self) -> f64 {
        self.inner.damping()
    }

    /// The friction coefficients given at construction.
    #[getter]
    fn friction_params(&self, py: Python<'_>) -> Py<PyFrictionParams> {
        self.friction_params.clone_ref(py)
    }

    /// The flexible mode given at construction, or ``None``.
    #[getter]
    fn flexible(&self, py: Python<'_>) -> Option<Py<PyFlexibleMode>> {
        self.flexible.as_ref().map(|f| f.clone_ref(py))
    }

    /// Position-dependent friction amplitude ``w`` [N m].
    #[getter]
    fn ripple_amplitude(&self) -> f64 {
        self.inner.ripple().amplitude()
    }

    /// Position-dependent friction period ``L`` [rad].
    #[getter]
    fn ripple_period(&self) -> f64 {
        self.inner.ripple().period()
    }

    /// Position-dependent friction phase ``phi`` [rad].
    #[getter]
    fn ripple_phase(&self) -> f64 {
        self.inner.ripple().phase()
    }

    /// The integrator: ``"taylor"`` or ``"rk4"``.
    #[getter]
    fn integrator(&self) -> &'static str {
        self.inner.integrator().name()
    }

    /// RK4 sub-steps per step (used with ``integrator="rk4"``).
    #[getter]
    fn substeps(&self) -> usize {
        self.inner.substeps()
    }

    /// Local error allowed per Taylor step [rad] (used with ``integrator="taylor"``).
    #[getter]
    fn tolerance(&self) -> f64 {
        self.inner.tolerance()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let p = &self.inner;
        let flex = match &self.flexible {
            Some(f) => f.get().__repr__(),
            None => "None".to_string(),
        };
        format!(
            "Plant(inertia={:?}, friction={}, ripple_amplitude={:?}, ripple_period={:?}, \
             ripple_phase={:?}, integrator={:?}, substeps={}, tolerance={:?}, flexible={}; \
             position={:?}, velocity={:?})",
            p.inertia(),
            self.friction_params.bind(py).get().__repr__(),
            p.ripple().amplitude(),
            p.ripple().period(),
            p.ripple().phase(),
            p.integrator().name(),
            p.substeps(),
            p.tolerance(),
            flex,
            p.position(),
            p.velocity()
        )
    }
}
