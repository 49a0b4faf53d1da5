"""``encoder-ctrl reproduce --quick``: every artefact written, every verdict
computed from the runs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from encoder_ctrl.preset import PAPER
from encoder_ctrl.reproduce import FIGURES, RUN_FIELDS, measure_delay, reproduce, roughness


@pytest.fixture(scope="module")
def quick(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("reproduction")
    cmd = [sys.executable, "-m", "encoder_ctrl", "reproduce", "--quick", "--no-progress",
           "--out", str(out)]  # fmt: skip
    run = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr
    assert "claim (1):" in run.stdout and "wrote" in run.stdout
    return out, json.loads((out / "metrics.json").read_text())


def test_every_artefact_is_written(quick: tuple[Path, dict[str, Any]]) -> None:
    out, _ = quick
    for name in (*FIGURES, "report.md", "metrics.json"):
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, name
    for name in FIGURES:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    report = (out / "report.md").read_text()
    for c in range(1, 14):
        assert f"### ({c})" in report
    assert len(FIGURES) >= 14
    for name in FIGURES:
        assert name in report
    for section in ("## Claim 4 under drive models", "## (a) Gains under drive models",
                    "**A plant whose friction is not eq. 13.**"):  # fmt: skip
        assert section in report
    assert "LuGre plant, sigma0 = 100000 N m/rad" in report


def test_metrics_hold_every_field(quick: tuple[Path, dict[str, Any]]) -> None:
    _, m = quick
    assert m["quick"] is True
    expected_runs = {"paper_backward", "pd_baseline", "vibration_backward", "vibration_euler",
                     "vibration_differentiator", "vibration_foaw", "vibration_kalman"}  # fmt: skip
    assert expected_runs <= set(m["runs"])
    for name, run in m["runs"].items():
        for field in RUN_FIELDS:
            assert field in run and np.isfinite(run[field]), (name, field)
    assert m["runs"]["paper_backward"]["link_vibration"] == 0.0  # rigid plant
    assert m["runs"]["vibration_backward"]["link_vibration"] > 0.0
    # The paper's named alternatives in the slow-motion study, measured as the others.
    assert {"backward", "differentiator", "euler", "foaw", "kalman"} == set(m["estimation"])
    for name, s in m["estimation"].items():
        assert all(np.isfinite(v) for v in s.values()), name
    assert 0 < m["estimation"]["kalman"]["delay_s"] < m["estimation"]["backward"]["delay_s"]
    assert [r["rel_accuracy"] for r in m["relative_accuracy"]] == [0.10, 0.05, 0.02, 0.01]
    assert [r["min_pulses"] for r in m["relative_accuracy"]] == [20, 40, 100, 200]
    assert len(m["delay_vs_speed"]) >= 3
    assert {c["id"] for c in m["claims"]} == set(range(1, 14))
    # The batch experiments: the integrator study, the vibration map, (a)-(d).
    integrators = {r["integrator"] for r in m["integrator"]["rows"]}
    assert integrators == {"taylor", "rk4 1", "rk4 5", "rk4 10", "rk4 20"}
    assert m["integrator"]["check"]["verdict"] in ("holds", "does not hold")
    fields = {p["field"] for p in m["sensitivity"]["points"]}
    assert {"plant.flexible.frequency_hz", "plant.flexible.damping_ratio",
            "plant.flexible.link_fraction", "estimator.max_steps",
            "estimator.cutoff_hz"} == fields  # fmt: skip
    assert set(m["vibration_measures"]["euler"]) >= {"whole_run", "sliding_only", "peak"}
    assert {r["gain_scale"] for r in m["reduced_gains"]["rows"]} >= {1.0, 0.5}
    assert {r["estimator.kind"] for r in m["high_speed"]["rows"]} >= {"foaw", "kalman"}
    assert {r["friction_scale"] for r in m["mismatch"]["rows"]} == {0.7, 1.0, 1.3}
    assert set(m["uneven_encoder"]) == {"0.2", "0.45"}
    for s in m["estimation"].values():
        assert s["noise_without_reversal_jumps"] <= s["noise"]
    for c in m["claims"]:
        assert c["claim"] and c["evidence"] and c["verdict"] and c["criterion"]
        assert c["source"].startswith(("paper", "project-derived")), c["id"]
    # The failed runs are marked, never only numbers.
    for study in ("reduced_gains", "high_speed", "mismatch"):
        for r in m[study]["rows"]:
            assert r["failed"] == (r["error"] is not None), (study, r)


def test_verdicts_follow_from_the_numbers(quick: tuple[Path, dict[str, Any]]) -> None:
    """Recompute each verdict from the measured numbers in metrics.json."""
    _, m = quick
    verdict = {c["id"]: c["verdict"] for c in m["claims"]}
    tight = all(
        0.5 < u["ideal_bound"]["max_error_over_bound"] <= (1 + 2 * u["edge_tolerance"]) / 2
        for u in m["uneven_encoder"].values()
    )
    assert (verdict[1] == "holds") == (m["bound_check"]["violations"] == 0 and tight)
    assert m["bound_check"]["samples"] > 1000
    delays = [r["measured_delay_s"] for r in m["delay_vs_speed"]]
    assert (verdict[2] == "holds") == all(a > b for a, b in zip(delays, delays[1:]))
    rel = m["relative_accuracy"]
    smoother = all(a["noise"] > b["noise"] for a, b in zip(rel, rel[1:]))
    later = all(a["delay_s"] < b["delay_s"] for a, b in zip(rel, rel[1:]))
    quiet = [r["noise_without_reversal_jumps"] for r in rel]
    smoother_quiet = all(a > b for a, b in zip(quiet, quiet[1:]))
    assert (verdict[3] == "holds") == (smoother and later and smoother_quiet)
    runs = m["runs"]
    base = runs["vibration_backward"]["link_vibration"]
    ratio = {
        k: runs[f"vibration_{k}"]["link_vibration"] / base for k in ("euler", "differentiator")
    }
    assert f"{ratio['euler']:.2f}x" in next(c["evidence"] for c in m["claims"] if c["id"] == 4)
    points: dict[tuple[str, float], bool] = {}
    for p in m["sensitivity"]["points"]:
        key = ("preset", 0.0) if p["preset"] else (p["field"], p["value"])
        points[key] = points.get(key, True) and p["mode_band_ratio"] > 1.2
    assert len(points) == 12  # 16 values of 5 fields through one preset point
    held = sum(points.values())
    band = {k: m["vibration_measures"][k]["mode_band_sliding"] for k in ("euler", "differentiator")}
    e, d = band["euler"] > 1.2, band["differentiator"] > 1.2
    at_preset = {(True, True): "holds", (True, False): "holds for Euler only",
                 (False, True): "holds for the differentiator only",
                 (False, False): "does not hold"}[(e, d)]  # fmt: skip
    assert verdict[4].startswith(f"at the preset {at_preset}")
    if held == len(points):
        assert "; across the map" in verdict[4]
    elif held == 0:
        assert "; nowhere else in the map" in verdict[4]
    else:
        assert f"; in {held} of {len(points)} distinct points of the map" in verdict[4]
    drives = {d["drive"]: d for d in m["vibration_drives"]["rows"]}
    assert set(drives) == {"ideal", "delay 1", "300 Hz torque loop", "delay 1, 300 Hz",
                           "delay 1, 150 Hz"}  # fmt: skip
    ideal = drives["ideal"]["ratios"]
    assert ideal["euler"] == pytest.approx(band["euler"], rel=1e-12)
    assert "; with a drive (delay 1, 300 Hz) " in verdict[4]
    p, pd = runs["paper_backward"], runs["pd_baseline"]
    precise = (p["rms_error_rad"] < 0.02 * 2 * PAPER["reference_amplitude"]
               and p["rms_error_rad"] < pd["rms_error_rad"] / 3
               and p["rms_error_rad"] < runs["nominal_law"]["rms_error_rad"])  # fmt: skip
    assert verdict[5].startswith("holds") == precise
    if precise:
        worse = p["max_error_rad"] > pd["max_error_rad"]
        assert (verdict[5] == "holds for the RMS error only") == worse
    dm = m["sensitivity_drive"]
    judged: dict[tuple[str, float], bool] = {}
    skipped = set()
    for p in dm["points"]:
        key = ("preset", 0.0) if p["preset"] else (p["field"], p["value"])
        if p.get("failed"):
            skipped.add(key)
            continue
        judged[key] = judged.get(key, True) and p["mode_band_ratio"] > 1.2
    for key in skipped:
        judged.pop(key, None)
    assert len(judged) + len(skipped) == 12
    assert (
        f"; with {dm['drive']} in {sum(judged.values())} of {len(judged)} distinct points"
        in verdict[4]
    )
    names = {(True, True): "holds", (True, False): "holds for Euler only",
             (False, True): "holds for the differentiator only",
             (False, False): "does not hold"}  # fmt: skip
    for d in m["gains_drives"]["drives"]:
        rows = d["rows"]
        ref = next(r for r in rows if r["estimator.kind"] == "backward" and r["gain_scale"] == 1)
        if ref["failed"]:
            expect = "not judged"
        else:
            top: dict[str, float] = {}
            limit = 1.2 * ref["mode_band_vibration"]
            for r in rows:
                calm = (not r["failed"] and r["fraction_stuck"] < 0.99
                        and r["mode_band_vibration"] <= limit)  # fmt: skip
                if calm:
                    top[r["estimator.kind"]] = max(top.get(r["estimator.kind"], 0), r["gain_scale"])
            mine = top.get("backward", 0.0)
            expect = names[(mine > top.get("euler", 0.0), mine > top.get("differentiator", 0.0))]
        label = "with an ideal drive" if d["drive"] == "ideal" else f"{d['drive']}:"
        assert f"{label} {expect}" in verdict[6], (d["drive"], expect, verdict[6])
    ol = m["high_speed"]["open_loop"]
    # claim 7 is judged at high speed (|v| >= half the peak)
    r7 = ol["backward"]["rms_error_fast"] / ol["differentiator"]["rms_error_fast"]
    assert (verdict[7] == "holds") == (1 / 1.5 <= r7 <= 1.5)


def test_delay_measurement_recovers_a_known_lag() -> None:
    """measure_delay finds a 37.3 ms lag of a sinusoid to a fraction of T."""
    T = 1e-3
    t = np.arange(6000) * T
    truth = np.sin(2 * np.pi * 0.7 * t)
    lagged = np.sin(2 * np.pi * 0.7 * (t - 0.0373))
    delay, residual = measure_delay(t, lagged, truth, 0.2, T)
    assert delay == pytest.approx(0.0373, abs=T / 10)
    assert residual < 1e-3
    assert roughness(np.array([0.0, 1.0, 0.0, 1.0])) == pytest.approx(1.0)


def test_reproduce_in_process_writes_into_new_directory(tmp_path: Path) -> None:
    """The Python entry point; also creates missing directories."""
    import io

    buf = io.StringIO()
    metrics = reproduce(tmp_path / "a" / "b", quick=True, progress=False, stream=buf)
    assert (tmp_path / "a" / "b" / "report.md").is_file()
    assert "claim (5)" in buf.getvalue()
    assert metrics["elapsed_s"] > 0


def test_figures_need_a_unit_on_every_axis_label(tmp_path: Path) -> None:
    """The one save helper refuses a figure with a unitless axis label."""
    from encoder_ctrl._plotting import save
    from encoder_ctrl._plotting import subplots as _subplots

    fig, ax = _subplots()
    ax.set(xlabel="time [s]", ylabel="velocity")
    with pytest.raises(ValueError, match="unit"):
        save(fig, tmp_path / "bad.png")
    assert not (tmp_path / "bad.png").exists()
    fig, ax = _subplots()
    ax.set(xlabel="time [s]", ylabel="velocity [rad/s]")
    assert save(fig, tmp_path / "good.png").is_file()
