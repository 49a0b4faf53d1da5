"""The suite runs against the installed wheel when scripts/test-wheel.sh says so.

``scripts/test-wheel.sh`` installs the built wheel (and then the wheel built
from the sdist) into a fresh venv and runs this suite with
``ENCODER_CTRL_INSTALLED`` set to that venv's site-packages. These tests prove
that the package and its extension were imported from there, not from the
source tree, and that the install carries its license and type information.
Outside that script they are skipped.
"""

from __future__ import annotations

import os
import sys
from importlib import metadata
from pathlib import Path

import pytest

import encoder_ctrl
from conftest import REPO
from encoder_ctrl import _core

SITE = os.environ.get("ENCODER_CTRL_INSTALLED")
pytestmark = pytest.mark.skipif(
    not SITE, reason="runs under scripts/test-wheel.sh (ENCODER_CTRL_INSTALLED unset)"
)


def test_package_and_extension_come_from_the_install() -> None:
    assert SITE is not None
    site = Path(SITE).resolve()
    assert not site.is_relative_to(REPO)
    for module in (encoder_ctrl, _core):
        assert module.__file__ is not None
        where = Path(module.__file__).resolve()
        assert where.is_relative_to(site), where
    source = (REPO / "python").resolve()
    assert all(Path(p or ".").resolve() != source for p in sys.path)


def test_install_carries_license_and_types() -> None:
    dist = metadata.distribution("encoder_ctrl")
    assert dist.metadata["License-Expression"] == "MIT"
    license_text = dist.read_text("licenses/LICENSE")
    assert license_text is not None
    assert license_text.startswith("MIT License")
    assert "the encoder_ctrl authors" in license_text
    files = {str(f) for f in dist.files or ()}
    for name in ("py.typed", "_core.pyi", "_config_types.pyi"):
        assert f"encoder_ctrl/{name}" in files, name
