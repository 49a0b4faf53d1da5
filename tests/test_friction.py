"""friction_torque (eq. 13) and FrictionParams against an independent numpy formula."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import encoder_ctrl as ec
from encoder_ctrl.preset import PAPER


def eq13(v, q, b, fc, fs, ft, w=0.0, period=1.0, phase=0.0):
    """Eq. 13 written out independently: B v + (Fc + Fs e^{-Ft v^2} + w sin(.)) sgn(v)."""
    v = np.asarray(v, dtype=float)
    return b * v + (fc + fs * np.exp(-ft * v**2) + w * np.sin(2 * np.pi * q / period + phase)) * (
        np.sign(v)
    )


def test_paper_values_are_table_1_from_the_preset():
    p = ec.FrictionParams.paper()
    assert isinstance(p, ec.FrictionParams)
    assert (p.viscous, p.coulomb, p.static, p.stribeck) == (
        PAPER["viscous_friction"],
        PAPER["coulomb_friction"],
        PAPER["static_friction"],
        PAPER["stribeck"],
    )
    assert p.breakaway == PAPER["coulomb_friction"] + PAPER["static_friction"]
    # The paper's Table 1 (eq. 13-15; the preset must hold exactly these).
    assert (p.viscous, p.coulomb, p.static, p.stribeck) == (3.67, 2.64, 5.27, 40.0)


def test_equality_repr_pickle():
    p = ec.FrictionParams(1.0, 2.0, 3.0, 4.0)
    assert p == ec.FrictionParams(1.0, 2.0, 3.0, 4.0)
    assert p != ec.FrictionParams(1.0, 2.0, 3.0, 5.0)
    assert repr(p) == "FrictionParams(viscous=1.0, coulomb=2.0, static=3.0, stribeck=4.0)"
    q = pickle.loads(pickle.dumps(p))
    assert q == p and isinstance(q, ec.FrictionParams)
    kw = ec.FrictionParams(viscous=1.0, coulomb=2.0, static=3.0, stribeck=4.0)
    assert kw == p
    # Immutable value objects: hashable, consistently with ==.
    assert hash(kw) == hash(p) and len({p, kw, ec.FrictionParams.paper()}) == 2
    negative_zero = ec.FrictionParams(-0.0, 2.0, 3.0, 4.0)
    assert hash(negative_zero) == hash(ec.FrictionParams(0.0, 2.0, 3.0, 4.0))
    with pytest.raises(AttributeError):
        p.viscous = 2.0


def test_scalar_in_float_out_and_zero_at_rest():
    p = ec.FrictionParams.paper()
    f = ec.friction_torque(0.1, p)
    assert isinstance(f, float)
    assert f == pytest.approx(float(eq13(0.1, 0.0, 3.67, 2.64, 5.27, 40.0)), rel=1e-15)
    assert ec.friction_torque(0.0, p) == 0.0
    assert ec.friction_torque(-0.0, p) == 0.0


@settings(max_examples=50, deadline=None)
@given(
    b=st.floats(0, 10),
    fc=st.floats(0.01, 10),
    fs=st.floats(0, 10),
    ft=st.floats(0, 1000),
    w_fraction=st.floats(-0.99, 0.99),
    period=st.floats(1e-4, 10),
    phase=st.floats(-4, 4),
    v=st.lists(st.floats(-5, 5), min_size=1, max_size=20),
    q=st.floats(-10, 10),
)
def test_array_matches_independent_formula(b, fc, fs, ft, w_fraction, period, phase, v, q):
    p = ec.FrictionParams(b, fc, fs, ft)
    w = w_fraction * fc
    got = ec.friction_torque(np.array(v), p, position=q, ripple=(w, period, phase))
    want = eq13(v, q, b, fc, fs, ft, w, period, phase)
    # Same formula evaluated in a different order: a few ulps of the largest
    # term (B |v| + Fc + Fs + |w|), plus the rounding of the ripple's angle
    # 2 pi q / L + phi (up to 2e5 rad here), which the sine passes on
    # times |w| (found by Hypothesis: q = 3, L = 1e-4 differed by 1.5e-11).
    eps = np.finfo(float).eps
    angle = abs(2 * np.pi * q / period) + abs(phase)
    scale = b * np.abs(v) + fc + fs + abs(w) + abs(w) * angle
    assert np.all(np.abs(got - want) <= 8 * eps * scale)
    # Friction never pushes along the motion: sign(F) = sign(v) (|w| < Fc).
    assert np.all(np.sign(got) == np.sign(v))


def test_shapes_and_broadcasting():
    p = ec.FrictionParams.paper()
    v = np.linspace(-1, 1, 12).reshape(3, 4)
    q = np.linspace(0, 1e-3, 4)
    out = ec.friction_torque(v, p, position=q, ripple=(0.1, 1e-3, 0.0))
    assert out.shape == (3, 4) and out.dtype == np.float64
    assert out == pytest.approx(eq13(v, q, 3.67, 2.64, 5.27, 40.0, 0.1, 1e-3, 0.0), rel=1e-14)
    assert ec.friction_torque([0.1, -0.1], p).shape == (2,)
    assert ec.friction_torque(np.array([], dtype=float), p).shape == (0,)
    assert ec.friction_torque(np.arange(3), p).shape == (3,)  # integers are fine
    with pytest.raises(ValueError, match="broadcast"):
        ec.friction_torque(np.ones(3), p, position=np.ones(2))


def test_odd_without_ripple():
    p = ec.FrictionParams.paper()
    v = np.geomspace(1e-6, 10, 50)
    assert np.array_equal(ec.friction_torque(-v, p), -ec.friction_torque(v, p))


def test_bad_input():
    p = ec.FrictionParams.paper()
    with pytest.raises(ValueError, match=r"velocity must be finite everywhere, got NaN at index 1"):
        ec.friction_torque([0.1, math.nan], p)
    with pytest.raises(ValueError, match=r"friction_torque: position must be finite"):
        ec.friction_torque(0.1, p, position=math.inf)
    with pytest.raises(ValueError, match=r"friction_torque: ripple_amplitude must be 0 or smaller"):
        ec.friction_torque(0.1, p, ripple=(2.64, 1e-3, 0.0))
    with pytest.raises(ValueError, match=r"friction_torque: ripple_period must be a finite number"):
        ec.friction_torque(0.1, p, ripple=(0.1, 0.0, 0.0))
    with pytest.raises(TypeError, match="params must be a FrictionParams"):
        ec.friction_torque(0.1, (3.67, 2.64, 5.27, 40.0))
    with pytest.raises(TypeError, match="ripple must be None or a tuple"):
        ec.friction_torque(0.1, p, ripple=0.1)
    with pytest.raises(TypeError, match="array of real numbers"):
        ec.friction_torque(np.array(["a"]), p)
    with pytest.raises(TypeError):
        ec.FrictionParams("a", 1.0, 1.0, 1.0)
