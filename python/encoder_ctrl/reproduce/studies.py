"""The experiments of the reproduction and the measures taken on them.

Closed loop (:func:`simulate` on the paper preset): the paper's tracking run,
the vibration runs on the flexible plant, the PD baseline. Identification:
Table 1 from simulated experiments on the paper's plant, and the paper run
again with the identified nominal parameters. Open loop (the
estimators on counts of a known motion): Fig. 3 estimation, Fig. 4 relative
accuracy, delay versus speed. Every function returns data; nothing here
plots, judges or writes.
"""

from __future__ import annotations

import dataclasses as dc
import warnings
from collections.abc import Iterable
from typing import Any

import numpy as np

from encoder_ctrl.encoder import Encoder
from encoder_ctrl.estimators import (
    BackwardDifference,
    Differentiator,
    Euler,
    Foaw,
    KalmanFilter,
)
from encoder_ctrl.preset import PAPER
from encoder_ctrl.reproduce.lugre_study import study_integrator
from encoder_ctrl.reproduce.measures import (
    Array,
    bound_check,
    measure_delay,
    noise_without_jumps,
    rms,
    roughness,
    run_metrics,
)
from encoder_ctrl.simulation import (
    ControllerConfig,
    EstimatorConfig,
    FlexibleConfig,
    FrictionConfig,
    SimConfig,
    SimResult,
    WindowAtCapWarning,
    simulate,
)

__all__ = [
    "REL_ACCURACIES",
    "RUN_FIELDS",
    "SETTLE_S",
    "VIBRATION_ESTIMATORS",
    "Array",
    "bound_check",
    "delay_speeds",
    "delay_vs_speed",
    "est_min_pulses",
    "estimation",
    "identification",
    "measure_delay",
    "paper_config",
    "paper_run",
    "friction_variants",
    "nominal_law_run",
    "pd_baseline_run",
    "relative_accuracy",
    "roughness",
    "run_duration",
    "run_metrics",
    "reversals",
    "slow_motion",
    "vibration_runs",
]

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

#: The relative accuracies ``r`` of Fig. 4.
REL_ACCURACIES = (0.10, 0.05, 0.02, 0.01)

#: The estimators of the vibration experiment, in the order they are run:
#: the paper's, the two it names as vibrating, and the two alternatives it
#: names (adaptive windowing, Kalman filtering; ``docs/method.rst``, *Peer
#: estimators*), each at its
#: configuration default.
VIBRATION_ESTIMATORS = ("backward", "euler", "differentiator", "foaw", "kalman")

#: Start of the closed-loop runs left out of the delay measurement [s].
SETTLE_S = 0.5

_QUICK_DURATION_S = 2.5


# --------------------------------------------------------------- closed loop


def run_duration(quick: bool) -> float:
    """Length of the closed-loop runs and of the slow motion [s]."""
    return _QUICK_DURATION_S if quick else SimConfig.paper().duration


def paper_config(duration: float) -> SimConfig:
    """The paper's experiment (decomposition controller, backward estimator)."""
    return SimConfig.paper().replace(duration=duration)


def paper_run(base: SimConfig) -> SimResult:
    """The paper's tracking experiment (Figs. 5-7)."""
    return simulate(base)


def vibration_runs(base: SimConfig) -> dict[str, SimResult]:
    """The same Table 2 gains on the plant with the flexible mode, with each
    of :data:`VIBRATION_ESTIMATORS`."""
    flexible_plant = dc.replace(base.plant, flexible=FlexibleConfig())
    return {
        kind: simulate(base.replace(plant=flexible_plant, estimator=EstimatorConfig(kind=kind)))
        for kind in VIBRATION_ESTIMATORS
    }


def pd_baseline_run(base: SimConfig) -> SimResult:
    """The same lambda-law without friction terms."""
    return simulate(base.replace(controller=ControllerConfig(kind="pd")))


def nominal_law_run(base: SimConfig) -> SimResult:
    """The nominal law alone (tau0 of eq. 24: Table 1's friction fed
    forward, no adaptive or robust term)."""
    return simulate(base.replace(controller=base.controller.replace(kind="nominal")))


def friction_variants(base: SimConfig) -> dict[str, dict[str, Any]]:
    """The paper loop on the plant without static friction (``Fs = 0``) and
    without any friction (the nominal kept on Table 1): each run's steps,
    error (``None`` when it completed), stick-slip transitions and RMS error
    [counts], as a sweep reports them (a run that stops is a row, not an
    exception)."""
    from encoder_ctrl.sweeps import sweep

    samples = {
        "no_static_friction": {"plant.friction.static": 0.0},
        "no_friction": {
            "plant.friction.viscous": 0.0,
            "plant.friction.coulomb": 0.0,
            "plant.friction.static": 0.0,
            "plant.ripple_amplitude": 0.0,
        },
    }
    ctl = base.controller.replace(nominal=base.controller.nominal or FrictionConfig())
    frame = sweep(base.replace(controller=ctl), samples=list(samples.values()))
    out: dict[str, dict[str, Any]] = {}
    for name, (_, row) in zip(samples, frame.iterrows()):
        err = row["error"]
        out[name] = {
            "steps": int(row["steps"]),
            "steps_total": int(round(base.duration / base.period)),
            "error": err if isinstance(err, str) else None,
            "stick_slip_transitions": float(row["stick_slip_transitions"]),
            "rms_error_counts": float(row["rms_error_counts"]),
            "seconds": int(row["steps"]) * base.period,
        }
    return out


# ----------------------------------------------------------------- open loop


def slow_motion(duration: float) -> dict[str, Array]:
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


def reversals(t: Array) -> int:
    """Reversals of the Fig. 5 motion (velocity ``a w sin(w t)``) within ``t``."""
    return int(t[-1] * PAPER["reference_angular_frequency"] / np.pi - 1e-9)


def estimation(motion: dict[str, Array]) -> dict[str, Any]:
    """Fig. 3: the estimators at slow motion against the "laser calibrator",
    the true mean velocity over the last period: the paper's backward
    difference, the drive's differentiator and Euler, and the alternatives
    the paper names, FOAW (end-fit, ``m = 200``, ``delta = 1``) and the
    Kalman filter (the preset's ``q``, ``r = R^2/12``)."""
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
        # The paper's named alternatives (FOAW, Kalman) at their defaults.
        "foaw": Foaw(R, T, PAPER["max_steps"], PAPER["foaw_noise_band"]).process(counts).velocity,
        "kalman": KalmanFilter(R, T, PAPER["kalman_accel_noise"]).process(counts).velocity,
    }
    summary = {}
    for name, v in est.items():
        delay, residual = measure_delay(t, v, truth, 0.5, T)
        summary[name] = {
            "delay_s": delay,
            "noise": roughness(v),
            "noise_without_reversal_jumps": noise_without_jumps(v, reversals(t)),
            "residual": residual,
            "rms_error": rms(v - truth),
        }
    return {"t": t, "truth": truth, "estimates": est, "summary": summary}


def relative_accuracy(motion: dict[str, Array]) -> dict[str, Any]:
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
                "noise_without_reversal_jumps": noise_without_jumps(est.velocity, reversals(t)),
                "residual": residual,
                "mean_window": float(np.mean(est.window)),
            }
        )
    return out


def est_min_pulses(rel_accuracy: float) -> int:
    """``s`` for ``r`` exactly as the estimator computes it."""
    return BackwardDifference(1.0, 1.0, rel_accuracy=rel_accuracy, max_steps=1).min_pulses


def delay_speeds(quick: bool) -> tuple[tuple[float, ...], float]:
    """The speeds [v_R] of the delay study and the length of each ramp [s]."""
    if quick:
        return (0.5, 2.0, 8.0), 6.0
    return (0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0), 20.0


def delay_vs_speed(speeds_in_vr: Iterable[float], duration: float) -> dict[str, Any]:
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


# ------------------------------------------------------------ identification

#: The paper's Table 1 (the friction of eq. 13 and M) by the names of the
#: fitted values.
TABLE_1 = {
    "inertia": PAPER["inertia"],
    "viscous": PAPER["viscous_friction"],
    "coulomb": PAPER["coulomb_friction"],
    "static": PAPER["static_friction"],
    "stribeck": PAPER["stribeck"],
}


def _closed_loop_with(base: SimConfig, ident: Any) -> float:
    """RMS error [rad] of ``base`` run with ``ident``'s nominal model and inertia."""
    loaded = SimConfig.from_toml_string(ident.to_toml()).controller
    fitted = base.replace(
        controller=base.controller.replace(inertia=loaded.inertia, nominal=loaded.nominal)
    )
    return float(simulate(fitted).metrics()["rms_error_rad"])


def identification(base: SimConfig, paper: SimResult, quick: bool) -> dict[str, Any]:
    """Table 1 identified from simulated experiments on the paper's plant.

    The experiments of :func:`encoder_ctrl.identify.run_experiments` (quick:
    the short ones, without breakaway ramps), fitted; then ``base`` run with
    the identified nominal parameters, its RMS error against ``paper``'s;
    and the same data made less clean (:func:`identification_robustness`).
    """
    from encoder_ctrl.identify import run_experiments

    data = run_experiments(base, quick=quick, breakaway=not quick)
    ident = data.fit()
    rms = _closed_loop_with(base, ident)
    rms_true = paper.metrics()["rms_error_rad"]
    values = ident.values()
    stderr = {"inertia": ident.inertia.stderr if ident.inertia else float("nan")}
    stderr.update(ident.friction.stderr)
    return {
        "ident": ident,
        "summary": {
            "fitted": values,
            "stderr": {k: stderr[k] for k in values},
            "table_1": {k: TABLE_1[k] for k in values},
            "relative_error": {k: values[k] / TABLE_1[k] - 1 for k in values},
            "ripple": None
            if ident.ripple is None
            else {
                "amplitude": ident.ripple.amplitude,
                "period": ident.ripple.period,
                "phase": ident.ripple.phase,
                "detected": ident.ripple.detected,
            },
            "speeds": int(ident.friction.n_speeds),
            "speeds_commanded": int(len(np.unique(np.abs(data.command)))),
            "rms_error_identified": rms,
            "rms_error_true": rms_true,
            "rms_ratio": rms / rms_true,
            "warnings": list(ident.friction.warnings),
            "robustness": identification_robustness(base, data, rms_true, quick),
        },
    }


#: Torque noise [N m] on each measured torque of the identification's data.
TORQUE_NOISE = (0.02, 0.1)

#: Errors of the torque constant (every measured torque scaled by 1 + e).
TORQUE_CONSTANT_ERRORS = (-0.05, 0.05)

#: Noisy trials per noise level (quick: 5).
IDENT_TRIALS = 20

#: The closed loop with an identified model counts as good within this
#: factor of the RMS error with Table 1 (project-derived).
IDENT_RMS_RATIO = 1.1


def _noisy(data: Any, sigma: float, rng: np.random.Generator) -> Any:
    return dc.replace(
        data,
        torque=data.torque + rng.normal(0.0, sigma, np.shape(data.torque)),
        breakaway=data.breakaway + rng.normal(0.0, sigma, np.shape(data.breakaway)),
    )


def _scaled(data: Any, factor: float) -> Any:
    return dc.replace(
        data,
        torque=data.torque * factor,
        breakaway=data.breakaway * factor,
        ripple_torque=data.ripple_torque * factor,
        step_torque=[s * factor for s in data.step_torque],
    )


def _fit_row(name: str, datasets: list[Any], runs_on: SimConfig, rms_true: float) -> dict[str, Any]:
    """Fit each dataset (warnings kept), each parameter's relative error
    against Table 1, and the closed loop on ``runs_on`` with each fit as a
    ratio to ``rms_true``."""
    values, ratios, failures, said = [], [], [], []
    for d in datasets:
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                ident = d.fit()
        except ValueError as err:
            failures.append(str(err))
            continue
        said += [str(w.message) for w in caught if str(w.message) not in said]
        values.append(ident.values())
        ratios.append(_closed_loop_with(runs_on, ident) / rms_true)
    params = {}
    for k in TABLE_1:
        errs = [v[k] / TABLE_1[k] - 1 for v in values if k in v]
        if errs:
            got = [v[k] for v in values if k in v]
            params[k] = {
                "min_error": float(min(errs)),
                "max_error": float(max(errs)),
                "spread": float(np.std(got) / abs(np.mean(got))) if len(got) > 1 else 0.0,
            }
    return {
        "case": name,
        "trials": len(datasets),
        "failed": failures,
        "params": params,
        "rms_ratio_min": float(min(ratios)) if ratios else float("nan"),
        "rms_ratio_max": float(max(ratios)) if ratios else float("nan"),
        "good": bool(ratios) and not failures and max(ratios) <= IDENT_RMS_RATIO,
        "warnings": said[:5],
    }


#: Bristle stiffnesses [N m/rad] of the LuGre plants identified with the
#: static model (the LuGre study's).
LUGRE_IDENT_STIFFNESSES = (1e4, 1e5, 1e6)


def lugre_identification(
    base: SimConfig, quick: bool, stiffnesses: Iterable[float] = LUGRE_IDENT_STIFFNESSES
) -> list[dict[str, Any]]:
    """The static model (eq. 13) identified on a plant whose friction is not
    eq. 13: the LuGre plant at each bristle stiffness (its steady state is
    Table 1's map, its breakaway depends on how fast the torque rises), the
    same experiments as the paper plant's without the presliding ones, with
    and without the breakaway ramps (quick: without only), the
    fit's relative errors against Table 1 and its warnings, and the closed
    loop on the LuGre plant with the identified model against the same loop
    with Table 1's static part as its nominal model."""
    from encoder_ctrl.identify import run_experiments

    rows = []
    for sigma0 in stiffnesses:
        plant = base.update(
            {"plant.friction.kind": "lugre", "plant.friction.bristle_stiffness": sigma0}
        )
        plant = plant.replace(plant=plant.plant.replace(integrator=study_integrator(base)))
        with warnings.catch_warnings():
            # the paper's window at its cap is the preset's (claim 12 reports it)
            warnings.simplefilter("ignore", WindowAtCapWarning)
            rms_true = float(simulate(plant).metrics()["rms_error_rad"])
        for breakaway in (False,) if quick else (True, False):
            data = run_experiments(plant, quick=quick, breakaway=breakaway, presliding=False)
            name = f"LuGre plant, sigma0 = {sigma0:g} N m/rad, " + (
                "every experiment" if breakaway else "without the breakaway ramps"
            )
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", WindowAtCapWarning)
                row = _fit_row(name, [data], plant, rms_true)
            row["lugre"] = {
                "bristle_stiffness": sigma0,
                "breakaway": breakaway,
                # the ramps were run but left out of the fit (presliding creep)
                "ramps_left_out": bool(breakaway and data.creep),
                "breakaway_note": data.breakaway_note if breakaway else "",
                "rms_error_table_1": rms_true,
            }
            rows.append(row)
    return rows


def identification_robustness(
    base: SimConfig,
    data: Any,
    rms_true: float,
    quick: bool,
    lugre: Iterable[float] = LUGRE_IDENT_STIFFNESSES,
) -> dict[str, Any]:
    """The identification on data less clean than the simulation's: Gaussian
    torque noise of each of :data:`TORQUE_NOISE` on every measured mean and
    breakaway torque (:data:`IDENT_TRIALS` seeded trials each), a torque
    constant off by each of :data:`TORQUE_CONSTANT_ERRORS`, and the LuGre
    plant at each stiffness of ``lugre`` identified with the static model
    (:func:`lugre_identification`). Per case: each parameter's relative
    error against Table 1 (least, largest, and the spread: standard
    deviation over mean), and the closed loop's RMS error with the
    identified model as a ratio to Table 1's on the same plant (least,
    largest), with the verdict that every trial stays within
    :data:`IDENT_RMS_RATIO`."""
    trials = 5 if quick else IDENT_TRIALS
    cases: list[tuple[str, list[Any]]] = []
    for i, sigma in enumerate(TORQUE_NOISE):
        runs = [
            _noisy(data, sigma, np.random.default_rng(1000 * (i + 1) + k)) for k in range(trials)
        ]
        cases.append((f"torque noise {sigma:g} N m", runs))
    for e in TORQUE_CONSTANT_ERRORS:
        cases.append((f"torque constant {100 * e:+.0f} %", [_scaled(data, 1 + e)]))
    rows = [_fit_row(name, datasets, base, rms_true) for name, datasets in cases]
    rows += lugre_identification(base, quick, lugre)
    return {
        "criterion": "project-derived: the closed loop with the identified model within "
        f"{IDENT_RMS_RATIO}x the RMS error with Table 1 (on the same plant) in every trial",
        "rows": rows,
        "verdict": "holds" if all(r["good"] for r in rows) else "does not hold",
    }
