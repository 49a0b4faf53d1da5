"""Hardening, round 3 (the binding and the results): strict numbers that name
their parameter, objects shared between threads, copying and pickling,
immutable results, and stopping long calls (Ctrl-C, ``Simulation.cancel``).

Every table has one row per case; each check can fail.
"""

from __future__ import annotations

import ast
import copy
import multiprocessing
import pickle
import re
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import encoder_ctrl as ec
from encoder_ctrl import _core

# The paper loop's window sits at its cap in short runs; that warning is
# another test's subject.
pytestmark = pytest.mark.filterwarnings("ignore::encoder_ctrl.simulation.WindowAtCapWarning")

R, T = 2 * np.pi / 1000, 1e-3
STUB = Path(ec.__file__).with_name("_core.pyi")


# ------------------------------------------------ strict numbers, named
#
# Every numeric parameter of the compiled classes and functions, with a
# valid call to perturb: (call name, callable, valid keyword arguments).


def _sampled(**kw: Any) -> Any:
    z = np.zeros(4)
    return ec.SampledReference(z, z, z, **kw)


def _fp() -> Any:
    return ec.FrictionParams.paper()


def _plant() -> Any:
    return ec.Plant(0.76, ec.FrictionParams.paper())


def _estimator(cls: Any, **kw: Any) -> Any:
    return cls(R, T, **kw)


CALLS: list[tuple[str, Callable[..., Any], dict[str, Any]]] = [
    (
        "FrictionParams",
        ec.FrictionParams,
        {"viscous": 0.1, "coulomb": 0.2, "static": 0.1, "stribeck": 1.0},
    ),
    (
        "FlexibleMode",
        ec.FlexibleMode,
        {"link_fraction": 0.3, "frequency_hz": 20.0, "damping_ratio": 0.05},
    ),
    (
        "Encoder",
        ec.Encoder,
        {"pulses_per_rev": 1000, "phase": 0.1, "edge_tolerance": 0.1, "seed": 3},
    ),
    (
        "Encoder.from_config",
        lambda **kw: ec.Encoder.from_config(ec.EncoderConfig(), **kw),
        {"seed": 3},
    ),
    ("Encoder.edge_position", lambda **kw: ec.Encoder(1000).edge_position(**kw), {"index": 4}),
    ("Encoder.count", lambda **kw: ec.Encoder(1000).count(**kw), {"position": 0.5}),
    ("unwrap_counts", lambda **kw: _core.unwrap_counts(np.zeros(3, np.int64), **kw), {"bits": 16}),
    (
        "BackwardDifference",
        ec.BackwardDifference,
        {"resolution": R, "period": T, "min_pulses": 3, "max_steps": 30},
    ),
    (
        "BackwardDifference(rel_accuracy)",
        ec.BackwardDifference,
        {"resolution": R, "period": T, "rel_accuracy": 0.1, "max_steps": 30},
    ),
    (
        "BackwardDifference.from_config",
        lambda **kw: ec.BackwardDifference.from_config(ec.EstimatorConfig(), **kw),
        {"resolution": R, "period": T},
    ),
    (
        "BackwardDifference.update",
        lambda **kw: ec.BackwardDifference(R, T, min_pulses=3, max_steps=9).update(**kw),
        {"count": 4},
    ),
    ("Euler", ec.Euler, {"resolution": R, "period": T}),
    ("FixedWindow", ec.FixedWindow, {"resolution": R, "period": T, "steps": 4}),
    (
        "Differentiator",
        ec.Differentiator,
        {"resolution": R, "period": T, "cutoff_hz": 50.0, "noise": 0.01, "seed": 5},
    ),
    ("Foaw", ec.Foaw, {"resolution": R, "period": T, "max_steps": 20, "noise_band": 1.0}),
    (
        "KalmanFilter",
        ec.KalmanFilter,
        {"resolution": R, "period": T, "accel_noise": 1.0, "meas_var": 1e-6, "init_vel_var": 1.0},
    ),
    ("TrackingLoop", ec.TrackingLoop, {"resolution": R, "period": T, "bandwidth_hz": 20.0}),
    ("TrackingLoop.max_bandwidth_hz", ec.TrackingLoop.max_bandwidth_hz, {"period": T}),
    (
        "DecompositionController",
        ec.DecompositionController,
        {
            "inertia": 0.76,
            "nominal": ec.FrictionParams.paper(),
            "period": T,
            "error_pole": 50.0,
            "adaptation_gain": 1.0,
            "boundary_layer": 0.01,
            "nonparametric_bound": 0.1,
            "torque_limit": 10.0,
        },
    ),
    (
        "DecompositionController.from_config",
        lambda **kw: ec.DecompositionController.from_config(
            ec.ControllerConfig(), friction=ec.FrictionParams.paper(), **kw
        ),
        {"period": T, "inertia": 0.76},
    ),
    (
        "DecompositionController.update",
        lambda **kw: ec.DecompositionController(0.76, ec.FrictionParams.paper(), T).update(**kw),
        {
            "position": 0.1,
            "velocity": 0.2,
            "ref_position": 0.1,
            "ref_velocity": 0.1,
            "ref_acceleration": 0.0,
        },
    ),
    ("PDController", ec.PDController, {"inertia": 0.76, "error_pole": 50.0, "torque_limit": 5.0}),
    (
        "NominalController",
        ec.NominalController,
        {
            "inertia": 0.76,
            "nominal": ec.FrictionParams.paper(),
            "error_pole": 50.0,
            "torque_limit": 5.0,
        },
    ),
    ("CosineReference", ec.CosineReference, {"amplitude": 1.0, "angular_frequency": 2.0}),
    (
        "SineReference",
        ec.SineReference,
        {"amplitude": 1.0, "frequency_hz": 2.0, "phase": 0.1, "offset": 0.2},
    ),
    ("RampReference", ec.RampReference, {"velocity": 1.0, "start": 0.5}),
    (
        "MinJerkReference",
        ec.MinJerkReference,
        {"amplitude": 0.1, "move_time": 0.5, "dwell": 0.1},
    ),
    ("SampledReference", _sampled, {"period": T}),
    ("CosineReference.at", lambda **kw: ec.CosineReference().at(**kw), {"t": 0.5}),
    ("Plant.step", lambda **kw: _plant().step(**kw), {"torque": 1.0, "dt": T}),
    ("Plant.simulate", lambda **kw: _plant().simulate(np.zeros(3), **kw), {"dt": T}),
    ("Plant.set_state", lambda **kw: _plant().set_state(**kw), {"position": 0.1, "velocity": 0.2}),
    (
        "Plant.set_state(bristle)",
        lambda **kw: ec.Plant(0.76, ec.LuGre.paper()).set_state(0.1, 0.2, **kw),
        {"bristle_deflection": 1e-5},
    ),
    (
        "LuGre",
        ec.LuGre,
        {
            "viscous": 3.67,
            "coulomb": 2.64,
            "static": 5.27,
            "stribeck": 40.0,
            "bristle_stiffness": 1e5,
            "bristle_damping": 200.0,
        },
    ),
    (
        "friction_torque",
        lambda **kw: _core.friction_torque(np.zeros(2), np.zeros(2), _fp(), **kw),
        {"ripple_amplitude": 0.0, "ripple_period": 1.0, "ripple_phase": 0.0},
    ),
    ("validate_configs", lambda **kw: _core.validate_configs([{}], **kw), {"threads": 1}),
    ("run_batch", lambda **kw: _core.run_batch([{"duration": 0.001}], **kw), {"threads": 1}),
    (
        "RunSummary._from_columns",
        lambda **kw: _core.RunSummary._from_columns(
            ec.simulate(ec.SimConfig.paper().replace(duration=0.002)).columns(), **kw
        ),
        {"resolution": R, "window_cap": 5},
    ),
]


def _numeric_rows() -> list[tuple[str, Callable[..., Any], dict[str, Any], str]]:
    return [
        (name, f, kw, p)
        for name, f, kw in CALLS
        for p, v in kw.items()
        if isinstance(v, (int, float)) and not isinstance(v, bool)
    ]


ROWS = _numeric_rows()
IDS = [f"{name}-{p}" for name, _, _, p in ROWS]


@pytest.mark.parametrize(("name", "call", "kwargs"), [c for c in CALLS], ids=[c[0] for c in CALLS])
def test_every_call_of_the_table_is_valid_as_given(
    name: str, call: Callable[..., Any], kwargs: dict[str, Any]
) -> None:
    call(**kwargs)


@pytest.mark.parametrize(("name", "call", "kwargs", "param"), ROWS, ids=IDS)
@pytest.mark.parametrize("flag", [True, False, np.True_])
def test_a_bool_where_a_number_is_meant_is_a_type_error_naming_the_parameter(
    name: str, call: Callable[..., Any], kwargs: dict[str, Any], param: str, flag: Any
) -> None:
    with pytest.raises(TypeError, match=rf"\b{param}\b.*bool"):
        call(**{**kwargs, param: flag})


@pytest.mark.parametrize(("name", "call", "kwargs", "param"), ROWS, ids=IDS)
def test_a_huge_int_is_a_value_error_naming_the_parameter_and_the_range(
    name: str, call: Callable[..., Any], kwargs: dict[str, Any], param: str
) -> None:
    huge = 2**70 if isinstance(kwargs[param], int) else 10**400
    with pytest.raises(ValueError, match=rf"\b{param}\b.*(2\*\*63|1\.8e308|must be)") as info:
        call(**{**kwargs, param: huge})
    assert len(str(info.value)) < 300, str(info.value)


@pytest.mark.parametrize(("name", "call", "kwargs", "param"), ROWS, ids=IDS)
def test_a_string_where_a_number_is_meant_is_a_type_error_naming_the_parameter(
    name: str, call: Callable[..., Any], kwargs: dict[str, Any], param: str
) -> None:
    with pytest.raises(TypeError, match=rf"\b{param}\b"):
        call(**{**kwargs, param: "1.0"})


def _stub_numeric_parameters() -> set[tuple[str, str]]:
    """(function or Class.method, parameter) of every parameter of the stub
    annotated as a number (int, float, or optional ones)."""
    tree = ast.parse(STUB.read_text())
    found: set[tuple[str, str]] = set()

    def visit(fn: ast.FunctionDef, owner: str | None) -> None:
        args = fn.args.args + fn.args.kwonlyargs
        for a in args:
            if a.annotation is None:
                continue
            text = ast.unparse(a.annotation)
            if text in ("float", "int", "float | None", "int | None"):
                name = fn.name if owner is None else f"{owner}.{fn.name}"
                found.add((name, a.arg))

    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            visit(node, None)
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    visit(item, node.name)
    return found


# Stub parameters whose conversion is the Python layer's (checked by its
# own tests) or that take no user value.
NOT_IN_TABLE = {
    ("Simulation._run", "steps"), ("Simulation._run", "every"),  # run() checks them
    ("Simulation._steps", "steps"), ("Simulation._steps_for", "seconds"),
    ("RunSummary._of_state", "resolution"),
}  # fmt: skip


def test_the_table_covers_every_numeric_parameter_of_the_stub() -> None:
    covered = set()
    for name, _, kwargs in CALLS:
        base = name.split("(")[0]
        for p in kwargs:
            covered.add((base, p))
            covered.add((f"{base}.__new__", p))
    missing = {
        (f, p)
        for f, p in _stub_numeric_parameters()
        if (f, p) not in covered
        and (f, p) not in NOT_IN_TABLE
        and p not in ("self", "cls")
        # inherited methods documented once in the stub under each class
        and not any(
            f.endswith(m) and (c.split(".")[0] + m, p) in covered
            for c in (n for n, _, _ in CALLS)
            for m in (".update", ".from_config", ".at", ".step")
        )
    }
    assert not missing, f"add a row to CALLS for {sorted(missing)}"


# --------------------------------------------------- Simulation.run arguments


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        (
            {"steps": 2**64},
            ValueError,
            "steps must be an integer in [0, 1000000000], got 18446744073709551616",
        ),
        ({"steps": -(2**64)}, ValueError, "steps must be an integer in [0, 1000000000]"),
        ({"steps": -1}, ValueError, "steps must be an integer in [0, 1000000000], got -1"),
        ({"steps": True}, TypeError, "steps must be an int"),
        ({"steps": 1.0}, TypeError, "steps must be an int"),
        (
            {"seconds": 10**400},
            ValueError,
            "seconds must be a finite number >= 0, got 100000... (an integer of 401 digits)",
        ),
        (
            {"seconds": 1e300},
            ValueError,
            "seconds must be at most 1000000.0 s (1000000000 steps), got 1e300",
        ),
        ({"seconds": -1.0}, ValueError, "seconds"),
        ({"seconds": np.True_}, TypeError, "seconds must be a real number"),
        (
            {"steps": 1, "record": 2**63},
            ValueError,
            'record must be "all", "none" or an integer in [1, 2**63), got 9223372036854775808',
        ),
        ({"steps": 1, "record": 0}, ValueError, "record must be"),
        (
            {"steps": 1, "record": "All"},
            ValueError,
            'record must be "all", "none" or an integer in [1, 2**63), got \'All\'',
        ),
        ({"steps": 1, "record": "5"}, ValueError, "got '5'"),
        ({"steps": 1, "record": b"all"}, TypeError, "record must be"),
        ({"steps": 1, "record": 1.5}, TypeError, "got float 1.5"),
        ({"steps": 1, "record": True}, TypeError, "record must be"),
        ({"steps": 1, "record": None}, TypeError, "record must be"),
    ],
)
def test_run_refuses_with_the_parameter_named(
    kwargs: dict[str, Any], error: type, words: str
) -> None:
    sim = ec.Simulation()
    with pytest.raises(error) as info:
        sim.run(**kwargs)
    assert words in str(info.value)
    assert str(info.value).startswith("Simulation.run: ")
    assert sim.step_index == 0


@pytest.mark.parametrize(
    ("r", "ok"),
    [(5e-324, False), (1e-300, False), (2.0**-63, False), (2.0**-62, True), (1e-3, True)],
)
def test_a_tiny_rel_accuracy_is_refused_not_saturated(r: float, ok: bool) -> None:
    if ok:
        b = ec.BackwardDifference(R, T, rel_accuracy=r, max_steps=5)
        assert b.min_pulses == int(np.ceil(2 / r)) < 2**64
        return
    with pytest.raises(ec.ParameterError, match=r"rel_accuracy must be in \[2\*\*-62, 1\]") as info:
        ec.BackwardDifference(R, T, rel_accuracy=r, max_steps=5)
    assert info.value.parameter == "rel_accuracy"
    with pytest.raises(ec.ConfigError, match=r"estimator\.rel_accuracy"):
        ec.Simulation(ec.SimConfig.paper().update({"estimator.rel_accuracy": r}))


@pytest.mark.parametrize("dt", [1e4 * 1.0001, 1e10, 1e20, 1e300])
@pytest.mark.parametrize("velocity", [0.0, 0.5])
def test_an_enormous_dt_is_a_range_refusal(dt: float, velocity: float) -> None:
    plant = ec.Plant(0.76, ec.FrictionParams.paper(), velocity=velocity)
    with pytest.raises(ec.ParameterError, match=r"Plant.step: dt must be in \(0, 10000\]"):
        plant.step(1.0, dt)
    with pytest.raises(ec.ParameterError, match=r"dt must be in \(0, 10000\]"):
        plant.simulate(np.zeros(3), dt)
    assert plant.velocity == velocity and plant.position == 0.0


# ---------------------------------------------------------- immutable results


def _run(steps: int = 200, sim: Any = None) -> Any:
    sim = ec.Simulation() if sim is None else sim
    return sim.run(steps=steps)


@pytest.mark.parametrize("column", [name for name, _, _ in ec.results.COLUMNS])
def test_every_column_of_a_result_is_read_only(column: str) -> None:
    r = _run(50)
    before = r.metrics()
    arr = getattr(r, column)
    with pytest.raises(ValueError, match="read-only"):
        arr[0] = arr[1]
    with pytest.raises(ValueError, match="read-only"):
        r.columns()[column][:] = 0
    with pytest.raises(ValueError):
        arr.setflags(write=True)
    with pytest.raises(AttributeError, match="immutable"):
        setattr(r, column, arr.copy())
    assert r.metrics() == before


@pytest.mark.parametrize("attr", ["resolution", "period", "summary", "start"])
def test_no_attribute_of_a_result_can_be_set(attr: str) -> None:
    r = _run(10)
    with pytest.raises(AttributeError, match="immutable"):
        setattr(r, attr, 1.0)


def test_from_columns_copies_so_the_callers_arrays_stay_writable() -> None:
    cols = {k: np.array(v) for k, v in _run(20).columns().items()}
    r = ec.SimResult.from_columns(cols, R, T)
    cols["t"][0] = 99.0  # the caller's array: still writable, and not the result's
    assert r.t[0] == 0.0 and not r.t.flags.writeable


def _columns(n: int = 20) -> dict[str, Any]:
    return {k: np.array(v) for k, v in _run(n).columns().items()}


def _with(name: str, f: Callable[[Any], Any]) -> dict[str, Any]:
    c = _columns()
    c[name] = f(c[name])
    return c


def _nan_at(a: Any, i: int, value: float = np.nan) -> Any:
    a = a.astype(float)
    a[i] = value
    return a


@pytest.mark.parametrize(
    ("columns", "resolution", "period", "error", "words"),
    [
        (
            _with("torque", lambda a: a[:-1]),
            R,
            T,
            ValueError,
            "torque must be 20 values, as many as t, got 19",
        ),
        (_with("t", lambda a: a[:-1]), R, T, ValueError, "as many as t"),
        (_with("stuck", lambda a: np.append(a, True)), R, T, ValueError, "stuck must be 20 values"),
        (
            _with("velocity", lambda a: _nan_at(a, 3)),
            R,
            T,
            ValueError,
            "column velocity must be finite, got nan at row 3",
        ),
        (
            _with("torque", lambda a: _nan_at(a, 0, np.inf)),
            R,
            T,
            ValueError,
            "column torque must be finite, got inf at row 0",
        ),
        (_with("t", lambda a: _nan_at(a, 19)), R, T, ValueError, "column t must be finite"),
        (_with("position", lambda a: a.reshape(4, 5)), R, T, ValueError, "position must be 1-D"),
        (_columns(), 0.0, T, ValueError, "resolution must be a finite number > 0, got 0.0"),
        (_columns(), -R, T, ValueError, "resolution must be a finite number > 0"),
        (_columns(), np.nan, T, ValueError, "resolution must be a finite number > 0, got nan"),
        (_columns(), R, 0.0, ValueError, "period must be a finite number > 0, got 0.0"),
        (_columns(), R, np.inf, ValueError, "period must be a finite number > 0, got inf"),
        (_columns(), True, T, TypeError, "resolution must be a real number"),
        (_columns(), R, "1e-3", TypeError, "period must be a real number"),
        ([1, 2, 3], R, T, TypeError, "columns must be a mapping"),
    ],
)
def test_from_columns_refuses_bad_columns(
    columns: Any, resolution: Any, period: Any, error: type, words: str
) -> None:
    with pytest.raises(error, match="SimResult") as info:
        ec.SimResult.from_columns(columns, resolution, period)
    assert words in str(info.value)


def test_concatenate_joins_consecutive_runs_as_one_run() -> None:
    a = ec.Simulation()
    parts = [a.run(steps=120), a.run(steps=0), a.run(steps=80, record=7), a.run(seconds=0.1)]
    joined = ec.SimResult.concatenate(parts)
    whole = ec.Simulation().run(steps=300)
    assert joined.steps == 300 and joined.start == 0.0
    assert joined.metrics() == whole.metrics()
    np.testing.assert_array_equal(joined.t[:120], whole.t[:120])
    assert [p.start for p in parts] == [0.0, 0.12, 0.12, 0.2]


def _twin_runs() -> tuple[Any, Any, Any]:
    a, b = ec.Simulation(), ec.Simulation()
    first = a.run(steps=100)
    second = a.run(steps=100)
    other = b.run(steps=100)
    return first, second, other


@pytest.mark.parametrize(
    ("order", "words"),
    [
        ((0, 0), "parts[1] must start where parts[0] ended, t = 0.1 s, got a start at t = 0.0 s"),
        ((1, 0), "parts[1] must start where parts[0] ended, t = 0.2 s, got a start at t = 0.0 s"),
        ((0, 2), "parts[1] must start where parts[0] ended"),
        ((0, 1, 1), "parts[2] must start where parts[1] ended, t = 0.2 s"),
        ((1, 1), "parts[1] must start where parts[0] ended"),
    ],
)
def test_concatenate_refuses_runs_that_do_not_follow_each_other(
    order: tuple[int, ...], words: str
) -> None:
    runs = _twin_runs()
    with pytest.raises(ValueError, match="SimResult.concatenate") as info:
        ec.SimResult.concatenate([runs[i] for i in order])
    assert words in str(info.value)


@pytest.mark.parametrize(
    ("parts", "error", "words"),
    [
        ([], ValueError, "must not be empty"),
        ("ab", TypeError, "parts must be a sequence of SimResult"),
        (None, TypeError, "parts must be a sequence of SimResult"),
        ([1], TypeError, "parts[0] must be a SimResult, got int"),
    ],
)
def test_concatenate_refuses_what_is_not_a_list_of_results(
    parts: Any, error: type, words: str
) -> None:
    with pytest.raises(error) as info:
        ec.SimResult.concatenate(parts)
    assert words in str(info.value)


def test_concatenate_refuses_another_period() -> None:
    a = ec.Simulation().run(steps=10)
    b = ec.Simulation(ec.SimConfig.paper().replace(period=2e-3))
    b.run(steps=5)
    later = b.run(steps=5)
    with pytest.raises(ValueError, match="share period and resolution"):
        ec.SimResult.concatenate([a, later])


# --------------------------------------------------------- copies and pickles


def _same_result(a: Any, b: Any) -> None:
    assert (a.resolution, a.period, a.start, a.steps) == (b.resolution, b.period, b.start, b.steps)
    for name in a.columns():
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        assert not getattr(b, name).flags.writeable
    assert a.metrics() == b.metrics()


COPIERS = [
    ("pickle", lambda x: pickle.loads(pickle.dumps(x))),
    ("pickle-0", lambda x: pickle.loads(pickle.dumps(x, protocol=0))),
    ("deepcopy", copy.deepcopy),
    ("copy", copy.copy),
]


@pytest.mark.parametrize(("how", "dup"), COPIERS, ids=[c[0] for c in COPIERS])
@pytest.mark.parametrize("record", ["all", "none", 7])
def test_results_round_trip(how: str, dup: Callable[[Any], Any], record: Any) -> None:
    r = ec.Simulation().run(steps=300, record=record)
    _same_result(r, dup(r))
    cols = ec.SimResult.from_columns(_columns(30), R, T)
    _same_result(cols, dup(cols))
    joined = ec.SimResult.concatenate([r, ec.Simulation().run(steps=0)])
    _same_result(joined, dup(joined))


@pytest.mark.parametrize(("how", "dup"), COPIERS, ids=[c[0] for c in COPIERS])
@pytest.mark.parametrize(
    "make",
    [
        lambda: ec.Simulation().run(steps=40).summary,
        lambda: ec.Simulation().step(),
        lambda: ec.FrictionParams.paper(),
        lambda: ec.FlexibleMode.paper(),
        lambda: ec.Encoder(1000, phase=0.25, edge_tolerance=0.2, seed=-7),
        lambda: ec.CosineReference(0.5, 3.0),
        lambda: ec.SineReference(1.0, 2.0, 0.5, 0.1),
        lambda: ec.RampReference(0.3, start=0.1),
        lambda: ec.MinJerkReference(0.3, move_time=0.4, dwell=0.1),
        lambda: ec.SampledReference(np.arange(4.0), np.ones(4), np.zeros(4), 0.5),
        lambda: ec.SimConfig.paper(),
        lambda: ec.SimConfig.paper().estimator,
        lambda: ec.SimConfig.paper().plant,
    ],
    ids=[
        "RunSummary",
        "StepRecord",
        "FrictionParams",
        "FlexibleMode",
        "Encoder",
        "CosineReference",
        "SineReference",
        "RampReference",
        "MinJerkReference",
        "SampledReference",
        "SimConfig",
        "EstimatorConfig",
        "PlantConfig",
    ],
)
def test_stateless_objects_round_trip(how: str, dup: Callable[[Any], Any], make: Any) -> None:
    x = make()
    y = dup(x)
    assert type(y) is type(x)
    if isinstance(x, _core.RunSummary):
        assert (y.steps, y.window_cap, y.window_at_cap) == (x.steps, x.window_cap, x.window_at_cap)
        assert y.metrics() == x.metrics()
    elif isinstance(x, _core.StepRecord):
        assert repr(y) == repr(x)
    elif isinstance(x, ec.Encoder):
        q = np.linspace(0, 3, 1001)
        np.testing.assert_array_equal(y.counts(q), x.counts(q))
        assert repr(y) == repr(x)
    elif hasattr(x, "sample"):
        times = np.linspace(0, 2, 9)
        for a, b in zip(x.sample(times), y.sample(times)):
            np.testing.assert_array_equal(a, b)
        assert y.config() == x.config()
    else:
        assert y == x


def _feed(x: Any) -> Any:
    """Drive a stateful object a little; returns what it says next."""
    if isinstance(x, ec.Simulation):
        return x.run(steps=30).metrics()
    if isinstance(x, ec.Plant):
        x.step(10.0, 1e-3)
        return (x.position, x.velocity, x.stuck)
    if hasattr(x, "process"):
        return x.process(np.arange(40) * 3 // 2).velocity.tolist()
    return [x.update(0.01 * k, 0.1, 0.02 * k, 0.2, 0.0) for k in range(5)]


STATEFUL = [
    ("BackwardDifference", lambda: ec.BackwardDifference(R, T, min_pulses=3, max_steps=20)),
    ("Euler", lambda: ec.Euler(R, T)),
    ("FixedWindow", lambda: ec.FixedWindow(R, T, 5)),
    ("Differentiator", lambda: ec.Differentiator(R, T)),
    ("Foaw", lambda: ec.Foaw(R, T, 30, fit="best")),
    ("KalmanFilter", lambda: ec.KalmanFilter(R, T, 10.0)),
    ("TrackingLoop", lambda: ec.TrackingLoop(R, T, 30.0)),
    (
        "DecompositionController",
        lambda: ec.DecompositionController(0.76, ec.FrictionParams.paper(), T),
    ),
    ("PDController", lambda: ec.PDController(0.76)),
    ("NominalController", lambda: ec.NominalController(0.76, ec.FrictionParams.paper())),
    ("Plant", lambda: ec.Plant(0.76, ec.FrictionParams.paper(), flexible=ec.FlexibleMode.paper())),
    ("Simulation", lambda: ec.Simulation()),
]


@pytest.mark.parametrize(("name", "make"), STATEFUL, ids=[s[0] for s in STATEFUL])
@pytest.mark.parametrize("dup", [copy.copy, copy.deepcopy], ids=["copy", "deepcopy"])
def test_stateful_objects_copy_with_their_state(name: str, make: Any, dup: Any) -> None:
    x = make()
    _feed(x)
    python_class = hasattr(x, "__dict__")
    if python_class:
        x.note = [1, 2]  # a Python attribute comes along
    y = dup(x)
    assert type(y) is type(x) and y is not x
    if python_class:
        assert y.note == [1, 2] and (y.note is x.note) == (dup is copy.copy)
    assert _feed(y) == _feed(x)  # the copy goes on exactly as the original
    assert _feed(x) == _feed(y)  # and independently of it
    fresh = make()
    _feed(fresh)
    stateless = ("Euler", "PDController", "NominalController")  # memoryless laws
    assert _feed(fresh) != _feed(make()) or name in stateless  # the state matters


@pytest.mark.parametrize(("name", "make"), STATEFUL, ids=[s[0] for s in STATEFUL])
@pytest.mark.parametrize("protocol", [0, 2, pickle.HIGHEST_PROTOCOL])
def test_stateful_objects_refuse_pickling_naming_themselves(
    name: str, make: Any, protocol: int
) -> None:
    with pytest.raises(
        TypeError, match=rf"^{name} cannot be pickled: its state lives in the compiled core"
    ):
        pickle.dumps(make(), protocol=protocol)


def test_a_pool_maps_simulate_over_configurations() -> None:
    configs = [ec.SimConfig.paper().replace(duration=0.3, seed=s) for s in range(3)]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        results = pool.map(ec.simulate, configs)
    for config, got in zip(configs, results):
        _same_result(ec.simulate(config), got)


# -------------------------------------------------------------------- threads


def test_an_estimator_shared_by_threads_is_never_corrupted() -> None:
    """Calls are serialised: a process() call is never cut by a reset() or an
    update() of another thread. The Euler difference of a unit ramp is R/T
    at every sample but a call's first (which sees whatever came before)."""
    est = ec.Euler(R, T)
    ramp = np.arange(20_000)
    errors: list[BaseException] = []
    bad: list[int] = []
    stop = threading.Event()

    def bulk() -> None:
        try:
            for _ in range(60):
                e = est.process(ramp)
                if not (np.all(e.velocity[1:] == R / T) and np.all(e.window[1:] == 1)):
                    bad.append(int(np.flatnonzero(e.velocity[1:] != R / T)[0]))
        except BaseException as err:  # pragma: no cover - reported below
            errors.append(err)

    def poke() -> None:
        try:
            k = 0
            while not stop.is_set():
                est.reset() if k % 3 == 0 else est.update(k)
                _ = (est.velocity, est.window, est.bound, est.config())
                k += 1
        except BaseException as err:  # pragma: no cover
            errors.append(err)

    threads = [threading.Thread(target=bulk) for _ in range(2)]
    pokers = [threading.Thread(target=poke) for _ in range(2)]
    for th in threads + pokers:
        th.start()
    for th in threads:
        th.join(timeout=120)
    stop.set()
    for th in pokers:
        th.join(timeout=60)
    assert not any(th.is_alive() for th in threads + pokers), "deadlock"
    assert not errors, errors
    assert not bad, bad


def test_a_simulation_shared_by_threads_runs_each_call_whole() -> None:
    """Runs from four threads tile the steps with no gap or overlap, and put
    end to end they are bit for bit one serial run."""
    sim = ec.Simulation()
    got: list[Any] = []
    errors: list[BaseException] = []
    lock = threading.Lock()

    def work(n: int) -> None:
        try:
            for _ in range(5):
                r = sim.run(steps=n)
                with lock:
                    got.append(r)
                sim.step_index  # noqa: B018 - a read between runs
        except BaseException as err:  # pragma: no cover
            errors.append(err)

    threads = [threading.Thread(target=work, args=(n,)) for n in (300, 500, 700, 1100)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=120)
    assert not any(th.is_alive() for th in threads), "deadlock"
    assert not errors, errors
    got.sort(key=lambda r: r.start)
    total = sum(r.steps for r in got)
    assert total == 5 * (300 + 500 + 700 + 1100) == sim.step_index
    joined = ec.SimResult.concatenate(got)  # refuses a gap or an overlap
    _same_result(ec.Simulation().run(steps=total), joined)


def test_a_controller_and_a_plant_shared_by_threads_keep_count() -> None:
    law = ec.PDController(0.76)
    plant = ec.Plant(0.76, ec.FrictionParams.paper())
    errors: list[BaseException] = []

    def work() -> None:
        try:
            for k in range(2000):
                law.update(0.0, 0.0, 1e-3 * k, 0.0, 0.0)
                plant.step(0.0, 1e-4)
        except BaseException as err:
            errors.append(err)

    threads = [threading.Thread(target=work) for _ in range(3)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=60)
    assert not any(th.is_alive() for th in threads)
    assert not errors, errors
    assert plant.position == 0.0 and plant.stuck


def test_a_call_from_a_signal_handler_in_the_middle_of_a_call_is_refused() -> None:
    out = _python(
        """
        import signal
        import numpy as np
        import encoder_ctrl as ec
        est = ec.BackwardDifference(1e-3, 1e-3, min_pulses=100, max_steps=1000)
        seen = []
        def handler(signum, frame):
            try:
                est.update(0)
                seen.append("ran")
            except RuntimeError as err:
                seen.append(str(err))
        data = np.arange(3 * 10**7) // 3
        signal.signal(signal.SIGALRM, handler)
        # Every 20 ms: the call takes some 0.3 s, so several land inside it
        # even when the process is descheduled for a while before it starts.
        signal.setitimer(signal.ITIMER_REAL, 0.02, 0.02)
        est.process(data)
        signal.setitimer(signal.ITIMER_REAL, 0)
        print(" | ".join(seen))
        """
    )
    assert out.returncode == 0, out.stderr
    assert "BackwardDifference is in use by another call in this thread" in out.stdout, out.stdout


# ------------------------------------------------------ stopping long calls


def _python(code: str, timeout: float = 180.0) -> subprocess.CompletedProcess[str]:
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
import encoder_ctrl as ec
from encoder_ctrl import *
# Python's own handler, even when the suite runs with SIGINT ignored.
signal.signal(signal.SIGINT, signal.default_int_handler)
data = {data}
sim = {sim}
call = lambda: {call}
step = 0.0
if sim is not None:  # the longest of a few steps: a stop waits for the one in progress
    for _ in range(3):
        t0 = time.perf_counter()
        sim.run(steps=1, record="none")
        step = max(step, time.perf_counter() - t0)
start = {{}}
def fire():
    time.sleep(0.3)
    start["t"] = time.perf_counter()
    start["cpu"] = time.process_time()
    os.kill(os.getpid(), signal.SIGINT)
threading.Thread(target=fire, daemon=True).start()
try:
    call()
    print("FINISHED")
except KeyboardInterrupt as err:
    latency = time.perf_counter() - start["t"]
    cpu = time.process_time() - start["cpu"]
    print(f"INTERRUPTED {{latency:.4f}} {{step:.4f}} {{cpu:.4f}}")
"""

SLOW = [
    (
        "Foaw best fit, long windows",
        "(np.arange(10**7) // 5000).astype(np.int64)",
        "None",
        "Foaw(1e-3, 1e-3, max_steps=2**20, fit='best', noise_band=0.7).process(data)",
    ),
    (
        "Foaw end fit, long windows",
        "(np.arange(10**7) // 5000).astype(np.int64)",
        "None",
        "Foaw(1e-3, 1e-3, max_steps=2**20, fit='end').process(data)",
    ),
    (
        "RK4, 2**20 sub-steps, flexible",
        "None",
        "Simulation(SimConfig.paper().update({'plant.integrator.kind': 'rk4', "
        "'plant.integrator.substeps': 2**20, 'plant.flexible': FlexibleMode.paper().config()}))",
        "sim.run(steps=10**6, record='none')",
    ),
]


@pytest.mark.parametrize(("what", "data", "sim", "call"), SLOW, ids=[s[0] for s in SLOW])
def test_ctrl_c_stops_slow_items_promptly(what: str, data: str, sim: str, call: str) -> None:
    """The check comes after every item once items are slow, so a stop waits
    at most for the item in progress. Measured here (2 cores, shared): FOAW
    about 1 ms; RK4 with a flexible mode 60 ms (a step is 60-80 ms).
    Allowed: twice a step plus 0.5 s of the process's CPU time after the
    signal (the work it did before it stopped, whatever share of the cores
    other processes leave it: under a load of 30 on the 2 cores the wall
    clock alone measured 0.73 s), and 5 s plus twice a step of wall clock
    (a stop that does not come). (A step of many RK4 sub-steps is also cut
    midway and undone: tests/test_hardening4.py.)"""
    out = _python(INTERRUPT.format(data=data, sim=sim, call=call))
    assert "INTERRUPTED" in out.stdout, out.stdout + out.stderr
    latency, step, cpu = map(float, out.stdout.split()[1:4])
    print(
        f"{what}: KeyboardInterrupt after {1e3 * latency:.1f} ms, {1e3 * cpu:.1f} ms of CPU "
        f"(a step {1e3 * step:.1f} ms)"
    )
    assert cpu < 0.5 + 2 * step, (latency, step, cpu)
    assert latency < 5.0 + 2 * step, (latency, step, cpu)


def test_cancel_stops_a_run_in_another_thread() -> None:
    sim = ec.Simulation()
    caught: dict[str, Any] = {}

    def work() -> None:
        try:
            sim.run(steps=10**9, record="none")
        except ec.Cancelled as err:
            caught["err"] = err
            caught["at"] = time.perf_counter()

    th = threading.Thread(target=work)
    th.start()
    time.sleep(0.3)
    asked = time.perf_counter()
    sim.cancel()
    th.join(timeout=10)
    assert not th.is_alive()
    err = caught["err"]
    assert isinstance(err, RuntimeError) and "cancelled after" in str(err)
    assert caught["at"] - asked < 0.25
    partial = err.partial
    assert isinstance(partial, ec.SimResult) and 0 < partial.steps == sim.step_index
    # The simulation goes on from there, bit for bit as an uncancelled one.
    after = sim.run(steps=100)
    twin = ec.Simulation()
    twin.run(steps=partial.steps, record="none")
    _same_result(twin.run(steps=100), after)


def test_a_cancel_with_no_run_in_progress_stops_the_next_run_before_its_first_step() -> None:
    sim = ec.Simulation()
    sim.cancel()
    with pytest.raises(ec.Cancelled) as info:
        sim.run(steps=1000)
    assert info.value.partial.steps == 0 and sim.step_index == 0
    assert sim.run(steps=10).steps == 10  # the cancel is spent


def test_cancel_never_waits_for_the_run() -> None:
    sim = ec.Simulation()
    th = threading.Thread(target=lambda: pytest.raises(ec.Cancelled, sim.run, steps=10**9))
    th.start()
    time.sleep(0.2)
    t0 = time.perf_counter()
    sim.cancel()
    assert time.perf_counter() - t0 < 0.01
    assert sim.period == 1e-3
    th.join(timeout=10)
    assert not th.is_alive()


def test_the_ctrl_c_tests_pass_with_sigint_ignored() -> None:
    """The suite's Ctrl-C tests set Python's handler in the child, so they
    pass when pytest is started with SIGINT ignored (nohup, a service)."""
    here = Path(__file__).parent
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "-k",
            "ctrl_c_stops_a_long_call or real_ctrl_c or ctrl_c_stops_slow_items",
            str(here / "test_hardening.py"),
            str(here / "test_sweep.py"),
            str(Path(__file__)),
        ],
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
        preexec_fn=lambda: __import__("signal").signal(2, __import__("signal").SIG_IGN),
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert " passed" in out.stdout and "failed" not in out.stdout


# ------------------------------------- configuration values beyond 64 bits


@pytest.mark.parametrize(
    ("data", "path", "words"),
    [
        (
            {"encoder": {"pulses_per_rev": 2**70}},
            "encoder.pulses_per_rev",
            "must be an integer in [-2**63, 2**63), got 1180591620717411303424",
        ),
        (
            {"estimator": {"max_steps": -(2**70)}},
            "estimator.max_steps",
            "must be an integer in [-2**63, 2**63), got -1180591620717411303424",
        ),
        (
            {"estimator": {"kind": "fixed", "steps": 10**40}},
            "estimator.steps",
            "got 100000... (an integer of 41 digits)",
        ),
        (
            {"period": 10**400},
            "period",
            "must be a finite number (within about 1.8e308), got 100000... (an integer of 401 "
            "digits)",
        ),
        (
            {"plant": {"friction": {"coulomb": 10**400}}},
            "plant.friction.coulomb",
            "must be a finite number",
        ),
    ],
)
def test_a_configuration_value_beyond_64_bits_is_refused_at_its_path(
    data: dict[str, Any], path: str, words: str
) -> None:
    for call in (_core.validate_config, _core.normalize_config, _core.Simulation):
        with pytest.raises(ec.ConfigError) as info:
            call(data)
        assert info.value.path == path
        assert words in str(info.value)
        assert "OverflowError" not in str(info.value)
    with pytest.raises(ec.ConfigError) as batch:
        _core.run_batch([{}, data])
    assert batch.value.run == 1 and words in str(batch.value)


def test_a_grid_value_beyond_64_bits_is_refused_naming_its_field() -> None:
    base = ec.SimConfig.paper().replace(duration=0.01)
    with pytest.raises(ec.ConfigError) as info:
        ec.sweep(base, grid={"encoder.pulses_per_rev": [1000, 2**70]})
    text = str(info.value)
    # the configuration layer refuses it first, naming the field and the range
    assert "encoder.pulses_per_rev" in text and re.search(r"2(\^|\*\*)63", text), text
    assert "OverflowError" not in text


# ------------------------------------------------ flags and 4-vectors, strict


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"adaptive": 1}, TypeError, "adaptive must be a bool (True or False), got int 1"),
        ({"robust": "yes"}, TypeError, "robust must be a bool (True or False), got str 'yes'"),
        ({"robust": None}, TypeError, "robust must be a bool"),
        ({"param_boundary_layers": (True, 1.0, 1.0, 1.0)}, TypeError,
         "param_boundary_layers[0] must be a real number, got the bool True"),
        ({"param_boundary_layers": (1.0, 1.0, 1.0)}, ValueError,
         "param_boundary_layers must be a sequence of 4 real numbers, got 3 items"),
        ({"param_boundary_layers": "abcd"}, TypeError,
         "param_boundary_layers must be a sequence of 4 real numbers"),
        ({"param_variation_bounds": (0.1, 0.1, 10**400, 0.1)}, ValueError,
         "param_variation_bounds[2] must be a finite real number"),
        ({"param_variation_bounds": 3.0}, TypeError,
         "param_variation_bounds must be a sequence of 4 real numbers"),
    ],
)  # fmt: skip
def test_flags_and_four_vectors_of_the_decomposition_law_are_strict(
    kwargs: dict[str, Any], error: type, words: str
) -> None:
    with pytest.raises(error) as info:
        ec.DecompositionController(0.76, ec.FrictionParams.paper(), T, **kwargs)
    assert words in str(info.value)


@pytest.mark.parametrize("flag", [1, 0, "True", None, 1.0])
def test_snap_to_zero_takes_a_bool_only(flag: Any) -> None:
    with pytest.raises(TypeError, match="snap_to_zero must be a bool"):
        ec.TrackingLoop(R, T, 20.0, snap_to_zero=flag)
    assert ec.TrackingLoop(R, T, 20.0, snap_to_zero=np.True_).snap_to_zero
