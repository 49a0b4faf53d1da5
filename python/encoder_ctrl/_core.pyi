# Hand-written stub of the Rust extension module, checked by mypy.stubtest.
from typing import Any

import numpy as np
import numpy.typing as npt
from typing_extensions import disjoint_base

_F64 = npt.NDArray[np.float64]
_I64 = npt.NDArray[np.int64]

__all__ = [
    "BackwardDifference",
    "Encoder",
    "Euler",
    "FixedWindow",
    "paper_preset",
    "unwrap_counts",
]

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

def paper_preset() -> dict[str, Any]: ...

# --- end estimators ---
