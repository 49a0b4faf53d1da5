"""Reading CSV logs: the integer count column (parsed by the Rust core) and float columns.

:func:`read_counts` reads one column of encoder counts strictly through the
core's log reader; :func:`read_float_columns` reads columns of real numbers
(velocity, torque) for identification. Both raise ``ValueError`` naming the
file and the line of the first bad value.
"""

from __future__ import annotations

import io
import warnings
from pathlib import Path

import numpy as np
import numpy.typing as npt

from encoder_ctrl import _core

__all__ = [
    "read_counts",
    "read_float_columns",
    "read_unwrapped_counts",
    "wrap_message",
    "wrapped_counter",
]

Array = npt.NDArray[np.float64]


def read_counts(path: str | Path, column: str) -> npt.NDArray[np.int64]:
    """Read one integer column of a CSV log, strictly.

    The log is UTF-8 text (a leading byte-order mark is allowed): a header row
    of distinct, comma-separated column names, then one row per sample with
    exactly one value per name. Spaces and tabs around names and values are
    ignored; lines end in LF or CRLF, the last one with or without. Nothing is
    skipped, since a dropped line would shift the time of every later sample:
    a blank line, a ``#`` comment, a missing or extra value, or a value of
    ``column`` that is not an integer in the int64 range raises
    ``ValueError`` naming the file, the line and the column
    (``log.csv, line 4, column 'count': expected an integer, got '2.5'``), as
    do a file that cannot be read, text that is not UTF-8, a header with an
    empty or repeated name or without ``column``, and a header without
    samples. The parsing runs in the Rust core.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except (OSError, ValueError) as e:  # ValueError: a NUL in the name
        raise ValueError(f"read_counts: cannot read log {str(path)!r}: {_reason(e)}") from None
    if isinstance(column, str) and not column.isascii():
        try:  # a name from undecodable command-line bytes
            column.encode("utf-8")
        except UnicodeEncodeError:
            raise ValueError(
                f"{path}: column must be UTF-8 text, got {column!r} (check the locale)"
            ) from None
    try:
        return _core.read_integer_column(data, column)
    except ValueError as e:
        raise ValueError(f"{path}, {e}") from None


def _reason(e: Exception) -> str:
    """Why a file operation failed: the OS's words, or the exception's."""
    return getattr(e, "strerror", None) or str(e)


def read_float_columns(path: str | Path, columns: list[str]) -> dict[str, Array]:
    """Read float columns of a CSV log (a header row of names, comma separated).

    The log is UTF-8 text, as :func:`read_counts` reads it (a leading
    byte-order mark is allowed). Whitespace around names and values is
    ignored; blank lines are skipped. Raises ``ValueError`` naming the file
    and line of the first bad row (a wrong number of fields, or a value that
    is not a finite number), a missing or repeated column, or a log without
    data rows.

    A well-formed log is read by pandas' C parser (exact, round-trip float
    parsing: the same values): a 10^7-row log in seconds and a few hundred
    megabytes. Anything that parser does not read exactly as stated above
    goes to a line-by-line reader that names the first bad line.
    """
    path = Path(path)
    fast = _read_float_columns_fast(path, columns)
    if fast is not None:
        return fast
    return _read_float_columns_strict(path, columns)


def _read_float_columns_fast(path: Path, columns: list[str]) -> dict[str, Array] | None:
    """The columns by pandas' C parser, or ``None`` where it would not read
    the log as :func:`read_float_columns` states (a bad or blank-padded row,
    a non-finite value, quotes, a repeated or missing name, no rows ...):
    the strict reader then reads it and names what is wrong."""
    import csv

    try:
        import pandas as pd

        raw = path.read_bytes()
        header = raw[: raw.find(b"\n")].decode("utf-8-sig")
        names = [n.strip() for n in header.rstrip("\r").split(",")]
        if len(set(names)) != len(names) or any(c not in names for c in columns):
            return None
        if not _every_row_has(raw, len(names) - 1):
            return None
        frame = pd.read_csv(
            io.BytesIO(raw),
            header=0,
            names=names,
            usecols=columns,
            dtype={c: np.float64 for c in columns},
            encoding="utf-8-sig",
            skipinitialspace=True,
            skip_blank_lines=True,
            quoting=csv.QUOTE_NONE,
            na_filter=False,
            engine="c",
        )
    except (ImportError, OSError, UnicodeError, ValueError, TypeError, MemoryError):
        return None  # pandas' ParserError is a ValueError
    if len(frame) == 0:
        return None
    out: dict[str, Array] = {}
    for col in columns:
        values = np.ascontiguousarray(frame[col].to_numpy(dtype=np.float64))
        if not np.all(np.isfinite(values)):
            return None
        out[col] = values
    return out


def _every_row_has(raw: bytes, commas: int) -> bool:
    """Whether every line of ``raw`` after the header holds exactly
    ``commas`` commas or is empty (pandas' parser, reading some columns,
    would let a row with more fields through)."""
    b = np.frombuffer(raw, dtype=np.uint8)
    ends = np.flatnonzero(b == ord("\n"))
    starts = np.concatenate(([0], ends + 1))
    stops = np.concatenate((ends, [b.size]))
    keep = starts < b.size  # not the empty tail after a final newline
    starts, stops = starts[keep], stops[keep]
    if starts.size < 2:
        return starts.size == 1
    at = np.flatnonzero(b == ord(","))  # commas before each line's end, minus before its start
    counts = np.searchsorted(at, stops) - np.searchsorted(at, starts)
    length = stops - starts
    first = b[np.minimum(starts, b.size - 1)]
    empty = (length == 0) | ((length == 1) & (first == ord("\r")))
    return bool(np.all((counts[1:] == commas) | empty[1:]))


def _read_float_columns_strict(path: Path, columns: list[str]) -> dict[str, Array]:
    """:func:`read_float_columns` line by line: slow, and names the first bad line."""
    try:
        raw = path.read_bytes()
    except (OSError, ValueError) as e:
        raise ValueError(f"cannot read log {str(path)!r}: {_reason(e)}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        raise ValueError(
            f"{path}: not UTF-8 text (byte 0x{raw[e.start]:02x} on line {line})"
        ) from None
    lines = text.splitlines()
    if not lines:
        raise ValueError(f"{path}: the log is empty (no header row)")
    names = [n.strip() for n in lines[0].split(",")]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ValueError(f"{path}: the header names column {repeated[0]!r} more than once")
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


def wrapped_counter(counts: npt.ArrayLike) -> tuple[int, int, int] | None:
    """The sign of a wrapping hardware counter in a log of counts.

    A jump between consecutive counts of more than a quarter of the range
    of an 8, 16 or 32-bit counter whose range (signed or unsigned) holds
    every count is read as a wrap: ``(bits, jump, index)`` for the smallest
    such width (``index``: the sample after the jump), else ``None``.
    Unwrap with :func:`encoder_ctrl.unwrap_counts` (``--wrap-bits``).
    """
    c = np.asarray(counts, dtype=np.int64)
    if c.size < 2:
        return None
    step = np.abs(np.diff(c))
    k = int(np.argmax(step))
    jump = int(step[k])
    low, high = int(np.min(c)), int(np.max(c))
    for bits in (8, 16, 32):
        fits = (0 <= low and high < 2**bits) or (
            -(2 ** (bits - 1)) <= low and high < 2 ** (bits - 1)
        )
        if fits and jump > 2 ** (bits - 2):
            return bits, jump, k + 1
    return None


def wrap_message(where: str, counts: npt.ArrayLike, *, option: bool = True) -> str | None:
    """The refusal of a log that looks wrapped (:func:`wrapped_counter`),
    naming ``--wrap-bits``; ``None`` when it does not. ``where`` starts it
    (the command and the file); line numbers count the header as line 1.
    ``option``: the command has ``--wrap-bits`` itself; without it the
    message names ``encoder-ctrl estimate --wrap-bits``, which writes the
    unwrapped counts."""
    found = wrapped_counter(counts)
    if found is None:
        return None
    bits, jump, k = found
    share = "half the range" if jump > 2 ** (bits - 1) else "a quarter of the range"
    unwrap = (
        f"Give --wrap-bits {bits} (or unwrap first with encoder_ctrl.unwrap_counts(counts, {bits}))"
        if option
        else f"Unwrap it first: encoder-ctrl estimate LOG.csv ... --wrap-bits {bits} -o "
        "OUT.csv writes the unwrapped counts (column 'count'), or "
        f"encoder_ctrl.unwrap_counts(counts, {bits})"
    )
    return (
        f"{where}: the counts jump by {jump} between lines {k + 1} and {k + 2}, more than "
        f"{share} of a {bits}-bit counter: a wrapping counter? {unwrap}"
    )


def read_unwrapped_counts(
    path: str | Path, column: str, wrap_bits: int | None, *, where: str
) -> npt.NDArray[np.int64]:
    """:func:`read_counts`, then the counts of a wrapping ``wrap_bits``-bit
    counter unwrapped (:func:`encoder_ctrl.unwrap_counts`), or, without
    ``wrap_bits``, the refusal of a log that looks wrapped
    (:func:`wrap_message`, starting with ``where``): ``ValueError`` either way."""
    counts = read_counts(path, column)
    if wrap_bits is not None:
        from encoder_ctrl.encoder import unwrap_counts

        try:
            return unwrap_counts(counts, wrap_bits)
        except ValueError as e:
            raise ValueError(f"--wrap-bits: {path}: {e}") from None
    wrapped = wrap_message(where, counts)
    if wrapped is not None:
        raise ValueError(wrapped)
    return counts
