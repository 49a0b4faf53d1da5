"""Helpers shared by the command-line tests: a good ``estimate`` call, the
exit status and streams of ``main``, and the refusal check."""

from __future__ import annotations

from pathlib import Path

import pytest

from encoder_ctrl.cli import main

# A good estimate call; each case changes one thing.
GOOD = {
    "--column": "c",
    "--period": "0.001",
    "--pulses-per-rev": "1000",
    "--min-pulses": "2",
    "--max-steps": "10",
}
GOOD_LOG = b"t,c\n0,0\n1,1\n2,3\n3,6\n"


def argv_for(log: Path | str, **changes: str | None) -> list[str]:
    opts: dict[str, str | None] = dict(GOOD)
    opts.update(changes)
    argv = ["estimate", str(log)]
    for key, value in opts.items():
        if value is None:
            continue
        argv += [key, value]
    return argv


def run_main(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """Exit status, standard output and standard error of ``main(argv)``."""
    try:
        code = main(argv)
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else 1
    out, err = capsys.readouterr()
    return code, out, err


def assert_refused(code: int, err: str, words: list[str]) -> None:
    assert code == 2, err
    assert "Traceback" not in err
    assert "encoder-ctrl" in err and "error:" in err, err
    for word in words:
        assert word in err, f"{word!r} not in {err!r}"
