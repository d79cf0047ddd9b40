"""Past results folders as data: find them, read them back, filter them.

Nothing here keeps an index: every call reads the folders' own files (``manifest.json``,
``metrics.csv`` or ``summary.csv``, ``config.yaml``), so the listing can never go out of
step with the disk.  A results folder is any directory with a ``manifest.json`` whose
name does not start with the temporary prefix.
"""
from __future__ import annotations

import csv
import json
import math
from collections import Counter
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from .folders import TMP_PREFIX

KINDS = ("simulate", "compare", "sweep", "reproduce", "plot", "tune", "falsify")
KEY_METRICS = ("ss_max_abs_error_phi", "ss_max_abs_error_v")


class NotARun(ValueError):
    """The path is not a results folder (no manifest, or a manifest that cannot be read)."""


@dataclass
class RunRecord:
    """What ``wmrctl runs`` shows of one results folder."""

    folder: Path
    command: str
    name: str
    controllers: list[str]
    outcomes: dict[str, int]
    metrics: dict[str, float]
    started: str
    wall_s: float
    overrides: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {
            "folder": str(self.folder), "command": self.command, "name": self.name,
            "controllers": self.controllers, "outcomes": self.outcomes,
            "metrics": {k: (None if (isinstance(v, float) and math.isnan(v)) else v) for k, v in self.metrics.items()},
            "started": self.started, "wall_s": self.wall_s, "overrides": self.overrides,
        }


def read_manifest(folder: Path) -> dict:
    p = Path(folder) / "manifest.json"
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise NotARun(f"{folder}: not a results folder (no manifest.json)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise NotARun(f"{folder}: manifest.json cannot be read ({exc})") from None
    if not isinstance(data, dict):
        raise NotARun(f"{folder}: manifest.json is not an object")
    return data


def command_of(manifest: dict) -> str:
    """The command that wrote a folder: recorded as ``kind``; older folders: from argv."""
    kind = manifest.get("kind")
    if kind in KINDS:
        return kind
    for word in manifest.get("command") or []:
        if word in KINDS:
            return word
    return "?"


def read_table(path: Path) -> list[dict[str, str]]:
    """Rows of a CSV file as dicts of text (empty list if it does not exist)."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            return list(csv.DictReader(fh))
    except FileNotFoundError:
        return []


def number(text: str | None) -> float:
    """A CSV cell as a float; empty means NaN (undefined)."""
    if text is None or text == "":
        return math.nan
    try:
        return float(text)
    except ValueError:
        return math.nan


def metric_rows(folder: Path) -> list[dict[str, str]]:
    """``metrics.csv`` (simulate, compare, reproduce), ``summary.csv`` (sweep),
    ``comparison.csv`` (tune: base and best on every member) or the worst case's
    ``metrics.csv`` (falsify)."""
    folder = Path(folder)
    for name in ("metrics.csv", "summary.csv", "comparison.csv", "worst-case/metrics.csv"):
        rows = read_table(folder / name)
        if rows:
            return rows
    return []


def _outcome(row: dict[str, str]) -> str:
    return row.get("outcome") or row.get("status") or "?"


def record(folder: Path) -> RunRecord:
    """Read one results folder into a :class:`RunRecord`."""
    folder = Path(folder)
    m = read_manifest(folder)
    rows = metric_rows(folder)
    controllers = list(dict.fromkeys(r.get("controller", "") for r in rows if r.get("controller")))
    outcomes = dict(Counter(_outcome(r) for r in rows))
    key = {}
    for k in KEY_METRICS:
        vals = [number(r.get(k)) for r in rows]
        vals = [v for v in vals if not math.isnan(v)]
        key[k] = max(vals) if vals else math.nan
    timings = m.get("timings") or {}
    return RunRecord(
        folder=folder, command=command_of(m), name=str(m.get("name") or folder.name),
        controllers=controllers, outcomes=outcomes, metrics=key,
        started=str(m.get("started", "")), wall_s=float(timings.get("total_s", math.nan)),
        overrides=list(m.get("overrides") or []),
    )


def find(results_dir: Path) -> list[Path]:
    """Results folders directly under ``results_dir``, oldest first (by start time, then name)."""
    d = Path(results_dir)
    if not d.is_dir():
        raise NotARun(f"{results_dir}: not a directory")
    out = []
    for p in sorted(d.iterdir()):
        if p.name.startswith(TMP_PREFIX) or not p.is_dir():
            continue
        if (p / "manifest.json").is_file():
            out.append(p)
    return out


def _since(text: str) -> datetime:
    try:
        return datetime.fromisoformat(text)
    except ValueError:
        raise ValueError(f"--since {text!r}: expected a date or time such as 2026-12-13 or 2026-12-13T10:00") from None


def select(records: list[RunRecord], name: str | None = None, since: str | None = None,
           outcome: str | None = None, command: str | None = None) -> list[RunRecord]:
    """Filter records: ``name`` is a substring, ``since`` an ISO date/time, ``outcome`` a
    name that at least one run of the folder has, ``command`` one of :data:`KINDS`."""
    t0 = _since(since) if since else None
    out = []
    for r in records:
        if name and name not in r.name and name not in r.folder.name:
            continue
        if command and r.command != command:
            continue
        if outcome and not r.outcomes.get(outcome):
            continue
        if t0 is not None:
            try:
                if datetime.fromisoformat(r.started) < t0:
                    continue
            except ValueError:
                continue
        out.append(r)
    return out


def resolve(spec: str | Path, results_dir: Path) -> Path:
    """A run given as a path, or as a folder name (or unique prefix or suffix) under
    ``results_dir``."""
    p = Path(spec)
    if (p / "manifest.json").is_file():
        return p
    d = Path(results_dir)
    cand = d / str(spec)
    if (cand / "manifest.json").is_file():
        return cand
    if d.is_dir():
        hits = [f for f in find(d) if f.name.startswith(str(spec)) or f.name.endswith(str(spec))]
        if len(hits) == 1:
            return hits[0]
        if len(hits) > 1:
            raise NotARun(f"{spec}: matches {len(hits)} folders under {d}: " + ", ".join(h.name for h in hits[:5]))
    raise NotARun(f"{spec}: no results folder of that name (looked in {d} too)")


MAX_NAME = 80


def run_name(name: str, overrides: list[str] | tuple[str, ...] = ()) -> str:
    """A folder name that says what ran, in the manner of Hydra's ``override_dirname``:
    the scenario name, then each override as ``leaf=value`` (``plant.k_scale=2`` ->
    ``k_scale=2``), joined by ``-``.  When that would be longer than :data:`MAX_NAME`
    characters, a short hash of the overrides stands in for them (the manifest always
    lists them in full)."""
    import hashlib
    import re

    if not overrides:
        return name
    parts = []
    for o in overrides:
        key, _, value = o.partition("=")
        leaf = key.strip().split(".")[-1]
        # a list value keeps its commas and loses its brackets and spaces: k1=[5, 20] -> k1=5,20
        v = re.sub(r"\s*,\s*", ",", value.strip())
        if v.startswith("[") and v.endswith("]"):
            v = v[1:-1]
        parts.append(re.sub(r"[^A-Za-z0-9._=+,-]+", "_", f"{leaf}={v}").strip("_"))
    full = "-".join([name] + parts)
    if len(full) <= MAX_NAME:
        return full
    digest = hashlib.sha256("\n".join(overrides).encode()).hexdigest()[:8]
    return f"{name[:MAX_NAME - 12]}-o{digest}"
