"""Identification of a joint unlike the paper's: a geared joint with a 4096-line
encoder read X4 (16384 counts/rev) on a wrapping 16-bit counter, control at
4 kHz, M = 0.01 kg m^2, friction B = 0.01, Fc = 0.08, Fs = 0.04, Ft = 50,
a 1.5 N m torque limit and a gearbox resonance at 120 Hz.

Tolerances (relative error against the simulated plant): B, Fc, Fs and M
within 3 %, Ft within 10 % from the experiments; from a log (no slower speed
than 0.2 rad/s, so Fs and Ft rest on the breakaway torques) B and Fc within
3 %, Fs within 5 %, Ft within 25 %. The standard errors must match the
spread of the estimates over repeated noisy trials within a factor 1.4 either
way (40 trials: the spread itself is known to about +-11 %).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomllib

from encoder_ctrl import FrictionParams, SimConfig, friction_torque
from encoder_ctrl.cli import main
from encoder_ctrl.identify import (
    IdentificationWarning,
    fit_friction,
    from_samples,
    run_experiments,
)
from encoder_ctrl.identify.experiments import MIN_COUNTS, _breakaway, _loop, friction_scale
from encoder_ctrl.identify.friction import STRIBECK_MAX

pytest.importorskip("scipy")

USER_TOML = """\
period = 0.00025
duration = 2.0

[encoder]
pulses_per_rev = 16384

[estimator]
kind = "backward"
max_steps = 200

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
EXPERIMENT_TOL = {"viscous": 0.03, "coulomb": 0.03, "static": 0.03, "stribeck": 0.10}
LOG_TOL = {"viscous": 0.03, "coulomb": 0.03, "static": 0.05, "stribeck": 0.25}


def _within(values: dict[str, float], tol: dict[str, float]) -> None:
    for name, t in tol.items():
        err = values[name] / TRUE[name] - 1
        assert abs(err) <= t, (name, values[name], err)


@pytest.fixture(scope="module")
def user_toml(tmp_path_factory: Any) -> Path:
    path = Path(tmp_path_factory.mktemp("joint")) / "joint.toml"
    path.write_text(USER_TOML, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def user_config(user_toml: Path) -> SimConfig:
    return SimConfig.from_toml(user_toml)


@pytest.fixture(scope="module")
def user_identification(user_config: SimConfig) -> Any:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)  # no ripple on this joint
        data = run_experiments(user_config)
        return data, data.fit()


def test_default_speeds_are_in_rad_per_second_from_the_joint(
    user_identification: Any, user_config: SimConfig
) -> None:
    data, _ = user_identification
    R = 2 * np.pi / 16384
    v = data.command[data.command > 0]
    # The slowest: MIN_COUNTS counts over one 1 s average.
    assert v[0] == pytest.approx(MIN_COUNTS * R / 1.0)
    # The fastest: an open-loop 0.75 N m holds (0.75 - 0.08) / 0.01 = 67 rad/s
    # once settled (3 s of the M/B = 1 s rise reach 95 %).
    assert 0.9 * 67 * 0.95 <= v[-1] <= 67
    # Both ends inside what the counts-per-sample ladder missed (0.77-153 rad/s).
    assert v[0] < 0.02 and v[-1] < 153


def test_experiments_recover_the_user_joint(user_identification: Any) -> None:
    _, ident = user_identification
    values = ident.values()
    _within(values, EXPERIMENT_TOL)
    assert abs(values["inertia"] / TRUE["inertia"] - 1) <= 0.03
    report = ident.report()
    assert "standstill: |v| <=" in report and "8 breakaway torques fitted" in report


def test_cli_simulate_with_the_user_config(user_toml: Path, tmp_path: Path) -> None:
    out = tmp_path / "ident"
    assert main(["identify", "--simulate", "--config", str(user_toml), "--out", str(out)]) == 0
    nominal = tomllib.loads((out / "nominal.toml").read_text())["controller"]
    _within(nominal["nominal"], EXPERIMENT_TOL)
    assert abs(nominal["inertia"] / TRUE["inertia"] - 1) <= 0.03


def test_cli_speeds_and_their_errors(
    user_toml: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "ident"
    code = main(
        ["identify", "--simulate", "--config", str(user_toml), "--quick",
         "--speeds", "0.3,1,3,10,30", "--out", str(out)]
    )  # fmt: skip
    assert code == 0
    report = (out / "report.txt").read_text()
    assert "of 10 smooth" in report
    for argv, needle in (
        (["--speeds", "1,x"], "--speeds: expected comma-separated speeds in rad/s"),
        (["--speeds", "1e9"], "--speeds: run_experiments: speeds must be a list of speeds"),
        (["--min-speed", "-1"], "--min-speed: run_experiments: min_speed must be"),
        (["--speeds", "1", "--min-speed", "0.1"], "give --speeds, or --min-speed/--max-speed"),
    ):
        with pytest.raises(SystemExit) as info:
            main(["identify", "--simulate", "--config", str(user_toml), "--out", str(out), *argv])
        assert info.value.code == 2
        assert needle in capsys.readouterr().err


def test_apply_keeps_the_users_configuration(
    user_identification: Any, user_config: SimConfig
) -> None:
    _, ident = user_identification
    applied = ident.apply(user_config)
    nominal = applied.controller.nominal
    assert nominal is not None and nominal.kind == "static"
    for name, value in ident.friction.values().items():
        assert getattr(nominal, name) == value
    assert applied.controller.inertia == ident.friction.inertia
    before, after = user_config.to_dict(), applied.to_dict()
    for d in (before, after):
        d["controller"].pop("nominal", None)
        d["controller"].pop("inertia", None)
    assert before == after  # plant, encoder, estimator, gains, torque limit, period
    assert applied.controller.error_pole == 40.0 and applied.controller.torque_limit == 1.5
    with pytest.raises(TypeError, match="config must be a SimConfig"):
        ident.apply(user_config.to_dict())


def test_failed_inertia_experiment_leaves_the_friction_fit(user_identification: Any) -> None:
    import dataclasses as dc

    data, _ = user_identification
    # Torque steps whose joint stops at once: no usable step.
    broken = dc.replace(
        data,
        step_position=[np.zeros(2000)],
        step_torque=[np.r_[np.zeros(1000), np.ones(1000)]],
    )
    with pytest.warns(IdentificationWarning, match="the inertia is not identified"):
        ident = broken.fit()
    assert ident.inertia is None and ident.friction.inertia is None
    _within(ident.friction.values(), EXPERIMENT_TOL)


def test_estimator_that_cannot_measure_the_speeds_is_named(user_config: SimConfig) -> None:
    coarse = user_config.replace(estimator=user_config.estimator.replace(max_steps=4))
    with pytest.warns(IdentificationWarning, match=r"estimator.kind = 'backward'.*does not"):
        run_experiments(coarse, speeds=[0.05, 5.0], quick=True, breakaway=False, inertia=False)


def test_stribeck_never_overflows_on_standstill_noise() -> None:
    rng = np.random.default_rng(3)
    p = FrictionParams(0.01, 0.08, 0.04, 50.0)
    v = np.r_[np.geomspace(0.3, 50, 30), 1e-9 * rng.standard_normal(30)]
    tau = friction_torque(np.where(np.abs(v) < 1e-6, 0.3, v), p)
    tau[30:] = 0.12 * np.sign(v[30:])  # at rest: the stiction torque, "sliding" at 1e-9 rad/s
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        fit = fit_friction(v, tau)
    assert 0 <= fit.params.stribeck <= STRIBECK_MAX
    # With the standstill threshold those samples are left out and stated.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        fit = fit_friction(v, tau, standstill=1e-6)
    assert fit.n_standstill == 30 and "|v| <= 1e-06 rad/s (30 samples left out)" in fit.report()


# ------------------------------------------------------------------ logs


def _simulated_log(config: SimConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """True velocity, torque and counts of the joint under a PD loop stepping
    through ten speeds 0.2-60 rad/s each way, 0.5 s each, with 0.25 s of rest
    (the torque there anywhere in the stiction band) after each."""
    rng = np.random.default_rng(11)
    vs, ts, cs = [], [], []
    for v in np.geomspace(0.2, 60, 10):
        for sign in (1.0, -1.0):
            sim = _loop(config, sign * v, 15.0 if v < 0.3 else 30.0)
            sim.run(steps=1000, record="none")
            r = sim.run(steps=2000)
            vs += [r.velocity, np.zeros(1000)]
            ts += [r.torque, rng.uniform(-0.1, 0.1, 1000)]
            cs += [r.count, np.full(1000, r.count[-1])]
    return np.concatenate(vs), np.concatenate(ts), np.concatenate(cs)


@pytest.fixture(scope="module")
def user_log(user_config: SimConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return _simulated_log(user_config)


def test_noisy_log_recovers_the_friction(user_log: Any, user_config: SimConfig) -> None:
    v, tau, _ = user_log
    rng = np.random.default_rng(5)
    noisy_v = v + 0.01 * rng.standard_normal(v.size)
    noisy_tau = tau + 0.002 * rng.standard_normal(v.size)
    brk = _breakaway(user_config, None, friction_scale(user_config))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        ident = from_samples(noisy_v, noisy_tau, breakaway=brk)
    _within(ident.friction.values(), LOG_TOL)
    # The standstill threshold: 5 sigma of the 0.01 rad/s noise, stated.
    assert 0.04 <= ident.friction.standstill <= 0.06
    assert f"|v| <= {ident.friction.standstill:.4g} rad/s" in ident.report()


def _write_log(path: Path, counts: np.ndarray, torque: np.ndarray) -> None:
    rows = "\n".join(f"{int(c)},{float(t)!r}" for c, t in zip(counts, torque))
    path.write_text("count,tau\n" + rows + "\n", encoding="utf-8")


def test_wrapped_counter_log_refused_then_unwrapped(
    user_log: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _, tau, counts = user_log
    raw = np.mod(counts + 60000, 1 << 16)  # a 16-bit counter, wrapping during the log
    assert np.any(np.abs(np.diff(raw)) > 1 << 14)
    log = tmp_path / "wrapped.csv"
    _write_log(log, raw, tau)
    out = str(tmp_path / "o")
    base = ["identify", str(log), "--counts", "count", "--torque", "tau",
            "--pulses-per-rev", "16384", "--period", "0.00025", "--out", out]  # fmt: skip
    with pytest.raises(SystemExit) as info:
        main(base)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "--wrap-bits 16" in err and "16-bit" in err
    # one wrap check for every command (estimate, identify, compare): the same sentence
    assert f"identify --counts: {log}: the counts jump by" in err
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main([*base, "--wrap-bits", "16"]) == 0
    nominal = tomllib.loads((tmp_path / "o" / "nominal.toml").read_text())["controller"]
    # Backward-difference velocity of the counts; no breakaway data: B and Fc.
    _within(nominal["nominal"], {"viscous": 0.03, "coulomb": 0.03})
    assert "standstill: |v| <=" in (tmp_path / "o" / "report.txt").read_text()


def test_unwrapped_fast_log_is_not_taken_for_a_wrapped_one(tmp_path: Path) -> None:
    from encoder_ctrl.logs import wrapped_counter

    # 300 counts a sample for 1000 samples: beyond any 8-bit range, no wrap.
    assert wrapped_counter(300 * np.arange(1000)) is None
    bits, jump, _ = wrapped_counter(np.mod(300 * np.arange(1000), 256))  # type: ignore[misc]
    assert bits == 8 and jump > 64


# ------------------------------------------------------- standard errors


def _plateau_log() -> tuple[np.ndarray, np.ndarray]:
    p = FrictionParams(0.01, 0.08, 0.04, 50.0)
    parts = []
    for v in np.geomspace(0.02, 60, 12):
        for sign in (1.0, -1.0):
            parts += [np.full(2000, sign * v), np.zeros(500)]
    v0 = np.concatenate(parts)
    return v0, friction_torque(v0, p)


def _lowpass(rng: np.random.Generator, n: int, samples: float) -> np.ndarray:
    """Unit-variance noise through a first-order low-pass of ``samples`` time constant."""
    from scipy.signal import lfilter

    a = np.exp(-1 / samples)
    return lfilter([1 - a], [1, -a], rng.standard_normal(n)) * np.sqrt((1 + a) / (1 - a))


def test_standard_errors_match_the_spread_over_noisy_trials() -> None:
    v0, t0 = _plateau_log()
    est, err = [], []
    for seed in range(40):
        rng = np.random.default_rng(seed)
        # Filtered noise (20-sample time constant), as a filtered velocity and torque are.
        v = v0 + 0.002 * _lowpass(rng, v0.size, 20)
        t = t0 + 0.01 * _lowpass(rng, v0.size, 20)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IdentificationWarning)
            fit = from_samples(v, t, standstill=0.01).friction
        est.append(list(fit.values().values()))
        err.append([fit.stderr[n] for n in fit.values()])
    ratio = np.mean(err, axis=0) / np.std(est, axis=0, ddof=1)
    assert np.all((ratio >= 1 / 1.4) & (ratio <= 1.4)), ratio


def test_no_smooth_run_is_refused_with_the_reason(user_config: SimConfig) -> None:
    # The Kalman filter's default tuning is too slow for this loop: every run oscillates.
    laggy = user_config.replace(estimator=user_config.estimator.replace(kind="kalman"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        data = run_experiments(laggy, quick=True, breakaway=False, inertia=False)
        assert not np.any(data.smooth)
        with pytest.raises(ValueError, match=r"none of the 16 constant-velocity runs was smooth"):
            data.fit()
