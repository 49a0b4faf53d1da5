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
    """How much of the paper run is stuck, and what that means."""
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
        "4.7 mrad/s) the static friction (5.27 N m) is twice the Coulomb level, so the "
        "controller winds the torque up until the joint breaks away, it slips, and it "
        "sticks again: the true velocity is a train of bursts around the reference, not "
        "the smooth curve of the paper's Fig. 7. The tracking error of Fig. 6 is this "
        "limit cycle; it is why the closed-loop delay is measured against the reference "
        "velocity, and it makes the closed loop sensitive to any small change (see the "
        "sub-steps below). The paper does not say how often its arm stuck.",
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


def _substeps(sub: dict[str, Any]) -> list[str]:
    rows = sub["rows"]
    lines = [
        "",
        "## RK4 sub-steps: 5, 10 and 20",
        "",
        "The paper preset's RK4 takes 10 sub-steps (docs/method.rst; the default "
        "integrator is the Taylor series; these runs take RK4). On the rigid plant 5 and "
        "10 give the same run. "
        + (
            "On the flexible plant they do not: the Euler run's counts part from "
            f"t = {sub['euler_counts_first_differ_s']} s on, in "
            f"{sub['euler_counts_differ']} samples. "
            if sub["euler_counts_differ"]
            else "On the flexible plant the Euler run's counts are the same too. "
        )
        + "A stick-slip closed loop amplifies any "
        "difference, so some divergence is expected; the table shows how much each "
        "reported metric moves (largest relative change over 5, 10, 20).",
        "",
        "| run | metric | 5 | 10 | 20 | moves by |",
        "|---|---|---|---|---|---|",
    ]
    groups: dict[tuple[str, str], dict[int, dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["plant"], r["estimator.kind"]), {})[int(r["plant.substeps"])] = r
    for (plant, kind), by in groups.items():
        for key, label in _METRICS:
            vals = [float(by[n][key]) for n in sorted(by)]
            ref = max(abs(v) for v in vals)
            moves = (max(vals) - min(vals)) / ref if ref > 0 else 0.0
            lines.append(
                f"| {plant} {kind} | {label} | "
                + " | ".join(f"{v:.4g}" for v in vals)
                + f" | {100 * moves:.2f} % |"
            )
    return lines


def _sensitivity(metrics: dict[str, Any]) -> list[str]:
    meas = metrics["vibration_measures"]
    lines = [
        "",
        "## Claim 4 as a sensitivity map",
        "",
        "Ratios to the backward estimator at the preset, by measure (whole run, sliding "
        "samples only, peak deflection, torque chatter):",
        "",
        "| estimator | " + " | ".join(k.replace("_", " ") for k in meas["euler"]) + " |",
        "|---|" + "---|" * len(meas["euler"]),
    ]
    for k, by in meas.items():
        lines.append(f"| {k} | " + " | ".join(f"{v:.2f}x" for v in by.values()) + " |")
    lines += [
        "",
        "One field at a time around the preset, flexible plant, Table 2 gains (an "
        "estimator's own field moves only that estimator). Ratio of whole-run link "
        "deflection and of torque chatter to the backward estimator's at the same point; "
        f"the claim holds at a point when both ratios of deflection exceed {VIBRATION_RATIO}.",
        "",
        "| field | value | Euler deflection | differentiator deflection "
        "| Euler / differentiator sliding only | Euler / differentiator peak "
        "| Euler chatter | differentiator chatter | holds |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    by_point: dict[tuple[str, float], dict[str, dict[str, float]]] = {}
    for p in metrics["sensitivity"]["points"]:
        by_point.setdefault((p["field"], p["value"]), {})[p["estimator"]] = p
    for (field, value), ps in by_point.items():
        e, d = ps["euler"], ps["differentiator"]
        ok = e["deflection_ratio"] > VIBRATION_RATIO and d["deflection_ratio"] > VIBRATION_RATIO
        lines.append(
            f"| {field} | {value:g} | {e['deflection_ratio']:.2f}x "
            f"| {d['deflection_ratio']:.2f}x "
            f"| {e.get('sliding_ratio', float('nan')):.2f}x / "
            f"{d.get('sliding_ratio', float('nan')):.2f}x "
            f"| {e.get('peak_ratio', float('nan')):.2f}x / "
            f"{d.get('peak_ratio', float('nan')):.2f}x "
            f"| {e['chatter_ratio']:.1f}x "
            f"| {d['chatter_ratio']:.1f}x | {'yes' if ok else 'no'} |"
        )
    return lines


def _table(title: str, text: str, rows: list[dict[str, Any]], keys: tuple[str, ...]) -> list[str]:
    lines = ["", f"## {title}", "", text, ""]
    lines.append(
        "| " + " | ".join(k for k in keys) + " | " + " | ".join(lb for _, lb in _METRICS[:4]) + " |"
    )
    lines.append("|" + "---|" * (len(keys) + 4))
    for r in rows:
        lines.append(
            "| "
            + " | ".join(f"{r[k]}" if not isinstance(r[k], float) else f"{r[k]:g}" for k in keys)
            + " | "
            + " | ".join(f"{float(r[k]):.3e}" for k, _ in _METRICS[:4])
            + " |"
        )
    return lines


def experiment_sections(metrics: dict[str, Any]) -> list[str]:
    """Sub-steps, the vibration map, (a) reduced gains, (b) high speed,
    (c) friction mismatch, (d) uneven edges; nothing for a missing study."""
    lines: list[str] = []
    if "substeps" in metrics:
        lines += _substeps(metrics["substeps"])
    if "sensitivity" in metrics and "vibration_measures" in metrics:
        lines += _sensitivity(metrics)
    if "reduced_gains" in metrics:
        lines += _table(
            "(a) Reduced gains",
            "Table 2's gains scaled by g (lambda g, kappa g^2, eps / g), flexible plant: "
            "where Euler and the differentiator stop vibrating, and the tracking error "
            "that costs (claim 6).",
            metrics["reduced_gains"]["rows"],
            ("estimator.kind", "gain_scale"),
        )
    if "high_speed" in metrics:
        hs = metrics["high_speed"]
        lines += _table(
            "(b) High speed",
            f"The Fig. 5 motion at amplitude {hs['amplitude']:g} rad, rigid plant, every "
            "estimator at its default (claim 7). An error of megaradians means the "
            "estimator diverged in closed loop at its default tuning.",
            hs["rows"],
            ("estimator.kind",),
        )
    if "mismatch" in metrics:
        lines += _table(
            "(c) Friction mismatch",
            "Plant friction (B, Fc, Fs) at 70, 100 and 130 % of Table 1, the controller's "
            "nominal kept on Table 1 (`nominal=FrictionConfig()`), with both terms, "
            "without the adaptive and without the robust term (claim 8).",
            metrics["mismatch"]["rows"],
            ("friction_scale", "controller.adaptive", "controller.robust"),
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
