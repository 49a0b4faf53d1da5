"""The estimators of the comparison, each with its knob and the knob's sweep.

Every grid is written in units of the encoder and the period (counts,
seconds, fractions of a limit), so the same sweep serves the paper's
1 kHz, 1,024,000-pulse encoder and a 200 Hz micromouse log. A tuning is a
dict of the estimator's configuration fields; the estimator is built from
that configuration by the core (:func:`~encoder_ctrl.estimators.estimator_from_config`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from encoder_ctrl.estimators import Estimator, TrackingLoop, estimator_from_config
from encoder_ctrl.preset import PAPER
from encoder_ctrl.simulation import EstimatorConfig

__all__ = ["CATALOG", "NAMES", "PAPER_BACKWARD", "Kind", "Tuning", "parse_estimators"]

Tuning = dict[str, Any]


def _window(seconds: float, period: float, cap: int = 1 << 16) -> int:
    return int(min(cap, max(1, round(seconds / period))))


@dataclass(frozen=True)
class Kind:
    """One estimator of the comparison.

    ``kind`` is its configuration kind; ``grid(R, T, quick)`` the tunings of
    its sweep; ``make(R, T, tuning)`` builds it. ``has_bound``: whether it
    certifies ``|vbar - vhat| <= bound`` (checked in the open-loop table).
    """

    name: str
    label: str
    kind: str
    knob: str
    grid: Callable[[float, float, bool], list[Tuning]]
    has_bound: bool

    def config(self, tuning: Tuning) -> EstimatorConfig:
        """The configuration of this estimator at ``tuning`` (for the closed loop)."""
        return EstimatorConfig(kind=self.kind, **tuning)

    def make(self, resolution: float, period: float, tuning: Tuning) -> Estimator:
        """The estimator at ``tuning``, built by the core from :meth:`config`
        at resolution ``R`` [rad] and period ``T`` [s]."""
        return estimator_from_config(self.config(tuning), resolution=resolution, period=period)

    def describe(self, tuning: Tuning) -> str:
        """The tuning in words, e.g. ``min_pulses=20, max_steps=1000``."""
        return ", ".join(f"{k}={_fmt(v)}" for k, v in tuning.items()) or "no knob"


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


def _thin(values: Sequence[Any], quick: bool) -> list[Any]:
    """Every value, or (quick) every other one and the last."""
    if not quick:
        return list(values)
    kept = list(values[::2])
    if values[-1] not in kept:
        kept.append(values[-1])
    return kept


def _backward_grid(R: float, T: float, quick: bool) -> list[Tuning]:
    windows = sorted({_window(s, T) for s in _thin([0.05, 0.1, 0.2, 0.5, 1.0], quick)})
    pulses = _thin([1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 70, 100, 150, 200], quick)
    return [{"min_pulses": s, "max_steps": m} for m in windows for s in pulses]


def _foaw_grid(fit: str) -> Callable[[float, float, bool], list[Tuning]]:
    def grid(R: float, T: float, quick: bool) -> list[Tuning]:
        seconds = _thin([0.005, 0.01, 0.02, 0.03, 0.05, 0.1, 0.2, 0.5], quick)
        windows = sorted({max(2, _window(s, T)) for s in seconds})
        bands = _thin([0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0], quick)
        return [{"max_steps": m, "noise_band": d, "fit": fit} for m in windows for d in bands]

    return grid


def _kalman_grid(R: float, T: float, quick: bool) -> list[Tuning]:
    unit = R * R / T**3  # rad^2/s^3: one count^2 per sample^3
    exps = _thin([e / 2 for e in range(-24, -1)], quick)
    return [{"accel_noise": float(unit * 10.0**e)} for e in exps]


def _loop_grid(R: float, T: float, quick: bool) -> list[Tuning]:
    limit = TrackingLoop.max_bandwidth_hz(T)
    fractions = _thin(list(np.geomspace(0.002, 0.9, 18)), quick)
    return [{"bandwidth_hz": float(f * limit)} for f in fractions]


def _differentiator_grid(R: float, T: float, quick: bool) -> list[Tuning]:
    fractions = _thin(list(np.geomspace(2e-4, 0.3, 18)), quick)
    return [{"cutoff_hz": float(f / T)} for f in fractions]


def _fixed_grid(R: float, T: float, quick: bool) -> list[Tuning]:
    seconds = _thin(list(np.geomspace(0.001, 0.3, 14)), quick)
    steps = sorted({_window(s, T) for s in seconds})
    return [{"steps": n} for n in steps]


CATALOG: dict[str, Kind] = {
    k.name: k
    for k in (
        Kind(
            "backward",
            "backward difference (paper)",
            "backward",
            "min_pulses s and max_steps m",
            _backward_grid,
            True,
        ),
        Kind(
            "foaw",
            "FOAW end-fit",
            "foaw",
            "noise_band and max_steps",
            _foaw_grid("end"),
            True,
        ),
        Kind(
            "foaw_best",
            "FOAW best-fit",
            "foaw",
            "noise_band and max_steps",
            _foaw_grid("best"),
            False,
        ),
        Kind(
            "kalman",
            "Kalman filter",
            "kalman",
            "accel_noise q",
            _kalman_grid,
            False,
        ),
        Kind(
            "tracking_loop",
            "tracking loop (ODrive/moteus)",
            "tracking_loop",
            "bandwidth_hz",
            _loop_grid,
            False,
        ),
        Kind(
            "differentiator",
            "drive differentiator",
            "differentiator",
            "cutoff_hz",
            _differentiator_grid,
            False,
        ),
        Kind(
            "fixed",
            "fixed window",
            "fixed",
            "steps",
            _fixed_grid,
            True,
        ),
        Kind(
            "euler",
            "Euler (one step)",
            "euler",
            "none",
            lambda R, T, quick: [{}],
            True,
        ),
    )
}

#: Every estimator's name, in the order of the tables.
NAMES = tuple(CATALOG)

#: The paper's own tuning of its estimator (the paper preset), shown beside the sweep.
PAPER_BACKWARD: Tuning = {"min_pulses": PAPER["min_pulses"], "max_steps": PAPER["max_steps"]}


def parse_estimators(names: str | Sequence[str] | None) -> list[str]:
    """The estimators to compare: all of ``NAMES``, or a comma-separated
    list (or sequence) of them. Raises ``ValueError`` naming an unknown one."""
    if names is None:
        return list(NAMES)
    if not isinstance(names, (str, Sequence)) or isinstance(names, bytes):
        raise TypeError(
            f"compare: estimators must be a comma-separated string or a list of names "
            f"({', '.join(NAMES)}), got {type(names).__name__}"
        )
    items = names.split(",") if isinstance(names, str) else list(names)
    bad = [n for n in items if not isinstance(n, str)]
    if bad:
        raise TypeError(f"compare: estimators must be names ({', '.join(NAMES)}), got {bad[0]!r}")
    chosen = [n.strip() for n in items if n.strip()]
    unknown = [n for n in chosen if n not in CATALOG]
    if unknown or not chosen:
        raise ValueError(
            f"compare: estimators must be a comma-separated list of {', '.join(NAMES)}; "
            f"got {', '.join(unknown) if unknown else 'none'}"
        )
    return list(dict.fromkeys(chosen))
