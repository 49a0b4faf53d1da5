"""Shared helpers of the identification package: the least-squares solver, input checks."""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "Array",
    "IdentificationWarning",
    "check_flag",
    "check_int",
    "check_real",
    "finite_array",
    "least_squares",
]

Array = npt.NDArray[np.float64]


class IdentificationWarning(UserWarning):
    """Data from which some parameters cannot be identified (they are named)."""


def least_squares(*args: Any, **kwargs: Any) -> Any:
    """``scipy.optimize.least_squares``, imported on the first fit; an
    ImportError naming the dependency if scipy cannot be imported."""
    try:
        from scipy.optimize import least_squares as ls
    except ImportError as exc:
        raise ImportError(
            "encoder_ctrl.identify needs scipy, a dependency of encoder_ctrl: pip install scipy"
        ) from exc
    return ls(*args, **kwargs)


def finite_array(value: Any, func: str, name: str, *, limit: float | None = None) -> Array:
    """``value`` as a one-dimensional float64 array with every sample finite
    (and, with ``limit``, of magnitude at most ``limit``).

    Raises ``ValueError`` naming the first bad index (NaN, infinite or
    beyond ``limit``) or a shape that is not one-dimensional (a 2-D array
    is never flattened), and ``TypeError`` for non-numeric input (bools too).
    """
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{func}: {name} must be an array of real numbers, got {value!r}")
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{func}: {name} must be an array of real numbers, got dtype {arr.dtype}")
    if arr.ndim != 1:
        raise ValueError(f"{func}: {name} must be one-dimensional, got shape {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"{func}: {name}[{i}] is {float(arr[i])} ({bad.size} non-finite samples); "
            "remove or fill them before identifying"
        )
    if limit is not None:
        big = np.flatnonzero(np.abs(arr) > limit)
        if big.size:
            i = int(big[0])
            raise ValueError(
                f"{func}: {name}[{i}] is {float(arr[i]):.6g}, beyond the accepted "
                f"magnitude {limit:g} ({big.size} such samples): check the units"
            )
    return arr


def check_real(
    value: Any,
    func: str,
    name: str,
    *,
    low: float = -np.inf,
    high: float = np.inf,
    low_open: bool = False,
    unit: str = "",
) -> float:
    """``value`` as a finite float in ``[low, high]`` (``(low, high]`` with
    ``low_open``), or ``TypeError`` (a bool, a string) / ``ValueError``
    naming ``name`` and the range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise TypeError(f"{func}: {name} must be a real number, got {value!r}")
    big = isinstance(value, (int, np.integer)) and abs(int(value)) > sys.float_info.max
    x = np.inf if big else float(value)
    if not (np.isfinite(x) and (low < x if low_open else low <= x) and x <= high):
        if np.isinf(high):
            where = f"{'>' if low_open else '>='} {low:g}"
        else:
            where = f"in {'(' if low_open else '['}{low:g}, {high:g}]"
        shown = "an integer beyond 1.8e308" if big else repr(x)
        raise ValueError(
            f"{func}: {name} must be a finite number {where}{' ' + unit if unit else ''}, "
            f"got {shown}"
        )
    return x


def check_int(value: Any, func: str, name: str, *, low: int, high: int) -> int:
    """``value`` as an int in ``[low, high]``, or ``TypeError`` (a bool, a
    float) / ``ValueError`` naming ``name`` and the range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{func}: {name} must be an integer in [{low}, {high}], got {value!r}")
    if not low <= int(value) <= high:
        raise ValueError(f"{func}: {name} must be an integer in [{low}, {high}], got {value!r}")
    return int(value)


def check_flag(value: Any, func: str, name: str) -> bool:
    """``value`` as a bool, or ``TypeError`` naming ``name`` (a string such
    as ``"no"`` is never read as true)."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{func}: {name} must be True or False, got {value!r}")
    return bool(value)
