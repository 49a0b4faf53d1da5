"""Decomposition-based friction compensation and baselines (SPEC section 4).

Paper symbols (section 3 of Liu, Goldenberg & Zhang 2004):

* tracking errors ``e = q - q_ref``, ``edot = qd - qd_ref``,
  ``r = edot + lambda e`` (eq. 22-23);
* ``a = qdd_ref - 2 lambda edot - lambda^2 e`` and the model-based part
  ``tau0 = M a + Bb qd + (Fcb + Fsb exp(-Ftb qd^2)) sgn(qd)`` (eq. 24);
* the regressor ``Y(qd)`` of the linearised Stribeck term (eq. 16-18);
* adaptive ``u_pc = -kappa integral Y^T r`` (eq. 25), parametric robust
  ``u_pv`` with bounds ``rho_i`` and boundary layers ``eps_pi`` (eq. 26),
  non-parametric robust ``u_u`` with ``rho`` and ``eps`` (eq. 27);
* ``tau = tau0 + Y (u_pc + u_pv) + u_u`` (eq. 28-29).

Discrete semantics (SPEC section 6): the adaptive integral is the rectangle
rule including the present sample, ``I(k) = I(k-1) + T Y(v)^T r``, and an
optional torque limit clips ``tau``. ``sgn(0) = 0`` (eq. 14).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple, Protocol, cast

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core
from encoder_ctrl.preset import PAPER

__all__ = [
    "ControlTerms",
    "DecompositionController",
    "NominalController",
    "PDController",
]


class _Friction(Protocol):
    viscous: float
    coulomb: float
    static: float
    stribeck: float


class ControlTerms(NamedTuple):
    """The terms of the last decomposition update [N m]."""

    nominal: float
    """``tau0``, the model-based part (eq. 24)."""
    adaptive: float
    """``Y u_pc``, compensation of the constant uncertainty ``Pc`` (eq. 25)."""
    parametric_robust: float
    """``Y u_pv``, robust compensation of the variation ``Pv`` (eq. 26)."""
    nonparametric_robust: float
    """``u_u``, robust compensation of ``Fq`` (eq. 27)."""


def _coefficients(context: str, nominal: Any) -> tuple[float, float, float, float]:
    try:
        return (
            float(nominal.viscous),
            float(nominal.coulomb),
            float(nominal.static),
            float(nominal.stribeck),
        )
    except (AttributeError, TypeError, ValueError):
        raise TypeError(
            f"{context}: nominal must be a FrictionParams (viscous, coulomb, static, stribeck), "
            f"got {type(nominal).__name__}"
        ) from None


class DecompositionController(_core.DecompositionController):
    """The paper's adaptive + robust friction compensation (eq. 24-29).

    Parameters
    ----------
    inertia : float
        ``M`` [kg m^2], > 0 (eq. 13).
    nominal : FrictionParams
        The nominal friction ``Bb, Fcb, Fsb, Ftb`` the law is built on; the
        plant's true values may differ.
    period : float
        Control period ``T`` [s], > 0 (the adaptive integral's step).
    error_pole : float
        ``lambda`` [1/s], > 0 (eq. 23). Table 2: 200.
    adaptation_gain : float
        ``kappa`` >= 0 (eq. 25). Table 2: 160.
    boundary_layer : float
        ``eps`` > 0 of ``u_u`` (eq. 27). Table 2: 0.1.
    param_boundary_layers : sequence of 4 floats
        ``eps_p1..4`` > 0 of ``u_pv`` (eq. 26). Table 2: 0.05 each.
    nonparametric_bound : float
        ``rho`` [N m] >= 0, the bound of ``|Fq|`` (eq. 15). Default 1.0.
    param_variation_bounds : sequence of 4 floats, optional
        ``rho_1..4`` >= 0, bounds of the parameter variation ``Pv`` (eq. 21).
        Default: 10 % of the nominal magnitudes (SPEC section 7).
    torque_limit : float, optional
        Clip ``|tau|`` to this [N m] (> 0).
    adaptive : bool
        Include the adaptive term ``Y u_pc``.
    robust : bool
        Include the robust terms ``Y u_pv`` and ``u_u``.
    """

    _nominal: _Friction

    def __new__(
        cls,
        inertia: float,
        nominal: _Friction,
        period: float,
        *,
        error_pole: float = PAPER["error_pole"],
        adaptation_gain: float = PAPER["adaptation_gain"],
        boundary_layer: float = PAPER["boundary_layer"],
        param_boundary_layers: Sequence[float] = tuple(PAPER["param_boundary_layers"]),
        nonparametric_bound: float = PAPER["nonparametric_bound"],
        param_variation_bounds: Sequence[float] | None = None,
        torque_limit: float | None = None,
        adaptive: bool = True,
        robust: bool = True,
    ) -> DecompositionController:
        self = cast(
            DecompositionController,
            super().__new__(
                cls,
                inertia,
                *_coefficients("DecompositionController", nominal),
                period,
                error_pole=error_pole,
                adaptation_gain=adaptation_gain,
                boundary_layer=boundary_layer,
                param_boundary_layers=param_boundary_layers,
                nonparametric_bound=nonparametric_bound,
                param_variation_bounds=param_variation_bounds,
                torque_limit=torque_limit,
                adaptive=adaptive,
                robust=robust,
            ),
        )
        self._nominal = nominal
        return self

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    @property
    def nominal(self) -> _Friction:
        """The nominal friction the law was built on."""
        return self._nominal

    @property
    def terms(self) -> ControlTerms:
        """``(tau0, Y u_pc, Y u_pv, u_u)`` of the last update."""
        return ControlTerms(*super().terms)

    @property
    def adaptive_estimate(self) -> npt.NDArray[np.float64]:
        """``u_pc`` (eq. 25): the adaptive estimate of ``-Pc``, a 4-vector."""
        return super().adaptive_estimate


class PDController(_core.PDController):
    """Baseline: the same ``lambda``-based law with no friction terms, ``tau = M a``.

    Parameters
    ----------
    inertia : float
        ``M`` [kg m^2], > 0.
    error_pole : float
        ``lambda`` [1/s], > 0. Default: Table 2.
    torque_limit : float, optional
        Clip ``|tau|`` to this [N m].
    """


class NominalController(_core.NominalController):
    """Baseline: model-based friction feedforward alone, ``tau = tau0`` (eq. 24).

    Parameters
    ----------
    inertia : float
        ``M`` [kg m^2], > 0.
    nominal : FrictionParams
        Nominal friction ``Bb, Fcb, Fsb, Ftb``.
    error_pole : float
        ``lambda`` [1/s], > 0. Default: Table 2.
    torque_limit : float, optional
        Clip ``|tau|`` to this [N m].
    """

    _nominal: _Friction

    def __new__(
        cls,
        inertia: float,
        nominal: _Friction,
        *,
        error_pole: float = PAPER["error_pole"],
        torque_limit: float | None = None,
    ) -> NominalController:
        self = cast(
            NominalController,
            super().__new__(
                cls,
                inertia,
                *_coefficients("NominalController", nominal),
                error_pole=error_pole,
                torque_limit=torque_limit,
            ),
        )
        self._nominal = nominal
        return self

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    @property
    def nominal(self) -> _Friction:
        return self._nominal
