"""``wmrctl plot``: saved runs drawn again, overlaid, from their CSV files alone.

The figures are the commands' own (:func:`wmrctl.outputs.report.figures.standard`); the
engine does not run (the manifest records ``engine_s = 0``).
"""
from __future__ import annotations

import time
from pathlib import Path

from .._fs import verify_destination
from ..outputs.storage.reopen import open_saved
from ..outputs.storage.saved import comparable, read_folder
from ..outputs.storage.result import Result, check_signals, figure_run
from .simulate import results_folder


def collect(folders: list[Path]) -> tuple[dict[str, Result], list[str]]:
    """Every run with a time series in ``folders`` by a unique label (``nominal-nndsc
    k_scale=2``), and each folder's name; kinds that cannot be drawn together are refused."""
    saved = [read_folder(f) for f in folders]
    comparable([s.kind for s in saved], "plot")
    out: dict[str, Result] = {}
    for s in saved:
        if not s.series:
            raise ValueError(f"{s.folder}: {NO_SERIES.get(s.kind, 'holds no time series')}")
        got = open_saved(s)
        runs = [got] if isinstance(got, Result) else list(got.runs)
        name = " ".join([str(s.manifest.get("name") or s.folder.name)] +
                        [o.split("=", 1)[0].split(".")[-1] + "=" + o.split("=", 1)[1]
                         for o in s.manifest.get("overrides") or [] if "=" in o])
        for r in runs:
            label = f"{name} / {r.label}" if len(runs) > 1 else name
            out[label if label not in out else f"{label} ({s.folder.name[:15]})"] = r
    return out, [str(s.manifest.get("name") or s.folder.name) for s in saved]


NO_SERIES = {"sweep": "a sweep saved without --save-timeseries holds no time series",
             "tune": "a tune folder holds no time series; draw its best gains with wmrctl simulate <folder>/best-scenario.yaml",
             "plot": "a plot folder holds figures, not runs"}


def plot_folders(folders: list[Path], results_dir: Path, out: Path | None = None,
                 signals: str | None = None, command: list[str] | None = None, formats=("png",)):
    """Draw the runs of ``folders`` overlaid; return ``(folder, n_figures, timings)``."""
    t0 = time.perf_counter()
    runs, names = collect(folders)
    if signals is not None:   # comma-separated names
        signals = check_signals(list(runs.values()), signals, "--signals")
    t_read = time.perf_counter() - t0
    if out is None:    # before any figure is drawn (--out is checked, and made, below)
        verify_destination(results_dir)

    def draw(target: Path) -> int:
        from ..outputs.report import figures as P

        from ..outputs.report.figures.sets import overlay

        runs_ = [figure_run(r, label) for label, r in runs.items()]
        jobs = P.standard(runs_, target, "overlay of saved runs", "")
        if signals:            # the figure of Result.plot(), each run in its colour of the other figures
            jobs.append(overlay(runs_, target, signals, "overlay of saved runs"))
        P.draw(jobs, formats, None)
        return len(jobs)

    tm = {"engine_s": 0.0, "read_s": round(t_read, 6)}
    if out is not None:
        out = verify_destination(Path(out), "folder", make=True)
        t1 = time.perf_counter()
        n = draw(out)
        tm["plot_s"] = round(time.perf_counter() - t1, 6)
        return out, n, tm
    names = "-vs-".join(dict.fromkeys(names))[:60]
    with results_folder(results_dir, "plot", names, command=command, folder=f"plot-{names}") as w:
        t1 = time.perf_counter()
        n = draw(w.tmp)
        tm["plot_s"] = round(time.perf_counter() - t1, 6)
        tm["total_s"] = round(time.perf_counter() - t0, 6)
        w.timings = tm
        w.extra["sources"] = [str(f) for f in folders]
    return w.path, n, tm
