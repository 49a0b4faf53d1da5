"""Command line: ``encoder-ctrl reproduce``, ``compare`` and ``estimate``.

``reproduce`` runs the paper's experiments in simulation (see
:mod:`encoder_ctrl.reproduce`); ``compare`` puts the estimators side by side
(see :mod:`encoder_ctrl.compare`). ``estimate LOG.csv ...`` reads a CSV log of
encoder counts, estimates velocity with the paper's backward difference, and
writes ``time, count, velocity, window, bound`` as CSV. All numeric work runs
in the Rust core; this module parses arguments and files.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

import numpy as np
import numpy.typing as npt

from encoder_ctrl.encoder import Encoder, unwrap_counts
from encoder_ctrl.estimators import BackwardDifference, Estimates

__all__ = ["main", "read_counts"]


class CliError(Exception):
    """A user error reported as ``encoder-ctrl: error: ...`` with exit code 2."""


def read_counts(path: str | Path, column: str) -> npt.NDArray[np.int64]:
    """Read one integer column of a CSV log (header row of names, comma separated).

    Whitespace around names and values is ignored. Raises ``ValueError`` for a
    missing file or column, or a column that does not hold integers.
    """
    path = Path(path)
    try:
        with path.open() as f:
            header = f.readline()
    except OSError as e:
        raise ValueError(f"read_counts: cannot read log {str(path)!r}: {e.strerror}") from None
    names = [name.strip() for name in header.strip().split(",")]
    if column not in names:
        raise ValueError(
            f"read_counts: column must be one of the log's columns {names}, got {column!r}"
        )
    try:
        data = np.loadtxt(
            path, delimiter=",", skiprows=1, usecols=names.index(column), dtype=np.int64, ndmin=1
        )
    except ValueError as e:
        raise ValueError(
            f"read_counts: column {column!r} of {str(path)!r} must hold integer counts: {e}"
        ) from None
    return np.ascontiguousarray(data, dtype=np.int64)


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


def _cmd_estimate(args: argparse.Namespace) -> int:
    try:  # the core checks N; the message names the option
        resolution = Encoder(args.pulses_per_rev).resolution
    except (ValueError, OverflowError) as e:
        raise CliError(f"--pulses-per-rev: {e}") from None
    counts = read_counts(args.log, args.column)
    if args.wrap_bits is not None:
        counts = unwrap_counts(counts, args.wrap_bits)
    estimator = BackwardDifference(
        resolution,
        args.period,
        rel_accuracy=args.rel_accuracy,
        min_pulses=args.min_pulses,
        max_steps=args.max_steps,
    )
    est = estimator.process(counts)
    if args.output is None or args.output == "-":
        _write_csv(sys.stdout, args.period, counts, est)
    else:
        with open(args.output, "w", newline="") as f:
            _write_csv(f, args.period, counts, est)
    print(_summary(counts, est, estimator), file=sys.stderr)
    if args.output not in (None, "-"):
        print(f"  wrote {args.output}", file=sys.stderr)
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from encoder_ctrl.reproduce import reproduce

    reproduce(args.out, quick=args.quick, progress=not args.no_progress)
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from encoder_ctrl.compare import compare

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
        if missing:
            raise CliError(f"--log needs {', '.join(missing)}")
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
    )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="encoder-ctrl",
        description="Velocity estimation from encoder counts (Liu, Goldenberg & Zhang 2004).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "estimate",
        help="estimate velocity from a CSV log of encoder counts",
        description=(
            "Read a CSV log of encoder counts and write time, count, velocity, window, bound "
            "(the adaptive backward difference of the paper, SPEC section 6)."
        ),
    )
    p.add_argument("log", metavar="LOG.csv", help="CSV log with a header row of column names")
    p.add_argument("--column", required=True, help="name of the column holding the counts")
    p.add_argument("--period", type=float, required=True, help="sampling period T [s]")
    p.add_argument(
        "--pulses-per-rev", type=int, required=True, help="encoder counts per revolution N"
    )
    acc = p.add_mutually_exclusive_group(required=True)
    acc.add_argument(
        "--rel-accuracy", type=float, help="wanted relative accuracy r in (0, 2]; s = ceil(2/r)"
    )
    acc.add_argument("--min-pulses", type=int, help="pulse threshold s >= 1")
    p.add_argument("--max-steps", type=int, required=True, help="largest window m [samples]")
    p.add_argument(
        "--wrap-bits",
        type=int,
        choices=[8, 16, 32],
        help="unwrap counts of a wrapping hardware counter of this width first",
    )
    p.add_argument("-o", "--output", help="output CSV (default: standard output)")
    p.set_defaults(func=_cmd_estimate)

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

    from encoder_ctrl.compare.catalog import NAMES
    from encoder_ctrl.compare.motions import MOTIONS

    c = sub.add_parser(
        "compare",
        help="the velocity estimators side by side, tuned fairly (tables and figures)",
        description=(
            "Compare the estimators (the paper's backward difference, FOAW, the Kalman filter, "
            "the tracking loop, the drive's differentiator, fixed window, Euler): open loop on "
            "known motions with the SPEC section 8 measures, noise against delay over each "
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
    c.add_argument("--period", type=float, help="the log's sampling period T [s]")
    c.add_argument("--pulses-per-rev", type=int, help="the log's counts per revolution N")
    c.add_argument(
        "--estimators",
        help=f"comma-separated subset of {','.join(NAMES)} (default: all)",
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
    except (CliError, ValueError, TypeError) as e:
        parser.exit(2, f"encoder-ctrl: error: {e}\n")
    return 2  # unreachable: parser.exit raises SystemExit


if __name__ == "__main__":
    sys.exit(main())
