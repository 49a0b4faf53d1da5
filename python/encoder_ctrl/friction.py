"""Joint friction of the paper's plant (eq. 13-15; docs/method.rst).

While sliding at velocity ``v != 0`` and position ``q`` the friction torque is

    ``F(q, v) = B v + (Fc + Fs exp(-Ft v^2)) sgn(v) + w sin(2 pi q / L + phi) sgn(v)``

(eq. 13, with ``Fq`` the position-dependent friction of docs/method.rst, "The
friction plant", ``|w| <= rho`` of eq. 15). At ``v = 0`` it is 0 (``sgn(0) = 0``,
eq. 14): at rest friction holds any torque up to ``Fc + Fs + w sin(2 pi q / L + phi)``,
and :class:`~encoder_ctrl.Plant` decides stick and slip with that bound.

:class:`LuGre` is the dynamic alternative (Canudas de Wit et al. 1995;
docs/method.rst, "Dynamic friction"): a bristle deflection ``z`` with
``dz/dt = v - sigma0 |v| z / g(v)``, ``g(v) = Fc + Fs exp(-Ft v^2)``, and
``F = sigma0 z + sigma1 dz/dt + B v``, whose steady state is the map above.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core
from encoder_ctrl._validation import as_positions
from encoder_ctrl.config import _ALL_KINDS, _signature_from_section

__all__ = ["FrictionParams", "LuGre", "friction_torque"]


# The compiled class itself, documented in the binding (rust/bindings/src/plant.rs):
# it is also what the compiled methods return (``DecompositionController.nominal``).
FrictionParams = _core.FrictionParams
# LuGre dynamic friction, compiled too (rust/bindings/src/lugre.rs).
LuGre = _core.LuGre
# help() shows the defaults of the core's "lugre" section.
_signature_from_section(LuGre, _ALL_KINDS["friction"]["lugre"]["default"])


def friction_torque(
    velocity: Any,
    params: FrictionParams,
    *,
    position: Any = 0.0,
    ripple: tuple[float, float, float] | None = None,
) -> float | npt.NDArray[np.float64]:
    """Sliding friction torque of eq. 13 [N m].

    ``B v + (Fc + Fs exp(-Ft v^2)) sgn(v) + w sin(2 pi q / L + phi) sgn(v)``;
    0 where ``v = 0`` (eq. 14: at rest the friction is whatever holds the
    joint, up to the friction at rest). Useful for feedforward cancellation.

    Parameters
    ----------
    velocity : float or array_like
        Velocity ``qd`` [rad/s], any shape; finite.
    params : FrictionParams, LuGre or FrictionConfig
        Coefficients ``B, Fc, Fs, Ft`` (a configuration section is built by
        the core; a LuGre model gives its static map, its steady state).
    position : float or array_like, default 0.0
        Position ``q`` [rad], broadcast against ``velocity``; only matters
        with ``ripple``.
    ripple : (float, float, float), optional
        Position-dependent friction ``(w, L, phi)``: amplitude [N m] with
        ``|w| < Fc`` (or 0), spatial period ``L > 0`` [rad], phase [rad]
        (docs/method.rst). ``None`` turns it off.

    Returns
    -------
    float or numpy.ndarray of float64
        A float for scalar inputs, else an array of the broadcast shape.

    Raises
    ------
    ValueError
        Non-finite input, or a ripple outside its range.
    TypeError
        Non-numeric input, ``params`` not a ``FrictionParams``.
    """
    if not isinstance(params, (_core.FrictionParams, _core.LuGre)) and not hasattr(
        params, "to_dict"
    ):
        raise TypeError(
            "friction_torque: params must be a FrictionParams or a FrictionConfig (or a LuGre), "
            f"got {type(params).__name__}"
        )
    if ripple is None:
        amplitude, period, phase = 0.0, 1.0, 0.0
    else:
        try:
            amplitude, period, phase = (float(x) for x in ripple)
        except (TypeError, ValueError) as exc:
            raise TypeError(
                "friction_torque: ripple must be None or a tuple (amplitude, period, phase) "
                f"of floats, got {ripple!r}"
            ) from exc
    v = as_positions(velocity, "friction_torque", "velocity").reshape(np.shape(velocity))
    q = as_positions(position, "friction_torque", "position").reshape(np.shape(position))
    try:
        v_b, q_b = np.broadcast_arrays(v, q)
    except ValueError as exc:
        raise ValueError(
            f"friction_torque: position must broadcast against velocity, got shapes "
            f"{q.shape} and {v.shape}"
        ) from exc
    shape = v_b.shape
    out = _core.friction_torque(
        np.ascontiguousarray(v_b).reshape(-1),
        np.ascontiguousarray(q_b).reshape(-1),
        params,
        amplitude,
        period,
        phase,
    )
    if shape == ():
        return float(out[0])
    return out.reshape(shape)
