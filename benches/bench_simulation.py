"""Python-side benchmark of the closed loop, in ns per control step.

* ``run()`` of the 8 s paper experiment and of 10^6 steps (1000 s), from
  Python: one call into Rust with the GIL released;
* ``step()`` called from a Python loop (per-call cost, binding included),
  against the same steps done by ``run()``;
* ``metrics()`` of the 8 s run's result (the core's summary, read through
  the binding).

* the single run as a user writes it, ``Simulation(SimConfig.paper()).run(steps=8000)``,
  construction and records included, and the construction alone, each
  beside the C loop (``benches/c_reference/closed_loop.c``, RK4 on 10
  sub-steps, gcc -O3) timed in this same run (wanted: <= 0.15x).

Compare with ``cargo bench --bench simulation`` (the pure-Rust loop) in the
same session: the machine is shared, so ratios within one run are what count.
Usage: ``python benches/bench_simulation.py``.
"""

from __future__ import annotations

import math
import time

from c_loop import c_loop_ns

from encoder_ctrl import IntegratorConfig, PlantConfig, SimConfig, Simulation
from encoder_ctrl.preset import PAPER


def best_of(fn, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench(plant: PlantConfig) -> None:
    config = SimConfig.paper().replace(plant=plant)
    tag = f"{plant.integrator.kind:6s}" + (
        f" {plant.integrator.substeps:2d}" if plant.integrator.kind == "rk4" else "   "
    )
    s = best_of(lambda: Simulation(config).run(steps=8000), 100)
    print(
        f"{tag}  run() 8 s (8000 steps):        {s * 1e3:8.2f} ms = {s / 8000 * 1e9:6.0f} ns/step"
    )
    n = 1_000_000
    s = best_of(lambda: Simulation(config).run(steps=n), 3)
    print(f"{tag}  run() 10^6 steps (1000 s):     {s * 1e3:8.1f} ms = {s / n * 1e9:6.0f} ns/step")

    def stepping() -> None:
        sim = Simulation(config)
        step = sim.step
        for _ in range(8000):
            step()

    result = Simulation(config).run(steps=8000)
    s = best_of(result.metrics, 1000)
    print(f"{tag}  metrics() of the 8 s run:       {s * 1e6:8.2f} us")
    s_step = best_of(stepping, 10)
    s_run = best_of(lambda: Simulation(config).run(steps=8000), 10)
    over = (s_step - s_run) / 8000 * 1e9
    print(f"{tag}  step() from Python, 8000 calls: {s_step / 8000 * 1e9:6.0f} ns/call "
          f"(over run(): {over:+.0f} ns/call)")  # fmt: skip


def single_run_vs_c() -> None:
    """The user's single run, construction and records included, over the C loop."""
    c_ns = c_loop_ns(10)["fastest_ns"]
    paper = SimConfig.paper()
    Simulation(paper).run(steps=8000)  # warm up
    run = best_of(lambda: Simulation(paper).run(steps=8000), 100)
    build = best_of(lambda: Simulation(paper), 1000)
    c_ns = min(c_ns, c_loop_ns(10)["fastest_ns"])
    print(f"C loop (RK4, 10 sub-steps, gcc -O3): {c_ns:8.1f} ns/step (fastest of 200 runs)")
    print(
        f"Simulation(SimConfig.paper()).run(steps=8000): {run * 1e3:6.2f} ms = "
        f"{run / 8000 * 1e9:5.0f} ns/step = {run / 8000 * 1e9 / c_ns:.3f}x the C loop"
    )
    print(
        f"  of which Simulation(SimConfig.paper()): {build * 1e6:6.1f} us "
        f"({build / 8000 * 1e9:.1f} ns per step of the run)"
    )


def main() -> None:
    single_run_vs_c()
    # The default (Taylor), RK4 on the paper preset's 10 sub-steps and on 5.
    for plant in (
        PlantConfig(),
        PlantConfig(integrator=IntegratorConfig(kind="rk4", substeps=PAPER["substeps"])),
        PlantConfig(integrator=IntegratorConfig(kind="rk4", substeps=5)),
    ):
        bench(plant)


if __name__ == "__main__":
    main()
