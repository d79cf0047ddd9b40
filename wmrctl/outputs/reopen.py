"""Read a results folder back into the data objects a run returns (:mod:`.result`).

The CSV cells are written in a round-trip-exact form, so the arrays read back are the
doubles the engine produced, bit for bit (tested).
"""
from __future__ import annotations

import math
import re
from pathlib import Path

from .catalog import command_of, metric_rows, number, read_manifest
from .result import Result, Results
from .saved import BadFile, NotARun, read_columns, read_yaml  # noqa: F401 (BadFile, read_columns: re-exported)

SKIP = {"run", "job", "controller", "status", "outcome", "outcome_t", "reason", "experiment", "label"}


def slug(label: str) -> str:
    """File-name form of a run label (``nndsc k,c x2`` -> ``nndsc_k_c_x2``)."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", label).strip("_") or "run"


def _metrics_of(row: dict[str, str]) -> dict[str, float]:
    return {k: number(v) for k, v in row.items() if k not in SKIP and not k.startswith(("plant.", "controller.", "axis."))
            and "." not in k}


def _result(label: str, ts_path: Path, row: dict[str, str] | None, folder: Path, scenario=None) -> Result:
    cols = read_columns(ts_path)
    row = row or {}
    return Result.from_columns(
        label, cols, metrics=_metrics_of(row), outcome=row.get("outcome") or row.get("status") or "?",
        outcome_time=number(row.get("outcome_t")), scenario=scenario, folder=folder)


def _yaml(p: Path):
    return read_yaml(p)


def _rows(folder: Path, kind: str) -> list[dict[str, str]]:
    """The folder's results table; a folder of ``kind`` without one is damaged."""
    return metric_rows(folder, kind)


def _series(folder: Path, name: str) -> Path:
    """The time series file of a run the results table lists: it must be there."""
    p = folder / name
    if not p.exists() and not p.is_symlink():
        raise BadFile(f"{p}: missing (the results table lists its run)")
    return p


def _config(folder: Path):
    return _yaml(folder / "config.yaml")


def open_folder(folder: Path | str) -> Result | Results:
    """The :class:`Result` of a ``simulate`` folder, or the :class:`Results` of a
    ``compare``, ``sweep`` or ``reproduce`` folder."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    kind = command_of(manifest)
    cfg = _config(folder)
    if kind == "simulate":
        rows = _rows(folder, kind)
        if len(rows) != 1:
            raise BadFile(f"{folder / 'metrics.csv'}: {len(rows)} rows; a simulate folder has one run")
        row = rows[0]
        return _result(row["run"], _series(folder, "timeseries.csv"), row, folder, cfg)
    if kind == "compare":
        rows = _rows(folder, kind)
        runs = [_result(r["run"], _series(folder, f"timeseries-{slug(r['run'])}.csv"), r, folder,
                        _yaml(folder / f"scenario-{slug(r['run'])}.yaml"))
                for r in rows]
        return Results("compare", runs, [_typed(r) for r in rows], folder)
    if kind == "sweep":
        rows = _rows(folder, kind)
        runs = []
        ts_dir = folder / "timeseries"                # saved with --save-timeseries only
        if ts_dir.exists() and not ts_dir.is_dir():
            raise BadFile(f"{ts_dir}: is a file, expected the folder of the jobs' time series")
        for r in rows:
            if ts_dir.is_dir() and r.get("outcome") != "failed":   # a failed job has no trajectory
                runs.append(_result(r["job"], _series(ts_dir, f"{slug(r['job'])}.csv"), r, folder))
        return Results("sweep", runs, [_typed(r) for r in rows], folder)
    if kind == "reproduce":
        runs, rows = [], []
        for sub in sorted(p for p in folder.iterdir() if p.is_dir() and (p / "metrics.csv").is_file()):
            for r in metric_rows(sub):
                ts = sub / f"timeseries-{slug(r['run'])}.csv"
                if ts.is_file():
                    runs.append(_result(f"{sub.name}/{r['run']}", ts, r, sub))
                rows.append({"experiment": sub.name, **_typed(r)})
        return Results("reproduce", runs, rows, folder)
    if kind == "tune":
        return Results("tune", [], [_typed(r) for r in _rows(folder, kind)], folder)
    if kind == "falsify":
        sub = folder / "worst-case"
        rows = _rows(folder, kind)
        runs = [_result("worst-case", sub / "timeseries.csv", rows[0] if rows else None, sub, _yaml(folder / "worst-case.yaml"))] \
            if (sub / "timeseries.csv").is_file() else []
        return Results("falsify", runs, [_typed(r) for r in rows], folder)
    if kind == "?":
        raise BadFile(f"{folder / 'manifest.json'}: says neither which command wrote the folder (kind) nor a command "
                      "line that names one (command)")
    raise NotARun(f"{folder}: written by wmrctl {kind}, which holds no runs to read back")


def _typed(row: dict[str, str]) -> dict:
    out: dict = {}
    for k, v in row.items():
        if k in ("run", "job", "controller", "status", "outcome", "reason", "label", "experiment", "member", "gains"):
            out[k] = v
        else:
            x = number(v)
            out[k] = v if (math.isnan(x) and v not in ("", None)) else x
    return out
