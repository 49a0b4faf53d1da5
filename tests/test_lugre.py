"""LuGre friction: the class, the configuration, the model's known behaviours
(Canudas de Wit et al. 1995; docs/method.rst, "Dynamic friction") and the
closed loop and tools on a LuGre plant.

The behaviours are each checked against what the static map would give, so
every check can fail: the steady state equals eq. 13's map at every speed;
``|z| <= (Fc + Fs) / sigma0`` always; hysteresis in presliding; a breakaway
torque that rises with the rate of the torque ramp; friction that lags the
velocity in sliding.
"""

from __future__ import annotations

import dataclasses
import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import encoder_ctrl as ec
from encoder_ctrl.comparison.closedloop import _runs
from encoder_ctrl.preset import PAPER

DT = PAPER["period"]
M = PAPER["inertia"]
TABLE1 = ec.FrictionParams.paper()
BREAKAWAY = TABLE1.breakaway


def lugre_plant(sigma0=1e5, damping=None, **fields):
    return ec.Plant(M, ec.LuGre(3.67, 2.64, 5.27, 40.0, sigma0, damping), **fields)


# -- the class and the configuration ---------------------------------------------------


def test_lugre_class_round_trips_and_reads_its_fields():
    m = ec.LuGre(1.0, 2.0, 3.0, 4.0, 5e4, 12.0)
    assert (m.viscous, m.coulomb, m.static, m.stribeck) == (1.0, 2.0, 3.0, 4.0)
    assert (m.bristle_stiffness, m.bristle_damping) == (5e4, 12.0)
    assert m.breakaway == 5.0 and m.deflection_bound == 5.0 / 5e4
    assert m.static_map == ec.FrictionParams(1.0, 2.0, 3.0, 4.0)
    section = m.config()
    assert section.kind == "lugre" and section.bristle_stiffness == 5e4
    assert ec.LuGre.from_config(section) == m
    assert ec.LuGre.from_config(section.to_dict()) == m
    assert pickle.loads(pickle.dumps(m)) == m and hash(m) == hash(pickle.loads(pickle.dumps(m)))
    assert eval(repr(m), {"LuGre": ec.LuGre}) == m
    paper = ec.LuGre.paper()
    assert paper.static_map == TABLE1
    assert (paper.bristle_stiffness, paper.bristle_damping) == (1e5, None)
    assert ec.LuGre(3.67, 2.64, 5.27, 40.0) == paper  # the defaults
    with pytest.raises(ValueError, match="kind must be 'lugre'"):
        ec.LuGre.from_config(ec.FrictionConfig())


@pytest.mark.parametrize(
    ("fields", "path"),
    [
        ({"bristle_stiffness": 0.0}, "bristle_stiffness"),
        ({"bristle_stiffness": -1.0}, "bristle_stiffness"),
        ({"bristle_stiffness": math.inf}, "bristle_stiffness"),
        ({"bristle_stiffness": math.nan}, "bristle_stiffness"),
        ({"bristle_damping": -0.5}, "bristle_damping"),
        ({"bristle_damping": math.inf}, "bristle_damping"),
        ({"coulomb": -1.0}, "coulomb"),
    ],
)
def test_bad_bristles_are_refused_with_their_path(fields, path):
    cfg = ec.SimConfig().update({"plant.friction": ec.FrictionConfig(kind="lugre", **fields)})
    with pytest.raises(ValueError, match=rf"^plant\.friction\.{path}: must be"):
        cfg.validate()
    args = {"bristle_stiffness": 1e5, "bristle_damping": None}
    base = {"viscous": 3.67, "coulomb": 2.64, "static": 5.27, "stribeck": 40.0}
    with pytest.raises(ValueError, match=rf"^(LuGre|FrictionParams): {path} must be"):
        ec.LuGre(**{**base, **args, **fields})


def test_lugre_goes_wherever_friction_goes():
    m = ec.LuGre.paper()
    cfg = ec.PlantConfig(friction=m)
    assert cfg.friction == m.config()
    assert ec.SimConfig().update({"plant.friction": m}).plant.friction == m.config()
    assert ec.SimConfig().update({"plant.friction.kind": "lugre"}).plant.friction == m.config()
    changed = ec.SimConfig().update(
        {"plant.friction.kind": "lugre", "plant.friction.bristle_stiffness": 1e6}
    )
    assert changed.plant.friction.bristle_stiffness == 1e6
    plant = ec.Plant(M, m)
    section = plant.config()
    assert section.friction.kind == "lugre"
    # The damping left to the plant is written out as resolved: sqrt(sigma0 M).
    assert section.friction.bristle_damping == math.sqrt(1e5 * M)
    assert ec.Plant.from_config(section).config() == section
    assert plant.friction_params == TABLE1
    assert ec.SimConfig.from_toml_string(ec.SimConfig(plant=cfg).to_toml()).plant == cfg
    # A nominal model given as LuGre is its static map.
    assert ec.friction_torque(0.5, m) == ec.friction_torque(0.5, TABLE1)
    with pytest.raises(ValueError, match=r"^Plant: integrator must be the error-controlled"):
        ec.Plant(M, m, integrator="rk4")


def test_bristle_deflection_is_a_state():
    p = lugre_plant()
    assert p.bristle_deflection == 0.0 and not p.stuck
    bound = BREAKAWAY / 1e5
    p.set_state(0.01, 0.0, bristle_deflection=0.5 * bound)
    assert (p.position, p.velocity, p.bristle_deflection) == (0.01, 0.0, 0.5 * bound)
    assert p.friction == pytest.approx(0.5 * BREAKAWAY, rel=1e-12)
    with pytest.raises(ValueError, match="^Plant: bristle_deflection must be within"):
        p.set_state(0.0, 0.0, bristle_deflection=1.5 * bound)
    static = ec.Plant(M, TABLE1)
    assert static.bristle_deflection == 0.0
    with pytest.raises(ValueError, match="no bristle state"):
        static.set_state(0.0, 0.0, bristle_deflection=1e-6)


# -- the behaviours --------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(v=st.floats(1e-4, 4.0), sign=st.sampled_from([-1.0, 1.0]))
def test_steady_state_is_the_static_map(v, sign):
    v *= sign
    p = lugre_plant(velocity=v)
    g = 2.64 + 5.27 * math.exp(-40.0 * v * v)
    p.set_state(0.0, v, bristle_deflection=math.copysign(g, v) / 1e5)
    tau = ec.friction_torque(v, TABLE1)
    for _ in range(50):
        p.step(tau, DT)
    assert p.velocity == pytest.approx(v, rel=1e-9)
    assert p.friction == pytest.approx(tau, rel=1e-9)
    assert p.bristle_deflection == pytest.approx(math.copysign(g, v) / 1e5, rel=1e-9)


@settings(max_examples=30, deadline=None)
@given(
    torques=st.lists(st.floats(-3 * BREAKAWAY, 3 * BREAKAWAY), min_size=1, max_size=12),
    hold=st.integers(1, 60),
    z0=st.floats(-1.0, 1.0),
    sigma0=st.sampled_from([1e4, 1e5, 1e6]),
)
def test_the_deflection_stays_within_its_bound(torques, hold, z0, sigma0):
    p = lugre_plant(sigma0)
    bound = BREAKAWAY / sigma0
    p.set_state(0.0, 0.0, bristle_deflection=z0 * bound)
    for tau in torques:
        for _ in range(hold):
            p.step(tau, DT)
            assert abs(p.bristle_deflection) <= bound * (1 + 1e-12)


def loading_cycle(plant, amplitude, periods=2000):
    t = np.arange(periods) * DT
    tau = amplitude * np.sin(2 * np.pi * t / (periods * DT))
    q, _ = plant.simulate(tau, DT)
    return tau, q


def test_presliding_is_elastic_with_hysteresis():
    tau, q = loading_cycle(lugre_plant(), 0.5 * BREAKAWAY)
    # A small displacement of the order of torque / sigma0, not exact rest.
    assert 0.3 * 0.5 * BREAKAWAY / 1e5 < np.max(np.abs(q)) < 3 * 0.5 * BREAKAWAY / 1e5
    # Hysteresis: the loading and unloading branches differ (the loop in
    # the torque-position plane has an area), and the joint does not come
    # back to where it started.
    area = abs(np.sum(0.5 * (q[1:] + q[:-1]) * np.diff(tau)))
    assert area > 1e-3 * np.max(np.abs(q)) * np.max(np.abs(tau))
    assert abs(q[-1]) > 1e-3 * np.max(np.abs(q))
    # The static map holds the joint exactly at rest instead.
    _, still = loading_cycle(ec.Plant(M, TABLE1), 0.5 * BREAKAWAY)
    assert np.all(still == 0.0)


def breakaway_torque(rate, threshold=0.05):
    """The torque of a ramp at ``rate`` [N m/s] when the velocity first
    exceeds ``threshold`` rad/s."""
    p = lugre_plant()
    tau = rate * np.arange(1, int(3 * BREAKAWAY / rate / DT)) * DT
    _, v = p.simulate(tau, DT)
    return tau[np.argmax(v > threshold)]


def test_breakaway_rises_with_the_rate_of_the_ramp():
    slow, fast = breakaway_torque(20.0), breakaway_torque(200.0)
    assert slow < fast, (slow, fast)
    # The static map breaks away at Fc + Fs at any rate (to the ramp's step).
    assert slow > 0.9 * BREAKAWAY


def test_friction_lags_the_velocity_in_sliding():
    def loop(frequency):
        p = lugre_plant(velocity=0.1)
        p.set_state(0.0, 0.1, bristle_deflection=(2.64 + 5.27 * math.exp(-0.4)) / 1e5)
        n = int(round(3 / frequency / DT))
        t = np.arange(n) * DT
        tau = ec.friction_torque(0.1, TABLE1) + 1.5 * np.sin(2 * np.pi * frequency * t)
        v, f = [], []
        for x in tau:
            p.step(x, DT)
            v.append(p.velocity)
            f.append(p.friction)
        v, f = np.array(v[n // 3 :]), np.array(f[n // 3 :])
        assert np.all(v > 0), "sliding throughout"
        return np.max(np.abs(f - ec.friction_torque(v, TABLE1)))

    fast, slow = loop(20.0), loop(0.2)
    # Under a fast periodic velocity the friction leaves the static curve
    # (a hysteresis loop in F against v); slowly, it follows it.
    assert fast > 0.02
    assert slow < 0.1 * fast, (fast, slow)


# -- closed loop and tools -------------------------------------------------------------


def lugre_config(sigma0=1e5, **fields):
    return ec.SimConfig().update(
        {"plant.friction": ec.LuGre(3.67, 2.64, 5.27, 40.0, sigma0), **fields}
    )


def test_the_paper_loop_runs_on_a_lugre_plant():
    cfg = lugre_config(duration=2.0)
    result = ec.simulate(cfg)
    metrics = result.metrics()
    # The controller's nominal model is the plant's static part: the same
    # run as with that part given.
    given = cfg.update({"controller.nominal": TABLE1})
    assert ec.simulate(given).metrics() == metrics
    assert math.isfinite(metrics["rms_error_counts"])
    # Tracking survives: within a few times the static plant's error.
    static = ec.simulate(ec.SimConfig(duration=2.0)).metrics()["rms_error_counts"]
    assert metrics["rms_error_counts"] < 10 * static
    assert metrics["rms_error_counts"] != static


@pytest.mark.filterwarnings("ignore:the estimator's window sat at its cap")
def test_sweep_and_compare_run_on_a_lugre_plant():
    frame = ec.sweep(
        lugre_config(duration=0.5),
        grid={"plant.friction.bristle_stiffness": [1e4, 1e5, 1e6]},
    )
    assert len(frame) == 3 and np.all(np.isfinite(frame["rms_error_counts"]))
    assert frame["rms_error_counts"].nunique() == 3
    rigid, flexible = _runs(lugre_config(duration=0.5))
    assert rigid.metrics()["rms_error_counts"] > 0
    assert math.isfinite(flexible.metrics()["rms_link_deflection"])


def test_a_lugre_config_field_of_the_static_kind_is_refused():
    with pytest.raises(ValueError, match="bristle_stiffness"):
        ec.SimConfig().update({"plant.friction.bristle_stiffness": 1e6}).to_dict()
    static = dataclasses.replace(
        ec.FrictionConfig(kind="lugre", bristle_stiffness=1e6), kind="static"
    )
    with pytest.raises(ValueError, match="bristle"):
        ec.PlantConfig(friction=static).to_dict()


# -- the integrator's tolerance ---------------------------------------------------------

#: The LuGre kind's default Taylor tolerance [rad] (docs/method.rst, "Dynamic
#: friction"), and the static map's (the preset's).
LUGRE_TOLERANCE, STATIC_TOLERANCE = 2e-10, PAPER["tolerance"]


def test_the_tolerance_left_to_the_plant_is_the_friction_kinds():
    assert ec.IntegratorConfig().tolerance is None
    assert lugre_plant().integrator.tolerance == LUGRE_TOLERANCE
    assert ec.Plant(M, TABLE1).integrator.tolerance == STATIC_TOLERANCE == 1e-13
    # Through the configuration: the kind picked, nothing else said.
    cfg = ec.SimConfig(plant=ec.PlantConfig(friction=ec.FrictionConfig(kind="lugre")))
    assert ec.Plant.from_config(cfg.plant).integrator.tolerance == LUGRE_TOLERANCE
    assert ec.Plant.from_config(ec.PlantConfig()).integrator.tolerance == STATIC_TOLERANCE
    # A given one is honoured by either kind.
    for tol in (1e-13, 1e-11):
        given = ec.IntegratorConfig(kind="taylor", tolerance=tol)
        assert lugre_plant(integrator=given).integrator.tolerance == tol
        assert ec.Plant(M, TABLE1, integrator=given).integrator.tolerance == tol


@pytest.mark.parametrize("friction", ["lugre", "static"])
def test_the_plant_says_its_tolerance_and_that_builds_the_same_plant(friction):
    plant = ec.Plant.from_config(ec.PlantConfig(friction=ec.FrictionConfig(kind=friction)))
    described = plant.config()
    want = LUGRE_TOLERANCE if friction == "lugre" else STATIC_TOLERANCE
    assert described.integrator == ec.IntegratorConfig(kind="taylor", tolerance=want)
    again = ec.Plant.from_config(described)
    assert again.config() == described
    torques = 1.5 * BREAKAWAY * np.sin(2 * np.pi * 2.0 * np.arange(400) * DT)
    q0, v0 = plant.simulate(torques, DT)
    q1, v1 = again.simulate(torques, DT)
    assert np.array_equal(q0, q1) and np.array_equal(v0, v1)


def test_the_default_lugre_loop_runs_at_its_tolerance_and_a_given_one_is_kept():
    def rms(tol):
        integrator = ec.IntegratorConfig(kind="taylor", tolerance=tol)
        plant = ec.PlantConfig(friction=ec.FrictionConfig(kind="lugre"), integrator=integrator)
        return ec.simulate(ec.SimConfig(plant=plant)).metrics()["rms_error_counts"]

    default = rms(None)
    assert default == rms(LUGRE_TOLERANCE)
    # 1e-13 given: the paper's 8 s loop on the LuGre plant at the static
    # plant's tolerance, the integration of the LuGre study's rows
    # (docs/method.rst), its recorded value.
    fine = rms(1e-13)
    assert fine == 3.8773645244509387
    assert default != fine
    # The static plant keeps its default: the paper preset.
    assert ec.simulate(ec.SimConfig()).metrics()["rms_error_counts"] == 10.283725236454757
