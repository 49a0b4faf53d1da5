"""The reproduction's figures, one function each, all saved through
:func:`encoder_ctrl._plotting.save` (drawn without pyplot; matplotlib is
imported only when a figure is drawn)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from encoder_ctrl._plotting import save, subplots
from encoder_ctrl.preset import PAPER
from encoder_ctrl.reproduce.figures_claims import (
    CLAIM_FIGURES,
    fig_bound_ratios,
    fig_gain_scan,
    fig_high_speed,
    fig_integrator,
    fig_mismatch,
    fig_noise,
    fig_spectra,
    fig_vibration_map,
    fig_window,
)
from encoder_ctrl.reproduce.lugre_study import LUGRE_FIGURE
from encoder_ctrl.reproduce.measures import Array
from encoder_ctrl.simulation import SimResult

__all__ = [
    "FIGURES",
    "fig_delay_vs_speed",
    "fig_identification",
    "fig3_velocity_estimation",
    "fig4_relative_accuracy",
    "fig5_reference",
    "fig6_tracking_error",
    "fig7_velocity_during_tracking",
    "fig_vibration",
    "write_figures",
]

#: Figure files written into the output directory.
FIGURES = (
    "fig3_velocity_estimation.png",
    "fig4_relative_accuracy.png",
    "fig5_reference.png",
    "fig6_tracking_error.png",
    "fig7_velocity_during_tracking.png",
    "vibration.png",
    "delay_vs_speed.png",
    "identification_stribeck.png",
    *CLAIM_FIGURES,
    LUGRE_FIGURE,
)

_MRAD = 1e3


def fig3_velocity_estimation(out: Path, estimation: Mapping[str, Any]) -> Path:
    """The estimators at slow motion against the true mean velocity (first 2 s)."""
    fig, ax = subplots(figsize=(9, 6))
    tm = estimation["t"]
    sel = tm <= min(2.0, tm[-1])
    ax.plot(
        tm[sel],
        estimation["truth"][sel] * _MRAD,
        color="0.6",
        lw=2,
        label="true mean velocity over the last period (laser calibrator)",
    )
    for name, lw, alpha in (
        ("euler", 0.4, 0.5),
        ("differentiator", 0.6, 0.8),
        ("foaw", 0.9, 0.9),
        ("kalman", 0.9, 0.9),
        ("backward", 1.5, 1),
    ):
        if name not in estimation["estimates"]:
            continue
        s = estimation["summary"][name]
        ax.plot(
            tm[sel],
            estimation["estimates"][name][sel] * _MRAD,
            lw=lw,
            alpha=alpha,
            label=f"{name} (delay {s['delay_s'] * 1e3:.1f} ms, "
            f"noise {s['noise'] * 1e6:.1f} urad/s per sample)",
        )
    ax.set(
        xlabel="time [s]",
        ylabel="velocity [mrad/s]",
        title="Fig. 3 - slow-motion velocity estimation (the Fig. 5 motion, 1,024,000 ppr; "
        "the first 2 s)",
    )
    # Below the axes, out of the data.
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2)
    return save(fig, out / FIGURES[0])


def fig4_relative_accuracy(out: Path, rel: Mapping[str, Any]) -> Path:
    """The backward estimator at each relative accuracy, one panel per r."""
    rows = rel["summary"]
    fig, axes = subplots(len(rows), 1, figsize=(10, 8), sharex=True)
    tm = rel["t"]
    for ax, row in zip(axes, rows):
        r = row["rel_accuracy"]
        ax.plot(tm, rel["truth"] * _MRAD, color="0.6", lw=2, label="true velocity")
        ax.plot(tm, rel["estimates"][r] * _MRAD, lw=1, label=f"backward, r = {100 * r:g} %")
        ax.set_ylabel("[mrad/s]")
        ax.text(
            1.01,
            0.5,
            f"s = {row['min_pulses']}\ndelay {row['delay_s'] * 1e3:.1f} ms\n"
            f"noise {row['noise'] * 1e6:.2f}\n"
            f"({row.get('noise_without_reversal_jumps', float('nan')) * 1e6:.2f}\n"
            "without the\nreversal jumps)\nurad/s per sample",
            transform=ax.transAxes,
            fontsize=8,
            va="center",
        )
        ax.legend(fontsize=7, loc="lower left")
    axes[0].set_title(
        "Fig. 4 - relative accuracy: smoother but later as r shrinks (m = 1000: at the "
        "preset's m = 200, r = 1 % is out of reach at these speeds)",
        fontsize=9,
    )
    axes[-1].set_xlabel("time [s]")
    return save(fig, out / FIGURES[1])


def fig5_reference(out: Path, paper: SimResult) -> Path:
    """The commanded position and velocity."""
    fig, (a1, a2) = subplots(2, 1, figsize=(8, 5), sharex=True)
    a1.plot(paper.t, paper.ref_position * _MRAD)
    a1.set(ylabel="position [mrad]", title="Fig. 5 - commanded position and velocity")
    a2.plot(paper.t, paper.ref_velocity * _MRAD)
    a2.set(xlabel="time [s]", ylabel="velocity [mrad/s]")
    return save(fig, out / FIGURES[2])


def fig6_tracking_error(out: Path, paper: SimResult) -> Path:
    """The position tracking error of the paper run, in urad and counts."""
    counts_per_rad = 1 / paper.resolution
    fig, ax = subplots(figsize=(8, 4))
    err = paper.position - paper.ref_position
    ax.plot(paper.t, err * 1e6, lw=0.8)
    ax.set(
        xlabel="time [s]",
        ylabel="tracking error [urad]",
        title="Fig. 6 - position tracking error (decomposition + backward)",
    )

    def to_counts(urad: Any) -> Any:
        return np.asarray(urad) * 1e-6 * counts_per_rad

    def to_urad(counts: Any) -> Any:
        return np.asarray(counts) / counts_per_rad * 1e6

    right = ax.secondary_yaxis("right", functions=(to_counts, to_urad))
    right.set_ylabel("[counts]")
    return save(fig, out / FIGURES[3])


def fig7_velocity_during_tracking(out: Path, paper: SimResult) -> Path:
    """Reference, true and estimated velocity of the paper run (reversals
    dotted, stuck samples shaded); below, a +-10 mrad/s zoom with the
    estimate drawn on top."""
    t = paper.t
    fig, (ax, zoom) = subplots(2, 1, figsize=(9, 7), sharex=True)
    period = 2 * np.pi / PAPER["reference_angular_frequency"]
    stuck = np.asarray(paper.stuck, dtype=bool)
    for a in (ax, zoom):
        a.plot(t, paper.velocity * _MRAD, color="0.6", lw=1.5, label="true velocity", zorder=1)
        a.plot(t, paper.ref_velocity * _MRAD, "k--", lw=1, label="reference velocity", zorder=2)
        a.plot(t, paper.velocity_estimate * _MRAD, "C0", lw=0.9, label="backward estimate",
               zorder=3)  # fmt: skip
        a.fill_between(t, 0, 1, where=stuck, color="C3", alpha=0.12, lw=0,
                       transform=a.get_xaxis_transform(), label="stuck")  # fmt: skip
        for k in range(1, int(t[-1] / (period / 2)) + 1):
            a.axvline(k * period / 2, color="r", lw=0.5, ls=":")
    ax.set(
        ylabel="velocity [mrad/s]",
        title=f"Fig. 7 - velocity during tracking (dotted: reversals; shaded: stuck, "
        f"{100 * np.mean(stuck):.0f} % of the time)",
    )
    ax.legend(fontsize=8, loc="upper right")
    zoom.set(xlabel="time [s]", ylabel="velocity [mrad/s]", ylim=(-10, 10),
             title="zoom to +-10 mrad/s")  # fmt: skip
    return save(fig, out / FIGURES[4])


def fig_vibration(
    out: Path, vib: Mapping[str, SimResult], ratios: Mapping[str, Mapping[str, float]] | None = None
) -> Path:
    """Tracking error, torque and link deflection of each vibration run, with
    the ratios to the backward estimator (whole run, sliding only, peak,
    chatter) printed in each column."""
    fig, axes = subplots(3, len(vib), figsize=(2.6 * len(vib) + 2, 7), sharex=True, sharey="row")
    for col, (name, r) in enumerate(vib.items()):
        axes[0, col].plot(r.t, (r.position - r.ref_position) * 1e6, lw=0.6)
        axes[1, col].plot(r.t, r.torque, lw=0.6)
        axes[2, col].plot(r.t, (r.link_position - r.position) * 1e6, lw=0.6)
        axes[0, col].set_title(name)
        axes[2, col].set_xlabel("time [s]")
        if ratios and name in ratios:
            rr = ratios[name]
            axes[0, col].set_title(
                f"{name}\nto backward: whole run {rr['whole_run']:.2f}x, "
                f"sliding {rr['sliding_only']:.2f}x\npeak {rr['peak']:.2f}x, "
                f"torque chatter {rr['torque_chatter']:.2f}x",
                fontsize=8,
            )
    axes[0, 0].set_ylabel("tracking error [urad]")
    axes[1, 0].set_ylabel("torque [N m]")
    axes[2, 0].set_ylabel("link deflection [urad]")
    fig.suptitle("Vibration - Table 2 gains on the flexible plant")
    return save(fig, out / FIGURES[5])


def fig_delay_vs_speed(out: Path, speed: Mapping[str, Any]) -> Path:
    """Measured delay against jT/2 and sR/(2v), log-log."""
    rows = speed["summary"]
    fig, ax = subplots(figsize=(7, 4.5))
    v: Array = np.array([r["speed"] for r in rows])
    ax.loglog(v * _MRAD, [r["measured_delay_s"] * 1e3 for r in rows], "o", label="measured")
    ax.loglog(
        v * _MRAD, [r["predicted_delay_s"] * 1e3 for r in rows], "-", label="jT/2 (mean window)"
    )
    s, R = PAPER["min_pulses"], 2 * np.pi / PAPER["pulses_per_rev"]
    ax.loglog(v * _MRAD, s * R / (2 * v) * 1e3, "--", lw=0.8, label="sR/(2v)")
    ax.set(
        xlabel="speed [mrad/s]",
        ylabel="delay [ms]",
        title="Delay of the backward estimator versus speed (s = 100)",
    )
    ax.legend(fontsize=8)
    return save(fig, out / FIGURES[6])


def fig_identification(out: Path, ident: Any) -> Path:
    """The Stribeck map identified from simulated experiments, data and fit."""
    from encoder_ctrl.identify.result import stribeck_figure

    fig = stribeck_figure(ident, "Identification - Table 1 from simulated experiments")
    return save(fig, out / FIGURES[7])


def write_figures(
    out: Path,
    paper: SimResult,
    estimation: Mapping[str, Any],
    rel: Mapping[str, Any],
    vib: Mapping[str, SimResult],
    speed: Mapping[str, Any],
    ident: Any = None,
    metrics: Mapping[str, Any] | None = None,
    high_speed_series: Mapping[str, Any] | None = None,
) -> list[Path]:
    """Every figure of :data:`FIGURES` into ``out``, in that order (the
    verdicts' figures when ``metrics`` carries their studies)."""
    m = metrics or {}
    claims: list[Path] = []
    if "sensitivity" in m and "vibration_spread" in m:
        claims.append(
            fig_vibration_map(
                out,
                m["sensitivity"]["points"],
                m["vibration_spread"]["ratios"],
                m.get("sensitivity_drive"),
            )
        )
    if "reduced_gains" in m:
        drives = m.get("gains_drives", {}).get("drives")
        claims.append(fig_gain_scan(out, m["reduced_gains"]["rows"], drives))
    if "mismatch" in m:
        claims.append(fig_mismatch(out, m["mismatch"]["rows"]))
    if high_speed_series is not None:
        claims.append(fig_high_speed(out, high_speed_series))
    if "bound_check" in m and "uneven_encoder" in m:
        claims.append(fig_bound_ratios(out, m["bound_check"], m["uneven_encoder"]))
    claims.append(fig_window(out, paper, PAPER["max_steps"]))
    if {"backward", "euler", "differentiator"} <= set(vib):
        claims.append(fig_spectra(out, vib, PAPER["flex_frequency_hz"]))
    if "integrator" in m:
        claims.append(fig_integrator(out, m["integrator"]["check"], m["integrator"]["rows"]))
    if "differentiator_noise" in m:
        claims.append(fig_noise(out, m["differentiator_noise"]))
    return [
        fig3_velocity_estimation(out, estimation),
        fig4_relative_accuracy(out, rel),
        fig5_reference(out, paper),
        fig6_tracking_error(out, paper),
        fig7_velocity_during_tracking(out, paper),
        fig_vibration(out, vib, (metrics or {}).get("vibration_measures")),
        fig_delay_vs_speed(out, speed),
        *([] if ident is None else [fig_identification(out, ident)]),
        *claims,
    ]
