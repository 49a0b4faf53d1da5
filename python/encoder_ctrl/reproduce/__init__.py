"""Reproduce section 4 of the paper in simulation: figures, report, verdicts.

``encoder-ctrl reproduce [--out DIR] [--quick]`` runs, on the paper preset
(``docs/method.rst``, *The paper preset*):

* the paper's tracking experiment (decomposition controller + backward
  estimator, 8 s, 1 kHz) and, on its counts, the drive's differentiator and
  Euler (Fig. 3), and the backward estimator at r = 10, 5, 2, 1 % (Fig. 4);
* the reference (Fig. 5), tracking error (Fig. 6), velocity during tracking
  (Fig. 7);
* the vibration experiment: the same Table 2 gains with the backward
  estimator, Euler and the differentiator on the plant with the flexible mode,
  and with the alternatives the paper names, FOAW and the Kalman filter
  (at their defaults; also in Fig. 3);
* the estimator's delay at several constant speeds against ``jT/2``;
* two baselines, PD (the same lambda-law without friction terms) and the
  nominal law alone (tau0), and the paper loop without static friction and
  without any friction (which diverges, and is reported as the failure it is);
* the experiments as batches (:mod:`.experiments`): the integrator study
  (RK4 on 1 to 20 sub-steps against the Taylor series, the spread over
  encoder phase as the yardstick); the vibration sensitivity map over f,
  zeta, beta, m and the differentiator's cut-off, and repeats at the preset
  over encoder and ripple phase; claim 4 under drive models (a sample of
  delay, a 300 Hz torque loop, both; the map again with both; noise on the
  differentiator's output); gains scaled down and up, with an ideal drive and
  under each drive model; high speed, open
  loop and closed loop; plant friction +-30 % with the adaptive, the robust
  and the non-parametric term each off; uneven encoder edges;
* dynamic friction (:mod:`.lugre_study`, claim 13): the paper's loop with
  Euler and the differentiator beside it on the LuGre plant at bristle
  stiffness 1e4, 1e5 and 1e6 N m/rad;
* identification: Table 1 fitted from simulated experiments on the paper's
  plant (constant velocities, ripple scan, breakaway, torque steps), shown
  beside the paper's, and the paper run with the identified parameters.

It writes PNG figures, ``report.md`` and ``metrics.json`` to DIR and returns
the metrics. Every verdict states its criterion and quotes the paper's
sentence (or says it is project-derived), and is computed from the runs; a
run that stopped early is shown as a failure with its steps and error; where
the simulation contradicts the paper the report says so, with the numbers.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any, TextIO

from tqdm import tqdm

from encoder_ctrl.preset import PAPER
from encoder_ctrl.reproduce import experiments as ex
from encoder_ctrl.reproduce.claims import all_claims
from encoder_ctrl.reproduce.experiment_claims import (
    gains_claim,
    high_speed_claim,
    mismatch_claim,
)
from encoder_ctrl.reproduce.figures import FIGURES, write_figures
from encoder_ctrl.reproduce.lugre_study import fig_lugre, lugre_study
from encoder_ctrl.reproduce.measures import (
    peak_noise,
    relative_bound,
    reversal_metrics,
    switching,
)
from encoder_ctrl.reproduce.report import render_report, render_summary
from encoder_ctrl.reproduce.section4_claims import (
    differentiator_low_speed_claim,
    integrator_check,
    peak_noise_claim,
    relative_bound_claim,
    reversal_claim,
)
from encoder_ctrl.reproduce.studies import (
    REL_ACCURACIES,
    RUN_FIELDS,
    SETTLE_S,
    Array,
    bound_check,
    delay_speeds,
    delay_vs_speed,
    est_min_pulses,
    estimation,
    friction_variants,
    identification,
    measure_delay,
    nominal_law_run,
    paper_config,
    paper_run,
    pd_baseline_run,
    relative_accuracy,
    roughness,
    run_duration,
    run_metrics,
    slow_motion,
    vibration_runs,
)

__all__ = [
    "FIGURES",
    "REL_ACCURACIES",
    "RUN_FIELDS",
    "Array",
    "est_min_pulses",
    "measure_delay",
    "reproduce",
    "roughness",
]

_TASKS = 10


def reproduce(
    out_dir: str | Path = "reproduction",
    *,
    quick: bool = False,
    progress: bool = True,
    stream: TextIO | None = None,
) -> dict[str, Any]:
    """Run the reproduction; write figures, ``report.md`` and ``metrics.json``.

    Parameters
    ----------
    out_dir : path
        Output directory (created).
    quick : bool
        Shorter runs through the same code paths (for tests and a first look).
    progress : bool
        Show a progress bar on standard error.
    stream : file, optional
        Where to print the summary table (default standard output; ``None``
        with ``progress=False`` still prints to standard output).
    """
    started = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    duration = run_duration(quick)
    base = paper_config(duration)
    speeds_in_vr, speed_duration = delay_speeds(quick)
    with tqdm(
        total=_TASKS, desc="reproduce", unit="task", file=sys.stderr, disable=not progress
    ) as bar:
        bar.set_postfix_str("paper run")
        paper = paper_run(base)
        bar.update()
        bar.set_postfix_str("vibration runs")
        vib = vibration_runs(base)
        bar.update()
        bar.set_postfix_str("baselines")
        pd_run = pd_baseline_run(base)
        nominal_run = nominal_law_run(base)
        variants = friction_variants(base)
        bar.update()
        motion = slow_motion(duration)
        bar.set_postfix_str("estimators at slow motion")
        est = estimation(motion)
        bar.update()
        bar.set_postfix_str("relative accuracies")
        rel = relative_accuracy(motion)
        bar.update()
        bar.set_postfix_str("delay versus speed")
        speed = delay_vs_speed(speeds_in_vr, speed_duration)
        bar.update()
        bar.set_postfix_str("experiments (batches)")
        extra = {
            "integrator": ex.integrator_study(base),
            "sensitivity": ex.sensitivity(base),
            "vibration_spread": ex.vibration_spread(base),
            "vibration_drives": ex.vibration_drives(base),
            "sensitivity_drive": ex.sensitivity_drive(base),
            "differentiator_noise": ex.differentiator_noise(base),
            "vibration_measures": ex.sliding_and_peak(vib),
            "reduced_gains": ex.reduced_gains(base),
            "high_speed": ex.high_speed(base),
            "mismatch": ex.mismatch(base),
            "uneven_encoder": ex.uneven_encoder(base),
            "lugre": lugre_study(base, SETTLE_S),
        }
        extra["gains_drives"] = ex.gains_drives(base, extra["reduced_gains"]["rows"])
        bar.update()
        bar.set_postfix_str("identification")
        ident = identification(base, paper, quick)
        bar.update()
        runs = {
            "paper_backward": run_metrics(paper, SETTLE_S),
            "pd_baseline": run_metrics(pd_run, SETTLE_S),
            "nominal_law": run_metrics(nominal_run, SETTLE_S),
            **{f"vibration_{k}": run_metrics(r, SETTLE_S) for k, r in vib.items()},
        }
        runs.update({f"uneven_edges_{k}": u["run"] for k, u in extra["uneven_encoder"].items()})
        bound = bound_check((paper, vib["backward"], pd_run))
        uneven = {
            k: {
                "edge_tolerance": u["edge_tolerance"],
                "ideal_bound": u["ideal_bound"],
                "widened_bound": u["widened_bound"],
            }
            for k, u in extra["uneven_encoder"].items()
        }
        m = PAPER["max_steps"]
        statements: dict[str, Any] = {
            "reversals": reversal_metrics(paper, m),
            "peak_noise": peak_noise(paper),
            "relative_bound": relative_bound(paper, PAPER["min_pulses"], m),
            "switching": {k: switching(vib[k]) for k in ("backward", "euler", "differentiator")},
        }
        hs_series = extra["high_speed"].pop("series")
        lugre_series = extra["lugre"].pop("series")
        extra["integrator"]["check"] = integrator_check(extra["integrator"]["rows"])
        metrics: dict[str, Any] = {
            "quick": quick,
            "duration_s": duration,
            "preset": dict(PAPER),
            "runs": runs,
            "estimation": est["summary"],
            "relative_accuracy": rel["summary"],
            "delay_vs_speed": speed["summary"],
            "bound_check": bound,
            "friction_variants": variants,
            "statements": statements,
            "identification": ident["summary"],
            **extra,
            "claims": [
                *all_claims(
                    runs,
                    rel["summary"],
                    speed["summary"],
                    bound,
                    uneven,
                    extra["vibration_measures"],
                    extra["sensitivity"]["points"],
                    statements["switching"],
                    extra["vibration_spread"]["spread"],
                    extra["vibration_drives"]["rows"],
                    extra["sensitivity_drive"],
                    extra["differentiator_noise"]["drives"],
                ),
                gains_claim(
                    extra["reduced_gains"]["rows"],
                    extra["reduced_gains"]["steps_total"],
                    extra["gains_drives"]["drives"],
                ),
                high_speed_claim(
                    extra["high_speed"]["rows"],
                    extra["high_speed"]["amplitude"],
                    extra["high_speed"]["open_loop"],
                    extra["high_speed"]["steps_total"],
                ),
                mismatch_claim(extra["mismatch"]["rows"], extra["mismatch"]["steps_total"]),
                differentiator_low_speed_claim(est["summary"]),
                reversal_claim(statements["reversals"], m),
                peak_noise_claim(statements["peak_noise"]),
                relative_bound_claim(statements["relative_bound"], PAPER["min_pulses"], m),
                extra["lugre"]["claim"],
            ],
        }
        bar.set_postfix_str("figures")
        write_figures(out, paper, est, rel, vib, speed, ident["ident"], metrics, hs_series)
        fig_lugre(out, {**extra["lugre"], "series": lugre_series})
        bar.update()
    metrics["elapsed_s"] = time.perf_counter() - started
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=float) + "\n")
    (out / "report.md").write_text(render_report(metrics))
    print(render_summary(metrics, out), file=stream or sys.stdout)
    return metrics
