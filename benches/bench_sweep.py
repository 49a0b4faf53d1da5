"""Sweeps at scale: 256 paper runs through the core's batch call and ``sweep``.

Reports ratios measured in one run (a benchmark, not a timed test):

* ``speedup_2_vs_1``: the batch of 256 runs on 1 thread over 2 threads
  (wanted >= 1.8 on a 2-core machine; other processes loading the machine
  lower it: the load average is printed with it);
* ``batch_vs_single``: the 1-thread batch over 256 times one run's cost
  (wanted <= 1.10);
* ``batch_vs_single_cpu``: the same in CPU seconds (the batch's own cost,
  whatever share of the cores other processes leave);
* ``dask_overhead``: ``sweep(executor=Client(LocalCluster(2 workers)))``
  over ``sweep(threads=2)``, minus 1 (wanted < 0.20);
* ``dask_overhead_cpu``: the same in CPU seconds, those of this process (the
  client and the scheduler) and of both workers over those of this process
  for the local sweep: what Dask costs beyond the runs whatever share of the
  cores other processes leave (the workers' idle background included);
* ``runs_per_hour_1_thread`` / ``_2_threads`` and ``vs_c_loop_1_thread`` /
  ``_2_threads``: the batch's paper runs per hour, and its time per run-step
  over the C loop's time per step (``benches/c_reference/closed_loop.c``, RK4
  on 10 sub-steps, gcc -O3), both the fastest of their repetitions, measured
  in this same run (wanted: 10^7 runs an hour, <= 0.045x on 2 threads).

Each time is the median of ``--repeat`` interleaved repetitions. Usage:
``python benches/bench_sweep.py [--runs 256] [--repeat 5] [--no-dask]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from collections.abc import Callable

from c_loop import c_loop_ns

import encoder_ctrl as ec
from encoder_ctrl import _core


def timed(f: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def cpu(f: Callable[[], object]) -> float:
    """CPU seconds of this process (every thread) spent in ``f``."""
    t0 = time.process_time()
    f()
    return time.process_time() - t0


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=256)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--no-dask", action="store_true")
    args = parser.parse_args()
    n = args.runs
    base = ec.SimConfig.paper()
    configs = [base.replace(seed=i).to_dict() for i in range(n)]

    _core.run_batch(configs[:4], threads=2)  # warm up
    steps = round(base.duration / base.period)

    def one_run() -> None:  # a single run in Rust, no records: its metrics only
        ec.Simulation(base)._run(steps, 0)

    single = statistics.median(timed(one_run) for _ in range(32))
    single_cpu = statistics.median(cpu(one_run) for _ in range(32))
    one, two, one_cpu = [], [], []
    for _ in range(args.repeat):
        one.append(timed(lambda: _core.run_batch(configs, threads=1)))
        two.append(timed(lambda: _core.run_batch(configs, threads=2)))
        one_cpu.append(cpu(lambda: _core.run_batch(configs, threads=1)))
    t1, t2 = statistics.median(one), statistics.median(two)
    c_before = c_loop_ns(10)["fastest_ns"]
    report: dict[str, float | int | str] = {
        "runs": n,
        "cores": os.cpu_count() or 1,
        "load_average_1min": os.getloadavg()[0],
        "single_run_s": single,
        "batch_1_thread_s": t1,
        "batch_2_threads_s": t2,
        "speedup_2_vs_1": t1 / t2,
        "batch_vs_single": t1 / (n * single),
        # The same in CPU seconds: what the batch costs beyond its runs,
        # whatever share of the cores other processes leave us.
        "single_run_cpu_s": single_cpu,
        "batch_1_thread_cpu_s": statistics.median(one_cpu),
        "batch_vs_single_cpu": statistics.median(one_cpu) / (n * single_cpu),
    }
    # The C loop before and after the batches: the machine is shared, so its
    # lower figure stands for the run.
    c_ns = min(c_before, c_loop_ns(10)["fastest_ns"])
    for label, best in (("1_thread", min(one)), ("2_threads", min(two))):
        report[f"runs_per_hour_{label}"] = n / best * 3600
        report[f"ns_per_run_step_{label}"] = best / (n * steps) * 1e9
        report[f"vs_c_loop_{label}"] = best / (n * steps) * 1e9 / c_ns
    report["c_loop_ns_per_step"] = c_ns
    if not args.no_dask:
        import psutil  # a dependency of distributed
        from distributed import Client, LocalCluster

        cluster = LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
        )
        with cluster, Client(cluster) as client:
            samples = [{"seed": i} for i in range(n)]
            ec.sweep(base, samples=samples[:8], executor=client)  # warm the workers
            processes = [psutil.Process()]
            processes += [psutil.Process(pid) for pid in client.run(os.getpid).values()]

            def cluster_cpu(f: Callable[[], object]) -> float:
                """CPU seconds of this process and the workers spent in ``f``."""
                t0 = [sum(p.cpu_times()[:2]) for p in processes]
                f()
                return sum(sum(p.cpu_times()[:2]) - t for p, t in zip(processes, t0))

            local, dask, local_cpu, dask_cpu = [], [], [], []
            for _ in range(args.repeat):
                local.append(timed(lambda: ec.sweep(base, samples=samples, threads=2)))
                dask.append(timed(lambda: ec.sweep(base, samples=samples, executor=client)))
                local_cpu.append(cpu(lambda: ec.sweep(base, samples=samples, threads=2)))
                dask_cpu.append(
                    cluster_cpu(lambda: ec.sweep(base, samples=samples, executor=client))
                )
        tl, td = statistics.median(local), statistics.median(dask)
        # Means: the workers' CPU times come in clock ticks (10 ms).
        cl, cd = statistics.fmean(local_cpu), statistics.fmean(dask_cpu)
        report.update(
            {
                "sweep_local_s": tl,
                "sweep_dask_s": td,
                "dask_overhead": td / tl - 1,
                "sweep_local_cpu_s": cl,
                "sweep_dask_cpu_s": cd,
                "dask_overhead_cpu": cd / cl - 1,
            }
        )
    report["load_average_after"] = os.getloadavg()[0]
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
