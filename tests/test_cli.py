"""The ``encoder-ctrl estimate`` command on real and bundled logs."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO
from encoder_ctrl import BackwardDifference, unwrap_counts
from encoder_ctrl.cli import main, read_counts

EXAMPLE = REPO / "examples" / "paper_motion.csv"


def load_output(path: Path) -> dict[str, np.ndarray]:
    with path.open() as f:
        header = f.readline().strip().split(",")
    data = np.genfromtxt(path, delimiter=",", skip_header=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


def test_example_log_matches_library(tmp_path: Path) -> None:
    out = tmp_path / "v.csv"
    argv = [
        "estimate", str(EXAMPLE), "--column", "count", "--period", "0.001",
        "--pulses-per-rev", "1024000", "--rel-accuracy", "0.02", "--max-steps", "200",
        "-o", str(out),
    ]  # fmt: skip
    assert main(argv) == 0
    table = load_output(out)
    assert list(table) == ["time", "count", "velocity", "window", "bound"]
    counts = read_counts(EXAMPLE, "count")
    est = BackwardDifference(2 * math.pi / 1024000, 1e-3, rel_accuracy=0.02, max_steps=200)
    ref = est.process(counts)
    np.testing.assert_array_equal(table["count"], counts)
    np.testing.assert_array_equal(table["velocity"], ref.velocity)  # %.17g round-trips
    np.testing.assert_array_equal(table["window"], ref.window)
    np.testing.assert_array_equal(table["bound"], ref.bound)
    np.testing.assert_allclose(table["time"], np.arange(len(counts)) * 1e-3, rtol=0, atol=1e-12)
    # The bundled log carries the true velocity: the bound holds against the
    # true mean velocity over each window.
    true_q = np.genfromtxt(EXAMPLE, delimiter=",", skip_header=1)[:, 1]
    k = np.arange(1, len(counts))
    j = ref.window[1:]
    vbar = (true_q[k] - true_q[k - j]) / (j * 1e-3)
    assert np.all(np.abs(vbar - ref.velocity[1:]) <= ref.bound[1:])


def test_micromouse_log_through_the_installed_command(tmp_path: Path, micromouse_logs) -> None:
    out = tmp_path / "mouse.csv"
    cmd = [
        sys.executable, "-m", "encoder_ctrl", "estimate", str(micromouse_logs[0]),
        "--column", "leftEncoder", "--period", "0.005", "--pulses-per-rev", "1440",
        "--min-pulses", "20", "--max-steps", "40", "-o", str(out),
    ]  # fmt: skip
    run = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr
    assert "samples" in run.stderr
    table = load_output(out)
    assert len(table["velocity"]) == len(read_counts(micromouse_logs[0], "leftEncoder"))
    assert np.all(np.isfinite(table["velocity"]))
    assert table["velocity"].min() < 0  # the left motor's counts run negative


def test_wrap_bits_unwraps_first(tmp_path: Path) -> None:
    truth = np.cumsum(np.full(500, 300, dtype=np.int64)) + 60000
    log = tmp_path / "wrapped.csv"
    np.savetxt(log, np.column_stack([np.arange(500), truth % 65536]), fmt="%d",
               delimiter=",", header="t, raw", comments="")  # fmt: skip
    out = tmp_path / "o.csv"
    argv = ["estimate", str(log), "--column", "raw", "--period", "0.001",
            "--pulses-per-rev", "4096", "--min-pulses", "10", "--max-steps", "5",
            "--wrap-bits", "16", "-o", str(out)]  # fmt: skip
    assert main(argv) == 0
    table = load_output(out)
    np.testing.assert_array_equal(table["count"], unwrap_counts(truth % 65536, 16))
    np.testing.assert_allclose(table["velocity"][1:], 300 * 2 * math.pi / 4096 / 1e-3)


def test_stdout_when_no_output(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["estimate", str(EXAMPLE), "--column", "count", "--period", "0.001",
            "--pulses-per-rev", "1024000", "--min-pulses", "5", "--max-steps", "10"]  # fmt: skip
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert captured.out.splitlines()[0] == "time,count,velocity,window,bound"
    assert len(captured.out.splitlines()) == 8002


@pytest.mark.parametrize(
    "change, words",
    [
        ({"--column": "nope"}, ["column", "nope", "count"]),
        ({"--column": "velocity"}, ["paper_motion.csv, line 2, column 'velocity'", "integer"]),
        ({"--period": "0"}, ["--period", "period"]),
        ({"--pulses-per-rev": "0"}, ["--pulses-per-rev", ">= 1"]),
        ({"--max-steps": "0"}, ["--max-steps", "max_steps"]),
        ({"--rel-accuracy": "3"}, ["rel_accuracy", "(0, 1]", "percentage"]),
        ({"LOG": "/nonexistent/log.csv"}, ["cannot read", "/nonexistent/log.csv"]),
    ],
)
def test_bad_arguments_exit_2_with_message(
    change: dict[str, str], words: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    opts = {"--column": "count", "--period": "0.001", "--pulses-per-rev": "1024000",
            "--rel-accuracy": "0.02", "--max-steps": "200"}  # fmt: skip
    log = change.pop("LOG", str(EXAMPLE))
    opts.update(change)
    argv = ["estimate", log] + [x for kv in opts.items() for x in kv]
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("encoder-ctrl: error:")
    for word in words:
        assert word in err, err


def test_both_accuracy_options_refused(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["estimate", str(EXAMPLE), "--column", "count", "--period", "0.001",
            "--pulses-per-rev", "1024000", "--rel-accuracy", "0.02", "--min-pulses", "4",
            "--max-steps", "200"]  # fmt: skip
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err
