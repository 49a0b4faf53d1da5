"""Shared fixtures: where the real micromouse logs are."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

import cli_common

# Hypothesis draws new examples on every run by default. In CI the draws are
# derandomised so that a submission's result does not depend on luck; locally
# they stay random, which is how new failures are found.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

REPO = Path(__file__).resolve().parents[1]
MICROMOUSE = REPO.parent / "shared" / "data" / "micromouse"


@pytest.fixture(scope="session")
def micromouse_logs() -> list[Path]:
    """The real encoder logs beside the checkout (``../shared``).

    Outside CI a checkout without them skips the replay tests; in CI
    (``CI`` set) their absence is a failure, so the replay cannot silently
    vanish.
    """
    logs = sorted(MICROMOUSE.glob("encoders*.csv"))
    if not logs:
        if os.environ.get("CI"):
            pytest.fail(f"micromouse logs not found in {MICROMOUSE}")
        pytest.skip(f"micromouse logs not found in {MICROMOUSE}")
    return logs


@pytest.fixture
def good_log(tmp_path: Path) -> Path:
    """A small valid counts log for the CLI tests (``cli_common.GOOD_LOG``)."""
    path = tmp_path / "log.csv"
    path.write_bytes(cli_common.GOOD_LOG)
    return path
