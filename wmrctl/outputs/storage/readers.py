"""Strict readers of one file of a results folder (:mod:`.saved` reads a whole folder with
them): a problem is a :class:`BadFile` naming the file, the line and the field or column,
never a hang, a traceback from ``csv`` or ``json``, or a NaN where a number was cut off.
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import stat
from pathlib import Path

import numpy as np

from ...scenario.metric_names import METRIC_COLUMNS

NUMERIC_COLUMNS = frozenset(METRIC_COLUMNS) | {"outcome_t", "t_end"}
"""Columns of a results table that hold numbers (or an empty cell, NaN)."""
MAX_JSON_BYTES = 4 * 1024 * 1024
"""Largest ``manifest.json`` read (wmrctl writes a few kB)."""
MAX_TABLE_BYTES = 1024 * 1024 * 1024
"""Largest CSV file read: a 100,000-job summary or a long time series is far smaller."""
MAX_JSON_DEPTH = 32
"""Deepest nesting of a manifest (wmrctl writes 3): deeper would exhaust the parser's stack."""
MAX_INT_DIGITS = 30
"""Longest integer of a manifest (a seed of 2**64 has 20 digits)."""


class NotARun(ValueError):
    """The path is not a results folder (no manifest, or a manifest that cannot be read)."""


class BadFile(NotARun):
    """A file of a results folder that cannot be read back (cut off, edited, not ours)."""


_KINDS = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory"))


def _why_not_a_file(path: Path, st: os.stat_result) -> str | None:
    for test, kind in _KINDS:
        if test(st.st_mode):
            return f"is {kind}, expected a file"
    return None if stat.S_ISREG(st.st_mode) else "is not a regular file"


def present(path: Path) -> None:
    """``path`` is a regular file; :class:`BadFile` saying what it is otherwise."""
    from ...scenario import guards

    why = guards.missing(path)
    if why is None:
        why = _why_not_a_file(path, os.stat(path))
    if why is not None:
        raise BadFile(f"{path}: {why}")


def read_bytes(path: Path, limit: int = MAX_TABLE_BYTES) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes: opened without blocking, its
    kind and size checked on the open descriptor, the read bounded even if it grows."""
    present(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        try:
            st = os.fstat(fd)
            why = _why_not_a_file(path, st) or (f"{st.st_size:,} bytes, more than the {limit:,} a reader takes"
                                                if st.st_size > limit else None)
            if why:
                raise BadFile(f"{path}: {why}")
            chunks, left = [], limit + 1
            while left > 0 and (chunk := os.read(fd, min(left, 1 << 20))):
                chunks.append(chunk)
                left -= len(chunk)
        finally:
            os.close(fd)
    except OSError as exc:
        raise BadFile(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if left <= 0:
        raise BadFile(f"{path}: more than the {limit:,} bytes a reader takes")
    return b"".join(chunks)


_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")


def read_text(path: Path, limit: int = MAX_TABLE_BYTES) -> str:
    """A file's text: UTF-8 (a byte-order mark is dropped); CRLF line ends become LF."""
    raw = read_bytes(path, limit)
    try:
        text = raw.decode("utf-8-sig").replace("\r\n", "\n")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise BadFile(f"{path}:{line}: not UTF-8 text (byte {exc.start})") from None
    bad = _CONTROL.search(text)
    if bad:
        line = text.count("\n", 0, bad.start()) + 1
        col = bad.start() - text.rfind("\n", 0, bad.start())
        raise BadFile(f"{path}:{line}:{col}: control character {bad.group()!r} (the file is not text wmrctl wrote)")
    return text


def line_of(text: str, needle: str, nth: int = 1) -> str:
    """``:<line>`` of the ``nth`` occurrence of ``needle`` in ``text``, or ``""``."""
    at = -1
    for _ in range(nth):
        at = text.find(needle, at + 1)
        if at < 0:
            return ""
    return ":" + str(text.count("\n", 0, at) + 1)


class _Refused(Exception):
    pass


def _no_repeats(pairs: list) -> dict:
    out: dict = {}
    for k, v in pairs:
        if k in out:
            raise _Refused(k)
        out[k] = v
    return out


def _integer(digits: str) -> int:
    if len(digits.lstrip("-")) > MAX_INT_DIGITS:
        raise _Refused(digits)
    return int(digits)


_JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def read_json(path: Path) -> tuple[object, str]:
    """The data of a JSON file and its text (depth, integer size and repeated keys checked)."""
    text = read_text(path, MAX_JSON_BYTES)
    depth = 0
    for m in _JSON_TOKEN.finditer(text):   # a linear scan: the parser itself recurses
        c = m.group()
        depth += 1 if c in "[{" else -1 if c in "]}" else 0
        if depth > MAX_JSON_DEPTH:
            line = text.count("\n", 0, m.start()) + 1
            raise BadFile(f"{path}:{line}: nested more than {MAX_JSON_DEPTH} deep (wmrctl writes 3)")
    try:
        return json.loads(text, object_pairs_hook=_no_repeats, parse_int=_integer), text
    except json.JSONDecodeError as exc:
        raise BadFile(f"{path}:{exc.lineno}:{exc.colno}: not valid JSON ({exc.msg})") from None
    except _Refused as exc:
        word = exc.args[0]
        if word[:1].isdigit() or word[:1] == "-" and word[1:2].isdigit():
            raise BadFile(f"{path}{line_of(text, word)}: an integer of {len(word.lstrip('-')):,} digits "
                          f"(more than {MAX_INT_DIGITS})") from None
        raise BadFile(f"{path}{line_of(text, json.dumps(word) + ':', 2) or line_of(text, json.dumps(word), 2)}: "
                      f"key {word!r} is given twice in one object") from None


def read_rows(path: Path) -> tuple[list[str], list[tuple[int, list[str]]]]:
    """Header and ``(line, cells)`` rows of a CSV file, every row as long as the header."""
    text = read_text(path)
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    try:
        header = next(reader, None)
        if header is None:
            raise BadFile(f"{path}: empty (no header line)")
        for j, name in enumerate(header):
            if name.strip() == "":
                raise BadFile(f"{path}:1: column {j + 1} of the header has no name")
            if name in header[:j]:
                raise BadFile(f"{path}:1: column {name!r} is given twice in the header "
                              f"(columns {header.index(name) + 1} and {j + 1})")
        rows = []
        for cells in reader:
            if not cells or cells == [""]:   # a blank line
                continue
            if len(cells) != len(header):
                raise BadFile(f"{path}:{reader.line_num}: {len(cells)} field(s), the header (line 1) has {len(header)}"
                              + (" (the file may be cut off)" if len(cells) < len(header) else ""))
            rows.append((reader.line_num, cells))
    except csv.Error as exc:
        raise BadFile(f"{path}:{reader.line_num}: not valid CSV ({exc})") from None
    return header, rows


def _number(path: Path, line: int, column: str, cell: str) -> float:
    if cell == "":
        return math.nan
    try:
        return float(cell)
    except ValueError:
        raise BadFile(f"{path}:{line}: column {column!r}: {cell!r} is not a number") from None


def read_table(path: Path, needs: tuple = ()) -> list[dict[str, str]]:
    """Rows of a results table as dicts of text: every metric column holds numbers or
    empty cells, and the header has the columns in ``needs`` (a tuple in it: one of those)."""
    header, rows = read_rows(path)
    missing = [c for c in needs if not (set(c) & set(header) if isinstance(c, tuple) else c in header)]
    if missing:
        names = [" or ".join(map(repr, c)) if isinstance(c, tuple) else repr(c) for c in missing]
        raise BadFile(f"{path}:1: no column {', '.join(names)} in the header ({', '.join(header)})")
    for line, cells in rows:
        for j, name in enumerate(header):
            if name in NUMERIC_COLUMNS:
                _number(path, line, name, cells[j])
    return [dict(zip(header, cells)) for _, cells in rows]


def read_columns(path: Path) -> dict[str, np.ndarray]:
    """A time series: header line, then numbers (empty cells are NaN); the sample times
    ``t`` are finite and increasing."""
    header, rows = read_rows(path)
    if "t" not in header:
        raise BadFile(f"{path}:1: no column 't' (the sample times) in the header ({', '.join(header[:8])}"
                      f"{', ...' if len(header) > 8 else ''})")
    if not rows:
        raise BadFile(f"{path}: no samples (a header line only)")
    data = np.array([[_number(path, line, header[j], c) for j, c in enumerate(cells)] for line, cells in rows])
    t = data[:, header.index("t")].tolist()
    for i, (line, _) in enumerate(rows):
        if not math.isfinite(t[i]) or (i and not t[i] > t[i - 1]):
            what = "not a finite number" if not math.isfinite(t[i]) else f"not after the previous sample ({t[i - 1]!r})"
            raise BadFile(f"{path}:{line}: column 't': {t[i]!r} is {what}; the sample times must increase")
    return {name: data[:, j].copy() for j, name in enumerate(header)}


def read_yaml(path: Path, required: bool = False) -> dict | None:
    """A YAML copy of a results folder as data (``None`` if absent and not ``required``),
    read by the config reader, so its errors name the line."""
    from ...scenario import loader

    if not required and not os.path.lexists(path):
        return None
    present(path)
    try:
        doc = loader.read(path)
    except loader.ConfigError as exc:
        raise BadFile("; ".join(exc.lines)) from None
    if not isinstance(doc.data, dict):
        raise BadFile(f"{path}:1: expected a mapping of settings at the top level, found {type(doc.data).__name__}")
    return doc.data
