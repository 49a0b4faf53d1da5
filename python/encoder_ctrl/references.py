"""Reference trajectories (the experiments of section 4 of the paper).

Each has ``at(t) -> (q, qd, qdd)`` [rad, rad/s, rad/s^2] and
``sample(times) -> (q, qd, qdd)`` arrays, evaluated in Rust. Each is built
from its configuration section by the core,
``X.from_config(ReferenceConfig(kind=X.KIND, ...))``, and ``x.config()``
gives the section back; the direct constructors build the same section
from their arguments.
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core
from encoder_ctrl._validation import as_positions, as_vector

__all__ = [
    "CosineReference",
    "MinJerkReference",
    "RampReference",
    "SampledReference",
    "SineReference",
]

_Arrays = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]


class _Sample:
    def sample(self, times: Any) -> _Arrays:
        """``(q, qd, qdd)`` arrays at each of ``times`` [s], of the shape of ``times``.

        Times must be finite. Runs in Rust without the GIL; Ctrl-C stops it
        with the samples done (flat) as ``err.partial``.
        """
        t = as_positions(times, f"{type(self).__name__}.sample", "times")
        q, qd, qdd = super().sample(t.reshape(-1))  # type: ignore[misc]
        return q.reshape(t.shape), qd.reshape(t.shape), qdd.reshape(t.shape)


class CosineReference(_Sample, _core.CosineReference):
    """The paper's reference (section 4, Fig. 5).

    ``q = A (1 - cos(w t))``, ``qd = A w sin(w t)``, ``qdd = A w^2 cos(w t)``.

    Parameters
    ----------
    amplitude : float
        ``A`` [rad]. Default 0.003 (the paper).
    angular_frequency : float
        ``w`` [rad/s]. Default ``0.5 pi`` (the paper).
    """


class SineReference(_Sample, _core.SineReference):
    """A general sinusoid.

    ``q = offset + A sin(w t + phase)``, ``qd = A w cos(w t + phase)``,
    ``qdd = -A w^2 sin(w t + phase)``, with ``w = 2 pi frequency_hz``.
    In a configuration: ``ReferenceConfig(kind="sine", amplitude=...,
    frequency_hz=..., phase=..., offset=...)``.

    Parameters
    ----------
    amplitude : float
        ``A`` [rad], finite.
    frequency_hz : float
        Frequency [Hz], finite and >= 0.
    phase : float
        Phase at ``t = 0`` [rad]. Default 0.
    offset : float
        Added to the position [rad]. Default 0.

    Examples
    --------
    >>> from encoder_ctrl import SineReference
    >>> q, qd, qdd = SineReference(0.02, 0.2).at(1.25)
    >>> round(q, 6), round(qd, 6)
    (0.02, 0.0)
    """


class RampReference(_Sample, _core.RampReference):
    """Constant speed ``q = start + velocity t`` (delay-versus-speed studies).

    Parameters
    ----------
    velocity : float
        [rad/s].
    start : float
        Position at ``t = 0`` [rad]. Default 0.
    """


class MinJerkReference(_Sample, _core.MinJerkReference):
    """A point-to-point move: out, dwell, back, dwell, repeated.

    The minimum-jerk curve ``q = A (10 s^3 - 15 s^4 + 6 s^5)`` with
    ``s = t / move_time`` (zero velocity and acceleration at both ends; peak
    speed ``15 A / (8 move_time)`` at the middle), a ``dwell`` at ``A``, the
    same move back to 0, a ``dwell`` at 0; period ``2 (move_time + dwell)``.
    Velocity and acceleration are the curve's exact derivatives. In a
    configuration: ``ReferenceConfig(kind="min_jerk", amplitude=...,
    move_time=..., dwell=...)``.

    Parameters
    ----------
    amplitude : float
        ``A`` [rad], finite (negative moves the other way).
    move_time : float
        Duration of one move [s], > 0. Default 2.
    dwell : float
        Rest after each move [s], >= 0. Default 0.5.

    Examples
    --------
    >>> from encoder_ctrl import MinJerkReference
    >>> q, qd, qdd = MinJerkReference(0.01, move_time=2.0).at(1.0)
    >>> round(q, 6), round(qd, 6), round(qdd, 6)
    (0.005, 0.009375, 0.0)
    """


class SampledReference(_Sample, _core.SampledReference):
    """A reference from user arrays sampled every ``period``.

    Sample ``i`` holds at ``t = i period``; between samples each quantity is
    interpolated linearly. Outside the samples the reference is a
    standstill: before the first sample the first position, after the last
    the last position, each with zero velocity and zero acceleration. A run
    longer than the samples therefore asks the joint to stop at the last
    position and stay there (never to hold a speed while the position is
    frozen, which is inconsistent and makes the loop diverge).

    Parameters
    ----------
    position, velocity, acceleration : array_like
        Equal-length 1-D arrays [rad, rad/s, rad/s^2], finite.
    period : float
        Sample spacing [s], > 0.
    """

    def __new__(
        cls, position: Any, velocity: Any, acceleration: Any, period: float
    ) -> SampledReference:
        arrays = [
            as_vector(a, "SampledReference", name)
            for a, name in (
                (position, "position"),
                (velocity, "velocity"),
                (acceleration, "acceleration"),
            )
        ]
        return cast(SampledReference, super().__new__(cls, arrays[0], arrays[1], arrays[2], period))
