"""Argument normalisation shared by the Python layer (no per-sample loops)."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

_INT64_MAX = np.iinfo(np.int64).max


def as_counts(values: Any, context: str, name: str = "counts") -> npt.NDArray[np.int64]:
    """Return ``values`` as a contiguous 1-D int64 array or raise.

    Raises
    ------
    TypeError
        If the array is not of an integer dtype (floats, bools, objects).
    ValueError
        If it is not one-dimensional, or holds uint64 values beyond int64.
    """
    _refuse_masked(values, context, name)
    arr = np.asarray(values)
    if arr.dtype.kind == "f" and arr.size == 0:
        arr = arr.astype(np.int64)
    if arr.dtype.kind not in "iu":
        raise TypeError(
            f"{context}: {name} must be an array of integers (int8..int64 or uint8..uint64), "
            f"got dtype {arr.dtype}"
        )
    if arr.ndim != 1:
        raise ValueError(f"{context}: {name} must be one-dimensional, got shape {arr.shape}")
    if arr.dtype == np.uint64 and arr.size and int(arr.max()) > _INT64_MAX:
        raise ValueError(
            f"{context}: {name} must fit in int64 (<= {_INT64_MAX}), got {int(arr.max())}"
        )
    return np.ascontiguousarray(arr, dtype=np.int64)


def as_positions(values: Any, context: str, name: str = "positions") -> npt.NDArray[np.float64]:
    """Return ``values`` as a contiguous float64 array of the same shape (a
    scalar gives a 0-d array) or raise TypeError (bools, complex, objects and
    masked arrays are refused: their meaning as positions is not defined)."""
    _refuse_masked(values, context, name)
    arr = np.asarray(values)
    if arr.dtype.kind not in "fiu":
        raise TypeError(
            f"{context}: {name} must be an array of real numbers, got dtype {arr.dtype}"
        )
    return np.require(arr, dtype=np.float64, requirements="C")


def as_vector(values: Any, context: str, name: str) -> npt.NDArray[np.float64]:
    """``as_positions``, and one-dimensional (ValueError otherwise: never flattened)."""
    arr = as_positions(values, context, name)
    if arr.ndim != 1:
        raise ValueError(f"{context}: {name} must be one-dimensional, got shape {arr.shape}")
    return arr


def _refuse_masked(values: Any, context: str, name: str) -> None:
    if isinstance(values, np.ma.MaskedArray):
        raise TypeError(
            f"{context}: {name} must be a plain array; a masked array's mask would be "
            "ignored (fill it or drop the masked entries first)"
        )
