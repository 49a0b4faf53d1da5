"""The known motions of the open-loop comparison, quantised by a joint's
encoder at its period (the paper's by default): the truth of every sample
is known.

The motions are written in the estimators' own unit, counts per sample, so
that the same motion tests every joint the same way; on another joint
(:meth:`Joint.from_config`) their speeds in rad/s follow from its encoder
and period (``v = c R / T`` at ``c`` counts per sample) and are capped by
what its torque limit can drive: the top speed at which half the limit
holds the Coulomb and viscous friction, and the acceleration that half the
limit gives above the Coulomb friction. Durations and frequencies are in
seconds and hertz, the same on every joint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from encoder_ctrl.encoder import Encoder
from encoder_ctrl.preset import PAPER

__all__ = [
    "MOTIONS",
    "PAPER_JOINT",
    "RAMP_SPEEDS",
    "Joint",
    "Motion",
    "max_lag_samples",
    "paper_motion",
    "ramp_speeds",
    "ramps",
    "sine_sweep",
]

Array = npt.NDArray[np.float64]

#: Constant speeds of the ramps [counts per sample]: 0.1 to 30, each 1.41 %
#: above a round number, so that no window holds a whole number of counts
#: by coincidence (at 1 or 10 counts per sample every estimator is exact).
RAMP_SPEEDS = tuple(round(x * (1 + 2**0.5 / 100), 6) for x in (0.1, 0.3, 1.0, 3.0, 10.0, 30.0))

#: The known motions, by the name ``--motion`` takes.
MOTIONS = ("paper", "ramps", "sine")


@dataclass(frozen=True)
class Joint:
    """What the motions are scaled to: the encoder's counts per revolution
    ``N``, the period ``T`` [s], and the torque limit's top speed [rad/s]
    and acceleration [rad/s^2] (``inf``: no limit)."""

    pulses_per_rev: int
    period: float
    top_speed: float = math.inf
    max_accel: float = math.inf
    label: str = "the paper's encoder (1,024,000 ppr) at 1 kHz"

    @property
    def resolution(self) -> float:
        """``R = 2 pi / N`` [rad]."""
        return float(Encoder(self.pulses_per_rev).resolution)

    @property
    def count_speed(self) -> float:
        """One count per sample, ``R / T`` [rad/s]."""
        return self.resolution / self.period

    @classmethod
    def from_config(cls, config: Any) -> Joint:
        """The joint of a :class:`~encoder_ctrl.SimConfig`: its encoder and
        period and, with ``controller.torque_limit`` ``u``, the top speed
        ``(u/2 - F_c) / F_v`` and acceleration ``(u/2 - F_c) / M`` on its
        plant's friction and inertia."""
        n, t = int(config.encoder.pulses_per_rev), float(config.period)
        limit = config.controller.torque_limit
        top = accel = math.inf
        if limit is not None:
            f = config.plant.friction
            spare = 0.5 * float(limit) - float(f.coulomb)
            if spare <= 0:
                raise ValueError(
                    f"compare: controller.torque_limit = {float(limit):g} N m leaves nothing "
                    f"above plant.friction.coulomb = {float(f.coulomb):g} N m at half the "
                    "limit: no motion to compare on (check plant.friction)"
                )
            if float(f.viscous) > 0:
                top = spare / float(f.viscous)
            accel = spare / float(config.plant.inertia)
        label = f"the configuration's encoder ({n:,} counts/rev) at {1 / t:g} Hz"
        return cls(n, t, top, accel, label)


#: The paper's joint: its encoder at 1 kHz, no torque limit.
PAPER_JOINT = Joint(int(PAPER["pulses_per_rev"]), float(PAPER["period"]))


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
    name: str,
    label: str,
    q: Array,
    v0: float,
    skip: int,
    max_lag: int,
    joint: Joint = PAPER_JOINT,
    lag_identifiable: bool = True,
) -> Motion:
    enc = Encoder(joint.pulses_per_rev)
    T = joint.period
    vbar = np.concatenate([[v0], np.diff(q) / T])
    t = np.arange(len(q), dtype=np.float64) * T
    return Motion(
        name, label, t, q, enc.counts(q), vbar, enc.resolution, T, skip, max_lag, lag_identifiable
    )


def _samples(seconds: float, joint: Joint) -> int:
    return int(round(seconds / joint.period))


def max_lag_samples(joint: Joint = PAPER_JOINT, longest_delay: float = 0.1) -> int:
    """The largest lag tried [samples]: 0.5 s, but at most 500 samples or
    three times ``longest_delay`` [s], whichever is longer (the measures'
    cost grows with it)."""
    return min(_samples(0.5, joint), max(500, math.ceil(3 * longest_delay / joint.period)))


def paper_motion(
    quick: bool = False, joint: Joint = PAPER_JOINT, longest_delay: float = 0.1
) -> Motion:
    """The paper's Fig. 5 reference ``A (1 - cos(w t))`` (8 s, two periods;
    4 s with ``quick``): peak 0.77 counts per sample, two reversals a period.
    On another joint the same peak in counts per sample (at most its top
    speed) and the same ``w`` unless the peak acceleration ``A w^2`` is
    beyond the joint's."""
    T = joint.period
    n = int(round((4.0 if quick else PAPER["duration"]) / T)) + 1
    t = np.arange(n) * T
    a, w = PAPER["reference_amplitude"], PAPER["reference_angular_frequency"]
    if joint != PAPER_JOINT:
        per_sample = a * w / PAPER_JOINT.count_speed
        peak = min(per_sample * joint.count_speed, joint.top_speed)
        w = min(w, joint.max_accel / peak)
        a = peak / w
    q = a * (1 - np.cos(w * t))
    lag = max_lag_samples(joint, longest_delay)
    skip = max(_samples(0.5, joint), lag)
    return _sampled("paper", "the paper's motion (Fig. 5)", q, 0.0, skip, lag, joint)


def ramp_speeds(joint: Joint = PAPER_JOINT) -> tuple[float, ...]:
    """The ramps' speeds [counts per sample]: those of :data:`RAMP_SPEEDS`
    within the joint's top speed."""
    return tuple(c for c in RAMP_SPEEDS if c * joint.count_speed <= joint.top_speed)


def ramps(quick: bool = False, joint: Joint = PAPER_JOINT) -> list[Motion]:
    """Constant speeds of :func:`ramp_speeds` counts per sample, 3 s each
    (1.5 s with ``quick``), from an edge phase of 0.37 count."""
    R, T = joint.resolution, joint.period
    n = int(round((1.5 if quick else 3.0) / T))
    out = []
    for speed in ramp_speeds(joint):
        q = (0.37 + speed * np.arange(n)) * R
        name, label = f"ramp_{speed:.3g}", f"ramp at {speed:.3g} counts/sample"
        out.append(_sampled(name, label, q, speed * R / T, n // 3, 0, joint, False))
    return out


def sine_sweep(quick: bool = False, joint: Joint = PAPER_JOINT) -> Motion:
    """A sine sweep (chirp) of 200 counts amplitude, 0.2 Hz to 5 Hz in 10 s
    (5 s with ``quick``): 0.25 to 6.3 counts per sample at its peaks. On
    another joint the amplitude keeps those counts per sample (200 counts
    at 1 kHz), within the joint's top speed and acceleration."""
    R, T = joint.resolution, joint.period
    duration = 5.0 if quick else 10.0
    t = np.arange(int(round(duration / T)) + 1) * T
    f0, f1 = 0.2, 5.0
    amplitude = 200 * R
    lag, skip = 300, 500
    if joint != PAPER_JOINT:
        amplitude *= PAPER_JOINT.period / T
        w1 = 2 * np.pi * f1
        amplitude = min(amplitude, joint.top_speed / w1, joint.max_accel / w1**2)
        lag = min(max_lag_samples(joint), _samples(0.3, joint))
        skip = max(_samples(0.5, joint), lag)
    phase = 2 * np.pi * (f0 * t + (f1 - f0) * t**2 / (2 * duration))
    q = amplitude * np.sin(phase)
    return _sampled("sine", "sine sweep 0.2-5 Hz", q, amplitude * 2 * np.pi * f0, skip, lag, joint)


def known_motions(
    names: tuple[str, ...],
    quick: bool,
    joint: Joint = PAPER_JOINT,
    longest_delay: float = 0.1,
) -> list[Motion]:
    """The motions named (``paper``, ``ramps``, ``sine``), ramps expanded."""
    out: list[Motion] = []
    for name in names:
        if name == "paper":
            out.append(paper_motion(quick, joint, longest_delay))
        elif name == "ramps":
            out.extend(ramps(quick, joint))
        elif name == "sine":
            out.append(sine_sweep(quick, joint))
        else:
            raise ValueError(f"compare: motion must be one of {', '.join(MOTIONS)}, got {name!r}")
    return out
