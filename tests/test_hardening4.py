"""Hardening, round 4: a stop inside one long plant step, a plant shared by
threads, the overflow messages' own ranges, the order of ``kind`` in a
section, the ripple on a trend, the BOM of a counts log, and a Dask sweep
stopped on its workers."""

from __future__ import annotations

import copy
import subprocess
import sys
import textwrap
import threading
import time
from typing import Any

import numpy as np
import pytest

import encoder_ctrl as ec
from encoder_ctrl import _core

# ------------------------------------------------ a stop inside one long step

#: Configurations whose every step is 2**20 RK4 sub-steps of a sliding joint
#: (about 0.1 s a step here; seconds on a loaded machine).
LONG_STEPS = [
    ("rigid", {}),
    ("flexible", {"plant.flexible": ec.FlexibleMode.paper().config()}),
]


def _long_step_config(extra: dict[str, Any]) -> ec.SimConfig:
    return ec.SimConfig.paper().update(
        {
            "plant.integrator.kind": "rk4",
            "plant.integrator.substeps": 2**20,
            "plant.velocity": 1.0,
            **extra,
        }
    )


def _same_result(a: Any, b: Any) -> None:
    assert (a.resolution, a.period, a.start, a.steps) == (b.resolution, b.period, b.start, b.steps)
    for name in a.columns():
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


@pytest.mark.parametrize(("what", "extra"), LONG_STEPS, ids=[w for w, _ in LONG_STEPS])
def test_cancel_cuts_one_long_step_and_undoes_it(what: str, extra: dict[str, Any]) -> None:
    """A run of ONE step, cancelled 20 ms into it: without a check inside the
    step it would complete (no ``Cancelled``). The step is undone: the
    simulation goes on bit for bit as a twin that never started it."""
    sim = ec.Simulation(_long_step_config(extra))
    sim.run(steps=2, record="none")
    twin = copy.deepcopy(sim)
    t0 = time.perf_counter()
    twin.run(steps=1, record="none")
    step_time = time.perf_counter() - t0
    twin = copy.deepcopy(sim)
    caught: dict[str, Any] = {}

    def work() -> None:
        try:
            sim.run(steps=1)
            caught["finished"] = True
        except ec.Cancelled as err:
            caught["err"] = err
            caught["at"] = time.perf_counter()

    th = threading.Thread(target=work)
    th.start()
    time.sleep(min(0.02, step_time / 4))
    asked = time.perf_counter()
    sim.cancel()
    th.join(timeout=60)
    assert not th.is_alive()
    assert "finished" not in caught, f"the step ran to its end ({step_time:.3f} s a step)"
    latency = caught["at"] - asked
    print(f"{what}: a step {1e3 * step_time:.0f} ms, stopped {1e3 * latency:.1f} ms after cancel()")
    assert latency < 0.3
    assert caught["err"].partial.steps == 0
    assert sim.step_index == twin.step_index == 2
    _same_result(sim.run(steps=2), twin.run(steps=2))


INTERRUPT_STEP = """
import os, signal, threading, time
import numpy as np
import encoder_ctrl as ec
signal.signal(signal.SIGINT, signal.default_int_handler)
plant = ec.Plant(0.76, ec.FrictionParams.paper(), velocity=1.0{extra},
    integrator=ec.IntegratorConfig(kind="rk4", substeps=2**20))
before = (plant.position, plant.velocity, plant.link_position, plant.link_velocity)
start = {{}}
def fire():
    time.sleep(0.02)
    start["t"] = time.perf_counter()
    os.kill(os.getpid(), signal.SIGINT)
threading.Thread(target=fire, daemon=True).start()
try:
    {call}
    print("FINISHED")
except KeyboardInterrupt as err:
    latency = time.perf_counter() - start["t"]
    after = (plant.position, plant.velocity, plant.link_position, plant.link_velocity)
    print("INTERRUPTED", f"{{latency:.4f}}", after == before)
"""


@pytest.mark.parametrize(
    ("what", "extra", "call"),
    [
        ("step, rigid", "", "plant.step(0.0, 1e-3)"),
        ("step, flexible", ", flexible=ec.FlexibleMode.paper()", "plant.step(0.0, 1e-3)"),
        ("simulate, rigid", "", "plant.simulate(np.zeros(3), 1e-3)"),
    ],
)
def test_ctrl_c_cuts_one_long_plant_step_and_leaves_the_plant_as_before(
    what: str, extra: str, call: str
) -> None:
    code = INTERRUPT_STEP.format(extra=extra, call=call)
    out = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    assert "INTERRUPTED" in out.stdout, out.stdout + out.stderr
    _, latency, same = out.stdout.split()
    print(f"{what}: KeyboardInterrupt {1e3 * float(latency):.1f} ms after SIGINT")
    assert float(latency) < 0.3
    assert same == "True"


# ------------------------------------------------ a plant shared by threads


def test_a_plant_shared_by_threads_serialises_its_calls() -> None:
    """Four threads step, simulate, read and reset one plant: no call fails,
    and every simulate() is whole (its chunk equals a serial run from the
    state it started at)."""
    config = ec.PlantConfig()
    plant = ec.Plant.from_config(config)
    errors: list[BaseException] = []
    torques = np.full(5_000, 9.0)
    runs: list[tuple[tuple[float, float], Any]] = []
    lock = threading.Lock()

    def simulate() -> None:
        try:
            for _ in range(5):
                plant.set_state(0.0, 0.0)
                q, _v = plant.simulate(torques, 1e-3)
                with lock:
                    runs.append(((0.0, 0.0), q))
        except BaseException as err:
            errors.append(err)

    def poke() -> None:
        try:
            for _ in range(300):
                _ = (plant.position, plant.velocity, plant.stuck, plant.friction, plant.config())
                copy.deepcopy(plant)
        except BaseException as err:
            errors.append(err)

    threads = [threading.Thread(target=simulate) for _ in range(2)]
    threads += [threading.Thread(target=poke) for _ in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=120)
    assert not any(th.is_alive() for th in threads)
    assert not errors, errors
    serial = ec.Plant.from_config(config).simulate(torques, 1e-3)[0]
    assert len(runs) == 10
    for _, q in runs:
        np.testing.assert_array_equal(q, serial)


def test_a_plant_call_from_a_signal_handler_inside_its_own_call_is_refused() -> None:
    out = subprocess.run(
        [
            sys.executable,
            "-c",
            textwrap.dedent(
                """
                import signal
                import numpy as np
                import encoder_ctrl as ec
                plant = ec.Plant.from_config(ec.PlantConfig())
                seen = []
                def handler(signum, frame):
                    try:
                        plant.position
                        seen.append("ran")
                    except RuntimeError as err:
                        seen.append(str(err))
                    raise KeyboardInterrupt
                torques = np.full(3 * 10**7, 9.0)
                signal.signal(signal.SIGALRM, handler)
                signal.setitimer(signal.ITIMER_REAL, 0.05)
                try:
                    plant.simulate(torques, 1e-3)
                except KeyboardInterrupt:
                    pass
                print(seen[0])
                """
            ),
        ],
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    assert "Plant is in use by another call in this thread" in out.stdout, out.stdout


def test_a_plant_copy_goes_on_as_the_original_and_keeps_a_subclass() -> None:
    class Mine(ec.Plant):
        pass

    plant = Mine.from_config(ec.PlantConfig())
    plant.tag = [1]  # type: ignore[attr-defined]
    plant.simulate(np.full(100, 9.0), 1e-3)
    for twin in (copy.copy(plant), copy.deepcopy(plant)):
        assert type(twin) is Mine and twin.tag == [1]  # type: ignore[attr-defined]
        a = plant.__copy__().simulate(np.full(50, -9.0), 1e-3)
        b = twin.simulate(np.full(50, -9.0), 1e-3)
        np.testing.assert_array_equal(a[0], b[0])


# ------------------------------------ an int beyond 64 bits: the own range

R, T = 1e-3, 1e-3
OVERFLOW = [
    ("steps", lambda v: _core.Simulation._steps(v), "steps must be an integer in [0, 10**9]"),
    (
        "every",
        lambda v: _core.Simulation({})._run(1, v),
        "every must be an integer in [0, 2**63)",
    ),
    ("window steps", lambda v: ec.FixedWindow(R, T, v), "steps must be an integer in [1, 2**20]"),
    (
        "max_steps",
        lambda v: ec.BackwardDifference(R, T, min_pulses=1, max_steps=v),
        "max_steps must be an integer in [1, 2**20]",
    ),
    (
        "min_pulses",
        lambda v: ec.BackwardDifference(R, T, min_pulses=v, max_steps=100),
        "min_pulses must be an integer in [1, 2**63)",
    ),
    ("pulses_per_rev", lambda v: ec.Encoder(v), "pulses_per_rev must be an integer in [1, 2**63)"),
    (
        "bits",
        lambda v: _core.unwrap_counts(np.zeros(3, np.int64), v),
        "bits must be one of 8, 16, 32",
    ),
    (
        "threads",
        lambda v: _core.run_batch([{}], threads=v),
        "threads must be an integer in [1, 1024]",
    ),
    # Any 64-bit value is accepted: the 64-bit range is the parameter's own.
    ("seed", lambda v: ec.Encoder(1000, seed=v), "seed must be an integer in [-2**63, 2**63)"),
    ("count", lambda v: ec.Euler(R, T).update(v), "count must be an integer in [-2**63, 2**63)"),
]


@pytest.mark.parametrize(("what", "call", "words"), OVERFLOW, ids=[o[0] for o in OVERFLOW])
@pytest.mark.parametrize("sign", [1, -1])
def test_an_int_beyond_64_bits_gets_the_parameters_own_range(
    what: str, call: Any, words: str, sign: int
) -> None:
    with pytest.raises(ValueError) as info:
        call(sign * 2**70)
    assert words in str(info.value), str(info.value)


# ------------------------------------------------ a ripple on a linear trend

Q = np.linspace(0.0, 2.0, 4000)
NOISE = np.random.default_rng(0).standard_normal(Q.size)
RIPPLE = np.sin(2 * np.pi * Q / 0.05 + 0.7)


@pytest.mark.parametrize(
    ("what", "torque", "velocity", "amplitude"),
    [
        ("rising trend", 2.0 + 0.3 * Q + 0.1 * RIPPLE, 0.5, 0.1),
        ("falling steep trend, noise", 2.0 - 1.5 * Q + 0.1 * RIPPLE + 0.01 * NOISE, 0.5, 0.1),
        ("small ripple, trend, noise", 2.0 + 0.3 * Q + 0.03 * RIPPLE + 0.01 * NOISE, 0.5, 0.03),
        ("trend at both signs", np.where(Q < 1, 1, -1) * (2 + 0.8 * Q + 0.1 * RIPPLE), None, 0.1),
        ("no trend (as before)", 2.0 + 0.1 * RIPPLE + 0.01 * NOISE, 0.5, 0.1),
    ],
)
def test_a_ripple_on_a_linear_trend_is_detected(
    what: str, torque: Any, velocity: float | None, amplitude: float
) -> None:
    from encoder_ctrl.identify import fit_ripple

    v = np.where(Q < 1, 0.5, -0.5) if velocity is None else np.full(Q.size, velocity)
    fit = fit_ripple(Q, torque, v)
    assert fit.detected, fit
    assert fit.amplitude == pytest.approx(amplitude, rel=0.02)
    assert fit.period == pytest.approx(0.05, rel=1e-3)
    assert fit.phase == pytest.approx(0.7, abs=0.05)


# ------------------------------------------------ a byte-order mark in a log

BOM = b"\xef\xbb\xbf"


@pytest.mark.parametrize(
    ("what", "data", "counts", "floats"),
    [
        ("BOM, LF", BOM + b"c,v\n5,0.5\n6,1.5\n", [5, 6], [0.5, 1.5]),
        ("BOM, CRLF", BOM + b"c,v\r\n5,0.5\r\n6,1.5\r\n", [5, 6], [0.5, 1.5]),
        ("BOM, spaces", BOM + b" c , v \n 5 , 0.5\n6,1.5", [5, 6], [0.5, 1.5]),
        ("no BOM", b"c,v\n5,0.5\n6,1.5\n", [5, 6], [0.5, 1.5]),
    ],
)
def test_a_leading_byte_order_mark_is_read_by_both_log_readers(
    tmp_path: Any, what: str, data: bytes, counts: list[int], floats: list[float]
) -> None:
    from encoder_ctrl.logs import read_counts, read_float_columns

    path = tmp_path / "log.csv"
    path.write_bytes(data)
    assert read_counts(path, "c").tolist() == counts
    assert read_float_columns(path, ["v"])["v"].tolist() == floats


@pytest.mark.parametrize(
    ("what", "data", "words"),
    [
        ("a BOM inside", b"c,v\n5,0.5\n" + BOM + b"6,1.5\n", "line 3"),
        (
            "two BOMs",
            BOM + BOM + b"c,v\n5,0.5\n",
            "line 1: column must be one of the header's names",
        ),
    ],
)
def test_a_byte_order_mark_elsewhere_is_refused_naming_the_place(
    tmp_path: Any, what: str, data: bytes, words: str
) -> None:
    from encoder_ctrl.logs import read_counts

    path = tmp_path / "log.csv"
    path.write_bytes(data)
    with pytest.raises(ValueError) as info:
        read_counts(path, "c")
    assert words in str(info.value) and str(path) in str(info.value), str(info.value)


# ------------------------------------ a Dask sweep stopped: its running tasks


@pytest.fixture(scope="module")
def client() -> Any:
    """A LocalCluster of two single-thread worker processes."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - the test extra installs Dask
        pytest.skip("dask.distributed is not installed")
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()


def _busy(client: Any) -> int:
    """Tasks executing on the workers now."""
    counts = client.run(lambda dask_worker: len(dask_worker.state.executing))
    return int(sum(counts.values()))


@pytest.mark.parametrize(
    ("what", "stop"),
    [("Ctrl-C", KeyboardInterrupt), ("an exception of progress", ValueError)],
)
def test_a_stopped_dask_sweep_stops_its_running_tasks(client: Any, what: str, stop: type) -> None:
    """Runs of 10**8 steps (a minute each) on both workers: after the sweep
    is stopped on the client the workers are idle within a second, and a
    new task runs at once."""
    long = ec.SimConfig.paper().update({"duration": 1e5, "encoder.edge_tolerance": 0.2})
    started: dict[str, float] = {}

    def progress(done: int) -> None:
        deadline = time.monotonic() + 30
        while _busy(client) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _busy(client) == 2, "the runs did not start"
        started["t"] = time.monotonic()
        raise stop("stop")

    with pytest.raises(stop):
        ec.sweep(long, seeds=4, executor=client, progress=progress)
    deadline = time.monotonic() + 20
    while _busy(client) and time.monotonic() < deadline:
        time.sleep(0.02)
    idle = time.monotonic() - started["t"]
    print(f"{what}: the workers idle {1e3 * idle:.0f} ms after the stop")
    assert _busy(client) == 0 and idle < 2.0
    assert not client.futures
    task = client.submit(lambda: 42, pure=False)
    assert task.result(timeout=10) == 42
    del task


def test_a_dask_sweep_not_stopped_is_unchanged(client: Any) -> None:
    base = ec.SimConfig.paper().update({"duration": 0.2, "encoder.edge_tolerance": 0.2})
    local = ec.sweep(base, seeds=4)
    remote = ec.sweep(base, seeds=4, executor=client)
    for column in local.columns:
        assert local[column].tolist() == remote[column].tolist() or np.allclose(
            local[column].to_numpy(float), remote[column].to_numpy(float), equal_nan=True
        )


# ------------------------------------------- ``kind`` anywhere in its table

KIND_LATER = [
    ({"estimator": {"steps": 7, "kind": "fixed"}}, {"estimator": {"kind": "fixed", "steps": 7}}),
    (
        {"plant": {"friction": {"coulomb": 1.5, "viscous": 2.0, "kind": "static"}}},
        {"plant": {"friction": {"kind": "static", "coulomb": 1.5, "viscous": 2.0}}},
    ),
    (
        {"plant": {"integrator": {"substeps": 12, "kind": "rk4"}}},
        {"plant": {"integrator": {"kind": "rk4", "substeps": 12}}},
    ),
    (
        {"controller": {"inertia": 0.7, "error_pole": 30.0, "kind": "pd"}},
        {"controller": {"kind": "pd", "inertia": 0.7, "error_pole": 30.0}},
    ),
    (
        {"reference": {"velocity": 0.2, "kind": "ramp"}},
        {"reference": {"kind": "ramp", "velocity": 0.2}},
    ),
]


@pytest.mark.parametrize(("later", "first"), KIND_LATER, ids=[str(k[0]) for k in KIND_LATER])
def test_a_kind_later_in_its_table_reads_as_a_kind_first(
    later: dict[str, Any], first: dict[str, Any]
) -> None:
    assert _core.normalize_config(later) == _core.normalize_config(first)
    assert _core.normalize_config(later) != _core.normalize_config({})
    _core.validate_config(later)
    a = _core.run_batch([{**later, "duration": 0.05}])
    b = _core.run_batch([{**first, "duration": 0.05}])
    np.testing.assert_array_equal(a["metrics"], b["metrics"])


@pytest.mark.parametrize(
    ("data", "path", "exc", "words"),
    [
        (
            {"estimator": {"max_steps": "x", "kind": "backward"}},
            "estimator.max_steps",
            ec.ConfigTypeError,
            "invalid type",
        ),
        ({"estimator": {"foo": 1, "kind": "backward"}}, "estimator.foo", ec.ConfigError, "foo"),
        (
            {"estimator": {"max_steps": 5, "kind": "fixed"}},
            "estimator.max_steps",
            ec.ConfigError,
            "unknown field `max_steps`",
        ),
        (
            {"plant": {"friction": {"coulomb": "a", "kind": "static"}}},
            "plant.friction.coulomb",
            ec.ConfigTypeError,
            "invalid type",
        ),
        (
            {"estimator": {"steps": 5, "kind": "kalmanx"}},
            "estimator.kind",
            ec.ConfigError,
            "kalmanx",
        ),
    ],
)
def test_an_error_before_a_later_kind_keeps_its_path(
    data: dict[str, Any], path: str, exc: type, words: str
) -> None:
    for call in (_core.validate_config, _core.normalize_config, _core.Simulation):
        with pytest.raises(exc) as info:
            call(data)
        assert info.value.path == path  # type: ignore[attr-defined]
        assert words in str(info.value) and "\x01" not in str(info.value)


# ------------------------------------------------ fit_friction's memory


def _friction_log(n: int, outliers: float, seed: int = 1) -> tuple[Any, Any]:
    from encoder_ctrl.friction import friction_torque

    rng = np.random.default_rng(seed)
    speeds = np.array([0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2, 2.0, 3.0])
    v = np.repeat(np.concatenate([speeds, -speeds]), n // 20)
    v = v + 0.002 * rng.standard_normal(v.size)
    tau = friction_torque(v, ec.FrictionParams.paper()) + 0.05 * rng.standard_normal(v.size)
    bad = rng.random(v.size) < outliers
    tau[bad] += 20.0 * np.sign(v[bad])
    return v, tau


@pytest.mark.parametrize(
    ("loss", "outliers"),
    [("linear", 0.0), ("soft_l1", 0.0), ("soft_l1", 0.02), ("cauchy", 0.05), ("huber", 0.02)],
)
def test_a_large_friction_fit_in_bins_equals_the_fit_of_every_sample(
    monkeypatch: Any, loss: str, outliers: float
) -> None:
    """Above BIN_ABOVE samples the fit is of bin means, reweighted for a
    robust loss: the same coefficients and standard errors as the fit of
    every sample (the same data fitted with the bins turned off)."""
    import warnings

    import encoder_ctrl.identify.friction as friction

    v, tau = _friction_log(60_000, outliers)
    assert v.size > friction.BIN_ABOVE
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ec.identify.IdentificationWarning)
        binned = friction.fit_friction(v, tau, loss=loss)
        monkeypatch.setattr(friction, "BIN_ABOVE", 10**12)
        each = friction.fit_friction(v, tau, loss=loss)
    for name in friction.PARAM_NAMES:
        assert getattr(binned.params, name) == pytest.approx(getattr(each.params, name), rel=1e-5)
        assert binned.stderr[name] == pytest.approx(each.stderr[name], rel=1e-3)
    assert binned.residual_rms == pytest.approx(each.residual_rms, rel=1e-6)
    truth = ec.FrictionParams.paper()
    for name in friction.PARAM_NAMES:  # the outliers are down-weighted, as before
        assert getattr(binned.params, name) == pytest.approx(getattr(truth, name), rel=0.01)


def test_fit_friction_memory_per_million_samples() -> None:
    """10**6 samples (16 MB of input): a peak of 154 MB here, 384 MB when
    every sample went through scipy's least_squares."""
    import tracemalloc

    from encoder_ctrl.identify import fit_friction

    v, tau = _friction_log(10**6, 0.0)
    tracemalloc.start()
    try:
        fit_friction(v, tau)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    print(f"fit_friction, 10**6 samples: peak {peak / 1e6:.0f} MB")
    assert peak < 200e6


@pytest.mark.parametrize(
    ("data", "path", "words"),
    [
        (
            {"plant": {"friction": {"coulomb": 10**400, "kind": "static"}}},
            "plant.friction.coulomb",
            "must be a finite number (within about 1.8e308), got 100000... (an integer of 401",
        ),
        (
            {"estimator": {"max_steps": -(2**70), "kind": "backward"}},
            "estimator.max_steps",
            "must be an integer in [-2**63, 2**63), got -1180591620717411303424",
        ),
        (
            {"estimator": {"steps": 10**40, "kind": "fixed"}},
            "estimator.steps",
            "must be an integer in [-2**63, 2**63), got 100000... (an integer of 41 digits)",
        ),
    ],
)
def test_an_int_beyond_64_bits_before_a_later_kind_is_refused_as_in_place(
    data: dict[str, Any], path: str, words: str
) -> None:
    for call in (_core.validate_config, _core.normalize_config, _core.Simulation):
        with pytest.raises(ec.ConfigError) as info:
            call(data)
        assert info.value.path == path
        assert words in str(info.value), str(info.value)
