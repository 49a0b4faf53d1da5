"""Friction identification: accuracy on simulated plants, bad data, TOML, CLI.

Tolerances are the issue's: B, Fc, Fs within 3 %, Ft within 10 %, M within
3 %, and the closed loop with identified nominal parameters within 10 % of
the RMS error the true ones give. The experiments here are the short ones
(``quick=True``) so that the whole file runs in a few seconds; the fits land
far inside the tolerances (well under 1 % on these plants), so the margin is
for other seeds, not for luck on this one.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from encoder_ctrl import FrictionParams, SimConfig, friction_torque, simulate
from encoder_ctrl.cli import main
from encoder_ctrl.identify import (
    IdentificationWarning,
    fit_friction,
    fit_inertia,
    fit_ripple,
    run_experiments,
)
from encoder_ctrl.preset import PAPER

pytest.importorskip("scipy")

#: The issue's tolerances on relative error.
TOLERANCE = {"viscous": 0.03, "coulomb": 0.03, "static": 0.03, "stribeck": 0.10, "inertia": 0.03}
PAPER_FRICTION = FrictionParams(3.67, 2.64, 5.27, 40.0)


def _check(errors: dict[str, float]) -> None:
    for name, tol in TOLERANCE.items():
        assert abs(errors[name]) <= tol, (name, errors)


@pytest.fixture(scope="module")
def paper_identification() -> object:
    with warnings.catch_warnings():
        warnings.simplefilter("error", IdentificationWarning)  # the paper plant is clean
        return run_experiments(quick=True).fit()


def test_paper_plant_recovers_table_1(paper_identification: object) -> None:
    ident = paper_identification
    _check(ident.relative_errors())  # type: ignore[attr-defined]
    # The ripple (w = 0.1 N m, L = 1 mrad), not among the tolerances:
    # 10 % on w (the loop tracks the ripple with a little lag, leaving ~4 % of
    # it in the velocity instead of the torque), 1 % on L (the least-squares
    # minimum over the scan is sharper than 0.1 % here).
    rip = ident.ripple  # type: ignore[attr-defined]
    assert rip is not None and rip.detected
    assert rip.amplitude == pytest.approx(PAPER["ripple_amplitude"], rel=0.10)
    assert rip.period == pytest.approx(PAPER["ripple_period"], rel=0.01)


def _random_plant(rng: np.random.Generator) -> SimConfig:
    base = SimConfig.paper()

    def draw(key: str) -> float:
        return float(PAPER[key] * rng.uniform(0.5, 1.5))

    friction = base.plant.friction.replace(
        viscous=draw("viscous_friction"),
        coulomb=draw("coulomb_friction"),
        static=draw("static_friction"),
        stribeck=draw("stribeck"),
    )
    return base.replace(
        plant=base.plant.replace(friction=friction, ripple_amplitude=draw("ripple_amplitude"))
    )


def test_twenty_random_plants_within_tolerance() -> None:
    """B, Fc, Fs, Ft, w each within +-50 % of Table 1, the paper's encoder.

    Short experiments without the breakaway ramps (a check only, not fitted).
    Each plant also runs the paper's closed loop (4 s) with its true and its
    identified nominal parameters: RMS errors within 10 % of each other.
    """
    rng = np.random.default_rng(12)
    worst: dict[str, float] = {}
    for _ in range(20):
        cfg = _random_plant(rng)
        with warnings.catch_warnings():
            warnings.simplefilter("error", IdentificationWarning)  # everything identified
            ident = run_experiments(cfg, quick=True).fit()
        for k, e in ident.relative_errors().items():
            worst[k] = max(worst.get(k, 0.0), abs(e))
        true = cfg.replace(
            duration=4.0,
            controller=cfg.controller.replace(
                inertia=cfg.plant.inertia, nominal=cfg.plant.friction
            ),
        )
        loaded = SimConfig.from_toml_string(ident.to_toml()).controller
        fitted = true.replace(
            controller=true.controller.replace(inertia=loaded.inertia, nominal=loaded.nominal)
        )
        rms = [simulate(c).metrics()["rms_error_rad"] for c in (true, fitted)]
        assert rms[1] == pytest.approx(rms[0], rel=0.10)
        period = ident.ripple.period / ident.truth["ripple_period"] - 1
        worst["ripple_period"] = max(worst.get("ripple_period", 0.0), abs(period))
    _check(worst)
    # The ripple's period within 5 % (3.5 % at worst here, on the plant where
    # the scan's loop stick-slips most). Its amplitude is not checked: on
    # plants with Fs above about 7 N m the scan's loop stick-slips and the
    # torque overstates w (up to 3x on one plant here).
    assert worst["ripple_period"] <= 0.05


def test_closed_loop_with_identified_parameters(paper_identification: object) -> None:
    """Within 10 % of the RMS tracking error with the true nominal parameters."""
    base = SimConfig.paper().replace(duration=4.0)
    loaded = SimConfig.from_toml_string(paper_identification.to_toml())  # type: ignore[attr-defined]
    fitted = base.replace(
        controller=base.controller.replace(
            inertia=loaded.controller.inertia, nominal=loaded.controller.nominal
        )
    )
    true_rms = simulate(base).metrics()["rms_error_rad"]
    fitted_rms = simulate(fitted).metrics()["rms_error_rad"]
    assert fitted_rms == pytest.approx(true_rms, rel=0.10)


def test_to_toml_loads_as_the_controllers_nominal_parameters(
    paper_identification: object,
) -> None:
    fit = paper_identification.friction  # type: ignore[attr-defined]
    cfg = SimConfig.from_toml_string(fit.to_toml())
    assert cfg.controller.nominal.params() == fit.params
    assert cfg.controller.inertia == fit.inertia
    assert cfg.plant == SimConfig.paper().plant  # nothing else changes


# ------------------------------------------------------------------ the fits


def _speeds() -> np.ndarray:
    u = np.geomspace(3e-3, 0.6, 12)
    return np.concatenate([u, -u])


def test_fit_friction_exact_data_and_stderr() -> None:
    v = _speeds()
    tau = np.asarray(friction_torque(v, PAPER_FRICTION))
    fit = fit_friction(v, tau)
    for name in ("viscous", "coulomb", "static", "stribeck"):
        # Exact data: only the optimiser's tolerance (1e-8 relative) is left.
        assert getattr(fit.params, name) == pytest.approx(getattr(PAPER_FRICTION, name), rel=1e-5)
    rng = np.random.default_rng(3)
    noisy = tau + rng.normal(0, 0.01, tau.size)
    nfit = fit_friction(v, noisy, loss="linear")
    for name in ("viscous", "coulomb", "static", "stribeck"):
        # 5 standard errors: the stderr is honest (a failure by chance ~1e-6).
        err = abs(getattr(nfit.params, name) - getattr(PAPER_FRICTION, name))
        assert 0 < nfit.stderr[name] and err <= 5 * nfit.stderr[name], name
    assert nfit.residual_rms == pytest.approx(0.01, rel=0.5)  # 24 samples, 4 parameters
    assert "Fs" in nfit.report() and "N m" in nfit.report()


def test_fit_friction_per_direction() -> None:
    v = _speeds()
    neg = FrictionParams(3.0, 2.0, 4.0, 30.0)
    tau = np.where(v > 0, friction_torque(v, PAPER_FRICTION), friction_torque(v, neg))
    with pytest.warns(IdentificationWarning, match="poorly identified"):  # one map for both
        fit = fit_friction(v, tau, separate=True)
    assert fit.by_direction["positive"].params.viscous == pytest.approx(3.67, rel=1e-4)
    assert fit.by_direction["negative"].params.coulomb == pytest.approx(2.0, rel=1e-4)


@pytest.mark.parametrize(
    ("velocity", "torque", "message"),
    [
        ([0.1, np.nan, 0.3], [1.0, 2.0, 3.0], r"velocity\[1\] is nan"),
        ([0.1, 0.2, 0.3], [1.0, 2.0, np.inf], r"torque\[2\] is inf"),
        ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], "no sample has a nonzero velocity"),
        ([0.1, 0.2, 0.3], [0.0, 0.0, 0.0], "torque is zero"),
        ([0.1, 0.1, -0.1], [3.0, 3.0, -3.0], "at least 2 distinct speeds"),
        ([0.1, 0.2], [1.0], "same length"),
    ],
)
def test_fit_friction_refuses_bad_data(velocity: list, torque: list, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        fit_friction(velocity, torque)


def test_fit_friction_warns_what_it_cannot_identify() -> None:
    v = _speeds()
    tau = np.asarray(friction_torque(v, PAPER_FRICTION))
    with pytest.warns(IdentificationWarning, match="negative direction is not identified"):
        fit_friction(v[v > 0], tau[v > 0])
    few = np.array([0.3, 0.45, 0.6, -0.3, -0.45, -0.6])
    with pytest.warns(IdentificationWarning, match="static and stribeck cannot be identified"):
        fit = fit_friction(few, friction_torque(few, PAPER_FRICTION))
    assert fit.identified == ("viscous", "coulomb") and "not identified" in fit.report()
    fast = np.array([0.4, 0.5, 0.6, 0.7, -0.4, -0.5, -0.6, -0.7])  # Stribeck part ~0 here
    with pytest.warns(IdentificationWarning, match="poorly identified"):
        fit_friction(fast, friction_torque(fast, PAPER_FRICTION))


def test_fit_ripple_synthetic() -> None:
    q = np.linspace(0, 0.012, 6000)
    v = np.where(np.arange(q.size) < 3000, 1.0, -1.0)
    tau = np.sign(v) * (7.9 + 0.1 * np.sin(2 * np.pi * q / 1e-3 + 0.4))
    rip = fit_ripple(q, tau, v)
    assert rip.amplitude == pytest.approx(0.1, rel=1e-3)
    assert rip.period == pytest.approx(1e-3, rel=1e-3)  # scan step ~ 1e-4 of the period
    assert rip.phase == pytest.approx(0.4, abs=1e-2)
    with pytest.raises(ValueError, match="ripple cannot be identified"):
        fit_ripple(q[:4], tau[:4], v[:4])


def test_fit_inertia_refuses_no_steps() -> None:
    q = np.linspace(0, 1, 200)
    with pytest.raises(ValueError, match="no torque step"):
        fit_inertia(q, np.ones(200), 1e-3, PAPER_FRICTION)
    with pytest.raises(ValueError, match="is nan"):
        fit_inertia(np.full(200, np.nan), np.ones(200), 1e-3, PAPER_FRICTION)


def test_missing_scipy_names_the_dependency(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "scipy.optimize", None)
    with pytest.raises(ImportError, match=r"needs scipy.*pip install scipy"):
        fit_friction(_speeds(), friction_torque(_speeds(), PAPER_FRICTION))


# ------------------------------------------------------------------- the CLI


def test_cli_identify_from_velocity_log(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    v = np.repeat(_speeds(), 50)
    rng = np.random.default_rng(0)
    tau = np.asarray(friction_torque(v, PAPER_FRICTION)) + rng.normal(0, 0.02, v.size)
    log = tmp_path / "log.csv"
    np.savetxt(log, np.column_stack([v, tau]), delimiter=",", header="vel,tau", comments="")
    out = tmp_path / "out"
    argv = ["identify", str(log), "--velocity", "vel", "--torque", "tau", "--out", str(out)]
    assert main(argv) == 0
    cfg = SimConfig.from_toml(out / "nominal.toml")
    assert cfg.controller.nominal.viscous == pytest.approx(3.67, rel=0.03)
    assert (out / "stribeck.png").stat().st_size > 0
    assert "Fc" in (out / "report.txt").read_text()
    assert "friction fit" in capsys.readouterr().out


def test_cli_identify_from_counts(tmp_path: Path) -> None:
    """Counts of a simulated loop stepping through speeds, velocity by the estimator."""
    from encoder_ctrl.cli import main as cli

    T, R = 1e-3, 2 * np.pi / 1024000
    speeds = np.concatenate([np.geomspace(5, 100, 6), -np.geomspace(5, 100, 6)]) * R / T
    ref_v = np.repeat(speeds, 400)
    ref_q = np.concatenate([[0.0], np.cumsum(ref_v[:-1]) * T])
    cfg = SimConfig.paper().replace(
        controller=SimConfig.paper().controller.replace(kind="pd", error_pole=30.0),
        reference=SimConfig.paper().reference.replace(
            kind="sampled",
            sampled_position=tuple(ref_q),
            sampled_velocity=tuple(ref_v),
            sampled_acceleration=tuple(np.zeros_like(ref_v)),
            sampled_period=T,
        ),
        duration=ref_v.size * T,
    )
    r = simulate(cfg)
    log = tmp_path / "counts.csv"
    np.savetxt(log, np.column_stack([r.count, r.torque]), delimiter=",", fmt=["%d", "%.9g"],
               header="count,torque", comments="")  # fmt: skip
    out = tmp_path / "o"
    args = ["identify", str(log), "--counts", "count", "--torque", "torque",
            "--pulses-per-rev", "1024000", "--period", "0.001", "--out", str(out)]  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        assert cli(args) == 0
    assert SimConfig.from_toml(out / "nominal.toml").controller.nominal.coulomb > 0


def test_cli_identify_refuses(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    log = tmp_path / "bad.csv"
    log.write_text("vel,tau\n0.1,1.0\n0.2,oops\n")
    for argv, message in (
        (["identify"], "exactly one"),
        (["identify", str(log), "--velocity", "vel"], "--torque COL is required"),
        (["identify", str(log), "--velocity", "vel", "--torque", "tau"], "bad.csv:3"),
        (["identify", str(log), "--counts", "vel", "--torque", "tau"], "--pulses-per-rev"),
        (["identify", str(log), "--quick", "--velocity", "vel", "--torque", "tau"], "--simulate"),
    ):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        assert message in capsys.readouterr().err


def test_cli_identify_simulate_with_config(tmp_path: Path) -> None:
    cfg = SimConfig.paper()
    cfg = cfg.replace(plant=cfg.plant.replace(inertia=1.1))
    path = tmp_path / "plant.toml"
    cfg.save_toml(path)
    out = tmp_path / "sim"
    assert (
        main(["identify", "--simulate", "--quick", "--config", str(path), "--out", str(out)]) == 0
    )
    loaded = SimConfig.from_toml(out / "nominal.toml")
    assert loaded.controller.inertia == pytest.approx(1.1, rel=0.03)


def test_ripple_on_a_long_span_is_found() -> None:
    """A 0.01 rad ripple over 450 rad of travel: the positions' grid was
    span / 2^16 = 0.0069 rad, too coarse to hold the line (its Nyquist
    period 0.014 rad), and the ripple was missed (not detected); the grid is
    now span / 2^20 or the position step, whichever is coarser."""
    from encoder_ctrl.identify import fit_ripple

    rng = np.random.default_rng(0)
    period, n = 1e-3, 100_000
    q, v, tau = [], [], []
    for speed in (1.0, 2.0, -1.5):  # 4 x the median step: 0.006 rad, below 0.01
        run = np.arange(n) * speed * period
        q.append(run)
        v.append(np.full(n, speed))
        ripple = 0.5 * np.sin(2 * np.pi * run / 0.01 + 0.3) * np.sign(speed)
        tau.append(0.2 * speed + 2.64 * np.sign(speed) + ripple + rng.normal(0, 0.05, n))
    fit = fit_ripple(np.concatenate(q), np.concatenate(tau), np.concatenate(v))
    assert fit.detected
    assert fit.period == pytest.approx(0.01, rel=1e-6)
    assert fit.amplitude == pytest.approx(0.5, rel=0.01)  # 0.05 N m noise over 3e5 samples
