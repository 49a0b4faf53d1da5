"""The markdown report (``report.md``) and the summary printed at the end of a run.

Both are rendered from the metrics alone (the dictionary written to
``metrics.json``), so they say nothing the numbers do not.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from encoder_ctrl.preset import PAPER
from encoder_ctrl.reproduce.figures import FIGURES
from encoder_ctrl.reproduce.lugre_study import lugre_section
from encoder_ctrl.reproduce.report_experiments import experiment_sections, stick_slip_section
from encoder_ctrl.reproduce.studies import IDENT_RMS_RATIO

__all__ = ["render_report", "render_summary"]


def render_report(metrics: dict[str, Any]) -> str:
    """``report.md``: the runs, the estimator studies, each claim's verdict, the figures."""
    runs = metrics["runs"]
    lines = [
        "# Reproduction of Liu, Goldenberg & Zhang (2004), section 4, in simulation",
        "",
        "Paper preset (docs/method.rst, *The paper preset*), "
        f"{metrics['duration_s']:g} s runs at 1 kHz"
        + (" (--quick: shortened runs)" if metrics["quick"] else "")
        + ".",
        "",
        "## Runs",
        "",
        "| run | RMS error [counts] | max error [counts] | RMS error [rad] | max error [rad] "
        "| RMS velocity error [rad/s] | closed-loop delay [ms] | torque chatter [N m] "
        "| link vibration [rad] | time stuck | stick-slip transitions |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in runs.items():
        lines.append(
            f"| {name} | {r['rms_error_counts']:.2f} | {r['max_error_counts']:.1f} "
            f"| {r['rms_error_rad']:.3e} | {r['max_error_rad']:.3e} "
            f"| {r['rms_velocity_error']:.3e} | {r['delay_s'] * 1e3:.1f} "
            f"| {r['torque_chatter']:.3f} | {r['link_vibration']:.3e} "
            f"| {100 * r['time_stuck']:.1f} % | {r.get('stick_slip_transitions', 0):.0f} |"
        )
    lines += [
        "",
        "Torque chatter is the RMS torque step between control periods; link "
        "vibration the RMS spring deflection (0 on the rigid plant); the closed-loop "
        "delay the lag that best aligns the velocity estimate with the reference "
        "velocity (the true velocity in closed loop is a train of stick-slip bursts) - "
        "a different measure from Fig. 3's delay against the true velocity.",
        "",
        "## Velocity estimation at slow motion (Fig. 3)",
        "",
        "The Fig. 5 motion quantised by the 1,024,000-pulse encoder, open loop; the "
        "truth is the true mean velocity over the last period (the laser calibrator). "
        "Delay: the lag that best aligns estimate and truth; residual: the RMS "
        "difference left at that lag; noise: the RMS sample-to-sample change of the "
        "estimate. FOAW (end-fit, m = 200, delta = 1 count) and the Kalman filter (the "
        "preset's q, r = R^2/12) are the alternatives the paper names (docs/method.rst), at "
        "their configuration defaults; they run in the vibration experiment too "
        "(`encoder-ctrl compare` tunes every estimator fairly).",
        "",
        "| estimator | delay against the truth [ms] | noise [rad/s] "
        "| noise without the reversal jumps [rad/s] | residual [rad/s] | RMS error [rad/s] |",
        "|---|---|---|---|---|---|",
    ]
    for name, s in metrics["estimation"].items():
        lines.append(
            f"| {name} | {s['delay_s'] * 1e3:.1f} | {s['noise']:.3e} "
            f"| {s.get('noise_without_reversal_jumps', float('nan')):.3e} "
            f"| {s['residual']:.3e} | {s['rms_error']:.3e} |"
        )
    lines += [
        "",
        "## Relative accuracy (Fig. 4)",
        "",
        "The same slow motion against the true velocity, with m = 1000 so that the window "
        "can grow as r asks (at the preset's m = 200, r = 1 % needs more samples than the "
        "cap allows at these speeds).",
        "",
        "At each reversal the capped window restarts and the estimate jumps; the second "
        "noise column leaves out the largest step per reversal (claim 3 gives the jumps' "
        "share of the noise at each r).",
        "",
        "| r | s | mean window | delay against the truth [ms] | noise [rad/s] "
        "| noise without the reversal jumps [rad/s] | residual [rad/s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in metrics["relative_accuracy"]:
        lines.append(
            f"| {100 * r['rel_accuracy']:g} % | {r['min_pulses']} "
            f"| {r['mean_window']:.0f} | {r['delay_s'] * 1e3:.1f} "
            f"| {r['noise']:.3e} | {r.get('noise_without_reversal_jumps', float('nan')):.3e} "
            f"| {r['residual']:.3e} |"
        )
    lines += [
        "",
        "## Delay versus speed",
        "",
        "Open loop, so that the true velocity is known and smooth: constant-speed ramps "
        "with a 20 % velocity wobble at 0.5 Hz (without one a lag cannot be measured), "
        "quantised by the paper's encoder, backward estimator with s = 100, m = 1000. "
        "In closed loop the joint's true velocity is a train of stick-slip bursts.",
        "",
        "| speed [rad/s] | speed [v_R] | measured delay [ms] | jT/2 [ms] |",
        "|---|---|---|---|",
    ]
    for r in metrics["delay_vs_speed"]:
        lines.append(
            f"| {r['speed']:.3e} | {r['speed_in_vR']:g} "
            f"| {r['measured_delay_s'] * 1e3:.2f} | {r['predicted_delay_s'] * 1e3:.2f} |"
        )
    lines += stick_slip_section(metrics)
    lines += experiment_sections(metrics)
    lines += lugre_section(metrics.get("lugre"))
    lines += _identification_section(metrics.get("identification"))
    lines += ["", "## The paper's claims", ""]
    for c in metrics["claims"]:
        lines += [
            f"### ({c['id']}) {c['claim']}",
            "",
            f"Source: {c.get('source', 'project-derived')}.",
            "",
            f"Criterion: {c.get('criterion', 'see the evidence')}.",
            "",
            f"**Verdict: {c['verdict']}.** {c['evidence']}",
            "",
        ]
    lines += ["## Figures", ""] + [f"![{f}]({f})" for f in FIGURES] + [""]
    return "\n".join(lines)


_ID_LABELS = {
    "inertia": "M [kg m^2]",
    "viscous": "B [N m s/rad]",
    "coulomb": "Fc [N m]",
    "static": "Fs [N m]",
    "stribeck": "Ft [s^2/rad^2]",
}


def _identification_section(ident: dict[str, Any] | None) -> list[str]:
    """Table 1 fitted from simulated experiments, beside the paper's."""
    if ident is None:
        return []
    lines = [
        "",
        "## Identification (Table 1 from simulated experiments)",
        "",
        "The paper's plant, encoder and estimator: constant velocities at "
        f"{ident['speeds']} speeds kept in the fit of "
        f"{ident.get('speeds_commanded', ident['speeds'])} commanded (in both directions; a "
        "speed at which the loop did not hold a constant velocity is dropped) under a PD "
        "velocity "
        "loop, a ripple scan, torque steps and (in the full run) breakaway ramps "
        "(`encoder_ctrl.identify`), fitted by bounded robust least squares.",
        "",
        "| parameter | identified | standard error | Table 1 | relative error |",
        "|---|---|---|---|---|",
    ]
    for k, v in ident["fitted"].items():
        lines.append(
            f"| {_ID_LABELS.get(k, k)} | {v:.4g} | {ident['stderr'][k]:.2g} "
            f"| {ident['table_1'][k]:g} | {100 * ident['relative_error'][k]:+.2f} % |"
        )
    rip = ident.get("ripple")
    if rip is not None:
        lines += [
            "",
            f"Ripple: w = {rip['amplitude']:.3g} N m, L = {rip['period']:.4g} rad, "
            f"phi = {rip['phase']:.2f} rad (preset: {PAPER['ripple_amplitude']:g} N m, "
            f"{PAPER['ripple_period']:g} rad, {PAPER['ripple_phase']:g})"
            + ("" if rip["detected"] else " - not detected")
            + ".",
        ]
    lines += [
        "",
        f"The paper run with the identified nominal parameters: RMS error "
        f"{ident['rms_error_identified']:.3e} rad against {ident['rms_error_true']:.3e} rad "
        f"with Table 1 (ratio {ident['rms_ratio']:.3f}).",
    ]
    lines += [f"Warning: {w}" for w in ident.get("warnings", [])]
    lines += _robustness(ident.get("robustness"))
    return lines


def _robustness(rob: dict[str, Any] | None) -> list[str]:
    """The identification on noisy and miscalibrated data."""
    if rob is None:
        return []
    lines = [
        "",
        "The simulated data above is model-exact and noise-free, so its fit says little. "
        "The same data made less clean: torque noise on every measured torque (seeded "
        "trials) and a torque constant off by a few per cent.",
        "",
        f"**Verdict: {rob['verdict']}.** Criterion ({rob['criterion']}).",
        "",
        "| case | trials | "
        + " | ".join(_ID_LABELS[k] for k in _ID_LABELS)
        + " | closed-loop RMS / Table 1's |",
        "|---|---|" + "---|" * len(_ID_LABELS) + "---|",
    ]
    for r in rob["rows"]:
        cells = []
        for k in _ID_LABELS:
            p = r["params"].get(k)
            cells.append(
                "-"
                if p is None
                else f"{100 * p['min_error']:+.1f} to {100 * p['max_error']:+.1f} % "
                f"(spread {100 * p['spread']:.1f} %)"
            )
        fails = f"; {len(r['failed'])} fits refused" if r["failed"] else ""
        lines.append(
            f"| {r['case']} | {r['trials']}{fails} | "
            + " | ".join(cells)
            + f" | {r['rms_ratio_min']:.3f}-{r['rms_ratio_max']:.3f} |"
        )
    lugre = [r for r in rob["rows"] if "lugre" in r]
    if lugre:
        lines += [
            "",
            "**A plant whose friction is not eq. 13.** The LuGre rows identify the static "
            'model on the LuGre plant (kind `"lugre"`, docs/method.rst): its steady state '
            "is Table 1's map, but it has presliding and a breakaway that depends on how fast "
            "the torque rises, which eq. 13 has not. The closed-loop ratio is against the "
            "same loop on that plant with Table 1's static part as its nominal model.",
            "",
        ]
        for r in lugre:
            worst = max(r["params"].items(), key=lambda kv: abs(kv[1]["max_error"]), default=None)
            got = (
                "no fit"
                if worst is None
                else f"the largest error is {_ID_LABELS[worst[0]].split()[0]} "
                f"{100 * worst[1]['max_error']:+.1f} %"
            )
            kinds = _distinct_warnings(r.get("warnings", []))
            warned = (
                " The fit warns: " + " / ".join(kinds) if kinds else " The fit gives no warning."
            )
            lines.append(
                f"- {r['case']}: {got}; the closed loop with it is "
                f"{r['rms_ratio_max']:.3f}x the RMS error with Table 1 "
                f"({r['lugre']['rms_error_table_1'] * 1e6:.1f} urad)"
                + ("" if r["good"] else f", beyond the {IDENT_RMS_RATIO}x line")
                + "."
                + (
                    f" The fit's {r['lugre']['breakaway_note']}."
                    if r["lugre"].get("breakaway_note")
                    else ""
                )
                + warned
            )
        lines += ["", _lugre_summary(lugre)]
    return lines


def _distinct_warnings(said: list[str]) -> list[str]:
    """Each kind of warning once (messages that differ only in their numbers
    are one kind), without the function's name."""
    import re

    seen, out = set(), []
    for w in said:
        text = w.split(":", 1)[-1].strip()
        kind = re.sub(r"[-+0-9.e]+", "#", text)[:60]
        if kind not in seen:
            seen.add(kind)
            out.append(text)
    return out


def _lugre_summary(rows: list[dict[str, Any]]) -> str:
    """What the static identification gets on the LuGre plant, in one
    paragraph from the rows' numbers."""

    def span(rs: list[dict[str, Any]], keys: tuple[str, ...]) -> str:
        errs = [100 * r["params"][k]["max_error"] for r in rs for k in keys if k in r["params"]]
        return f"{min(errs):+.1f} to {max(errs):+.1f} %" if errs else "not fitted"

    ramps = [r for r in rows if r["lugre"].get("breakaway")]
    left_out = [r for r in ramps if r["lugre"].get("ramps_left_out")]
    every = [r for r in ramps if not r["lugre"].get("ramps_left_out")]
    steady = [r for r in rows if not r["lugre"].get("breakaway")]
    ratios = [r["rms_ratio_max"] for r in rows]
    text = "In short: "
    if steady:
        text += (
            "from the constant-velocity runs and the torque steps alone the static fit "
            f"recovers Table 1 (every parameter {span(steady, tuple(_ID_LABELS))}), since "
            "LuGre's steady state is eq. 13. "
        )
    if left_out:
        where = ", ".join(f"sigma0 = {r['lugre']['bristle_stiffness']:g}" for r in left_out)
        text += (
            f"With the breakaway ramps run too ({where} N m/rad), the fit leaves their "
            "breakaway torques out: the ramps show "
            "presliding creep (the joint leaves its count well below its breakaway, where "
            "eq. 13 would hold it still, and a ramp's breakaway falls with its rate), so they "
            "are no samples of eq. 13's Fc + Fs, and the fit is that of the other "
            f"experiments (every parameter {span(left_out, tuple(_ID_LABELS))}). "
        )
    if every:
        text += (
            "With the breakaway ramps it gets M, B and Fc within "
            f"{span(every, ('inertia', 'viscous', 'coulomb'))} but Fs "
            f"{span(every, ('static',))} and Ft {span(every, ('stribeck',))}: the ramps' "
            "breakaway torques are not eq. 13's Fc + Fs on this plant"
            + (
                ", and the fit flags parameters as poorly identified. "
                if all(any("poorly identified" in w for w in r["warnings"]) for r in every)
                else ". "
            )
        )
    return text + (
        f"The closed loop on the LuGre plant does not depend on it much: "
        f"{min(ratios):.3f}-{max(ratios):.3f}x the RMS error with Table 1's static part."
    )


def render_summary(metrics: dict[str, Any], out: Path) -> str:
    """The table of runs and the verdicts, printed when a run ends."""
    rows = [
        f"{'run':26s} {'RMS err':>9s} {'max err':>9s} {'chatter':>9s} {'link vib':>10s}",
        f"{'':26s} {'[counts]':>9s} {'[counts]':>9s} {'[N m]':>9s} {'[urad]':>10s}",
    ]
    for name, r in metrics["runs"].items():
        rows.append(
            f"{name:26s} {r['rms_error_counts']:9.2f} {r['max_error_counts']:9.1f} "
            f"{r['torque_chatter']:9.3f} {r['link_vibration'] * 1e6:10.3f}"
        )
    ident = metrics.get("identification")
    if ident is not None:
        worst = max(ident["relative_error"].items(), key=lambda kv: abs(kv[1]))
        rows.append(
            f"\nidentification: worst {worst[0]} {100 * worst[1]:+.2f} % against Table 1; "
            f"closed loop with it {ident['rms_ratio']:.3f} x the RMS error"
        )
    rows.append("")
    for c in metrics["claims"]:
        rows.append(f"claim ({c['id']}): {c['verdict']}")
    rows.append(
        f"\nwrote {out}/report.md, metrics.json and {len(FIGURES)} figures "
        f"in {metrics['elapsed_s']:.1f} s"
    )
    return "\n".join(rows)
