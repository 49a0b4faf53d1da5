"""Defects the new user's walk-through (a 16384-count joint at 4 kHz) found
in the command line: measured breakaway torques for a log
(``identify --breakaway``), and a sweep file's ``base_file`` written inside
``[base]``."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from encoder_ctrl import FrictionParams, friction_torque
from encoder_ctrl.cli import main

TRUE = FrictionParams(0.01, 0.08, 0.04, 50.0)  # B, Fc, Fs, Ft of the user's joint


def _run(argv: list[str], capsys: Any) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as e:
        code = int(e.code or 0)
    out = capsys.readouterr()
    return code, out.out, out.err


def _sliding_log(path: Path) -> Path:
    """A log of steady sliding at 0.5-60 rad/s each way with torque noise:
    the sliding alone does not reach the Stribeck region (``1/sqrt(Ft)`` =
    0.14 rad/s), which only breakaway torques pin down."""
    rng = np.random.default_rng(2)
    v = np.repeat(np.concatenate([np.geomspace(0.5, 60, 8), -np.geomspace(0.5, 60, 8)]), 400)
    tau = np.array([friction_torque(x, TRUE) for x in v]) + 0.002 * rng.standard_normal(v.size)
    rows = "\n".join(f"{a!r},{b!r}" for a, b in zip(v.tolist(), tau.tolist()))
    path.write_text("v,tau\n" + rows + "\n", encoding="utf-8")
    return path


def _fitted(report: str) -> dict[str, float]:
    names = {"B": "viscous", "Fc": "coulomb", "Fs": "static", "Ft": "stribeck"}
    out = {}
    for line in report.splitlines():
        key = line.strip().split(" ")[0]
        if key in names and "=" in line:
            out[names[key]] = float(line.split("=")[1].split("+-")[0])
    return out


@pytest.mark.filterwarnings("ignore")
def test_identify_log_takes_measured_breakaway_torques(tmp_path: Path, capsys: Any) -> None:
    pytest.importorskip("scipy")
    log = _sliding_log(tmp_path / "log.csv")
    base = ["identify", str(log), "--velocity", "v", "--torque", "tau"]
    code, without, _ = _run([*base, "--out", str(tmp_path / "a")], capsys)
    assert code == 0 and "0 breakaway torques fitted" in without
    brk = TRUE.coulomb + TRUE.static
    code, out, err = _run(
        [*base, "--breakaway", f"{brk},{-brk},{brk * 1.01}", "--out", str(tmp_path / "b")], capsys
    )
    assert code == 0, err
    assert "3 breakaway torques fitted" in out
    fit = _fitted(out)
    assert fit["static"] == pytest.approx(TRUE.static, rel=0.03)
    assert fit["coulomb"] == pytest.approx(TRUE.coulomb, rel=0.01)
    assert abs(_fitted(without)["static"] / TRUE.static - 1) > 0.03  # what the torques add


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--breakaway", "0.1,x"], "--breakaway: expected comma-separated torques in N m"),
        (["--breakaway", ","], "--breakaway: expected at least one torque in N m, got none"),
        (["--breakaway", "0.1,0"], "--breakaway: each torque must be a finite nonzero number"),
        (["--breakaway", "nan"], "--breakaway: each torque must be a finite nonzero number"),
        (["--breakaway", "1e300"], "--breakaway: fit_friction: breakaway[0] is 1e+300"),
    ],
)
def test_identify_breakaway_errors_name_the_option(
    tmp_path: Path, capsys: Any, argv: list[str], message: str
) -> None:
    pytest.importorskip("scipy")
    log = _sliding_log(tmp_path / "log.csv")
    code, _, err = _run(
        ["identify", str(log), "--velocity", "v", "--torque", "tau", *argv,
         "--out", str(tmp_path / "o")],
        capsys,
    )  # fmt: skip
    assert code == 2 and message in err, err


def test_identify_breakaway_goes_with_a_log(capsys: Any) -> None:
    code, _, err = _run(["identify", "--simulate", "--breakaway", "0.1"], capsys)
    assert code == 2
    assert "--wrap-bits, --standstill and --breakaway go with a LOG.csv" in err


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[base]\nbase_file = "joint.toml"\n[grid]\nseed = [1, 2]\n',
            "base.base_file: base_file is a key of the sweep file itself"),
        ('base_file = "joint.toml"\n[base]\nduration = 1.0\n[grid]\nseed = [1, 2]\n',
            "give base or base_file, not both (to change a setting of the base file's "
            "configuration, give it one value in [grid])"),
    ],
)  # fmt: skip
def test_sweep_base_file_placement_is_explained(
    tmp_path: Path, capsys: Any, text: str, message: str
) -> None:
    (tmp_path / "joint.toml").write_text("duration = 0.01\n", encoding="utf-8")
    spec = tmp_path / "sweep.toml"
    spec.write_text(text, encoding="utf-8")
    code, _, err = _run(
        ["sweep", str(spec), "--no-progress", "--no-plot", "--out", str(tmp_path / "r.csv")],
        capsys,
    )
    assert code == 2 and message in err, err


def test_sweep_base_file_with_a_one_value_grid(tmp_path: Path, capsys: Any) -> None:
    """What the message advises: the base file's duration changed in [grid]."""
    (tmp_path / "joint.toml").write_text("period = 0.00025\n", encoding="utf-8")
    spec = tmp_path / "sweep.toml"
    spec.write_text('base_file = "joint.toml"\n[grid]\nduration = [0.01]\nseed = [1, 2]\n')
    out = tmp_path / "r.csv"
    code, _, err = _run(
        ["sweep", str(spec), "--no-progress", "--no-plot", "--out", str(out)], capsys
    )
    assert code == 0, err
    import pandas as pd

    frame = pd.read_csv(out)
    assert (frame["steps"] == 40).all() and (frame["duration"] == 0.01).all()


def _python_blocks(page: str) -> list[str]:
    import textwrap

    text = (Path(__file__).resolve().parents[1] / "docs" / "guide" / page).read_text()
    blocks = []
    for part in text.split(".. code-block:: python\n")[1:]:
        lines = []
        for line in part.splitlines()[1:]:
            if line and not line.startswith("   "):
                break
            lines.append(line)
        blocks.append(textwrap.dedent("\n".join(lines)))
    return blocks


def test_joint_guide_examples_run_without_a_trap_warning() -> None:
    """The first page a new user reads: its examples, sized for their joint,
    raise no warning (no window at its cap, no paper default, no torque
    limit below breakaway) and track within a count."""
    import warnings

    import encoder_ctrl as ec

    namespace: dict[str, Any] = {}
    blocks = _python_blocks("joint.rst")
    assert len(blocks) == 4
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for block in blocks:
            exec(block, namespace)
    assert namespace["result"].metrics()["rms_error_counts"] < 1.0
    flexible = namespace["plant"].flexible
    assert flexible.frequency_hz == pytest.approx(120.0 * np.sqrt(1 - 0.3))
    assert flexible.free_frequency_hz == pytest.approx(120.0)
    assert isinstance(namespace["plant"], ec.PlantConfig)


def test_compare_unwraps_a_wrapped_log_or_refuses_it_naming_wrap_bits(
    tmp_path: Path, capsys: Any
) -> None:
    """``compare --log`` of a wrapping 16-bit counter is refused naming
    ``--wrap-bits 16``; with it, the comparison is the one on the unwrapped
    counts (which ``estimate --wrap-bits -o`` also writes)."""
    pytest.importorskip("scipy")
    t = np.arange(6000) * 2.5e-4
    true = np.floor(40000 * (1 - np.cos(2 * np.pi * t / 1.5))).astype(np.int64)
    log = tmp_path / "raw.csv"
    log.write_text("count\n" + "\n".join(str(c) for c in np.mod(true, 1 << 16)) + "\n")
    joint = ["--period", "2.5e-4", "--pulses-per-rev", "16384"]
    compare = ["compare", "--column", "count", *joint, "--estimators", "backward,kalman",
               "--quick", "--no-progress"]  # fmt: skip
    code, _, err = _run([*compare, "--out", str(tmp_path / "a"), "--log", str(log)], capsys)
    assert code == 2
    assert "16-bit counter: a wrapping counter? Give --wrap-bits 16" in err
    code, out, err = _run(
        [*compare, "--out", str(tmp_path / "b"), "--log", str(log), "--wrap-bits", "16"], capsys
    )
    assert code == 0, err
    assert "compared 2 estimators on 1 log(s)" in out + err
    unwrapped = tmp_path / "unwrapped.csv"
    code, _, err = _run(
        ["estimate", str(log), "--column", "count", *joint, "--min-pulses", "5",
         "--max-steps", "80", "--wrap-bits", "16", "-o", str(unwrapped)],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    import pandas as pd

    assert (pd.read_csv(unwrapped)["count"].to_numpy() == true).all()
    code, out, err = _run([*compare, "--out", str(tmp_path / "c"), "--log", str(unwrapped)], capsys)
    assert code == 0, err
    with_bits = json.loads((tmp_path / "b" / "compare.json").read_text())
    from_unwrapped = json.loads((tmp_path / "c" / "compare.json").read_text())
    # The same comparison, the log's path aside.
    for log_entry in (*with_bits["logs"], *from_unwrapped["logs"]):
        log_entry.pop("path")
    assert with_bits["logs"] == from_unwrapped["logs"]
    code, _, err = _run([*compare, "--out", str(tmp_path / "d"), "--wrap-bits", "16"], capsys)
    assert code == 2 and "--wrap-bits goes with --log" in err


@pytest.mark.parametrize(
    ("amplitude", "stderr", "p_value", "reason"),
    [
        (7.7e-4, 1.4e-4, 8.9e-4, "significant overall, p = 0.00089, but not at every scan speed"),
        (7.7e-4, 1.4e-4, 0.02, "not significant against noise and a trend, p = 0.02, need < 0.001"),
        (1e-4, 1e-4, 1e-6, "the amplitude is within three standard errors of zero"),
    ],
)
def test_ripple_report_gives_the_reason_it_was_not_detected(
    amplitude: float, stderr: float, p_value: float, reason: str
) -> None:
    """The walk-through's report said "not significant, p = 0.00089" for a
    line that was significant (p below 1e-3) but absent at some speeds."""
    from encoder_ctrl.identify.dynamics import RippleFit

    fit = RippleFit(amplitude, 2.3e-3, 0.74, stderr, 0.027, False, np.ones(1), np.ones(1), p_value)
    assert f"(not detected: {reason}" in fit.report()
    assert "not detected" not in dataclasses.replace(fit, detected=True).report()


@pytest.mark.parametrize(
    ("grid", "samples", "plotted", "words"),
    [
        # a one-value field (a base_file override) is no axis of the plot
        ('duration = [0.01]\n"controller.error_pole" = [100.0, 200.0]\n', "", True, "plotted in"),
        (
            'duration = [0.01]\n"controller.error_pole" = [100.0, 200.0]\n'
            '"estimator.min_pulses" = [50, 100]\n',
            "",
            True,
            "plotted in",
        ),
        ("duration = [0.01]\n", "", False, "no plot: no grid field takes more than one value"),
        (
            'duration = [0.01]\n"controller.error_pole" = [100.0, 200.0]\n',
            '[[samples]]\n"estimator.min_pulses" = 50\n',
            False,
            "no plot: the runs are given as samples, not a grid",
        ),
        (
            '"controller.error_pole" = [100.0, 200.0]\n"estimator.min_pulses" = [50, 100]\n'
            '"estimator.max_steps" = [100, 200]\n',
            "",
            False,
            "no plot: 3 grid fields take more than one value",
        ),
    ],
)
def test_sweep_cli_plots_the_fields_that_vary_or_says_why_not(
    tmp_path: Path, capsys: Any, grid: str, samples: str, plotted: bool, words: str
) -> None:
    """The walk-through's sweep (a one-value field beside the swept ones, or
    samples) wrote no plot and said nothing."""
    spec = tmp_path / "sweep.toml"
    spec.write_text("[base]\nduration = 0.01\n[grid]\n" + grid + samples, encoding="utf-8")
    out = tmp_path / "r.csv"
    code, _, err = _run(["sweep", str(spec), "--no-progress", "--out", str(out)], capsys)
    assert code == 0, err
    assert words in err, err
    assert (tmp_path / "r.png").exists() is plotted


def test_estimate_usage_shows_the_estimator_settings_as_required(capsys: Any) -> None:
    # argparse's own usage showed every setting in brackets, as if optional;
    # a log without them is refused, so the usage says one of the two ways is needed.
    with pytest.raises(SystemExit) as info:
        main(["estimate", "--help"])
    assert info.value.code == 0
    usage = capsys.readouterr().out.split("\n\n")[0]
    assert "LOG.csv --column NAME --period T --pulses-per-rev N" in usage
    assert "((--rel-accuracy r | --min-pulses s) --max-steps m |" in usage
    assert "--min-speed V --max-delay S)" in usage
    assert "[--column" not in usage and "[--period" not in usage


def test_quick_identification_speeds_are_as_the_help_says(capsys: Any) -> None:
    # --quick: 8 speeds, the same fastest, the slowest 25 counts over 0.3 s
    # (1 / 0.3 = 3.3 times the full run's 25 counts over 1 s)
    import encoder_ctrl as ec
    from encoder_ctrl.identify import experiments as ex

    config = ec.SimConfig.paper().update({"controller.torque_limit": 20.0})
    scale = ex.friction_scale(config)
    full = ex.default_speeds(config, 12, 1.0, scale=scale)
    quick = ex.default_speeds(config, ex.QUICK_SPEEDS, ex.QUICK_MEASURE_S, scale=scale)
    assert (len(full), len(quick)) == (12, 8)
    assert quick[-1] == full[-1]
    assert quick[0] / full[0] == pytest.approx(1 / 0.3, rel=1e-12)
    assert (ex.QUICK_SPEEDS, ex.QUICK_MEASURE_S, ex.QUICK_SCAN_S) == (8, 0.3, 1.0)
    with pytest.raises(SystemExit):
        main(["identify", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "shorter experiments: 8 speeds (not --n-speeds), 0.3 s averages" in text
    assert "is 3.3 times the full run's) and 1 s ripple scans" in text
