"""``wmrctl compare``: run the scenarios of a compare file and write one folder.

The file format and its expansion into scenarios live in :mod:`wmrctl.scenario.compare`.
"""
from __future__ import annotations

import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Optional

from ..engine.runner import command_start
from ..outputs import folders as results
from ..outputs.catalog import run_name
from ..outputs.reopen import slug
from ..scenario import loader as yamlio
from ..scenario.compare import CompareConfig, scenarios
from ..scenario.compare import resolved as resolved_compare
from ..scenario.formats import load_compare as load

__all__ = ["CompareConfig", "load", "scenarios", "run_compare", "write_compare", "compare_to_folder"]


def run_compare(cfg: CompareConfig, controllers: Optional[list[str]] = None, path: Path | None = None,
                timings=None):
    """Simulate and measure every run of a compare; return ``(scenarios, labels, runs)``."""
    from .simulate import measure, run_scenarios

    cfg = _with_controllers(cfg, controllers)
    scs, labels = scenarios(cfg, path)
    runs = run_scenarios(scs, labels, timings)
    measure(runs, timings)
    return scs, labels, runs


def write_compare(folder: Path, cfg: CompareConfig, controllers, scs, labels, runs, plots: bool = True,
                  timings=None, formats=("png",), drawer=None, subtitle: str = "") -> list:
    """Write config, time series, metrics and figures of a compare into ``folder``; return
    the figure jobs drawn (empty without plots).

    ``metrics.csv`` carries every field a variant sets as its own column (for example
    ``plant.k_scale``), beside the run's label.  ``config.yaml`` is the compare as it ran
    (a valid compare file: ``wmrctl compare --config`` on it gives the same metrics), with
    every compared controller's gains in full under ``gains``; ``scenario-<run>.yaml`` is
    each run's complete scenario (a valid scenario file for ``wmrctl simulate``)."""
    from .simulate import METRICS_HEADER, metrics_rows, resolved

    t0 = time.perf_counter()
    cfg = _with_controllers(cfg, controllers)
    results.write_text(folder / "config.yaml", yamlio.dump(resolved_compare(cfg)))
    for lab, s in zip(labels, scs):
        results.write_text(folder / f"scenario-{_slug(lab)}.yaml", yamlio.dump(resolved(s)))
    for r in runs:
        results.write_columns(folder / f"timeseries-{_slug(r.label)}.csv", r.ts)
    varied = list(dict.fromkeys(k for v in cfg.variants for k in v.set))
    rows = []
    for row, run in zip(metrics_rows(runs), runs):
        ran = resolved(run.scenario)     # 'preset' and the default k_hat bounds as the numbers that ran
        rows.append(row[:2] + [_value_at(ran, k) for k in varied] + row[2:])
    results.write_csv(folder / "metrics.csv", METRICS_HEADER[:2] + varied + METRICS_HEADER[2:], rows)
    if timings is not None:
        timings.write_s += time.perf_counter() - t0
    jobs = []
    if plots:
        t0 = time.perf_counter()
        jobs = write_figures(cfg, runs, folder, formats, drawer, subtitle)
        if timings is not None:
            timings.plot_s += time.perf_counter() - t0
    return jobs


def compare_to_folder(cfg: CompareConfig, results_dir: Path, controllers: Optional[list[str]] = None,
                      path: Path | None = None, command: list[str] | None = None, plots: bool = True,
                      overrides: list[str] | None = None, formats=("png",), drawer=None):
    """Run a compare and write its complete folder; return ``(folder, runs, timings)``."""
    from .simulate import Timings, manifest_extra

    started = datetime.now()
    t_start = command_start()
    tm = Timings()
    cfg = _with_controllers(cfg, controllers)
    scs, labels = scenarios(cfg, path)  # config errors before any folder exists
    resolved_compare(cfg, path)
    overrides = list(overrides or [])
    with results.staging(Path(results_dir), run_name(cfg.name, overrides), started) as (tmp, holder):
        scs, labels, runs = run_compare(cfg, controllers, path, tm)
        from ..outputs.figures.sets import overrides_text

        figs = write_compare(tmp, cfg, controllers, scs, labels, runs, plots, tm, formats, drawer,
                             overrides_text(command or sys.argv))
        if figs:
            from ..outputs.html_report import write_html

            write_html(tmp, f"wmrctl compare: {cfg.name}", figs, command=command or sys.argv,
                       intro=cfg.description or "")
        tm.total_s = time.perf_counter() - t_start
        seeds = {lab: sc.sensors.noise.seed for lab, sc in zip(labels, scs)}  # the noise seed of every run
        results.write_json(tmp / "manifest.json", results.manifest(command or sys.argv, started, tm.as_dict(),
                                                                     extra={**manifest_extra("compare", cfg.name, overrides),
                                                                            "noise_seed": seeds}))
    return holder["path"], runs, tm


def _with_controllers(cfg: CompareConfig, controllers: Optional[list[str]]) -> CompareConfig:
    """``cfg`` with the command line's controllers, if any, replacing its list."""
    if not controllers:
        return cfg
    return cfg.model_copy(update={"controllers": list(dict.fromkeys(controllers))})


def _value_at(data: dict, key: str):
    """The value at a dotted path (a variant's field) of a run's resolved scenario, for a
    column; ``null`` where the section is absent (a list or a section is written as JSON
    by the CSV writer), so that every run's cell says what it ran with."""
    cur = data
    for part in key.split("."):
        if isinstance(cur, list) and part.lstrip("-").isdigit() and -len(cur) <= int(part) < len(cur):
            cur = cur[int(part)]
        elif isinstance(cur, dict):
            cur = cur.get(part)
        else:
            cur = None
    return "null" if cur is None else cur


def _slug(label: str) -> str:
    return slug(label)


def write_figures(cfg: CompareConfig, runs, folder: Path, formats=("png",), drawer=None,
                  subtitle: str = "") -> list:
    """Draw the compare figures (:func:`wmrctl.outputs.figures.sets.compare`); return the jobs."""
    from ..outputs import figures as P

    jobs = P.compare(runs, folder, cfg.name, subtitle, "velocity_error_variants" in cfg.figures)
    P.draw(jobs, formats, drawer)
    return jobs
