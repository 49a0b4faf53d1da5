"""The known motions of the open-loop comparison, quantised by the paper's
encoder at the paper's period: the truth of every sample is known."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from encoder_ctrl.encoder import Encoder
from encoder_ctrl.preset import PAPER

__all__ = ["MOTIONS", "RAMP_SPEEDS", "Motion", "paper_motion", "ramps", "sine_sweep"]

Array = npt.NDArray[np.float64]

#: Constant speeds of the ramps [counts per sample]: 0.1 to 30, each 1.41 %
#: above a round number, so that no window holds a whole number of counts
#: by coincidence (at 1 or 10 counts per sample every estimator is exact).
RAMP_SPEEDS = tuple(round(x * (1 + 2**0.5 / 100), 6) for x in (0.1, 0.3, 1.0, 3.0, 10.0, 30.0))

#: The known motions, by the name ``--motion`` takes.
MOTIONS = ("paper", "ramps", "sine")


@dataclass(frozen=True)
class Motion:
    """A motion sampled at ``t = k T``: true positions, counts, and the true
    mean velocity over the last period ``vbar(k) = (q(k) - q(k-1)) / T``
    (``vbar(0)`` is the true velocity at 0). ``skip``: samples left out of
    the measures (start-up); ``max_lag``: the largest delay tried [samples];
    ``lag_identifiable``: False on a constant speed, where every lag fits."""

    name: str
    label: str
    t: Array
    position: Array
    counts: npt.NDArray[np.int64]
    vbar: Array
    resolution: float
    period: float
    skip: int
    max_lag: int
    lag_identifiable: bool = True


def _sampled(
    name: str, label: str, q: Array, v0: float, skip: int, max_lag: int, **kw: bool
) -> Motion:
    enc = Encoder(PAPER["pulses_per_rev"])
    T = PAPER["period"]
    vbar = np.concatenate([[v0], np.diff(q) / T])
    t = np.arange(len(q)) * T
    return Motion(name, label, t, q, enc.counts(q), vbar, enc.resolution, T, skip, max_lag, **kw)


def paper_motion(quick: bool = False) -> Motion:
    """The paper's Fig. 5 reference ``A (1 - cos(w t))`` (8 s, two periods;
    4 s with ``quick``): peak 0.77 counts per sample, two reversals a period."""
    T = PAPER["period"]
    n = int(round((4.0 if quick else PAPER["duration"]) / T)) + 1
    t = np.arange(n) * T
    a, w = PAPER["reference_amplitude"], PAPER["reference_angular_frequency"]
    q = a * (1 - np.cos(w * t))
    return _sampled("paper", "the paper's motion (Fig. 5)", q, 0.0, 500, 500)


def ramps(quick: bool = False) -> list[Motion]:
    """Constant speeds of :data:`RAMP_SPEEDS` counts per sample, 3 s each
    (1.5 s with ``quick``), from an edge phase of 0.37 count."""
    enc_R = 2 * np.pi / PAPER["pulses_per_rev"]
    T = PAPER["period"]
    n = int(round((1.5 if quick else 3.0) / T))
    out = []
    for speed in RAMP_SPEEDS:
        v = speed * enc_R / T
        q = (0.37 + speed * np.arange(n)) * enc_R
        out.append(
            _sampled(f"ramp_{speed:.3g}", f"ramp at {speed:.3g} counts/sample", q, v, n // 3, 0,
                     lag_identifiable=False)
        )  # fmt: skip
    return out


def sine_sweep(quick: bool = False) -> Motion:
    """A sine sweep (chirp) of 200 counts amplitude, 0.2 Hz to 5 Hz in 10 s
    (5 s with ``quick``): 0.25 to 6.3 counts per sample at its peaks."""
    R, T = 2 * np.pi / PAPER["pulses_per_rev"], PAPER["period"]
    duration = 5.0 if quick else 10.0
    t = np.arange(int(round(duration / T)) + 1) * T
    f0, f1 = 0.2, 5.0
    phase = 2 * np.pi * (f0 * t + (f1 - f0) * t**2 / (2 * duration))
    q = 200 * R * np.sin(phase)
    return _sampled("sine", "sine sweep 0.2-5 Hz", q, 200 * R * 2 * np.pi * f0, 500, 300)


def known_motions(names: tuple[str, ...], quick: bool) -> list[Motion]:
    """The motions named (``paper``, ``ramps``, ``sine``), ramps expanded."""
    out: list[Motion] = []
    for name in names:
        if name == "paper":
            out.append(paper_motion(quick))
        elif name == "ramps":
            out.extend(ramps(quick))
        elif name == "sine":
            out.append(sine_sweep(quick))
        else:
            raise ValueError(f"compare: motion must be one of {', '.join(MOTIONS)}, got {name!r}")
    return out
