"""``suggest_kalman``: the Kalman filter's ``accel_noise`` for a joint and a
delay budget. The default ``accel_noise`` is sized for the paper's joint; on a
16384-count encoder at 4 kHz it lags about 105 ms and the identification
experiments' velocity loops oscillate at every speed. The scaled default and
the budgeted ``accel_noise`` are checked against the filter's measured lag on
a constant acceleration, and in the identification experiments of that
joint."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import encoder_ctrl as ec
from encoder_ctrl.preset import PAPER

R_USER = ec.Encoder(16384).resolution
T_USER = 2.5e-4

#: The new user's geared joint: 4096 lines read X4, 4 kHz, M = 0.01 kg m^2,
#: a 120 Hz mode, a 1.5 N m torque limit.
USER_TOML = """\
period = 0.00025

[encoder]
pulses_per_rev = 16384

[plant]
inertia = 0.01
ripple_amplitude = 0.0

[plant.friction]
kind = "static"
viscous = 0.01
coulomb = 0.08
static = 0.04
stribeck = 50.0

[plant.flexible]
link_fraction = 0.5
frequency_hz = 120.0
damping_ratio = 0.05

[controller]
torque_limit = 1.5
error_pole = 40.0
"""
TRUE = {"viscous": 0.01, "coulomb": 0.08, "static": 0.04, "stribeck": 50.0, "inertia": 0.01}


def _measured_lag(est: ec.KalmanFilter, resolution: float, period: float) -> float:
    """The filter's lag behind the mean velocity over the last period on the
    counts of a constant acceleration, from its settled error."""
    a = 40.0  # rad/s^2
    n = int(round(1.5 / period))
    t = np.arange(n) * period
    counts = np.floor(0.5 * a * t**2 / resolution).astype(np.int64)
    v = est.process(counts).velocity
    mean_v = a * (t - period / 2)  # the mean velocity over [t - T, t]
    settled = slice(n // 2, n)
    return float(np.mean(mean_v[settled] - v[settled])) / a


@pytest.mark.parametrize("max_delay", [0.0025, 0.01, 0.03])
def test_budget_is_the_measured_lag(max_delay: float) -> None:
    k = ec.suggest_kalman(R_USER, T_USER, max_delay=max_delay)
    assert k.delay == pytest.approx(max_delay, rel=1e-9)
    assert k.delay == pytest.approx(T_USER * (k.alpha / k.beta - 1), rel=1e-12)
    lag = _measured_lag(k.estimator(), R_USER, T_USER)
    assert lag == pytest.approx(max_delay, rel=0.02)
    # A longer budget is a smaller accel_noise (a quieter, slower filter).
    assert ec.suggest_kalman(R_USER, T_USER, max_delay=2 * max_delay).accel_noise < k.accel_noise


def test_scaled_default_is_the_papers_on_the_papers_joint() -> None:
    r0 = ec.Encoder(int(PAPER["pulses_per_rev"])).resolution
    k = ec.suggest_kalman(r0, float(PAPER["period"]))
    assert k.accel_noise == PAPER["kalman_accel_noise"]
    assert k.config() == ec.EstimatorConfig(kind="kalman")
    assert k.delay == pytest.approx(_measured_lag(k.estimator(), r0, 1e-3), rel=0.02)


def test_scaled_default_keeps_the_lag_on_the_users_joint() -> None:
    k = ec.suggest_kalman(R_USER, T_USER)
    default = ec.KalmanFilter(R_USER, T_USER, PAPER["kalman_accel_noise"])
    assert _measured_lag(default, R_USER, T_USER) > 0.09  # the unscaled default's 105 ms
    assert 0.015 < _measured_lag(k.estimator(), R_USER, T_USER) < 0.022
    assert k.accel_noise == pytest.approx(1e-7 * (R_USER / (2 * math.pi / 1024000)) ** 2 / 4)


def test_meas_var_is_passed_on() -> None:
    k = ec.suggest_kalman(R_USER, T_USER, 0.01, meas_var=1e-7)
    assert k.config().meas_var == 1e-7
    assert _measured_lag(k.estimator(), R_USER, T_USER) == pytest.approx(0.01, rel=0.02)
    assert k.accel_noise > ec.suggest_kalman(R_USER, T_USER, 0.01).accel_noise


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        ((16384, T_USER), {}, "did you pass pulses per revolution"),
        ((R_USER, 0.0), {}, "period must be a finite number > 0"),
        ((R_USER, T_USER, -0.01), {}, "max_delay must be a finite number > 0"),
        ((R_USER, T_USER, float("nan")), {}, "max_delay"),
        ((R_USER, T_USER, 0.01), {"meas_var": 0.0}, "meas_var"),
    ],
)
def test_bad_input_is_named(args: tuple, kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        ec.suggest_kalman(*args, **kwargs)


def test_identification_on_the_users_joint() -> None:
    """The experiments' loops with the Kalman filter: refused at the paper's
    default, every parameter within 3 % at the scaled default."""
    pytest.importorskip("scipy")
    from encoder_ctrl.identify import run_experiments

    joint = ec.SimConfig.from_toml_string(USER_TOML)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ValueError, match="none of the 24 constant-velocity runs was smooth"):
            run_experiments(joint.replace(estimator=ec.EstimatorConfig(kind="kalman"))).fit()
        # The refusal names the way out, with this joint's numbers.
        with pytest.raises(ValueError, match=r"suggest_kalman\(2 \* pi / 16384, 0.00025\)"):
            run_experiments(joint.replace(estimator=ec.EstimatorConfig(kind="kalman"))).fit()
        suggested = ec.suggest_kalman(R_USER, T_USER).config()
        ident = run_experiments(joint.replace(estimator=suggested)).fit()
    values = ident.friction.values()
    values["inertia"] = ident.inertia.inertia
    for name, true in TRUE.items():
        assert values[name] == pytest.approx(true, rel=0.03), name
