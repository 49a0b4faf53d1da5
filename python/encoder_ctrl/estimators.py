"""Velocity estimators on encoder counts (section 2 of the paper; docs/method.rst).

All estimators share one interface:

* ``update(count) -> float`` — streaming, one sample of a real-time loop;
* ``window`` — the ``j`` used by the last estimate (0 on the first sample);
* ``bound`` — its certified absolute error bound ``2R/(jT)`` (eq. 6), ``inf``
  when ``j = 0``;
* ``process(counts) -> Estimates`` — bulk, equal to ``update`` on each element
  in turn, continuing from the present state; runs in Rust without the GIL;
* ``reset()``.

The paper's adaptive backward difference and its simple peers (Euler, the
fixed window, the drive's differentiator), and the estimators practitioners
use instead: first-order adaptive windowing
(:class:`Foaw`), the Kalman filter (:class:`KalmanFilter`) and the
ODrive/moteus tracking loop (:class:`TrackingLoop`). Their docs live in the
Rust binding (numpydoc), shown here as ``__doc__``.

Each is built from its configuration section by the core:
``X.from_config(EstimatorConfig(kind=X.KIND, ...), resolution=R, period=T)``
(or :func:`estimator_from_config`, which picks the class from the kind), and
``x.config()`` gives the section back, every choice of the build written
out; the direct constructors build the same section from their arguments.

An estimator can be shared between threads: its calls are serialised (a
call waits, GIL released, for the one in progress in another thread), so a
``reset()`` never lands inside another thread's ``process()``.
``copy.deepcopy`` copies one with its state; pickling is refused (the state
lives in the compiled core): pickle ``config()`` and rebuild with
``from_config``. See docs/guide/threads.rst.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Union

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core
from encoder_ctrl._validation import as_counts

if TYPE_CHECKING:
    import pandas as pd

    from encoder_ctrl.config import EstimatorConfig

__all__ = [
    "BackwardDifference",
    "Differentiator",
    "Estimates",
    "Euler",
    "FixedWindow",
    "Foaw",
    "KalmanFilter",
    "TrackingLoop",
    "estimator_from_config",
]


@dataclass(frozen=True)
class Estimates:
    """Estimates of a bulk run, one entry per input count.

    Attributes
    ----------
    velocity : numpy.ndarray of float64
        Estimated velocity ``vhat`` [rad/s] (eq. 5).
    window : numpy.ndarray of int64
        Window ``j`` [samples] of each estimate; 0 on the first sample.
    bound : numpy.ndarray of float64
        Certified absolute error bound ``2R/(jT)`` [rad/s] (eq. 6); ``inf``
        where ``j = 0``.
    """

    velocity: npt.NDArray[np.float64]
    window: npt.NDArray[np.int64]
    bound: npt.NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.velocity)

    def to_pandas(self) -> pd.DataFrame:
        """The three arrays as a ``pandas.DataFrame`` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame({"velocity": self.velocity, "window": self.window, "bound": self.bound})

    def plot(
        self,
        *,
        period: float | None = None,
        true_velocity: Any = None,
        axes: Any = None,
        window_mean: bool = False,
    ) -> Any:
        """Plot the estimate with its bound band, and the window.

        Parameters
        ----------
        period : float, optional
            ``T`` [s]: the x axis in seconds; default the sample index.
        true_velocity : array_like, optional
            The true velocity [rad/s] at each sample to draw for comparison
            (a simulation's), one per estimate.
        window_mean : bool
            Draw, instead of the instantaneous truth, its mean over each
            estimate's window, ``vbar_j(k) = (q(k) - q(k-j)) / (jT)`` (the
            true velocity integrated by the trapezoid rule between samples):
            the quantity the bound ``2R/(jT)`` holds for (eq. 6). The
            instantaneous velocity may leave the band where nothing is
            wrong (it lags the window's middle).
        axes : sequence of 2 matplotlib Axes, optional
            Where to draw; default a new figure.

        Returns
        -------
        numpy.ndarray of matplotlib.axes.Axes
            The two axes: velocity [rad/s] and window [samples].
        """
        import matplotlib.pyplot as plt

        if axes is None:
            _, axes = plt.subplots(2, 1, sharex=True, figsize=(7.0, 5.0), layout="constrained")
        axes = np.asarray(axes).ravel()
        if axes.size != 2:
            raise ValueError(f"Estimates.plot: axes must be 2 Axes, got {axes.size}")
        n = len(self)
        x = np.arange(n) * period if period is not None else np.arange(n)
        finite = np.isfinite(self.bound)
        lo = np.where(finite, self.velocity - self.bound, np.nan)
        hi = np.where(finite, self.velocity + self.bound, np.nan)
        if true_velocity is not None:
            tv = np.asarray(true_velocity, dtype=float)
            if tv.shape != (n,):
                raise ValueError(
                    f"Estimates.plot: true_velocity must hold one value per estimate ({n}), "
                    f"got shape {tv.shape}"
                )
            if window_mean:
                tv = window_mean_velocity(tv, self.window)
            label = "true, mean over the window" if window_mean else "true"
            axes[0].plot(x, tv, color="0.6", lw=0.6, label=label)
        elif window_mean:
            raise ValueError("Estimates.plot: window_mean needs true_velocity")
        axes[0].fill_between(x, lo, hi, alpha=0.3, lw=0, label="bound 2R/(jT)")
        axes[0].plot(x, self.velocity, lw=1.0, label="estimate")
        if np.any(finite):  # frame the estimate, not the wide bounds of the first samples
            pad = float(np.median(self.bound[finite]))
            lo_v, hi_v = float(np.min(self.velocity)), float(np.max(self.velocity))
            if true_velocity is not None:
                lo_v, hi_v = min(lo_v, float(np.nanmin(tv))), max(hi_v, float(np.nanmax(tv)))
            if np.isfinite(pad) and hi_v + pad > lo_v - pad:
                axes[0].set_ylim(lo_v - pad, hi_v + pad)
        axes[0].set_ylabel("velocity [rad/s]")
        axes[0].legend(loc="best", fontsize="small")
        axes[1].plot(x, self.window, lw=0.8)
        axes[1].set_ylabel("window j [samples]")
        axes[1].set_xlabel("time [s]" if period is not None else "sample")
        for a in axes:
            a.grid(True, alpha=0.3)
        return axes


def window_mean_velocity(velocity: npt.ArrayLike, window: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The mean of ``velocity`` (sampled at every period) over each window
    ``j`` ending at its sample: ``(q(k) - q(k-j)) / (jT)`` with ``q`` the
    trapezoid-rule integral of the samples (exact for a velocity linear
    between samples); NaN where ``j = 0``."""
    v = np.asarray(velocity, dtype=np.float64)
    j = np.asarray(window, dtype=np.int64)
    q = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]))])  # in units of T
    k = np.arange(len(v))
    start = np.clip(k - j, 0, None)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = (q - q[start]) / j
    return np.where(j > 0, out, np.nan)


class _Bulk:
    """``process`` returning :class:`Estimates`, shared by every estimator."""

    def process(self, counts: Any) -> Estimates:
        """Estimates of a 1-D integer array of counts.

        Equal to calling ``update`` on each element in turn, continuing from
        the present state. Runs in Rust with the GIL released; the arrays are
        handed to numpy without copies. Ctrl-C stops it within a chunk
        (``KeyboardInterrupt`` with the estimates of the samples done as
        ``err.partial``, an :class:`Estimates`; the state has advanced by
        exactly those samples); outputs that do not fit give ``MemoryError``.
        """
        arr = as_counts(counts, f"{type(self).__name__}.process")
        try:
            velocity, window, bound = super().process(arr)  # type: ignore[misc]
        except BaseException as err:
            partial = getattr(err, "partial", None)
            if isinstance(partial, tuple):
                err.partial = Estimates(*partial)  # type: ignore[attr-defined]
            raise
        return Estimates(velocity, window, bound)


class BackwardDifference(_Bulk, _core.BackwardDifference):  # type: ignore[misc]
    """The paper's adaptive backward difference (section 2, Fig. 1).

    At sample ``k`` with ``h = min(k, max_steps)`` samples behind it, the
    window ``j`` is the first in ``1..h`` with ``|c(k) - c(k-j)| >= s`` or
    ``j == h``, and ``vhat = (c(k) - c(k-j)) R / (jT)`` (eq. 5); the first
    sample gives ``vhat = 0, j = 0``. When the search ends on the threshold
    the relative error is at most ``2/s`` (eq. 12); at the cap ``m`` only the
    absolute bound ``2R/(mT)`` holds.

    Parameters
    ----------
    resolution : float
        Encoder resolution ``R`` [rad], > 0 (e.g. ``Encoder.resolution``).
    period : float
        Sampling period ``T`` [s], > 0.
    rel_accuracy : float, optional
        Wanted relative accuracy ``r``, a fraction in ``(0, 1]`` (0.02 for 2 %); then
        ``min_pulses = ceil(2/r)`` (0.02 gives 100).
    min_pulses : int, optional
        Pulse threshold ``s >= 1``. Give exactly one of ``rel_accuracy`` and
        ``min_pulses``.
    max_steps : int
        Largest window ``m`` [samples], in ``[1, 2**20]``.

    Notes
    -----
    The search costs ``O(log j)`` per sample (monotone deques of the window's
    running extremes), so a standstill with ``m = 10_000`` costs no more than
    fast motion. Memory is ``O(max_steps)``.
    """


class Euler(_Bulk, _core.Euler):  # type: ignore[misc]
    """One-step (Euler) difference ``(c(k) - c(k-1)) R / T``.

    Outputs only multiples of the velocity resolution ``v_R = R/T`` (eq. 7).

    Parameters
    ----------
    resolution : float
        Encoder resolution ``R`` [rad], > 0.
    period : float
        Sampling period ``T`` [s], > 0.
    """


class FixedWindow(_Bulk, _core.FixedWindow):  # type: ignore[misc]
    """Fixed ``n``-step backward difference ``(c(k) - c(k-n)) R / (nT)``.

    Uses ``min(k, n)`` steps at start-up.

    Parameters
    ----------
    resolution : float
        Encoder resolution ``R`` [rad], > 0.
    period : float
        Sampling period ``T`` [s], > 0.
    steps : int
        Window ``n`` [samples], in ``[1, 2**20]``.
    """


class Differentiator(_Bulk, _core.Differentiator):  # type: ignore[misc]
    """The motor drive's electronic differentiator.

    ``v(k) = a v(k-1) + (1 - a) (theta(k) - theta(k-1)) / T`` with
    ``a = exp(-2 pi fc T)`` and ``v(0) = 0``: the derivative of the quantised
    position through a first-order low-pass. It stands for the drive's
    velocity output the paper compares against (Fig. 3).

    Not a backward difference: it has no certified bound, so ``bound`` is
    ``inf``; ``window`` is 1 (0 on the first sample).

    Parameters
    ----------
    resolution : float
        Encoder resolution ``R`` [rad], > 0.
    period : float
        Sampling period ``T`` [s], > 0.
    cutoff_hz : float
        Cut-off ``fc`` [Hz], > 0. Default: the preset's 100 Hz.
    noise : float, default 0.0
        Standard deviation ``sigma`` [rad/s], >= 0, of additive Gaussian noise
        on the output (the drive's analogue output): ``v(k) + sigma n(k)``,
        ``n(k)`` standard normal. The filter state stays noise-free (the noise
        is on the output only); 0 draws nothing.
    seed : int, default 0
        Selects the reproducible noise stream (in a simulation: the
        configuration's ``seed``, a stream independent of the encoder's edge
        errors). ``reset()`` restarts it. ``from_config`` builds with seed 0.
    """


class Foaw(_Bulk, _core.Foaw):  # type: ignore[misc]
    __doc__ = _core.Foaw.__doc__


class KalmanFilter(_Bulk, _core.KalmanFilter):  # type: ignore[misc]
    __doc__ = _core.KalmanFilter.__doc__


class TrackingLoop(_Bulk, _core.TrackingLoop):  # type: ignore[misc]
    __doc__ = _core.TrackingLoop.__doc__


#: Any estimator of this module.
Estimator = Union[
    BackwardDifference, Euler, FixedWindow, Differentiator, Foaw, KalmanFilter, TrackingLoop
]

_BY_KIND: dict[str, Any] = {
    cls.KIND: cls
    for cls in (
        BackwardDifference,
        Euler,
        FixedWindow,
        Differentiator,
        Foaw,
        KalmanFilter,
        TrackingLoop,
    )
}


def estimator_from_config(
    section: EstimatorConfig | Mapping[str, Any], *, resolution: float, period: float
) -> Estimator:
    """The estimator a section builds, of the class of its ``kind``.

    Parameters
    ----------
    section : EstimatorConfig or dict
        The estimator's configuration section.
    resolution : float
        Encoder resolution ``R`` [rad], > 0.
    period : float
        Sampling period ``T`` [s], > 0.

    Returns
    -------
    BackwardDifference, Euler, FixedWindow, Differentiator, Foaw, KalmanFilter or TrackingLoop
        ``X.from_config(section, resolution=resolution, period=period)`` for
        the class ``X`` of ``section.kind``; the core refuses an unknown kind
        or a bad value naming its field (``estimator.max_steps``).
    """
    kind = section.get("kind") if isinstance(section, Mapping) else section.kind
    # An unknown kind is the core's to name (``estimator.kind``).
    cls = _BY_KIND.get(kind, BackwardDifference) if isinstance(kind, str) else BackwardDifference
    return cls.from_config(section, resolution=resolution, period=period)
