"""Real encoder logs, which have no truth.

Each estimator's knob is swept on the log's counts as on a known motion,
but measured against a zero-phase smoothed reference, the derivative of a
Savitzky-Golay fit of the counts (``scipy.signal.savgol_filter``, cubic,
:data:`SMOOTH_S` wide): the lag behind that reference and the RMS
difference from it, beside the noise (the RMS sample-to-sample change).
The reference is itself an estimate (it looks ahead, so no causal
estimator can follow it without lag), so agreement with it is agreement,
not accuracy.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from encoder_ctrl.comparison.catalog import CATALOG
from encoder_ctrl.comparison.measures import lowest_noise_within, measures, pareto_front
from encoder_ctrl.encoder import Encoder

__all__ = [
    "LOG_LAG_MIN_S",
    "LOG_LAG_SAMPLES",
    "LOG_MAX_LAG",
    "SMOOTH_S",
    "compare_log",
    "log_budget",
    "smoothed_reference",
]

#: Width of the Savitzky-Golay window of the reference [s] (rounded to an odd
#: number of samples, at least 5).
SMOOTH_S = 0.05
#: Largest lag tried against the reference [samples] (three times the delay
#: budget when that is longer).
LOG_MAX_LAG = 20
#: Each estimator's tuning on a log: its lowest-noise one with at most this
#: lag behind the reference [samples] ...
LOG_LAG_SAMPLES = 2
#: ... or this [s], whichever is longer (two samples of a 4 kHz loop are
#: 0.5 ms, shorter than any smoothing worth the name; at 1 kHz and slower the
#: two samples are the budget).
LOG_LAG_MIN_S = 2e-3


def log_budget(period: float) -> float:
    """The default delay budget on a log [s]: :data:`LOG_LAG_SAMPLES`
    samples or :data:`LOG_LAG_MIN_S`, whichever is longer."""
    return max(LOG_LAG_SAMPLES * period, LOG_LAG_MIN_S)


def _window(period: float) -> int:
    """The reference's window [samples]: :data:`SMOOTH_S`, odd, at least 5."""
    return max(5, int(round(SMOOTH_S / period)) | 1)


def smoothed_reference(
    counts: npt.NDArray[np.int64], resolution: float, period: float
) -> npt.NDArray[np.float64]:
    """The zero-phase reference velocity [rad/s]: the first derivative of a
    cubic Savitzky-Golay fit of the counts over :data:`SMOOTH_S`."""
    from scipy.signal import savgol_filter

    window = _window(period)
    if window > len(counts):
        raise ValueError(f"compare: the log needs at least {window} samples, got {len(counts)}")
    smooth = savgol_filter(counts.astype(np.float64), window, 3, deriv=1, delta=period)
    return np.asarray(smooth * resolution, dtype=np.float64)


def compare_log(
    path: str | Path,
    counts: npt.NDArray[np.int64],
    period: float,
    pulses_per_rev: int,
    names: Sequence[str],
    quick: bool,
    tick: Callable[[str], None],
    max_delay: float | None = None,
) -> dict[str, Any]:
    """Every estimator's sweep on one log against the smoothed reference,
    its Pareto front (noise against lag) and its tuning: the least noisy
    with at most ``max_delay`` [s] of lag (default :func:`log_budget`),
    or, where no swept tuning is that close to the reference (``within``
    false), the one with the shortest lag."""
    budget = log_budget(period) if max_delay is None else max_delay
    max_lag = max(LOG_MAX_LAG, math.ceil(3 * budget / period))
    resolution = Encoder(pulses_per_rev).resolution
    reference = smoothed_reference(counts, resolution, period)
    sweeps: dict[str, Any] = {}
    chosen: dict[str, Any] = {}
    for name in names:
        kind = CATALOG[name]
        points: list[dict[str, Any]] = []
        for tuning in kind.grid(resolution, period, quick):
            v = kind.make(resolution, period, tuning).process(counts).velocity
            m = measures(v, reference, period, max_lag, max_lag)
            points.append({"tuning": tuning, **m, "finite": bool(np.all(np.isfinite(v)))})
        sweeps[name] = {"points": points, "front": pareto_front(points)}
        best = points[lowest_noise_within(points, budget)]
        within = best["delay_s"] <= budget + 1e-12
        chosen[name] = {**best, "described": kind.describe(best["tuning"]), "within": within}
        tick(f"log {Path(path).name} {name}")
    return {
        "path": str(path),
        "samples": len(counts),
        "period": period,
        "pulses_per_rev": pulses_per_rev,
        "resolution": resolution,
        "max_delay_s": budget,
        "max_lag_samples": max_lag,
        "reference": f"savgol_filter(counts, {_window(period)}, 3, deriv=1, delta=T) * R",
        "reference_noise": float(np.sqrt(np.mean(np.diff(reference) ** 2))),
        "sweeps": sweeps,
        "chosen": chosen,
    }
