"""Closed loop: each estimator, at its stated tuning, in the paper's loop
(the timing of ``docs/method.rst``, the decomposition controller with the Table 2
gains), on the rigid joint and on the joint with the flexible mode."""

from __future__ import annotations

import dataclasses as dc
from collections.abc import Callable
from typing import Any

import numpy as np

from encoder_ctrl.comparison.catalog import CATALOG, PAPER_BACKWARD
from encoder_ctrl.simulation import EstimatorConfig, FlexibleConfig, SimConfig, SimResult, simulate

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
    flexible = config.replace(plant=dc.replace(config.plant, flexible=FlexibleConfig()))
    return simulate(config), simulate(flexible)


def closed_loop(
    tunings: dict[str, Any], duration: float, tick: Callable[[str], None]
) -> list[dict[str, Any]]:
    """RMS and max tracking error and torque chatter on the rigid joint, link
    vibration (RMS spring deflection) and chatter on the flexible one, for
    the paper's own backward tuning and each estimator's stated tuning."""
    base = SimConfig.paper().replace(duration=duration)
    cases: list[tuple[str, str, EstimatorConfig]] = [
        (
            "backward (paper preset)",
            CATALOG["backward"].describe(PAPER_BACKWARD),
            EstimatorConfig(kind="backward", **PAPER_BACKWARD),
        )
    ]
    for name, stated in tunings.items():
        cases.append((name, stated["described"], CATALOG[name].config(stated["tuning"])))
    rows = []
    for name, described, estimator in cases:
        rigid, flexible = _runs(base.replace(estimator=estimator))
        rows.append({"estimator": name, "tuning": described, **_row(rigid, flexible)})
        tick(f"closed loop {name}")
    return rows
