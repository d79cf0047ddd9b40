"""``tune`` and ``falsify``: searches over the batched engine."""
from __future__ import annotations

import math
import os
import sys
from pathlib import Path
from typing import Annotated

import typer

from .app import EXIT_FAILED, ResultsDir, SetOpt, app, console, guarded, PluginOpt
from .run import FormatOpt, NoPlots
from .sweep import Executor, Jobs, Scheduler

def _start(kind: str, cfg, config: Path, jobs, executor: str, results_dir: Path):
    """Before a search: check the scenario set, the searched fields and the results
    directory, pick the workers, make the progress bar; ``(workers, progress, step)``."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from ..experiments.search import members
    from .._fs import verify_destination

    members(cfg, config)
    verify_destination(results_dir)
    workers = jobs or (os.cpu_count() or 1)
    prog = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TextColumn("best {task.fields[best]}"), TimeElapsedColumn(), console=console, transient=False)
    task = prog.add_task(f"{kind} {cfg.name} ({executor}, {workers} worker{'s' if workers > 1 else ''})",
                         total=cfg.search.generations + 1, best="-")
    return workers, prog, lambda gen, best: prog.update(task, completed=gen + 1, best=f"{best:.5g}")


@app.command(epilog="Example: wmrctl tune configs/search/tune-nndsc-obs-friction.yaml --jobs 2")
def tune(
    config: Annotated[Path, typer.Argument(help="Tune YAML file (kind: tune).")],
    set_: SetOpt = None,
    jobs: Jobs = None,
    executor: Executor = "local",
    scheduler: Scheduler = None,
    results_dir: ResultsDir = Path("results"),
    no_plots: NoPlots = False,
    format_: FormatOpt = None,
    plugin: PluginOpt = None,
):
    """Find the gains that minimise an objective over a scenario set, within constraints
    (differential evolution, one batched engine call per generation)."""
    with guarded():
        from rich.table import Table

        from ..experiments.tune import fit_conclusion, load, target_rows, tune_to_folder

        cfg = load(config, set_)
        workers, prog, step = _start("tune", cfg, config, jobs, executor, results_dir)
        with prog:
            folder, res = tune_to_folder(cfg, config, results_dir, workers, executor, scheduler, sys.argv, step, not no_plots,
                                         format_ or ("png",))
        keys = list(dict.fromkeys(list(cfg.objective.terms) + [t.metric for t in cfg.objective.targets] +
                                  [b.metric for b in cfg.constraints.bounds]))
        table = Table(title="base values against the best found, on every member", header_style="bold")
        for col in ["member", "gains", "outcome"] + keys:
            table.add_column(col, justify="left" if col in ("member", "gains", "outcome") else "right")
        for r in res.table:
            table.add_row(r["member"], r["gains"], "ok" if r["ok"] else "[red]not ok[/]",
                          *[f"{r.get(k, math.nan):.4g}" for k in keys])
        console.print(table)
        trows = target_rows(cfg, res)
        if trows:
            t2 = Table(title="targets: base and best against the value to match", header_style="bold")
            for col in ("target", "value", "base", "ratio", "best", "ratio "):
                t2.add_column(col, justify="left" if col == "target" else "right")
            for r in trows:
                t2.add_row(r["what"], f"{r['target']:.4g}", f"{r['base']:.4g}", f"{r['base_ratio']:.3g}", f"{r['best']:.4g}",
                           f"{r['best_ratio']:.3g}")
            console.print(t2)
            console.print(fit_conclusion(trows), markup=False)
        head = "best: " if res.feasible else "no feasible candidate; the least infeasible: "
        console.print(head + ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}" for k, v in res.best.items()),
                      markup=False)
        from ..outputs.analysis.objectives import PENALTY

        base = (f"base values {res.reference_score:.5g}" if res.reference_score < PENALTY
                else "the base values miss the constraints: infeasible")
        console.print(f"objective {res.best_score:.5g} ({base}); "
                      f"{res.evaluations:,} runs in {res.wall_s:.1f} s ({res.evaluations / res.wall_s:.0f}/s)"
                      + ("" if res.feasible else "; [red]no candidate met the constraints[/]"))
        console.print(str(folder), markup=False, soft_wrap=True)
        if not res.feasible:
            raise typer.Exit(EXIT_FAILED)


@app.command(epilog="Example: wmrctl falsify configs/search/falsify-printed-law.yaml --jobs 2")
def falsify(
    config: Annotated[Path, typer.Argument(help="Falsify YAML file (kind: falsify).")],
    set_: SetOpt = None,
    jobs: Jobs = None,
    executor: Executor = "local",
    scheduler: Scheduler = None,
    results_dir: ResultsDir = Path("results"),
    no_plots: NoPlots = False,
    format_: FormatOpt = None,
    plugin: PluginOpt = None,
):
    """Search the uncertain fields for the run that most violates a requirement; exit 1 if
    one violates it (the worst case is written as a scenario file)."""
    with guarded():
        from ..experiments.falsify import falsify_to_folder, load, verdict

        cfg = load(config, set_)
        workers, prog, step = _start("falsify", cfg, config, jobs, executor, results_dir)
        with prog:
            folder, res = falsify_to_folder(cfg, config, results_dir, workers, executor, scheduler, sys.argv, step,
                                            not no_plots, format_ or ("png",))
        style = "[bold red]" if res.violated else "[green]"
        console.print(f"{style}{verdict(res)}[/]", soft_wrap=True)
        console.print(f"{res.evaluations:,} runs in {res.wall_s:.1f} s; worst case: {folder / 'worst-case.yaml'}", markup=False,
                      soft_wrap=True)
        if res.violated:
            raise typer.Exit(EXIT_FAILED)
