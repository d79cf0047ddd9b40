"""Results folders and their files: built under a temporary name and published as
``<YYYYmmdd-HHMMSS>-<name>[-N]`` when complete (:func:`staging`); CSV numbers in their
shortest round-trip form (``repr(float)``), so the same scenario gives the same bytes.
"""
from __future__ import annotations

import csv
import io
import json
import math
import platform
import subprocess
import sys
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path

import numpy as np

from ... import _fs
from ..._fs import atomic_folder
from ..._version import __version__
from .saved import RESULTS_FORMAT


def write_text(path: Path, text: str) -> None:
    """Write a text file atomically (:func:`wmrctl._fs.write_text`)."""
    _fs.write_text(path, text)


def fmt(x) -> str:
    """Deterministic text of one CSV cell: empty for NaN/None, JSON for a list or mapping."""
    if x is None:
        return ""
    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        xf = float(x)
        if math.isnan(xf):
            return ""
        if xf == 0.0:
            return "0"
        text = repr(xf)  # the shortest text that reads back as the same double
        return text[:-2] if text.endswith(".0") else text
    if isinstance(x, (list, tuple, dict)):   # a list or a section (a swept disturbances list): JSON, as compare writes it
        return json.dumps(x, separators=(", ", ": "))
    return str(x)


def write_csv(path: Path, header: list[str], rows) -> None:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for row in rows:
        w.writerow([fmt(v) for v in row])
    write_text(path, buf.getvalue())


def write_columns(path: Path, columns: dict[str, np.ndarray]) -> None:
    """Write equal-length columns; NaN cells are left empty."""
    names = list(columns)
    n = len(next(iter(columns.values()))) if columns else 0
    cols = [[fmt(v) for v in np.asarray(columns[c]).tolist()] for c in names]
    buf = io.StringIO()
    buf.write(",".join(names) + "\n")
    for i in range(n):
        buf.write(",".join(col[i] for col in cols) + "\n")
    write_text(path, buf.getvalue())


def git_state(here: Path | None = None) -> tuple[str | None, bool | None]:
    """``(commit, dirty)`` of the git checkout this package runs from (dirty: ``wmrctl/``
    differs from it); ``(None, None)`` for an installed package or when git cannot tell."""
    here = Path(here) if here is not None else Path(__file__).resolve().parents[2]   # the folder holding wmrctl/

    def git(*args):
        return subprocess.run(["git", "-C", str(here), *args], capture_output=True, text=True, timeout=5)

    try:
        out = git("rev-parse", "--show-toplevel", "HEAD")
        lines = out.stdout.splitlines()
        if out.returncode != 0 or len(lines) != 2 or Path(lines[0]).resolve() != here.resolve():
            return None, None
        status = git("status", "--porcelain", "--", "wmrctl")
    except (OSError, subprocess.SubprocessError, ValueError):
        return None, None
    return lines[1].strip() or None, (bool(status.stdout.strip()) if status.returncode == 0 else None)


def package_versions() -> dict[str, str]:
    from importlib import metadata

    out = {}
    for name in ("numpy", "scipy", "numba", "llvmlite", "pydantic", "pyyaml", "typer", "rich", "matplotlib"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def aware(t: datetime) -> datetime:
    """``t`` with its UTC offset: a naive time (``datetime.now()``) is local time."""
    return t if t.tzinfo is not None else t.astimezone()


def manifest(command: list[str], started: datetime, timings: dict, extra: dict | None = None) -> dict:
    commit, dirty = git_state()
    m = {
        "format": RESULTS_FORMAT,   # the folder's layout: readers refuse a format newer than theirs
        "wmrctl_version": __version__,
        "git_commit": commit,
        "git_dirty": dirty,         # wmrctl/ differs from that commit (None: not run from a git checkout)
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "packages": package_versions(),
        "command": command,
        "started": aware(started).isoformat(timespec="seconds"),   # with its UTC offset: "...T10:00:00+01:00"
        "timings": timings,
    }
    m.update(extra or {})
    return m


def write_json(path: Path, data) -> None:
    """JSON of ``data``; a string that is not UTF-8 (a file name) is written readable and
    recorded exactly under ``"undecodable"`` (:func:`wmrctl.outputs.storage.names.json_ready`)."""
    from .names import json_ready

    write_text(path, json.dumps(json_ready(data), indent=2, sort_keys=False, default=str) + "\n")


@contextmanager
def staging(results_dir: Path, name: str, stamp: datetime | None = None):
    """Yield ``(tmp, holder)``: a temporary folder in ``results_dir``, published when the
    block ends normally as ``<stamp>-<name>[-N]`` (``holder["path"]``), removed otherwise."""
    def names():
        base = f"{(stamp or datetime.now()).strftime('%Y%m%d-%H%M%S')}-{name}"
        yield base
        yield from (f"{base}-{n}" for n in range(2, 10_000))

    with atomic_folder(results_dir, name, names()) as staged:
        yield staged
