"""Fit of the static friction map of eq. 13 to (velocity, torque) data.

``tau(v) = B v + (Fc + Fs exp(-Ft v^2)) sgn(v)`` is fitted with
``scipy.optimize.least_squares`` (bounds ``>= 0``, robust ``soft_l1`` loss
scaled to the residuals of a first, plain fit); the standard errors come from
the Jacobian at the solution, ``s^2 (J^T J)^-1`` with ``s^2`` the residual
variance (at least ``(1e-3 RMS torque)^2``), times the integrated
autocorrelation time of the residuals in the order given (samples of a log
are not independent: filtered noise, a ripple, a slow drift), so that they
match the spread of the estimates over repeated noisy data. Samples at
standstill (``|v| <= standstill``, default only ``v = 0``) say nothing about
sliding friction and are left out; breakaway torques, if given, enter as
samples of the map's limit at ``v -> 0`` (``Fc + Fs``).
"""

from __future__ import annotations

import dataclasses as dc
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt
import tomli_w

from encoder_ctrl.friction import FrictionParams
from encoder_ctrl.identify._common import (
    Array,
    IdentificationWarning,
    check_flag,
    check_real,
    finite_array,
    least_squares,
)

__all__ = [
    "PARAM_NAMES",
    "PARAM_UNITS",
    "FrictionFit",
    "correlation_time",
    "count_speeds",
    "fit_friction",
    "standstill_threshold",
]

#: ``standstill_threshold``: this many times the velocity noise.
STANDSTILL_SIGMAS = 5.0

#: The fitted coefficients, in the order of :class:`FrictionParams`.
PARAM_NAMES = ("viscous", "coulomb", "static", "stribeck")
#: Their units.
PARAM_UNITS = {
    "viscous": "N m s/rad",
    "coulomb": "N m",
    "static": "N m",
    "stribeck": "s^2/rad^2",
}
_SYMBOLS = {"viscous": "B", "coulomb": "Fc", "static": "Fs", "stribeck": "Ft"}
#: Fewer distinct speeds than this and the Stribeck part is not identified.
MIN_SPEEDS_STRIBECK = 4
#: The residual scale behind the standard errors is at least this fraction of
#: the RMS torque, so that exact (synthetic) data do not claim infinite precision.
NOISE_FLOOR = 1e-3
#: A parameter whose standard error exceeds this fraction of its value is
#: reported as poorly identified.
POOR_RELATIVE_STDERR = 0.25
#: Largest |velocity| accepted [rad/s] (about 10^7 rpm): beyond it the data
#: are in other units (counts per second) and the fit overflows.
MAX_SPEED = 1e6
#: Largest |torque| accepted [N m].
MAX_TORQUE = 1e9
#: Speeds above this [rad/s] (about 10^5 rpm) are fitted with a warning:
#: velocities in counts per second or per sample rather than rad/s?
PLAUSIBLE_SPEED = 1e4
#: The Stribeck constant is bounded so that ``exp(-Ft v^2)`` at the slowest
#: speed is no smaller than ``exp(-STRIBECK_EXPONENT)``: a faster decay is
#: invisible in the data (an outlier could otherwise drive it to 1e23).
STRIBECK_EXPONENT = 50.0
#: ... and in any case at most this [s^2/rad^2] (``FrictionParams`` takes up
#: to 1e15): data at standstill mistaken for slow sliding never overflow it.
STRIBECK_MAX = 1e12
#: Lags of the residuals' autocorrelation summed at most, as a fraction of
#: the samples (the sum also stops at the first lag of negative correlation).
MAX_LAG_FRACTION = 0.1
#: ... and the static friction to this multiple of the torque's 90th percentile.
STATIC_TORQUE_FACTOR = 10.0
#: A sample whose residual exceeds this many robust standard deviations is
#: reported as an outlier.
OUTLIER_SIGMAS = 10.0
#: More samples than this are fitted as the means of narrow bins of speed
#: (``_speed_bins``), so that the optimiser's memory is bounded by the
#: bins, not the samples; the standard errors still come from every sample.
BIN_ABOVE = 1 << 15
#: Relative width of those bins: the map's curvature within one is far below
#: any noise (``exp(-Ft u^2)`` changes by ``2 Ft u^2 * 1e-3`` across it).
BIN_WIDTH = 1e-3
#: The losses of ``scipy.optimize.least_squares``.
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")


@dc.dataclass(frozen=True)
class FrictionFit:
    """The fitted friction map and how well the data determine it.

    Attributes
    ----------
    params : FrictionParams
        ``B, Fc, Fs, Ft``.
    stderr : dict
        Standard error of each coefficient (``inf`` where not identified).
    residual_rms : float
        RMS of ``tau - tau_fit`` over the samples [N m].
    n_samples, n_speeds : int
        Samples used and distinct speeds among them (2 % bins of ``|v|``).
    direction : str
        ``"both"``, ``"positive"`` or ``"negative"``: the data fitted.
    identified : tuple of str
        The coefficients the data determine (the others are held at 0).
    warnings : tuple of str
        What the data could not determine, in words.
    by_direction : dict
        With ``separate=True``, a fit per direction present.
    inertia : float or None
        ``M`` [kg m^2] when known (an :func:`~encoder_ctrl.identify.fit_inertia`
        result attached by :meth:`with_inertia`), written by :meth:`to_toml`.
    standstill : float
        The velocity threshold [rad/s]: samples with ``|v| <= standstill``
        were taken as standstill and left out (``n_standstill`` of them;
        with 0 only samples at exactly ``v = 0``).
    n_breakaway : int
        Breakaway torques among the samples (the map's limit at ``v -> 0``).
    correlation_time : float
        The residuals' integrated autocorrelation time [samples] the standard
        errors include (1: independent samples).
    block : int
        Samples per mean fitted (``from_samples``' block means; 1: samples).
    """

    params: FrictionParams
    stderr: dict[str, float]
    residual_rms: float
    n_samples: int
    n_speeds: int
    direction: str
    identified: tuple[str, ...]
    warnings: tuple[str, ...] = ()
    by_direction: dict[str, FrictionFit] = dc.field(default_factory=dict)
    inertia: float | None = None
    standstill: float = 0.0
    n_standstill: int = 0
    n_breakaway: int = 0
    correlation_time: float = 1.0
    block: int = 1

    def _blocks(self) -> str:
        if self.block == 1:
            return ""
        return (
            f", with those of blocks not steady sliding; the fit is of means of blocks of "
            f"{self.block} samples"
        )

    def predict(self, velocity: Any) -> Array:
        """The fitted map at ``velocity`` [rad/s] (0 where ``v = 0``); a
        velocity that is not a finite real number is refused (``ValueError``,
        ``TypeError``), never mapped to NaN."""
        if isinstance(velocity, (str, bytes)):
            raise TypeError(f"FrictionFit.predict: velocity must be real numbers, got {velocity!r}")
        v = np.asarray(velocity)
        if v.dtype.kind not in "fiu":
            raise TypeError(
                f"FrictionFit.predict: velocity must be real numbers, got dtype {v.dtype}"
            )
        v = v.astype(np.float64)
        bad = np.flatnonzero(~np.isfinite(v.reshape(-1)))
        if bad.size:
            raise ValueError(
                f"FrictionFit.predict: velocity must be finite, got {v.reshape(-1)[bad[0]]} "
                f"(at flat index {int(bad[0])})"
            )
        return _model(self.params, v)

    def with_inertia(self, inertia: float | None) -> FrictionFit:
        """A copy carrying the inertia ``M`` [kg m^2] for :meth:`to_toml`."""
        return dc.replace(self, inertia=None if inertia is None else float(inertia))

    def values(self) -> dict[str, float]:
        """The coefficients by name (``viscous, coulomb, static, stribeck``)."""
        return {n: float(getattr(self.params, n)) for n in PARAM_NAMES}

    def to_toml(self) -> str:
        """The controller's nominal parameters as TOML.

        ``[controller.nominal]`` with ``viscous, coulomb, static, stribeck``,
        and ``[controller] inertia`` when known; ``SimConfig.from_toml_string``
        (or ``from_toml``) loads it, every other field taking its default.
        """
        controller: dict[str, Any] = {}
        if self.inertia is not None:
            controller["inertia"] = self.inertia
        controller["nominal"] = self.values()
        return tomli_w.dumps({"controller": controller})

    def report(self) -> str:
        """A short plain-text table: each coefficient with its standard error."""
        lines = [
            f"friction fit ({self.direction} direction{'s' if self.direction == 'both' else ''}, "
            f"{self.n_samples} samples, {self.n_speeds} distinct speeds): "
            f"residual RMS {self.residual_rms:.3g} N m",
            f"  standstill: |v| <= {self.standstill:.4g} rad/s ({self.n_standstill} samples "
            f"left out{self._blocks()}); {self.n_breakaway} breakaway torques fitted as the "
            "limit at v -> 0; "
            f"standard errors for a residual correlation time of "
            f"{self.correlation_time:.3g} samples",
        ]
        if self.inertia is not None:
            lines.append(f"  M  = {self.inertia:.6g} kg m^2")
        for name in PARAM_NAMES:
            value, err = getattr(self.params, name), self.stderr[name]
            note = "" if name in self.identified else "  (not identified)"
            lines.append(
                f"  {_SYMBOLS[name]:2s} = {value:.6g} +- {err:.2g} {PARAM_UNITS[name]}{note}"
            )
        for key, sub in self.by_direction.items():
            vals = ", ".join(f"{_SYMBOLS[n]} = {getattr(sub.params, n):.4g}" for n in PARAM_NAMES)
            lines.append(f"  {key} direction alone: {vals}")
        lines += [f"  warning: {w}" for w in self.warnings]
        return "\n".join(lines)


def _model(p: FrictionParams, v: Array) -> Array:
    ex = p.static * np.exp(-p.stribeck * v * v)
    out: Array = p.viscous * v + (p.coulomb + ex) * np.sign(v)
    return out


def count_speeds(speed: Array) -> int:
    """Distinct speeds among ``|v|`` (bins 2 % wide on a log scale; 0 is one)."""
    u = np.abs(speed)
    pos = u[u > 0]
    bins = np.unique(np.floor(np.log(pos) / np.log(1.02))) if pos.size else np.empty(0)
    return int(bins.size + (1 if np.any(u == 0) else 0))


def _initial(u: Array, y: Array) -> Array:
    """A starting point: line through the fastest 40 % of speeds, then the
    excess at the slowest speed and where it halves."""
    order = np.argsort(u)
    u, y = u[order], y[order]
    fast = u >= np.quantile(u, 0.6)
    if np.ptp(u[fast]) > 0:
        slope, icpt = np.polyfit(u[fast], y[fast], 1)
    else:
        slope, icpt = 0.0, float(np.mean(y[fast]))
    b0, fc0 = max(float(slope), 0.0), max(float(icpt), 1e-6)
    excess = y - (b0 * u + fc0)
    fs0 = max(float(np.max(excess)), 1e-3 * fc0)
    half = u[excess < 0.5 * fs0]
    u_half = float(half[0]) if half.size and half[0] > 0 else float(np.median(u[u > 0]))
    return np.array([b0, fc0, fs0, np.log(2) / max(u_half, 1e-12) ** 2])


def _jac(x: Array, u: Array) -> Array:
    ex = np.exp(-x[3] * u * u)
    return np.column_stack([u, np.ones_like(u), ex, -x[2] * u * u * ex])


def _upper_bounds(u: Array, y: Array) -> Array:
    """Upper bounds of ``B, Fc, Fs, Ft``: the Stribeck decay no faster than
    ``STRIBECK_EXPONENT`` at the slowest speed, the static friction at
    most ``STATIC_TORQUE_FACTOR`` times the torque's 90th percentile
    (so that one outlier does not lift the bound)."""
    slowest = float(np.min(u[u > 0])) if np.any(u > 0) else 1.0
    peak = max(float(np.quantile(np.abs(y), 0.9)), 1e-300)
    stribeck = min(STRIBECK_EXPONENT / slowest**2, STRIBECK_MAX)
    return np.array([np.inf, np.inf, STATIC_TORQUE_FACTOR * peak, stribeck])


def correlation_time(r: Array) -> float:
    """Integrated autocorrelation time of ``r`` in samples, ``1 + 2 sum rho_k``
    over the lags up to the first negative sum of a pair (Geyer's initial
    positive sequence), at most ``MAX_LAG_FRACTION`` of the samples; 1
    for independent samples, never below 1."""
    n = r.size
    if n < 8:
        return 1.0
    x = r - np.mean(r)
    var = float(x @ x)
    if var <= 0:
        return 1.0
    nfft = 1 << int(np.ceil(np.log2(2 * n)))
    f = np.fft.rfft(x, nfft)
    acf = np.fft.irfft(f * np.conj(f), nfft)[:n] / var
    kmax = max(int(MAX_LAG_FRACTION * n), 1)
    total = 1.0
    for k in range(1, kmax, 2):
        pair = float(acf[k] + (acf[k + 1] if k + 1 < n else 0.0))
        if pair <= 0:
            break
        total += 2 * pair
    return max(total, 1.0)


def _speed_bins(u: Array) -> tuple[npt.NDArray[np.intp], Array]:
    """The bin of each ``u`` among bins of relative width :data:`BIN_WIDTH`
    (``u = 0`` a bin of its own), numbered from 0 in order of speed, and the
    samples in each."""
    key = np.zeros(u.size, dtype=np.int64)
    pos = u > 0
    if np.any(pos):
        key[pos] = np.floor(np.log(u[pos]) / np.log1p(BIN_WIDTH)).astype(np.int64)
        key[pos] -= int(key[pos].min()) - 1
    _, idx = np.unique(key, return_inverse=True)
    return idx, np.bincount(idx).astype(np.float64)


def _fit_samples(
    u: Array,
    y: Array,
    full: Callable[[Array], Array],
    mask: npt.NDArray[np.bool_],
    z0: Array,
    bounds: tuple[Array, Array],
    loss: str,
) -> tuple[Array, Array]:
    """The free coefficients fitted to every sample (a plain fit, then the
    robust ``loss`` scaled to its residuals), and ``J^T J`` there."""

    def resid(z: Array) -> Array:
        x = full(z)
        out: Array = x[0] * u + x[1] + x[2] * np.exp(-x[3] * u * u) - y
        return out

    def jac(z: Array) -> Array:
        out: Array = _jac(full(z), u)[:, mask]
        return out

    z = least_squares(resid, z0, jac=jac, bounds=bounds, x_scale="jac").x
    if loss != "linear":
        r = resid(z)
        scale = 1.4826 * float(np.median(np.abs(r - np.median(r))))
        scale = max(scale, 1e-9 * max(float(np.max(np.abs(y))), 1e-300))
        z = least_squares(
            resid, z, jac=jac, bounds=bounds, x_scale="jac", loss=loss, f_scale=scale
        ).x
    jm = jac(z)
    return z, jm.T @ jm


#: Rounds of reweighting at most for a robust fit of binned samples, and the
#: relative change of the coefficients that ends them earlier.
IRLS_ROUNDS = 50
IRLS_TOLERANCE = 1e-10


def _loss_weight(z: Array, loss: str) -> Array:
    """``rho'(z)`` of ``least_squares``' loss at ``z = (r / f_scale)^2``:
    the weight of a sample in the reweighted least squares of that loss."""
    if loss == "soft_l1":
        out: Array = 1.0 / np.sqrt(1.0 + z)
    elif loss == "huber":
        out = np.where(z <= 1.0, 1.0, 1.0 / np.sqrt(np.maximum(z, 1.0)))
    elif loss == "cauchy":
        out = 1.0 / (1.0 + z)
    elif loss == "arctan":
        out = 1.0 / (1.0 + z * z)
    else:
        out = np.ones_like(z)
    return out


def _fit_binned(
    u: Array,
    y: Array,
    full: Callable[[Array], Array],
    mask: npt.NDArray[np.bool_],
    z0: Array,
    bounds: tuple[Array, Array],
    loss: str,
) -> tuple[Array, Array]:
    """``_fit_samples`` for many samples, in memory of the bins'
    size rather than the samples' (``_speed_bins``).

    The optimiser sees the weighted means of narrow bins of speed, each
    residual weighted by the square root of its bin's weight: with every
    sample's weight 1 that is the plain fit (the same sum of squares to
    within the bins' width). The robust loss is then reached by reweighting
    (each sample's weight ``rho'`` of its residual, the scale that of the
    plain fit's residuals, as in ``_fit_samples``): its fixed point is
    the robust fit of the samples, again to within the bins' width.
    ``J^T J`` is that of the samples (each bin counted by its samples)."""
    idx, counts = _speed_bins(u)

    def binned(w: Array | None) -> tuple[Array, Array, Array]:
        if w is None:
            return (
                np.bincount(idx, weights=u) / counts,
                np.bincount(idx, weights=y) / counts,
                counts,
            )
        total: Array = np.maximum(np.asarray(np.bincount(idx, weights=w), dtype=np.float64), 1e-300)
        return (
            np.bincount(idx, weights=w * u) / total,
            np.bincount(idx, weights=w * y) / total,
            total,
        )

    def fit(z: Array, w: Array | None) -> Array:
        ub, yb, wb = binned(w)
        root = np.sqrt(wb)

        def resid(zz: Array) -> Array:
            x = full(zz)
            out: Array = (x[0] * ub + x[1] + x[2] * np.exp(-x[3] * ub * ub) - yb) * root
            return out

        def jac(zz: Array) -> Array:
            out: Array = _jac(full(zz), ub)[:, mask] * root[:, None]
            return out

        fitted: Array = least_squares(resid, z, jac=jac, bounds=bounds, x_scale="jac").x
        return fitted

    def residuals(z: Array) -> Array:
        x = full(z)
        out: Array = x[0] * u + x[1] + x[2] * np.exp(-x[3] * u * u) - y
        return out

    z = fit(z0, None)
    if loss != "linear":
        r = residuals(z)
        scale = 1.4826 * float(np.median(np.abs(r - np.median(r))))
        scale = max(scale, 1e-9 * max(float(np.max(np.abs(y))), 1e-300))
        for _ in range(IRLS_ROUNDS):
            w = _loss_weight((r / scale) ** 2, loss)
            new = fit(z, w)
            done = np.all(np.abs(new - z) <= IRLS_TOLERANCE * np.maximum(np.abs(new), 1e-300))
            z = new
            if done:
                break
            r = residuals(z)
    ub = np.bincount(idx, weights=u) / counts
    jm = _jac(full(z), ub)[:, mask]
    return z, (jm * counts[:, None]).T @ jm


def _fit_speeds(
    u: Array,
    y: Array,
    free: tuple[bool, ...],
    loss: str,
    order: npt.NDArray[np.intp] | None = None,
) -> tuple[Array, Array, float, float]:
    """Bounded robust least squares of ``y = B u + Fc + Fs exp(-Ft u^2)``.

    Returns the coefficients, their standard errors, the residual RMS and
    the residuals' correlation time (over the samples ``order`` selects, in
    that order; default all) that the standard errors include.
    """
    upper = _upper_bounds(u, y)
    x0 = np.minimum(_initial(u, y), 0.5 * upper)
    mask = np.array(free)
    if not mask[2]:
        x0[2:] = 0.0

    def full(z: Array) -> Array:
        x = x0.copy()
        x[mask] = z
        return x

    z0 = x0[mask]
    bounds = (np.zeros(z0.size), upper[mask])
    if u.size > BIN_ABOVE:
        z, jm = _fit_binned(u, y, full, mask, z0, bounds, loss)
    else:
        z, jm = _fit_samples(u, y, full, mask, z0, bounds, loss)
    x = full(z)
    r = x[0] * u + x[1] + x[2] * np.exp(-x[3] * u * u) - y
    dof = max(u.size - z.size, 1)
    floor = NOISE_FLOOR * float(np.sqrt(np.mean(y * y)))
    s2 = max(float(np.sum(r * r)) / dof, floor * floor)
    tau_c = correlation_time(r if order is None else r[order])
    cov = tau_c * s2 * np.linalg.pinv(jm)
    err = np.full(4, np.inf)
    err[mask] = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    return full(z), err, float(np.sqrt(np.mean(r * r))), tau_c


def fit_friction(
    velocity: Any,
    torque: Any,
    *,
    breakaway: Any = None,
    separate: bool = False,
    loss: str = "soft_l1",
    standstill: float = 0.0,
) -> FrictionFit:
    """Fit ``tau(v) = B v + (Fc + Fs exp(-Ft v^2)) sgn(v)`` (eq. 13).

    Parameters
    ----------
    velocity, torque : array_like of float
        Matching samples [rad/s], [N m]: per-speed means of constant-velocity
        runs, or raw samples of a log (in time order: the standard errors
        account for the correlation of neighbouring samples).
    standstill : float
        Velocity threshold [rad/s]: samples with ``|v| <= standstill`` are
        taken as standstill and left out (default 0: only ``v = 0``). For a
        log with velocity noise, a few times the noise at rest
        (``standstill_threshold`` estimates one).
    breakaway : array_like of float, optional
        Measured breakaway torques [N m], signed by direction; each is a
        sample of the map's limit ``(Fc + Fs) sgn`` at ``v -> 0``.
    separate : bool
        Also fit each direction present on its own (``by_direction``),
        for asymmetric friction. ``params`` stays the fit of both.
    loss : str
        ``least_squares`` loss (default ``"soft_l1"``, scaled to the
        residuals of a plain first fit; ``"linear"`` for none).

    Raises
    ------
    ValueError
        NaN or infinite samples (the index is named), mismatched lengths, no
        sample at nonzero velocity, zero torque everywhere, or fewer than two
        distinct speeds.

    Warns
    -----
    IdentificationWarning
        Naming what cannot be identified: ``static`` and ``stribeck`` from
        fewer than four speeds (held at 0), a direction with no data,
        coefficients whose standard error exceeds 25 % of their value.
    """
    v = finite_array(velocity, "fit_friction", "velocity", limit=MAX_SPEED)
    tau = finite_array(torque, "fit_friction", "torque", limit=MAX_TORQUE)
    separate = check_flag(separate, "fit_friction", "separate")
    still = check_real(
        standstill, "fit_friction", "standstill", low=0.0, high=MAX_SPEED, unit="rad/s"
    )
    if not isinstance(loss, str) or loss not in LOSSES:
        raise ValueError(f"fit_friction: loss must be one of {', '.join(LOSSES)}, got {loss!r}")
    if v.size != tau.size:
        raise ValueError(
            f"fit_friction: velocity and torque must have the same length, "
            f"got {v.size} and {tau.size}"
        )
    brk = (
        np.empty(0)
        if breakaway is None
        else finite_array(breakaway, "fit_friction", "breakaway", limit=MAX_TORQUE)
    )
    moving = np.abs(v) > still if still > 0 else v != 0
    if not np.any(moving):
        which = (
            "has a nonzero velocity (all zeros?)"
            if still == 0
            else f"is faster than the standstill threshold {still:g} rad/s (standstill too high?)"
        )
        raise ValueError(
            f"fit_friction: no sample {which}: sliding friction cannot be identified "
            "from a joint at rest"
        )
    if not np.any(tau[moving] != 0) and not np.any(brk != 0):
        raise ValueError(
            "fit_friction: the torque is zero at every moving sample: "
            "there is no friction to identify (wrong torque column?)"
        )
    opposed = np.sign(v[moving]) * tau[moving]
    if float(np.median(opposed)) < 0:
        share = float(np.mean(opposed < 0))
        raise ValueError(
            f"fit_friction: the torque has the opposite sign of the velocity at "
            f"{100 * share:.0f} % of the moving samples: the friction torque of eq. 13 has "
            "the sign of the velocity (the torque the motor applies to keep the joint "
            "moving); flip the sign of the torque (or of the velocity) to match"
        )
    _warn_units(v[moving])
    n_still = int(v.size - np.count_nonzero(moving))
    fit = dc.replace(
        _fit(v[moving], tau[moving], brk, loss, "both"), standstill=still, n_standstill=n_still
    )
    if not separate:
        return fit
    subs = {}
    for key, sign in (("positive", 1.0), ("negative", -1.0)):
        sel = np.sign(v[moving]) == sign
        if np.any(sel):
            subs[key] = _fit(v[moving][sel], tau[moving][sel], brk[np.sign(brk) == sign], loss, key)
    return dc.replace(fit, by_direction=subs)


def _warn_units(v: Array) -> None:
    """Warn about velocities that look like counts, not rad/s."""
    u = np.abs(v)
    if float(np.max(u)) > PLAUSIBLE_SPEED:
        warnings.warn(
            f"fit_friction: speeds up to {float(np.max(u)):.3g} rad/s (above "
            f"{PLAUSIBLE_SPEED:g} rad/s, about 10^5 rpm): is the velocity in counts per "
            "second rather than rad/s? The fit takes rad/s (multiply counts by 2 pi / N)",
            IdentificationWarning,
            stacklevel=3,
        )
    elif np.unique(u).size >= MIN_SPEEDS_STRIBECK and np.all(u == np.round(u)):
        warnings.warn(
            "fit_friction: every velocity is a whole number: is it in counts per sample "
            "rather than rad/s? The fit takes rad/s (multiply by 2 pi / (N T))",
            IdentificationWarning,
            stacklevel=3,
        )


def _fit(v: Array, tau: Array, brk: Array, loss: str, direction: str) -> FrictionFit:
    s = np.sign(v)
    u = np.concatenate([np.abs(v), np.zeros(brk.size)])
    y = np.concatenate([s * tau, np.abs(brk)])
    notes: list[str] = []
    present = {key for key, sign in (("positive", 1), ("negative", -1)) if np.any(s == sign)}
    if direction == "both" and len(present) == 1:
        (only,) = present
        other = "negative" if only == "positive" else "positive"
        notes.append(
            f"only {only} velocities: friction in the {other} direction is not "
            "identified (the fit assumes it is symmetric)"
        )
    n_speeds = count_speeds(u)
    if n_speeds < 2:
        raise ValueError(
            f"fit_friction ({direction}): viscous and coulomb need at least 2 distinct "
            f"speeds, got {n_speeds}"
        )
    free = (True, True, True, True)
    if n_speeds < MIN_SPEEDS_STRIBECK:
        free = (True, True, False, False)
        notes.append(
            f"static and stribeck cannot be identified from {n_speeds} distinct speeds "
            f"(need >= {MIN_SPEEDS_STRIBECK}); held at 0"
        )
    x, err, rms, tau_c = _fit_speeds(u, y, free, loss, order=np.arange(v.size))
    upper = _upper_bounds(u, y)
    if free[3] and x[2] > 0 and x[3] >= (1 - 1e-9) * upper[3]:
        notes.append(
            f"stribeck reached its bound {upper[3]:.3g} s^2/rad^2 (the Stribeck decay is "
            "faster than the slowest speed resolves: add slower speeds, or an outlier there?)"
        )
    resid = x[0] * u + x[1] + x[2] * np.exp(-x[3] * u * u) - y
    spread = 1.4826 * float(np.median(np.abs(resid - np.median(resid))))
    far = np.abs(resid) > OUTLIER_SIGMAS * max(spread, NOISE_FLOOR * float(np.max(np.abs(y))))
    if np.any(far):
        worst = int(np.argmax(np.abs(resid)))
        notes.append(
            f"{int(np.count_nonzero(far))} sample(s) lie more than {OUTLIER_SIGMAS:g} robust "
            f"standard deviations off the fit (the worst: |v| = {u[worst]:.4g} rad/s, "
            f"tau sgn(v) = {y[worst]:.4g} N m, the fit {y[worst] + resid[worst]:.4g}): outliers? "
            "Remove them; the robust loss only limits their weight"
        )
    identified = tuple(n for n, f in zip(PARAM_NAMES, free) if f)
    poor = [
        n
        for n, xi, ei in zip(PARAM_NAMES, x, err)
        if n in identified and (not np.isfinite(ei) or ei > POOR_RELATIVE_STDERR * abs(xi))
    ]
    if poor:
        notes.append(
            f"{', '.join(poor)} poorly identified (standard error above "
            f"{100 * POOR_RELATIVE_STDERR:g} % of the value): the speeds do not span the curve"
        )
    for note in notes:
        warnings.warn(f"fit_friction: {note}", IdentificationWarning, stacklevel=3)
    return FrictionFit(
        params=FrictionParams(*(float(xi) for xi in x)),
        stderr={n: float(e) for n, e in zip(PARAM_NAMES, err)},
        residual_rms=rms,
        n_samples=int(u.size),
        n_speeds=n_speeds,
        direction=direction,
        identified=identified,
        warnings=tuple(notes),
        n_breakaway=int(brk.size),
        correlation_time=tau_c,
    )


def standstill_threshold(velocity: Any) -> float:
    """A standstill threshold [rad/s] for a log of velocity in time order:
    ``STANDSTILL_SIGMAS`` times the velocity noise, estimated from the
    sample-to-sample differences (their robust spread, MAD, over ``sqrt 2``:
    the motion's own changes between samples are small against white noise).
    0 for a velocity without noise (exact, or quantised to steps)."""
    v = finite_array(velocity, "standstill_threshold", "velocity", limit=MAX_SPEED)
    if v.size < 3:
        return 0.0
    d = np.diff(v)
    sigma = 1.4826 * float(np.median(np.abs(d - np.median(d)))) / np.sqrt(2)
    return float(STANDSTILL_SIGMAS * sigma)
