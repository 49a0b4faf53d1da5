"""Decomposition-based friction compensation and baselines (section 3 of the paper).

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

Discrete semantics (docs/method.rst): the adaptive integral is the rectangle
rule including the present sample, ``I(k) = I(k-1) + T Y(v)^T r``, and an
optional torque limit clips ``tau``. ``sgn(0) = 0`` (eq. 14).

Each law is built from its configuration section by the core:
``X.from_config(ControllerConfig(kind=X.KIND, ...), period=T)`` (with
``inertia=``/``friction=`` for the plant's model where the section leaves its
own unset), and ``x.config()`` gives the section back with the model written
out. The direct constructors build the same section from their arguments;
:class:`~encoder_ctrl.ControllerConfig` is the one declaration of the gains
and their defaults.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core

__all__ = [
    "ControlTerms",
    "DecompositionController",
    "NominalController",
    "PDController",
]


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


class DecompositionController(_core.DecompositionController):
    """The paper's adaptive + robust friction compensation (eq. 24-29).

    Parameters
    ----------
    inertia : float
        ``M`` [kg m^2], > 0 (eq. 13).
    nominal : FrictionParams or FrictionConfig
        The nominal friction ``Bb, Fcb, Fsb, Ftb`` the law is built on; the
        plant's true values may differ.
    period : float
        Control period ``T`` [s], > 0 (the adaptive integral's step).
    error_pole : float
        ``lambda`` [1/s], > 0 (eq. 23). Default: Table 2.
    adaptation_gain : float
        ``kappa`` >= 0 (eq. 25). Default: Table 2.
    boundary_layer : float
        ``eps`` > 0 of ``u_u`` (eq. 27). Default: Table 2.
    param_boundary_layers : sequence of 4 floats
        ``eps_p1..4`` > 0 of ``u_pv`` (eq. 26). Default: Table 2.
    nonparametric_bound : float
        ``rho`` [N m] >= 0, the bound of ``|Fq|`` (eq. 15). Default: the
        paper preset.
    param_variation_bounds : sequence of 4 floats, optional
        ``rho_1..4`` >= 0, bounds of the parameter variation ``Pv`` (eq. 21).
        Default: 10 % of the nominal magnitudes (the paper preset).
    torque_limit : float, optional
        Clip ``|tau|`` to this [N m] (> 0).
    adaptive : bool
        Include the adaptive term ``Y u_pc``.
    robust : bool
        Include the robust terms ``Y u_pv`` and ``u_u``.

    Notes
    -----
    The defaults are those of ``ControllerConfig(kind="decomposition")``;
    ``DecompositionController.from_config(c.config(), period=T)`` behaves
    exactly as ``c`` did when built.
    """

    @property
    def terms(self) -> ControlTerms:
        """``(tau0, Y u_pc, Y u_pv, u_u)`` of the last update."""
        return ControlTerms(*super().terms)

    @property
    def adaptive_estimate(self) -> npt.NDArray[np.float64]:
        """``u_pc`` (eq. 25): the adaptive estimate of ``-Pc``, a 4-vector."""
        return super().adaptive_estimate


# The baselines add nothing to the compiled classes: they are those classes,
# documented in the binding (rust/bindings/src/controllers.rs).
PDController = _core.PDController
NominalController = _core.NominalController
