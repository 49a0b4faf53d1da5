"""Reproduce section 4 of the paper in simulation: figures, report, verdicts.

``encoder-ctrl reproduce [--out DIR] [--quick]`` runs, on the paper preset
(SPEC section 7):

* the paper's tracking experiment (decomposition controller + backward
  estimator, 8 s, 1 kHz) and, on its counts, the drive's differentiator and
  Euler (Fig. 3), and the backward estimator at r = 10, 5, 2, 1 % (Fig. 4);
* the reference (Fig. 5), tracking error (Fig. 6), velocity during tracking
  (Fig. 7);
* the vibration experiment: the same Table 2 gains with the backward
  estimator, Euler and the differentiator on the plant with the flexible mode;
* the estimator's delay at several constant speeds against ``jT/2``;
* a PD baseline (the same lambda-law without friction terms).

It writes PNG figures, ``report.md`` and ``metrics.json`` to DIR and returns
the metrics. Every verdict is computed from the runs; where the simulation
contradicts the paper the report says so, with the numbers.
"""

from __future__ import annotations

import dataclasses as dc
import json
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import numpy.typing as npt

from encoder_ctrl.encoder import Encoder
from encoder_ctrl.estimators import BackwardDifference, Differentiator, Euler
from encoder_ctrl.preset import PAPER
from encoder_ctrl.simulation import (
    ControllerConfig,
    EstimatorConfig,
    FlexibleConfig,
    SimConfig,
    SimResult,
    simulate,
)

__all__ = ["FIGURES", "RUN_FIELDS", "measure_delay", "reproduce", "roughness"]

Array = npt.NDArray[np.float64]

#: Figure files written into the output directory.
FIGURES = (
    "fig3_velocity_estimation.png",
    "fig4_relative_accuracy.png",
    "fig5_reference.png",
    "fig6_tracking_error.png",
    "fig7_velocity_during_tracking.png",
    "vibration.png",
    "delay_vs_speed.png",
)

#: Fields every run carries in ``metrics.json``.
RUN_FIELDS = (
    "rms_error_rad",
    "max_error_rad",
    "rms_error_counts",
    "max_error_counts",
    "rms_velocity_error",
    "delay_s",
    "torque_chatter",
    "link_vibration",
    "time_stuck",
)

REL_ACCURACIES = (0.10, 0.05, 0.02, 0.01)


def _rms(x: npt.ArrayLike) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def measure_delay(
    t: Array, estimate: Array, truth: Array, max_lag: float, period: float
) -> tuple[float, float]:
    """Delay of ``estimate`` behind ``truth`` and the residual that remains.

    The delay is the lag ``d`` in ``[0, max_lag]`` that minimises
    ``RMS(estimate(t) - truth(t - d))`` (truth interpolated linearly), found
    on a grid of ``period`` and refined on a grid of ``period / 20``, over the
    samples at least ``max_lag`` after the start; the residual is that
    minimum RMS [same unit as the velocities].
    """

    # Compare only where every lag tried has truth to look back on.
    valid = t >= t[0] + max_lag + period
    if np.count_nonzero(valid) < 10:
        valid = np.ones_like(t, dtype=bool)
    tv, ev = t[valid], estimate[valid]

    def cost(d: float) -> float:
        return _rms(ev - np.interp(tv - d, t, truth))

    coarse = np.arange(0.0, max_lag + period, period)
    best = coarse[int(np.argmin([cost(d) for d in coarse]))]
    fine = np.arange(max(0.0, best - period), best + period, period / 20)
    costs = [cost(d) for d in fine]
    i = int(np.argmin(costs))
    return float(fine[i]), float(costs[i])


def roughness(estimate: Array) -> float:
    """Noise of an estimate: the RMS of its sample-to-sample change [rad/s].

    What "smoother" means for a controller that differentiates nothing but
    feeds the estimate straight into the torque; unlike an error against the
    truth it does not mix in the lag or the window's averaging of a curving
    velocity (reported separately as the residual).
    """
    return _rms(np.diff(estimate)) if len(estimate) > 1 else 0.0


def _run_metrics(result: SimResult, settle: float) -> dict[str, float]:
    """The per-run figures of the report.

    The delay is that of the velocity estimate behind the reference velocity
    (after ``settle`` seconds): in closed loop the true velocity is a train
    of stick-slip bursts, while "the estimate follows the reference with a
    delay" is the paper's statement (section 4).
    """
    m = result.metrics()
    keep = result.t >= settle
    delay, _ = measure_delay(
        result.t[keep],
        result.velocity_estimate[keep],
        result.ref_velocity[keep],
        0.5,
        result.period,
    )
    deflection = result.link_position - result.position
    link_acc = np.diff(result.link_velocity) / result.period
    return {
        "rms_error_rad": m["rms_error_rad"],
        "max_error_rad": m["max_error_rad"],
        "rms_error_counts": m["rms_error_counts"],
        "max_error_counts": m["max_error_counts"],
        "rms_velocity_error": m["rms_velocity_error"],
        "delay_s": delay,
        "torque_chatter": m["rms_torque_step"],
        "link_vibration": _rms(deflection),
        "link_acceleration_rms": _rms(link_acc) if len(link_acc) else 0.0,
        "time_stuck": m["fraction_stuck"],
        "stick_slip_transitions": m["stick_slip_transitions"],
    }


def _bound_check(result: SimResult, min_pulses: int, max_steps: int) -> dict[str, float]:
    """eq. 6 at every sample of a backward-estimator run, from the true positions."""
    k = np.arange(1, len(result))
    j = result.window[1:]
    T, R = result.period, result.resolution
    vbar = (result.position[k] - result.position[k - j]) / (j * T)
    err = np.abs(vbar - result.velocity_estimate[1:])
    bound = 2 * R / (j * T)
    return {
        "samples": float(len(k)),
        "violations": float(np.count_nonzero(err > bound)),
        "max_error_over_bound": float(np.max(err / bound)),
    }


class _Progress:
    def __init__(self, total: int, enabled: bool) -> None:
        self.bar: Any = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="reproduce", unit="task", file=sys.stderr)

    def step(self, label: str, fn: Callable[[], Any]) -> Any:
        if self.bar is not None:
            self.bar.set_postfix_str(label)
        out = fn()
        if self.bar is not None:
            self.bar.update(1)
        return out

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def reproduce(
    out_dir: str | Path = "reproduction",
    *,
    quick: bool = False,
    progress: bool = True,
    stream: TextIO | None = None,
) -> dict[str, Any]:
    """Run the reproduction; write figures, ``report.md`` and ``metrics.json``.

    Parameters
    ----------
    out_dir : path
        Output directory (created).
    quick : bool
        Shorter runs through the same code paths (for tests and a first look).
    progress : bool
        Show a progress bar on standard error.
    stream : file, optional
        Where to print the summary table (default standard output; ``None``
        with ``progress=False`` still prints to standard output).
    """
    started = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    base = SimConfig.paper()
    duration = 2.5 if quick else base.duration
    base = base.replace(duration=duration)
    flexible_plant = dc.replace(base.plant, flexible=FlexibleConfig())
    speeds_in_vr = (0.5, 2.0, 8.0) if quick else (0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0)
    bar = _Progress(total=7, enabled=progress)
    try:
        paper = bar.step("paper run", lambda: simulate(base))
        vib = bar.step(
            "vibration runs",
            lambda: {
                kind: simulate(
                    base.replace(plant=flexible_plant, estimator=EstimatorConfig(kind=kind))
                )
                for kind in ("backward", "euler", "differentiator")
            },
        )
        pd_run = bar.step(
            "PD baseline", lambda: simulate(base.replace(controller=ControllerConfig(kind="pd")))
        )
        motion = _slow_motion(duration)
        estimation = bar.step("estimators at slow motion", lambda: _estimation(motion))
        rel = bar.step("relative accuracies", lambda: _relative_accuracy(motion))
        speed = bar.step(
            "delay versus speed", lambda: _delay_vs_speed(speeds_in_vr, 6.0 if quick else 20.0)
        )
        settle = 0.5
        runs = {
            "paper_backward": _run_metrics(paper, settle),
            "pd_baseline": _run_metrics(pd_run, settle),
            **{f"vibration_{k}": _run_metrics(r, settle) for k, r in vib.items()},
        }
        s, m = PAPER["min_pulses"], PAPER["max_steps"]
        bound = [_bound_check(r, s, m) for r in (paper, vib["backward"], pd_run)]
        bound_total = {
            "samples": sum(b["samples"] for b in bound),
            "violations": sum(b["violations"] for b in bound),
            "max_error_over_bound": max(b["max_error_over_bound"] for b in bound),
        }
        claims = _claims(runs, rel, speed, bound_total, estimation)
        metrics: dict[str, Any] = {
            "quick": quick,
            "duration_s": duration,
            "preset": dict(PAPER),
            "runs": runs,
            "estimation": estimation["summary"],
            "relative_accuracy": rel["summary"],
            "delay_vs_speed": speed["summary"],
            "bound_check": bound_total,
            "claims": claims,
        }
        bar.step("figures", lambda: _figures(out, paper, motion, estimation, rel, vib, speed))
    finally:
        bar.close()
    metrics["elapsed_s"] = time.perf_counter() - started
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=float) + "\n")
    (out / "report.md").write_text(_report(metrics))
    print(_summary(metrics, out), file=stream or sys.stdout)
    return metrics


# ------------------------------------------------------------------ studies


def _slow_motion(duration: float) -> dict[str, Array]:
    """The paper's slow motion (the Fig. 5 reference) quantised by the paper's
    encoder, open loop: a smooth motion whose true velocity is known."""
    enc = Encoder(PAPER["pulses_per_rev"])
    T = PAPER["period"]
    t = np.arange(int(round(duration / T)) + 1) * T
    a, w = PAPER["reference_amplitude"], PAPER["reference_angular_frequency"]
    q = a * (1 - np.cos(w * t))
    return {
        "t": t,
        "position": q,
        "velocity": a * w * np.sin(w * t),
        "count": enc.counts(q),
        "resolution": np.array(enc.resolution),
    }


def _estimation(motion: dict[str, Array]) -> dict[str, Any]:
    """Fig. 3: the estimators at slow motion against the "laser calibrator",
    the true mean velocity over the last period."""
    T, R = PAPER["period"], float(motion["resolution"])
    t, counts = motion["t"], motion["count"]
    truth = np.concatenate([[0.0], np.diff(motion["position"]) / T])
    est = {
        "backward": BackwardDifference(
            R, T, min_pulses=PAPER["min_pulses"], max_steps=PAPER["max_steps"]
        )
        .process(counts)
        .velocity,
        "differentiator": Differentiator(R, T, PAPER["differentiator_cutoff_hz"])
        .process(counts)
        .velocity,
        "euler": Euler(R, T).process(counts).velocity,
    }
    summary = {}
    for name, v in est.items():
        delay, residual = measure_delay(t, v, truth, 0.5, T)
        summary[name] = {
            "delay_s": delay,
            "noise": roughness(v),
            "residual": residual,
            "rms_error": _rms(v - truth),
        }
    return {"t": t, "truth": truth, "estimates": est, "summary": summary}


def _relative_accuracy(motion: dict[str, Array]) -> dict[str, Any]:
    """Fig. 4: the backward estimator at r = 10, 5, 2, 1 % at slow motion,
    m = 1000 so that the window can grow as r asks."""
    T, R = PAPER["period"], float(motion["resolution"])
    t, truth = motion["t"], motion["velocity"]
    out: dict[str, Any] = {"t": t, "truth": truth, "estimates": {}, "summary": []}
    for r in REL_ACCURACIES:
        est = BackwardDifference(R, T, rel_accuracy=r, max_steps=1000).process(motion["count"])
        delay, residual = measure_delay(t, est.velocity, truth, 1.0, T)
        out["estimates"][r] = est.velocity
        out["summary"].append(
            {
                "rel_accuracy": r,
                "min_pulses": est_min_pulses(r),
                "delay_s": delay,
                "noise": roughness(est.velocity),
                "residual": residual,
                "mean_window": float(np.mean(est.window)),
            }
        )
    return out


def est_min_pulses(rel_accuracy: float) -> int:
    """``s`` for ``r`` exactly as the estimator computes it."""
    return BackwardDifference(1.0, 1.0, rel_accuracy=rel_accuracy, max_steps=1).min_pulses


def _delay_vs_speed(speeds_in_vr: Iterable[float], duration: float) -> dict[str, Any]:
    """The estimator's delay at constant speeds (ramps with a 20 % velocity
    wobble at 0.5 Hz, so that a lag can be measured) against ``jT/2``."""
    enc = Encoder(PAPER["pulses_per_rev"])
    T, R = PAPER["period"], enc.resolution
    v_r = R / T
    rows = []
    n = int(round(duration / T))
    t = np.arange(n) * T
    w = 2 * np.pi * 0.5
    for mult in speeds_in_vr:
        v = mult * v_r
        q = v * t + 0.2 * v / w * np.sin(w * t)
        truth = v * (1 + 0.2 * np.cos(w * t))
        est = BackwardDifference(R, T, min_pulses=PAPER["min_pulses"], max_steps=1000).process(
            enc.counts(q)
        )
        keep = t >= 2.0
        delay, _ = measure_delay(t[keep], est.velocity[keep], truth[keep], 1.0, T)
        rows.append(
            {
                "speed": v,
                "speed_in_vR": mult,
                "measured_delay_s": delay,
                "predicted_delay_s": float(np.mean(est.window[keep])) * T / 2,
                "mean_window": float(np.mean(est.window[keep])),
                "noise": roughness(est.velocity[keep]),
            }
        )
    return {"summary": rows}


# ------------------------------------------------------------------- claims


def _claims(
    runs: dict[str, Any],
    rel: dict[str, Any],
    speed: dict[str, Any],
    bound: dict[str, float],
    estimation: dict[str, Any],
) -> list[dict[str, Any]]:
    claims = []
    # (1) the bound at every sample
    ok = bound["violations"] == 0
    claims.append(
        {
            "id": 1,
            "claim": "The absolute bound |vbar - vhat| <= 2R/(jT) holds at every sample.",
            "evidence": f"{int(bound['samples'])} samples of three closed-loop runs checked "
            f"against the true positions: {int(bound['violations'])} violations; the largest "
            f"error is {bound['max_error_over_bound']:.3f} of the bound.",
            "verdict": "holds" if ok else "does not hold",
        }
    )
    # (2) delay falls as speed rises
    rows = speed["summary"]
    delays = [r["measured_delay_s"] for r in rows]
    falling = all(a > b for a, b in zip(delays, delays[1:]))
    worst = max(
        abs(r["measured_delay_s"] - r["predicted_delay_s"]) / r["predicted_delay_s"] for r in rows
    )
    claims.append(
        {
            "id": 2,
            "claim": "The estimate's delay is longer at lower speed.",
            "evidence": "measured delay "
            + ", ".join(
                f"{r['measured_delay_s'] * 1e3:.1f} ms at {r['speed_in_vR']:g} v_R" for r in rows
            )
            + f"; within {100 * worst:.0f} % of jT/2 at every speed.",
            "verdict": "holds" if falling else "does not hold",
        }
    )
    # (3) smaller r: less noise, more delay
    rs = rel["summary"]
    noise_falls = all(a["noise"] > b["noise"] for a, b in zip(rs, rs[1:]))
    delay_rises = all(a["delay_s"] < b["delay_s"] for a, b in zip(rs, rs[1:]))
    claims.append(
        {
            "id": 3,
            "claim": "A smaller relative accuracy r gives a smoother estimate with a longer delay.",
            "evidence": "; ".join(
                f"r = {100 * r['rel_accuracy']:g} %: noise "
                f"{r['noise'] * 1e6:.2f} urad/s per sample, delay "
                f"{r['delay_s'] * 1e3:.1f} ms"
                for r in rs
            )
            + ". Noise is the RMS sample-to-sample change of the estimate; the "
            "residual error after the delay grows as r shrinks ("
            + ", ".join(f"{r['residual'] * 1e3:.2f}" for r in rs)
            + " mrad/s), since the longer window averages a curving velocity and "
            "caps at m near reversals.",
            "verdict": "holds"
            if noise_falls and delay_rises
            else ("partly holds" if noise_falls or delay_rises else "does not hold"),
        }
    )
    # (4) vibration with Euler and the differentiator
    b = runs["vibration_backward"]
    ratios = {
        k: runs[f"vibration_{k}"]["link_vibration"] / b["link_vibration"]
        for k in ("euler", "differentiator")
    }
    chatter = {
        k: runs[f"vibration_{k}"]["torque_chatter"] / b["torque_chatter"]
        for k in ("euler", "differentiator")
    }
    vibrates = {k: ratios[k] > 1.2 for k in ratios}
    verdict = (
        "holds"
        if all(vibrates.values())
        else "holds for Euler only"
        if vibrates["euler"]
        else "holds for the differentiator only"
        if vibrates["differentiator"]
        else "does not hold"
    )
    claims.append(
        {
            "id": 4,
            "claim": "With the Table 2 gains, Euler or the drive's differentiator instead of the "
            "backward estimator makes the arm vibrate.",
            "evidence": f"on the flexible plant (beta = {PAPER['link_fraction']}, "
            f"f = {PAPER['flex_frequency_hz']} Hz locked-rotor), link vibration "
            f"(RMS spring deflection) is {ratios['euler']:.2f}x the backward "
            f"estimator's with Euler and {ratios['differentiator']:.2f}x with the "
            f"differentiator; torque chatter {chatter['euler']:.1f}x and "
            f"{chatter['differentiator']:.1f}x. A ratio above 1.2 counts as vibrating.",
            "verdict": verdict,
        }
    )
    # (5) precise tracking despite friction >> inertial torque
    inertial = (
        PAPER["inertia"] * PAPER["reference_amplitude"] * PAPER["reference_angular_frequency"] ** 2
    )
    friction = PAPER["coulomb_friction"] + PAPER["static_friction"]
    ratio = friction / inertial
    p, pd = runs["paper_backward"], runs["pd_baseline"]
    span = 2 * PAPER["reference_amplitude"]
    precise = p["rms_error_rad"] < 0.02 * span and p["rms_error_rad"] < pd["rms_error_rad"] / 3
    claims.append(
        {
            "id": 5,
            "claim": "The decomposition controller with the backward estimator tracks precisely "
            "despite friction over a thousand times the inertial torque.",
            "evidence": f"breakaway friction {friction:.2f} N m is {ratio:.0f}x the peak inertial "
            f"torque {inertial * 1e3:.2f} mN m; RMS tracking error "
            f"{p['rms_error_counts']:.1f} counts ({p['rms_error_rad'] * 1e6:.1f} urad, "
            f"{100 * p['rms_error_rad'] / span:.2f} % of the motion's range), max "
            f"{p['max_error_counts']:.0f} counts, against {pd['rms_error_counts']:.1f} "
            f"counts RMS for the same law without friction terms. Precise means: RMS "
            f"below 2 % of the range and under a third of the PD baseline's.",
            "verdict": "holds" if precise and ratio > 1000 else "does not hold",
        }
    )
    return claims


# ------------------------------------------------------------------ figures


def _figures(
    out: Path,
    paper: SimResult,
    motion: dict[str, Array],
    estimation: dict[str, Any],
    rel: dict[str, Any],
    vib: dict[str, SimResult],
    speed: dict[str, Any],
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mrad = 1e3
    t = paper.t
    counts_per_rad = 1 / paper.resolution

    # Fig. 3
    fig, ax = plt.subplots(figsize=(9, 4.5))
    tm = motion["t"]
    sel = tm <= min(2.0, tm[-1])
    ax.plot(
        tm[sel],
        estimation["truth"][sel] * mrad,
        color="0.6",
        lw=2,
        label="true mean velocity over the last period (laser calibrator)",
    )
    for name, lw, alpha in (
        ("euler", 0.4, 0.5),
        ("differentiator", 0.6, 0.8),
        ("backward", 1.5, 1),
    ):
        s = estimation["summary"][name]
        ax.plot(
            tm[sel],
            estimation["estimates"][name][sel] * mrad,
            lw=lw,
            alpha=alpha,
            label=f"{name} (delay {s['delay_s'] * 1e3:.1f} ms, "
            f"noise {s['noise'] * 1e6:.1f} urad/s per sample)",
        )
    ax.set(
        xlabel="time [s]",
        ylabel="velocity [mrad/s]",
        title="Fig. 3 - slow-motion velocity estimation (the Fig. 5 motion, 1,024,000 ppr)",
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / FIGURES[0], dpi=110)
    plt.close(fig)

    # Fig. 4
    fig, axes = plt.subplots(len(REL_ACCURACIES), 1, figsize=(9, 8), sharex=True)
    for ax, row in zip(axes, rel["summary"]):
        r = row["rel_accuracy"]
        ax.plot(tm, rel["truth"] * mrad, color="0.6", lw=2, label="true velocity")
        ax.plot(tm, rel["estimates"][r] * mrad, lw=1, label=f"backward, r = {100 * r:g} %")
        ax.set_ylabel("[mrad/s]")
        ax.text(
            0.01,
            0.05,
            f"s = {row['min_pulses']}: delay {row['delay_s'] * 1e3:.1f} ms, "
            f"noise {row['noise'] * 1e6:.2f} urad/s per sample",
            transform=ax.transAxes,
            fontsize=8,
        )
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_title("Fig. 4 - relative accuracy: smoother but later as r shrinks (m = 1000)")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(out / FIGURES[1], dpi=110)
    plt.close(fig)

    # Fig. 5
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    a1.plot(t, paper.ref_position * mrad)
    a1.set(ylabel="position [mrad]", title="Fig. 5 - commanded position and velocity")
    a2.plot(t, paper.ref_velocity * mrad)
    a2.set(xlabel="time [s]", ylabel="velocity [mrad/s]")
    fig.tight_layout()
    fig.savefig(out / FIGURES[2], dpi=110)
    plt.close(fig)

    # Fig. 6
    fig, ax = plt.subplots(figsize=(8, 4))
    err = paper.position - paper.ref_position
    ax.plot(t, err * 1e6, lw=0.8)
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
    fig.tight_layout()
    fig.savefig(out / FIGURES[3], dpi=110)
    plt.close(fig)

    # Fig. 7
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, paper.velocity * mrad, color="0.6", lw=2, label="true velocity")
    ax.plot(t, paper.velocity_estimate * mrad, lw=0.8, label="backward estimate")
    period = 2 * np.pi / PAPER["reference_angular_frequency"]
    for k in range(1, int(t[-1] / (period / 2)) + 1):
        ax.axvline(k * period / 2, color="r", lw=0.5, ls=":")
    ax.set(
        xlabel="time [s]",
        ylabel="velocity [mrad/s]",
        title="Fig. 7 - estimated velocity during tracking (dotted: reversals)",
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / FIGURES[4], dpi=110)
    plt.close(fig)

    # Vibration
    fig, axes = plt.subplots(3, 3, figsize=(12, 7), sharex=True, sharey="row")
    for col, (name, r) in enumerate(vib.items()):
        axes[0, col].plot(r.t, (r.position - r.ref_position) * 1e6, lw=0.6)
        axes[1, col].plot(r.t, r.torque, lw=0.6)
        axes[2, col].plot(r.t, (r.link_position - r.position) * 1e6, lw=0.6)
        axes[0, col].set_title(name)
        axes[2, col].set_xlabel("time [s]")
    axes[0, 0].set_ylabel("tracking error [urad]")
    axes[1, 0].set_ylabel("torque [N m]")
    axes[2, 0].set_ylabel("link deflection [urad]")
    fig.suptitle("Vibration - Table 2 gains on the flexible plant")
    fig.tight_layout()
    fig.savefig(out / FIGURES[5], dpi=110)
    plt.close(fig)

    # Delay versus speed
    rows = speed["summary"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    v = np.array([r["speed"] for r in rows])
    ax.loglog(v * mrad, [r["measured_delay_s"] * 1e3 for r in rows], "o", label="measured")
    ax.loglog(
        v * mrad, [r["predicted_delay_s"] * 1e3 for r in rows], "-", label="jT/2 (mean window)"
    )
    s, R = PAPER["min_pulses"], 2 * np.pi / PAPER["pulses_per_rev"]
    ax.loglog(v * mrad, s * R / (2 * v) * 1e3, "--", lw=0.8, label="sR/(2v)")
    ax.set(
        xlabel="speed [mrad/s]",
        ylabel="delay [ms]",
        title="Delay of the backward estimator versus speed (s = 100)",
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / FIGURES[6], dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------- report


def _report(metrics: dict[str, Any]) -> str:
    runs = metrics["runs"]
    lines = [
        "# Reproduction of Liu, Goldenberg & Zhang (2004), section 4, in simulation",
        "",
        f"Paper preset (SPEC section 7), {metrics['duration_s']:g} s runs at 1 kHz"
        + (" (--quick: shortened runs)" if metrics["quick"] else "")
        + ".",
        "",
        "## Runs",
        "",
        "| run | RMS error [counts] | max error [counts] | RMS error [rad] | max error [rad] "
        "| RMS velocity error [rad/s] | delay [ms] | torque chatter [N m] "
        "| link vibration [rad] | time stuck |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in runs.items():
        lines.append(
            f"| {name} | {r['rms_error_counts']:.2f} | {r['max_error_counts']:.1f} "
            f"| {r['rms_error_rad']:.3e} | {r['max_error_rad']:.3e} "
            f"| {r['rms_velocity_error']:.3e} | {r['delay_s'] * 1e3:.1f} "
            f"| {r['torque_chatter']:.3f} | {r['link_vibration']:.3e} "
            f"| {100 * r['time_stuck']:.1f} % |"
        )
    lines += [
        "",
        "Torque chatter is the RMS torque step between control periods; link "
        "vibration the RMS spring deflection (0 on the rigid plant); the delay the lag "
        "that best aligns the velocity estimate with the reference velocity (the true "
        "velocity in closed loop is a train of stick-slip bursts).",
        "",
        "## Velocity estimation at slow motion (Fig. 3)",
        "",
        "The Fig. 5 motion quantised by the 1,024,000-pulse encoder, open loop; the "
        "truth is the true mean velocity over the last period (the laser calibrator). "
        "Delay: the lag that best aligns estimate and truth; residual: the RMS "
        "difference left at that lag; noise: the RMS sample-to-sample change of the "
        "estimate.",
        "",
        "| estimator | delay [ms] | noise [rad/s] | residual [rad/s] | RMS error [rad/s] |",
        "|---|---|---|---|---|",
    ]
    for name, s in metrics["estimation"].items():
        lines.append(
            f"| {name} | {s['delay_s'] * 1e3:.1f} | {s['noise']:.3e} "
            f"| {s['residual']:.3e} | {s['rms_error']:.3e} |"
        )
    lines += [
        "",
        "## Relative accuracy (Fig. 4)",
        "",
        "The same slow motion, m = 1000, against the true velocity.",
        "",
        "| r | s | mean window | delay [ms] | noise [rad/s] | residual [rad/s] |",
        "|---|---|---|---|---|---|",
    ]
    for r in metrics["relative_accuracy"]:
        lines.append(
            f"| {100 * r['rel_accuracy']:g} % | {r['min_pulses']} "
            f"| {r['mean_window']:.0f} | {r['delay_s'] * 1e3:.1f} "
            f"| {r['noise']:.3e} | {r['residual']:.3e} |"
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
    lines += ["", "## The paper's claims", ""]
    for c in metrics["claims"]:
        lines += [
            f"### ({c['id']}) {c['claim']}",
            "",
            f"**Verdict: {c['verdict']}.** {c['evidence']}",
            "",
        ]
    lines += ["## Figures", ""] + [f"![{f}]({f})" for f in FIGURES] + [""]
    return "\n".join(lines)


def _summary(metrics: dict[str, Any], out: Path) -> str:
    rows = [
        f"{'run':26s} {'RMS err':>9s} {'max err':>9s} {'chatter':>9s} {'link vib':>10s}",
        f"{'':26s} {'[counts]':>9s} {'[counts]':>9s} {'[N m]':>9s} {'[urad]':>10s}",
    ]
    for name, r in metrics["runs"].items():
        rows.append(
            f"{name:26s} {r['rms_error_counts']:9.2f} {r['max_error_counts']:9.1f} "
            f"{r['torque_chatter']:9.3f} {r['link_vibration'] * 1e6:10.3f}"
        )
    rows.append("")
    for c in metrics["claims"]:
        rows.append(f"claim ({c['id']}): {c['verdict']}")
    rows.append(
        f"\nwrote {out}/report.md, metrics.json and {len(FIGURES)} figures "
        f"in {metrics['elapsed_s']:.1f} s"
    )
    return "\n".join(rows)
