"""``sweep``."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..scenario.limits import EXPAND_WINDOW, MAX_JOBS_WITHOUT_YES
from .app import EXIT_CONFIG, EXIT_FAILED, ResultsDir, app, console, err, guarded, PluginOpt
from .run import FormatOpt, NoPlots


def _executor(value: str) -> str:
    if value not in ("local", "dask"):
        err.print(f"error: --executor must be local or dask, got {value!r}")
        raise typer.Exit(EXIT_CONFIG)
    return value


Jobs = Annotated[Optional[int], typer.Option("--jobs", "-j", min=1, help="Worker processes (default: all cores).")]
Executor = Annotated[str, typer.Option("--executor", help="local (processes) or dask.", callback=_executor,
                                       autocompletion=lambda: ["local", "dask"])]
Scheduler = Annotated[Optional[str], typer.Option("--scheduler", help="Dask scheduler address (default: a local cluster on loopback).")]


@app.command(epilog="Example: wmrctl sweep configs/sweeps/robustness-kc.yaml --jobs 2 --dry-run   |   "
                     "wmrctl sweep configs/example.yaml --axis controller.k1=[5,10,20]")
def sweep(
    config: Annotated[Path, typer.Argument(help="Sweep YAML file, or a scenario file to sweep with --axis.")],
    axis: Annotated[Optional[list[str]], typer.Option("--axis", "-a", help=(
        "Replace or add an axis: key=values, e.g. plant.k_scale='linspace(0.5, 3, 6)' or controller.k1=[5,10,20].")
    )] = None,
    set_: Annotated[Optional[list[str]], typer.Option("--set", "-s", help="Set a field of the base scenario: dotted.key=value (as in simulate).")] = None,
    jobs: Jobs = None,
    executor: Executor = "local",
    scheduler: Scheduler = None,
    dry_run: Annotated[bool, typer.Option("--dry-run", help="Print the job table and count; run and write nothing.")] = False,
    fail_on: Annotated[Optional[str], typer.Option(
        "--fail-on", metavar="OUTCOME[,OUTCOME]",
        help="Exit 1 when any job has one of these outcomes (diverged, adaptation_collapsed, lost_tracking, "
             "failed; 'not-ok' for all of them). The folder is still written.")] = None,
    fail_fast: Annotated[bool, typer.Option("--fail-fast", help="Stop at the first job that is not ok (with --fail-on: "
                                                                "that has one of those outcomes); nothing is written.")] = False,
    save_timeseries: Annotated[bool, typer.Option("--save-timeseries", help="Also write each job's time series.")] = False,
    results_dir: ResultsDir = Path("results"),
    yes: Annotated[bool, typer.Option("--yes", "-y", help="Run even a very large sweep.")] = False,
    no_plots: NoPlots = False,
    format_: FormatOpt = None,
    plugin: PluginOpt = None,
):
    """Run a grid, paired or random sweep over any scenario field, on every core or on Dask.

    Exits 0 when the sweep ran to the end, whatever its jobs' outcomes (counted per
    controller in the terminal and the manifest); 1 with --fail-on when a job has one
    of those outcomes, or when --fail-fast stopped it."""
    import os

    with guarded():
        from ..scenario.sweep import count, load

        fields = list(set_ or [])
        cfg = load(config, axis, fields)
        n = count(cfg)
        if n > MAX_JOBS_WITHOUT_YES and not yes and not dry_run:
            err.print(f"error: {config}: this sweep has {n:,} jobs (more than {MAX_JOBS_WITHOUT_YES:,}); "
                      "check its axes, or pass --yes to run it")
            raise typer.Exit(EXIT_CONFIG)
        stop_on = parse_fail_on(fail_on)
        from ..engine.executor import capped_workers

        if dry_run:
            from ..outputs.report.tables import print_dry_run

            from ..experiments.sweep import estimate_wall

            workers, _ = capped_workers(jobs or (os.cpu_count() or 1), n)
            estimate = estimate_wall(cfg, config, n, workers) if n <= MAX_JOBS_WITHOUT_YES else None
            print_dry_run(console, cfg, config, n, estimate)
            return
        workers, why = capped_workers(jobs or (os.cpu_count() or 1), n)
        if why and jobs is not None:
            err.print(f"note: {why}")
        outcomes = _run_sweep(cfg, config, n, workers, executor, scheduler, fail_fast, save_timeseries, results_dir,
                              not no_plots, stop_on, format_, list(axis or []) + fields)
    if stop_on is not None:
        hit = [o for o in outcomes if o.outcome in stop_on]
        if hit:
            err.print(f"--fail-on {fail_on}: {len(hit)} job(s) with "
                      f"{', '.join(sorted({o.outcome for o in hit}))}", markup=False)
            raise typer.Exit(EXIT_FAILED)

def parse_fail_on(text: Optional[str]) -> Optional[frozenset[str]]:
    """``--fail-on a,b``: the set of outcomes; an unknown name is a usage error (exit 2)."""
    from ..outputs.analysis.outcomes import JOB_OUTCOMES, OK

    if text is None:
        return None
    allowed = [n for n in JOB_OUTCOMES if n != OK]
    names = [n.strip() for n in text.split(",") if n.strip()]
    if "not-ok" in names:
        names = [n for n in names if n != "not-ok"] + allowed
    unknown = [n for n in names if n not in allowed]
    if unknown or not names:
        err.print(f"error: --fail-on: unknown outcome {', '.join(map(repr, unknown)) or repr(text)}; "
                  f"choose from {', '.join(allowed)} or not-ok, separated by commas")
        raise typer.Exit(EXIT_CONFIG)
    return frozenset(names)


def _advise_windows(jobs_list, config, save_ts: bool) -> None:
    """Validate every job and print each step-size warning once, one window at a time."""
    from ..scenario.prerun import advise

    if len(jobs_list) <= EXPAND_WINDOW:
        jobs_list.validate()  # a small sweep is validated once and kept
    seen = set()
    for start, window in jobs_list.windows():
        for w in advise([j.scenario for j in window], config, ts_copies=len(jobs_list) if (save_ts and start == 0) else 0):
            key = w.split(" of '")[0] + w.split("':")[-1]
            if key not in seen:
                seen.add(key)
                err.print(f"[yellow]warning:[/] {config}: {w}")


def _run_sweep(cfg, config, n, workers, executor, scheduler, fail_fast, save_ts, results_dir, plots, stop_on=None,
               formats=None, overrides=None):
    import time
    from contextlib import nullcontext

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from ..engine import executor as ex
    from ..experiments.sweep import outcome_counts, sweep_to_folder
    from ..outputs.report.tables import print_sweep
    from .._fs import verify_destination
    from ..scenario.sweep import expand

    verify_destination(results_dir)   # before the workers start and the jobs are checked: not after they ran
    # local workers start (and load the kernels) while the jobs are expanded
    pool_cm = ex.local_pool(workers) if (executor == "local" and workers > 1) else nullcontext()
    with pool_cm as pool:
        t0 = time.perf_counter()
        with console.status(f"checking {n:,} jobs"):
            jobs_list = expand(cfg, config, check=False)
            _advise_windows(jobs_list, config, save_ts)
        t_expand = time.perf_counter() - t0
        failed = [0]
        columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                   TextColumn("not ok {task.fields[failed]}"), TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn())
        with Progress(*columns, console=console, transient=False) as prog:
            task = prog.add_task(f"{cfg.name} ({executor}, {workers} worker{'s' if workers > 1 else ''})", total=n, failed=0)

            def on_done(out):
                failed[0] += sum(1 for r in out["rows"] if r["outcome"] != "ok")
                prog.update(task, advance=len(out["idx"]), failed=failed[0])

            try:
                folder, jobs_list, outcomes, tm = sweep_to_folder(
                    cfg, config, results_dir, workers, executor, scheduler, save_ts, fail_fast, plots,
                    sys.argv, progress=on_done, expanded=jobs_list, expand_s=t_expand, pool=pool, stop_on=stop_on,
                    formats=formats or ("png",), overrides=overrides)
            except ex.Aborted as exc:
                prog.stop()
                err.print(f"stopped by --fail-fast at {exc}; nothing was written")
                raise typer.Exit(EXIT_FAILED)
    print_sweep(console, cfg, jobs_list, outcomes, tm, outcome_counts(jobs_list, outcomes))
    console.print(str(folder), markup=False, soft_wrap=True)
    return outcomes


