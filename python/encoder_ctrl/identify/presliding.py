"""Presliding: the LuGre bristle stiffness and damping from torque experiments at rest.

Below the breakaway a LuGre joint (``docs/method.rst``, *Dynamic friction*)
does not stay at rest: the bristles deflect, ``F = sigma0 z + sigma1 dz/dt``,
by up to ``(Fc + Fs) / sigma0`` (12.9 counts of the paper's encoder at
``sigma0 = 1e5``). Two open-loop torque experiments from rest, each at
several rest positions, measure it through the encoder:

* **Slow sine** ``tau = A sin(2 pi f t)``, ``A = r (Fc + Fs)`` (``r = 1/2``,
  ``f = 1 Hz``, far below the bristle mode ``sqrt(sigma0 / M) / 2 pi``,
  58 Hz at the preset). Quasi-statically ``sigma0 z = tau - Fq(q)`` (the
  inertia and the damping change the amplitude by ``(f / f_n)^2``, 3e-4 at
  the preset) and ``dz/dq = 1 - s sigma0 z / g0`` on a branch of direction
  ``s``, ``g0 = Fc + Fs``. So on a monotone branch
  ``q = const - s (g0 / sigma0) ln(1 - s y)``, ``y = (tau - Fq(q)) / g0``:
  the position is *linear in* ``1 / sigma0`` given the torque, the static
  friction and the ripple. ``1 / sigma0`` and one offset per run are one
  linear least-squares fit (:func:`hysteresis_shape` is that shape). The
  loop's width, ``(g0 / sigma0) ln((1 + r) / (1 - r))``, is 14 counts at the
  preset: with eight runs at rest positions spread over a count and a ripple
  period, the counts' quantisation averages out (the runs' fractional
  offsets dither it) and the ripple's stiffness ``2 pi w / L cos(.)`` both
  cancels across the runs and is removed by subtracting the fitted ripple at
  the measured position. ``g0`` enters weakly: a 1 % error in it moves
  ``sigma0`` by 0.2 % at ``r = 1/2``.
* **Square wave** ``tau = +-A`` held ``hold_s`` (0.1 s) each: every edge is
  a step that rings the bristle mode at ``f_n`` with damping ratio
  ``zeta = (sigma1 + B) / (2 sqrt(sigma0 M))`` (16 % overshoot at the
  preset's ``zeta = 1/2``), a few samples per period. Its response is
  nonlinear (the overshoot changes the deflection path), so ``sigma1`` is the
  output-error fit: the model joint (the identified ``M``, static friction
  and ripple, the fitted ``sigma0``, a candidate ``sigma1``) simulated under
  the same torques by the library's own LuGre plant, its positions against
  the measured ones (one offset per run), minimised over ``log sigma1``.

:func:`fit_presliding` refuses data without presliding (a static-friction
joint stays exactly at rest below breakaway: nothing moves), with too small
an excursion to resolve (fewer than ``MIN_EXCURSION_COUNTS`` counts: a
stiffness beyond ``g0 / (MIN_EXCURSION_COUNTS R)``), and data that slid
(an excursion beyond the presliding bound's :data:`MAX_EXCURSION_RATIO`).
"""

from __future__ import annotations

import dataclasses as dc
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from encoder_ctrl.friction import FrictionParams
from encoder_ctrl.identify._common import Array, check_int, check_real, finite_array

if TYPE_CHECKING:
    from encoder_ctrl.simulation import SimConfig

__all__ = [
    "PRESLIDING_AMPLITUDE",
    "PreslidingData",
    "PreslidingFit",
    "fit_presliding",
    "hysteresis_shape",
    "presliding_experiments",
]

#: Torque amplitude of the experiments, a fraction of the breakaway ``Fc + Fs``.
PRESLIDING_AMPLITUDE = 0.5
#: Frequency of the slow sine [Hz].
SINE_HZ = 1.0
#: Periods of the sine per run.
SINE_CYCLES = 3
#: Hold of each level of the square wave [s] and its cycles per run.
SQUARE_HOLD_S, SQUARE_CYCLES = 0.1, 3
#: Zero torque before each run [s]: the joint settles at its rest position.
SETTLE_S = 0.2
#: Rest positions (runs) of each experiment.
PRESLIDING_RUNS = 8
#: Least peak-to-peak excursion of the sine's response, in counts.
MIN_EXCURSION_COUNTS = 3.0
#: Largest excursion, as a multiple of the loop width ``sigma0`` could give at
#: most (``2 g0 / sigma0`` at ``sigma0`` from the fit): beyond it, sliding.
MAX_EXCURSION_RATIO = 1.5
#: Bounds of the damping ratio searched (the bristle mode's).
ZETA_RANGE = (1e-3, 20.0)


@dc.dataclass(frozen=True)
class PreslidingData:
    """The presliding experiments' runs: per run the torque applied each
    period [N m] and the encoder position at the start of each period [rad]
    (``sine_*`` the slow sine, ``square_*`` the square wave), the period [s]
    and the encoder's resolution [rad]."""

    sine_torque: list[Array]
    sine_position: list[Array]
    square_torque: list[Array]
    square_position: list[Array]
    period: float
    resolution: float


@dc.dataclass(frozen=True)
class PreslidingFit:
    """The bristle stiffness ``sigma0`` [N m/rad] and damping ``sigma1``
    [N m s/rad] with standard errors, and what the data showed: the sine's
    peak-to-peak ``excursion_counts``, the residual RMS of each fit [rad],
    the bristle mode's frequency [Hz] and damping ratio."""

    bristle_stiffness: float
    bristle_damping: float
    stiffness_stderr: float
    damping_stderr: float
    excursion_counts: float
    sine_residual_rms: float
    square_residual_rms: float
    natural_frequency_hz: float
    damping_ratio: float
    n_runs: int

    def values(self) -> dict[str, float]:
        return {
            "bristle_stiffness": self.bristle_stiffness,
            "bristle_damping": self.bristle_damping,
        }

    def report(self) -> str:
        return (
            f"presliding fit ({self.n_runs} runs each, sine excursion "
            f"{self.excursion_counts:.1f} counts peak to peak):\n"
            f"  sigma0 = {self.bristle_stiffness:.6g} +- {self.stiffness_stderr:.2g} N m/rad\n"
            f"  sigma1 = {self.bristle_damping:.6g} +- {self.damping_stderr:.2g} N m s/rad\n"
            f"  bristle mode {self.natural_frequency_hz:.3g} Hz at damping ratio "
            f"{self.damping_ratio:.3g}; residual RMS {self.sine_residual_rms:.3g} rad (sine), "
            f"{self.square_residual_rms:.3g} rad (square wave)"
        )


def hysteresis_shape(torque: Any, breakaway: float) -> Array:
    """``sigma0 (q - q0)`` of the quasi-static LuGre presliding under ``torque``
    (the net friction torque ``sigma0 z`` each sample, from rest at
    ``z = torque[0] / sigma0``): on each monotone branch of direction ``s``
    ``dq = g0 dy / (1 - s y)``, ``y = torque / g0``, summed in closed form,
    ``-s g0 [ln(1 - s y_k) - ln(1 - s y_{k-1})]``. Every ``|torque|`` must be
    below ``breakaway = g0`` (``ValueError`` otherwise)."""
    y = finite_array(torque, "hysteresis_shape", "torque") / breakaway
    if np.any(np.abs(y) >= 1):
        raise ValueError(
            "hysteresis_shape: |torque| must stay below the breakaway "
            f"{breakaway:g} N m (presliding), got up to {float(np.max(np.abs(y))) * breakaway:g}"
        )
    dy = np.diff(y)
    s = np.sign(dy)
    s[s == 0] = 1.0
    step = -s * breakaway * (np.log1p(-s * y[1:]) - np.log1p(-s * y[:-1]))
    return np.concatenate([[0.0], np.cumsum(step)])


def _ripple_torque(position: Array, ripple: Any) -> Array:
    if ripple is None:
        return np.zeros_like(position)
    out: Array = ripple.amplitude * np.sin(2 * np.pi * position / ripple.period + ripple.phase)
    return out


def _runs(torques: Sequence[Any], positions: Sequence[Any], name: str) -> list[tuple[Array, Array]]:
    if len(torques) != len(positions) or not len(torques):
        raise ValueError(
            f"fit_presliding: {name} needs matching torque and position runs, got "
            f"{len(torques)} and {len(positions)}"
        )
    out = []
    for i, (tau, q) in enumerate(zip(torques, positions)):
        t = finite_array(tau, "fit_presliding", f"{name}_torque[{i}]")
        p = finite_array(q, "fit_presliding", f"{name}_position[{i}]")
        if t.size != p.size or t.size < 10:
            raise ValueError(
                f"fit_presliding: {name} run {i} needs matching torque and position of at "
                f"least 10 samples, got {t.size} and {p.size}"
            )
        out.append((t, p))
    return out


def fit_presliding(
    data: PreslidingData,
    friction: FrictionParams,
    inertia: float,
    *,
    ripple: Any = None,
) -> PreslidingFit:
    """Fit ``bristle_stiffness`` and ``bristle_damping`` to presliding runs.

    Parameters
    ----------
    data : PreslidingData
        The slow-sine and square-wave runs (:func:`presliding_experiments`),
        each from rest, below the breakaway.
    friction : FrictionParams
        The joint's identified static friction (``Fc + Fs`` sets the
        presliding bound; ``B`` and the Stribeck curve enter the model).
    inertia : float
        The joint's identified inertia ``M`` [kg m^2].
    ripple : RippleFit, optional
        The identified position ripple, removed at the measured positions.

    Raises
    ------
    ValueError
        No presliding (the joint never left its count: a static-friction
        joint, or a stiffness beyond what the encoder resolves), an
        excursion under ``MIN_EXCURSION_COUNTS`` counts, or one beyond
        the presliding bound (the joint slid: the torque reached breakaway).
    """
    from encoder_ctrl.identify._common import least_squares

    name = "fit_presliding"
    if not isinstance(data, PreslidingData):
        raise TypeError(f"{name}: data must be PreslidingData, got {type(data).__name__}")
    if not isinstance(friction, FrictionParams):
        raise TypeError(
            f"{name}: friction must be FrictionParams (a FrictionFit's .params), "
            f"got {type(friction).__name__}"
        )
    inertia = check_real(inertia, name, "inertia", low=0.0, low_open=True, unit="kg m^2")
    g0 = float(friction.coulomb + friction.static)
    if not g0 > 0:
        raise ValueError(f"{name}: the static friction has no breakaway (Fc + Fs = {g0:g} N m)")
    R, T = data.resolution, data.period
    sine = _runs(data.sine_torque, data.sine_position, "sine")
    square = _runs(data.square_torque, data.square_position, "square")
    excursion = float(np.median([np.ptp(q) for _, q in sine])) / R
    if excursion == 0:
        raise ValueError(
            f"{name}: no presliding: the joint never left its count under torques up to "
            f"{max(float(np.max(np.abs(t))) for t, _ in sine):.4g} N m (below the breakaway "
            f"{g0:.4g} N m). A static-friction joint stays exactly at rest there; a LuGre joint "
            f"this stiff (sigma0 above {g0 / R:.3g} N m/rad) deflects by less than one count"
        )
    if excursion < MIN_EXCURSION_COUNTS:
        raise ValueError(
            f"{name}: the presliding excursion is {excursion:.2g} counts peak to peak, under "
            f"{MIN_EXCURSION_COUNTS:g}: the encoder does not resolve the bristles (sigma0 of "
            f"about {2 * g0 * PRESLIDING_AMPLITUDE / (excursion * R):.3g} N m/rad or more); "
            "a finer encoder or a larger torque amplitude is needed"
        )
    # Stiffness: q = q_j + shape / sigma0, linear in (1 / sigma0, q_j).
    rows, ys, shapes = [], [], []
    for j, (tau, q) in enumerate(sine):
        net = tau - _ripple_torque(q, ripple)
        if np.any(np.abs(net) >= g0):
            raise ValueError(
                f"{name}: sine run {j} reaches {float(np.max(np.abs(net))):.4g} N m, at or "
                f"beyond the breakaway Fc + Fs = {g0:.4g} N m: not presliding"
            )
        shape = hysteresis_shape(net, g0)
        shapes.append(shape)
        ys.append(q)
        rows.append(j)
    n = len(sine)
    a = np.zeros((sum(y.size for y in ys), n + 1))
    start = 0
    for j, shape in enumerate(shapes):
        a[start : start + shape.size, 0] = shape
        a[start : start + shape.size, 1 + j] = 1.0
        start += shape.size
    y = np.concatenate(ys)
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    resid = y - a @ coef
    if not coef[0] > 0:
        raise ValueError(f"{name}: the sine runs show no compliance (fitted 1/sigma0 <= 0)")
    sigma0 = 1.0 / float(coef[0])
    s2 = float(resid @ resid) / max(y.size - coef.size, 1)
    cov = s2 * np.linalg.pinv(a.T @ a)
    stiff_err = float(np.sqrt(cov[0, 0])) * sigma0**2
    widest = 2 * g0 / sigma0 / R
    if excursion > MAX_EXCURSION_RATIO * widest:
        raise ValueError(
            f"{name}: the excursion of {excursion:.3g} counts exceeds the presliding bound "
            f"2 (Fc + Fs) / sigma0 = {widest:.3g} counts: the joint slid"
        )
    # Damping: output error of the model joint over the square-wave runs.
    model = _Model(friction, inertia, ripple, sigma0, T)
    critical = 2 * np.sqrt(sigma0 * inertia)

    def residuals(x: Array) -> Array:
        sigma1 = float(np.exp(x[0]))
        out = []
        for tau, q in square:
            sim = model.positions(tau, float(q[0]) + R / 2, sigma1)
            d = q - sim
            out.append((d - np.mean(d)) / R)
        return np.concatenate(out)

    lo, hi = np.log(np.array(ZETA_RANGE) * critical)
    grid = np.linspace(lo, hi, 13)
    costs = [float(np.sum(residuals(np.array([g])) ** 2)) for g in grid]
    x0 = grid[int(np.argmin(costs))]
    sol = least_squares(residuals, [x0], bounds=([lo], [hi]), diff_step=1e-4)
    sigma1 = float(np.exp(sol.x[0]))
    r = sol.fun
    jm = sol.jac
    s2q = float(r @ r) / max(r.size - 1, 1)
    damp_err = float(np.sqrt(s2q / max(float(jm[:, 0] @ jm[:, 0]), 1e-300))) * sigma1
    return PreslidingFit(
        bristle_stiffness=sigma0,
        bristle_damping=sigma1,
        stiffness_stderr=stiff_err,
        damping_stderr=damp_err,
        excursion_counts=excursion,
        sine_residual_rms=float(np.sqrt(np.mean(resid**2))),
        square_residual_rms=float(np.sqrt(np.mean(r**2))) * R,
        natural_frequency_hz=float(np.sqrt(sigma0 / inertia) / (2 * np.pi)),
        damping_ratio=(sigma1 + friction.viscous) / critical,
        n_runs=n,
    )


class _Model:
    """The model joint of the damping fit: the library's LuGre plant with the
    identified inertia, static friction and ripple."""

    def __init__(
        self, friction: FrictionParams, inertia: float, ripple: Any, sigma0: float, period: float
    ) -> None:
        from encoder_ctrl.simulation import FrictionConfig, PlantConfig

        self.period = period
        self.ripple = ripple
        self.sigma0 = sigma0
        self.friction = friction
        self.plant = PlantConfig(
            inertia=inertia,
            friction=FrictionConfig(
                kind="lugre",
                viscous=friction.viscous,
                coulomb=friction.coulomb,
                static=friction.static,
                stribeck=friction.stribeck,
                bristle_stiffness=sigma0,
            ),
            ripple_amplitude=0.0 if ripple is None else float(ripple.amplitude),
            ripple_period=1e-3 if ripple is None else float(ripple.period),
            ripple_phase=0.0 if ripple is None else float(ripple.phase),
        )

    def positions(self, torque: Array, start: float, sigma1: float) -> Array:
        """Positions at the start of each period, from rest settled under ``torque[0]``."""
        from encoder_ctrl.plant import Plant

        cfg = self.plant.replace(
            friction=self.plant.friction.replace(bristle_damping=sigma1), position=start
        )
        plant = Plant.from_config(cfg)
        rest = float(torque[0] - _ripple_torque(np.array([start]), self.ripple)[0]) / self.sigma0
        plant.set_state(start, 0.0, rest)
        pos, _ = plant.simulate(torque, self.period)
        return np.concatenate([[start], pos[:-1]])


def presliding_experiments(
    config: SimConfig,
    breakaway: float,
    *,
    runs: int = PRESLIDING_RUNS,
    torque_noise: float = 0.0,
    seed: int = 0,
) -> PreslidingData:
    """Run the slow sine and the square wave of amplitude
    ``PRESLIDING_AMPLITUDE * breakaway`` on ``config``'s plant from ``runs``
    rest positions (spread over a ripple period and, by ``k / runs`` of a
    count, over a count), each after ``SETTLE_S`` at zero torque.

    ``torque_noise`` [N m]: Gaussian noise (seeded by ``seed``) added to the
    torque the plant receives each period; the data carry the commanded
    torque (the drive's torque differs from its command).
    """
    from encoder_ctrl.encoder import Encoder
    from encoder_ctrl.plant import Plant
    from encoder_ctrl.simulation import SimConfig

    name = "presliding_experiments"
    if not isinstance(config, SimConfig):
        raise TypeError(f"{name}: config must be a SimConfig, got {type(config).__name__}")
    breakaway = check_real(breakaway, name, "breakaway", low=0.0, low_open=True, unit="N m")
    runs = check_int(runs, name, "runs", low=1, high=1000)
    torque_noise = check_real(torque_noise, name, "torque_noise", low=0.0, unit="N m")
    T = float(config.period)
    enc = Encoder.from_config(config.encoder, seed=config.seed)
    R = enc.resolution
    amp = PRESLIDING_AMPLITUDE * breakaway
    settle = np.zeros(int(round(SETTLE_S / T)))
    n_sine = int(round(SINE_CYCLES / SINE_HZ / T))
    sine = np.concatenate([settle, amp * np.sin(2 * np.pi * SINE_HZ * T * np.arange(n_sine))])
    hold = int(round(SQUARE_HOLD_S / T))
    square = np.concatenate(
        [settle, np.tile(np.concatenate([np.full(hold, amp), np.full(hold, -amp)]), SQUARE_CYCLES)]
    )
    ripple = float(config.plant.ripple_period)
    rng = np.random.default_rng(seed)
    out: dict[str, list[Array]] = {k: [] for k in ("st", "sq", "qt", "qq")}
    for k in range(runs):
        q0 = (np.floor(k * ripple / runs / R) + (k + 0.5) / runs) * R
        for tau, tk, qk in ((sine, "st", "sq"), (square, "qt", "qq")):
            plant = Plant.from_config(config.plant.replace(position=q0, velocity=0.0))
            applied = tau + rng.normal(0.0, torque_noise, tau.size) if torque_noise else tau
            pos, _ = plant.simulate(applied, T)
            q = np.concatenate([[q0], pos[:-1]])
            out[tk].append(tau.copy())
            out[qk].append((enc.counts(q) * R).astype(np.float64))
    return PreslidingData(
        sine_torque=out["st"],
        sine_position=out["sq"],
        square_torque=out["qt"],
        square_position=out["qq"],
        period=T,
        resolution=R,
    )
