"""Settings guidance as code: estimator settings for a speed and a delay
budget, and the controller gains scaled to another joint.

The relations are the estimator's own (see the user guide, "Choosing the
estimator settings"): at a speed ``v`` one control period ``T`` brings
``v T / R`` counts, so a window of ``j`` steps holds ``s`` pulses once
``j >= s R / (v T)``; its estimate lags the present by about ``j T / 2``,
it is within ``2 R / (j T)`` of the window's average velocity, and its
relative error is at most ``2 / s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from encoder_ctrl.preset import PAPER

__all__ = ["EstimatorSuggestion", "scaled_gains", "suggest_estimator"]


def _positive(context: str, name: str, value: Any, unit: str) -> float:
    if isinstance(value, (bool, complex)) or not hasattr(value, "__float__"):
        raise TypeError(f"{context}: {name} must be a real number [{unit}], got {value!r}")
    x = float(value)
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"{context}: {name} must be a finite number > 0 [{unit}], got {x!r}")
    return x


@dataclass(frozen=True)
class EstimatorSuggestion:
    """Backward-difference settings for a speed range and a delay budget.

    Attributes
    ----------
    min_pulses : int
        ``s``: pulses the window must hold.
    max_steps : int
        ``m``: the longest window [steps], the delay budget's.
    rel_accuracy : float
        ``2 / s``: the bound of the relative error while the window is
        below its cap (a fraction).
    window : int
        Window [steps] at ``min_speed`` (at most ``max_steps``).
    delay : float
        Lag of the estimate at ``min_speed``, ``window T / 2`` [s] (at most
        ``max_delay``); shorter at higher speeds.
    bound : float
        The absolute bound ``2 R / (window T)`` at ``min_speed`` [rad/s].
    rel_error : float
        ``bound / min_speed``: the relative error bound at ``min_speed``.
    min_speed : float
        The speed the suggestion is for [rad/s].
    resolution, period : float
        ``R`` [rad] and ``T`` [s].
    """

    min_pulses: int
    max_steps: int
    rel_accuracy: float
    window: int
    delay: float
    bound: float
    rel_error: float
    min_speed: float
    resolution: float
    period: float

    def config(self) -> Any:
        """These settings as an :class:`~encoder_ctrl.EstimatorConfig`."""
        from encoder_ctrl.config import EstimatorConfig

        return EstimatorConfig(
            kind="backward", min_pulses=self.min_pulses, max_steps=self.max_steps
        )

    def estimator(self) -> Any:
        """A :class:`~encoder_ctrl.BackwardDifference` with these settings."""
        from encoder_ctrl.estimators import BackwardDifference

        return BackwardDifference(
            self.resolution, self.period, min_pulses=self.min_pulses, max_steps=self.max_steps
        )

    def window_at(self, speed: float) -> int:
        """Window [steps] at ``speed`` [rad/s] (the cap ``m`` when slower)."""
        v = _positive("EstimatorSuggestion.window_at", "speed", speed, "rad/s")
        return min(self.max_steps, _window(self.min_pulses, self.resolution, v, self.period))


def _window(pulses: int, resolution: float, speed: float, period: float) -> int:
    """Steps until ``pulses`` counts have passed at ``speed``: ``ceil(s R / (v T))``.

    A difference of two counts ``floor(a) - floor(b)`` is at least
    ``floor(a - b)``, so ``j`` steps hold ``s`` pulses once ``v j T / R >= s``.
    """
    x = pulses * resolution / (speed * period)
    j = math.ceil(x - 1e-9 * x)  # a decimal input exactly on an integer stays on it
    return max(1, j)


def suggest_estimator(
    resolution: float, period: float, min_speed: float, max_delay: float
) -> EstimatorSuggestion:
    """Backward-difference settings ``s`` and ``m`` for a speed and delay budget.

    The longest window the budget allows is ``m = floor(2 max_delay / T)``
    (the estimate lags by about half its window). ``s`` is the largest
    pulse count that a window of ``m`` steps still collects at
    ``min_speed``, ``s = floor(m T min_speed / R)``: the most accurate
    setting whose window at ``min_speed`` stays within the budget and below
    the cap, where the relative bound ``2 / s`` holds. Faster motion only
    shortens the window and the delay.

    Parameters
    ----------
    resolution : float
        ``R = 2 pi / N`` [rad], the angle of one count (``Encoder(N).resolution``).
    period : float
        Sample period ``T`` [s].
    min_speed : float
        The slowest speed at which the relative bound must hold [rad/s], > 0.
    max_delay : float
        The largest acceptable lag of the estimate [s], >= ``T / 2``.

    Returns
    -------
    EstimatorSuggestion
        ``min_pulses``, ``max_steps`` and what they give at ``min_speed``.

    Raises
    ------
    ValueError
        A value out of range (named), or a budget in which fewer than 2
        pulses arrive at ``min_speed`` (the relative bound would be 100 % or
        worse): raise ``max_delay`` or ``min_speed``, or use a finer encoder.

    Notes
    -----
    In a closed loop:     The decomposition controller drives the sliding variable
    ``de + lambda e`` to zero, so it corrects a tracking error with the time
    constant ``1 / lambda`` (``controller.error_pole``; Table 2: 200 1/s,
    5 ms). An estimate lagging by ``d`` is off by about ``a d`` while the
    joint accelerates at ``a``, and that velocity error leaves a tracking
    error of about ``a d / lambda``. So choose the delay budget from the
    tracking error ``e`` you accept at the largest acceleration
    ``a_max`` of the motion: ``max_delay ~ lambda e / a_max``. A budget
    well above ``1 / lambda`` is no fault in itself (the paper preset lags
    about 65 ms at its motion's peak, 13 times ``1 / lambda``, and the lag
    costs it about 0.4 count), but it is where the lag, rather than the
    quantisation, starts to set the error. Check the choice in
    the closed loop of your joint: ``encoder-ctrl compare --config
    joint.toml --max-delay D`` runs every estimator at budget ``D`` in it.

    Examples
    --------
    >>> import math
    >>> from encoder_ctrl import Encoder, suggest_estimator
    >>> s = suggest_estimator(Encoder(16384).resolution, 5e-4, min_speed=0.02, max_delay=0.1)
    >>> s.min_pulses, s.max_steps, round(s.rel_accuracy, 3)
    (10, 400, 0.2)
    """
    ctx = "suggest_estimator"
    r = _positive(ctx, "resolution", resolution, "rad")
    if r > 2 * math.pi:
        raise ValueError(
            f"{ctx}: resolution must be the angle of one count in (0, 2 pi] rad, got {r!r} "
            "(did you pass pulses per revolution? use Encoder(N).resolution)"
        )
    t = _positive(ctx, "period", period, "s")
    v = _positive(ctx, "min_speed", min_speed, "rad/s")
    d = _positive(ctx, "max_delay", max_delay, "s")
    m = math.floor(2.0 * d / t * (1 + 1e-12))
    if m < 1:
        raise ValueError(
            f"{ctx}: max_delay must be at least half a period (T / 2 = {t / 2!r} s), got {d!r}"
        )
    s = math.floor(m * t * v / r * (1 + 1e-12))
    if s < 2:
        raise ValueError(
            f"{ctx}: at min_speed = {v!r} rad/s only {m * t * v / r:.3g} pulses arrive within "
            f"the delay budget (a window of {m} steps); the relative bound 2/s needs s >= 2 "
            "to say anything: raise max_delay or min_speed, or use a finer encoder"
        )
    j = min(m, _window(s, r, v, t))
    bound = 2.0 * r / (j * t)
    return EstimatorSuggestion(
        min_pulses=s,
        max_steps=m,
        rel_accuracy=2.0 / s,
        window=j,
        delay=j * t / 2.0,
        bound=bound,
        rel_error=bound / v,
        min_speed=v,
        resolution=r,
        period=t,
    )


def scaled_gains(inertia: float, period: float) -> dict[str, Any]:
    """The paper's Table 2 gains scaled to another inertia and period.

    The rule keeps the loop's shape: the same error pole, and every other
    gain in the same ratio to the inertia's own feedback terms.

    * ``lambda' = min(lambda, 0.2 / T')``: keep Table 2's error pole
      (200 1/s); it sets the tracking bandwidth, which the estimator's lag,
      not the period, limits, so a faster period is no reason to raise it.
      Only a period above 1 ms lowers it, to keep ``lambda T <= 0.2``;
    * ``kappa' = kappa (M' / M) (lambda' / lambda)^2``: the adaptive term
      keeps its ratio to the stiffness ``M lambda^2``;
    * ``eps' = eps (M lambda) / (M' lambda')``, and the same for
      ``eps_p1..4``: the robust terms' slope ``rho / eps`` keeps its ratio to
      the damping ``M lambda`` (for the same bounds ``rho``; scale ``eps``
      with ``rho`` if you change it).

    With the paper's ``M = 0.76 kg m^2`` and ``T = 1 ms`` it gives Table 2.

    Parameters
    ----------
    inertia : float
        ``M'`` [kg m^2], > 0.
    period : float
        ``T'`` [s], > 0.

    Returns
    -------
    dict
        ``error_pole``, ``adaptation_gain``, ``boundary_layer`` and
        ``param_boundary_layers``: keyword arguments of
        ``ControllerConfig(kind="decomposition", ...)``.

    Examples
    --------
    >>> from encoder_ctrl import scaled_gains
    >>> g = scaled_gains(0.05, 5e-4)
    >>> g["error_pole"], round(g["adaptation_gain"], 2), round(g["boundary_layer"], 2)
    (200.0, 10.53, 1.52)
    """
    m = _positive("scaled_gains", "inertia", inertia, "kg m^2")
    t = _positive("scaled_gains", "period", period, "s")
    lam0, kappa0 = float(PAPER["error_pole"]), float(PAPER["adaptation_gain"])
    m0, t0 = float(PAPER["inertia"]), float(PAPER["period"])
    lam = min(lam0, 0.2 / t) if t > t0 else lam0
    damping = (m0 * lam0) / (m * lam)
    return {
        "error_pole": lam,
        "adaptation_gain": kappa0 * (m / m0) * (lam / lam0) ** 2,
        "boundary_layer": float(PAPER["boundary_layer"]) * damping,
        "param_boundary_layers": tuple(float(e) * damping for e in PAPER["param_boundary_layers"]),
    }
