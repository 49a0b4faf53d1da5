"""The identification experiments, run on the simulated joint.

Every experiment uses the loop's own ``Plant``, encoder and estimator (from
one :class:`SimConfig`), so the data carry the counts' quantisation and the
estimator's delay; every run is one call into the Rust core.

* Ripple scan: two slow constant speeds in each direction under a stiff PD
  velocity loop; torque against the encoder position.
* Constant velocity: log-spaced speeds in both directions under a PD loop on
  a ramp reference; once settled, the mean torque and the mean estimated
  velocity over a whole number of ripple periods. At some speeds a loop
  stick-slips (the Stribeck slope is negative and the estimate late); each
  speed tries the gains in turn and keeps the first smooth run (estimate
  within 3 % of the command, its spread under 20 %), else it is dropped.
* Breakaway: open-loop torque ramps from rest at four positions a quarter of
  a ripple period apart (their ripple cancels in the mean), each direction.
* Inertia: open-loop torque steps (+-25 %) from steady sliding at a fast
  measured speed, each direction.
"""

from __future__ import annotations

import dataclasses as dc
import warnings
from typing import Any

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core
from encoder_ctrl.encoder import Encoder
from encoder_ctrl.identify._common import (
    Array,
    IdentificationWarning,
    check_flag,
    check_int,
    check_real,
)
from encoder_ctrl.identify.dynamics import RippleFit, fit_ripple
from encoder_ctrl.identify.presliding import PreslidingData, presliding_experiments
from encoder_ctrl.plant import Plant
from encoder_ctrl.simulation import (
    ControllerConfig,
    ReferenceConfig,
    SimConfig,
    Simulation,
    WindowAtCapWarning,
)

__all__ = ["IdentificationData", "plant_of", "run_experiments"]

#: Gains ``lambda`` [1/s] of the PD velocity loop, tried in turn at each speed.
LOOP_GAINS = (30.0, 100.0, 15.0, 60.0)
#: The shorter experiments of ``run_experiments(quick=True)``.
QUICK_SPEEDS, QUICK_MEASURE_S, QUICK_SCAN_S = 8, 0.3, 1.0
#: A run is smooth when the mean estimate is within this of the command ...
SMOOTH_MEAN = 0.03
#: ... and the estimate's standard deviation below this fraction of it.
SMOOTH_SPREAD = 0.2
#: Most speeds of ``n_speeds``.
MAX_SPEEDS = 1000
#: Longest settling, averaging or scan time of one run [s].
MAX_EXPERIMENT_S = 3600.0
#: Fastest speed, as a fraction of a revolution per sample: beyond a quarter
#: turn per sample the encoder's counts alias (and the loop cannot follow).
MAX_TURN_PER_SAMPLE = 0.25


@dc.dataclass(frozen=True)
class IdentificationData:
    """What the experiments measured (SI units throughout).

    ``velocity``/``torque``: per smooth constant-velocity run, the mean
    estimated velocity [rad/s] and mean torque [N m]; ``command`` the
    commanded velocities of all runs and ``smooth`` which were kept;
    ``breakaway`` signed breakaway torques; ``ripple_*`` the scan samples;
    ``step_position``/``step_torque`` the torque-step runs (encoder positions);
    ``truth`` the simulated plant's values, for comparison only; ``ripple``
    the fit of the scan that set the averaging windows (None if it failed);
    ``presliding`` the torque experiments at rest of
    :func:`~encoder_ctrl.identify.presliding.presliding_experiments` (None
    when not run).
    """

    config: SimConfig
    velocity: Array
    torque: Array
    command: Array
    smooth: npt.NDArray[np.bool_]
    gains: Array
    breakaway: Array
    ripple_position: Array
    ripple_torque: Array
    ripple_velocity: Array
    step_position: list[Array]
    step_torque: list[Array]
    truth: dict[str, float]
    ripple: RippleFit | None = None
    presliding: PreslidingData | None = None

    @property
    def period(self) -> float:
        return float(self.config.period)

    @property
    def resolution(self) -> float:
        return 2 * np.pi / self.config.encoder.pulses_per_rev

    def fit(self, *, separate: bool = True) -> Any:
        """Fit everything: an :class:`~encoder_ctrl.identify.Identification`."""
        from encoder_ctrl.identify.result import identify

        return identify(self, separate=separate)


def _config_of(config_or_plant: SimConfig | Plant | None) -> SimConfig:
    if config_or_plant is None:
        return SimConfig.paper()
    if isinstance(config_or_plant, SimConfig):
        return config_or_plant
    if isinstance(config_or_plant, _core.Plant):
        return SimConfig.paper().replace(plant=config_or_plant.config())
    raise TypeError(
        "run_experiments: config_or_plant must be a SimConfig or a Plant, "
        f"got {type(config_or_plant).__name__}"
    )


def plant_of(config: SimConfig, *, position: float = 0.0, velocity: float = 0.0) -> Plant:
    """A fresh :class:`Plant` of ``config.plant`` in the given state."""
    return Plant.from_config(config.plant.replace(position=position, velocity=velocity))


def _loop(config: SimConfig, velocity: float, gain: float) -> Simulation:
    """The PD velocity loop on a ramp, the joint already sliding at ``velocity``."""
    cfg = config.replace(
        plant=config.plant.replace(position=0.0, velocity=velocity),
        controller=ControllerConfig(
            kind="pd", inertia=config.controller.inertia, error_pole=gain, torque_limit=None
        ),
        reference=ReferenceConfig(kind="ramp", velocity=velocity, start=0.0),
    )
    return Simulation(cfg)


def _window_steps(velocity: float, period: float, ripple: float | None, seconds: float) -> int:
    """Steps covering at least ``seconds`` and a whole number of ripple periods."""
    if ripple is None:
        return max(int(round(seconds / period)), 1)
    one = ripple / abs(velocity)
    n = max(int(np.ceil(seconds / one)), 1)
    return max(int(round(n * one / period)), 1)


def _constant_velocity(
    config: SimConfig, v: float, ripple: float | None, settle_s: float, measure_s: float
) -> tuple[float, float, float, bool]:
    """Mean estimated velocity, mean torque, gain used and smoothness at ``v``."""
    T = config.period
    best: tuple[float, float, float, bool] | None = None
    for gain in LOOP_GAINS:
        sim = _loop(config, v, gain)
        sim.run(steps=max(int(round(settle_s / T)), int(8 / gain / T)), record="none")
        r = sim.run(steps=_window_steps(v, T, ripple, measure_s))
        ve = r.velocity_estimate
        mean = float(np.mean(ve))
        smooth = abs(mean / v - 1) <= SMOOTH_MEAN and float(np.std(ve)) <= SMOOTH_SPREAD * abs(v)
        best = (mean, float(np.mean(r.torque)), gain, smooth)
        if smooth:
            break
    assert best is not None
    return best


def _ripple_scan(config: SimConfig, seconds: float) -> tuple[Array, Array, Array]:
    """Encoder position, torque and commanded velocity, settled, at 0.5 and
    0.35 counts per sample in each direction, the same distance each."""
    T, R = config.period, 2 * np.pi / config.encoder.pulses_per_rev
    qs, taus, vs = [], [], []
    for cps in (0.5, 0.35, -0.5, -0.35):
        v = cps * R / T
        sim = _loop(config, v, 100.0)
        sim.run(steps=int(0.5 / T), record="none")
        r = sim.run(steps=int(round(seconds * 0.5 / abs(cps) / T)))
        qs.append(r.count * R)
        taus.append(r.torque)
        vs.append(np.full(len(r.torque), v))
    return np.concatenate(qs), np.concatenate(taus), np.concatenate(vs)


def _encoder(config: SimConfig) -> Encoder:
    """The loop's encoder, built from its section with the configuration's seed."""
    return Encoder.from_config(config.encoder, seed=config.seed)


def _breakaway(config: SimConfig, ripple: float | None, peak: float) -> Array:
    """Signed breakaway torques from four positions in each direction (NaN: none)."""
    T = config.period
    enc = _encoder(config)
    R = enc.resolution
    rate = peak / 20.0  # 20 s to the largest torque measured: the bias is ~1e-3 of it
    n = int(round(1.5 * peak / rate / T))
    ramp = rate * T * np.arange(1, n + 1)
    spacing = (ripple or 0.0) / 4
    out = []
    for sign in (1.0, -1.0):
        for i in range(4):
            q0 = (i * spacing // R + 0.5) * R
            plant = plant_of(config, position=q0)
            pos, _ = plant.simulate(sign * ramp, T)
            moved = np.flatnonzero(enc.counts(pos) != enc.count(q0))
            out.append(sign * ramp[moved[0]] if moved.size else np.nan)
    return np.array(out)


def _torque_steps(
    config: SimConfig, velocity: Array, torque: Array, target: float
) -> tuple[list[Array], list[Array]]:
    """Torque steps of +-25 % from steady sliding at the measured speed nearest
    ``target`` in each direction: encoder positions and torques per run."""
    T = config.period
    enc = _encoder(config)
    qs: list[Array] = []
    taus: list[Array] = []
    for sign in (1.0, -1.0):
        sel = np.flatnonzero(np.sign(velocity) == sign)
        if not sel.size:
            continue
        i = sel[np.argmin(np.abs(np.abs(velocity[sel]) - target))]
        v0, tau0 = float(velocity[i]), float(torque[i])
        for step in (0.25, -0.25):
            tau = np.concatenate(
                [np.full(int(0.05 / T), tau0), np.full(int(0.1 / T), tau0 * (1 + step))]
            )
            plant = plant_of(config, velocity=v0)
            pos, _ = plant.simulate(tau, T)
            q = np.concatenate([[0.0], pos[:-1]])
            qs.append((enc.counts(q) * enc.resolution).astype(np.float64))
            taus.append(tau)
    return qs, taus


def _quiet_windows(fn: Any) -> Any:
    """The experiments run slowly on purpose (down to 0.5 counts per sample),
    where the estimator's window sits at its cap: that is the data, not a
    mistake, so ``WindowAtCapWarning`` is not shown for them."""
    import functools

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", WindowAtCapWarning)
            return fn(*args, **kwargs)

    return wrapper


@_quiet_windows
def run_experiments(
    config_or_plant: SimConfig | Plant | None = None,
    *,
    speeds: Any = None,
    n_speeds: int = 12,
    settle_s: float = 0.5,
    measure_s: float = 1.0,
    scan_s: float = 4.0,
    breakaway: bool = True,
    inertia: bool = True,
    quick: bool = False,
    presliding: bool | None = None,
) -> IdentificationData:
    """Run the identification experiments on a simulated joint.

    Parameters
    ----------
    config_or_plant : SimConfig or Plant, optional
        The joint (plant, encoder, estimator, period). A bare ``Plant`` gets
        the paper's encoder, estimator and period. Default: the paper preset.
    speeds : array_like of float, optional
        Constant speeds in counts per sample (each run in both directions);
        default ``n_speeds`` log-spaced from 0.5 to 100.
    settle_s, measure_s : float
        Settling time and least averaging time of each constant-velocity run [s].
    scan_s : float
        Length of the ripple scan at 0.5 counts per sample, each direction [s]
        (the scan at 0.35 covers the same distance).
    breakaway, inertia : bool
        Run the breakaway ramps and the torque steps.
    quick : bool
        Shorter experiments (``QUICK_*``: 8 speeds, 0.3 s averages, 1 s scans)
        for tests and a first look; the explicit arguments above are ignored.
    presliding : bool, optional
        Run the presliding experiments (torques at half the slowest run's
        friction torque, from rest: the LuGre bristles' stiffness and
        damping). Default: when the plant's friction is of kind ``"lugre"``.
    """
    name = "run_experiments"
    for flag, value in (("breakaway", breakaway), ("inertia", inertia), ("quick", quick)):
        check_flag(value, name, flag)
    if presliding is not None:
        check_flag(presliding, name, "presliding")
    n_speeds = check_int(n_speeds, name, "n_speeds", low=2, high=MAX_SPEEDS)
    settle_s = check_real(settle_s, name, "settle_s", low=0.0, high=MAX_EXPERIMENT_S, unit="s")
    for label, seconds in (("measure_s", measure_s), ("scan_s", scan_s)):
        check_real(seconds, name, label, low=0.0, high=MAX_EXPERIMENT_S, low_open=True, unit="s")
    if quick:
        n_speeds, measure_s, scan_s = QUICK_SPEEDS, QUICK_MEASURE_S, QUICK_SCAN_S
    config = _config_of(config_or_plant)
    T, R = config.period, 2 * np.pi / config.encoder.pulses_per_rev
    friction = config.plant.friction
    if all(getattr(friction, k, 0.0) == 0 for k in ("viscous", "coulomb", "static")):
        raise ValueError(
            f"{name}: the plant has no friction (plant.friction: viscous, coulomb and static "
            "all 0): there is nothing to identify"
        )
    fastest = MAX_TURN_PER_SAMPLE * config.encoder.pulses_per_rev
    if speeds is None:
        cps = np.geomspace(0.5, 100.0, n_speeds)
    else:
        if isinstance(speeds, (str, bytes)):
            raise TypeError(f"{name}: speeds must be numbers (counts per sample), got {speeds!r}")
        cps = np.asarray(speeds)
        if cps.dtype.kind not in "fiu":
            raise TypeError(
                f"{name}: speeds must be numbers (counts per sample), got dtype {cps.dtype}"
            )
        cps = cps.astype(float)
    if (
        cps.ndim != 1
        or cps.size == 0
        or not np.all(np.isfinite(cps) & (cps > 0) & (cps <= fastest))
    ):
        raise ValueError(
            f"{name}: speeds must be a list of counts per sample in (0, {fastest:g}] "
            f"(a quarter turn per sample of this encoder), got {np.array2string(cps, threshold=8)}"
        )
    rq, rt, rv = _ripple_scan(config, scan_s)
    rip: RippleFit | None
    try:
        with warnings.catch_warnings():  # identify() says so if it is not detected
            warnings.simplefilter("ignore", IdentificationWarning)
            rip = fit_ripple(rq, rt, rv, max_period=min(float(np.ptp(rq)) / 2, 0.05))
    except ValueError:
        rip = None
    ripple = rip.period if rip is not None and rip.detected else None
    command = np.concatenate([cps, -cps]) * R / T
    runs = [_constant_velocity(config, float(v), ripple, settle_s, measure_s) for v in command]
    vel, tq, gains, smooth = (np.array(x) for x in zip(*runs))
    smooth = smooth.astype(bool)
    peak = float(np.max(np.abs(tq))) if tq.size else 1.0
    brk = _breakaway(config, ripple, peak) if breakaway else np.empty(0)
    fast = float(np.max(np.abs(vel[smooth]))) if np.any(smooth) else 0.0
    steps = _torque_steps(config, vel[smooth], tq[smooth], fast) if inertia and fast else ([], [])
    pre = None
    lugre = getattr(friction, "kind", "static") == "lugre"
    if (lugre if presliding is None else presliding) and np.any(smooth):
        slowest = int(np.argmin(np.abs(vel[smooth])))
        pre = presliding_experiments(config, float(np.abs(tq[smooth][slowest])))
    p = config.plant
    truth = {
        "inertia": p.inertia,
        **{k: float(getattr(p.friction, k)) for k in ("viscous", "coulomb", "static", "stribeck")},
        "ripple_amplitude": float(plant_of(config).ripple_amplitude),
        "ripple_period": p.ripple_period,
        "ripple_phase": p.ripple_phase,
    }
    if lugre:
        built = plant_of(config).config().friction
        truth["bristle_stiffness"] = float(built.bristle_stiffness)
        truth["bristle_damping"] = float(
            built.bristle_damping
            if built.bristle_damping is not None
            else np.sqrt(built.bristle_stiffness * p.inertia)
        )
    return IdentificationData(
        config=config,
        velocity=vel[smooth],
        torque=tq[smooth],
        command=command,
        smooth=smooth,
        gains=gains,
        breakaway=brk,
        ripple_position=rq,
        ripple_torque=rt,
        ripple_velocity=rv,
        step_position=steps[0],
        step_torque=steps[1],
        truth=truth,
        ripple=rip,
        presliding=pre,
    )
