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
    tracking_claim,
    vibration_claim,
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


# (2) delay versus speed


def _speed_rows(delays: list[float]) -> list[dict[str, float]]:
    return [
        {"speed_in_vR": 2.0**i, "measured_delay_s": d, "predicted_delay_s": d}
        for i, d in enumerate(delays)
    ]


def test_delay_holds_when_it_falls_with_speed() -> None:
    c = delay_claim(_speed_rows([0.4, 0.2, 0.1]))
    assert c["id"] == 2 and c["verdict"] == "holds"
    assert "400.0 ms at 1 v_R" in c["evidence"] and "within 0 %" in c["evidence"]


@pytest.mark.parametrize("delays", [[0.4, 0.1, 0.2], [0.1, 0.2, 0.4], [0.2, 0.2, 0.1]])
def test_delay_fails_unless_strictly_falling(delays: list[float]) -> None:
    assert delay_claim(_speed_rows(delays))["verdict"] == "does not hold"


def test_delay_evidence_reports_the_worst_departure_from_jt2() -> None:
    rows = _speed_rows([0.4, 0.2])
    rows[1]["predicted_delay_s"] = 0.1  # measured twice the prediction
    assert "within 100 % of jT/2" in delay_claim(rows)["evidence"]


# (3) relative accuracy: two conditions


def _rel_rows(noise: list[float], delay: list[float]) -> list[dict[str, float]]:
    return [
        {"rel_accuracy": r, "noise": n, "delay_s": d, "residual": 1e-4}
        for r, n, d in zip((0.10, 0.05, 0.02), noise, delay)
    ]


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
        (1.5, 1.3, "holds"),
        (1.5, 0.5, "holds for Euler only"),
        (1.0, 1.3, "holds for the differentiator only"),
        (1.2, 1.2, "does not hold"),  # at the threshold is not above it
        (0.5, 0.9, "does not hold"),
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


# (5) precise tracking: small error, well under PD, and friction >> inertia


def _run(rms_rad: float) -> dict[str, float]:
    return {"rms_error_rad": rms_rad, "rms_error_counts": rms_rad / 6e-6, "max_error_counts": 50.0}


def test_tracking_holds_when_small_and_well_under_pd() -> None:
    c = tracking_claim(_run(0.01 * SPAN), _run(0.05 * SPAN))
    assert c["id"] == 5 and c["verdict"] == "holds"
    assert "1406x the peak inertial" in c["evidence"]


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
        "holds for Euler only",
        "holds",
    ]
