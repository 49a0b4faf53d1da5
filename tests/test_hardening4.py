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
