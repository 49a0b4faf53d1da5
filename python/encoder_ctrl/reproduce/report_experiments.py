"""Report sections of the batch experiments and the stick-slip discussion.

Rendered from the metrics alone, like :mod:`encoder_ctrl.reproduce.report`.
"""

from __future__ import annotations

from typing import Any

from encoder_ctrl.reproduce.claims import VIBRATION_RATIO

__all__ = ["experiment_sections", "stick_slip_section"]

_METRICS = (
    ("rms_error_rad", "RMS error [rad]"),
    ("max_error_rad", "max error [rad]"),
    ("rms_torque_step", "torque chatter [N m]"),
    ("rms_link_deflection", "link vibration [rad]"),
    ("fraction_stuck", "time stuck"),
    ("stick_slip_transitions", "stick-slip transitions"),
)


def stick_slip_section(metrics: dict[str, Any]) -> list[str]:
    """How much of the paper run is stuck, what causes it, and the paper loop
    without static friction and without friction."""
    runs = metrics["runs"]
    p = runs["paper_backward"]
    vb = runs.get("vibration_backward", {})
    lines = [
        "",
        "## Stick-slip",
        "",
        f"The paper run is stuck {100 * p['time_stuck']:.0f} % of the time, with "
        f"{p['stick_slip_transitions']:.0f} stuck-to-sliding transitions in "
        f"{metrics['duration_s']:g} s (Fig. 7, shaded). At the Fig. 5 speeds (peak "
        "4.7 mrad/s) the joint stops whenever the torque falls inside the friction band: "
        "the controller winds the torque up until it breaks away, it slips, and it sticks "
        "again. The true velocity is a train of bursts around the reference, not the "
        "smooth curve of the paper's Fig. 7, and the tracking error of Fig. 6 is this limit "
        "cycle; it is why the closed-loop delay is measured against the reference velocity. "
        "The paper does not say how often its arm stuck.",
    ]
    variants = metrics.get("friction_variants", {})
    ns = variants.get("no_static_friction")
    if ns is not None:
        lines += [
            "",
            "Without static friction (Fs = 0, the rest of Table 1 kept) the loop "
            + (
                f"has {ns['stick_slip_transitions']:.0f} transitions "
                f"({ns['rms_error_counts']:.2f} counts RMS): the stick-slip is not the drop "
                "from static to Coulomb friction, it is the dry friction's dead band at "
                "speeds this low."
                if ns["error"] is None
                else _failure(ns)
            ),
        ]
    nf = variants.get("no_friction")
    if nf is not None:
        lines += [
            "",
            "Without any friction (the controller's nominal kept on Table 1) the loop "
            + (
                f"completes ({nf['rms_error_counts']:.2f} counts RMS)."
                if nf["error"] is None
                else f"fails: {_failure(nf)}. The law feeds forward friction the plant does "
                "not have, and nothing bounds the result; the paper's gains assume its "
                "friction."
            ),
        ]
    if "burst_share_of_vibration" in vb:
        lines += [
            "",
            f"On the flexible plant {100 * vb['burst_share_of_vibration']:.0f} % of the "
            "backward run's mean-square link deflection falls in the 0.5 s after the start "
            "and each reversal (the breakaway bursts, where the backward window sits at its "
            "cap).",
        ]
    return lines


def _failure(v: dict[str, Any]) -> str:
    total = v.get("steps_total")
    of = f" of {total}" if total is not None else ""
    return f"stopped after {v['steps']}{of} steps ({v['seconds']:g} s): {v['error']}"


def _integrator(study: dict[str, Any]) -> list[str]:
    check = study["check"]
    parts = study["counts_part_s"]
    lines = [
        "",
        "## Integrator: RK4 on 1 to 20 sub-steps against the Taylor series",
        "",
        "The preset integrates the joint by the error-controlled Taylor series "
        "(docs/method.rst). These runs repeat the paper run (rigid) and the backward "
        "vibration run (flexible) with RK4, and the yardstick is how much the RMS error "
        "moves when only the encoder's phase moves (0 to 0.8 counts) under Taylor: a "
        "stick-slip loop amplifies any difference, so the question is whether the "
        "integrator matters more than where the edges sit.",
        "",
        f"**Verdict: {check['verdict']}.** Criterion ({check['criterion']}).",
        "",
        "| plant | integrator | RMS error [counts] | departure from Taylor [counts] "
        "| encoder-phase spread [counts] | within |",
        "|---|---|---|---|---|---|",
    ]
    for r in check["rows"]:
        lines.append(
            f"| {r['plant']} | {r['integrator']} | {r['rms_error_counts']:.3f} "
            f"| {r['departure_counts']:.3f} | {r['phase_spread_counts']:.3f} "
            f"| {'yes' if r['passes'] else 'no'} |"
        )
    for plant, by in parts.items():
        said = [
            f"RK4 on {n} sub-steps from t = {t:.3f} s" if t is not None else f"RK4 on {n} never"
            for n, t in by.items()
        ]
        lines += [
            "",
            f"On the {plant} plant the counts part from the Taylor run's: " + "; ".join(said) + ".",
        ]
    return lines


def _sensitivity(metrics: dict[str, Any]) -> list[str]:
    meas = metrics["vibration_measures"]
    lines = [
        "",
        "## Claim 4 as a sensitivity map",
        "",
        "Ratios to the backward estimator at the preset, by measure (mode band during "
        "sliding, which decides; whole run, sliding samples only, peak deflection, torque "
        "chatter):",
        "",
        "| estimator | " + " | ".join(k.replace("_", " ") for k in meas["euler"]) + " |",
        "|---|" + "---|" * len(meas["euler"]),
    ]
    for k, by in meas.items():
        lines.append(f"| {k} | " + " | ".join(f"{v:.2f}x" for v in by.values()) + " |")
    lines += [
        "",
        "One field at a time around the preset, flexible plant, Table 2 gains (an "
        "estimator's own field moves only that estimator). Ratios to the backward "
        "estimator's at the same point; the claim holds at a point when both mode-band "
        f"ratios exceed {VIBRATION_RATIO}.",
        "",
        "| field | value | Euler / differentiator mode band | Euler / differentiator whole run "
        "| Euler / differentiator sliding only | Euler / differentiator peak "
        "| Euler / differentiator chatter | holds |",
        "|---|---|---|---|---|---|---|---|",
    ]
    by_point: dict[tuple[str, float], dict[str, dict[str, float]]] = {}
    for p in metrics["sensitivity"]["points"]:
        by_point.setdefault((p["field"], p["value"]), {})[p["estimator"]] = p
    nan = float("nan")
    for (field, value), ps in by_point.items():
        e, d = ps["euler"], ps["differentiator"]
        decide = "mode_band_ratio" if "mode_band_ratio" in e else "deflection_ratio"
        ok = e[decide] > VIBRATION_RATIO and d[decide] > VIBRATION_RATIO

        def pair(key: str, fmt: str = ".2f", e: Any = e, d: Any = d) -> str:
            return f"{e.get(key, nan):{fmt}}x / {d.get(key, nan):{fmt}}x"

        name = f"{field}" + (" (preset)" if e.get("preset") else "")
        lines.append(
            f"| {name} | {value:g} | {pair('mode_band_ratio')} | {pair('deflection_ratio')} "
            f"| {pair('sliding_ratio')} | {pair('peak_ratio')} "
            f"| {pair('chatter_ratio', '.1f')} | {'yes' if ok else 'no'} |"
        )
    return lines


def _table(
    title: str,
    text: str,
    rows: list[dict[str, Any]],
    keys: tuple[str, ...],
    steps_total: int | None = None,
) -> list[str]:
    """A study's rows; a run that stopped early shows as a failure, with its
    steps and error, in place of its numbers."""
    lines = ["", f"## {title}", "", text, ""]
    lines.append(
        "| " + " | ".join(k for k in keys) + " | " + " | ".join(lb for _, lb in _METRICS[:4]) + " |"
    )
    lines.append("|" + "---|" * (len(keys) + 4))
    for r in rows:
        cells = " | ".join(f"{r[k]}" if not isinstance(r[k], float) else f"{r[k]:g}" for k in keys)
        if r.get("failed"):
            of = "" if steps_total is None else f" of {steps_total}"
            body = f"**failed** after {r['steps']}{of} steps: {r['error']} | | |"
        else:
            body = " | ".join(f"{float(r[k]):.3e}" for k, _ in _METRICS[:4])
        lines.append(f"| {cells} | {body} |")
    return lines


def _drives(metrics: dict[str, Any]) -> list[str]:
    """Claim 4 under the drive models: the preset's ratios per drive, the map
    with the realistic drive, and noise on the differentiator's output."""
    lines = [
        "",
        "## Claim 4 under drive models",
        "",
        "The drive model (docs/method.rst): `delay_steps` (the torque computed from sample k "
        "applied from sample k + delay), `plant.torque_bandwidth_hz` (a first-order torque "
        "loop) and `estimator.noise` (Gaussian noise on the differentiator's analogue "
        "output, seeded). Mode-band vibration during sliding over the backward "
        "estimator's under the same drive; a run that diverged is shown as a failure.",
        "",
        "| drive | Euler | differentiator |",
        "|---|---|---|",
    ]
    for row in metrics.get("vibration_drives", {}).get("rows", []):
        r = row.get("ratios", {})
        cells = []
        for k in ("euler", "differentiator"):
            if k in row.get("failed", {}) or "backward" in row.get("failed", {}):
                who = k if k in row["failed"] else "backward"
                cells.append(f"**failed** ({who} run: {row['failed'][who]})")
            else:
                cells.append(f"{r.get(k, float('nan')):.2f}x")
        lines.append(f"| {row['drive']} | " + " | ".join(cells) + " |")
    dm = metrics.get("sensitivity_drive")
    if dm is not None:
        lines += [
            "",
            f"The map again with {dm['drive']} (one field at a time; an estimator's own field "
            "moves only that estimator):",
            "",
            "| field | value | Euler | differentiator | holds |",
            "|---|---|---|---|---|",
        ]
        by_point: dict[tuple[str, float], dict[str, Any]] = {}
        for p in dm["points"]:
            by_point.setdefault((p["field"], p["value"]), {})[p["estimator"]] = p
        for (field, value), ps in by_point.items():
            e, d = ps["euler"], ps["differentiator"]
            name = f"{field}" + (" (preset)" if e.get("preset") else "")
            if e.get("failed") or d.get("failed"):
                why = "; ".join(
                    f"{k} run {v}"
                    for k, v in {**e.get("failed", {}), **d.get("failed", {})}.items()
                )
                lines.append(f"| {name} | {value:g} | **failed**: {why} | | not judged |")
                continue
            ok = e["mode_band_ratio"] > VIBRATION_RATIO and d["mode_band_ratio"] > VIBRATION_RATIO
            lines.append(
                f"| {name} | {value:g} | {e['mode_band_ratio']:.2f}x "
                f"| {d['mode_band_ratio']:.2f}x | {'yes' if ok else 'no'} |"
            )
    noise = metrics.get("differentiator_noise")
    if noise is not None:
        levels = [r["noise"] for r in noise["drives"][0]["rows"]]
        lines += [
            "",
            f"Noise on the differentiator's output (its ratio, least to largest over "
            f"{noise['seeds']} seeds; the Fig. 5 motion peaks at 4.7 mrad/s):",
            "",
            "| drive | " + " | ".join(f"{1e3 * v:g} mrad/s" for v in levels) + " |",
            "|---|" + "---|" * len(levels),
        ]
        for d in noise["drives"]:
            cells = [
                "**failed**"
                if r.get("failed") or not r.get("ratios")
                else f"{min(r['ratios']):.2f}-{max(r['ratios']):.2f}x"
                for r in d["rows"]
            ]
            lines.append(f"| {d['drive']} | " + " | ".join(cells) + " |")
    return lines


def _gains_drives(study: dict[str, Any]) -> list[str]:
    """Claim 6's scan under each drive: the mode-band vibration [urad] per
    estimator and gain scale; failed runs as failures, stuck runs marked."""
    drives = study["drives"]
    scales = sorted({r["gain_scale"] for d in drives for r in d["rows"]}, reverse=True)
    lines = [
        "",
        "## (a) Gains under drive models",
        "",
        "The gain scan (claim 6) for the backward estimator, Euler and the differentiator "
        "under each drive: mode-band link vibration during sliding [urad]; the calm line of "
        f"each drive is {VIBRATION_RATIO}x its backward run at g = 1.",
        "",
        "| drive | estimator | " + " | ".join(f"g = {g:g}" for g in scales) + " |",
        "|---|---|" + "---|" * len(scales),
    ]
    failures = []
    total = study.get("steps_total")
    for d in drives:
        for kind in ("backward", "euler", "differentiator"):
            cells = []
            for g in scales:
                r = next(
                    (x for x in d["rows"] if x["estimator.kind"] == kind and x["gain_scale"] == g),
                    None,
                )
                if r is None:
                    cells.append("-")
                elif r.get("not_run"):
                    cells.append("not run (a lower g diverged)")
                elif r.get("failed"):
                    cells.append(f"**failed** ({r['steps']} of {total} steps)")
                    failures.append(f"{d['drive']}, {kind} at g = {g:g}: {r['error']}")
                else:
                    stuck = " (stuck)" if r.get("fraction_stuck", 0.0) >= 0.99 else ""
                    cells.append(f"{r['mode_band_vibration'] * 1e6:.3f}{stuck}")
            lines.append(f"| {d['drive']} | {kind} | " + " | ".join(cells) + " |")
    if failures:
        lines += ["", "Failed runs: " + "; ".join(failures) + "."]
    return lines


def experiment_sections(metrics: dict[str, Any]) -> list[str]:
    """The integrator study, the vibration map, (a) gains, (b) high speed,
    (c) friction mismatch, (d) uneven edges; nothing for a missing study."""
    lines: list[str] = []
    if "integrator" in metrics:
        lines += _integrator(metrics["integrator"])
    if "sensitivity" in metrics and "vibration_measures" in metrics:
        lines += _sensitivity(metrics)
    if "vibration_drives" in metrics:
        lines += _drives(metrics)
    if "reduced_gains" in metrics:
        lines += _table(
            "(a) Reduced gains",
            "Table 2's gains scaled by g (lambda g, kappa g^2, eps / g) down and up, "
            "flexible plant: the gain each estimator allows without vibrating (claim 6).",
            metrics["reduced_gains"]["rows"],
            ("estimator.kind", "gain_scale"),
            metrics["reduced_gains"].get("steps_total"),
        )
    if "gains_drives" in metrics:
        lines += _gains_drives(metrics["gains_drives"])
    if "high_speed" in metrics:
        hs = metrics["high_speed"]
        lines += _table(
            "(b) High speed",
            f"The Fig. 5 motion at amplitude {hs['amplitude']:g} rad, rigid plant, every "
            "estimator at its default, closed loop (claim 7 is judged open loop, on the "
            "estimates: "
            + ", ".join(
                f"{k} {v.get('rms_error_fast', v['rms_error']) * 1e3:.3f} mrad/s RMS at high "
                f"speed, {v['rms_error'] * 1e3:.3f} over the run"
                for k, v in hs["open_loop"].items()
            )
            + ").",
            hs["rows"],
            ("estimator.kind",),
            hs.get("steps_total"),
        )
    if "mismatch" in metrics:
        lines += _table(
            "(c) Friction mismatch",
            "Plant friction (B, Fc, Fs) at 70, 100 and 130 % of Table 1, the controller's "
            "nominal kept on Table 1 (`nominal=FrictionConfig()`): every term, without the "
            "adaptive term, without the robust terms, without the non-parametric term alone "
            "(rho = 0) and with neither (claim 8, project-derived).",
            metrics["mismatch"]["rows"],
            (
                "friction_scale",
                "controller.adaptive",
                "controller.robust",
                "controller.nonparametric_bound",
            ),
            metrics["mismatch"].get("steps_total"),
        )
    if "uneven_encoder" in metrics:
        lines += [
            "",
            "## (d) Uneven encoder edges",
            "",
            "The paper run with each edge displaced by up to the tolerance (Remark 3), eq. 6 "
            "checked against the ideal bound 2R/(jT) and the widened 2R_w/(jT), "
            "R_w = (1 + 2 tolerance) R (claim 1).",
            "",
            "| tolerance [counts] | RMS error [rad] | violations of 2R/(jT) | max / 2R/(jT) "
            "| violations of 2R_w/(jT) | max / 2R_w/(jT) |",
            "|---|---|---|---|---|---|",
        ]
        for k, u in metrics["uneven_encoder"].items():
            i, w = u["ideal_bound"], u["widened_bound"]
            lines.append(
                f"| {k} | {u['run']['rms_error_rad']:.3e} | {i['violations']:.0f} "
                f"| {i['max_error_over_bound']:.3f} | {w['violations']:.0f} "
                f"| {w['max_error_over_bound']:.3f} |"
            )
    return lines
