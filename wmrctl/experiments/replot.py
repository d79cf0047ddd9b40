"""``wmrctl plot``: saved runs drawn again, overlaid, from their CSV files alone.

The figures are the commands' own (:func:`wmrctl.outputs.figures.standard`); the
engine does not run (the manifest records ``engine_s = 0``).
"""
from __future__ import annotations

import sys
import time
from datetime import datetime
from pathlib import Path

from .._fs import verify_destination
from ..outputs import folders as results
from ..outputs.catalog import read_manifest
from ..outputs.reopen import open_folder
from ..outputs.result import Result, check_signals, figure_run
from .simulate import manifest_extra


def label_of(folder: Path, result: Result, n_in_folder: int) -> str:
    """A run's label in an overlay: its scenario name and its overrides in short form
    (``nominal-nndsc k_scale=2``), then the run's own label when the folder holds several."""
    m = read_manifest(folder)
    parts = [str(m.get("name") or folder.name)]
    parts += [o.split("=", 1)[0].split(".")[-1] + "=" + o.split("=", 1)[1] for o in (m.get("overrides") or []) if "=" in o]
    label = " ".join(parts)
    return f"{label} / {result.label}" if n_in_folder > 1 else label


def collect(folders: list[Path]) -> dict[str, Result]:
    """Every run with a time series in ``folders``, by a unique label."""
    out: dict[str, Result] = {}
    for f in folders:
        got = open_folder(f)
        runs = [got] if isinstance(got, Result) else list(got.runs)
        for r in runs:
            label = label_of(f, r, len(runs))
            if label in out:
                label = f"{label} ({f.name[:15]})"
            out[label] = r
    return out


def plot_folders(folders: list[Path], results_dir: Path, out: Path | None = None,
                 signals: tuple[str, ...] | None = None, command: list[str] | None = None, formats=("png",)):
    """Draw the runs of ``folders`` overlaid; return ``(folder, n_figures, timings)``."""
    started = datetime.now()
    t0 = time.perf_counter()
    runs = collect(folders)
    if not runs:
        raise ValueError("none of these folders holds a time series (sweeps need --save-timeseries)")
    if signals:
        signals = check_signals(list(runs.values()), signals, "--signals")
    t_read = time.perf_counter() - t0
    if out is None:    # before any figure is drawn (--out is checked, and made, below)
        verify_destination(results_dir)

    def draw(target: Path) -> int:
        from ..outputs import figures as P

        from ..outputs.figures.sets import overlay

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
    names = "-vs-".join(dict.fromkeys(str(read_manifest(f).get("name") or f.name) for f in folders))[:60]
    with results.staging(Path(results_dir), f"plot-{names}", started) as (tmp, holder):
        t1 = time.perf_counter()
        n = draw(tmp)
        tm["plot_s"] = round(time.perf_counter() - t1, 6)
        tm["total_s"] = round(time.perf_counter() - t0, 6)
        extra = manifest_extra("plot", names, [])
        extra["sources"] = [str(f) for f in folders]
        results.write_json(tmp / "manifest.json", results.manifest(command or sys.argv, started, tm, extra=extra))
    return holder["path"], n, tm

