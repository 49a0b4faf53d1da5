"""Hardening: refused calls leave state as it was (a Hypothesis state
machine), Ctrl-C and out-of-memory in subprocesses, work kept on failure
(``err.partial``), and metrics over all steps whatever is recorded."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from typing import Any

import numpy as np
import pytest
from hypothesis import settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, invariant, rule

from encoder_ctrl import (
    BackwardDifference,
    ControllerConfig,
    DecompositionController,
    FrictionParams,
    PDController,
    Plant,
    SimConfig,
    SimResult,
    Simulation,
)

# ------------------------------------------------------- state machine


class LoopAndEstimator(RuleBasedStateMachine):
    """Valid and invalid calls mixed; after every refused call the object
    answers exactly as a twin that never saw it."""

    def __init__(self) -> None:
        super().__init__()
        config = SimConfig.paper().replace(duration=1.0)
        self.sim, self.twin = Simulation(config), Simulation(config)
        self.est = BackwardDifference(1e-3, 1e-3, min_pulses=3, max_steps=20)
        self.est_twin = BackwardDifference(1e-3, 1e-3, min_pulses=3, max_steps=20)
        self.ctl = DecompositionController(0.76, FrictionParams.paper(), 1e-3)
        self.ctl_twin = DecompositionController(0.76, FrictionParams.paper(), 1e-3)

    @rule(n=st.integers(0, 40))
    def run_steps(self, n: int) -> None:
        a, b = self.sim.run(steps=n), self.twin.run(steps=n)
        np.testing.assert_array_equal(a.position, b.position)

    @rule(bad=st.sampled_from([{"steps": -1}, {"steps": 2**63}, {"seconds": math.nan},
                               {"steps": 1, "record": 0}, {"seconds": "1"}]))  # fmt: skip
    def refused_run(self, bad: dict[str, Any]) -> None:
        before = self.sim.step_index
        with pytest.raises((ValueError, TypeError)):
            self.sim.run(**bad)
        assert self.sim.step_index == before

    @rule(counts=st.lists(st.integers(-(2**40), 2**40), max_size=30))
    def process(self, counts: list[int]) -> None:
        a = self.est.process(np.array(counts, dtype=np.int64))
        b = self.est_twin.process(np.array(counts, dtype=np.int64))
        np.testing.assert_array_equal(a.velocity, b.velocity)

    @rule(bad=st.sampled_from([2**63, 1.5, True, "3"]))
    def refused_update(self, bad: Any) -> None:
        with pytest.raises((ValueError, TypeError)):
            self.est.update(bad)

    @rule(bad=st.sampled_from([[0.5], np.zeros((2, 2), np.int64), ["x"]]))
    def refused_process(self, bad: Any) -> None:
        with pytest.raises((ValueError, TypeError)):
            self.est.process(bad)

    @rule(x=st.floats(-1e-3, 1e-3), v=st.floats(-1.0, 1.0))
    def control(self, x: float, v: float) -> None:
        assert self.ctl.update(x, v, 0.0, 0.0, 0.0) == self.ctl_twin.update(x, v, 0.0, 0.0, 0.0)

    @rule(bad=st.sampled_from([math.nan, math.inf, -math.inf, 1e308]))
    def refused_control(self, bad: float) -> None:
        with pytest.raises((ValueError, RuntimeError)):
            self.ctl.update(bad, bad, 0.0, 0.0, 0.0)

    @invariant()
    def same_as_twin(self) -> None:
        assert self.sim.step_index == self.twin.step_index
        assert self.est.window == self.est_twin.window
        assert self.est.velocity == self.est_twin.velocity
        np.testing.assert_array_equal(self.ctl.adaptive_estimate, self.ctl_twin.adaptive_estimate)


LoopAndEstimator.TestCase.settings = settings(max_examples=25, stateful_step_count=15,
                                              deadline=None)  # fmt: skip
TestLoopAndEstimator = LoopAndEstimator.TestCase


# ------------------------------------------------------------ controllers


@pytest.mark.parametrize("bad", [math.nan, math.inf, 1e308])
def test_controllers_refuse_non_finite_and_stay_usable(bad: float) -> None:
    for c in (DecompositionController(0.76, FrictionParams.paper(), 1e-3), PDController(0.76)):
        good = c.update(1e-5, 0.0, 0.0, 0.0, 0.0)
        with pytest.raises((ValueError, RuntimeError), match="update"):
            c.update(bad, 0.0, 0.0, 0.0, 0.0)
        c.reset()
        assert c.update(1e-5, 0.0, 0.0, 0.0, 0.0) == good


def test_torque_limit_never_passes_nan() -> None:
    c = PDController(0.76, torque_limit=5.0)
    with pytest.raises(ValueError):
        c.update(math.nan, 0.0, 0.0, 0.0, 0.0)
    assert abs(c.update(1.0, 0.0, 0.0, 0.0, 0.0)) == 5.0


# ------------------------------------------------------ work kept on failure


def test_a_failed_run_hands_back_its_steps() -> None:
    config = SimConfig.paper().replace(
        controller=ControllerConfig(kind="pd", error_pole=1e6, inertia=1e6), duration=5.0
    )
    sim = Simulation(config)
    with pytest.raises(RuntimeError) as info:
        sim.run(seconds=5.0)
    partial = info.value.partial  # type: ignore[attr-defined]
    assert isinstance(partial, SimResult)
    assert 0 < len(partial) == partial.steps == sim.step_index
    assert np.all(np.isfinite(partial.torque))


def test_a_failed_simulate_hands_back_its_steps() -> None:
    plant = Plant(1e-300, FrictionParams(0.0, 0.0, 0.0, 0.0))
    with pytest.raises(RuntimeError) as info:
        plant.simulate(np.full(100, 1e300), 1e-3)
    q, v = info.value.partial  # type: ignore[attr-defined]
    assert len(q) == len(v) < 100
    assert plant.position == (q[-1] if len(q) else 0.0)


# --------------------------------------------- metrics whatever is recorded


@pytest.mark.parametrize("record", ["none", 7, 1000])
def test_metrics_over_all_steps_whatever_is_recorded(record: str | int) -> None:
    """The core's summary against the arrays of a full run: equal to 1e-12
    relative (a compensated sum against numpy's pairwise one: both within a
    few ulps of the exact sum over 8000 terms)."""
    full = Simulation(SimConfig.paper()).run(steps=8000)
    part = Simulation(SimConfig.paper()).run(steps=8000, record=record)
    assert part.steps == 8000
    expected_len = 0 if record == "none" else math.ceil(8000 / int(record))
    assert len(part) == expected_len
    if record != "none":
        np.testing.assert_array_equal(part.position, full.position[:: int(record)])
    a, b = full.metrics(), part.metrics()
    assert a.keys() == b.keys()
    for k in a:
        assert b[k] == pytest.approx(a[k], rel=1e-12, abs=1e-300), k


def test_summaries_join_across_runs() -> None:
    sim = Simulation(SimConfig.paper())
    parts = [sim.run(steps=3000, record="none"), sim.run(steps=5000, record=10)]
    joined = SimResult.concatenate(parts)
    whole = Simulation(SimConfig.paper()).run(steps=8000).metrics()
    for k, v in joined.metrics().items():
        assert v == pytest.approx(whole[k], rel=1e-12, abs=1e-300), k


def test_concatenate_refuses_other_periods() -> None:
    a = Simulation(SimConfig.paper()).run(steps=3)
    b = Simulation(SimConfig.paper().replace(period=5e-4)).run(steps=3)
    with pytest.raises(ValueError, match="period"):
        SimResult.concatenate([a, b])


# ---------------------------------------------- Ctrl-C and out of memory


def _python(code: str, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


INTERRUPT = """
import os, signal, threading, time
import numpy as np
from encoder_ctrl import *
# Python's own handler, even when the suite runs with SIGINT ignored.
signal.signal(signal.SIGINT, signal.default_int_handler)
sim = Simulation()
data = {data}
start = {{}}
def fire():
    time.sleep(0.5)
    start["t"] = time.perf_counter()
    os.kill(os.getpid(), signal.SIGINT)
threading.Thread(target=fire, daemon=True).start()
try:
    {call}
    print("FINISHED")
except KeyboardInterrupt as err:
    latency = time.perf_counter() - start["t"]
    p = getattr(err, "partial", None)
    n = p.steps if hasattr(p, "steps") else len(p if not isinstance(p, tuple) else p[0])
    print(f"INTERRUPTED {{latency:.4f}} {{n}} {{sim.step_index}}")
"""


@pytest.mark.parametrize(
    ("data", "call"),
    [
        ("None", "sim.run(steps=2 * 10**7)"),
        ("np.full(10**8, 9.0)",
         "Plant(0.76, FrictionParams.paper(), velocity=0.5).simulate(data, 1e-3)"),
        ("np.arange(10**8) // 3",
         "BackwardDifference(1e-3, 1e-3, min_pulses=100, max_steps=1000).process(data)"),
        ("np.linspace(0, 1, 10**8)", "Encoder(1000).counts(data)"),
    ],
)  # fmt: skip
def test_ctrl_c_stops_a_long_call_promptly_with_what_was_done(data: str, call: str) -> None:
    """Measured here: under 5 ms for every call (2-core machine); the test
    allows 1 s so that a loaded CI machine does not fail it."""
    out = _python(INTERRUPT.format(data=data, call=call))
    assert "INTERRUPTED" in out.stdout, out.stdout + out.stderr
    _, latency, done, index = out.stdout.split()
    assert float(latency) < 1.0, latency
    assert int(done) > 0
    if call.startswith("sim.run"):
        assert int(index) == int(done)  # the loop stands after the kept steps
    print(f"{call}: KeyboardInterrupt after {1e3 * float(latency):.1f} ms")


def test_out_of_memory_is_a_memory_error_and_the_process_lives() -> None:
    out = _python(
        """
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (3_000_000_000, 3_000_000_000))
        import numpy as np
        from encoder_ctrl import *
        calls = {
            "run": lambda: Simulation().run(steps=10**9),
            "simulate": lambda: Plant(0.76, FrictionParams.paper()).simulate(
                np.zeros(2**28, np.float32), 1e-3),
            "process": lambda: BackwardDifference(1e-3, 1e-3, min_pulses=2,
                max_steps=10).process(np.zeros(2**28, np.int16)),
            "counts": lambda: Encoder(1000).counts(np.zeros(2**28, np.float32)),
            "sample": lambda: CosineReference().sample(np.zeros(2**28, np.float32)),
            "unwrap": lambda: unwrap_counts(np.zeros(2**28, np.int16), 16),
        }
        for name, call in calls.items():
            try:
                call()
                print(name, "NO ERROR")
            except MemoryError as e:
                print(name, "MemoryError", "bytes" in str(e) or "GiB" in str(e))
        sim = Simulation()
        print("alive", len(sim.run(steps=10)))
        """
    )
    lines = out.stdout.splitlines()
    assert out.returncode == 0, out.stderr
    for name in ("run", "simulate", "process", "counts", "sample", "unwrap"):
        assert f"{name} MemoryError True" in lines, out.stdout + out.stderr
    assert "alive 10" in lines


def test_a_simulation_busy_in_another_thread_waits_for_it() -> None:
    import threading
    import time

    sim = Simulation(SimConfig.paper())
    started = threading.Event()
    result: dict[str, Any] = {}

    def long_run() -> None:
        started.set()
        result["r"] = sim.run(steps=3_000_000, record="none")

    th = threading.Thread(target=long_run)
    th.start()
    started.wait()
    time.sleep(0.05)
    assert sim.period == 1e-3 and sim.resolution > 0  # readable meanwhile, never waits
    record = sim.step()  # waits for the run, then takes the next step
    th.join()
    assert result["r"].steps == 3_000_000
    assert record.t == 3_000_000 * 1e-3 or record.t == 0.0
    assert sim.step_index == 3_000_001
