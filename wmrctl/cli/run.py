"""``simulate``, ``compare`` and ``reproduce``."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from .app import EXIT_FAILED, JsonOpt, ResultsDir, SetOpt, _advise, app, console, guarded, positional_overrides, print_json, quiet_status, PluginOpt


def _formats(value: Optional[str]):
    from ..outputs.report.figures import parse_formats

    try:
        return parse_formats(value)
    except ValueError as exc:
        raise typer.BadParameter(str(exc).removeprefix("--format: ")) from None


FormatOpt = Annotated[Optional[str], typer.Option(
    "--format", callback=_formats, help="Figure formats, comma-separated: png (150 dpi), svg, pdf. Default png.")]
NoPlots = Annotated[bool, typer.Option("--no-plots", help="Skip the figures.")]


def _figures(value: str) -> str:
    from ..outputs.report.figures.pool import CHOICES

    if value not in CHOICES:
        raise typer.BadParameter(f"{value!r}: choose {' or '.join(CHOICES)}")
    return value


FiguresOpt = Annotated[str, typer.Option("--figures", callback=_figures, help=(
    "Which figures: paper (the paper's numbered Figures 4-10) or all (also k_hat, inputs, path). Default paper."))]


@app.command(epilog="Example: wmrctl simulate configs/paper/nominal-nndsc.yaml controller.k1=8 --set simulation.duration=5")
def simulate(
    config: Annotated[Path, typer.Argument(help="Scenario YAML file.")],
    overrides: Annotated[Optional[list[str]], typer.Argument(metavar="KEY=VALUE", help="Overrides, as --set takes them (Hydra style).")] = None,
    results_dir: ResultsDir = Path("results"),
    set_: SetOpt = None,
    no_plots: NoPlots = False,
    as_json: JsonOpt = False,
    format_: FormatOpt = None,
    plugin: PluginOpt = None,
    figures: FiguresOpt = "paper",
):
    """Run one scenario and write a timestamped results folder."""
    from ..outputs.report.figures.pool import drawer as new_drawer

    # the drawing workers start now and import matplotlib while the engine loads
    with guarded(), new_drawer(0 if no_plots else 2, format_, figures) as drawer:
        set_ = positional_overrides(overrides) + list(set_ or [])
        from ..experiments.simulate import simulate_to_folder
        from ..outputs.report.tables import print_metrics
        from ..scenario.loader import load
        from ..scenario.schema import Scenario

        sc = load(config, Scenario, set_)
        _advise([sc], config)
        with quiet_status(as_json, f"simulating {sc.name} ({sc.controller.type}, {sc.simulation.duration:g} s)"):
            folder, run, tm = simulate_to_folder(sc, results_dir, command=sys.argv,
                                                 plots=False if no_plots else None, overrides=set_, formats=format_,
                                                 drawer=drawer)
        drawer.release()             # its workers end while the summary is printed
        if as_json:
            print_json(runs_json(folder, [run], tm))
            raise typer.Exit(EXIT_FAILED if run.outcome != "ok" else 0)
        print_metrics(console, [run])
        _print_settings([run])
        first = f" (+ {tm.compile_s:.1f} s loading or compiling the kernels)" if tm.compile_s > 0.5 else ""
        console.print(f"engine {tm.engine_s * 1e3:.1f} ms{first}, total {tm.total_s:.2f} s")
        console.print(str(folder), markup=False, soft_wrap=True)
        if run.outcome != "ok":
            raise typer.Exit(EXIT_FAILED)


def _print_settings(runs) -> None:
    """One line per run whose controller settings differ from the defaults (the paper's);
    ``runs``: objects with ``label`` and ``scenario``, or ``(label, scenario)`` pairs."""
    from ..scenario.compare import changed_settings

    lines = []
    for r in runs:
        label, sc = r if isinstance(r, tuple) else (r.label, r.scenario)
        diff = changed_settings(sc.controller)
        if diff:
            lines.append(f"  [yellow]{label}[/]: {', '.join(_setting(k, v, d) for k, v, d in diff)}")
    if lines:
        console.print("controller settings that differ from the defaults (the paper's gains (49), (50), "
                      "and the project's k_hat safeguard):")
        for ln in lines:
            console.print(ln, soft_wrap=True)


def _setting(key: str, value, default) -> str:
    """One changed setting, saying whose default it left."""
    if key == "k_projection.enabled":
        return ("k_projection.enabled = false (the paper's printed law (26)/(33); wmrctl's default is the safeguard)"
                if value is False else "k_projection.enabled = true (the project's safeguard)")
    if isinstance(value, (int, float)) and isinstance(default, (int, float)) and not isinstance(value, bool):
        return f"{key} = {value:g} (paper {default:g})"
    if key == "rate_hz" and default is None:
        return f"{key} = {value} (default: continuous control)"
    return f"{key} = {value} (default {default})"


def _controller_ids() -> list[str]:
    from ..scenario.schema import CONTROLLER_TYPES

    return list(CONTROLLER_TYPES)


Controllers = Annotated[Optional[list[str]], typer.Argument(
    help="Controllers by id: dsc, dsc-obs, nndsc, nndsc-obs, pid, smc, backstepping (default: those of the config); "
         "KEY=VALUE words are overrides.",
    autocompletion=_controller_ids)]


@app.command(epilog="Example: wmrctl compare dsc nndsc nndsc-obs --config configs/paper/5.3-friction.yaml")
def compare(
    controllers: Controllers = None,
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="Compare or scenario file (default: the paper's nominal case).")] = None,
    results_dir: ResultsDir = Path("results"),
    set_: SetOpt = None,
    no_plots: NoPlots = False,
    as_json: JsonOpt = False,
    format_: FormatOpt = None,
    plugin: PluginOpt = None,
    figures: FiguresOpt = "paper",
):
    """Run one scenario under several controllers (and plant variants), side by side."""
    from ..outputs.report.figures.pool import drawer as new_drawer

    words = list(controllers or [])
    controllers = [w for w in words if "=" not in w] or None
    with guarded(), new_drawer(0 if no_plots else 2, format_, figures) as drawer:
        set_ = positional_overrides([w for w in words if "=" in w]) + list(set_ or [])
        from ..experiments.compare import compare_to_folder
        from ..scenario.compare import scenarios
        from ..scenario.formats import load_compare
        from ..outputs.report.tables import print_metrics

        cfg = load_compare(config, set_, controllers)
        _advise(scenarios(cfg, config)[0], config or Path("(paper nominal case)"))
        with quiet_status(as_json, f"comparing {', '.join(cfg.controllers)}"):
            folder, runs, tm = compare_to_folder(cfg, results_dir, config, sys.argv, not no_plots,
                                                 overrides=set_, formats=format_, drawer=drawer)
        if as_json:
            print_json(runs_json(folder, runs, tm))
            raise typer.Exit(EXIT_FAILED if any(r.outcome != "ok" for r in runs) else 0)
        print_metrics(console, runs, mark_best=True)
        _print_settings(runs)
        console.print(str(folder), markup=False, soft_wrap=True)
        if any(r.outcome != "ok" for r in runs):
            raise typer.Exit(EXIT_FAILED)


@app.command(epilog="Example: wmrctl reproduce --results-dir results")
def reproduce(
    configs: Annotated[Optional[Path], typer.Option("--configs", help=(
        "Folder with the paper's experiment files, or a reproduce results folder to rerun "
        "(default: ./configs/paper if it holds them, else the shipped ones)."))] = None,
    results_dir: ResultsDir = Path("results"),
    set_: SetOpt = None,
    no_plots: NoPlots = False,
    format_: FormatOpt = None,
    plugin: PluginOpt = None,
    figures: FiguresOpt = "paper",
):
    """Run the paper's Section 5 experiments and write report.md with its numbers beside ours.

    Exits 1 (the folder and report still written) when any run is not ok: a number
    measured on a run that diverged, collapsed or lost tracking reproduces nothing."""
    from ..outputs.report.figures.pool import drawer as new_drawer

    with guarded(), new_drawer(0 if no_plots else 2, format_, figures) as drawer:
        from rich.table import Table

        from ..experiments.reproduce import claims_table, default_config_dir, orderings, reproduce_to_folder

        config_dir = configs or default_config_dir()
        console.print(f"experiments from {config_dir}", markup=False, soft_wrap=True)
        with console.status("running the paper's experiments 5.1, 5.2, 5.3"):
            folder, done, tm = reproduce_to_folder(config_dir, results_dir, set_, sys.argv, not no_plots,
                                                   format_, drawer)
        table = Table(title="paper vs wmrctl", header_style="bold",
                      caption="ratio = measured / paper; within x3: 1/3 <= ratio <= 3 (outside it: docs/paper.md)")
        for col in ("claim", "paper", "measured", "ratio", "within x3"):
            table.add_column(col, justify="left" if col == "claim" else "right")
        for row in claims_table(done):
            c = row["claim"]
            style = "" if row["within3"] else "[yellow]"
            table.add_row(f"{c.section} {c.what}", f"{c.paper:g}", f"{row['measured']:.4g}", f"{style}{row['ratio']:.3g}",
                          "yes" if row["within3"] else "[bold yellow]no[/]")
        console.print(table)
        for what, ok, ev in orderings(done):
            console.print(f"{'[green]holds[/]' if ok else '[red]fails[/]'}  {what}: {ev}")
        _print_settings([(f"{name} {r.label}", r.scenario) for name, (_, _, _, runs) in done.items() for r in runs])
        bad = [(name, r) for name, (_, _, _, runs) in done.items() for r in runs if r.outcome != "ok"]
        for name, r in bad:
            console.print(f"[bold red]not ok[/] {name} {r.label}: {r.outcome} ({r.reason})", soft_wrap=True)
        console.print(str(folder / "report.md"), markup=False, soft_wrap=True)
        if bad:
            raise typer.Exit(EXIT_FAILED)


def runs_json(folder, runs, tm) -> dict:
    """What ``--json`` prints for simulate and compare."""
    return {"folder": str(folder),
            "runs": [{"run": r.label, "controller": r.scenario.controller.type,
                      "outcome": r.outcome, "outcome_t": r.outcome_t, "reason": r.reason, "t_end": r.t_end,
                      "metrics": r.metrics}
                     for r in runs],
            "timings": tm.as_dict()}
