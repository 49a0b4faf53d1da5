"""The friction plant against closed forms, exact invariants and bad input.

Units: rad, rad/s, N m, s. ``COUNT`` is one encoder count of the paper's
1,024,000-pulse encoder (6.1e-6 rad); the plant must be good to 1e-3 of it.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import encoder_ctrl as ec
from encoder_ctrl.preset import PAPER
from plant_common import (
    BREAKAWAY,
    CLOSED_FORM_TOL,
    DT,
    M,
    paper_plant,
    paper_ripple_kwargs,
    rk4,
    taylor,
)

# --- analytic references -------------------------------------------------------


def coulomb_viscous(t, v0, tau, b, fc, m, sign):
    """Closed form of ``m v' = tau - b v - fc sign`` from ``v(0) = v0``, ``q(0) = 0``."""
    v_inf = (tau - fc * sign) / b
    decay = np.exp(-t * b / m)
    v = v_inf + (v0 - v_inf) * decay
    q = v_inf * t + (v0 - v_inf) * (m / b) * (1.0 - decay)
    return q, v


@pytest.mark.parametrize("v0", [0.5, -0.5, 2e-3])
def test_coulomb_viscous_deceleration_matches_closed_form(v0):
    b, fc = PAPER["viscous_friction"], PAPER["coulomb_friction"]
    params = ec.FrictionParams(b, fc, 0.0, 0.0)
    plant = ec.Plant(M, params, velocity=v0)
    # Stop time and position of m v' = -b v - fc sgn(v0).
    t_stop = (M / b) * math.log(1.0 + b * abs(v0) / fc)
    q_stop = math.copysign((M / b) * abs(v0) - (fc / b) * t_stop, v0)
    n = int(t_stop / DT) + 50
    q, v = plant.simulate(np.zeros(n), DT)
    t = (np.arange(n) + 1) * DT
    moving = t < t_stop
    q_cf, v_cf = coulomb_viscous(t[moving], v0, 0.0, b, fc, M, math.copysign(1.0, v0))
    assert np.all(np.abs(q[moving] - q_cf) < CLOSED_FORM_TOL)
    assert np.all(np.abs(v[moving] - v_cf) < CLOSED_FORM_TOL / DT)
    # The stop falls in the step that contains t_stop, and from then on the
    # joint rests exactly at q_stop.
    first_rest = int(np.argmax(v == 0.0))
    assert first_rest == int(t_stop / DT)
    assert np.all(v[first_rest:] == 0.0)
    assert np.all(q[first_rest:] == q[first_rest])
    assert abs(q[first_rest] - q_stop) < CLOSED_FORM_TOL
    assert plant.stuck


@pytest.mark.parametrize("integrator", ["taylor", "rk4"])
@pytest.mark.parametrize(("v0", "tau"), [(0.01, -6.0), (0.001, -3.0), (0.02, -20.0), (-0.01, 6.0)])
def test_reversal_inside_a_step_matches_closed_form(v0, tau, integrator):
    # From v0 under a constant tau against it: decelerate with friction
    # -Fc sgn(v0), stop at t1 (located inside the step), then slip back.
    b, fc = PAPER["viscous_friction"], PAPER["coulomb_friction"]
    params = ec.FrictionParams(b, fc, 0.0, 0.0)
    s = math.copysign(1.0, v0)
    v_inf = (tau - s * fc) / b
    t1 = (M / b) * math.log((v0 - v_inf) / -v_inf)
    assert 0 < t1 < DT
    q1, _ = coulomb_viscous(t1, v0, tau, b, fc, M, s)
    dq, v_end = coulomb_viscous(DT - t1, 0.0, tau, b, fc, M, -s)
    plant = ec.Plant(M, params, velocity=v0, integrator=integrator)
    plant.step(tau, DT)
    # What the method achieves: the stop is located to 1e-12 of the
    # 1e-4 s sub-step, so the velocity after it is off by at most that
    # time times the acceleration |tau| + Fc over M (1e-15 to 3e-15 rad/s
    # here; measured 2e-17 to 7e-16). The position barely moves in that
    # time: measured 1e-17 to 3e-17 rad against 2e-16. A search stopped at
    # 1e-4 instead of 1e-12 is off by 2e-11 rad/s and 2e-15 rad.
    v_tol = 1e-12 * (DT / 10) * (abs(tau) + fc) / M + 1e-15
    assert abs(plant.position - (q1 + dq)) < 2e-16
    assert abs(plant.velocity - v_end) < v_tol
    assert math.copysign(1.0, plant.velocity) == -s and not plant.stuck


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("ripple", [False, True])
def test_below_breakaway_from_rest_gives_no_motion_at_all(sign, ripple):
    kwargs = paper_ripple_kwargs() if ripple else {}
    # Start where the ripple lowers the breakaway most (sin = -1), so the
    # torque is as close as possible to slipping.
    q0 = 0.75 * PAPER["ripple_period"] if ripple else 0.3
    rest = BREAKAWAY + (kwargs.get("ripple_amplitude", 0.0) * math.sin(2 * math.pi * 0.75))
    tau = sign * 0.999999 * rest
    plant = paper_plant(position=q0, **kwargs)
    q, v = plant.simulate(np.full(5000, tau), DT)
    assert np.all(q == q0) and np.all(v == 0.0)
    assert plant.stuck and plant.friction == tau


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_just_above_breakaway_moves_at_once_in_its_direction(sign):
    excess = 1e-6 * BREAKAWAY
    tau = sign * (BREAKAWAY + excess)
    plant = paper_plant()
    plant.step(tau, DT)
    assert not plant.stuck
    assert np.sign(plant.velocity) == sign and np.sign(plant.position) == sign
    # Starting from rest with acceleration excess/M: q = excess dt^2/(2M) to
    # first order; viscous friction (B v ~ 4e-8 N m after 1 ms) and the
    # Stribeck drop (Fs Ft v^2 ~ 2e-14 N m) change it by under 1 %.
    expected = sign * 0.5 * excess / M * DT**2
    assert plant.position == pytest.approx(expected, rel=1e-2)


def test_zero_creep_at_99_percent_of_breakaway_for_1e4_seconds():
    # Ripple on: hold 99 % of the friction at rest at the starting point, in
    # 10 chunks of 10^6 steps of 1 ms (10^4 s). Not one bit may change.
    kwargs = paper_ripple_kwargs()
    q0 = 0.123456789
    rest = BREAKAWAY + PAPER["ripple_amplitude"] * math.sin(
        2 * math.pi * q0 / PAPER["ripple_period"] + PAPER["ripple_phase"]
    )
    plant = paper_plant(position=q0, **kwargs)
    torques = np.full(1_000_000, -0.99 * rest)
    for _ in range(10):
        q, v = plant.simulate(torques, DT)
        assert np.all(q == q0) and np.all(v == 0.0)
    assert plant.position == q0 and plant.stuck


def test_friction_property_while_sliding_and_stuck():
    kwargs = paper_ripple_kwargs()
    plant = paper_plant(velocity=0.3, **kwargs)
    plant.step(1.0, DT)
    expected = ec.friction_torque(
        plant.velocity,
        ec.FrictionParams.paper(),
        position=plant.position,
        ripple=(kwargs["ripple_amplitude"], kwargs["ripple_period"], kwargs["ripple_phase"]),
    )
    assert plant.friction == pytest.approx(expected, rel=1e-15, abs=1e-15)
    for _ in range(500):
        plant.step(1.0, DT)
    assert plant.stuck and plant.friction == 1.0


# --- exact invariants (Hypothesis) ----------------------------------------------

friction_params = st.builds(
    ec.FrictionParams,
    viscous=st.floats(0.0, 5.0),
    coulomb=st.floats(0.05, 5.0),
    static=st.floats(0.0, 5.0),
    stribeck=st.floats(0.0, 100.0),
)


@settings(max_examples=40, deadline=None)
@given(
    params=friction_params,
    inertia=st.floats(0.05, 5.0),
    ripple_fraction=st.floats(-0.9, 0.9),
    ripple_period=st.floats(1e-4, 1e-1),
    ripple_phase=st.floats(-math.pi, math.pi),
    substeps=st.integers(1, 12),
    kind=st.sampled_from(["rk4", "taylor"]),
    dt=st.floats(1e-4, 1e-2),
    q0=st.floats(-1.0, 1.0),
    v0=st.floats(-2.0, 2.0),
)
def test_kinetic_energy_never_increases_without_actuation(
    params, inertia, ripple_fraction, ripple_period, ripple_phase, substeps, kind, dt, q0, v0
):
    plant = ec.Plant(
        inertia,
        params,
        ripple_amplitude=ripple_fraction * params.coulomb,
        ripple_period=ripple_period,
        ripple_phase=ripple_phase,
        integrator=rk4(substeps) if kind == "rk4" else taylor(),
        position=q0,
        velocity=v0,
    )
    _, v = plant.simulate(np.zeros(300), dt)
    # Exact, no tolerance: under zero torque every RK4 stage acceleration
    # opposes the sliding direction (|w| < Fc), so |v| shrinks each sub-step,
    # and a sign change is cut at v = 0.
    speed = np.abs(np.concatenate([[v0], v]))
    assert np.all(np.diff(speed) <= 0.0)
    assert v[-1] == 0.0 or abs(v[-1]) < abs(v0)


@settings(max_examples=40, deadline=None)
@given(
    params=friction_params,
    inertia=st.floats(0.05, 5.0),
    ripple_fraction=st.floats(-0.9, 0.9),
    ripple_period=st.floats(1e-3, 1e-1),
    substeps=st.integers(1, 12),
    kind=st.sampled_from(["rk4", "taylor"]),
    dt=st.floats(1e-4, 1e-2),
    torques=st.lists(st.floats(-20.0, 20.0), min_size=1, max_size=60),
)
def test_stick_slip_rule_under_arbitrary_torques(
    params, inertia, ripple_fraction, ripple_period, substeps, kind, dt, torques
):
    w = ripple_fraction * params.coulomb
    plant = ec.Plant(
        inertia,
        params,
        ripple_amplitude=w,
        ripple_period=ripple_period,
        ripple_phase=0.0,
        integrator=rk4(substeps) if kind == "rk4" else taylor(),
    )

    def rest(q):
        return params.coulomb + params.static + w * math.sin(2 * math.pi * q / ripple_period)

    for tau in torques:
        q0, v0 = plant.position, plant.velocity
        plant.step(tau, dt)
        if v0 == 0.0 and abs(tau) <= rest(q0):
            # Sticks: not one bit of motion, friction holds the torque.
            assert plant.position == q0 and plant.velocity == 0.0
            assert plant.stuck and plant.friction == tau
        elif v0 == 0.0:
            # Breaks away at once in the direction of the torque.
            assert plant.velocity * tau > 0 or (plant.position - q0) * tau > 0
        if plant.stuck:
            assert plant.velocity == 0.0 and abs(tau) <= rest(plant.position)
        else:
            assert plant.velocity != 0.0 or abs(tau) > rest(plant.position)


@settings(max_examples=30, deadline=None)
@given(
    params=friction_params,
    inertia=st.floats(0.05, 5.0),
    link_fraction=st.floats(0.05, 0.95),
    frequency_hz=st.floats(5.0, 200.0),
    damping_ratio=st.floats(0.0, 0.5),
    ripple_fraction=st.floats(-0.9, 0.9),
    substeps=st.integers(1, 12),
    v0=st.floats(-1.0, 1.0),
    q0=st.floats(-1.0, 1.0),
    torque_pulse=st.floats(-20.0, 20.0),
    integrator=st.sampled_from(["rk4", "taylor"]),
)
def test_flexible_total_energy_never_increases_without_actuation(
    params,
    inertia,
    link_fraction,
    frequency_hz,
    damping_ratio,
    ripple_fraction,
    substeps,
    v0,
    q0,
    torque_pulse,
    integrator,
):
    mode = ec.FlexibleMode(link_fraction, frequency_hz, damping_ratio)
    # Explicit RK4 is stable (and dissipative) on the spring only for
    # omega h < 2.8; keep omega h <= 0.5 with the free-free frequency.
    omega = 2 * math.pi * mode.free_frequency_hz
    dt = 0.5 * substeps / omega
    plant = ec.Plant(
        inertia,
        params,
        ripple_amplitude=ripple_fraction * params.coulomb,
        integrator=rk4(substeps) if integrator == "rk4" else taylor(),
        position=q0,
        velocity=v0,
        flexible=mode,
    )
    tol = plant.integrator.tolerance
    plant.step(torque_pulse, dt)  # wind the spring up, then let go
    jm, jl, k = plant.motor_inertia, plant.link_inertia, plant.stiffness
    assert jm == pytest.approx((1 - link_fraction) * inertia)
    assert k == pytest.approx(link_fraction * inertia * omega**2 * (1 - link_fraction))

    def energy():
        stretch = plant.position - plant.link_position
        e = 0.5 * jm * plant.velocity**2 + 0.5 * jl * plant.link_velocity**2
        e += 0.5 * k * stretch**2
        # Rounding: the stretch is the difference of two positions of size
        # |q|, known to eps |q|; the spring energy is known to about
        # k |stretch| eps |q|, and forces from a stretch of eps |q| put at
        # most k (eps |q|)^2 into the velocities per step.
        q_round = np.finfo(float).eps * (abs(plant.position) + abs(plant.link_position))
        rounding = 4 * k * (abs(stretch) * q_round + q_round**2)
        return e, rounding

    e_prev, _ = energy()
    for _ in range(300):
        plant.step(0.0, dt)
        e, rounding = energy()
        # RK4 multiplies the free oscillator's energy by |R(i omega h)|^2 <= 1
        # and friction and damper only dissipate, so away from events only
        # rounding is allowed (1e-13 of the energy, plus the stretch
        # rounding). A sub-step in which the motor stops or breaks away
        # switches the friction force inside the sub-step; RK4's local error
        # there, of relative size (omega h)^5 / 5! per sub-step, is not
        # signed, so that much is allowed too (2.6e-4 per sub-step at the
        # omega h = 0.5 used here; 8e-8 at 0.1; the paper preset has 0.07).
        # Measured: at most 7e-5 of the energy in one 3-sub-step step.
        if integrator == "rk4":
            truncation = substeps * (omega * dt / substeps) ** 5 / 120
            assert e <= e_prev * (1 + 1e-13 + truncation) + rounding + 1e-300
        else:
            # The Taylor series is not dissipative by construction: its
            # error control keeps each step's position error below `tol`
            # and its velocity error below `tol / dt` (the last two velocity
            # terms times the step), which change the energy by at most
            # dE/dq tol + dE/dv tol / dt; allowed with a factor 10 (several
            # pieces in a step when a stop or breakaway is located).
            stretch = abs(plant.position - plant.link_position)
            speeds = jm * abs(plant.velocity) + jl * abs(plant.link_velocity)
            truncation = 10 * tol * (2 * k * stretch + speeds / dt)
            assert e <= e_prev * (1 + 1e-13) + truncation + rounding + 1e-300
        e_prev = e


# --- API, bad input ----------------------------------------------------------------


def test_simulate_equals_step_by_step():
    torques = 9.0 * np.sin(np.linspace(0, 6 * np.pi, 1500))
    a = paper_plant(**paper_ripple_kwargs())
    q, v = a.simulate(torques, DT)
    b = paper_plant(**paper_ripple_kwargs())
    for i, tau in enumerate(torques):
        b.step(float(tau), DT)
        assert b.position == q[i] and b.velocity == v[i]
    assert q.dtype == np.float64 and v.dtype == np.float64


def test_properties_and_repr():
    plant = paper_plant(flexible=ec.FlexibleMode.paper())
    assert isinstance(plant.friction_params, ec.FrictionParams)
    assert isinstance(plant.flexible, ec.FlexibleMode)
    assert plant.integrator == taylor(PAPER["tolerance"])  # the static map's, in force
    assert plant.ripple_period == PAPER["ripple_period"]
    assert plant.inertia == M
    assert plant.motor_inertia + plant.link_inertia == pytest.approx(M)
    assert "inertia=0.76" in repr(plant) and repr(plant).startswith("Plant.from_config(")
    rigid = paper_plant()
    assert rigid.flexible is None and rigid.stiffness == 0.0
    assert rigid.link_position == rigid.position
    assert ec.FlexibleMode.paper() == ec.FlexibleMode(
        PAPER["link_fraction"], PAPER["flex_frequency_hz"], PAPER["flex_damping_ratio"]
    )
    mode = pickle.loads(pickle.dumps(ec.FlexibleMode.paper()))
    assert mode == ec.FlexibleMode.paper()


BAD_PLANT = [
    ({"inertia": 0.0}, "inertia"),
    ({"inertia": -1.0}, "inertia"),
    ({"inertia": math.nan}, "inertia"),
    ({"integrator": rk4(0)}, "substeps"),
    ({"integrator": rk4(-3)}, "substeps"),
    ({"ripple_amplitude": PAPER["coulomb_friction"]}, "ripple_amplitude"),
    ({"ripple_amplitude": -3.0}, "ripple_amplitude"),
    ({"ripple_amplitude": math.inf}, "ripple_amplitude"),
    ({"ripple_period": 0.0}, "ripple_period"),
    ({"ripple_phase": math.nan}, "ripple_phase"),
    ({"position": math.inf}, "position"),
    ({"velocity": math.nan}, "velocity"),
    ({"integrator": taylor(0.0)}, "tolerance"),
    ({"integrator": taylor(1e-17)}, "tolerance"),
    ({"integrator": taylor(1e-5)}, "tolerance"),
    ({"integrator": taylor(math.nan)}, "tolerance"),
]


@pytest.mark.parametrize("name", ["euler", "RK4"])
def test_an_unknown_integrator_is_refused_naming_the_kinds(name):
    with pytest.raises(
        ValueError,
        match=r"^integrator\.kind: unknown variant `[a-zA-Z0-9]+`, expected `taylor` or `rk4`",
    ):
        ec.Plant(M, ec.FrictionParams.paper(), integrator=name)


def test_a_field_of_the_other_integrator_is_refused_not_ignored():
    with pytest.raises(
        ValueError, match=r"^integrator\.substeps: a field of integrator kind 'rk4'"
    ):
        ec.Plant(M, ec.FrictionParams.paper(), integrator=ec.IntegratorConfig(substeps=5))
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'substeps'"):
        ec.Plant(M, ec.FrictionParams.paper(), substeps=5)


def test_integrator_defaults_are_the_preset():
    plant = ec.Plant(M, ec.FrictionParams.paper())
    assert plant.integrator.kind == PAPER["integrator"] == "taylor"
    assert plant.integrator.tolerance == PAPER["tolerance"]
    rk = ec.Plant(M, ec.FrictionParams.paper(), integrator="rk4").integrator
    assert (rk.kind, rk.substeps) == ("rk4", PAPER["substeps"]) == ("rk4", 10)


def test_integrators_agree_on_a_stick_slip_run():
    # Both integrators on the same 2 s of slow stick-slip on the ripple
    # hills (the well-conditioned case (a2) of test_plant_reference.py, which
    # compares each with DOP853 to 1e-3 count; here they must agree with each
    # other to twice that, and stick at the same steps).
    torques = 8.2 * np.sin(2 * np.pi * np.arange(2000) * DT)
    runs = {}
    for integrator in ("taylor", "rk4"):
        plant = paper_plant(integrator=integrator, **paper_ripple_kwargs())
        runs[integrator] = plant.simulate(torques, DT)
    (qt, vt), (qr, vr) = runs["taylor"], runs["rk4"]
    assert np.count_nonzero(vt == 0.0) > 100
    assert np.array_equal(vt == 0.0, vr == 0.0)
    assert np.max(np.abs(qt - qr)) < 2e-3 * 2 * math.pi / PAPER["pulses_per_rev"]


@pytest.mark.parametrize(("kwargs", "name"), BAD_PLANT)
def test_bad_plant_arguments_raise_value_error_naming_them(kwargs, name):
    args = {"inertia": M, **kwargs}
    inertia = args.pop("inertia")
    with pytest.raises(ValueError, match=rf"^Plant: {name} must be "):
        ec.Plant(inertia, ec.FrictionParams.paper(), **args)


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ((-1.0, 1.0, 1.0, 1.0), "viscous"),
        ((1.0, -1.0, 1.0, 1.0), "coulomb"),
        ((1.0, 1.0, -1.0, 1.0), "static"),
        ((1.0, 1.0, 1.0, -1.0), "stribeck"),
        ((1.0, math.nan, 1.0, 1.0), "coulomb"),
    ],
)
def test_negative_friction_coefficients(args, name):
    with pytest.raises(ValueError, match=rf"^FrictionParams: {name} must be a finite number >= 0"):
        ec.FrictionParams(*args)


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ((0.0, 80.0, 0.02), "link_fraction"),
        ((1.0, 80.0, 0.02), "link_fraction"),
        ((-0.5, 80.0, 0.02), "link_fraction"),
        ((math.nan, 80.0, 0.02), "link_fraction"),
        ((0.5, 0.0, 0.02), "frequency_hz"),
        ((0.5, -80.0, 0.02), "frequency_hz"),
        ((0.5, 80.0, -0.01), "damping_ratio"),
    ],
)
def test_bad_flexible_mode(args, name):
    with pytest.raises(ValueError, match=rf"^FlexibleMode: {name} must be "):
        ec.FlexibleMode(*args)


@pytest.mark.parametrize("dt", [0.0, -1e-3, math.nan, math.inf])
def test_bad_dt(dt):
    plant = paper_plant()
    with pytest.raises(ValueError, match=r"^Plant.step: dt must be a finite number > 0"):
        plant.step(1.0, dt)
    with pytest.raises(ValueError, match=r"^Plant.simulate: dt must be a finite number > 0"):
        plant.simulate(np.ones(3), dt)


def test_flexible_dt_beyond_rk4_stability_is_refused():
    # Explicit RK4 on the spring needs 2 pi f_free dt / substeps <= 2.
    mode = ec.FlexibleMode.paper()
    plant = paper_plant(flexible=mode, integrator=rk4(1))
    max_dt = 2.0 / (2 * math.pi * mode.free_frequency_hz)
    plant.step(0.0, 0.99 * max_dt)
    with pytest.raises(ValueError, match=r"^Plant.step: dt must be <= .* with this flexible mode"):
        plant.step(0.0, 1.01 * max_dt)
    with pytest.raises(ValueError, match=r"^Plant.simulate: dt must be <="):
        plant.simulate(np.zeros(3), 1.01 * max_dt)
    # The Taylor integrator controls its error and shortens its steps
    # itself: no such limit.
    series = paper_plant(flexible=mode, integrator=taylor(), velocity=0.1)
    series.simulate(np.zeros(3), 10 * max_dt)
    assert np.isfinite(series.position) and np.isfinite(series.link_position)


@pytest.mark.parametrize("tau", [math.nan, math.inf, -math.inf])
def test_non_finite_torque(tau):
    plant = paper_plant(velocity=0.1)
    with pytest.raises(ValueError, match=r"^Plant.step: torque must be a finite number"):
        plant.step(tau, DT)
    with pytest.raises(ValueError, match=r"torques must be finite everywhere, got .* at index 2"):
        plant.simulate(np.array([1.0, 2.0, tau]), DT)
    # Bad input leaves the state untouched.
    assert plant.position == 0.0 and plant.velocity == 0.1


def test_wrong_types_raise_type_error():
    with pytest.raises(TypeError):
        ec.Plant(M, 3.0)
    # A string is a friction kind: an unknown one is named.
    with pytest.raises(ValueError, match=r"^friction\.kind: unknown variant `paper`"):
        ec.Plant(M, "paper")
    with pytest.raises(TypeError):
        ec.Plant(M, ec.FrictionParams.paper(), flexible=0.5)
    with pytest.raises(TypeError):
        paper_plant().step("1", DT)
    with pytest.raises(TypeError):
        paper_plant().simulate(np.array(["a", "b"]), DT)
    with pytest.raises(ValueError, match="one-dimensional"):
        paper_plant().simulate(np.ones((2, 2)), DT)


def test_overflowing_state_is_a_runtime_error_not_a_panic():
    plant = paper_plant()
    with pytest.raises(RuntimeError, match="stopped being finite"):
        for _ in range(100):
            plant.step(1e308, 1.0)
    assert math.isfinite(plant.position)


@settings(max_examples=200, deadline=None)
@given(
    viscous=st.floats(0.0, 10.0),
    coulomb=st.floats(1e-3, 10.0),
    static=st.floats(0.0, 10.0),
    stribeck=st.floats(0.0, 100.0),
    sign=st.sampled_from([1.0, -1.0]),
    ripple=st.booleans(),
)
def test_exactly_at_breakaway_the_joint_holds(viscous, coulomb, static, stribeck, sign, ripple):
    """At rest under exactly +-(Fc + Fs + ripple) the joint sticks (the rule is
    ``|tau| <= rest``, docs/method.rst, "Discrete-time semantics"): no motion at all,
    ``stuck`` true. At q = 0 with phase 0 the ripple term is exactly 0, so ``Fc + Fs`` is
    the friction at rest to the last bit, as the core computes it."""
    friction = ec.FrictionParams(viscous, coulomb, static, stribeck)
    kwargs = {"ripple_amplitude": 0.5 * coulomb, "ripple_phase": 0.0} if ripple else {}
    plant = ec.Plant(M, friction, **kwargs)
    tau = sign * (coulomb + static)
    q, v = plant.simulate(np.full(50, tau), DT)
    assert np.all(q == 0.0) and np.all(v == 0.0)
    assert plant.stuck and plant.friction == tau
    plant.step(tau, DT)
    assert plant.stuck and plant.velocity == 0.0
