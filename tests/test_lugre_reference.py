"""The LuGre plant against an independent stiff reference.

The reference is written from the LuGre model alone (Canudas de Wit et al.
1995; docs/method.rst, "Dynamic friction"), sharing no code with the plant:
scipy's ``solve_ivp`` with Radau (implicit, order 5, error-controlled) at
``rtol = 1e-10``, the right-hand side with ``|v|`` as it is (no frozen sign,
no located reversals), the torque held over each 1 ms period.

Agreement required at every period: positions within 1e-3 of a count of
the paper's encoder (6.1e-9 rad) in presliding and 1e-2 of a count
elsewhere; velocities within ``1e-6 + 1e-6 |v|`` rad/s. Cases: presliding
under a sinusoidal torque at half the breakaway, ramps through breakaway at
20 and 200 N m/s, fast sliding at 1.5 times the breakaway (where the bristle
state relaxes at ``sigma0 |v| / g(v) ~ 1e5`` 1/s), reversals under a large
sinusoid (with position ripple), and a mass pulled through a spring
(stick-slip; the reference computes the spring torque from its own position
at each period and the plant is driven by those torques).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import encoder_ctrl as ec
from encoder_ctrl.preset import PAPER

COUNT = 2 * math.pi / PAPER["pulses_per_rev"]
DT = PAPER["period"]
M = PAPER["inertia"]
B, FC, FS, FT = (
    PAPER[k] for k in ("viscous_friction", "coulomb_friction", "static_friction", "stribeck")
)
BREAKAWAY = FC + FS
SIGMA0 = 1e5
SIGMA1 = math.sqrt(SIGMA0 * M)


class Reference:
    """The rigid LuGre joint, integrated by Radau at rtol 1e-10."""

    def __init__(self, ripple=(0.0, 1.0, 0.0)):
        self.w, self.period, self.phase = ripple
        self.y = np.zeros(3)

    def rhs(self, tau):
        def f(_t, y):
            q, v, z = y
            g = FC + FS * math.exp(-FT * v * v)
            zdot = v - SIGMA0 * abs(v) * z / g
            ripple = self.w * math.sin(2 * math.pi * q / self.period + self.phase)
            friction = SIGMA0 * z + SIGMA1 * zdot + B * v + ripple
            return [v, (tau - friction) / M, zdot]

        return f

    def step(self, tau):
        sol = solve_ivp(
            self.rhs(tau),
            (0.0, DT),
            self.y,
            method="Radau",
            rtol=1e-10,
            atol=[1e-15, 1e-13, 1e-17],
        )
        assert sol.success, sol.message
        self.y = sol.y[:, -1]
        return self.y


def plant(ripple=(0.0, 1.0, 0.0)):
    w, period, phase = ripple
    return ec.Plant(
        M,
        ec.LuGre(B, FC, FS, FT, SIGMA0),
        ripple_amplitude=w,
        ripple_period=period,
        ripple_phase=phase,
    )


def reference_run(torques, ripple=(0.0, 1.0, 0.0)):
    ref = Reference(ripple)
    return np.array([ref.step(t) for t in torques])


def check(q, v, ref, position_counts):
    dq = np.max(np.abs(q - ref[:, 0])) / COUNT
    excess = np.abs(v - ref[:, 1]) - (1e-6 + 1e-6 * np.abs(ref[:, 1]))
    assert dq <= position_counts, f"positions {dq:.3e} counts from the reference"
    assert np.max(excess) <= 0.0, f"velocity off by {np.max(excess):.3e} rad/s beyond tolerance"
    return dq


t = np.arange(1000) * DT

CASES = {
    # name: (torques, ripple, position tolerance [counts])
    "presliding": (0.5 * BREAKAWAY * np.sin(2 * np.pi * 1.0 * t), (0.0, 1.0, 0.0), 1e-3),
    "ramp_20": (np.minimum(20.0 * t, 1.3 * BREAKAWAY)[:600], (0.0, 1.0, 0.0), 1e-2),
    "ramp_200": (np.minimum(200.0 * t, 1.3 * BREAKAWAY)[:200], (0.0, 1.0, 0.0), 1e-2),
    "fast_sliding": (np.full(1000, 1.5 * BREAKAWAY), (0.0, 1.0, 0.0), 1e-2),
    "reversals": (1.5 * BREAKAWAY * np.sin(2 * np.pi * 2.0 * t), (0.5, 0.02, 0.3), 1e-2),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_against_the_stiff_reference(name):
    torques, ripple, tol = CASES[name]
    ref = reference_run(torques, ripple)
    q, v = plant(ripple).simulate(torques, DT)
    check(q, v, ref, tol)
    if name == "presliding":
        # Presliding indeed: never beyond the elastic range, far from sliding.
        assert np.max(np.abs(ref[:, 0])) < 2 * BREAKAWAY / SIGMA0
    if name == "fast_sliding":
        # Stiff indeed: sigma0 |v| / g(v) reaches 1e5 1/s.
        v_end = ref[-1, 1]
        assert SIGMA0 * abs(v_end) / (FC + FS * math.exp(-FT * v_end**2)) > 9e4


def test_stick_slip_of_a_mass_pulled_through_a_spring():
    k, pull = 200.0, 0.05  # N m/rad, rad/s
    ref = Reference()
    torques, states = [], []
    for i in range(1500):
        tau = k * (pull * i * DT - ref.y[0])
        torques.append(tau)
        states.append(ref.step(tau).copy())
    states = np.array(states)
    q, v = plant().simulate(np.array(torques), DT)
    check(q, v, states, 1e-2)
    # Stick-slip indeed: slips (fast), sticks again (velocity back near 0).
    assert np.max(states[:, 1]) > 5 * pull
    slipped = int(np.argmax(states[:, 1]))
    assert np.min(np.abs(states[slipped:, 1])) < 0.1 * pull


def test_flexible_joint_against_the_stiff_reference():
    """Motor side with the LuGre friction, the link on the paper's spring."""
    mode = ec.FlexibleMode.paper()
    beta, f, zeta = mode.link_fraction, mode.frequency_hz, mode.damping_ratio
    jm, jl = (1 - beta) * M, beta * M
    k = jl * (2 * math.pi * f) ** 2
    d = 2 * zeta * math.sqrt(k * jl)

    def rhs(tau):
        def fun(_t, y):
            q, v, ql, vl, z = y
            g = FC + FS * math.exp(-FT * v * v)
            zdot = v - SIGMA0 * abs(v) * z / g
            spring = k * (q - ql) + d * (v - vl)
            friction = SIGMA0 * z + SIGMA1 * zdot + B * v
            return [v, (tau - friction - spring) / jm, vl, spring / jl, zdot]

        return fun

    torques = 1.2 * BREAKAWAY * np.sin(2 * np.pi * 2.0 * t[:600])
    y = np.zeros(5)
    ref = []
    for tau in torques:
        sol = solve_ivp(
            rhs(tau), (0.0, DT), y, method="Radau", rtol=1e-10, atol=[1e-15, 1e-13] * 2 + [1e-17]
        )
        y = sol.y[:, -1]
        ref.append(y.copy())
    ref = np.array(ref)
    p = ec.Plant(M, ec.LuGre(B, FC, FS, FT, SIGMA0), flexible=mode)
    q, v = p.simulate(torques, DT)
    check(q, v, ref, 1e-2)
    assert p.link_position == pytest.approx(ref[-1, 2], abs=1e-2 * COUNT)
