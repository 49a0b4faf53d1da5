"""The Python layer is thin: classes it adds nothing to are the compiled ones.

``PDController``, ``NominalController``, ``FrictionParams`` and
``FlexibleMode`` are re-exported from ``encoder_ctrl._core``; their numpydoc
docstrings live in the binding's Rust doc comments.
"""

from __future__ import annotations

import importlib
import inspect
import pickle
import pydoc
import re

import pytest

import encoder_ctrl as ec
from encoder_ctrl import _core

#: Re-exported class name -> the submodule that has always exported it.
REEXPORTED = {
    "PDController": "encoder_ctrl.controllers",
    "NominalController": "encoder_ctrl.controllers",
    "FrictionParams": "encoder_ctrl.friction",
    "FlexibleMode": "encoder_ctrl.plant",
}


def parameters_section(doc: str) -> str:
    """The text of the numpydoc ``Parameters`` section of ``doc``."""
    match = re.search(r"^Parameters\n-{10}\n(.*?)(?=^\w[\w ]*\n-{3,}\n|\Z)", doc, re.M | re.S)
    assert match, f"no Parameters section in:\n{doc}"
    return match.group(1)


@pytest.mark.parametrize(("name", "module"), REEXPORTED.items())
def test_public_name_is_the_compiled_class(name: str, module: str) -> None:
    compiled = getattr(_core, name)
    assert getattr(ec, name) is compiled
    assert getattr(importlib.import_module(module), name) is compiled
    assert name in ec.__all__
    assert name in importlib.import_module(module).__all__


@pytest.mark.parametrize("name", REEXPORTED)
def test_docstring_documents_every_constructor_parameter(name: str) -> None:
    cls = getattr(ec, name)
    doc = cls.__doc__
    assert doc and cls.__text_signature__
    params = list(inspect.signature(cls).parameters)
    assert params
    section = parameters_section(doc)
    for p in params:
        assert re.search(rf"^{p} : \S", section, re.M), f"{name}: {p} not in\n{section}"
    # numpydoc layout kept: descriptions indented under their parameter.
    assert re.search(r"^ {4}\S", section, re.M)


@pytest.mark.parametrize("name", REEXPORTED)
def test_help_shows_the_docs(name: str) -> None:
    cls = getattr(ec, name)
    summary = inspect.getdoc(cls)
    assert summary and summary.splitlines()[0].strip()
    text = pydoc.render_doc(cls, renderer=pydoc.plaintext)
    assert "Parameters" in text
    assert summary.splitlines()[0] in text


def test_paper_symbols_and_equations_kept() -> None:
    assert "eq. 13" in ec.FrictionParams.__doc__
    assert "``Fc + Fs``" in ec.FrictionParams.__doc__
    assert "eq. 24" in ec.NominalController.__doc__
    assert "``tau = M a``" in ec.PDController.__doc__
    assert "``K = Jl (2 pi f)^2``" in ec.FlexibleMode.__doc__
    assert "Notes\n-----" in ec.FlexibleMode.__doc__


def test_returned_and_public_classes_are_one() -> None:
    nominal = ec.FrictionParams.paper()
    ctrl = ec.DecompositionController(0.76, nominal, 1e-3)
    got = ctrl.nominal
    assert type(got) is ec.FrictionParams is _core.FrictionParams
    assert isinstance(got, ec.FrictionParams) and isinstance(nominal, _core.FrictionParams)
    assert got == nominal

    plant = ec.Plant(0.76, nominal, flexible=ec.FlexibleMode.paper())
    assert isinstance(plant.friction_params, ec.FrictionParams)
    assert isinstance(plant.flexible, ec.FlexibleMode)
    assert isinstance(ec.FlexibleMode.paper(), _core.FlexibleMode)

    # The baselines take the public FrictionParams and are the compiled classes.
    base = ec.NominalController(0.76, nominal)
    assert isinstance(base, _core.NominalController)
    assert isinstance(ec.PDController(0.76), _core.PDController)


@pytest.mark.parametrize("value", [ec.FrictionParams.paper(), ec.FlexibleMode.paper()])
def test_value_classes_still_pickle(value: object) -> None:
    again = pickle.loads(pickle.dumps(value))
    assert again == value and type(again) is type(value)


@pytest.mark.parametrize("name", ["Foaw", "KalmanFilter", "TrackingLoop"])
def test_peer_estimator_docs_come_from_the_binding(name: str) -> None:
    """The practitioners' estimators: Python adds only ``process`` returning
    ``Estimates``; their numpydoc is the Rust doc comment, every constructor
    parameter documented."""
    cls = getattr(ec, name)
    assert issubclass(cls, getattr(_core, name))
    assert cls.__doc__ == getattr(_core, name).__doc__
    section = parameters_section(cls.__doc__)
    for p in inspect.signature(cls).parameters:
        assert re.search(rf"^{p} : \S", section, re.M), f"{name}: {p} not in\n{section}"
    assert "SPEC" not in cls.__doc__
    assert "Notes\n-----" in cls.__doc__
