"""Velocity estimators: the paper's bounds on known motions, the estimator rule of
docs/method.rst ("Discrete-time semantics") against a direct Python transcription,
streaming against bulk, and replay of real encoder logs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from encoder_ctrl import (
    BackwardDifference,
    Differentiator,
    Encoder,
    Estimates,
    Euler,
    FixedWindow,
)
from encoder_ctrl.cli import read_counts
from reference import backward_difference, differentiator, fixed_window

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# ---------------------------------------------------------------- motions


@st.composite
def motions(draw: st.DrawFn) -> dict:
    """A smooth motion with a closed form: offset + ramp + sinusoids + a
    parabola (a reversal at t0), sampled by a random encoder at random T.
    Each term may be absent; all absent is a standstill."""
    pulses_per_rev = draw(st.integers(100, 2_000_000))
    resolution = 2 * math.pi / pulses_per_rev
    period = draw(st.floats(1e-4, 1e-2))
    n = draw(st.integers(50, 1500))
    duration = n * period
    # Amplitudes in counts, so every encoder sees comparable motion.
    use = draw(st.lists(st.booleans(), min_size=3, max_size=3))
    offset = draw(st.floats(-1e6, 1e6)) * resolution
    ramp = (draw(st.floats(-3.0, 3.0)) if use[0] else 0.0) * resolution / period
    sines = []
    if use[1]:
        for _ in range(draw(st.integers(1, 3))):
            amp = draw(st.floats(0.0, 3000.0)) * resolution
            omega = draw(st.floats(0.2, 20.0)) * 2 * math.pi / duration
            sines.append((amp, omega, draw(st.floats(0, 2 * math.pi))))
    parabola = (
        (draw(st.floats(-2.0, 2.0)) * resolution / duration**2, draw(st.floats(0, duration)))
        if use[2]
        else (0.0, 0.0)
    )
    return {
        "encoder": Encoder(
            pulses_per_rev,
            phase=draw(st.floats(0.0, 1.0, exclude_max=True)),
            edge_tolerance=draw(st.sampled_from([0.0, 0.0, 0.2, 0.49])),
            seed=draw(st.integers(0, 2**32)),
        ),
        "period": period,
        "n": n,
        "terms": (offset, ramp, sines, parabola),
    }


def positions(motion: dict) -> np.ndarray:
    offset, ramp, sines, (curv, t0) = motion["terms"]
    t = np.arange(motion["n"]) * motion["period"]
    q = offset + ramp * t + curv * (t - t0) ** 2
    for amp, omega, phi in sines:
        q = q + amp * np.sin(omega * t + phi)
    return q


estimator_params = st.tuples(st.integers(1, 200), st.integers(1, 400))


@SETTINGS
@given(motion=motions(), params=estimator_params)
def test_bounds_hold_at_every_sample(motion: dict, params: tuple[int, int]) -> None:
    """eq. 6 at every sample with j >= 1; eq. 12 whenever the search ended on
    the threshold (|s_j| >= s, which includes every j < m).

    With uneven edges (tolerance tol) the count error q/R - phase - c lies in
    [-tol, 1 + tol), so |vbar - vhat| < (1 + 2 tol) R/(jT) = R_w/(jT): the
    tight bound, tested with a slack of 1e-6 counts for the rounding of q/R
    (|q/R| <= ~1e7 here, so that rounding is ~1e-9 counts). The paper's
    2R/(jT) follows for tol < 0.5 and is tested as the certified `bound`.
    """
    min_pulses, max_steps = params
    enc: Encoder = motion["encoder"]
    T = motion["period"]
    R = enc.resolution
    q = positions(motion)
    counts = enc.counts(q)
    est = BackwardDifference(R, T, min_pulses=min_pulses, max_steps=max_steps).process(counts)
    k = np.arange(1, len(q))
    j = est.window[1:]
    assert np.all((j >= 1) & (j <= np.minimum(k, max_steps)))
    vbar = (q[k] - q[k - j]) / (j * T)
    err = np.abs(vbar - est.velocity[1:])
    assert np.all(err <= est.bound[1:])
    np.testing.assert_allclose(est.bound[1:], 2 * R / (j * T), rtol=1e-15)
    tight = (1 + 2 * enc.edge_tolerance) + 1e-6
    assert np.all(err * j * T / R <= tight), float(np.max(err * j * T / R))
    pulses = np.abs(counts[k] - counts[k - j])
    on_threshold = pulses >= min_pulses
    assert np.all(on_threshold[j < np.minimum(k, max_steps)])
    vhat = est.velocity[1:][on_threshold]
    assert np.all(err[on_threshold] <= np.abs(vhat) * 2 / min_pulses)
    # Tighter, eq. 9 with uneven edges: r_j <= (1 + 2 tol) / |s_j|.
    assert np.all(err[on_threshold] * pulses[on_threshold] <= np.abs(vhat) * tight)


def test_uneven_edges_really_widen_the_bound() -> None:
    """The widening to (1 + 2 tol) R/(jT) is needed: on a slow ramp with
    tol = 0.45 the error exceeds the ideal encoder's R/(jT), and stays
    within R_w/(jT)."""
    enc = Encoder(100_000, edge_tolerance=0.45, seed=3)
    ideal = Encoder(100_000)
    T = 1e-3
    q = np.arange(200_000) * T * 0.37 * enc.resolution / T  # 0.37 counts per sample
    worst = {}
    for name, e in (("uneven", enc), ("ideal", ideal)):
        est = BackwardDifference(e.resolution, T, min_pulses=5, max_steps=100).process(e.counts(q))
        k = np.arange(1, len(q))
        j = est.window[1:]
        err = np.abs((q[k] - q[k - j]) / (j * T) - est.velocity[1:])
        worst[name] = float(np.max(err * j * T / e.resolution))
    assert worst["ideal"] <= 1.0 + 1e-6
    assert 1.0 < worst["uneven"] <= 1.9 + 1e-6


@SETTINGS
@given(
    n=st.integers(1, 2000),
    count=st.integers(-(2**62), 2**62),
    params=estimator_params,
)
def test_standstill_is_exact_zero_at_the_cap(n: int, count: int, params: tuple[int, int]) -> None:
    min_pulses, max_steps = params
    est = BackwardDifference(1e-3, 1e-3, min_pulses=min_pulses, max_steps=max_steps).process(
        np.full(n, count, dtype=np.int64)
    )
    assert np.all(est.velocity == 0.0)
    np.testing.assert_array_equal(est.window, np.minimum(np.arange(n), max_steps))
    assert np.all(est.window[max_steps:] == max_steps)


# -------------------------------------------------- the rule, transcribed


@st.composite
def count_sequences(draw: st.DrawFn) -> list[int]:
    """Counts with constant stretches, slow creeping, fast runs, reversals
    and jitter, starting anywhere from 0 to near +-2^40 (and beyond)."""
    c = draw(st.sampled_from([0, 2**40, -(2**40), 2**40 - 7, -(2**40) + 3, 2**60]))
    out: list[int] = []
    for _ in range(draw(st.integers(1, 12))):
        kind = draw(st.sampled_from(["constant", "creep", "run", "jitter"]))
        length = draw(st.integers(1, 120))
        if kind == "constant":
            out.extend([c] * length)
        elif kind == "creep":
            every = draw(st.integers(2, 40))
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
            for d in draw(st.lists(st.integers(-3, 3), min_size=length, max_size=length)):
                c += d
                out.append(c)
    return out


@settings(max_examples=150, deadline=None)
@given(counts=count_sequences(), params=estimator_params, split=st.floats(0, 1))
def test_rust_equals_python_transcription(
    counts: list[int], params: tuple[int, int], split: float
) -> None:
    min_pulses, max_steps = params
    R, T = 6.135923151542565e-06, 1e-3
    v_ref, j_ref = backward_difference(counts, R, T, min_pulses, max_steps)
    arr = np.array(counts, dtype=np.int64)
    # Bulk, in two pieces (continuing from the present state)...
    bulk = BackwardDifference(R, T, min_pulses=min_pulses, max_steps=max_steps)
    cut = int(split * len(arr))
    first, rest = bulk.process(arr[:cut]), bulk.process(arr[cut:])
    velocity = np.concatenate([first.velocity, rest.velocity])
    window = np.concatenate([first.window, rest.window])
    np.testing.assert_array_equal(window, j_ref)
    np.testing.assert_array_equal(velocity, np.array(v_ref))  # exact, to the bit
    # ...and streaming, one update at a time: identical.
    stream = BackwardDifference(R, T, min_pulses=min_pulses, max_steps=max_steps)
    for k, c in enumerate(counts):
        assert stream.update(c) == v_ref[k]
        assert stream.window == j_ref[k]
        assert stream.velocity == v_ref[k]
        expected_bound = math.inf if j_ref[k] == 0 else 2 * R * (1.0 / (j_ref[k] * T))
        assert stream.bound == expected_bound


@settings(max_examples=80, deadline=None)
@given(counts=count_sequences(), steps=st.integers(1, 50))
def test_fixed_window_and_euler_equal_transcription(counts: list[int], steps: int) -> None:
    R, T = 1e-4, 2e-3
    arr = np.array(counts, dtype=np.int64)
    v_ref, j_ref = fixed_window(counts, R, T, steps)
    est = FixedWindow(R, T, steps).process(arr)
    np.testing.assert_array_equal(est.velocity, v_ref)
    np.testing.assert_array_equal(est.window, j_ref)
    v1, j1 = fixed_window(counts, R, T, 1)
    eul = Euler(R, T).process(arr)
    np.testing.assert_array_equal(eul.velocity, v1)
    np.testing.assert_array_equal(eul.window, j1)
    # Euler outputs multiples of v_R = R/T only (eq. 7).
    np.testing.assert_allclose(eul.velocity / (R / T), np.round(eul.velocity / (R / T)))


@settings(max_examples=80, deadline=None)
@given(counts=count_sequences(), cutoff=st.floats(0.1, 1000.0), period=st.floats(1e-4, 1e-2))
def test_differentiator_equals_transcription(
    counts: list[int], cutoff: float, period: float
) -> None:
    R = 1e-4
    est = Differentiator(R, period, cutoff).process(np.array(counts, dtype=np.int64))
    np.testing.assert_array_equal(est.velocity, differentiator(counts, R, period, cutoff))
    assert est.window[0] == 0 and np.all(est.window[1:] == 1)
    assert np.all(np.isinf(est.bound))


@pytest.mark.parametrize(
    "make",
    [
        lambda: Differentiator(1e-3, 1e-3),
        lambda: BackwardDifference(1e-3, 1e-3, rel_accuracy=0.05, max_steps=30),
        lambda: Euler(1e-3, 1e-3),
        lambda: FixedWindow(1e-3, 1e-3, 4),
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
    assert b.window == again.window[-1]


def test_rel_accuracy_gives_paper_pulse_counts() -> None:
    for r, s in [(0.02, 100), (0.1, 20), (0.05, 40), (0.01, 200), (0.03, 67), (1.0, 2)]:
        est = BackwardDifference(1e-3, 1e-3, rel_accuracy=r, max_steps=5)
        assert est.min_pulses == s
        assert est.rel_accuracy == pytest.approx(2 / s)


def test_estimates_object() -> None:
    est = Euler(1.0, 1.0).process([0, 1, 3])
    assert isinstance(est, Estimates)
    assert len(est) == 3
    assert est.velocity.dtype == np.float64 and est.window.dtype == np.int64
    assert est.bound[0] == math.inf
    pd = pytest.importorskip("pandas")
    frame = est.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == ["velocity", "window", "bound"]
    np.testing.assert_array_equal(frame["velocity"].to_numpy(), [0.0, 1.0, 2.0])


def test_process_accepts_any_integer_dtype_and_empty() -> None:
    counts = [0, 5, 9, 20]
    ref = BackwardDifference(1e-3, 1e-3, min_pulses=4, max_steps=3).process(counts).velocity
    for dtype in (np.int8, np.int16, np.int32, np.uint16, np.uint32, np.uint64):
        est = BackwardDifference(1e-3, 1e-3, min_pulses=4, max_steps=3)
        np.testing.assert_array_equal(est.process(np.array(counts, dtype=dtype)).velocity, ref)
    empty = Euler(1e-3, 1e-3).process(np.array([], dtype=np.int64))
    assert len(empty) == 0
    # A strided view is copied, not misread.
    long = np.arange(20, dtype=np.int64)
    est = FixedWindow(1.0, 1.0, 1).process(long[::2])
    np.testing.assert_array_equal(est.velocity[1:], 2.0)


def test_memory_is_bounded_by_max_steps() -> None:
    """A window of 2^20 is accepted, one beyond it refused rather than allocated."""
    BackwardDifference(1e-3, 1e-3, min_pulses=1, max_steps=2**20)
    with pytest.raises(ValueError, match="max_steps"):
        BackwardDifference(1e-3, 1e-3, min_pulses=1, max_steps=2**20 + 1)


# ---------------------------------------------------------------- replay

MOUSE_PULSES_PER_REV = 1440  # 12-CPR motor encoder, X4, 30:1 gearbox (assumed)
MOUSE_PERIOD = 0.005


def test_replay_micromouse_logs(micromouse_logs) -> None:
    """Every real log: finite estimates, exact zero at rest, identical to the
    Python transcription."""
    R = 2 * math.pi / MOUSE_PULSES_PER_REV
    for path in micromouse_logs:
        counts = read_counts(path, "leftEncoder")
        for s, m in [(20, 40), (100, 200), (1, 1)]:
            est = BackwardDifference(R, MOUSE_PERIOD, min_pulses=s, max_steps=m).process(counts)
            assert np.all(np.isfinite(est.velocity)), path
            v_ref, j_ref = backward_difference(counts.tolist(), R, MOUSE_PERIOD, s, m)
            np.testing.assert_array_equal(est.velocity, v_ref, err_msg=str(path))
            np.testing.assert_array_equal(est.window, j_ref, err_msg=str(path))
            # At rest: counts constant over the whole window -> exactly 0 at the cap.
            windows = np.lib.stride_tricks.sliding_window_view(counts, m + 1)
            at_rest = np.zeros(len(counts), dtype=bool)
            at_rest[m:] = np.all(windows == windows[:, -1:], axis=1)
            if m <= 40:  # every log rests for 40 samples (0.2 s) somewhere
                assert at_rest.any(), path
            assert np.all(est.velocity[at_rest] == 0.0)
            assert np.all(est.window[at_rest] == m)
            assert np.any(est.velocity != 0.0), path


@pytest.mark.parametrize("steps", [1, 2, 3, 7, 50])
def test_fixed_window_bound_is_2r_over_jt(steps: int) -> None:
    """``bound = 2R/(jT)`` with ``j = min(k, n)``, ``inf`` at ``k = 0``, to the
    last bit (the core forms it as ``2 R (1/(jT))``)."""
    R, T = 2 * math.pi / 4096, 1e-3
    est = FixedWindow(R, T, steps)
    counts = np.arange(3 * steps + 2, dtype=np.int64) * 3
    out = est.process(counts)
    for k in range(len(counts)):
        j = min(k, steps)
        assert out.window[k] == j
        assert out.bound[k] == (math.inf if j == 0 else 2 * R * (1 / (j * T))), k
