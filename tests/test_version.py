"""One version: ``[workspace.package] version`` in Cargo.toml is the package's.

``pyproject.toml`` declares the version dynamic, maturin copies Cargo's into
the metadata, and ``encoder_ctrl.__version__`` and ``encoder-ctrl --version``
read it from there; no second copy exists to drift.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
from importlib import metadata
from pathlib import Path
from typing import Any

import pytest

import encoder_ctrl
from conftest import REPO
from encoder_ctrl.cli import main

if sys.version_info >= (3, 11):
    import tomllib
else:  # tomli is a dependency of the package before 3.11
    import tomli as tomllib


def _toml(name: str) -> dict[str, Any]:
    return tomllib.loads((REPO / name).read_text(encoding="utf-8"))


VERSION: str = _toml("Cargo.toml")["workspace"]["package"]["version"]


def test_version_is_the_cargo_workspace_version() -> None:
    assert encoder_ctrl.__version__ == VERSION
    assert metadata.version("encoder_ctrl") == VERSION


def test_no_second_copy_of_the_version() -> None:
    project = _toml("pyproject.toml")["project"]
    assert "version" not in project
    assert "version" in project["dynamic"]
    for crate in ("rust/core", "rust/bindings"):
        assert _toml(f"{crate}/Cargo.toml")["package"]["version"] == {"workspace": True}
    literal = re.compile(rf"""["']{re.escape(VERSION)}["']""")
    for source in (REPO / "python" / "encoder_ctrl").rglob("*.py"):
        assert not literal.search(source.read_text(encoding="utf-8")), source


def test_cargo_lock_has_the_version() -> None:
    """``maturin build --locked`` fails on a bumped version with a stale lock."""
    lock = _toml("Cargo.lock")["package"]
    ours = {p["name"]: p["version"] for p in lock if p["name"].startswith("encoder_ctrl")}
    assert ours == {
        "encoder_ctrl": VERSION,
        "encoder_ctrl_kernel": VERSION,
        "encoder_ctrl_kernel_c": VERSION,
        "encoder_ctrl_python": VERSION,
    }


def test_changelog_has_the_version() -> None:
    changelog = (REPO / "CHANGELOG.md").read_text(encoding="utf-8")
    assert re.search(rf"^## \[?{re.escape(VERSION)}\]?\b", changelog, re.M), VERSION


def test_cli_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out == f"encoder-ctrl {VERSION}\n"


def _console_script() -> Path:
    """``encoder-ctrl`` as installed beside this interpreter (or for the user)."""
    for scripts in (
        sysconfig.get_path("scripts"),
        sysconfig.get_path("scripts", f"{os.name}_user"),
    ):
        candidate = Path(scripts) / "encoder-ctrl"
        if candidate.is_file():
            return candidate
    found = shutil.which("encoder-ctrl")
    if found is None:
        pytest.fail("the console script encoder-ctrl is not installed")
    return Path(found)


def test_console_script_version() -> None:
    for command in ([str(_console_script())], [sys.executable, "-m", "encoder_ctrl"]):
        done = subprocess.run(
            [*command, "--version"], capture_output=True, text=True, check=True, timeout=120
        )
        assert done.stdout == f"encoder-ctrl {VERSION}\n", command
