"""Direct Python transcriptions of SPEC section 6, independent of the Rust core.

Slow and literal on purpose: plain Python ints and floats, no numpy in the
rule itself. The floating-point expression is the same as the core's,
``((c(k) - c(k-j)) * R) * (1 / (j T))``, so results agree to the bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence


def backward_difference(
    counts: Sequence[int], resolution: float, period: float, min_pulses: int, max_steps: int
) -> tuple[list[float], list[int]]:
    """SPEC section 6: k = 0 gives v = 0, j = 0; else the first j in 1..=h,
    h = min(k, m), with |c(k) - c(k-j)| >= s or j == h."""
    velocity: list[float] = []
    window: list[int] = []
    c = [int(x) for x in counts]
    for k in range(len(c)):
        if k == 0:
            velocity.append(0.0)
            window.append(0)
            continue
        h = min(k, max_steps)
        j = 1
        while True:
            if abs(c[k] - c[k - j]) >= min_pulses or j == h:
                break
            j += 1
        velocity.append((c[k] - c[k - j]) * resolution * (1.0 / (j * period)))
        window.append(j)
    return velocity, window


def fixed_window(
    counts: Sequence[int], resolution: float, period: float, steps: int
) -> tuple[list[float], list[int]]:
    """n-step difference with min(k, n) steps at start-up."""
    c = [int(x) for x in counts]
    velocity, window = [], []
    for k in range(len(c)):
        j = min(k, steps)
        velocity.append(0.0 if j == 0 else (c[k] - c[k - j]) * resolution * (1.0 / (j * period)))
        window.append(j)
    return velocity, window


def ideal_count(position: float, resolution: float, phase: float) -> int:
    """SPEC section 6 with d = 0: c = floor(q / R - phase)."""
    return math.floor(position / resolution - phase)


def differentiator(
    counts: Sequence[int], resolution: float, period: float, cutoff_hz: float
) -> list[float]:
    """SPEC section 6: v(k) = a v(k-1) + (1 - a) (theta(k) - theta(k-1)) / T,
    a = exp(-2 pi fc T), v(0) = 0 (the difference formed as the core does)."""
    a = math.exp(-2 * math.pi * cutoff_hz * period)
    out = [0.0]
    for k in range(1, len(counts)):
        raw = (int(counts[k]) - int(counts[k - 1])) * resolution * (1.0 / period)
        out.append(a * out[-1] + (1 - a) * raw)
    return out[: len(counts)]
