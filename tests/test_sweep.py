"""Sweeps: ``encoder_ctrl.sweep`` in process (rayon) and on a Dask LocalCluster,
the core's batch call, random designs and ``encoder-ctrl sweep``."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

import encoder_ctrl as ec
from encoder_ctrl import _core, sweeps
from encoder_ctrl.cli import main

# Uneven edges, so that the seeds these tests sweep draw different runs.
BASE = ec.SimConfig.paper().replace(duration=0.3).update({"encoder.edge_tolerance": 0.2})
GRID = {"controller.error_pole": [100.0, 200.0, 400.0], "controller.adaptation_gain": [40.0, 160.0]}


def bits(frame: pd.DataFrame) -> np.ndarray:
    return frame[ec.metric_names()].to_numpy().view(np.uint64)


def test_rows_are_the_single_runs_bit_for_bit_in_grid_order() -> None:
    frame = ec.sweep(BASE, grid=GRID, threads=2)
    assert list(frame.columns) == [*GRID, *ec.metric_names(), "steps", "error"]
    assert len(frame) == 6
    # The first field varies slowest.
    assert frame["controller.error_pole"].tolist() == [100.0, 100.0, 200.0, 200.0, 400.0, 400.0]
    assert frame["controller.adaptation_gain"].tolist() == [40.0, 160.0] * 3
    assert frame["error"].isna().all() and (frame["steps"] == 300).all()
    for i in (0, 3, 5):
        row = frame.iloc[i]
        config = BASE.replace(
            controller=BASE.controller.replace(
                error_pole=row["controller.error_pole"],
                adaptation_gain=row["controller.adaptation_gain"],
            )
        )
        # The core's summary of a single run (all-record runs compute their
        # metrics from the arrays, equal to rounding).
        single = ec.Simulation(config).run(seconds=0.3, record="none").metrics()
        approx = ec.simulate(config).metrics()
        assert [row[n] for n in approx] == pytest.approx(list(approx.values()), rel=1e-12)
        assert [row[name] for name in ec.metric_names()] == [single[n] for n in ec.metric_names()]
    # The grid mattered.
    assert frame["rms_error_counts"].nunique() > 1


def test_bit_identical_whatever_the_thread_count_or_the_order() -> None:
    one = ec.sweep(BASE, grid=GRID, threads=1)
    two = ec.sweep(BASE, grid=GRID, threads=2)
    np.testing.assert_array_equal(bits(one), bits(two))
    samples = one[list(GRID)].to_dict("records")[::-1]
    back = ec.sweep(BASE, samples=samples, threads=2).iloc[::-1].reset_index(drop=True)
    np.testing.assert_array_equal(bits(back), bits(one))
    pd.testing.assert_frame_equal(back, one, check_exact=True)


def test_nested_sections_seeds_and_optional_sections() -> None:
    frame = ec.sweep(
        BASE,
        grid={"plant.friction.coulomb": [2.0, 3.0], "plant.flexible.frequency_hz": [30.0]},
        seeds=2,
        threads=2,
    )
    assert frame["seed"].tolist() == [0, 1, 0, 1]
    assert frame["plant.friction.coulomb"].tolist() == [2.0, 2.0, 3.0, 3.0]
    assert frame["error"].isna().all()
    assert (frame["rms_link_deflection"] > 0).all()  # the flexible mode is on
    assert ec.sweep(BASE, seeds=[5, 7])["seed"].tolist() == [5, 7]
    assert len(ec.sweep(BASE)) == 1  # nothing varied: the base alone


class Calls:
    def __init__(self) -> None:
        self.calls: list[int] = []

    def __call__(self, done: int) -> None:
        self.calls.append(done)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"grid": {"controller.errr_pole": [1.0]}}, ValueError, r"controller\.errr_pole"),
        ({"grid": {"plant.friction.nope": [1.0]}}, ValueError, r"plant\.friction\.nope"),
        ({"grid": {"duration.x": [1.0]}}, ValueError, r"duration is a value"),
        ({"grid": {"controller.error_pole": [1.0, -1.0]}}, ValueError, r"run 1 .*error_pole"),
        ({"grid": {"plant.friction.coulomb": [True]}}, TypeError, r"plant\.friction\.coulomb"),
        ({"grid": {"estimator.steps": [3]}}, ValueError, r"estimator\.steps.*'backward'"),
        ({"grid": {"controller.error_pole": 3.0}}, TypeError, r"grid\['controller"),
        ({"grid": {"controller.error_pole": []}}, ValueError, r"at least one"),
        ({"samples": [{"seed": 1.5}]}, TypeError, r"seed"),
        ({"samples": {"a": 1}}, TypeError, r"samples"),
        ({"seeds": 0}, ValueError, r"seeds"),
        ({"seeds": [1.5]}, TypeError, r"seeds"),
        ({"threads": 0}, ValueError, r"threads"),
        ({"executor": "dask"}, TypeError, r"executor"),
        ({"base": {"duration": 1}}, TypeError, r"base"),
    ],
)
def test_bad_input_is_refused_before_anything_runs(
    kwargs: dict[str, Any], error: type, match: str
) -> None:
    calls = Calls()
    kwargs = {"base": BASE, **kwargs}
    with pytest.raises(error, match=match):
        ec.sweep(progress=calls, **kwargs)
    assert calls.calls == []


def test_a_failing_run_fails_its_own_row_only() -> None:
    frame = ec.sweep(BASE, grid={"controller.error_pole": [200.0, 1e6, 100.0]}, threads=2)
    assert frame["error"].isna().tolist() == [True, False, True]
    assert "the simulation cannot go on" in frame["error"][1]  # unstable: the loop stops
    assert frame["steps"][1] < 300 and frame["steps"][0] == 300
    assert np.isfinite(frame.loc[[0, 2], ec.metric_names()].to_numpy()).all()


def test_random_design_is_reproducible_and_in_range() -> None:
    ranges = {"controller.error_pole": (100.0, 400.0), "controller.adaptation_gain": (1.0, 1e3)}
    a = ec.random_design(ranges, 64, seed=3, log=["controller.adaptation_gain"])
    b = ec.random_design(
        ranges, 64, seed=np.random.SeedSequence(3), log=["controller.adaptation_gain"]
    )
    c = ec.random_design(ranges, 64, seed=4)
    assert a == b and a != c
    poles = np.array([s["controller.error_pole"] for s in a])
    gains = np.array([s["controller.adaptation_gain"] for s in a])
    assert poles.min() >= 100 and poles.max() <= 400
    assert gains.min() >= 1 and gains.max() <= 1e3
    assert np.median(gains) < 200  # drawn in log: median near sqrt(1e3) ~ 32
    frame = ec.sweep(BASE, samples=a[:8], threads=2)
    assert frame["controller.error_pole"].tolist() == poles[:8].tolist()
    with pytest.raises(ValueError, match="low <= high"):
        ec.random_design({"a": (1, 0)}, 3)
    with pytest.raises(ValueError, match="> 0"):
        ec.random_design({"a": (0, 1)}, 3, log=["a"])
    with pytest.raises(ValueError, match="n must"):
        ec.random_design({"a": (0, 1)}, 0)
    with pytest.raises(ValueError, match="not in ranges"):
        ec.random_design({"a": (0, 1)}, 2, log=["b"])


def test_ctrl_c_stops_a_sweep_promptly() -> None:
    long = BASE.replace(duration=1e4)  # 10^7 steps a run: far longer than the test

    def stop(done: int) -> None:
        raise KeyboardInterrupt

    t = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        ec.sweep(long, seeds=4, threads=2, progress=stop)
    assert time.perf_counter() - t < 5
    # The core's batch call says how far it got.
    with pytest.raises(KeyboardInterrupt):
        _core.run_batch([long.to_dict()] * 2, threads=1, progress=stop)


# ---------------------------------------------------------------- Dask


@pytest.fixture(scope="module")
def client() -> Any:
    """A LocalCluster of two worker processes, started once for the module."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - the test extra installs Dask
        if os.environ.get("CI"):
            pytest.fail("dask.distributed is missing: pip install '.[test]'")
        pytest.skip("dask.distributed is not installed")
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_dask_gives_the_same_frame_bit_for_bit(client: Any) -> None:
    local = ec.sweep(BASE, grid=GRID, seeds=2, threads=2)
    calls = Calls()
    remote = ec.sweep(BASE, grid=GRID, seeds=2, executor=client, progress=calls)
    pd.testing.assert_frame_equal(remote, local, check_exact=True)
    np.testing.assert_array_equal(bits(remote), bits(local))
    assert calls.calls[-1] == len(local)
    small_chunks = ec.sweep(BASE, grid=GRID, seeds=2, executor=client, chunk_size=1)
    pd.testing.assert_frame_equal(small_chunks, local, check_exact=True)
    # Both workers took part.
    assert len(client.nthreads()) == 2


def test_dask_keeps_failed_rows(client: Any) -> None:
    frame = ec.sweep(BASE, grid={"controller.error_pole": [1e6, 200.0]}, executor=client)
    assert frame["error"].notna().tolist() == [True, False]


def test_dask_default_chunks(client: Any) -> None:
    # Runs of the same steps: one task per worker thread (a progress call each).
    calls = Calls()
    ec.sweep(BASE, seeds=6, executor=client, progress=calls)
    assert calls.calls == [0, 3, 6]
    # Runs of different lengths: about four tasks per worker thread.
    calls = Calls()
    frame = ec.sweep(BASE, grid={"duration": [0.1, 0.2]}, seeds=4, executor=client, progress=calls)
    assert calls.calls == list(range(9))
    assert frame["steps"].tolist() == [100] * 4 + [200] * 4
    # A long sweep: four tasks per thread, for the progress bar.
    paper = ec.SimConfig.paper().to_dict()  # 8000 steps a run
    assert sweeps._chunks_per_thread([paper] * 5000, 2) == 1
    assert sweeps._chunks_per_thread([paper] * 5001, 2) == 4


def test_dask_interrupt_cancels_the_tasks(client: Any) -> None:
    long = BASE.replace(duration=2e3)  # 2 * 10^6 steps a run

    def stop(done: int) -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt) as raised:
        ec.sweep(long, seeds=2, executor=client, progress=stop)
    # Its traceback still holds the futures: the client forgot them only
    # because the sweep cancelled them.
    assert raised.traceback
    assert not client.futures
    del raised


# ---------------------------------------------------------------- CLI


SWEEP_TOML = """
seeds = [0, 1]
metric = "rms_error_counts"
[base]
duration = 0.2
encoder.edge_tolerance = 0.2
[grid]
"controller.error_pole" = [100.0, 200.0]
[grid.controller]
adaptation_gain = [40.0, 160.0, 640.0]
"""


def test_cli_sweep_writes_the_table_and_the_heat_map(tmp_path: Path, capsys: Any) -> None:
    spec = tmp_path / "sweep.toml"
    spec.write_text(SWEEP_TOML)
    out = tmp_path / "results.csv"
    assert main(["sweep", str(spec), "--out", str(out), "--no-progress"]) == 0
    table = pd.read_csv(out)
    expected = ec.sweep(
        BASE.replace(duration=0.2),
        grid={
            "controller.error_pole": [100.0, 200.0],
            "controller.adaptation_gain": [40.0, 160.0, 640.0],
        },
        seeds=[0, 1],
    )
    assert len(table) == 12
    np.testing.assert_array_equal(
        table[ec.metric_names()].to_numpy(), expected[ec.metric_names()].to_numpy()
    )  # %.17g round-trips
    png = out.with_suffix(".png")
    assert png.stat().st_size > 1000
    assert "12 runs, 0 failed" in capsys.readouterr().err


def test_cli_sweep_parquet_on_a_scheduler(tmp_path: Path, client: Any) -> None:
    spec = tmp_path / "sweep.toml"
    spec.write_text(SWEEP_TOML.replace("[grid.controller]\nadaptation_gain", "#"))
    out = tmp_path / "r.parquet"
    address = client.scheduler.address
    assert (
        main(["sweep", str(spec), "--out", str(out), "--scheduler", address, "--no-progress"]) == 0
    )
    table = pd.read_parquet(out)
    assert table["controller.error_pole"].tolist() == [100.0, 100.0, 200.0, 200.0]
    assert out.with_suffix(".png").exists()  # a line plot of the one field


@pytest.mark.parametrize(
    ("toml", "argv", "match"),
    [
        ("gird = 1", [], "unknown key 'gird'"),
        ('metric = "rms"', [], "metric must be one of"),
        ('[grid]\n"controller.errr_pole" = [1.0]', [], "controller.errr_pole"),
        ("[design]\nn = 3\nbogus = 1", [], "design.bogus"),
        ('[grid]\n"seed" = [1]', ["--out", "x.txt"], "--out"),
        ("", ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "give one"),
    ],
)
def test_cli_sweep_refuses_bad_files(
    tmp_path: Path, capsys: Any, toml: str, argv: list[str], match: str
) -> None:
    spec = tmp_path / "sweep.toml"
    spec.write_text(toml)
    with pytest.raises(SystemExit) as exit_:
        main(["sweep", str(spec), "--no-progress", *argv])
    assert exit_.value.code == 2
    assert match in capsys.readouterr().err


def test_cli_sweep_random_design(tmp_path: Path) -> None:
    spec = tmp_path / "sweep.toml"
    spec.write_text(
        "[base]\nduration = 0.1\n[design]\nn = 5\nseed = 1\n"
        '[design.ranges]\n"controller.error_pole" = [100.0, 300.0]\n'
    )
    out = tmp_path / "r.csv"
    assert main(["sweep", str(spec), "--out", str(out), "--no-progress", "--threads", "1"]) == 0
    table = pd.read_csv(out)
    design = ec.random_design({"controller.error_pole": (100.0, 300.0)}, 5, seed=1)
    assert table["controller.error_pole"].tolist() == [d["controller.error_pole"] for d in design]
    assert not out.with_suffix(".png").exists()
    assert math.isfinite(table["rms_error_counts"].sum())


def test_the_readme_sweep_file_loads(tmp_path: Path) -> None:
    from conftest import REPO
    from encoder_ctrl.sweep_files import load_sweep

    readme = (REPO / "README.md").read_text()
    block = readme.split("```toml\n", 1)[1].split("```", 1)[0]
    spec_file = tmp_path / "sweep.toml"
    spec_file.write_text(block)
    spec = load_sweep(spec_file)
    assert list(spec.grid or {}) == ["controller.error_pole", "controller.adaptation_gain"]
    assert spec.seeds == 4 and spec.metric == "rms_error_counts"


def test_the_fast_dicts_equal_the_dataclass_route() -> None:
    from encoder_ctrl.sweeps import _dicts, _slow_dict

    flexible = BASE.replace(plant=BASE.plant.replace(flexible=ec.FlexibleConfig()))
    rows = [
        {"controller.error_pole": 150, "plant.friction.coulomb": np.float64(2.5)},
        {"controller.param_boundary_layers": [0.1, 0.1, 0.1, 0.1], "seed": 3},
        {"plant.flexible.frequency_hz": 25.0},
        {"controller.torque_limit": None, "estimator.max_steps": 50},
        {"controller.kind": "pd", "controller.error_pole": 90.0},
    ]
    for base in (BASE, flexible):
        assert _dicts(base, rows * 2) == [
            _slow_dict(base, r, set(), i) for i, r in enumerate(rows * 2)
        ]
    with pytest.raises(TypeError, match="estimator.max_steps"):
        _dicts(BASE, [{"estimator.max_steps": 5}, {"estimator.max_steps": True}])


def test_cli_sweep_on_its_own_local_cluster(tmp_path: Path) -> None:
    spec = tmp_path / "sweep.toml"
    spec.write_text('[base]\nduration = 0.1\n[grid]\n"controller.error_pole" = [100.0, 200.0]\n')
    out, local = tmp_path / "w.csv", tmp_path / "l.csv"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    assert main(["sweep", str(spec), "--out", str(local), "--no-progress", "--no-plot"]) == 0
    pd.testing.assert_frame_equal(pd.read_csv(out), pd.read_csv(local), check_exact=True)


def test_a_real_ctrl_c_stops_a_sweep_within_a_second() -> None:
    code = textwrap.dedent(
        """
        import os, signal, threading, time
        import encoder_ctrl as ec
        # Python's own handler, even when the suite runs with SIGINT ignored.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        start = {}
        def fire():
            time.sleep(0.5)
            start["t"] = time.perf_counter()
            os.kill(os.getpid(), signal.SIGINT)
        threading.Thread(target=fire, daemon=True).start()
        try:
            ec.sweep(ec.SimConfig.paper().replace(duration=1e4), seeds=4, threads=2)
            print("FINISHED")
        except KeyboardInterrupt:
            print(f"INTERRUPTED {time.perf_counter() - start['t']:.4f}")
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert "INTERRUPTED" in out.stdout, out.stdout + out.stderr
    assert float(out.stdout.split()[1]) < 1.0


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"threads": 10**6}, ValueError, "threads must be an integer in [1, 1024]"),
        ({"threads": 1025}, ValueError, "threads must be an integer in [1, 1024]"),
        ({"seeds": 2**64}, ValueError, "seeds as a count must be in [1, 10000000]"),
        ({"seeds": 10**7 + 1}, ValueError, "seeds as a count must be in [1, 10000000]"),
        ({"seeds": [1, 2**64]}, ValueError, "seeds must be integers in [-2^63, 2^63)"),
        ({"seeds": [-(2**63) - 1]}, ValueError, "seeds must be integers in [-2^63, 2^63)"),
    ],
)
def test_impossible_counts_are_refused_at_once(kwargs, error, words):
    # Refused before anything runs: no pool of a million threads, no 2^64
    # rows (unbounded, they ran for minutes).
    with pytest.raises(error) as info:
        ec.sweep(ec.SimConfig.paper().replace(duration=0.01), **kwargs)
    assert words in str(info.value)


def test_an_encoder_seed_beyond_64_bits_is_a_value_error_with_the_range():
    with pytest.raises(ValueError, match=r"must be an integer in \[-2\*\*63, 2\*\*63\)"):
        ec.Encoder(1000, seed=2**64)
    with pytest.raises(TypeError, match="got the bool True"):
        ec.Encoder(1000, seed=True)
