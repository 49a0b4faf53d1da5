"""Incremental encoder model and counter unwrapping (eq. 1 and Remark 3; docs/method.rst).

An incremental encoder with ``N`` pulses per revolution has resolution
``R = 2*pi/N`` rad (paper eq. 1). Edge ``i`` sits at ``(i + phase + d_i) R``;
the count of a position is the index of the last edge at or below it, so with
ideal edges ``c = floor(q/R - phase)`` and ``|c R - q| <= R``. Uneven edges
(Remark 3) displace each edge by ``d_i`` in ``[-edge_tolerance,
edge_tolerance)`` counts, a pure function of ``(seed, i)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core
from encoder_ctrl._validation import as_counts, as_positions

__all__ = ["Encoder", "unwrap_counts"]


class Encoder(_core.Encoder):
    """Incremental encoder: quantises positions [rad] to integer counts.

    Parameters
    ----------
    pulses_per_rev : int
        ``N >= 1``, pulses (counts) per revolution. Resolution ``R = 2*pi/N``.
    phase : float, default 0.0
        Offset of edge 0, in counts, in ``[0, 1)``.
    edge_tolerance : float, default 0.0
        Bound of each edge's fabrication error ``d_i``, in counts, in
        ``[0, 0.5)`` (Remark 3). The effective resolution is
        ``R_w = (1 + 2*edge_tolerance) R``.
    seed : int, default 0
        Selects the reproducible edge errors; any int64.

    See Also
    --------
    Encoder.from_config : the encoder of an :class:`~encoder_ctrl.EncoderConfig`
        and a seed; ``e.config()`` gives the section back.

    Notes
    -----
    With uneven edges the count error ``e = q/R - phase - c`` lies in
    ``[-tol, 1 + tol)``, so a ``j``-step backward difference is off the true
    mean velocity by less than ``(1 + 2 tol) R / (jT) = R_w/(jT)``: the paper's
    bound ``2R/(jT)`` (eq. 6) still holds for ``tol < 0.5``, and ``2 R_w/(jT)``
    is its Remark-3 form.
    """

    def counts(self, positions: Any) -> npt.NDArray[np.int64]:
        """Counts of an array of positions [rad] (any shape; same shape out).

        Raises ``ValueError`` naming the first non-finite or out-of-range
        element.
        """
        arr = as_positions(positions, "Encoder.counts")
        return super().counts(arr.reshape(-1)).reshape(arr.shape)


def unwrap_counts(raw: Any, bits: int) -> npt.NDArray[np.int64]:
    """Unwrap readings of a wrapping hardware counter into continuous counts.

    Parameters
    ----------
    raw : array_like of int
        Readings of an 8, 16 or 32-bit counter, signed or unsigned.
    bits : int
        Counter width: 8, 16 or 32.

    Returns
    -------
    numpy.ndarray of int64
        Continuous counts; the first equals the first reading. Assumes the
        counter moved by less than half a wrap (``2**(bits-1)``) between
        consecutive samples.
    """
    arr = as_counts(raw, "unwrap_counts", "raw")
    return _core.unwrap_counts(arr, bits)
