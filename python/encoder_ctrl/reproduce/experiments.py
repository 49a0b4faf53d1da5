"""The section 4 experiments beyond the paper run, as batches (:func:`sweep`).

Sub-steps (5, 10, 20 RK4), the vibration sensitivity map (claim 4), reduced
gains, high speed, friction mismatch with the adaptive and the robust term
switched off, and an encoder with uneven edges. Every function returns data.
"""

from __future__ import annotations

import dataclasses as dc
import warnings
from typing import Any

import numpy as np

from encoder_ctrl.preset import PAPER
from encoder_ctrl.reproduce.measures import bound_check, run_metrics
from encoder_ctrl.simulation import (
    EncoderConfig,
    EstimatorConfig,
    FlexibleConfig,
    FrictionConfig,
    SimConfig,
    SimResult,
    WindowAtCapWarning,
    simulate,
)
from encoder_ctrl.sweeps import sweep

__all__ = [
    "EDGE_TOLERANCES",
    "GAIN_SCALES",
    "SENSITIVITY",
    "SUBSTEPS",
    "flexible",
    "gain_sample",
    "high_speed",
    "mismatch",
    "reduced_gains",
    "sensitivity",
    "sliding_and_peak",
    "substep_study",
    "uneven_encoder",
]

#: RK4 sub-steps compared.
SUBSTEPS = (5, 10, 20)

#: The vibration map: one field at a time around the preset.
SENSITIVITY: dict[str, tuple[float, ...]] = {
    "plant.flexible.frequency_hz": (40.0, 80.0, 160.0),
    "plant.flexible.damping_ratio": (0.005, 0.02, 0.1),
    "plant.flexible.link_fraction": (0.2, 0.5, 0.8),
    "estimator.max_steps": (50, 200, 1000),
    "estimator.cutoff_hz": (25.0, 50.0, 100.0, 200.0),
}

#: Scales of the feedback gains (lambda g, kappa g^2, eps / g: the rule of
#: :func:`encoder_ctrl.guidance.scaled_gains`).
GAIN_SCALES = (1.0, 0.5, 0.25, 0.125)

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
    cols = [c for c in (*keys, *_FIELDS) if c in frame.columns]
    out: list[dict[str, Any]] = frame[cols].to_dict("records")
    return out


def substep_study(base: SimConfig) -> dict[str, Any]:
    """Every reported metric at 5, 10 and 20 RK4 sub-steps: the paper run
    (rigid) and the vibration runs (flexible), and on the flexible Euler run
    where the counts of 5 and 10 sub-steps part."""
    base = base.update({"plant.integrator": "rk4"})
    rigid = sweep(base, grid={"plant.substeps": list(SUBSTEPS)})
    rigid["estimator.kind"] = "backward"
    rigid["plant"] = "rigid"
    flex = sweep(
        flexible(base), grid={"estimator.kind": list(_KINDS), "plant.substeps": [*SUBSTEPS]}
    )
    flex["plant"] = "flexible"
    rows = _rows(rigid, ("plant", "estimator.kind", "plant.substeps")) + _rows(
        flex, ("plant", "estimator.kind", "plant.substeps")
    )
    euler = flexible(base).replace(estimator=EstimatorConfig(kind="euler"))
    counts = [
        simulate(euler.replace(plant=dc.replace(euler.plant, substeps=n))).count for n in (5, 10)
    ]
    differ = np.flatnonzero(counts[0] != counts[1])
    return {
        "rows": rows,
        "euler_counts_differ": int(len(differ)),
        "euler_counts_first_differ_s": float(differ[0] * base.period) if len(differ) else None,
    }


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
                    }
                )
    return {"points": points}


def _recorded(
    flex: SimConfig, field: str, value: float, kinds: list[str]
) -> dict[str, dict[str, float]]:
    """Recorded-run metrics of each estimator at one point of the map."""
    return {
        k: run_metrics(
            simulate(flex.update({"estimator.kind": k, **({field: value} if k in kinds else {})})),
            0.5,
        )
        for k in _KINDS
    }


def sliding_and_peak(vib: dict[str, SimResult]) -> dict[str, dict[str, float]]:
    """Whole-run, sliding-only and peak deflection ratios at the preset."""
    m = {k: run_metrics(r, 0.5) for k, r in vib.items()}
    ref = m["backward"]
    return {
        k: {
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


def reduced_gains(base: SimConfig) -> dict[str, Any]:
    """(a) Each estimator (FOAW and Kalman too) on the flexible plant at each
    of :data:`GAIN_SCALES`."""
    frame = sweep(
        flexible(base),
        grid={"estimator.kind": list(_ALL_KINDS)},
        samples=[gain_sample(g) for g in GAIN_SCALES],
    )
    frame["gain_scale"] = frame["controller.error_pole"] / PAPER["error_pole"]
    return {"rows": _rows(frame, ("estimator.kind", "gain_scale"))}


def high_speed(base: SimConfig, amplitude: float = 0.3) -> dict[str, Any]:
    """(b) The Fig. 5 motion at ``amplitude`` [rad] (100x the paper's: peak
    0.47 rad/s, 470 v_R), rigid plant, every estimator."""
    frame = sweep(
        base.replace(reference=base.reference.replace(amplitude=amplitude)),
        grid={"estimator.kind": list(_ALL_KINDS)},
    )
    return {"amplitude": amplitude, "rows": _rows(frame, ("estimator.kind",))}


def mismatch(base: SimConfig) -> dict[str, Any]:
    """(c) Plant friction (B, Fc, Fs) at 70, 100 and 130 % of Table 1, the
    controller kept on Table 1, with both terms, without the adaptive and
    without the robust term."""
    f = base.plant.friction
    ctl = base.controller.replace(nominal=FrictionConfig())
    samples = [
        {
            "plant.friction.viscous": f.viscous * s,
            "plant.friction.coulomb": f.coulomb * s,
            "plant.friction.static": f.static * s,
            "controller.adaptive": a,
            "controller.robust": r,
        }
        for s in (0.7, 1.0, 1.3)
        for a, r in ((True, True), (False, True), (True, False))
    ]
    frame = sweep(base.replace(controller=ctl), samples=samples)
    frame["friction_scale"] = frame["plant.friction.coulomb"] / f.coulomb
    return {"rows": _rows(frame, ("friction_scale", "controller.adaptive", "controller.robust"))}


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
