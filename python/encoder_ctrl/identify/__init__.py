"""Friction identification: from a joint's data to the controller's nominal parameters.

The decomposition controller needs the nominal ``M, B, Fc, Fs, Ft`` of the
joint it drives (the paper's section 3, ``docs/method.rst``); the paper
identified them off line
(Table 1). This package runs the identification experiments on the simulated
joint (:func:`run_experiments`) and fits the models to data from any joint:

* :func:`fit_friction`: the static map of eq. 13,
  ``tau(v) = B v + (Fc + Fs exp(-Ft v^2)) sgn(v)``, by bounded robust least
  squares with standard errors from the Jacobian, per direction on request;
* :func:`fit_ripple`: the position-dependent friction ``w sin(2 pi q/L + phi)``;
* :func:`fit_inertia`: ``M`` from the response to torque steps while sliding;
* :func:`fit_presliding`: the LuGre bristle stiffness and damping from torque
  experiments at rest (a slow sine and a square wave below breakaway).

``Identification.apply(config)`` puts the identified controller model
(``controller.nominal``, ``controller.inertia``) into a configuration of your
own, keeping the rest of it; ``FrictionFit.to_toml()`` writes
``[controller]`` / ``[controller.nominal]``, which ``SimConfig.from_toml``
loads. The experiments' speeds are in rad/s, from the joint (its encoder,
period, torque limit and friction scale); see ``docs/guide/identification.rst``.
The fits run on scipy, imported when a fit runs.

Example::

    from encoder_ctrl.identify import run_experiments
    ident = run_experiments().fit()
    print(ident.report())
    config = ident.apply(SimConfig.paper())
"""

from __future__ import annotations

from encoder_ctrl.identify._common import IdentificationWarning
from encoder_ctrl.identify.dynamics import InertiaFit, RippleFit, fit_inertia, fit_ripple
from encoder_ctrl.identify.experiments import IdentificationData, run_experiments
from encoder_ctrl.identify.friction import (
    PARAM_NAMES,
    PARAM_UNITS,
    FrictionFit,
    fit_friction,
    standstill_threshold,
)
from encoder_ctrl.identify.presliding import (
    PreslidingData,
    PreslidingFit,
    fit_presliding,
    presliding_experiments,
)
from encoder_ctrl.identify.result import (
    OUTPUTS,
    Identification,
    from_samples,
    identify,
    stribeck_figure,
)

__all__ = [
    "OUTPUTS",
    "PARAM_NAMES",
    "PARAM_UNITS",
    "FrictionFit",
    "Identification",
    "IdentificationData",
    "IdentificationWarning",
    "InertiaFit",
    "PreslidingData",
    "PreslidingFit",
    "RippleFit",
    "fit_friction",
    "fit_inertia",
    "fit_presliding",
    "fit_ripple",
    "from_samples",
    "identify",
    "presliding_experiments",
    "run_experiments",
    "standstill_threshold",
    "stribeck_figure",
]
