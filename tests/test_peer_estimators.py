"""The peer estimators of docs/method.rst, "Peer estimators" (FOAW, Kalman filter, tracking loop):
the Rust core against a direct Python transcription on Hypothesis count
sequences, streaming against bulk, the configuration kinds, bad input, and
replay of the real logs.

Tolerances, and why:

* FOAW windows are compared exactly: the window tests are integer tests
  in both (the transcription compares Python's exact integers with the
  float product, as docs/method.rst writes them).
* Velocities to 1e-12 relative. FOAW forms ``b_n R / T`` in a different
  order (the transcription divides Python integers exactly first), a few
  ulps apart. The Kalman filter and the tracking loop evaluate the same
  expressions as the core, so they agree to the ulp in practice; 1e-12
  leaves room for a different but equally valid evaluation order. Where the
  estimate crosses zero a relative error is meaningless, so the floor is
  1e-12 of the velocity resolution ``R/T`` (one count per sample).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from encoder_ctrl import (
    Encoder,
    EstimatorConfig,
    Foaw,
    KalmanFilter,
    SimConfig,
    Simulation,
    TrackingLoop,
)
from encoder_ctrl.cli import read_counts
from reference import foaw, kalman, tracking_loop

R, T = 6.135923151542565e-06, 1e-3
RTOL = 1e-12


def assert_close(got: np.ndarray, want: list[float], resolution: float, period: float) -> None:
    want_arr = np.array(want)
    floor = RTOL * resolution / period
    err = np.abs(got - want_arr)
    assert np.all(err <= RTOL * np.abs(want_arr) + floor), float(np.max(err))
    assert np.all(np.isfinite(got))


@st.composite
def count_sequences(draw: st.DrawFn, max_len: int = 60) -> list[int]:
    """Counts with constant stretches, creeping staircases, fast runs,
    reversals and jitter, starting anywhere from 0 to near +-2^40 (and 2^60)."""
    c = draw(st.sampled_from([0, 2**40, -(2**40), 2**40 - 7, 2**60]))
    out: list[int] = []
    for _ in range(draw(st.integers(1, 8))):
        kind = draw(st.sampled_from(["constant", "creep", "run", "jitter"]))
        length = draw(st.integers(1, max_len))
        if kind == "constant":
            out.extend([c] * length)
        elif kind == "creep":
            every = draw(st.integers(1, 12))
            step = draw(st.sampled_from([-1, 1]))
            for i in range(length):
                c += step if i % every == 0 else 0
                out.append(c)
        elif kind == "run":
            step = draw(st.integers(-300, 300))
            for _ in range(length):
                c += step
                out.append(c)
        else:
            for d in draw(st.lists(st.integers(-2, 2), min_size=length, max_size=length)):
                c += d
                out.append(c)
    return out


# A noise band of 0.7 makes n * 0.7 round across an integer (10 * 0.7 == 7.0
# although the double 0.7 is below 0.7): the rounded product is the rule.
noise_bands = st.one_of(
    st.sampled_from([0.0, 0.5, 0.7, 1.0, 1.0, 1.3, 2.0, 3.7]),
    st.floats(0.0, 6.0),
)


def split_process(est: object, counts: list[int], split: float) -> tuple[np.ndarray, np.ndarray]:
    """Bulk in two pieces, continuing from the present state."""
    arr = np.array(counts, dtype=np.int64)
    cut = int(split * len(arr))
    first, rest = est.process(arr[:cut]), est.process(arr[cut:])  # type: ignore[attr-defined]
    return (
        np.concatenate([first.velocity, rest.velocity]),
        np.concatenate([first.window, rest.window]),
    )


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    counts=count_sequences(),
    max_steps=st.integers(1, 40),
    noise_band=noise_bands,
    fit=st.sampled_from(["end", "best"]),
    split=st.floats(0, 1),
)
def test_foaw_equals_transcription(
    counts: list[int], max_steps: int, noise_band: float, fit: str, split: float
) -> None:
    v_ref, j_ref = foaw(counts, R, T, max_steps, noise_band, fit)
    velocity, window = split_process(Foaw(R, T, max_steps, noise_band, fit), counts, split)
    np.testing.assert_array_equal(window, j_ref)  # exactly
    assert_close(velocity, v_ref, R, T)
    stream = Foaw(R, T, max_steps, noise_band, fit)
    for k, c in enumerate(counts):
        stream.update(c)
        assert stream.window == j_ref[k]
        assert stream.velocity == velocity[k]  # streaming == bulk, to the bit
        if fit == "end":
            assert stream.bound == (math.inf if j_ref[k] == 0 else 2 * R * (1.0 / (j_ref[k] * T)))
        else:
            assert stream.bound == math.inf


def test_foaw_rounded_product_decides() -> None:
    """The case the integer rule exists for: at n = 10 one sample is 0.7
    counts off the line; fl(10 * 0.7) = 7.0, so the window is accepted (exact
    arithmetic with the double 0.7 would stop at 9)."""
    counts = [0, 0, 1, 2, 3, 3, 4, 5, 6, 6, 7]
    v_ref, j_ref = foaw(counts, R, T, 10, 0.7)
    est = Foaw(R, T, 10, 0.7).process(counts)
    assert j_ref[-1] == 10 and est.window[-1] == 10
    assert est.velocity[-1] == pytest.approx(0.7 * R / T, rel=1e-15)


@settings(max_examples=80, deadline=None)
@given(
    counts=count_sequences(max_len=120),
    log_q=st.floats(-12, 4),
    meas_var=st.one_of(st.none(), st.floats(1e-14, 1e-6)),
    init_vel_var=st.one_of(st.none(), st.floats(0.0, 1.0)),
    split=st.floats(0, 1),
)
def test_kalman_equals_transcription(
    counts: list[int],
    log_q: float,
    meas_var: float | None,
    init_vel_var: float | None,
    split: float,
) -> None:
    q = 10.0**log_q
    v_ref = kalman(counts, R, T, q, meas_var, init_vel_var)
    velocity, window = split_process(KalmanFilter(R, T, q, meas_var, init_vel_var), counts, split)
    assert_close(velocity, v_ref, R, T)
    np.testing.assert_array_equal(window, np.minimum(np.arange(len(counts)), 1))


@settings(max_examples=80, deadline=None)
@given(
    counts=count_sequences(max_len=120),
    fraction=st.floats(1e-4, 0.999),
    snap=st.booleans(),
    period=st.sampled_from([1e-3, 2.5e-4, 5e-3]),
    split=st.floats(0, 1),
)
def test_tracking_loop_equals_transcription(
    counts: list[int], fraction: float, snap: bool, period: float, split: float
) -> None:
    bandwidth = fraction * TrackingLoop.max_bandwidth_hz(period)
    v_ref = tracking_loop(counts, R, period, bandwidth, snap)
    est = TrackingLoop(R, period, bandwidth, snap)
    velocity, window = split_process(est, counts, split)
    assert_close(velocity, v_ref, R, period)
    np.testing.assert_array_equal(window, np.minimum(np.arange(len(counts)), 1))
    assert est.bound == math.inf


@pytest.mark.parametrize(
    "make",
    [
        lambda: Foaw(1e-3, 1e-3, 30),
        lambda: Foaw(1e-3, 1e-3, 30, 2.0, "best"),
        lambda: KalmanFilter(1e-3, 1e-3, 1.0),
        lambda: TrackingLoop(1e-3, 1e-3, 20.0, snap_to_zero=True),
    ],
)
def test_streaming_equals_bulk_and_reset(make) -> None:
    rng = np.random.default_rng(7)
    counts = np.cumsum(rng.integers(-2, 3, size=3000)).astype(np.int64)
    a, b = make(), make()
    streamed = np.array([a.update(int(c)) for c in counts])
    bulk = b.process(counts)
    np.testing.assert_array_equal(streamed, bulk.velocity)
    assert a.window == bulk.window[-1] and a.bound == bulk.bound[-1]
    b.reset()
    again = b.process(counts)
    np.testing.assert_array_equal(again.velocity, bulk.velocity)


def test_foaw_standstill_is_exact_zero_at_the_cap() -> None:
    for fit in ("end", "best"):
        est = Foaw(R, T, 10_000, fit=fit).process(np.full(30_000, -(2**62), dtype=np.int64))
        assert np.all(est.velocity == 0.0)
        np.testing.assert_array_equal(est.window, np.minimum(np.arange(30_000), 10_000))


def test_foaw_end_fit_bound_holds_against_the_truth() -> None:
    """End-fit's estimate is the n-step backward difference, so eq. 6 holds
    against the true mean velocity over its window (tight bound R/(nT) for
    an ideal encoder, slack 1e-6 counts for the rounding of q/R)."""
    enc = Encoder(200_000, phase=0.3)
    t = np.arange(20_000) * T
    q = 3e-3 * np.sin(2 * np.pi * 0.4 * t) + 2e-4 * t
    counts = enc.counts(q)
    est = Foaw(enc.resolution, T, 300).process(counts)
    k = np.arange(1, len(q))
    j = est.window[1:]
    vbar = (q[k] - q[k - j]) / (j * T)
    err = np.abs(vbar - est.velocity[1:])
    assert np.all(err <= est.bound[1:])
    assert np.max(err * j * T / enc.resolution) <= 1.0 + 1e-6
    assert np.mean(j) > 5  # the window really adapts


def test_kalman_steady_state_gains_are_the_limit_of_the_gain() -> None:
    for q, r in [(1e-7, None), (1e-3, 1e-10), (10.0, None)]:
        f = KalmanFilter(R, T, q, r)
        alpha, beta = f.steady_state_gains()
        assert 0 < alpha < 1 and 0 < beta < 2
        f.process(np.zeros(100_000, dtype=np.int64))
        (p11, p12), (_, p22) = f.covariance
        pm11 = p11 + 2 * T * p12 + T * T * p22 + q * T**3 / 3
        pm21 = p12 + T * p22 + q * T**2 / 2
        s = pm11 + f.meas_var
        assert pm11 / s == pytest.approx(alpha, rel=1e-9)
        assert pm21 / s * T == pytest.approx(beta, rel=1e-9)


def test_tracking_loop_limit_is_stated() -> None:
    limit = TrackingLoop.max_bandwidth_hz(1e-3)
    assert limit == pytest.approx((math.sqrt(2) - 1) / (math.pi * 1e-3))
    assert f"{limit:.2f}" == "131.85"
    TrackingLoop(R, 1e-3, 131.8)
    with pytest.raises(ValueError, match=r"bandwidth_hz must be in \(0, 131\.848"):
        TrackingLoop(R, 1e-3, 131.9)
    with pytest.raises(ValueError, match=r"estimator\.bandwidth_hz: must be in \(0, 131\.848"):
        SimConfig(estimator=EstimatorConfig(kind="tracking_loop", bandwidth_hz=200.0)).validate()


def test_snap_to_zero_makes_rest_exact() -> None:
    counts = np.concatenate([np.arange(200), np.full(3000, 199)]).astype(np.int64)
    snapped = TrackingLoop(R, T, 15.0, snap_to_zero=True).process(counts).velocity
    plain = TrackingLoop(R, T, 15.0).process(counts).velocity
    assert snapped[-1] == 0.0 and plain[-1] != 0.0
    assert abs(plain[-1]) < 0.5 * T * (2 * math.pi * 15.0) ** 2 * R


def test_configuration_kinds_build_the_classes() -> None:
    """The kinds' fields are the constructors' parameter names; a run with
    each equals the class driven by the run's counts."""
    cases = {
        "foaw": (
            dict(max_steps=50, noise_band=2.0, fit="best"),
            lambda: Foaw(R, T, 50, 2.0, "best"),
        ),
        "kalman": (dict(accel_noise=1e-6), lambda: KalmanFilter(R, T, 1e-6)),
        "tracking_loop": (
            dict(bandwidth_hz=20.0, snap_to_zero=True),
            lambda: TrackingLoop(R, T, 20.0, True),
        ),
    }  # fmt: skip
    for kind, (fields, make) in cases.items():
        config = SimConfig.paper().replace(
            duration=0.5, estimator=EstimatorConfig(kind=kind, **fields)
        )
        result = Simulation(config).run(seconds=0.5)
        direct = make().process(result.count).velocity
        np.testing.assert_array_equal(result.velocity_estimate, direct, err_msg=kind)
        again = SimConfig.from_toml_string(config.to_toml())
        assert again == config


# ---------------------------------------------------------------- replay

MOUSE_PULSES_PER_REV = 1440
MOUSE_PERIOD = 0.005


def test_replay_micromouse_logs(micromouse_logs) -> None:
    """Every real log: finite, identical to the transcriptions, exact zero at
    rest for FOAW."""
    R_mouse = 2 * math.pi / MOUSE_PULSES_PER_REV
    for path in micromouse_logs:
        counts = read_counts(path, "leftEncoder")
        for fit in ("end", "best"):
            est = Foaw(R_mouse, MOUSE_PERIOD, 20, 1.0, fit).process(counts)
            v_ref, j_ref = foaw(counts.tolist(), R_mouse, MOUSE_PERIOD, 20, 1.0, fit)
            np.testing.assert_array_equal(est.window, j_ref, err_msg=str(path))
            assert_close(est.velocity, v_ref, R_mouse, MOUSE_PERIOD)
            rest = np.zeros(len(counts), dtype=bool)
            windows = np.lib.stride_tricks.sliding_window_view(counts, 21)
            rest[20:] = np.all(windows == windows[:, -1:], axis=1)
            assert rest.any() and np.all(est.velocity[rest] == 0.0), path
        v = KalmanFilter(R_mouse, MOUSE_PERIOD, 10.0).process(counts).velocity
        assert_close(v, kalman(counts.tolist(), R_mouse, MOUSE_PERIOD, 10.0), R_mouse, MOUSE_PERIOD)
        v = TrackingLoop(R_mouse, MOUSE_PERIOD, 10.0).process(counts).velocity
        ref = tracking_loop(counts.tolist(), R_mouse, MOUSE_PERIOD, 10.0)
        assert_close(v, ref, R_mouse, MOUSE_PERIOD)
