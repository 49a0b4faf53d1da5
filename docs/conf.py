"""Sphinx configuration of the encoder_ctrl documentation.

Before the build, every script in ``examples/`` runs (``MPLBACKEND=Agg``)
with ``_generated/`` as its output directory; its printed output goes to
``_generated/<name>.txt``. The example pages include the script, its output
and its figures, so a broken example breaks the build.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent
GENERATED = HERE / "_generated"

project = "encoder_ctrl"
author = "encoder_ctrl developers"
copyright = "2026, encoder_ctrl developers"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.mathjax", "numpydoc"]
numpydoc_show_class_members = False
numpydoc_attributes_as_param_list = True
numpydoc_validation_checks: set[str] = set()
autodoc_typehints = "none"
autodoc_member_order = "bysource"
exclude_patterns = ["_build", "_generated", "examples"]
html_theme = "alabaster"
html_static_path: list[str] = []
nitpicky = True


def _run_examples(app: object) -> None:
    GENERATED.mkdir(exist_ok=True)
    env = {**os.environ, "MPLBACKEND": "Agg"}
    for script in sorted((HERE / "examples").glob("*.py")):
        out = subprocess.run(
            [sys.executable, str(script), str(GENERATED)],
            capture_output=True,
            text=True,
            env=env,
            check=False,
        )
        if out.returncode != 0:
            raise RuntimeError(f"example {script.name} failed:\n{out.stdout}\n{out.stderr}")
        (GENERATED / f"{script.stem}.txt").write_text(out.stdout)


def setup(app: object) -> None:
    app.connect("builder-inited", _run_examples)  # type: ignore[attr-defined]
