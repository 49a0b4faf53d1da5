"""The configuration of a closed-loop experiment, as the user sees it.

The core owns the configuration (``rust/core/src/config``): every field's
name, type, default (the paper preset) and doc is written there once. This
module builds the frozen dataclasses from that schema at import time, so
nothing here repeats a field or a number; ``_config_types.pyi`` declares
them for type checkers (tests/test_config.py checks it against the runtime
classes).

An estimator, controller, reference, friction model or integrator is chosen
by ``kind``; its dataclass holds the fields of every kind (each kind uses its
own), so ``EstimatorConfig(kind="fixed", steps=5)`` reads naturally. A bare
kind stands for that kind with its defaults (``PlantConfig(integrator="rk4")``).
In the plant's kind sections (friction, integrator) a field of another kind
set away from its default is refused with its path; the estimator,
controller and reference carry the other kinds' fields, so a change of kind
keeps the values the kinds share.

Every compiled object is built from its section by the core and gives it
back (``Plant.from_config(section)``, ``plant.config()``), and a section
field takes the compiled object too: ``PlantConfig(friction=FrictionParams(...))``
holds its ``FrictionConfig``. The
configuration crosses to Rust once, as the dict of :meth:`SimConfig.to_dict`
with only the chosen kind's fields; the core refuses an unknown key, a
wrong type or a value out of range with the field's path
(``plant.friction.coulomb: must be a finite number >= 0, got -1``).

TOML files in the flat layout, with the friction coefficients flat in
``[plant]`` and ``[controller]`` and the integrator's fields flat in
``[plant]``, load too.

:meth:`SimConfig.save_toml` keeps a sampled reference's arrays out of the
TOML: they go to a side file ``<name>.samples.npz`` next to it, named in
``[reference]`` as ``sampled_file`` (a path relative to the TOML file),
which :meth:`SimConfig.from_toml` reads back.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import inspect
import math
import os
import sys
import tempfile
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
import tomli_w

from encoder_ctrl import _core

if TYPE_CHECKING:  # the dataclasses' static view, checked against the runtime by tests
    from encoder_ctrl._config_types import (
        ControllerConfig,
        EncoderConfig,
        EstimatorConfig,
        FlexibleConfig,
        FrictionConfig,
        IntegratorConfig,
        PlantConfig,
        ReferenceConfig,
        SimConfig,
    )

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

__all__ = [
    "ControllerConfig",
    "EncoderConfig",
    "EstimatorConfig",
    "FlexibleConfig",
    "FrictionConfig",
    "IntegratorConfig",
    "PlantConfig",
    "ReferenceConfig",
    "SimConfig",
]

#: The core's schema: sections, kinds, docs and the paper preset.
SCHEMA: dict[str, Any] = _core.config_schema()
#: The kinds of each kind section, by tag: ``KINDS["estimator"]["backward"]``
#: (the sections of the configuration chosen by ``kind``).
KINDS: dict[str, dict[str, dict[str, Any]]] = {
    group: {k["kind"]: k for k in SCHEMA[group]}
    for group in ("estimator", "controller", "reference")
}
#: Every kind section, the nested ones (``plant.friction``,
#: ``plant.integrator``) too.
_ALL_KINDS: dict[str, dict[str, dict[str, Any]]] = {
    **KINDS,
    **{group: {k["kind"]: k for k in SCHEMA[group]} for group in ("friction", "integrator")},
}
_FRICTION_KEYS = tuple(
    dict.fromkeys(f["name"] for k in SCHEMA["friction"] for f in k["section"]["fields"])
)
_INTEGRATOR_KEYS = tuple(
    dict.fromkeys(f["name"] for k in SCHEMA["integrator"] for f in k["section"]["fields"])
)
#: Where the flat layout keeps the friction coefficients.
_LEGACY_FRICTION = {"plant": "friction", "controller": "nominal"}


def _plain(value: Any) -> Any:
    """Numpy scalars and arrays as plain Python numbers and lists."""
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        return value.tolist()
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


class _Section:
    """Methods shared by every configuration dataclass."""

    _path: str = ""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            cls = _CLASSES.get(str(f.type).removesuffix(" | None"))
            value = getattr(self, f.name)
            # A section from what stands for one; a plain value as a field
            # holds it (numpy scalars and arrays, lists and ranges as plain
            # numbers and tuples), so that every path stores the same value.
            held = _as_section(cls, value) if cls is not None else _value(value)
            if held is not value:
                object.__setattr__(self, f.name, held)

    def replace(self, **changes: Any) -> Any:
        """A copy with fields replaced (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

    def update(self, changes: Mapping[str, Any]) -> Any:
        """A copy with fields replaced by dotted path, at any depth.

        ``cfg.update({"plant.friction.coulomb": 0.4, "period": 5e-4})``. An
        unknown path is refused with ``KeyError`` naming it (and the fields
        there, or the path meant when only the section was left out). A
        section that is none (``controller.nominal``, ``plant.flexible``)
        starts from its default, the controller's nominal friction from the
        plant's friction as this same change set leaves it. The result does
        not depend on the order of the keys: shallower paths apply first (a
        whole section, then its fields), and paths into an unset
        ``controller.nominal`` last. Types are checked here, ranges by
        ``validate()`` or the run. :func:`~encoder_ctrl.sweep` applies its
        changes the same way.
        """
        if not isinstance(changes, Mapping):
            raise TypeError(f"update: changes must be a mapping, got {type(changes).__name__}")
        for path in changes:
            if not isinstance(path, str) or not path:
                raise TypeError(f"update: paths must be non-empty strings, got {path!r}")
        try:
            return _apply_paths(self, changes, self._path)
        except _PathError as e:
            raise KeyError(e.update_message()) from None

    def _core_dict(self) -> dict[str, Any]:
        """``to_dict()``, computed once per (immutable) section: what is
        handed to the core, never to the caller."""
        cached: dict[str, Any] | None = self.__dict__.get("_core_dict_cache")
        if cached is None:
            cached = self.to_dict()
            object.__setattr__(self, "_core_dict_cache", cached)
        return cached

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("_core_dict_cache", None)
        state.pop("_core_config_cache", None)
        return state

    def to_dict(self) -> dict[str, Any]:
        """The section as the core reads it: nested dicts, plain numbers and lists.

        A value of the wrong kind (a bool for a number, a section of another
        type, a dict for a section) is refused here with ``TypeError`` naming
        its field; ranges are the core's to check.
        """
        return self._export_fields(self._path)

    def _export_fields(self, path: str) -> dict[str, Any]:
        return {
            f.name: _export(getattr(self, f.name), str(f.type), f"{path}{f.name}")
            for f in _fields(self, self._field_names())
        }

    def _field_names(self) -> list[str]:
        return [f.name for f in dataclasses.fields(self)]  # type: ignore[arg-type]


class _KindSection(_Section):
    """A section chosen by ``kind``: only the chosen kind's fields cross."""

    _group: str = ""
    kind: str  # a field of every kind section (the dataclass declares it)

    def _field_names(self) -> list[str]:
        kind = self.kind
        spec = _ALL_KINDS[self._group].get(kind)
        if spec is None:  # the core names the unknown kind
            return ["kind"]
        return ["kind", *(f["name"] for f in spec["section"]["fields"])]

    def _export_fields(self, path: str) -> dict[str, Any]:
        """The chosen kind's fields. In the plant's kind sections (friction,
        integrator) a field of another kind set away from its default is
        refused naming its path, since it would be ignored; the estimator,
        controller and reference carry the other kinds' fields, so that a
        change of kind keeps the values that kind shares."""
        _check_scalar("str", self.kind, f"{path}kind")
        spec = _ALL_KINDS[self._group].get(self.kind)
        if spec is not None and self._group in _STRICT_GROUPS:
            own = {f["name"] for f in spec["section"]["fields"]}
            for f in dataclasses.fields(self):  # type: ignore[arg-type]
                if f.name == "kind" or f.name in own:
                    continue
                if getattr(self, f.name) != _field_default(f):
                    users = [
                        k for k, o in _ALL_KINDS[self._group].items() if f.name in o["default"]
                    ]
                    reason = (
                        f"a field of {self._group} kind {' or '.join(map(repr, users))}, "
                        f"not of {self.kind!r} (its fields: {', '.join(sorted(own)) or 'none'})"
                    )
                    error = _core.ConfigError(f"{path}{f.name}: {reason}")
                    error.path, error.reason = f"{path}{f.name}", reason
                    raise error
        return super()._export_fields(path)


def _leaf_paths(section: type, prefix: str = "") -> list[str]:
    out: list[str] = []
    for f in dataclasses.fields(section):
        base = str(f.type).removesuffix(" | None")
        out.append(prefix + f.name)
        if base in _CLASSES:
            out.extend(_leaf_paths(_CLASSES[base], f"{prefix}{f.name}."))
    return out


class _PathError(Exception):
    """A dotted path ``full`` that leads to no field: ``keys[0]`` is not a
    field of the section ``section`` at ``done`` or, when ``annotation`` is
    given, the field ``done + keys[0]`` is a value of that type, not a
    section. Each caller words it in its own style."""

    def __init__(self, done: str, keys: list[str], section: Any, annotation: str | None) -> None:
        self.full = done + ".".join(keys)
        super().__init__(self.full)
        self.done, self.keys, self.section, self.annotation = done, keys, section, annotation
        self.fields = [f.name for f in dataclasses.fields(section)]

    def update_message(self) -> str:
        if self.annotation is not None:
            field = self.done + self.keys[0]
            return f"update: unknown path {self.full!r}; {field} is a {self.annotation}"
        rest = ".".join(self.keys)
        candidates = [
            p for p in _leaf_paths(type(self.section), self.done) if p.endswith("." + rest)
        ]
        hint = (
            f"did you mean {' or '.join(candidates)}?"
            if candidates
            else f"fields of {self.done.rstrip('.') or 'the configuration'}: "
            + ", ".join(self.fields)
        )
        return f"update: unknown path {self.full!r}; {hint}"


def _value(value: Any) -> Any:
    """A value as a field holds it: numpy scalars as Python numbers, lists,
    ranges and arrays as tuples of them."""
    if isinstance(value, np.ndarray):
        return value.item() if value.ndim == 0 else tuple(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, range)) or (
        isinstance(value, tuple) and any(isinstance(v, (np.generic, np.ndarray)) for v in value)
    ):
        return tuple(_plain(v) for v in value)
    return value


def _apply_paths(config: Any, changes: Mapping[str, Any], done: str = "") -> Any:
    """``config`` with the field at each dotted path of ``changes`` replaced:
    the one implementation of :meth:`SimConfig.update` and of the sweep.

    Shallower paths apply first, so the result does not depend on the order
    of the keys; in a whole configuration, paths into an unset
    ``controller.nominal`` apply last, so the nominal friction starts from
    the plant's friction after this change set. Values are type-checked
    (``TypeError`` naming the path); a path that leads to no field raises
    :class:`_PathError`.
    """
    whole = isinstance(config, _SimConfigMethods)

    def order(path: str) -> tuple[bool, int]:
        keys = path.split(".")
        return (whole and keys[:2] == ["controller", "nominal"] and len(keys) > 2, len(keys))

    out = config
    for path in sorted(changes, key=order):
        out = _set_path(out, out, path.split("."), changes[path], done)
    return out


def _set_path(root: Any, section: Any, keys: list[str], value: Any, done: str) -> Any:
    """``section`` with the field at ``keys`` set to ``value`` (``root`` is the
    whole configuration, for the defaults of none sections)."""
    head, rest = keys[0], keys[1:]
    hints = {f.name: str(f.type) for f in dataclasses.fields(section)}
    path = f"{done}{head}"
    if head not in hints:
        raise _PathError(done, keys, section, None)
    annotation = hints[head]
    base = annotation.removesuffix(" | None")
    if not rest:
        value = _value(value)
        _export(value, annotation, path)  # type check only; the core checks ranges
        return dataclasses.replace(section, **{head: value})
    if base not in _CLASSES:
        raise _PathError(done, keys, section, base)
    current = getattr(section, head)
    if current is None:
        if path == "controller.nominal" and isinstance(root, _SimConfigMethods):
            current = root.plant.friction  # type: ignore[attr-defined]
        else:
            current = _CLASSES[base]()
    new = _set_path(root, current, rest, value, f"{path}.")
    return dataclasses.replace(section, **{head: new})


def _as_section(cls: type, value: Any) -> Any:
    """``value`` as a section of ``cls`` where it stands for one: a compiled
    object (``FrictionParams``, ``FlexibleMode``, ``Plant``) read back through
    its ``config()``, or, for a kind section, a bare kind (``"rk4"``).
    Anything else is returned as it is (the type check names it)."""
    if value is None or isinstance(value, cls):
        return value
    if isinstance(value, str) and issubclass(cls, _KindSection):
        return cast(Any, cls)(kind=value)
    if type(value).__module__.startswith("encoder_ctrl"):
        config = getattr(value, "config", None)
        section = config() if callable(config) else None
        if isinstance(section, cls):
            return section
    return value


#: Kind sections where a field of another kind is refused, not carried.
_STRICT_GROUPS = ("friction", "integrator")


def _field_default(f: dataclasses.Field[Any]) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def _signature_from_section(cls: type, defaults: Mapping[str, Any]) -> None:
    """Give ``cls`` the signature of its constructor with the defaults that the
    binding reads from the core (shown as ``...`` by pyo3) written out from
    the section's ``defaults``, so ``help()`` shows the values."""
    import inspect

    sig = inspect.signature(cls)
    params = [
        p.replace(default=_plain_default(defaults[p.name]))
        if p.default is Ellipsis and p.name in defaults
        else p
        for p in sig.parameters.values()
    ]
    cls.__signature__ = sig.replace(parameters=params)  # type: ignore[attr-defined]


def _plain_default(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


def _signatures_from_schema(by_group: Mapping[str, Sequence[type]]) -> None:
    """:func:`_signature_from_section` for each class of a kind group (the
    section of its ``KIND``) and the sections named by group."""
    for group, classes in by_group.items():
        for cls in classes:
            kind = getattr(cls, "KIND", None)
            defaults = _ALL_KINDS[group][kind]["default"] if kind else _PAPER[group]
            # The encoder's edges draw on the configuration's seed.
            _signature_from_section(cls, {"seed": _PAPER["seed"], **defaults})


def section_from_core(name: str, data: Mapping[str, Any]) -> Any:
    """The configuration dataclass ``name`` from the core's dict of it (what
    a compiled object's ``config()`` returns)."""
    return _from_dict(_CLASSES[name], data, "")


def _fields(obj: Any, names: list[str]) -> list[dataclasses.Field[Any]]:
    by_name = {f.name: f for f in dataclasses.fields(obj)}
    return [by_name[n] for n in names]


def _export(value: Any, annotation: str, path: str) -> Any:
    """``value`` of the field at ``path`` (annotated ``annotation``) as the core reads it."""
    optional = annotation.endswith(" | None")
    base = annotation.removesuffix(" | None")
    if value is None and optional:
        return None
    if base in _CLASSES:
        value = _as_section(_CLASSES[base], value)
        if not isinstance(value, _CLASSES[base]) or not isinstance(value, _Section):
            raise _field_error(
                _core.ConfigTypeError, path, f"must be a {base}", type(value).__name__
            )
        return value._export_fields(f"{path}.")
    _check_scalar(base, value, path)
    return _plain(value)


def _field_error(cls: type[Exception], path: str, expected: str, got: str) -> Exception:
    """A :class:`~encoder_ctrl.ConfigError` (or its ``TypeError`` kind) at ``path``,
    worded as the core words its own: ``path: expected, got got``."""
    error = cls(f"{path}: {expected}, got {got}")
    for name, value in (
        ("path", path),
        ("expected", expected.removeprefix("must be ")),
        ("got", got),
        ("reason", f"{expected}, got {got}"),
    ):
        setattr(error, name, value)
    return error


#: The integer fields' range: the core's int64.
_INT_RANGE = (-(2**63), 2**63 - 1)
#: Where a section's ``kind`` names its kind group (``controller.nominal.kind``: friction).
_KIND_GROUP = {"nominal": "friction"}


def _short(value: Any) -> str:
    """``value`` for a message, short: floats as ``repr`` (``1e+300``,
    ``5e-324``), integers of more than 20 digits by their size, anything
    else as ``repr`` cut at 60 characters."""
    if isinstance(value, (bool, np.bool_)):
        return repr(bool(value))
    if isinstance(value, (int, np.integer)):
        text = str(int(value))
        digits = len(text.lstrip("-"))
        if digits <= 20:
            return text
        sign = "-" if text.startswith("-") else ""
        return f"{sign}an integer of {digits} digits (~{text.lstrip('-')[0]}e{digits - 1})"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:57]}..."


def _got(value: Any) -> str:
    """``value``'s type and value for a message (``str '1e-3'``, ``Fraction(1, 1000)``)."""
    short = _short(value)
    name = type(value).__name__
    return short if short.startswith(name) else f"{name} {short}"


def _kind_choices(path: str) -> str:
    section = path.rsplit(".", 2)[-2] if "." in path else ""
    group = _KIND_GROUP.get(section, section)
    kinds = _ALL_KINDS.get(group)
    return f" (one of {', '.join(map(repr, kinds))})" if kinds else ""


def _check_scalar(base: str, value: Any, path: str) -> None:
    """Refuse what the core's conversion would take too loosely or word
    poorly: a bool or a string for a number, a complex number, a number
    beyond a 64-bit float or int, a non-bool for a bool, a non-string kind."""
    if base in ("float", "int", "tuple[float, ...]"):
        if base.startswith("tuple"):
            if not isinstance(value, (tuple, list)):
                raise _field_error(
                    _core.ConfigTypeError,
                    path,
                    "must be a sequence of real numbers",
                    _got(value),
                )
            items = value
        else:
            items = [value]
        for item in items:
            _check_number(base.removeprefix("tuple[").removesuffix(", ...]"), item, path)
    elif base == "bool" and not isinstance(value, (bool, np.bool_)):
        raise _field_error(_core.ConfigTypeError, path, "must be true or false", _short(value))
    elif base == "str" and not isinstance(value, str):
        expected = (
            f"must be a kind name, a string{_kind_choices(path)}"
            if path.rsplit(".", 1)[-1] == "kind"
            else "must be a string"
        )
        raise _field_error(_core.ConfigTypeError, path, expected, _got(value))


def _check_number(base: str, item: Any, path: str) -> None:
    if isinstance(item, _OutOfRangeFloat):
        raise _field_error(
            _core.ConfigError,
            path,
            "must be a number a 64-bit float holds (0, or a magnitude in [5e-324, 1.8e308])",
            f"{item.text if len(item.text) <= 30 else item.text[:27] + '...'} "
            f"(read as {float(item)!r})",
        )
    if isinstance(item, (bool, np.bool_)):
        raise _field_error(_core.ConfigTypeError, path, "must be a number, not a bool", repr(item))
    if isinstance(item, (complex, np.complexfloating)):
        raise _field_error(_core.ConfigTypeError, path, "must be a real number", repr(item))
    if base == "int":
        if not isinstance(item, (int, np.integer)):
            raise _field_error(
                _core.ConfigTypeError,
                path,
                "must be an integer",
                _got(item),
            )
        if not _INT_RANGE[0] <= int(item) <= _INT_RANGE[1]:
            raise _field_error(
                _core.ConfigError,
                path,
                "must be an integer in [-2^63, 2^63 - 1] (a 64-bit int)",
                _short(item),
            )
        return
    if not isinstance(item, (int, float, np.integer, np.floating)):
        raise _field_error(
            _core.ConfigTypeError,
            path,
            "must be a real number (an int or a float)",
            _got(item),
        )
    if isinstance(item, (int, np.integer)) and abs(int(item)) > sys.float_info.max:
        raise _field_error(
            _core.ConfigError, path, "must be a finite number (within a 64-bit float)", _short(item)
        )


class _OutOfRangeFloat(float):
    """A TOML float literal that a 64-bit float cannot hold (read as ``inf``,
    or as 0 although its digits are not all zero); ``text`` is the literal."""

    text: str


def _parse_toml_float(text: str) -> float:
    """``tomllib``'s ``parse_float``: ``float(text)``, marked when out of range."""
    value = float(text)
    mantissa = text.lower().split("e")[0]
    lost = (math.isinf(value) and "inf" not in text.lower()) or (
        value == 0 and any(c in "123456789" for c in mantissa)
    )
    if not lost:
        return value
    out = _OutOfRangeFloat(value)
    out.text = text
    return out


def _check_raw(cls: type, data: Mapping[str, Any], path: str) -> None:
    """``_check_scalar`` over a raw table (a TOML document) for ``cls``."""
    hints = {f.name: str(f.type) for f in dataclasses.fields(cls)}
    for key, value in data.items():
        annotation = hints.get(key)
        if annotation is None:
            continue  # the core names an unknown key
        base = annotation.removesuffix(" | None")
        if value is None and annotation.endswith(" | None"):
            continue
        if base in _CLASSES:
            if isinstance(value, Mapping):
                _check_raw(_CLASSES[base], value, f"{path}{key}.")
            continue
        _check_scalar(base, value, f"{path}{key}")


_PY_TYPES = {"f64": "float", "i64": "int", "bool": "bool", "String": "str"}


def _py_type(rust: str) -> str:
    """The Python annotation of a Rust field type of the schema."""
    rust = rust.replace(" ", "")
    if rust.startswith("Option<") and rust.endswith(">"):
        return f"{_py_type(rust[7:-1])} | None"
    if rust.startswith("[") or rust.startswith("Vec<"):
        return "tuple[float, ...]"
    return _PY_TYPES.get(rust, rust)


def _doc(summary: str, fields: list[tuple[str, str, str]]) -> str:
    lines = [summary.strip(), "", "Attributes", "----------"]
    for name, annotation, doc in fields:
        lines.append(f"{name} : {annotation}")
        lines.extend(f"    {line.strip()}" for line in doc.strip().splitlines())
    return "\n".join(lines) + "\n"


_CLASSES: dict[str, type] = {}


def _default(annotation: str, value: Any) -> Any:
    """A dataclass field defaulting to ``value`` (a nested section: its class)."""
    base = annotation.removesuffix(" | None")
    if isinstance(value, dict) and base in _CLASSES:
        cls = _CLASSES[base]
        return dataclasses.field(default_factory=lambda: _from_dict(cls, value, ""))
    if isinstance(value, list):
        return dataclasses.field(default=tuple(value))
    return dataclasses.field(default=value)


def _make(
    name: str,
    doc: str,
    spec: list[tuple[str, str, str, Any]],
    base: type = _Section,
    path: str = "",
    **attrs: Any,
) -> type:
    fields = [(n, a, _default(a, v)) for n, a, _, v in spec]
    cls = dataclasses.make_dataclass(
        name,
        fields,
        bases=(base,),
        frozen=True,
        namespace={"_path": path, "__module__": __name__, **attrs},
    )
    cls.__doc__ = _doc(doc, [(n, a, d) for n, a, d, _ in spec])
    _CLASSES[name] = cls
    return cls


def _section_spec(schema: Mapping[str, Any], defaults: Mapping[str, Any]) -> list[Any]:
    return [
        (f["name"], _py_type(f["type_name"]), f["doc"], defaults[f["name"]])
        for f in schema["fields"]
    ]


def _kind_spec(group: str, kind_last: bool = False) -> tuple[str, list[Any]]:
    """The flat field list of a kind section: ``kind``, then every kind's
    fields (``kind`` last with ``kind_last``, so that the fields of the
    first kind can be given by position)."""
    kinds = SCHEMA[group]
    tags = ", ".join(repr(k["kind"]) for k in kinds)
    kind_docs = "\n".join(f"``{k['kind']!r}``: {k['doc'].strip()}" for k in kinds)
    spec: dict[str, Any] = {
        "kind": ("kind", "str", f"One of {tags}.\n{kind_docs}", kinds[0]["kind"])
    }
    for k in kinds:
        for f in k["section"]["fields"]:
            if f["name"] not in spec:
                users = [o["kind"] for o in kinds if f["name"] in o["default"]]
                doc = f"{f['doc'].strip()}\n(kind: {', '.join(users)})"
                spec[f["name"]] = (
                    f["name"],
                    _py_type(f["type_name"]),
                    doc,
                    k["default"][f["name"]],
                )
    fields = list(spec.values())
    if kind_last:
        fields = fields[1:] + fields[:1]
    return _KIND_DOCS[group], fields


_KIND_DOCS = {
    "friction": (
        "The joint's friction model, chosen by ``kind`` (``'static'``, the default: "
        "eq. 13 with the coefficients of Table 1). Accepted wherever friction is: "
        ":class:`~encoder_ctrl.FrictionParams` is built from it and converts back "
        "(``FrictionParams.config()``)."
    ),
    "integrator": "How the plant integrates eq. 13 while sliding, chosen by ``kind``.",
    "estimator": "The velocity estimator, chosen by ``kind``.",
    "controller": "The control law and its model of the joint, chosen by ``kind``.",
    "reference": "The reference trajectory (the paper's section 4), chosen by ``kind``.",
}


_PAPER = SCHEMA["paper"]


def _params(self: Any) -> Any:
    """These coefficients as a :class:`~encoder_ctrl.FrictionParams` (validated)."""
    return _core.FrictionParams(self.viscous, self.coulomb, self.static, self.stribeck)


class _SimConfigMethods(_Section):
    def _core_config(self) -> _core.CoreConfig:
        """The configuration read into the core's own form, once per
        (immutable) configuration: ``Simulation(config)`` builds from it without
        reading the dict again."""
        cached: _core.CoreConfig | None = self.__dict__.get("_core_config_cache")
        if cached is None:
            cached = _core.CoreConfig(self._core_dict())
            object.__setattr__(self, "_core_config_cache", cached)
        return cached

    @classmethod
    def paper(cls) -> Any:
        """The paper's experiment with the paper preset (every default)."""
        return cls()

    def validate(self) -> None:
        """Check every value in the core; raises ``ValueError``/``TypeError``
        naming the field's path. Nothing runs. What this passes, a run of
        the configuration accepts (its length too: ``duration`` at most
        ``MAX_RUN_STEPS`` periods)."""
        check_config_dict(self.to_dict())

    def to_toml(self) -> str:
        """The configuration as TOML (``tomli_w``); ``from_toml`` reads it back exactly.

        Every field is written, those of the kinds not chosen too; unset
        optional fields (``None``) are left out. A value of the wrong type
        is refused as ``to_dict()`` refuses it.
        """
        self._core_dict()
        return tomli_w.dumps(_toml_table(self))

    def save_toml(self, path: str | os.PathLike[str]) -> None:
        """Write :meth:`to_toml` to the file ``path`` (UTF-8), with any sampled
        reference's arrays in a side file ``<stem>.samples.npz`` next to it
        (``sampled_file`` in ``[reference]``, relative to the TOML file);
        :meth:`from_toml` reads both back exactly."""
        path = Path(_toml_path("SimConfig.save_toml", path))
        self._core_dict()
        table = _toml_table(self)
        ref = table.get("reference", {})
        side = None
        if any(len(ref.get(k, ())) for k in _SAMPLED):
            side = path.with_name(f"{path.stem}.samples.npz")
            arrays = {k.removeprefix("sampled_"): np.asarray(ref.pop(k), float) for k in _SAMPLED}
            ref[_SIDE_FILE] = side.name
        text = tomli_w.dumps(table)
        # Each file is written whole to a temporary file beside it and renamed
        # over it; on any failure neither new file is left behind.
        written: list[Path] = []
        try:
            if side is not None:
                _write_atomic(side, lambda f: np.savez_compressed(f, **arrays))  # type: ignore[arg-type]
                written.append(side)
            _write_atomic(path, lambda f: f.write(text.encode("utf-8")))
        except BaseException:
            for done in written:
                with contextlib.suppress(OSError):
                    done.unlink()
            raise

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Any:
        """Read a configuration written by :meth:`to_toml` or :meth:`save_toml`
        (missing keys take defaults; ``sampled_file`` is read relative to ``path``).

        ``path`` is a file name (``str`` or ``os.PathLike``; anything else is
        a ``TypeError``, so a file descriptor is never read). A file that
        cannot be read raises its ``OSError`` (``FileNotFoundError``,
        ``IsADirectoryError``...) with a message naming the path; text that is
        not TOML, or a value the core refuses, raises ``ValueError`` (or
        ``TypeError``) prefixed with the path.
        """
        path = _toml_path("SimConfig.from_toml", path)
        try:
            with open(path, "rb") as f:
                raw = f.read()
        except OSError as e:
            raise type(e)(
                e.errno, f"SimConfig.from_toml: cannot read {path!r}: {e.strerror}"
            ) from None
        try:
            data = _loads(raw.decode("utf-8"))
        except UnicodeDecodeError as e:
            line = raw[: e.start].count(b"\n") + 1
            raise ValueError(
                f"SimConfig.from_toml: {path!r} is not UTF-8 text "
                f"(byte 0x{raw[e.start]:02x} on line {line})"
            ) from None
        except (tomllib.TOMLDecodeError, ValueError) as e:
            raise ValueError(f"SimConfig.from_toml: {path!r} is not valid TOML: {e}") from None
        try:
            return cls.from_dict(_read_side_file(data, Path(path).parent))
        except _core.ConfigError as e:
            located = copy.copy(e)  # the same class and attributes
            located.args = (f"{path}: {e}",)
            raise located from None
        except (ValueError, TypeError) as e:
            if type(e) not in (ValueError, TypeError):
                raise
            raise type(e)(f"{path}: {e}") from None

    @classmethod
    def from_toml_string(cls, text: str, base: str | Path | None = None) -> Any:
        """As :meth:`from_toml` from a string; ``sampled_file`` relative to
        ``base`` (default the working directory)."""
        if not isinstance(text, str):
            raise TypeError(
                f"SimConfig.from_toml_string: text must be a str, got {type(text).__name__}"
            )
        try:
            data = _loads(text)
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"SimConfig.from_toml_string: not valid TOML: {e}") from None
        return cls.from_dict(_read_side_file(data, Path(base or ".")))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Any:
        """Build from nested dicts (a TOML document). The core checks every key
        and type, naming the path of a bad one; missing keys take defaults."""
        if not isinstance(data, Mapping):
            raise TypeError(
                f"SimConfig.from_dict: data must be a mapping, got {type(data).__name__}"
            )
        try:
            data = _plain_tree(data)
        except RecursionError:
            raise ValueError("SimConfig.from_dict: the data are nested too deeply") from None
        data = _upgrade(data)
        _check_raw(cls, data, "")
        plant = data.get("plant")
        friction = plant.get("friction") if isinstance(plant, Mapping) else None
        if isinstance(friction, Mapping):
            _warn_missing_coefficients("plant.friction", set(friction))
        core_view, others = _split_kinds(data)
        normalized = _core.normalize_config(core_view)
        for keys, fields in others:
            table = normalized
            for key in keys:
                table = table[key]
            table.update(fields)
        out = _from_dict(cls, normalized, "")
        nominal = (
            data.get("controller", {}).get("nominal")
            if isinstance(data.get("controller"), Mapping)
            else None
        )
        if isinstance(nominal, Mapping):
            # As update() fills it: the fields given, the rest from the
            # plant's friction (not from the paper's).
            given = {f"controller.nominal.{k}": getattr(out.controller.nominal, k) for k in nominal}
            out = out.replace(controller=out.controller.replace(nominal=None)).update(given)
        return out


#: The most steps of one run (the core's limit on ``Simulation.run``): a
#: configuration whose ``duration`` needs more is refused by ``validate``.
MAX_RUN_STEPS = 10**9


def check_config_dict(data: Mapping[str, Any]) -> None:
    """Check a configuration's dict (:meth:`SimConfig.to_dict`) as a run
    would: every value in the core, then the run's length (``duration`` at
    most ``MAX_RUN_STEPS`` periods). A range error of the top-level
    ``period`` that the core reports at a section that copies it
    (``estimator.period``) names ``period``, the field the user set."""
    try:
        _core.validate_config(data)
    except _core.ConfigError as e:
        raise _user_path(e) from None
    check_run_length(data)


def check_run_length(data: Mapping[str, Any]) -> None:
    """Refuse a configuration dict (its period and duration already valid)
    whose run needs more than ``MAX_RUN_STEPS`` steps, naming ``duration``."""
    period, duration = float(data["period"]), float(data["duration"])
    if duration / period > MAX_RUN_STEPS:
        reason = (
            f"must be at most {MAX_RUN_STEPS * period:.6g} s "
            f"(10^9 steps of the period {period:.6g} s), got {duration:.6g}"
        )
        error = _core.ConfigError(f"duration: {reason}")
        error.path, error.reason = "duration", reason
        raise error


def _user_path(err: Exception) -> Exception:
    """``err`` at ``period`` if it names ``<section>.period`` of a section
    without a field ``period`` (the core copies the top-level period there)."""
    path = getattr(err, "path", None)
    if not isinstance(path, str) or not path.endswith(".period") or path.count(".") != 1:
        return err
    section = _CLASSES.get("SimConfig")
    field_types = {f.name: str(f.type) for f in dataclasses.fields(section)} if section else {}
    cls = _CLASSES.get(field_types.get(path.split(".")[0], "").removesuffix(" | None"))
    if cls is None or "period" in {f.name for f in dataclasses.fields(cls)}:
        return err
    out = copy.copy(err)
    out.path = "period"  # type: ignore[attr-defined]
    out.args = (str(err).replace(path, "period", 1),)
    return out


def _loads(text: str) -> dict[str, Any]:
    """``tomllib.loads`` with out-of-range floats marked (refused with their
    field) and a document nested too deeply refused as a ``ValueError``."""
    try:
        return tomllib.loads(text, parse_float=_parse_toml_float)
    except RecursionError:
        raise ValueError("the TOML is nested too deeply") from None


def _plain_tree(data: Mapping[str, Any]) -> dict[str, Any]:
    """``data`` with nested mappings as dicts and numpy arrays and scalars,
    tuples and ranges as plain lists and numbers (what TOML gives)."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, Mapping):
            value = _plain_tree(value)
        elif isinstance(value, (np.ndarray, np.generic, tuple, range)):
            value = _plain(value) if not isinstance(value, range) else list(value)
        out[key] = value
    return out


def _write_atomic(path: Path, write: Any) -> None:
    """Call ``write(f)`` on a temporary binary file beside ``path``, then
    rename it over ``path``; on failure the temporary file is removed."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _toml_path(context: str, path: object) -> str:
    """``path`` as a file name; an int (a file descriptor) or any other type is refused."""
    if isinstance(path, os.PathLike):
        path = os.fspath(path)
    if not isinstance(path, str):
        raise TypeError(
            f"{context}: path must be a str or os.PathLike file name, got {type(path).__name__}"
        )
    return path


_SAMPLED = ("sampled_position", "sampled_velocity", "sampled_acceleration")
#: The key of ``[reference]`` naming the side file of a sampled reference.
_SIDE_FILE = "sampled_file"


def _read_side_file(data: dict[str, Any], base: Path) -> dict[str, Any]:
    """``data`` with ``reference.sampled_file`` replaced by the arrays it holds."""
    ref = data.get("reference")
    if not isinstance(ref, Mapping) or _SIDE_FILE not in ref:
        return data
    ref = dict(ref)
    name = ref.pop(_SIDE_FILE)
    if not isinstance(name, str):
        raise TypeError(f"reference.{_SIDE_FILE}: must be a path string, got {name!r}")
    if any(k in ref for k in _SAMPLED):
        raise ValueError(
            f"reference.{_SIDE_FILE}: give the arrays either in the side file or inline, not both"
        )
    path = base / name
    try:
        with np.load(path) as arrays:
            for key in _SAMPLED:
                short = key.removeprefix("sampled_")
                if short not in arrays:
                    raise ValueError(f"reference.{_SIDE_FILE}: {path} has no array {short!r}")
                array = arrays[short]
                if array.dtype.kind not in "fiu" or array.ndim != 1:
                    raise _field_error(
                        _core.ConfigTypeError,
                        f"reference.{key}",
                        f"must be a 1-D array of real numbers (from the side file {path})",
                        f"dtype {array.dtype}, shape {array.shape}",
                    )
                ref[key] = array.astype(float).tolist()
    except OSError as err:
        raise ValueError(f"reference.{_SIDE_FILE}: cannot read {path}: {err}") from err
    return {**data, "reference": ref}


def _toml_table(section: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in dataclasses.fields(section):
        value = getattr(section, f.name)
        if value is None:
            continue
        out[f.name] = _toml_table(value) if isinstance(value, _Section) else _plain(value)
    return out


def _upgrade(data: Mapping[str, Any]) -> dict[str, Any]:
    """Flat layouts: friction coefficients flat in [plant] and [controller];
    the integrator as a name with ``substeps``/``tolerance`` flat in [plant],
    or only ``substeps`` (RK4, the one integrator of that layout)."""
    out = dict(data)
    plant = out.get("plant")
    if isinstance(plant, Mapping) and any(k in plant for k in _INTEGRATOR_KEYS):
        plant = dict(plant)
        flat = {k: plant.pop(k) for k in _INTEGRATOR_KEYS if k in plant}
        # A flat ``substeps`` without an integrator kind means RK4 on ``substeps``.
        inner = plant.get("integrator", "rk4" if "substeps" in flat else {})
        if isinstance(inner, str):
            inner = {"kind": inner}
        if isinstance(inner, Mapping):
            _refuse_both("plant", "integrator", flat, inner)
            kind = inner.get("kind", SCHEMA["integrator"][0]["kind"])
            spec = _ALL_KINDS["integrator"].get(kind)
            # A flat field of the other integrator kind is ignored.
            own = flat if spec is None else {k: v for k, v in flat.items() if k in spec["default"]}
            plant["integrator"] = {**inner, **own}
        out["plant"] = plant
    for group, nested in _LEGACY_FRICTION.items():
        table = out.get(group)
        if isinstance(table, Mapping) and any(k in table for k in _FRICTION_KEYS):
            table = dict(table)
            moved = {k: table.pop(k) for k in _FRICTION_KEYS if k in table}
            inner = table.get(nested, {})
            if isinstance(inner, Mapping):
                _refuse_both(group, nested, moved, inner)
            table[nested] = {**(inner if isinstance(inner, Mapping) else {}), **moved}
            out[group] = table
    return out


def _refuse_both(
    group: str, nested: str, flat: Mapping[str, Any], inner: Mapping[str, Any]
) -> None:
    """Refuse a field set both in the flat layout and in its nested table."""
    for key in flat:
        if key in inner and key != "kind":
            path = f"{group}.{nested}.{key}"
            reason = (
                f"set twice, in the flat layout ({group}.{key} = {_short(flat[key])}) and "
                f"nested ({_short(inner[key])}); give it once"
            )
            error = _core.ConfigError(f"{path}: {reason}")
            error.path, error.reason = path, reason
            raise error


_Others = list[tuple[tuple[str, ...], dict[str, Any]]]


def _split_kinds(data: Mapping[str, Any]) -> tuple[dict[str, Any], _Others]:
    """The core's view of ``data`` (each kind section, at any depth, with its
    kind's fields) and the other kinds' fields by the keys of their section,
    each checked by the core as its own kind."""
    others: _Others = []
    view = _split_section(_CLASSES["SimConfig"], data, (), others)
    return view, others


def _split_section(
    cls: type, table: Mapping[str, Any], keys: tuple[str, ...], others: _Others
) -> Any:
    view = dict(table)
    if issubclass(cls, _KindSection):
        group = cls._group
        kinds = _ALL_KINDS[group]
        kind = table.get("kind", SCHEMA[group][0]["kind"])
        if kind not in kinds:
            return view  # the core names the unknown kind
        own = {f["name"] for f in kinds[kind]["section"]["fields"]}
        owned = {k for spec in kinds.values() for k in spec["default"]} - {"kind"}
        view = {
            "kind": kind,
            **{k: v for k, v in table.items() if k != "kind" and (k in own or k not in owned)},
        }
        foreign = {k: v for k, v in table.items() if k not in own and k in owned}
        found: dict[str, Any] = {}
        for other, spec in kinds.items():
            mine = {k: v for k, v in foreign.items() if k in spec["default"]}
            for k, v in mine.items():  # a nested section as the core reads it (kind first)
                sub_cls = _CLASSES.get(_field_types(cls).get(k, "").removesuffix(" | None"))
                if sub_cls is not None and isinstance(v, Mapping):
                    mine[k] = _split_section(sub_cls, v, (*keys, k), [])
            if mine:
                wrapped: dict[str, Any] = {"kind": other, **mine}
                for key in reversed(keys):
                    wrapped = {key: wrapped}
                checked = _core.normalize_config(wrapped)
                for key in keys:
                    checked = checked[key]
                found.update({k: checked[k] for k in mine})
                foreign = {k: v for k, v in foreign.items() if k not in mine}
        if found:
            others.append((keys, found))
    for f in dataclasses.fields(cls):
        sub = _CLASSES.get(str(f.type).removesuffix(" | None"))
        value = view.get(f.name)
        if sub is not None and isinstance(value, Mapping):
            view[f.name] = _split_section(sub, value, (*keys, f.name), others)
    return view


def _field_types(cls: type) -> dict[str, str]:
    return {f.name: str(f.type) for f in dataclasses.fields(cls)}


class PaperDefaultWarning(UserWarning):
    """A value of a custom joint left to the paper's default (Table 1 or
    the paper preset), where that default is likely wrong for the joint."""


#: The coefficients of eq. 13 a ``FrictionConfig`` describes a joint by.
_FRICTION_COEFFICIENTS = ("viscous", "coulomb", "static", "stribeck")


def _caller_stacklevel() -> int:
    """The ``stacklevel`` of the first frame outside this package, so that a
    warning points at the caller's line."""
    package = os.path.dirname(os.path.abspath(__file__))
    frame = sys._getframe(1)
    level = 1
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(package):
        frame = frame.f_back  # type: ignore[assignment]
        level += 1
    return level


def _warn_missing_coefficients(where: str, given: set[str]) -> None:
    """:class:`PaperDefaultWarning` when two or three of the four
    coefficients are in ``given``, naming the others and Table 1's values."""
    named = [c for c in _FRICTION_COEFFICIENTS if c in given]
    if not 2 <= len(named) < len(_FRICTION_COEFFICIENTS):
        return
    table1 = SCHEMA["paper"]["plant"]["friction"]
    missing = [c for c in _FRICTION_COEFFICIENTS if c not in given]
    taken = ", ".join(f"{c} = {float(table1[c])!r}" for c in missing)
    warnings.warn(
        f"{where}: {', '.join(named)} given but not {', '.join(missing)}, which take "
        f"Table 1's value ({taken}): give every coefficient of your joint (an unknown "
        "Stribeck constant: fit_friction, or encoder-ctrl identify)",
        PaperDefaultWarning,
        stacklevel=_caller_stacklevel(),
    )


def _warn_partial_friction(init: Any) -> Any:
    """``FrictionConfig.__init__`` that warns (:class:`PaperDefaultWarning`)
    when two or three of the four coefficients are given: the others take
    Table 1's values, named in the warning with the value each takes. One
    coefficient alone is read as a change of Table 1, all four as a joint."""

    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        init(self, *args, **kwargs)
        given = set(_FRICTION_COEFFICIENTS[: len(args)]) | set(kwargs)
        _warn_missing_coefficients("FrictionConfig", given)

    __init__.__doc__ = init.__doc__
    __init__.__signature__ = inspect.signature(init)  # type: ignore[attr-defined]
    return __init__


_FREE_FREE_DOC = """
Notes
-----
``frequency_hz`` is the locked-rotor frequency ``f = sqrt(k / (beta M)) / (2 pi)``
(the motor held still). What a tap test or a spectrum of the free joint
shows is the free-free (anti-resonance to resonance) frequency
``f / sqrt(1 - beta)``; give that as ``free_frequency_hz`` instead of
``frequency_hz`` (``FlexibleConfig(link_fraction=0.3, free_frequency_hz=120.0)``)
and ``frequency_hz = free_frequency_hz * sqrt(1 - link_fraction)`` is stored.
The property ``free_frequency_hz`` gives it back.
"""


def _free_frequency(self: Any) -> float:
    """The free-free frequency ``frequency_hz / sqrt(1 - link_fraction)`` [Hz]."""
    return float(self.frequency_hz) / math.sqrt(1.0 - float(self.link_fraction))


def _free_frequency_init(init: Any) -> Any:
    """``FlexibleConfig.__init__`` that also takes ``free_frequency_hz``
    (instead of ``frequency_hz``): ``frequency_hz = free * sqrt(1 - beta)``."""

    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        if "free_frequency_hz" in kwargs:
            free = kwargs.pop("free_frequency_hz")
            if "frequency_hz" in kwargs or len(args) >= 2:
                raise TypeError(
                    "FlexibleConfig: give frequency_hz (locked rotor) or free_frequency_hz "
                    "(free-free), not both"
                )
            beta = kwargs.get("link_fraction", args[0] if args else None)
            if beta is None:
                beta = _field_default_value(type(self), "link_fraction")
            for name, value in (("free_frequency_hz", free), ("link_fraction", beta)):
                if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
                    raise TypeError(f"FlexibleConfig: {name} must be a number, got {value!r}")
            if not (math.isfinite(float(free)) and float(free) > 0):
                raise ValueError(
                    f"FlexibleConfig: free_frequency_hz must be a finite number > 0 [Hz], "
                    f"got {free!r}"
                )
            if not 0.0 < float(beta) < 1.0:
                raise ValueError(f"FlexibleConfig: link_fraction must be in (0, 1), got {beta!r}")
            kwargs["frequency_hz"] = float(free) * math.sqrt(1.0 - float(beta))
        init(self, *args, **kwargs)

    __init__.__doc__ = init.__doc__
    return __init__


def _field_default_value(cls: type, name: str) -> Any:
    return next(f.default for f in dataclasses.fields(cls) if f.name == name)


def _from_dict(cls: type, data: Mapping[str, Any], path: str) -> Any:
    """Build ``cls`` from a dict the core has normalized (nested sections too)."""
    kwargs: dict[str, Any] = {}
    hints = {f.name: f.type for f in dataclasses.fields(cls)}
    for key, value in data.items():
        annotation = str(hints[key]).removesuffix(" | None")
        if isinstance(value, dict) and annotation in _CLASSES:
            value = _from_dict(_CLASSES[annotation], value, f"{path}{key}.")
        elif isinstance(value, list):
            value = tuple(value)
        kwargs[key] = value
    return cls(**kwargs)


if not TYPE_CHECKING:
    FrictionConfig = _make(
        "FrictionConfig",
        *_kind_spec("friction", kind_last=True),
        base=_KindSection,
        _group="friction",
    )
    IntegratorConfig = _make(
        "IntegratorConfig", *_kind_spec("integrator"), base=_KindSection, _group="integrator"
    )
    FlexibleConfig = _make(
        "FlexibleConfig",
        SCHEMA["flexible"]["doc"],
        _section_spec(SCHEMA["flexible"], SCHEMA["flexible_default"]),
    )
    EncoderConfig = _make(
        "EncoderConfig",
        SCHEMA["encoder"]["doc"],
        _section_spec(SCHEMA["encoder"], _PAPER["encoder"]),
    )
    PlantConfig = _make(
        "PlantConfig", SCHEMA["plant"]["doc"], _section_spec(SCHEMA["plant"], _PAPER["plant"])
    )
    EstimatorConfig = _make(
        "EstimatorConfig", *_kind_spec("estimator"), base=_KindSection, _group="estimator"
    )
    ControllerConfig = _make(
        "ControllerConfig", *_kind_spec("controller"), base=_KindSection, _group="controller"
    )
    ReferenceConfig = _make(
        "ReferenceConfig", *_kind_spec("reference"), base=_KindSection, _group="reference"
    )

    FrictionConfig.params = _params
    FrictionConfig.__init__ = _warn_partial_friction(FrictionConfig.__init__)
    FlexibleConfig.__init__ = _free_frequency_init(FlexibleConfig.__init__)
    FlexibleConfig.free_frequency_hz = property(_free_frequency)
    FlexibleConfig.__doc__ += _FREE_FREE_DOC

    SimConfig = _make(
        "SimConfig",
        SCHEMA["config"]["doc"],
        _section_spec(SCHEMA["config"], _PAPER),
        base=_SimConfigMethods,
    )
