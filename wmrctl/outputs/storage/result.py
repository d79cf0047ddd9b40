r"""Results as data objects, the same whether a run was just made or read back from disk:
:class:`Result` (one run) and :class:`Results` (the runs of a compare, sweep or
reproduction, with a ``summary`` table); pandas is imported only by ``to_pandas()``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np


DEFAULT_SIGNALS = ("v", "phi", "u_r", "u_l")


def _pandas():
    try:
        import pandas as pd
    except ImportError:  # pragma: no cover - depends on the install
        raise ImportError("to_pandas() needs pandas: pip install pandas (or pip install 'wmrctl[pandas]')") from None
    return pd


@dataclass
class Result:
    """One finished run.

    Attributes
    ----------
    label : name of the run (the controller, or ``controller variant`` in a compare)
    t : sample times (s)
    signals : sampled columns other than ``t`` (``v``, ``phi``, ``u_r``, ``k_hat``, ...)
    metrics : metric name -> value (NaN where undefined)
    outcome : ``ok`` or what went wrong (``diverged``, ...)
    outcome_time : time of the outcome's event (s), NaN for ``ok`` (``outcome_t`` in the CSV files)
    scenario : the resolved scenario, as a validated model or as plain data
    folder : the results folder it lives in, if any
    """

    label: str
    t: np.ndarray
    signals: dict[str, np.ndarray]
    metrics: dict[str, float] = field(default_factory=dict)
    outcome: str = "ok"
    outcome_time: float = math.nan
    scenario: Any = None
    folder: Path | None = None

    @classmethod
    def from_columns(cls, label: str, columns: dict[str, np.ndarray], **kw) -> Result:
        cols = dict(columns)
        t = np.asarray(cols.pop("t"))
        return cls(label=label, t=t, signals={k: np.asarray(v) for k, v in cols.items()}, **kw)

    def columns(self) -> dict[str, np.ndarray]:
        """``t`` and every signal, in file order."""
        return {"t": self.t, **self.signals}

    def __getitem__(self, name: str) -> np.ndarray:
        return self.t if name == "t" else self.signals[name]

    @property
    def ok(self) -> bool:
        return self.outcome == "ok"

    def to_pandas(self):
        """The time series as a DataFrame: one column per signal, ``t`` first."""
        return _pandas().DataFrame(self.columns())

    def plot(self, signals=DEFAULT_SIGNALS, fig=None, title: str | None = None):
        """Each signal against time, with its reference where one exists, drawn as
        ``wmrctl plot --signals`` draws it (:func:`plot_runs`); returns the
        :class:`matplotlib.figure.Figure` (no pyplot state is touched)."""
        return plot_runs([self], signals, fig=fig, title=title)

    def __repr__(self) -> str:
        return (f"Result({self.label!r}, {self.t.size} samples to t = {self.t[-1]:g} s, "
                f"outcome={self.outcome!r}, {len(self.signals)} signals)")


@dataclass
class Results:
    """The runs of a compare, sweep or reproduction, and their summary rows."""

    command: str
    runs: list[Result]
    rows: list[dict[str, Any]]
    folder: Path | None = None

    def __iter__(self):
        return iter(self.runs)

    def __len__(self) -> int:
        return len(self.runs)

    def __getitem__(self, key):
        if isinstance(key, str):
            for r in self.runs:
                if r.label == key:
                    return r
            raise KeyError(f"no run labelled {key!r}; runs: {[r.label for r in self.runs]}")
        return self.runs[key]

    @property
    def summary(self):
        """One row per run (or sweep job): outcome and every metric, as a DataFrame."""
        return _pandas().DataFrame(self.rows)

    def to_pandas(self):
        """Every run's time series stacked, with a ``run`` column (long format)."""
        pd = _pandas()
        frames = [r.to_pandas().assign(run=r.label) for r in self.runs]
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    def plot(self, signals=DEFAULT_SIGNALS, fig=None, title: str | None = None):
        """The runs' signals overlaid, one panel per signal, each run in its colour of the
        folder's figures (:func:`plot_runs`); titled by the folder's name or the command."""
        return plot_runs(self.runs, signals, fig=fig, title=title or (self.folder.name if self.folder else self.command))

    def __repr__(self) -> str:
        return f"Results({self.command!r}, {len(self.runs)} runs, {len(self.rows)} rows)"


def check_signals(runs, signals, option: str = "signals") -> tuple[str, ...]:
    """``signals`` as a tuple of names (a string is comma-separated: ``"v,phi"``), each
    a column of at least one of ``runs``; else a ValueError naming ``option``, the
    unknown names and the signals the runs have."""
    names = signals.split(",") if isinstance(signals, str) else signals
    sig = tuple(dict.fromkeys(str(s).strip() for s in names if str(s).strip()))
    if not sig:
        raise ValueError(f"{option}: no signal given ({signals!r}); give them comma-separated, e.g. v,phi,k_hat")
    unknown = [s for s in sig if not any(s in r.signals for r in runs)]
    if unknown:
        names = sorted({k for r in runs for k in r.signals})
        raise ValueError(f"{option}: {', '.join(unknown)} not in these runs; they have {', '.join(names)}")
    return sig


def figure_run(r: Result, label: str | None = None):
    """What the figure code reads of a run; a scenario kept as plain data is validated, and
    one that does not validate falls back to the defaults of its controller type."""
    from types import SimpleNamespace

    from ...scenario.schema import Scenario

    sc = r.scenario if isinstance(r.scenario, Scenario) else None
    if isinstance(r.scenario, dict):
        try:
            sc = Scenario.model_validate(r.scenario)
        except Exception:  # noqa: BLE001 - an older folder: fall back below
            sc = None
    if sc is None:
        ctype = (r.scenario or {}).get("controller", {}).get("type", "nndsc") if isinstance(r.scenario, dict) else "nndsc"
        sc = Scenario.model_validate({"controller": {"type": ctype}})
    return SimpleNamespace(label=label or r.label, ts=r.columns(), scenario=sc, outcome=r.outcome,
                           outcome_t=r.outcome_time, t_end=float(r.t[-1]), metrics=r.metrics)


def plot_runs(runs: list[Result], signals=DEFAULT_SIGNALS, fig=None, title: str | None = None):
    r"""Overlay of ``signals`` of ``runs`` against time, one panel per signal: the figure
    ``wmrctl plot --signals`` draws (:func:`wmrctl.outputs.report.figures.overlay.overlay`),
    each run in its colour and line style of the folder's figures, mathtext labels with
    units, references, and the marks and notes of runs that are not ok.

    ``signals``: names of time-series columns (a string is comma-separated); a name no
    run has is a ValueError naming the ones they have.  ``fig``: a
    :class:`matplotlib.figure.Figure` to draw into (``plt.figure(figsize=...)`` in a
    notebook), at its own size; by default a new one (no pyplot state).  ``title``:
    the first part of the figure's title (``"<title>: v, phi against time"``); by
    default the run's label, or ``"<n> runs"``."""
    from ..report.figures.overlay import overlay
    from ..report.figures.sets import overlay as overlay_job

    runs = list(runs)
    if not runs:
        raise ValueError("plot_runs: no runs to draw")
    sig = check_signals(runs, signals)
    if title is None:
        title = runs[0].label if len(runs) == 1 else f"{len(runs)} runs"
    job = overlay_job([figure_run(r) for r in runs], Path("."), sig, title)
    return overlay(**job.kwargs, fig=fig)
