"""Results of closed-loop runs: the step columns as named numpy arrays.

The columns are the core's one list (``_core.step_columns()``: name, dtype
and doc of each, in record order); :class:`SimResult` takes them by name,
so a reordering or a missing column is an error, never a silent swap.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["COLUMNS", "SimResult"]

#: ``(name, dtype, doc)`` of every step column, from the core.
COLUMNS: tuple[tuple[str, str, str], ...] = tuple(tuple(c) for c in _core.step_columns())  # type: ignore[misc]
_NAMES = tuple(name for name, _, _ in COLUMNS)
_NAME_SET = frozenset(_NAMES)
#: Each column's name and numpy dtype, in order.
_DTYPES = tuple((name, np.dtype(dtype)) for name, dtype, _ in COLUMNS)


class SimResult:
    """Columns of a closed-loop run, one entry per control step.

    ``position``/``velocity`` are the true plant state at ``t_k``. Two
    tracking errors, named so they cannot be confused:

    * ``true_error = position - ref_position`` [rad] (and
      ``true_error_counts``, in counts of ``R``): what the joint really did;
      the ``*_error_*`` metrics without ``measured`` are of this one;
    * ``measured_error = theta - ref_position`` [rad] (and
      ``measured_error_counts``), ``theta = c R``: what the controller sees,
      quantized to the encoder. The column ``error`` is this one (kept for
      old code; prefer ``measured_error``).

    Also ``resolution`` (``R`` [rad]), ``period`` (``T`` [s]) and ``start``
    (the time of the run's first step [s], recorded or not; ``None`` for a
    result of no steps built from columns). Immutable: the arrays are
    read-only (``ValueError: assignment destination is read-only``) and no
    attribute can be set, so the metrics always describe the run. Results
    pickle and deep-copy (``multiprocessing`` can hand them back).
    ``plot()`` draws the run (matplotlib).
    """

    # The columns' static types; the names and order are the core's list
    # (tests/test_layer.py checks this block against it).
    if TYPE_CHECKING:
        t: npt.NDArray[np.float64]
        position: npt.NDArray[np.float64]
        velocity: npt.NDArray[np.float64]
        count: npt.NDArray[np.int64]
        velocity_estimate: npt.NDArray[np.float64]
        window: npt.NDArray[np.int64]
        torque: npt.NDArray[np.float64]
        ref_position: npt.NDArray[np.float64]
        ref_velocity: npt.NDArray[np.float64]
        error: npt.NDArray[np.float64]
        stuck: npt.NDArray[np.bool_]
        link_position: npt.NDArray[np.float64]
        link_velocity: npt.NDArray[np.float64]

    resolution: float
    period: float
    start: float | None
    summary: _core.RunSummary | None

    def __init__(
        self,
        columns: Mapping[str, Any],
        resolution: float,
        period: float,
        summary: _core.RunSummary | None = None,
        *,
        start: float | None = None,
        _owned: bool = False,
    ) -> None:
        if not isinstance(columns, Mapping):
            raise TypeError(
                f"SimResult: columns must be a mapping of name to array, got "
                f"{type(columns).__name__}"
            )
        if len(columns) != len(_NAMES) or not _NAME_SET.issuperset(columns):
            missing = [n for n in _NAMES if n not in columns]
            extra = [n for n in columns if n not in _NAME_SET]
            raise ValueError(
                f"SimResult: columns must be exactly {', '.join(_NAMES)}; "
                f"missing {missing}, unknown {extra}"
            )
        resolution = _positive("resolution", resolution)
        period = _positive("period", period)
        arrays = {}
        for name, dtype in _DTYPES:
            given = columns[name]
            # The run's own arrays are taken as they are; anything else is
            # copied, so making it read-only never reaches the caller's array.
            if not _owned:
                arr = np.array(given, dtype=dtype)
            elif type(given) is np.ndarray and given.dtype is dtype:
                arr = given  # a run's own column, as the core made it
            else:
                arr = np.asarray(given, dtype=dtype)
            if arr.ndim != 1:
                raise ValueError(f"SimResult: the column {name} must be 1-D, got shape {arr.shape}")
            if arr.flags.writeable:
                arr.setflags(write=False)
            arrays[name] = arr
        if not _owned:
            _check_columns(arrays, resolution)
        for name, arr in arrays.items():
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "resolution", resolution)
        object.__setattr__(self, "period", period)
        if summary is not None and summary.steps < len(self.t):
            raise ValueError(
                f"SimResult: the summary covers {summary.steps} steps, fewer than the "
                f"{len(self.t)} records"
            )
        object.__setattr__(self, "summary", summary)
        if start is None and len(self.t):
            start = float(self.t[0])
        object.__setattr__(self, "start", None if start is None else float(start))

    def __reduce__(self) -> tuple[Any, ...]:
        return (
            _restore,
            (
                {name: getattr(self, name) for name in _NAMES},
                self.resolution,
                self.period,
                self.summary,
                self.start,
            ),
        )

    @property
    def steps(self) -> int:
        """Steps the run took (the records may hold fewer: ``record=``)."""
        return self.summary.steps if self.summary is not None else len(self.t)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"SimResult is immutable; cannot set {name!r}")

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        return (
            f"SimResult({len(self)} steps, period={self.period!r}, resolution={self.resolution!r})"
        )

    @property
    def true_error(self) -> npt.NDArray[np.float64]:
        """``position - ref_position`` [rad]: the joint's real tracking error."""
        return np.asarray(self.position - self.ref_position)

    @property
    def true_error_counts(self) -> npt.NDArray[np.float64]:
        """:attr:`true_error` in counts (units of ``R``)."""
        return np.asarray(self.true_error / self.resolution)

    @property
    def measured_error(self) -> npt.NDArray[np.float64]:
        """``theta - ref_position`` [rad], ``theta = c R``: the error the controller sees."""
        return self.error

    @property
    def measured_error_counts(self) -> npt.NDArray[np.float64]:
        """:attr:`measured_error` in counts (units of ``R``)."""
        return np.asarray(self.error / self.resolution)

    def plot(self, *, axes: Any = None, counts: bool = True) -> Any:
        """Plot the run: position and reference, tracking error, velocity, torque.

        Parameters
        ----------
        axes : sequence of 4 matplotlib Axes, optional
            Where to draw; default a new figure with four rows sharing ``t``.
        counts : bool
            Error in counts (default) or in rad.

        Returns
        -------
        numpy.ndarray of matplotlib.axes.Axes
            The four axes (the figure is ``axes[0].figure``).
        """
        import matplotlib.pyplot as plt

        if axes is None:
            fig, axes = plt.subplots(4, 1, sharex=True, figsize=(7.0, 8.0), layout="constrained")
        axes = np.asarray(axes).ravel()
        if axes.size != 4:
            raise ValueError(f"SimResult.plot: axes must be 4 Axes, got {axes.size}")
        t = self.t
        ax = axes[0]
        ax.plot(t, self.ref_position, "k--", lw=1, label="reference")
        ax.plot(t, self.position, lw=1, label="position (true)")
        ax.set_ylabel("position [rad]")
        ax.legend(loc="best", fontsize="small")
        ax = axes[1]
        scale, unit = (1.0 / self.resolution, "counts") if counts else (1.0, "rad")
        ax.plot(t, self.measured_error * scale, lw=0.8, label="measured (controller)")
        ax.plot(t, self.true_error * scale, lw=1, label="true")
        ax.set_ylabel(f"tracking error [{unit}]")
        ax.legend(loc="best", fontsize="small")
        ax = axes[2]
        ax.plot(t, self.velocity_estimate, lw=0.8, label="estimate")
        ax.plot(t, self.velocity, lw=1, label="true")
        ax.plot(t, self.ref_velocity, "k--", lw=1, label="reference")
        ax.set_ylabel("velocity [rad/s]")
        ax.legend(loc="best", fontsize="small")
        ax = axes[3]
        ax.plot(t, self.torque, lw=0.8)
        ax.set_ylabel("torque [N m]")
        ax.set_xlabel("time [s]")
        for a in axes:
            a.grid(True, alpha=0.3)
        return axes

    def columns(self) -> dict[str, np.ndarray]:
        """The columns by name, in record order."""
        return {name: getattr(self, name) for name in _NAMES}

    @property
    def end(self) -> float | None:
        """The time after the run's last step [s]: where the next run starts."""
        return None if self.start is None else self.start + self.steps * self.period

    @classmethod
    def concatenate(cls, parts: Sequence[SimResult]) -> SimResult:
        """Join consecutive runs of one simulation.

        Each part must start where the one before it ended (``start`` equal
        to the previous ``end``, within a millionth of a period), with the
        same period and resolution; anything else is refused naming the
        part.
        """
        if isinstance(parts, (SimResult, str, bytes)) or not isinstance(parts, Sequence):
            raise TypeError(
                "SimResult.concatenate: parts must be a sequence of SimResult, got "
                f"{type(parts).__name__}"
            )
        if not parts:
            raise ValueError("SimResult.concatenate: parts must not be empty")
        for i, p in enumerate(parts):
            if not isinstance(p, SimResult):
                raise TypeError(
                    f"SimResult.concatenate: parts[{i}] must be a SimResult, got {type(p).__name__}"
                )
        first = parts[0]
        previous = first
        for i, p in enumerate(parts[1:], start=1):
            if (p.period, p.resolution) != (first.period, first.resolution):
                raise ValueError(
                    "SimResult.concatenate: parts must share period and resolution, got "
                    f"(T={first.period!r}, R={first.resolution!r}) and "
                    f"(T={p.period!r}, R={p.resolution!r}) at parts[{i}]"
                )
            end = previous.end
            if p.steps and end is not None and p.start is not None:
                if abs(p.start - end) > 1e-6 * p.period + 1e-12 * abs(end):
                    raise ValueError(
                        f"SimResult.concatenate: parts[{i}] must start where parts[{i - 1}] "
                        f"ended, t = {end!r} s, got a start at t = {p.start!r} s (parts must "
                        "be consecutive runs of one simulation)"
                    )
            if p.steps:
                previous = p
        cols = {name: np.concatenate([getattr(p, name) for p in parts]) for name in _NAMES}
        summary = parts[0]._summary()
        for p in parts[1:]:
            summary = summary.then(p._summary())
        return cls(
            cols, first.resolution, first.period, summary=summary, start=first.start, _owned=True
        )

    @classmethod
    def from_columns(
        cls, columns: Mapping[str, Any], resolution: float, period: float
    ) -> SimResult:
        """Build from the columns by name (every name of :data:`COLUMNS`, no other).

        The columns are copied (the result's are read-only). Refused
        (``ValueError`` naming the column or parameter): columns of unequal
        lengths, a NaN or infinite value, a ``resolution`` or ``period``
        that is not a finite number > 0.
        """
        return cls(columns, resolution, period)

    def _summary(self) -> _core.RunSummary:
        """The core's summary of the run: the run's own, or that of the columns."""
        if self.summary is not None:
            return self.summary
        return _core.RunSummary._from_columns(self.columns(), self.resolution)

    def metrics(self) -> dict[str, float]:
        """Summary figures of the run, over every step it took.

        They are the core's summary of every step, the same whatever was
        recorded (``record="all"``, ``"none"`` or ``N``); a result built from
        columns alone (``from_columns()``) is summarised from them. Sums of
        squares are compensated (Neumaier), within an ulp or so of the exact
        sum however long the run.

        * ``rms_error_rad``, ``max_error_rad``, ``rms_error_counts``,
          ``max_error_counts``: the true tracking error ``q - q_ref``;
        * ``rms_measured_error_counts``, ``max_measured_error_counts``: the
          error the controller sees, ``theta - q_ref``;
        * ``rms_velocity_error``: the estimate against the true velocity at
          ``t_k`` [rad/s];
        * ``rms_torque_step``: RMS of ``tau(k) - tau(k-1)`` over the ``N - 1``
          consecutive pairs of steps [N m] (chatter; 0 for a single step);
        * ``fraction_stuck``: share of steps with the joint stuck;
        * ``stick_slip_transitions``: number of stuck -> sliding changes;
        * ``rms_link_deflection``: RMS of link minus motor position [rad]
          (0 for a rigid joint).
        """
        metrics = self._summary().metrics()
        if metrics is None:
            raise ValueError("SimResult.metrics: the run has no steps")
        return metrics

    def to_pandas(self) -> pd.DataFrame:
        """The columns as a ``pandas.DataFrame`` indexed by ``t`` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.columns()).set_index("t")


def _restore(
    columns: Mapping[str, Any],
    resolution: float,
    period: float,
    summary: _core.RunSummary | None,
    start: float | None,
) -> SimResult:
    """A result as pickled (``SimResult.__reduce__``)."""
    return SimResult(columns, resolution, period, summary, start=start, _owned=True)


def _positive(name: str, value: Any) -> float:
    """``value`` as a finite float > 0, else an error naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise TypeError(f"SimResult: {name} must be a real number, got {value!r}")
    try:
        v = float(value)
    except OverflowError:
        v = float("inf")
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"SimResult: {name} must be a finite number > 0, got {v!r}")
    return v


def _check_columns(arrays: Mapping[str, npt.NDArray[Any]], resolution: float) -> None:
    """Columns of one length (the core's check), every value finite; else an
    error naming the column."""
    _core.RunSummary._from_columns(dict(arrays), resolution)
    for name, a in arrays.items():
        if a.dtype.kind == "f":
            bad = np.flatnonzero(~np.isfinite(a))
            if bad.size:
                raise ValueError(
                    f"SimResult: the column {name} must be finite, got {float(a[bad[0]])!r} at "
                    f"row {int(bad[0])}"
                )
