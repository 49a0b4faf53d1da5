"""The comparison measures (``docs/method.rst``, *Comparison measures*) and
the selection of tunings.

Open loop, where the true position is known: the delay is the lag (whole
samples, 0 up to a stated maximum) that minimises the RMS difference
between the estimate and the true mean velocity over the last period; the
residual is that minimum; the noise is the RMS sample-to-sample change of
the estimate; each is reported beside the RMS error at zero lag.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "at_delay",
    "bound_check",
    "lowest_noise_within",
    "measures",
    "pareto_front",
]

Array = npt.NDArray[np.float64]


def _rms(x: npt.ArrayLike) -> float:
    a = np.asarray(x, dtype=np.float64)
    return float(np.sqrt(np.mean(np.square(a)))) if a.size else 0.0


def measures(
    estimate: Array, truth: Array, period: float, skip: int, max_lag: int
) -> dict[str, float]:
    """The measures of docs/method.rst ("Comparison measures") of ``estimate`` against
    ``truth`` (the true mean velocity over the last period), over the samples from
    ``skip`` on (``skip >= max_lag``, so every lag compares the same samples).

    Returns ``delay_samples``, ``delay_s``, ``residual``, ``noise`` and
    ``rms_error`` (at zero lag) [rad/s].
    """
    n = len(estimate)
    start = max(skip, max_lag)
    if n - start < 2:
        raise ValueError(f"measures: need more than {start + 1} samples, got {n}")
    ev = estimate[start:]
    costs = [_rms(ev - truth[start - d : n - d]) for d in range(max_lag + 1)]
    d = int(np.argmin(costs))
    return {
        "delay_samples": float(d),
        "delay_s": d * period,
        "residual": costs[d],
        "noise": _rms(np.diff(ev)),
        "rms_error": costs[0],
    }


def bound_check(
    position: Array, estimate: Array, window: npt.NDArray[np.int64], bound: Array, period: float
) -> dict[str, float]:
    """``|vbar_j - vhat| <= bound`` at every sample with a window, ``vbar_j``
    the true mean velocity over the window (eq. 6): samples, violations and
    the largest error as a fraction of the bound."""
    k = np.nonzero(window > 0)[0]
    j = window[k]
    vbar = (position[k] - position[k - j]) / (j * period)
    ratio = np.abs(vbar - estimate[k]) / bound[k]
    return {
        "samples": float(len(k)),
        "violations": float(np.count_nonzero(ratio > 1.0)),
        "max_error_over_bound": float(np.max(ratio)) if len(k) else 0.0,
    }


def pareto_front(points: Sequence[Mapping[str, Any]]) -> list[int]:
    """Indices of the points no other point beats on both delay and noise
    (lower is better), in order of rising delay."""
    order = sorted(range(len(points)), key=lambda i: (points[i]["delay_s"], points[i]["noise"]))
    front, best = [], np.inf
    for i in order:
        if points[i]["noise"] < best:
            front.append(i)
            best = points[i]["noise"]
    return front


def lowest_noise_within(points: Sequence[Mapping[str, Any]], delay_s: float) -> int:
    """Index of the point with the lowest noise among those with a delay of
    at most ``delay_s``; without any, the one with the shortest delay."""
    within = [i for i, p in enumerate(points) if p["delay_s"] <= delay_s + 1e-12]
    if not within:
        return min(range(len(points)), key=lambda i: (points[i]["delay_s"], points[i]["noise"]))
    return min(within, key=lambda i: points[i]["noise"])


def at_delay(
    points: Sequence[Mapping[str, Any]], front: Sequence[int], delay_s: float
) -> dict[str, float] | None:
    """Noise and residual at exactly ``delay_s`` along a Pareto front,
    interpolated linearly in delay between the front's neighbouring points
    (logarithmically in noise and residual); beyond the front's longest
    delay, its last point. ``None`` if even the front's shortest delay is
    longer."""
    f = [points[i] for i in front]
    if not f or f[0]["delay_s"] > delay_s + 1e-12:
        return None
    for a, b in zip(f, f[1:]):
        if a["delay_s"] <= delay_s <= b["delay_s"]:
            span = b["delay_s"] - a["delay_s"]
            w = 0.0 if span == 0 else (delay_s - a["delay_s"]) / span
            return {
                key: float(np.exp((1 - w) * np.log(a[key]) + w * np.log(b[key])))
                if a[key] > 0 and b[key] > 0
                else float((1 - w) * a[key] + w * b[key])
                for key in ("noise", "residual")
            }
    return {"noise": float(f[-1]["noise"]), "residual": float(f[-1]["residual"])}
