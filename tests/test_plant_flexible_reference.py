"""The flexible plant (docs/method.rst, "Flexible mode") against an independent DOP853 reference.

Written from docs/method.rst ("Discrete-time semantics") alone: a two-mass joint, motor
side ``Jm = (1 - beta) M`` with the actuator and the joint friction, link ``Jl = beta M``,
spring and damper ``tau_s = K (qm - ql) + D (qm_dot - ql_dot)``. Sliding phases integrate
the four states with ``sgn(qm_dot)`` fixed, ending on a terminal event ``qm_dot = 0``;
stuck phases (``qm`` fixed, ``qm_dot = 0``) integrate the link alone, ending on a
terminal event where ``|tau - tau_s|`` rises through the friction at rest. At
``qm_dot = 0`` the motor sticks while ``|tau - tau_s| <= Fc + Fs + Fq``, else
slips in the direction of ``tau - tau_s``.

Required: motor and link positions within 1e-3 encoder count (6.1e-9 rad) of the
reference at every control step, and the same stuck flags at every step.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import encoder_ctrl as ec
from encoder_ctrl.preset import PAPER

COUNT = 2 * math.pi / PAPER["pulses_per_rev"]
POSITION_TOL = 1e-3 * COUNT
DT = PAPER["period"]
#: rtol 1e-12 on positions of order 0.1 rad: reference errors ~1e-13 rad.
REF_RTOL = 1e-12
REF_ATOL = 1e-15
N_STEPS = 2000


class ReferenceFlexibleJoint:
    def __init__(self, inertia, params, beta, f, zeta):
        self.jm, self.jl = (1 - beta) * inertia, beta * inertia
        self.k = self.jl * (2 * math.pi * f) ** 2
        self.d = 2 * zeta * math.sqrt(self.k * self.jl)
        self.b, self.fc, self.fs, self.ft = (
            params.viscous,
            params.coulomb,
            params.static,
            params.stribeck,
        )
        self.y = [0.0, 0.0, 0.0, 0.0]  # qm, vm, ql, vl

    def _net_stuck(self, tau, qm, ql, vl):
        return tau - (self.k * (qm - ql) - self.d * vl)

    def step(self, tau, dt):
        """Hold ``tau`` over ``dt``; returns True if the motor ends stuck."""
        t = 0.0
        rest = self.fc + self.fs
        force_slip = False
        while t < dt:
            qm, vm, ql, vl = self.y
            if vm == 0.0:
                net = self._net_stuck(tau, qm, ql, vl)
                if abs(net) <= rest and not force_slip:
                    t, force_slip = self._stuck_phase(tau, rest, t, dt)
                    continue
                sign = math.copysign(1.0, net)
            else:
                sign = math.copysign(1.0, vm)
            force_slip = False
            t = self._sliding_phase(tau, sign, t, dt)
        qm, vm, ql, vl = self.y
        return vm == 0.0 and abs(self._net_stuck(tau, qm, ql, vl)) <= rest

    def _stuck_phase(self, tau, rest, t, dt):
        qm, _, ql, vl = self.y

        def rhs(_t, z):
            return [z[1], (self.k * (qm - z[0]) - self.d * z[1]) / self.jl]

        def breakaway(_t, z):
            return abs(self._net_stuck(tau, qm, z[0], z[1])) - rest

        breakaway.terminal = True
        breakaway.direction = 1
        sol = solve_ivp(
            rhs,
            (t, dt),
            [ql, vl],
            method="DOP853",
            rtol=REF_RTOL,
            atol=REF_ATOL,
            events=breakaway,
        )
        assert sol.success, sol.message
        if sol.status == 1:
            z = sol.y_events[0][0]
            self.y = [qm, 0.0, float(z[0]), float(z[1])]
            return float(sol.t_events[0][0]), True
        self.y = [qm, 0.0, float(sol.y[0, -1]), float(sol.y[1, -1])]
        return dt, False

    def _sliding_phase(self, tau, sign, t, dt):
        def rhs(_t, y):
            qm, vm, ql, vl = y
            ts = self.k * (qm - ql) + self.d * (vm - vl)
            friction = self.b * vm + sign * (self.fc + self.fs * math.exp(-self.ft * vm * vm))
            return [vm, (tau - friction - ts) / self.jm, vl, ts / self.jl]

        def stop(_t, y):
            return y[1]

        stop.terminal = True
        stop.direction = -sign
        sol = solve_ivp(
            rhs, (t, dt), self.y, method="DOP853", rtol=REF_RTOL, atol=REF_ATOL, events=stop
        )
        assert sol.success, sol.message
        if sol.status == 1:
            y = [float(x) for x in sol.y_events[0][0]]
            y[1] = 0.0
            self.y = y
            return float(sol.t_events[0][0])
        self.y = [float(x) for x in sol.y[:, -1]]
        return dt


class FlexibleSinusoid:
    """10 N m at 1 Hz on the paper's flexible joint (beta 0.5, 80 Hz, zeta
    0.02), zero-order hold at 1 kHz, 2 s. The motor slips up to ~1 rad/s,
    stops, and then the ringing link breaks it loose again and again at
    |tau| = 4.5..7.9 N m, below the 7.91 N m breakaway: 43 stick/slip
    transitions. Well conditioned: a 1e-12 rad change of the start grows
    about 1x."""

    def torques(self):
        return 10.0 * np.sin(2 * np.pi * np.arange(N_STEPS) * DT)

    def run(self, integrator, position=0.0):
        """Motor and link positions and stuck flags after each step, with the
        plant options ``integrator`` (e.g. ``{"integrator": "rk4"}``)."""
        plant = ec.Plant(
            PAPER["inertia"],
            ec.FrictionParams.paper(),
            flexible=ec.FlexibleMode.paper(),
            ripple_amplitude=0.0,
            position=position,
            **integrator,
        )
        out = np.empty((N_STEPS, 2))
        stuck = np.empty(N_STEPS, dtype=bool)
        for k, tau in enumerate(self.torques()):
            plant.step(float(tau), DT)
            out[k] = plant.position, plant.link_position
            stuck[k] = plant.stuck
        return out, stuck

    def reference(self):
        mode = ec.FlexibleMode.paper()
        ref = ReferenceFlexibleJoint(
            PAPER["inertia"],
            ec.FrictionParams.paper(),
            mode.link_fraction,
            mode.frequency_hz,
            mode.damping_ratio,
        )
        out = np.empty((N_STEPS, 2))
        stuck = np.empty(N_STEPS, dtype=bool)
        for k, tau in enumerate(self.torques()):
            stuck[k] = ref.step(float(tau), DT)
            out[k] = ref.y[0], ref.y[2]
        return out, stuck


SCENARIO = FlexibleSinusoid()
#: Cheapest RK4 sub-step count within the tolerance here (``benches/bench_plant.py
#: --study``: 4 sub-steps give 1.8e-3 count, 5 give 8.7e-4); the rigid cases
#: of test_plant_reference.py need only 3.
CHEAPEST_EXACT_SUBSTEPS = 5
#: The integrators compared: the default (Taylor series at the preset
#: tolerance), RK4 at the paper preset's sub-steps, and RK4 at the
#: cheapest exact count.
INTEGRATORS = {
    "taylor": {"integrator": ec.IntegratorConfig(kind="taylor", tolerance=PAPER["tolerance"])},
    "rk4_preset": {"integrator": ec.IntegratorConfig(kind="rk4", substeps=PAPER["substeps"])},
    "rk4_cheapest": {
        "integrator": ec.IntegratorConfig(kind="rk4", substeps=CHEAPEST_EXACT_SUBSTEPS)
    },
}


@pytest.fixture(scope="module")
def reference():
    return SCENARIO.reference()


@pytest.mark.parametrize("integrator", sorted(INTEGRATORS))
def test_flexible_plant_agrees_with_reference(reference, integrator):
    q_ref, stuck_ref = reference
    q, stuck = SCENARIO.run(INTEGRATORS[integrator])
    transitions = int(np.count_nonzero(np.diff(stuck_ref.astype(np.int8))))
    assert transitions >= 20 and np.ptp(q_ref[:, 0]) > 1e-2
    # Breakaways below the rigid breakaway torque: the link did it.
    torques = SCENARIO.torques()
    starts = np.flatnonzero(stuck_ref[:-1] & ~stuck_ref[1:]) + 1
    assert np.any(np.abs(torques[starts]) < 0.9 * ec.FrictionParams.paper().breakaway)
    mismatch = np.flatnonzero(stuck != stuck_ref)
    assert mismatch.size == 0, f"stuck differs at steps {mismatch[:10]}"
    err = np.max(np.abs(q - q_ref), axis=0)
    assert err[0] < POSITION_TOL, f"motor: {err[0]:.2e} rad"
    assert err[1] < POSITION_TOL, f"link: {err[1]:.2e} rad"


def test_flexible_case_is_well_conditioned():
    q0, _ = SCENARIO.run(INTEGRATORS["taylor"])
    q1, _ = SCENARIO.run(INTEGRATORS["taylor"], position=1e-12)
    assert np.max(np.abs(q1 - q0)) / 1e-12 < 1e4
