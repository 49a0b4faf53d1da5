"""The verdicts on the statements the figures illustrate (9-12), the
integrator check, and failed runs: each verdict on made-up numbers where it
holds and where it must fail; a failed run is shown as a failure."""

from __future__ import annotations

from typing import Any

import pandas as pd
import pytest

from encoder_ctrl.reproduce.experiments import _rows, failed
from encoder_ctrl.reproduce.report_experiments import _table, stick_slip_section
from encoder_ctrl.reproduce.section4_claims import (
    differentiator_low_speed_claim,
    integrator_check,
    peak_noise_claim,
    relative_bound_claim,
    reversal_claim,
)


@pytest.mark.parametrize(
    ("error", "noise", "verdict"),
    [
        (2.0, 3.0, "holds"),
        (2.0, 0.5, "partly holds"),
        (0.5, 3.0, "partly holds"),
        (0.5, 0.5, "does not hold"),
    ],  # fmt: skip
)
def test_differentiator_at_low_speed(error: float, noise: float, verdict: str) -> None:
    est = {"backward": {"rms_error": 1e-3, "noise": 1e-5},
           "differentiator": {"rms_error": error * 1e-3, "noise": noise * 1e-5}}  # fmt: skip
    c = differentiator_low_speed_claim(est)
    assert c["id"] == 9 and c["verdict"] == verdict
    assert "motor drive is not as good" in c["source"]


def _rev(cap: float, vel: float, track: float) -> dict[str, float]:
    return {"window_s": 0.5, "at_cap_near": cap, "at_cap_elsewhere": 0.3,
            "velocity_error_near": vel, "velocity_error_elsewhere": 3e-3,
            "tracking_error_near": track, "tracking_error_elsewhere": 2e-5}  # fmt: skip


@pytest.mark.parametrize(
    ("rev", "verdict"),
    [
        (_rev(0.83, 7e-3, 1e-4), "holds"),
        (_rev(0.2, 7e-3, 1e-4), "partly holds"),  # the cap is not the reason
        (_rev(0.83, 1e-3, 1e-4), "partly holds"),
        (_rev(0.2, 1e-3, 1e-5), "does not hold"),
    ],
)
def test_reversals(rev: dict[str, float], verdict: str) -> None:
    c = reversal_claim(rev, 200)
    assert c["id"] == 10 and c["verdict"] == verdict
    assert "cap m = 200" in c["criterion"]


@pytest.mark.parametrize(("peak", "verdict"), [(2e-5, "holds"), (0.5e-5, "does not hold")])
def test_peak_noise(peak: float, verdict: str) -> None:
    n = {
        "noise_at_peak": peak,
        "noise_elsewhere": 1e-5,
        "samples_at_peak": 3000.0,
        "position_noise_at_peak_counts": 0.29,
        "position_noise_elsewhere_counts": 0.29,
    }
    c = peak_noise_claim(n)
    assert c["id"] == 11 and c["verdict"] == verdict
    assert "no noise beyond quantisation" in c["evidence"]


@pytest.mark.parametrize(("violations", "verdict"), [(0.0, "holds"), (3.0, "does not hold")])
def test_relative_bound(violations: float, verdict: str) -> None:
    rel = {
        "samples": 8000.0,
        "samples_with_pulses": 7500.0,
        "violations": violations,
        "max_error_over_bound": 0.49,
        "share_at_cap": 0.43,
        "share_short_of_s": 0.45,
    }
    c = relative_bound_claim(rel, 100, 200)
    assert c["id"] == 12 and c["verdict"] == verdict
    assert "at its cap m = 200 in 43 % of the samples" in c["evidence"]
    assert "2/s = 2 % is not met" in c["evidence"]


def _integ(departure: float, fail: bool = False) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = [
        {"plant": "flexible", "integrator": "taylor", "encoder.phase": p, "rms_error_counts": e}
        for p, e in ((0.0, 9.24), (0.2, 9.19), (0.4, 9.32))
    ]
    rows.append({"plant": "flexible", "integrator": "rk4 5", "encoder.phase": 0.0,
                 "rms_error_counts": 9.24 + departure, "failed": fail})  # fmt: skip
    return rows


@pytest.mark.parametrize(
    ("departure", "fail", "verdict"),
    [
        (0.05, False, "holds"),
        (0.13, False, "holds"),
        (0.2, False, "does not hold"),
        (0.0, True, "does not hold"),
    ],  # fmt: skip
)
def test_integrator_check_against_the_phase_spread(
    departure: float, fail: bool, verdict: str
) -> None:
    c = integrator_check(_integ(departure, fail))
    assert c["verdict"] == verdict
    assert c["rows"][0]["phase_spread_counts"] == pytest.approx(0.13)


def test_a_failed_sweep_row_is_marked_and_shown_as_a_failure() -> None:
    frame = pd.DataFrame(
        {
            "estimator.kind": ["backward", "kalman"],
            "rms_error_rad": [7e-5, 3e6],
            "max_error_rad": [3e-4, 1e7],
            "rms_torque_step": [3.0, 1.0],
            "rms_link_deflection": [0.0, 0.0],
            "steps": [8000, 412],
            "error": pd.Series([None, "Plant.step: more than 100000 steps"], dtype=object),
        }
    )
    rows = _rows(frame, ("estimator.kind",))
    assert [failed(r) for r in rows] == [False, True]
    table = "\n".join(_table("t", "x", rows, ("estimator.kind",), 8000))
    assert "**failed** after 412 of 8000 steps: Plant.step: more than 100000 steps" in table
    assert "3.000e+06" not in table  # the partial run's numbers are never shown


def test_the_paper_loop_without_friction_is_reported_as_a_failure() -> None:
    metrics = {
        "duration_s": 8.0,
        "runs": {"paper_backward": {"time_stuck": 0.33, "stick_slip_transitions": 213.0}},
        "friction_variants": {
            "no_static_friction": {
                "steps": 8000,
                "steps_total": 8000,
                "error": None,
                "stick_slip_transitions": 214.0,
                "rms_error_counts": 6.4,
                "seconds": 8.0,
            },  # fmt: skip
            "no_friction": {
                "steps": 6800,
                "steps_total": 8000,
                "seconds": 6.8,
                "error": "the joint left the encoder's range",
                "stick_slip_transitions": 1.0,
                "rms_error_counts": 1e9,
            },  # fmt: skip
        },
    }
    text = "\n".join(stick_slip_section(metrics))
    assert "has 214 transitions" in text and "not the drop from static to Coulomb" in text
    assert "fails: stopped after 6800 of 8000 steps (6.8 s): the joint left" in text
    assert "1e+09" not in text


class _Run:
    """A recorded run's fields that the mode-band measure reads."""

    def __init__(self, deflection: Any, stuck: Any, period: float = 1e-3) -> None:
        import numpy as np

        self.position = np.zeros(len(deflection))
        self.link_position = np.asarray(deflection, dtype=float)
        self.stuck = np.asarray(stuck, dtype=bool)
        self.period = period


def test_mode_band_vibration_keeps_the_band_and_only_sliding_samples() -> None:
    """Against the analytic RMS of a sine, amplitude a: a / sqrt(2). A tone at
    the mode passes (to 1e-12: the tone is periodic in the record, so the
    FFT's band-pass is exact), one at a tenth of it and one at ten times it
    are removed; stuck samples do not count."""
    import numpy as np

    from encoder_ctrl.reproduce.measures import mode_band_vibration

    t = np.arange(8000) * 1e-3
    sliding = np.zeros(8000, dtype=bool)
    tone = 2e-6 * np.sin(2 * np.pi * 80.0 * t)
    slow = 5e-6 * np.sin(2 * np.pi * 8.0 * t)
    fast = 5e-6 * np.sin(2 * np.pi * 400.0 * t)
    got = mode_band_vibration(_Run(tone + slow + fast, sliding), 80.0)  # type: ignore[arg-type]
    assert got == pytest.approx(2e-6 / np.sqrt(2), rel=1e-12)
    out_of_band = mode_band_vibration(_Run(slow + fast, sliding), 80.0)  # type: ignore[arg-type]
    assert out_of_band < 1e-12 * 5e-6  # rounding of the 5e-6 tones only
    assert mode_band_vibration(_Run(tone, ~sliding), 80.0) == 0.0  # type: ignore[arg-type]


def test_claim_4_is_decided_by_the_mode_band_when_measured() -> None:
    """The whole-run deflection says Euler vibrates (1.3x) but the mode band
    says it does not (1.1x): the mode band decides; and the other way round."""
    from encoder_ctrl.reproduce.claims import vibration_claim

    link = {"backward": 1.0, "euler": 1.3, "differentiator": 0.5}
    band = {"euler": {"mode_band_sliding": 1.1}, "differentiator": {"mode_band_sliding": 1.5}}
    c = vibration_claim(link, link, measures=band)
    assert c["verdict"] == "at the preset holds for the differentiator only"
    assert "mode-band link vibration during sliding" in c["criterion"]
    assert "whole-run deflection 1.30x and 0.50x" in c["evidence"]


def test_identification_robustness_can_fail_and_reports_the_spread() -> None:
    """On the quick experiments: noise of 0.1 N m spreads the viscous
    coefficient (by a few tenths of a per cent over speeds up to 6 rad/s);
    the verdict holds against the true RMS
    error and fails against half of it (every closed loop then above 1.1x)."""
    from encoder_ctrl import SimConfig, simulate
    from encoder_ctrl.identify import run_experiments
    from encoder_ctrl.reproduce.studies import identification_robustness

    base = SimConfig.paper().replace(duration=2.5)
    data = run_experiments(base, quick=True, breakaway=False)
    rms = float(simulate(base).metrics()["rms_error_rad"])
    good = identification_robustness(base, data, rms, quick=True)
    noisy = next(r for r in good["rows"] if r["case"] == "torque noise 0.1 N m")
    assert noisy["trials"] == 5 and noisy["params"]["viscous"]["spread"] > 0.001
    kt = next(r for r in good["rows"] if r["case"] == "torque constant +5 %")
    assert kt["params"]["coulomb"]["min_error"] == pytest.approx(0.05, abs=0.01)
    assert identification_robustness(base, data, rms / 2, quick=True)["verdict"] == (
        "does not hold"
    )
