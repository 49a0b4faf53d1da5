"""scripts/mutants_score.py: the score of cargo-mutants outputs, equivalents aside."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).parents[1] / "scripts" / "mutants_score.py"


def outcomes(directory: Path, results: list[tuple[str, str]]) -> Path:
    """A mutants.out with these (name, summary) outcomes after a baseline."""
    out = directory / "mutants.out"
    out.mkdir(parents=True)
    records: list[dict[str, object]] = [{"scenario": "Baseline", "summary": "Success"}]
    for name, summary in results:
        file = name.split(":")[0]
        records.append({"scenario": {"Mutant": {"name": name, "file": file}}, "summary": summary})
    (out / "outcomes.json").write_text(json.dumps({"outcomes": records}))
    return out


def score(
    *outputs: Path, equivalent: str | None = None, tmp: Path, extra: tuple[str, ...] = ()
) -> subprocess.CompletedProcess[str]:
    script = SCRIPT
    if equivalent is not None:  # a copy of the script beside its own equivalents list
        script = tmp / "mutants_score.py"
        script.write_text(SCRIPT.read_text())
        (tmp / "mutants-equivalent.txt").write_text(equivalent)
    return subprocess.run(
        [sys.executable, str(script), *map(str, outputs), *extra], capture_output=True, text=True
    )


def test_score_counts_killed_over_judged_and_lists_survivors(tmp_path: Path) -> None:
    out = outcomes(
        tmp_path / "a",
        [
            ("src/a.rs:1:1: replace f with 0", "CaughtMutant"),
            ("src/a.rs:2:1: replace + with -", "MissedMutant"),
            ("src/a.rs:3:1: replace g with ()", "Timeout"),
            ("src/b.rs:1:1: replace h with 1", "Unviable"),
            ("src/b.rs:2:1: replace < with <=", "CaughtMutant"),
        ],
    )
    run = score(out, tmp=tmp_path)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[1].split() == ["src/a.rs", "2", "1", "0", "0", "66.7%"]
    assert lines[2].split() == ["src/b.rs", "1", "0", "0", "1", "100.0%"]
    assert lines[3].split() == ["all", "3", "1", "0", "1", "75.0%"]
    assert "  src/a.rs:2:1: replace + with -" in lines


def test_equivalents_are_set_aside_with_or_without_their_position(tmp_path: Path) -> None:
    out = outcomes(
        tmp_path / "a",
        [
            ("src/a.rs:1:1: replace f with 0", "CaughtMutant"),
            ("src/a.rs:2:5: replace + with -", "MissedMutant"),
            ("src/a.rs:9:5: replace * with /", "MissedMutant"),
            ("src/a.rs:7:5: replace * with /", "MissedMutant"),
        ],
    )
    equivalent = (
        "# comment\n"
        "src/a.rs: replace + with - -- x + 0 either way\n"
        "src/a.rs:9:5: replace * with / -- times 1\n"
    )
    run = score(out, equivalent=equivalent, tmp=tmp_path)
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines()[-1] == "  src/a.rs:7:5: replace * with /"
    assert "50.0%" in run.stdout.splitlines()[1]
    # An equivalence without its argument is refused.
    bad = score(out, equivalent="src/a.rs: replace + with -\n", tmp=tmp_path)
    assert bad.returncode == 1 and "needs its argument" in bad.stderr


def test_a_mutant_tested_again_counts_with_its_last_outcome(tmp_path: Path) -> None:
    name = "src/a.rs:2:1: replace + with -"
    first = outcomes(tmp_path / "first", [(name, "MissedMutant")])
    again = outcomes(tmp_path / "again", [(name, "CaughtMutant")])
    run = score(first, again, tmp=tmp_path)
    assert run.stdout.splitlines()[2].split() == ["all", "1", "0", "0", "0", "100.0%"]
    assert "missed (kill" not in run.stdout


def test_current_names_drop_stale_outcomes_and_count_the_untested(tmp_path: Path) -> None:
    out = outcomes(
        tmp_path / "a",
        [
            ("src/a.rs:1:1: replace f with 0", "CaughtMutant"),
            ("src/a.rs:2:1: replace + with -", "MissedMutant"),  # the line moved since
            ("src/a.rs:3:1: replace g with ()", "MissedMutant"),
        ],
    )
    current = tmp_path / "current.txt"
    current.write_text(
        "src/a.rs:1:1: replace f with 0\n"
        "src/a.rs:3:1: replace g with ()\n"
        "src/a.rs:4:1: replace + with -\n"
    )
    pending = tmp_path / "pending.txt"
    run = score(out, tmp=tmp_path, extra=("--current", str(current), "--pending", str(pending)))
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[2].split() == ["all", "1", "1", "0", "0", "50.0%"]
    assert "1 of the 3 current mutants untested" in lines
    assert pending.read_text().splitlines() == [
        "src/a.rs:4:1: replace + with -",
        "src/a.rs:3:1: replace g with ()",
    ]


def test_missing_inputs_are_refused_by_name(tmp_path: Path) -> None:
    out = outcomes(tmp_path / "a", [("src/a.rs:1:1: replace f with 0", "CaughtMutant")])
    missing = tmp_path / "nothing.txt"
    run = score(out, tmp=tmp_path, extra=("--current", str(missing)))
    assert run.returncode == 2 and f"--current: no file {missing}" in run.stderr
    run = score(tmp_path / "b", tmp=tmp_path)
    assert run.returncode == 2 and "outputs: no file" in run.stderr
    assert "Traceback" not in run.stderr
