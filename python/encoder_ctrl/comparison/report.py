"""The comparison's table as markdown (``compare.md``), rendered from the
results alone (the dictionary written to ``compare.json``)."""

from __future__ import annotations

from typing import Any

from encoder_ctrl.comparison.catalog import CATALOG
from encoder_ctrl.comparison.figures import FIGURES, LOG_FIGURES

__all__ = ["pareto_sentences", "render_markdown"]


def _e(x: float) -> str:
    return f"{x:.3e}"


def _ms(x: float) -> str:
    return f"{x * 1e3:.0f}"


def pareto_sentences(best_at: list[dict[str, Any]]) -> str:
    """The Pareto result in one sentence per compared delay (noise at exactly
    that delay, interpolated along each estimator's front)."""
    out = []
    for b in best_at:
        d = f"{b['delay_s'] * 1e3:.0f} ms"
        if b["best"] is None:
            out.append(f"No estimator reaches {d} of delay on the paper motion.")
            continue
        rows = b["estimators"]
        win = rows[b["best"]]["at_delay"]
        label = CATALOG[b["best"]].label
        if b["tied"]:
            names = ", ".join(CATALOG[n].label for n in b["tied"])
            text = (
                f"At {d} of delay on the paper motion {names} tie on noise (within 5 %, "
                f"{_e(win['noise'])} rad/s) and {label} has the lowest residual "
                f"({_e(win['residual'])} rad/s)"
            )
        else:
            text = (
                f"At {d} of delay on the paper motion the least noisy is {label} "
                f"({_e(win['noise'])} rad/s, residual {_e(win['residual'])} rad/s)"
            )
            if b["runner_up"] is not None:
                nxt = rows[b["runner_up"]]["at_delay"]
                text += (
                    f", {nxt['noise'] / win['noise']:.2f}x quieter than the next, "
                    f"{CATALOG[b['runner_up']].label}"
                )
        paper = rows.get("backward", {}).get("at_delay")
        if paper is not None and b["best"] != "backward":
            text += f"; the backward difference is {paper['noise'] / win['noise']:.1f}x noisier"
        out.append(text + ".")
    return " ".join(out)


def _joint_text(r: dict[str, Any]) -> str:
    """The joint the motions are scaled to, in words."""
    j = r.get("joint")
    if j is None:
        return "The paper's encoder (1,024,000 ppr) at 1 kHz"
    label = str(j["label"])
    text = label[0].upper() + label[1:]
    text += f" (one count per sample = {j['count_speed']:.4g} rad/s)"
    if j["top_speed"] != float("inf"):
        text += (
            f", top speed {j['top_speed']:.4g} rad/s and acceleration {j['max_accel']:.4g} "
            "rad/s^2 from half the torque limit (ramps beyond the top speed left out)"
        )
    return text


def _known(r: dict[str, Any]) -> list[str]:
    knobs = ", ".join(f"{n}: {CATALOG[n].knob}" for n in r["estimators"])
    lines = [
        "## Fair tuning: noise against delay on the paper motion",
        "",
        f"Each estimator's knob swept ({knobs}); measures of docs/method.rst against the "
        "true mean velocity over the last period, "
        f"delays in whole samples up to {r['pareto']['max_lag_s'] * 1e3:.0f} ms, "
        "noise = RMS sample-to-sample change. Figure: `pareto.png`.",
        "",
        f"**{r['pareto']['verdict']}**",
        "",
        f"The truth's own sample-to-sample change is {_e(r['pareto']['truth_noise'])} rad/s: "
        "no faithful estimate is quieter, so noises near it tie. Noise and residual at the "
        "delay are interpolated along each estimator's Pareto front; beside them, its least "
        "noisy swept tuning with at most that delay.",
        "",
        "| delay | estimator | noise at the delay [rad/s] | residual at the delay [rad/s] "
        "| swept tuning | its delay [ms] | its noise [rad/s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for b in r["pareto"]["best_at"]:

        def key(kv: tuple[str, Any]) -> float:
            a = kv[1]["at_delay"]
            return a["noise"] if a else float("inf")

        for name, e in sorted(b["estimators"].items(), key=key):
            a = e["at_delay"]
            at = f"{_e(a['noise'])} | {_e(a['residual'])}" if a else "not reached | -"
            lines.append(
                f"| {b['delay_s'] * 1e3:.0f} ms | {name} | {at} | {e['tuning']} "
                f"| {_ms(e['delay_s'])} | {_e(e['noise'])} |"
            )
    lines += [
        "",
        "## Stated tunings",
        "",
        f"{r['tuning_rule']}",
        "",
        "| estimator | tuning | delay [ms] | noise [rad/s] |",
        "|---|---|---|---|",
    ]
    for name, t in r["tunings"].items():
        lines.append(f"| {name} | {t['described']} | {_ms(t['delay_s'])} | {_e(t['noise'])} |")
    lines += [
        "",
        "## Open loop on known motions",
        "",
        f"{_joint_text(r)}; truth = true mean velocity over the last "
        "period. On the constant-speed ramps every lag fits equally, so no delay is given. "
        "Bound check: |vbar_j - vhat| <= 2R/(jT) at every sample, for the estimators that "
        "certify it.",
        "",
        "| motion | estimator | delay [ms] | residual [rad/s] | noise [rad/s] "
        "| RMS error at zero lag [rad/s] | bound check |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in r["open_loop"]:
        delay = _ms(row["delay_s"]) if row["lag_identifiable"] else "-"
        b = row.get("bound_check")
        bound = (
            f"{int(b['violations'])} violations in {int(b['samples'])} "
            f"(max {b['max_error_over_bound']:.2f} of the bound)"
            if b
            else "no bound"
        )
        lines.append(
            f"| {row['motion']} | {row['estimator']} | {delay} | {_e(row['residual'])} "
            f"| {_e(row['noise'])} | {_e(row['rms_error'])} | {bound} |"
        )
    lines += [
        "",
        "## Closed loop",
        "",
        f"{r.get('closed_loop_label', 'SimConfig.paper()')}, {r['closed_loop_duration_s']:g} s, "
        "the estimator replaced; each run twice: on the rigid joint (the plant without its "
        "flexible mode) and on the plant with "
        f"{r.get('closed_loop_flexible', 'the default FlexibleConfig()')}, where the link "
        "vibration is the RMS spring deflection (docs/method.rst).",
        "",
        "| estimator | tuning | rigid: RMS error [counts] | rigid: max error [counts] "
        "| rigid: torque chatter [N m] "
        "| flexible: RMS error [counts] | link vibration [rad] | flexible: chatter [N m] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in r["closed_loop"]:
        lines.append(
            f"| {c['estimator']} | {c['tuning']} | {c['rms_error_counts']:.2f} "
            f"| {c['max_error_counts']:.0f} | {c['torque_chatter']:.3f} "
            f"| {c['flexible_rms_error_counts']:.2f} | {_e(c['link_vibration'])} "
            f"| {c['flexible_torque_chatter']:.3f} |"
        )
    fr = r["frequency_response"]
    lines += ["", "## Frequency response", "", fr["note"] + ".", ""]
    for name, e in fr["estimators"].items():
        if e.get("max_error_vs_analytic") is not None:
            lines.append(
                f"* {name}: measured against its analytic transfer function, largest "
                f"relative difference {e['max_error_vs_analytic']:.1e}"
            )
    lines += ["", "## Figures", ""] + [f"![{f}]({f})" for f in FIGURES] + [""]
    return lines


def _logs(r: dict[str, Any]) -> list[str]:
    lines = [
        "## Real logs (no truth)",
        "",
        r["reference_note"],
        "",
        "| log | estimator | tuning | lag [samples] | within | noise [rad/s] "
        "| RMS difference from the reference [rad/s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for log in r["logs"]:
        for name, c in log["chosen"].items():
            lines.append(
                f"| {log['path'].rsplit('/', 1)[-1]} | {name} | {c['described']} "
                f"| {c['delay_samples']:.0f} | {'yes' if c['within'] else 'no'} "
                f"| {_e(c['noise'])} | {_e(c['rms_error'])} |"
            )
        lines.append(
            f"| {log['path'].rsplit('/', 1)[-1]} | (reference) | {log['reference']} | 0 | - "
            f"| {_e(log['reference_noise'])} | 0 |"
        )
    lines += ["", "## Figures", ""] + [f"![{f}]({f})" for f in LOG_FIGURES] + [""]
    return lines


def render_markdown(results: dict[str, Any]) -> str:
    """``compare.md``: the Pareto result, the tables and the figures."""
    head = [
        "# Velocity estimators side by side",
        "",
        f"Estimators: {', '.join(results['estimators'])}"
        + (" (--quick: shorter motions, thinner sweeps)" if results["quick"] else "")
        + f". Written in {results['elapsed_s']:.1f} s.",
        "",
    ]
    body = _known(results) if results["mode"] == "known" else _logs(results)
    return "\n".join(head + body)
