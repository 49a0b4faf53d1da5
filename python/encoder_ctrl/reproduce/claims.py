"""The paper's claims, one verdict function each.

Every function takes the measured numbers it needs and returns the claim's
record for ``metrics.json`` and the report: ``id``, ``claim`` (the paper's
statement), ``evidence`` (the numbers, in words) and ``verdict``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, TypedDict

from encoder_ctrl.preset import PAPER

__all__ = [
    "VIBRATION_RATIO",
    "Claim",
    "all_claims",
    "bound_claim",
    "delay_claim",
    "relative_accuracy_claim",
    "tracking_claim",
    "vibration_claim",
]

#: Link vibration above this multiple of the backward estimator's counts as vibrating.
VIBRATION_RATIO = 1.2


class Claim(TypedDict):
    """One claim's record."""

    id: int
    claim: str
    evidence: str
    verdict: str


def _holds(ok: bool) -> str:
    return "holds" if ok else "does not hold"


def bound_claim(samples: float, violations: float, max_error_over_bound: float) -> Claim:
    """(1) eq. 6 at every sample: ``violations`` of the ``samples`` checked,
    and the largest error as a fraction of the bound."""
    return {
        "id": 1,
        "claim": "The absolute bound |vbar - vhat| <= 2R/(jT) holds at every sample.",
        "evidence": f"{int(samples)} samples of three closed-loop runs checked "
        f"against the true positions: {int(violations)} violations; the largest "
        f"error is {max_error_over_bound:.3f} of the bound.",
        "verdict": _holds(violations == 0),
    }


def delay_claim(rows: Sequence[Mapping[str, float]]) -> Claim:
    """(2) The delay falls as speed rises: ``rows`` in order of rising speed,
    each with ``speed_in_vR``, ``measured_delay_s`` and ``predicted_delay_s``."""
    delays = [r["measured_delay_s"] for r in rows]
    falling = all(a > b for a, b in zip(delays, delays[1:]))
    worst = max(
        abs(r["measured_delay_s"] - r["predicted_delay_s"]) / r["predicted_delay_s"] for r in rows
    )
    return {
        "id": 2,
        "claim": "The estimate's delay is longer at lower speed.",
        "evidence": "measured delay "
        + ", ".join(
            f"{r['measured_delay_s'] * 1e3:.1f} ms at {r['speed_in_vR']:g} v_R" for r in rows
        )
        + f"; within {100 * worst:.0f} % of jT/2 at every speed.",
        "verdict": _holds(falling),
    }


def relative_accuracy_claim(rows: Sequence[Mapping[str, float]]) -> Claim:
    """(3) A smaller r: less noise and more delay. ``rows`` in order of
    shrinking r, each with ``rel_accuracy``, ``noise``, ``delay_s`` and
    ``residual``. Partly holds when only one of the two trends holds."""
    noise_falls = all(a["noise"] > b["noise"] for a, b in zip(rows, rows[1:]))
    delay_rises = all(a["delay_s"] < b["delay_s"] for a, b in zip(rows, rows[1:]))
    return {
        "id": 3,
        "claim": "A smaller relative accuracy r gives a smoother estimate with a longer delay.",
        "evidence": "; ".join(
            f"r = {100 * r['rel_accuracy']:g} %: noise "
            f"{r['noise'] * 1e6:.2f} urad/s per sample, delay "
            f"{r['delay_s'] * 1e3:.1f} ms"
            for r in rows
        )
        + ". Noise is the RMS sample-to-sample change of the estimate; the "
        "residual error after the delay grows as r shrinks ("
        + ", ".join(f"{r['residual'] * 1e3:.2f}" for r in rows)
        + " mrad/s), since the longer window averages a curving velocity and "
        "caps at m near reversals.",
        "verdict": "holds"
        if noise_falls and delay_rises
        else ("partly holds" if noise_falls or delay_rises else "does not hold"),
    }


def vibration_claim(
    link_vibration: Mapping[str, float],
    torque_chatter: Mapping[str, float],
    preset: Mapping[str, Any] = PAPER,
) -> Claim:
    """(4) Euler or the differentiator makes the arm vibrate: link vibration
    and torque chatter of the flexible-plant runs, keyed ``backward``,
    ``euler``, ``differentiator``; vibrating means a link vibration above
    :data:`VIBRATION_RATIO` times the backward estimator's."""
    others = ("euler", "differentiator")
    ratios = {k: link_vibration[k] / link_vibration["backward"] for k in others}
    chatter = {k: torque_chatter[k] / torque_chatter["backward"] for k in others}
    vibrates = {k: ratios[k] > VIBRATION_RATIO for k in ratios}
    verdict = (
        "holds"
        if all(vibrates.values())
        else "holds for Euler only"
        if vibrates["euler"]
        else "holds for the differentiator only"
        if vibrates["differentiator"]
        else "does not hold"
    )
    return {
        "id": 4,
        "claim": "With the Table 2 gains, Euler or the drive's differentiator instead of the "
        "backward estimator makes the arm vibrate.",
        "evidence": f"on the flexible plant (beta = {preset['link_fraction']}, "
        f"f = {preset['flex_frequency_hz']} Hz locked-rotor), link vibration "
        f"(RMS spring deflection) is {ratios['euler']:.2f}x the backward "
        f"estimator's with Euler and {ratios['differentiator']:.2f}x with the "
        f"differentiator; torque chatter {chatter['euler']:.1f}x and "
        f"{chatter['differentiator']:.1f}x. A ratio above {VIBRATION_RATIO} counts as vibrating.",
        "verdict": verdict,
    }


def tracking_claim(
    paper: Mapping[str, float], pd: Mapping[str, float], preset: Mapping[str, Any] = PAPER
) -> Claim:
    """(5) Precise tracking despite friction over a thousand times the inertial
    torque: the paper run's and the PD baseline's ``rms_error_rad``,
    ``rms_error_counts`` (and the paper run's ``max_error_counts``); the
    torques from ``preset``. Precise means an RMS error below 2 % of the
    motion's range and under a third of the PD baseline's."""
    inertial = (
        preset["inertia"]
        * preset["reference_amplitude"]
        * preset["reference_angular_frequency"] ** 2
    )
    friction = preset["coulomb_friction"] + preset["static_friction"]
    ratio = friction / inertial
    span = 2 * preset["reference_amplitude"]
    precise = (
        paper["rms_error_rad"] < 0.02 * span and paper["rms_error_rad"] < pd["rms_error_rad"] / 3
    )
    return {
        "id": 5,
        "claim": "The decomposition controller with the backward estimator tracks precisely "
        "despite friction over a thousand times the inertial torque.",
        "evidence": f"breakaway friction {friction:.2f} N m is {ratio:.0f}x the peak inertial "
        f"torque {inertial * 1e3:.2f} mN m; RMS tracking error "
        f"{paper['rms_error_counts']:.1f} counts ({paper['rms_error_rad'] * 1e6:.1f} urad, "
        f"{100 * paper['rms_error_rad'] / span:.2f} % of the motion's range), max "
        f"{paper['max_error_counts']:.0f} counts, against {pd['rms_error_counts']:.1f} "
        f"counts RMS for the same law without friction terms. Precise means: RMS "
        f"below 2 % of the range and under a third of the PD baseline's.",
        "verdict": _holds(precise and ratio > 1000),
    }


def all_claims(
    runs: Mapping[str, Mapping[str, float]],
    rel_rows: Sequence[Mapping[str, float]],
    speed_rows: Sequence[Mapping[str, float]],
    bound: Mapping[str, float],
) -> list[Claim]:
    """The five verdicts from the runs' metrics (keyed as in ``metrics.json``),
    the relative-accuracy and delay-versus-speed rows and the bound check."""
    vibration = {k: runs[f"vibration_{k}"] for k in ("backward", "euler", "differentiator")}
    return [
        bound_claim(bound["samples"], bound["violations"], bound["max_error_over_bound"]),
        delay_claim(speed_rows),
        relative_accuracy_claim(rel_rows),
        vibration_claim(
            {k: r["link_vibration"] for k, r in vibration.items()},
            {k: r["torque_chatter"] for k, r in vibration.items()},
        ),
        tracking_claim(runs["paper_backward"], runs["pd_baseline"]),
    ]
