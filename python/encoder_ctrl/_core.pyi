# Hand-written stub of the Rust extension module, checked by mypy.stubtest.
from collections.abc import Callable, Mapping, Sequence
from typing import Any, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self, disjoint_base

_F64 = npt.NDArray[np.float64]
_I64 = npt.NDArray[np.int64]

__all__ = [
    "BackwardDifference",
    "CosineReference",
    "DecompositionController",
    "Differentiator",
    "Encoder",
    "Euler",
    "FixedWindow",
    "FlexibleMode",
    "Foaw",
    "FrictionParams",
    "KalmanFilter",
    "NominalController",
    "PDController",
    "Plant",
    "RampReference",
    "RunSummary",
    "SampledReference",
    "SineReference",
    "Simulation",
    "StepRecord",
    "batch_metric_names",
    "TrackingLoop",
    "config_schema",
    "friction_torque",
    "normalize_config",
    "paper_preset",
    "preset_docs",
    "read_integer_column",
    "run_batch",
    "step_columns",
    "unwrap_counts",
    "validate_config",
    "validate_configs",
    "ConfigError",
    "ConfigTypeError",
    "DivergenceError",
    "ParameterError",
    "likely_cause",
]

# --- errors: raised by the binding from the core's one error type ---

class ConfigError(ValueError):
    path: str | None
    expected: str | None
    got: str | None
    reason: str | None
    run: int | None

class ConfigTypeError(ConfigError, TypeError): ...

class ParameterError(ValueError):
    context: str | None
    parameter: str | None
    expected: str | None
    got: str | None
    reason: str | None

class DivergenceError(RuntimeError):
    partial: Any
    cause: str | None

def likely_cause(config: Any) -> tuple[str, str]: ...

# --- encoder and estimators (issue 2) ---

@disjoint_base
class Encoder:
    def __new__(
        cls,
        pulses_per_rev: int,
        *,
        phase: float = 0.0,
        edge_tolerance: float = 0.0,
        seed: int = 0,
    ) -> Encoder: ...
    @property
    def pulses_per_rev(self) -> int: ...
    @property
    def resolution(self) -> float: ...
    @property
    def effective_resolution(self) -> float: ...
    @property
    def phase(self) -> float: ...
    @property
    def edge_tolerance(self) -> float: ...
    @property
    def seed(self) -> int: ...
    def edge_position(self, index: int) -> float: ...
    def count(self, position: float) -> int: ...
    def counts(self, positions: _F64) -> _I64: ...

def unwrap_counts(raw: _I64, bits: int) -> _I64: ...
def read_integer_column(text: bytes, column: str) -> _I64: ...

class _Estimator:
    def update(self, count: int) -> float: ...
    def process(self, counts: _I64) -> tuple[_F64, _I64, _F64]: ...
    def reset(self) -> None: ...
    @property
    def velocity(self) -> float: ...
    @property
    def window(self) -> int: ...
    @property
    def bound(self) -> float: ...
    @property
    def resolution(self) -> float: ...
    @property
    def period(self) -> float: ...

@disjoint_base
class BackwardDifference(_Estimator):
    def __new__(
        cls,
        resolution: float,
        period: float,
        *,
        rel_accuracy: float | None = None,
        min_pulses: int | None = None,
        max_steps: int,
    ) -> BackwardDifference: ...
    @property
    def min_pulses(self) -> int: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def rel_accuracy(self) -> float: ...

@disjoint_base
class Euler(_Estimator):
    def __new__(cls, resolution: float, period: float) -> Euler: ...

@disjoint_base
class FixedWindow(_Estimator):
    def __new__(cls, resolution: float, period: float, steps: int) -> FixedWindow: ...
    @property
    def steps(self) -> int: ...

@disjoint_base
class Differentiator(_Estimator):
    def __new__(
        cls, resolution: float, period: float, cutoff_hz: float = ...
    ) -> Differentiator: ...
    @property
    def cutoff_hz(self) -> float: ...

@disjoint_base
class Foaw(_Estimator):
    def __new__(
        cls,
        resolution: float,
        period: float,
        max_steps: int,
        noise_band: float = ...,
        fit: str = "end",
    ) -> Foaw: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def noise_band(self) -> float: ...
    @property
    def fit(self) -> str: ...

@disjoint_base
class KalmanFilter(_Estimator):
    def __new__(
        cls,
        resolution: float,
        period: float,
        accel_noise: float,
        meas_var: float | None = None,
        init_vel_var: float | None = None,
    ) -> KalmanFilter: ...
    @property
    def accel_noise(self) -> float: ...
    @property
    def meas_var(self) -> float: ...
    @property
    def init_vel_var(self) -> float: ...
    @property
    def covariance(self) -> tuple[tuple[float, float], tuple[float, float]]: ...
    def steady_state_gains(self) -> tuple[float, float]: ...

@disjoint_base
class TrackingLoop(_Estimator):
    def __new__(
        cls, resolution: float, period: float, bandwidth_hz: float, snap_to_zero: bool = False
    ) -> TrackingLoop: ...
    @property
    def bandwidth_hz(self) -> float: ...
    @property
    def snap_to_zero(self) -> bool: ...
    @property
    def kp(self) -> float: ...
    @property
    def ki(self) -> float: ...
    @staticmethod
    def max_bandwidth_hz(period: float) -> float: ...

def paper_preset() -> dict[str, Any]: ...

# --- end estimators ---

# --- controllers and references (issue 4) ---

@disjoint_base
class DecompositionController:
    def __new__(
        cls,
        inertia: float,
        nominal: FrictionParams,
        period: float,
        *,
        error_pole: float = ...,
        adaptation_gain: float = ...,
        boundary_layer: float = ...,
        param_boundary_layers: Sequence[float] = ...,
        nonparametric_bound: float = ...,
        param_variation_bounds: Sequence[float] | None = None,
        torque_limit: float | None = None,
        adaptive: bool = True,
        robust: bool = True,
    ) -> DecompositionController: ...
    def update(
        self,
        position: float,
        velocity: float,
        ref_position: float,
        ref_velocity: float,
        ref_acceleration: float,
    ) -> float: ...
    def reset(self) -> None: ...
    @property
    def adaptive_estimate(self) -> _F64: ...
    @property
    def terms(self) -> tuple[float, float, float, float]: ...
    @property
    def param_variation_bounds(self) -> list[float]: ...
    @property
    def nominal(self) -> FrictionParams: ...

@disjoint_base
class PDController:
    def __new__(
        cls, inertia: float, *, error_pole: float = ..., torque_limit: float | None = None
    ) -> PDController: ...
    def update(
        self,
        position: float,
        velocity: float,
        ref_position: float,
        ref_velocity: float,
        ref_acceleration: float,
    ) -> float: ...
    def reset(self) -> None: ...

@disjoint_base
class NominalController:
    def __new__(
        cls,
        inertia: float,
        nominal: FrictionParams,
        *,
        error_pole: float = ...,
        torque_limit: float | None = None,
    ) -> NominalController: ...
    def update(
        self,
        position: float,
        velocity: float,
        ref_position: float,
        ref_velocity: float,
        ref_acceleration: float,
    ) -> float: ...
    def reset(self) -> None: ...

class _Reference:
    def at(self, t: float) -> tuple[float, float, float]: ...
    def sample(self, times: _F64) -> tuple[_F64, _F64, _F64]: ...

@disjoint_base
class CosineReference(_Reference):
    def __new__(cls, amplitude: float = ..., angular_frequency: float = ...) -> CosineReference: ...
    @property
    def amplitude(self) -> float: ...
    @property
    def angular_frequency(self) -> float: ...

@disjoint_base
class SineReference(_Reference):
    def __new__(
        cls, amplitude: float, frequency_hz: float, phase: float = 0.0, offset: float = 0.0
    ) -> SineReference: ...
    @property
    def amplitude(self) -> float: ...
    @property
    def frequency_hz(self) -> float: ...
    @property
    def phase(self) -> float: ...
    @property
    def offset(self) -> float: ...

@disjoint_base
class RampReference(_Reference):
    def __new__(cls, velocity: float, *, start: float = 0.0) -> RampReference: ...
    @property
    def velocity(self) -> float: ...
    @property
    def start(self) -> float: ...

@disjoint_base
class SampledReference(_Reference):
    def __new__(
        cls, position: _F64, velocity: _F64, acceleration: _F64, period: float
    ) -> SampledReference: ...
    @property
    def period(self) -> float: ...
    @property
    def position(self) -> _F64: ...
    @property
    def velocity(self) -> _F64: ...
    @property
    def acceleration(self) -> _F64: ...
    def __len__(self) -> int: ...

# --- end controllers ---

# --- plant (issue 3) ---

@disjoint_base
class FrictionParams:
    def __new__(
        cls, viscous: float, coulomb: float, static: float, stribeck: float
    ) -> FrictionParams: ...
    @classmethod
    def paper(cls) -> Self: ...
    @property
    def viscous(self) -> float: ...
    @property
    def coulomb(self) -> float: ...
    @property
    def static(self) -> float: ...
    @property
    def stribeck(self) -> float: ...
    @property
    def breakaway(self) -> float: ...
    def __getnewargs__(self) -> tuple[float, float, float, float]: ...

@disjoint_base
class FlexibleMode:
    def __new__(
        cls, link_fraction: float, frequency_hz: float, damping_ratio: float
    ) -> FlexibleMode: ...
    @classmethod
    def paper(cls) -> Self: ...
    @property
    def link_fraction(self) -> float: ...
    @property
    def frequency_hz(self) -> float: ...
    @property
    def damping_ratio(self) -> float: ...
    @property
    def free_frequency_hz(self) -> float: ...
    def __getnewargs__(self) -> tuple[float, float, float]: ...

def friction_torque(
    velocity: _F64,
    position: _F64,
    params: FrictionParams,
    ripple_amplitude: float,
    ripple_period: float,
    ripple_phase: float,
) -> _F64: ...

@disjoint_base
class Plant:
    def __new__(
        cls,
        inertia: float,
        friction: FrictionParams,
        *,
        ripple_amplitude: float = 0.0,
        ripple_period: float = ...,
        ripple_phase: float = ...,
        integrator: str = ...,
        substeps: int = ...,
        tolerance: float = ...,
        position: float = 0.0,
        velocity: float = 0.0,
        flexible: FlexibleMode | None = None,
    ) -> Plant: ...
    def step(self, torque: float, dt: float) -> None: ...
    def simulate(self, torques: _F64, dt: float) -> tuple[_F64, _F64]: ...
    def set_state(self, position: float, velocity: float) -> None: ...
    @property
    def position(self) -> float: ...
    @property
    def velocity(self) -> float: ...
    @property
    def link_position(self) -> float: ...
    @property
    def link_velocity(self) -> float: ...
    @property
    def stuck(self) -> bool: ...
    @property
    def friction(self) -> float: ...
    @property
    def spring_torque(self) -> float: ...
    @property
    def inertia(self) -> float: ...
    @property
    def motor_inertia(self) -> float: ...
    @property
    def link_inertia(self) -> float: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def damping(self) -> float: ...
    @property
    def friction_params(self) -> FrictionParams: ...
    @property
    def flexible(self) -> FlexibleMode | None: ...
    @property
    def ripple_amplitude(self) -> float: ...
    @property
    def ripple_period(self) -> float: ...
    @property
    def ripple_phase(self) -> float: ...
    @property
    def integrator(self) -> str: ...
    @property
    def substeps(self) -> int: ...
    @property
    def tolerance(self) -> float: ...

# --- end plant ---

# --- closed loop (issue 4) ---

@final
class StepRecord:
    @property
    def t(self) -> float: ...
    @property
    def position(self) -> float: ...
    @property
    def velocity(self) -> float: ...
    @property
    def count(self) -> int: ...
    @property
    def velocity_estimate(self) -> float: ...
    @property
    def window(self) -> int: ...
    @property
    def torque(self) -> float: ...
    @property
    def ref_position(self) -> float: ...
    @property
    def ref_velocity(self) -> float: ...
    @property
    def error(self) -> float: ...
    @property
    def stuck(self) -> bool: ...
    @property
    def link_position(self) -> float: ...
    @property
    def link_velocity(self) -> float: ...

@final
class RunSummary:
    @property
    def steps(self) -> int: ...
    def then(self, later: RunSummary) -> RunSummary: ...
    def metrics(self) -> dict[str, float] | None: ...

@disjoint_base
class Simulation:
    def __new__(cls, config: Mapping[str, Any]) -> Simulation: ...
    def step(self) -> StepRecord: ...
    def _run(self, steps: int, every: int) -> dict[str, Any]: ...
    @staticmethod
    def _steps(steps: int) -> int: ...
    def _steps_for(self, seconds: float) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def step_index(self) -> int: ...
    @property
    def period(self) -> float: ...
    @property
    def resolution(self) -> float: ...

# --- configuration (issue 8): one tree, owned by the core ---

def normalize_config(data: Any) -> dict[str, Any]: ...
def validate_config(data: Any) -> None: ...
def config_schema() -> dict[str, Any]: ...
def preset_docs() -> dict[str, str]: ...
def step_columns() -> list[tuple[str, str, str]]: ...

# --- end closed loop ---
# --- batch runs (issue 11) ---

def batch_metric_names() -> list[str]: ...
def validate_configs(configs: list[Any], threads: int | None = None) -> None: ...
def run_batch(
    configs: list[Any],
    threads: int | None = None,
    progress: Callable[[int], object] | None = None,
) -> dict[str, Any]: ...
