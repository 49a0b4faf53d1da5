"""The mutation score of a cargo-mutants run, with the argued equivalents set aside.

Usage: ``python scripts/mutants_score.py DIR/mutants.out [more.out ...] [--seconds S]``
(several outputs, e.g. the shards of a full run, are added up; a mutant in
more than one, e.g. a survivor tested again after a new test, counts with
its last outcome).

A mutant is *killed* when the tests fail (or time out) with it in place,
*missed* when they pass, *unviable* when it does not build (not counted).
``scripts/mutants-equivalent.txt`` lists the missed ones that change no
behaviour, one per line as ``FILE: DESCRIPTION -- WHY`` (the position
``FILE:LINE:COL:`` may be left out, then the line matches that mutation
wherever it sits in the file). The score is killed / (killed + missed -
equivalent), per file and in all; the survivors are printed in full.
Exits 1 when an equivalence line has no argument after ``--``.

With ``--current LIST`` (the names ``cargo mutants --list`` gives for the
source as it is now) outcomes of names no longer listed are dropped as
stale (the code moved or changed since), and listed names without an
outcome are counted as *untested*; ``--pending FILE`` writes the untested
and the missed (not equivalent) names, one per line, for
``scripts/mutants.sh --names FILE``. A score over the whole source is
complete when nothing is untested.
"""

from __future__ import annotations

import argparse
import collections
import json
import re
import sys
from pathlib import Path

EQUIVALENT = Path(__file__).with_name("mutants-equivalent.txt")
POSITION = re.compile(r"^(?P<file>[^:]+):\d+:\d+: (?P<what>.*)$")


def equivalents(path: Path) -> set[str]:
    out: set[str] = set()
    if not path.exists():
        return out
    for number, raw in enumerate(path.read_text().splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        name, sep, why = line.partition(" -- ")
        if not sep or not why.strip():
            sys.exit(f"{path}:{number}: an equivalent mutant needs its argument after ' -- '")
        out.add(name.strip())
    return out


def unplaced(name: str) -> str:
    """The mutant's name without its line and column."""
    m = POSITION.match(name)
    return f"{m['file']}: {m['what']}" if m else name


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("outputs", nargs="+", type=Path)
    parser.add_argument("--seconds", type=float, default=None)
    parser.add_argument("--current", type=Path, default=None)
    parser.add_argument("--pending", type=Path, default=None)
    args = parser.parse_args()
    if args.current is not None and not args.current.is_file():
        parser.error(f"--current: no file {args.current}")
    for out in args.outputs:
        if not (out / "outcomes.json").is_file():
            parser.error(f"outputs: no file {out / 'outcomes.json'}")
    equal = equivalents(EQUIVALENT)
    last: dict[str, tuple[str, str]] = {}  # name -> (file, outcome), the last run's
    for out in args.outputs:
        data = json.loads((out / "outcomes.json").read_text())
        for outcome in data["outcomes"]:
            scenario = outcome["scenario"]
            if not isinstance(scenario, dict):  # the baseline
                continue
            mutant = scenario["Mutant"]
            last[mutant["name"]] = (mutant["file"], outcome["summary"])
    untested: list[str] = []
    if args.current is not None:
        current = [n.strip() for n in args.current.read_text().splitlines() if n.strip()]
        listed = set(current)
        last = {name: v for name, v in last.items() if name in listed}
        untested = [n for n in current if n not in last]
    counts: dict[str, collections.Counter[str]] = collections.defaultdict(collections.Counter)
    survivors: list[str] = []
    for name, (file, summary) in last.items():
        kind = {
            "CaughtMutant": "killed",
            "Timeout": "killed",
            "MissedMutant": "missed",
            "Unviable": "unviable",
        }.get(summary, "other")
        if kind == "missed" and (name in equal or unplaced(name) in equal):
            kind = "equivalent"
        counts[file][kind] += 1
        if kind == "missed":
            survivors.append(name)
    total: collections.Counter[str] = collections.Counter()
    print(f"{'file':44} {'killed':>6} {'missed':>6} {'equiv':>5} {'unviable':>8} {'score':>7}")
    for file in sorted(counts):
        c = counts[file]
        total.update(c)
        print(
            f"{file:44} {c['killed']:6} {c['missed']:6} {c['equivalent']:5} {c['unviable']:8}"
            f" {score(c):>7}"
        )
    print(
        f"{'all':44} {total['killed']:6} {total['missed']:6} {total['equivalent']:5}"
        f" {total['unviable']:8} {score(total):>7}"
    )
    if total["other"]:
        print(f"{total['other']} mutants had another outcome (see the logs)")
    if args.seconds is not None:
        tested = sum(total.values())
        each = args.seconds / max(tested, 1)
        print(f"{tested} mutants in {args.seconds:.0f} s ({each:.1f} s each)")
    if args.current is not None:
        print(f"{len(untested)} of the {len(last) + len(untested)} current mutants untested")
    if args.pending is not None:
        args.pending.write_text("".join(f"{n}\n" for n in untested + survivors))
    if survivors:
        print("\nmissed (kill each with a test, or argue it in scripts/mutants-equivalent.txt):")
        for name in survivors:
            print(f"  {name}")


def score(c: collections.Counter[str]) -> str:
    judged = c["killed"] + c["missed"]
    return f"{100 * c['killed'] / judged:.1f}%" if judged else "-"


if __name__ == "__main__":
    main()
