"""Command line: ``encoder-ctrl reproduce``, ``estimate``, ``compare``, ``sweep`` and
``identify``.

``reproduce`` runs the paper's experiments in simulation (see
:mod:`encoder_ctrl.reproduce`); ``compare`` puts the estimators side by side
(see :mod:`encoder_ctrl.comparison`). ``estimate LOG.csv ...`` reads a CSV log of
encoder counts, estimates velocity with the paper's backward difference, and
writes ``time, count, velocity, window, bound`` as CSV. All numeric work runs
in the Rust core; this module parses arguments and files.
"""

from __future__ import annotations

import argparse
import io
import math
import os
import stat
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager, nullcontext, suppress
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core
from encoder_ctrl.encoder import Encoder
from encoder_ctrl.estimators import BackwardDifference, Estimates
from encoder_ctrl.logs import read_counts as read_counts  # kept importable from here
from encoder_ctrl.logs import read_unwrapped_counts

__all__ = ["main"]


class CliError(Exception):
    """A user error reported as ``encoder-ctrl: error: ...`` with exit code 2."""


def _reason(e: Exception) -> str:
    """Why a file operation failed: the OS's words, or the exception's."""
    return getattr(e, "strerror", None) or str(e)


def _write_csv(out: TextIO, period: float, counts: npt.NDArray[np.int64], est: Estimates) -> None:
    table = np.empty(
        len(counts),
        dtype=[
            ("time", "f8"),
            ("count", "i8"),
            ("velocity", "f8"),
            ("window", "i8"),
            ("bound", "f8"),
        ],
    )
    table["time"] = np.arange(len(counts)) * period
    table["count"] = counts
    table["velocity"] = est.velocity
    table["window"] = est.window
    table["bound"] = est.bound
    np.savetxt(
        out,
        table,
        fmt=["%.12g", "%d", "%.17g", "%d", "%.17g"],
        delimiter=",",
        header="time,count,velocity,window,bound",
        comments="",
    )


def _summary(counts: npt.NDArray[np.int64], est: Estimates, estimator: BackwardDifference) -> str:
    n = len(counts)
    if n == 0:
        return "estimate: the log has no samples"
    at_cap = float(np.mean(est.window == estimator.max_steps))
    v = est.velocity
    return (
        f"estimate: {n} samples, T = {estimator.period:g} s, R = {estimator.resolution:.6g} rad, "
        f"s = {estimator.min_pulses} pulses (r = {estimator.rel_accuracy:.3g}), "
        f"m = {estimator.max_steps}\n"
        f"  velocity in [{v.min():.6g}, {v.max():.6g}] rad/s; "
        f"window median {int(np.median(est.window))}, at the cap m in {100 * at_cap:.1f} % "
        f"of samples; bound median {np.median(est.bound):.3g} rad/s"
    )


#: The option of each parameter of the estimator, for messages.
_OPTIONS = {
    "period": "--period",
    "rel_accuracy": "--rel-accuracy",
    "min_pulses": "--min-pulses",
    "max_steps": "--max-steps",
}
_INT64 = (-(2**63), 2**63 - 1)


def _int64(option: str, value: int | None) -> None:
    """Refuse an integer option that does not fit the core's int64."""
    if value is not None and not _INT64[0] <= value <= _INT64[1]:
        text = str(value)
        shown = text if len(text) <= 30 else f"an integer of {len(text.lstrip('-'))} digits"
        raise CliError(f"{option}: must be an integer in [{_INT64[0]}, {_INT64[1]}], got {shown}")


def _option_error(e: Exception) -> CliError:
    """The estimator's error, prefixed with the option of the parameter it names."""
    parameter = e.parameter if isinstance(e, _core.ParameterError) else None
    option = _OPTIONS.get(parameter) if parameter is not None else None
    return CliError(f"{option}: {e}" if option is not None else str(e))


def _first_non_finite(values: npt.NDArray[np.float64]) -> int | None:
    bad = np.flatnonzero(~np.isfinite(values))
    return int(bad[0]) if len(bad) else None


def _check_finite(period: float, n: int, est: Estimates) -> None:
    """Refuse a period that makes the output non-finite (``inf`` times or velocities)."""
    if n > 1 and not math.isfinite((n - 1) * period):
        raise CliError(
            f"--period: T = {period:g} s is too large for {n} samples: "
            f"the time of the last one, {n - 1} T, is not a finite number"
        )
    # The bound of the first sample is inf by design: no estimate yet.
    for name, values, start in (("velocity", est.velocity, 0), ("bound", est.bound, 1)):
        k = _first_non_finite(values[start:])
        if k is not None:
            k += start
            raise CliError(
                f"--period: T = {period:g} s is too small for these counts: the {name} of "
                f"sample {k} (line {k + 2} of the log) is {values[k]} rad/s"
            )


def _output_target(path: str) -> str | None:
    """Where ``-o`` writes through a temporary file (a regular file or a new one),
    or ``None`` to write directly (a device or a pipe, e.g. ``/dev/null``)."""
    if path == "":
        raise CliError("-o/--output: expected a file name, got ''")
    if os.path.isdir(path):
        raise CliError(f"-o/--output: {path!r} is a directory, expected a file")
    if path.endswith(("/", os.sep)):
        raise CliError(f"-o/--output: {path!r} names a directory (it ends in '/'), expected a file")
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        mode = None
    except (OSError, ValueError) as e:  # ValueError: a NUL in the name
        raise CliError(f"-o/--output: cannot write {path!r}: {_reason(e)}") from None
    if mode is not None and not stat.S_ISREG(mode):
        return None
    return os.path.realpath(path)


@contextmanager
def _output(path: str) -> Iterator[TextIO]:
    """A text file for ``-o PATH`` that appears complete or not at all.

    A regular file is written to a temporary file in its directory, renamed
    over ``PATH`` only when every byte is written; on any failure the temporary
    file is removed and an existing ``PATH`` is left as it was. A device or a
    pipe (or a writable file in a directory that is not) is written directly.
    ``OSError`` while opening or writing becomes a message naming the option.
    """

    def refused(e: Exception, note: str = "") -> CliError:
        return CliError(f"-o/--output: cannot write {path!r}: {_reason(e)}{note}")

    target = _output_target(path)
    tmp = None
    if target is not None:
        try:
            old = os.stat(target).st_mode if os.path.exists(target) else None
            fd, tmp = tempfile.mkstemp(
                dir=os.path.dirname(target), prefix=f".{os.path.basename(target)}.", suffix=".tmp"
            )
        except PermissionError as e:
            if not os.access(target, os.W_OK):
                raise refused(e) from None
        except (OSError, ValueError) as e:
            raise refused(e) from None
    if tmp is None:  # directly
        note = "; the file is incomplete" if target is not None else ""
        try:
            f = open(path, "w", newline="", encoding="utf-8")
        except (OSError, ValueError) as e:
            raise refused(e) from None
        try:
            with f:
                yield f
        except OSError as e:  # the only OSError of the body: a write
            raise refused(e, note) from None
        return
    try:
        if old is not None:
            os.chmod(tmp, stat.S_IMODE(old))
        else:  # as open() would create it
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        assert target is not None  # a temporary file is made only for a target
        os.replace(tmp, target)
    except BaseException as e:
        with suppress(OSError):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise refused(e) from None
        raise


def _same_file(a: str, b: str) -> bool:
    """Whether the paths ``a`` and ``b`` name one existing file (links too)."""
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


def _write_stdout(period: float, counts: npt.NDArray[np.int64], est: Estimates) -> None:
    if sys.stdout is None:  # started with standard output closed
        raise CliError("cannot write to standard output: it is closed; give -o OUT.csv")
    try:
        _write_csv(sys.stdout, period, counts, est)
        sys.stdout.flush()
    except OSError as e:
        # What is still buffered goes nowhere, not into an error at exit.
        with suppress(OSError, ValueError, AttributeError, io.UnsupportedOperation):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
        raise CliError(f"cannot write to standard output: {_reason(e)}") from None


def _guided_settings(args: argparse.Namespace, resolution: float) -> str | None:
    """``--min-speed`` and ``--max-delay``: ``s`` and ``m`` from
    :func:`~encoder_ctrl.suggest_estimator` (into ``args``), and the line
    that says so; ``None`` when neither is given. Refused beside explicit
    settings, or without the other one or the explicit ones."""
    guided = [o for o, v in (("--min-speed", args.min_speed), ("--max-delay", args.max_delay))
              if v is not None]  # fmt: skip
    explicit = [
        o
        for o, v in (
            ("--rel-accuracy", args.rel_accuracy),
            ("--min-pulses", args.min_pulses),
            ("--max-steps", args.max_steps),
        )
        if v is not None
    ]
    if not guided:
        missing = []
        if args.rel_accuracy is None and args.min_pulses is None:
            missing.append("--rel-accuracy or --min-pulses")
        if args.max_steps is None:
            missing.append("--max-steps")
        if missing:
            raise CliError(
                f"{' and '.join(missing)} required (or --min-speed and --max-delay, which "
                "choose them)"
            )
        return None
    if explicit:
        raise CliError(
            f"{guided[0]} chooses the settings: give --min-speed and --max-delay, or "
            f"{', '.join(explicit)}, not both"
        )
    if len(guided) == 1:
        other = "--max-delay" if guided[0] == "--min-speed" else "--min-speed"
        raise CliError(f"{guided[0]} needs {other} (the two choose --min-pulses and --max-steps)")
    from encoder_ctrl.guidance import suggest_estimator

    try:
        s = suggest_estimator(resolution, args.period, args.min_speed, args.max_delay)
    except (ValueError, TypeError) as e:
        text = str(e).removeprefix("suggest_estimator: ")
        for name, option in (("min_speed", "--min-speed"), ("max_delay", "--max-delay"),
                             ("period", "--period")):  # fmt: skip
            text = text.replace(name, option)
        raise CliError(text) from None
    args.min_pulses, args.max_steps = s.min_pulses, s.max_steps
    return (
        f"  --min-speed {args.min_speed:g} rad/s, --max-delay {args.max_delay:g} s: "
        f"--min-pulses {s.min_pulses} --max-steps {s.max_steps} (suggest_estimator; "
        f"relative bound {100 * s.rel_accuracy:.3g} % from {s.min_speed:g} rad/s up, "
        f"lag {1e3 * s.delay:.3g} ms at that speed)"
    )


def _cmd_estimate(args: argparse.Namespace) -> int:
    for option, value in (
        ("--pulses-per-rev", args.pulses_per_rev),
        ("--min-pulses", args.min_pulses),
        ("--max-steps", args.max_steps),
    ):
        _int64(option, value)
    try:  # the core checks N; the message names the option
        resolution = Encoder(args.pulses_per_rev).resolution
    except (ValueError, OverflowError) as e:
        raise CliError(f"--pulses-per-rev: {e}") from None
    guided = _guided_settings(args, resolution)
    try:  # the core checks T, r, s and m
        estimator = BackwardDifference(
            resolution,
            args.period,
            rel_accuracy=args.rel_accuracy,
            min_pulses=args.min_pulses,
            max_steps=args.max_steps,
        )
    except (ValueError, OverflowError, TypeError) as e:
        raise _option_error(e) from None
    to_file = args.output not in (None, "-")
    if to_file and _same_file(args.output, args.log):
        raise CliError(
            f"-o/--output: {args.output!r} is the input log {args.log!r}: writing it would "
            "destroy the counts; give another file"
        )
    with _output(args.output) if to_file else nullcontext(None) as out:
        counts = read_unwrapped_counts(args.log, args.column, args.wrap_bits, where=args.log)
        est = estimator.process(counts)
        _check_finite(args.period, len(counts), est)
        if out is None:
            _write_stdout(args.period, counts, est)
        else:
            _write_csv(out, args.period, counts, est)
    print(_summary(counts, est, estimator), file=sys.stderr)
    if guided is not None:
        print(guided, file=sys.stderr)
    if to_file:
        print(f"  wrote {args.output}", file=sys.stderr)
    return 0


def _cmd_identify(args: argparse.Namespace) -> int:
    from encoder_ctrl.identify.cli import run_identify

    return run_identify(args, CliError)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from encoder_ctrl.reproduce import reproduce

    if args.out == "":
        raise CliError("--out: expected a directory name, got ''")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise CliError(f"--out: {args.out!r} exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise CliError(f"--out: cannot create the directory {args.out!r}: {_reason(e)}") from None
    try:
        reproduce(out, quick=args.quick, progress=not args.no_progress)
    except OSError as e:
        where = e.filename if e.filename is not None else args.out
        raise CliError(
            f"--out: cannot write {str(where)!r}: {_reason(e)}; "
            f"the files in {args.out!r} are incomplete"
        ) from None
    return 0


#: Seconds to reach a Dask scheduler, and then to wait for a worker.
SCHEDULER_TIMEOUT_S = 5.0


def _check_threads(option: str, threads: int | None) -> None:
    """Refuse a thread count the pool refuses, naming the option."""
    if threads is None:
        return
    try:
        _core.validate_configs([], threads=threads)
    except (ValueError, TypeError, OverflowError) as e:
        reason = str(e).split("threads", 1)[-1].strip(" :")
        raise CliError(f"{option}: {reason or e}") from None


def _writable_file(option: str, path: Path) -> None:
    """Refuse, before any work, an output file that cannot be written: a
    directory, or a directory that cannot be created or written to."""
    if path.is_dir():
        raise CliError(f"{option}: {str(path)!r} is a directory, expected a file")
    parent = path.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise CliError(
            f"{option}: cannot create the directory {str(parent)!r}: {_reason(e)}"
        ) from None
    if not os.access(parent, os.W_OK | os.X_OK):
        raise CliError(f"{option}: cannot write into {str(parent)!r}: permission denied")


def _write_whole(option: str, path: Path, write: Callable[[Path], object]) -> None:
    """``write(tmp)`` to a temporary file beside ``path``, renamed over it
    when complete; on failure nothing is left and the error names ``option``."""
    # The temporary name keeps the suffix, by which writers choose the format.
    fd, tmp_name = tempfile.mkstemp(
        dir=path.parent, prefix=f".{path.stem}.tmp-", suffix=path.suffix
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except OSError as e:
        with suppress(OSError):
            tmp.unlink()
        raise CliError(f"{option}: cannot write {str(path)!r}: {_reason(e)}") from None
    except BaseException:
        with suppress(OSError):
            tmp.unlink()
        raise


def _probe_scheduler(address: str, timeout: float) -> Any:
    """The identity of the Dask server at ``address`` (a dict), asked over
    Dask's protocol with every step bounded by ``timeout``: a server that
    does not speak it (an HTTP server, a dashboard) times out instead of
    holding the connection open."""
    import asyncio

    from distributed.comm import connect

    async def ask() -> Any:
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    async def bounded() -> Any:
        return await asyncio.wait_for(ask(), timeout)

    return asyncio.run(bounded())


def _scheduler_client(address: str) -> Any:
    """A Dask client of the scheduler at ``address``, refused naming
    ``--scheduler`` when nothing answers as a scheduler within
    :data:`SCHEDULER_TIMEOUT_S` (a closed port, another server) or when it
    has no worker in that time."""
    import logging

    from distributed import Client

    # A failed connection is reported here, once, not by distributed's logger.
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    timeout = SCHEDULER_TIMEOUT_S
    try:
        identity = _probe_scheduler(address, timeout)
    except Exception as e:  # OSError, TimeoutError, and distributed's own (a bad address)
        detail = str(e).splitlines()[0] if str(e) else "no answer"
        raise CliError(
            f"--scheduler: no Dask scheduler answers at {address!r} within {timeout:g} s "
            f"({type(e).__name__}: {detail})"
        ) from None
    if not isinstance(identity, dict) or identity.get("type") != "Scheduler":
        kind = identity.get("type") if isinstance(identity, dict) else type(identity).__name__
        raise CliError(f"--scheduler: {address!r} is not a Dask scheduler (it is a {kind})")
    client = Client(address, timeout=timeout, set_as_default=False)
    try:
        client.wait_for_workers(1, timeout=timeout)
    except (TimeoutError, OSError):
        client.close()
        raise CliError(
            f"--scheduler: the scheduler at {address!r} has no worker (none joined within "
            f"{timeout:g} s); start some: dask worker {address}"
        ) from None
    return client


def _cmd_sweep(args: argparse.Namespace) -> int:
    from encoder_ctrl.sweep_files import load_sweep, plot_sweep

    out = Path(args.out)
    if args.out == "":
        raise CliError("--out: expected a file name, got ''")
    if out.suffix not in (".csv", ".parquet"):
        raise CliError(f"--out: must end in .csv or .parquet, got {str(out)!r}")
    if args.scheduler is not None and args.workers is not None:
        raise CliError("--scheduler and --workers: give one (a running cluster or a local one)")
    if args.workers is not None and args.workers < 1:
        raise CliError(f"--workers: must be >= 1, got {args.workers}")
    _check_threads("--threads", args.threads)
    spec = load_sweep(args.sweep)
    if out.suffix == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise CliError(
                "--out: writing parquet needs pyarrow (pip install 'encoder_ctrl[sweep]'); "
                "or write .csv"
            ) from None
    # The plot's axes: the grid fields that take more than one value (a
    # one-value field sets every run alike, as a base_file override does).
    grid = [name for name, values in (spec.grid or {}).items() if len(values) > 1]
    plot = out.with_suffix(".png")
    plotting = not args.no_plot and spec.samples is None and len(grid) in (1, 2)
    no_plot = (
        ""
        if plotting or args.no_plot
        else "the runs are given as samples, not a grid"
        if spec.samples is not None
        else "no grid field takes more than one value"
        if not grid
        else f"{len(grid)} grid fields take more than one value ({', '.join(grid)}); "
        "a plot takes one or two"
    )
    _writable_file("--out", out)
    if plotting and plot.is_dir():
        raise CliError(
            f"--out: the plot {str(plot)!r} beside {str(out)!r} is a directory "
            "(give another --out or --no-plot)"
        )
    run = {"threads": args.threads, "progress": not args.no_progress}
    if args.scheduler is None and args.workers is None:
        frame = spec.run(**run)
    else:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise CliError(
                "--scheduler/--workers need Dask: pip install 'encoder_ctrl[dask]'"
            ) from None
        if args.scheduler is not None:
            with _scheduler_client(args.scheduler) as client:
                frame = spec.run(executor=client, **run)
        else:
            with (
                LocalCluster(
                    n_workers=args.workers, threads_per_worker=1, dashboard_address=":0"
                ) as cluster,
                Client(cluster) as client,
            ):
                frame = spec.run(executor=client, **run)
    if out.suffix == ".parquet":
        _write_whole("--out", out, lambda tmp: frame.to_parquet(tmp, index=False))
    else:
        _write_whole("--out", out, lambda tmp: frame.to_csv(tmp, index=False, float_format="%.17g"))
    failed = int(frame["error"].notna().sum())
    print(f"{len(frame)} runs, {failed} failed; wrote {out}", file=sys.stderr)
    if plotting:
        done: list[bool] = []

        def draw(tmp: Path) -> None:
            if len(grid) == 2:
                from encoder_ctrl.sweeps import heat_map

                ax = heat_map(frame, grid[0], grid[1], spec.metric, log=args.log_scale)
                ax.figure.savefig(tmp, dpi=120)
                done.append(True)
            else:
                done.append(plot_sweep(frame, grid, spec.metric, tmp))

        try:
            _write_whole("--out (the plot)", plot, draw)
        except ValueError as e:
            raise CliError(f"--log-scale: {e}") from None
        if done and done[0]:
            print(f"  {spec.metric} plotted in {plot}", file=sys.stderr)
    elif no_plot:
        print(
            f"  no plot: {no_plot} (the table has every run; "
            "encoder_ctrl.sweeps.heat_map draws any two fields of it)",
            file=sys.stderr,
        )
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from encoder_ctrl.comparison import compare

    if args.log:
        missing = [
            opt
            for opt, value in (
                ("--column", args.column),
                ("--period", args.period),
                ("--pulses-per-rev", args.pulses_per_rev),
            )
            if value is None
        ]
        if args.config is not None:  # the configuration's encoder and period stand in
            missing = [m for m in missing if m == "--column"]
        if missing:
            raise CliError(f"--log needs {', '.join(missing)}")
    elif args.wrap_bits is not None:
        raise CliError("--wrap-bits goes with --log")
    from encoder_ctrl.comparison.catalog import parse_estimators

    try:
        parse_estimators(args.estimators)
    except (ValueError, TypeError) as e:
        raise CliError(f"--estimators: {str(e).removeprefix('compare: ')}") from None
    if args.period is not None and not (math.isfinite(args.period) and 0 < args.period <= 1e4):
        raise CliError(f"--period: must be a finite number in (0, 1e4] s, got {args.period:g}")
    if args.pulses_per_rev is not None:
        _int64("--pulses-per-rev", args.pulses_per_rev)
        try:
            Encoder(args.pulses_per_rev)
        except (ValueError, OverflowError) as e:
            raise CliError(f"--pulses-per-rev: {e}") from None
    if args.out == "":
        raise CliError("--out: expected a directory name, got ''")
    config = None
    if args.config is not None:
        from encoder_ctrl.config import SimConfig

        try:
            config = SimConfig.from_toml(args.config)
        except (ValueError, TypeError, KeyError) as e:
            raise CliError(f"--config: {e}") from None
    if args.max_delay is not None and not (
        math.isfinite(args.max_delay) and 0 < args.max_delay <= 10
    ):
        raise CliError(f"--max-delay: must be a finite number in (0, 10] s, got {args.max_delay:g}")
    compare(
        args.out,
        motion=args.motion,
        logs=args.log or (),
        column=args.column,
        period=args.period,
        pulses_per_rev=args.pulses_per_rev,
        estimators=args.estimators,
        quick=args.quick,
        progress=not args.no_progress,
        config=config,
        max_delay=args.max_delay,
        wrap_bits=args.wrap_bits,
    )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="encoder-ctrl",
        description="Velocity estimation from encoder counts (Liu, Goldenberg & Zhang 2004).",
    )
    from encoder_ctrl import __version__

    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "estimate",
        help="estimate velocity from a CSV log of encoder counts",
        # The estimator's settings are required, one way or the other
        # (argparse's own usage would show them all as optional).
        usage=(
            "%(prog)s LOG.csv --column NAME --period T --pulses-per-rev N\n"
            "       ((--rel-accuracy r | --min-pulses s) --max-steps m |\n"
            "        --min-speed V --max-delay S)\n"
            "       [--wrap-bits {8,16,32}] [-o OUT.csv]"
        ),
        description=(
            "Read a CSV log of encoder counts and write time, count, velocity, window, bound "
            "(the adaptive backward difference of the paper's section 2; docs/method.rst)."
        ),
    )
    p.add_argument("log", metavar="LOG.csv", help="CSV log with a header row of column names")
    p.add_argument("--column", required=True, help="name of the column holding the counts")
    p.add_argument("--period", type=float, required=True, help="sampling period T [s]")
    p.add_argument(
        "--pulses-per-rev", type=int, required=True, help="encoder counts per revolution N"
    )
    acc = p.add_mutually_exclusive_group()
    acc.add_argument(
        "--rel-accuracy",
        type=float,
        help="wanted relative accuracy r, a fraction in (0, 1] (0.02 = 2 %%); s = ceil(2/r)",
    )
    acc.add_argument("--min-pulses", type=int, help="pulse threshold s >= 1")
    p.add_argument("--max-steps", type=int, help="largest window m [samples]")
    p.add_argument(
        "--min-speed",
        type=float,
        help="with --max-delay: choose s and m (suggest_estimator) so that the relative bound "
        "holds from this speed [rad/s] up",
    )
    p.add_argument(
        "--max-delay",
        type=float,
        help="with --min-speed: the largest acceptable lag of the estimate [s]",
    )
    p.add_argument(
        "--wrap-bits",
        type=int,
        choices=[8, 16, 32],
        help="unwrap counts of a wrapping hardware counter of this width first",
    )
    p.add_argument("-o", "--output", help="output CSV (default: standard output)")
    p.set_defaults(func=_cmd_estimate)

    from encoder_ctrl.identify.cli import add_identify_parser

    add_identify_parser(sub, _cmd_identify)

    r = sub.add_parser(
        "reproduce",
        help="reproduce the paper's experiments in simulation (figures, report, verdicts)",
        description=(
            "Run section 4 of the paper in simulation on the built-in paper preset; write "
            "figures, report.md and metrics.json into --out and print a summary."
        ),
    )
    r.add_argument("--out", default="reproduction", help="output directory (default: %(default)s)")
    r.add_argument("--quick", action="store_true", help="shorter runs through the same code")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.set_defaults(func=_cmd_reproduce)

    w = sub.add_parser(
        "sweep",
        help="run many closed-loop configurations (a grid or a random design) in parallel",
        description=(
            "Run the sweep of SWEEP.toml (a base configuration and a grid, samples or design) "
            "on every core, or on a Dask cluster; write one row per run and, for a grid of one "
            "or two fields, a line plot or heat map of the chosen metric beside it (.png)."
        ),
    )
    w.add_argument(
        "sweep", metavar="SWEEP.toml", help="the sweep: base, grid/samples/design, seeds"
    )
    w.add_argument("--out", default="results.csv", help="results.csv or .parquet (%(default)s)")
    w.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://HOST:PORT)")
    w.add_argument("--workers", type=int, help="start a local Dask cluster of N worker processes")
    w.add_argument("--threads", type=int, help="threads of the in-process pool (default: all)")
    w.add_argument("--no-progress", action="store_true", help="no progress bar")
    w.add_argument("--no-plot", action="store_true", help="no plot of the grid")
    w.add_argument(
        "--log-scale",
        action="store_true",
        help="a logarithmic colour scale on the heat map of a two-field grid",
    )
    w.set_defaults(func=_cmd_sweep)
    from encoder_ctrl.comparison.catalog import NAMES
    from encoder_ctrl.comparison.motions import MOTIONS

    c = sub.add_parser(
        "compare",
        help="the velocity estimators side by side, tuned fairly (tables and figures)",
        description=(
            "Compare the estimators (the paper's backward difference, FOAW, the Kalman filter, "
            "the tracking loop, the drive's differentiator, fixed window, Euler): open loop on "
            "known motions with the delay, residual and noise of docs/method.rst, noise against "
            "delay over each "
            "knob (Pareto), the paper's closed loop, frequency responses; or, with --log, on "
            "real logs against a smoothed reference (no truth). Writes compare.md, "
            "compare.json and figures into --out."
        ),
    )
    source = c.add_mutually_exclusive_group()
    source.add_argument(
        "--motion", choices=MOTIONS, help="only this known motion in the open-loop table"
    )
    source.add_argument(
        "--log",
        action="append",
        metavar="FILE.csv",
        help="compare on this CSV log of counts instead (repeatable; no truth)",
    )
    c.add_argument("--column", help="the log's column of counts")
    c.add_argument(
        "--wrap-bits",
        type=int,
        choices=[8, 16, 32],
        help="with --log: unwrap counts of a wrapping hardware counter of this width first",
    )
    c.add_argument("--period", type=float, help="the log's sampling period T [s]")
    c.add_argument("--pulses-per-rev", type=int, help="the log's counts per revolution N")
    c.add_argument(
        "--estimators",
        help=f"comma-separated subset of {','.join(NAMES)} (default: all)",
    )
    c.add_argument(
        "--config",
        metavar="FILE.toml",
        help="compare on this joint (a SimConfig TOML): motions scaled to its encoder, period "
        "and torque limit, its closed loop; with --log, its encoder and period",
    )
    c.add_argument(
        "--max-delay",
        type=float,
        help="delay budget [s] for each estimator's tuning (default 0.02; logs: 2 samples or "
        "0.002, whichever is longer)",
    )
    c.add_argument("--out", default="comparison", help="output directory (default: %(default)s)")
    c.add_argument("--quick", action="store_true", help="shorter motions, thinner sweeps")
    c.add_argument("--no-progress", action="store_true", help="no progress bar")
    c.set_defaults(func=_cmd_compare)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``encoder-ctrl``; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (CliError, ValueError, TypeError, OverflowError, RuntimeError) as e:
        parser.exit(2, f"encoder-ctrl: error: {e}\n")
    except OSError as e:  # a file the command reads or writes, not named by it
        where = f" {str(e.filename)!r}" if e.filename is not None else ""
        parser.exit(2, f"encoder-ctrl: error: cannot access{where}: {_reason(e)}\n")
    except MemoryError as e:
        parser.exit(2, f"encoder-ctrl: error: out of memory{f': {e}' if str(e) else ''}\n")
    except KeyboardInterrupt:
        parser.exit(130, "encoder-ctrl: interrupted\n")
    return 2  # unreachable: parser.exit raises SystemExit


if __name__ == "__main__":
    sys.exit(main())
