"""Frequency-response regression of the tracking loop and the steady-state
Kalman filter, as moteus does for its loop (fw/test/encoder_bw_regression_test.py).

Sampled sinusoidal positions ``A sin(2 pi f k T)`` from 0.2 Hz to ``0.4/T``
drive each estimator; after the transient the velocity estimate is fitted
by least squares with ``a sin + b cos`` over whole periods, and the
measured response ``(a + j b) / A`` is compared with the analytic discrete
transfer function ``H(e^{j w T})``, written out here from docs/method.rst, "Peer estimators":
both estimators are the alpha-beta filter, whose velocity transfer function
is ``(beta/T) z (z - 1) / (z^2 + (alpha + beta - 2) z + (1 - alpha))``;
the loop has ``alpha = 2 w T``, ``beta = (w T)^2``; the Kalman filter its
steady-state gain, found here by iterating the covariance recursion to its
fixed point (independently of the core's doubling algorithm, which is
checked against it to 1e-9).

Tolerance: 1 % of ``|H|`` (gain within 1 %, phase within 0.01 rad), as the
issue asks. The encoder is fine (R = 2 pi / 2^40, ``A = 0.01`` rad, 1.7e9
counts of amplitude), so quantisation leaves a relative error near 1e-10;
the transient left after the settling time (at least 14 time constants
of the slowest pole) is below 1e-6. The largest error found is printed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from encoder_ctrl import KalmanFilter, TrackingLoop

T = 1e-3
R = 2 * math.pi / 2**40
A = 1e-2
FREQUENCIES = np.geomspace(0.2, 0.4 / T, 13)
TOLERANCE = 0.01


def alpha_beta(alpha: float, beta: float, f: float) -> complex:
    z = complex(math.cos(2 * math.pi * f * T), math.sin(2 * math.pi * f * T))
    return (beta / T) * z * (z - 1) / (z * z + (alpha + beta - 2) * z + (1 - alpha))


def slowest_pole(alpha: float, beta: float) -> float:
    """Modulus of the slowest root of ``z^2 + (alpha + beta - 2) z + (1 - alpha)``."""
    return float(max(abs(np.roots([1.0, alpha + beta - 2, 1 - alpha]))))


def measure(make, f: float, settle: int) -> complex:
    fit = int(round(max(2, math.ceil(f)) / (f * T)))  # whole periods, >= 2 and >= ~1 s
    k = np.arange(settle + fit)
    x = 2 * math.pi * f * k * T
    counts = np.floor(A * np.sin(x) / R).astype(np.int64)
    v = make().process(counts).velocity[settle:]
    basis = np.column_stack([np.sin(x[settle:]), np.cos(x[settle:])])
    (a, b), *_ = np.linalg.lstsq(basis, v, rcond=None)
    return complex(a, b) / A


def settle_samples(alpha: float, beta: float) -> int:
    rho = slowest_pole(alpha, beta)
    return max(2000, int(math.ceil(14 / -math.log(rho))))


def check(make, alpha: float, beta: float) -> float:
    settle = settle_samples(alpha, beta)
    worst = 0.0
    for f in FREQUENCIES:
        want = alpha_beta(alpha, beta, f)
        got = measure(make, f, settle)
        error = abs(got / want - 1)
        worst = max(worst, error)
        assert error < TOLERANCE, f"f = {f:.3g} Hz: {got} vs {want} ({error:.2e})"
    return worst


@pytest.mark.parametrize("bandwidth_hz", [0.5, 5.0, 30.0, 120.0])
def test_tracking_loop_matches_its_transfer_function(bandwidth_hz: float) -> None:
    wt = 2 * math.pi * bandwidth_hz * T
    worst = check(lambda: TrackingLoop(R, T, bandwidth_hz), 2 * wt, wt * wt)
    print(f"tracking loop {bandwidth_hz} Hz: largest relative error {worst:.1e}")


def riccati_gains(q: float, r: float) -> tuple[float, float]:
    """(alpha, beta) of the steady-state Kalman gain: the covariance
    recursion of docs/method.rst ("Peer estimators") iterated to its fixed point (plain
    floats; scipy's solve_discrete_are loses ~1e-8 on these scales)."""
    p11, p12, p22 = r, 0.0, (R / T) ** 2
    k1 = k2 = 0.0
    for _ in range(1_000_000):
        m11 = p11 + 2 * T * p12 + T * T * p22 + q * T**3 / 3
        m12 = p12 + T * p22 + q * T**2 / 2
        m22 = p22 + q * T
        s = m11 + r
        n1, n2 = m11 / s, m12 / s
        p11, p12, p22 = m11 - n1 * m11, m12 - n1 * m12, m22 - n2 * m12
        if n1 == k1 and n2 == k2:
            break
        k1, k2 = n1, n2
    return k1, k2 * T


# Noise settings (accel_noise q [rad^2/s^3], meas_var r [rad^2]): from a
# filter slower than 1 Hz to one near the Nyquist limit.
KALMAN_SETTINGS = [(1e-9, 1e-12), (1e-7, 3.1e-12), (1e-3, 1e-10), (1e2, 1e-9)]


@pytest.mark.parametrize("q, r", KALMAN_SETTINGS)
def test_steady_state_kalman_matches_its_transfer_function(q: float, r: float) -> None:
    alpha, beta = riccati_gains(q, r)
    core = KalmanFilter(R, T, q, meas_var=r).steady_state_gains()
    assert core == pytest.approx((alpha, beta), rel=1e-9)
    worst = check(lambda: KalmanFilter(R, T, q, meas_var=r), alpha, beta)
    print(f"Kalman q = {q:g}, r = {r:g}: alpha {alpha:.3g}, largest relative error {worst:.1e}")


def test_the_check_can_fail() -> None:
    """A loop at another bandwidth misses the 1 % at some frequency."""
    wt = 2 * math.pi * 5.0 * T
    with pytest.raises(AssertionError):
        check(lambda: TrackingLoop(R, T, 5.2), 2 * wt, wt * wt)
