"""The float-column log reader: pandas' C parser where it reads a log as the
strict line-by-line reader does (the same values, bit for bit), the strict
reader's message naming the line where it does not."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from encoder_ctrl.logs import (
    _read_float_columns_fast,
    _read_float_columns_strict,
    read_float_columns,
)

PLAIN = "v,tau\n0.1,2.5\n-3.25e-3,1e300\n7,-0.000001\n"


@pytest.mark.parametrize(
    ("text", "fast"),
    [
        (PLAIN, True),
        ("\ufeff" + PLAIN, True),  # a byte-order mark
        ("v , tau\n0.1, 2.5\n\n-1,3\n", True),  # spaces around names, before values, blank line
        ("tau,x,v\n1,2,3\n4,5,6\n", True),  # other columns, another order
        ("v,tau\r\n0.5,1\r\n2,3\r\n", True),  # CRLF
        ("v,tau\n0.1 ,2.5\n", None),  # a space after a value: either reader, the same values
    ],
)
def test_both_readers_give_the_same_values(tmp_path: Path, text: str, fast: bool | None) -> None:
    log = tmp_path / "log.csv"
    log.write_text(text, encoding="utf-8", newline="")
    strict = _read_float_columns_strict(log, ["v", "tau"])
    got = read_float_columns(log, ["v", "tau"])
    for name in ("v", "tau"):
        assert got[name].tobytes() == strict[name].tobytes(), name
    if fast is not None:
        assert (_read_float_columns_fast(log, ["v", "tau"]) is not None) == fast


def test_a_long_log_takes_the_fast_path_with_the_same_bits(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    v, tau = rng.normal(size=(2, 20000)) * np.array([[1e-3], [10.0]])
    log = tmp_path / "long.csv"
    with log.open("w") as f:
        f.write("v,tau\n")
        np.savetxt(f, np.c_[v, tau], delimiter=",", fmt="%.17g")
    fast = _read_float_columns_fast(log, ["v", "tau"])
    assert fast is not None
    assert fast["v"].tobytes() == v.tobytes() and fast["tau"].tobytes() == tau.tobytes()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("v,tau\n1,2\n3,4,5\n", "log.csv:3: expected 2 comma-separated fields, got 3"),
        ("v,tau\n1,2\n3\n", "log.csv:3: expected 2 comma-separated fields, got 1"),
        ("v,tau\n1,2\nnan,4\n", "log.csv:3: column 'v' must hold finite numbers, got 'nan'"),
        ("v,tau\n1,inf\n", "log.csv:2: column 'tau' must hold finite numbers, got 'inf'"),
        ('v,tau\n1,"2"\n', "log.csv:2: column 'tau' must hold finite numbers"),
        ("v,tau\n1,\n", "log.csv:2: column 'tau' must hold finite numbers, got ''"),
        ("v,v\n1,2\n", "the header names column 'v' more than once"),
        ("v,torque\n1,2\n", "no column 'tau'"),
        ("v,tau\n", "the log has a header but no data rows"),
    ],
)
def test_bad_logs_are_refused_naming_the_line(tmp_path: Path, text: str, message: str) -> None:
    log = tmp_path / "log.csv"
    log.write_text(text)
    assert _read_float_columns_fast(log, ["v", "tau"]) is None
    with pytest.raises(ValueError) as info:
        read_float_columns(log, ["v", "tau"])
    assert message in str(info.value), str(info.value)
