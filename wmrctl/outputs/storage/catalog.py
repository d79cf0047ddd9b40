"""Past results folders as data: find them, read them back, filter them.  No index: every
call reads the folders' own files, so the listing never goes out of step with the disk."""
from __future__ import annotations

import math
import os
from collections import Counter
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from ..._fs import TMP_PREFIX
from .folders import aware
from .saved import KINDS, NotARun, check_folder, read_folder, read_manifest

KEY_METRICS = ("ss_max_abs_error_phi", "ss_max_abs_error_v")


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


def number(text: str | None) -> float:
    """A CSV cell as a float; empty means NaN (undefined).  The tables are checked when
    read (:func:`wmrctl.outputs.storage.saved.read_table`), so a cell that is not a number is
    text (a swept preset, a reason)."""
    try:
        return float(text) if text else math.nan
    except ValueError:
        return math.nan


def record(folder: Path) -> RunRecord:
    """Read one results folder (:func:`~wmrctl.outputs.storage.saved.read_folder`) into a
    :class:`RunRecord`; a tune's errors are those of its best gains."""
    s = read_folder(folder)
    m, rows = s.manifest, s.rows
    shown = [r for r in rows if r.get("gains") == "best"] or rows
    key = {}
    for k in KEY_METRICS:
        vals = [v for v in (number(r.get(k)) for r in shown) if not math.isnan(v)]
        key[k] = max(vals) if vals else math.nan
    return RunRecord(
        folder=s.folder, command=s.kind, name=str(m.get("name") or s.folder.name),
        controllers=list(dict.fromkeys(r["controller"] for r in rows if r.get("controller"))),
        outcomes=dict(Counter(r.get("outcome") or r.get("status") or "?" for r in rows)), metrics=key,
        started=str(m.get("started", "")), wall_s=float((m.get("timings") or {}).get("total_s", math.nan)),
        overrides=list(m.get("overrides") or []),
    )


def find(results_dir: Path) -> list[Path]:
    """Results folders directly under ``results_dir``, by name (:func:`select` orders their records by start time)."""
    d = Path(results_dir)
    try:
        check_folder(d)
    except NotARun:
        from ...scenario import guards

        why = guards.missing(d)
        raise NotARun(f"{results_dir}: {why.replace('no such file', 'no such directory') if why else 'not a directory'}") from None
    out = []
    for p in sorted(d.iterdir()):
        if p.name.startswith(TMP_PREFIX) or not p.is_dir():
            continue
        if os.path.lexists(p / "manifest.json"):   # a damaged one too: record() says what is wrong with it
            out.append(p)
    return out


def _iso(text: str) -> datetime:
    """An ISO date and time; a final ``Z`` (UTC), which Python 3.10 does not read, too."""
    return datetime.fromisoformat(text[:-1] + "+00:00" if text.endswith(("Z", "z")) else text)


def _since(text: str) -> datetime:
    try:
        return _iso(text)
    except ValueError:
        raise ValueError(f"--since {text!r}: expected a date or time such as 2026-12-13 or 2026-12-13T10:00") from None


def check_filters(outcome: str | None, command: str | None, prefix: str = "--") -> None:
    """``outcome`` and ``command`` filters name things that exist (checked before any folder
    is read); the message names them as options (``--outcome``), or with ``prefix=""`` as
    the API's arguments."""
    from ..analysis.outcomes import JOB_OUTCOMES

    outcomes = JOB_OUTCOMES + ("not ok",)   # a tune member's row is ok or not ok
    if outcome is not None and outcome not in outcomes:
        raise ValueError(f"{prefix}outcome {outcome!r}: not an outcome; choose from {', '.join(outcomes)}")
    if command is not None and command not in KINDS:
        raise ValueError(f"{prefix}command {command!r}: not a command that writes results folders; choose from {', '.join(KINDS)}")


def select(records: list[RunRecord], name: str | None = None, since: str | None = None,
           outcome: str | None = None, command: str | None = None) -> list[RunRecord]:
    """Filter records: ``name`` is a substring, ``since`` an ISO date/time, ``outcome`` a
    name that at least one run of the folder has, ``command`` one of :data:`KINDS`.  An
    outcome or command that does not exist is a ``ValueError`` (it would match nothing)."""
    check_filters(outcome, command)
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
                if aware(_iso(r.started)) < aware(t0):
                    continue
            except ValueError:
                continue
        out.append(r)
    return sorted(out, key=_instant)


def _instant(r: RunRecord) -> tuple:
    """Sort key of a record: its start as an instant (without an offset: local time), so that
    folders of two time zones come in the order they ran; an unreadable start comes last."""
    try:
        return (0, aware(_iso(r.started)).timestamp())
    except ValueError:
        return (1, 0.0)


def resolve(spec: str | Path, results_dir: Path) -> Path:
    """A run given as a path, or as a folder name (or unique prefix or suffix) under
    ``results_dir``."""
    p = Path(spec)
    if os.path.lexists(p / "manifest.json"):   # damaged or not: the reader says what is wrong with it
        return p
    d = Path(results_dir)
    cand = d / str(spec)
    if os.path.lexists(cand / "manifest.json"):
        return cand
    if d.is_dir() and str(spec):
        hits = [f for f in find(d) if f.name.startswith(str(spec)) or f.name.endswith(str(spec))]
        if len(hits) == 1:
            return hits[0]
        if len(hits) > 1:
            raise NotARun(f"{spec}: matches {len(hits)} folders under {d}: " + ", ".join(h.name for h in hits[:5]))
    if os.path.lexists(p):      # there, but not a results folder: a file, a link loop, a folder of folders
        read_manifest(p)
    raise NotARun(f"{spec}: no results folder of that name (looked in {d} too)")


MAX_NAME = 80


def run_name(name: str, overrides: list[str] | tuple[str, ...] = ()) -> str:
    """A folder name that says what ran: the scenario name, then each override as
    ``leaf=value``, joined by ``-``; a short hash of the overrides when longer than :data:`MAX_NAME`."""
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
