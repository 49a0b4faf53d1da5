"""The identification experiments, run on the simulated joint.

Every experiment uses the loop's own ``Plant``, encoder and estimator (from
one :class:`SimConfig`), so the data carry the counts' quantisation and the
estimator's delay; every run is one call into the Rust core.

* Breakaway: open-loop torque ramps from rest at four positions a quarter of
  a ripple period apart (their ripple cancels in the mean), each direction.
  The ramp's ceiling is the controller's torque limit, or, without one, a
  doubling ramp first finds the scale of the friction.
* Speeds: in rad/s, from the joint. The slowest gives
  ``MIN_COUNTS`` counts over one averaging time; the fastest is the
  steady speed an open-loop torque of ``TORQUE_FRACTION`` of the torque
  limit reaches (without a limit, ``BREAKAWAY_MULTIPLE`` times the
  breakaway torque), at most a quarter turn per sample.
* Ripple scan: two slow constant speeds in each direction under a stiff PD
  velocity loop; torque against the encoder position.
* Constant velocity: log-spaced speeds in both directions under a PD loop on
  a ramp reference, with the configuration's estimator in the loop and the
  controller's torque limit; once settled, the mean torque and the mean
  velocity of the counts over a whole number of ripple periods. At some
  speeds a loop stick-slips (the Stribeck slope is negative and the
  estimate late); each speed tries the gains in turn and keeps the first
  smooth run (mean within 3 % of the command, and the velocity of the counts
  over windows of ``WINDOW_COUNTS`` counts within 20 % of it), else it
  is dropped.
* Inertia: open-loop torque steps (+-25 %) from steady sliding at a fast
  measured speed, each direction.

A speed at which the configuration's estimator, fed the counts of an ideal
constant speed, is off by more than 5 % on average or spreads by more than
50 % is reported (``IdentificationWarning``): the loop there runs on a coarse
estimate.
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

__all__ = [
    "IdentificationData",
    "count_velocity",
    "default_speeds",
    "fastest_speed",
    "friction_scale",
    "plant_of",
    "run_experiments",
    "unmeasurable_speeds",
]

#: Gains ``lambda`` [1/s] of the PD velocity loop, tried in turn at each speed.
LOOP_GAINS = (30.0, 100.0, 15.0, 60.0)
#: The shorter experiments of ``run_experiments(quick=True)``.
QUICK_SPEEDS, QUICK_MEASURE_S, QUICK_SCAN_S = 8, 0.3, 1.0
#: A run is smooth when the mean velocity is within this of the command ...
SMOOTH_MEAN = 0.03
#: ... and the velocity of the counts over windows of ``WINDOW_COUNTS``
#: counts stays within this fraction of it (standard deviation).
SMOOTH_SPREAD = 0.2
#: ... and the torque's standard deviation within this fraction of its mean
#: (a loop oscillating faster than the windows shows there), plus the
#: ripple's own ``w / sqrt 2`` when one was detected.
SMOOTH_TORQUE = 0.3
#: Gains of the ripple scan's loop, tried in turn (the first with a smooth torque).
SCAN_GAINS = (100.0, 30.0, 60.0, 15.0)
#: ... and, at speeds of fewer than a count per sample, the intervals between
#: the count's changes regular (coefficient of variation at most this: a
#: joint that sticks and slips changes its count in bursts), with no
#: reversals (changes at most 10 % more than the counts travelled).
SMOOTH_EDGES = 0.4
#: Counts per window of the smoothness check (quantisation ~2 % of the speed).
WINDOW_COUNTS = 16
#: Most speeds of ``n_speeds``.
MAX_SPEEDS = 1000
#: Longest settling, averaging or scan time of one run [s].
MAX_EXPERIMENT_S = 3600.0
#: Fastest speed, as a fraction of a revolution per sample: beyond a quarter
#: turn per sample the encoder's counts alias (and the loop cannot follow).
MAX_TURN_PER_SAMPLE = 0.25
#: The default slowest speed gives this many counts over one averaging time.
MIN_COUNTS = 25
#: The default fastest speed is the one an open-loop torque of this fraction
#: of the controller's torque limit holds ...
TORQUE_FRACTION = 0.5
#: ... or, without a torque limit, of this multiple of the breakaway torque.
BREAKAWAY_MULTIPLE = 3.0
#: The estimator check: a speed is unmeasurable when the configuration's
#: estimator, on the counts of an ideal constant speed, is off on average by
#: more than ``ESTIMATE_MEAN`` or spreads by more than ``ESTIMATE_SPREAD``.
ESTIMATE_MEAN, ESTIMATE_SPREAD = 0.05, 0.5
#: The ripple scan's speeds, in counts per sample, capped at this fraction of
#: the fastest speed.
SCAN_CPS = (0.5, 0.35)


@dc.dataclass(frozen=True)
class IdentificationData:
    """What the experiments measured (SI units throughout).

    ``velocity``/``torque``: per smooth constant-velocity run, the mean
    estimated velocity [rad/s] and mean torque [N m]; ``command`` the
    commanded velocities of all runs and ``smooth`` which were kept;
    ``breakaway`` signed breakaway torques and ``breakaway_start`` the
    torques at which the same ramps first moved the joint by a count
    (:attr:`creep`); ``ripple_*`` the scan samples;
    ``step_position``/``step_torque`` the torque-step runs (encoder positions);
    ``truth`` the simulated plant's values, for comparison only; ``ripple``
    the fit of the scan that set the averaging windows (None if it failed);
    ``presliding`` the torque experiments at rest of
    ``presliding_experiments`` (None
    when not run);
    ``unmeasurable`` the commanded speeds the loop's estimator does not
    measure (``unmeasurable_speeds``).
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
    unmeasurable: Array = dc.field(default_factory=lambda: np.empty(0))
    breakaway_start: Array = dc.field(default_factory=lambda: np.empty(0))

    @property
    def creep(self) -> bool:
        """Whether the breakaway ramps show presliding creep: on most of them
        the joint left its count at a torque below ``CREEP_FRACTION`` of the
        breakaway torque found on the same ramp. A static friction map holds
        the joint exactly still up to its breakaway (the first count change
        is the breakaway); a joint with dynamic friction (LuGre) deflects
        and creeps from the first torque on, and its breakaway on a ramp
        falls with the ramp's rate, so its ramp breakaway is no sample of the
        static map's ``Fc + Fs``."""
        start = np.abs(self.breakaway_start)
        brk = np.abs(self.breakaway)
        if start.size != brk.size:
            return False
        ok = np.isfinite(start) & np.isfinite(brk)
        if not np.any(ok):
            return False
        early = start[ok] < CREEP_FRACTION * brk[ok]
        return bool(2 * np.count_nonzero(early) > early.size)

    @property
    def fit_breakaway(self) -> Array:
        """The breakaway torques the friction fit takes as samples of
        ``Fc + Fs``: all of ``breakaway``, none when the ramps show
        presliding creep (:attr:`creep`)."""
        return np.empty(0) if self.creep else self.breakaway

    @property
    def breakaway_note(self) -> str:
        """Why the breakaway torques are left out of the fit ("" if they are not)."""
        if not self.creep:
            return ""
        start = np.abs(self.breakaway_start[np.isfinite(self.breakaway_start)])
        brk = np.abs(self.breakaway[np.isfinite(self.breakaway)])
        return (
            f"breakaway torques left out of the friction fit: the ramps show presliding creep "
            f"(the joint left its count at {np.median(start):.3g} N m, its breakaway at "
            f"{np.median(brk):.4g} N m on the same ramps: dynamic friction, whose ramp "
            "breakaway falls with the ramp's rate)"
        )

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


def _torque_limit(config: SimConfig) -> float | None:
    limit = config.controller.torque_limit
    return None if limit is None else float(limit)


def _loop(config: SimConfig, velocity: float, gain: float) -> Simulation:
    """The PD velocity loop on a ramp, the joint already sliding at ``velocity``
    (the configuration's estimator in the loop, its torque limit)."""
    cfg = config.replace(
        plant=config.plant.replace(position=0.0, velocity=velocity),
        controller=ControllerConfig(
            kind="pd",
            inertia=config.controller.inertia,
            error_pole=gain,
            torque_limit=_torque_limit(config),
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


def count_velocity(count: Any, resolution: float, period: float) -> tuple[float, float]:
    """Mean velocity of a run's counts [rad/s] and the relative spread of the
    velocity over windows of ``WINDOW_COUNTS`` counts (``inf`` when the
    run moves by fewer counts than two windows)."""
    c = np.asarray(count, dtype=np.float64)
    n = c.size
    if n < 2:
        return 0.0, float("inf")
    mean = float((c[-1] - c[0]) * resolution / ((n - 1) * period))
    travelled = abs(c[-1] - c[0])
    if mean == 0 or travelled < 2 * WINDOW_COUNTS:
        return mean, float("inf")
    w = max(int(round((n - 1) * WINDOW_COUNTS / travelled)), 1)
    local = (c[w:] - c[:-w]) * resolution / (w * period)
    return mean, float(np.std(local) / abs(mean))


def _regular_edges(count: Any) -> bool:
    c = np.asarray(count, dtype=np.int64)
    edges = np.flatnonzero(np.diff(c) != 0)
    travelled = abs(int(c[-1] - c[0])) if c.size else 0
    if edges.size > 1.1 * travelled + 2:
        return False
    gaps = np.diff(edges)
    if gaps.size < 3 or float(np.mean(gaps)) < 2:
        return True  # a count or more per sample: the windows judge
    return float(np.std(gaps) / np.mean(gaps)) <= SMOOTH_EDGES


def _smooth_torque(torque: Array, ripple_amplitude: float) -> bool:
    spread = float(np.std(torque))
    allowed = SMOOTH_TORQUE * abs(float(np.mean(torque))) + ripple_amplitude / np.sqrt(2)
    return bool(spread <= allowed)


def _constant_velocity(
    config: SimConfig,
    v: float,
    ripple: float | None,
    settle_s: float,
    measure_s: float,
    ripple_amplitude: float = 0.0,
) -> tuple[float, float, float, bool]:
    """Mean velocity of the counts, mean torque, gain used and smoothness at ``v``."""
    T = config.period
    R = 2 * np.pi / config.encoder.pulses_per_rev
    best: tuple[float, float, float, bool] | None = None
    for gain in LOOP_GAINS:
        sim = _loop(config, v, gain)
        sim.run(steps=max(int(round(settle_s / T)), int(8 / gain / T)), record="none")
        r = sim.run(steps=_window_steps(v, T, ripple, measure_s))
        mean, spread = count_velocity(r.count, R, T)
        smooth = (
            abs(mean / v - 1) <= SMOOTH_MEAN
            and spread <= SMOOTH_SPREAD
            and _regular_edges(r.count)
            and _smooth_torque(r.torque, ripple_amplitude)
        )
        best = (mean, float(np.mean(r.torque)), gain, smooth)
        if smooth:
            break
    assert best is not None
    return best


def _ripple_scan(
    config: SimConfig, seconds: float, cap: float | None = None
) -> tuple[Array, Array, Array]:
    """Encoder position, torque and commanded velocity, settled, at 0.5 and
    0.35 counts per sample in each direction (scaled down to at most ``cap``
    [rad/s]), the same distance each."""
    T, R = config.period, 2 * np.pi / config.encoder.pulses_per_rev
    qs, taus, vs = [], [], []
    top = MAX_TURN_PER_SAMPLE * config.encoder.pulses_per_rev if cap is None else cap * T / R
    for cps in (*SCAN_CPS, *(-c for c in SCAN_CPS)):
        v = float(np.sign(cps) * min(abs(cps), top * abs(cps) / SCAN_CPS[0])) * R / T
        for gain in SCAN_GAINS:
            sim = _loop(config, v, gain)
            sim.run(steps=int(0.5 / T), record="none")
            r = sim.run(steps=int(round(seconds * 0.5 / abs(v * T / R) / T)))
            if _smooth_torque(r.torque, 0.0):
                break
        qs.append(r.count * R)
        taus.append(r.torque)
        vs.append(np.full(len(r.torque), v))
    return np.concatenate(qs), np.concatenate(taus), np.concatenate(vs)


def _encoder(config: SimConfig) -> Encoder:
    """The loop's encoder, built from its section with the configuration's seed."""
    return Encoder.from_config(config.encoder, seed=config.seed)


def _slip_counts(config: SimConfig) -> int:
    """Counts the joint must leave its start by to have broken away: 1 for a
    static friction map; for LuGre friction one more than its presliding,
    the bristles' largest elastic deflection ``(Fc + Fs) / sigma0``, so that
    presliding is not read as a breakaway."""
    friction = config.plant.friction
    if getattr(friction, "kind", "static") != "lugre":
        return 1
    bound = (friction.coulomb + friction.static) / friction.bristle_stiffness
    return int(np.ceil(bound / _encoder(config).resolution)) + 1


def _breakaway(config: SimConfig, ripple: float | None, scale: float) -> Array:
    """The signed breakaway torques of :func:`_breakaway_ramps`."""
    return _breakaway_ramps(config, ripple, scale)[0]


def _breakaway_ramps(config: SimConfig, ripple: float | None, scale: float) -> tuple[Array, Array]:
    """Signed breakaway torques from four positions in each direction (NaN: none),
    on ramps at ``scale / 20`` per second up to ``BREAKAWAY_TOP * scale`` (at
    most the torque limit): ``scale`` is a first breakaway torque
    (``friction_scale``), so the ramp takes ~20 s to it; and the signed
    torques at which the same ramps first changed the count (NaN: never)."""
    T = config.period
    enc = _encoder(config)
    R = enc.resolution
    top = BREAKAWAY_TOP * scale
    limit = _torque_limit(config)
    if limit is not None:
        top = min(top, limit)
    rate = scale / 20.0
    slip = _slip_counts(config)
    n = max(int(round(top / rate / T)), 1)
    ramp = rate * T * np.arange(1, n + 1)
    spacing = (ripple or 0.0) / 4
    out, start = [], []
    for sign in (1.0, -1.0):
        for i in range(4):
            q0 = (i * spacing // R + 0.5) * R
            plant = plant_of(config, position=q0)
            pos, _ = plant.simulate(sign * ramp, T)
            counts = enc.counts(pos)
            out.append(sign * _breakaway_torque(counts, enc.count(q0), ramp, slip))  # type: ignore[arg-type]
            moved = np.flatnonzero(np.asarray(counts) != enc.count(q0))
            start.append(sign * float(ramp[moved[0]]) if moved.size else float("nan"))
    return np.array(out), np.array(start)


def _breakaway_torque(counts: Any, c0: int, ramp: Array, slip: int = 1) -> float:
    """The ramp's torque when the joint broke away from the centre of count
    ``c0`` (NaN if it never moved): the first count change comes late, the
    joint creeping off with an acceleration growing linearly in time, so its
    distance grows as ``(t - t0)^3``; ``t0`` is extrapolated from the times
    of the first two changes (half a count and one and a half from the
    start). A faster start (friction falling with speed) makes the second
    come sooner and the correction smaller, never beyond the first change.
    ``slip``: the counts off the start that count as moving (beyond a LuGre
    joint's presliding, :func:`_slip_counts`)."""
    off = np.abs(np.asarray(counts, dtype=np.int64) - c0) - (slip - 1)
    first = np.flatnonzero(off >= 1)
    if not first.size:
        return float("nan")
    i1 = int(first[0])
    second = np.flatnonzero(off >= 2)
    if not second.size:
        return float(ramp[i1])
    i2 = int(second[0])
    r1, r2 = 0.5 ** (1 / 3), 1.5 ** (1 / 3)
    alpha = (i2 - i1) / (r2 - r1)
    i0 = min(max(i1 - alpha * r1, 0.0), float(i1))
    return float(np.interp(i0, np.arange(ramp.size), ramp))


#: The ramps show presliding creep (``IdentificationData.creep``) when the
#: joint first changes its count below this fraction of its breakaway torque.
CREEP_FRACTION = 0.5
#: The breakaway ramps go up to this multiple of the first breakaway torque
#: (the ripple and the direction change it by less).
BREAKAWAY_TOP = 1.25
#: The doubling ramp that finds the friction's scale: from this torque [N m] ...
SCALE_START = 1e-6
#: ... doubling every this many seconds ...
SCALE_DOUBLING_S = 0.25
#: ... up to this torque [N m].
SCALE_CEILING = 1e6


def friction_scale(config: SimConfig) -> float:
    """The torque [N m] at which the joint first moves (one count; beyond its
    presliding for LuGre friction, :func:`_slip_counts`) on an open-loop ramp
    from rest: up to the controller's torque limit if it has one, else
    doubling from ``SCALE_START``. ``ValueError`` if it never moves."""
    T = config.period
    enc = _encoder(config)
    q0 = 0.5 * enc.resolution
    limit = _torque_limit(config)
    plant = plant_of(config, position=q0)
    c0 = enc.count(q0)
    slip = _slip_counts(config)
    if limit is not None:
        ramp = limit * np.linspace(0.0, 1.0, max(int(round(5.0 / T)), 2))[1:]
        pos, _ = plant.simulate(ramp, T)
        moved = np.flatnonzero(np.abs(enc.counts(pos) - c0) >= slip)
    else:
        # One doubling at a time, stopping at the first that moves the joint.
        per = max(int(round(SCALE_DOUBLING_S / T)), 1)
        k = np.arange(1, per + 1) / per
        moved = np.empty(0, dtype=np.int64)
        torque = SCALE_START
        while torque < SCALE_CEILING:
            ramp = torque * 2.0**k
            pos, _ = plant.simulate(ramp, T)
            moved = np.flatnonzero(np.abs(enc.counts(pos) - c0) >= slip)
            if moved.size:
                break
            torque *= 2.0
    if not moved.size:
        where = f"the torque limit {limit:g} N m" if limit is not None else f"{ramp[-1]:.3g} N m"
        raise ValueError(
            f"run_experiments: the joint does not move on a torque ramp up to {where}: its "
            "breakaway torque is above it (controller.torque_limit below the plant's "
            "static friction?)"
        )
    return float(ramp[moved[0]])


def fastest_speed(config: SimConfig, torque: float, seconds: float = 3.0) -> float:
    """The speed [rad/s] an open-loop constant ``torque`` reaches from rest in
    ``seconds`` (measured from the counts over the last tenth), at most a
    quarter turn per sample."""
    T = config.period
    enc = _encoder(config)
    cap = MAX_TURN_PER_SAMPLE * 2 * np.pi / T
    n = max(int(round(seconds / T)), 20)
    pos, _ = plant_of(config).simulate(np.full(n, torque), T)
    c = enc.counts(pos)
    tail = max(n // 10, 2)
    v = float((c[-1] - c[-tail]) * enc.resolution / ((tail - 1) * T))
    return float(min(abs(v), cap))


def default_speeds(
    config: SimConfig,
    n_speeds: int,
    measure_s: float,
    *,
    min_speed: float | None = None,
    max_speed: float | None = None,
    scale: float,
) -> Array:
    """The default ladder: ``n_speeds`` log-spaced speeds [rad/s] from
    ``min_speed`` (default ``MIN_COUNTS`` counts over ``measure_s``) to
    ``max_speed`` (default ``fastest_speed`` at ``TORQUE_FRACTION`` of
    the torque limit, or ``BREAKAWAY_MULTIPLE`` times ``scale``)."""
    T, R = config.period, 2 * np.pi / config.encoder.pulses_per_rev
    cap = MAX_TURN_PER_SAMPLE * 2 * np.pi / T
    lo = MIN_COUNTS * R / measure_s if min_speed is None else min_speed
    if max_speed is None:
        limit = _torque_limit(config)
        if limit is not None:
            torque = TORQUE_FRACTION * limit
        else:
            torque = BREAKAWAY_MULTIPLE * scale
        hi = fastest_speed(config, torque)
    else:
        hi = max_speed
    hi = min(hi, cap)
    if not hi > lo:
        raise ValueError(
            f"run_experiments: the fastest speed {hi:.4g} rad/s is not above the slowest "
            f"{lo:.4g} rad/s (the torque available barely moves the joint, or min_speed is "
            "too high): give speeds= or min_speed= explicitly"
        )
    return np.geomspace(lo, hi, n_speeds)


def unmeasurable_speeds(config: SimConfig, speeds: Array, seconds: float) -> Array:
    """The speeds [rad/s] the configuration's estimator does not measure: fed
    the counts of an ideal constant speed over ``seconds`` (after as long
    again to fill its window), its estimate is off on average by more than
    ``ESTIMATE_MEAN`` or spreads by more than ``ESTIMATE_SPREAD``."""
    from encoder_ctrl.estimators import estimator_from_config

    T = config.period
    enc = _encoder(config)
    R = enc.resolution
    bad = []
    n = max(int(round(seconds / T)), 10)
    for v in speeds:
        est = estimator_from_config(config.estimator, resolution=R, period=T)
        t = T * np.arange(2 * n)
        counts = enc.counts(0.5 * R + abs(float(v)) * t)
        ve = np.asarray(est.process(counts).velocity)[n:]
        mean = float(np.mean(ve))
        if abs(mean / abs(v) - 1) > ESTIMATE_MEAN or float(np.std(ve)) > ESTIMATE_SPREAD * abs(v):
            bad.append(float(v))
    return np.array(bad)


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


def _check_speeds(v: Array, fastest: float) -> None:
    if v.ndim != 1 or v.size == 0 or not np.all(np.isfinite(v) & (v > 0) & (v <= fastest)):
        raise ValueError(
            f"run_experiments: speeds must be a list of speeds in (0, {fastest:.6g}] rad/s "
            f"(a quarter turn per sample at this period), got "
            f"{np.array2string(v, threshold=8)}"
        )


def _speeds_arg(value: Any, name: str) -> Array:
    if isinstance(value, (str, bytes)):
        raise TypeError(f"run_experiments: {name} must be numbers (rad/s), got {value!r}")
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"run_experiments: {name} must be numbers (rad/s), got dtype {arr.dtype}")
    return arr.astype(float)


@_quiet_windows
def run_experiments(
    config_or_plant: SimConfig | Plant | None = None,
    *,
    speeds: Any = None,
    n_speeds: int = 12,
    min_speed: float | None = None,
    max_speed: float | None = None,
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
        The joint (plant, encoder, estimator, period, the controller's torque
        limit). A bare ``Plant`` gets the paper's encoder, estimator and
        period. Default: the paper preset.
    speeds : array_like of float, optional
        Constant speeds [rad/s] (each run in both directions). Default:
        ``n_speeds`` log-spaced from ``min_speed`` to ``max_speed``.
    min_speed : float, optional
        Slowest default speed [rad/s]; default ``MIN_COUNTS`` counts of the
        encoder over one averaging time ``measure_s``.
    max_speed : float, optional
        Fastest default speed [rad/s]; default the steady speed of an
        open-loop torque of ``TORQUE_FRACTION`` of
        ``controller.torque_limit`` (without a limit,
        ``BREAKAWAY_MULTIPLE`` times the measured breakaway torque), at
        most a quarter turn per sample.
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

    Warns
    -----
    IdentificationWarning
        Speeds the configuration's estimator cannot measure (see
        ``unmeasurable_speeds``): the loop runs on a coarse estimate
        there, and such runs are dropped if they stick-slip.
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
    T = config.period
    friction = config.plant.friction
    if all(getattr(friction, k, 0.0) == 0 for k in ("viscous", "coulomb", "static")):
        raise ValueError(
            f"{name}: the plant has no friction (plant.friction: viscous, coulomb and static "
            "all 0): there is nothing to identify"
        )
    fastest = MAX_TURN_PER_SAMPLE * 2 * np.pi / T
    bounds: dict[str, float | None] = {}
    for label, given in (("min_speed", min_speed), ("max_speed", max_speed)):
        bounds[label] = (
            None
            if given is None
            else check_real(given, name, label, low=0.0, high=fastest, low_open=True, unit="rad/s")
        )
    if speeds is not None:
        if min_speed is not None or max_speed is not None:
            raise ValueError(f"{name}: give speeds, or min_speed/max_speed, not both")
        v_cmd = _speeds_arg(speeds, "speeds")
        _check_speeds(v_cmd, fastest)
    scale = friction_scale(config)
    if speeds is None:
        v_cmd = default_speeds(
            config,
            n_speeds,
            float(measure_s),
            min_speed=bounds["min_speed"],
            max_speed=bounds["max_speed"],
            scale=scale,
        )
    blind = unmeasurable_speeds(config, v_cmd, float(measure_s))
    if blind.size:
        est = config.estimator
        warnings.warn(
            f"{name}: the estimator of the loop (estimator.kind = {est.kind!r}) does not "
            f"measure {blind.size} of the {v_cmd.size} speeds "
            f"({', '.join(f'{v:.3g}' for v in blind)} rad/s): on the counts of an ideal "
            "constant speed its estimate is off by more "
            f"than {100 * ESTIMATE_MEAN:g} % on average or spreads by more than "
            f"{100 * ESTIMATE_SPREAD:g} %. The velocity loop runs on that estimate there (runs "
            "that stick-slip are dropped); a longer window (estimator.max_steps) or a lower "
            "pulse threshold measures slower speeds",
            IdentificationWarning,
            stacklevel=3,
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
    amplitude = rip.amplitude if rip is not None and rip.detected else 0.0
    command = np.concatenate([v_cmd, -v_cmd])
    runs = [
        _constant_velocity(config, float(v), ripple, settle_s, measure_s, amplitude)
        for v in command
    ]
    vel, tq, gains, smooth = (np.array(x) for x in zip(*runs))
    smooth = smooth.astype(bool)
    brk, brk_start = (
        _breakaway_ramps(config, ripple, scale) if breakaway else (np.empty(0), np.empty(0))
    )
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
        unmeasurable=blind,
        breakaway_start=brk_start,
    )
