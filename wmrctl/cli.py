"""Command line of wmrctl (typer).  Each command is a few lines calling the library.

Exit codes: 0 success; 1 a run diverged or a check failed; 2 usage or config error;
3 results could not be written; 130 interrupted (Ctrl-C); 143 terminated (SIGTERM).

Nothing heavy is imported here: numba, scipy and matplotlib load inside the commands.
"""
from __future__ import annotations

import signal
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console

from . import __version__

EXIT_OK, EXIT_FAILED, EXIT_CONFIG, EXIT_WRITE, EXIT_INT, EXIT_TERM = 0, 1, 2, 3, 130, 143

app = typer.Typer(
    name="wmrctl",
    help="Run, compare and sweep the adaptive controllers (DSC, NNDSC, NNDSC with disturbance "
         "observer) of Luo et al. (2014) for a differential-drive robot.",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
)
console = Console(highlight=False)
err = Console(stderr=True, highlight=False, soft_wrap=True)


class Terminated(BaseException):
    """Raised from the SIGTERM handler so that clean-up runs as for Ctrl-C."""


def _on_term(signum, frame):  # pragma: no cover - exercised in a subprocess test
    raise Terminated()


@contextmanager
def guarded():
    """Map errors to one clear message and an exit code; never a traceback."""
    from .yamlio import ConfigError

    old = signal.getsignal(signal.SIGTERM)
    try:
        signal.signal(signal.SIGTERM, _on_term)
    except ValueError:  # not the main thread
        old = None
    try:
        yield
    except ConfigError as exc:
        err.print("[bold red]error:[/] invalid configuration")
        for line in exc.lines:
            err.print(f"  - {line}", markup=False)
        raise typer.Exit(EXIT_CONFIG)
    except KeyboardInterrupt:
        err.print("interrupted: no results folder was written (temporary files removed)")
        raise typer.Exit(EXIT_INT)
    except Terminated:
        err.print("terminated: no results folder was written (temporary files removed)")
        raise typer.Exit(EXIT_TERM)
    except OSError as exc:
        err.print(f"[bold red]error:[/] cannot write results: {exc}", markup=True)
        raise typer.Exit(EXIT_WRITE)
    finally:
        if old is not None:
            signal.signal(signal.SIGTERM, old)


def _version(value: bool):
    if value:
        console.print(f"wmrctl {__version__}")
        raise typer.Exit()


@app.callback()
def main_callback(
    version: Annotated[Optional[bool], typer.Option("--version", callback=_version, is_eager=True,
                                                    help="Print the version and exit.")] = None,
):
    """wmrctl: scenarios in YAML, results in timestamped folders."""


ResultsDir = Annotated[Path, typer.Option("--results-dir", "-o", help="Where results folders go.")]
SetOpt = Annotated[Optional[list[str]], typer.Option("--set", "-s", help="Override a field: dotted.key=value (repeatable).")]


@app.command(epilog="Example: wmrctl simulate configs/paper/nominal-nndsc.yaml --set simulation.duration=5")
def simulate(
    config: Annotated[Path, typer.Argument(help="Scenario YAML file.")],
    results_dir: ResultsDir = Path("results"),
    set_: SetOpt = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Skip the PNG figures.")] = False,
):
    """Run one scenario and write a timestamped results folder."""
    with guarded():
        from .config import Scenario
        from .yamlio import load
        from .run import simulate_to_folder
        from .report import print_metrics

        sc = load(config, Scenario, set_)
        with console.status(f"simulating {sc.name} ({sc.controller.type}, {sc.simulation.duration:g} s)"):
            folder, run, tm = simulate_to_folder(sc, results_dir, command=sys.argv,
                                                 plots=False if no_plots else None)
        print_metrics(console, [run])
        console.print(f"engine {tm.engine_s * 1e3:.1f} ms, total {tm.total_s:.2f} s")
        console.print(str(folder), markup=False, soft_wrap=True)
        if run.status != "ok":
            raise typer.Exit(EXIT_FAILED)


Controllers = Annotated[Optional[list[str]], typer.Argument(help="Controllers: dsc, dsc-obs, nndsc, nndsc-obs (default: those of the config).")]


@app.command(epilog="Example: wmrctl compare dsc nndsc nndsc-obs --config configs/paper/5.3-friction.yaml")
def compare(
    controllers: Controllers = None,
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="Compare or scenario file (default: the paper's nominal case).")] = None,
    results_dir: ResultsDir = Path("results"),
    set_: SetOpt = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Skip the PNG figures.")] = False,
):
    """Run one scenario under several controllers (and plant variants), side by side."""
    with guarded():
        from .compare import compare_to_folder, load
        from .report import print_metrics

        cfg = load(config, set_)
        with console.status(f"comparing {', '.join(controllers or cfg.controllers)}"):
            folder, runs, tm = compare_to_folder(cfg, results_dir, controllers, config, sys.argv, not no_plots)
        print_metrics(console, runs, mark_best=True)
        console.print(str(folder), markup=False, soft_wrap=True)
        if any(r.status != "ok" for r in runs):
            raise typer.Exit(EXIT_FAILED)


@app.command(epilog="Example: wmrctl reproduce --results-dir results")
def reproduce(
    configs: Annotated[Optional[Path], typer.Option("--configs", help="Folder with the paper's experiment files (default: configs/paper).")] = None,
    results_dir: ResultsDir = Path("results"),
    set_: SetOpt = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Skip the PNG figures.")] = False,
):
    """Run the paper's Section 5 experiments and write report.md with its numbers beside ours."""
    with guarded():
        from rich.table import Table

        from .reproduce import claims_table, default_config_dir, orderings, reproduce_to_folder

        with console.status("running the paper's experiments 5.1, 5.2, 5.3"):
            folder, done, tm = reproduce_to_folder(configs or default_config_dir(), results_dir, set_, sys.argv, not no_plots)
        table = Table(title="paper vs wmrctl", header_style="bold")
        for col in ("claim", "paper", "measured", "ratio"):
            table.add_column(col, justify="left" if col == "claim" else "right")
        for row in claims_table(done):
            c = row["claim"]
            style = "" if row["within3"] else "[yellow]"
            table.add_row(f"{c.section} {c.what}", f"{c.paper:g}", f"{row['measured']:.4g}", f"{style}{row['ratio']:.3g}")
        console.print(table)
        for what, ok, ev in orderings(done):
            console.print(f"{'[green]holds[/]' if ok else '[red]fails[/]'}  {what}: {ev}")
        console.print(str(folder / "report.md"), markup=False, soft_wrap=True)


@app.command(epilog="Example: wmrctl validate configs/paper/*.yaml configs/sweeps/*.yaml")
def validate(
    configs: Annotated[list[Path], typer.Argument(help="Scenario, compare or sweep files.")],
):
    """Check config files without running them."""
    from .yamlio import ConfigError, read
    from .kinds import validate_any

    bad = 0
    for path in configs:
        try:
            kind = validate_any(read(path))
            console.print(f"[green]ok[/] {path} ({kind})")
        except ConfigError as exc:
            bad += 1
            err.print(f"[bold red]invalid[/] {path}")
            for line in exc.lines:
                err.print(f"  - {line}", markup=False)
    raise typer.Exit(EXIT_CONFIG if bad else EXIT_OK)


@app.command(epilog="Example: wmrctl schema scenario > scenario.schema.json")
def schema(
    kind: Annotated[str, typer.Argument(help="scenario, compare or sweep")] = "scenario",
):
    """Print the JSON Schema of a config format (for editors)."""
    import json

    from .kinds import MODELS

    if kind not in MODELS:
        err.print(f"error: unknown schema {kind!r}; choose one of {', '.join(MODELS)}")
        raise typer.Exit(EXIT_CONFIG)
    typer.echo(json.dumps(MODELS[kind]().model_json_schema(), indent=2))


def main():  # console-script entry point
    app()
