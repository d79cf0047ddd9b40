"""``wmrctl sweep``: expand a sweep, run it on the chosen executor, write one folder.

The folder holds the resolved sweep (``config.yaml``), ``manifest.json``, ``summary.csv``
(one row per job), ``timeseries/<job>.csv`` with ``--save-timeseries``, and the plots.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

from ..engine import executor as ex
from ..engine.runner import command_start
from ..outputs.storage import folders as results
from ..outputs.analysis import metrics
from ..outputs.analysis import outcomes as oc
from ..outputs.storage.saved import slug
from ..scenario import loader
from ..scenario.limits import EXPAND_WINDOW
from ..scenario.metric_names import OUTCOME_COLUMNS
from ..scenario.base_scenario import base_data
from ..scenario.sweep import SweepConfig, expand, keys
from .simulate import results_folder


def summary_header(cfg: SweepConfig) -> list[str]:
    return ["job"] + keys(cfg) + ["controller", *OUTCOME_COLUMNS] + list(metrics.METRIC_COLUMNS)


def summary_rows(cfg: SweepConfig, jobs, outcomes) -> list[list]:
    out = []
    for j, o in zip(jobs, outcomes):
        out.append([j.job_id] + [j.values[k] for k in keys(cfg)] +
                   [j.controller_type, o.outcome, o.outcome_t, o.reason, o.t_end] +
                   [o.metrics.get(k, math.nan) for k in metrics.METRIC_COLUMNS])
    return out


def run_jobs(cfg: SweepConfig, path: Path | None, jobs: int = 1, job_list=None):
    """Run every job of a sweep in memory, nothing written; ``(jobs, outcomes)``."""
    job_list = job_list if job_list is not None else expand(cfg, path)
    outcomes = [ex.Outcome() for _ in job_list]
    ex.execute(ex.make_tasks([j.scenario for j in job_list], [j.job_id for j in job_list], jobs, None), outcomes, jobs=jobs)
    return job_list, outcomes


def outcome_counts(jobs, outcomes) -> dict[str, dict[str, int]]:
    """Jobs per controller and outcome, every outcome listed (zeros included), in the
    order of :data:`wmrctl.outputs.analysis.outcomes.JOB_OUTCOMES`; also ``pending`` if any job
    did not finish."""
    counts: dict[str, dict[str, int]] = {}
    for j, o in zip(jobs, outcomes):
        c = counts.setdefault(j.controller_type, {name: 0 for name in oc.JOB_OUTCOMES})
        c[o.outcome] = c.get(o.outcome, 0) + 1
    return counts


def resolved(cfg: SweepConfig, path: Path | None) -> dict:
    """The sweep as it ran, as a valid sweep file: the base scenario inline (read from its
    file if ``base`` is a path, without its ``expect:``), the axes as given (random axes
    with their seed), no ``expect:``.  The job count goes to the manifest."""
    data = cfg.model_dump(mode="json", exclude={"expect"})
    base, _ = base_data(cfg, path)
    base.pop("expect", None)
    data["base"] = base
    return data


def plot_jobs(cfg: SweepConfig, jobs, outcomes, folder: Path, overrides=()) -> list:
    """The sweep's figures as jobs: each metric against each axis, a heatmap per metric for a
    two-axis grid, the distribution of each metric with random axes."""
    from ..outputs.report.figures import FigJob, outcome_of

    sub = {"subtitle": "overrides: " + ", ".join(overrides)} if overrides else {}

    table = [dict(values=j.values, controller=j.controller_type, metrics=o.metrics,
                  outcome=outcome_of(o)[0]) for j, o in zip(jobs, outcomes)]
    out = []
    axes = [k for k in keys(cfg) if k != "controller.type"]
    for metric in cfg.plot_metrics:
        for axis in axes:
            out.append(FigJob("metric_vs_axis", folder / f"{metric}-vs-{axis}",
                              dict(table=table, axis=axis, metric=metric, title=cfg.name, **sub,
                                   random=cfg.axes.random is not None and axis in cfg.axes.random.params)))
    grid = [k for k in cfg.axes.grid if k != "controller.type"]
    if len(grid) == 2:
        # the other axes (zip, random) vary too: one heatmap per combination of their
        # values, or cells of different robots would land on each other
        others = [k for k in axes if k not in grid]
        groups: dict = {}
        for r in table:
            groups.setdefault(tuple(r["values"].get(k) for k in others), []).append(r)
        if len(groups) > 12:      # a random axis: a heatmap per draw says nothing
            groups = {}
        for key, rows in groups.items():
            what = ", ".join(f"{k} = {v}" for k, v in zip(others, key))
            for metric in cfg.plot_metrics:
                suffix = "" if not others else "-" + "-".join(slug(str(v)) for v in key)
                out.append(FigJob("heatmap", folder / f"heatmap-{metric}{suffix}",
                                  dict(table=rows, ax_x=grid[0], ax_y=grid[1], metric=metric, **sub,
                                       title=cfg.name + (f" ({what})" if what else ""))))
    if cfg.axes.random is not None:
        for metric in cfg.plot_metrics:
            out.append(FigJob("distribution", folder / f"ecdf-{metric}",
                              dict(table=table, metric=metric, title=cfg.name, **sub)))
    return out


def write_plots(cfg: SweepConfig, jobs, outcomes, folder: Path, formats=("png",), workers: int = 2,
                overrides=()) -> int:
    """Draw the sweep's figures in up to ``workers`` processes; return how many."""
    from ..outputs.report.figures import Drawer

    fj = plot_jobs(cfg, jobs, outcomes, folder, overrides)
    with Drawer(min(workers, len(fj)) if len(fj) > 1 else 0, formats) as d:
        d.draw(fj)
    return len(fj)


class _Ids:
    """Job ids by index, without making every job."""

    def __init__(self, job_list):
        self.job_list = job_list

    def __getitem__(self, i):
        return self.job_list[i].job_id


def window_tasks(job_list, workers: int, ts_dir: Path | None, totals: dict):
    """The tasks of a sweep, packed one window of jobs at a time (``limits.EXPAND_WINDOW``)
    as the executor asks for them; ``totals`` sums the pack time and the steps."""
    for start, window in job_list.windows(EXPAND_WINDOW) if hasattr(job_list, "windows") else [(0, list(job_list))]:
        t0 = time.perf_counter()
        scs = [j.scenario for j in window]
        tasks = ex.make_tasks(scs, [j.job_id for j in window], workers, ts_dir, offset=start)
        totals["n_steps"] += sum(sc.simulation.n_steps for sc in scs)
        totals["pack_s"] += time.perf_counter() - t0
        del scs, window
        yield from tasks


def sweep_to_folder(cfg: SweepConfig, path: Path | None, results_dir: Path, jobs: int = 1,
                    executor: str = "local", scheduler: str | None = None, save_timeseries: bool = False,
                    fail_fast: bool = False, plots: bool = True, command: list[str] | None = None,
                    progress=None, expanded=None, expand_s: float = 0.0, pool=None,
                    stop_on: frozenset[str] | None = None, overrides: list[str] | None = None, formats=("png",)):
    """Run a sweep and write its folder; return ``(folder, jobs, outcomes, timings)``."""
    t_start = time.perf_counter()
    job_list = expanded if expanded is not None else expand(cfg, path)
    t_expand = time.perf_counter() - t_start + expand_s
    outcomes = [ex.Outcome() for _ in job_list]
    with results_folder(results_dir, "sweep", cfg.name, overrides or [], command) as w:
        tmp = w.tmp
        ts_dir = None
        if save_timeseries:
            ts_dir = tmp / "timeseries"
            ts_dir.mkdir()
        totals = dict(pack_s=0.0, n_steps=0)
        t0 = time.perf_counter()
        wt = ex.execute(window_tasks(job_list, jobs, ts_dir, totals), outcomes, executor=executor, jobs=jobs,
                        scheduler=scheduler, on_done=progress, fail_fast=fail_fast, job_ids=_Ids(job_list), pool=pool,
                        stop_on=stop_on)
        t_run = time.perf_counter() - t0 - totals["pack_s"]
        t0 = time.perf_counter()
        results.write_text(tmp / "config.yaml", loader.dump(resolved(cfg, path)))
        results.write_csv(tmp / "summary.csv", summary_header(cfg), summary_rows(cfg, job_list, outcomes))
        t_write = time.perf_counter() - t0
        t0 = time.perf_counter()
        if plots:
            write_plots(cfg, job_list, outcomes, tmp, formats, min(jobs, 2), w.extra["overrides"])
        w.timings = dict(
            expand_s=t_expand, pack_s=totals["pack_s"], run_s=t_run, engine_s=wt["engine_s"],
            metrics_s=wt["metrics_s"], timeseries_write_s=wt["write_s"], write_s=t_write,
            plot_s=time.perf_counter() - t0 if plots else 0.0, total_s=time.perf_counter() - min(t_start, command_start()))
        w.timings = {k: round(v, 6) for k, v in w.timings.items()}
        w.timings.update(n_scenarios=len(job_list), n_steps=totals["n_steps"], workers=jobs, executor=executor,
                         peak_rss_mb_parent=round(ex.peak_rss_mb(), 1))
        w.extra.update(job_count=len(job_list), outcomes=outcome_counts(job_list, outcomes))
    return w.path, job_list, outcomes, w.timings


def estimate_wall(cfg: SweepConfig, path: Path | None, n: int, workers: int, steps: int = 20_000) -> dict:
    """The engine time of a sweep over ``workers``: 64 jobs spread over it are priced at the
    time per step measured on ``steps`` RK4 steps of each controller type among them."""
    import numpy as np

    from ..engine import pack, rk4

    jobs = expand(cfg, path, check=False)
    picks = sorted({int(i) for i in np.linspace(0, n - 1, min(n, 64))})
    sample = [jobs.job(i) for i in picks]
    per_type: dict[str, float] = {}
    calibrated = []
    for j in sample:
        sc = j.scenario
        kind = sc.controller.type
        if kind in per_type:
            continue
        b = pack.batch([sc])
        b.P[:, pack.L.P_PATH] = 0.0  # as sweeps run
        calib = min(steps, sc.simulation.n_steps)
        b.n_steps = calib
        b.sample_every = max(1, calib)
        rk4.run_rk4(b)  # load or compile the kernels first
        per_type[kind] = min(rk4.run_rk4(b).engine_s for _ in range(5)) / calib
        calibrated.append(f"{j.job_id} ({kind})")
    cost = [per_type[j.scenario.controller.type] * j.scenario.simulation.n_steps for j in sample]
    mean_steps = sum(j.scenario.simulation.n_steps for j in sample) / len(sample)
    return {"seconds": sum(cost) / len(cost) * n / max(1, workers), "workers": workers, "steps": min(steps, int(mean_steps)),
            "us_per_step": sum(cost) / len(cost) / mean_steps * 1e6, "job": ", ".join(calibrated)}
