"""Open loop: the knob sweeps (the Pareto curves), the tunings they give and
the table of every estimator on every known motion."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from encoder_ctrl.comparison.catalog import CATALOG, Tuning
from encoder_ctrl.comparison.measures import (
    at_delay,
    bound_check,
    lowest_noise_within,
    measures,
    pareto_front,
)
from encoder_ctrl.comparison.motions import Motion

__all__ = [
    "DELAY_TARGETS_S",
    "TIE",
    "TUNING_DELAY_S",
    "best_at",
    "open_loop",
    "run_estimator",
    "stated_tunings",
    "sweep",
]

#: The delays at which the estimators are compared on the paper motion [s].
DELAY_TARGETS_S = (0.020, 0.100)
#: The stated tuning of each estimator: its lowest-noise tuning with at most
#: this delay on the paper motion [s].
TUNING_DELAY_S = 0.020

Tick = Callable[[str], None]


def run_estimator(name: str, tuning: Tuning, counts: Any, resolution: float, period: float) -> Any:
    """The ``Estimates`` of estimator ``name`` at ``tuning`` on ``counts``."""
    return CATALOG[name].make(resolution, period, tuning).process(counts)


def sweep(motion: Motion, names: Sequence[str], quick: bool, tick: Tick) -> dict[str, Any]:
    """Every tuning of every estimator's grid on ``motion``: the "Comparison
    measures" of docs/method.rst for each point and the indices of the Pareto front."""
    out: dict[str, Any] = {}
    for name in names:
        points = []
        for tuning in CATALOG[name].grid(motion.resolution, motion.period, quick):
            est = run_estimator(name, tuning, motion.counts, motion.resolution, motion.period)
            m = measures(est.velocity, motion.vbar, motion.period, motion.skip, motion.max_lag)
            points.append({"tuning": tuning, **m})
        tick(f"sweep {name}")
        out[name] = {"points": points, "front": pareto_front(points)}
    return out


def stated_tunings(sweeps: dict[str, Any], delay_s: float = TUNING_DELAY_S) -> dict[str, Any]:
    """Each estimator's lowest-noise swept tuning with at most ``delay_s`` of delay."""
    out = {}
    for name, s in sweeps.items():
        point = s["points"][lowest_noise_within(s["points"], delay_s)]
        out[name] = {**point, "described": CATALOG[name].describe(point["tuning"])}
    return out


#: Noises within this factor of the lowest tie; the residual then decides.
TIE = 1.05


def best_at(sweeps: dict[str, Any], delay_s: float) -> dict[str, Any]:
    """The comparison at equal delay: each estimator's noise and residual at
    exactly ``delay_s`` along its Pareto front (interpolated between swept
    tunings), its least noisy swept tuning within ``delay_s``, and the
    least noisy estimator; estimators within :data:`TIE` of the lowest noise
    tie, and the lowest residual among them wins."""
    rows = {}
    for name, s in sweeps.items():
        p = s["points"][lowest_noise_within(s["points"], delay_s)]
        rows[name] = {
            "tuning": CATALOG[name].describe(p["tuning"]),
            "delay_s": p["delay_s"],
            "noise": p["noise"],
            "residual": p["residual"],
            "within": p["delay_s"] <= delay_s + 1e-12,
            "at_delay": at_delay(s["points"], s["front"], delay_s),
        }
    reach = {n: r["at_delay"] for n, r in rows.items() if r["at_delay"] is not None}
    ranked = sorted(reach, key=lambda n: reach[n]["noise"])
    tied = [n for n in ranked if reach[n]["noise"] <= TIE * reach[ranked[0]]["noise"]]
    best = min(tied, key=lambda n: reach[n]["residual"]) if tied else None
    others = [n for n in ranked if n != best]
    return {
        "delay_s": delay_s,
        "best": best,
        "tied": tied if len(tied) > 1 else [],
        "runner_up": others[0] if others else None,
        "estimators": rows,
    }


def open_loop(
    motions: Sequence[Motion], tunings: dict[str, Any], tick: Tick
) -> list[dict[str, Any]]:
    """Each estimator at its stated tuning on each motion: the "Comparison
    measures" of docs/method.rst and, where it certifies one, the bound check."""
    rows = []
    for motion in motions:
        for name, stated in tunings.items():
            est = run_estimator(
                name, stated["tuning"], motion.counts, motion.resolution, motion.period
            )
            m = measures(est.velocity, motion.vbar, motion.period, motion.skip, motion.max_lag)
            row: dict[str, Any] = {
                "motion": motion.name,
                "estimator": name,
                "tuning": stated["described"],
                **m,
                "lag_identifiable": motion.lag_identifiable,
                "v_R": motion.resolution / motion.period,
                "finite": bool(np.all(np.isfinite(est.velocity))),
            }
            if CATALOG[name].has_bound and (name != "foaw" or stated["tuning"]["fit"] == "end"):
                row["bound_check"] = bound_check(
                    motion.position, est.velocity, est.window, est.bound, motion.period
                )
            rows.append(row)
        tick(f"open loop {motion.name}")
    return rows
