"""Constants and builders shared by the plant tests (units: rad, s, N m)."""

from __future__ import annotations

import math

import encoder_ctrl as ec
from encoder_ctrl.preset import PAPER

COUNT = 2 * math.pi / PAPER["pulses_per_rev"]
DT = PAPER["period"]
M = PAPER["inertia"]
BREAKAWAY = PAPER["coulomb_friction"] + PAPER["static_friction"]

#: Closed-form comparisons of the rigid joint: RK4's local error at
#: h = 1e-4 s on these exponentials (time constant M/B = 0.21 s) is about
#: h^5 (B/M)^5 v0 / 120 ~ 1e-20 rad, the stop location is exact to 1e-12 of
#: the sub-step, and rounding over 10^4 sub-steps stays near 1e-15 rad: 1e-12
#: rad is a generous bound still 6000 times below the 1e-3-count requirement.
CLOSED_FORM_TOL = 1e-12


def paper_plant(**kwargs):
    """Table 1's joint, without the position-dependent friction unless asked."""
    kwargs.setdefault("ripple_amplitude", 0.0)
    return ec.Plant(M, ec.FrictionParams.paper(), **kwargs)


def rk4(substeps):
    """The RK4 integrator on ``substeps`` sub-steps."""
    return ec.IntegratorConfig(kind="rk4", substeps=substeps)


def taylor(tolerance=None):
    """The Taylor integrator (at the friction kind's tolerance unless given:
    the preset's for the static map)."""
    if tolerance is None:
        return ec.IntegratorConfig(kind="taylor")
    return ec.IntegratorConfig(kind="taylor", tolerance=tolerance)


def paper_ripple_kwargs():
    return {
        "ripple_amplitude": PAPER["ripple_amplitude"],
        "ripple_period": PAPER["ripple_period"],
        "ripple_phase": PAPER["ripple_phase"],
    }
