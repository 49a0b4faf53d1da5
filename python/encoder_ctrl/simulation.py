"""The whole 1 kHz loop: encoder -> estimator -> controller -> plant.

Timing (docs/method.rst, "Discrete-time semantics", "Control step"): control step ``k`` at
``t_k = k T`` reads ``c(k)`` from the plant's position, sets ``theta = c(k) R``, estimates
``v``, evaluates the control law with ``q = theta``, ``qd = v`` against the
reference at ``t_k``, and holds ``tau`` over ``[t_k, t_k + T)`` while the
plant integrates. The core builds the whole loop from one configuration
(:class:`SimConfig`, handed across once); everything per step runs in Rust,
and ``run()`` releases the GIL and hands the columns to numpy without copies.

The configuration lives in :mod:`encoder_ctrl.config` and the results in
:mod:`encoder_ctrl.results`; both are also importable from here.
"""

from __future__ import annotations

import copy
import math
import os
import sys
import warnings
from typing import Any, cast

import numpy as np

from encoder_ctrl import _core
from encoder_ctrl.config import (
    ControllerConfig,
    EncoderConfig,
    EstimatorConfig,
    FlexibleConfig,
    FrictionConfig,
    PlantConfig,
    ReferenceConfig,
    SimConfig,
    _caller_stacklevel,
)
from encoder_ctrl.preset import PAPER
from encoder_ctrl.results import SimResult

__all__ = [
    "Cancelled",
    "ControllerConfig",
    "DivergenceError",
    "EncoderConfig",
    "EstimatorConfig",
    "FlexibleConfig",
    "FrictionConfig",
    "PlantConfig",
    "ReferenceConfig",
    "SimConfig",
    "SimResult",
    "Simulation",
    "StepRecord",
    "WindowAtCapWarning",
    "simulate",
]

StepRecord = _core.StepRecord

#: Share of a run's steps (recorded or not) above which the estimator's window at its
#: cap ``m`` draws a ``WindowAtCapWarning``.
WINDOW_AT_CAP_WARN = 0.5


#: The closed loop went numerically unstable: raised by the core, with the
#: likely cause in its message and ``cause``, and the steps completed as
#: ``partial`` (a :class:`SimResult`).
DivergenceError = _core.DivergenceError

#: A run stopped by ``Simulation.cancel()`` (from any thread), with the
#: steps completed as ``partial`` (a :class:`SimResult`).
Cancelled = _core.Cancelled


class WindowAtCapWarning(UserWarning):
    """The backward difference's window sat at its cap ``m`` for most of a run:
    there the relative bound ``2/s`` does not hold, only ``2R/(mT)``.

    The window is at its cap whenever the joint moves slower than
    ``s R / (m T)``. Where the reference holds still (less than one count
    per window, the dwells of a point-to-point move) the cap is normal: the
    share of steps that draws the warning is counted over the other steps
    (of a recorded run)."""


class BelowBreakawayWarning(UserWarning):
    """The controller's torque limit is below the plant's breakaway torque
    (``coulomb + static`` of its friction): the joint cannot leave standstill."""


def _warn_below_breakaway(config: SimConfig) -> None:
    """Warn when ``controller.torque_limit`` is below the plant's breakaway."""
    limit = config.controller.torque_limit
    friction = config.plant.friction
    if limit is None:
        return
    breakaway = _core.FrictionParams(
        friction.viscous, friction.coulomb, friction.static, friction.stribeck
    ).breakaway
    if float(limit) < breakaway:
        # The hint names the friction only where it is the default (Table 1's,
        # likely not the user's joint); a friction of one's own is the joint's.
        fix = (
            "Set plant.friction to your joint's (the default is Table 1's) or raise the limit"
            if friction == FrictionConfig()
            else "Raise the limit (or check plant.friction)"
        )
        warnings.warn(
            f"controller.torque_limit = {float(limit):g} N m is below the plant's breakaway "
            f"torque {breakaway:g} N m (plant.friction: coulomb {friction.coulomb:g} + static "
            f"{friction.static:g}): the joint cannot leave standstill. {fix}",
            BelowBreakawayWarning,
            stacklevel=_caller_stacklevel(),
        )


class Simulation(_core.Simulation):
    """The closed loop of a :class:`SimConfig`, stepped from Python.

    ``step()`` runs one control step and returns a :class:`StepRecord`;
    ``run(steps=...)`` or ``run(seconds=...)`` runs many in Rust (GIL
    released) and returns a :class:`SimResult`, continuing from the present
    state. ``step()`` in a loop and ``run()`` give identical arrays.

    Threads: a simulation may be shared; its calls are serialised (a call
    waits, GIL released, for the one in progress in another thread), and
    ``cancel()`` stops a ``run()`` from any thread. ``copy.deepcopy`` gives
    an independent simulation in the same state; pickling is refused (the
    state lives in the compiled core): pickle its ``config`` instead.
    """

    _config: SimConfig

    def __new__(cls, config: SimConfig | None = None) -> Simulation:
        config = SimConfig.paper() if config is None else config
        if not isinstance(config, SimConfig):
            raise TypeError(f"Simulation: config must be a SimConfig, got {type(config).__name__}")
        self = cast(Simulation, super().__new__(cls, config._core_config()))
        self._config = config
        _warn_below_breakaway(config)
        return self

    def __init__(self, config: SimConfig | None = None) -> None:
        pass

    @property
    def config(self) -> SimConfig:
        return self._config

    def cancel(self) -> None:
        """Stop the ``run()`` in progress, from any thread, within about a millisecond.

        The run raises :class:`Cancelled` with the completed steps as
        ``err.partial`` (a :class:`SimResult`); the simulation stands after
        them. With no run in progress, the next ``run()`` stops before its
        first step. Never waits.
        """
        super().cancel()

    def __copy__(self) -> Simulation:
        return self._copied(None)

    def __deepcopy__(self, memo: dict[int, Any]) -> Simulation:
        return self._copied(memo)

    def _copied(self, memo: dict[int, Any] | None) -> Simulation:
        """A simulation of the same configuration in this one's state."""
        new = type(self)(self._config)
        new._copy_state(self)
        extra = {k: v for k, v in self.__dict__.items() if k != "_config"}
        new.__dict__.update(copy.deepcopy(extra, memo) if memo is not None else extra)
        return new

    def run(
        self,
        *,
        steps: int | None = None,
        seconds: float | None = None,
        record: str | int = "all",
    ) -> SimResult:
        """Run ``steps`` control steps, or ``round(seconds / T)`` of them.

        Give exactly one of ``steps`` (int >= 0) and ``seconds`` (>= 0).

        ``record`` says which steps keep their record: ``"all"`` (default),
        ``"none"`` (constant memory: a 10^9-step soak run), or ``N``, every
        N-th step (steps 0, N, 2N, ... of this run). Every metric of
        :meth:`SimResult.metrics` is accumulated over all steps whatever is
        recorded.

        A backward-difference window at its cap ``m`` in more than half the
        steps (recorded or not) draws a ``WindowAtCapWarning``.

        Ctrl-C stops the run within about a millisecond with
        ``KeyboardInterrupt``, and ``cancel()`` (from another thread) with
        :class:`Cancelled`; either, a numerical failure
        (:class:`DivergenceError`, a ``RuntimeError`` naming the likely cause)
        or too little memory for the records (``MemoryError``, raised before
        any step runs) carries the completed steps as ``err.partial`` (a
        :class:`SimResult`), and ``step_index`` counts exactly those.
        """
        if (steps is None) == (seconds is None):
            raise ValueError(
                "Simulation.run: give exactly one of steps and seconds, got "
                + ("both" if steps is not None else "neither")
            )
        if steps is not None:
            if not isinstance(steps, (int, np.integer)) or isinstance(steps, (bool, np.bool_)):
                raise TypeError(f"Simulation.run: steps must be an int, got {steps!r}")
            if not -(2**63) <= int(steps) < 2**63:  # within 64 bits the core checks it
                raise ValueError(
                    f"Simulation.run: steps must be an integer in [0, {self.MAX_STEPS}], "
                    f"got {_short(int(steps))}"
                )
            n = self._steps(int(steps))
        else:
            if not isinstance(seconds, (int, float, np.integer, np.floating)) or isinstance(
                seconds, (bool, np.bool_)
            ):
                raise TypeError(f"Simulation.run: seconds must be a real number, got {seconds!r}")
            if isinstance(seconds, (int, np.integer)) and abs(int(seconds)) > 2**1000:
                raise ValueError(
                    f"Simulation.run: seconds must be a finite number >= 0, got {_short(seconds)}"
                )
            n = self._steps_for(float(seconds))
        every = _every(record)
        try:
            out = self._run(n, every)
        except BaseException as err:
            partial = getattr(err, "partial", None)
            if isinstance(partial, dict):
                err.partial = self._result(partial)  # type: ignore[attr-defined]
            raise
        result = self._result(out)
        _warn_window_at_cap(result, self._config)
        _warn_never_moved(result, self._config)
        return result

    def _result(self, out: dict[str, Any]) -> SimResult:
        return SimResult(
            out["columns"],
            self.resolution,
            self.period,
            summary=out["summary"],
            start=out["start"],
            _owned=True,
        )


class JointNeverMovedWarning(UserWarning):
    """A run of 1 s or more (``NEVER_MOVED_SECONDS``) in which the joint was
    stuck in every step while the reference went 100 counts or more
    (``NEVER_MOVED_COUNTS``) away from it: the torque never broke it away.
    Given for runs the user starts (``run``, ``simulate``), not for the
    package's own experiments, whose ramps stick on purpose."""


#: :class:`JointNeverMovedWarning` is given for a run of at least this long
#: [s] in which the joint was stuck in every step while the reference went at
#: least :data:`NEVER_MOVED_COUNTS` from it: far beyond a stick phase of a
#: working loop (the paper run's largest error is 52 counts), and longer than
#: the first chunk of a run stepped in pieces usually is.
NEVER_MOVED_SECONDS = 1.0
#: See :data:`NEVER_MOVED_SECONDS` [counts].
NEVER_MOVED_COUNTS = 100.0


def _called_from_the_package() -> bool:
    """Whether the first caller outside this module is the package's own
    code (the identification's ramps, a study's runs), whose runs stick on
    purpose, rather than the user's."""
    here = os.path.abspath(__file__)
    frame = sys._getframe(1)
    while frame is not None and os.path.abspath(frame.f_code.co_filename) == here:
        frame = frame.f_back  # type: ignore[assignment]
    return frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(
        os.path.dirname(here) + os.sep
    )


def _warn_never_moved(result: SimResult, config: SimConfig) -> None:
    """Warn when the joint was stuck in every step of ``result`` (at least
    :data:`NEVER_MOVED_SECONDS` long) while the reference went
    :data:`NEVER_MOVED_COUNTS` or more from it (a user's run only: the
    package's own experiments stick on purpose)."""
    summary = result.summary
    if summary is None or summary.steps == 0 or _called_from_the_package():
        return
    m = summary.metrics()
    long_enough = summary.steps * result.period >= NEVER_MOVED_SECONDS - 1e-9
    if (
        m is None
        or not long_enough
        or m["fraction_stuck"] < 1.0
        or m["max_error_counts"] < NEVER_MOVED_COUNTS
    ):
        return
    friction = config.plant.friction
    breakaway = float(friction.coulomb) + float(friction.static)
    own = "" if friction != FrictionConfig() else ", Table 1's: plant.friction is not set"
    warnings.warn(
        f"the joint was stuck in every one of the {summary.steps} steps while the reference "
        f"went up to {m['max_error_counts']:.0f} counts from it: the torque never broke it away "
        f"(breakaway Fc + Fs = {breakaway:g} N m{own}). Check plant.friction, the torque "
        "limit and the gains (scaled_gains(inertia, period) scales Table 2's to a joint unlike "
        "the paper's)",
        JointNeverMovedWarning,
        stacklevel=_caller_stacklevel(),
    )


def _warn_window_at_cap(result: SimResult, config: SimConfig) -> None:
    """Warn when the backward difference sat at its cap for most of the
    steps in which the reference moves: steps where it holds still (less
    than one count per window of ``m`` steps, the dwells of a point-to-point
    move) keep the window at its cap by design and are not counted."""
    summary = result.summary
    if summary is None or summary.window_cap is None or summary.steps == 0:
        return
    cap = summary.window_cap
    at_cap = summary.window_at_cap / summary.steps
    if at_cap <= WINDOW_AT_CAP_WARN:
        return
    held = 0.0
    if len(result.ref_velocity) in (summary.steps, summary.steps + 1):
        still = result.resolution / (cap * result.period)  # one count per window
        held = float(np.mean(np.abs(result.ref_velocity[-summary.steps :]) < still))
        if at_cap <= held + WINDOW_AT_CAP_WARN * (1 - held):
            return
    cap_speed = _cap_speed(config, result, cap)
    speed = f" = {cap_speed:.3g} rad/s" if cap_speed is not None else ""
    warnings.warn(
        f"the estimator's window sat at its cap m = {cap} in {100 * at_cap:.0f} % of the "
        f"steps (the reference held still in {100 * held:.0f} %): the window is at its cap "
        f"below s R / (m T){speed}, and there the relative bound 2/s does not hold, only "
        "2R/(mT). Lower min_pulses (or raise rel_accuracy) or raise max_steps: "
        "suggest_estimator(resolution, period, min_speed, max_delay) with the slowest speed "
        "that must be measured. Holds and dwells of the reference keep the window at its cap "
        "by design (those steps are not counted here)",
        WindowAtCapWarning,
        stacklevel=_caller_stacklevel(),
    )


def _cap_speed(config: SimConfig, result: SimResult, cap: int) -> float | None:
    """``s R / (m T)``: the speed below which the window is at its cap
    (``None`` for an estimator other than the backward difference)."""
    estimator = config.estimator
    if estimator.kind != "backward":
        return None
    s = estimator.min_pulses
    if s is None and estimator.rel_accuracy is not None:
        s = math.ceil(2.0 / estimator.rel_accuracy * (1 - 1e-12))
    if s is None:
        s = PAPER["min_pulses"]
    return float(s) * result.resolution / (cap * result.period)


def _every(record: object) -> int:
    """``record`` as the core takes it: 1 (all), 0 (none) or N in ``[1, 2**63)``."""
    expected = 'Simulation.run: record must be "all", "none" or an integer in [1, 2**63)'
    if isinstance(record, str):
        if record == "all":
            return 1
        if record == "none":
            return 0
        raise ValueError(f"{expected}, got {record[:40]!r}")
    if isinstance(record, (bool, np.bool_)) or not isinstance(record, (int, np.integer)):
        raise TypeError(f"{expected}, got {type(record).__name__} {record!r:.60}")
    if not 1 <= int(record) < 2**63:
        raise ValueError(f"{expected}, got {_short(int(record))}")
    return int(record)


def _short(value: Any) -> str:
    """An int as a message shows it: in full up to 30 digits, else its size."""
    text = str(value)
    digits = len(text.lstrip("-"))
    if digits <= 30:
        return text
    return f"{text[: 7 if text.startswith('-') else 6]}... (an integer of {digits} digits)"


def simulate(config: SimConfig | None = None) -> SimResult:
    """Run ``config`` (default: the paper preset) for ``config.duration`` seconds."""
    sim = Simulation(config)
    return sim.run(seconds=sim.config.duration)
