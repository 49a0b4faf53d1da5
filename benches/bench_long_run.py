"""Long runs in constant memory: ``Simulation.run(record="none")`` keeps no
record but summarises every metric over all steps.

For each mode, a fresh process runs the paper loop for ``--steps`` steps and
reports its peak resident memory (``ru_maxrss``) and ns per step. Usage:
``python benches/bench_long_run.py [--steps 1000000000]`` (10^9 steps take
about 6 minutes at 350 ns a step). ``record="all"`` is run on a tenth of the
steps at most (it needs about 97 bytes a step).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

CHILD = """
import json, resource, sys, time
from encoder_ctrl import SimConfig, Simulation
steps, record = int(sys.argv[1]), sys.argv[2]
record = record if record in ("all", "none") else int(record)
sim = Simulation(SimConfig.paper())
t0 = time.perf_counter()
result = sim.run(steps=steps, record=record)
dt = time.perf_counter() - t0
m = result.metrics()
print(json.dumps({"steps": steps, "record": str(record), "ns_per_step": 1e9 * dt / steps,
                  "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "recorded": len(result), "rms_error_counts": m["rms_error_counts"]}))
"""


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=10**8)
    args = parser.parse_args()
    for record, steps in [
        ("none", args.steps),
        ("1000", args.steps),
        ("all", min(args.steps // 10, 10**7)),
    ]:
        out = subprocess.run(
            [sys.executable, "-c", CHILD, str(steps), record],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        r = json.loads(out.stdout)
        print(
            f"record={r['record']:>5}  {r['steps']:>11,} steps  {r['ns_per_step']:6.1f} ns/step  "
            f"peak {r['peak_mb']:8.1f} MB  recorded {r['recorded']:,}  "
            f"rms {r['rms_error_counts']:.4f} counts"
        )


if __name__ == "__main__":
    main()
