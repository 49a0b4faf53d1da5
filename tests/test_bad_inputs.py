"""Every constructor and method refuses bad input clearly: the right
exception type, and a message (or the PEP 678 note pyo3 adds, "while
processing 'name'") that names the parameter or the configuration field.

The table is generated per parameter from the kinds of bad value that
parameter can meet (non-finite, out of range, wrong type, a bool, an int
beyond 64 bits, wrong shape), so that a new parameter is one line here."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import encoder_ctrl as ec
from encoder_ctrl import (
    BackwardDifference,
    CosineReference,
    DecompositionController,
    Differentiator,
    Encoder,
    Euler,
    FixedWindow,
    FlexibleMode,
    FrictionParams,
    NominalController,
    PDController,
    Plant,
    RampReference,
    SampledReference,
    SimConfig,
    Simulation,
    friction_torque,
    unwrap_counts,
)

RK4 = functools.partial(ec.IntegratorConfig, kind="rk4")

R, T = 2 * math.pi / 4096, 1e-3
FP = FrictionParams.paper()
NAN, INF = math.nan, math.inf
HUGE = 2**63
Case = tuple[str, Callable[[], Any], type, list[str]]
CASES: list[Case] = []


def case(label: str, call: Callable[[], Any], exc: type, *words: str) -> None:
    CASES.append((label, call, exc, list(words)))


def real_param(label: str, build: Callable[[Any], Any], name: str, bad: list[Any]) -> None:
    """A float parameter: each bad value must be refused naming ``name``."""
    for value in bad:
        exc = TypeError if isinstance(value, (str, type(None), complex, list)) else ValueError
        case(f"{label}({name}={value!r})", lambda v=value: build(v), exc, name)


def int_param(label: str, build: Callable[[Any], Any], name: str, bad: list[Any]) -> None:
    for value in bad:
        exc = TypeError if isinstance(value, (str, float, bool, type(None))) else ValueError
        case(f"{label}({name}={value!r})", lambda v=value: build(v), exc, name)


NONFINITE = [NAN, INF, -INF]
POSITIVE = [0.0, -1.0, *NONFINITE, "1", None]
NONNEG = [-1e-300, -1.0, *NONFINITE, "x"]
FINITE = [*NONFINITE, "0"]
INTS_POS = [0, -1, HUGE, -(HUGE + 1), 1.5, True, "3", None]

# --- encoder
int_param("Encoder", lambda v: Encoder(v), "pulses_per_rev", INTS_POS)
real_param("Encoder", lambda v: Encoder(1000, phase=v), "phase", [1.0, -0.1, *FINITE])
real_param(
    "Encoder", lambda v: Encoder(1000, edge_tolerance=v), "edge_tolerance", [0.5, -0.1, *FINITE]
)
real_param("Encoder.count", lambda v: Encoder(1000).count(v), "position", [*NONFINITE, 1e300])
case("Encoder.counts(str)", lambda: Encoder(1000).counts(["a"]), TypeError, "positions")
case("Encoder.counts(nan)", lambda: Encoder(1000).counts([0.0, NAN]), ValueError, "positions")
case(
    "Encoder.counts(masked)",
    lambda: Encoder(1000).counts(np.ma.masked_array([0.0, 1.0], [0, 1])),
    TypeError,
    "positions",
)
int_param("Encoder.edge_position", lambda v: Encoder(1000).edge_position(v), "index", [HUGE, 1.5])
int_param(
    "unwrap_counts", lambda v: unwrap_counts(np.zeros(3, "i8"), v), "bits", [7, 64, HUGE, 1.5]
)
case("unwrap_counts(floats)", lambda: unwrap_counts([0.5], 16), TypeError, "raw")
case("unwrap_counts(2-D)", lambda: unwrap_counts(np.zeros((2, 2), "i8"), 16), ValueError, "raw")
case("unwrap_counts(range)", lambda: unwrap_counts([70000], 16), ValueError, "raw")

# --- estimators
for cls, build in [
    ("BackwardDifference", lambda r, t: BackwardDifference(r, t, min_pulses=2, max_steps=10)),
    ("Euler", lambda r, t: Euler(r, t)),
    ("FixedWindow", lambda r, t: FixedWindow(r, t, 3)),
    ("Differentiator", lambda r, t: Differentiator(r, t)),
]:
    real_param(cls, lambda v, b=build: b(v, T), "resolution", [*POSITIVE, 7.0, 16384.0])
    real_param(cls, lambda v, b=build: b(R, v), "period", [*POSITIVE, 5e-324, 1e-10, 1e5, 1e308])
    int_param(f"{cls}.update", lambda v, b=build: b(R, T).update(v), "count", [HUGE, 1.5, True])
    case(f"{cls}.process(floats)", lambda b=build: b(R, T).process([0.5]), TypeError, "counts")
    case(
        f"{cls}.process(2-D)", lambda b=build: b(R, T).process(np.zeros((2, 2), "i8")),
        ValueError, "counts",
    )  # fmt: skip
    case(f"{cls}.process(bools)", lambda b=build: b(R, T).process([True]), TypeError, "counts")
int_param(
    "BackwardDifference",
    lambda v: BackwardDifference(R, T, min_pulses=2, max_steps=v),
    "max_steps",
    [0, -1, 2**20 + 1, HUGE, 1.5, True],
)
int_param(
    "BackwardDifference",
    lambda v: BackwardDifference(R, T, min_pulses=v, max_steps=10),
    "min_pulses",
    [0, -5, HUGE, 2.0, True],
)
real_param(
    "BackwardDifference",
    lambda v: BackwardDifference(R, T, rel_accuracy=v, max_steps=10),
    "rel_accuracy",
    [0.0, -0.1, 2.5, *FINITE],
)
case(
    "BackwardDifference(both)",
    lambda: BackwardDifference(R, T, rel_accuracy=0.1, min_pulses=3, max_steps=10),
    ValueError,
    "rel_accuracy/min_pulses",
)
int_param("FixedWindow", lambda v: FixedWindow(R, T, v), "steps", [0, -3, 2**20 + 1, HUGE, 2.0])
real_param("Differentiator", lambda v: Differentiator(R, T, v), "cutoff_hz", POSITIVE)

# --- friction and plant
for i, name in enumerate(["viscous", "coulomb", "static", "stribeck"]):

    def fp(v: Any, i: int = i) -> Any:
        args: list[Any] = [3.67, 2.64, 5.27, 40.0]
        args[i] = v
        return FrictionParams(*args)

    real_param("FrictionParams", fp, name, [*NONNEG, 1e308])
real_param("friction_torque", lambda v: friction_torque(v, FP), "velocity", NONFINITE)
real_param("friction_torque", lambda v: friction_torque(0.1, FP, position=v), "position", NONFINITE)
case("friction_torque(params)", lambda: friction_torque(0.1, "x"), TypeError, "params")
real_param("FlexibleMode", lambda v: FlexibleMode(v, 80.0, 0.02), "link_fraction",
           [0.0, 1.0, -0.5, *NONFINITE])  # fmt: skip
real_param("FlexibleMode", lambda v: FlexibleMode(0.5, v, 0.02), "frequency_hz", POSITIVE)
real_param("FlexibleMode", lambda v: FlexibleMode(0.5, 80.0, v), "damping_ratio", NONNEG)
real_param("Plant", lambda v: Plant(v, FP), "inertia", POSITIVE)
real_param("Plant", lambda v: Plant(0.76, FP, ripple_amplitude=v), "ripple_amplitude",
           [2.64, -3.0, *NONFINITE])  # fmt: skip
real_param("Plant", lambda v: Plant(0.76, FP, ripple_period=v), "ripple_period", POSITIVE[:5])
real_param("Plant", lambda v: Plant(0.76, FP, ripple_phase=v), "ripple_phase", NONFINITE)
real_param("Plant", lambda v: Plant(0.76, FP, position=v), "position", NONFINITE)
real_param("Plant", lambda v: Plant(0.76, FP, velocity=v), "velocity", NONFINITE)
int_param("Plant", lambda v: Plant(0.76, FP, integrator=RK4(substeps=v)), "substeps",
          [0, -1, 2**21, HUGE])  # fmt: skip
real_param("Plant.step", lambda v: Plant(0.76, FP).step(v, T), "torque", NONFINITE)
real_param("Plant.step", lambda v: Plant(0.76, FP).step(1.0, v), "dt", POSITIVE[:5])
case("Plant.simulate(nan)", lambda: Plant(0.76, FP).simulate([0.0, NAN], T), ValueError,
     "torques")  # fmt: skip
case("Plant.simulate(2-D)", lambda: Plant(0.76, FP).simulate(np.zeros((2, 2)), T), ValueError,
     "torques")  # fmt: skip
case("Plant.simulate(str)", lambda: Plant(0.76, FP).simulate(["a"], T), TypeError, "torques")
real_param("Plant.set_state", lambda v: Plant(0.76, FP).set_state(v, 0.0), "position", NONFINITE)

# --- controllers
for label, build in [
    ("DecompositionController", lambda: DecompositionController(0.76, FP, T)),
    ("PDController", lambda: PDController(0.76)),
    ("NominalController", lambda: NominalController(0.76, FP)),
]:
    for j, name in enumerate(["position", "velocity", "ref_position", "ref_velocity",
                              "ref_acceleration"]):  # fmt: skip

        def upd(v: Any, b: Any = build, j: int = j) -> Any:
            args: list[Any] = [0.0] * 5
            args[j] = v
            return b().update(*args)

        real_param(f"{label}.update", upd, name, NONFINITE)
real_param("DecompositionController", lambda v: DecompositionController(v, FP, T), "inertia",
           POSITIVE)  # fmt: skip
real_param("DecompositionController", lambda v: DecompositionController(0.76, FP, v), "period",
           POSITIVE)  # fmt: skip
for name in ["error_pole", "boundary_layer"]:
    real_param("DecompositionController",
               lambda v, n=name: DecompositionController(0.76, FP, T, **{n: v}), name,
               POSITIVE[:5])  # fmt: skip
for name in ["adaptation_gain", "nonparametric_bound"]:
    real_param("DecompositionController",
               lambda v, n=name: DecompositionController(0.76, FP, T, **{n: v}), name,
               NONNEG[:5])  # fmt: skip
real_param("DecompositionController",
           lambda v: DecompositionController(0.76, FP, T, torque_limit=v), "torque_limit",
           [0.0, -1.0, NAN])  # fmt: skip
case("DecompositionController(nominal)", lambda: DecompositionController(0.76, "x", T),
     TypeError, "nominal")  # fmt: skip
case("DecompositionController(layers)",
     lambda: DecompositionController(0.76, FP, T, param_boundary_layers=[0.1, 0.1]), ValueError,
     "param_boundary_layers")  # fmt: skip
real_param("PDController", lambda v: PDController(v), "inertia", POSITIVE)
real_param("PDController", lambda v: PDController(0.76, error_pole=v), "error_pole", POSITIVE[:5])
real_param("NominalController", lambda v: NominalController(v, FP), "inertia", POSITIVE)

# --- references
real_param("CosineReference", lambda v: CosineReference(v), "amplitude", FINITE)
real_param("CosineReference", lambda v: CosineReference(0.003, v), "angular_frequency", FINITE)
real_param("CosineReference.at", lambda v: CosineReference().at(v), "t", NONFINITE)
real_param("RampReference", lambda v: RampReference(v), "velocity", FINITE)
real_param("RampReference", lambda v: RampReference(0.1, start=v), "start", NONFINITE)
real_param("RampReference.at", lambda v: RampReference(0.1).at(v), "t", NONFINITE)
case("CosineReference.sample(nan)", lambda: CosineReference().sample([0.0, NAN]), ValueError,
     "times")  # fmt: skip
case("CosineReference.sample(str)", lambda: CosineReference().sample(["a"]), TypeError, "times")
real_param("SampledReference.at", lambda v: SampledReference([0.0], [0.0], [0.0], T).at(v), "t",
           NONFINITE)  # fmt: skip
case("SampledReference(2-D)",
     lambda: SampledReference(np.zeros((2, 2)), np.zeros(4), np.zeros(4), T), ValueError,
     "position")  # fmt: skip
case("SampledReference(lengths)", lambda: SampledReference([0.0, 1.0], [0.0], [0.0, 0.0], T),
     ValueError, "velocity")  # fmt: skip
case("SampledReference(empty)", lambda: SampledReference([], [], [], T), ValueError, "position")
case("SampledReference(nan)", lambda: SampledReference([0.0, NAN], [0.0, 0.0], [0.0, 0.0], T),
     ValueError, "position")  # fmt: skip
real_param("SampledReference", lambda v: SampledReference([0.0], [0.0], [0.0], v), "period",
           POSITIVE[:5])  # fmt: skip

# --- the configuration (field paths)


def with_field(path: str, value: Any) -> Any:
    """A simulation of the configuration whose field at dotted ``path`` is ``value``."""
    data: dict[str, Any] = {}
    node = data
    *parents, leaf = path.split(".")
    for part in parents:
        node = node.setdefault(part, {})
    node[leaf] = value
    return Simulation(SimConfig.from_dict(data))


for path, bad in [
    ("period", [0.0, -1.0, NAN, INF]),
    ("duration", [-1.0, NAN, INF]),
    ("encoder.pulses_per_rev", [0, -3]),
    ("encoder.phase", [1.0, -0.5]),
    ("encoder.edge_tolerance", [0.5]),
    ("estimator.max_steps", [0, 2**20 + 1]),
    ("plant.inertia", [0.0, -1.0, NAN]),
    ("plant.friction.coulomb", [-1.0, INF]),
    ("plant.friction.stribeck", [-2.0]),
    ("plant.integrator.tolerance", [0.0]),
    ("plant.ripple_period", [0.0]),
    ("controller.error_pole", [0.0, NAN]),
    ("controller.adaptation_gain", [-1.0]),
    ("controller.nominal.viscous", [-1.0]),
    ("reference.amplitude", [NAN]),
]:
    for value in bad:
        case(f"config {path}={value!r}", lambda p=path, v=value: with_field(p, v), ValueError,
             f"{path}: must be")  # fmt: skip
for path, value in [
    ("period", True),
    ("seed", 1.5),
    ("encoder.pulses_per_rev", "many"),
    ("plant.inertia", "heavy"),
    ("plant.friction.coulomb", [1.0]),
    ("controller.adaptive", [True]),
]:
    case(f"config {path}={value!r}", lambda p=path, v=value: with_field(p, v), TypeError, path)
case("config unknown key", lambda: SimConfig.from_dict({"plant": {"mass": 1}}), ValueError,
     "plant.mass")  # fmt: skip
case("config unknown kind", lambda: SimConfig.from_dict({"estimator": {"kind": "x"}}),
     ValueError, "estimator.kind")  # fmt: skip
case("SimConfig(encoder=None)", lambda: Simulation(SimConfig(encoder=None)), TypeError,
     "encoder")  # type: ignore[arg-type]  # fmt: skip
case("SimConfig(encoder=PlantConfig())",
     lambda: Simulation(SimConfig(encoder=ec.PlantConfig())), TypeError,
     "encoder")  # type: ignore[arg-type]  # fmt: skip
case("PlantConfig(flexible=dict)",
     lambda: Simulation(SimConfig(plant=ec.PlantConfig(flexible={"link_fraction": 0.5}))),
     TypeError, "plant.flexible")  # type: ignore[arg-type]  # fmt: skip
case("SimConfig(period=True)", lambda: Simulation(SimConfig(period=True)), TypeError, "period")
case("from_dict(list)", lambda: SimConfig.from_dict([1]), TypeError, "mapping")
case("from_toml_string(bad)", lambda: SimConfig.from_toml_string("period = [1"), ValueError,
     "")  # fmt: skip

# --- the loop
sim_calls: list[tuple[str, dict[str, Any], type, str]] = [
    ("steps<0", {"steps": -1}, ValueError, "steps"),
    ("steps huge", {"steps": 10**12}, ValueError, "steps"),
    ("steps 2**63", {"steps": HUGE}, ValueError, "steps"),
    ("steps float", {"steps": 2.5}, TypeError, "steps"),
    ("steps bool", {"steps": True}, TypeError, "steps"),
    ("seconds<0", {"seconds": -1.0}, ValueError, "seconds"),
    ("seconds nan", {"seconds": NAN}, ValueError, "seconds"),
    ("seconds str", {"seconds": "1"}, TypeError, "seconds"),
    ("record 0", {"steps": 3, "record": 0}, ValueError, "record"),
    ("record str", {"steps": 3, "record": "some"}, ValueError, "record"),
    ("neither", {}, ValueError, "steps and seconds"),
]
for label, kwargs, exc, word in sim_calls:
    case(f"Simulation.run({label})", lambda k=kwargs: Simulation().run(**k), exc, word)
case("Simulation(dict)", lambda: Simulation({"period": 1e-3}), TypeError, "config")


def test_the_table_is_large() -> None:
    assert len(CASES) >= 200, len(CASES)


@pytest.mark.parametrize(("label", "call", "exc", "words"), CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_refused_clearly(
    label: str, call: Callable[[], Any], exc: type, words: list[str]
) -> None:
    with pytest.raises(exc) as info:
        call()
    message = " ".join([str(info.value), *getattr(info.value, "__notes__", [])])
    for w in words:
        assert w in message, f"{label}: {w!r} not in {message!r}"
    assert "Traceback" not in message and "PanicException" not in type(info.value).__name__
