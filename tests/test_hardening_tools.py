"""Hardening of the tools: sweeps and designs, identification, compare, and
their command lines (one line and exit 2 for every user error, no file
left half written, no hang on a wrong ``--scheduler``)."""

from __future__ import annotations

import http.server
import re
import socket
import threading
import time
import tracemalloc
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from encoder_ctrl import FrictionParams, SimConfig, friction_torque, random_design, sweep
from encoder_ctrl.cli import main
from encoder_ctrl.comparison import compare
from encoder_ctrl.identify import (
    IdentificationWarning,
    fit_friction,
    fit_inertia,
    fit_ripple,
    run_experiments,
)

pytest.importorskip("scipy")

SHORT = SimConfig.paper().replace(duration=0.01)
FRICTIONLESS = SimConfig.paper().update(
    {f"plant.friction.{k}": 0.0 for k in ("viscous", "coulomb", "static")}
    | {"plant.ripple_amplitude": 0.0}
)
PAPER_FRICTION = FrictionParams.paper()
SPEEDS = np.concatenate([np.geomspace(0.01, 5, 30), -np.geomspace(0.01, 5, 30)])
TORQUES = friction_torque(SPEEDS, PAPER_FRICTION)

# ------------------------------------------------------------ sweeps and designs


@pytest.mark.parametrize(
    ("call", "exc", "message"),
    [
        (lambda: sweep(SHORT, grid={1: [1.0]}), TypeError,
            "sweep: field names must be dotted strings "
            "('controller.error_pole'), got 1 (in grid)"),
        (lambda: sweep(SHORT, grid={None: [1.0]}), TypeError,
            "sweep: field names must be dotted strings "
            "('controller.error_pole'), got None (in grid)"),
        (lambda: sweep(SHORT, grid={"": [1.0]}), TypeError,
            "sweep: field names must be dotted strings "
            "('controller.error_pole'), got '' (in grid)"),
        (lambda: sweep(SHORT, samples=[{3: 1.0}]), TypeError,
            "sweep: field names must be dotted strings "
            "('controller.error_pole'), got 3 (in samples[0])"),
        (lambda: random_design({"a": ("0", "1")}, 2), TypeError,
            "random_design: ranges['a'] must be (low, high), two real numbers (not "
            "strings or bools), got ('0', '1')"),
        (lambda: random_design({"a": (False, True)}, 2), TypeError,
            "random_design: ranges['a'] must be (low, high), two real numbers"),
        (lambda: random_design({"a": (0.0, True)}, 2), TypeError,
            "random_design: ranges['a'] must be (low, high)"),
        (lambda: random_design({"a": "01"}, 2), TypeError,
            "random_design: ranges['a'] must be (low, high)"),
        (lambda: random_design({"a": (0.0, 1.0, 2.0)}, 2), TypeError,
            "random_design: ranges['a'] must be (low, high)"),
        (lambda: random_design({1: (0.0, 1.0)}, 2), TypeError,
            "random_design: field names must be dotted strings "
            "('controller.error_pole'), got 1 (in ranges)"),
        (lambda: random_design({"a": (0.0, 1.0)}, 2, seed=-1), ValueError,
            "random_design: seed must be an integer >= 0, got -1"),
        (lambda: random_design({"a": (1.0, 2.0)}, 2, log="a"), TypeError,
            "random_design: log must be a list of field names, got 'a'"),
    ],
)  # fmt: skip
def test_sweeps_and_designs_name_what_is_wrong(call: Any, exc: type, message: str) -> None:
    with pytest.raises(exc) as info:
        call()
    assert str(info.value).startswith(message), str(info.value)


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ({"duration": [0.01, 2e6]}, "sweep: run 1 (duration=2000000.0): duration: must be at most "
            "1e+06 s (10^9 steps of the period 0.001 s), got 2e+06"),
        ({"period": [1e-3, 1e300]},
            "sweep: run 1 (period=1e+300): period: must be in [1e-9, 1e4] s, got 1e300"),
    ],
)  # fmt: skip
def test_a_sweep_refuses_before_running_what_a_run_refuses(
    grid: dict[str, Any], message: str
) -> None:
    progress: list[int] = []
    with pytest.raises(ValueError) as info:
        sweep(SHORT, grid=grid, progress=progress.append)
    assert str(info.value) == message
    assert info.value.run == 1 and info.value.path == message.split(": ")[2]  # type: ignore[attr-defined]
    assert progress == []  # nothing ran


def test_a_design_with_numpy_bounds_still_draws() -> None:
    a = random_design({"a": (np.float64(1.0), np.int64(3))}, 4, seed=np.int64(2))
    b = random_design({"a": (1.0, 3.0)}, 4, seed=2)
    assert a == b and all(1.0 <= r["a"] <= 3.0 for r in a)


# ------------------------------------------------------------ fit_friction


def _fit(*args: Any, **kwargs: Any) -> Any:
    return fit_friction(*args, **kwargs)


@pytest.mark.parametrize(
    ("velocity", "torque", "kwargs", "exc", "message"),
    [
        (SPEEDS * 1e200, TORQUES, {}, ValueError,
            "fit_friction: velocity[0] is 1e+198, beyond the accepted magnitude "
            "1e+06 (60 such samples): check the units"),
        (SPEEDS, TORQUES * 1e300, {}, ValueError, "fit_friction: torque[0] is"),
        (SPEEDS.reshape(6, 10), TORQUES.reshape(6, 10), {}, ValueError,
            "fit_friction: velocity must be one-dimensional, got shape (6, 10)"),
        (SPEEDS, TORQUES.reshape(60, 1), {}, ValueError,
            "fit_friction: torque must be one-dimensional, got shape (60, 1)"),
        (SPEEDS, -TORQUES, {}, ValueError,
            "fit_friction: the torque has the opposite sign of the velocity at 100 "
            "% of the moving samples"),
        (SPEEDS, TORQUES, {"separate": "no"}, TypeError,
            "fit_friction: separate must be True or False, got 'no'"),
        (SPEEDS, TORQUES, {"separate": 1}, TypeError,
            "fit_friction: separate must be True or False, got 1"),
        (SPEEDS, TORQUES, {"loss": "l2"}, ValueError,
            "fit_friction: loss must be one of linear, soft_l1"),
        ("1,2,3", TORQUES, {}, TypeError,
            "fit_friction: velocity must be an array of real numbers"),
        (SPEEDS, TORQUES, {"breakaway": [[1.0, 2.0]]}, ValueError,
            "fit_friction: breakaway must be one-dimensional"),
    ],
)  # fmt: skip
def test_fit_friction_refuses_bad_data_clearly(
    velocity: Any, torque: Any, kwargs: dict[str, Any], exc: type, message: str
) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        with pytest.raises(exc) as info:
            _fit(velocity, torque, **kwargs)
    assert str(info.value).startswith(message), str(info.value)


def test_an_outlier_is_bounded_and_named() -> None:
    torque = TORQUES.copy()
    torque[5] = 1e6  # one wild sample at a slow speed
    with pytest.warns(IdentificationWarning) as caught:
        fit = fit_friction(SPEEDS, torque)
    text = " ".join(str(w.message) for w in caught)
    assert "1 sample(s) lie more than 10 robust standard deviations off the fit" in text
    assert "tau sgn(v) = 1e+06 N m" in text
    # a wild sample against its motion is named with its sign as fitted (the
    # torque times the direction of motion: negative here; it was "|tau| = -1e6")
    flipped = TORQUES.copy()
    flipped[5] = -1e6
    with pytest.warns(IdentificationWarning) as caught:
        fit_friction(SPEEDS, flipped)
    assert "tau sgn(v) = -1e+06 N m" in " ".join(str(w.message) for w in caught)
    # Bounded: the Stribeck decay no faster than exp(-50) at the slowest speed,
    # the static friction within 10 times the torque's 90th percentile.
    assert fit.params.stribeck <= 50 / 0.01**2
    assert fit.params.static <= 10 * np.quantile(np.abs(TORQUES), 0.9)


@pytest.mark.parametrize(
    ("velocity", "message"),
    [
        (np.round(SPEEDS * 20), "every velocity is a whole number: is it in counts per sample"),
        (
            SPEEDS * 1e5,
            "speeds up to 5e+05 rad/s (above 10000 rad/s, about 10^5 rpm): is the "
            "velocity in counts per second",
        ),
    ],
)
def test_velocities_in_counts_are_warned_about(velocity: Any, message: str) -> None:
    moving = velocity != 0
    with pytest.warns(IdentificationWarning, match=re.escape(message)):
        fit_friction(velocity[moving], friction_torque(velocity[moving], PAPER_FRICTION))


def test_a_clean_fit_warns_of_nothing() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fit = fit_friction(SPEEDS, TORQUES)
    for name in ("viscous", "coulomb", "static", "stribeck"):
        assert getattr(fit.params, name) == pytest.approx(getattr(PAPER_FRICTION, name), rel=1e-6)


@pytest.mark.parametrize(
    ("velocity", "exc", "message"),
    [
        (np.nan, ValueError, "FrictionFit.predict: velocity must be finite, got nan"),
        (
            [0.1, np.inf],
            ValueError,
            "FrictionFit.predict: velocity must be finite, got inf (at flat index 1)",
        ),
        ("0.1", TypeError, "FrictionFit.predict: velocity must be real numbers"),
        (
            [True, False],
            TypeError,
            "FrictionFit.predict: velocity must be real numbers, got dtype bool",
        ),
    ],
)
def test_predict_refuses_what_is_not_a_finite_speed(velocity: Any, exc: type, message: str) -> None:
    fit = fit_friction(SPEEDS, TORQUES)
    with pytest.raises(exc) as info:
        fit.predict(velocity)
    assert str(info.value).startswith(message)
    assert fit.predict(0.5) == pytest.approx(
        float(friction_torque(np.array([0.5]), PAPER_FRICTION)[0])
    )


# ------------------------------------------------------------ fit_ripple


Q = np.linspace(0.0, 2.0, 4000)
V = np.full(Q.size, 0.5)
NOISE = np.random.default_rng(0).standard_normal(Q.size)


@pytest.mark.parametrize(
    ("torque", "detected"),
    [
        (np.full(Q.size, 2.0), False),  # a constant
        (2.0 + 0.3 * Q, False),  # a linear trend
        (2.0 - 1.5 * Q, False),  # a steeper one, falling
        (2.0 + 0.01 * NOISE, False),  # pure noise
        (2.0 + 0.3 * Q + 0.01 * NOISE, False),  # a trend and noise
        (2.0 + 0.1 * np.sin(2 * np.pi * Q / 0.05) + 0.01 * NOISE, True),  # a ripple in noise
        (2.0 + 0.1 * np.sin(2 * np.pi * Q / 0.05), True),  # an exact ripple
    ],
)
def test_fit_ripple_detects_a_ripple_only(torque: Any, detected: bool) -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fit = fit_ripple(Q, torque, V)
    assert fit.detected is detected, fit
    assert (fit.p_value < 1e-3) is detected
    if not detected:
        assert any("ripple not identified" in str(w.message) for w in caught)
        assert "not detected: not significant against noise and a trend" in fit.report()


def test_fit_ripple_on_noise_is_not_detected_for_any_seed() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        found = [
            fit_ripple(Q, 2.0 + 0.01 * np.random.default_rng(s).standard_normal(Q.size), V).detected
            for s in range(20)
        ]
    assert not any(found)


def test_fit_ripple_memory_does_not_grow_with_periods_times_samples() -> None:
    n = 300_000
    q = np.linspace(0.0, 3.0, n)
    tau = 2.0 + 0.1 * np.sin(2 * np.pi * q / 0.05)
    v = np.full(n, 0.5)
    tracemalloc.start()
    try:
        fit = fit_ripple(q, tau, v, min_period=0.01, max_period=0.2)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert fit.detected and fit.period == pytest.approx(0.05, rel=1e-3)
    # A samples x 64 periods intermediate would take 3 arrays of 154 MB; the
    # blocks keep it to a few tens of MB beside a few copies of the input.
    assert peak < 40 * n * 8 + 60e6, peak / 1e6


@pytest.mark.parametrize(
    ("kwargs", "exc", "message"),
    [
        ({"max_period": "1"}, TypeError, "fit_ripple: max_period must be a real number, got '1'"),
        ({"max_period": True}, TypeError, "fit_ripple: max_period must be a real number, got True"),
        ({"min_period": np.nan}, ValueError,
            "fit_ripple: min_period must be a finite number > 0 rad, got nan"),
        ({"min_period": -1.0}, ValueError,
            "fit_ripple: min_period must be a finite number > 0 rad, got -1.0"),
        ({"max_period": np.inf}, ValueError,
            "fit_ripple: max_period must be a finite number > 0 rad, got inf"),
        ({"min_period": 0.5, "max_period": 0.1}, ValueError,
            "fit_ripple: the ripple cannot be identified: 4000 moving samples over "
            "2 rad; need at least 8, and periods to scan from min_period 0.5 rad up "
            "to max_period 0.1 rad"),
    ],
)  # fmt: skip
def test_fit_ripple_checks_its_bounds(kwargs: dict[str, Any], exc: type, message: str) -> None:
    with pytest.raises(exc) as info:
        fit_ripple(Q, 2.0 + 0.3 * Q, V, **kwargs)
    assert str(info.value).startswith(message), str(info.value)
    assert "nan" not in str(info.value).split("got")[0]


# ------------------------------------------------------------ fit_inertia


def _steps(sign: float = 1.0) -> tuple[Any, Any]:
    """Positions and torques of a unit inertia under a torque step, friction-free beyond B."""
    T, n = 1e-3, 400
    tau = np.where(np.arange(n) < 200, 1.0, 1.5)
    friction = FrictionParams(1.0, 0.0, 0.0, 0.0)
    v, q, qs = 1.0, 0.0, []
    for k in range(n):
        qs.append(q)
        a = (tau[k] - float(friction_torque(np.array([v]), friction)[0])) / 2.0
        q += v * T + 0.5 * a * T * T
        v += a * T
    q_arr = np.array(qs)
    return (q_arr if sign > 0 else -q_arr[::-1]), tau, friction  # type: ignore[return-value]


def test_fit_inertia_recovers_the_inertia() -> None:
    q, tau, friction = _steps()
    fit = fit_inertia(q, tau, 1e-3, friction)
    assert fit.inertia == pytest.approx(2.0, rel=0.02)


@pytest.mark.parametrize(
    ("change", "exc", "message"),
    [
        ({"half_window": 2.5}, TypeError,
            "fit_inertia: half_window must be an integer in [1, 1000000], got 2.5"),
        ({"half_window": True}, TypeError, "fit_inertia: half_window must be an integer"),
        ({"half_window": 0}, ValueError,
            "fit_inertia: half_window must be an integer in [1, 1000000], got 0"),
        ({"period": True}, TypeError, "fit_inertia: period must be a real number, got True"),
        ({"period": "1e-3"}, TypeError, "fit_inertia: period must be a real number"),
        ({"period": np.nan}, ValueError,
            "fit_inertia: period must be a finite number in (0, 10000] s, got nan"),
        ({"friction": (1.0, 0.0, 0.0, 0.0)}, TypeError,
            "fit_inertia: friction must be a FrictionParams, got tuple"),
        ({"reverse": "time"}, ValueError,
            "fit_inertia: the fitted inertia is -21.03 kg m^2, not positive"),
        ({"reverse": "torque"}, ValueError,
            "fit_inertia: the fitted inertia is -2.143 kg m^2, not positive"),
    ],
)  # fmt: skip
def test_fit_inertia_refuses_bad_arguments_and_a_negative_inertia(
    change: dict[str, Any], exc: type, message: str
) -> None:
    q, tau, friction = _steps()
    args: dict[str, Any] = {"position": q, "torque": tau, "period": 1e-3, "friction": friction}
    if change.get("reverse") == "time":  # the log played backwards
        args["position"], args["torque"] = q[::-1].copy(), tau[::-1].copy()
    elif change.get("reverse") == "torque":  # the torque in the other sign convention
        args["torque"] = -tau
    else:
        args.update(change)
    with pytest.raises(exc) as info:
        fit_inertia(**args)
    assert str(info.value).startswith(message), str(info.value)


# ------------------------------------------------------------ run_experiments


@pytest.mark.parametrize(
    ("kwargs", "exc", "message"),
    [
        ({"n_speeds": True}, TypeError,
            "run_experiments: n_speeds must be an integer in [2, 1000], got True"),
        ({"n_speeds": -3}, ValueError,
            "run_experiments: n_speeds must be an integer in [2, 1000], got -3"),
        ({"n_speeds": 2.0}, TypeError, "run_experiments: n_speeds must be an integer"),
        ({"speeds": [1e9]}, ValueError,
            "run_experiments: speeds must be a list of speeds in (0, 1570.8] rad/s "
            "(a quarter turn per sample at this period)"),
        ({"speeds": [np.nan]}, ValueError,
            "run_experiments: speeds must be a list of speeds in (0, "),
        ({"speeds": "12"}, TypeError,
            "run_experiments: speeds must be numbers (rad/s), got '12'"),
        ({"settle_s": -1.0}, ValueError,
            "run_experiments: settle_s must be a finite number in [0, 3600] s, got "
            "-1.0"),
        ({"measure_s": np.inf}, ValueError,
            "run_experiments: measure_s must be a finite number in (0, 3600] s, got "
            "inf"),
        ({"scan_s": "4"}, TypeError, "run_experiments: scan_s must be a real number"),
        ({"quick": "yes"}, TypeError,
            "run_experiments: quick must be True or False, got 'yes'"),
        ({"breakaway": 1}, TypeError, "run_experiments: breakaway must be True or False"),
        ({"config_or_plant": FRICTIONLESS}, ValueError,
            "run_experiments: the plant has no friction"),
    ],
)  # fmt: skip
def test_run_experiments_refuses_up_front(kwargs: dict[str, Any], exc: type, message: str) -> None:
    start = time.perf_counter()
    with pytest.raises(exc) as info:
        run_experiments(**kwargs)
    assert str(info.value).startswith(message), str(info.value)
    assert time.perf_counter() - start < 2.0  # before any experiment runs


# ------------------------------------------------------------ compare


@pytest.mark.parametrize(
    ("kwargs", "exc", "message"),
    [
        ({"logs": ["a.csv"], "column": "c", "period": True, "pulses_per_rev": 1000}, TypeError,
            "compare: period must be a number of seconds, got True"),
        ({"logs": ["a.csv"], "column": "c", "period": 0.0, "pulses_per_rev": 1000}, ValueError,
            "compare: period must be a finite number in (0, 1e4] s, got 0.0"),
        ({"estimators": [3]}, TypeError, "compare: estimators must be names (backward"),
        ({"estimators": 5}, TypeError,
            "compare: estimators must be a comma-separated string or a list of "
            "names"),
        ({"logs": "abc.csv"}, TypeError,
            "compare: logs must be a list of paths (for one log: logs=['abc.csv']), "
            "got str"),
        ({"logs": [3]}, TypeError, "compare: each log must be a path, got 3"),
        ({"logs": ["a.csv"], "column": "c", "period": 1e-3, "pulses_per_rev": True}, TypeError,
            "compare: pulses_per_rev must be an integer, got True"),
    ],
)  # fmt: skip
def test_compare_checks_its_arguments(
    tmp_path: Path, kwargs: dict[str, Any], exc: type, message: str
) -> None:
    with pytest.raises(exc) as info:
        compare(tmp_path / "out", progress=False, **kwargs)
    assert str(info.value).startswith(message), str(info.value)
    assert not (tmp_path / "out").exists()  # refused before anything is written


# ------------------------------------------------------------ command lines


def _counts_log(path: Path, counts: Any) -> Path:
    path.write_text("count\n" + "\n".join(str(int(c)) for c in counts) + "\n")
    return path


def _friction_log(path: Path, bom: bool = False) -> Path:
    rows = "\n".join(f"{v:.17g},{t:.17g}" for v, t in zip(SPEEDS, TORQUES))
    path.write_bytes(("\ufeff" if bom else "").encode() + f"v,tau\n{rows}\n".encode())
    return path


def _run(argv: list[str], capsys: Any) -> tuple[int, str]:
    try:
        code = main(argv)
    except SystemExit as e:
        code = int(e.code or 0)
    return code, capsys.readouterr().err


SWEEP_FILES = {
    "missing_base": 'base_file = "nope.toml"\n',
    "twice": '[base]\nduration = 0.01\n[grid]\n"controller.error_pole" = '
    "[1.0]\n[grid.controller]\nerror_pole = [2.0]\n",
    "ok": '[base]\nduration = 0.01\n[grid]\n"seed" = [1, 2]\n',
    "kinds": '[base]\nduration = 0.01\n[grid]\n"estimator.kind" = ["backward", "euler"]\n',
    "lists": '[base]\nduration = 0.01\n[grid]\n"controller.param_boundary_layers" = '
    "[[0.1, 0.1, 0.1, 0.1], [0.2, 0.2, 0.2, 0.2]]\n",
    "kinds2d": '[base]\nduration = 0.01\n[grid]\n"estimator.kind" = ["backward", '
    '"euler"]\n"seed" = [1, 2]\n',
}


@pytest.mark.parametrize(
    ("name", "argv", "message"),
    [
        ("missing_base", [],
            "sweep file 'SWEEP': base_file 'nope.toml': cannot read "
            "'DIR/nope.toml': No such file or directory"),
        ("twice", [],
            "sweep file 'SWEEP': grid.controller.error_pole is set twice (a dotted "
            "key and a nested table); give it once"),
        ("ok", ["--threads", "0"], "--threads: must be an integer in [1, 1024] or None, got 0"),
        ("ok", ["--threads", "5000"],
            "--threads: must be an integer in [1, 1024] or None, got 5000"),
        ("ok", ["--out", "/proc/encoder-ctrl-no/r.csv"],
            "--out: cannot create the directory '/proc/encoder-ctrl-no'"),
        ("ok", ["--out", "DIR"], "--out: must end in .csv or .parquet"),
        ("ok", ["--out", ""], "--out: expected a file name, got ''"),
        ("kinds", ["--out", "DIR/plotdir.csv"],
            "--out: the plot 'DIR/plotdir.png' beside 'DIR/plotdir.csv' is a "
            "directory"),
    ],
)  # fmt: skip
def test_sweep_cli_errors_are_one_line(
    tmp_path: Path, capsys: Any, name: str, argv: list[str], message: str
) -> None:
    spec = tmp_path / "sweep.toml"
    spec.write_text(SWEEP_FILES[name])
    (tmp_path / "plotdir.png").mkdir()
    argv = [a.replace("DIR", str(tmp_path)) for a in argv]
    code, err = _run(
        ["sweep", str(spec), "--no-progress", "--out", str(tmp_path / "r.csv"), *argv], capsys
    )
    expected = message.replace("SWEEP", str(spec)).replace("DIR", str(tmp_path))
    assert (
        code == 2
        and err == f"encoder-ctrl: error: {expected}\n"
        or (
            code == 2
            and err.startswith(f"encoder-ctrl: error: {expected}")
            and err.count("\n") == 1
        )
    ), err
    assert not any(p.suffix in (".csv", ".tmp") for p in tmp_path.iterdir())


def test_sweep_file_not_utf8_is_named(tmp_path: Path, capsys: Any) -> None:
    spec = tmp_path / "s.toml"
    spec.write_bytes(b'metric = "\xff"\n')
    code, err = _run(["sweep", str(spec), "--no-progress"], capsys)
    assert code == 2
    assert (
        err
        == f"encoder-ctrl: error: sweep file {str(spec)!r}: not UTF-8 text (byte 0xff on line 1)\n"
    )


@pytest.mark.parametrize("name", ["kinds", "lists", "kinds2d"])
def test_sweep_cli_plots_grids_of_kinds_and_lists(tmp_path: Path, capsys: Any, name: str) -> None:
    spec = tmp_path / "sweep.toml"
    spec.write_text(SWEEP_FILES[name])
    out = tmp_path / "r.csv"
    code, err = _run(["sweep", str(spec), "--no-progress", "--out", str(out)], capsys)
    assert code == 0, err
    assert out.exists() and out.with_suffix(".png").stat().st_size > 1000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "r.png", "sweep.toml"]


def test_sweep_file_reads_a_sampled_reference_side_file(tmp_path: Path) -> None:
    from encoder_ctrl.sweep_files import load_sweep

    x = np.linspace(0.0, 1.0, 50)
    np.savez(tmp_path / "ref.npz", position=x, velocity=np.ones(50), acceleration=np.zeros(50))
    spec = tmp_path / "sweep.toml"
    spec.write_text(
        '[base]\nduration = 0.01\n[base.reference]\nkind = "sampled"\nsampled_file = "ref.npz"\n'
    )
    loaded = load_sweep(spec)
    assert loaded.base.reference.sampled_position == tuple(x.tolist())


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--velocity", "v", "--torque", "v"],
            "identify: --velocity and --torque name the same column 'v'"),
        (["--counts", "v", "--torque", "v", "--pulses-per-rev", "100", "--period", "1e-3"],
            "identify: --counts and --torque name the same column 'v'"),
        (["--velocity", "v", "--torque", "tau", "--out", ""],
            "--out: expected a directory name, got ''"),
        (["--velocity", "v", "--torque", "tau", "--out", "/proc/encoder-ctrl-no"],
            "--out: cannot create the directory '/proc/encoder-ctrl-no'"),
        (["--velocity", "v", "--torque", "tau", "--out", "LOG"],
            "--out: 'LOG' exists and is not a directory"),
        (["--counts", "c", "--torque", "tau", "--pulses-per-rev", "100", "--period", "0"],
            "--period: BackwardDifference: period must be in [1e-9, 1e4] s, got 0.0"),
        (["--counts", "c", "--torque", "tau", "--pulses-per-rev", "100", "--period", "1e-3",
          "--max-steps", "0"], "--max-steps: "),
    ],
)  # fmt: skip
def test_identify_cli_errors_are_one_line_naming_the_option(
    tmp_path: Path, capsys: Any, argv: list[str], message: str
) -> None:
    log = _friction_log(tmp_path / "log.csv")
    argv = [a.replace("LOG", str(log)) for a in argv]
    code, err = _run(["identify", str(log), *argv], capsys)
    assert code == 2 and err.startswith(
        f"encoder-ctrl: error: {message.replace('LOG', str(log))}"
    ), err
    assert err.count("\n") == 1


def test_identify_cli_reads_a_log_with_a_byte_order_mark(tmp_path: Path, capsys: Any) -> None:
    log = _friction_log(tmp_path / "log.csv", bom=True)
    out = tmp_path / "out"
    code, err = _run(
        ["identify", str(log), "--velocity", "v", "--torque", "tau", "--out", str(out)], capsys
    )
    assert code == 0, err
    assert sorted(p.name for p in out.iterdir()) == ["nominal.toml", "report.txt", "stribeck.png"]
    nominal = SimConfig.from_toml(out / "nominal.toml").controller.nominal
    assert nominal.coulomb == pytest.approx(PAPER_FRICTION.coulomb, rel=1e-6)


def test_identify_leaves_no_file_when_the_disk_is_full(
    tmp_path: Path, capsys: Any, monkeypatch: Any
) -> None:
    import encoder_ctrl._plotting as plotting

    def full(*args: Any, **kwargs: Any) -> None:
        raise OSError(28, "No space left on device", str(args[1]))

    monkeypatch.setattr(plotting, "save", full)
    log = _friction_log(tmp_path / "log.csv")
    out = tmp_path / "out"
    code, err = _run(
        ["identify", str(log), "--velocity", "v", "--torque", "tau", "--out", str(out)], capsys
    )
    assert (
        code == 2 and "No space left on device; nothing was written" in err and err.count("\n") == 1
    )
    assert list(out.iterdir()) == []


def test_estimate_refuses_to_overwrite_its_input(tmp_path: Path, capsys: Any) -> None:
    log = _counts_log(tmp_path / "log.csv", np.arange(50) * 3)
    before = log.read_bytes()
    for output in (str(log), str(tmp_path / "." / "log.csv")):
        code, err = _run(["estimate", str(log), "--column", "count", "--period", "1e-3",
                          "--pulses-per-rev", "1000", "--min-pulses", "2", "--max-steps", "10",
                          "-o", output], capsys)  # fmt: skip
        assert code == 2 and "is the input log" in err and err.count("\n") == 1
    assert log.read_bytes() == before


@pytest.mark.parametrize(
    ("counts", "argv", "message"),
    [
        ((np.arange(3000) * 40) % 65536, [],
            "compare: LOG: the counts jump by 65496 between lines 1640 and 1641, "
            "more than half the range of a 16-bit counter: a wrapping counter?"),
        (np.concatenate([np.arange(100), np.arange(100) + 10**6]), [],
            "compare: LOG: the counts jump by 999901 between lines 101 and 102, "
            "more than a quarter turn (256000 counts) in one sample"),
        (np.arange(300), ["--period", "0"],
            "--period: must be a finite number in (0, 1e4] s, got 0"),
        (np.arange(300), ["--period", "nan"],
            "--period: must be a finite number in (0, 1e4] s, got nan"),
        (np.arange(300), ["--pulses-per-rev", "0"], "--pulses-per-rev: "),
        (np.arange(300), ["--estimators", "kalmann"],
            "--estimators: estimators must be a comma-separated list of"),
    ],
)  # fmt: skip
def test_compare_cli_errors_are_one_line_naming_the_option(
    tmp_path: Path, capsys: Any, counts: Any, argv: list[str], message: str
) -> None:
    log = _counts_log(tmp_path / "log.csv", counts)
    base = {"--column": "count", "--period": "1e-3", "--pulses-per-rev": "1024000"}
    for option, value in zip(argv[::2], argv[1::2]):
        base[option] = value
    flat = [x for kv in base.items() for x in kv]
    code, err = _run(["compare", "--log", str(log), *flat, "--quick", "--no-progress",
                      "--out", str(tmp_path / "out")], capsys)  # fmt: skip
    assert code == 2, err
    assert err.startswith(f"encoder-ctrl: error: {message.replace('LOG', str(log))}"), err
    assert err.count("\n") == 1


# ------------------------------------------------------------ --scheduler


@pytest.fixture
def http_server() -> Iterator[str]:
    """A plain HTTP server on a local port: not a Dask scheduler."""

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args: Any) -> None:
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"tcp://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def _closed_port() -> str:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    return f"tcp://127.0.0.1:{port}"


def _sweep_with(tmp_path: Path, capsys: Any, address: str) -> tuple[int, str, float]:
    pytest.importorskip("distributed")
    spec = tmp_path / "s.toml"
    spec.write_text(SWEEP_FILES["ok"])
    start = time.perf_counter()
    code, err = _run(["sweep", str(spec), "--no-progress", "--out", str(tmp_path / "r.csv"),
                      "--scheduler", address], capsys)  # fmt: skip
    return code, err, time.perf_counter() - start


def test_scheduler_at_an_http_server_is_refused_in_time(
    tmp_path: Path, capsys: Any, http_server: str
) -> None:
    code, err, took = _sweep_with(tmp_path, capsys, http_server)
    assert code == 2 and err.startswith(
        f"encoder-ctrl: error: --scheduler: no Dask scheduler answers at {http_server!r} within 5 s"
    ), err
    assert err.count("\n") == 1 and took < 15
    assert not (tmp_path / "r.csv").exists()


def test_scheduler_at_a_closed_port_is_refused_in_time(tmp_path: Path, capsys: Any) -> None:
    address = _closed_port()
    code, err, took = _sweep_with(tmp_path, capsys, address)
    assert code == 2 and err.startswith(
        f"encoder-ctrl: error: --scheduler: no Dask scheduler answers at {address!r}"
    ), err
    assert err.count("\n") == 1 and took < 15


def test_scheduler_without_workers_is_refused_in_time(tmp_path: Path, capsys: Any) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=0, processes=False, protocol="tcp", dashboard_address=":0"
    ) as cluster:
        code, err, took = _sweep_with(tmp_path, capsys, cluster.scheduler_address)
    address = cluster.scheduler_address
    assert code == 2 and err.startswith(
        f"encoder-ctrl: error: --scheduler: the scheduler at {address!r} has no worker"
    ), err
    assert err.count("\n") == 1 and took < 15
