"""Direct Python transcriptions of docs/method.rst ("Discrete-time semantics",
"Peer estimators"), independent of the Rust core.

Slow and literal on purpose: plain Python ints and floats, no numpy in the
rule itself. The floating-point expression is the same as the core's,
``((c(k) - c(k-j)) * R) * (1 / (j T))``, so results agree to the bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence


def backward_difference(
    counts: Sequence[int], resolution: float, period: float, min_pulses: int, max_steps: int
) -> tuple[list[float], list[int]]:
    """The estimator rule of "Discrete-time semantics": k = 0 gives v = 0, j = 0; else the
    first j in 1..=h, h = min(k, m), with |c(k) - c(k-j)| >= s or j == h."""
    velocity: list[float] = []
    window: list[int] = []
    c = [int(x) for x in counts]
    for k in range(len(c)):
        if k == 0:
            velocity.append(0.0)
            window.append(0)
            continue
        h = min(k, max_steps)
        j = 1
        while True:
            if abs(c[k] - c[k - j]) >= min_pulses or j == h:
                break
            j += 1
        velocity.append((c[k] - c[k - j]) * resolution * (1.0 / (j * period)))
        window.append(j)
    return velocity, window


def fixed_window(
    counts: Sequence[int], resolution: float, period: float, steps: int
) -> tuple[list[float], list[int]]:
    """n-step difference with min(k, n) steps at start-up."""
    c = [int(x) for x in counts]
    velocity, window = [], []
    for k in range(len(c)):
        j = min(k, steps)
        velocity.append(0.0 if j == 0 else (c[k] - c[k - j]) * resolution * (1.0 / (j * period)))
        window.append(j)
    return velocity, window


def ideal_count(position: float, resolution: float, phase: float) -> int:
    """The encoder of "Discrete-time semantics" with d = 0: c = floor(q / R - phase)."""
    return math.floor(position / resolution - phase)


def differentiator(
    counts: Sequence[int], resolution: float, period: float, cutoff_hz: float
) -> list[float]:
    """The electronic differentiator of "Discrete-time semantics": v(k) = a v(k-1) + (1 -
    a) (theta(k) - theta(k-1)) / T, a = exp(-2 pi fc T), v(0) = 0 (the difference formed
    as the core does)."""
    a = math.exp(-2 * math.pi * cutoff_hz * period)
    out = [0.0]
    for k in range(1, len(counts)):
        raw = (int(counts[k]) - int(counts[k - 1])) * resolution * (1.0 / period)
        out.append(a * out[-1] + (1 - a) * raw)
    return out[: len(counts)]


# ------------------------------------------------------------ Peer estimators


def foaw(
    counts: Sequence[int],
    resolution: float,
    period: float,
    max_steps: int,
    noise_band: float = 1.0,
    fit: str = "end",
) -> tuple[list[float], list[int]]:
    """FOAW of "Peer estimators", literally (O(h^2) per sample, more for best-fit).

    With h = min(k, m) and D_j = c(k) - c(k-j): for n = 1..h the slope b_n
    (end-fit D_n / n; best-fit 6 S_n / N_n, S_n = sum_{l=0..n} (n - 2l) c(k-l),
    N_n = n (n+1) (n+2)); window n is accepted when every j in 1..n-1 has
    |n D_j - j D_n| <= n delta (end-fit) or |N_n D_j - 6 j S_n| <= N_n delta
    (best-fit). Python compares its exact integer with the float product
    exactly. n = 1 is always accepted; the search stops at the first rejected
    n; v = b_n R / T of the last accepted n, which is the window.
    """
    c = [int(x) for x in counts]
    velocity: list[float] = []
    window: list[int] = []
    for k in range(len(c)):
        if k == 0:
            velocity.append(0.0)
            window.append(0)
            continue
        h = min(k, max_steps)
        D = [c[k] - c[k - j] for j in range(h + 1)]
        accepted = 1
        for n in range(2, h + 1):
            num, norm = _foaw_slope(c, k, n, fit)
            if all(abs(norm * D[j] - j * num) <= norm * noise_band for j in range(1, n)):
                accepted = n
            else:
                break
        num, norm = _foaw_slope(c, k, accepted, fit)
        velocity.append(num / norm * resolution / period)
        window.append(accepted)
    return velocity, window


def _foaw_slope(c: list[int], k: int, n: int, fit: str) -> tuple[int, int]:
    """``(numerator, norm)`` of FOAW's slope b_n at sample k: ``(D_n, n)``
    for end-fit, ``(6 S_n, N_n)`` for best-fit; the test's integers."""
    if fit == "end":
        return c[k] - c[k - n], n
    S = sum((n - 2 * i) * c[k - i] for i in range(n + 1))
    return 6 * S, n * (n + 1) * (n + 2)


def kalman(
    counts: Sequence[int],
    resolution: float,
    period: float,
    accel_noise: float,
    meas_var: float | None = None,
    init_vel_var: float | None = None,
) -> list[float]:
    """The Kalman filter of "Peer estimators", with 2x2 lists.

    theta(k) = (c(k) - c(0)) R. k = 0: x = (theta(0), 0), P = diag(r, p0).
    k >= 1: x- = (p + T v, v), P- = F P F^T + q [[T^3/3, T^2/2], [T^2/2, T]],
    e = theta(k) - p-, S = P-_11 + r, K = (P-_11, P-_21) / S, x = x- + K e,
    P_ij = P-_ij - K_i P-_1j. Defaults r = R^2/12, p0 = (R/T)^2.
    """
    T, R, q = period, resolution, accel_noise
    r = R * R / 12.0 if meas_var is None else meas_var
    p0 = (R / T) * (R / T) if init_vel_var is None else init_vel_var
    Q = [[q * T * T * T / 3.0, q * T * T / 2.0], [q * T * T / 2.0, q * T]]
    F = [[1.0, T], [0.0, 1.0]]
    out: list[float] = []
    c0 = int(counts[0]) if len(counts) else 0
    x = [0.0, 0.0]
    P = [[r, 0.0], [0.0, p0]]
    for k, count in enumerate(counts):
        theta = (int(count) - c0) * R
        if k == 0:
            x = [theta, 0.0]
            P = [[r, 0.0], [0.0, p0]]
            out.append(x[1])
            continue
        xm = [x[0] + T * x[1], x[1]]
        FP = [[sum(F[i][m] * P[m][j] for m in range(2)) for j in range(2)] for i in range(2)]
        Pm = [
            [sum(FP[i][m] * F[j][m] for m in range(2)) + Q[i][j] for j in range(2)]
            for i in range(2)
        ]
        e = theta - xm[0]
        S = Pm[0][0] + r
        K = [Pm[0][0] / S, Pm[1][0] / S]
        x = [xm[0] + K[0] * e, xm[1] + K[1] * e]
        P = [[Pm[i][j] - K[i] * Pm[0][j] for j in range(2)] for i in range(2)]
        out.append(x[1])
    return out


def tracking_loop(
    counts: Sequence[int],
    resolution: float,
    period: float,
    bandwidth_hz: float,
    snap_to_zero: bool = False,
) -> list[float]:
    """The ODrive/moteus tracking loop of "Peer estimators".

    w = 2 pi f_bw, kp = 2 w, ki = w^2. k = 0: p = theta(0), v = 0. k >= 1:
    p- = p + T v, e = theta(k) - p-, p = p- + T kp e, v = v + T ki e; with
    snap to zero, v = 0 when |v| < 0.5 T ki R.
    """
    T, R = period, resolution
    w = 2 * math.pi * bandwidth_hz
    kp, ki = 2 * w, w * w
    out: list[float] = []
    c0 = int(counts[0]) if len(counts) else 0
    p = v = 0.0
    for k, count in enumerate(counts):
        theta = (int(count) - c0) * R
        if k == 0:
            p, v = theta, 0.0
        else:
            pm = p + T * v
            e = theta - pm
            p = pm + T * kp * e
            v = v + T * ki * e
            if snap_to_zero and abs(v) < 0.5 * T * ki * R:
                v = 0.0
        out.append(v)
    return out
