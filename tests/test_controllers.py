"""The control law against a direct Python evaluation of the paper's section 3 (eq. 22-29)
with the control step of docs/method.rst, "Discrete-time semantics"."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from encoder_ctrl import FrictionParams
from encoder_ctrl.controllers import DecompositionController, NominalController, PDController
from encoder_ctrl.preset import PAPER
from encoder_ctrl.references import CosineReference, RampReference, SampledReference

NOMINAL = FrictionParams.paper()
M, T = PAPER["inertia"], PAPER["period"]


def sgn(x: float) -> float:
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)


class ReferenceLaw:
    """The paper's eq. 22-29 with the discretisation of "Discrete-time semantics", literally."""

    def __init__(self, inertia, nominal, period, *, lam=200.0, kappa=160.0, eps=0.1,
                 eps_p=(0.05,) * 4, rho=1.0, rho_p=None, limit=None,
                 adaptive=True, robust=True):  # fmt: skip
        self.M, self.n, self.T = inertia, nominal, period
        self.lam, self.kappa, self.eps, self.eps_p, self.rho = lam, kappa, eps, eps_p, rho
        self.rho_p = rho_p or [
            0.1 * abs(v)
            for v in (nominal.viscous, nominal.coulomb, nominal.static, nominal.stribeck)
        ]
        self.limit, self.adaptive, self.robust = limit, adaptive, robust
        self.integral = [0.0] * 4
        self.u_pc = [0.0] * 4

    def update(self, q, v, q_ref, v_ref, a_ref):
        n = self.n
        e, ed = q - q_ref, v - v_ref
        r = ed + self.lam * e
        a = a_ref - 2 * self.lam * ed - self.lam**2 * e
        ex = math.exp(-n.stribeck * v * v)
        tau0 = self.M * a + n.viscous * v + (n.coulomb + n.static * ex) * sgn(v)
        y = [v, sgn(v), ex * sgn(v), -n.static * v * v * ex * sgn(v)]
        f = [yi * r for yi in y]
        adaptive = parametric = nonparametric = 0.0
        if self.adaptive:
            self.integral = [i + self.T * fi for i, fi in zip(self.integral, f)]
            self.u_pc = [-self.kappa * i for i in self.integral]
            adaptive = sum(yi * ui for yi, ui in zip(y, self.u_pc))
        if self.robust:
            u_pv = [
                -rho * (fi / abs(fi) if abs(fi) >= ep else fi / ep)
                for rho, fi, ep in zip(self.rho_p, f, self.eps_p)
            ]
            parametric = sum(yi * ui for yi, ui in zip(y, u_pv))
            nonparametric = -self.rho * (r / abs(r) if abs(r) >= self.eps else r / self.eps)
        tau = tau0 + adaptive + parametric + nonparametric
        if self.limit is not None:
            tau = min(max(tau, -self.limit), self.limit)
        return tau, (tau0, adaptive, parametric, nonparametric)


# Inputs spanning both sides of every boundary layer: |r| around eps = 0.1
# (e ~ 5e-4 rad with lambda = 200) and |f_i| around eps_pi = 0.05; exact
# zeros for sgn(0).
velocities = st.one_of(st.just(0.0), st.floats(-0.05, 0.05), st.floats(-2.0, 2.0))
errors = st.one_of(st.just(0.0), st.floats(-2e-3, 2e-3))
samples = st.tuples(errors, velocities, st.floats(-0.01, 0.01), st.floats(-0.01, 0.01),
                    st.floats(-0.1, 0.1))  # fmt: skip


def close(a: float, b: float, scale: float = 1.0) -> bool:
    # Differences come only from summation order (nalgebra's dot vs Python's
    # sum): a few ulps of the largest term.
    return abs(a - b) <= 1e-12 * max(scale, abs(a), abs(b))


@settings(max_examples=80, deadline=None)
@given(
    seq=st.lists(samples, min_size=1, max_size=300),
    adaptive=st.booleans(),
    robust=st.booleans(),
    limit=st.one_of(st.none(), st.floats(0.5, 20.0)),
)
def test_law_matches_direct_evaluation(seq, adaptive, robust, limit) -> None:
    ours = DecompositionController(M, NOMINAL, T, torque_limit=limit, adaptive=adaptive,
                                   robust=robust)  # fmt: skip
    ref = ReferenceLaw(M, NOMINAL, T, limit=limit, adaptive=adaptive, robust=robust)
    for e, v, q_ref, v_ref, a_ref in seq:
        q = q_ref + e
        tau = ours.update(q, v, q_ref, v_ref, a_ref)
        tau_ref, terms_ref = ref.update(q, v, q_ref, v_ref, a_ref)
        scale = max(abs(t) for t in terms_ref) + 1.0
        assert close(tau, tau_ref, scale), (tau, tau_ref)
        for ours_term, ref_term in zip(ours.terms, terms_ref):
            assert close(ours_term, ref_term, scale)
        if limit is not None:
            assert abs(tau) <= limit
    np.testing.assert_allclose(ours.adaptive_estimate, ref.u_pc, rtol=1e-9, atol=1e-15)


def test_adaptive_integral_over_many_steps() -> None:
    """10^4 steps of a persistent error: the rectangle rule including the
    present sample, I(k) = I(k-1) + T Y^T r, accumulated exactly as Python does."""
    ours = DecompositionController(M, NOMINAL, T)
    ref = ReferenceLaw(M, NOMINAL, T)
    for k in range(10_000):
        t = k * T
        args = (1e-4 * math.sin(3 * t), 0.02 * math.cos(2 * t), 0.0, 0.0, 0.0)
        ours.update(*args)
        ref.update(*args)
    np.testing.assert_allclose(ours.adaptive_estimate, ref.u_pc, rtol=1e-10)
    assert np.all(np.abs(ours.adaptive_estimate) > 0)
    ours.reset()
    assert np.all(ours.adaptive_estimate == 0)


def test_boundary_layers_both_sides_and_sgn_zero() -> None:
    c = DecompositionController(M, NOMINAL, T, adaptive=False, nonparametric_bound=1.0,
                                param_variation_bounds=(0.0, 0.0, 0.0, 0.0))  # fmt: skip
    lam = 200.0
    # r = lambda e with v = v_ref = 0: u_u = -rho r / eps inside, -rho sgn(r) outside.
    for r, expected in [(0.05, -0.5), (-0.05, 0.5), (0.1, -1.0), (0.3, -1.0), (-0.3, 1.0)]:
        c.update(r / lam, 0.0, 0.0, 0.0, 0.0)
        assert c.terms.nonparametric_robust == pytest.approx(expected, rel=1e-12)
    # sgn(0) = 0: at v = 0 the friction terms of tau0 and Y vanish.
    c.update(0.0, 0.0, 0.0, 0.0, 0.0)
    assert c.terms == (0.0, 0.0, 0.0, 0.0)
    # Parametric layer: f_2 = sgn(v) r. Inside |f| < 0.05 it is linear.
    p = DecompositionController(M, NOMINAL, T, adaptive=False, nonparametric_bound=0.0,
                                param_variation_bounds=(0.0, 1.0, 0.0, 0.0))  # fmt: skip
    p.update(0.02 / lam, 1.0, 0.0, 1.0, 0.0)  # v = 1 > 0, r = 0.02
    assert p.terms.parametric_robust == pytest.approx(-1.0 * 0.02 / 0.05)
    p.update(0.2 / lam, 1.0, 0.0, 1.0, 0.0)  # r = 0.2: saturated
    assert p.terms.parametric_robust == pytest.approx(-1.0)


def test_baselines() -> None:
    pd = PDController(M)
    nominal = NominalController(M, NOMINAL)
    full = DecompositionController(M, NOMINAL, T, adaptive=False, robust=False)
    for args in [(1e-4, 0.01, 0.0, 0.0, 0.3), (0.0, -0.2, 1e-3, 0.0, 0.0)]:
        q, v, qr, vr, ar = args
        e, ed = q - qr, v - vr
        a = ar - 400 * ed - 40000 * e
        assert pd.update(*args) == pytest.approx(M * a, rel=1e-14)
        assert nominal.update(*args) == pytest.approx(full.update(*args), rel=1e-14)
    assert PDController(M, torque_limit=0.1).update(0.0, 0.0, 1.0, 0.0, 0.0) == 0.1


def test_references() -> None:
    c = CosineReference()
    assert (c.amplitude, c.angular_frequency) == (0.003, 0.5 * math.pi)
    q, qd, qdd = c.at(1.0)
    assert q == pytest.approx(0.003) and qd == pytest.approx(0.003 * 0.5 * math.pi)
    assert qdd == pytest.approx(0.0, abs=1e-15)
    t = np.linspace(0, 8, 101)
    qs, qds, qdds = c.sample(t)
    np.testing.assert_allclose(qs, 0.003 * (1 - np.cos(0.5 * np.pi * t)), rtol=1e-14, atol=1e-18)
    assert RampReference(0.01, start=0.5).at(2.0) == pytest.approx((0.52, 0.01, 0.0))
    s = SampledReference(qs, qds, qdds, t[1] - t[0])
    # t / period is not always an exact integer in floating point: a lerp by ~1e-15.
    np.testing.assert_allclose(s.sample(t)[0], qs, rtol=1e-12, atol=1e-18)
    mid = s.at(0.5 * (t[3] + t[4]))
    assert mid[0] == pytest.approx(0.5 * (qs[3] + qs[4]))
    assert s.at(100.0)[0] == qs[-1] and s.at(-1.0)[0] == qs[0]


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: DecompositionController(0.0, NOMINAL, T), ["inertia", "> 0"]),
        (lambda: DecompositionController(M, NOMINAL, -T), ["period"]),
        (lambda: DecompositionController(M, NOMINAL, T, error_pole=0.0), ["error_pole"]),
        (lambda: DecompositionController(M, NOMINAL, T, adaptation_gain=-1.0), ["adaptation_gain"]),
        (lambda: DecompositionController(M, NOMINAL, T, boundary_layer=0.0), ["boundary_layer"]),
        (
            lambda: DecompositionController(
                M, NOMINAL, T, param_boundary_layers=(0.05, 0.0, 0.05, 0.05)
            ),
            ["param_boundary_layers"],
        ),  # fmt: skip
        (
            lambda: DecompositionController(M, NOMINAL, T, nonparametric_bound=-1.0),
            ["nonparametric_bound"],
        ),  # fmt: skip
        (
            lambda: DecompositionController(M, NOMINAL, T, param_variation_bounds=(1, 1, -1, 1)),
            ["param_variation_bounds"],
        ),  # fmt: skip
        (lambda: DecompositionController(M, NOMINAL, T, torque_limit=0.0), ["torque_limit"]),
        (lambda: PDController(M, error_pole=math.nan), ["error_pole"]),
        (lambda: NominalController(M, NOMINAL, torque_limit=-2.0), ["torque_limit"]),
        (lambda: CosineReference(amplitude=math.inf), ["amplitude"]),
        (lambda: RampReference(math.nan), ["velocity"]),
        (lambda: SampledReference([0.0, 1.0], [0.0], [0.0, 0.0], 1.0), ["velocity", "as long"]),
        (lambda: SampledReference([], [], [], 1.0), ["position", "at least one"]),
        (lambda: SampledReference([0.0], [0.0], [0.0], 0.0), ["period"]),
        (
            lambda: SampledReference([0.0, math.nan], [0.0, 0.0], [0.0, 0.0], 1.0),
            ["position", "finite", "index 1"],
        ),  # fmt: skip
    ],
)
def test_bad_input(call, words) -> None:
    with pytest.raises(ValueError) as info:
        call()
    for w in words:
        assert w in str(info.value), str(info.value)


def test_nominal_of_wrong_type() -> None:
    with pytest.raises(TypeError) as info:
        DecompositionController(M, object(), T)
    message = str(info.value)
    assert "nominal" in message and "FrictionParams or a FrictionConfig" in message, message
    c = DecompositionController(M, FrictionParams(1.0, 2.0, 3.0, 4.0), T)
    assert c.nominal == FrictionParams(1.0, 2.0, 3.0, 4.0)
    np.testing.assert_allclose(c.param_variation_bounds, [0.1, 0.2, 0.3, 0.4])
