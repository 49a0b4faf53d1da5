"""Bad input gets a clear error naming the parameter, never a crash."""

from __future__ import annotations

import math

import numpy as np
import pytest

from encoder_ctrl import (
    BackwardDifference,
    Differentiator,
    Encoder,
    Euler,
    FixedWindow,
    Foaw,
    KalmanFilter,
    ParameterError,
    TrackingLoop,
    unwrap_counts,
)

R, T = 1e-3, 1e-3

CASES = [
    # (call, exception, words the message must contain)
    (lambda: Encoder(0), ValueError, ["Encoder", "pulses_per_rev", ">= 1", "got 0"]),
    (lambda: Encoder(-5), ValueError, ["pulses_per_rev", "got -5"]),
    (lambda: Encoder(100, phase=1.0), ValueError, ["phase", "[0, 1)"]),
    (lambda: Encoder(100, phase=-0.1), ValueError, ["phase", "[0, 1)"]),
    (lambda: Encoder(100, phase=math.nan), ValueError, ["phase"]),
    (lambda: Encoder(100, edge_tolerance=0.5), ValueError, ["edge_tolerance", "[0, 0.5)"]),
    (lambda: Encoder(100, edge_tolerance=-0.01), ValueError, ["edge_tolerance"]),
    (lambda: Encoder("100"), TypeError, ["pulses_per_rev"]),
    (lambda: Encoder(100.5), TypeError, ["pulses_per_rev"]),
    (lambda: Encoder(100).count(math.nan), ValueError, ["position", "finite", "NaN"]),
    (lambda: Encoder(100).count(math.inf), ValueError, ["position", "inf"]),
    (lambda: Encoder(100).count(1e300), ValueError, ["position", "2^52"]),
    (
        lambda: Encoder(100).counts(np.array([0.0, 1.0, np.nan])),
        ValueError,
        ["positions", "finite", "index 2"],
    ),
    (lambda: Encoder(100).counts(["a"]), TypeError, ["positions"]),
    (lambda: BackwardDifference(0.0, T, min_pulses=1, max_steps=1), ValueError, ["resolution"]),
    (lambda: BackwardDifference(-R, T, min_pulses=1, max_steps=1), ValueError, ["resolution"]),
    (
        lambda: BackwardDifference(R, 0.0, min_pulses=1, max_steps=1),
        ValueError,
        ["period", "in [1e-9, 1e4] s", "got 0.0"],
    ),
    (lambda: BackwardDifference(R, math.inf, min_pulses=1, max_steps=1), ValueError, ["period"]),
    (lambda: BackwardDifference(R, T, min_pulses=1, max_steps=0), ValueError, ["max_steps"]),
    (lambda: BackwardDifference(R, T, min_pulses=1, max_steps=-3), ValueError, ["max_steps"]),
    (
        lambda: BackwardDifference(R, T, min_pulses=0, max_steps=5),
        ValueError,
        ["min_pulses", ">= 1"],
    ),
    (
        lambda: BackwardDifference(R, T, rel_accuracy=0.0, max_steps=5),
        ValueError,
        ["rel_accuracy", "(0, 1]"],
    ),
    (lambda: BackwardDifference(R, T, rel_accuracy=2.5, max_steps=5), ValueError, ["rel_accuracy"]),
    (
        lambda: BackwardDifference(R, T, rel_accuracy=-0.1, max_steps=5),
        ValueError,
        ["rel_accuracy"],
    ),
    (
        lambda: BackwardDifference(R, T, rel_accuracy=math.nan, max_steps=5),
        ValueError,
        ["rel_accuracy"],
    ),
    (
        lambda: BackwardDifference(R, T, rel_accuracy=0.1, min_pulses=3, max_steps=5),
        ValueError,
        ["rel_accuracy", "min_pulses", "exactly one", "both"],
    ),
    (
        lambda: BackwardDifference(R, T, max_steps=5),
        ValueError,
        ["rel_accuracy", "min_pulses", "exactly one", "neither"],
    ),
    (lambda: BackwardDifference(R, T, min_pulses=2), TypeError, ["max_steps"]),
    (lambda: Euler(R, -1.0), ValueError, ["Euler", "period"]),
    (lambda: Differentiator(R, T, 0.0), ValueError, ["Differentiator", "cutoff_hz", "> 0"]),
    (lambda: Differentiator(R, T, math.inf), ValueError, ["cutoff_hz"]),
    (lambda: Euler(math.nan, T), ValueError, ["Euler", "resolution"]),
    (lambda: FixedWindow(R, T, 0), ValueError, ["FixedWindow", "steps", "[1, 1048576]"]),
    (lambda: FixedWindow(R, T, -1), ValueError, ["steps"]),
    (lambda: Foaw(R, T, 0), ValueError, ["Foaw", "max_steps", "[1, 1048576]", "got 0"]),
    (lambda: Foaw(R, T, 2**20 + 1), ValueError, ["max_steps"]),
    (lambda: Foaw(R, T, 1.5), TypeError, ["max_steps"]),
    (lambda: Foaw(0.0, T, 5), ValueError, ["Foaw", "resolution", "> 0"]),
    (lambda: Foaw(R, -T, 5), ValueError, ["Foaw", "period"]),
    (lambda: Foaw(R, T, 5, -0.5), ValueError, ["noise_band", ">= 0", "got -0.5"]),
    (lambda: Foaw(R, T, 5, math.nan), ValueError, ["noise_band", "NaN"]),
    (lambda: Foaw(R, T, 5, math.inf), ValueError, ["noise_band", "inf"]),
    (lambda: Foaw(R, T, 5, fit="least"), ValueError, ["fit", '"end", "best"', '"least"']),
    (lambda: Foaw(R, T, 5, fit=2), TypeError, ["fit"]),
    (lambda: Foaw(R, T, 5, noise_band="1"), TypeError, ["noise_band"]),
    (lambda: KalmanFilter(R, T, 0.0), ValueError, ["KalmanFilter", "accel_noise", "> 0"]),
    (lambda: KalmanFilter(R, T, -1.0), ValueError, ["accel_noise", "got -1"]),
    (lambda: KalmanFilter(R, T, math.nan), ValueError, ["accel_noise"]),
    (lambda: KalmanFilter(R, T, 1e300), ValueError, ["accel_noise", "1e150"]),
    (lambda: KalmanFilter(R, T, 1.0, meas_var=0.0), ValueError, ["meas_var", "> 0"]),
    (lambda: KalmanFilter(R, T, 1.0, meas_var=math.inf), ValueError, ["meas_var"]),
    (lambda: KalmanFilter(R, T, 1.0, init_vel_var=-1.0), ValueError, ["init_vel_var", ">= 0"]),
    (lambda: KalmanFilter(R, T, 1.0, meas_var="x"), TypeError, ["meas_var"]),
    (lambda: KalmanFilter(R, T), TypeError, ["accel_noise"]),
    (lambda: KalmanFilter(R, 0.0, 1.0), ValueError, ["KalmanFilter", "period"]),
    (
        lambda: TrackingLoop(R, T, 200.0),
        ValueError,
        ["TrackingLoop", "bandwidth_hz", "(0, 131.848", "got 200"],
    ),
    (lambda: TrackingLoop(R, T, 0.0), ValueError, ["bandwidth_hz", "got 0"]),
    (lambda: TrackingLoop(R, T, -5.0), ValueError, ["bandwidth_hz"]),
    (lambda: TrackingLoop(R, T, math.nan), ValueError, ["bandwidth_hz"]),
    (lambda: TrackingLoop(R, math.inf, 1.0), ValueError, ["TrackingLoop", "period"]),
    (lambda: TrackingLoop(R, T, 10.0, snap_to_zero="yes"), TypeError, ["snap_to_zero"]),
    (lambda: TrackingLoop.max_bandwidth_hz(0.0), ValueError, ["period", "> 0"]),
    (lambda: Foaw(R, T, 5).process(np.array([1.0])), TypeError, ["Foaw.process", "counts"]),
    (lambda: KalmanFilter(R, T, 1.0).update(0.5), TypeError, ["count"]),
    (
        lambda: TrackingLoop(R, T, 1.0).process(np.zeros((2, 2), dtype=np.int64)),
        ValueError,
        ["counts", "one-dimensional"],
    ),
    (lambda: Euler(R, T).update(1.5), TypeError, ["count"]),
    (
        lambda: Euler(R, T).process(np.array([1.0, 2.0])),
        TypeError,
        ["process", "counts", "integers", "float64"],
    ),
    (lambda: Euler(R, T).process(np.array([True, False])), TypeError, ["counts", "bool"]),
    (
        lambda: Euler(R, T).process(np.zeros((2, 3), dtype=np.int64)),
        ValueError,
        ["counts", "one-dimensional", "(2, 3)"],
    ),
    (
        lambda: Euler(R, T).process(np.array([2**64 - 1], dtype=np.uint64)),
        ValueError,
        ["counts", "int64"],
    ),
    (lambda: unwrap_counts([1, 2], 12), ValueError, ["unwrap_counts", "bits", "8, 16, 32"]),
    (lambda: unwrap_counts([1, 2], 64), ValueError, ["bits"]),
    (lambda: unwrap_counts([1, 70000], 16), ValueError, ["raw", "16-bit", "70000 at index 1"]),
    (lambda: unwrap_counts([0.5], 16), TypeError, ["raw"]),
    (
        lambda: unwrap_counts(np.zeros((2, 2), dtype=int), 16),
        ValueError,
        ["raw", "one-dimensional"],
    ),
]


@pytest.mark.parametrize("call, exc, words", CASES)
def test_bad_input_raises_clear_error(call, exc, words) -> None:
    with pytest.raises(exc) as info:
        call()
    # pyo3 names the argument of a failed conversion in a PEP 678 note
    # ("while processing 'pulses_per_rev'"), shown in every traceback.
    message = " ".join([str(info.value), *getattr(info.value, "__notes__", [])])
    for word in words:
        assert word in message, f"{word!r} not in {message!r}"
    err = info.value
    if isinstance(err, ParameterError):  # its parts are those of its message
        assert str(err) == f"{err.context}: {err.reason}"
        assert err.reason == f"{err.parameter} must be {err.expected}, got {err.got}"


@pytest.mark.parametrize(
    "call, context, parameter, got",
    [
        (lambda: Encoder(0), "Encoder", "pulses_per_rev", "0"),
        (lambda: Encoder(100, phase=1.0), "Encoder", "phase", "1.0"),
        (
            lambda: BackwardDifference(R, 0.0, min_pulses=1, max_steps=1),
            "BackwardDifference",
            "period",
            "0.0",
        ),
        (
            lambda: BackwardDifference(R, T, min_pulses=1, max_steps=0),
            "BackwardDifference",
            "max_steps",
            "0",
        ),
    ],
)
def test_the_core_names_the_parameter_as_an_attribute(
    call, context: str, parameter: str, got: str
) -> None:
    with pytest.raises(ParameterError) as info:
        call()
    assert (info.value.context, info.value.parameter, info.value.got) == (context, parameter, got)


def test_estimators_survive_extreme_counts() -> None:
    """Counts at the ends of int64 give finite estimates, never a panic."""
    extremes = np.array([2**63 - 1, -(2**63), 2**63 - 1, 0, -(2**63) + 1], dtype=np.int64)
    for est in (
        BackwardDifference(R, T, min_pulses=2, max_steps=3),
        Euler(R, T),
        FixedWindow(R, T, 2),
        Foaw(R, T, 3),
        Foaw(R, T, 3, fit="best"),
        KalmanFilter(R, T, 1.0),
        KalmanFilter(R, T, 1e100, meas_var=1e-30),
        TrackingLoop(R, T, 100.0),
    ):
        out = est.process(extremes)
        assert np.all(np.isfinite(out.velocity))
        assert math.isfinite(est.update(2**63 - 1))
