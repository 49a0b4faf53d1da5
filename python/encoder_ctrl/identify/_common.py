"""Shared helpers of the identification package: the least-squares solver, input checks."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["Array", "IdentificationWarning", "finite_array", "least_squares"]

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


def finite_array(value: Any, func: str, name: str) -> Array:
    """``value`` as a one-dimensional float64 array with every sample finite.

    Raises ``ValueError`` naming the first bad index (NaN or infinite) and
    ``TypeError`` for non-numeric input.
    """
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{func}: {name} must be an array of real numbers, got dtype {arr.dtype}")
    arr = np.ascontiguousarray(arr, dtype=np.float64).reshape(-1)
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"{func}: {name}[{i}] is {float(arr[i])} ({bad.size} non-finite samples); "
            "remove or fill them before identifying"
        )
    return arr
