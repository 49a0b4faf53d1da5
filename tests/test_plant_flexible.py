"""The flexible (two-mass) plant: free response, ringing link while the motor
side sticks, breakaway pushed by the link (docs/method.rst, "Discrete-time semantics",
"Flexible mode")."""

from __future__ import annotations

import math

import numpy as np
import pytest

import encoder_ctrl as ec
from plant_common import BREAKAWAY, COUNT, DT, M, paper_plant

# --- flexible mode ----------------------------------------------------------------


def two_mass_free_response(t, x0, xd0, omega, zeta):
    """Damped oscillator ``x'' + 2 zeta omega x' + omega^2 x = 0``."""
    wd = omega * math.sqrt(1 - zeta**2)
    decay = np.exp(-zeta * omega * t)
    c = x0
    s = (xd0 + zeta * omega * x0) / wd
    return decay * (c * np.cos(wd * t) + s * np.sin(wd * t))


def rk4_oscillator_bound(amplitude, omega, zeta, h, duration):
    """Error bound of RK4 on a damped oscillator over ``duration``.

    RK4 matches ``exp(i omega h)`` through ``(omega h)^4``: its phase error is
    ``(omega h)^5 / 120`` per sub-step. After ``t/h`` sub-steps the error is at
    most that times ``t/h`` times the decayed amplitude
    ``amplitude exp(-zeta omega t)``, largest at ``t = 1/(zeta omega)``. A
    factor 4 covers the damping's own error and the higher-order terms.
    """
    sigma = zeta * omega
    t_worst = duration if sigma * duration <= 1 else 1 / sigma
    growth = (t_worst / h) * math.exp(-sigma * t_worst)
    return 4 * amplitude * growth * (omega * h) ** 5 / 120


def taylor_oscillator_bound(omega, h, n, tolerance):
    """Error bound after ``n`` Taylor steps of length ``h`` on a damped
    oscillator: each step's error control keeps the position error below
    ``tolerance`` and the velocity error below ``tolerance / h`` (the last two
    velocity terms times the step, the omitted tail being smaller still as
    the terms fall factorially), i.e. ``tolerance (1 + 1/(omega h))`` in the
    energy norm (position and velocity / omega), which the damped oscillator
    does not amplify; ``n`` steps add at most ``n`` times that (a factor 2
    for the two masses' shares of the stretch)."""
    return 2 * n * tolerance * (1 + 1 / (omega * h))


def oscillator_bound(plant, amplitude, omega, zeta, n):
    if plant.integrator.kind == "rk4":
        return rk4_oscillator_bound(amplitude, omega, zeta, DT / plant.integrator.substeps, n * DT)
    return taylor_oscillator_bound(omega, DT, n, plant.integrator.tolerance)


@pytest.mark.parametrize("integrator", ["taylor", "rk4"])
def test_flexible_free_response_matches_two_mass_solution(integrator):
    mode = ec.FlexibleMode.paper()
    beta, f, zeta = mode.link_fraction, mode.frequency_hz, mode.damping_ratio
    plant = ec.Plant(M, ec.FrictionParams(0.0, 0.0, 0.0, 0.0), flexible=mode, integrator=integrator)
    plant.step(1.0, DT)  # a 1 ms torque pulse on the motor side, then free
    jm, jl = (1 - beta) * M, beta * M
    k = jl * (2 * math.pi * f) ** 2
    d = 2 * zeta * math.sqrt(k * jl)
    j_red = jm * jl / M
    omega_ff = math.sqrt(k / j_red)
    zeta_ff = d / (2 * math.sqrt(k * j_red))
    # The free-free frequency of "Flexible mode" and its damping ratio zeta / sqrt(1 - beta).
    assert omega_ff / (2 * math.pi) == pytest.approx(f / math.sqrt(1 - beta), rel=1e-12)
    assert mode.free_frequency_hz == pytest.approx(f / math.sqrt(1 - beta), rel=1e-15)
    assert zeta_ff == pytest.approx(zeta / math.sqrt(1 - beta), rel=1e-12)

    qm0, vm0, ql0, vl0 = plant.position, plant.velocity, plant.link_position, plant.link_velocity
    n = 1000
    qm = np.empty(n)
    ql = np.empty(n)
    for i in range(n):
        plant.step(0.0, DT)
        qm[i], ql[i] = plant.position, plant.link_position
    t = (np.arange(n) + 1) * DT
    # Centre of mass drifts uniformly; the stretch x = qm - ql rings.
    q_cm = (jm * qm0 + jl * ql0) / M + (jm * vm0 + jl * vl0) / M * t
    x = two_mass_free_response(t, qm0 - ql0, vm0 - vl0, omega_ff, zeta_ff)
    amplitude = math.hypot(qm0 - ql0, (vm0 - vl0) / omega_ff)
    tol = oscillator_bound(plant, amplitude, omega_ff, zeta_ff, n)
    assert tol < 1e-3 * COUNT
    assert np.max(np.abs(qm - (q_cm + jl / M * x))) < tol
    assert np.max(np.abs(ql - (q_cm - jm / M * x))) < tol
    # The motion really rings (not a trivial comparison).
    assert np.ptp(qm - ql) > 100 * tol


@pytest.mark.parametrize("integrator", ["taylor", "rk4"])
def test_flexible_stuck_motor_link_rings_at_locked_rotor_frequency(integrator):
    mode = ec.FlexibleMode.paper()
    f, zeta = mode.frequency_hz, mode.damping_ratio
    plant = paper_plant(velocity=0.01, flexible=mode, integrator=integrator)
    # The motor side stops within a few ms (friction 7.9 N m on Jm = 0.38);
    # the link overshoots and rings against it.
    for _ in range(20):
        plant.step(0.0, DT)
        if plant.stuck:
            break
    assert plant.stuck and plant.velocity == 0.0
    qm = plant.position
    x0, xd0 = plant.link_position - qm, plant.link_velocity
    n = 1000
    ql = np.empty(n)
    for i in range(n):
        plant.step(0.0, DT)
        # Stick means zero motor velocity while |tau - tau_s| <= Fc + Fs.
        assert plant.stuck and plant.position == qm and plant.velocity == 0.0
        assert abs(plant.spring_torque) <= BREAKAWAY
        ql[i] = plant.link_position
    t = (np.arange(n) + 1) * DT
    omega = 2 * math.pi * f
    x = two_mass_free_response(t, x0, xd0, omega, zeta)
    amplitude = math.hypot(x0, xd0 / omega)
    tol = oscillator_bound(plant, amplitude, omega, zeta, n)
    assert np.max(np.abs(ql - qm - x)) < tol
    assert np.ptp(ql) > 100 * tol


def test_flexible_breakaway_happens_when_the_ringing_link_pushes_over_the_bound():
    # Stop the motor side with the link ringing (as above), then apply 80 %
    # of breakaway: the motor holds until tau - tau_s, with the link's spring
    # and damper torque tau_s = -(K x + D x'), x = ql - qm, first exceeds
    # Fc + Fs, and then slips in the direction of the net torque.
    mode = ec.FlexibleMode.paper()
    plant = paper_plant(velocity=0.01, flexible=mode)
    while not plant.stuck:
        plant.step(0.0, DT)
    qm = plant.position
    x0, xd0 = plant.link_position - qm, plant.link_velocity
    jl = mode.link_fraction * M
    omega = 2 * math.pi * mode.frequency_hz
    k = jl * omega**2
    d = 2 * mode.damping_ratio * math.sqrt(k * jl)
    tau = 0.8 * BREAKAWAY

    # Analytic first crossing of tau + K x + D x' = Fc + Fs (the link moves
    # freely against the held motor until then), on a 1 us grid refined by
    # bisection.
    def net(t):
        x = two_mass_free_response(t, x0, xd0, omega, mode.damping_ratio)
        h = 1e-9
        xd = (
            two_mass_free_response(t + h, x0, xd0, omega, mode.damping_ratio)
            - two_mass_free_response(t - h, x0, xd0, omega, mode.damping_ratio)
        ) / (2 * h)
        return tau + k * x + d * xd

    grid = np.arange(0, 0.1, 1e-6)
    above = np.flatnonzero(net(grid) > BREAKAWAY)
    assert above.size, "scenario must break away"
    lo, hi = grid[above[0] - 1], grid[above[0]]
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if net(mid) > BREAKAWAY else (mid, hi)
    t_break = hi
    step_of_break = int(t_break / DT)
    # The crossing must not sit on a step boundary (else the test is fragile).
    assert 0.05 < t_break / DT - step_of_break < 0.95

    for i in range(step_of_break + 1):
        plant.step(tau, DT)
        if i < step_of_break:
            assert plant.stuck and plant.position == qm, i
            assert abs(tau - plant.spring_torque) <= BREAKAWAY
    assert not plant.stuck
    assert plant.position > qm and plant.velocity > 0
