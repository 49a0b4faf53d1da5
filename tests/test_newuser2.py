"""A new user's joint, round 2: ``compare`` on their joint, wrapped counters
caught by ``estimate``, and warnings where a paper default would trap a
custom joint. The joint: a 4096-line encoder read X4 (16384 counts/rev),
4 kHz, inertia 0.01 kg m^2, friction about 0.1 N m, gains scaled by
``scaled_gains``."""

from __future__ import annotations

import csv
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import encoder_ctrl as ec
from cli_common import assert_refused, run_main
from encoder_ctrl.comparison.motions import Joint, paper_motion, ramp_speeds
from encoder_ctrl.config import PaperDefaultWarning
from encoder_ctrl.simulation import BelowBreakawayWarning, WindowAtCapWarning
from encoder_ctrl.sweeps import SeedsWithoutEffectWarning

T = 2.5e-4
N = 16384
R = 2 * math.pi / N
FRICTION = ec.FrictionConfig(viscous=0.01, coulomb=0.1, static=0.05, stribeck=20.0)
LIMIT = 1.5


def joint(friction: Any = FRICTION, **changes: Any) -> Any:
    return ec.SimConfig.paper().replace(
        encoder=ec.EncoderConfig(pulses_per_rev=N),
        period=T,
        duration=1.0,
        plant=ec.PlantConfig(inertia=0.01, friction=friction),
        controller=ec.ControllerConfig(
            kind="decomposition", torque_limit=LIMIT, **ec.scaled_gains(0.01, T)
        ),
        reference=ec.ReferenceConfig(kind="cosine", amplitude=1.0, angular_frequency=math.pi / 2),
        estimator=ec.EstimatorConfig(kind="backward", min_pulses=10, max_steps=400),
        **changes,
    )


# ---------------------------------------------------------------- compare


def test_joint_from_config_scales_to_its_encoder_period_and_torque_limit() -> None:
    j = Joint.from_config(joint())
    assert j.count_speed == pytest.approx(2 * math.pi / N / T, rel=1e-12)
    # half the limit above the Coulomb friction: (0.75 - 0.1) / 0.01 for both
    assert j.top_speed == pytest.approx(65.0, rel=1e-12)
    assert j.max_accel == pytest.approx(65.0, rel=1e-12)
    m = paper_motion(True, j)
    # the paper motion's peak in counts per sample, the paper's 0.003 rad at pi/2 rad/s
    paper_peak = 0.003 * (math.pi / 2) / (2 * math.pi / 1024000 / 1e-3)
    assert np.max(np.abs(m.vbar)) / j.count_speed == pytest.approx(paper_peak, rel=1e-3)
    assert m.period == T and m.resolution == pytest.approx(R, rel=1e-15)
    slow = Joint(N, T, top_speed=2.0)  # ramps beyond the top speed are left out
    assert all(c * slow.count_speed <= 2.0 for c in ramp_speeds(slow))
    assert len(ramp_speeds(slow)) == 3


def test_joint_refuses_a_limit_below_coulomb() -> None:
    cfg = joint().update({"controller.torque_limit": 0.15})
    with pytest.raises(ValueError, match=r"torque_limit = 0\.15 .*plant\.friction\.coulomb"):
        Joint.from_config(cfg)


@pytest.fixture(scope="module")
def own(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    out = tmp_path_factory.mktemp("own")
    return ec.compare(
        out,
        config=joint(),
        quick=True,
        progress=False,
        estimators="backward,kalman,euler",
        max_delay=0.01,
        motion="paper",
    )


def test_compare_labels_the_rigid_and_the_flexible_columns(own: dict[str, Any]) -> None:
    from encoder_ctrl.comparison.report import render_markdown

    text = render_markdown(own)
    lines = text.splitlines()
    closed = lines.index("## Closed loop")
    header = next(line for line in lines[closed:] if line.startswith("| estimator | tuning |"))
    cells = [c.strip() for c in header.strip("|").split("|")]
    assert cells[2:5] == [
        "rigid: RMS error [counts]",
        "rigid: max error [counts]",
        "rigid: torque chatter [N m]",
    ]
    assert cells[5].startswith("flexible:") and "on the rigid joint" in text
    # the rigid columns hold the run without the flexible mode
    row = own["closed_loop"][0]
    first = lines[lines.index(header) + 2]
    assert first.split("|")[3].strip() == f"{row['rms_error_counts']:.2f}"


def test_compare_on_the_joint_uses_its_closed_loop_and_budget(own: dict[str, Any]) -> None:
    assert own["joint"]["pulses_per_rev"] == N and own["joint"]["period"] == T
    assert [b["delay_s"] for b in own["pareto"]["best_at"]] == [0.01, 0.05]
    for name in ("backward", "kalman"):
        assert own["tunings"][name]["delay_s"] <= 0.01 + 1e-12, name
    # its closed loop: the configuration's own estimator row is simulate() of it
    row = own["closed_loop"][0]
    direct = ec.simulate(joint().replace(plant=joint().plant.replace(flexible=None))).metrics()
    assert row["rms_error_counts"] == direct["rms_error_counts"]
    # a paper-loop run of the same estimator differs (it is not the paper's loop)
    paper = ec.simulate(
        ec.SimConfig.paper().replace(duration=1.0, estimator=joint().estimator)
    ).metrics()
    assert row["rms_error_counts"] != paper["rms_error_counts"]


def test_compare_md_names_the_joint(own: dict[str, Any], tmp_path: Path) -> None:
    md = ec.comparison.report.render_markdown(own)
    assert "16,384 counts/rev" in md and "4000 Hz" in md
    assert "the configuration's closed loop" in md
    assert "10 ms" in own["tuning_rule"]


def test_compare_cli_config_with_lugre(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    lugre = ec.FrictionConfig(
        kind="lugre", viscous=0.01, coulomb=0.1, static=0.05, stribeck=20.0, bristle_stiffness=1e3
    )
    path = tmp_path / "joint.toml"
    joint(lugre).save_toml(path)
    out = tmp_path / "cmp"
    argv = ["compare", "--config", str(path), "--quick", "--no-progress", "--motion", "paper",
            "--estimators", "backward,euler", "--max-delay", "0.01", "--out", str(out)]  # fmt: skip
    code, _, err = run_main(argv, capsys)
    assert code == 0, err
    import json

    r = json.loads((out / "compare.json").read_text())
    assert r["joint"]["pulses_per_rev"] == N
    assert all(math.isfinite(c["rms_error_counts"]) for c in r["closed_loop"])
    assert r["closed_loop"][0]["rms_error_counts"] < 50  # it tracks


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--max-delay", "0"], ["--max-delay", "(0, 10]"]),
        (["--max-delay", "nan"], ["--max-delay"]),
        (["--config", "missing.toml"], ["missing.toml"]),
    ],
)
def test_compare_cli_bad_options(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], words: list[str]
) -> None:
    code, _, err = run_main(["compare", "--quick", "--out", str(tmp_path / "o"), *argv], capsys)
    assert_refused(code, err, words)


@pytest.mark.parametrize(
    ("kw", "error", "words"),
    [
        ({"config": "joint.toml"}, TypeError, "config must be a SimConfig"),
        ({"max_delay": True}, TypeError, "max_delay must be a number"),
        ({"max_delay": -1.0}, ValueError, "max_delay must be a finite number"),
        ({"max_delay": 1e-5, "config": None}, None, None),
    ],
)
def test_compare_bad_arguments(tmp_path: Path, kw: dict[str, Any], error: Any, words: Any) -> None:
    if error is None:  # below one period of the joint
        with pytest.raises(ValueError, match=r"max_delay .*\[0\.00025, 10\]"):
            ec.compare(tmp_path, config=joint(), max_delay=1e-5, progress=False)
        return
    with pytest.raises(error, match=words):
        ec.compare(tmp_path, progress=False, **kw)


def _log(path: Path, counts: np.ndarray) -> Path:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["c"])
        w.writerows([[int(c)] for c in counts])
    return path


@pytest.mark.parametrize("max_delay", [None, 0.05])
def test_log_text_agrees_with_its_table(tmp_path: Path, max_delay: float | None) -> None:
    t = np.arange(4000) * 1e-3
    counts = np.floor(2000 * (1 - np.cos(2 * np.pi * 0.5 * t))).astype(np.int64)
    log = _log(tmp_path / "log.csv", counts)
    r = ec.compare(tmp_path / "o", logs=[log], column="c", period=1e-3, pulses_per_rev=4096,
                   estimators="backward,kalman,euler", quick=True, progress=False,
                   max_delay=max_delay)  # fmt: skip
    budget = 2e-3 if max_delay is None else max_delay
    chosen = r["logs"][0]["chosen"]
    outside = [n for n, c in chosen.items() if c["delay_s"] > budget + 1e-12]
    assert [n for n, c in chosen.items() if not c["within"]] == outside
    note = r["reference_note"]
    assert f"{budget * 1e3:.3g} ms" in note
    if outside:
        assert f"no swept tuning of {', '.join(sorted(outside))} lags" in note
    else:
        assert "no swept tuning" not in note
    md = (tmp_path / "o" / "compare.md").read_text()
    for name, c in chosen.items():
        mark = "yes" if c["within"] else "no"
        assert f"| {name} | {c['described']} | {c['delay_samples']:.0f} | {mark} |" in md


@pytest.mark.parametrize(
    ("period", "budget"),
    [(5e-3, 1e-2), (1e-3, 2e-3), (5e-4, 2e-3), (2.5e-4, 2e-3), (1e-4, 2e-3)],
)
def test_log_budget_is_two_samples_or_two_ms(period: float, budget: float) -> None:
    from encoder_ctrl.comparison.logs import log_budget

    assert log_budget(period) == pytest.approx(budget, rel=1e-12)


def test_log_rule_names_the_estimators_beyond_the_budget() -> None:
    from encoder_ctrl.comparison import _log_rule

    runs = [{"chosen": {"kalman": {"within": False}, "backward": {"within": True}}},
            {"chosen": {"fixed": {"within": False}}}]  # fmt: skip
    text = _log_rule(runs, 1e-3, None)
    assert "at most 2 ms (2 samples; the default, 2 samples or 2 ms, whichever is longer)" in text
    # at 4 kHz two samples are 0.5 ms: the default budget is 2 ms, 8 samples
    fast = _log_rule(runs, 2.5e-4, None)
    assert "at most 2 ms (8 samples; the default" in fast
    assert "no swept tuning of fixed, kalman lags that little" in text
    assert "backward" not in text
    inside = _log_rule([{"chosen": {"backward": {"within": True}}}], 2.5e-4, 0.01)
    assert "at most 10 ms (40 samples) of lag" in inside and "no swept" not in inside


# ---------------------------------------------------------------- wrapped counters


def _wrapped(bits: int, signed: bool) -> np.ndarray:
    """A steady motion through a wrap of a ``bits``-bit counter."""
    span = 1 << bits
    true = np.arange(200) * (span // 50) + (span - 60 * (span // 50))
    wrapped = np.mod(true, span)
    if signed:
        wrapped = np.where(wrapped >= span // 2, wrapped - span, wrapped)
    return wrapped.astype(np.int64)


ESTIMATE = ["--column", "c", "--period", "0.001", "--pulses-per-rev", str(1 << 40),
            "--min-pulses", "2", "--max-steps", "10"]  # fmt: skip


@pytest.mark.parametrize(("bits", "signed"), [(8, False), (16, False), (16, True), (32, True)])
def test_estimate_refuses_wrapped_counts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], bits: int, signed: bool
) -> None:
    log = _log(tmp_path / "w.csv", _wrapped(bits, signed))
    code, _, err = run_main(["estimate", str(log), *ESTIMATE], capsys)
    assert_refused(code, err, ["--wrap-bits " + str(bits), f"{bits}-bit", str(log)])
    out = tmp_path / "v.csv"
    code, _, err = run_main(
        ["estimate", str(log), *ESTIMATE, "--wrap-bits", str(bits), "-o", str(out)], capsys
    )
    assert code == 0, err
    v = np.loadtxt(out, delimiter=",", skiprows=1, usecols=2)
    speed = (1 << bits) // 50 * (2 * math.pi / (1 << 40)) / 1e-3
    assert np.allclose(v[5:], speed, rtol=1e-9)


def test_estimate_keeps_a_fast_but_unwrapped_log(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # jumps of 16000 in a log beyond 16 bits: no counter of that width holds it
    log = _log(tmp_path / "f.csv", np.arange(300) * 16000)
    code, _, err = run_main(["estimate", str(log), *ESTIMATE, "-o", str(tmp_path / "o")], capsys)
    assert code == 0, err


def test_compare_log_refuses_a_quarter_range_jump(tmp_path: Path) -> None:
    counts = np.concatenate([np.arange(100), 20000 + np.arange(100)])  # < half of 2^16
    log = _log(tmp_path / "q.csv", counts)
    with pytest.raises(
        ValueError, match=r"quarter of the range of a 16-bit counter.*--wrap-bits 16"
    ):
        ec.compare(tmp_path / "o", logs=[log], column="c", period=1e-3,
                   pulses_per_rev=1 << 20, progress=False)  # fmt: skip


# ---------------------------------------------------------------- estimate guidance


def test_estimate_min_speed_max_delay_applies_suggest_estimator(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    t = np.arange(4000) * T
    counts = np.floor(0.3 * t / R + 0.37 * np.sin(3 * t)).astype(np.int64)
    log = _log(tmp_path / "l.csv", counts)
    out = tmp_path / "v.csv"
    argv = ["estimate", str(log), "--column", "c", "--period", str(T), "--pulses-per-rev", str(N),
            "--min-speed", "0.05", "--max-delay", "0.05", "-o", str(out)]  # fmt: skip
    code, _, err = run_main(argv, capsys)
    assert code == 0, err
    s = ec.suggest_estimator(R, T, 0.05, 0.05)
    assert f"--min-pulses {s.min_pulses} --max-steps {s.max_steps}" in err
    expected = ec.BackwardDifference(R, T, min_pulses=s.min_pulses, max_steps=s.max_steps).process(
        counts
    )
    got = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.array_equal(got[:, 2], expected.velocity)
    assert np.array_equal(got[:, 3], expected.window)


BASE = ["--column", "c", "--period", "0.001", "--pulses-per-rev", "1000"]


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--min-speed", "1"], ["--min-speed needs --max-delay"]),
        (["--max-delay", "0.1"], ["--max-delay needs --min-speed"]),
        (["--min-speed", "1", "--max-delay", "0.1", "--min-pulses", "3"],
         ["--min-speed", "--min-pulses", "not both"]),
        (["--min-speed", "1", "--max-delay", "0.1", "--max-steps", "9"],
         ["--max-steps", "not both"]),
        (["--min-speed", "-1", "--max-delay", "0.1"], ["--min-speed must be a finite number > 0"]),
        (["--min-speed", "1e-6", "--max-delay", "0.1"], ["--min-speed", "raise --max-delay"]),
        (["--min-speed", "1", "--max-delay", "1e-5"], ["--max-delay must be at least half"]),
        ([], ["--rel-accuracy or --min-pulses", "--max-steps", "--min-speed and --max-delay"]),
        (["--min-pulses", "2"], ["--max-steps required"]),
    ],
)  # fmt: skip
def test_estimate_guidance_bad_combinations(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], words: list[str]
) -> None:
    log = _log(tmp_path / "l.csv", np.arange(50))
    code, _, err = run_main(["estimate", str(log), *BASE, *extra], capsys)
    assert_refused(code, err, words)


# ---------------------------------------------------------------- defaults that trap


@pytest.mark.parametrize(
    ("kwargs", "missing"),
    [
        ({"viscous": 0.01, "coulomb": 0.1, "static": 0.05}, {"stribeck": 40.0}),
        ({"viscous": 0.01, "coulomb": 0.1, "stribeck": 9.0}, {"static": 5.27}),
        ({"coulomb": 0.1, "static": 0.05}, {"viscous": 3.67, "stribeck": 40.0}),
        ({"kind": "lugre", "viscous": 0.01, "coulomb": 0.1, "static": 0.05}, {"stribeck": 40.0}),
    ],
)
def test_partial_friction_warns_naming_the_missing_values(
    kwargs: dict[str, Any], missing: dict[str, float]
) -> None:
    with pytest.warns(PaperDefaultWarning) as record:
        f = ec.FrictionConfig(**kwargs)
    assert len(record) == 1
    message = str(record[0].message)
    for name, value in missing.items():
        assert f"{name} = {value!r}" in message
        assert getattr(f, name) == value
    assert record[0].filename == __file__


def test_positional_partial_friction_warns() -> None:
    with pytest.warns(PaperDefaultWarning, match="stribeck = 40.0"):
        ec.FrictionConfig(0.01, 0.1, 0.05)


@pytest.mark.parametrize(
    "make",
    [
        lambda: ec.FrictionConfig(),
        lambda: ec.FrictionConfig(coulomb=0.3),  # one change of Table 1
        lambda: FRICTION,
        lambda: FRICTION.replace(coulomb=0.2),
        lambda: ec.FrictionConfig(0.01, 0.1, 0.05, 20.0),
    ],
)
def test_full_or_single_friction_is_quiet(make: Any) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", PaperDefaultWarning)
        make()


def test_torque_limit_below_breakaway_warns_at_the_callers_line() -> None:
    trap = joint(ec.FrictionConfig())  # Table 1: breakaway 7.91 N m > 1.5 N m
    with pytest.warns(BelowBreakawayWarning, match=r"1\.5 N m .* breakaway torque 7\.91") as rec:
        ec.Simulation(trap)
    assert rec[0].filename == __file__
    assert "Set plant.friction to your joint's" in str(rec[0].message)
    # A friction of one's own above the limit: the hint is the limit, not the friction.
    own = joint(ec.FrictionConfig(0.01, 1.0, 1.0, 20.0))  # breakaway 2 N m > 1.5 N m
    with pytest.warns(BelowBreakawayWarning, match=r"breakaway torque 2 N m") as rec:
        ec.Simulation(own)
    assert "Raise the limit (or check plant.friction)" in str(rec[0].message)
    assert "Set plant.friction" not in str(rec[0].message)
    with pytest.warns(BelowBreakawayWarning) as rec:
        ec.simulate(trap.replace(duration=0.01))
    assert rec[0].filename == __file__
    with warnings.catch_warnings():
        warnings.simplefilter("error", BelowBreakawayWarning)
        ec.Simulation(joint())  # breakaway 0.15 N m
        ec.Simulation(joint(ec.FrictionConfig()).update({"controller.torque_limit": None}))


@pytest.mark.parametrize(
    ("tolerance", "estimator", "warns"),
    [
        (0.0, {}, True),
        (0.1, {}, False),
        # the seed draws a differentiator's output noise too: ideal edges are not enough
        (0.0, {"estimator.kind": "differentiator", "estimator.noise": 1e-3}, False),
        (0.0, {"estimator.kind": "differentiator"}, True),
    ],
)
def test_sweep_seeds_without_effect_warn(
    tolerance: float, estimator: dict[str, Any], warns: bool
) -> None:
    base = (
        ec.SimConfig.paper()
        .replace(duration=0.5)
        .update({"encoder.edge_tolerance": tolerance, **estimator})
    )
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        frame = ec.sweep(base, seeds=3)
    ours = [w for w in record if issubclass(w.category, SeedsWithoutEffectWarning)]
    assert len(ours) == int(warns)
    if warns:
        assert ours[0].filename == __file__
    rows = frame["rms_error_rad"].tolist()
    assert (len(set(rows)) == 1) == warns  # the warning says what the rows show


def test_sweep_seeds_with_an_edge_tolerance_in_the_grid_is_quiet() -> None:
    base = ec.SimConfig.paper().replace(duration=0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SeedsWithoutEffectWarning)
        ec.sweep(base, grid={"encoder.edge_tolerance": [0.0, 0.1]}, seeds=2)


def _hold(estimator: Any) -> Any:
    """The user's move-hold-return: 0.5 rad in 0.3 s, 1.2 s dwells."""
    return joint().replace(
        duration=3.0,
        reference=ec.ReferenceConfig(kind="min_jerk", amplitude=0.5, move_time=0.3, dwell=1.2),
        estimator=estimator,
    )


def test_window_at_cap_quiet_through_holds_with_suggested_settings() -> None:
    s = ec.suggest_estimator(R, T, min_speed=0.1, max_delay=0.02)
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        r = ec.simulate(_hold(s.config()))
    summary = r.summary
    assert summary is not None and summary.window_at_cap / summary.steps > 0.5  # at cap, held
    assert not [w for w in record if issubclass(w.category, WindowAtCapWarning)]


def test_window_at_cap_warns_at_the_caller_when_the_motion_is_too_slow() -> None:
    too_many = ec.EstimatorConfig(kind="backward", min_pulses=2000, max_steps=40)
    cfg = joint().replace(estimator=too_many)  # moves all the time: cap from the settings
    with pytest.warns(WindowAtCapWarning) as record:
        ec.simulate(cfg)
    assert record[0].filename == __file__
    message = str(record[0].message)
    assert "Holds and dwells" in message and "s R / (m T)" in message


# ---------------------------------------------------------------- smaller pieces


def test_plot_window_mean_draws_the_mean_over_each_window() -> None:
    import matplotlib

    matplotlib.use("Agg")
    t = np.arange(3000) * T
    q = 0.4 * t + 0.02 * np.sin(40 * t)  # rad
    v = 0.4 + 0.8 * np.cos(40 * t)
    est = ec.BackwardDifference(R, T, min_pulses=10, max_steps=400).process(
        np.floor(q / R).astype(np.int64)
    )
    ax = est.plot(period=T, true_velocity=v, window_mean=True)
    line = next(x for x in ax[0].lines if x.get_label() == "true, mean over the window")
    drawn = np.asarray(line.get_ydata(), dtype=float)
    k = np.arange(len(t))
    j = est.window
    exact = np.where(j > 0, (q - q[np.clip(k - j, 0, None)]) / np.maximum(j, 1) / T, np.nan)
    ok = j > 0
    assert np.allclose(drawn[ok], exact[ok], rtol=0, atol=1e-3 * 0.4)
    # the bound holds for the window mean, not for the instantaneous truth
    inside_mean = np.abs(drawn[ok] - est.velocity[ok]) <= est.bound[ok] * (1 + 1e-6) + 1e-3 * 0.4
    inside_now = np.abs(v[ok] - est.velocity[ok]) <= est.bound[ok]
    assert inside_mean.mean() > 0.999 and inside_now.mean() < 0.9
    import matplotlib.figure

    plain = est.plot(period=T, true_velocity=v, axes=matplotlib.figure.Figure().subplots(2))
    assert [x.get_label() for x in plain[0].lines][0] == "true"


@pytest.mark.parametrize(
    ("kw", "words"),
    [
        ({"window_mean": True}, "window_mean needs true_velocity"),
        ({"true_velocity": np.zeros(3), "window_mean": True}, "one value per estimate"),
    ],
)
def test_plot_window_mean_bad_input(kw: dict[str, Any], words: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    est = ec.BackwardDifference(R, T, min_pulses=2, max_steps=10).process(np.arange(20))
    with pytest.raises(ValueError, match=words):
        est.plot(**kw)


def _grid_frame() -> Any:
    import pandas as pd

    rows = [{"a": a, "b": b, "seed": s, "m": a * 10 + b + s} for a in (1.0, 2.0)
            for b in (1, 2, 3) for s in (0, 1)]  # fmt: skip
    return pd.DataFrame(rows)


@pytest.mark.parametrize("log", [False, True])
def test_heat_map_annotates_the_seed_means(log: bool) -> None:
    ax = ec.sweeps.heat_map(_grid_frame(), "a", "b", "m", log=log)
    table = np.asarray(ax.images[0].get_array())
    expected = np.array([[a * 10 + b + 0.5 for b in (1, 2, 3)] for a in (1.0, 2.0)])
    assert np.array_equal(table, expected)
    texts = sorted(t.get_text() for t in ax.texts)
    assert texts == sorted(format(x, ".3g") for x in expected.ravel())
    from matplotlib.colors import LogNorm

    assert isinstance(ax.images[0].norm, LogNorm) == log


@pytest.mark.parametrize(
    ("args", "error", "words"),
    [
        (("a", "nope", "m"), KeyError, "'nope' is not a column"),
        (("a", "b", "missing"), KeyError, "'missing' is not a column"),
    ],
)
def test_heat_map_bad_columns(args: tuple[str, str, str], error: Any, words: str) -> None:
    with pytest.raises(error, match=words):
        ec.sweeps.heat_map(_grid_frame(), *args)


def test_heat_map_log_refuses_values_at_or_below_zero() -> None:
    frame = _grid_frame().assign(m=lambda f: f["m"] - 12.5)
    with pytest.raises(ValueError, match=r"logarithmic scale needs every m > 0, got -1;"):
        ec.sweeps.heat_map(frame, "a", "b", "m", log=True)


def test_sweep_cli_log_scale(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "s.toml"
    spec.write_text(
        'metric = "rms_error_counts"\n[base]\nduration = 0.3\n'
        '[grid]\n"controller.error_pole" = [100.0, 200.0]\n"estimator.max_steps" = [50, 200]\n'
    )
    out = tmp_path / "r.csv"
    code, _, err = run_main(["sweep", str(spec), "--out", str(out), "--no-progress",
                             "--log-scale"], capsys)  # fmt: skip
    assert code == 0, err
    assert (tmp_path / "r.png").stat().st_size > 1000


@pytest.mark.parametrize(("beta", "free"), [(0.5, 120.0), (0.2, 80.0), (0.9, 10.0)])
def test_flexible_free_frequency(beta: float, free: float) -> None:
    f = ec.FlexibleConfig(link_fraction=beta, free_frequency_hz=free)
    # free-free of two inertias (1 - beta) M and beta M on a spring k, with
    # k from the locked-rotor frequency f: sqrt(k / (beta M)) = 2 pi f
    M = 1.0
    k = (2 * math.pi * f.frequency_hz) ** 2 * beta * M
    free_free = math.sqrt(k * (1 / (beta * M) + 1 / ((1 - beta) * M))) / (2 * math.pi)
    assert free_free == pytest.approx(free, rel=1e-12)
    assert f.free_frequency_hz == pytest.approx(free, rel=1e-12)
    assert "free_frequency_hz" in (ec.FlexibleConfig.__doc__ or "")


@pytest.mark.parametrize(
    ("kw", "error", "words"),
    [
        ({"free_frequency_hz": 100.0, "frequency_hz": 80.0}, TypeError, "not both"),
        ({"free_frequency_hz": -1.0}, ValueError, "free_frequency_hz must be a finite number > 0"),
        ({"free_frequency_hz": math.nan}, ValueError, "free_frequency_hz must be a finite"),
        ({"free_frequency_hz": "1"}, TypeError, "free_frequency_hz must be a number"),
        ({"free_frequency_hz": 9.0, "link_fraction": 1.0}, ValueError, r"link_fraction .*\(0, 1\)"),
    ],
)
def test_flexible_free_frequency_bad_input(kw: dict[str, Any], error: Any, words: str) -> None:
    with pytest.raises(error, match=words):
        ec.FlexibleConfig(**kw)


def test_suggest_estimator_documents_the_closed_loop_budget() -> None:
    doc = ec.suggest_estimator.__doc__ or ""
    assert "1 / lambda" in doc and "a d / lambda" in doc and "compare --config" in doc


# ---------------------------------------------------------------- docs

DOCS = Path(__file__).resolve().parent.parent / "docs"


def _python_blocks(page: str) -> list[str]:
    import textwrap

    text = (DOCS / "guide" / page).read_text()
    blocks = []
    for part in text.split(".. code-block:: python\n")[1:]:
        lines = []
        for line in part.splitlines()[1:]:
            if line and not line.startswith("   "):
                break
            lines.append(line)
        blocks.append(textwrap.dedent("\n".join(lines)))
    return blocks


def test_guide_pages_are_in_the_toctree() -> None:
    index = (DOCS / "index.rst").read_text()
    for page in ("guide/comparison", "guide/peer_estimators"):
        assert f"   {page}\n" in index
        assert (DOCS / f"{page}.rst").exists()


def test_peer_estimator_examples_run() -> None:
    namespace: dict[str, Any] = {"counts": np.arange(0, 4000, 3, dtype=np.int64)}
    blocks = _python_blocks("peer_estimators.rst")
    assert len(blocks) == 4
    for block in blocks:
        exec(block, namespace)
    assert np.all(np.isfinite(namespace["est"].velocity[1:]))
    assert isinstance(namespace["loop"], ec.TrackingLoop)


def test_comparison_joint_example_builds_and_tracks(tmp_path: Path) -> None:
    block = next(b for b in _python_blocks("comparison.rst") if "joint = " in b)
    block = block.replace('joint.save_toml("joint.toml")', "").replace(
        'ec.compare("mine", config=joint, max_delay=0.01)', ""
    )
    namespace: dict[str, Any] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no trap warning in the documented joint
        exec(block, namespace)
        result = ec.simulate(namespace["joint"])
    assert result.metrics()["rms_error_counts"] < 5


@pytest.mark.parametrize(
    ("table", "warns"),
    [
        ("viscous = 0.01\ncoulomb = 0.1\nstatic = 0.05\n", "stribeck = 40.0"),
        ("coulomb = 0.1\nstribeck = 9.0\n", "viscous = 3.67, static = 5.27"),
        ("viscous = 0.01\ncoulomb = 0.1\nstatic = 0.05\nstribeck = 9.0\n", None),
        ("coulomb = 0.1\n", None),
    ],
)
def test_partial_friction_in_a_toml_file_warns(
    tmp_path: Path, table: str, warns: str | None
) -> None:
    path = tmp_path / "joint.toml"
    path.write_text("[plant.friction]\n" + table)
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        ec.SimConfig.from_toml(path)
    ours = [w for w in record if issubclass(w.category, PaperDefaultWarning)]
    if warns is None:
        assert not ours
    else:
        assert len(ours) == 1 and warns in str(ours[0].message)
        assert "plant.friction" in str(ours[0].message)
        assert ours[0].filename == __file__


def test_compare_log_takes_encoder_and_period_from_the_config(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    t = np.arange(4000) * T
    log = _log(tmp_path / "l.csv", np.floor(0.8 * (1 - np.cos(3 * t)) / R).astype(np.int64))
    path = tmp_path / "joint.toml"
    joint().save_toml(path)
    out = tmp_path / "o"
    argv = ["compare", "--log", str(log), "--column", "c", "--config", str(path), "--quick",
            "--no-progress", "--estimators", "backward,euler", "--out", str(out)]  # fmt: skip
    code, _, err = run_main(argv, capsys)
    assert code == 0, err
    import json

    run = json.loads((out / "compare.json").read_text())["logs"][0]
    assert run["pulses_per_rev"] == N and run["period"] == T
    code, _, err = run_main([a for a in argv if a not in ("--config", str(path))], capsys)
    assert_refused(code, err, ["--log needs --period, --pulses-per-rev"])


def test_a_joint_stuck_the_whole_run_warns_at_the_callers_line() -> None:
    from encoder_ctrl import JointNeverMovedWarning

    # Table 1's 7.9 N m breakaway on a 0.01 kg m^2 joint with Table 2's gains:
    # the loop's torque peaks at 3.4 N m and the joint never moves (598 counts RMS).
    trap = ec.SimConfig.paper().update({"plant.inertia": 0.01}).replace(duration=2.0)
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        result = ec.simulate(trap)
    ours = [w for w in record if issubclass(w.category, JointNeverMovedWarning)]
    assert len(ours) == 1 and ours[0].filename == __file__
    text = str(ours[0].message)
    assert "stuck in every one of the 2000 steps" in text
    assert f"{result.metrics()['max_error_counts']:.0f} counts" in text
    assert "7.91 N m, Table 1's: plant.friction is not set" in text
    assert result.metrics()["fraction_stuck"] == 1.0
    # a friction of one's own: the hint does not say it is unset
    own = trap.update({"plant.friction": ec.FrictionConfig(0.0, 5.0, 3.0, 40.0)})
    with pytest.warns(JointNeverMovedWarning) as caught:
        ec.Simulation(own).run(seconds=1.0, record="none")  # the summary alone decides
    texts = [str(w.message) for w in caught if issubclass(w.category, JointNeverMovedWarning)]
    assert len(texts) == 1 and "breakaway Fc + Fs = 8 N m)" in texts[0]


def test_the_packages_own_stuck_runs_do_not_warn() -> None:
    from encoder_ctrl import JointNeverMovedWarning
    from encoder_ctrl.comparison.closedloop import _runs

    trap = ec.SimConfig.paper().update({"plant.inertia": 0.01}).replace(duration=1.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error", JointNeverMovedWarning)
        rigid, _ = _runs(trap)  # simulate() called by the package (compare's closed loop)
    assert rigid.metrics()["fraction_stuck"] == 1.0
    with pytest.warns(JointNeverMovedWarning):
        ec.simulate(trap)  # the same run, called by the user


@pytest.mark.parametrize(
    "config",
    [
        ec.SimConfig.paper().replace(duration=1.0),  # moves (stuck a third of the time)
        # stuck throughout, but shorter than NEVER_MOVED_SECONDS (a first chunk)
        ec.SimConfig.paper().update({"plant.inertia": 0.01}).replace(duration=0.9),
        # stuck but held at its target: the reference never leaves it
        ec.SimConfig.paper().replace(
            duration=0.5, reference=ec.ReferenceConfig(kind="cosine", amplitude=0.0)
        ),
    ],
)
def test_a_joint_that_moves_or_is_held_does_not_warn(config: Any) -> None:
    from encoder_ctrl import JointNeverMovedWarning

    with warnings.catch_warnings():
        warnings.simplefilter("error", JointNeverMovedWarning)
        ec.simulate(config)
