"""The one reader of a results folder, for everything that reads one back (``wmrctl runs``,
``show``, ``diff``, ``plot``, :func:`wmrctl.open_run`, :func:`wmrctl.find_runs`):
:func:`read_folder`.

A folder edited or damaged by hand is never read as something it is not: every problem is
a :class:`BadFile` (a :class:`NotARun`, a ``ValueError``) naming the file, the line and
the field or column, never a NaN where a number was cut off, a label taken from the
folder's name, a run left out, a hang or a traceback.  What is checked:

- every file: a regular file (a FIFO, a device or a socket is refused without being
  opened for a blocking read), of at most :data:`MAX_JSON_BYTES` (JSON) or
  :data:`MAX_TABLE_BYTES` (CSV), UTF-8 text (a byte-order mark and CRLF line ends are
  accepted, as a spreadsheet saves them) without control characters;
- ``manifest.json``: JSON nested at most :data:`MAX_JSON_DEPTH` deep, integers of at most
  :data:`MAX_INT_DIGITS` digits, no key twice in one object, an object whose known keys have
  the type wmrctl writes (:data:`MANIFEST_TYPES`; the strings ``undecodable`` names are given
  back exactly, see :mod:`wmrctl.outputs.names`), a ``kind`` this wmrctl knows and a results
  ``format`` it can read (a folder from before the format number was recorded is format 1);
- the results table (``metrics.csv``, ``summary.csv``, ...): a header without empty or
  repeated names, every row as long as the header, the columns a reader needs, a number
  (or an empty cell, NaN) in every metric column (:data:`NUMERIC_COLUMNS`), as many rows as
  the manifest declares (``job_count``, a compare's runs);
- every member file the table declares (each run's time series, each experiment's table):
  there, and a file; a time series read (:func:`read_columns`): all numbers, a column
  ``t`` finite and increasing;
- a YAML copy (``config.yaml``, ``scenario-*.yaml``): read by the config reader
  (:mod:`wmrctl.scenario.loader`), a mapping.
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._version import __version__
from ..scenario.metric_names import METRIC_COLUMNS

RESULTS_FORMAT = 1
"""The layout of a results folder this wmrctl writes (recorded as ``format`` in its
manifest) and the newest it reads.  Raise it when a reader of an older wmrctl would
misread a folder of the new layout."""

KINDS = ("simulate", "compare", "sweep", "reproduce", "plot", "tune", "falsify")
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
    from ..scenario import guards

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
    "job_count": (lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 0, "a whole number"),
    "noise_seed": (lambda v: v is None or isinstance(v, (int, dict)), "a seed or an object of seeds"),
    "undecodable": (lambda v: isinstance(v, dict) and all(isinstance(x, str) and x.startswith("/") and isinstance(y, str)
                                                          for x, y in v.items()),
                    "an object of JSON pointers (\"/command/2\") to percent-encoded bytes"),
}
"""The manifest keys readers use, and the type each must have when present."""


def _line_of(text: str, needle: str, nth: int = 1) -> str:
    """``:<line>`` of the ``nth`` occurrence of ``needle`` in ``text``, or ``""``."""
    at = -1
    for _ in range(nth):
        at = text.find(needle, at + 1)
        if at < 0:
            return ""
    return f":{text.count(NL, 0, at) + 1}"


NL, KIND_KEY = "\n", '"kind":'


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
            raise BadFile(f"{path}{_line_of(text, word)}: an integer of {len(word.lstrip('-')):,} digits "
                          f"(more than {MAX_INT_DIGITS})") from None
        raise BadFile(f"{path}{_line_of(text, json.dumps(word) + ':', 2) or _line_of(text, json.dumps(word), 2)}: "
                      f"key {word!r} is given twice in one object") from None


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
    data, text = read_json(p)
    if not isinstance(data, dict):
        raise BadFile(f"{p}: expected a JSON object, found {type(data).__name__}")
    for key, (ok, what) in MANIFEST_TYPES.items():
        head, _, leaf = key.partition(".")
        holder = data.get(head) if leaf else data
        name = leaf or head
        if isinstance(holder, dict) and name in holder and not ok(holder[name]):
            raise BadFile(f"{p}{_line_of(text, json.dumps(name) + ':')}: {key}: expected {what}, got {_shown(holder[name])}")
    fmt = data.get("format", 1)
    if fmt > RESULTS_FORMAT:
        raise BadFile(f"{p}: written in results format {fmt} by wmrctl {data.get('wmrctl_version', '?')}; this wmrctl "
                      f"({__version__}) reads formats up to {RESULTS_FORMAT}: read it with a newer wmrctl")
    kind = data.get("kind")
    if kind is not None and kind not in KINDS:
        raise BadFile(f"{p}{_line_of(text, KIND_KEY)}: kind: {kind!r} is not a command this wmrctl ({__version__}) "
                      f"writes ({', '.join(KINDS)}); the folder was written by wmrctl {data.get('wmrctl_version', '?')}")
    from .names import restore

    return restore(data)   # a file name that was not UTF-8: its exact text again, as the run had it


def command_of(manifest: dict) -> str:
    """The command that wrote a folder: recorded as ``kind``; older folders: from argv."""
    if manifest.get("kind") in KINDS:
        return manifest["kind"]
    return next((w for w in manifest.get("command") or [] if w in KINDS), "?")


def _subdirs(folder: Path) -> list[Path]:
    try:
        return [c for c in folder.iterdir() if c.is_dir()]
    except OSError:
        return []


# -- CSV tables ------------------------------------------------------------------------------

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
    from ..scenario import loader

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


# -- a whole folder --------------------------------------------------------------------------

def slug(label: str) -> str:
    """File-name form of a run label (``nndsc k,c x2`` -> ``nndsc_k_c_x2``)."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", label).strip("_") or "run"


_OUTCOME = ("outcome", "status")   # status: the column's name in folders of before the outcomes
TABLES = {"simulate": ("metrics.csv", ("run", _OUTCOME)), "compare": ("metrics.csv", ("run", _OUTCOME)),
          "reproduce": ("metrics.csv", ("experiment", "run", _OUTCOME)), "sweep": ("summary.csv", ("job", _OUTCOME)),
          "tune": ("comparison.csv", ("member", "gains", _OUTCOME)), "falsify": ("worst-case/metrics.csv", ("run", _OUTCOME))}
"""The results table every folder of a command has (plot has none), and the columns it needs."""


@dataclass
class Series:
    """A run of a folder with its time series: its label, the file, its row, its folder
    and the file of its scenario (if the command writes one)."""

    label: str
    path: Path
    row: dict[str, str]
    folder: Path
    scenario: Path | None = None


@dataclass
class Saved:
    """A results folder as read: manifest, kind, results table, config, runs with a time series."""

    folder: Path
    manifest: dict
    kind: str
    rows: list[dict[str, str]] = field(default_factory=list)
    config: dict | None = None
    series: list[Series] = field(default_factory=list)

    @property
    def label_of(self):
        """The label of each row: the run, the job, or ``member base``/``member best`` of a tune."""
        if self.kind == "tune":
            return lambda r: f"{r['member']} {r['gains']}"
        if self.kind == "reproduce":
            return lambda r: f"{r['experiment']}/{r['run']}"
        return lambda r: r.get("run") or r.get("job") or "?"


def _table(folder: Path, kind: str, name: str, needs: tuple) -> list[dict[str, str]]:
    p = folder / name
    rows = read_table(p, needs) if os.path.lexists(p) else []
    if not rows:
        raise BadFile(f"{p}: missing or without rows (every {kind} folder has one)")
    return rows


def _count(path: Path, what: str, declared: int, found: int) -> None:
    if declared != found:
        raise BadFile(f"{path}: {found} row(s), the manifest declares {declared} {what} (the file may be cut off)")


def read_folder(folder: Path) -> Saved:
    """Read and check a results folder: its manifest, its results table against what the
    manifest declares, its ``config.yaml``, and that every run the table lists has its
    time series (read by :func:`read_columns` when needed)."""
    folder = Path(folder)
    m = read_manifest(folder)
    kind = command_of(m)
    if kind == "?":
        raise BadFile(f"{folder / 'manifest.json'}: says neither which command wrote the folder (kind) nor a command "
                      "line that names one (command)")
    s = Saved(folder, m, kind, config=read_yaml(folder / "config.yaml"))
    if kind == "plot":
        return s
    name, needs = TABLES[kind]
    s.rows = _table(folder, kind, name, needs)
    if kind == "simulate":
        if len(s.rows) != 1:
            raise BadFile(f"{folder / name}: {len(s.rows)} rows; a simulate folder has one run")
        s.series = [Series(s.rows[0]["run"], folder / "timeseries.csv", s.rows[0], folder)]
    elif kind == "compare":
        if isinstance(m.get("noise_seed"), dict):
            _count(folder / name, "runs (noise_seed)", len(m["noise_seed"]), len(s.rows))
        s.series = [Series(r["run"], folder / f"timeseries-{slug(r['run'])}.csv", r, folder,
                           folder / f"scenario-{slug(r['run'])}.yaml") for r in s.rows]
    elif kind == "sweep":
        if "job_count" in m:
            _count(folder / name, "jobs (job_count)", m["job_count"], len(s.rows))
        ts = folder / "timeseries"                # saved with --save-timeseries only
        if os.path.lexists(ts) and not ts.is_dir():
            raise BadFile(f"{ts}: is a file, expected the folder of the jobs' time series")
        if ts.is_dir():                           # a failed job has no trajectory
            s.series = [Series(r["job"], ts / f"{slug(r['job'])}.csv", r, folder)
                        for r in s.rows if r.get("outcome") != "failed"]
    elif kind == "reproduce":
        for exp in dict.fromkeys(r["experiment"] for r in s.rows):
            sub = folder / exp
            runs = [r["run"] for r in s.rows if r["experiment"] == exp]
            sub_rows = _table(sub, kind, "metrics.csv", ("run", _OUTCOME))
            if [r["run"] for r in sub_rows] != runs:
                raise BadFile(f"{sub / 'metrics.csv'}: runs {', '.join(r['run'] for r in sub_rows)}; "
                              f"{folder / name} lists {', '.join(runs)} for {exp}")
            s.series += [Series(f"{exp}/{r['run']}", sub / f"timeseries-{slug(r['run'])}.csv", {"experiment": exp, **r},
                                sub) for r in sub_rows]
        s.rows = [x.row for x in s.series]
    elif kind == "falsify":
        s.series = [Series("worst-case", folder / "worst-case" / "timeseries.csv", s.rows[0], folder / "worst-case",
                           folder / "worst-case.yaml")]
    for p in [q for x in s.series for q in (x.path, x.scenario) if q is not None]:
        if not os.path.lexists(p):
            raise BadFile(f"{p}: missing (the results table lists its run)")
        present(p)
    return s


COMPARABLE = {"simulate": "runs", "compare": "runs", "sweep": "sweep", "reproduce": "reproduce", "tune": "tune",
              "falsify": "falsify"}
"""Folder kinds ``diff`` and ``plot`` set side by side: a simulate run beside a compare's runs."""


def comparable(kinds: list[str], what: str) -> None:
    """A :class:`NotARun` in one line when folders of these kinds cannot be set side by side."""
    if len({COMPARABLE.get(k, k) for k in kinds}) > 1 or "plot" in kinds:
        raise NotARun(f"{what} cannot set {' and '.join(f'a {k} folder' for k in dict.fromkeys(kinds))} side by side; "
                      "give folders of one kind (simulate and compare folders go together)")


__all__ = ["RESULTS_FORMAT", "KINDS", "NotARun", "BadFile", "Saved", "Series", "read_folder", "check_folder",
           "read_manifest", "command_of", "comparable", "read_table", "read_columns", "read_yaml", "read_text", "slug"]
