"""``encoder-ctrl compare``: every artefact written, and the numbers in it
true to the runs (recomputed here independently where they are cheap)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from encoder_ctrl import Foaw, KalmanFilter, TrackingLoop
from encoder_ctrl.cli import main, read_counts
from encoder_ctrl.comparison import FIGURES, LOG_FIGURES, NAMES, compare
from encoder_ctrl.comparison.motions import RAMP_SPEEDS, paper_motion
from encoder_ctrl.comparison.openloop import TUNING_DELAY_S

BOUNDED = {"backward", "foaw", "fixed", "euler"}


@pytest.fixture(scope="module")
def quick(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("comparison")
    cmd = [sys.executable, "-m", "encoder_ctrl", "compare", "--quick", "--no-progress",
           "--out", str(out)]  # fmt: skip
    run = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr
    assert "At 20 ms of delay" in run.stdout and "wrote" in run.stdout
    return out, json.loads((out / "compare.json").read_text())


def test_every_artefact_is_written(quick: tuple[Path, dict[str, Any]]) -> None:
    out, r = quick
    for name in FIGURES:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    md = (out / "compare.md").read_text()
    assert r["pareto"]["verdict"] in md
    for section in ("Fair tuning", "Stated tunings", "Open loop", "Closed loop", "Frequency"):
        assert f"## {section}" in md
    assert r["estimators"] == list(NAMES)
    for name in NAMES:
        assert f"| {name} |" in md


def _delay(v: np.ndarray, vbar: np.ndarray, skip: int, max_lag: int) -> tuple[int, float, float]:
    """The delay of docs/method.rst, again: the whole-sample lag minimising the RMS
    difference from the lagged truth, that minimum, and the noise."""
    n = len(v)
    best = min(
        range(max_lag + 1),
        key=lambda d: float(np.mean((v[skip:] - vbar[skip - d : n - d]) ** 2)),
    )
    residual = math.sqrt(float(np.mean((v[skip:] - vbar[skip - best : n - best]) ** 2)))
    return best, residual, math.sqrt(float(np.mean(np.diff(v[skip:]) ** 2)))


def test_stated_tunings_are_recomputed(quick: tuple[Path, dict[str, Any]]) -> None:
    """Three stated tunings re-run from scratch; the measures agree, and each
    is its sweep's least noisy within 20 ms."""
    _, r = quick
    motion = paper_motion(quick=True)
    R, T = motion.resolution, motion.period
    make = {
        "kalman": lambda t: KalmanFilter(R, T, t["accel_noise"]),
        "tracking_loop": lambda t: TrackingLoop(R, T, t["bandwidth_hz"]),
        "foaw_best": lambda t: Foaw(R, T, t["max_steps"], t["noise_band"], "best"),
    }
    for name, build in make.items():
        stated = r["tunings"][name]
        v = build(stated["tuning"]).process(motion.counts).velocity
        delay, residual, noise = _delay(v, motion.vbar, motion.skip, motion.max_lag)
        assert delay * T == pytest.approx(stated["delay_s"])
        assert residual == pytest.approx(stated["residual"], rel=1e-9)
        assert noise == pytest.approx(stated["noise"], rel=1e-9)
        points = r["pareto"]["sweeps"][name]["points"]
        within = [p["noise"] for p in points if p["delay_s"] <= TUNING_DELAY_S + 1e-12]
        assert stated["delay_s"] <= TUNING_DELAY_S and stated["noise"] == min(within)


def test_pareto_verdict_follows_from_the_fronts(quick: tuple[Path, dict[str, Any]]) -> None:
    _, r = quick
    for b in r["pareto"]["best_at"]:
        reach = {n: e["at_delay"] for n, e in b["estimators"].items() if e["at_delay"]}
        lowest = min(a["noise"] for a in reach.values())
        tied = [n for n, a in reach.items() if a["noise"] <= 1.05 * lowest]
        assert b["best"] == min(tied, key=lambda n: reach[n]["residual"])
        assert f"At {b['delay_s'] * 1e3:.0f} ms" in r["pareto"]["verdict"]
        # Nothing faithful is quieter than the truth itself.
        assert lowest >= 0.9 * r["pareto"]["truth_noise"]
    for name, s in r["pareto"]["sweeps"].items():
        front = [s["points"][i] for i in s["front"]]
        assert all(a["noise"] > b["noise"] for a, b in zip(front, front[1:])), name


def test_open_loop_rows_hold_the_bound_and_the_ramps(quick: tuple[Path, dict[str, Any]]) -> None:
    _, r = quick
    rows = r["open_loop"]
    motions = {row["motion"] for row in rows}
    assert motions == {"paper", "sine"} | {f"ramp_{s:.3g}" for s in RAMP_SPEEDS}
    for row in rows:
        assert row["finite"], row
        if row["estimator"] in BOUNDED:
            b = row["bound_check"]
            assert b["violations"] == 0 and b["samples"] > 1000, row
            assert 0 < b["max_error_over_bound"] <= 0.5 + 1e-9, row  # tight bound R/(jT)
        else:
            assert "bound_check" not in row
    # At 30 counts per sample every estimator is within 2 % of the speed.
    for row in rows:
        if row["motion"] == f"ramp_{RAMP_SPEEDS[-1]:.3g}" and row["estimator"] != "euler":
            assert row["rms_error"] < 0.02 * RAMP_SPEEDS[-1] * row["v_R"], row


def test_closed_loop_and_frequency_response(quick: tuple[Path, dict[str, Any]]) -> None:
    _, r = quick
    closed = {c["estimator"]: c for c in r["closed_loop"]}
    assert set(closed) == {"backward (paper preset)", *NAMES}
    for c in closed.values():
        assert all(math.isfinite(v) for v in c.values() if isinstance(v, float)), c
        assert c["link_vibration"] > 0 and c["max_error_counts"] >= c["rms_error_counts"]
    paper = closed["backward (paper preset)"]
    assert 2 < paper["rms_error_counts"] < 30  # the reproduction's ~10 counts
    fr = r["frequency_response"]["estimators"]
    for name in ("kalman", "tracking_loop", "differentiator", "euler", "fixed"):
        assert fr[name]["max_error_vs_analytic"] < 1e-6, name
    for name in ("backward", "foaw", "foaw_best"):
        assert "analytic" not in fr[name]


def test_real_log_against_the_smoothed_reference(tmp_path: Path, micromouse_logs) -> None:
    pytest.importorskip("scipy")
    r = compare(
        tmp_path, logs=[micromouse_logs[0]], column="leftEncoder", period=0.005,
        pulses_per_rev=1440, estimators="backward,kalman,foaw", quick=True, progress=False,
        stream=None,
    )  # fmt: skip
    for name in LOG_FIGURES:
        assert (tmp_path / name).is_file()
    log = r["logs"][0]
    assert log["samples"] == len(read_counts(micromouse_logs[0], "leftEncoder"))
    assert set(log["chosen"]) == {"backward", "kalman", "foaw"}
    for c in log["chosen"].values():
        assert c["delay_samples"] <= 2 and c["finite"]
        assert 0 < c["rms_error"] < 1.0  # rad/s; the log peaks near 10 rad/s
    assert "no truth" in (tmp_path / "compare.md").read_text()


@pytest.mark.parametrize(
    "argv, words",
    [
        (["compare", "--log", "x.csv"], ["--log needs", "--column", "--period"]),
        (["compare", "--estimators", "backward,nope"], ["estimators", "nope"]),
        (["compare", "--motion", "paper", "--log", "x.csv"], ["not allowed with"]),
        (["compare", "--motion", "circle"], ["invalid choice", "circle"]),
    ],
)
def test_bad_arguments_exit_2(
    argv: list[str], words: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main([*argv, "--no-progress", "--quick"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    for word in words:
        assert word in err, err


def test_the_function_is_the_package_attribute() -> None:
    import encoder_ctrl

    assert encoder_ctrl.compare is compare and "compare" in encoder_ctrl.__all__
    import encoder_ctrl.comparison.logs  # the package's modules stay importable

    assert encoder_ctrl.compare is compare
