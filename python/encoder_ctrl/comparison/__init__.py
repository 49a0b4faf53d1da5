"""The estimators practitioners use, side by side on the same counts, tuned fairly.

``encoder-ctrl compare`` and :func:`compare` run, on the known motions
(the paper's Fig. 5 motion, constant-speed ramps of 0.1 to 30 counts per
sample, a sine sweep; the paper's encoder at 1 kHz):

* **fair tuning**: each estimator's knob swept on the paper motion and its
  noise drawn against its delay (a Pareto plot); the comparison at equal
  delay (20 ms and 100 ms) names the least noisy;
* **open loop**: each estimator at its stated tuning (its least noisy with
  at most 20 ms of delay) on every motion, with the measures of
  ``docs/method.rst`` (*Comparison measures*) and the bound check where the
  estimator certifies one;
* **closed loop**: each at that tuning in the paper's loop, rigid and with
  the flexible mode;
* **frequency response** of each at that tuning, analytic and measured;

or, with ``logs``, the same sweeps on real logs against a zero-phase
smoothed reference (no truth there; see :mod:`encoder_ctrl.comparison.logs`).
It writes ``compare.md``, ``compare.json`` and the figures into the output
directory and returns the results.
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Sequence
from os import PathLike
from pathlib import Path
from typing import Any, TextIO

import numpy as np
from tqdm import tqdm

from encoder_ctrl.comparison.catalog import NAMES, parse_estimators
from encoder_ctrl.comparison.closedloop import closed_loop
from encoder_ctrl.comparison.figures import (
    FIGURES,
    LOG_FIGURES,
    fig_frequency_response,
    fig_log,
    fig_pareto,
    fig_time,
)
from encoder_ctrl.comparison.frequency import (
    FINE_PULSES_PER_REV,
    analytic_response,
    frequencies,
    measured_response,
)
from encoder_ctrl.comparison.logs import (
    LOG_LAG_MIN_S,
    LOG_LAG_SAMPLES,
    SMOOTH_S,
    compare_log,
    log_budget,
    smoothed_reference,
)
from encoder_ctrl.comparison.motions import (
    MOTIONS,
    PAPER_JOINT,
    Joint,
    known_motions,
    paper_motion,
    ramp_speeds,
)
from encoder_ctrl.comparison.openloop import (
    DELAY_TARGETS_S,
    TUNING_DELAY_S,
    best_at,
    open_loop,
    run_estimator,
    stated_tunings,
    sweep,
)
from encoder_ctrl.comparison.report import pareto_sentences, render_markdown
from encoder_ctrl.encoder import Encoder, unwrap_counts
from encoder_ctrl.logs import read_counts, wrap_message
from encoder_ctrl.simulation import SimConfig

__all__ = ["FIGURES", "LOG_FIGURES", "MOTIONS", "NAMES", "compare"]

#: Amplitude of the measured responses of the adaptive windows [counts of
#: the paper encoder]; the linear estimators are measured on a fine encoder.
_FR_AMPLITUDE_COUNTS = 100


def _frequency_response(
    names: Sequence[str], tunings: dict[str, Any], quick: bool, tick: Any, joint: Joint
) -> dict[str, Any]:
    motion_R = joint.resolution
    T = joint.period
    fine_R = 2 * np.pi / FINE_PULSES_PER_REV
    f = frequencies(T, 6 if quick else 14)
    dense = frequencies(T, 200)
    out: dict[str, Any] = {}
    for name in names:
        tuning = dict(tunings[name]["tuning"])
        if name == "kalman":  # the stated r, not the fine encoder's R^2/12
            tuning["meas_var"] = motion_R**2 / 12
        analytic = analytic_response(name, tuning, fine_R, T, f)
        if analytic is None:  # adaptive: its response depends on the amplitude
            R, amplitude = motion_R, _FR_AMPLITUDE_COUNTS * motion_R
        else:
            R, amplitude = fine_R, 1e-2
        measured = np.array([measured_response(name, tuning, R, T, x, amplitude) for x in f])
        entry: dict[str, Any] = {"measured": [measured.real.tolist(), measured.imag.tolist()]}
        if analytic is not None:
            curve = analytic_response(name, tuning, fine_R, T, dense)
            assert curve is not None
            entry["analytic"] = [curve.real.tolist(), curve.imag.tolist()]
            # Relative to |H| where |H| is above 1e-3 of the derivative's (not in a notch).
            keep = np.abs(analytic) > 1e-3 * 2 * np.pi * f
            rel = np.abs(measured / analytic - 1)[keep]
            entry["max_error_vs_analytic"] = float(np.max(rel))
        out[name] = entry
        tick(f"frequency response {name}")
    note = (
        f"{1 / T:g} Hz; the linear estimators measured on a fine encoder (R = 2 pi / 2^40) against "
        "their analytic discrete transfer functions (lines), the adaptive windows, which have "
        f"none, measured on {joint.label.removesuffix(f' at {1 / T:g} Hz')} at "
        f"{_FR_AMPLITUDE_COUNTS} counts of amplitude"
    )
    return {
        "frequencies_hz": f.tolist(),
        "analytic_frequencies_hz": dense.tolist(),
        "estimators": out,
        "note": note,
    }


def _known(
    out: Path,
    names: list[str],
    motions: tuple[str, ...],
    quick: bool,
    tick: Any,
    config: SimConfig | None = None,
    max_delay: float | None = None,
) -> dict[str, Any]:
    joint = PAPER_JOINT if config is None else Joint.from_config(config)
    budget = TUNING_DELAY_S if max_delay is None else max_delay
    targets = DELAY_TARGETS_S if max_delay is None else (max_delay, 5 * max_delay)
    paper = paper_motion(quick, joint, max(targets))
    sweeps = sweep(paper, names, quick, tick)
    tunings = stated_tunings(sweeps, budget)
    bests = [best_at(sweeps, d) for d in targets]
    if config is None:
        duration = 2.5 if quick else 8.0
    else:
        duration = min(float(config.duration), 2.5) if quick else float(config.duration)
    loop = (
        "SimConfig.paper()"
        if config is None
        else f"the configuration's closed loop ({joint.label}, its plant, controller and reference)"
    )
    results: dict[str, Any] = {
        "mode": "known",
        "joint": {
            "label": joint.label,
            "pulses_per_rev": joint.pulses_per_rev,
            "period": joint.period,
            "top_speed": joint.top_speed,
            "max_accel": joint.max_accel,
            "count_speed": joint.count_speed,
            "ramp_speeds": list(ramp_speeds(joint)),
        },
        "closed_loop_label": loop,
        "closed_loop_flexible": (
            "the configuration's plant.flexible"
            if config is not None and config.plant.flexible is not None
            else "the default FlexibleConfig()"
        ),
        "max_delay_s": budget,
        "tuning_rule": f"Each estimator at its least noisy swept tuning with a delay of at most "
        f"{budget * 1e3:.3g} ms on the paper motion.",
        "tunings": tunings,
        "pareto": {
            "motion": paper.name,
            "max_lag_s": paper.max_lag * paper.period,
            "sweeps": sweeps,
            "best_at": bests,
            "verdict": pareto_sentences(bests),
        },
        "open_loop": open_loop(known_motions(motions, quick, joint, max(targets)), tunings, tick),
        "closed_loop": closed_loop(tunings, duration, tick, config),
        "closed_loop_duration_s": duration,
        "frequency_response": _frequency_response(names, tunings, quick, tick, joint),
    }
    floor = float(np.sqrt(np.mean(np.diff(paper.vbar[paper.skip :]) ** 2)))
    results["pareto"]["truth_noise"] = floor
    fig_pareto(out, sweeps, tunings, list(targets), floor=floor)
    fig_frequency_response(out, results["frequency_response"])
    estimates = {
        n: run_estimator(
            n, tunings[n]["tuning"], paper.counts, paper.resolution, paper.period
        ).velocity
        for n in names
    }
    fig_time(out, paper.t, paper.vbar, estimates, 4.0)
    tick("figures")
    return results


def _logs(
    out: Path,
    names: list[str],
    logs: Sequence[str | Path],
    column: str,
    period: float,
    pulses_per_rev: int,
    quick: bool,
    tick: Any,
    max_delay: float | None = None,
    wrap_bits: int | None = None,
) -> dict[str, Any]:
    runs = []
    first_counts = None
    for path in logs:
        counts = read_counts(path, column)
        if wrap_bits is not None:
            try:
                counts = unwrap_counts(counts, wrap_bits)
            except ValueError as e:
                raise ValueError(f"compare: wrap_bits: {path}: {e}") from None
        _refuse_wrapped(path, counts, pulses_per_rev)
        runs.append(
            compare_log(path, counts, period, pulses_per_rev, names, quick, tick, max_delay)
        )
        first_counts = counts if first_counts is None else first_counts
    first = runs[0]
    assert first_counts is not None  # logs is not empty
    counts = first_counts
    R = first["resolution"]
    fig_pareto(
        out,
        first["sweeps"],
        first["chosen"],
        [first["max_delay_s"]],
        name=LOG_FIGURES[0],
        xlabel="lag behind the smoothed reference [ms]",
        title=f"{Path(logs[0]).name}: noise against lag behind the smoothed reference",
    )
    estimates = {
        n: run_estimator(n, first["chosen"][n]["tuning"], counts, R, period).velocity for n in names
    }
    t = np.arange(len(counts)) * period
    fig_log(
        out,
        t,
        smoothed_reference(counts, R, period),
        estimates,
        f"{Path(logs[0]).name}: each estimator at its chosen tuning (no truth)",
    )
    tick("figures")
    note = (
        "These logs have no truth. Each estimator's knob is swept on the log and measured "
        "against a zero-phase smoothed reference, the first derivative of a cubic "
        f"Savitzky-Golay fit of the counts over {SMOOTH_S * 1e3:.0f} ms "
        "(scipy.signal.savgol_filter): the lag behind it, the RMS difference from it and the "
        "noise. The reference is itself an estimate that looks ahead, so agreement with it "
        "is agreement, not accuracy. " + _log_rule(runs, period, max_delay)
    )
    return {"mode": "logs", "logs": runs, "reference_note": note}


def _log_rule(runs: list[dict[str, Any]], period: float, max_delay: float | None) -> str:
    """How each log's tunings were chosen, in words that match its table:
    the budget, and which estimators no swept tuning brings within it."""
    given = log_budget(period) if max_delay is None else max_delay
    default = (
        f"; the default, {LOG_LAG_SAMPLES} samples or {LOG_LAG_MIN_S * 1e3:g} ms, whichever "
        "is longer"
        if max_delay is None
        else ""
    )
    budget = f"{given * 1e3:.3g} ms ({given / period:.3g} samples{default})"
    text = (
        f"Each row is the estimator's least noisy tuning with at most {budget} of lag behind "
        "the reference (--max-delay sets the budget)"
    )
    outside = sorted({n for r in runs for n, c in r["chosen"].items() if not c["within"]})
    if outside:
        text += (
            f"; no swept tuning of {', '.join(outside)} lags that little (marked 'no' under "
            "'within'), so each of those rows is its tuning with the shortest lag, and its "
            "lag is beyond the budget"
        )
    return text + "."


def _check_period(period: Any) -> None:
    if isinstance(period, (bool, np.bool_)) or not isinstance(
        period, (int, float, np.integer, np.floating)
    ):
        raise TypeError(f"compare: period must be a number of seconds, got {period!r}")
    if not (math.isfinite(float(period)) and 0 < float(period) <= 1e4):
        raise ValueError(f"compare: period must be a finite number in (0, 1e4] s, got {period!r}")


def _check_max_delay(max_delay: Any, period: float | None) -> None:
    if isinstance(max_delay, (bool, np.bool_)) or not isinstance(
        max_delay, (int, float, np.integer, np.floating)
    ):
        raise TypeError(f"compare: max_delay must be a number of seconds, got {max_delay!r}")
    low = 0.0 if period is None else float(period)
    if not (math.isfinite(float(max_delay)) and low <= float(max_delay) <= 10.0):
        raise ValueError(
            f"compare: max_delay must be a finite number in [{low:g}, 10] s (at least one "
            f"period), got {max_delay!r}"
        )


def _refuse_wrapped(path: str | Path, counts: Any, pulses_per_rev: int) -> None:
    """Refuse counts that look like a wrapping 8/16/32-bit counter
    (:func:`~encoder_ctrl.logs.wrap_message`) or that jump by
    more than a quarter turn between samples, which the estimators would
    read as a huge speed (unwrap first: ``encoder_ctrl.unwrap_counts``)."""
    if len(counts) < 2:
        return
    message = wrap_message(f"compare: {path}", counts)
    if message is not None:
        raise ValueError(message)
    step = np.abs(np.diff(counts))
    k = int(np.argmax(step))
    jump = int(step[k])
    if jump > pulses_per_rev / 4:
        raise ValueError(
            f"compare: {path}: the counts jump by {jump} between lines {k + 2} and {k + 3}, "
            f"more than a quarter turn ({pulses_per_rev / 4:g} counts) in one sample: a "
            "wrapping counter, or a wrong --pulses-per-rev?"
        )


def compare(
    out_dir: str | Path = "comparison",
    *,
    motion: str | None = None,
    logs: Sequence[str | Path] = (),
    column: str | None = None,
    period: float | None = None,
    pulses_per_rev: int | None = None,
    estimators: str | Sequence[str] | None = None,
    quick: bool = False,
    progress: bool = True,
    stream: TextIO | None = None,
    config: SimConfig | None = None,
    max_delay: float | None = None,
    wrap_bits: int | None = None,
) -> dict[str, Any]:
    """Compare the velocity estimators; write ``compare.md``, ``compare.json``
    and the figures into ``out_dir``; return the results.

    Parameters
    ----------
    out_dir : path
        Output directory (created).
    motion : {"paper", "ramps", "sine"}, optional
        Only this known motion in the open-loop table (default: all three).
        The sweeps, the closed loop and the frequency response always run.
    logs : sequence of paths, optional
        CSV logs of counts to compare on instead of the known motions
        (needs ``column``, ``period`` and ``pulses_per_rev``); no truth.
    column, period, pulses_per_rev
        The logs' count column, sampling period ``T`` [s] and counts per
        revolution ``N``.
    estimators : str or sequence of str, optional
        Names from ``NAMES`` (comma-separated in a string); default all.
    quick : bool
        Shorter motions and thinner sweeps (tests, a first look).
    progress : bool
        Show a progress bar on standard error.
    stream : file, optional
        Where to print the summary (default standard output).
    config : SimConfig, optional
        Compare on this joint instead of the paper's: the known motions
        scaled to its encoder, period and torque limit (the same counts per
        sample, see ``Joint``), its
        closed loop (plant, controller, reference, period; ``duration``),
        the frequency responses at its period. With ``logs``, its encoder
        and period stand for ``pulses_per_rev`` and ``period`` unless given.
    max_delay : float, optional
        The delay budget [s]: each estimator's stated tuning is its least
        noisy with at most this delay (default 20 ms; on logs 2 samples or
        2 ms of lag behind the reference, whichever is longer), and the Pareto comparison is at this
        delay and five times it (default 20 and 100 ms).
    wrap_bits : {8, 16, 32}, optional
        The logs come from a wrapping hardware counter of this width:
        unwrapped first (:func:`~encoder_ctrl.unwrap_counts`). A log that
        looks wrapped without it is refused, naming it.
    """
    started = time.perf_counter()
    names = parse_estimators(estimators)
    if config is not None:
        if not isinstance(config, SimConfig):
            raise TypeError(f"compare: config must be a SimConfig, got {type(config).__name__}")
        config.validate()
        if logs:
            period = float(config.period) if period is None else period
            if pulses_per_rev is None:
                pulses_per_rev = int(config.encoder.pulses_per_rev)
    if max_delay is not None:
        _check_max_delay(max_delay, float(config.period) if config is not None else period)
    if isinstance(logs, (str, bytes, PathLike)):
        raise TypeError(
            f"compare: logs must be a list of paths (for one log: logs=[{str(logs)!r}]), "
            f"got {type(logs).__name__}"
        )
    if not isinstance(logs, Sequence):
        raise TypeError(f"compare: logs must be a list of paths, got {type(logs).__name__}")
    logs = list(logs)
    for log in logs:
        if not isinstance(log, (str, PathLike)):
            raise TypeError(f"compare: each log must be a path, got {log!r}")
    if motion is not None and logs:
        raise ValueError("compare: give motion or logs, not both")
    if logs and (column is None or period is None or pulses_per_rev is None):
        raise ValueError("compare: logs need column, period and pulses_per_rev")
    if period is not None:
        _check_period(period)
    if pulses_per_rev is not None:
        if isinstance(pulses_per_rev, bool) or not isinstance(pulses_per_rev, (int, np.integer)):
            raise TypeError(f"compare: pulses_per_rev must be an integer, got {pulses_per_rev!r}")
        Encoder(int(pulses_per_rev))  # the core checks N, naming it
    if column is not None and not isinstance(column, str):
        raise TypeError(f"compare: column must be a column name, got {column!r}")
    if wrap_bits is not None:
        if isinstance(wrap_bits, bool) or not isinstance(wrap_bits, (int, np.integer)):
            raise TypeError(f"compare: wrap_bits must be 8, 16 or 32, got {wrap_bits!r}")
        if int(wrap_bits) not in (8, 16, 32):
            raise ValueError(f"compare: wrap_bits must be 8, 16 or 32, got {wrap_bits!r}")
        if not logs:
            raise ValueError("compare: wrap_bits goes with logs")
    motions = MOTIONS if motion is None else (motion,)
    if motion is not None and motion not in MOTIONS:
        raise ValueError(f"compare: motion must be one of {', '.join(MOTIONS)}, got {motion!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if logs:
        total = len(logs) * len(names) + 1
    else:
        total = 3 * len(names) + 1 + len(motions) + (5 if "ramps" in motions else 0) + 1
    with tqdm(
        total=total, desc="compare", unit="step", file=sys.stderr, disable=not progress
    ) as bar:

        def tick(label: str) -> None:
            bar.set_postfix_str(label)
            bar.update()

        if logs:
            assert column is not None and period is not None and pulses_per_rev is not None
            results = _logs(
                out,
                names,
                logs,
                column,
                period,
                pulses_per_rev,
                quick,
                tick,
                max_delay,
                None if wrap_bits is None else int(wrap_bits),
            )
        else:
            results = _known(out, names, motions, quick, tick, config, max_delay)
    results = {"estimators": names, "quick": quick, **results}
    results["elapsed_s"] = time.perf_counter() - started
    (out / "compare.json").write_text(json.dumps(results, indent=1, default=float) + "\n")
    (out / "compare.md").write_text(render_markdown(results))
    summary = (
        results["pareto"]["verdict"]
        if results["mode"] == "known"
        else f"compared {len(names)} estimators on {len(logs)} log(s) against a smoothed reference"
    )
    files = FIGURES if results["mode"] == "known" else LOG_FIGURES
    print(
        f"{summary}\nwrote {out}/compare.md, compare.json and {len(files)} figures "
        f"in {results['elapsed_s']:.1f} s",
        file=stream or sys.stdout,
    )
    return results
