"""Python-side cost of the plant, in ns per 1 ms step, and the sub-step study.

Usage::

    python benches/bench_plant.py            # timings
    python benches/bench_plant.py --study    # + sub-steps vs the scipy reference

Timings: ``Plant.simulate`` of 10^6 steps (GIL released, all in Rust) and one
``Plant.step`` call from a Python loop, each for a sliding joint, a stuck joint
and a 10 N m, 1 Hz sinusoid (stick, slip and reversals), with the paper's
friction and ripple. Best of ``--repeat`` runs.

Study: for each integrator setting (RK4 sub-step counts, Taylor tolerances),
the largest position difference (in encoder counts of the paper's
1,024,000-pulse encoder) against the DOP853 references of
``tests/test_plant_reference.py`` (four rigid cases and the paper run's torques)
and ``tests/test_plant_flexible_reference.py`` (the flexible joint), and whether
the stuck flags agree at every control step (``*`` and ``inf`` if not).
Requirement: below 1e-3 count.
"""

from __future__ import annotations

import argparse
import importlib.util
import pathlib
import time

import numpy as np

import encoder_ctrl as ec
from encoder_ctrl.preset import PAPER

DT = PAPER["period"]
ROOT = pathlib.Path(__file__).resolve().parent.parent


def paper_plant(**kwargs):
    return ec.Plant(
        PAPER["inertia"],
        ec.FrictionParams.paper(),
        ripple_amplitude=PAPER["ripple_amplitude"],
        ripple_period=PAPER["ripple_period"],
        ripple_phase=PAPER["ripple_phase"],
        **kwargs,
    )


def steady_torque(v):
    return float(ec.friction_torque(v, ec.FrictionParams.paper()))


def cases(n):
    t = np.arange(n) * DT
    return {
        "sliding 0.5 rad/s": (dict(velocity=0.5), np.full(n, steady_torque(0.5))),
        "stuck (5 N m)": ({}, np.full(n, 5.0)),
        "sinusoid 10 N m 1 Hz": ({}, 10.0 * np.sin(2 * np.pi * t)),
    }


def best_of(repeat, fn):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_simulate(n, repeat, options):
    print(f"Plant.simulate, {n} steps, {options} (ns per step):")
    for name, (kwargs, torques) in cases(n).items():

        def run(kwargs=kwargs, torques=torques):
            paper_plant(**options, **kwargs).simulate(torques, DT)

        print(f"  {name:22s} {best_of(repeat, run) / n * 1e9:8.1f}")


def bench_step_calls(n, repeat, options):
    print(f"Plant.step from a Python loop, {n} calls, {options} (ns per call):")
    for name, (kwargs, torques) in cases(n).items():
        values = torques.tolist()

        def run(kwargs=kwargs, values=values):
            plant = paper_plant(**options, **kwargs)
            step = plant.step
            for tau in values:
                step(tau, DT)

        print(f"  {name:22s} {best_of(repeat, run) / n * 1e9:8.1f}")


def load_test_module(name):
    path = ROOT / "tests" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def integrator_study(settings):
    """``settings``: column label -> plant options."""
    rigid = load_test_module("test_plant_reference")
    flexible = load_test_module("test_plant_flexible_reference")
    cases = {**rigid.CASES, "flexible_sinusoid_10Nm": flexible.SCENARIO}
    print("Integrators vs the DOP853 reference: max |q - q_ref| in counts (* = stuck flags differ)")
    print(f"  {'case':24s}" + "".join(f"{label:>11s}" for label in settings))
    worst = {g: dict.fromkeys(settings, 0.0) for g in ("rigid", "all")}
    for name, scenario in cases.items():
        q_ref, stuck_ref = scenario.reference()
        row = f"  {name:24s}"
        for label, options in settings.items():
            q, stuck = scenario.run(options)
            # Motor (and for the flexible case link) positions.
            err = np.max(np.abs(q - q_ref)) / rigid.COUNT
            match = bool(np.all(stuck == stuck_ref))
            if not match:
                err = np.inf
            for group in ("rigid", "all") if name in rigid.CASES else ("all",):
                worst[group][label] = max(worst[group][label], err)
            row += f"{err:10.1e}{' ' if match else '*'}"
        print(row)
    for group, label in (("rigid", "worst rigid"), ("all", "worst incl. flexible")):
        print(f"  {label:24s}" + "".join(f"{worst[group][s]:10.1e} " for s in settings))
        ok = [s for s in settings if worst[group][s] < 1e-3]
        print(f"  exact to 1e-3 count ({group}): {', '.join(ok) or 'none'}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--calls", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--study", action="store_true", help="run the integrator study")
    args = parser.parse_args()
    for options in (
        {},
        {"integrator": ec.IntegratorConfig(kind="rk4", substeps=PAPER["substeps"])},
    ):
        bench_simulate(args.steps, args.repeat, options)
        bench_step_calls(args.calls, args.repeat, options)
    if args.study:
        settings = {
            f"rk4/{n}": {"integrator": ec.IntegratorConfig(kind="rk4", substeps=n)}
            for n in (1, 2, 3, 5, 10)
        }
        settings.update(
            {
                f"taylor/{t:.0e}": {"integrator": ec.IntegratorConfig(kind="taylor", tolerance=t)}
                for t in (1e-11, 1e-12)
            }
        )
        settings[f"taylor/{PAPER['tolerance']:.0e}"] = {"integrator": "taylor"}
        integrator_study(settings)


if __name__ == "__main__":
    main()
