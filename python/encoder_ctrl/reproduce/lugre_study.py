"""The paper's loop against dynamic (LuGre) friction: claim 13.

The paper's friction is a static map ("frictional memory and rising static
friction are neglected"); the plant kind ``"lugre"`` (``docs/method.rst``,
*Dynamic friction*) adds presliding. This study runs the paper's experiment
(the decomposition controller with Table 2's gains, its nominal model the
plant's static part, the cosine reference of Fig. 5) on the LuGre plant at
the bristle stiffnesses :data:`STIFFNESSES` (the damping at its default, the
bristle mode at half critical damping) with each estimator of
:data:`ESTIMATORS`, and on the paper's static plant for comparison. Per run:

* the tracking error after :data:`~encoder_ctrl.reproduce.studies.SETTLE_S`
  (RMS and largest, counts);
* **time in presliding**: the share of samples with ``|v|`` below
  :data:`PRESLIDING_SPEED_SHARE` of the reference's peak speed and ``|z|``
  below :data:`DEFLECTION_SHARE` of its bound ``(Fc + Fs) / sigma0`` (the
  joint nearly still with its bristles short of breakaway; under LuGre the
  plant's ``stuck`` is always false). ``z`` comes from replaying the run's
  torques on a fresh plant of the same section, which reproduces the run's
  positions exactly (checked);
* **limit cycles**: the sign changes of the true velocity per second beyond
  the reference's own reversals (a Schmitt trigger at the presliding speed,
  so that rest does not count), and the largest line of the tracking error's
  spectrum above :data:`LINE_MIN_HZ` (frequency, amplitude in counts).

The verdict (:func:`lugre_claim`, project-derived): the paper's conclusions
survive when, at every stiffness, the backward estimator's RMS error is at
most :data:`PRECISION_RATIO` times its RMS error on the static plant (the
precision of Figs. 6 and 7) *and* no more than the RMS error of Euler and
of the differentiator (the paper's ranking); precision alone is "partly
holds".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from encoder_ctrl.config import IntegratorConfig
from encoder_ctrl.reproduce.measures import Array, rms
from encoder_ctrl.simulation import (
    EstimatorConfig,
    SimConfig,
    SimResult,
    WindowAtCapWarning,
    simulate,
)

__all__ = [
    "ESTIMATORS",
    "LUGRE_FIGURE",
    "STIFFNESSES",
    "STUDY_TOLERANCE",
    "fig_lugre",
    "limit_cycle",
    "lugre_claim",
    "lugre_study",
    "presliding_share",
    "sign_changes",
    "study_integrator",
]

#: Bristle stiffnesses ``sigma0`` [N m/rad] of the study.
STIFFNESSES = (1e4, 1e5, 1e6)
#: The paper's estimator and the two it compares against.
ESTIMATORS = ("backward", "euler", "differentiator")
#: "Nearly still": ``|v|`` below this share of the reference's peak speed.
PRESLIDING_SPEED_SHARE = 0.01
#: "Short of breakaway": ``|z|`` below this share of ``(Fc + Fs) / sigma0``.
DEFLECTION_SHARE = 0.99
#: Lines of the error spectrum below this [Hz] are the reference's own.
LINE_MIN_HZ = 2.0
#: The backward estimator's RMS error on LuGre within this factor of the
#: static plant's (project-derived).
PRECISION_RATIO = 1.5
#: The figure's file.
LUGRE_FIGURE = "lugre_study.png"
#: The Taylor tolerance [rad] the study integrates its LuGre plants at when
#: the base configuration leaves it to the plant: the static plant's 1e-13,
#: finer than the LuGre kind's default 2e-10 (docs/method.rst, *Dynamic
#: friction*), since the closed loop's counts amplify differences far below
#: the plant's accuracy bounds and the study compares against the static plant.
STUDY_TOLERANCE = 1e-13


def sign_changes(v: Array, threshold: float) -> int:
    """Sign changes of ``v`` with hysteresis: a change counts when ``v``
    passes from beyond ``+threshold`` to beyond ``-threshold`` or back
    (samples inside the band keep the last sign)."""
    state = 0
    count = 0
    for x in np.asarray(v, dtype=np.float64):
        s = 1 if x > threshold else -1 if x < -threshold else 0
        if s and state and s != state:
            count += 1
        if s:
            state = s
    return count


def presliding_share(v: Array, z: Array, speed: float, bound: float) -> float:
    """Share of samples with ``|v| < speed`` and ``|z| < DEFLECTION_SHARE bound``."""
    still = (np.abs(v) < speed) & (np.abs(z) < DEFLECTION_SHARE * bound)
    return float(np.mean(still)) if still.size else 0.0


def limit_cycle(error_counts: Array, period: float) -> tuple[float, float]:
    """The largest line of the error's amplitude spectrum above
    :data:`LINE_MIN_HZ`: (frequency [Hz], amplitude [counts], Hann window)."""
    e = np.asarray(error_counts, dtype=np.float64)
    e = e - np.mean(e)
    if e.size < 8:
        return float("nan"), 0.0
    w = np.hanning(e.size)
    spec = np.abs(np.fft.rfft(e * w)) * 2 / np.sum(w)
    f = np.fft.rfftfreq(e.size, period)
    sel = f >= LINE_MIN_HZ
    if not np.any(sel):
        return float("nan"), 0.0
    i = int(np.argmax(np.where(sel, spec, -1.0)))
    return float(f[i]), float(spec[i])


def _lugre_config(base: SimConfig, sigma0: float, estimator: str) -> SimConfig:
    friction = base.plant.friction.replace(kind="lugre", bristle_stiffness=sigma0)
    return base.replace(
        plant=base.plant.replace(friction=friction, integrator=study_integrator(base)),
        estimator=EstimatorConfig(kind=estimator),
    )


def study_integrator(base: SimConfig) -> IntegratorConfig:
    """``base``'s integrator, at :data:`STUDY_TOLERANCE` if it is the Taylor
    series with its tolerance left to the plant (a given one is kept)."""
    integrator = base.plant.integrator
    if integrator.kind == "taylor" and integrator.tolerance is None:
        return integrator.replace(tolerance=STUDY_TOLERANCE)
    return integrator


def _run(config: SimConfig) -> SimResult:
    """``simulate(config)``; in presliding the joint hardly moves and the
    backward window sits at its cap half the time: that is what the study
    measures, so ``WindowAtCapWarning`` is not shown."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WindowAtCapWarning)
        return simulate(config)


def _deflection(config: SimConfig, result: SimResult) -> Array:
    """``z`` at the start of each period, from the run's torques replayed on a
    fresh plant (its positions must be the run's: ``RuntimeError`` if not)."""
    from encoder_ctrl.plant import Plant

    plant = Plant.from_config(config.plant)
    T = result.period
    z = np.empty(result.torque.size)
    q = np.empty(result.torque.size)
    for k, tau in enumerate(result.torque):
        z[k] = plant.bristle_deflection
        q[k] = plant.position
        plant.step(float(tau), T)
    gap = float(np.max(np.abs(q - result.position))) / result.resolution
    if gap > 1e-6:
        raise RuntimeError(f"lugre_study: the replay left the run by {gap:.3g} counts")
    return z


def _measures(config: SimConfig, result: SimResult, settle: float, lugre: bool) -> dict[str, Any]:
    keep = result.t >= settle
    err = result.true_error_counts[keep]
    peak = float(np.max(np.abs(result.ref_velocity)))
    speed = PRESLIDING_SPEED_SHARE * peak
    span = float(result.t[keep][-1] - result.t[keep][0]) if np.any(keep) else 0.0
    extra = sign_changes(result.velocity[keep], speed) - sign_changes(
        result.ref_velocity[keep], speed
    )
    hz, amp = limit_cycle(err, result.period)
    out: dict[str, Any] = {
        "rms_error_counts": rms(err),
        "max_error_counts": float(np.max(np.abs(err))),
        "extra_sign_changes_per_s": extra / span if span > 0 else 0.0,
        "line_hz": hz,
        "line_counts": amp,
        "steps": int(result.torque.size),
        "complete": bool(result.steps >= int(round(config.duration / config.period))),
    }
    if lugre:
        f = config.plant.friction
        bound = (f.coulomb + f.static) / f.bristle_stiffness
        z = _deflection(config, result)
        out["time_in_presliding"] = presliding_share(result.velocity[keep], z[keep], speed, bound)
        out["max_deflection_share"] = float(np.max(np.abs(z)) / bound)
    else:
        out["time_in_presliding"] = float(np.mean(result.stuck[keep]))
    return out


def lugre_study(base: SimConfig, settle: float) -> dict[str, Any]:
    """Run the study on ``base`` (the paper's experiment): per stiffness and
    estimator the measures of the module docstring, the static plant's
    beside them, the backward estimator's error series for the figure, and
    the verdict of :func:`lugre_claim`."""
    static: dict[str, Any] = {}
    series: dict[str, Any] = {}
    for est in ESTIMATORS:
        cfg = base.replace(estimator=EstimatorConfig(kind=est))
        r = _run(cfg)
        static[est] = _measures(cfg, r, settle, lugre=False)
        if est == "backward":
            series["static"] = (r.t.tolist(), r.true_error_counts.tolist())
    rows = []
    for sigma0 in STIFFNESSES:
        row: dict[str, Any] = {"bristle_stiffness": sigma0, "estimators": {}}
        for est in ESTIMATORS:
            cfg = _lugre_config(base, sigma0, est)
            r = _run(cfg)
            row["estimators"][est] = _measures(cfg, r, settle, lugre=True)
            if est == "backward":
                series[f"{sigma0:g}"] = (r.t.tolist(), r.true_error_counts.tolist())
        rows.append(row)
    return {
        "static": static,
        "rows": rows,
        "series": series,
        "claim": lugre_claim(rows, static),
    }


def lugre_claim(rows: Sequence[Mapping[str, Any]], static: Mapping[str, Any]) -> dict[str, Any]:
    """(13) The paper's conclusions on a plant with LuGre friction. ``rows``:
    per stiffness ``bristle_stiffness`` and ``estimators`` (name ->
    ``rms_error_counts``, ``time_in_presliding``, ``extra_sign_changes_per_s``,
    ``line_hz``, ``line_counts``, ``complete``); ``static``: the static
    plant's per estimator."""
    ref = float(static["backward"]["rms_error_counts"])
    precise, ranked, parts = [], [], []
    for row in rows:
        e = row["estimators"]
        b = e["backward"]
        ok_run = all(bool(e[k].get("complete", True)) for k in e)
        rb = float(b["rms_error_counts"])
        precise.append(ok_run and np.isfinite(rb) and rb <= PRECISION_RATIO * ref)
        others = [float(e[k]["rms_error_counts"]) for k in e if k != "backward"]
        ranked.append(ok_run and all(rb <= o for o in others))
        parts.append(
            f"sigma0 = {row['bristle_stiffness']:.0e} N m/rad: RMS error "
            + ", ".join(f"{k} {float(e[k]['rms_error_counts']):.2f}" for k in e)
            + f" counts; backward in presliding {100 * float(b['time_in_presliding']):.0f} % "
            f"of the time, {float(b['extra_sign_changes_per_s']):.2f} extra velocity sign "
            f"changes per s, largest error line {float(b['line_counts']):.2f} counts at "
            f"{float(b['line_hz']):.3g} Hz"
        )
    static_text = (
        "static plant: RMS error "
        + ", ".join(f"{k} {float(v['rms_error_counts']):.2f}" for k, v in static.items())
        + f" counts, stuck {100 * float(static['backward']['time_in_presliding']):.0f} % "
        "of the time (backward)"
    )
    if all(precise) and all(ranked):
        verdict = "holds"
    elif all(precise):
        verdict = "partly holds"
    else:
        verdict = "does not hold"
    return {
        "id": 13,
        "claim": "The paper's conclusions (precise tracking at low speed with the backward "
        "estimator, better than Euler or the differentiator) survive dynamic (LuGre) friction "
        "at bristle stiffness 1e4, 1e5 and 1e6 N m/rad.",
        "source": "project-derived: the paper neglects presliding ('frictional memory and "
        "rising static friction are neglected'); the criterion is the project's",
        "criterion": "at every stiffness the backward estimator's RMS tracking error is at most "
        f"{PRECISION_RATIO}x its RMS error on the static plant and at most Euler's and the "
        "differentiator's (every run complete); precision without the ranking is 'partly "
        "holds'",
        "evidence": "; ".join(parts)
        + f"; {static_text}. Presliding: |v| under {100 * PRESLIDING_SPEED_SHARE:g} % of the "
        f"reference's peak speed with |z| under {100 * DEFLECTION_SHARE:g} % of (Fc + Fs)/sigma0.",
        "verdict": verdict,
    }


def fig_lugre(out: Path, study: Mapping[str, Any]) -> Path:
    """Claim 13: RMS tracking error against the bristle stiffness per
    estimator (the static plant's dashed), and the backward estimator's
    tracking error over time at each stiffness."""
    from encoder_ctrl._plotting import save, subplots

    fig, (a, b) = subplots(1, 2, figsize=(12, 4.5))
    s = [float(r["bristle_stiffness"]) for r in study["rows"]]
    for i, est in enumerate(ESTIMATORS):
        y = [float(r["estimators"][est]["rms_error_counts"]) for r in study["rows"]]
        a.plot(s, y, "o-", color=f"C{i}", label=f"{est}, LuGre")
        a.axhline(
            float(study["static"][est]["rms_error_counts"]),
            color=f"C{i}",
            ls="--",
            lw=1,
            label=f"{est}, static plant",
        )
    a.set_xscale("log")
    a.set(xlabel="bristle stiffness sigma0 [N m/rad]", ylabel="RMS tracking error [counts]")
    a.legend(fontsize=8)
    for key, (t, e) in study["series"].items():
        label = "static plant" if key == "static" else f"sigma0 = {float(key):.0e} N m/rad"
        b.plot(t, e, lw=0.8, label=label)
    b.set(xlabel="time [s]", ylabel="tracking error (backward) [counts]")
    b.legend(fontsize=8)
    fig.suptitle(f"The paper's loop on LuGre friction: claim 13 {study['claim']['verdict']}")
    return save(fig, out / LUGRE_FIGURE)


def lugre_section(study: Mapping[str, Any] | None) -> list[str]:
    """The report's section of the study (nothing without it)."""
    if study is None:
        return []
    lines = [
        "",
        "## Dynamic friction (LuGre, claim 13)",
        "",
        "The paper's experiment on the LuGre plant (the bristle damping at its default, half "
        "critical), the controller's nominal model the plant's static part; the static plant "
        f"beside it. Figure: {LUGRE_FIGURE}. Presliding: |v| under "
        f"{100 * PRESLIDING_SPEED_SHARE:g} % of the reference's peak speed with |z| under "
        f"{100 * DEFLECTION_SHARE:g} % of (Fc + Fs)/sigma0 (for the static plant: stuck). "
        "Extra sign changes: of the true velocity beyond the reference's, per second. Line: "
        f"the largest of the error's spectrum above {LINE_MIN_HZ:g} Hz.",
        "",
        "| sigma0 [N m/rad] | estimator | RMS error [counts] | max error [counts] "
        "| time in presliding | extra sign changes [1/s] | line [Hz] | line [counts] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    groups = [("static", study["static"])] + [
        (f"{float(r['bristle_stiffness']):.0e}", r["estimators"]) for r in study["rows"]
    ]
    for key, ests in groups:
        for est, m in ests.items():
            lines.append(
                f"| {key} | {est} | {m['rms_error_counts']:.2f} | {m['max_error_counts']:.2f} "
                f"| {100 * m['time_in_presliding']:.1f} % | {m['extra_sign_changes_per_s']:.1f} "
                f"| {m['line_hz']:.3g} | {m['line_counts']:.2f} |"
            )
    return lines
