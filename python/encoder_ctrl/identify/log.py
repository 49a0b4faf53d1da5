"""Reading a joint's own log for identification: float columns of a CSV file."""

from __future__ import annotations

import io
import warnings
from pathlib import Path

import numpy as np

from encoder_ctrl.identify._common import Array

__all__ = ["read_float_columns"]


def read_float_columns(path: str | Path, columns: list[str]) -> dict[str, Array]:
    """Read float columns of a CSV log (a header row of names, comma separated).

    Whitespace around names and values is ignored; blank lines are skipped.
    Raises ``ValueError`` naming the file and line of the first bad row (a
    wrong number of fields, or a value that is not a finite number), a
    missing column, or a log without data rows.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise ValueError(f"cannot read log {str(path)!r}: {e}") from None
    lines = text.splitlines()
    if not lines:
        raise ValueError(f"{path}: the log is empty (no header row)")
    names = [n.strip() for n in lines[0].split(",")]
    missing = [c for c in columns if c not in names]
    if missing:
        raise ValueError(f"{path}: no column {missing[0]!r}; the log's columns are {names}")
    data_lines = np.flatnonzero([bool(line.strip()) for line in lines[1:]]) + 2
    if not data_lines.size:
        raise ValueError(f"{path}: the log has a header but no data rows")
    commas = np.char.count(np.array([lines[i - 1] for i in data_lines]), ",")
    wrong = np.flatnonzero(commas != len(names) - 1)
    if wrong.size:
        k = int(wrong[0])
        raise ValueError(
            f"{path}:{int(data_lines[k])}: expected {len(names)} comma-separated fields, "
            f"got {int(commas[k]) + 1}"
        )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # an error below names the line instead
        try:
            table = np.genfromtxt(
                io.StringIO(text),
                delimiter=",",
                skip_header=1,
                dtype=np.float64,
                usecols=[names.index(c) for c in columns],
                invalid_raise=True,
                ndmin=2,
            )
        except ValueError as e:
            raise ValueError(f"{path}: malformed row: {e}") from None
    out: dict[str, Array] = {}
    for j, col in enumerate(columns):
        values = np.ascontiguousarray(table[:, j])
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            lineno = int(data_lines[int(bad[0])])
            field = lines[lineno - 1].split(",")[names.index(col)].strip()
            raise ValueError(
                f"{path}:{lineno}: column {col!r} must hold finite numbers, got {field!r}"
            )
        out[col] = values
    return out
