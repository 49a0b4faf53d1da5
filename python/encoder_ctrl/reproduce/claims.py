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
    "vibration_map",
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


def bound_claim(
    samples: float,
    violations: float,
    max_error_over_bound: float,
    uneven: Mapping[str, Mapping[str, Mapping[str, float]]] | None = None,
) -> Claim:
    """(1) eq. 6 at every sample: ``violations`` of the ``samples`` checked,
    and the largest error as a fraction of the bound; ``uneven`` (by edge
    tolerance) the same check on runs with uneven edges, each with
    ``ideal_bound`` (2R/(jT)) and ``widened_bound`` (2R_w/(jT), Remark 3).
    Holds when the ideal runs and every uneven run within its widened bound
    show no violation."""
    uneven = uneven or {}
    widened_ok = all(u["widened_bound"]["violations"] == 0 for u in uneven.values())
    text = (
        f"{int(samples)} samples of three closed-loop runs checked against the true "
        f"positions: {int(violations)} violations; the largest error is "
        f"{max_error_over_bound:.3f} of the bound. With floor counting and ideal edges "
        "this holds by construction (the count is the floor of q/R), so it checks the "
        "code, not the method."
    )
    for tol, u in uneven.items():
        ideal, wide = u["ideal_bound"], u["widened_bound"]
        text += (
            f" Uneven edges, tolerance {tol} counts (a real test): "
            f"{int(ideal['violations'])} of {int(ideal['samples'])} samples outside 2R/(jT) "
            f"(max {ideal['max_error_over_bound']:.3f}), {int(wide['violations'])} outside "
            f"the widened 2R_w/(jT) (max {wide['max_error_over_bound']:.3f})."
        )
    return {
        "id": 1,
        "claim": "The absolute bound |vbar - vhat| <= 2R/(jT) holds at every sample "
        "(with R_w for a real encoder, Remark 3).",
        "evidence": text,
        "verdict": _holds(violations == 0 and widened_ok),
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
    ``residual`` (and ``noise_without_reversal_jumps``, the noise without the
    steps at the reversals: the noise trend must hold in both measures).
    Partly holds when only one of the two trends holds."""
    noise_falls = all(a["noise"] > b["noise"] for a, b in zip(rows, rows[1:]))
    if all("noise_without_reversal_jumps" in r for r in rows):
        quiet = [r["noise_without_reversal_jumps"] for r in rows]
        noise_falls_quiet = all(a > b for a, b in zip(quiet, quiet[1:]))
    else:
        quiet, noise_falls_quiet = [], noise_falls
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
        "caps at m near reversals."
        + (
            " The jumps at the reversals dominate the noise; without them (the largest "
            "step per reversal left out) it is "
            + ", ".join(f"{q * 1e6:.2f}" for q in quiet)
            + " urad/s per sample."
            if quiet
            else ""
        ),
        "verdict": "holds"
        if noise_falls and noise_falls_quiet and delay_rises
        else (
            "partly holds" if noise_falls or noise_falls_quiet or delay_rises else "does not hold"
        ),
    }


_SHORT = {
    "plant.flexible.frequency_hz": ("f", "Hz"),
    "plant.flexible.damping_ratio": ("zeta", ""),
    "plant.flexible.link_fraction": ("beta", ""),
    "estimator.max_steps": ("m", ""),
    "estimator.cutoff_hz": ("cut-off", "Hz"),
}


def _point_name(field: str, value: float) -> str:
    name, unit = _SHORT.get(field, (field, ""))
    return f"{name} = {value:g}" + (f" {unit}" if unit else "")


def vibration_map(
    points: Sequence[Mapping[str, Any]], measure: str = "deflection_ratio"
) -> dict[str, list[str]]:
    """Where in the sensitivity map the claim holds: ``points`` each with
    ``field``, ``value``, ``estimator`` and ``deflection_ratio``; a point holds
    when every estimator run there vibrates (ratio above
    :data:`VIBRATION_RATIO`). Returns the point names that hold and those
    that do not (with their ratios); ``measure`` picks another ratio of the
    points (``sliding_ratio``, ``peak_ratio``)."""
    by_point: dict[tuple[str, float], list[Mapping[str, Any]]] = {}
    for p in points:
        by_point.setdefault((p["field"], p["value"]), []).append(p)
    held, failed = [], []
    for (field, value), ps in by_point.items():
        name = _point_name(field, value)
        if all(p[measure] > VIBRATION_RATIO for p in ps):
            held.append(name)
        else:
            failed.append(
                name + " (" + ", ".join(f"{p['estimator']} {p[measure]:.2f}x" for p in ps) + ")"
            )
    return {"holds": held, "fails": failed}


def vibration_claim(
    link_vibration: Mapping[str, float],
    torque_chatter: Mapping[str, float],
    preset: Mapping[str, Any] = PAPER,
    measures: Mapping[str, Mapping[str, float]] | None = None,
    points: Sequence[Mapping[str, Any]] | None = None,
) -> Claim:
    """(4) Euler or the differentiator makes the arm vibrate: link vibration
    and torque chatter of the flexible-plant runs, keyed ``backward``,
    ``euler``, ``differentiator``; vibrating means a link vibration above
    :data:`VIBRATION_RATIO` times the backward estimator's. ``measures``: the
    preset's ratios per estimator by measure (``whole_run``, ``sliding_only``,
    ``peak``), reported; ``points``: the sensitivity map (see
    :func:`vibration_map`), which then decides the verdict: holds across the
    map, in part of it (where is in the evidence), or nowhere."""
    others = ("euler", "differentiator")
    ratios = {k: link_vibration[k] / link_vibration["backward"] for k in others}
    chatter = {k: torque_chatter[k] / torque_chatter["backward"] for k in others}
    vibrates = {k: ratios[k] > VIBRATION_RATIO for k in ratios}
    if points is None:
        verdict = (
            "holds"
            if all(vibrates.values())
            else "holds for Euler only"
            if vibrates["euler"]
            else "holds for the differentiator only"
            if vibrates["differentiator"]
            else "does not hold"
        )
        where = ""
    else:
        m = vibration_map(points)
        n, total = len(m["holds"]), len(m["holds"]) + len(m["fails"])
        verdict = (
            "holds across the map"
            if n == total
            else "does not hold anywhere in the map"
            if n == 0
            else f"holds in part of the map ({n} of {total} points)"
        )
        where = (
            f" Sensitivity map (one field at a time, whole-run deflection): holds at "
            f"{', '.join(m['holds']) or 'no point'}; not at {', '.join(m['fails']) or 'no point'}."
        )
        for measure, label in (
            ("sliding_ratio", "sliding-only deflection"),
            ("peak_ratio", "peak deflection"),
            ("chatter_ratio", "torque chatter"),
        ):
            if all(measure in p for p in points):
                alt = vibration_map(points, measure)
                where += (
                    f" By {label} it would hold at {len(alt['holds'])} of "
                    f"{total} points ({', '.join(alt['holds']) or 'none'})."
                )
    extra = ""
    for k, by in (measures or {}).items():
        extra += f" {k}: " + ", ".join(f"{name} {v:.2f}x" for name, v in by.items()) + "."
    return {
        "id": 4,
        "claim": "With the Table 2 gains, Euler or the drive's differentiator instead of the "
        "backward estimator makes the arm vibrate.",
        "evidence": f"on the flexible plant (beta = {preset['link_fraction']}, "
        f"f = {preset['flex_frequency_hz']} Hz locked-rotor), link vibration "
        f"(RMS spring deflection) is {ratios['euler']:.2f}x the backward "
        f"estimator's with Euler and {ratios['differentiator']:.2f}x with the "
        f"differentiator; torque chatter {chatter['euler']:.1f}x and "
        f"{chatter['differentiator']:.1f}x. A ratio above {VIBRATION_RATIO} counts as "
        "vibrating (an arbitrary line: the map shows how the verdict moves)."
        + (" Ratios at the preset by measure:" + extra if extra else "")
        + where,
        "verdict": verdict,
    }


def tracking_claim(
    paper: Mapping[str, float], pd: Mapping[str, float], preset: Mapping[str, Any] = PAPER
) -> Claim:
    """(5) Precise tracking despite friction over a thousand times the inertial
    torque: the paper run's and the PD baseline's ``rms_error_rad``,
    ``rms_error_counts`` (and the paper run's ``max_error_counts``); the
    torques from ``preset``; ``max_error_rad`` of both when given. Precise means
    an RMS error below 2 % of the motion's range and under a third of the PD
    baseline's; with a maximum error above PD's it holds for the RMS error only."""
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
    max_p, max_pd = paper.get("max_error_rad"), pd.get("max_error_rad")
    max_worse = max_p is not None and max_pd is not None and max_p > max_pd
    max_text = (
        ""
        if max_p is None or max_pd is None
        else f" The maximum error is {max_p * 1e6:.0f} urad against PD's {max_pd * 1e6:.0f} "
        f"urad ({'worse' if max_worse else 'better'})."
    )
    ok = precise and ratio > 1000
    return {
        "id": 5,
        "claim": "The decomposition controller with the backward estimator tracks precisely "
        "despite friction over a thousand times the inertial torque.",
        "evidence": "'Over a thousand times the inertial torque' is this project's "
        "derivation from Table 1 and the Fig. 5 motion, not the paper's words: "
        f"breakaway friction {friction:.2f} N m is {ratio:.0f}x the peak inertial "
        f"torque {inertial * 1e3:.2f} mN m; RMS tracking error "
        f"{paper['rms_error_counts']:.1f} counts ({paper['rms_error_rad'] * 1e6:.1f} urad, "
        f"{100 * paper['rms_error_rad'] / span:.2f} % of the motion's range), max "
        f"{paper['max_error_counts']:.0f} counts, against {pd['rms_error_counts']:.1f} "
        f"counts RMS for the same law without friction terms. Precise means: RMS "
        f"below 2 % of the range and under a third of the PD baseline's." + max_text,
        "verdict": ("holds for the RMS error only" if max_worse else "holds")
        if ok
        else "does not hold",
    }


def all_claims(
    runs: Mapping[str, Mapping[str, float]],
    rel_rows: Sequence[Mapping[str, float]],
    speed_rows: Sequence[Mapping[str, float]],
    bound: Mapping[str, float],
    uneven: Mapping[str, Mapping[str, Mapping[str, float]]] | None = None,
    measures: Mapping[str, Mapping[str, float]] | None = None,
    points: Sequence[Mapping[str, Any]] | None = None,
) -> list[Claim]:
    """The five verdicts from the runs' metrics (keyed as in ``metrics.json``),
    the relative-accuracy and delay-versus-speed rows, the bound check (and
    its uneven-edge runs), the vibration measures and map."""
    vibration = {k: runs[f"vibration_{k}"] for k in ("backward", "euler", "differentiator")}
    return [
        bound_claim(bound["samples"], bound["violations"], bound["max_error_over_bound"], uneven),
        delay_claim(speed_rows),
        relative_accuracy_claim(rel_rows),
        vibration_claim(
            {k: r["link_vibration"] for k, r in vibration.items()},
            {k: r["torque_chatter"] for k, r in vibration.items()},
            measures=measures,
            points=points,
        ),
        tracking_claim(runs["paper_backward"], runs["pd_baseline"]),
    ]
