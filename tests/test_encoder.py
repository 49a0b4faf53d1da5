"""Encoder quantisation and counter unwrapping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from encoder_ctrl import Encoder, unwrap_counts
from reference import ideal_count


@settings(max_examples=200, deadline=None)
@given(
    pulses=st.integers(1, 10_000_000),
    phase=st.floats(0.0, 1.0, exclude_max=True),
    positions=st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=50),
)
def test_ideal_count_is_floor_of_q_over_r(pulses: int, phase: float, positions: list) -> None:
    enc = Encoder(pulses, phase=phase)
    assert enc.resolution == 2 * math.pi / pulses
    expected = [ideal_count(q, enc.resolution, phase) for q in positions]
    assert [enc.count(q) for q in positions] == expected
    np.testing.assert_array_equal(enc.counts(np.array(positions)), expected)
    # eq. 1 in the form the project fixes: 0 <= q/R - phase - c < 1 (<= 1 in
    # floating point: 1 - 1e-57 rounds to 1).
    frac = np.array(positions) / enc.resolution - phase - np.array(expected)
    assert np.all((frac >= 0) & (frac <= 1))


@settings(max_examples=100, deadline=None)
@given(
    pulses=st.integers(10, 2_000_000),
    tol=st.floats(0.0, 0.5, exclude_max=True),
    seed=st.integers(-(2**63), 2**63 - 1),
    edges=st.lists(st.integers(-(2**40), 2**40), min_size=1, max_size=30),
)
def test_uneven_edges(pulses: int, tol: float, seed: int, edges: list) -> None:
    """Edge i sits within tol counts of its ideal place, depends on (seed, i)
    alone, and the count switches to i exactly at it."""
    enc = Encoder(pulses, edge_tolerance=tol, seed=seed)
    twin = Encoder(pulses, edge_tolerance=tol, seed=seed)
    R = enc.resolution
    for i in edges:
        e = enc.edge_position(i)
        assert e == twin.edge_position(i)
        # e / R carries two roundings of relative 1.1e-16 at |i| up to 2^40.
        assert abs(e / R - i) <= tol + 1e-6 + 1e-15 * abs(i)
        # Relative slack for the rounding of e at |i| up to 2^40 counts.
        eps = max(1e-9, 4e-16 * abs(i)) * R
        if tol > 1e-6:
            assert enc.count(e + eps) == i
            assert enc.count(e - eps) == i - 1
    assert enc.effective_resolution == pytest.approx((1 + 2 * tol) * R)


def test_seed_changes_edges_and_shapes_are_kept() -> None:
    a = Encoder(1000, edge_tolerance=0.3, seed=1)
    b = Encoder(1000, edge_tolerance=0.3, seed=2)
    assert any(a.edge_position(i) != b.edge_position(i) for i in range(10))
    q = np.linspace(-1, 1, 24).reshape(2, 3, 4)
    c = a.counts(q)
    assert c.shape == (2, 3, 4) and c.dtype == np.int64
    assert c[1, 2, 3] == a.count(q[1, 2, 3])
    assert a.counts([]).shape == (0,)
    assert "edge_tolerance=0.3" in repr(a)


@settings(max_examples=100, deadline=None)
@given(
    bits=st.sampled_from([8, 16, 32]),
    signed=st.booleans(),
    start=st.integers(-(2**40), 2**40),
    steps=st.lists(st.floats(-0.49, 0.49), min_size=0, max_size=300),
)
def test_unwrap_recovers_continuous_counts(
    bits: int, signed: bool, start: int, steps: list
) -> None:
    half = 2 ** (bits - 1)
    truth = start + np.concatenate([[0], np.cumsum(np.floor(np.array(steps) * half))]).astype(
        np.int64
    )
    wrapped = (truth % 2**bits).astype(np.int64)
    if signed:
        wrapped = np.where(wrapped >= half, wrapped - 2**bits, wrapped)
    dtype = (
        {8: np.int8, 16: np.int16, 32: np.int32}[bits]
        if signed
        else {
            8: np.uint8,
            16: np.uint16,
            32: np.uint32,
        }[bits]
    )
    raw = wrapped.astype(dtype)
    out = unwrap_counts(raw, bits)
    assert out.dtype == np.int64
    np.testing.assert_array_equal(out - out[0], truth - truth[0])
    assert out[0] == int(raw[0])


def test_unwrap_hand_example() -> None:
    raw = np.array([65530, 65535, 3, 10, 65534], dtype=np.uint16)
    np.testing.assert_array_equal(unwrap_counts(raw, 16), [65530, 65535, 65539, 65546, 65534])
    assert unwrap_counts([], 16).shape == (0,)
