"""Claims 4 and 6 under the drive model, on made-up numbers: the gain scan
judged per drive, the vibration map repeated under a drive, noise on the
differentiator's output; each verdict shown holding and failing. Then the
studies that feed them on short runs, the LuGre identification and the
spectra figure's band."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from encoder_ctrl.reproduce.claims import noise_vibration, vibration_claim
from encoder_ctrl.reproduce.experiment_claims import gains_claim

# (6) under drive models


def _row(kind: str, g: float, band: float, **extra: Any) -> dict[str, Any]:
    return {"estimator.kind": kind, "gain_scale": g, "rms_link_deflection": band,
            "mode_band_vibration": band, "rms_error_rad": 1e-5 / g, "fraction_stuck": 0.3,
            **extra}  # fmt: skip


def _scan(backward: list[float], euler: list[float], diff: list[float]) -> list[dict[str, Any]]:
    """Rows at g = 2, 1, 0.5 with each estimator's mode-band vibration."""
    rows = []
    for kind, values in (("backward", backward), ("euler", euler), ("differentiator", diff)):
        rows += [_row(kind, g, v) for g, v in zip((2.0, 1.0, 0.5), values)]
    return rows


IDEAL = {"drive": "ideal", "delay_steps": 0, "torque_bandwidth_hz": None}
DELAY = {"drive": "delay 1", "delay_steps": 1, "torque_bandwidth_hz": None}
LOOP = {"drive": "delay 1, 300 Hz", "delay_steps": 1, "torque_bandwidth_hz": 300.0}


def test_gains_verdict_names_each_drive_and_can_turn_under_one() -> None:
    """Ideal drive: the differentiator is calm at g = 2 as the backward
    estimator is (Euler only); under the delay it vibrates at g = 2 (holds);
    under the torque loop the backward estimator vibrates at g = 2 and the
    others are calm up to g = 2 (does not hold)."""
    ideal = _scan([1.0, 1.0, 1.0], [2.0, 2.0, 1.0], [1.0, 1.0, 1.0])
    delay = _scan([1.0, 1.0, 1.0], [2.0, 2.0, 1.0], [2.0, 1.0, 1.0])
    loop = _scan([2.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
    drives = [{**IDEAL, "rows": ideal}, {**DELAY, "rows": delay}, {**LOOP, "rows": loop}]
    c = gains_claim(ideal, drives=drives)
    assert c["verdict"] == (
        "with an ideal drive holds for Euler only; delay 1: holds; delay 1, 300 Hz: does not hold"
    )
    assert "judged with an ideal drive and under each drive model" in c["criterion"]
    assert "With delay 1: backward is calm up to g = 2" in c["evidence"]
    assert "differentiator is calm up to g = 1 " in c["evidence"]
    # without the drives, the ideal verdict alone, as before the drive model
    assert gains_claim(ideal)["verdict"] == "holds for Euler only"


def test_gains_under_a_drive_are_judged_against_that_drive() -> None:
    """The calm line follows the drive's own backward run at g = 1: with
    every run ten times larger under the drive the verdict is the ideal
    one; a drive whose backward run at g = 1 failed is not judged."""
    ideal = _scan([1.0, 1.0, 1.0], [2.0, 2.0, 1.0], [2.0, 2.0, 1.0])
    louder = [{**r, "mode_band_vibration": 10 * r["mode_band_vibration"]} for r in ideal]
    broken = [
        {**r, "failed": True, "steps": 12, "error": "diverged"}
        if r["estimator.kind"] == "backward" and r["gain_scale"] == 1.0
        else r
        for r in ideal
    ]
    c = gains_claim(ideal, steps_total=100,
                    drives=[{**DELAY, "rows": louder}, {**LOOP, "rows": broken}])  # fmt: skip
    assert c["verdict"] == "with an ideal drive holds; delay 1: holds; delay 1, 300 Hz: not judged"
    assert (
        "With delay 1, 300 Hz: not judged: the backward estimator at Table 2's gains (the "
        "paper's own setting, the yardstick) failed after 12 of 100 steps: diverged"
    ) in c["evidence"]


def test_gains_rows_not_run_above_a_divergence_are_flagged_and_never_calm() -> None:
    rows = _scan([1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
    rows = [
        {**r, "failed": True, "not_run": True, "steps": 0,
         "error": "not run: the run at g = 1 diverged"}
        if r["estimator.kind"] == "euler" and r["gain_scale"] == 2.0
        else {**r, "failed": True, "steps": 40, "error": "diverged"}
        if r["estimator.kind"] == "euler" and r["gain_scale"] == 1.0
        else r
        for r in rows
    ]  # fmt: skip
    c = gains_claim(rows, steps_total=100, drives=[{**DELAY, "rows": rows}])
    assert c["verdict"] == (
        "with an ideal drive holds for Euler only; delay 1: holds for Euler only"
    )
    assert "euler at g = 2 not run: the run at g = 1 diverged" in c["evidence"]
    assert "euler at g = 1 failed after 40 of 100 steps: diverged" in c["evidence"]
    assert "euler is calm up to g = 0.5" in c["evidence"]


# (4) the map under a drive, and noise on the differentiator's output


_LINK = {"backward": 1.0, "euler": 1.5, "differentiator": 0.5}


def _map(ratios: dict[tuple[str, float], tuple[float, float]]) -> list[dict[str, Any]]:
    points = []
    for (field, value), (e, d) in ratios.items():
        for kind, r in (("euler", e), ("differentiator", d)):
            points.append({"field": field, "value": value, "estimator": kind,
                           "preset": value == 80.0, "mode_band_ratio": r})  # fmt: skip
    return points


F = "plant.flexible.frequency_hz"
Z = "plant.flexible.damping_ratio"


def test_vibration_map_under_a_drive_counts_distinct_points_and_can_fail() -> None:
    points = _map({(F, 40.0): (1.5, 1.3), (F, 80.0): (1.5, 1.4), (F, 160.0): (1.5, 1.1)})
    c = vibration_claim(_LINK, _LINK, drive_map={"drive": "delay 1, 300 Hz", "points": points})
    assert c["verdict"].endswith("; with delay 1, 300 Hz in 2 of 3 distinct points of the map")
    assert (
        "holds at f = 40 Hz, preset; not at f = 160 Hz (euler 1.50x, differentiator 1.10x)"
        in (c["evidence"])
    )
    calm = _map({(F, 40.0): (1.5, 1.0), (F, 80.0): (1.0, 1.4), (F, 160.0): (1.1, 1.1)})
    c = vibration_claim(_LINK, _LINK, drive_map={"drive": "delay 1, 300 Hz", "points": calm})
    assert c["verdict"].endswith("; with delay 1, 300 Hz in 0 of 3 distinct points of the map")


def test_vibration_map_under_a_drive_leaves_out_a_point_whose_run_failed() -> None:
    points = _map({(F, 40.0): (1.5, 1.3), (F, 80.0): (1.5, 1.4)})
    points += [
        {"field": Z, "value": 0.005, "estimator": k, "preset": False,
         "failed": {"backward": "failed after 390 of 8000 steps: diverged"}}
        for k in ("euler", "differentiator")
    ]  # fmt: skip
    c = vibration_claim(_LINK, _LINK, drive_map={"drive": "delay 1, 300 Hz", "points": points})
    assert c["verdict"].endswith(
        "; with delay 1, 300 Hz in 2 of 2 distinct points of the map (1 not judged: a run failed)"
    )
    assert (
        "Not judged, a run failed: zeta = 0.005 (the backward run failed after 390 of 8000 "
        "steps: diverged)."
    ) in c["evidence"]


def _noise(ratios: list[list[float]]) -> list[dict[str, Any]]:
    levels = (0.0, 1e-3, 2e-3, 5e-3)
    return [{"noise": n, "ratios": r, "failed": {}} for n, r in zip(levels, ratios)]


def test_noise_levels_vibrate_only_when_every_seed_does() -> None:
    rows = _noise([[1.0, 1.0], [1.1, 1.3], [1.3, 1.4], [2.0, 2.1]])
    rows.append({"noise": 1e-2, "ratios": [], "failed": {"0": "failed after 9 of 99 steps"}})
    assert noise_vibration(rows) == {
        "vibrates": [2e-3, 5e-3],
        "straddles": [1e-3],
        "calm": [0.0],
        "failed": [1e-2],
    }


def test_noise_on_the_differentiator_moves_the_verdict_and_can_fail() -> None:
    noisy = [
        {"drive": "ideal", "rows": _noise([[1.0], [1.0], [1.3], [2.0]])},
        {"drive": "delay 1, 300 Hz", "rows": _noise([[1.4], [1.0], [1.5], [2.0]])},
    ]
    c = vibration_claim(_LINK, _LINK, noise=noisy)
    assert c["verdict"] == (
        "at the preset holds for Euler only; the differentiator with noise on its output "
        "vibrates at 2, 5 mrad/s with an ideal drive and at 0, 2, 5 mrad/s with delay 1, 300 Hz"
    )
    assert (
        "Noise on the differentiator's output, with an ideal drive (ratio over seeds): 0 mrad/s "
        "1.00-1.00x, 1 mrad/s 1.00-1.00x, 2 mrad/s 1.30-1.30x, 5 mrad/s 2.00-2.00x."
    ) in c["evidence"]
    quiet = [{"drive": "ideal", "rows": _noise([[1.0], [1.0], [1.1], [1.2]])}]
    assert vibration_claim(_LINK, _LINK, noise=quiet)["verdict"].endswith(
        "vibrates at no level tried with an ideal drive"
    )


# the studies that feed them, on short runs


def test_the_drive_studies_take_their_drive_and_report_failures() -> None:
    from encoder_ctrl import SimConfig
    from encoder_ctrl.reproduce import experiments as ex

    base = SimConfig.paper().replace(duration=2.5)
    study = ex.gains_drives(base)
    by = {d["drive"]: d["rows"] for d in study["drives"]}
    assert list(by) == [d[0] for d in ex.DRIVES]
    for rows in by.values():
        for kind in ("backward", "euler", "differentiator"):
            own = [r for r in rows if r["estimator.kind"] == kind]
            assert sorted(r["gain_scale"] for r in own) == sorted(ex.GAIN_SCALES)
            for r in own:  # a failed run is never numbers; above it nothing ran
                assert r["failed"] == (r["error"] is not None)
                assert (r["mode_band_vibration"] is None) == r["failed"]

    # the drive takes effect: the backward run at g = 1 differs from the ideal one
    def at1(rows: list[dict[str, Any]]) -> float:
        ref = [r for r in rows if r["estimator.kind"] == "backward" and r["gain_scale"] == 1.0]
        return float(ref[0]["mode_band_vibration"])

    assert at1(by["delay 1"]) != at1(by["ideal"]) != at1(by["300 Hz torque loop"])
    # the scan goes up until a run diverges, and runs nothing above it
    up = [r for r in by["delay 1, 150 Hz"] if r["estimator.kind"] == "backward"]
    broke = [r["gain_scale"] for r in up if r["failed"] and not r.get("not_run")]
    assert len(broke) <= 1
    if broke:
        assert all(r.get("not_run") for r in up if r["gain_scale"] > broke[0])

    # on these runs the drive turns claim 6: with the ideal drive the
    # differentiator is calm at g = 1 and above, with delay 1 and 300 Hz not
    verdict = gains_claim(by["ideal"], study["steps_total"], study["drives"])["verdict"]
    assert verdict.startswith("with an ideal drive does not hold; ")
    assert "; delay 1, 300 Hz: holds;" in verdict

    noise = ex.differentiator_noise(base)
    assert [d["drive"] for d in noise["drives"]] == ["ideal", ex.REAL_DRIVE[0]]
    ratios = [r["ratios"] for r in noise["drives"][0]["rows"]]
    assert len(set(ratios[0])) == 1  # no noise: the seeds draw the same run
    assert len(set(ratios[-1])) == len(ex.NOISE_SEEDS)  # noise: each seed its own
    # noise turns claim 4 for the differentiator: calm without, vibrating at 5 mrad/s
    ideal = noise_vibration(noise["drives"][0]["rows"])
    assert 0.0 in ideal["calm"] and 5e-3 in ideal["vibrates"]


def test_lugre_plant_identified_with_the_static_model(monkeypatch: pytest.MonkeyPatch) -> None:
    """The static model fitted on the LuGre plant (quick experiments, no
    breakaway ramps): a static fit, the steady state close to Table 1, the
    closed loop judged on the LuGre plant; the row fails when the line is
    drawn below the ratio it gets."""
    from encoder_ctrl import SimConfig
    from encoder_ctrl.reproduce import studies

    base = SimConfig.paper().replace(duration=2.5)
    (row,) = studies.lugre_identification(base, quick=True, stiffnesses=(1e5,))
    assert row["case"] == "LuGre plant, sigma0 = 100000 N m/rad, without the breakaway ramps"
    assert row["lugre"]["bristle_stiffness"] == 1e5 and row["lugre"]["breakaway"] is False
    assert set(row["params"]) == {"inertia", "viscous", "coulomb", "static", "stribeck"}
    assert abs(row["params"]["viscous"]["max_error"]) < 0.02
    assert row["good"] is (row["rms_ratio_max"] <= studies.IDENT_RMS_RATIO)
    monkeypatch.setattr(studies, "IDENT_RMS_RATIO", row["rms_ratio_max"] * 0.99)
    (again,) = studies.lugre_identification(base, quick=True, stiffnesses=(1e5,))
    assert again["good"] is False


def _lugre_row(breakaway: bool, left_out: bool, static_error: float) -> dict[str, Any]:
    params = {k: {"max_error": 0.0} for k in ("inertia", "viscous", "coulomb", "stribeck")}
    params["static"] = {"max_error": static_error}
    return {
        "params": params,
        "warnings": [],
        "rms_ratio_max": 1.0,
        "lugre": {"bristle_stiffness": 1e5, "breakaway": breakaway, "ramps_left_out": left_out},
    }


def test_lugre_summary_says_when_the_ramps_were_left_out() -> None:
    """The summary's account of the runs with breakaway ramps follows the
    fit: ramps left out for presliding creep are said to be left out (not
    blamed for errors the fit never took from them); ramps taken in are
    blamed with the errors they give."""
    from encoder_ctrl.reproduce.report import _lugre_summary

    steady = _lugre_row(False, False, 0.0)
    out = _lugre_summary([_lugre_row(True, True, 0.0), steady])
    assert "leaves their breakaway torques out" in out and "presliding creep" in out
    assert "With the breakaway ramps it gets" not in out
    kept = _lugre_summary([_lugre_row(True, False, -0.2), steady])
    assert "With the breakaway ramps it gets" in kept and "Fs -20.0 to -20.0 %" in kept
    assert "leaves their breakaway torques out" not in kept


def test_spectra_figure_shades_the_mode_band(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from encoder_ctrl import SimConfig, simulate
    from encoder_ctrl.reproduce import figures_claims as fc
    from encoder_ctrl.reproduce.experiments import flexible
    from encoder_ctrl.reproduce.measures import MODE_BAND

    flex = flexible(SimConfig.paper().replace(duration=2.5))
    vib = {k: simulate(flex.update({"estimator.kind": k}))
           for k in ("backward", "euler", "differentiator")}  # fmt: skip
    drawn: list[Any] = []
    monkeypatch.setattr(fc, "save", lambda fig, path: drawn.append(fig) or path)
    fc.fig_spectra(tmp_path, vib, 80.0)
    (fig,) = drawn
    for ax in fig.axes[:2]:
        spans = [p for p in ax.patches if p.get_width() > 0]
        assert len(spans) == 1
        x0 = spans[0].get_x()
        assert (x0, x0 + spans[0].get_width()) == pytest.approx(
            (MODE_BAND[0] * 80.0, MODE_BAND[1] * 80.0)
        )
    assert "mode band, sliding" in fig.axes[0].get_legend().get_texts()[0].get_text()
