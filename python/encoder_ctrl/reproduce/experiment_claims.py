"""Verdicts on section 4's further statements, one function each.

(6) the backward estimator allowed higher gains (reduced-gain runs), (7) at
high speed the differentiator is comparable, (8) the decomposition needs
both the adaptive and the robust term (friction mismatch). Same record as
:mod:`encoder_ctrl.reproduce.claims`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from encoder_ctrl.reproduce.claims import VIBRATION_RATIO, Claim

__all__ = ["COMPARABLE", "gains_claim", "high_speed_claim", "mismatch_claim"]

#: "Comparable": an RMS error within this factor of the backward estimator's.
COMPARABLE = 1.5


def gains_claim(rows: Sequence[Mapping[str, Any]]) -> Claim:
    """(6) ``rows`` of the flexible-plant runs, each with ``estimator.kind``,
    ``gain_scale``, ``rms_link_deflection`` and ``rms_error_rad``. An
    estimator stops vibrating at the largest scale whose deflection is at
    most :data:`VIBRATION_RATIO` times the backward estimator's at full
    gains; it needed lower gains when that scale is below 1 (or none is).
    Holds when Euler and the differentiator both needed lower gains."""
    ref = next(r for r in rows if r["estimator.kind"] == "backward" and r["gain_scale"] == 1.0)
    limit = VIBRATION_RATIO * ref["rms_link_deflection"]
    needed, parts = {}, []
    for kind in ("euler", "differentiator"):
        own = sorted(
            (r for r in rows if r["estimator.kind"] == kind), key=lambda r: -r["gain_scale"]
        )
        calm = next((r for r in own if r["rms_link_deflection"] <= limit), None)
        needed[kind] = calm is None or calm["gain_scale"] < 1.0
        if calm is None:
            parts.append(f"{kind} vibrates at every scale tried")
        else:
            parts.append(
                f"{kind} stops vibrating at gain scale {calm['gain_scale']:g} with RMS error "
                f"{calm['rms_error_rad'] * 1e6:.1f} urad "
                f"({calm['rms_error_rad'] / ref['rms_error_rad']:.1f}x the backward "
                "estimator's at full gains)"
            )
    verdict = (
        "holds"
        if all(needed.values())
        else "holds for Euler only"
        if needed["euler"]
        else "holds for the differentiator only"
        if needed["differentiator"]
        else "does not hold"
    )
    return {
        "id": 6,
        "claim": "The backward estimator allowed higher feedback gains than Euler or the "
        "differentiator.",
        "evidence": "Table 2's gains scaled (lambda g, kappa g^2, eps / g) on the flexible "
        f"plant; not vibrating means a link deflection at most {VIBRATION_RATIO}x the "
        f"backward estimator's at full gains ({ref['rms_error_rad'] * 1e6:.1f} urad RMS "
        "error): " + "; ".join(parts) + ".",
        "verdict": verdict,
    }


def _finite(x: float) -> bool:
    return math.isfinite(x) and abs(x) < 1.0


def high_speed_claim(rows: Sequence[Mapping[str, Any]], amplitude: float) -> Claim:
    """(7) ``rows`` (``estimator.kind``, ``rms_error_rad``) of the fast
    motion; holds when the differentiator's RMS error is at most
    :data:`COMPARABLE` times the backward estimator's. An error above 1 rad
    or not finite is reported as diverged."""
    by = {r["estimator.kind"]: r["rms_error_rad"] for r in rows}
    ref = by["backward"]
    parts = [
        f"{k} {v * 1e6:.1f} urad ({v / ref:.2f}x)" if _finite(v) else f"{k} diverged"
        for k, v in by.items()
    ]
    ok = _finite(by["differentiator"]) and by["differentiator"] <= COMPARABLE * ref
    best = min((k for k, v in by.items() if _finite(v)), key=lambda k: by[k])
    return {
        "id": 7,
        "claim": "At high speed the drive's differentiator is comparable to the backward "
        "estimator.",
        "evidence": f"the Fig. 5 motion at amplitude {amplitude:g} rad (peak "
        f"{amplitude * 1.5708:.2f} rad/s), rigid plant, Table 2 gains; RMS tracking error: "
        + ", ".join(parts)
        + f". Comparable means at most {COMPARABLE}x the backward estimator's; the "
        f"smallest error here is {best}'s.",
        "verdict": "holds" if ok else "does not hold",
    }


def mismatch_claim(rows: Sequence[Mapping[str, Any]]) -> Claim:
    """(8) ``rows`` with ``friction_scale``, ``controller.adaptive``,
    ``controller.robust`` and ``rms_error_rad``. At each mismatched scale
    (not 1) a term is needed when switching it off raises the RMS error.
    Holds when both terms are needed at every mismatched scale; partly when
    only one of them is."""

    def err(scale: float, adaptive: bool, robust: bool) -> float:
        return float(
            next(
                r["rms_error_rad"]
                for r in rows
                if r["friction_scale"] == scale
                and r["controller.adaptive"] == adaptive
                and r["controller.robust"] == robust
            )
        )

    scales = sorted({r["friction_scale"] for r in rows if abs(r["friction_scale"] - 1) > 1e-9})
    parts, need_a, need_r = [], True, True
    for s in scales:
        full, no_a, no_r = err(s, True, True), err(s, False, True), err(s, True, False)
        need_a &= no_a > full
        need_r &= no_r > full
        parts.append(
            f"friction {100 * s:.0f} %: {full * 1e6:.1f} urad with both, "
            f"{no_a * 1e6:.1f} without the adaptive term, {no_r * 1e6:.1f} without the robust"
        )
    return {
        "id": 8,
        "claim": "With the plant's friction off the nominal, the decomposition needs both the "
        "adaptive and the robust term.",
        "evidence": "plant friction (B, Fc, Fs) scaled, the controller kept on Table 1; RMS "
        "tracking error: " + "; ".join(parts) + ".",
        "verdict": "holds"
        if need_a and need_r
        else "partly holds"
        if need_a or need_r
        else "does not hold",
    }
