"""Strict readers of the files of a results folder, for everything that reads one back
(``wmrctl runs``, ``show``, ``diff``, ``plot``, :func:`wmrctl.open_run`,
:func:`wmrctl.find_runs`).

A folder that was edited or damaged by hand is never read as something it is not: every
problem is a :class:`BadFile` (a :class:`NotARun`, a ``ValueError``) naming the file, the
line and the field or column, instead of a NaN where a number was cut off, a label taken
from the folder's name, an outcome ``'?'``, or a traceback from the ``csv`` or ``json``
module.  What is checked:

- the path: a folder (not a file, not a symbolic link loop, not missing);
- ``manifest.json``: JSON text (UTF-8), an object, its known keys of the type wmrctl
  writes (``kind``, ``command``, ``name``, ``started``, ``timings``, ``overrides``,
  ``undecodable``, ...; the strings ``undecodable`` names are given back exactly, see
  :mod:`wmrctl.outputs.names`),
  a ``kind`` this wmrctl knows and a results ``format`` it can read (a folder of a newer
  wmrctl is refused, naming both versions; a folder from before the format number was
  recorded is read as format 1);
- a CSV table (``metrics.csv``, ``summary.csv``, ...): UTF-8 (a byte-order mark and CRLF
  line ends are accepted, as a spreadsheet saves them), a header without empty or repeated
  names, every row as long as the header, the columns a reader needs, and a number (or an
  empty cell, NaN) in every metric column (:data:`NUMERIC_COLUMNS`);
- a time series: as a table, all numbers, a column ``t`` that is finite and increasing;
- a YAML copy (``config.yaml``, ``scenario-*.yaml``): read by the one YAML reader
  (:mod:`wmrctl.scenario.loader`), a mapping.
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import re
from pathlib import Path

import numpy as np

from .._version import __version__

RESULTS_FORMAT = 1
"""The layout of a results folder this wmrctl writes (recorded as ``format`` in its
manifest) and the newest it reads.  Raise it when a reader of an older wmrctl would
misread a folder of the new layout."""

KINDS = ("simulate", "compare", "sweep", "reproduce", "plot", "tune", "falsify")

def _numeric_columns() -> frozenset[str]:
    from ..scenario.metric_names import METRIC_COLUMNS

    return frozenset(METRIC_COLUMNS) | {"outcome_t", "t_end"}


NUMERIC_COLUMNS = _numeric_columns()
"""Columns of a results table that hold numbers (or an empty cell, NaN): the metrics, the
outcome's time and the end of the run.  The others hold text or a swept value, which may
be text (a preset, a list as JSON)."""


class NotARun(ValueError):
    """The path is not a results folder (no manifest, or a manifest that cannot be read)."""


class BadFile(NotARun):
    """A file of a results folder that cannot be read back (cut off, edited, not ours)."""


def _why_not_readable(path: Path) -> str | None:
    """Why ``path`` cannot be opened as a file, or ``None``."""
    from ..scenario import guards

    why = guards.missing(path)
    if why is not None:
        return why
    if path.is_dir():
        return "is a directory, expected a file"
    return None


def read_bytes(path: Path) -> bytes:
    """The bytes of a file of a results folder; :class:`BadFile` naming it otherwise."""
    path = Path(path)
    why = _why_not_readable(path)
    if why is not None:
        raise BadFile(f"{path}: {why}")
    try:
        return path.read_bytes()
    except OSError as exc:
        raise BadFile(f"{path}: cannot be read ({exc.strerror or exc})") from None


def read_text(path: Path) -> str:
    """A file's text: UTF-8 (a byte-order mark is dropped); CRLF line ends become LF."""
    raw = read_bytes(path)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise BadFile(f"{path}:{line}: not UTF-8 text (byte {exc.start})") from None
    text = text.replace("\r\n", "\n")
    bad = _CONTROL.search(text)
    if bad:
        line = text.count("\n", 0, bad.start()) + 1
        col = bad.start() - (text.rfind("\n", 0, bad.start()) + 1) + 1
        raise BadFile(f"{path}:{line}:{col}: control character {bad.group()!r} (the file is not text wmrctl wrote)")
    return text


_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")


def check_folder(folder: Path) -> Path:
    """``folder`` if it is a directory; :class:`NotARun` saying what it is otherwise."""
    from ..scenario import guards

    folder = Path(folder)
    why = guards.missing(folder)
    if why is not None:
        raise NotARun(f"{folder}: {why.replace('no such file', 'no such folder')}")
    if not folder.is_dir():
        raise NotARun(f"{folder}: is a file, not a results folder")
    return folder


# -- manifest.json -------------------------------------------------------------------------

def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _is_strings(v) -> bool:
    return isinstance(v, list) and all(isinstance(x, str) for x in v)


MANIFEST_TYPES = {
    "kind": (lambda v: isinstance(v, str), "text"),
    "format": (lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1, "a whole number from 1"),
    "wmrctl_version": (lambda v: isinstance(v, str), "text"),
    "name": (lambda v: isinstance(v, str), "text"),
    "started": (lambda v: isinstance(v, str), "text (an ISO date and time)"),
    "command": (_is_strings, "a list of text"),
    "overrides": (_is_strings, "a list of text"),
    "timings": (lambda v: isinstance(v, dict), "an object"),
    "timings.total_s": (_is_number, "a number (seconds)"),
    "undecodable": (lambda v: isinstance(v, dict) and all(isinstance(x, str) and x.startswith("/") and isinstance(y, str)
                                                          for x, y in v.items()),
                    "an object of JSON pointers (\"/command/2\") to percent-encoded bytes"),
}
"""The manifest keys readers use, and the type each must have when present."""


def _json_line(text: str, key: str, nth: int = 1) -> int | None:
    """The line of the ``nth`` ``"key":`` in a JSON text, or ``None``."""
    found = list(re.finditer(r'"' + re.escape(key) + r'"\s*:', text))
    return text.count("\n", 0, found[nth - 1].start()) + 1 if len(found) >= nth else None


class _Repeated(Exception):
    def __init__(self, key: str):
        self.key = key


def _no_repeats(pairs: list) -> dict:
    """A JSON object whose keys are all different (the ``json`` module keeps the last)."""
    out: dict = {}
    for k, v in pairs:
        if k in out:
            raise _Repeated(k)
        out[k] = v
    return out


def _shown(v) -> str:
    s = json.dumps(v, default=str)
    return s if len(s) <= 60 else s[:57] + "..."


def read_manifest(folder: Path) -> dict:
    """The manifest of a results folder, its known keys checked (see :data:`MANIFEST_TYPES`)."""
    folder = check_folder(folder)
    p = folder / "manifest.json"
    if not os.path.lexists(p):
        inner = sum(1 for c in _subdirs(folder) if os.path.lexists(c / "manifest.json"))
        hint = (f"; it holds {inner} results folder(s): list them with wmrctl runs {folder}, or give one of them"
                if inner else "")
        raise NotARun(f"{folder}: not a results folder (no manifest.json){hint}")
    text = read_text(p)
    try:
        data = json.loads(text, object_pairs_hook=_no_repeats)
    except json.JSONDecodeError as exc:
        raise BadFile(f"{p}:{exc.lineno}:{exc.colno}: not valid JSON ({exc.msg})") from None
    except _Repeated as exc:
        line = _json_line(text, exc.key, nth=2)
        raise BadFile(f"{p}{f':{line}' if line else ''}: key {exc.key!r} is given twice in one object") from None
    if not isinstance(data, dict):
        raise BadFile(f"{p}: expected a JSON object, found {type(data).__name__}")
    for key, (ok, what) in MANIFEST_TYPES.items():
        head, _, leaf = key.partition(".")
        holder = data.get(head) if leaf else data
        name = leaf or head
        if isinstance(holder, dict) and name in holder and not ok(holder[name]):
            line = _json_line(text, name)
            raise BadFile(f"{p}{f':{line}' if line else ''}: {key}: expected {what}, got {_shown(holder[name])}")
    fmt = data.get("format", 1)
    if fmt > RESULTS_FORMAT:
        raise BadFile(f"{p}: written in results format {fmt} by wmrctl {data.get('wmrctl_version', '?')}; this wmrctl "
                      f"({__version__}) reads formats up to {RESULTS_FORMAT}: read it with a newer wmrctl")
    kind = data.get("kind")
    if kind is not None and kind not in KINDS:
        line = _json_line(text, "kind")
        raise BadFile(f"{p}{f':{line}' if line else ''}: kind: {kind!r} is not a "
                      f"command this wmrctl ({__version__}) writes ({', '.join(KINDS)}); the folder was written by wmrctl "
                      f"{data.get('wmrctl_version', '?')}")
    from .names import restore

    return restore(data)   # a file name that was not UTF-8: its exact text again, as the run had it


def command_of(manifest: dict) -> str:
    """The command that wrote a folder: recorded as ``kind``; older folders: from argv."""
    kind = manifest.get("kind")
    if kind in KINDS:
        return kind
    for word in manifest.get("command") or []:
        if word in KINDS:
            return word
    return "?"


def _subdirs(folder: Path) -> list[Path]:
    try:
        return [c for c in folder.iterdir() if c.is_dir()]
    except OSError:
        return []


# -- CSV tables ------------------------------------------------------------------------------

def read_rows(path: Path) -> tuple[list[str], list[tuple[int, list[str]]]]:
    """Header and ``(line, cells)`` rows of a CSV file, every row as long as the header."""
    text = read_text(path)
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = next(reader, None)
        if header is None:
            raise BadFile(f"{path}: empty (no header line)")
        seen: dict[str, int] = {}
        for j, name in enumerate(header):
            if name.strip() == "":
                raise BadFile(f"{path}:1: column {j + 1} of the header has no name")
            if name in seen:
                raise BadFile(f"{path}:1: column {name!r} is given twice in the header (columns {seen[name] + 1} and {j + 1})")
            seen[name] = j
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


def is_metric_column(name: str) -> bool:
    return name in NUMERIC_COLUMNS


def read_table(path: Path, needs: tuple[str, ...] = ()) -> list[dict[str, str]]:
    """Rows of a results table as dicts of text (empty list if the file does not exist):
    every metric column (see :data:`NUMERIC_COLUMNS`) holds numbers or empty cells, and the
    header has the columns in ``needs`` (a tuple in it: one of those)."""
    path = Path(path)
    if not os.path.lexists(path):
        return []
    header, rows = read_rows(path)
    missing = [c for c in needs if not (set(c) & set(header) if isinstance(c, tuple) else c in header)]
    if missing:
        names = [" or ".join(map(repr, c)) if isinstance(c, tuple) else repr(c) for c in missing]
        raise BadFile(f"{path}:1: no column {', '.join(names)} in the header ({', '.join(header)})")
    metric_cols = [j for j, name in enumerate(header) if is_metric_column(name)]
    for line, cells in rows:
        for j in metric_cols:
            _number(path, line, header[j], cells[j])
    return [dict(zip(header, cells)) for _, cells in rows]


def read_columns(path: Path) -> dict[str, np.ndarray]:
    """A ``timeseries.csv``: header line, then numbers; empty cells are NaN.  The sample
    times ``t`` are finite and increasing."""
    path = Path(path)
    header, rows = read_rows(path)
    if "t" not in header:
        raise BadFile(f"{path}:1: no column 't' (the sample times) in the header ({', '.join(header[:8])}"
                      f"{', ...' if len(header) > 8 else ''})")
    if not rows:
        raise BadFile(f"{path}: no samples (a header line only)")
    data = np.empty((len(rows), len(header)))
    for i, (line, cells) in enumerate(rows):
        for j, cell in enumerate(cells):
            data[i, j] = _number(path, line, header[j], cell)
    t = data[:, header.index("t")].tolist()
    for i, (line, _) in enumerate(rows):
        if not math.isfinite(t[i]) or (i and not t[i] > t[i - 1]):
            what = "not a finite number" if not math.isfinite(t[i]) else f"not after the previous sample ({t[i - 1]!r})"
            raise BadFile(f"{path}:{line}: column 't': {t[i]!r} is {what}; the sample times must increase")
    return {name: data[:, j].copy() for j, name in enumerate(header)}


# -- YAML copies -----------------------------------------------------------------------------

def read_yaml(path: Path) -> dict | None:
    """A YAML copy of a results folder (``config.yaml``, ``scenario-*.yaml``) as data, or
    ``None`` if the folder has none; read by the one YAML reader, so its errors name the
    line."""
    from ..scenario import loader

    path = Path(path)
    if not os.path.lexists(path):
        return None
    why = _why_not_readable(path)
    if why is not None:
        raise BadFile(f"{path}: {why}")
    try:
        doc = loader.read(path)
    except loader.ConfigError as exc:
        raise BadFile("; ".join(exc.lines)) from None
    if not isinstance(doc.data, dict):
        raise BadFile(f"{path}:1: expected a mapping of settings at the top level, found {type(doc.data).__name__}")
    return doc.data


__all__ = ["RESULTS_FORMAT", "KINDS", "NotARun", "BadFile", "check_folder", "read_manifest", "command_of",
           "read_table", "read_columns", "read_yaml", "read_text"]
