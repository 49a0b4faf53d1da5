"""Hardening of the configuration: every path (constructor, ``replace``,
``update``, ``from_dict``, TOML, side files, ``validate``) refuses a bad
value with its field path and the accepted range, in short words, and the
paths agree with each other and with a run."""

from __future__ import annotations

import fractions
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from encoder_ctrl import (
    ControllerConfig,
    EstimatorConfig,
    FrictionConfig,
    PlantConfig,
    SimConfig,
    simulate,
)
from encoder_ctrl.config import MAX_RUN_STEPS

PAPER = SimConfig.paper()

# ------------------------------------------------- wrong types, by path


@pytest.mark.parametrize(
    ("changes", "exc", "message"),
    [
        # A kind given as a dict or a list names the field and the kinds.
        ({"estimator.kind": {"a": 1}}, TypeError,
            "estimator.kind: must be a kind name, a string (one of 'backward'"),
        ({"estimator.kind": [1]}, TypeError, "estimator.kind: must be a kind name"),
        ({"plant.friction.kind": {"x": 1}}, TypeError,
            "plant.friction.kind: must be a kind name, a string (one of 'static'"),
        ({"controller.nominal.kind": 3}, TypeError,
            "controller.nominal.kind: must be a kind name, a string (one of "
            "'static'"),
        ({"plant.integrator.kind": None}, TypeError, "plant.integrator.kind: must be a kind name"),
        ({"estimator.fit": 3}, TypeError, "estimator.fit: must be a string, got int 3"),
        # Strings that look like numbers are refused, not converted.
        ({"period": "1e-3"}, TypeError,
            "period: must be a real number (an int or a float), got str '1e-3'"),
        ({"controller.error_pole": "200"}, TypeError,
            "controller.error_pole: must be a real number"),
        ({"plant.friction.coulomb": "0.4"}, TypeError,
            "plant.friction.coulomb: must be a real number"),
        ({"duration": b"8"}, TypeError, "duration: must be a real number"),
        ({"seed": "3"}, TypeError, "seed: must be an integer, got str '3'"),
        ({"seed": 1.5}, TypeError, "seed: must be an integer, got float 1.5"),
        ({"encoder.pulses_per_rev": 1024.0}, TypeError,
            "encoder.pulses_per_rev: must be an integer"),
        ({"estimator.max_steps": "200"}, TypeError, "estimator.max_steps: must be an integer"),
        ({"period": fractions.Fraction(1, 1000)}, TypeError,
            "period: must be a real number (an int or a float), got Fraction(1, "
            "1000)"),
        ({"controller.param_boundary_layers": "abcd"}, TypeError,
            "controller.param_boundary_layers: must be a sequence of real numbers"),
        ({"controller.param_boundary_layers": (0.1, "x", 0.1, 0.1)}, TypeError,
            "controller.param_boundary_layers: must be a real number"),
        ({"controller.param_boundary_layers": 0.1}, TypeError,
            "controller.param_boundary_layers: must be a sequence"),
        # Integers beyond 64 bits, and beyond a float, name the field and the range.
        ({"seed": 2**64}, ValueError,
            "seed: must be an integer in [-2^63, 2^63 - 1] (a 64-bit int), got "
            "18446744073709551616"),
        ({"encoder.pulses_per_rev": 2**70}, ValueError,
            "encoder.pulses_per_rev: must be an integer in [-2^63, 2^63 - 1]"),
        ({"seed": -(2**200)}, ValueError,
            "seed: must be an integer in [-2^63, 2^63 - 1] (a 64-bit int), got -an "
            "integer of 61 digits"),
        ({"period": 10**400}, ValueError,
            "period: must be a finite number (within a 64-bit float), got an "
            "integer of 401 digits (~1e400)"),
        ({"estimator.snap_to_zero": 10**150}, TypeError,
            "estimator.snap_to_zero: must be true or false, got an integer of 151 "
            "digits (~1e150)"),
    ],
)  # fmt: skip
def test_update_checks_types_with_the_path(
    changes: dict[str, Any], exc: type[Exception], message: str
) -> None:
    with pytest.raises(exc) as info:
        PAPER.update(changes)
    assert str(info.value).startswith(message), str(info.value)
    assert info.value.path == next(iter(changes))  # type: ignore[attr-defined]
    # The same refusal from the constructor path (to_dict) and from a TOML table.
    path, value = next(iter(changes.items()))
    if path.count(".") == 1 and not isinstance(value, (bytes, fractions.Fraction)):
        section, field = path.split(".")
        with pytest.raises(exc, match=re.escape(message.split(",")[0])):
            SimConfig.from_dict({section: {"kind": getattr(PAPER, section).kind, field: value}}
                                if hasattr(getattr(PAPER, section), "kind") and field != "kind"
                                else {section: {field: value}})  # fmt: skip


@pytest.mark.parametrize(
    "make",
    [
        lambda: SimConfig(estimator=EstimatorConfig(kind={"a": 1})),  # type: ignore[arg-type]
        lambda: PAPER.replace(controller=ControllerConfig(kind=["pd"])),  # type: ignore[arg-type]
        lambda: SimConfig(plant=PlantConfig(friction=FrictionConfig(kind={"lugre": 1}))),  # type: ignore[arg-type]
    ],
)
def test_a_kind_that_is_not_a_string_is_named_by_every_path(make: Any) -> None:
    config = make()
    for call in (config.to_dict, config.validate, config.to_toml):
        with pytest.raises(TypeError, match=r"\.kind: must be a kind name, a string \(one of "):
            call()


# ------------------------------------------------- short numbers in messages


@pytest.mark.parametrize(
    ("path", "value", "shown"),
    [
        ("period", 1e300, "got 1e300"),
        ("period", 5e-324, "got 5e-324"),
        ("period", -1.5e150, "got -1.5e150"),
        ("controller.inertia", -5e-324, "got -5e-324"),
        ("estimator.rel_accuracy", 1e300, "got 1e300"),
        ("seed", 10**40, "got an integer of 41 digits (~1e40)"),
        ("controller.adaptive", 10**30, "got an integer of 31 digits (~1e30)"),
    ],
)
def test_numbers_are_short_in_messages(path: str, value: Any, shown: str) -> None:
    with pytest.raises((ValueError, TypeError)) as info:
        PAPER.update({path: value}).validate()
    text = str(info.value)
    assert text.startswith(f"{path}: ") and text.endswith(shown), text
    assert max(len(word) for word in text.split()) <= 40, text


# ------------------------------------------------- validate agrees with a run


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"duration": 2e6},
            "duration: must be at most 1e+06 s (10^9 steps of the period 0.001 s), "
            "got 2e+06"),
        ({"duration": 1e4, "period": 1e-6},
            "duration: must be at most 1000 s (10^9 steps of the period 1e-06 s), "
            "got 10000"),
        # The top-level period is named as the user set it, not as the
        # section that copies it.
        ({"period": 1e300}, "period: must be in [1e-9, 1e4] s, got 1e300"),
        ({"period": 5e-324}, "period: must be in [1e-9, 1e4] s, got 5e-324"),
    ],
)  # fmt: skip
def test_validate_refuses_what_a_run_refuses(changes: dict[str, Any], message: str) -> None:
    config = PAPER.update(changes)
    with pytest.raises(ValueError) as info:
        config.validate()
    assert str(info.value) == message
    assert info.value.path == message.split(":")[0]  # type: ignore[attr-defined]
    with pytest.raises(ValueError):
        simulate(config)  # the run refuses it too, before a step


def test_validate_passes_the_longest_run_it_allows() -> None:
    config = PAPER.replace(duration=MAX_RUN_STEPS * PAPER.period)
    config.validate()  # at the limit: accepted (not run here)


# ------------------------------------------------- one nominal friction by every path


@pytest.mark.parametrize(
    ("plant", "nominal"),
    [
        ({"viscous": 0.5}, {"coulomb": 0.3}),
        ({"viscous": 0.5, "static": 1.0}, {"stribeck": 10.0}),
        ({}, {"coulomb": 0.3}),
        ({"coulomb": 1.0}, {"viscous": 2.0, "coulomb": 0.5, "static": 0.1, "stribeck": 3.0}),
    ],
)
def test_a_partial_nominal_gets_the_same_defaults_by_every_path(
    plant: dict[str, float], nominal: dict[str, float]
) -> None:
    by_update = PAPER.update(
        {**{f"plant.friction.{k}": v for k, v in plant.items()},
         **{f"controller.nominal.{k}": v for k, v in nominal.items()}}
    )  # fmt: skip
    table = {"plant": {"friction": plant}, "controller": {"nominal": nominal}}
    by_dict = SimConfig.from_dict(table)
    lines = ["[plant.friction]", *(f"{k} = {v}" for k, v in plant.items()),
             "[controller.nominal]", *(f"{k} = {v}" for k, v in nominal.items())]  # fmt: skip
    by_toml = SimConfig.from_toml_string("\n".join(lines))
    assert by_update == by_dict == by_toml
    for key in ("viscous", "coulomb", "static", "stribeck"):
        expected = nominal.get(key, getattr(by_update.plant.friction, key))
        assert getattr(by_dict.controller.nominal, key) == expected


# ------------------------------------------------- values every path holds alike


@pytest.mark.parametrize(
    ("path", "value", "held"),
    [
        ("period", np.array(1e-3), 1e-3),
        ("period", np.float32(0.5), 0.5),
        ("seed", np.int64(7), 7),
        ("reference.sampled_position", np.array([1.0, 2.0]), (1.0, 2.0)),
        ("reference.sampled_position", range(3), (0, 1, 2)),
        ("reference.sampled_position", [np.float64(1.5)], (1.5,)),
        ("controller.param_boundary_layers", np.full(4, 0.1), (0.1, 0.1, 0.1, 0.1)),
    ],
)
def test_arrays_and_ranges_are_held_as_plain_values(path: str, value: Any, held: Any) -> None:
    section, _, field = path.rpartition(".")
    by_update = PAPER.update({path: value})
    target = getattr(by_update, section) if section else by_update
    assert getattr(target, field) == held and type(getattr(target, field)) is type(held)
    hash(by_update)  # hashable and comparable
    # replace() holds it the same way, and TOML writes and reads it back.
    if section:
        by_replace = PAPER.replace(**{section: getattr(PAPER, section).replace(**{field: value})})
    else:
        by_replace = PAPER.replace(**{field: value})
    assert by_replace == by_update
    assert SimConfig.from_toml_string(by_update.to_toml()) == by_update
    # from_dict takes a numpy array where a sequence is allowed.
    table: dict[str, Any] = {field: value} if not section else {section: {field: value}}
    by_dict = SimConfig.from_dict(table)
    assert getattr(getattr(by_dict, section) if section else by_dict, field) == held


def test_from_dict_takes_a_numpy_array_where_a_sequence_is_allowed() -> None:
    arrays = {f"sampled_{k}": np.zeros(3) for k in ("position", "velocity", "acceleration")}
    data = {"reference": {"kind": "sampled", **arrays}}
    config = SimConfig.from_dict(data)
    assert config.reference.sampled_position == (0.0, 0.0, 0.0)


# ------------------------------------------------- TOML and side files


@pytest.mark.parametrize(
    ("text", "exc", "message"),
    [
        ("period = 1e400", ValueError,
            "period: must be a number a 64-bit float holds (0, or a magnitude in "
            "[5e-324, 1.8e308]), got 1e400 (read as inf)"),
        ("period = 1e-400", ValueError, "period: must be a number a 64-bit float holds"),
        ("period = 0." + "0" * 400 + "1", ValueError,
            "period: must be a number a 64-bit float holds"),
        ("[plant]\ninertia = -1e999", ValueError,
            "plant.inertia: must be a number a 64-bit float holds"),
        ("period = 1" + "0" * 400, ValueError,
            "period: must be a finite number (within a 64-bit float), got an "
            "integer of 401 digits (~1e400)"),
        ("seed = 99999999999999999999", ValueError,
            "seed: must be an integer in [-2^63, 2^63 - 1]"),
        ("a = " + "[" * 3000 + "]" * 3000, ValueError, "the TOML is nested too deeply"),
        ("period = ", ValueError, "SimConfig.from_toml_string: not valid TOML"),
        # The flat layout beside the nested one for the same field.
        (
            "[plant]\ncoulomb = 0.3\n[plant.friction]\ncoulomb = 0.5", ValueError,
            "plant.friction.coulomb: set twice, in the flat layout (plant.coulomb = "
            "0.3) and nested (0.5); give it once"),
        (
            "[plant]\nsubsteps = 3\n[plant.integrator]\nkind = 'rk4'\nsubsteps = 5",
            ValueError, "plant.integrator.substeps: set twice"),
        (
            "[controller]\nviscous = 1.0\n[controller.nominal]\nviscous = 2.0",
            ValueError, "controller.nominal.viscous: set twice"),
    ],
)  # fmt: skip
def test_toml_text_is_refused_with_its_field(text: str, exc: type, message: str) -> None:
    with pytest.raises(exc) as info:
        SimConfig.from_toml_string(text)
    assert str(info.value).startswith(message), str(info.value)


def test_the_flat_layout_alone_still_loads() -> None:
    config = SimConfig.from_toml_string("[plant]\ncoulomb = 0.3\nsubsteps = 3")
    assert config.plant.friction.coulomb == 0.3 and config.plant.integrator.substeps == 3


@pytest.mark.parametrize("text", [None, 3, b"period = 1e-3", Path("x.toml")])
def test_from_toml_string_refuses_what_is_not_text(text: Any) -> None:
    with pytest.raises(TypeError, match="SimConfig.from_toml_string: text must be a str, got "):
        SimConfig.from_toml_string(text)


def _sampled(n: int = 4) -> SimConfig:
    x = tuple(float(i) for i in range(n))
    return PAPER.replace(
        reference=PAPER.reference.replace(
            kind="sampled", sampled_position=x, sampled_velocity=x, sampled_acceleration=x
        )
    )


@pytest.mark.parametrize(
    ("arrays", "message"),
    [
        ({"position": np.array([1j, 2.0]), "velocity": np.zeros(2), "acceleration": np.zeros(2)},
         "reference.sampled_position: must be a 1-D array of real numbers"),
        ({"position": np.zeros(2), "velocity": np.array(["a", "b"]), "acceleration": np.zeros(2)},
         "reference.sampled_velocity: must be a 1-D array of real numbers"),
        ({"position": np.zeros((2, 2)), "velocity": np.zeros(2), "acceleration": np.zeros(2)},
         "reference.sampled_position: must be a 1-D array of real numbers"),
    ],
)  # fmt: skip
def test_a_side_file_of_complex_or_text_is_refused(
    tmp_path: Path, arrays: dict[str, Any], message: str
) -> None:
    np.savez(tmp_path / "c.samples.npz", **arrays)
    (tmp_path / "c.toml").write_text(
        '[reference]\nkind = "sampled"\nsampled_file = "c.samples.npz"\n'
    )
    with pytest.raises(TypeError, match=re.escape(message)):
        SimConfig.from_toml(tmp_path / "c.toml")


def test_save_toml_that_fails_leaves_no_file_behind(tmp_path: Path, monkeypatch: Any) -> None:
    import encoder_ctrl.config as config_module

    calls: list[Path] = []
    real = config_module._write_atomic

    def failing(path: Path, write: Any) -> None:
        calls.append(path)
        if path.suffix == ".toml":
            raise OSError(28, "No space left on device")
        real(path, write)

    monkeypatch.setattr(config_module, "_write_atomic", failing)
    with pytest.raises(OSError, match="No space left"):
        _sampled().save_toml(tmp_path / "run.toml")
    assert [p.name for p in calls] == ["run.samples.npz", "run.toml"]
    assert list(tmp_path.iterdir()) == []  # neither the side file nor a temporary file


def test_save_toml_replaces_whole_files(tmp_path: Path) -> None:
    _sampled(3).save_toml(tmp_path / "run.toml")
    _sampled(5).save_toml(tmp_path / "run.toml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.samples.npz", "run.toml"]
    assert SimConfig.from_toml(tmp_path / "run.toml") == _sampled(5)


def test_to_toml_refuses_what_to_dict_refuses() -> None:
    config = PAPER.replace(period=fractions.Fraction(1, 1000))  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"period: must be a real number"):
        config.to_toml()
    assert not math.isnan(PAPER.period)


@pytest.mark.parametrize(
    "config",
    [
        # A nominal friction carried by a controller kind that does not use it.
        PAPER.update({"controller.kind": "pd"}).update({"controller.nominal.coulomb": 1.0}),
        PAPER.update({"controller.nominal.coulomb": 1.0}).update({"controller.kind": "pd"}),
        PAPER.update({"controller.kind": "nominal", "controller.nominal.static": 0.5}),
    ],
)
def test_carried_sections_round_trip_through_toml(config: SimConfig) -> None:
    assert SimConfig.from_toml_string(config.to_toml()) == config


def test_a_nested_kind_may_come_last_in_its_table() -> None:
    text = '[controller]\nkind = "pd"\n[controller.nominal]\nviscous = 1.0\nkind = "static"\n'
    config = SimConfig.from_toml_string(text)
    assert config.controller.nominal.viscous == 1.0
    assert config.controller.nominal.kind == "static"
