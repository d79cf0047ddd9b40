"""``validate``, ``schema`` and ``init``: config files without running them."""
from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .app import EXIT_CONFIG, EXIT_OK, app, console, err, guarded, out_path, PluginOpt


@app.command(epilog="Example: wmrctl validate configs/paper/*.yaml configs/sweeps/*.yaml")
def validate(
    configs: Annotated[list[Path], typer.Argument(help="Scenario, compare or sweep files.")],
    plugin: PluginOpt = None,
):
    """Check config files without running them (and print the warnings a run would print)."""
    from ..scenario.formats import validate_any
    from ..scenario.loader import ConfigError, read

    bad = 0
    for path in configs:
        try:
            kind = validate_any(read(path))
            if kind in ("tune", "falsify"):  # its scenario set and searched fields, as the command checks them
                _check_search(kind, path)
            console.print(f"[green]ok[/] {path} ({kind})")
            _warnings(kind, path)
        except ConfigError as exc:
            bad += 1
            err.print(f"[bold red]invalid[/] {path}")
            for line in exc.lines:
                err.print(f"  - {line}", markup=False)
    raise typer.Exit(EXIT_CONFIG if bad else EXIT_OK)


def _warnings(kind: str, path: Path) -> None:
    """The pre-run warnings ``simulate`` and ``compare`` would print (step size, controller
    rate, gain cap) for a valid scenario or compare file."""
    from ..scenario.loader import load
    from ..scenario.schema import Scenario
    from .app import _advise

    if kind == "scenario":
        _advise([load(path, Scenario, None)], path, 0)
    elif kind == "compare":
        from ..scenario.compare import scenarios
        from ..scenario.formats import load_compare

        _advise(scenarios(load_compare(path, []), path)[0], path, 0)


def _check_search(kind: str, path: Path) -> None:
    """What ``tune``/``falsify`` check before they start: every member of the scenario set
    validates, every searched field exists and takes both ends of its range."""
    from ..experiments import falsify as F
    from ..experiments import tune as T
    from ..experiments.search import members

    cfg = (T if kind == "tune" else F).load(path, [])
    members(cfg, path)


@app.command(epilog="Example: wmrctl schema scenario > scenario.schema.json")
def schema(
    kind: Annotated[str, typer.Argument(help="scenario, compare, sweep, tune or falsify",
                                        autocompletion=lambda: ["scenario", "compare", "sweep", "tune", "falsify"])] = "scenario",
    plugin: PluginOpt = None,
):
    """Print the JSON Schema of a config format (for editors)."""
    import json

    from ..scenario.loader import KINDS, model_of

    if kind not in KINDS:
        err.print(f"error: unknown schema {kind!r}; choose one of {', '.join(KINDS)}")
        raise typer.Exit(EXIT_CONFIG)
    typer.echo(json.dumps(model_of(kind).model_json_schema(), indent=2))


@app.command(epilog="Example: wmrctl init my-configs && wmrctl simulate my-configs/example.yaml")
def init(
    folder: Annotated[Path, typer.Argument(help="Folder to copy the configs into (created if needed).", parser=out_path,
                                           metavar="folder")],
):
    """Copy the shipped configs (example.yaml, paper/, robot/, search/, sweeps/) into FOLDER to edit.

    Nothing is overwritten: if any of the files exists already, nothing is copied and
    the command exits 2.
    """
    with guarded():
        from ..scenario.loader import ConfigError
        from ..scenario.shipped import init_configs

        try:
            written = init_configs(folder)
        except ConfigError as exc:
            err.print(f"[bold red]error:[/] nothing was copied into {folder}", soft_wrap=True)
            for line in exc.lines:
                err.print(f"  - {line}", markup=False)
            raise typer.Exit(EXIT_CONFIG)
        console.print(f"copied {len(written)} config files into {folder}:", markup=False, soft_wrap=True)
        for p in written:
            console.print(f"  {p}", markup=False, soft_wrap=True)
        console.print(f"run one with: wmrctl simulate {Path(folder) / 'example.yaml'}", markup=False, soft_wrap=True)
