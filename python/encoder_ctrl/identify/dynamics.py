"""Fits of the position-dependent friction (ripple) and of the inertia.

Ripple: ``sgn(v) tau = c_dir + w sin(2 pi q / L + phi)`` over samples at
constant speed, by linear least squares on sine and cosine for each period
``L`` of a scan (log-spaced, then refined around the best); the period is the
one with the least residual.

Inertia: from torque steps while sliding, the momentum balance
``M (v(t) - v(t_a)) = int_{t_a}^{t} (tau - tau_a) - (F(v) - F(v(t_a))) dt``
from a steady state at ``t_a`` just before each step, with ``v`` the central
difference of the positions over ``2h`` samples (off line, so no delay) and
``F`` the fitted friction map: ``M`` by least squares through the origin.
"""

from __future__ import annotations

import dataclasses as dc
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from encoder_ctrl.friction import FrictionParams, friction_torque
from encoder_ctrl.identify._common import (
    Array,
    IdentificationWarning,
    check_int,
    check_real,
    finite_array,
)

__all__ = ["InertiaFit", "RippleFit", "fit_inertia", "fit_ripple"]


@dc.dataclass(frozen=True)
class RippleFit:
    """``w sin(2 pi q / L + phi) sgn(v)``: amplitude [N m], period [rad], phase [rad].

    ``detected`` is True when the amplitude is more than three standard
    errors from zero, the line is present at every scan speed, and it is
    significant against noise and a linear trend: ``p_value`` (the F-test of
    the sine against a level and trend per speed, times the number of
    independent periods scanned) below ``RIPPLE_ALPHA``. A constant
    torque, a trend or pure noise is not a ripple. ``periods``/``rss`` hold
    the scan (residual sum of squares).
    """

    amplitude: float
    period: float
    phase: float
    amplitude_stderr: float
    residual_rms: float
    detected: bool
    periods: Array = dc.field(repr=False)
    rss: Array = dc.field(repr=False)
    p_value: float = float("nan")

    def report(self) -> str:
        if self.detected:
            state = ""
        elif not self.p_value < RIPPLE_ALPHA:
            state = (
                " (not detected: not significant against noise and a trend, "
                f"p = {self.p_value:.2g}, need < {RIPPLE_ALPHA:g})"
            )
        elif not self.amplitude > 3 * self.amplitude_stderr:
            state = " (not detected: the amplitude is within three standard errors of zero)"
        else:
            state = (
                f" (not detected: significant overall, p = {self.p_value:.2g}, but not at "
                "every scan speed: an oscillation fixed in time rather than in position?)"
            )
        return (
            f"ripple: w = {self.amplitude:.4g} +- {self.amplitude_stderr:.2g} N m, "
            f"L = {self.period:.5g} rad, phi = {self.phase:.3f} rad{state}; "
            f"residual RMS {self.residual_rms:.3g} N m"
        )


@dc.dataclass(frozen=True)
class InertiaFit:
    """``M`` [kg m^2] with its standard error (from the scatter of the steps)."""

    inertia: float
    stderr: float
    residual_rms: float
    n_steps: int

    def report(self) -> str:
        return (
            f"inertia: M = {self.inertia:.5g} +- {self.stderr:.2g} kg m^2 from "
            f"{self.n_steps} torque steps; residual RMS {self.residual_rms:.3g} N m s"
        )


#: Samples per block of the ripple's sums: memory stays ``O(block x 64)``
#: whatever the number of samples (no ``samples x periods`` array).
_BLOCK = 1 << 15


def _has_trend(q: Array, y: Array, groups: Array) -> bool:
    """Whether a linear trend in position per group is significant (F-test
    of level + trend against a level, p below :data:`RIPPLE_ALPHA`)."""
    from scipy.stats import f as f_dist

    _, idx = np.unique(groups, return_inverse=True)
    g = int(idx.max()) + 1
    n = np.bincount(idx, minlength=g).astype(np.float64)
    dq = q - (np.bincount(idx, weights=q, minlength=g) / n)[idx]
    dy = y - (np.bincount(idx, weights=y, minlength=g) / n)[idx]
    sqq = np.bincount(idx, weights=dq * dq, minlength=g)
    sqy = np.bincount(idx, weights=dq * dy, minlength=g)
    total = float(np.sum(dy * dy))
    explained = float(np.sum(np.where(sqq > 0, sqy * sqy / np.maximum(sqq, 1e-300), 0.0)))
    dof = q.size - 2 * g
    rest = total - explained
    if dof <= 0 or total <= 0:
        return False
    if rest <= (64 * np.finfo(float).eps) ** 2 * total:
        return True
    return bool(f_dist.sf((explained / g) / (rest / dof), g, dof) < RIPPLE_ALPHA)


def _per_group(flat: Any, w: Array, g: int, m: int) -> Array:
    """The sums of ``w`` (samples x periods) per group and period, as
    (periods x groups); ``flat`` numbers each entry's (group, period)."""
    sums = np.bincount(flat, weights=w.ravel(), minlength=g * m)
    out: Array = np.asarray(sums, dtype=np.float64).reshape(g, m).T
    return out


def _ripple_rss(
    q: Array, y: Array, groups: Array, periods: Array, chunk: int = 64, trend: bool = False
) -> tuple[Array, Array, Array]:
    """Residual sum of squares of the sine/cosine fit at each period.

    One level per group (and with ``trend`` one linear trend in position per
    group), then ``sin``, ``cos``: the normal equations of all periods of a
    chunk are built from sums over blocks of :data:`_BLOCK` samples and
    solved as one batch. Returns the RSS, the coefficients (levels, trends,
    sin, cos) and their covariances, per period.
    """
    _, idx = np.unique(groups, return_inverse=True)
    g = int(idx.max()) + 1 if idx.size else 0
    k = 2 * g + 2
    rss = np.empty(periods.size)
    coefs = np.empty((periods.size, k))
    covs = np.empty((periods.size, k, k))
    yy = float(y @ y)
    counts = np.bincount(idx, minlength=g).astype(np.float64)
    centre = np.bincount(idx, weights=q, minlength=g) / np.maximum(counts, 1.0)
    scale = max(float(np.ptp(q)) if q.size else 0.0, 1e-300)
    t = (q - centre[idx]) / scale
    gt = np.bincount(idx, weights=t, minlength=g)
    gtt = np.bincount(idx, weights=t * t, minlength=g)
    gy = np.bincount(idx, weights=y, minlength=g)
    gty = np.bincount(idx, weights=t * y, minlength=g)
    lv, tr = np.arange(g), g + np.arange(g)
    for lo in range(0, periods.size, chunk):
        ls = periods[lo : lo + chunk]
        m = ls.size
        gs, gc, gts, gtc = (np.zeros((m, g)) for _ in range(4))
        ss, cc, sc, ys, yc = (np.zeros(m) for _ in range(5))
        for a in range(0, q.size, _BLOCK):
            ia = idx[a : a + _BLOCK]
            ya = y[a : a + _BLOCK]
            ta = t[a : a + _BLOCK, None]
            ang = np.multiply.outer(2 * np.pi * q[a : a + _BLOCK], 1 / ls)
            sn, cs = np.sin(ang), np.cos(ang)
            flat = (ia[:, None] * m + np.arange(m)).ravel()

            gs += _per_group(flat, sn, g, m)
            gc += _per_group(flat, cs, g, m)
            gts += _per_group(flat, ta * sn, g, m)
            gtc += _per_group(flat, ta * cs, g, m)
            ss += np.einsum("ij,ij->j", sn, sn)
            cc += np.einsum("ij,ij->j", cs, cs)
            sc += np.einsum("ij,ij->j", sn, cs)
            ys += ya @ sn
            yc += ya @ cs
        ata = np.zeros((m, k, k))
        ata[:, lv, lv] = counts
        ata[:, tr, tr] = gtt
        ata[:, lv, tr] = ata[:, tr, lv] = gt
        for col, (by_level, by_trend) in ((-2, (gs, gts)), (-1, (gc, gtc))):
            ata[:, lv, col] = ata[:, col, lv] = by_level
            ata[:, tr, col] = ata[:, col, tr] = by_trend
        ata[:, -2, -2] = ss
        ata[:, -1, -1] = cc
        ata[:, -2, -1] = ata[:, -1, -2] = sc
        aty = np.empty((m, k))
        aty[:, lv] = gy
        aty[:, tr] = gty
        aty[:, -2] = ys
        aty[:, -1] = yc
        if not trend:
            keep = np.r_[lv, k - 2, k - 1]
            ata, aty = ata[:, keep][:, :, keep], aty[:, keep]
        inv = np.linalg.pinv(ata)
        c = np.einsum("lij,lj->li", inv, aty)
        r = np.maximum(yy - np.einsum("li,li->l", c, aty), 0.0)
        rss[lo : lo + m] = r
        coefs[lo : lo + m, : c.shape[1]] = c
        covs[lo : lo + m, : c.shape[1], : c.shape[1]] = (
            inv * (r / max(y.size - c.shape[1], 1))[:, None, None]
        )
    if not trend:
        coefs, covs = coefs[:, : g + 2], covs[:, : g + 2, : g + 2]
    return rss, coefs, covs


#: A ripple is reported detected when the F-test of the sine at the period
#: found, against a level and a linear trend per speed, has a p-value under
#: this after multiplying by the number of independent periods scanned.
RIPPLE_ALPHA = 1e-3


def _ripple_significance(q: Array, y: Array, groups: Array, period: float, cells: float) -> float:
    """The corrected p-value of the sine at ``period``: the F-test of the
    model ``level + trend (per group) + sin + cos`` against ``level + trend``
    (per group), times ``cells`` (the independent periods the scan chose
    from, so that the largest of many noise peaks is not taken for a line).
    1 when there is no variation to explain (a constant, an exact trend)."""
    from scipy.stats import f as f_dist

    _, idx = np.unique(groups, return_inverse=True)
    g = int(idx.max()) + 1
    counts = np.bincount(idx, minlength=g).astype(np.float64)
    centre = np.bincount(idx, weights=q, minlength=g) / counts
    scale = max(float(np.ptp(q)), 1e-300)
    k = 2 * g + 2

    def columns(a: int) -> Array:
        ia = idx[a : a + _BLOCK]
        qa = q[a : a + _BLOCK]
        cols = np.zeros((qa.size, k))
        rows = np.arange(qa.size)
        cols[rows, ia] = 1.0
        cols[rows, g + ia] = (qa - centre[ia]) / scale
        ang = 2 * np.pi * qa / period
        cols[:, -2], cols[:, -1] = np.sin(ang), np.cos(ang)
        return cols

    ata = np.zeros((k, k))
    aty = np.zeros(k)
    for a in range(0, q.size, _BLOCK):
        cols = columns(a)
        ata += cols.T @ cols
        aty += cols.T @ y[a : a + _BLOCK]
    yy = float(y @ y)

    def rss(n: int) -> float:
        # The residuals summed directly (not yy - c.aty, which cancels to
        # rounding noise when the model fits exactly).
        c = np.linalg.pinv(ata[:n, :n]) @ aty[:n]
        total = 0.0
        for a in range(0, q.size, _BLOCK):
            r = y[a : a + _BLOCK] - columns(a)[:, :n] @ c
            total += float(r @ r)
        return total

    null, alt = rss(2 * g), rss(k)
    dof = y.size - k
    # Nothing to explain beyond rounding (a constant, an exact trend).
    if dof <= 0 or null <= (64 * np.finfo(float).eps) ** 2 * max(yy, 1e-300):
        return 1.0
    if alt <= 0:
        return 0.0
    stat = ((null - alt) / 2) / (alt / dof)
    return float(min(1.0, f_dist.sf(stat, 2, dof) * max(cells, 1.0)))


def _spectral_peak(
    q: Array, y: Array, runs: Array, step: float, lo: float, hi: float, span: float, trend: bool
) -> float:
    """Spatial frequency [1/rad] of the strongest line, period in [lo, hi], common to every run.

    Each run (a value of ``runs``) is binned on one uniform grid of positions
    and its zero-padded spectrum normalised; the line taken is the largest
    of their minimum, so a line must be in every run: a ripple, fixed in
    position, is; a stick-slip cycle, fixed in time, moves with the speed.
    """
    # The grid: the position step, or span / 2^20 on a long span (2^16 was too
    # coarse there: a 0.01 rad ripple over 450 rad of travel fell beyond the
    # grid's Nyquist period and was missed). nfft is at most 2^23 points.
    dq = max(step, span / 2**20)
    nfft = 1 << int(np.ceil(np.log2(4 * (span / dq + 1))))
    freq = np.fft.rfftfreq(nfft, dq)
    band = (freq >= 1 / hi) & (freq <= 1 / lo)
    if not np.any(band):
        return float(2 / span)
    common = np.full(int(np.count_nonzero(band)), np.inf)
    for run in np.unique(runs):
        sel = runs == run
        idx = np.floor((q[sel] - np.min(q[sel])) / dq).astype(np.int64)
        n = int(idx.max()) + 1
        # The run's level (and with ``trend`` its linear trend) removed: a
        # trend's spectrum (falling as 1/f^2) would otherwise hide the line.
        dqs, dys = q[sel] - np.mean(q[sel]), y[sel] - np.mean(y[sel])
        sxx = float(dqs @ dqs)
        resid = dys - (float(dqs @ dys) / sxx) * dqs if trend and sxx > 0 else dys
        total = np.bincount(idx, weights=resid, minlength=n)
        count = np.bincount(idx, minlength=n)
        binned = np.where(count > 0, total / np.maximum(count, 1), 0.0)
        power = np.abs(np.fft.rfft(binned, nfft))[band] ** 2
        common = np.minimum(common, power / max(float(np.max(power)), 1e-300))
    return float(freq[band][np.argmax(common)])


def _best_period(
    q: Array, y: Array, v: Array, f0: float, span: float, hi: float, trend: bool
) -> tuple[float, Array, Array, Array, Array]:
    """Least-squares scan of the periods within two resolution cells of ``1/f0``.

    The grid's best point is refined by the vertex of the parabola through
    it and its neighbours (in frequency), appended to the scan if better.
    """
    df = 1.0 / span  # the frequency resolution of the scan's span
    freq = np.linspace(f0 + 2 * df, max(f0 - 2 * df, 1 / hi), 101)
    rss, coefs, covs = _ripple_rss(q, y, v, 1.0 / freq, trend=trend)
    j = int(np.argmin(rss))
    if 0 < j < freq.size - 1:
        r0, r1, r2 = rss[j - 1 : j + 2]
        curv = r0 - 2 * r1 + r2
        if curv > 0:
            f = freq[j] + 0.5 * (r0 - r2) / curv * (freq[j + 1] - freq[j])
            r, c, cv = _ripple_rss(q, y, v, np.array([1.0 / f]), trend=trend)
            if r[0] < r1:
                freq, rss = np.append(freq, f), np.append(rss, r)
                coefs, covs = np.concatenate([coefs, c]), np.concatenate([covs, cv])
    fine = 1.0 / freq
    return float(fine[int(np.argmin(rss))]), fine, rss, coefs, covs


@dc.dataclass(frozen=True)
class _Scan:
    period: float
    fine: Array
    frss: Array
    j: int
    w: float
    phi: float
    w_err: float
    p_value: float
    agree: bool
    detected: bool


def _ripple_scan(
    q: Array,
    y: Array,
    v: Array,
    speeds: Array,
    grid: tuple[float, float, float, float, float],
    trend: bool,
) -> _Scan:
    """The scan of :func:`fit_ripple` against a level per run (and with
    ``trend`` a linear trend in position per run)."""
    step, lo, hi, span, cells = grid
    f0 = _spectral_peak(q, y, speeds, step, lo, hi, span, trend)
    period, fine, frss, coefs, covs = _best_period(q, y, v, f0, span, hi, trend)
    j = int(np.argmin(frss))
    # At the period found, each speed on its own must show the same ripple.
    agree = True
    for speed in np.unique(speeds) if np.unique(speeds).size > 1 else []:
        sel = speeds == speed
        _, sub_c, sub_cov = _ripple_rss(q[sel], y[sel], v[sel], np.array([period]), trend=trend)
        ws = float(np.hypot(sub_c[0, -2], sub_c[0, -1]))
        agree &= ws > 3 * float(np.sqrt(max(np.trace(sub_cov[0, -2:, -2:]) / 2, 0.0)))
    c, cov = coefs[j], covs[j]
    a, b = float(c[-2]), float(c[-1])
    w, phi = float(np.hypot(a, b)), float(np.arctan2(b, a))
    grad = np.array([a, b]) / w if w > 0 else np.array([1.0, 0.0])
    w_err = float(np.sqrt(max(grad @ cov[-2:, -2:] @ grad, 0.0)))
    p_value = _ripple_significance(q, y, v, float(fine[j]), cells)
    detected = bool(w > 3 * w_err and agree and p_value < RIPPLE_ALPHA)
    return _Scan(period, fine, frss, j, w, phi, w_err, p_value, bool(agree), detected)


def fit_ripple(
    position: Any,
    torque: Any,
    velocity: Any,
    *,
    min_period: float | None = None,
    max_period: float | None = None,
) -> RippleFit:
    """Fit ``w sin(2 pi q / L + phi) sgn(v)`` to torque against position.

    Parameters
    ----------
    position, torque, velocity : array_like of float
        Samples at constant speed [rad], [N m], [rad/s]. The velocity gives
        the direction, and each distinct velocity (a run) its own mean level.
        With runs at two or more speeds, the line must be present at each:
        the ripple is fixed in position, while a loop's stick-slip cycle is
        fixed in time and moves with the speed.
    min_period, max_period : float, optional
        Scanned periods [rad]; default from 4 times the median position step
        per sample up to half the span of the positions.

    The scan is located by the peak of the spectra of the torque binned on
    a uniform grid of positions (zero-padded FFT, the minimum over speeds),
    then the periods within two resolution cells ``1 / span`` of it are
    scanned by least squares.
    """
    q = finite_array(position, "fit_ripple", "position")
    tau = finite_array(torque, "fit_ripple", "torque")
    v = finite_array(velocity, "fit_ripple", "velocity")
    bounds = {
        name: None
        if value is None
        else check_real(value, "fit_ripple", name, low=0.0, low_open=True, unit="rad")
        for name, value in (("min_period", min_period), ("max_period", max_period))
    }
    min_period, max_period = bounds["min_period"], bounds["max_period"]
    if not q.size == tau.size == v.size:
        raise ValueError(
            f"fit_ripple: position, torque and velocity must have the same length, "
            f"got {q.size}, {tau.size}, {v.size}"
        )
    keep = v != 0
    q, tau, v = q[keep], tau[keep], v[keep]
    span = float(np.ptp(q)) if q.size else 0.0
    steps = np.abs(np.diff(q))
    step = float(np.median(steps[steps > 0])) if np.any(steps > 0) else 0.0
    lo = 4 * step if min_period is None else float(min_period)
    hi = span / 2 if max_period is None else float(max_period)
    if q.size < 8 or not 0 < lo < hi:
        raise ValueError(
            f"fit_ripple: the ripple cannot be identified: {q.size} moving samples over "
            f"{span:.3g} rad; need at least 8, and periods to scan from min_period "
            f"{lo:.3g} rad up to max_period {hi:.3g} rad (at most half the span), "
            "min_period below max_period"
        )
    y = np.sign(v) * tau
    speeds = np.abs(v)
    # The independent periods the scan chose from: resolution cells 1/span
    # across the band of spatial frequencies [1/hi, 1/lo].
    cells = span * (1 / lo - 1 / hi)
    scan = _ripple_scan(q, y, v, speeds, (step, lo, hi, span, cells), trend=False)
    # Where a linear trend in position per run (a slow drift of the torque)
    # is significant, the line is looked for against a level and that trend
    # per run too (the trend's spectrum, falling as 1/f^2, hides the line
    # from a scan against a level alone, and biases its amplitude); that
    # scan is taken when it finds the line.
    if _has_trend(q, y, v):
        again = _ripple_scan(q, y, v, speeds, (step, lo, hi, span, cells), trend=True)
        if again.detected:
            scan = again
    period, fine, frss, j = scan.period, scan.fine, scan.frss, scan.j
    w, phi, w_err, p_value = scan.w, scan.phi, scan.w_err, scan.p_value
    agree, detected = scan.agree, scan.detected
    if not agree:
        warnings.warn(
            f"fit_ripple: ripple not identified: the line at L = {period:.4g} rad is not "
            "significant at every scan speed (an oscillation fixed in time, such as a "
            "stick-slip cycle of the loop, rather than in position?)",
            IdentificationWarning,
            stacklevel=2,
        )
    elif not detected:
        warnings.warn(
            f"fit_ripple: ripple not identified (w = {w:.3g} +- {w_err:.2g} N m; the line "
            f"against noise and a trend: p = {p_value:.2g} over the periods scanned, "
            f"need < {RIPPLE_ALPHA:g})",
            IdentificationWarning,
            stacklevel=2,
        )
    return RippleFit(
        amplitude=w,
        period=float(fine[j]),
        phase=phi,
        amplitude_stderr=w_err,
        residual_rms=float(np.sqrt(frss[j] / y.size)),
        detected=bool(detected),
        periods=fine,
        rss=frss,
        p_value=p_value,
    )


def _as_runs(value: Any, name: str) -> list[Array]:
    if isinstance(value, np.ndarray) and value.ndim == 1:
        return [finite_array(value, "fit_inertia", name)]
    if isinstance(value, Sequence) and value and not np.isscalar(value[0]):
        return [finite_array(x, "fit_inertia", f"{name}[{i}]") for i, x in enumerate(value)]
    return [finite_array(value, "fit_inertia", name)]


def fit_inertia(
    position: Any,
    torque: Any,
    period: float,
    friction: FrictionParams,
    *,
    half_window: int = 10,
) -> InertiaFit:
    """Fit ``M`` from the response to torque steps while sliding.

    Parameters
    ----------
    position, torque : array_like of float, or sequences of them (one per run)
        ``q(t_k)`` [rad] and the torque ``tau_k`` [N m] held over
        ``[t_k, t_{k+1})``. Each step must start from steady sliding and the
        joint must not stop during the response.
    period : float
        Sample period ``T`` [s].
    friction : FrictionParams
        The friction map (a :func:`fit_friction` result's ``params``).
    half_window : int
        ``h``: the velocity is the central difference over ``2h`` samples.

    Raises
    ------
    ValueError
        NaN samples, mismatched lengths, or no usable torque step.
    """
    qs, taus = _as_runs(position, "position"), _as_runs(torque, "torque")
    if len(qs) != len(taus) or any(a.size != b.size for a, b in zip(qs, taus)):
        raise ValueError("fit_inertia: position and torque must have matching lengths")
    T = check_real(period, "fit_inertia", "period", low=0.0, high=1e4, low_open=True, unit="s")
    h = check_int(half_window, "fit_inertia", "half_window", low=1, high=10**6)
    if not isinstance(friction, FrictionParams):
        raise TypeError(
            f"fit_inertia: friction must be a FrictionParams, got {type(friction).__name__}"
        )
    per_step: list[tuple[Array, Array]] = []
    for q, tau in zip(qs, taus):
        n = q.size
        if n < 4 * h + 2:
            continue
        vc = np.full(n, np.nan)
        vc[h : n - h] = (q[2 * h :] - q[: n - 2 * h]) / (2 * h * T)
        steps = np.flatnonzero(np.diff(tau) != 0) + 1
        ends = np.append(steps[1:], n)
        for s, e in zip(steps, ends):
            a, stop = s - h, min(e - h, n - h) - 1
            if a < h or stop <= s + h:
                continue
            vm = 0.5 * (vc[a:stop] + vc[a + 1 : stop + 1])
            if np.any(vm == 0) or np.any(np.sign(vm) != np.sign(vc[a])):
                continue  # stopped or reversed: the map does not hold
            f = friction_torque(vm, friction)
            f0 = friction_torque(vc[a], friction)
            y = T * np.cumsum((tau[a:stop] - tau[s - 1]) - (f - f0))
            x = vc[a + 1 : stop + 1] - vc[a]
            per_step.append((x, y))
    if not per_step:
        raise ValueError(
            "fit_inertia: no torque step from steady sliding long enough to use "
            f"(each needs more than {2 * h} samples before and after, without stopping)"
        )
    x = np.concatenate([p[0] for p in per_step])
    y = np.concatenate([p[1] for p in per_step])
    if not np.any(x != 0):
        raise ValueError("fit_inertia: the velocity does not change: inertia not identified")
    m = float(x @ y / (x @ x))
    if not m > 0:
        raise ValueError(
            f"fit_inertia: the fitted inertia is {m:.4g} kg m^2, not positive: the velocity "
            "changes against the torque steps (time-reversed data, or the torque and the "
            "position in opposite sign conventions?)"
        )
    each = [float(px @ py / (px @ px)) for px, py in per_step if np.any(px != 0)]
    if len(each) >= 2:
        err = float(np.std(each, ddof=1) / np.sqrt(len(each)))
    else:
        err = float(np.sqrt(np.sum((y - m * x) ** 2) / max(x.size - 1, 1) / (x @ x)))
    return InertiaFit(
        inertia=m,
        stderr=err,
        residual_rms=float(np.sqrt(np.mean((y - m * x) ** 2))),
        n_steps=len(per_step),
    )
