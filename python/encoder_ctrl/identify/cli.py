"""``encoder-ctrl identify``: the subcommand's parser and its work.

``encoder-ctrl identify LOG.csv (--velocity COL | --counts COL --pulses-per-rev N
--period T) --torque COL [--out DIR]`` fits the friction map to a log of the
user's own joint (counts become velocity through the paper's backward
difference); ``encoder-ctrl identify --simulate [--config FILE]`` runs the
identification experiments on the simulated joint. Both write
``nominal.toml``, ``stribeck.png`` and ``report.txt`` into ``--out`` and print
the report.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from typing import Any

__all__ = ["add_identify_parser", "run_identify"]


def add_identify_parser(sub: Any, func: Any) -> None:
    """Add the ``identify`` subcommand to ``sub`` (an argparse subparsers object)."""
    from encoder_ctrl.preset import PAPER

    p = sub.add_parser(
        "identify",
        help="identify the joint's friction and inertia (nominal parameters for the controller)",
        description=(
            "Fit tau(v) = B v + (Fc + Fs exp(-Ft v^2)) sgn(v) to a log of velocity (or encoder "
            "counts) and torque, or run the identification experiments on the simulated joint "
            "(--simulate). Writes nominal.toml (loadable by SimConfig), stribeck.png and "
            "report.txt into --out."
        ),
    )
    p.add_argument("log", nargs="?", metavar="LOG.csv", help="CSV log with a header row")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--velocity", metavar="COL", help="column of velocities [rad/s]")
    src.add_argument("--counts", metavar="COL", help="column of encoder counts (integers)")
    p.add_argument("--torque", metavar="COL", help="column of torques [N m]")
    p.add_argument("--pulses-per-rev", type=int, help="encoder counts per revolution N")
    p.add_argument("--period", type=float, help="sampling period T [s]")
    p.add_argument(
        "--min-pulses",
        type=int,
        default=PAPER["min_pulses"],
        help="backward difference: pulse threshold s (default %(default)s)",
    )
    p.add_argument(
        "--max-steps",
        type=int,
        default=PAPER["max_steps"],
        help="backward difference: largest window m (default %(default)s)",
    )
    p.add_argument(
        "--simulate", action="store_true", help="run the experiments on the simulated joint"
    )
    p.add_argument("--config", metavar="FILE", help="with --simulate: a SimConfig TOML file")
    p.add_argument("--quick", action="store_true", help="with --simulate: shorter experiments")
    p.add_argument(
        "--out", default="identification", help="output directory (default: %(default)s)"
    )
    p.set_defaults(func=func)


def _from_log(args: argparse.Namespace, error: type[Exception]) -> Any:
    from encoder_ctrl.identify.result import from_samples
    from encoder_ctrl.logs import read_counts, read_float_columns

    if args.torque is None:
        raise error("identify LOG.csv: --torque COL is required")
    if args.velocity is None and args.counts is None:
        raise error(
            "identify LOG.csv: give --velocity COL, or --counts COL with "
            "--pulses-per-rev N and --period T"
        )
    column = args.velocity if args.velocity is not None else args.counts
    if column == args.torque:
        option = "--velocity" if args.velocity is not None else "--counts"
        raise error(f"identify: {option} and --torque name the same column {column!r}")
    if args.velocity is not None:
        cols = read_float_columns(args.log, [args.velocity, args.torque])
        velocity, torque = cols[args.velocity], cols[args.torque]
    else:
        if args.pulses_per_rev is None or args.period is None:
            raise error("identify --counts: --pulses-per-rev N and --period T are required")
        from encoder_ctrl import _core
        from encoder_ctrl.encoder import Encoder
        from encoder_ctrl.estimators import BackwardDifference

        try:
            resolution = Encoder(args.pulses_per_rev).resolution
        except (ValueError, OverflowError) as e:
            raise error(f"--pulses-per-rev: {e}") from None
        options = {"period": "--period", "min_pulses": "--min-pulses", "max_steps": "--max-steps"}
        try:
            est = BackwardDifference(
                resolution, args.period, min_pulses=args.min_pulses, max_steps=args.max_steps
            )
        except (ValueError, TypeError, OverflowError) as e:
            parameter = (
                getattr(e, "parameter", None) if isinstance(e, _core.ParameterError) else None
            )
            named = options.get(parameter) if parameter is not None else None
            raise error(f"{named}: {e}" if named else str(e)) from None
        counts = read_counts(args.log, args.counts)
        torque = read_float_columns(args.log, [args.torque])[args.torque]
        velocity = est.process(counts).velocity
    return from_samples(velocity, torque)


def _check_out(out: str, error: type[Exception]) -> None:
    """Refuse, before any work, an ``--out`` that cannot be the output directory."""
    import os
    from pathlib import Path

    if out == "":
        raise error("--out: expected a directory name, got ''")
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise error(f"--out: {out!r} exists and is not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise error(f"--out: cannot create the directory {out!r}: {e.strerror or e}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise error(f"--out: cannot write into {out!r}: permission denied")


def run_identify(args: argparse.Namespace, error: type[Exception]) -> int:
    """Run ``encoder-ctrl identify``; user errors are raised as ``error``."""
    if args.simulate == (args.log is not None):
        raise error("identify: give a LOG.csv or --simulate (exactly one)")
    if (args.config is not None or args.quick) and not args.simulate:
        raise error("identify: --config and --quick go with --simulate")
    _check_out(args.out, error)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if args.simulate:
            from encoder_ctrl.config import SimConfig
            from encoder_ctrl.identify.experiments import run_experiments

            config = SimConfig.paper() if args.config is None else SimConfig.from_toml(args.config)
            ident = run_experiments(config, quick=args.quick).fit()
        else:
            ident = _from_log(args, error)
    try:
        paths = ident.write(args.out)
    except OSError as e:
        where = e.filename if e.filename is not None else args.out
        raise error(
            f"--out: cannot write {str(where)!r}: {e.strerror or e}; nothing was written"
        ) from None
    report = ident.report()
    print(report, end="")
    shown = set()
    for w in caught:
        msg = str(w.message)
        if msg.split(": ", 1)[-1] not in report and msg not in shown:
            shown.add(msg)
            print(f"warning: {msg}", file=sys.stderr)
    print(f"wrote {', '.join(str(p) for p in paths)}", file=sys.stderr)
    return 0
