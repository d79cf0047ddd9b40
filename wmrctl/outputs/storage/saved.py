"""The one reader of a results folder (:func:`read_folder`), for everything that reads one
back, on the strict readers of one file (:mod:`.readers`): a folder edited or damaged by
hand is a :class:`BadFile` naming the file, the line and the field, never misread.  It
checks the manifest's keys (:data:`MANIFEST_TYPES`), kind and format, the results table of
its kind (:data:`TABLES`) against the manifest, and every member file the table declares.
"""
from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..._version import __version__
from .readers import BadFile, NotARun, line_of, present, read_json, read_table, read_yaml

RESULTS_FORMAT = 1
"""The results folder layout this wmrctl writes (``format`` in the manifest) and the newest
it reads; raised when an older reader would misread the new layout."""

KIND_KEY = '"kind":'
KINDS = ("simulate", "compare", "sweep", "reproduce", "plot", "tune", "falsify")

def check_folder(folder: Path) -> Path:
    """``folder`` if it is a directory; :class:`NotARun` saying what it is otherwise."""
    from ...scenario import guards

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
            raise BadFile(f"{p}{line_of(text, json.dumps(name) + ':')}: {key}: expected {what}, got {_shown(holder[name])}")
    fmt = data.get("format", 1)
    if fmt > RESULTS_FORMAT:
        raise BadFile(f"{p}: written in results format {fmt} by wmrctl {data.get('wmrctl_version', '?')}; this wmrctl "
                      f"({__version__}) reads formats up to {RESULTS_FORMAT}: read it with a newer wmrctl")
    kind = data.get("kind")
    if kind is not None and kind not in KINDS:
        raise BadFile(f"{p}{line_of(text, KIND_KEY)}: kind: {kind!r} is not a command this wmrctl ({__version__}) "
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
    """A run of a folder with its time series file, its row and its scenario file (if any)."""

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
    """Read and check a results folder (see the module docstring); the time series are read
    by :func:`read_columns` when needed."""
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


__all__ = ["RESULTS_FORMAT", "KINDS", "Saved", "Series", "read_folder", "check_folder", "read_manifest", "command_of",
           "comparable", "slug"]
