"""The presliding fit: the LuGre bristle stiffness and damping from torque
experiments at rest, against the simulated truth, with noise; its refusals."""

from __future__ import annotations

import dataclasses as dc
import warnings

import numpy as np
import pytest

from encoder_ctrl.friction import FrictionParams
from encoder_ctrl.identify import (
    IdentificationWarning,
    PreslidingData,
    fit_presliding,
    presliding_experiments,
    run_experiments,
)
from encoder_ctrl.identify.dynamics import RippleFit
from encoder_ctrl.identify.experiments import CREEP_FRACTION
from encoder_ctrl.identify.presliding import PRESLIDING_AMPLITUDE, hysteresis_shape
from encoder_ctrl.simulation import SimConfig

M = 0.76
STATIC = FrictionParams(3.67, 2.64, 5.27, 40.0)
G0 = STATIC.coulomb + STATIC.static
#: The identified static part the fit is given: every value off by 2 % (a
#: fit's error), so the presliding fit never sees the truth.
OFF = FrictionParams(*(1.02 * x for x in (3.67, 2.64, 5.27, 40.0)))
RIPPLE = RippleFit(0.1, 1e-3, 0.0, 0.0, 0.0, True, np.empty(0), np.empty(0))


def lugre_config(sigma0: float, sigma1: float | None = None) -> SimConfig:
    c = SimConfig.paper()
    return c.replace(
        plant=c.plant.replace(
            ripple_amplitude=0.1,
            friction=c.plant.friction.replace(
                kind="lugre", bristle_stiffness=sigma0, bristle_damping=sigma1
            ),
        )
    )


def test_hysteresis_shape_is_the_closed_form_loop_and_the_integral():
    """The loop width of a sine at r of g0 is g0 ln((1 + r)/(1 - r)); each
    branch is the integral of g0 dy / (1 - s y) (trapezoid on a fine grid)."""
    for r in (0.1, 0.5, 0.9):
        t = np.linspace(0, 3, 30001)
        tau = r * G0 * np.sin(2 * np.pi * t)
        shape = hysteresis_shape(tau, G0)
        late = shape[t >= 1]
        assert np.ptp(late) == pytest.approx(G0 * np.log((1 + r) / (1 - r)), rel=1e-6)
        y = tau / G0
        s = np.sign(np.gradient(y))
        integrand = 1 / (1 - s * y)
        trapezoids = 0.5 * (integrand[1:] + integrand[:-1]) * np.diff(y)
        ref = np.concatenate([[0.0], np.cumsum(trapezoids)])
        assert np.max(np.abs(shape - G0 * ref)) < 1e-3 * np.ptp(shape)
    with pytest.raises(ValueError, match="below the breakaway"):
        hysteresis_shape([0.0, G0], G0)


@pytest.mark.parametrize("noise", [0.02, 0.1])
def test_recovers_stiffness_and_damping_within_5_percent_with_noise(noise):
    """Five seeded trials at each torque noise (N m, white, on the torque the
    plant receives; the fit is given the command), the static part off by 2 %,
    the paper's ripple: both bristle values within 5 %, and the spread small."""
    cfg = lugre_config(1e5)
    truth1 = np.sqrt(1e5 * M)
    s0, s1 = [], []
    for seed in range(5):
        data = presliding_experiments(cfg, G0, torque_noise=noise, seed=seed)
        fit = fit_presliding(data, OFF, M * 1.02, ripple=RIPPLE)
        s0.append(fit.bristle_stiffness / 1e5 - 1)
        s1.append(fit.bristle_damping / truth1 - 1)
    assert max(abs(e) for e in s0) < 0.05, s0
    assert max(abs(e) for e in s1) < 0.05, s1
    assert np.std(s0) < 0.01 and np.std(s1) < 0.02


@pytest.mark.parametrize(
    ("sigma0", "sigma1", "runs"),
    [(1e4, None, 8), (2e5, None, 8), (3e5, None, 16), (1e5, 50.0, 8), (1e5, 800.0, 8)],
)
def test_other_stiffnesses_and_dampings(sigma0, sigma1, runs):
    """From a soft contact (143 counts of presliding) to a stiff one (7 and 5
    counts; at 5 counts the damping needs 16 rest positions, at 8 it is off
    by 3 to 5 %), lightly damped (zeta 0.1) to overdamped (zeta 1.5)."""
    cfg = lugre_config(sigma0, sigma1)
    data = presliding_experiments(cfg, G0, torque_noise=0.02, seed=7, runs=runs)
    fit = fit_presliding(data, OFF, M, ripple=RIPPLE)
    truth1 = sigma1 if sigma1 is not None else np.sqrt(sigma0 * M)
    assert fit.bristle_stiffness == pytest.approx(sigma0, rel=0.05)
    assert fit.bristle_damping == pytest.approx(truth1, rel=0.05)


def test_refused_on_a_static_plant_too_stiff_or_sliding():
    static = SimConfig.paper()
    data = presliding_experiments(static, G0)
    with pytest.raises(ValueError, match="no presliding: the joint never left its count"):
        fit_presliding(data, STATIC, M)
    stiff = presliding_experiments(lugre_config(1e6), G0)
    with pytest.raises(ValueError, match="does not resolve the bristles"):
        fit_presliding(stiff, STATIC, M)
    # The fit told of a breakaway below the torques applied: not presliding.
    data = presliding_experiments(lugre_config(1e5), G0)
    with pytest.raises(ValueError, match="beyond the breakaway"):
        fit_presliding(data, FrictionParams(3.67, 1.0, 2.0, 40.0), M)


def test_a_wrong_model_fails_the_accuracy():
    """The check can fail: told the inertia is four times the truth, the
    damping fit (whose ringing frequency is sqrt(sigma0 / M)) is off by more
    than 5 %."""
    data = presliding_experiments(lugre_config(1e5), G0, seed=1)
    fit = fit_presliding(data, STATIC, 4 * M, ripple=RIPPLE)
    assert abs(fit.bristle_damping / np.sqrt(1e5 * M) - 1) > 0.05


def test_bad_input():
    data = presliding_experiments(lugre_config(1e5), G0, runs=1)
    with pytest.raises(TypeError, match="PreslidingData"):
        fit_presliding({"sine": 1}, STATIC, M)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="friction must be FrictionParams"):
        fit_presliding(data, {"coulomb": 1.0}, M)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="config must be a SimConfig"):
        presliding_experiments({"plant": {}}, G0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="inertia"):
        fit_presliding(data, STATIC, 0.0)
    with pytest.raises(ValueError, match="matching torque and position"):
        fit_presliding(
            PreslidingData([], [], data.square_torque, data.square_position, 1e-3, 1e-6),
            STATIC,
            M,
        )
    with pytest.raises(ValueError, match=r"sine_position\[0\]"):
        fit_presliding(
            PreslidingData(
                data.sine_torque,
                [np.full(data.sine_torque[0].size, np.nan)],
                data.square_torque,
                data.square_position,
                1e-3,
                1e-6,
            ),
            STATIC,
            M,
        )
    with pytest.raises(ValueError, match="torque_noise"):
        presliding_experiments(lugre_config(1e5), G0, torque_noise=-1.0)
    with pytest.raises(TypeError, match="presliding must be True or False"):
        run_experiments(presliding="yes")  # type: ignore[arg-type]


def test_identification_end_to_end_on_a_lugre_joint():
    """run_experiments on a LuGre plant runs the presliding experiments; the
    whole identification reports the kind, recovers the bristles within 5 %
    and writes a TOML of kind lugre that the configuration loads."""
    cfg = lugre_config(1e5)
    data = run_experiments(cfg, quick=True, breakaway=False)
    assert data.presliding is not None
    assert data.truth["bristle_stiffness"] == 1e5
    ident = data.fit()
    assert ident.kind == "lugre"
    errs = ident.relative_errors()
    assert abs(errs["bristle_stiffness"]) < 0.05 and abs(errs["bristle_damping"]) < 0.05
    assert "friction kind: lugre" in ident.report() and "sigma0 =" in ident.report()
    nominal = SimConfig.from_toml_string(ident.to_toml()).controller.nominal
    assert nominal is not None and nominal.kind == "lugre"
    assert nominal.bristle_stiffness == pytest.approx(ident.presliding.bristle_stiffness)
    assert nominal.coulomb == pytest.approx(ident.friction.params.coulomb)


def test_breakaway_ramps_with_presliding_creep_are_left_out_of_the_friction_fit():
    """On a LuGre joint the ramp breakaway is rate-dependent (about 4.7 N m at
    the experiments' slow ramp against Fc + Fs = 7.91): taken as samples of
    Fc + Fs it biases the static fit (static friction off by over 20 %). The
    ramps show it, the joint leaving its count at a small fraction of its
    breakaway torque, and are then left out: every static coefficient within
    1 %, the bristles within 5 %, the report saying why."""
    data = run_experiments(lugre_config(1e5), quick=True)
    assert data.breakaway.size == data.breakaway_start.size == 8
    assert data.creep and data.fit_breakaway.size == 0
    assert np.all(np.abs(data.breakaway_start) < 0.1 * np.abs(data.breakaway))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        ident = data.fit()
        biased = dc.replace(data, breakaway_start=np.empty(0)).fit()
    errs = ident.relative_errors()
    for k in ("viscous", "coulomb", "static", "stribeck"):
        assert abs(errs[k]) < 0.01, (k, errs[k])
    assert abs(errs["bristle_stiffness"]) < 0.05 and abs(errs["bristle_damping"]) < 0.05
    assert ident.friction.n_breakaway == 0
    assert "left out of the friction fit: the ramps show presliding creep" in ident.report()
    # The check can fail: with the ramps as samples of Fc + Fs the fit is biased.
    assert biased.friction.n_breakaway == 8
    assert biased.relative_errors()["static"] < -0.2


def test_creep_needs_most_ramps_to_move_early():
    """``creep``: most ramps left their count below CREEP_FRACTION of their
    breakaway; a static map's first count change is its breakaway (no
    creep); without start torques (data from elsewhere) there is none."""
    base = run_experiments(quick=True, inertia=False, breakaway=False)
    brk = np.array([7.9, 8.0, -7.9, -8.0])

    def with_start(start):
        return dc.replace(base, breakaway=brk, breakaway_start=np.asarray(start, dtype=float))

    assert not with_start(brk * 1.002).creep
    assert with_start(brk * 0.04).creep
    assert with_start([0.3, 0.3, -0.3, np.nan]).creep
    assert not with_start([0.3, 8.0, -0.3, -8.0]).creep  # half of them: not most
    assert with_start([0.3, 8.0, -0.3, -0.3]).creep
    assert not with_start([np.nan] * 4).creep
    assert not dc.replace(base, breakaway=brk).creep
    early = with_start(brk * 0.04)
    assert early.fit_breakaway.size == 0 and "presliding creep" in early.breakaway_note
    late = with_start(brk * 1.002)
    assert late.fit_breakaway is late.breakaway and late.breakaway_note == ""
    assert CREEP_FRACTION == 0.5


def test_static_plant_ramps_are_fitted():
    """The paper's static plant shows no creep: its ramps leave the count at
    their breakaway and enter the fit as samples of Fc + Fs."""
    data = run_experiments(quick=True, inertia=False)
    assert not data.creep
    assert np.all(np.abs(data.breakaway_start) >= np.abs(data.breakaway))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        ident = data.fit()
    assert ident.friction.n_breakaway == 8
    assert "creep" not in ident.report()
    assert all(abs(e) < 0.002 for e in ident.relative_errors().values())


def test_static_plant_unchanged_and_refused_on_request():
    """On the paper's static plant nothing runs by default (the results and
    TOML as the static fit's); asked for, the presliding is refused with its
    reason and the identification stays static."""
    data = run_experiments(quick=True, breakaway=False, inertia=False)
    assert data.presliding is None
    ident = data.fit()
    assert ident.kind == "static" and ident.to_toml() == ident.friction.to_toml()
    assert "bristle" not in ident.to_toml()
    asked = run_experiments(quick=True, breakaway=False, inertia=False, presliding=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        again = asked.fit()
    assert again.kind == "static"
    assert again.values() == ident.values()
    msgs = [str(w.message) for w in caught if issubclass(w.category, IdentificationWarning)]
    assert any("presliding (LuGre bristles) is not identified" in m for m in msgs)
    assert PRESLIDING_AMPLITUDE == 0.5
