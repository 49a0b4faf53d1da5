"""``encoder-ctrl identify``: the subcommand's parser and its work.

``encoder-ctrl identify LOG.csv (--velocity COL | --counts COL --pulses-per-rev N
--period T [--wrap-bits B]) --torque COL [--standstill V] [--breakaway TAU,...]
[--out DIR]`` fits
the friction map to a log of the user's own joint (counts become velocity
through the paper's backward difference; a log of a wrapping counter is
refused unless ``--wrap-bits`` unwraps it); ``encoder-ctrl identify
--simulate [--config FILE] [--speeds V,V,... | --min-speed V --max-speed V]``
runs the identification experiments on the simulated joint. Both write
``nominal.toml``, ``stribeck.png`` and ``report.txt`` into ``--out`` and print
the report.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from typing import Any

import numpy as np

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
        "--wrap-bits",
        type=int,
        choices=[8, 16, 32],
        help="with --counts: unwrap counts of a wrapping hardware counter of this width first",
    )
    p.add_argument(
        "--standstill",
        type=float,
        metavar="V",
        help="velocity threshold [rad/s]: samples with |v| <= V are standstill, left out "
        "(default: 5 times the velocity noise of the log; 0 for a noiseless one)",
    )
    p.add_argument(
        "--breakaway",
        metavar="TAU,TAU,...",
        help="with a LOG.csv: measured breakaway torques [N m], signed by direction, "
        "comma-separated: fitted as the friction map's limit at v -> 0 (they pin the "
        "static friction and the Stribeck decay a log of sliding alone leaves open)",
    )
    p.add_argument(
        "--simulate", action="store_true", help="run the experiments on the simulated joint"
    )
    p.add_argument("--config", metavar="FILE", help="with --simulate: a SimConfig TOML file")
    p.add_argument(
        "--quick",
        action="store_true",
        help="with --simulate: shorter experiments: 8 speeds (not --n-speeds), 0.3 s averages "
        "(so the slowest default speed, 25 counts per average, is 3.3 times the full run's) "
        "and 1 s ripple scans",
    )
    p.add_argument(
        "--speeds",
        metavar="V,V,...",
        help="with --simulate: the constant speeds [rad/s], comma-separated (each both ways; "
        "default: log-spaced from --min-speed to --max-speed)",
    )
    p.add_argument(
        "--min-speed",
        type=float,
        metavar="V",
        help="with --simulate: slowest default speed [rad/s] (default: 25 encoder counts "
        "over one averaging time, 1 s or 0.3 s with --quick)",
    )
    p.add_argument(
        "--max-speed",
        type=float,
        metavar="V",
        help="with --simulate: fastest default speed [rad/s] (default: the speed a constant "
        "torque of half the controller's torque limit reaches in 3 s, or of 3 times the "
        "torque at which the joint first moves without a limit; at most a quarter turn per "
        "sample)",
    )
    p.add_argument(
        "--n-speeds",
        type=int,
        default=12,
        metavar="K",
        help="with --simulate: number of default speeds (default %(default)s)",
    )
    p.add_argument(
        "--out", default="identification", help="output directory (default: %(default)s)"
    )
    p.set_defaults(func=func)


def _from_log(args: argparse.Namespace, error: type[Exception]) -> Any:
    from encoder_ctrl.identify.result import from_samples
    from encoder_ctrl.logs import read_float_columns, read_unwrapped_counts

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
        try:
            counts = read_unwrapped_counts(
                args.log, args.counts, args.wrap_bits, where=f"identify --counts: {args.log}"
            )
        except ValueError as e:
            raise error(str(e)) from None
        torque = read_float_columns(args.log, [args.torque])[args.torque]
        velocity = est.process(counts).velocity
    if args.standstill is not None and not (np.isfinite(args.standstill) and args.standstill >= 0):
        raise error(f"--standstill: expected a finite speed >= 0 rad/s, got {args.standstill}")
    breakaway = _breakaway(args.breakaway, error)
    try:
        return from_samples(velocity, torque, standstill=args.standstill, breakaway=breakaway)
    except ValueError as e:
        if breakaway is not None and "breakaway" in str(e):
            raise error(f"--breakaway: {e}") from None
        raise


def _breakaway(text: str | None, error: type[Exception]) -> Any:
    """``--breakaway TAU,TAU,...`` as an array [N m], or None."""
    if text is None:
        return None
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise error(f"--breakaway: expected comma-separated torques in N m, got {text!r}") from None
    if not values:
        raise error("--breakaway: expected at least one torque in N m, got none")
    bad = [v for v in values if not (np.isfinite(v) and v != 0.0)]
    if bad:
        raise error(
            f"--breakaway: each torque must be a finite nonzero number [N m], signed by "
            f"direction, got {bad[0]!r}"
        )
    return np.array(values)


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


_OPTIONS = {
    "speeds": "--speeds",
    "min_speed": "--min-speed",
    "max_speed": "--max-speed",
    "n_speeds": "--n-speeds",
}


def _option_named(message: str) -> str:
    """``message`` of ``run_experiments`` with the CLI option it is about in front."""
    for name, option in _OPTIONS.items():
        if f"run_experiments: {name} " in message:
            return f"{option}: {message}"
    return message


def _speeds(args: argparse.Namespace, error: type[Exception]) -> Any:
    if args.speeds is None:
        return None
    if args.min_speed is not None or args.max_speed is not None:
        raise error("identify: give --speeds, or --min-speed/--max-speed, not both")
    try:
        values = [float(x) for x in args.speeds.split(",") if x.strip()]
    except ValueError:
        raise error(
            f"--speeds: expected comma-separated speeds in rad/s, got {args.speeds!r}"
        ) from None
    if not values:
        raise error("--speeds: expected at least one speed in rad/s, got none")
    return np.array(values)


def run_identify(args: argparse.Namespace, error: type[Exception]) -> int:
    """Run ``encoder-ctrl identify``; user errors are raised as ``error``."""
    if args.simulate == (args.log is not None):
        raise error("identify: give a LOG.csv or --simulate (exactly one)")
    sim_only = {
        "--config": args.config is not None,
        "--quick": args.quick,
        "--speeds": args.speeds is not None,
        "--min-speed": args.min_speed is not None,
        "--max-speed": args.max_speed is not None,
    }
    if not args.simulate and any(sim_only.values()):
        given = ", ".join(k for k, v in sim_only.items() if v)
        raise error(f"identify: {given} go with --simulate")
    if args.simulate and (
        args.wrap_bits is not None or args.standstill is not None or args.breakaway is not None
    ):
        raise error("identify: --wrap-bits, --standstill and --breakaway go with a LOG.csv")
    if args.wrap_bits is not None and args.counts is None:
        raise error("identify: --wrap-bits goes with --counts")
    speeds = _speeds(args, error) if args.simulate else None
    _check_out(args.out, error)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if args.simulate:
            from encoder_ctrl.config import SimConfig
            from encoder_ctrl.identify.experiments import run_experiments

            config = SimConfig.paper() if args.config is None else SimConfig.from_toml(args.config)
            try:
                data = run_experiments(
                    config,
                    quick=args.quick,
                    speeds=speeds,
                    min_speed=args.min_speed,
                    max_speed=args.max_speed,
                    n_speeds=args.n_speeds,
                )
                ident = data.fit()
            except (ValueError, TypeError) as e:
                raise error(_option_named(str(e))) from None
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
