"""Closed loop: each estimator, at its stated tuning, in a closed loop: the
paper's (the timing of ``docs/method.rst``, the decomposition controller
with the Table 2 gains) or a configuration's own (its plant, controller,
reference and period), on the rigid joint and on the joint with a flexible
mode (the configuration's ``plant.flexible``, else the default one)."""

from __future__ import annotations

import dataclasses as dc
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from encoder_ctrl.comparison.catalog import CATALOG, PAPER_BACKWARD
from encoder_ctrl.simulation import (
    EstimatorConfig,
    FlexibleConfig,
    SimConfig,
    SimResult,
    WindowAtCapWarning,
    simulate,
)

__all__ = ["closed_loop"]


def _rms(x: Any) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def _row(rigid: SimResult, flexible: SimResult) -> dict[str, float]:
    m, f = rigid.metrics(), flexible.metrics()
    return {
        "rms_error_counts": m["rms_error_counts"],
        "max_error_counts": m["max_error_counts"],
        "rms_error_rad": m["rms_error_rad"],
        "torque_chatter": m["rms_torque_step"],
        "time_stuck": m["fraction_stuck"],
        "flexible_rms_error_counts": f["rms_error_counts"],
        "flexible_torque_chatter": f["rms_torque_step"],
        "link_vibration": _rms(flexible.link_position - flexible.position),
    }


def _runs(config: SimConfig) -> tuple[SimResult, SimResult]:
    mode = config.plant.flexible or FlexibleConfig()
    rigid = config.replace(plant=dc.replace(config.plant, flexible=None))
    flexible = config.replace(plant=dc.replace(config.plant, flexible=mode))
    with warnings.catch_warnings():  # the table shows each tuning's behaviour
        warnings.simplefilter("ignore", WindowAtCapWarning)
        return simulate(rigid), simulate(flexible)


def closed_loop(
    tunings: dict[str, Any],
    duration: float,
    tick: Callable[[str], None],
    config: SimConfig | None = None,
) -> list[dict[str, Any]]:
    """RMS and max tracking error and torque chatter on the rigid joint, link
    vibration (RMS spring deflection) and chatter on the flexible one, for
    the configuration's own estimator (the paper preset's backward tuning
    without ``config``) and each estimator's stated tuning."""
    base = (SimConfig.paper() if config is None else config).replace(duration=duration)
    if config is None:
        own = ("backward (paper preset)", EstimatorConfig(kind="backward", **PAPER_BACKWARD))
    else:
        own = ("the configuration's estimator", config.estimator)
    described = (
        CATALOG["backward"].describe(PAPER_BACKWARD)
        if config is None
        else ", ".join(f"{k}={v}" for k, v in own[1].to_dict().items())
    )
    cases: list[tuple[str, str, EstimatorConfig]] = [(own[0], described, own[1])]
    for name, stated in tunings.items():
        cases.append((name, stated["described"], CATALOG[name].config(stated["tuning"])))
    rows = []
    for name, described, estimator in cases:
        rigid, flexible = _runs(base.replace(estimator=estimator))
        rows.append({"estimator": name, "tuning": described, **_row(rigid, flexible)})
        tick(f"closed loop {name}")
    return rows
