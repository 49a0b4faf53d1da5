"""Each claim's verdict function on made-up numbers: when it holds, when it
does not, and that combined conditions need both parts."""

from __future__ import annotations

import pytest

from encoder_ctrl.preset import PAPER
from encoder_ctrl.reproduce.claims import (
    Claim,
    all_claims,
    bound_claim,
    delay_claim,
    relative_accuracy_claim,
    sharp_ratio,
    tracking_claim,
    vibration_claim,
    vibration_map,
)
from encoder_ctrl.reproduce.experiment_claims import (
    gains_claim,
    high_speed_claim,
    mismatch_claim,
)

SPAN = 2 * PAPER["reference_amplitude"]  # the motion's range [rad]


# (1) the bound


def test_bound_holds_without_violations() -> None:
    c = bound_claim(samples=3000.0, violations=0.0, max_error_over_bound=0.75)
    assert c["id"] == 1 and c["verdict"] == "holds"
    assert "3000 samples" in c["evidence"] and "0.750 of the bound" in c["evidence"]


def test_bound_fails_with_one_violation() -> None:
    c = bound_claim(samples=3000.0, violations=1.0, max_error_over_bound=1.01)
    assert c["verdict"] == "does not hold"
    assert "1 violations" in c["evidence"]


def _uneven(worst: float, tolerance: float = 0.2) -> dict[str, object]:
    return {
        f"{tolerance:g}": {
            "edge_tolerance": tolerance,
            "ideal_bound": {"samples": 100.0, "violations": 0.0, "max_error_over_bound": worst},
            "widened_bound": {"samples": 100.0, "violations": 0.0, "max_error_over_bound": 0.5},
        }
    }


@pytest.mark.parametrize(
    ("worst", "verdict"),
    [
        (0.65, "holds"),  # in (0.5, 0.7]: the edges took effect, within the sharp bound
        (0.70, "holds"),  # at the sharp bound
        (0.45, "does not hold"),  # the displaced edges had no visible effect
        (0.75, "does not hold"),  # beyond (1 + 2 tol)/2: the encoder is off
    ],
)
def test_bound_with_uneven_edges_is_a_tightness_check(worst: float, verdict: str) -> None:
    c = bound_claim(3000.0, 0.0, 0.49, _uneven(worst))  # type: ignore[arg-type]
    assert c["verdict"] == verdict
    assert "by construction" in c["evidence"] and "against the sharp 0.700" in c["evidence"]
    assert c["criterion"].startswith("no sample outside 2R/(jT)")


def test_bound_needs_the_ideal_runs_too() -> None:
    c = bound_claim(3000.0, 1.0, 1.01, _uneven(0.65))  # type: ignore[arg-type]
    assert c["verdict"] == "does not hold"


def test_sharp_ratio_is_half_the_widened_resolution() -> None:
    assert sharp_ratio(0.0) == 0.5 and sharp_ratio(0.45) == pytest.approx(0.95)


# (2) delay versus speed


def _speed_rows(delays: list[float]) -> list[dict[str, float]]:
    return [
        {"speed_in_vR": 2.0**i, "measured_delay_s": d, "predicted_delay_s": d}
        for i, d in enumerate(delays)
    ]


def test_delay_holds_when_it_falls_with_speed() -> None:
    c = delay_claim(_speed_rows([0.4, 0.2, 0.1]))
    assert c["id"] == 2 and c["verdict"] == "holds"
    assert "400.0 ms at 1 v_R" in c["evidence"] and "Within 0 %" in c["evidence"]


@pytest.mark.parametrize("delays", [[0.4, 0.1, 0.2], [0.1, 0.2, 0.4], [0.2, 0.2, 0.1]])
def test_delay_fails_unless_strictly_falling(delays: list[float]) -> None:
    assert delay_claim(_speed_rows(delays))["verdict"] == "does not hold"


def test_delay_evidence_reports_the_worst_departure_from_jt2() -> None:
    rows = _speed_rows([0.4, 0.2])
    rows[1]["predicted_delay_s"] = 0.1  # measured twice the prediction
    assert "Within 100 % of jT/2" in delay_claim(rows)["evidence"]


# (3) relative accuracy: two conditions


def _rel_rows(noise: list[float], delay: list[float]) -> list[dict[str, float]]:
    return [
        {"rel_accuracy": r, "noise": n, "delay_s": d, "residual": 1e-4}
        for r, n, d in zip((0.10, 0.05, 0.02), noise, delay)
    ]


@pytest.mark.parametrize(
    ("quiet", "verdict"),
    [([3.0, 2.0, 1.0], "holds"), ([1.0, 2.0, 3.0], "partly holds")],
)
def test_relative_accuracy_noise_must_fall_with_and_without_the_jumps(
    quiet: list[float], verdict: str
) -> None:
    rows = _rel_rows([3.0, 2.0, 1.0], [0.1, 0.2, 0.3])
    for r, q in zip(rows, quiet):
        r["noise_without_reversal_jumps"] = q * 1e-6
    c = relative_accuracy_claim(rows)
    assert c["verdict"] == verdict
    assert "Without the largest step per reversal" in c["evidence"]
    assert f"{quiet[0]:.2f}" in c["evidence"] and "of the noise's mean square" in c["evidence"]


@pytest.mark.parametrize(
    ("noise", "delay", "verdict"),
    [
        ([3.0, 2.0, 1.0], [0.1, 0.2, 0.3], "holds"),
        ([3.0, 2.0, 1.0], [0.1, 0.3, 0.2], "partly holds"),  # smoother, not always later
        ([1.0, 2.0, 3.0], [0.1, 0.2, 0.3], "partly holds"),  # later, not smoother
        ([1.0, 2.0, 3.0], [0.3, 0.2, 0.1], "does not hold"),
    ],
)
def test_relative_accuracy_needs_both_trends(
    noise: list[float], delay: list[float], verdict: str
) -> None:
    c = relative_accuracy_claim(_rel_rows(noise, delay))
    assert c["id"] == 3 and c["verdict"] == verdict


# (4) vibration: each alternative estimator judged on its own


def _vibration(euler: float, differentiator: float) -> Claim:
    link = {"backward": 2.0, "euler": 2.0 * euler, "differentiator": 2.0 * differentiator}
    chatter = {"backward": 0.5, "euler": 1.0, "differentiator": 0.75}
    return vibration_claim(link, chatter)


@pytest.mark.parametrize(
    ("euler", "differentiator", "verdict"),
    [
        (1.5, 1.3, "at the preset holds"),
        (1.5, 0.5, "at the preset holds for Euler only"),
        (1.0, 1.3, "at the preset holds for the differentiator only"),
        (1.2, 1.2, "at the preset does not hold"),  # at the threshold is not above it
        (0.5, 0.9, "at the preset does not hold"),
    ],
)
def test_vibration_verdict(euler: float, differentiator: float, verdict: str) -> None:
    c = _vibration(euler, differentiator)
    assert c["id"] == 4 and c["verdict"] == verdict


def test_vibration_evidence_gives_the_ratios() -> None:
    c = _vibration(1.5, 0.5)
    assert "1.50x the backward estimator's with Euler" in c["evidence"]
    assert "0.50x with the differentiator" in c["evidence"]
    assert "torque chatter 2.0x and 1.5x" in c["evidence"]


def _points(euler: list[float], diff: list[float]) -> list[dict[str, object]]:
    out: list[dict[str, object]] = []
    for value, e, d in zip((40.0, 80.0, 160.0), euler, diff):
        for kind, r in (("euler", e), ("differentiator", d)):
            out.append({"field": "plant.flexible.frequency_hz", "value": value,
                        "estimator": kind, "deflection_ratio": r})  # fmt: skip
    return out


@pytest.mark.parametrize(
    ("euler", "diff", "verdict"),
    [
        ([1.5, 1.5, 1.5], [1.3, 1.3, 1.3], "at the preset holds; across the map"),
        ([1.5, 1.5, 1.5], [0.5, 0.5, 1.3], "at the preset holds; in 1 of 3 distinct points"),
        ([1.5, 1.5, 1.5], [0.5, 0.5, 0.5], "at the preset holds; nowhere else"),  # Euler only
        ([0.9, 0.9, 0.9], [1.3, 1.3, 1.3], "at the preset holds; nowhere else"),  # diff. only
    ],
)
def test_vibration_map_needs_both_estimators_at_a_point(
    euler: list[float], diff: list[float], verdict: str
) -> None:
    link = {"backward": 1.0, "euler": 1.5, "differentiator": 1.3}
    c = vibration_claim(link, link, points=_points(euler, diff))
    assert c["verdict"].startswith(verdict)


def test_vibration_map_says_where() -> None:
    m = vibration_map(_points([1.5, 1.5, 1.5], [0.5, 0.5, 1.3]))
    assert m["holds"] == ["f = 160 Hz"]
    assert m["fails"][0] == "f = 40 Hz (euler 1.50x, differentiator 0.50x)"
    c = vibration_claim(
        {"backward": 1.0, "euler": 1.5, "differentiator": 1.3},
        {"backward": 1.0, "euler": 1.5, "differentiator": 1.3},
        measures={"euler": {"whole_run": 1.41, "sliding_only": 3.97, "peak": 2.0}},
        points=_points([1.5, 1.5, 1.5], [0.5, 0.5, 1.3]),
    )
    assert "sliding_only 3.97x" in c["evidence"] and "not at f = 40 Hz" in c["evidence"]
    chatty = [{**p, "chatter_ratio": 2.0} for p in _points([1.5] * 3, [0.5, 0.5, 1.3])]
    c = vibration_claim({"backward": 1.0, "euler": 1.5, "differentiator": 1.3},
                        {"backward": 1.0, "euler": 1.5, "differentiator": 1.3},
                        points=chatty)  # fmt: skip
    assert "By torque chatter it would hold at 3 of 3 points" in c["evidence"]
    # chatter does not decide
    assert c["verdict"] == "at the preset holds; in 1 of 3 distinct points of the map"


def test_vibration_map_counts_the_preset_once() -> None:
    """Each field's row passes through the preset: it is one point, not five."""
    pts = []
    for field, values in (("plant.flexible.frequency_hz", (40.0, 80.0)),
                          ("estimator.max_steps", (50.0, 200.0))):  # fmt: skip
        for v in values:
            for kind in ("euler", "differentiator"):
                pts.append({"field": field, "value": v, "estimator": kind,
                            "deflection_ratio": 2.0 if v in (40.0, 50.0) else 0.5,
                            "preset": v in (80.0, 200.0)})  # fmt: skip
    m = vibration_map(pts)
    assert m["holds"] == ["f = 40 Hz", "m = 50"]
    assert [f.split(" (")[0] for f in m["fails"]] == ["preset"]


def test_vibration_phase_spread_straddling_the_line_is_said() -> None:
    link = {"backward": 1.0, "euler": 1.3, "differentiator": 0.5}
    spread = {"euler": {"min": 0.9, "max": 1.5}, "differentiator": {"min": 0.4, "max": 0.6}}
    c = vibration_claim(link, link, spread=spread)
    assert (
        c["verdict"] == "at the preset holds for Euler only (euler straddling the line over phases)"
    )
    assert "euler's ratio spans 0.90-1.50x" in c["evidence"]
    calm = {**spread, "euler": {"min": 1.25, "max": 1.5}}
    assert "straddling" not in vibration_claim(link, link, spread=calm)["verdict"]


def test_vibration_mechanism_reports_the_zero_estimates() -> None:
    link = {"backward": 1.0, "euler": 1.3, "differentiator": 0.5}
    sw = {"euler": {"share_estimate_zero": 0.81, "torque_jumps": 365.0}}
    c = vibration_claim(link, link, switching=sw)
    assert "exactly 0 in 81 % of samples, 365 torque steps" in c["evidence"]
    assert "sgn(0) = 0" in c["evidence"]


# (5) precise tracking: small error, well under PD, and friction >> inertia


def _run(rms_rad: float) -> dict[str, float]:
    return {"rms_error_rad": rms_rad, "rms_error_counts": rms_rad / 6e-6, "max_error_counts": 50.0}


def test_tracking_holds_when_small_and_well_under_pd() -> None:
    c = tracking_claim(_run(0.01 * SPAN), _run(0.05 * SPAN))
    assert c["id"] == 5 and c["verdict"] == "holds"
    assert "1406x the peak inertial" in c["evidence"]


def test_tracking_holds_for_rms_only_when_its_max_error_is_worse_than_pd() -> None:
    paper = {**_run(0.01 * SPAN), "max_error_rad": 318e-6}
    pd = {**_run(0.05 * SPAN), "max_error_rad": 293e-6}
    c = tracking_claim(paper, pd)
    assert c["verdict"] == "holds for the RMS error only"
    assert "318 urad against PD's 293 urad (worse)" in c["evidence"]
    assert "project-derived" in c["source"] and "not measured" in c["evidence"]
    paper["max_error_rad"] = 200e-6
    assert tracking_claim(paper, pd)["verdict"] == "holds"
    # a max error better than PD's does not rescue an imprecise RMS error
    assert tracking_claim({**paper, "rms_error_rad": 0.03 * SPAN}, pd)["verdict"] == (
        "does not hold"
    )


def test_tracking_must_also_beat_the_nominal_law() -> None:
    paper, pd = _run(0.01 * SPAN), _run(0.05 * SPAN)
    assert tracking_claim(paper, pd, nominal=_run(0.011 * SPAN))["verdict"] == "holds"
    c = tracking_claim(paper, pd, nominal=_run(0.009 * SPAN))
    assert c["verdict"] == "does not hold"
    assert "1.11x of it" in c["evidence"]


def test_tracking_fails_when_small_but_not_under_a_third_of_pd() -> None:
    # below 2 % of the range, yet only half the PD baseline's error
    assert tracking_claim(_run(0.01 * SPAN), _run(0.02 * SPAN))["verdict"] == "does not hold"


def test_tracking_fails_when_under_pd_but_not_small() -> None:
    # a tenth of the PD baseline's error, yet 3 % of the range
    assert tracking_claim(_run(0.03 * SPAN), _run(0.3 * SPAN))["verdict"] == "does not hold"


def test_tracking_fails_when_friction_is_not_over_a_thousand_times_inertia() -> None:
    preset = {**PAPER, "inertia": 2 * PAPER["inertia"]}  # ratio 703
    c = tracking_claim(_run(0.01 * SPAN), _run(0.05 * SPAN), preset)
    assert c["verdict"] == "does not hold"
    assert "703x" in c["evidence"]


# all five


def test_all_claims_in_order_from_the_metrics() -> None:
    runs = {
        "paper_backward": _run(0.01 * SPAN),
        "pd_baseline": _run(0.05 * SPAN),
        **{
            f"vibration_{k}": {"link_vibration": v, "torque_chatter": 1.0}
            for k, v in (("backward", 1.0), ("euler", 2.0), ("differentiator", 1.0))
        },
    }
    claims = all_claims(
        runs,
        _rel_rows([3.0, 2.0, 1.0], [0.1, 0.2, 0.3]),
        _speed_rows([0.4, 0.2, 0.1]),
        {"samples": 10.0, "violations": 2.0, "max_error_over_bound": 1.5},
    )
    assert [c["id"] for c in claims] == [1, 2, 3, 4, 5]
    assert [c["verdict"] for c in claims] == [
        "does not hold",
        "holds",
        "holds",
        "at the preset holds for Euler only",
        "holds",
    ]
    assert all(c["source"] and c["criterion"] for c in claims)


# (6) reduced gains, (7) high speed, (8) friction mismatch


def _gain_rows(euler: list[float], diff: list[float]) -> list[dict[str, object]]:
    rows: list[dict[str, object]] = []
    for g, i in ((1.0, 0), (0.5, 1), (0.25, 2)):
        rows.append({"estimator.kind": "backward", "gain_scale": g,
                     "rms_link_deflection": 1.0, "rms_error_rad": 1e-5 / g})  # fmt: skip
        rows.append({"estimator.kind": "euler", "gain_scale": g,
                     "rms_link_deflection": euler[i], "rms_error_rad": 2e-5 / g})  # fmt: skip
        rows.append({"estimator.kind": "differentiator", "gain_scale": g,
                     "rms_link_deflection": diff[i], "rms_error_rad": 3e-5 / g})  # fmt: skip
    return rows


@pytest.mark.parametrize(
    ("euler", "diff", "verdict"),
    [
        ([2.0, 1.0, 0.5], [2.0, 2.0, 1.0], "holds"),
        ([2.0, 1.0, 0.5], [0.5, 0.5, 0.5], "holds for Euler only"),
        ([1.0, 1.0, 0.5], [2.0, 1.0, 0.5], "holds for the differentiator only"),
        ([1.0, 1.0, 1.0], [0.5, 0.5, 0.5], "does not hold"),
        ([3.0, 3.0, 3.0], [3.0, 3.0, 3.0], "holds"),  # never stops: needs lower gains still
    ],
)
def test_gains_verdict(euler: list[float], diff: list[float], verdict: str) -> None:
    c = gains_claim(_gain_rows(euler, diff))
    assert c["id"] == 6 and c["verdict"] == verdict


def test_gains_evidence_gives_the_cost() -> None:
    c = gains_claim(_gain_rows([2.0, 1.0, 0.5], [2.0, 2.0, 1.0]))
    assert "euler is calm up to g = 0.5 (RMS error 40.0 urad, 4.0x" in c["evidence"]


def _row(kind: str, g: float, deflection: float, **extra: object) -> dict[str, object]:
    return {"estimator.kind": kind, "gain_scale": g, "rms_link_deflection": deflection,
            "rms_error_rad": 1e-5 / g, "fraction_stuck": 0.3, **extra}  # fmt: skip


def test_gains_scanned_up_can_turn_the_verdict() -> None:
    """The backward estimator calm up to g = 2, the differentiator up to g = 4:
    the differentiator allowed the higher gains."""
    rows = [_row("backward", g, d) for g, d in ((4.0, 2.0), (2.0, 1.1), (1.0, 1.0))]
    rows += [_row("euler", g, d) for g, d in ((4.0, 3.0), (2.0, 3.0), (1.0, 1.1))]
    rows += [_row("differentiator", g, 0.5) for g in (4.0, 2.0, 1.0)]
    assert gains_claim(rows)["verdict"] == "holds for Euler only"


def test_gains_failed_or_stuck_runs_are_never_calm() -> None:
    rows = [_row("backward", g, 1.0) for g in (2.0, 1.0)]
    rows += [_row("euler", 2.0, 0.1, failed=True, steps=10, error="diverged"),
             _row("euler", 1.0, 0.0, fraction_stuck=1.0)]  # fmt: skip
    rows += [_row("differentiator", g, 0.5) for g in (2.0, 1.0)]
    c = gains_claim(rows, steps_total=100)
    assert c["verdict"] == "holds for Euler only"
    assert "euler is calm at no scale tried" in c["evidence"]
    assert "euler at g = 2 failed after 10 of 100 steps: diverged" in c["evidence"]
    assert "euler at g = 1 is stuck 100 % of the time" in c["evidence"]


@pytest.mark.parametrize(
    ("diff", "verdict"),
    [
        (1.4e-5, "holds"),
        (0.7e-5, "holds"),
        (0.2e-5, "does not hold"),  # the differentiator far better: not comparable either
        (1.6e-5, "does not hold"),
        (float("nan"), "does not hold"),
    ],  # fmt: skip
)
def test_high_speed_closed_loop_is_two_sided(diff: float, verdict: str) -> None:
    rows = [{"estimator.kind": "backward", "rms_error_rad": 1e-5},
            {"estimator.kind": "differentiator", "rms_error_rad": diff},
            {"estimator.kind": "kalman", "rms_error_rad": 3e6}]  # fmt: skip
    c = high_speed_claim(rows, 0.3)
    assert c["id"] == 7 and c["verdict"] == verdict
    assert "kalman diverged" in c["evidence"]


@pytest.mark.parametrize(
    ("backward", "verdict"),
    [
        (1.0, "holds"),
        (1.45, "holds"),
        (0.7, "holds"),
        (1.6, "does not hold"),
        (0.6, "does not hold"),
        (3.8, "does not hold"),
    ],  # fmt: skip
)
def test_high_speed_open_loop_decides_two_sided(backward: float, verdict: str) -> None:
    rows = [{"estimator.kind": "backward", "rms_error_rad": 1e-5},
            {"estimator.kind": "differentiator", "rms_error_rad": 1e-5},
            {"estimator.kind": "kalman", "rms_error_rad": 1.0, "failed": True, "steps": 412,
             "error": "Plant.step: more than 100000 steps"}]  # fmt: skip
    ol = {"backward": {"rms_error": backward * 1e-3}, "differentiator": {"rms_error": 1e-3}}
    c = high_speed_claim(rows, 0.3, ol, steps_total=8000)
    assert c["verdict"] == verdict
    assert "kalman failed after 412 of 8000 steps: Plant.step" in c["evidence"]


@pytest.mark.parametrize(
    ("fast", "whole", "verdict"),
    [
        (1.17, 3.52, "holds"),  # the paper run: comparable at high speed, not over the run
        (0.8, 1.0, "holds"),
        (1.6, 1.0, "does not hold"),  # comparable over the run, not at high speed
        (0.6, 1.2, "does not hold"),  # the backward estimator far better: not comparable
    ],  # fmt: skip
)
def test_high_speed_decides_on_the_high_speed_samples(
    fast: float, whole: float, verdict: str
) -> None:
    rows = [{"estimator.kind": "backward", "rms_error_rad": 1e-5},
            {"estimator.kind": "differentiator", "rms_error_rad": 1e-5}]  # fmt: skip
    common = {"high_speed_share": 0.5, "fast_share": 0.65, "mean_window_fast": 2.2,
              "max_window_slow": 98}  # fmt: skip
    ol = {
        "backward": {**common, "rms_error_fast": fast * 1e-3, "rms_error": whole * 1e-3,
                     "rms_error_slow": 2 * whole * 1e-3},
        "differentiator": {**common, "rms_error_fast": 1e-3, "rms_error": 1e-3,
                           "rms_error_slow": 1e-3},
    }  # fmt: skip
    c = high_speed_claim(rows, 0.3, ol, steps_total=8000)
    assert c["verdict"] == verdict
    assert "where the true velocity is at least 0.5 of its peak" in c["criterion"]
    assert f"(backward / differentiator {fast:.2f})" in c["evidence"]
    assert f"over the whole run after 0.5 s {whole:.2f}" in c["evidence"]
    assert "up to 98 near the reversals" in c["evidence"]


def _mismatch_rows(no_adaptive: float, no_robust: float) -> list[dict[str, object]]:
    rows: list[dict[str, object]] = []
    for s in (0.7, 1.0, 1.3):
        for a, r, e in ((True, True, 1.0), (False, True, no_adaptive), (True, False, no_robust)):
            rows.append({"friction_scale": s, "controller.adaptive": a,
                         "controller.robust": r, "rms_error_rad": e * 1e-5})  # fmt: skip
    return rows


@pytest.mark.parametrize(
    ("no_adaptive", "no_robust", "verdict"),
    [
        (2.0, 1.1, "holds"),
        (2.0, 0.9, "partly holds"),
        (0.9, 1.1, "partly holds"),
        (0.9, 1.0, "does not hold"),
    ],  # fmt: skip
)
def test_mismatch_needs_both_terms(no_adaptive: float, no_robust: float, verdict: str) -> None:
    c = mismatch_claim(_mismatch_rows(no_adaptive, no_robust))
    assert c["id"] == 8 and c["verdict"] == verdict
    assert "friction 70 %" in c["evidence"] and "friction 130 %" in c["evidence"]
    assert c["source"].startswith("project-derived")


def test_mismatch_reports_the_ablations_and_a_failed_run_counts_as_worse() -> None:
    rows = _mismatch_rows(2.0, 1.1)
    for r in rows:
        if r["controller.adaptive"] is False:
            r.update(failed=True, steps=5, error="diverged")
    for s in (0.7, 1.0, 1.3):
        rows.append({"friction_scale": s, "controller.adaptive": True, "controller.robust": True,
                     "controller.nonparametric_bound": 0.0, "rms_error_rad": 1.05e-5})  # fmt: skip
        rows.append({"friction_scale": s, "controller.adaptive": False,
                     "controller.robust": False, "rms_error_rad": 3e-5})  # fmt: skip
    c = mismatch_claim(rows, steps_total=100)
    assert c["verdict"] == "holds"
    assert "failed after 5 of 100 steps: diverged without the adaptive term" in c["evidence"]
    assert "10.5 urad without the non-parametric term alone (rho = 0)" in c["evidence"]
    assert "30.0 urad with neither" in c["evidence"]


def test_vibration_under_a_drive_is_judged_and_can_turn() -> None:
    """The ideal drive says Euler only; a drive with a sample of delay and a
    300 Hz torque loop makes the differentiator vibrate too: the verdict
    says both, and a failed drive run is shown as a failure."""
    link = {"backward": 1.0, "euler": 1.5, "differentiator": 0.5}
    drives = [
        {"drive": "ideal", "delay_steps": 0, "torque_bandwidth_hz": None,
         "ratios": {"euler": 1.5, "differentiator": 0.5}, "failed": {}},
        {"drive": "delay 1, 300 Hz", "delay_steps": 1, "torque_bandwidth_hz": 300.0,
         "ratios": {"euler": 1.6, "differentiator": 1.4}, "failed": {}},
        {"drive": "delay 1, 150 Hz", "delay_steps": 1, "torque_bandwidth_hz": 150.0,
         "ratios": {}, "failed": {"euler": "Simulation.step: diverged"}},
    ]  # fmt: skip
    c = vibration_claim(link, link, drives=drives)
    assert c["verdict"] == (
        "at the preset holds for Euler only; with a drive (delay 1, 300 Hz) holds"
    )
    assert "With delay 1, 300 Hz: Euler 1.60x, differentiator 1.40x." in c["evidence"]
    assert (
        "With delay 1, 150 Hz: the euler run failed (Simulation.step: diverged)." in (c["evidence"])
    )
    calm = [{**drives[1], "ratios": {"euler": 1.0, "differentiator": 1.0}}]
    assert vibration_claim(link, link, drives=calm)["verdict"].endswith(
        "with a drive (delay 1, 300 Hz) does not hold"
    )
