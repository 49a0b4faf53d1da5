"""The command line's outputs: bad -o targets, atomic writes, reproduce --out,
errors without tracebacks, and subprocess runs (exit status 2 and a message
naming the option)."""

from __future__ import annotations

import errno
import os
import subprocess
import sys
from pathlib import Path
from typing import TextIO

import pytest

from cli_common import GOOD_LOG, argv_for, assert_refused, run_main
from encoder_ctrl import cli as cli_module

# --------------------------------------------------------------------------
# Outputs: -o and reproduce --out.


@pytest.mark.parametrize(
    "output, words",
    [
        ("{tmp}", ["-o/--output", "is a directory"]),
        ("{tmp}/missing/out.csv", ["-o/--output", "missing/out.csv", "No such file"]),
        ("{tmp}/log.csv/out.csv", ["-o/--output", "Not a directory"]),
        ("{tmp}/newdir/", ["-o/--output", "names a directory"]),
        ("", ["-o/--output", "expected a file name"]),
        ("/dev/full", ["-o/--output", "/dev/full", "No space left"]),
    ],
)
def test_bad_output_exits_2_naming_the_option(
    good_log: Path, capsys: pytest.CaptureFixture[str], output: str, words: list[str]
) -> None:
    if output == "/dev/full" and not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    output = output.format(tmp=good_log.parent)
    code, _, err = run_main(argv_for(good_log, **{"-o": output}), capsys)
    assert_refused(code, err, words)
    assert sorted(os.listdir(good_log.parent)) == ["log.csv"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_unwritable_directory(good_log: Path, capsys: pytest.CaptureFixture[str]) -> None:
    locked = good_log.parent / "locked"
    locked.mkdir(mode=0o500)
    code, _, err = run_main(argv_for(good_log, **{"-o": str(locked / "o.csv")}), capsys)
    assert_refused(code, err, ["-o/--output", "Permission denied"])


def test_failure_mid_write_leaves_no_partial_file(
    good_log: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    out = good_log.parent / "out.csv"
    out.write_text("the previous result\n")
    out.chmod(0o640)

    def half_then_full(f: TextIO, *args: object) -> None:
        f.write("time,count,velocity,window,bound\n0,0,")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(cli_module, "_write_csv", half_then_full)
    code, _, err = run_main(argv_for(good_log, **{"-o": str(out)}), capsys)
    assert_refused(code, err, ["-o/--output", "out.csv", "No space left"])
    assert out.read_text() == "the previous result\n"  # untouched
    assert sorted(os.listdir(good_log.parent)) == ["log.csv", "out.csv"]  # no temp file left


def test_bad_log_leaves_an_existing_output_untouched(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "log.csv"
    log.write_text("c\n1\nx\n")
    out = tmp_path / "out.csv"
    out.write_text("keep\n")
    code, _, err = run_main(argv_for(log, **{"-o": str(out)}), capsys)
    assert_refused(code, err, ["line 3"])
    assert out.read_text() == "keep\n"
    assert sorted(os.listdir(tmp_path)) == ["log.csv", "out.csv"]


def test_output_replaces_a_file_keeping_its_mode(
    good_log: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = good_log.parent / "out.csv"
    out.write_text("old\n")
    out.chmod(0o600)
    code, _, err = run_main(argv_for(good_log, **{"-o": str(out)}), capsys)
    assert code == 0, err
    assert out.read_text().startswith("time,count,velocity,window,bound\n")
    assert out.stat().st_mode & 0o777 == 0o600
    assert sorted(os.listdir(good_log.parent)) == ["log.csv", "out.csv"]


def test_new_output_has_the_umask_mode(good_log: Path, capsys: pytest.CaptureFixture[str]) -> None:
    umask = os.umask(0o022)
    try:
        out = good_log.parent / "new.csv"
        code, _, err = run_main(argv_for(good_log, **{"-o": str(out)}), capsys)
    finally:
        os.umask(umask)
    assert code == 0, err
    assert out.stat().st_mode & 0o777 == 0o644


def test_output_through_a_symlink_keeps_the_link(
    good_log: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    real = good_log.parent / "real.csv"
    real.write_text("old\n")
    link = good_log.parent / "link.csv"
    link.symlink_to(real)
    code, _, err = run_main(argv_for(good_log, **{"-o": str(link)}), capsys)
    assert code == 0, err
    assert link.is_symlink()
    assert real.read_text().startswith("time,")


def test_output_to_a_device(good_log: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run_main(argv_for(good_log, **{"-o": os.devnull}), capsys)
    assert code == 0, err
    # an error of the log is the log's, not the output's
    good_log.write_text("c\n1\nx\n")
    code, _, err = run_main(argv_for(good_log, **{"-o": os.devnull}), capsys)
    assert (
        err
        == f"encoder-ctrl: error: {good_log}, line 3, column 'c': expected an integer, got 'x'\n"
    )


@pytest.mark.parametrize("exists", [True, False])
def test_no_temporary_file_allowed(
    good_log: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    exists: bool,
) -> None:
    """A directory that takes no new file: an existing file is written in
    place, a new one is refused naming the option."""

    def locked(*args: object, **kwargs: object) -> None:
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))

    monkeypatch.setattr(cli_module.tempfile, "mkstemp", locked)
    out = good_log.parent / "o.csv"
    if exists:
        out.write_text("old\n")
    code, _, err = run_main(argv_for(good_log, **{"-o": str(out)}), capsys)
    if exists:
        assert code == 0, err
        assert out.read_text().startswith("time,")
    else:
        assert_refused(code, err, ["-o/--output", "o.csv", "Permission denied"])
        assert not out.exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_writable_file_in_a_locked_directory_is_written_in_place(
    good_log: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    locked = good_log.parent / "locked"
    locked.mkdir()
    out = locked / "o.csv"
    out.write_text("old\n")
    locked.chmod(0o500)
    try:
        code, _, err = run_main(argv_for(good_log, **{"-o": str(out)}), capsys)
    finally:
        locked.chmod(0o700)
    assert code == 0, err
    assert out.read_text().startswith("time,")


@pytest.mark.parametrize(
    "out, words",
    [
        ("{tmp}/log.csv", ["--out", "log.csv", "exists and is not a directory"]),
        ("{tmp}/log.csv/sub", ["--out", "Not a directory"]),
        ("", ["--out", "expected a directory name"]),
    ],
)
def test_reproduce_bad_out(
    good_log: Path, capsys: pytest.CaptureFixture[str], out: str, words: list[str]
) -> None:
    argv = ["reproduce", "--quick", "--no-progress", "--out", out.format(tmp=good_log.parent)]
    code, _, err = run_main(argv, capsys)
    assert_refused(code, err, words)
    assert good_log.read_bytes() == GOOD_LOG


def test_reproduce_write_failure_is_reported(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import encoder_ctrl.reproduce as reproduce_module

    def full_disk(out_dir: Path, **kwargs: object) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(out_dir / "metrics.json"))

    monkeypatch.setattr(reproduce_module, "reproduce", full_disk)
    code, _, err = run_main(["reproduce", "--out", str(tmp_path / "r")], capsys)
    assert_refused(code, err, ["--out", "metrics.json", "No space left", "incomplete"])


@pytest.mark.parametrize(
    "exc, status, words",
    [
        (KeyboardInterrupt(), 130, ["interrupted"]),
        (MemoryError("Simulation.run: 8000000000 bytes"), 2, ["out of memory", "8000000000"]),
        (MemoryError(), 2, ["out of memory"]),
        (RuntimeError("BackwardDifference: failed"), 2, ["failed"]),
        (OverflowError("int too large"), 2, ["int too large"]),
    ],
)
def test_main_reports_interrupts_and_failures_without_traceback(
    good_log: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    exc: BaseException,
    status: int,
    words: list[str],
) -> None:
    def fail(*args: object, **kwargs: object) -> None:
        raise exc

    monkeypatch.setattr(cli_module, "read_unwrapped_counts", fail)
    code, _, err = run_main(argv_for(good_log), capsys)
    assert code == status
    assert err.startswith("encoder-ctrl: ") and "Traceback" not in err
    for word in words:
        assert word in err


# --------------------------------------------------------------------------
# Subprocesses: the installed command's exit status and real devices.


def run_cli(*args: str, stdout: object = subprocess.PIPE) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "encoder_ctrl", *args],
        stdout=stdout,  # type: ignore[arg-type]
        stderr=subprocess.PIPE,
        text=True,
        check=False,
        timeout=120,
    )


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
def test_subprocess_dev_full(good_log: Path) -> None:
    run = run_cli(*argv_for(good_log, **{"-o": "/dev/full"}))
    assert run.returncode == 2
    assert run.stderr == "encoder-ctrl: error: -o/--output: cannot write '/dev/full': " + (
        "No space left on device\n"
    )
    with open("/dev/full", "w") as full:  # standard output on a full device
        run = run_cli(*argv_for(good_log), stdout=full)
    assert run.returncode == 2
    assert "cannot write to standard output" in run.stderr
    assert "Traceback" not in run.stderr and "Exception ignored" not in run.stderr


def test_subprocess_closed_stdout_and_undecodable_column(good_log: Path) -> None:
    cmd = " ".join([sys.executable, "-m", "encoder_ctrl", *argv_for(good_log)])
    run = subprocess.run(["sh", "-c", cmd + " >&-"], capture_output=True, text=True, check=False)
    assert run.returncode == 2
    assert "cannot write to standard output" in run.stderr and "Traceback" not in run.stderr
    argv = [os.fsencode(a) for a in argv_for(good_log, **{"--column": "x"})]
    argv[argv.index(b"x")] = b"\xe9"
    run = subprocess.run(
        [os.fsencode(sys.executable), b"-m", b"encoder_ctrl", *argv],
        capture_output=True,
        check=False,
    )
    assert run.returncode == 2
    assert b"column must be UTF-8" in run.stderr and b"Traceback" not in run.stderr


def test_subprocess_bad_values(good_log: Path, tmp_path: Path) -> None:
    for argv, word in [
        (argv_for(good_log, **{"--max-steps": str(2**64)}), "--max-steps"),
        (argv_for(good_log, **{"-o": str(tmp_path)}), "-o/--output"),
        (["reproduce", "--out", str(good_log)], "--out"),
    ]:
        run = run_cli(*argv)
        assert run.returncode == 2, run.stderr
        assert run.stderr.startswith("encoder-ctrl: error: " + word), run.stderr
        assert "Traceback" not in run.stderr
