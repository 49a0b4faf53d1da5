"""The whole 1 kHz loop: encoder -> estimator -> controller -> plant.

Timing (SPEC section 6): control step ``k`` at ``t_k = k T`` reads ``c(k)``
from the plant's position, sets ``theta = c(k) R``, estimates ``v``,
evaluates the control law with ``q = theta``, ``qd = v`` against the
reference at ``t_k``, and holds ``tau`` over ``[t_k, t_k + T)`` while the
plant integrates. Everything per step runs in Rust; ``run()`` releases the
GIL and hands the columns to numpy without copies.

Configuration is a tree of frozen dataclasses, one per part, whose defaults
are the paper preset (SPEC section 7, read from the Rust core). Plant and
controller carry their own friction values, so model mismatch is a matter of
configuration. ``SimConfig.to_toml()`` / ``SimConfig.from_toml()`` round-trip
exactly.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple, cast

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core
from encoder_ctrl.controllers import DecompositionController, NominalController, PDController
from encoder_ctrl.encoder import Encoder
from encoder_ctrl.estimators import BackwardDifference, Differentiator, Euler, FixedWindow
from encoder_ctrl.friction import FrictionParams
from encoder_ctrl.plant import FlexibleMode, Plant
from encoder_ctrl.preset import PAPER
from encoder_ctrl.references import CosineReference, RampReference, SampledReference

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "ControllerConfig",
    "EncoderConfig",
    "EstimatorConfig",
    "FlexibleConfig",
    "PlantConfig",
    "ReferenceConfig",
    "SimConfig",
    "SimResult",
    "Simulation",
    "StepRecord",
    "simulate",
]

StepRecord = _core.StepRecord

ESTIMATOR_KINDS = ("backward", "euler", "fixed", "differentiator")
CONTROLLER_KINDS = ("decomposition", "pd", "nominal")
REFERENCE_KINDS = ("cosine", "ramp", "sampled")


@dataclass(frozen=True)
class EncoderConfig:
    """The encoder (SPEC sections 1, 6). Edge errors draw on ``SimConfig.seed``.

    Attributes
    ----------
    pulses_per_rev : int
        ``N``; resolution ``R = 2 pi / N``.
    phase : float
        Offset of edge 0 in counts, in ``[0, 1)``.
    edge_tolerance : float
        Bound of each edge's error in counts, in ``[0, 0.5)`` (Remark 3).
    """

    pulses_per_rev: int = PAPER["pulses_per_rev"]
    phase: float = PAPER["encoder_phase"]
    edge_tolerance: float = PAPER["edge_tolerance"]


@dataclass(frozen=True)
class EstimatorConfig:
    """The velocity estimator.

    Attributes
    ----------
    kind : {"backward", "euler", "fixed", "differentiator"}
        The paper's adaptive backward difference, the one-step difference, a
        fixed ``steps``-step difference, or the drive's filtered derivative.
    min_pulses : int, optional
        ``s`` of the backward difference. With ``rel_accuracy`` also unset,
        the preset's ``s = 100`` (``r = 2 %``).
    rel_accuracy : float, optional
        ``r`` of the backward difference (``s = ceil(2/r)``); exclusive with
        ``min_pulses``.
    max_steps : int
        ``m`` of the backward difference.
    steps : int
        ``n`` of the fixed window.
    cutoff_hz : float
        ``fc`` of the differentiator [Hz].
    """

    kind: str = "backward"
    min_pulses: int | None = None
    rel_accuracy: float | None = None
    max_steps: int = PAPER["max_steps"]
    steps: int = 3
    cutoff_hz: float = PAPER["differentiator_cutoff_hz"]


@dataclass(frozen=True)
class FlexibleConfig:
    """Unmodelled two-mass dynamics (SPEC section 6; see :class:`FlexibleMode`)."""

    link_fraction: float = PAPER["link_fraction"]
    frequency_hz: float = PAPER["flex_frequency_hz"]
    damping_ratio: float = PAPER["flex_damping_ratio"]


@dataclass(frozen=True)
class PlantConfig:
    """The true joint (eq. 13), which may differ from the controller's model.

    Attributes
    ----------
    inertia : float
        ``M`` [kg m^2].
    viscous, coulomb, static, stribeck : float
        True ``B, Fc, Fs, Ft`` (Table 1 by default).
    ripple_amplitude, ripple_period, ripple_phase : float
        Position-dependent friction ``w sin(2 pi q / L + phi) sgn(qd)``
        (preset: ``w = 0.1 N m``, ``L = 1 mrad``).
    substeps : int
        RK4 sub-steps per control period.
    position, velocity : float
        Initial state [rad, rad/s].
    flexible : FlexibleConfig, optional
        The flexible mode; ``None`` for a rigid joint.
    """

    inertia: float = PAPER["inertia"]
    viscous: float = PAPER["viscous_friction"]
    coulomb: float = PAPER["coulomb_friction"]
    static: float = PAPER["static_friction"]
    stribeck: float = PAPER["stribeck"]
    ripple_amplitude: float = PAPER["ripple_amplitude"]
    ripple_period: float = PAPER["ripple_period"]
    ripple_phase: float = PAPER["ripple_phase"]
    substeps: int = PAPER["substeps"]
    position: float = 0.0
    velocity: float = 0.0
    flexible: FlexibleConfig | None = None

    def friction(self) -> FrictionParams:
        return FrictionParams(self.viscous, self.coulomb, self.static, self.stribeck)


@dataclass(frozen=True)
class ControllerConfig:
    """The control law and its model of the joint (section 4, Table 2).

    Attributes
    ----------
    kind : {"decomposition", "pd", "nominal"}
        The paper's law, ``tau = M a`` alone, or ``tau0`` alone.
    inertia, viscous, coulomb, static, stribeck : float
        The controller's nominal model ``M, Bb, Fcb, Fsb, Ftb``.
    error_pole, adaptation_gain, boundary_layer : float
        ``lambda``, ``kappa``, ``eps``.
    param_boundary_layers : tuple of 4 floats
        ``eps_p1..4``.
    nonparametric_bound : float
        ``rho``.
    param_variation_bounds : tuple of 4 floats, optional
        ``rho_1..4``; default 10 % of the nominal magnitudes.
    torque_limit : float, optional
        Clip ``|tau|`` [N m].
    adaptive, robust : bool
        Switch the adaptive / robust parts of the decomposition law.
    """

    kind: str = "decomposition"
    inertia: float = PAPER["inertia"]
    viscous: float = PAPER["viscous_friction"]
    coulomb: float = PAPER["coulomb_friction"]
    static: float = PAPER["static_friction"]
    stribeck: float = PAPER["stribeck"]
    error_pole: float = PAPER["error_pole"]
    adaptation_gain: float = PAPER["adaptation_gain"]
    boundary_layer: float = PAPER["boundary_layer"]
    param_boundary_layers: tuple[float, ...] = tuple(PAPER["param_boundary_layers"])
    nonparametric_bound: float = PAPER["nonparametric_bound"]
    param_variation_bounds: tuple[float, ...] | None = None
    torque_limit: float | None = None
    adaptive: bool = True
    robust: bool = True

    def nominal(self) -> FrictionParams:
        return FrictionParams(self.viscous, self.coulomb, self.static, self.stribeck)


@dataclass(frozen=True)
class ReferenceConfig:
    """The reference trajectory (SPEC section 5).

    Attributes
    ----------
    kind : {"cosine", "ramp", "sampled"}
    amplitude, angular_frequency : float
        ``A``, ``w`` of the cosine reference.
    velocity, start : float
        Speed and start position of the ramp.
    sampled_position, sampled_velocity, sampled_acceleration : tuple of float
        Samples of a sampled reference, every ``sampled_period`` seconds.
    sampled_period : float
    """

    kind: str = "cosine"
    amplitude: float = PAPER["reference_amplitude"]
    angular_frequency: float = PAPER["reference_angular_frequency"]
    velocity: float = 0.0
    start: float = 0.0
    sampled_position: tuple[float, ...] = ()
    sampled_velocity: tuple[float, ...] = ()
    sampled_acceleration: tuple[float, ...] = ()
    sampled_period: float = PAPER["period"]


class Components(NamedTuple):
    """The Rust objects a configuration builds (validated)."""

    encoder: Encoder
    estimator: BackwardDifference | Euler | FixedWindow | Differentiator
    controller: DecompositionController | PDController | NominalController
    plant: Plant
    reference: CosineReference | RampReference | SampledReference


def _fail(where: str, err: Exception) -> Exception:
    notes = " ".join(getattr(err, "__notes__", []))
    message = f"{where}: {err}" + (f" ({notes})" if notes else "")
    return type(err)(message) if isinstance(err, (ValueError, TypeError)) else err


def _check_kind(where: str, kind: object, accepted: tuple[str, ...]) -> None:
    if kind not in accepted:
        raise ValueError(
            f"{where}.kind must be one of {', '.join(map(repr, accepted))}, got {kind!r}"
        )


@dataclass(frozen=True)
class SimConfig:
    """A whole closed-loop experiment.

    Attributes
    ----------
    encoder, estimator, plant, controller, reference
        One dataclass per part.
    period : float
        Control period ``T`` [s] (1 ms in the paper).
    duration : float
        Length of :func:`simulate` runs [s] (8 s: two periods of the reference).
    seed : int
        Seed of every random element (the encoder's edge errors).
    """

    encoder: EncoderConfig = field(default_factory=EncoderConfig)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    plant: PlantConfig = field(default_factory=PlantConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    reference: ReferenceConfig = field(default_factory=ReferenceConfig)
    period: float = PAPER["period"]
    duration: float = PAPER["duration"]
    seed: int = 0

    @classmethod
    def paper(cls) -> SimConfig:
        """The paper's experiment with the SPEC section 7 preset."""
        return cls()

    def replace(self, **changes: Any) -> SimConfig:
        """A copy with top-level fields replaced (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------ building

    def build(self) -> Components:
        """Validate the configuration and build its components.

        Raises ``ValueError`` / ``TypeError`` naming the field
        (``SimConfig.plant: Plant: inertia must be ...``); nothing runs.
        """
        if not (isinstance(self.period, (int, float)) and math.isfinite(self.period)
                and self.period > 0):  # fmt: skip
            raise ValueError(f"SimConfig.period must be a finite number > 0, got {self.period!r}")
        if not (isinstance(self.duration, (int, float)) and math.isfinite(self.duration)
                and self.duration >= 0):  # fmt: skip
            raise ValueError(
                f"SimConfig.duration must be a finite number >= 0, got {self.duration!r}"
            )
        if not isinstance(self.seed, int) or isinstance(self.seed, bool):
            raise TypeError(f"SimConfig.seed must be an int, got {self.seed!r}")
        try:
            e = self.encoder
            encoder = Encoder(e.pulses_per_rev, phase=e.phase, edge_tolerance=e.edge_tolerance,
                              seed=self.seed)  # fmt: skip
        except (ValueError, TypeError, OverflowError) as err:
            raise _fail("SimConfig.encoder", err) from None
        R, T = encoder.resolution, self.period
        est = self.estimator
        _check_kind("SimConfig.estimator", est.kind, ESTIMATOR_KINDS)
        try:
            estimator: BackwardDifference | Euler | FixedWindow | Differentiator
            if est.kind == "backward":
                pulses = est.min_pulses
                if pulses is None and est.rel_accuracy is None:
                    pulses = PAPER["min_pulses"]
                estimator = BackwardDifference(
                    R, T, rel_accuracy=est.rel_accuracy, min_pulses=pulses, max_steps=est.max_steps
                )
            elif est.kind == "euler":
                estimator = Euler(R, T)
            elif est.kind == "fixed":
                estimator = FixedWindow(R, T, est.steps)
            else:
                estimator = Differentiator(R, T, est.cutoff_hz)
        except (ValueError, TypeError, OverflowError) as err:
            raise _fail("SimConfig.estimator", err) from None
        p = self.plant
        try:
            flexible = None
            if p.flexible is not None:
                f = p.flexible
                flexible = FlexibleMode(f.link_fraction, f.frequency_hz, f.damping_ratio)
            plant = Plant(p.inertia, p.friction(), ripple_amplitude=p.ripple_amplitude,
                          ripple_period=p.ripple_period, ripple_phase=p.ripple_phase,
                          substeps=p.substeps, position=p.position, velocity=p.velocity,
                          flexible=flexible)  # fmt: skip
        except (ValueError, TypeError, OverflowError) as err:
            raise _fail("SimConfig.plant", err) from None
        c = self.controller
        _check_kind("SimConfig.controller", c.kind, CONTROLLER_KINDS)
        try:
            controller: DecompositionController | PDController | NominalController
            if c.kind == "decomposition":
                controller = DecompositionController(
                    c.inertia, c.nominal(), T, error_pole=c.error_pole,
                    adaptation_gain=c.adaptation_gain, boundary_layer=c.boundary_layer,
                    param_boundary_layers=c.param_boundary_layers,
                    nonparametric_bound=c.nonparametric_bound,
                    param_variation_bounds=c.param_variation_bounds,
                    torque_limit=c.torque_limit, adaptive=c.adaptive, robust=c.robust,
                )  # fmt: skip
            elif c.kind == "pd":
                controller = PDController(c.inertia, error_pole=c.error_pole,
                                          torque_limit=c.torque_limit)  # fmt: skip
            else:
                controller = NominalController(c.inertia, c.nominal(), error_pole=c.error_pole,
                                               torque_limit=c.torque_limit)  # fmt: skip
        except (ValueError, TypeError, OverflowError) as err:
            raise _fail("SimConfig.controller", err) from None
        r = self.reference
        _check_kind("SimConfig.reference", r.kind, REFERENCE_KINDS)
        try:
            reference: CosineReference | RampReference | SampledReference
            if r.kind == "cosine":
                reference = CosineReference(r.amplitude, r.angular_frequency)
            elif r.kind == "ramp":
                reference = RampReference(r.velocity, start=r.start)
            else:
                reference = SampledReference(r.sampled_position, r.sampled_velocity,
                                             r.sampled_acceleration, r.sampled_period)  # fmt: skip
        except (ValueError, TypeError, OverflowError) as err:
            raise _fail("SimConfig.reference", err) from None
        return Components(encoder, estimator, controller, plant, reference)

    def validate(self) -> None:
        """Raise ``ValueError`` / ``TypeError`` if the configuration is invalid."""
        self.build()

    # ---------------------------------------------------------------- TOML

    def to_toml(self) -> str:
        """The configuration as TOML; ``from_toml`` reads it back exactly."""
        lines = [_toml_pair(k, getattr(self, k)) for k in ("period", "duration", "seed")]
        for part in ("encoder", "estimator", "plant", "controller", "reference"):
            lines.append(f"\n[{part}]")
            sub = getattr(self, part)
            nested = []
            for f in fields(sub):
                value = getattr(sub, f.name)
                if value is None:
                    continue
                if dataclasses.is_dataclass(value):
                    nested.append((f.name, value))
                else:
                    lines.append(_toml_pair(f.name, value))
            for name, value in nested:
                lines.append(f"\n[{part}.{name}]")
                lines.extend(_toml_pair(g.name, getattr(value, g.name)) for g in fields(value))
        return "\n".join(lines) + "\n"

    def save_toml(self, path: str | Path) -> None:
        Path(path).write_text(self.to_toml())

    @classmethod
    def from_toml(cls, path: str | Path) -> SimConfig:
        """Read a configuration written by :meth:`to_toml` (missing keys take defaults)."""
        with open(path, "rb") as f:
            data = tomllib.load(f)
        return cls.from_dict(data)

    @classmethod
    def from_toml_string(cls, text: str) -> SimConfig:
        return cls.from_dict(tomllib.loads(text))

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SimConfig:
        parts = {
            "encoder": EncoderConfig,
            "estimator": EstimatorConfig,
            "plant": PlantConfig,
            "controller": ControllerConfig,
            "reference": ReferenceConfig,
        }
        kwargs: dict[str, Any] = {}
        for key, value in data.items():
            if key in parts:
                kwargs[key] = _from_table(f"SimConfig.{key}", parts[key], value)
            elif key in ("period", "duration", "seed"):
                kwargs[key] = value
            else:
                raise ValueError(f"SimConfig: unknown key {key!r}")
        return cls(**kwargs)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"to_toml: cannot write {type(value).__name__}")


def _toml_pair(key: str, value: Any) -> str:
    return f"{key} = {_toml_value(value)}"


_NESTED = {"flexible": FlexibleConfig}


def _from_table(where: str, cls: type, table: Any) -> Any:
    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table, got {table!r}")
    names = {f.name: f for f in fields(cls)}
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        if key not in names:
            raise ValueError(f"{where}: unknown key {key!r} (known: {', '.join(names)})")
        if key in _NESTED:
            value = _from_table(f"{where}.{key}", _NESTED[key], value)
        elif isinstance(value, list):
            value = tuple(value)
        kwargs[key] = value
    return cls(**kwargs)


# ------------------------------------------------------------------ results

_COLUMNS = (
    "t", "position", "velocity", "count", "velocity_estimate", "window", "torque",
    "ref_position", "ref_velocity", "error", "stuck", "link_position", "link_velocity",
)  # fmt: skip


@dataclass(frozen=True)
class SimResult:
    """Columns of a closed-loop run, one entry per control step.

    ``position``/``velocity`` are the true plant state at ``t_k``; ``error``
    is ``theta - q_ref`` as the controller sees it (``theta = c R``).
    """

    t: npt.NDArray[np.float64]
    position: npt.NDArray[np.float64]
    velocity: npt.NDArray[np.float64]
    count: npt.NDArray[np.int64]
    velocity_estimate: npt.NDArray[np.float64]
    window: npt.NDArray[np.int64]
    torque: npt.NDArray[np.float64]
    ref_position: npt.NDArray[np.float64]
    ref_velocity: npt.NDArray[np.float64]
    error: npt.NDArray[np.float64]
    stuck: npt.NDArray[np.bool_]
    link_position: npt.NDArray[np.float64]
    link_velocity: npt.NDArray[np.float64]
    resolution: float
    period: float

    def __len__(self) -> int:
        return len(self.t)

    def columns(self) -> dict[str, np.ndarray]:
        return {name: getattr(self, name) for name in _COLUMNS}

    @classmethod
    def concatenate(cls, parts: list[SimResult]) -> SimResult:
        """Join consecutive runs of one simulation."""
        if not parts:
            raise ValueError("SimResult.concatenate: parts must not be empty")
        cols = [np.concatenate([getattr(p, name) for p in parts]) for name in _COLUMNS]
        return cls.from_columns(cols, parts[0].resolution, parts[0].period)

    @classmethod
    def from_columns(cls, columns: list[Any], resolution: float, period: float) -> SimResult:
        """Build from the columns in the order of :data:`StepRecord`'s fields."""
        if len(columns) != len(_COLUMNS):
            raise ValueError(f"SimResult: expected {len(_COLUMNS)} columns, got {len(columns)}")
        data: dict[str, Any] = dict(zip(_COLUMNS, columns))
        return cls(**data, resolution=resolution, period=period)

    def metrics(self) -> dict[str, float]:
        """Summary figures of the run.

        * ``rms_error_rad``, ``max_error_rad``, ``rms_error_counts``,
          ``max_error_counts``: the true tracking error ``q - q_ref``;
        * ``rms_measured_error_counts``, ``max_measured_error_counts``: the
          error the controller sees, ``theta - q_ref``;
        * ``rms_velocity_error``: the estimate against the true velocity at
          ``t_k`` [rad/s];
        * ``rms_torque_step``: RMS of ``tau(k) - tau(k-1)`` [N m] (chatter);
        * ``fraction_stuck``: share of steps with the joint stuck;
        * ``stick_slip_transitions``: number of stuck -> sliding changes;
        * ``rms_link_deflection``: RMS of link minus motor position [rad]
          (0 for a rigid joint).
        """
        n = len(self)
        if n == 0:
            raise ValueError("SimResult.metrics: the run has no steps")
        true_error = self.position - self.ref_position
        torque_step = np.diff(self.torque)
        stuck = self.stuck.astype(bool)
        return {
            "rms_error_rad": _rms(true_error),
            "max_error_rad": float(np.max(np.abs(true_error))),
            "rms_error_counts": _rms(true_error) / self.resolution,
            "max_error_counts": float(np.max(np.abs(true_error))) / self.resolution,
            "rms_measured_error_counts": _rms(self.error) / self.resolution,
            "max_measured_error_counts": float(np.max(np.abs(self.error))) / self.resolution,
            "rms_velocity_error": _rms(self.velocity_estimate - self.velocity),
            "rms_torque_step": _rms(torque_step) if n > 1 else 0.0,
            "fraction_stuck": float(np.mean(stuck)),
            "stick_slip_transitions": float(np.count_nonzero(stuck[:-1] & ~stuck[1:])),
            "rms_link_deflection": _rms(self.link_position - self.position),
        }

    def to_pandas(self) -> pd.DataFrame:
        """The columns as a ``pandas.DataFrame`` indexed by ``t`` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.columns()).set_index("t")


def _rms(x: npt.ArrayLike) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


class Simulation(_core.Simulation):
    """The closed loop of a :class:`SimConfig`, stepped from Python.

    ``step()`` runs one control step and returns a :class:`StepRecord`;
    ``run(steps=...)`` or ``run(seconds=...)`` runs many in Rust (GIL
    released) and returns a :class:`SimResult`, continuing from the present
    state. ``step()`` in a loop and ``run()`` give identical arrays.
    """

    _config: SimConfig

    def __new__(cls, config: SimConfig | None = None) -> Simulation:
        config = SimConfig.paper() if config is None else config
        if not isinstance(config, SimConfig):
            raise TypeError(f"Simulation: config must be a SimConfig, got {type(config).__name__}")
        parts = config.build()
        self = cast(Simulation, super().__new__(cls, parts.encoder, parts.estimator,
                                                parts.controller, parts.plant, parts.reference,
                                                config.period))  # fmt: skip
        self._config = config
        return self

    def __init__(self, config: SimConfig | None = None) -> None:
        pass

    @property
    def config(self) -> SimConfig:
        return self._config

    def run(self, *, steps: int | None = None, seconds: float | None = None) -> SimResult:
        """Run ``steps`` control steps, or ``round(seconds / T)`` of them.

        Give exactly one of ``steps`` (int >= 0) and ``seconds`` (>= 0).
        """
        if (steps is None) == (seconds is None):
            raise ValueError(
                "Simulation.run: give exactly one of steps and seconds, got "
                + ("both" if steps is not None else "neither")
            )
        if steps is not None:
            if not isinstance(steps, (int, np.integer)) or isinstance(steps, bool):
                raise TypeError(f"Simulation.run: steps must be an int, got {steps!r}")
            if steps < 0:
                raise ValueError(f"Simulation.run: steps must be >= 0, got {steps}")
            n = int(steps)
        else:
            n = self._steps_for(float(cast(float, seconds)))
        return SimResult.from_columns(self._run(n), self.resolution, self.period)


def simulate(config: SimConfig | None = None) -> SimResult:
    """Run ``config`` (default: the paper preset) for ``config.duration`` seconds."""
    sim = Simulation(config)
    return sim.run(seconds=sim.config.duration)
