"""The Rust doc comments escape units (``\\[rad\\]``) so that rustdoc does not
read them as links; the text Python shows (the configuration classes' docs,
the schema, the preset's provenance, the step columns, every compiled class
and function) carries the brackets without the escapes."""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Iterator
from typing import Any

import encoder_ctrl as ec
from encoder_ctrl import _core


def _strings(value: Any) -> Iterator[str]:
    if isinstance(value, str):
        yield value
    elif isinstance(value, dict):
        for v in value.values():
            yield from _strings(v)
    elif isinstance(value, (list, tuple)):
        for v in value:
            yield from _strings(v)


def _escaped(text: str) -> bool:
    return "\\[" in text or "\\]" in text


def _config_classes() -> list[type]:
    return [
        obj
        for obj in vars(ec).values()
        if inspect.isclass(obj)
        and dataclasses.is_dataclass(obj)
        and obj.__name__.endswith("Config")
    ]


def test_configuration_docs_show_units_without_escapes() -> None:
    classes = _config_classes()
    assert {"SimConfig", "PlantConfig", "EstimatorConfig", "ReferenceConfig"} <= {
        c.__name__ for c in classes
    }
    for cls in classes:
        assert not _escaped(cls.__doc__ or ""), cls.__name__
    # The escaped units of the doc comments arrive as brackets.
    assert "Control period `T` [s], > 0" in (ec.SimConfig.__doc__ or "")
    assert "Drive delay [samples]" in (ec.SimConfig.__doc__ or "")
    assert "Locked-rotor frequency `f` [Hz]" in (ec.FlexibleConfig.__doc__ or "")


def test_simconfig_field_docs_show_units_without_escapes() -> None:
    """Every field of every section, as the schema hands it to Python."""
    docs = list(_strings(_core.config_schema()))
    assert len(docs) > 100
    assert not [d for d in docs if _escaped(d)]
    for unit in ("[rad]", "[s]", "[Hz]", "[samples]"):
        assert any(unit in d for d in docs), unit


def test_preset_and_column_docs_show_units_without_escapes() -> None:
    preset = _core.preset_docs()
    assert not [k for k, d in preset.items() if _escaped(d)]
    assert preset["period"].startswith("Sampling period `T` [s]")
    assert not [c for c in _core.step_columns() if _escaped(c[2])]


def test_compiled_docs_show_no_escapes() -> None:
    """The classes and functions of the extension, and their members."""
    seen = 0
    for name in dir(_core):
        obj = getattr(_core, name)
        docs = [getattr(obj, "__doc__", None)]
        if inspect.isclass(obj):
            docs += [getattr(m, "__doc__", None) for m in vars(obj).values()]
        for doc in docs:
            if isinstance(doc, str):
                seen += 1
                assert not _escaped(doc), name
    assert seen > 100
