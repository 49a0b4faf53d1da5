"""The paper's claims, one verdict function each.

Every function takes the measured numbers it needs and returns the claim's
record for ``metrics.json`` and the report: ``id``, ``claim`` (the
statement), ``source`` (the paper's sentence quoted, or "project-derived"
for a statement this project derives), ``criterion`` (what is measured and
the line the verdict is drawn at, stated before the evidence), ``evidence``
(the numbers, in words) and ``verdict``. Each verdict can fail: the tests
feed every function numbers on which it must.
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
    "noise_vibration",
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
    source: str
    criterion: str
    evidence: str
    verdict: str


def _holds(ok: bool) -> str:
    return "holds" if ok else "does not hold"


def sharp_ratio(tolerance: float) -> float:
    """The largest ``|vbar - vhat|`` as a fraction of ``2R/(jT)`` that edges
    displaced by up to ``tolerance`` counts allow: each count is off the
    true position by ``[-tolerance, 1 + tolerance) R``, so a difference of two
    by less than ``(1 + 2 tolerance) R`` (Remark 3's ``R_w``), half of
    ``2 R_w``."""
    return (1 + 2 * tolerance) / 2


def bound_claim(
    samples: float,
    violations: float,
    max_error_over_bound: float,
    uneven: Mapping[str, Mapping[str, Any]] | None = None,
) -> Claim:
    """(1) eq. 6 at every sample: ``violations`` of the ``samples`` checked,
    and the largest error as a fraction of the bound; ``uneven`` (by edge
    tolerance) the same check on runs with uneven edges, each with
    ``edge_tolerance`` and ``ideal_bound`` (against 2R/(jT)).

    Holds when the ideal runs show no violation and every uneven run's
    largest error lies in ``(1/2, (1 + 2 tol)/2]`` of 2R/(jT): above 1/2 (the
    sharp bound of ideal edges) shows the displaced edges took effect, at most
    :func:`sharp_ratio` is Remark 3's widened bound, tight."""
    uneven = uneven or {}
    parts, uneven_ok = [], True
    for key, u in uneven.items():
        tol = float(u.get("edge_tolerance", key))
        worst = float(u["ideal_bound"]["max_error_over_bound"])
        sharp = sharp_ratio(tol)
        ok = 0.5 < worst <= sharp
        uneven_ok &= ok
        parts.append(
            f"tolerance {tol:g} counts: largest error {worst:.3f} of 2R/(jT) against the "
            f"sharp {sharp:.3f} ({worst / sharp:.0%} of it"
            + ("" if ok else "; outside (0.5, sharp]")
            + ")"
        )
    text = (
        f"{int(samples)} samples of three closed-loop runs checked against the true "
        f"positions: {int(violations)} violations; the largest error is "
        f"{max_error_over_bound:.3f} of the bound (ideal edges allow 0.5). With floor "
        "counting and ideal edges this holds by construction, so it checks the code, not "
        "the method."
    )
    if parts:
        text += (
            " Uneven edges (each edge displaced by up to the tolerance, seeded): "
            + "; ".join(parts)
            + ". This checks that the simulated encoder's error stays within Remark 3's "
            "widened resolution and comes close to it; it is not a test the method could "
            "fail on its own."
        )
    return {
        "id": 1,
        "claim": "The absolute bound |vbar - vhat| <= 2R/(jT) holds at every sample "
        "(with R_w for a real encoder, Remark 3).",
        "source": "paper, eq. 6: '|vbar_j - vhat_j| <= 2R/(jT)'; Remark 3: 'due to "
        "fabrication tolerance, the actual encoder resolution R_W >= R ... it is equivalent "
        "to a lower encoder resolution'",
        "criterion": "no sample outside 2R/(jT) with ideal edges; with edges displaced by up "
        "to tol counts the largest error in (1/2, (1 + 2 tol)/2] of 2R/(jT)",
        "evidence": text,
        "verdict": _holds(violations == 0 and uneven_ok),
    }


def delay_claim(rows: Sequence[Mapping[str, float]]) -> Claim:
    """(2) The delay falls as speed rises: ``rows`` in order of rising speed,
    each with ``speed_in_vR``, ``measured_delay_s`` and ``predicted_delay_s``
    (``jT/2`` with the estimator's own mean window: a consistency check,
    reported, not part of the verdict)."""
    delays = [r["measured_delay_s"] for r in rows]
    falling = all(a > b for a, b in zip(delays, delays[1:]))
    worst = max(
        abs(r["measured_delay_s"] - r["predicted_delay_s"]) / r["predicted_delay_s"] for r in rows
    )
    return {
        "id": 2,
        "claim": "The estimate's delay is longer at lower speed.",
        "source": "paper, section 4.1: 'The time delay is longer at lower speeds and "
        "shorter at higher speeds.'",
        "criterion": "the delay measured against the true velocity (open loop) falls "
        "strictly at every step of rising speed",
        "evidence": "measured delay "
        + ", ".join(
            f"{r['measured_delay_s'] * 1e3:.1f} ms at {r['speed_in_vR']:g} v_R" for r in rows
        )
        + f". Within {100 * worst:.0f} % of jT/2 at every speed, j the estimator's own mean "
        "window there: a consistency check of the measurement, not independent evidence.",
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
    jump_share = [1 - (q / r["noise"]) ** 2 if r["noise"] > 0 else 0.0 for q, r in zip(quiet, rows)]
    return {
        "id": 3,
        "claim": "A smaller relative accuracy r gives a smoother estimate with a longer delay.",
        "source": "paper, section 4.1: 'selecting higher relative accuracy results in a "
        "smoother velocity estimation, but with a longer time delay'",
        "criterion": "as r shrinks, the noise (RMS sample-to-sample change) falls at every "
        "step, with and without the jump at each reversal, and the delay against the true "
        "velocity rises at every step; one trend alone: partly",
        "evidence": "; ".join(
            f"r = {100 * r['rel_accuracy']:g} %: noise "
            f"{r['noise'] * 1e6:.2f} urad/s per sample, delay "
            f"{r['delay_s'] * 1e3:.1f} ms"
            for r in rows
        )
        + ". The residual error after the delay ("
        + ", ".join(f"{r['residual'] * 1e3:.2f}" for r in rows)
        + " mrad/s) comes from the longer window averaging a curving velocity and capping "
        "at m near reversals."
        + (
            " Without the largest step per reversal the noise is "
            + ", ".join(f"{q * 1e6:.2f}" for q in quiet)
            + " urad/s per sample; the reversal jumps carry "
            + ", ".join(f"{100 * s:.0f} %" for s in jump_share)
            + " of the noise's mean square."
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
    ``field``, ``value``, ``estimator`` and ``deflection_ratio`` (and
    ``preset``: the point is the preset itself, which each field's row
    passes through; it counts once, as "preset"); a point holds when every
    estimator run there vibrates (ratio above :data:`VIBRATION_RATIO`).
    Returns the distinct point names that hold and those that do not (with
    their ratios); ``measure`` picks another ratio of the points
    (``sliding_ratio``, ``peak_ratio``)."""
    by_point: dict[tuple[str, float], list[Mapping[str, Any]]] = {}
    preset_field = None
    for p in points:
        key = (p["field"], p["value"])
        if p.get("preset", False):
            preset_field = preset_field or p["field"]
            if p["field"] != preset_field:
                continue
            key = ("preset", 0.0)
        by_point.setdefault(key, []).append(p)
    held, failed = [], []
    for (field, value), ps in by_point.items():
        name = "preset" if field == "preset" else _point_name(field, value)
        if all(p[measure] > VIBRATION_RATIO for p in ps):
            held.append(name)
        else:
            failed.append(
                name + " (" + ", ".join(f"{p['estimator']} {p[measure]:.2f}x" for p in ps) + ")"
            )
    return {"holds": held, "fails": failed}


def noise_vibration(rows: Sequence[Mapping[str, Any]]) -> dict[str, list[float]]:
    """The noise levels at which the differentiator vibrates: ``rows`` each
    with ``noise`` [rad/s], ``ratios`` (its mode-band vibration over the
    backward estimator's, one per seed) and ``failed`` (runs that diverged,
    by name). A level vibrates when every seed's ratio is above
    :data:`VIBRATION_RATIO`, straddles when some are, and is not judged
    when a run there failed."""
    out: dict[str, list[float]] = {"vibrates": [], "straddles": [], "calm": [], "failed": []}
    for r in rows:
        ratios = list(r.get("ratios") or [])
        if r.get("failed") or not ratios:
            out["failed"].append(float(r["noise"]))
        elif min(ratios) > VIBRATION_RATIO:
            out["vibrates"].append(float(r["noise"]))
        elif max(ratios) > VIBRATION_RATIO:
            out["straddles"].append(float(r["noise"]))
        else:
            out["calm"].append(float(r["noise"]))
    return out


def _drive_name(label: str) -> str:
    return "an ideal drive" if label == "ideal" else label


def _mrad(levels: Sequence[float]) -> str:
    return ", ".join(f"{1e3 * v:g}" for v in levels) + " mrad/s"


def _distinct(
    points: Sequence[Mapping[str, Any]],
) -> tuple[list[Mapping[str, Any]], list[str]]:
    """``points`` without those at which a run failed, and each failed
    point's name with its failures (the preset counted once)."""
    bad: dict[str, str] = {}
    for p in points:
        if p.get("failed"):
            name = "preset" if p.get("preset") else _point_name(p["field"], p["value"])
            bad[name] = "; ".join(f"the {k} run {e}" for k, e in p["failed"].items())
    keep = [
        p
        for p in points
        if not any(
            q.get("failed") and q["field"] == p["field"] and q["value"] == p["value"]
            for q in points
        )
        and not (p.get("preset") and "preset" in bad)
    ]
    return keep, [f"{name} ({why})" for name, why in bad.items()]


def _preset_verdict(vibrates: Mapping[str, bool]) -> str:
    if all(vibrates.values()):
        return "holds"
    if vibrates["euler"]:
        return "holds for Euler only"
    if vibrates["differentiator"]:
        return "holds for the differentiator only"
    return "does not hold"


def vibration_claim(
    link_vibration: Mapping[str, float],
    torque_chatter: Mapping[str, float],
    preset: Mapping[str, Any] = PAPER,
    measures: Mapping[str, Mapping[str, float]] | None = None,
    points: Sequence[Mapping[str, Any]] | None = None,
    switching: Mapping[str, Mapping[str, float]] | None = None,
    spread: Mapping[str, Mapping[str, float]] | None = None,
    drives: Sequence[Mapping[str, Any]] | None = None,
    drive_map: Mapping[str, Any] | None = None,
    noise: Sequence[Mapping[str, Any]] | None = None,
) -> Claim:
    """(4) Euler or the differentiator makes the arm vibrate: link vibration
    and torque chatter of the flexible-plant runs, keyed ``backward``,
    ``euler``, ``differentiator``; vibrating means a link vibration above
    :data:`VIBRATION_RATIO` times the backward estimator's.

    The verdict at the preset comes first; ``points`` (the sensitivity map,
    :func:`vibration_map`) add where in the map it holds, over distinct
    points. ``measures``: the preset's ratios per estimator by measure
    (reported); ``switching``: each estimator's share of zero estimates and
    torque jumps (:func:`encoder_ctrl.reproduce.measures.switching`), the
    mechanism; ``spread``: the ratio's least and largest value over repeats
    at other encoder and ripple phases (``min``, ``max`` per estimator); a
    verdict whose spread straddles the line says so. ``drives``: the same
    ratios under drive models (rows with ``drive``, ``ratios`` and
    ``failed``, from :func:`encoder_ctrl.reproduce.experiments.vibration_drives`);
    the verdict adds how it reads with a realistic drive (a sample of delay
    and a 300 Hz torque loop), and every drive's ratios are in the evidence.
    ``drive_map``: the map repeated under that drive (``drive`` and
    ``points`` with ``mode_band_ratio``, or ``failed``, from
    :func:`encoder_ctrl.reproduce.experiments.sensitivity_drive`): the
    verdict adds in how many of its distinct points it holds (a point where
    a run failed is not judged, said so). ``noise``: the differentiator
    with noise on its output (per drive ``drive`` and ``rows`` of
    :func:`noise_vibration`): the verdict names the levels at which it
    vibrates under each drive."""
    others = ("euler", "differentiator")
    ratios = {k: link_vibration[k] / link_vibration["backward"] for k in others}
    chatter = {k: torque_chatter[k] / torque_chatter["backward"] for k in others}
    band = measures is not None and all(
        "mode_band_sliding" in (measures.get(k) or {}) for k in others
    )
    decide = {k: measures[k]["mode_band_sliding"] for k in others} if band else ratios  # type: ignore[index]
    vibrates = {k: decide[k] > VIBRATION_RATIO for k in decide}
    measure_name = "mode-band link vibration during sliding" if band else "RMS link deflection"
    verdict = "at the preset " + _preset_verdict(vibrates)
    straddles = [
        k
        for k, s in (spread or {}).items()
        if k in others and s["min"] <= VIBRATION_RATIO < s["max"]
    ]
    if straddles:
        verdict += " (" + " and ".join(straddles) + " straddling the line over phases)"
    where = ""
    map_measure = (
        "mode_band_ratio"
        if points is not None and all("mode_band_ratio" in p for p in points)
        else "deflection_ratio"
    )
    if points is not None:
        m = vibration_map(points, map_measure)
        n, total = len(m["holds"]), len(m["holds"]) + len(m["fails"])
        verdict += (
            "; across the map"
            if n == total
            else "; nowhere else in the map"
            if n == 0
            else f"; in {n} of {total} distinct points of the map"
        )
        where = (
            f" Sensitivity map ({total} distinct points, one field at a time, {measure_name}): "
            f"holds at {', '.join(m['holds']) or 'no point'}; not at "
            f"{', '.join(m['fails']) or 'no point'}."
        )
        for measure, label in (
            ("deflection_ratio", "whole-run deflection"),
            ("sliding_ratio", "sliding-only deflection"),
            ("peak_ratio", "peak deflection"),
            ("chatter_ratio", "torque chatter"),
        ):
            if measure != map_measure and all(measure in p for p in points):
                alt = vibration_map(points, measure)
                where += (
                    f" By {label} it would hold at {len(alt['holds'])} of "
                    f"{total} points ({', '.join(alt['holds']) or 'none'})."
                )
    drive_text = ""
    for row in drives or ():
        if row.get("failed"):
            drive_text += (
                f" With {row['drive']}: "
                + "; ".join(f"the {k} run failed ({e})" for k, e in row["failed"].items())
                + "."
            )
        elif row.get("ratios"):
            r = row["ratios"]
            drive_text += (
                f" With {row['drive']}: Euler {r.get('euler', float('nan')):.2f}x, "
                f"differentiator {r.get('differentiator', float('nan')):.2f}x."
            )
    real = next(
        (
            d
            for d in drives or ()
            if d.get("delay_steps") == 1 and d.get("torque_bandwidth_hz") == 300.0
        ),
        None,
    )
    if real is not None and not real.get("failed") and len(real.get("ratios", {})) == 2:
        with_drive = {k: real["ratios"][k] > VIBRATION_RATIO for k in others}
        verdict += f"; with a drive ({real['drive']}) {_preset_verdict(with_drive)}"
    if drive_map is not None:
        keep, bad = _distinct(drive_map["points"])
        dm = vibration_map(keep, "mode_band_ratio")
        n, total = len(dm["holds"]), len(dm["holds"]) + len(dm["fails"])
        verdict += f"; with {drive_map['drive']} in {n} of {total} distinct points of the map"
        if bad:
            verdict += f" ({len(bad)} not judged: a run failed)"
        drive_text += (
            f" The map with {drive_map['drive']} ({total} distinct points judged, mode-band "
            f"vibration during sliding): holds at {', '.join(dm['holds']) or 'no point'}; not "
            f"at {', '.join(dm['fails']) or 'no point'}."
            + (f" Not judged, a run failed: {'; '.join(bad)}." if bad else "")
        )
    noise_verdicts = []
    for d in noise or ():
        nv = noise_vibration(d["rows"])
        noise_verdicts.append(
            ("at " + _mrad(nv["vibrates"]) if nv["vibrates"] else "at no level tried")
            + f" with {_drive_name(d['drive'])}"
        )
        drive_text += (
            f" Noise on the differentiator's output, with {_drive_name(d['drive'])} (ratio "
            "over seeds): "
            + ", ".join(
                f"{1e3 * r['noise']:g} mrad/s "
                + (
                    f"{min(r['ratios']):.2f}-{max(r['ratios']):.2f}x"
                    if r.get("ratios") and not r.get("failed")
                    else "failed (" + "; ".join(f"{k}: {e}" for k, e in r["failed"].items()) + ")"
                )
                for r in d["rows"]
            )
            + "."
            + (f" Straddling the line at {_mrad(nv['straddles'])}." if nv["straddles"] else "")
        )
    if noise_verdicts:
        verdict += "; the differentiator with noise on its output vibrates " + " and ".join(
            noise_verdicts
        )
    extra = ""
    for k, by in (measures or {}).items():
        extra += f" {k}: " + ", ".join(f"{name} {v:.2f}x" for name, v in by.items()) + "."
    spread_text = "".join(
        f" Over encoder and ripple phases {k}'s ratio spans {s['min']:.2f}-{s['max']:.2f}x."
        for k, s in (spread or {}).items()
    )
    mech = ""
    if switching:
        mech = (
            " Mechanism: "
            + "; ".join(
                f"{k}'s estimate is exactly 0 in {100 * s['share_estimate_zero']:.0f} % of "
                f"samples, {s['torque_jumps']:.0f} torque steps over 5 N m"
                for k, s in switching.items()
            )
            + ". With sgn(0) = 0 (eq. 14) a zero estimate drops the dry-friction "
            "feed-forward of the nominal law (eq. 24), so Euler's torque switches by the "
            "breakaway torque between periods: its 'vibration' is that switching, not noise "
            "amplified by the gains."
        )
    return {
        "id": 4,
        "claim": "With the Table 2 gains, Euler or the drive's differentiator instead of the "
        "backward estimator makes the arm vibrate.",
        "source": "paper, section 4.2: 'For the same set of control parameters as given in "
        "Table 2, the robot arm vibrate severely if the electronic differentiator output or "
        "simple Euler approximation is used for velocity measurement.'",
        "criterion": f"on the flexible plant, the {measure_name} above {VIBRATION_RATIO}x the "
        "backward estimator's"
        + (
            " (the spring deflection band-passed to 0.5-2 times the mode's frequency, RMS "
            "over the samples where the joint slides)"
            if band
            else ""
        )
        + "; the line is arbitrary: the map, the other measures, the phase spread, the drive "
        "models (a sample of delay, a torque loop, the map again with both) and noise on the "
        "differentiator's analogue output show how the verdict moves; the verdict at the "
        "preset first, then the map, then under the drive models",
        "evidence": f"at the preset (beta = {preset['link_fraction']}, "
        f"f = {preset['flex_frequency_hz']} Hz locked-rotor) the {measure_name} "
        f"is {decide['euler']:.2f}x the backward "
        f"estimator's with Euler and {decide['differentiator']:.2f}x with the "
        f"differentiator (whole-run deflection {ratios['euler']:.2f}x and "
        f"{ratios['differentiator']:.2f}x); torque chatter {chatter['euler']:.1f}x and "
        f"{chatter['differentiator']:.1f}x."
        + spread_text
        + drive_text
        + (" Ratios at the preset by measure:" + extra if extra else "")
        + mech
        + where,
        "verdict": verdict,
    }


def tracking_claim(
    paper: Mapping[str, float],
    pd: Mapping[str, float],
    preset: Mapping[str, Any] = PAPER,
    nominal: Mapping[str, float] | None = None,
) -> Claim:
    """(5) Precise tracking despite friction over a thousand times the inertial
    torque: the paper run's and the PD baseline's ``rms_error_rad``,
    ``rms_error_counts`` (and the paper run's ``max_error_counts``); the
    torques from ``preset``; ``max_error_rad`` of both when given;
    ``nominal``: the nominal law alone (tau0 of eq. 24, no adaptive or robust
    term). Precise means an RMS error below 2 % of the motion's range, under
    a third of the PD baseline's and (when given) below the nominal law's;
    with a maximum error above PD's it holds for the RMS error only."""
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
    beats_nominal = nominal is None or paper["rms_error_rad"] < nominal["rms_error_rad"]
    max_p, max_pd = paper.get("max_error_rad"), pd.get("max_error_rad")
    max_worse = max_p is not None and max_pd is not None and max_p > max_pd
    max_text = (
        ""
        if max_p is None or max_pd is None
        else f" The maximum error is {max_p * 1e6:.0f} urad against PD's {max_pd * 1e6:.0f} "
        f"urad ({'worse' if max_worse else 'better'})."
    )
    nominal_text = (
        ""
        if nominal is None
        else f" The nominal law alone (tau0, eq. 24: Table 1's friction fed forward, no "
        f"adaptive or robust term) gives {nominal['rms_error_rad'] * 1e6:.1f} urad RMS: the "
        f"full law is {paper['rms_error_rad'] / nominal['rms_error_rad']:.2f}x of it: most "
        "of the gain over PD is the feed-forward's, and the adaptive and robust terms change "
        f"the RMS error by {100 * (paper['rms_error_rad'] / nominal['rms_error_rad'] - 1):+.0f} %."
    )
    ok = precise and ratio > 1000 and beats_nominal
    return {
        "id": 5,
        "claim": "The decomposition controller with the backward estimator tracks precisely "
        "despite friction over a thousand times the inertial torque.",
        "source": "paper, section 4.2: 'Precise motion control has been achieved using the "
        "combination of the proposed velocity estimation method and friction compensation "
        "scheme.' ('over a thousand times the inertial torque' is project-derived)",
        "criterion": "RMS tracking error below 2 % of the motion's range, under a third of the "
        "PD baseline's (the same lambda-law without friction terms) and below the nominal "
        "law's (tau0 alone); friction over 1000x the peak inertial torque",
        "evidence": f"breakaway friction {friction:.2f} N m is {ratio:.0f}x the peak inertial "
        f"torque {inertial * 1e3:.2f} mN m (computed from Table 1 and the Fig. 5 motion "
        "alone, not measured); RMS tracking error "
        f"{paper['rms_error_counts']:.1f} counts ({paper['rms_error_rad'] * 1e6:.1f} urad, "
        f"{100 * paper['rms_error_rad'] / span:.2f} % of the motion's range), max "
        f"{paper['max_error_counts']:.0f} counts, against {pd['rms_error_counts']:.1f} "
        "counts RMS for PD." + nominal_text + max_text,
        "verdict": ("holds for the RMS error only" if max_worse else "holds")
        if ok
        else "does not hold",
    }


def all_claims(
    runs: Mapping[str, Mapping[str, float]],
    rel_rows: Sequence[Mapping[str, float]],
    speed_rows: Sequence[Mapping[str, float]],
    bound: Mapping[str, float],
    uneven: Mapping[str, Mapping[str, Any]] | None = None,
    measures: Mapping[str, Mapping[str, float]] | None = None,
    points: Sequence[Mapping[str, Any]] | None = None,
    switching: Mapping[str, Mapping[str, float]] | None = None,
    spread: Mapping[str, Mapping[str, float]] | None = None,
    drives: Sequence[Mapping[str, Any]] | None = None,
    drive_map: Mapping[str, Any] | None = None,
    noise: Sequence[Mapping[str, Any]] | None = None,
) -> list[Claim]:
    """The five verdicts from the runs' metrics (keyed as in ``metrics.json``;
    ``nominal_law`` when present is claim 5's second baseline), the
    relative-accuracy and delay-versus-speed rows, the bound check (and its
    uneven-edge runs), the vibration measures, map, switching and spread,
    and claim 4 under drive models (``drives``, ``drive_map``, ``noise``)."""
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
            switching=switching,
            spread=spread,
            drives=drives,
            drive_map=drive_map,
            noise=noise,
        ),
        tracking_claim(
            runs["paper_backward"], runs["pd_baseline"], nominal=runs.get("nominal_law")
        ),
    ]
