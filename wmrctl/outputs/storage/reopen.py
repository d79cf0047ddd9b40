"""A results folder read back (:func:`~wmrctl.outputs.storage.saved.read_folder`) into the data
objects a run returns (:mod:`.result`), its arrays bit for bit the engine's."""
from __future__ import annotations

import math
from pathlib import Path

from .catalog import number
from .result import Result, Results
from .readers import NotARun, read_columns, read_yaml
from .saved import Saved, read_folder

TEXT = {"run", "job", "controller", "status", "outcome", "reason", "label", "experiment", "member", "gains"}


def _typed(row: dict[str, str]) -> dict:
    """A row's numbers as floats; text (a label, a swept preset) as it is."""
    out: dict = {}
    for k, v in row.items():
        x = math.nan if k in TEXT else number(v)
        out[k] = v if k in TEXT or (math.isnan(x) and v not in ("", None)) else x
    return out


def _metrics(row: dict[str, str]) -> dict[str, float]:
    return {k: number(v) for k, v in row.items() if k not in TEXT | {"outcome_t"} and "." not in k}


def open_folder(folder: Path | str) -> Result | Results:
    """The :class:`Result` of a ``simulate`` folder, or the :class:`Results` of a
    ``compare``, ``sweep``, ``reproduce``, ``tune`` or ``falsify`` folder."""
    return open_saved(read_folder(Path(folder)))


def open_saved(s: Saved) -> Result | Results:
    """:func:`open_folder` of a folder already read: its time series read too."""
    if s.kind == "plot":
        raise NotARun(f"{s.folder}: written by wmrctl plot, which holds no runs to read back")
    runs = []
    for x in s.series:
        scenario = s.config if s.kind == "simulate" else read_yaml(x.scenario, required=True) if x.scenario else None
        runs.append(Result.from_columns(
            x.label, read_columns(x.path), metrics=_metrics(x.row), outcome=x.row.get("outcome") or x.row.get("status"),
            outcome_time=number(x.row.get("outcome_t")), scenario=scenario, folder=x.folder))
    if s.kind == "simulate":
        return runs[0]
    return Results(s.kind, runs, [_typed(r) for r in s.rows], s.folder)
