"""The kernel's C ABI (examples/firmware): ``estimate R T s m`` built from
estimate.c against the static library prints, for the counts on its standard
input, exactly what ``BackwardDifference(R, T, min_pulses=s,
max_steps=m).process(counts)`` gives, bit for bit."""

from __future__ import annotations

import csv
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from encoder_ctrl import BackwardDifference

REPO = Path(__file__).resolve().parents[1]
BUILD = REPO / "examples" / "firmware" / "build.sh"
PAPER = REPO / "examples" / "paper_motion.csv"


@pytest.fixture(scope="session")
def estimate(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The ``estimate`` program: from ``ENCODER_CTRL_FIRMWARE`` (a directory
    that build.sh filled, as the test command does), else built here. Without
    cargo or gcc the tests skip, except in CI where that is a failure."""
    given = os.environ.get("ENCODER_CTRL_FIRMWARE")
    if given:
        return Path(given) / "estimate"
    if shutil.which("cargo") is None or shutil.which("gcc") is None:
        if os.environ.get("CI"):
            pytest.fail("cargo and gcc are needed to build examples/firmware")
        pytest.skip("cargo or gcc not found")
    out = tmp_path_factory.mktemp("firmware")
    subprocess.run(["bash", str(BUILD), str(out)], check=True)
    return out / "estimate"


def run_c(program: Path, args: list[str], counts: np.ndarray) -> list[list[str]]:
    text = "".join(f"{c}\n" for c in counts.tolist())
    done = subprocess.run(
        [str(program), *args], input=text, capture_output=True, text=True, check=True
    )
    return [line.split(" ") for line in done.stdout.splitlines()]


def bits(x: np.ndarray) -> list[int]:
    return np.asarray(x, dtype=np.float64).view(np.uint64).tolist()


def random_counts(rng: np.random.Generator, n: int) -> np.ndarray:
    """Stretches of standstill, slow and fast motion, reversals and jumps."""
    steps = np.repeat(rng.choice([0, 1, -1, 7, -40, 250], size=n // 50 + 1), 50)[:n]
    slow = np.abs(steps) == 1
    steps[slow] *= rng.random(int(slow.sum())) < 0.3
    return np.cumsum(steps) + rng.integers(-(2**40), 2**40)


def paper_counts() -> np.ndarray:
    with PAPER.open() as f:
        return np.array([int(row["count"]) for row in csv.DictReader(f)], dtype=np.int64)


CASES = [
    # R, T, s, m, counts
    (2 * math.pi / 1_024_000, 1e-3, 100, 200, "paper"),
    (2 * math.pi / 16384, 2.5e-4, 8, 1023, "random"),
    (1e-3, 1e-2, 3, 4, "random"),
    (2 * math.pi / 4000, 1e-3, 1, 17, "random"),
]


@pytest.mark.parametrize(("r", "t", "s", "m", "kind"), CASES)
def test_c_estimate_equals_process_bit_for_bit(
    estimate: Path, r: float, t: float, s: int, m: int, kind: str
) -> None:
    rng = np.random.default_rng(m)
    counts = paper_counts() if kind == "paper" else random_counts(rng, 6000)
    want = BackwardDifference(r, t, min_pulses=s, max_steps=m).process(counts)
    rows = run_c(estimate, [repr(r), repr(t), str(s), str(m)], counts)
    assert len(rows) == len(counts)
    assert rows[0] == ["0", "0", "inf"]
    got_v = np.array([float(v) for v, _, _ in rows])
    got_w = np.array([int(w) for _, w, _ in rows])
    got_b = np.array([float(b) for _, _, b in rows])
    assert bits(got_v) == bits(want.velocity)
    assert got_w.tolist() == want.window.tolist()
    assert bits(got_b) == bits(want.bound)
    # The motion moves the window and the estimate.
    assert len(set(got_w.tolist())) > 2 and np.count_nonzero(got_v) > 10


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["1e-3", "1e-3", "2", "1024"], "max_steps out of range"),
        (["1e-3", "1e-3", "0", "10"], "min_pulses out of range"),
        (["0", "1e-3", "2", "10"], "resolution out of range"),
        (["1e-3", "nan", "2", "10"], "period out of range"),
        (["1e-3", "1e-3", "-2", "10"], "usage"),
        (["1e-3", "1e-3", "2"], "usage"),
    ],
)
def test_c_estimate_refuses_bad_parameters(estimate: Path, args: list[str], message: str) -> None:
    done = subprocess.run([str(estimate), *args], input="1\n", capture_output=True, text=True)
    assert done.returncode == 2 and message in done.stderr and done.stdout == ""


def test_c_estimate_refuses_a_line_that_is_not_a_count(estimate: Path) -> None:
    done = subprocess.run(
        [str(estimate), "1e-3", "1e-3", "2", "10"],
        input="1\n2\nx\n",
        capture_output=True,
        text=True,
    )
    assert done.returncode == 1 and "line 3" in done.stderr
    assert len(done.stdout.splitlines()) == 2
