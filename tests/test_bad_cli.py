"""Bad input to the command line, its CSV logs and the TOML files: refused
with exit status 2 (or the right exception) and a message that names the
option, or the file, line and column; never a traceback, never a silently
dropped sample, never a half-written output presented as done.

The CLI runs in-process through ``encoder_ctrl.cli.main`` (a few cases in a
subprocess, for what only a real process shows: the exit status of the
installed command and writes to a full device).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from cli_common import argv_for, assert_refused, run_main
from encoder_ctrl import SimConfig, _core
from encoder_ctrl.cli import read_counts

# --------------------------------------------------------------------------
# CSV logs: each refused with the file, the line and (where one) the column.

BAD_LOGS: list[tuple[str, bytes, str, list[str]]] = [
    # (id, log text, --column, words of the message besides the file name)
    ("blank line", b"c\n0\n\n2\n3\n", "c", ["line 3", "blank line"]),
    ("blank line of spaces", b"t,c\n0,0\n  \t \n2,2\n", "c", ["line 3", "blank line"]),
    ("trailing blank line", b"c\n0\n1\n\n", "c", ["line 4", "blank line"]),
    ("blank CRLF line", b"c\r\n0\r\n\r\n1\r\n", "c", ["line 3", "blank line"]),
    ("comment line", b"c\n0\n# pause\n1\n", "c", ["line 3", "column 'c'", "'# pause'"]),
    ("comment in two columns", b"t,c\n0,0\n# x\n", "c", ["line 3", "column 'c'", "missing"]),
    ("trailing comment", b"c\n0\n1 # x\n", "c", ["line 3", "column 'c'", "'1 # x'"]),
    ("float value", b"t,count\n0,1\n1,2\n2,2.5\n", "count", ["line 4", "column 'count'", "'2.5'"]),
    ("float with zero fraction", b"c\n1.0\n", "c", ["line 2", "column 'c'", "'1.0'"]),
    ("exponent", b"c\n1e3\n", "c", ["line 2", "column 'c'", "'1e3'"]),
    ("hex", b"c\n0x10\n", "c", ["line 2", "column 'c'", "'0x10'"]),
    ("underscore", b"c\n1_000\n", "c", ["line 2", "column 'c'", "'1_000'"]),
    ("nan", b"c\n0\nnan\n", "c", ["line 3", "column 'c'", "'nan'"]),
    ("inf", b"c\ninf\n", "c", ["line 2", "column 'c'", "'inf'"]),
    ("word", b"c\n0\nabc\n", "c", ["line 3", "column 'c'", "'abc'"]),
    ("sign only", b"c\n-\n", "c", ["line 2", "column 'c'", "'-'"]),
    ("double sign", b"c\n--1\n", "c", ["line 2", "column 'c'", "'--1'"]),
    ("quoted value", b'c\n"3"\n', "c", ["line 2", "column 'c'", "'\"3\"'"]),
    ("space inside", b"c\n1 2\n", "c", ["line 2", "column 'c'", "'1 2'"]),
    ("semicolon separator", b"t;c\n0;1\n", "c", ["line 1", "got 'c'", "'t;c'"]),
    ("empty value", b"t,c\n0,\n", "c", ["line 2", "column 'c'", "empty value"]),
    ("empty value of spaces", b"t,c\n0,   \n", "c", ["line 2", "column 'c'", "empty value"]),
    ("missing value", b"t,c,d\n0,1,2\n1,2\n", "c", ["line 3", "column 'd'", "missing value"]),
    ("missing chosen value", b"t,c\n0,1\n5\n", "c", ["line 3", "column 'c'", "missing value"]),
    ("extra value", b"t,c\n0,1\n1,2,3\n", "c", ["line 3", "column 3", "extra value '3'"]),
    ("trailing comma", b"t,c\n0,1,\n", "c", ["line 2", "column 3", "extra value"]),
    ("too large", b"c\n9223372036854775808\n", "c", ["line 2", "column 'c'", "int64"]),
    ("too small", b"c\n0\n-9223372036854775809\n", "c", ["line 3", "column 'c'", "int64"]),
    ("huge", b"c\n" + b"9" * 500 + b"\n", "c", ["line 2", "column 'c'", "int64", "..."]),
    ("duplicate name", b"c,t,c\n1,2,3\n", "c", ["line 1", "'c' appears twice", "1 and 3"]),
    ("duplicate other name", b"t,c,t\n1,2,3\n", "c", ["line 1", "'t' appears twice"]),
    ("duplicate after trim", b"c , c\n1,2\n", "c", ["line 1", "'c' appears twice"]),
    ("empty name", b"t,,c\n0,1,2\n", "c", ["line 1", "column 2", "no name"]),
    ("header only", b"t,c\n", "c", ["line 2", "no samples", "header row only"]),
    ("header only, no newline", b"c", "c", ["line 2", "no samples"]),
    ("header only, BOM and CRLF", b"\xef\xbb\xbfc\r\n", "c", ["line 2", "no samples"]),
    ("empty file", b"", "c", ["line 1", "header row"]),
    ("empty first line", b"\n0\n", "c", ["line 1", "header row"]),
    ("column not in header", b"t,count\n0,1\n", "c", ["line 1", "['t', 'count']", "got 'c'"]),
    ("column with spaces", b"t,c\n0,1\n", " c", ["line 1", "got ' c'"]),
    ("latin-1 value", b"c\n1\n2\xe9\n", "c", ["line 3", "not UTF-8", "0xe9"]),
    ("latin-1 header", b"z\xe4hler\n1\n", "c", ["line 1", "not UTF-8"]),
    ("UTF-16 file", "c\n1\n".encode("utf-16"), "c", ["line 1", "UTF-16"]),
    ("old Mac line ends", b"c\r0\r1\r", "c", ["line 1", "carriage return"]),
    ("NUL byte", b"c\n1\x00\n", "c", ["line 2", "column 'c'", "'1\\x00'"]),
    ("second BOM", b"c\n1\n\xef\xbb\xbf2\n", "c", ["line 3", "column 'c'", "\\ufeff"]),
    ("no-break space", "c\n\u00a01\n".encode(), "c", ["line 2", "column 'c'", "\\xa0"]),
    ("arabic digit", "c\n\u0663\n".encode(), "c", ["line 2", "column 'c'"]),
]


@pytest.mark.parametrize(
    "text, column, words", [c[1:] for c in BAD_LOGS], ids=[c[0] for c in BAD_LOGS]
)
def test_bad_log_exits_2_naming_file_line_and_column(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: bytes, column: str, words: list[str]
) -> None:
    log = tmp_path / "bad log.csv"
    log.write_bytes(text)
    out = tmp_path / "out.csv"
    code, stdout, err = run_main(argv_for(log, **{"--column": column, "-o": str(out)}), capsys)
    assert_refused(code, err, [f"{log}, line ", *words])
    assert err.count("\n") == 1, err  # one line, no dump
    assert not out.exists() and os.listdir(tmp_path) == ["bad log.csv"]  # no output, no temp file
    assert stdout == ""


@pytest.mark.parametrize(
    "text, column, words", [c[1:] for c in BAD_LOGS], ids=[c[0] for c in BAD_LOGS]
)
def test_read_counts_raises_value_error(
    tmp_path: Path, text: bytes, column: str, words: list[str]
) -> None:
    log = tmp_path / "log.csv"
    log.write_bytes(text)
    with pytest.raises(ValueError) as info:
        read_counts(log, column)
    message = str(info.value)
    assert message.startswith(f"{log}, line "), message
    for word in words:
        assert word in message, message


def test_issue_reproducer_blank_line_no_longer_shifts_the_time_axis(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "m.csv"
    log.write_text("c\n0\n\n2\n3\n")
    code, out, err = run_main(argv_for(log), capsys)
    assert code == 2 and out == ""
    assert err == f"encoder-ctrl: error: {log}, line 3: blank line; expected a value\n"


@pytest.mark.parametrize(
    "path, words",
    [
        ("missing.csv", ["cannot read log", "missing.csv", "No such file"]),
        (".", ["cannot read log", "Is a directory"]),
    ],
)
def test_unreadable_log(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], path: str, words: list[str]
) -> None:
    code, _, err = run_main(argv_for(tmp_path / path), capsys)
    assert_refused(code, err, words)


@pytest.mark.parametrize(
    "change, words",
    [
        ({"LOG": "log\x00.csv"}, ["cannot read log", "null byte"]),
        ({"-o": "out\x00.csv"}, ["-o/--output", "null byte"]),
        ({"--column": "\udce9"}, ["log.csv", "column must be UTF-8", "locale"]),
        ({"--column": "c\x00"}, ["log.csv, line 1", "got 'c\\x00'"]),
    ],
)
def test_odd_strings_in_arguments(
    good_log: Path, capsys: pytest.CaptureFixture[str], change: dict[str, str], words: list[str]
) -> None:
    log = good_log.parent / change.pop("LOG") if "LOG" in change else good_log
    code, _, err = run_main(argv_for(log, **change), capsys)
    assert_refused(code, err, words)


def test_unwrap_error_names_wrap_bits(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "w.csv"
    log.write_text("c\n0\n70000\n")
    code, _, err = run_main(argv_for(log, **{"--wrap-bits": "16"}), capsys)
    assert_refused(code, err, ["--wrap-bits", str(log), "16-bit", "70000"])


# --------------------------------------------------------------------------
# Options: each refused naming the option.

BIG = str(2**63)
BAD_OPTIONS: list[tuple[str, dict[str, str | None], list[str]]] = [
    ("min-pulses 2**63", {"--min-pulses": BIG}, ["--min-pulses", BIG, "9223372036854775807"]),
    ("min-pulses -2**63-1", {"--min-pulses": str(-(2**63) - 1)}, ["--min-pulses"]),
    ("min-pulses 0", {"--min-pulses": "0"}, ["--min-pulses", "min_pulses", ">= 1"]),
    ("min-pulses -1", {"--min-pulses": "-1"}, ["--min-pulses", "min_pulses"]),
    ("min-pulses 1.5", {"--min-pulses": "1.5"}, ["--min-pulses", "invalid int"]),
    ("min-pulses word", {"--min-pulses": "many"}, ["--min-pulses", "invalid int"]),
    ("max-steps 2**64", {"--max-steps": str(2**64)}, ["--max-steps", str(2**64)]),
    ("max-steps 0", {"--max-steps": "0"}, ["--max-steps", "max_steps"]),
    ("max-steps 2**20+1", {"--max-steps": str(2**20 + 1)}, ["--max-steps", "max_steps"]),
    ("max-steps -5", {"--max-steps": "-5"}, ["--max-steps", "max_steps"]),
    ("max-steps empty", {"--max-steps": ""}, ["--max-steps", "invalid int"]),
    ("max-steps missing", {"--max-steps": None}, ["--max-steps", "required"]),
    ("pulses-per-rev 10**400", {"--pulses-per-rev": str(10**400)}, ["--pulses-per-rev", "401"]),
    ("pulses-per-rev 2**63", {"--pulses-per-rev": BIG}, ["--pulses-per-rev", BIG]),
    ("pulses-per-rev 0", {"--pulses-per-rev": "0"}, ["--pulses-per-rev", ">= 1"]),
    ("pulses-per-rev -1", {"--pulses-per-rev": "-1"}, ["--pulses-per-rev", ">= 1"]),
    ("pulses-per-rev float", {"--pulses-per-rev": "1e3"}, ["--pulses-per-rev", "invalid int"]),
    ("period nan", {"--period": "nan"}, ["--period", "period", "NaN"]),
    ("period inf", {"--period": "inf"}, ["--period", "period", "inf"]),
    ("period -inf", {"--period": "-inf"}, ["--period", "period"]),
    ("period 0", {"--period": "0"}, ["--period", "period", "in [1e-9, 1e4] s", "got 0.0"]),
    ("period -0.001", {"--period": "-0.001"}, ["--period", "period", "in [1e-9, 1e4] s"]),
    ("period 1e-320", {"--period": "1e-320"}, ["--period", "in [1e-9, 1e4] s", "got 1e-320"]),
    ("period 5e-324", {"--period": "5e-324"}, ["--period", "in [1e-9, 1e4] s"]),
    ("period 1e308", {"--period": "1e308"}, ["--period", "in [1e-9, 1e4] s", "got 1e308"]),
    ("period 1e400", {"--period": "1e400"}, ["--period", "period", "inf"]),
    ("period word", {"--period": "fast"}, ["--period", "invalid float"]),
    ("period missing", {"--period": None}, ["--period", "required"]),
    (
        "rel-accuracy 3",
        {"--min-pulses": None, "--rel-accuracy": "3"},
        ["--rel-accuracy", "rel_accuracy", "(0, 1]"],
    ),
    (
        "rel-accuracy 0",
        {"--min-pulses": None, "--rel-accuracy": "0"},
        ["--rel-accuracy", "rel_accuracy"],
    ),
    (
        "rel-accuracy nan",
        {"--min-pulses": None, "--rel-accuracy": "nan"},
        ["--rel-accuracy", "rel_accuracy"],
    ),
    (
        "rel-accuracy -0.5",
        {"--min-pulses": None, "--rel-accuracy": "-0.5"},
        ["--rel-accuracy", "rel_accuracy"],
    ),
    ("rel-accuracy and min-pulses", {"--rel-accuracy": "0.1"}, ["--rel-accuracy", "not allowed"]),
    ("neither accuracy option", {"--min-pulses": None}, ["--rel-accuracy", "--min-pulses"]),
    ("wrap-bits 12", {"--wrap-bits": "12"}, ["--wrap-bits", "invalid choice"]),
    ("column missing", {"--column": None}, ["--column", "required"]),
    ("column absent from log", {"--column": "count"}, ["line 1", "got 'count'"]),
    ("unknown option", {"--speed": "3"}, ["unrecognized", "--speed"]),
]


@pytest.mark.parametrize(
    "changes, words", [c[1:] for c in BAD_OPTIONS], ids=[c[0] for c in BAD_OPTIONS]
)
def test_bad_option_exits_2_naming_it(
    good_log: Path,
    capsys: pytest.CaptureFixture[str],
    changes: dict[str, str | None],
    words: list[str],
) -> None:
    code, out, err = run_main(argv_for(good_log, **changes), capsys)
    assert_refused(code, err, words)
    assert out == ""


@pytest.mark.parametrize(
    "argv, words",
    [
        ([], ["required", "command"]),
        (["frobnicate"], ["invalid choice", "frobnicate"]),
        (["estimate"], ["required"]),
        (["reproduce", "--quick", "--bogus"], ["unrecognized", "--bogus"]),
    ],
)
def test_bad_command_lines(
    capsys: pytest.CaptureFixture[str], argv: list[str], words: list[str]
) -> None:
    code, _, err = run_main(argv, capsys)
    assert_refused(code, err, words)


# --------------------------------------------------------------------------
# TOML files: a path only; unreadable files and bad text named.


@pytest.mark.parametrize("bad", [0, 1, 2, 3.5, None, b"cfg.toml", ["cfg.toml"], True, object()])
def test_from_toml_refuses_non_paths(bad: object) -> None:
    before = os.fstat(0)
    with pytest.raises(TypeError, match=r"SimConfig.from_toml: path must be a str or os.PathLike"):
        SimConfig.from_toml(bad)  # type: ignore[arg-type]
    assert os.fstat(0).st_ino == before.st_ino  # standard input neither read nor closed


@pytest.mark.parametrize("bad", [1, None, b"x.toml"])
def test_save_toml_refuses_non_paths(bad: object) -> None:
    with pytest.raises(TypeError, match=r"SimConfig.save_toml: path must be a str or os.PathLike"):
        SimConfig().save_toml(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "name, content, exc, words",
    [
        ("missing.toml", None, FileNotFoundError, ["cannot read", "missing.toml", "No such file"]),
        ("dir", "DIR", IsADirectoryError, ["cannot read", "dir", "Is a directory"]),
        ("bad.toml", b"period = \n", ValueError, ["bad.toml", "not valid TOML", "line 1"]),
        ("latin.toml", b'x = "\xe9"\n', ValueError, ["latin.toml", "not UTF-8", "0xe9", "line 1"]),
        ("key.toml", b"speed = 3\n", ValueError, ["key.toml", "speed: unknown field"]),
        (
            "gains.toml",
            b"[controller]\ngains = 3\n",
            ValueError,
            ["gains.toml", "controller.gains"],
        ),
        ("type.toml", b'period = "fast"\n', TypeError, ["type.toml", "period"]),
        (
            "int.toml",
            b"[encoder]\npulses_per_rev = 1.5\n",
            TypeError,
            ["int.toml", "pulses_per_rev"],
        ),
        ("section.toml", b"encoder = 3\n", TypeError, ["section.toml", "encoder"]),
    ],
)
def test_from_toml_bad_files_name_the_path(
    tmp_path: Path, name: str, content: bytes | str | None, exc: type, words: list[str]
) -> None:
    path = tmp_path / name
    if content == "DIR":
        path.mkdir()
    elif isinstance(content, bytes):
        path.write_bytes(content)
    with pytest.raises(exc) as info:
        SimConfig.from_toml(path)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_toml_round_trip_through_a_file_of_either_path_type(tmp_path: Path) -> None:
    config = SimConfig(duration=2.0)
    config.save_toml(tmp_path / "a.toml")
    config.save_toml(str(tmp_path / "b.toml"))
    assert SimConfig.from_toml(str(tmp_path / "a.toml")) == config
    assert SimConfig.from_toml(tmp_path / "b.toml") == config
    assert (tmp_path / "a.toml").read_bytes().decode("utf-8") == config.to_toml()


# --------------------------------------------------------------------------
# Good logs: what the strict reader does accept.


@pytest.mark.parametrize(
    "text, column, expected",
    [
        (b"c\n1\n2\n", "c", [1, 2]),
        (b"c\n1\n2", "c", [1, 2]),  # no final newline
        (b"\xef\xbb\xbfc\n5\n", "c", [5]),  # UTF-8 BOM
        (b"\xef\xbb\xbft,c\r\n0,5\r\n1,6\r\n", "c", [5, 6]),  # BOM + CRLF
        (b"t,c\r\n0,5\r\n1,6", "c", [5, 6]),  # CRLF, no final newline
        (b" t , c \n 0.5 ,  5 \n\t1.5\t,\t-6\t\n", "c", [5, -6]),  # spaces and tabs
        (b"t,  left,  right\n7170,  0,  0\n7175,  -1,  2", "left", [0, -1]),  # micromouse
        (b"c\n+7\n-0\n007\n", "c", [7, 0, 7]),
        (b"a,c,b\nx y,1,\n,2,anything\n", "c", [1, 2]),  # other columns not parsed
        (
            b"c\n9223372036854775807\n-9223372036854775808\n",
            "c",
            [2**63 - 1, -(2**63)],
        ),
        ("z\u00e4hler,\u03bc\n1,2\n".encode(), "\u03bc", [2]),  # UTF-8 names
    ],
)
def test_good_logs(tmp_path: Path, text: bytes, column: str, expected: list[int]) -> None:
    log = tmp_path / "good.csv"
    log.write_bytes(text)
    counts = read_counts(log, column)
    assert counts.dtype == np.int64 and counts.flags.c_contiguous
    assert counts.tolist() == expected
    assert read_counts(str(log), column).tolist() == expected


def test_large_values_through_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    big = 2**62
    log = tmp_path / "big.csv"
    log.write_bytes(b"c\r\n" + b"".join(f"{big + k * 1000}\r\n".encode() for k in range(50)))
    out = tmp_path / "out.csv"
    code, _, err = run_main(argv_for(log, **{"-o": str(out)}), capsys)
    assert code == 0, err
    rows = out.read_text().splitlines()[1:]
    assert [int(r.split(",")[1]) for r in rows] == [big + k * 1000 for k in range(50)]


def test_long_log_matches_numpy(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    counts = np.cumsum(rng.integers(-5, 6, 200_000))
    log = tmp_path / "long.csv"
    np.savetxt(log, np.column_stack([np.arange(len(counts)) * 0.001, counts]),
               fmt=["%.3f", "%d"], delimiter=" , ", header="time , count", comments="")  # fmt: skip
    np.testing.assert_array_equal(read_counts(log, "count"), counts)


def test_binding_reads_bytes_only() -> None:
    assert _core.read_integer_column(b"c\n1\n", "c").tolist() == [1]
    with pytest.raises(TypeError):
        _core.read_integer_column("c\n1\n", "c")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        _core.read_integer_column(b"c\n1\n", 0)  # type: ignore[arg-type]
