"""The single joint of the paper (eq. 13) with exact stick and slip.

The joint obeys eq. 13,

    ``M qdd + B qd + (Fc + Fs exp(-Ft qd^2)) sgn(qd) + Fq(q, qd) = tau``,

with ``Fq = w sin(2 pi q / L + phi) sgn(qd)`` (docs/method.rst, "The friction plant";
``|w| <= rho`` of eq. 15), simulated in Rust with the discrete-time semantics of
docs/method.rst: the torque is held over each step (zero-order hold) and, while sliding,
integrated by the error-controlled Taylor series (integrator kind
``"taylor"``, the default: one step per period while the motion is smooth,
local error below ``tolerance``) or by classical RK4 on ``substeps`` equal
sub-steps (kind ``"rk4"``); a velocity sign change inside a step is
located (regula falsi), never stepped over; at zero velocity the joint
sticks while the torque it must hold is within the friction at rest
``Fc + Fs + w sin(2 pi q / L + phi)`` and slips in the direction of the net
torque otherwise. While stuck, position and
velocity are exactly constant.

Under LuGre friction (:class:`~encoder_ctrl.LuGre`, docs/method.rst, "Dynamic
friction") the joint has no stuck mode: the bristle deflection ``z``
(``Plant.bristle_deflection``) is a state integrated with the motion by an
error-controlled Rosenbrock method (RODAS4, local error below the
integrator's ``tolerance``), reversals located as above.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core
from encoder_ctrl.config import PlantConfig

__all__ = ["FlexibleMode", "Plant"]


# The compiled class itself, documented in the binding (rust/bindings/src/plant.rs).
FlexibleMode = _core.FlexibleMode


class Plant(_core.Plant):
    """Direct-drive joint of eq. 13 with exact stick, breakaway and reversal.

    ``Plant(inertia, friction, **fields)`` is
    ``Plant.from_config(PlantConfig(inertia=inertia, friction=friction, **fields))``:
    the parameters are the fields of :class:`~encoder_ctrl.PlantConfig`,
    with its defaults, and the core builds the plant from that section.
    ``plant.config()`` gives the section back.

    Parameters
    ----------
    inertia : float
        ``M`` [kg m^2], finite, > 0.
    friction : FrictionParams, LuGre or FrictionConfig
        The friction model; ``B, Fc, Fs, Ft`` of eq. 13 for the static kind,
        and the bristle stiffness and damping for the ``"lugre"`` kind (which
        needs the ``"taylor"`` integrator kind: its ``tolerance`` bounds the
        local error of the LuGre integrator).
    ripple_amplitude : float or None, default None
        ``w`` [N m] of the position-dependent friction
        ``w sin(2 pi q / L + phi) sgn(qd)``; 0 (off) or ``|w| < Fc``, so the
        friction never changes sign. ``None``: the paper's 0.1 N m when the
        friction is Table 1's, else 0 (as in ``PlantConfig``).
    ripple_period : float, default preset ``L``
        Spatial period ``L`` [rad], > 0.
    ripple_phase : float, default preset ``phi``
        Phase ``phi`` [rad].
    integrator : IntegratorConfig or {"taylor", "rk4"}, default ``"taylor"``
        ``IntegratorConfig(kind="taylor", tolerance=...)``: error-controlled
        Taylor series, one step per period while the motion is smooth, local
        error below ``tolerance`` [rad] in ``[1e-16, 1e-6]`` (``None``, the
        default: the friction kind's, 1e-13 for the static map and 2e-10 for
        LuGre, docs/method.rst; ``Plant.integrator`` says the one in force);
        ``IntegratorConfig(kind="rk4", substeps=...)``: classical RK4 on
        ``substeps >= 1`` sub-steps (docs/method.rst, discrete-time
        semantics). A bare name takes that kind's defaults.
    position, velocity : float, default 0.0
        Initial state [rad, rad/s] (motor and link, spring relaxed).
    flexible : FlexibleMode or FlexibleConfig, optional
        Two-mass joint; ``None`` (default) is the rigid joint of eq. 13.
    torque_bandwidth_hz : float or None, default None
        Bandwidth ``f`` [Hz], > 0, of a first-order current (torque) loop
        ``d tau_a/dt = 2 pi f (tau_c - tau_a)`` between the torque given to
        ``step`` (held over the step) and the torque acting on the joint;
        ``None`` is ideal (docs/method.rst, "Drive model").

    Attributes
    ----------
    position, velocity : float
        Motor-side state ``q`` [rad], ``qd`` [rad/s] (where the encoder is).
    link_position, link_velocity : float
        Link state (equal to the above for a rigid joint).
    stuck : bool
        True when the motor side is at zero velocity and holding: the net
        torque (actuator, plus spring and damper when flexible) of the last
        step is within the friction at rest.
    friction : float
        Friction torque on the motor side at the end of the last step [N m],
        with the sign it has in eq. 13: the sliding friction while moving, the
        holding torque while stuck.
    spring_torque : float
        ``tau_s`` [N m] (0 for a rigid joint).
    bristle_deflection : float
        LuGre bristle deflection ``z`` [rad] (0.0 under the static map);
        ``set_state(position, velocity, bristle_deflection=...)`` sets it.
    applied_torque : float
        The torque acting on the joint at the end of the last step [N m]:
        the torque loop's output, the last command when the loop is ideal;
        0 after ``set_state``.

    Notes
    -----
    Sliding, Taylor integrator: the Taylor series of the motion with
    ``sgn(qd)`` frozen, from the recurrences of automatic differentiation
    (no transcendental inside a step); terms are added until the last two
    velocity terms times the step are below ``tolerance``, else the step is
    shortened. A velocity sign change is looked for on the step's velocity
    polynomial (8 samples when a bound does not rule it out) and located by
    the Illinois regula falsi to the same tolerances as under RK4. No step
    limit with a flexible mode: the error control shortens the steps.

    Sliding, RK4 integrator: classical RK4 with ``sgn(qd)`` frozen over
    the sub-step. If the
    velocity changes sign inside a sub-step (end or RK4 stages), the instant is
    found by the Illinois regula falsi on the sub-step length, to ``1e-12`` of
    the velocity change or ``1e-12`` of the sub-step; the joint is put there at
    exactly zero velocity and the stick/slip rule decides what follows. With a
    flexible mode the motor side may stick while the link rings; the breakaway
    instant, where ``|tau - tau_s|`` first exceeds the friction at rest, is
    located the same way. Explicit RK4 is stable on the spring only for short
    sub-steps, so with a flexible mode a step must satisfy
    ``2 pi free_frequency_hz dt / substeps <= 2`` (else ``ValueError``).

    The stages share transcendentals: ``exp(-Ft qd^2)`` and the ripple's
    ``sin`` come from the previous stage by short series (Stribeck factor)
    and rotations (ripple angle) that are exact to rounding where they are
    used, libm elsewhere; one ``sin_cos`` per sub-step at most.
    """

    def __new__(cls, inertia: float, friction: Any, **fields: Any) -> Plant:
        try:
            config = PlantConfig(inertia=inertia, friction=friction, **fields)
        except TypeError as err:  # an unknown keyword
            raise TypeError(f"Plant: {err}") from None
        return super().__new__(cls, config)

    def __init__(self, inertia: float, friction: Any, **fields: Any) -> None:
        pass

    def simulate(
        self, torques: Any, dt: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Hold each torque over ``dt`` in turn (zero-order hold).

        Parameters
        ----------
        torques : array_like of float
            One-dimensional torques ``tau`` [N m], all finite.
        dt : float
            Step length [s], finite, > 0.

        Returns
        -------
        positions, velocities : numpy.ndarray of float64
            Motor-side state after each interval. Runs entirely in Rust with
            the GIL released. Bad input leaves the plant untouched.
        """
        arr = np.asarray(torques)
        if arr.dtype.kind not in "fiu":
            raise TypeError(
                f"Plant.simulate: torques must be an array of real numbers, got dtype {arr.dtype}"
            )
        if arr.ndim != 1:
            raise ValueError(
                f"Plant.simulate: torques must be one-dimensional, got shape {arr.shape}"
            )
        return super().simulate(np.ascontiguousarray(arr, dtype=np.float64), dt)


def _plant_signature() -> Any:
    """``Plant(inertia, friction, *, <the other fields of PlantConfig>)`` with
    the section's defaults, for ``help()``."""
    import dataclasses
    import inspect

    P = inspect.Parameter
    defaults = PlantConfig()
    params = [P("inertia", P.POSITIONAL_OR_KEYWORD), P("friction", P.POSITIONAL_OR_KEYWORD)]
    for f in dataclasses.fields(PlantConfig):
        if f.name not in ("inertia", "friction"):
            params.append(P(f.name, P.KEYWORD_ONLY, default=getattr(defaults, f.name)))
    return inspect.Signature(params)


Plant.__signature__ = _plant_signature()  # type: ignore[attr-defined]
