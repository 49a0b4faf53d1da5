"""The comparison's figures, one function each, saved through
:func:`encoder_ctrl._plotting.save` (which refuses an axis label without a
unit; the figures are drawn without pyplot)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from encoder_ctrl._plotting import palette, save, subplots
from encoder_ctrl.comparison.catalog import CATALOG

__all__ = ["FIGURES", "LOG_FIGURES", "fig_frequency_response", "fig_log", "fig_pareto", "fig_time"]

#: Figures of a comparison on the known motions.
FIGURES = ("pareto.png", "frequency_response.png", "time.png")
#: Figures of a comparison on real logs.
LOG_FIGURES = ("pareto_log.png", "time_log.png")

_MRAD = 1e3


def fig_pareto(
    out: Path,
    sweeps: Mapping[str, Any],
    tunings: Mapping[str, Any],
    targets_s: Sequence[float],
    name: str = FIGURES[0],
    xlabel: str = "delay on the paper motion [ms]",
    title: str = "Noise against delay, every tuning (lines: each estimator's Pareto front)",
    floor: float | None = None,
) -> Path:
    """Noise against delay of every swept tuning; each estimator's Pareto
    front as a line, its stated tuning ringed, the compared delays dotted,
    and (``floor``) the noise of the truth itself, below which no faithful
    estimate can go."""
    fig, ax = subplots(figsize=(9, 5.5))
    colors = palette(list(sweeps))
    for est, s in sweeps.items():
        pts = s["points"]
        d = np.array([p["delay_s"] for p in pts]) * 1e3
        n = np.array([p["noise"] for p in pts])
        c = colors[est]
        ax.scatter(d, n, s=10, color=c, alpha=0.35)
        front = s["front"]
        ax.plot(d[front], n[front], "-o", ms=3, color=c, label=CATALOG[est].label)
        if est in tunings:
            t = tunings[est]
            ax.scatter([t["delay_s"] * 1e3], [t["noise"]], s=90, facecolors="none", edgecolors=c)
    for x in targets_s:
        ax.axvline(x * 1e3, color="0.5", ls=":", lw=0.8)
    if floor is not None:
        ax.axhline(floor, color="0.3", ls="--", lw=0.8, label="the truth's own change")
    ax.set_yscale("log")
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlim(left=0.0)
    ax.set(xlabel=xlabel, ylabel="noise: RMS sample-to-sample change [rad/s]", title=title)
    ax.legend(fontsize=7)
    return save(fig, out / name)


def fig_frequency_response(out: Path, response: Mapping[str, Any]) -> Path:
    """Gain against the ideal derivative and phase lag of each estimator at
    its stated tuning: analytic lines (the linear ones), measured markers."""
    fig, (a1, a2) = subplots(2, 1, figsize=(9, 7), sharex=True)
    colors = palette(list(response["estimators"]))
    grids = {
        "analytic": np.asarray(response["analytic_frequencies_hz"]),
        "measured": np.asarray(response["frequencies_hz"]),
    }
    for est, r in response["estimators"].items():
        c = colors[est]
        for key, style in (("analytic", "-"), ("measured", "o")):
            h = r.get(key)
            if h is None:
                continue
            f = grids[key]
            h = np.asarray(h[0]) + 1j * np.asarray(h[1])
            ideal = 2j * np.pi * f
            label = CATALOG[est].label if key == "measured" else None
            lag = -np.degrees(np.unwrap(np.angle(h / ideal)))
            a1.semilogx(f, np.maximum(np.abs(h / ideal), 1e-4), style, color=c, ms=3, label=label)
            a2.semilogx(f, lag, style, color=c, ms=3)
    a1.set(ylabel="gain over the ideal derivative [1]", title="Frequency response, stated tunings")
    a1.set_yscale("log")
    a1.set_ylim(1e-4, 2.0)
    a2.set(xlabel="frequency [Hz]", ylabel="phase lag behind the derivative [deg]")
    a1.legend(fontsize=7)
    return save(fig, out / FIGURES[1])


def fig_time(out: Path, t: Any, truth: Any, estimates: Mapping[str, Any], seconds: float) -> Path:
    """The estimates at the stated tunings against the truth on the paper motion."""
    fig, ax = subplots(figsize=(10, 5))
    sel = t <= seconds
    colors = palette(list(estimates))
    for est, v in estimates.items():  # Euler's jumps of one v_R would hide the rest: faint
        faint = est == "euler"
        ax.plot(
            t[sel],
            v[sel] * _MRAD,
            lw=0.5 if faint else 0.9,
            alpha=0.25 if faint else 1.0,
            color=colors[est],
            label=CATALOG[est].label,
        )
    ax.plot(t[sel], truth[sel] * _MRAD, color="k", lw=1.2, ls="--", label="true mean velocity")
    top = 1.3 * float(np.max(np.abs(truth[sel]))) * _MRAD
    ax.set_ylim(-top, top)
    ax.set(
        xlabel="time [s]",
        ylabel="velocity [mrad/s]",
        title="The paper motion: each estimator at its stated tuning",
    )
    ax.legend(fontsize=7, ncol=2)
    return save(fig, out / FIGURES[2])


def fig_log(out: Path, t: Any, reference: Any, estimates: Mapping[str, Any], title: str) -> Path:
    """The estimates on a real log against the smoothed reference (not a truth)."""
    fig, ax = subplots(figsize=(10, 5))
    colors = palette(list(estimates))
    for est, v in estimates.items():
        faint = est == "euler"
        ax.plot(
            t, v, lw=0.5 if faint else 0.8, alpha=0.4 if faint else 1.0, color=colors[est],
            label=CATALOG[est].label,
        )  # fmt: skip
    ax.plot(t, reference, color="k", lw=1.2, ls="--", label="smoothed reference (Savitzky-Golay)")
    ax.set(xlabel="time [s]", ylabel="velocity [rad/s]", title=title)
    ax.legend(fontsize=7, ncol=2)
    return save(fig, out / LOG_FIGURES[1])
