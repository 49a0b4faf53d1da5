"""The minimum-jerk point-to-point reference: against independent
references (its own derivatives integrated by scipy, the closed form at the
junctions), in a configuration and its files, refused bad input, and a
closed loop on a joint unlike the paper's."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

import encoder_ctrl as ec


def test_velocity_and_acceleration_integrate_to_the_position() -> None:
    """Trapezoidal integration (scipy) on an h = 10 us grid over two whole
    cycles: its error is at most h^2/12 * duration * max|f"| for an integrand
    f, bounded by the polynomial coefficients: the jerk 60 A / tm^3 for the
    position, its derivative 360 A / tm^4 for the velocity."""
    a, tm, h = 0.02, 0.4, 1e-5
    r = ec.MinJerkReference(a, move_time=tm, dwell=0.15)
    t = np.arange(0.0, 2 * 2 * (tm + 0.15), h)
    q, qd, qdd = r.sample(t)
    duration = t[-1]
    q_tol = h**2 / 12 * duration * 60 * a / tm**3 + 1e-15
    qd_tol = h**2 / 12 * duration * 360 * a / tm**4 + 1e-15
    assert np.max(np.abs(q[0] + cumulative_trapezoid(qd, t, initial=0.0) - q)) < q_tol
    assert np.max(np.abs(qd[0] + cumulative_trapezoid(qdd, t, initial=0.0) - qd)) < qd_tol
    # the check can fail: the velocity of a move twice as fast is far off
    fast = ec.MinJerkReference(a, move_time=tm / 2, dwell=0.15).sample(t)[1]
    assert np.max(np.abs(cumulative_trapezoid(fast, t, initial=0.0) - q)) > 1e3 * q_tol


def test_the_profile_rests_at_the_ends_and_repeats() -> None:
    r = ec.MinJerkReference(-0.05, move_time=1.0, dwell=0.25)
    assert r.at(1.0) == (-0.05, 0.0, 0.0)  # end of the move: at rest at A
    assert r.at(1.2) == (-0.05, 0.0, 0.0)  # dwell
    assert r.at(2.5) == (0.0, 0.0, 0.0)  # back and resting at 0
    q, qd, _ = r.at(0.5)
    assert q == pytest.approx(-0.025, abs=1e-17) and qd == pytest.approx(-15 * 0.05 / 8)
    a, b = r.sample(np.array([0.3, 1.8])), r.sample(np.array([0.3 + 2.5 * 4, 1.8 + 2.5 * 4]))
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-15)


def test_min_jerk_in_a_configuration_and_back() -> None:
    section = ec.ReferenceConfig(kind="min_jerk", amplitude=0.01, move_time=0.5, dwell=0.1)
    r = ec.MinJerkReference.from_config(section)
    assert (r.amplitude, r.move_time, r.dwell) == (0.01, 0.5, 0.1)
    assert r.config() == section
    cfg = ec.SimConfig.paper().replace(reference=section)
    again = ec.SimConfig.from_toml_string(cfg.to_toml())
    assert again.reference == section
    assert ec.simulate(again).metrics() == ec.simulate(cfg).metrics()


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("move_time", 0.0, r"reference\.move_time.*> 0"),
        ("move_time", float("inf"), r"reference\.move_time"),
        ("dwell", -0.1, r"reference\.dwell.*>= 0"),
        ("amplitude", float("nan"), r"reference\.amplitude"),
    ],
)
def test_bad_min_jerk_fields_are_refused_with_their_path(
    field: str, value: float, match: str
) -> None:
    cfg = ec.SimConfig.paper().update({"reference.kind": "min_jerk"})
    with pytest.raises(ValueError, match=match):
        ec.simulate(cfg.update({f"reference.{field}": value}))
    with pytest.raises(ValueError, match=field):
        ec.MinJerkReference(0.01, **{field: value} if field != "amplitude" else {})  # type: ignore[arg-type]
        ec.MinJerkReference(value)


def test_a_point_to_point_move_on_a_small_geared_joint() -> None:
    """A 4096-line encoder read X4 at 4 kHz, inertia 0.01 kg m^2, friction
    about 0.1 N m, the paper's gains scaled to the joint: the move of 0.5 rad
    in 0.25 s is tracked to well under its amplitude, and the joint ends
    each dwell near the target."""
    gains = {f"controller.{k}": v for k, v in ec.scaled_gains(0.01, 2.5e-4).items()}
    cfg = ec.SimConfig.paper().update(
        {
            **gains,
            "period": 2.5e-4,
            "duration": 2.0,
            "encoder.pulses_per_rev": 4 * 4096,
            "plant.inertia": 0.01,
            "plant.friction": ec.FrictionConfig(
                viscous=0.01, coulomb=0.08, static=0.04, stribeck=50.0
            ),
            "plant.ripple_amplitude": 0.0,
            "estimator.max_steps": 50,
            "estimator.min_pulses": 2,
            "reference.kind": "min_jerk",
            "reference.amplitude": 0.5,
            "reference.move_time": 0.25,
            "reference.dwell": 0.25,
        }
    )
    res = ec.simulate(cfg)
    err = res.position - res.ref_position
    assert np.sqrt(np.mean(err**2)) < 0.005 * 0.5  # 0.88 mrad measured
    end_of_dwell = np.searchsorted(res.t, 0.5 - 1e-9)
    assert abs(res.position[end_of_dwell] - 0.5) < 1e-3  # 0.08 mrad measured
