"""Python-side benchmark of the estimators: ns per sample.

* ``process()`` over 10^6 counts of the paper's motion (s = 100, m = 1000),
  from Python (no per-sample Python: one call into Rust, GIL released);
* ``update()`` called once per sample from a Python loop (the per-call cost
  of streaming from Python, binding overhead included);
* ``Encoder.counts()`` over 10^6 positions.

Usage: ``python benches/bench_estimators.py``. Prints the best of several
repeats (the machine is shared: compare ratios within one run).
"""

from __future__ import annotations

import math
import time

import numpy as np

from encoder_ctrl import BackwardDifference, Encoder, Euler
from encoder_ctrl.preset import PAPER


def best_of(fn, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    n = 1_000_000
    T = PAPER["period"]
    enc = Encoder(PAPER["pulses_per_rev"])
    t = np.arange(n) * T
    q = PAPER["reference_amplitude"] * (1 - np.cos(PAPER["reference_angular_frequency"] * t))
    counts = enc.counts(q)

    def process() -> None:
        BackwardDifference(enc.resolution, T, min_pulses=100, max_steps=1000).process(counts)

    s = best_of(process, 15)
    print(f"process(), 1e6 counts, paper motion, s=100 m=1000: {s * 1e3:8.2f} ms "
          f"({s / n * 1e9:6.1f} ns/sample)")  # fmt: skip

    s = best_of(lambda: enc.counts(q), 10)
    print(f"Encoder.counts(), 1e6 positions:                  {s * 1e3:8.2f} ms "
          f"({s / n * 1e9:6.1f} ns/sample)")  # fmt: skip

    m = 100_000
    few = counts[:m].tolist()
    for name, make in [
        ("BackwardDifference", lambda: BackwardDifference(enc.resolution, T, min_pulses=100,
                                                          max_steps=1000)),
        ("Euler", lambda: Euler(enc.resolution, T)),
    ]:  # fmt: skip

        def stream(make=make) -> None:
            est = make()
            update = est.update
            for c in few:
                update(c)

        s = best_of(stream, 5)
        print(f"update() from a Python loop, {name:18s}:     {s / m * 1e9:8.1f} ns/call")

    def empty_loop() -> None:
        f = abs
        for c in few:
            f(c)

    s = best_of(empty_loop, 5)
    print(f"  (a Python loop calling the builtin abs():        {s / m * 1e9:8.1f} ns/call)")


if __name__ == "__main__":
    main()
