"""The section 4 experiments beyond the paper run, as batches (:func:`sweep`).

The integrator study (RK4 on 1 to 20 sub-steps against the Taylor series,
with the spread over encoder phase as the yardstick), the vibration
sensitivity map (claim 4), gains scaled down and up, high speed (open loop
and closed loop), friction mismatch with the adaptive, the robust and the
non-parametric term switched off, and an encoder with uneven edges. Every
function returns data; a run that stopped early is a row with ``failed``
true, its ``steps`` and its ``error``, and is never read as numbers.
"""

from __future__ import annotations

import dataclasses as dc
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from encoder_ctrl.encoder import Encoder
from encoder_ctrl.estimators import BackwardDifference, Differentiator
from encoder_ctrl.preset import PAPER
from encoder_ctrl.reproduce.measures import bound_check, mode_band_vibration, run_metrics
from encoder_ctrl.simulation import (
    DivergenceError,
    EncoderConfig,
    FlexibleConfig,
    FrictionConfig,
    SimConfig,
    SimResult,
    WindowAtCapWarning,
    simulate,
)
from encoder_ctrl.sweeps import sweep

__all__ = [
    "DIFFERENTIATOR_NOISE",
    "DRIVES",
    "NOISE_SEEDS",
    "REAL_DRIVE",
    "EDGE_TOLERANCES",
    "GAIN_SCALES",
    "SENSITIVITY",
    "ENCODER_PHASES",
    "MISMATCH_TERMS",
    "SUBSTEPS",
    "failed",
    "REPEAT_PHASES",
    "differentiator_noise",
    "flexible",
    "gain_sample",
    "gains_drives",
    "high_speed",
    "mismatch",
    "reduced_gains",
    "sensitivity",
    "sensitivity_drive",
    "integrator_study",
    "sliding_and_peak",
    "uneven_encoder",
    "vibration_drives",
    "vibration_spread",
]

#: RK4 sub-steps compared with the Taylor series.
SUBSTEPS = (1, 5, 10, 20)

#: Encoder phases [counts] of the yardstick: how much the closed loop moves
#: when nothing but where the edges sit changes.
ENCODER_PHASES = (0.0, 0.2, 0.4, 0.6, 0.8)

#: The vibration map: one field at a time around the preset.
SENSITIVITY: dict[str, tuple[float, ...]] = {
    "plant.flexible.frequency_hz": (40.0, 80.0, 160.0),
    "plant.flexible.damping_ratio": (0.005, 0.02, 0.1),
    "plant.flexible.link_fraction": (0.2, 0.5, 0.8),
    "estimator.max_steps": (50, 200, 1000),
    "estimator.cutoff_hz": (25.0, 50.0, 100.0, 200.0),
}

#: Scales of the feedback gains (lambda g, kappa g^2, eps / g: the rule of
#: :func:`encoder_ctrl.guidance.scaled_gains`), up as well as down.
GAIN_SCALES = (4.0, 3.0, 2.0, 1.0, 0.5, 0.25, 0.125)

#: Edge tolerances of the non-ideal encoder [counts].
EDGE_TOLERANCES = (0.2, 0.45)

_KINDS = ("backward", "euler", "differentiator")
_ALL_KINDS = ("backward", "euler", "differentiator", "foaw", "kalman")
_FIELDS = (
    "rms_error_rad",
    "max_error_rad",
    "rms_error_counts",
    "max_error_counts",
    "rms_torque_step",
    "rms_link_deflection",
    "fraction_stuck",
    "stick_slip_transitions",
)


def flexible(base: SimConfig) -> SimConfig:
    """``base`` on the plant with the preset's flexible mode."""
    return base.replace(plant=dc.replace(base.plant, flexible=FlexibleConfig()))


def _rows(frame: Any, keys: tuple[str, ...]) -> list[dict[str, Any]]:
    """The rows of a sweep's frame with ``keys`` and the reported metrics,
    each with ``steps``, ``error`` and ``failed`` (the run stopped early)."""
    cols = [c for c in (*keys, *_FIELDS, "steps", "error") if c in frame.columns]
    out: list[dict[str, Any]] = frame[cols].to_dict("records")
    for r in out:
        err = r.get("error")
        r["error"] = err if isinstance(err, str) else None
        r["failed"] = r["error"] is not None
        if "steps" in r:
            r["steps"] = int(r["steps"])
    return out


def failed(row: Mapping[str, Any]) -> bool:
    """Whether a study's row is a run that stopped early (its metrics are
    those of the part it completed, never to be read as a result)."""
    return bool(row.get("failed", False))


def _steps(base: SimConfig) -> int:
    return int(round(base.duration / base.period))


def integrator_study(base: SimConfig) -> dict[str, Any]:
    """The paper run (rigid) and the backward vibration run (flexible) under
    the Taylor series at each of :data:`ENCODER_PHASES` (the yardstick: the
    spread of the RMS error when only the edges move) and under RK4 on each
    of :data:`SUBSTEPS` at phase 0; the time from which the counts of RK4 on
    5 and 10 sub-steps part from the Taylor run's (``None``: never)."""
    key = "plant.integrator.substeps"
    rows: list[dict[str, Any]] = []
    parts: dict[str, dict[str, Any]] = {}
    for plant, cfg in (("rigid", base), ("flexible", flexible(base))):
        phases = sweep(cfg, grid={"encoder.phase": list(ENCODER_PHASES)})
        phases["integrator"] = "taylor"
        rk4 = sweep(cfg.update({"plant.integrator.kind": "rk4"}), grid={key: list(SUBSTEPS)})
        rk4["integrator"] = [f"rk4 {n}" for n in rk4[key]]
        rk4["encoder.phase"] = 0.0
        for frame in (phases, rk4):
            frame["plant"] = plant
            rows += _rows(frame, ("plant", "integrator", "encoder.phase"))
        taylor = simulate(cfg).count
        parted: dict[str, Any] = {}
        for n in (5, 10):
            other = simulate(cfg.update({"plant.integrator.kind": "rk4", key: n})).count
            differ = np.flatnonzero(taylor != other)
            parted[str(n)] = float(differ[0] * cfg.period) if len(differ) else None
        parts[plant] = parted
    return {"rows": rows, "counts_part_s": parts, "steps_total": _steps(base)}


def sensitivity(base: SimConfig) -> dict[str, Any]:
    """Claim 4's map: each field of :data:`SENSITIVITY` varied alone on the
    flexible plant, the ratio of Euler's and the differentiator's whole-run
    link deflection and torque chatter to the backward estimator's at the
    same point. An estimator's own field moves only that estimator (``m``
    the backward one, the cut-off the differentiator); the others stay at
    the preset. The sweep carries no records, so the sliding-only and peak
    deflection of each point come from recorded runs of the same configs."""
    flex = flexible(base)
    preset = sweep(flex, grid={"estimator.kind": list(_KINDS)}).set_index("estimator.kind")
    own = {"estimator.max_steps": "backward", "estimator.cutoff_hz": "differentiator"}
    points = []
    for field, values in SENSITIVITY.items():
        kinds = [own[field]] if field in own else list(_KINDS)
        frame = sweep(flex, grid={field: list(values), "estimator.kind": kinds})
        for value in values:
            at = preset.copy()
            varied = frame[frame[field] == value].set_index("estimator.kind")
            for kind in kinds:
                at.loc[kind, varied.columns.intersection(at.columns)] = varied.loc[kind]
            ref = at.loc["backward"]
            with warnings.catch_warnings():
                # m = 50 sits at its cap: that is the point of the map.
                warnings.simplefilter("ignore", WindowAtCapWarning)
                rec = _recorded(flex, field, value, kinds)
            for kind in ("euler", "differentiator"):
                points.append(
                    {
                        "field": field,
                        "value": float(value),
                        "preset": bool(float(_at(flex, field)) == float(value)),
                        "estimator": kind,
                        "deflection_ratio": float(
                            at.loc[kind, "rms_link_deflection"] / ref["rms_link_deflection"]
                        ),
                        "chatter_ratio": float(
                            at.loc[kind, "rms_torque_step"] / ref["rms_torque_step"]
                        ),
                        "sliding_ratio": rec[kind]["sliding_link_vibration"]
                        / rec["backward"]["sliding_link_vibration"],
                        "peak_ratio": rec[kind]["peak_link_deflection"]
                        / rec["backward"]["peak_link_deflection"],
                        "mode_band_ratio": rec[kind]["mode_band"] / rec["backward"]["mode_band"],
                    }
                )
    return {"points": points}


def _at(cfg: SimConfig, field: str) -> Any:
    """The value of the dotted ``field`` in ``cfg``."""
    out: Any = cfg
    for part in field.split("."):
        out = getattr(out, part)
    return out


#: Phases of the repeats at the preset: encoder phase [counts] and ripple phase [rad].
REPEAT_PHASES = ((0.0, 0.25, 0.5, 0.75), (0.0, 2.0943951023931953, 4.1887902047863905))


def vibration_spread(base: SimConfig) -> dict[str, Any]:
    """Claim 4's ratios at the preset repeated over encoder phase and ripple
    phase (:data:`REPEAT_PHASES`): Euler's and the differentiator's
    mode-band vibration during sliding over the backward estimator's at the
    same phases (and the whole-run deflection ratio), each repeat, and their
    least and largest value."""
    enc, rip = REPEAT_PHASES
    flex = flexible(base)
    mode = _mode_hz(flex)
    band: dict[tuple[str, float, float], float] = {}
    whole: dict[tuple[str, float, float], float] = {}
    for kind in _KINDS:
        for e in enc:
            for p in rip:
                cfg = flex.update(
                    {"estimator.kind": kind, "encoder.phase": e, "plant.ripple_phase": p}
                )
                run = simulate(cfg)
                band[(kind, e, p)] = mode_band_vibration(run, mode)
                whole[(kind, e, p)] = float(run.metrics()["rms_link_deflection"])
    out: dict[str, Any] = {"repeats": len(enc) * len(rip), "ratios": {}, "whole_run": {}}
    for kind in ("euler", "differentiator"):
        keys = [(e, p) for e in enc for p in rip]
        out["ratios"][kind] = [band[(kind, e, p)] / band[("backward", e, p)] for e, p in keys]
        out["whole_run"][kind] = [whole[(kind, e, p)] / whole[("backward", e, p)] for e, p in keys]
    out["spread"] = {k: {"min": min(v), "max": max(v)} for k, v in out["ratios"].items()}
    return out


def _mode_hz(cfg: SimConfig) -> float:
    flex = cfg.plant.flexible
    return float(FlexibleConfig().frequency_hz if flex is None else flex.frequency_hz)


#: Drive models of the vibration study (claim 4): (label, delay_steps,
#: torque_bandwidth_hz); the first is the ideal drive of the preset.
DRIVES: tuple[tuple[str, int, float | None], ...] = (
    ("ideal", 0, None),
    ("delay 1", 1, None),
    ("300 Hz torque loop", 0, 300.0),
    ("delay 1, 300 Hz", 1, 300.0),
    ("delay 1, 150 Hz", 1, 150.0),
)


def vibration_drives(base: SimConfig) -> dict[str, Any]:
    """Claim 4 under drive models (:data:`DRIVES`): the flexible-plant runs
    of the backward estimator, Euler and the differentiator with the
    drive's sample delay and torque loop; per drive, Euler's and the
    differentiator's mode-band vibration during sliding over the backward
    estimator's, or the failure of a run (steps and error)."""
    flex = flexible(base)
    rows = []
    for label, delay, bandwidth in DRIVES:
        cfg = _with_drive(flex, delay, bandwidth)
        band, failures = _mode_band_runs({k: cfg.update({"estimator.kind": k}) for k in _KINDS})
        ratios = {
            k: band[k] / band["backward"]
            for k in ("euler", "differentiator")
            if k in band and "backward" in band
        }
        rows.append(
            {
                "drive": label,
                "delay_steps": delay,
                "torque_bandwidth_hz": bandwidth,
                "ratios": ratios,
                "failed": failures,
            }
        )
    return {"rows": rows}


def _recorded(
    flex: SimConfig, field: str, value: float, kinds: list[str]
) -> dict[str, dict[str, float]]:
    """Recorded-run metrics of each estimator at one point of the map, with
    the mode-band vibration during sliding (the band follows the point's
    mode frequency)."""
    out = {}
    for k in _KINDS:
        cfg = flex.update({"estimator.kind": k, **({field: value} if k in kinds else {})})
        run = simulate(cfg)
        out[k] = {**run_metrics(run, 0.5), "mode_band": mode_band_vibration(run, _mode_hz(cfg))}
    return out


def sliding_and_peak(vib: dict[str, SimResult]) -> dict[str, dict[str, float]]:
    """Mode-band (sliding), whole-run, sliding-only and peak deflection
    ratios and torque chatter at the preset."""
    mode = FlexibleConfig().frequency_hz
    m = {
        k: {**run_metrics(r, 0.5), "mode_band": mode_band_vibration(r, mode)}
        for k, r in vib.items()
    }
    ref = m["backward"]
    return {
        k: {
            "mode_band_sliding": m[k]["mode_band"] / ref["mode_band"],
            "whole_run": m[k]["link_vibration"] / ref["link_vibration"],
            "sliding_only": m[k]["sliding_link_vibration"] / ref["sliding_link_vibration"],
            "peak": m[k]["peak_link_deflection"] / ref["peak_link_deflection"],
            "torque_chatter": m[k]["torque_chatter"] / ref["torque_chatter"],
        }
        for k in m
        if k != "backward"
    }


def gain_sample(scale: float) -> dict[str, Any]:
    """Table 2's feedback gains scaled by ``scale`` as dotted fields."""
    return {
        "controller.error_pole": PAPER["error_pole"] * scale,
        "controller.adaptation_gain": PAPER["adaptation_gain"] * scale**2,
        "controller.boundary_layer": PAPER["boundary_layer"] / scale,
        "controller.param_boundary_layers": tuple(
            b / scale for b in PAPER["param_boundary_layers"]
        ),
    }


def _gain_scan(base: SimConfig, kinds: tuple[str, ...]) -> list[dict[str, Any]]:
    """Each of ``kinds`` on the flexible plant of ``base`` (its drive kept)
    at each of :data:`GAIN_SCALES`: the sweep's rows, with the mode-band
    vibration during sliding of each completed run (``None`` for a failed
    one)."""
    flex = flexible(base)
    frame = sweep(
        flex,
        grid={"estimator.kind": list(kinds)},
        samples=[gain_sample(g) for g in GAIN_SCALES],
    )
    frame["gain_scale"] = frame["controller.error_pole"] / PAPER["error_pole"]
    rows = _rows(frame, ("estimator.kind", "gain_scale"))
    for r in rows:  # the mode-band measure needs the records: the completed runs again
        if failed(r):
            r["mode_band_vibration"] = None
            continue
        cfg = flex.update({"estimator.kind": r["estimator.kind"], **gain_sample(r["gain_scale"])})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", WindowAtCapWarning)
            r["mode_band_vibration"] = mode_band_vibration(simulate(cfg), _mode_hz(cfg))
    return rows


def reduced_gains(base: SimConfig) -> dict[str, Any]:
    """(a) Each estimator (FOAW and Kalman too) on the flexible plant at each
    of :data:`GAIN_SCALES`, down and up."""
    return {"rows": _gain_scan(base, _ALL_KINDS), "steps_total": _steps(base)}


def _with_drive(base: SimConfig, delay: int, bandwidth: float | None) -> SimConfig:
    return base.update({"delay_steps": delay, "plant.torque_bandwidth_hz": bandwidth})


def _divergence(err: DivergenceError, cfg: SimConfig) -> tuple[int, str]:
    """Steps done and the message of a run that diverged (without the
    guess at its cause, as a sweep reports it)."""
    done = getattr(err, "partial", None)
    steps = 0 if done is None else len(done.t)
    return steps, str(err).split("; likely cause")[0]


def _gain_scan_up(base: SimConfig, kinds: tuple[str, ...]) -> list[dict[str, Any]]:
    """The gain scan of :func:`_gain_scan` run upwards from the lowest scale,
    one recorded run each (its metrics and mode-band vibration from the
    same run); above a scale whose run diverged the higher scales are not
    run (rows ``failed`` and ``not_run``, naming that scale)."""
    flex = flexible(base)
    total = _steps(base)
    rows: list[dict[str, Any]] = []
    for kind in kinds:
        broke: float | None = None
        for g in sorted(GAIN_SCALES):
            row: dict[str, Any] = {"estimator.kind": kind, "gain_scale": g}
            cfg = flex.update({"estimator.kind": kind, **gain_sample(g)})
            if broke is not None:
                row.update(failed=True, not_run=True, steps=0, mode_band_vibration=None,
                           error=f"not run: the run at g = {broke:g} diverged")  # fmt: skip
                rows.append(row)
                continue
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", WindowAtCapWarning)
                    run = simulate(cfg)
            except DivergenceError as err:
                steps, msg = _divergence(err, cfg)
                row.update(failed=True, steps=steps, error=msg, mode_band_vibration=None)
                broke = g
            else:
                m = run.metrics()
                row.update({k: float(m[k]) for k in _FIELDS if k in m})
                row.update(failed=False, steps=total, error=None,
                           mode_band_vibration=mode_band_vibration(run, _mode_hz(cfg)))  # fmt: skip
            rows.append(row)
    return rows


def gains_drives(base: SimConfig, ideal: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """Claim 6 under each drive of :data:`DRIVES`: the gain scan for the
    backward estimator, Euler and the differentiator with the drive's sample
    delay and torque loop, upwards (:func:`_gain_scan_up`: a diverging run
    ends an estimator's scan). ``ideal``: the ideal drive's rows when
    already run (:func:`reduced_gains`, every scale), reused. Per drive its
    label, ``delay_steps``, ``torque_bandwidth_hz`` and rows."""
    out = []
    for label, delay, bandwidth in DRIVES:
        if delay == 0 and bandwidth is None and ideal is not None:
            rows = [r for r in ideal if r["estimator.kind"] in _KINDS]
        else:
            rows = _gain_scan_up(_with_drive(base, delay, bandwidth), _KINDS)
        out.append(
            {"drive": label, "delay_steps": delay, "torque_bandwidth_hz": bandwidth, "rows": rows}
        )
    return {"drives": out, "steps_total": _steps(base)}


#: The drive under which claim 4's map is repeated and the differentiator's
#: noise is scanned: a sample of delay and a 300 Hz torque loop.
REAL_DRIVE: tuple[str, int, float | None] = ("delay 1, 300 Hz", 1, 300.0)


def _mode_band_runs(
    cfgs: Mapping[str, SimConfig],
) -> tuple[dict[str, float], dict[str, str]]:
    """The mode-band vibration during sliding of each named configuration's
    run, and the failure (steps and error) of each run that diverged."""
    band: dict[str, float] = {}
    failures: dict[str, str] = {}
    for name, cfg in cfgs.items():
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", WindowAtCapWarning)
                band[name] = mode_band_vibration(simulate(cfg), _mode_hz(cfg))
        except DivergenceError as err:  # a diverging run is a failure, shown as one
            steps, msg = _divergence(err, cfg)
            failures[name] = f"failed after {steps} of {_steps(cfg)} steps: {msg}"
    return band, failures


def sensitivity_drive(
    base: SimConfig, drive: tuple[str, int, float | None] = REAL_DRIVE
) -> dict[str, Any]:
    """Claim 4's map (:data:`SENSITIVITY`, one field at a time, an
    estimator's own field moving only that estimator) repeated with
    ``drive``: per point and estimator, Euler's and the differentiator's
    mode-band vibration during sliding over the backward estimator's at the
    same point under the same drive; a point whose run diverged carries
    ``failed`` (the estimator and its steps and error) instead of a ratio."""
    label, delay, bandwidth = drive
    flex = _with_drive(flexible(base), delay, bandwidth)
    own = {"estimator.max_steps": "backward", "estimator.cutoff_hz": "differentiator"}
    points: list[dict[str, Any]] = []
    for field, values in SENSITIVITY.items():
        for value in values:
            cfgs = {
                k: flex.update(
                    {"estimator.kind": k, **({field: value} if own.get(field, k) == k else {})}
                )
                for k in _KINDS
            }
            band, failures = _mode_band_runs(cfgs)
            for kind in ("euler", "differentiator"):
                p: dict[str, Any] = {
                    "field": field,
                    "value": float(value),
                    "preset": bool(float(_at(flex, field)) == float(value)),
                    "estimator": kind,
                }
                bad = {k: failures[k] for k in ("backward", kind) if k in failures}
                if bad:
                    p["failed"] = bad
                else:
                    p["mode_band_ratio"] = band[kind] / band["backward"]
                points.append(p)
    return {"drive": label, "delay_steps": delay, "torque_bandwidth_hz": bandwidth,
            "points": points}  # fmt: skip


#: Standard deviations [rad/s] of the noise on the differentiator's analogue
#: output (``estimator.noise``); the Fig. 5 motion peaks at 4.7 mrad/s.
DIFFERENTIATOR_NOISE = (0.0, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3)

#: Seeds of the noise's repeats.
NOISE_SEEDS = (0, 1, 2)


def differentiator_noise(base: SimConfig) -> dict[str, Any]:
    """Claim 4 with noise on the differentiator's output: at each of
    :data:`DIFFERENTIATOR_NOISE` and each of :data:`NOISE_SEEDS`, the
    differentiator's mode-band vibration during sliding over the backward
    estimator's, on the flexible plant with the ideal drive and with
    :data:`REAL_DRIVE`. Per drive and noise level the ratio of each seed
    (or the failures) and the RMS tracking error of each seed's run."""
    flex = flexible(base)
    out = []
    for label, delay, bandwidth in (DRIVES[0], REAL_DRIVE):
        cfg = _with_drive(flex, delay, bandwidth)
        ref, ref_failed = _mode_band_runs({"backward": cfg.update({"estimator.kind": "backward"})})
        rows = []
        for sigma in DIFFERENTIATOR_NOISE:
            cfgs = {
                str(seed): cfg.update(
                    {"estimator.kind": "differentiator", "estimator.noise": sigma, "seed": seed}
                )
                for seed in NOISE_SEEDS
            }
            band, failures = _mode_band_runs(cfgs)
            rows.append(
                {
                    "noise": sigma,
                    "ratios": [band[s] / ref["backward"] for s in band] if ref else [],
                    "failed": {**ref_failed, **failures},
                }
            )
        out.append(
            {"drive": label, "delay_steps": delay, "torque_bandwidth_hz": bandwidth, "rows": rows}
        )
    return {"drives": out, "seeds": len(NOISE_SEEDS)}


#: "At high speed" in claim 7: the true velocity at least this share of its peak.
HIGH_SPEED_SHARE = 0.5


def high_speed(base: SimConfig, amplitude: float = 0.3) -> dict[str, Any]:
    """(b) The Fig. 5 motion at ``amplitude`` [rad] (100x the paper's: peak
    0.47 rad/s, 470 v_R): open loop, the backward estimator and the drive's
    differentiator (the preset's) on the encoder's counts of the motion
    against its true mean velocity over each period, after 0.5 s (the
    statement is about estimation), at high speed (``|v| >=``
    :data:`HIGH_SPEED_SHARE` of the peak), over the slow rest and over both;
    and closed loop, rigid plant, every estimator at its default."""
    frame = sweep(
        base.replace(reference=base.reference.replace(amplitude=amplitude)),
        grid={"estimator.kind": list(_ALL_KINDS)},
    )
    T = base.period
    enc = Encoder(base.encoder.pulses_per_rev)
    w = base.reference.angular_frequency
    t = np.arange(_steps(base) + 1) * T
    q = amplitude * (1 - np.cos(w * t))
    truth = np.concatenate([[0.0], np.diff(q) / T])
    R = enc.resolution
    est = {
        "backward": BackwardDifference(
            R, T, min_pulses=PAPER["min_pulses"], max_steps=PAPER["max_steps"]
        ),
        "differentiator": Differentiator(R, T, PAPER["differentiator_cutoff_hz"]),
    }
    counts = enc.counts(q)
    keep = t >= 0.5
    # "At high speeds": the samples where the true velocity is at least
    # HIGH_SPEED_SHARE of its peak (the rest: the slow stretches around the
    # reversals, where the backward window grows).
    fast = keep & (np.abs(truth) >= HIGH_SPEED_SHARE * amplitude * w)
    slow = keep & ~fast
    open_loop: dict[str, Any] = {}
    series: dict[str, Any] = {"t": t, "truth": truth}
    for name, e in est.items():
        out = e.process(counts)
        v = out.velocity
        series[name] = v
        err = v - truth
        open_loop[name] = {
            "rms_error": float(np.sqrt(np.mean(err[keep] ** 2))),
            "rms_error_fast": float(np.sqrt(np.mean(err[fast] ** 2))),
            "rms_error_slow": float(np.sqrt(np.mean(err[slow] ** 2))),
            "mean_window_fast": float(np.mean(out.window[fast])),
            "max_window_slow": int(np.max(out.window[slow])),
            "high_speed_share": HIGH_SPEED_SHARE,
            "fast_share": float(np.count_nonzero(fast) / np.count_nonzero(keep)),
        }
    return {
        "amplitude": amplitude,
        "rows": _rows(frame, ("estimator.kind",)),
        "open_loop": open_loop,
        "series": series,
        "steps_total": _steps(base),
    }


#: The terms of the law in the mismatch study, per row: (adaptive, robust,
#: non-parametric bound rho); ``None`` keeps the configuration's rho.
MISMATCH_TERMS: tuple[tuple[bool, bool, float | None], ...] = (
    (True, True, None),
    (False, True, None),
    (True, False, None),
    (True, True, 0.0),
    (False, False, None),
)


def mismatch(base: SimConfig) -> dict[str, Any]:
    """(c) Plant friction (B, Fc, Fs) at 70, 100 and 130 % of Table 1, the
    controller kept on Table 1, with every term, without the adaptive term,
    without the robust terms (u_pv and u_u), without the non-parametric one
    alone (rho = 0), and with neither the adaptive nor the robust terms."""
    f = base.plant.friction
    ctl = base.controller.replace(nominal=FrictionConfig())
    rho = base.controller.nonparametric_bound
    samples = [
        {
            "plant.friction.viscous": f.viscous * s,
            "plant.friction.coulomb": f.coulomb * s,
            "plant.friction.static": f.static * s,
            "controller.adaptive": a,
            "controller.robust": r,
            "controller.nonparametric_bound": rho if bound is None else bound,
        }
        for s in (0.7, 1.0, 1.3)
        for a, r, bound in MISMATCH_TERMS
    ]
    frame = sweep(base.replace(controller=ctl), samples=samples)
    frame["friction_scale"] = frame["plant.friction.coulomb"] / f.coulomb
    keys = (
        "friction_scale",
        "controller.adaptive",
        "controller.robust",
        "controller.nonparametric_bound",
    )
    return {"rows": _rows(frame, keys), "steps_total": _steps(base)}


def uneven_encoder(base: SimConfig) -> dict[str, Any]:
    """(d) The paper run with edge tolerance 0.2 and 0.45 counts: tracking,
    and eq. 6 against the ideal bound 2R/(jT) and the widened 2R_w/(jT)."""
    out: dict[str, Any] = {}
    for tol in EDGE_TOLERANCES:
        cfg = base.replace(encoder=EncoderConfig(edge_tolerance=tol))
        run = simulate(cfg)
        r_w = (1 + 2 * tol) * run.resolution
        out[f"{tol:g}"] = {
            "edge_tolerance": tol,
            "run": run_metrics(run, 0.5),
            "ideal_bound": bound_check([run]),
            "widened_bound": bound_check([run], r_w),
        }
    return out
