"""Frequency responses: the analytic discrete transfer functions of the
linear estimators and the measured response of any estimator.

Every response is ``H(e^{j w T})``, velocity estimate [rad/s] over position
[rad]; the ideal derivative is ``j w``. The tracking loop and the
steady-state Kalman filter are the alpha-beta filter
``x(k) = F x(k-1) + (alpha, beta/T) (theta(k) - [1 0] F x(k-1))``, whose
velocity transfer function is
``(beta/T) z (z - 1) / (z^2 + (alpha + beta - 2) z + (1 - alpha))``
(the loop: ``alpha = 2 w_bw T``, ``beta = (w_bw T)^2``; the filter: its
steady-state gains).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from encoder_ctrl.comparison.catalog import CATALOG, Tuning
from encoder_ctrl.estimators import KalmanFilter

__all__ = [
    "FINE_PULSES_PER_REV",
    "alpha_beta_response",
    "analytic_response",
    "frequencies",
    "measured_response",
]

Complex = npt.NDArray[np.complex128]

#: The fine encoder of the measured responses (R = 5.7e-12 rad), so that
#: quantisation does not matter for the linear estimators.
FINE_PULSES_PER_REV = 2**40


def frequencies(period: float, count: int) -> npt.NDArray[np.float64]:
    """``count`` log-spaced frequencies from 0.2 Hz to ``0.4 / T`` [Hz]."""
    return np.geomspace(0.2, 0.4 / period, count)


def _z(f: npt.ArrayLike, period: float) -> Complex:
    z: Complex = np.exp(2j * np.pi * np.asarray(f, dtype=np.float64) * period)
    return z


def alpha_beta_response(alpha: float, beta: float, period: float, f: npt.ArrayLike) -> Complex:
    """Velocity response of the alpha-beta filter at ``f`` [Hz]."""
    z = _z(f, period)
    h: Complex = (beta / period) * z * (z - 1) / (z * z + (alpha + beta - 2) * z + (1 - alpha))
    return h


def analytic_response(
    name: str, tuning: Tuning, resolution: float, period: float, f: npt.ArrayLike
) -> Complex | None:
    """The discrete transfer function of a linear estimator at ``tuning``;
    ``None`` for the adaptive windows (backward, FOAW), which are not linear."""
    z = _z(f, period)
    T = period
    if name == "tracking_loop":
        wt = 2 * np.pi * tuning["bandwidth_hz"] * T
        return alpha_beta_response(2 * wt, wt * wt, T, f)
    if name == "kalman":
        alpha, beta = KalmanFilter(
            resolution, T, tuning["accel_noise"], tuning.get("meas_var")
        ).steady_state_gains()
        return alpha_beta_response(alpha, beta, T, f)
    h: Complex
    if name == "differentiator":
        a = float(np.exp(-2 * np.pi * tuning["cutoff_hz"] * T))
        h = (1 - a) * (1 - 1 / z) / (T * (1 - a / z))
    elif name == "euler":
        h = (1 - 1 / z) / T
    elif name == "fixed":
        n = int(tuning["steps"])
        h = (1 - z ** (-n)) / (n * T)
    else:
        return None
    return h


def measured_response(
    name: str,
    tuning: Tuning,
    resolution: float,
    period: float,
    f: float,
    amplitude: float,
    settle_s: float = 2.0,
) -> complex:
    """The response at ``f`` [Hz] measured on a sampled sinusoid
    ``amplitude sin(2 pi f t)`` quantised with ``resolution``: after
    ``settle_s`` (and at least two periods), the estimate is fitted by
    least squares with ``a sin + b cos`` over at least two whole periods and
    ``H = (a + j b) / amplitude``."""
    T = period
    cycles = max(2, int(np.ceil(1.0 * f)))  # at least 1 s of fit as well
    fit_n = int(round(cycles / (f * T)))
    settle = int(round(max(settle_s, 2 / f) / T))
    k = np.arange(settle + fit_n)
    x = 2 * np.pi * f * k * T
    counts = np.floor(amplitude * np.sin(x) / resolution).astype(np.int64)
    est: Any = CATALOG[name].make(resolution, T, tuning)
    v = est.process(counts).velocity[settle:]
    basis = np.column_stack([np.sin(x[settle:]), np.cos(x[settle:])])
    (a, b), *_ = np.linalg.lstsq(basis, v, rcond=None)
    return complex(a, b) / amplitude
