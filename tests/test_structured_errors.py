"""Structured errors from the binding: ``ConfigError`` (and ``ConfigTypeError``)
with the field path, the accepted range, the value and, in a sweep, the run;
``ParameterError`` naming a constructor's parameter; ``DivergenceError``
created in Rust with its likely cause computed by the core."""

from __future__ import annotations

import pickle
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import encoder_ctrl as ec
from encoder_ctrl import (
    ConfigError,
    ConfigTypeError,
    ControllerConfig,
    ParameterError,
    SimConfig,
    _core,
)
from encoder_ctrl.guidance import scaled_gains

REPO = Path(__file__).resolve().parents[1]
BAD_COULOMB = "plant.friction.coulomb: must be a finite number >= 0, got -1.0"


def _bad_coulomb() -> dict[str, Any]:
    return {"plant": {"friction": {"coulomb": -1.0}}}


def _check_bad_coulomb(e: ConfigError, run: int | None = None) -> None:
    assert type(e) is ConfigError and isinstance(e, ValueError)
    assert not isinstance(e, TypeError)
    assert e.path == "plant.friction.coulomb"
    assert e.expected == "a finite number >= 0"
    assert e.got == "-1.0"
    assert e.reason == "must be a finite number >= 0, got -1.0"
    assert e.run == run


def test_the_classes_and_their_exports() -> None:
    assert ec.ConfigError is _core.ConfigError
    assert issubclass(ConfigError, ValueError) and not issubclass(ConfigError, TypeError)
    assert issubclass(ConfigTypeError, ConfigError) and issubclass(ConfigTypeError, TypeError)
    assert issubclass(ParameterError, ValueError) and not issubclass(ParameterError, ConfigError)
    assert issubclass(ec.DivergenceError, RuntimeError)
    assert ec.DivergenceError is _core.DivergenceError
    for name in ("ConfigError", "ConfigTypeError", "ParameterError", "DivergenceError"):
        assert name in ec.__all__
        assert getattr(_core, name).__module__ == "encoder_ctrl._core"
    # Made from Python, the attributes default to None.
    e = ConfigError("x")
    assert (e.path, e.expected, e.got, e.reason, e.run) == (None,) * 5


def test_validate_and_simulation_raise_config_error_with_the_field() -> None:
    for call in (
        lambda: _core.validate_config(_bad_coulomb()),
        lambda: ec.Simulation(SimConfig.paper().update({"plant.friction.coulomb": -1.0})),
        lambda: SimConfig.paper().update({"plant.friction.coulomb": -1.0}).validate(),
    ):
        with pytest.raises(ConfigError) as info:
            call()
        assert str(info.value) == BAD_COULOMB
        _check_bad_coulomb(info.value)


def test_schema_errors_carry_the_path_and_the_reason() -> None:
    with pytest.raises(ConfigError) as info:
        _core.normalize_config({"plant": {"mass": 1.0}})
    e = info.value
    assert type(e) is ConfigError
    assert e.path == "plant.mass"
    assert e.reason is not None and e.reason.startswith("unknown field `mass`")
    assert str(e) == f"{e.path}: {e.reason}"
    assert (e.expected, e.got, e.run) == (None, None, None)
    with pytest.raises(TypeError) as wrong:
        SimConfig.from_dict({"plant": {"friction": {"coulomb": "a lot"}}})
    assert type(wrong.value) is ConfigTypeError
    assert isinstance(wrong.value, ConfigError)
    assert wrong.value.path == "plant.friction.coulomb"


def test_from_toml_names_the_file_and_keeps_the_attributes(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("[plant.friction]\ncoulomb = -1.0\n")
    cfg = SimConfig.from_toml(path)  # ranges are the run's to check
    with pytest.raises(ConfigError) as info:
        cfg.validate()
    _check_bad_coulomb(info.value)
    path.write_text("[plant]\nmass = 1.0\n")
    with pytest.raises(ConfigError) as unknown:
        SimConfig.from_toml(path)
    assert str(unknown.value).startswith(f"{path}: plant.mass: unknown field `mass`")
    assert unknown.value.path == "plant.mass"
    path.write_text('[plant.friction]\ncoulomb = "x"\n')
    with pytest.raises(ConfigTypeError) as wrong:
        SimConfig.from_toml(path)
    assert str(wrong.value).startswith(f"{path}: plant.friction.coulomb:")


def test_the_batch_names_the_run_by_attribute() -> None:
    good = SimConfig(duration=0.01).to_dict()
    with pytest.raises(ConfigError) as info:
        _core.validate_configs([good, good, _bad_coulomb()])
    assert str(info.value) == f"configs[2]: {BAD_COULOMB}"
    _check_bad_coulomb(info.value, run=2)
    calls: list[int] = []
    with pytest.raises(ConfigError) as ran:
        _core.run_batch([good, _bad_coulomb(), good], progress=calls.append)
    _check_bad_coulomb(ran.value, run=1)
    assert calls == []  # nothing ran
    with pytest.raises(ConfigTypeError) as typed:
        _core.run_batch([good, {"period": "fast"}])
    assert typed.value.run == 1 and typed.value.path == "period"


def test_the_sweep_raises_config_error_naming_the_run() -> None:
    base = SimConfig(duration=0.01)
    with pytest.raises(ConfigError) as info:
        ec.sweep(base, grid={"plant.friction.coulomb": [1.0, 2.0, -1.0]})
    assert str(info.value) == f"sweep: run 2 (plant.friction.coulomb=-1.0): {BAD_COULOMB}"
    _check_bad_coulomb(info.value, run=2)
    with pytest.raises(ConfigError) as unknown:
        ec.sweep(base, samples=[{"seed": 1}, {"plant.mass": 1.0}])
    e = unknown.value
    assert (e.path, e.run) == ("plant.mass", 1)
    assert str(e).startswith("sweep: unknown field 'plant.mass': plant has no field 'mass'")
    e2 = pickle.loads(pickle.dumps(e))  # a Dask worker's error crosses as a pickle
    assert (type(e2), str(e2), e2.path, e2.run, e2.reason) == (
        ConfigError,
        str(e),
        e.path,
        e.run,
        e.reason,
    )


def test_parameter_errors_name_the_parameter() -> None:
    with pytest.raises(ParameterError) as info:
        ec.BackwardDifference(1e-3, 1e-3, min_pulses=0, max_steps=10)
    e = info.value
    assert str(e) == "BackwardDifference: min_pulses must be an integer >= 1, got 0"
    assert (e.context, e.parameter, e.expected, e.got) == (
        "BackwardDifference",
        "min_pulses",
        "an integer >= 1",
        "0",
    )
    assert e.reason == "min_pulses must be an integer >= 1, got 0"


def test_no_regular_expression_reads_an_error_message() -> None:
    for name in ("sweeps.py", "cli.py", "simulation.py"):
        text = (REPO / "python" / "encoder_ctrl" / name).read_text()
        assert not re.search(r"^import re$|\bre\.(match|search|fullmatch)\(", text, re.M), name
        assert "in message" not in text, name


# --------------------------------------------------------------- divergence


def _likely_cause_reference(config: SimConfig) -> tuple[str, str]:
    """The likely cause as the Python layer computed it (the reference the
    core's port is held to)."""
    c, T = config.controller, config.period
    inertia = c.inertia if c.inertia is not None else config.plant.inertia
    lam_t = c.error_pole * T
    parts = [
        f"lambda T = {lam_t:.3g} (error_pole {c.error_pole:g} 1/s x period {T:g} s; "
        "keep lambda near 200 1/s and lambda T at 0.2 or below)"
    ]
    scores = {"error_pole": lam_t / 0.2}
    try:
        ref: dict[str, Any] | None = scaled_gains(inertia, T)
    except (TypeError, ValueError):
        ref = None
    if ref is not None:
        scores["error_pole"] = max(scores["error_pole"], c.error_pole / ref["error_pole"])
        if c.kind == "decomposition":
            scores["adaptation_gain"] = c.adaptation_gain / ref["adaptation_gain"]
            scores["boundary_layer"] = ref["boundary_layer"] / max(c.boundary_layer, 1e-300)
            parts.append(
                f"kappa = {c.adaptation_gain:g} (about {ref['adaptation_gain']:.3g} for this "
                f"inertia and period), eps = {c.boundary_layer:g} (about "
                f"{ref['boundary_layer']:.3g}; a thinner layer makes the robust term chatter)"
            )
    scores["period"] = T / 2e-3
    parts.append(f"the period T = {T:g} s")
    tag = max(scores, key=lambda k: scores[k])
    if not scores[tag] > 1.0:  # nothing beyond its usual range: nothing blamed
        tag = "unknown"
    name = {
        "error_pole": "the error pole lambda too large",
        "adaptation_gain": "kappa too large",
        "boundary_layer": "eps too small",
        "period": "the period too long",
        "unknown": "none of the gains or the period: each is within its usual range, so "
        "look at the plant and the reference (friction or speeds the controller's model "
        "does not expect)",
    }[tag]
    return tag, (
        f"likely cause: {name}. Check {'; '.join(parts)}. "
        "encoder_ctrl.scaled_gains(inertia, period) scales the paper's gains to this joint."
    )


def _positive(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False).filter(lambda x: x > 0)


@settings(max_examples=400, deadline=None)
@given(
    kind=st.sampled_from(["decomposition", "pd", "nominal"]),
    error_pole=_positive(1e-6, 1e9) | st.sampled_from([200.0, 2000.0, 1e6, 0.5]),
    adaptation_gain=st.floats(0.0, 1e9) | st.sampled_from([160.0, 0.0, 1e4]),
    boundary_layer=_positive(1e-12, 1e3) | st.sampled_from([0.1, 1e-6]),
    period=_positive(1e-7, 10.0) | st.sampled_from([1e-3, 5e-4, 2e-3, 1.0]),
    inertia=st.none() | _positive(1e-9, 1e6),
    plant_inertia=_positive(1e-6, 1e3) | st.sampled_from([0.76]),
)
def test_the_cores_likely_cause_equals_the_python_transcription(
    kind: str,
    error_pole: float,
    adaptation_gain: float,
    boundary_layer: float,
    period: float,
    inertia: float | None,
    plant_inertia: float,
) -> None:
    config = SimConfig.paper().update(
        {
            "controller.kind": kind,
            "controller.error_pole": error_pole,
            "controller.adaptation_gain": adaptation_gain,
            "controller.boundary_layer": boundary_layer,
            "controller.inertia": inertia,
            "plant.inertia": plant_inertia,
            "period": period,
        }
    )
    assert _core.likely_cause(config.to_dict()) == _likely_cause_reference(config)


def test_every_cause_can_be_named() -> None:
    paper = SimConfig.paper()
    cases = {
        "error_pole": {"controller.error_pole": 2000.0},
        "adaptation_gain": {"controller.adaptation_gain": 1e4},
        "boundary_layer": {"controller.boundary_layer": 1e-4},
        "period": {"controller.kind": "pd", "controller.error_pole": 1.0, "period": 0.5},
        "unknown": {},  # the paper's own gains and period: none is blamed
    }
    for tag, change in cases.items():
        config = paper.update(change)
        assert _core.likely_cause(config.to_dict()) == _likely_cause_reference(config)
        assert _core.likely_cause(config.to_dict())[0] == tag


def test_divergence_is_raised_by_the_core_with_its_cause() -> None:
    config = SimConfig(controller=ControllerConfig(error_pole=2000.0), duration=5.0)
    sim = ec.Simulation(config)
    with pytest.raises(ec.DivergenceError) as info:
        sim.run(seconds=5.0)
    err = info.value
    tag, hint = _likely_cause_reference(config)
    assert err.cause == tag == "error_pole"
    assert str(err).endswith(f"; {hint}")
    assert str(err).startswith("Simulation.step: at t = ")
    assert isinstance(err.partial, ec.SimResult)
    assert 0 < len(err.partial) == sim.step_index
    # The loop cannot go on: a step from Python reports the same failure.
    with pytest.raises(ec.DivergenceError) as again:
        sim.step()
    assert again.value.cause == "error_pole"
    assert str(again.value).endswith(f"; {hint}")


def test_other_failures_are_not_divergences() -> None:
    config = SimConfig(duration=1.0)
    with pytest.raises(ParameterError) as info:
        ec.Simulation(config).run(steps=-1)
    assert not isinstance(info.value, ConfigError)
    assert info.value.parameter == "steps"
    assert np.isfinite(ec.simulate(SimConfig(duration=0.05)).metrics()["rms_error_counts"])
