"""The Python layer: thin where it adds nothing, and cleanly layered.

``PDController``, ``NominalController``, ``FrictionParams`` and
``FlexibleMode`` are re-exported from ``encoder_ctrl._core``; their numpydoc
docstrings live in the binding's Rust doc comments. ``import encoder_ctrl``
loads no plotting, parsing or data-frame library and no command line; no
library module imports the command line; no public name hides a
subpackage; no library function switches the user's matplotlib backend.
"""

from __future__ import annotations

import importlib
import inspect
import json
import pickle
import pkgutil
import pydoc
import re
import subprocess
import sys
import textwrap
from pathlib import Path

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
    """The peer estimators: Python adds only ``process`` returning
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


#: What ``import encoder_ctrl`` must not load (top-level package names), and
#: the command-line modules of the package.
HEAVY = ("matplotlib", "argparse", "scipy", "pandas", "tqdm", "distributed", "dask")
CLI_MODULES = ("encoder_ctrl.cli", "encoder_ctrl.identify.cli", "encoder_ctrl.__main__")
DOCS = Path(__file__).resolve().parents[1] / "docs"


def loaded_by(code: str) -> list[str]:
    """The modules of :data:`HEAVY` and :data:`CLI_MODULES` that running
    ``code`` in a fresh interpreter leaves in ``sys.modules``."""
    probe = code + "\nimport json, sys; print(json.dumps(sorted(sys.modules)))"
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr
    modules = json.loads(run.stdout.splitlines()[-1])
    return [m for m in modules if m.split(".")[0] in HEAVY or m in CLI_MODULES]


def test_import_loads_no_heavy_module_and_no_cli() -> None:
    loaded = loaded_by("import encoder_ctrl")
    assert loaded == [], f"import encoder_ctrl loaded {loaded}"


def test_the_import_check_sees_what_is_loaded() -> None:
    """The probe above can fail: the command line and the comparison, used,
    load what ``import encoder_ctrl`` must not."""
    loaded = loaded_by("import encoder_ctrl.cli")
    assert "argparse" in loaded and "encoder_ctrl.cli" in loaded
    assert "tqdm" in loaded_by("import encoder_ctrl; encoder_ctrl.compare")


def library_modules() -> list[str]:
    """Every module of the package but the command line's."""
    names = [m.name for m in pkgutil.walk_packages(ec.__path__, "encoder_ctrl.")]
    return [n for n in names if n not in CLI_MODULES and n != "encoder_ctrl._core"]


def test_no_library_module_imports_the_cli() -> None:
    modules = library_modules()
    assert "encoder_ctrl.logs" in modules and "encoder_ctrl.comparison.logs" in modules
    code = "\n".join(f"import {m}" for m in modules)
    loaded = [m for m in loaded_by(code) if m in CLI_MODULES]
    assert loaded == [], f"library modules imported {loaded}"


def test_lazy_names_work_and_no_public_name_hides_a_subpackage() -> None:
    from encoder_ctrl import compare, identify
    from encoder_ctrl.comparison import NAMES
    from encoder_ctrl.comparison import compare as the_function

    assert compare is the_function and ec.compare is the_function and callable(compare)
    assert identify is importlib.import_module("encoder_ctrl.identify")
    assert ec.comparison.NAMES is NAMES and "backward" in NAMES
    assert {"compare", "identify"} <= set(dir(ec))
    with pytest.raises(AttributeError, match="no_such_name"):
        ec.no_such_name  # noqa: B018
    packages = {m.name for m in pkgutil.iter_modules(ec.__path__) if m.ispkg}
    assert {"comparison", "identify", "reproduce"} <= packages
    for name in ec.__all__:
        if name in packages:  # a public name of a subpackage is that subpackage
            assert getattr(ec, name) is importlib.import_module(f"encoder_ctrl.{name}"), name


def test_library_figures_keep_the_users_backend(tmp_path: Path) -> None:
    """A notebook's backend stays as it was after the library draws and
    saves figures, and no figure is left open in pyplot."""
    code = textwrap.dedent(
        f"""
        import matplotlib
        matplotlib.use("svg")
        import matplotlib.pyplot as plt
        import numpy as np
        import pandas as pd
        from pathlib import Path
        from encoder_ctrl.comparison.figures import fig_time
        from encoder_ctrl.identify import from_samples
        from encoder_ctrl.sweep_files import plot_sweep

        out = Path({str(tmp_path)!r})
        v = np.linspace(-1.0, 1.0, 81)
        v = v[v != 0]
        tau = 0.3 * v + (0.4 + 0.2 * np.exp(-4 * v**2)) * np.sign(v)
        written = from_samples(v, tau).write(out / "ident")
        t = np.arange(100) * 1e-3
        fig_time(out, t, np.sin(t), {{"backward": np.sin(t)}}, 1.0)
        frame = pd.DataFrame({{"a": [1.0, 2.0], "m": [3.0, 4.0]}})
        assert plot_sweep(frame, ["a"], "m", out / "sweep.png")
        print(matplotlib.get_backend(), plt.get_fignums(), len(written))
        """
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["svg", "[]", "3"], run.stdout
    assert (tmp_path / "ident" / "stribeck.png").stat().st_size > 0
    assert (tmp_path / "time.png").stat().st_size > 0
    assert (tmp_path / "sweep.png").stat().st_size > 0


def documented_names(text: str) -> set[str]:
    """The names ``docs/api.rst`` documents as ``encoder_ctrl.<name>``."""
    return set(re.findall(r"^\.\. auto\w+:: encoder_ctrl\.(\w+)$", text, re.M))


def test_api_page_lists_every_public_name() -> None:
    documented = documented_names((DOCS / "api.rst").read_text())
    assert documented_names(".. autoclass:: encoder_ctrl.Plant\n") == {"Plant"}
    missing = sorted(set(ec.__all__) - documented)
    extra = sorted(documented - set(ec.__all__))
    assert missing == [], f"docs/api.rst does not document {missing}"
    assert extra == [], f"docs/api.rst documents names not in encoder_ctrl.__all__: {extra}"
