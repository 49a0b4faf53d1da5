"""Settings guidance as code: estimator settings for a speed and a delay
budget (the backward difference and the Kalman filter), and the controller
gains scaled to another joint.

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

__all__ = [
    "EstimatorSuggestion",
    "KalmanSuggestion",
    "scaled_gains",
    "suggest_estimator",
    "suggest_kalman",
]


def _positive(context: str, name: str, value: Any, unit: str) -> float:
    if isinstance(value, (bool, complex)) or not hasattr(value, "__float__"):
        raise TypeError(f"{context}: {name} must be a real number [{unit}], got {value!r}")
    x = float(value)
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"{context}: {name} must be a finite number > 0 [{unit}], got {x!r}")
    return x


def _resolution(ctx: str, resolution: Any) -> float:
    """The angle of one count [rad], in (0, 2 pi]; a count per revolution
    passed by mistake is named as such."""
    r = _positive(ctx, "resolution", resolution, "rad")
    if r > 2 * math.pi:
        raise ValueError(
            f"{ctx}: resolution must be the angle of one count in (0, 2 pi] rad, got {r!r} "
            "(did you pass pulses per revolution? use Encoder(N).resolution)"
        )
    return r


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
    In a closed loop: the decomposition controller drives the sliding variable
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
    r = _resolution(ctx, resolution)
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


@dataclass(frozen=True)
class KalmanSuggestion:
    """Kalman-filter settings for a joint and a delay budget.

    Attributes
    ----------
    accel_noise : float
        ``q`` [rad^2/s^3], the acceleration noise density.
    delay : float
        The filter's lag [s] in steady state, ``T (alpha / beta - 1)``:
        while the joint accelerates at ``a`` the estimate trails the mean
        velocity over the last period by ``a delay`` (the delay measure of
        the comparison, docs/method.rst).
    alpha, beta : float
        The steady-state gains (``KalmanFilter.steady_state_gains()``).
    meas_var : float or None
        ``r`` [rad^2] the suggestion is for; None is the filter's default
        ``R^2 / 12``.
    resolution, period : float
        ``R`` [rad] and ``T`` [s].
    """

    accel_noise: float
    delay: float
    alpha: float
    beta: float
    meas_var: float | None
    resolution: float
    period: float

    def config(self) -> Any:
        """These settings as an :class:`~encoder_ctrl.EstimatorConfig`."""
        from encoder_ctrl.config import EstimatorConfig

        return EstimatorConfig(kind="kalman", accel_noise=self.accel_noise, meas_var=self.meas_var)

    def estimator(self) -> Any:
        """A :class:`~encoder_ctrl.KalmanFilter` with these settings."""
        from encoder_ctrl.estimators import KalmanFilter

        return KalmanFilter(self.resolution, self.period, self.accel_noise, meas_var=self.meas_var)


def _kalman_gains(r: float, t: float, q: float, meas_var: float | None) -> tuple[float, float]:
    from encoder_ctrl.estimators import KalmanFilter

    alpha, beta = KalmanFilter(r, t, q, meas_var=meas_var).steady_state_gains()
    return float(alpha), float(beta)


#: The range of ``q`` that ``suggest_kalman`` searches, as powers of ten
#: around the scaled default.
_KALMAN_DECADES = 40


def suggest_kalman(
    resolution: float,
    period: float,
    max_delay: float | None = None,
    *,
    meas_var: float | None = None,
) -> KalmanSuggestion:
    """The Kalman filter's ``accel_noise`` for a joint and a delay budget.

    The filter's lag is set by ``accel_noise`` relative to the measurement
    variance (``R^2 / 12`` by default) and the period, so one number cannot
    suit every joint: the default ``accel_noise = 1e-7`` lags 18 ms on the
    paper's joint (1,024,000 counts at 1 kHz) but 105 ms on a 16384-count
    encoder at 4 kHz, too late for a velocity loop there (the identification
    experiments' loops oscillate at every speed with it).

    * ``max_delay`` given: the ``accel_noise`` whose steady-state lag
      ``T (alpha / beta - 1)`` is ``max_delay`` (a bisection over the
      filter's own steady-state gains). A longer budget is quieter; the
      lag and the noise of each choice can be compared with
      ``encoder-ctrl compare --config joint.toml --max-delay D``.
    * ``max_delay`` None: the default scaled to the joint,
      ``1e-7 (R / R_paper)^2 (T / T_paper)``, which keeps the default's
      bandwidth (about 18 ms of lag on any joint, and exactly the default
      on the paper's).

    Parameters
    ----------
    resolution : float
        ``R`` [rad], the angle of one count (``Encoder(N).resolution``).
    period : float
        Sample period ``T`` [s].
    max_delay : float, optional
        The lag to aim at [s], > 0.
    meas_var : float, optional
        Measurement variance ``r`` [rad^2] of the filter; default ``R^2/12``.

    Returns
    -------
    KalmanSuggestion
        ``accel_noise``, the lag it gives, the steady-state gains;
        ``config()`` and ``estimator()`` build it.

    Raises
    ------
    ValueError
        A value out of range (named), or a budget no ``accel_noise`` within
        40 decades of the scaled default reaches.

    Examples
    --------
    >>> from encoder_ctrl import Encoder, suggest_kalman
    >>> k = suggest_kalman(Encoder(16384).resolution, 2.5e-4, max_delay=0.01)
    >>> round(k.delay, 6), f"{k.accel_noise:.3g}"
    (0.01, '0.00111')
    """
    ctx = "suggest_kalman"
    r = _resolution(ctx, resolution)
    t = _positive(ctx, "period", period, "s")
    var = None if meas_var is None else _positive(ctx, "meas_var", meas_var, "rad^2")
    r0 = 2 * math.pi / float(PAPER["pulses_per_rev"])
    scaled = float(PAPER["kalman_accel_noise"]) * (r / r0) ** 2 * (t / float(PAPER["period"]))
    if var is not None:
        scaled *= var / (r * r / 12.0)

    def lag(q: float) -> tuple[float, float, float]:
        alpha, beta = _kalman_gains(r, t, q, var)
        return t * (alpha / beta - 1.0), alpha, beta

    if max_delay is None:
        d, alpha, beta = lag(scaled)
        return KalmanSuggestion(scaled, d, alpha, beta, var, r, t)
    target = _positive(ctx, "max_delay", max_delay, "s")
    # The lag falls as q grows: bracket the target in decades, then bisect
    # in log q.
    lo = hi = math.log10(scaled)
    for _ in range(_KALMAN_DECADES):
        if lag(10.0**lo)[0] >= target:
            break
        lo -= 1.0
    for _ in range(_KALMAN_DECADES):
        if lag(10.0**hi)[0] <= target:
            break
        hi += 1.0
    if not lag(10.0**lo)[0] >= target >= lag(10.0**hi)[0]:
        raise ValueError(
            f"{ctx}: no accel_noise within {_KALMAN_DECADES} decades of {scaled:.3g} gives a "
            f"lag of max_delay = {target!r} s at T = {t!r} s, R = {r!r} rad"
        )
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if lag(10.0**mid)[0] > target:
            lo = mid
        else:
            hi = mid
    q = 10.0**hi
    d, alpha, beta = lag(q)
    return KalmanSuggestion(q, d, alpha, beta, var, r, t)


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
