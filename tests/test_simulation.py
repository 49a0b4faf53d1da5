"""The closed loop: step() against run(), determinism, TOML, the paper preset."""

from __future__ import annotations

import dataclasses as dc
import math
import threading
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from encoder_ctrl import (
    ControllerConfig,
    EncoderConfig,
    EstimatorConfig,
    FlexibleConfig,
    IntegratorConfig,
    PlantConfig,
    ReferenceConfig,
    SimConfig,
    SimResult,
    Simulation,
    StepRecord,
    simulate,
)
from encoder_ctrl.config import FrictionConfig
from encoder_ctrl.preset import PAPER
from encoder_ctrl.results import COLUMNS

FIELDS = [name for name, _, _ in COLUMNS]


@pytest.fixture(scope="module")
def paper_run() -> SimResult:
    return simulate(SimConfig.paper())


def test_step_loop_equals_run() -> None:
    config = SimConfig.paper().replace(plant=PlantConfig(flexible=FlexibleConfig()))
    a, b = Simulation(config), Simulation(config)
    records = [a.step() for _ in range(700)]
    assert isinstance(records[0], StepRecord)
    bulk = b.run(steps=700)
    for name in FIELDS:
        np.testing.assert_array_equal(np.array([getattr(r, name) for r in records]),
                                      getattr(bulk, name), err_msg=name)  # fmt: skip
    # run() continues from the present state.
    c = Simulation(config)
    joined = SimResult.concatenate([c.run(steps=250), c.run(seconds=0.45)])
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(joined, name), getattr(bulk, name), err_msg=name)
    assert c.step_index == 700 and c.time == pytest.approx(0.7)


def test_same_seed_same_run_other_seed_other_encoder() -> None:
    config = SimConfig.paper().replace(encoder=EncoderConfig(edge_tolerance=0.3), duration=1.0)
    one, two = simulate(config), simulate(config)
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(one, name), getattr(two, name))
    other = simulate(config.replace(seed=1))
    assert not np.array_equal(one.count, other.count)


def test_paper_preset_tracks(paper_run: SimResult) -> None:
    """8 s of the paper's experiment. A reference implementation of the same
    preset gives about 10 counts RMS and 50 max; this one gives 10.3 and 51.8.
    Bounds at 1.5x those figures: a regression fails, noise does not."""
    m = paper_run.metrics()
    assert len(paper_run) == 8000
    assert np.all(np.isfinite(paper_run.position)) and np.all(np.isfinite(paper_run.torque))
    assert 5.0 < m["rms_error_counts"] < 15.0, m
    assert m["max_error_counts"] < 80.0, m
    assert m["rms_error_rad"] == pytest.approx(m["rms_error_counts"] * paper_run.resolution)
    # The joint really sticks and slips (friction > 1000x the inertial torque).
    assert 0.05 < m["fraction_stuck"] < 0.95 and m["stick_slip_transitions"] > 10
    # The error the controller sees differs from the true one by < 1 count.
    assert np.max(np.abs(paper_run.error - (paper_run.position - paper_run.ref_position))) <= (
        paper_run.resolution
    )


def test_default_integrator_keeps_the_paper_metrics(paper_run: SimResult) -> None:
    """The paper run's reported metrics with the default Taylor integrator
    move by less than 1 % against RK4 on the paper preset's 10 sub-steps (the
    semantics of docs/method.rst, "Discrete-time semantics"). Measured: the same count at
    every step, positions within 1.3e-8 count, every metric equal to 1e-10 relative; RK4
    on 5 sub-steps is held to the same bound."""
    m = paper_run.metrics()
    assert SimConfig.paper().plant.integrator.kind == "taylor"
    for substeps in (10, 5):
        rk4 = simulate(
            SimConfig.paper().replace(
                plant=PlantConfig(integrator=IntegratorConfig(kind="rk4", substeps=substeps))
            )
        )
        r = rk4.metrics()
        assert set(r) == set(m)
        for key, value in r.items():
            # Exact zeros (no link deflection on a rigid joint) stay zero.
            assert abs(m[key] - value) <= 0.01 * abs(value), (substeps, key, m[key], value)
        assert 10.2 < r["rms_error_counts"] < 10.4  # 10.28, the paper preset's figure
    rk4 = simulate(
        SimConfig.paper().replace(
            plant=PlantConfig(integrator=IntegratorConfig(kind="rk4", substeps=10))
        )
    )
    np.testing.assert_array_equal(paper_run.count, rk4.count)
    count = paper_run.resolution
    assert np.max(np.abs(paper_run.position - rk4.position)) < 1e-6 * count


def test_euler_chatters_several_times_more(paper_run: SimResult) -> None:
    euler = simulate(SimConfig.paper().replace(estimator=EstimatorConfig(kind="euler")))
    ratio = euler.metrics()["rms_torque_step"] / paper_run.metrics()["rms_torque_step"]
    assert ratio > 3.0, ratio  # measured: about 5x


def test_adaptation_lowers_error_under_mismatch() -> None:
    """Plant friction +30 % off the controller's nominal values (given
    explicitly: by default the model is the plant's), ripple kept: with the
    adaptive term the RMS error is lower than without it (measured: 11.0
    against 14.4 counts), the paper's claim that the constant part of the
    uncertainty does not set the error bound."""
    base = SimConfig.paper()
    f = base.plant.friction
    friction = dc.replace(f, viscous=1.3 * f.viscous, coulomb=1.3 * f.coulomb,
                          static=1.3 * f.static, stribeck=1.3 * f.stribeck)  # fmt: skip
    plant = dc.replace(base.plant, friction=friction, ripple_amplitude=PAPER["ripple_amplitude"])
    rms = {}
    for adaptive in (True, False):
        controller = dc.replace(base.controller, adaptive=adaptive, nominal=f)
        config = base.replace(plant=plant, controller=controller)
        rms[adaptive] = simulate(config).metrics()["rms_error_counts"]
    assert rms[True] < 0.9 * rms[False], rms


def test_baselines_and_switches_run() -> None:
    for controller in [
        ControllerConfig(kind="pd"),
        ControllerConfig(kind="nominal"),
        ControllerConfig(adaptive=False),
        ControllerConfig(robust=False),
        ControllerConfig(torque_limit=20.0),
    ]:
        result = simulate(SimConfig.paper().replace(controller=controller, duration=2.0))
        assert np.all(np.isfinite(result.torque))
        if controller.torque_limit is not None:
            assert np.max(np.abs(result.torque)) <= 20.0


def test_references_and_estimators_in_the_loop() -> None:
    ramp = simulate(SimConfig.paper().replace(
        reference=ReferenceConfig(kind="ramp", velocity=0.01), duration=2.0))  # fmt: skip
    assert ramp.ref_velocity[-1] == 0.01
    assert ramp.metrics()["rms_error_counts"] < 100
    t = np.arange(3000) * 1e-3
    sampled = ReferenceConfig(
        kind="sampled",
        sampled_position=tuple(0.001 * np.sin(t)),
        sampled_velocity=tuple(0.001 * np.cos(t)),
        sampled_acceleration=tuple(-0.001 * np.sin(t)),
        sampled_period=1e-3,
    )
    out = simulate(SimConfig.paper().replace(reference=sampled, duration=2.0))
    np.testing.assert_allclose(out.ref_position, 0.001 * np.sin(out.t), rtol=1e-9, atol=1e-15)
    fixed = simulate(SimConfig.paper().replace(
        estimator=EstimatorConfig(kind="fixed", steps=5), duration=1.0))  # fmt: skip
    assert np.all(fixed.window[5:] == 5)
    drive_estimator = EstimatorConfig(kind="differentiator", cutoff_hz=50.0)
    drive = simulate(SimConfig.paper().replace(estimator=drive_estimator, duration=1.0))
    assert np.all(np.isfinite(drive.velocity_estimate))
    by_r = simulate(SimConfig.paper().replace(
        estimator=EstimatorConfig(rel_accuracy=0.05), duration=1.0))  # fmt: skip
    assert np.all(by_r.window >= 0)


def test_metrics_and_pandas(paper_run: SimResult) -> None:
    m = paper_run.metrics()
    for key in ["rms_error_rad", "max_error_rad", "rms_error_counts", "max_error_counts",
                "rms_velocity_error", "rms_torque_step", "fraction_stuck",
                "stick_slip_transitions"]:  # fmt: skip
        assert key in m and math.isfinite(m[key])
    stuck = paper_run.stuck
    assert m["stick_slip_transitions"] == np.count_nonzero(stuck[:-1] & ~stuck[1:])
    expected = np.sqrt(np.mean(np.diff(paper_run.torque) ** 2))
    assert m["rms_torque_step"] == pytest.approx(expected)
    pd = pytest.importorskip("pandas")
    frame = paper_run.to_pandas()
    assert isinstance(frame, pd.DataFrame) and len(frame) == 8000
    assert set(FIELDS) - {"t"} <= set(frame.columns)


def test_concurrent_runs_agree() -> None:
    """Two simulations in two threads (run() releases the GIL) agree."""
    config = SimConfig.paper().replace(duration=1.0)
    results: list[SimResult] = []

    def work() -> None:
        results.append(simulate(config))

    threads = [threading.Thread(target=work) for _ in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    np.testing.assert_array_equal(results[0].position, results[1].position)


# -------------------------------------------------------------------- TOML

CONFIGS = [
    SimConfig.paper(),
    SimConfig.paper().replace(
        encoder=EncoderConfig(pulses_per_rev=4096, phase=0.25, edge_tolerance=0.1),
        estimator=EstimatorConfig(rel_accuracy=0.05, max_steps=50),
        plant=PlantConfig(inertia=1.1, flexible=FlexibleConfig(0.3, 60.0, 0.05), velocity=1e-3),
        controller=ControllerConfig(
            param_variation_bounds=(0.1, 0.2, 0.3, 0.4), torque_limit=30.0, adaptive=False
        ),  # fmt: skip
        reference=ReferenceConfig(
            kind="sampled",
            sampled_position=(0.0, 1e-3, 2e-3),
            sampled_velocity=(1.0, 1.0, 1.0),
            sampled_acceleration=(0.0, 0.0, 0.0),
            sampled_period=1e-3,
        ),
        period=5e-4,
        duration=0.1 + 0.2,
        seed=12345,
    ),  # fmt: skip
    SimConfig.paper().replace(
        controller=ControllerConfig(kind="pd", error_pole=123.456789),
        reference=ReferenceConfig(kind="ramp", velocity=-1e-7),
    ),  # fmt: skip
]


@pytest.mark.parametrize("config", CONFIGS)
def test_toml_round_trip(config: SimConfig, tmp_path: Path) -> None:
    path = tmp_path / "c.toml"
    config.save_toml(path)
    again = SimConfig.from_toml(path)
    assert again == config
    assert again.to_toml() == config.to_toml()
    again.validate()


@settings(max_examples=50, deadline=None)
@given(
    floats=st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=5,
                    max_size=5),
    seed=st.integers(-(2**63), 2**63 - 1),
)  # fmt: skip
def test_toml_round_trip_is_exact_for_any_float(floats: list[float], seed: int) -> None:
    config = SimConfig.paper().replace(
        plant=PlantConfig(position=floats[0], velocity=floats[1]),
        reference=ReferenceConfig(amplitude=floats[2], velocity=floats[3], start=floats[4]),
        seed=seed,
    )
    assert SimConfig.from_toml_string(config.to_toml()) == config


def test_partial_toml_takes_defaults() -> None:
    config = SimConfig.from_toml_string('duration = 2.0\n[estimator]\nkind = "euler"\n')
    assert config == SimConfig.paper().replace(duration=2.0,
                                               estimator=EstimatorConfig(kind="euler"))  # fmt: skip


# -------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "config, exc, words",
    [
        (SimConfig(period=0.0), ValueError, ["period: must be", "> 0"]),
        (SimConfig(duration=-1.0), ValueError, ["duration: must be", ">= 0"]),
        (SimConfig(seed=1.5), TypeError, ["seed: "]),  # type: ignore[arg-type]
        (SimConfig(encoder=EncoderConfig(pulses_per_rev=0)), ValueError,
         ["encoder.pulses_per_rev: must be an integer >= 1, got 0"]),
        (SimConfig(encoder=EncoderConfig(phase=1.5)), ValueError, ["encoder.phase: must be"]),
        (SimConfig(estimator=EstimatorConfig(kind="lms")), ValueError,
         ["estimator.kind: unknown variant `lms`", "`backward`", "`kalman`"]),
        (SimConfig(estimator=EstimatorConfig(max_steps=0)), ValueError,
         ["estimator.max_steps: must be an integer in [1, 1048576], got 0"]),
        (SimConfig(estimator=EstimatorConfig(max_steps="x")), TypeError,  # type: ignore[arg-type]
         ["estimator.max_steps: "]),
        (SimConfig(estimator=EstimatorConfig(min_pulses=5, rel_accuracy=0.1)), ValueError,
         ["estimator.rel_accuracy/min_pulses", "exactly one"]),
        (SimConfig(estimator=EstimatorConfig(kind="fixed", steps=0)), ValueError,
         ["estimator.steps: must be"]),
        (SimConfig(plant=PlantConfig(inertia=-1.0)), ValueError, ["plant.inertia: must be"]),
        (SimConfig(plant=PlantConfig(friction=FrictionConfig(coulomb=-1.0))), ValueError,
         ["plant.friction.coulomb: must be a finite number >= 0, got -1"]),
        (SimConfig(plant=PlantConfig(integrator=IntegratorConfig(kind="rk4", substeps=0))),
         ValueError, ["plant.integrator.substeps: must be"]),
        (SimConfig(plant=PlantConfig(integrator=IntegratorConfig(substeps=5))), ValueError,
         ["plant.integrator.substeps: a field of integrator kind 'rk4', not of 'taylor'"]),
        (SimConfig(plant=PlantConfig(integrator="euler")), ValueError,
         ["plant.integrator.kind: unknown variant `euler`, expected `taylor` or `rk4`"]),
        (SimConfig(plant=PlantConfig(integrator=IntegratorConfig(tolerance=0.0))), ValueError,
         ["plant.integrator.tolerance: must be in"]),
        (SimConfig(plant=PlantConfig(ripple_amplitude=3.0)), ValueError,
         ["plant.ripple_amplitude: must be", "coulomb"]),
        (SimConfig(plant=PlantConfig(flexible=FlexibleConfig(link_fraction=1.0))), ValueError,
         ["plant.flexible.link_fraction: must be"]),
        (SimConfig(controller=ControllerConfig(kind="lqr")), ValueError,
         ["controller.kind: unknown variant `lqr`"]),
        (SimConfig(controller=ControllerConfig(error_pole=-5.0)), ValueError,
         ["controller.error_pole: must be"]),
        (SimConfig(controller=ControllerConfig(param_boundary_layers=(0.1, 0.1))), ValueError,
         ["controller.param_boundary_layers: ", "length 4"]),
        (SimConfig(controller=ControllerConfig(nominal=FrictionConfig(stribeck=-1.0))),
         ValueError, ["controller.nominal.stribeck: must be"]),
        (SimConfig(reference=ReferenceConfig(kind="step")), ValueError,
         ["reference.kind: unknown variant `step`"]),
        (SimConfig(reference=ReferenceConfig(kind="sampled")), ValueError,
         ["reference.sampled_position: must be"]),
        (SimConfig(reference=ReferenceConfig(amplitude=math.nan)), ValueError,
         ["reference.amplitude: must be"]),
    ],
)  # fmt: skip
def test_bad_config_is_refused_before_running(
    config: SimConfig, exc: type, words: list[str]
) -> None:
    with pytest.raises(exc) as info:
        Simulation(config)
    for w in words:
        assert w in str(info.value), str(info.value)


def test_bad_run_arguments() -> None:
    sim = Simulation(SimConfig.paper())
    for kwargs, words in [
        ({}, ["exactly one", "neither"]),
        ({"steps": 3, "seconds": 1.0}, ["exactly one", "both"]),
        ({"seconds": -1.0}, ["seconds", ">= 0"]),
        ({"seconds": math.inf}, ["seconds"]),
        ({"steps": -2}, ["Simulation.run: steps must be an integer in [0, 1000000000], got -2"]),
        ({"steps": 10**12}, ["steps must be an integer in [0, 1000000000]"]),
    ]:
        with pytest.raises(ValueError) as info:
            sim.run(**kwargs)
        for w in words:
            assert w in str(info.value), (kwargs, str(info.value))
    with pytest.raises(TypeError):
        sim.run(steps=2.5)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="config must be a SimConfig"):
        Simulation({"period": 1e-3})  # type: ignore[arg-type]
    assert sim.step_index == 0  # nothing ran
    with pytest.raises(ValueError, match="controller.gains: unknown field `gains`"):
        SimConfig.from_toml_string("[controller]\ngains = 3\n")
    with pytest.raises(ValueError, match="speed: unknown field `speed`"):
        SimConfig.from_toml_string("speed = 3\n")


def test_unstable_loop_fails_cleanly() -> None:
    """Absurd gains drive the loop unstable: a RuntimeError naming the time,
    and the simulation refuses to go on; never a crash."""
    config = SimConfig.paper().replace(
        controller=ControllerConfig(kind="pd", error_pole=1e6, inertia=1e6), duration=5.0
    )
    sim = Simulation(config)
    with pytest.raises(RuntimeError, match="t = "):
        sim.run(seconds=5.0)
    with pytest.raises(RuntimeError):
        sim.step()


def test_bulk_calls_release_the_gil() -> None:
    """While run() and process() work in another thread, this thread keeps
    running Python: the longest pause it sees is far shorter than the call.
    (With the GIL held, the pause would be the whole call.)"""
    import time

    from encoder_ctrl import BackwardDifference

    counts = np.arange(6_000_000, dtype=np.int64) // 3
    jobs = {
        "run": lambda: Simulation(SimConfig.paper()).run(steps=600_000),
        "process": lambda: BackwardDifference(1e-3, 1e-3, min_pulses=100,
                                              max_steps=1000).process(counts),
    }  # fmt: skip
    for name, job in jobs.items():
        th = threading.Thread(target=job)
        t0 = time.perf_counter()
        th.start()
        # The longest pause between two looks, in constant memory (a list of
        # every look grows by millions a second while the call runs).
        last, longest, looks = t0, 0.0, 0
        while th.is_alive():
            time.sleep(1e-3)  # look every millisecond, leaving the GIL between looks
            now = time.perf_counter()
            longest, last, looks = max(longest, now - last), now, looks + 1
        th.join()
        total = time.perf_counter() - t0
        if looks < 2:
            longest = total
        assert total > 0.05, (name, total)  # long enough to tell
        assert longest < 0.5 * total, (name, longest, total)
