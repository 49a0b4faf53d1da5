"""Verdicts on section 4's further statements, one function each.

(6) the backward estimator allowed higher gains (gains scaled down and up),
(7) at high speed the estimate is comparable to the drive's differentiator
(open loop, two-sided), (8) the decomposition needs both the adaptive and
the robust term (friction mismatch; project-derived). Same record as
:mod:`encoder_ctrl.reproduce.claims`. A row whose run stopped early
(``failed``) is reported as a failure with its steps and error and never
read as numbers.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

from encoder_ctrl.reproduce.claims import VIBRATION_RATIO, Claim

__all__ = [
    "COMPARABLE",
    "STUCK_SHARE",
    "describe_failure",
    "gains_claim",
    "high_speed_claim",
    "mismatch_claim",
]

#: "Comparable": an RMS error within this factor of the other's, either way.
COMPARABLE = 1.5

#: A run stuck at least this share of the time does not move: not "calm".
STUCK_SHARE = 0.99


def _failed(row: Mapping[str, Any]) -> bool:
    return bool(row.get("failed", False))


def describe_failure(row: Mapping[str, Any], steps_total: int | None = None) -> str:
    """``failed after N of M steps: error`` for a row that stopped early."""
    of = "" if steps_total is None else f" of {steps_total}"
    return f"failed after {int(row.get('steps', 0))}{of} steps: {row.get('error')}"


def _short_error(error: Any) -> Any:
    """A run's error without the time (its steps say it) and the advice in
    parentheses: ``Plant.step: more than ... in one period``."""
    if not isinstance(error, str):
        return error
    text = re.sub(r"^Simulation\.step: at t = [^:]*: ", "", error)
    return text.split(" (", 1)[0]


def _gain_verdict(allowed: Mapping[str, float | None]) -> str:
    """The claim-6 verdict from each estimator's highest calm gain scale."""
    mine = allowed["backward"]
    higher = {
        k: mine is not None and (allowed[k] is None or mine > allowed[k])  # type: ignore[operator]
        for k in ("euler", "differentiator")
    }
    if all(higher.values()):
        return "holds"
    if higher["euler"]:
        return "holds for Euler only"
    if higher["differentiator"]:
        return "holds for the differentiator only"
    return "does not hold"


def _gain_judgement(rows: Sequence[Mapping[str, Any]], steps_total: int | None) -> dict[str, Any]:
    """One gain scan judged: the measure used, each estimator's highest calm
    scale, the verdict (``None`` when the backward run at g = 1 failed: there
    is no yardstick), the evidence and the flagged runs."""
    ref = next(
        (r for r in rows if r["estimator.kind"] == "backward" and r["gain_scale"] == 1.0), None
    )
    usable = [r for r in rows if not _failed(r)]
    key = (
        "mode_band_vibration"
        if usable and all(r.get("mode_band_vibration") is not None for r in usable)
        else "rms_link_deflection"
    )
    if ref is None or _failed(ref):
        why = "not run" if ref is None else describe_failure(ref, steps_total)
        return {"key": key, "allowed": {}, "verdict": None, "parts": [
            f"not judged: the backward estimator at Table 2's gains (the paper's own "
            f"setting, the yardstick) {why}"], "flags": []}  # fmt: skip
    limit = VIBRATION_RATIO * ref[key]

    def calm(r: Mapping[str, Any]) -> bool:
        return not _failed(r) and r.get("fraction_stuck", 0.0) < STUCK_SHARE and r[key] <= limit

    allowed: dict[str, float | None] = {}
    parts, flags = [], []
    for kind in ("backward", "euler", "differentiator"):
        own = sorted(
            (r for r in rows if r["estimator.kind"] == kind), key=lambda r: -r["gain_scale"]
        )
        best = next((r for r in own if calm(r)), None)
        allowed[kind] = None if best is None else float(best["gain_scale"])
        for r in own:
            if r.get("not_run"):
                flags.append(f"{kind} at g = {r['gain_scale']:g} {r.get('error')}")
            elif _failed(r):
                short = {**r, "error": _short_error(r.get("error"))}
                flags.append(
                    f"{kind} at g = {r['gain_scale']:g} {describe_failure(short, steps_total)}"
                )
            elif r.get("fraction_stuck", 0.0) >= STUCK_SHARE:
                flags.append(
                    f"{kind} at g = {r['gain_scale']:g} is stuck "
                    f"{100 * r['fraction_stuck']:.0f} % of the time (its error is the "
                    "reference's own)"
                )
        if best is None:
            parts.append(f"{kind} is calm at no scale tried")
        else:
            parts.append(
                f"{kind} is calm up to g = {best['gain_scale']:g} (RMS error "
                f"{best['rms_error_rad'] * 1e6:.1f} urad, "
                f"{best['rms_error_rad'] / ref['rms_error_rad']:.1f}x the backward "
                "estimator's at full gains)"
            )
    return {
        "key": key,
        "allowed": allowed,
        "verdict": _gain_verdict(allowed),
        "parts": parts,
        "flags": flags,
    }


def gains_claim(
    rows: Sequence[Mapping[str, Any]],
    steps_total: int | None = None,
    drives: Sequence[Mapping[str, Any]] | None = None,
) -> Claim:
    """(6) ``rows`` of the flexible-plant runs, each with ``estimator.kind``,
    ``gain_scale``, ``rms_link_deflection``, ``rms_error_rad`` (and
    ``fraction_stuck``, ``failed``). An estimator is calm at a scale when its
    run completed, moved (stuck less than :data:`STUCK_SHARE` of the time)
    and its deflection is at most :data:`VIBRATION_RATIO` times the backward
    estimator's at full gains; its highest calm scale is the gain it allows.
    Holds when the backward estimator allows a higher scale than Euler and
    than the differentiator.

    ``drives``: the same scan under drive models (each with ``drive`` and
    its ``rows``, from
    :func:`encoder_ctrl.reproduce.experiments.gains_drives`), each judged
    the same way against the backward estimator at g = 1 under the same
    drive; the verdict names what holds under which drive, and a drive whose
    backward run at g = 1 failed is not judged (said so)."""
    ideal = _gain_judgement(rows, steps_total)
    key = ideal["key"]
    verdict = ideal["verdict"] or "not judged"
    evidence = "; ".join(ideal["parts"]) + "."
    if ideal["flags"]:
        evidence += " Flagged: " + "; ".join(ideal["flags"]) + "."
    by_drive = []
    for d in drives or ():
        if d.get("delay_steps", 0) == 0 and d.get("torque_bandwidth_hz") is None:
            continue  # the ideal drive: the rows above
        j = _gain_judgement(d["rows"], steps_total)
        by_drive.append(f"{d['drive']}: {j['verdict'] or 'not judged'}")
        evidence += f" With {d['drive']}: " + "; ".join(j["parts"]) + "."
        if j["flags"]:
            evidence += " Flagged: " + "; ".join(j["flags"]) + "."
    if by_drive:
        verdict = f"with an ideal drive {verdict}; " + "; ".join(by_drive)
    return {
        "id": 6,
        "claim": "The backward estimator allowed higher feedback gains than Euler or the "
        "differentiator.",
        "source": "paper, section 4.2: 'The proposed velocity estimation method allowed "
        "higher feedback gains, which in turn result in more precise tracking.' and 'In "
        "order not to excite higher order dynamics, the control gains have to be reduced'",
        "criterion": "Table 2's gains scaled by g (lambda g, kappa g^2, eps / g) down and up "
        "on the flexible plant; an estimator is calm at g when its run completes, moves "
        f"(stuck under {100 * STUCK_SHARE:.0f} % of the time) and its "
        + (
            "mode-band link vibration during sliding"
            if key == "mode_band_vibration"
            else "RMS link deflection"
        )
        + f" is at most {VIBRATION_RATIO}x the backward estimator's at g = 1 (under the same "
        "drive); the claim holds against an estimator whose highest calm g is below the "
        "backward estimator's"
        + ("; judged with an ideal drive and under each drive model" if by_drive else ""),
        "evidence": evidence,
        "verdict": verdict,
    }


def _finite(x: float) -> bool:
    return math.isfinite(x) and abs(x) < 1.0


def high_speed_claim(
    rows: Sequence[Mapping[str, Any]],
    amplitude: float,
    open_loop: Mapping[str, Mapping[str, float]] | None = None,
    steps_total: int | None = None,
) -> Claim:
    """(7) The paper's sentence is about estimation: ``open_loop`` (keyed
    ``backward``, ``differentiator``, each with ``rms_error`` against the true
    mean velocity) decides; comparable means each within :data:`COMPARABLE`
    times the other's, either way. With ``high_speed_share`` (and
    ``fast_share``, ``rms_error_fast``, ``rms_error_slow``,
    ``mean_window_fast``, ``max_window_slow``) in the entries, the
    high-speed samples decide and the slow rest and the whole run are shown
    beside. ``rows`` (``estimator.kind``,
    ``rms_error_rad``, ``failed``) of the closed loop at the same motion are
    reported, a failed run as a failure. Without ``open_loop`` the closed
    loop's RMS tracking errors are compared the same two-sided way."""
    by_row = {r["estimator.kind"]: r for r in rows}
    ref_row = by_row["backward"]
    parts = []
    for k, r in by_row.items():
        if _failed(r):
            parts.append(f"{k} {describe_failure(r, steps_total)}")
        elif not _finite(r["rms_error_rad"]):
            parts.append(f"{k} diverged")
        else:
            parts.append(
                f"{k} {r['rms_error_rad'] * 1e6:.1f} urad "
                f"({r['rms_error_rad'] / ref_row['rms_error_rad']:.2f}x)"
            )
    share = None if open_loop is None else open_loop["backward"].get("high_speed_share")
    if open_loop is not None and share is not None:
        bo, do = open_loop["backward"], open_loop["differentiator"]
        b, d = bo["rms_error_fast"], do["rms_error_fast"]
        ratio = b / d
        ok = 1 / COMPARABLE <= ratio <= COMPARABLE
        whole = bo["rms_error"] / do["rms_error"]
        slow = bo["rms_error_slow"] / do["rms_error_slow"]
        decided = (
            f"open loop, RMS estimation error against the true mean velocity at high speed "
            f"(|v| >= {share:g} of the peak, {100 * bo['fast_share']:.0f} % of the "
            f"samples after 0.5 s): backward {b * 1e3:.3f} mrad/s, differentiator "
            f"{d * 1e3:.3f} mrad/s (backward / differentiator {ratio:.2f}). The verdict "
            f"moves with where the error is taken: over the slow rest around the reversals "
            f"the ratio is {slow:.2f} and over the whole run after 0.5 s {whole:.2f} "
            f"({'comparable' if 1 / COMPARABLE <= whole <= COMPARABLE else 'not comparable'}). "
            f"The backward estimate is the mean velocity over its window: "
            f"{bo['mean_window_fast']:.1f} samples on average at high speed, up to "
            f"{bo['max_window_slow']} near the reversals, where it lags the one-period mean "
            f"of a decelerating joint; the paper's sentence is about high speeds, so the "
            f"high-speed samples decide"
        )
    elif open_loop is not None:
        b, d = open_loop["backward"]["rms_error"], open_loop["differentiator"]["rms_error"]
        ratio = b / d
        ok = 1 / COMPARABLE <= ratio <= COMPARABLE
        decided = (
            f"open loop, RMS estimation error against the true mean velocity: backward "
            f"{b * 1e3:.3f} mrad/s, differentiator {d * 1e3:.3f} mrad/s (backward / "
            f"differentiator {ratio:.2f})"
        )
    else:
        d_row = by_row["differentiator"]
        usable = not (_failed(ref_row) or _failed(d_row)) and _finite(d_row["rms_error_rad"])
        ratio = ref_row["rms_error_rad"] / d_row["rms_error_rad"] if usable else math.inf
        ok = usable and 1 / COMPARABLE <= ratio <= COMPARABLE
        decided = f"closed-loop tracking error ratio backward / differentiator {ratio:.2f}"
    return {
        "id": 7,
        "claim": "At high speed the backward estimator's estimate is comparable to the "
        "drive's differentiator.",
        "source": "paper, section 4.1: 'Even at high speeds the velocity estimation results "
        "are comparable to that from the electronic differentiator at the 1 kHz sampling "
        "rate.'",
        "criterion": f"the Fig. 5 motion at amplitude {amplitude:g} rad (peak "
        f"{amplitude * 1.5708:.2f} rad/s)"
        + (
            f"; at high speed means where the true velocity is at least {share:g} of its peak"
            if share is not None
            else ""
        )
        + f"; comparable means the backward estimator's RMS estimation error within "
        f"1/{COMPARABLE:g} to {COMPARABLE:g} times the differentiator's (two-sided)",
        "evidence": decided
        + ". Closed loop, rigid plant, Table 2 gains, RMS tracking error: "
        + ", ".join(parts)
        + ".",
        "verdict": "holds" if ok else "does not hold",
    }


def mismatch_claim(rows: Sequence[Mapping[str, Any]], steps_total: int | None = None) -> Claim:
    """(8) ``rows`` with ``friction_scale``, ``controller.adaptive``,
    ``controller.robust``, ``rms_error_rad`` (and, optional,
    ``controller.nonparametric_bound``: rows with rho = 0 are the
    non-parametric ablation, reported). At each mismatched scale (not 1) a
    term is needed when switching it off raises the RMS error (a failed run
    without it counts as raised). Holds when both terms are needed at every
    mismatched scale; partly when only one of them is."""

    def find(scale: float, adaptive: bool, robust: bool, rho_zero: bool = False) -> Any:
        for r in rows:
            rho = r.get("controller.nonparametric_bound")
            if (
                r["friction_scale"] == scale
                and r["controller.adaptive"] == adaptive
                and r["controller.robust"] == robust
                and (rho == 0.0) == rho_zero
            ):
                return r
        return None

    def err(r: Any) -> float:
        return math.inf if r is None or _failed(r) else float(r["rms_error_rad"])

    def show(r: Any) -> str:
        if r is None:
            return "not run"
        return describe_failure(r, steps_total) if _failed(r) else f"{err(r) * 1e6:.1f} urad"

    scales = sorted({r["friction_scale"] for r in rows if abs(r["friction_scale"] - 1) > 1e-9})
    parts, need_a, need_r = [], True, True
    for s in scales:
        full = find(s, True, True)
        no_a, no_r = find(s, False, True), find(s, True, False)
        need_a &= err(no_a) > err(full)
        need_r &= err(no_r) > err(full)
        text = (
            f"friction {100 * s:.0f} %: {show(full)} with every term, {show(no_a)} without the "
            f"adaptive term, {show(no_r)} without the robust terms"
        )
        no_u, neither = find(s, True, True, rho_zero=True), find(s, False, False)
        if no_u is not None:
            text += f", {show(no_u)} without the non-parametric term alone (rho = 0)"
        if neither is not None:
            text += f", {show(neither)} with neither (the nominal law alone)"
        parts.append(text)
    return {
        "id": 8,
        "claim": "With the plant's friction off the nominal, the decomposition needs both the "
        "adaptive and the robust term.",
        "source": "project-derived, from section 3's design rationale (not a section 4 "
        "result): 'adaptive control and robust control techniques are both applied, and "
        "they complement each other in dealing with model uncertainties'",
        "criterion": "plant friction (B, Fc, Fs) scaled to 70 and 130 % of Table 1, the "
        "controller kept on Table 1; a term is needed when switching it off raises the RMS "
        "tracking error at every mismatched scale",
        "evidence": "; ".join(parts) + ".",
        "verdict": "holds"
        if need_a and need_r
        else "partly holds"
        if need_a or need_r
        else "does not hold",
    }
