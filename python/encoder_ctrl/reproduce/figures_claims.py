"""The figures of the verdicts, one function each: the claim-4 map and its
phase spread, the gain scan both ways (claim 6), the friction mismatch
(claim 8), the high-speed estimates (claim 7), the bound ratios against their
sharp values (claim 1), the window j(t) with the time at its cap (claims 10
and 12), the spectra of link deflection and torque (claim 4), and the
integrator study against its yardstick. Saved through
:func:`encoder_ctrl._plotting.save` (every axis labelled with its unit)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from encoder_ctrl._plotting import save, subplots
from encoder_ctrl.reproduce.claims import VIBRATION_RATIO, sharp_ratio
from encoder_ctrl.reproduce.measures import MODE_BAND, mode_band_vibration
from encoder_ctrl.simulation import SimResult

__all__ = [
    "CLAIM_FIGURES",
    "fig_bound_ratios",
    "fig_gain_scan",
    "fig_high_speed",
    "fig_integrator",
    "fig_mismatch",
    "fig_noise",
    "fig_spectra",
    "fig_vibration_map",
    "fig_window",
]

#: The files these functions write, in order.
CLAIM_FIGURES = (
    "claim4_vibration_map.png",
    "claim6_gain_scan.png",
    "claim8_friction_mismatch.png",
    "claim7_high_speed.png",
    "claim1_bound_ratios.png",
    "window_at_cap.png",
    "spectra.png",
    "integrator_study.png",
    "claim4_differentiator_noise.png",
)

_UNIT = {
    "plant.flexible.frequency_hz": "f [Hz]",
    "plant.flexible.damping_ratio": "zeta [1]",
    "plant.flexible.link_fraction": "beta [1]",
    "estimator.max_steps": "m [samples]",
    "estimator.cutoff_hz": "cut-off [Hz]",
}


def fig_vibration_map(
    out: Path,
    points: Sequence[Mapping[str, Any]],
    spread: Mapping[str, Sequence[float]],
    drive: Mapping[str, Any] | None = None,
) -> Path:
    """Claim 4: Euler's and the differentiator's deflection ratio against each
    field of the map, the 1.2 line, and the spread over encoder and ripple
    phases at the preset (shaded); ``drive``: the map under a drive model
    (``drive`` and ``points``, dashed; a point whose run failed is left
    out)."""
    fields = list(dict.fromkeys(p["field"] for p in points))
    measure = (
        "mode_band_ratio" if all("mode_band_ratio" in p for p in points) else "deflection_ratio"
    )
    fig, axes = subplots(1, len(fields), figsize=(3.2 * len(fields), 3.6), sharey=True)
    for ax, field in zip(np.atleast_1d(axes), fields):
        for i, kind in enumerate(("euler", "differentiator")):
            ps = [p for p in points if p["field"] == field and p["estimator"] == kind]
            x = [p["value"] for p in ps]
            ax.plot(x, [p[measure] for p in ps], "o-", color=f"C{i}", label=kind)
            if drive is not None:
                dp = [q for q in drive["points"] if q["field"] == field
                      and q["estimator"] == kind and not q.get("failed")]  # fmt: skip
                ax.plot([q["value"] for q in dp], [q["mode_band_ratio"] for q in dp], "s--",
                        color=f"C{i}", mfc="white", label=f"{kind}, {drive['drive']}")  # fmt: skip
            rs = spread.get(kind, [])
            preset = [p["value"] for p in ps if p.get("preset")]
            if rs and preset:
                ax.vlines(preset[0], min(rs), max(rs), color=f"C{i}", lw=6, alpha=0.3)
        ax.axhline(VIBRATION_RATIO, color="k", ls="--", lw=0.8)
        values = sorted({float(p["value"]) for p in points if p["field"] == field})
        ax.set_xscale("log")
        ax.set_xticks(values, [f"{v:g}" for v in values])
        ax.minorticks_off()
        ax.set(xlabel=_UNIT.get(field, field))
    np.atleast_1d(axes)[0].set_ylabel(
        ("mode-band vibration" if measure == "mode_band_ratio" else "link deflection")
        + " / backward's [1]"
    )
    np.atleast_1d(axes)[0].legend(fontsize=7)
    fig.suptitle(
        f"Claim 4 - vibration map (black dashed: the {VIBRATION_RATIO} line; bars: spread over "
        "encoder and ripple phase at the preset"
        + ("" if drive is None else f"; hollow squares: with {drive['drive']}")
        + ")"
    )
    return save(fig, out / CLAIM_FIGURES[0])


def _null_locator() -> Any:
    from matplotlib.ticker import NullLocator

    return NullLocator()


def _gain_panel(ax: Any, rows: Sequence[Mapping[str, Any]], title: str) -> None:
    """One drive's gain scan: each estimator's measure against g, the calm
    line (1.2x the backward run at g = 1, when it completed), failed runs x
    at the top, stuck runs hollow."""
    ok_rows = [r for r in rows if not r.get("failed")]
    key = (
        "mode_band_vibration"
        if ok_rows and all(r.get("mode_band_vibration") is not None for r in ok_rows)
        else "rms_link_deflection"
    )
    ref = next(
        (r for r in ok_rows if r["estimator.kind"] == "backward" and r["gain_scale"] == 1.0), None
    )
    moving = [float(r[key]) for r in ok_rows if r[key] > 0]
    top = max(moving, default=1e-6) * 2
    bottom = min(moving, default=1e-6) / 2
    for i, kind in enumerate(dict.fromkeys(r["estimator.kind"] for r in rows)):
        own = sorted(
            (r for r in rows if r["estimator.kind"] == kind), key=lambda r: r["gain_scale"]
        )
        ok = [r for r in own if not r.get("failed")]
        stuck = [r for r in ok if r.get("fraction_stuck", 0.0) >= 0.99 or r[key] <= 0]
        line = [r for r in ok if r not in stuck]
        ax.plot([r["gain_scale"] for r in line], [r[key] * 1e6 for r in line],
                "o-", color=f"C{i}", label=kind)  # fmt: skip
        low = [max(r[key], bottom) * 1e6 for r in stuck]
        ax.plot([r["gain_scale"] for r in stuck], low, "o", mfc="white", color=f"C{i}")
        bad = [r for r in own if r.get("failed")]
        ax.plot([r["gain_scale"] for r in bad], [top * 1e6] * len(bad), "x", color=f"C{i}", ms=9)
    scales = sorted({float(r["gain_scale"]) for r in rows})
    if ref is not None:
        ax.axhline(VIBRATION_RATIO * ref[key] * 1e6, color="k", ls="--", lw=0.8,
                   label="calm line")  # fmt: skip
    ax.set(xscale="log", yscale="log", xlabel="gain scale g [1]",
           ylabel=("mode-band vibration, sliding" if key == "mode_band_vibration"
                   else "RMS link deflection") + " [urad]", title=title)  # fmt: skip
    ax.set_xticks(scales, [f"{g:g}" for g in scales])
    ax.xaxis.set_minor_locator(_null_locator())
    ax.legend(fontsize=6)


def fig_gain_scan(
    out: Path,
    rows: Sequence[Mapping[str, Any]],
    drives: Sequence[Mapping[str, Any]] | None = None,
) -> Path:
    """Claim 6: each estimator's link vibration against the gain scale g,
    down and up, with the calm line (1.2x the backward estimator's at g = 1),
    with an ideal drive and (``drives``: rows with ``drive`` and ``rows``)
    under each drive model, one panel each; failed runs marked x at the
    top, runs stuck all the time hollow."""
    panels = [("ideal drive", rows)] + [
        (str(d["drive"]), d["rows"])
        for d in drives or ()
        if not (d.get("delay_steps", 0) == 0 and d.get("torque_bandwidth_hz") is None)
    ]
    cols = min(len(panels), 3)
    nrows = -(-len(panels) // cols)
    fig, axes = subplots(nrows, cols, figsize=(5.2 * cols, 4.2 * nrows), squeeze=False)
    flat = list(axes.ravel())
    for ax, (title, panel) in zip(flat, panels):
        _gain_panel(ax, panel, title)
    for ax in flat[len(panels) :]:
        ax.set_axis_off()
    fig.suptitle(
        "Claim 6 - gains scaled down and up, per drive (x: run failed or not run above a "
        "failure; hollow, at the bottom: stuck all the time)"
    )
    return save(fig, out / CLAIM_FIGURES[1])


def fig_mismatch(out: Path, rows: Sequence[Mapping[str, Any]]) -> Path:
    """Claim 8: RMS tracking error per friction scale for each set of terms."""
    fig, ax = subplots(figsize=(8, 4.5))
    scales = sorted({r["friction_scale"] for r in rows})

    def label(r: Mapping[str, Any]) -> str:
        if not r["controller.adaptive"] and not r["controller.robust"]:
            return "neither"
        if r.get("controller.nonparametric_bound") == 0.0:
            return "no u_u (rho = 0)"
        if not r["controller.adaptive"]:
            return "no adaptive"
        return "no robust" if not r["controller.robust"] else "every term"

    sets = list(dict.fromkeys(label(r) for r in rows))
    width = 0.8 / len(sets)
    for i, name in enumerate(sets):
        ys = []
        for s in scales:
            r = next(r for r in rows if r["friction_scale"] == s and label(r) == name)
            ys.append(np.nan if r.get("failed") else r["rms_error_rad"] * 1e6)
        ax.bar(np.arange(len(scales)) + i * width, ys, width, label=name)
    ax.set_xticks(np.arange(len(scales)) + 0.4 - width / 2, [f"{100 * s:.0f} %" for s in scales])
    ax.set(xlabel="plant friction / Table 1 [%]", ylabel="RMS tracking error [urad]",
           title="Claim 8 (project-derived) - friction mismatch, terms switched off")  # fmt: skip
    ax.legend(fontsize=7)
    return save(fig, out / CLAIM_FIGURES[2])


def fig_high_speed(out: Path, series: Mapping[str, Any]) -> Path:
    """Claim 7: the backward estimator and the differentiator on the fast
    motion against the true mean velocity, open loop, over 1 s, and the
    errors."""
    t = series["t"]
    sel = (t >= 0.5) & (t <= 1.5)
    fig, (a1, a2) = subplots(2, 1, figsize=(9, 6), sharex=True)
    a1.plot(t[sel], series["truth"][sel], color="0.6", lw=2, label="true mean velocity")
    for name in ("differentiator", "backward"):
        a1.plot(t[sel], series[name][sel], lw=0.8, label=name)
        a2.plot(t[sel], (series[name] - series["truth"])[sel] * 1e3, lw=0.6, label=name)
    a1.set(ylabel="velocity [rad/s]", title="Claim 7 - high speed, open loop (0.5-1.5 s)")
    a2.set(xlabel="time [s]", ylabel="estimation error [mrad/s]")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    return save(fig, out / CLAIM_FIGURES[3])


def fig_bound_ratios(
    out: Path, bound: Mapping[str, float], uneven: Mapping[str, Mapping[str, Any]]
) -> Path:
    """Claim 1: the largest |vbar - vhat| over 2R/(jT) for ideal and uneven
    edges, beside the sharp value (1 + 2 tol)/2 of each."""
    tols = [0.0] + [float(u["edge_tolerance"]) for u in uneven.values()]
    worst = [bound["max_error_over_bound"]] + [
        float(u["ideal_bound"]["max_error_over_bound"]) for u in uneven.values()
    ]
    fig, ax = subplots(figsize=(6.5, 4))
    x = np.arange(len(tols))
    ax.bar(x, worst, 0.5, label="largest error / 2R/(jT)")
    ax.plot(x, [sharp_ratio(t) for t in tols], "k_", ms=40, mew=2, label="(1 + 2 tol)/2")
    ax.axhline(1.0, color="r", ls=":", lw=0.8, label="the bound 2R/(jT)")
    ax.set_xticks(x, [f"{t:g}" for t in tols])
    ax.set(xlabel="edge tolerance [counts]", ylabel="error / 2R/(jT) [1]",
           title="Claim 1 - eq. 6 and its sharp value")  # fmt: skip
    ax.legend(fontsize=7)
    return save(fig, out / CLAIM_FIGURES[4])


def fig_window(out: Path, paper: SimResult, max_steps: int) -> Path:
    """The backward window j(t) of the paper run, its cap m, the reversals."""
    fig, ax = subplots(figsize=(9, 3.8))
    j = np.asarray(paper.window)
    ax.plot(paper.t, j, lw=0.6)
    ax.axhline(max_steps, color="r", ls="--", lw=0.8, label=f"cap m = {max_steps}")
    rev = np.flatnonzero(np.diff(np.sign(paper.ref_velocity)) != 0)
    for i in rev:
        ax.axvline(paper.t[i], color="k", ls=":", lw=0.6)
    ax.set(xlabel="time [s]", ylabel="window j [samples]",
           title=f"Window of the paper run: at its cap {100 * np.mean(j >= max_steps):.0f} % "
           "of the time (dotted: reversals)")  # fmt: skip
    ax.legend(fontsize=7)
    return save(fig, out / CLAIM_FIGURES[5])


def fig_spectra(out: Path, vib: Mapping[str, SimResult], mode_hz: float) -> Path:
    """Welch spectra of the link deflection and the torque in the vibration
    runs, the flexible mode's frequency marked and the band of the mode-band
    measure (:data:`~encoder_ctrl.reproduce.measures.MODE_BAND` times the
    mode) shaded; each run's measure (the band's RMS during sliding) in the
    legend."""
    from scipy.signal import welch

    lo, hi = MODE_BAND[0] * mode_hz, MODE_BAND[1] * mode_hz
    fig, (a1, a2) = subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for name in ("backward", "euler", "differentiator"):
        r = vib[name]
        fs = 1 / r.period
        band = mode_band_vibration(r, mode_hz)
        f, p = welch(r.link_position - r.position, fs=fs, nperseg=1024)
        a1.loglog(f[1:], p[1:], lw=0.8, label=f"{name} (mode band, sliding: {band * 1e6:.2f} urad)")
        f, p = welch(r.torque, fs=fs, nperseg=1024)
        a2.loglog(f[1:], p[1:], lw=0.8, label=name)
    for a in (a1, a2):
        a.axvspan(lo, hi, color="0.9", zorder=0)
        a.axvline(mode_hz, color="k", ls=":", lw=0.8)
    a1.set(ylabel="deflection PSD [rad^2/Hz]",
           title=f"Spectra of the vibration runs (dotted: the mode, {mode_hz:g} Hz;\n"
           f"shaded: the mode-band measure's band, {lo:g}-{hi:g} Hz)")  # fmt: skip
    a2.set(xlabel="frequency [Hz]", ylabel="torque PSD [N^2 m^2/Hz]")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    return save(fig, out / CLAIM_FIGURES[6])


def fig_integrator(out: Path, check: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]) -> Path:
    """RMS error of each RK4 run beside the Taylor runs over encoder phase."""
    plants = list(dict.fromkeys(r["plant"] for r in rows))
    fig, axes = subplots(1, len(plants), figsize=(5 * len(plants), 4))
    for ax, plant in zip(np.atleast_1d(axes), plants):
        taylor = [r["rms_error_counts"] for r in rows if r["plant"] == plant
                  and r["integrator"] == "taylor"]  # fmt: skip
        ax.axhspan(min(taylor), max(taylor), color="0.85", label="Taylor over encoder phase")
        own = [c for c in check["rows"] if c["plant"] == plant]
        ax.plot(range(len(own)), [c["rms_error_counts"] for c in own], "o")
        ax.set_xticks(range(len(own)), [c["integrator"] for c in own])
        ax.set(xlabel="integrator [sub-steps]", ylabel="RMS error [counts]", title=plant)
        ax.legend(fontsize=7)
    fig.suptitle("Integrator study: RK4 against the encoder-phase yardstick")
    return save(fig, out / CLAIM_FIGURES[7])


def fig_noise(out: Path, noise: Mapping[str, Any]) -> Path:
    """Claim 4 with noise on the differentiator's output: its mode-band ratio
    to the backward estimator's against the noise level, per drive, the
    spread over seeds as error bars, the 1.2 line; a failed level is left
    out."""
    fig, ax = subplots(figsize=(7, 4.2))
    for i, d in enumerate(noise["drives"]):
        rows = [r for r in d["rows"] if r.get("ratios") and not r.get("failed")]
        x = np.array([max(r["noise"], 1e-5) * 1e3 for r in rows])
        mid = np.array([float(np.median(r["ratios"])) for r in rows])
        lo = mid - np.array([min(r["ratios"]) for r in rows])
        hi = np.array([max(r["ratios"]) for r in rows]) - mid
        ax.errorbar(x, mid, yerr=[lo, hi], fmt="o-", color=f"C{i}", capsize=3, label=d["drive"])
    ax.axhline(VIBRATION_RATIO, color="k", ls="--", lw=0.8, label=f"{VIBRATION_RATIO} line")
    ax.set(xscale="log", xlabel="noise on the differentiator's output [mrad/s] (0 at 0.01)",
           ylabel="mode-band vibration / backward's [1]",
           title=f"Claim 4 - differentiator output noise ({noise['seeds']} seeds)")  # fmt: skip
    ax.legend(fontsize=7)
    return save(fig, out / CLAIM_FIGURES[8])
