"""``check``."""
from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .app import EXIT_CONFIG, EXIT_FAILED, EXIT_OK, EXIT_WRITE, JsonOpt, app, console, err, guarded, out_path, print_json, quiet_status, PluginOpt


@app.command(epilog="Example: wmrctl check configs/   |   wmrctl check configs/paper/nominal-dsc.yaml --update")
def check(
    paths: Annotated[Optional[list[Path]], typer.Argument(help="Config files or folders (default: configs/).")] = None,
    update: Annotated[bool, typer.Option("--update", help="Rewrite the expect: blocks from a fresh run and show what changed.")] = False,
    verbose: Annotated[bool, typer.Option("--verbose", "-v", help="Show every compared value, not only drift.")] = False,
    junit: Annotated[Optional[Path], typer.Option("--junit", parser=out_path, metavar="<path>",
                                                  help="Also write the results as JUnit XML to this file.")] = None,
    as_json: JsonOpt = False,
    plugin: PluginOpt = None,
):
    """Run every config that carries expectations; fail on any drift, naming config and metric."""
    import time
    from ..experiments.check import check_one, find_configs, has_expect, update_file

    missing = [p for p in (paths or [Path("configs")]) if not p.exists()]
    if missing:     # a path that is not there is bad input, like a missing scenario file
        for p in missing:
            err.print(f"error: {p}: no such file or folder" + (" (a dangling symbolic link)" if p.is_symlink() else ""),
                      markup=False)
        raise typer.Exit(EXIT_CONFIG)
    files = [f for f in find_configs(paths or [Path("configs")]) if has_expect(f)]
    if not files:
        err.print(f"error: no config with an expect: block under {', '.join(map(str, paths or ['configs/']))}")
        raise typer.Exit(EXIT_CONFIG)
    reports = []
    seconds = {}
    with guarded():
        if junit is not None:   # before the runs: an unwritable file is known now, not after them
            from .._fs import verify_destination

            verify_destination(junit, file=True)
        for f in files:
            with quiet_status(as_json, f"checking {f}"):
                t0 = time.perf_counter()
                reports.append(check_one(f))
                seconds[str(f)] = time.perf_counter() - t0
        if junit is not None:
            from ..outputs.report.junit import junit_xml

            from .._fs import write_text

            write_text(junit, junit_xml(reports, seconds))
    if update:
        unwritten = 0
        for rep in reports:
            if rep.error:
                err.print(f"[red]error[/] {rep.path}: {rep.error}")
                continue
            try:
                changes = update_file(rep.path, rep.measured)
            except OSError as exc:  # the file is left byte-identical (atomic rewrite)
                err.print(f"[bold red]error:[/] {exc}; {rep.path} was not changed")
                unwritten += 1
                continue
            console.print(f"updated {rep.path}: {len(changes)} value(s) changed", markup=False)
            for ch in changes[:50]:
                console.print(f"  {ch}", markup=False)
        raise typer.Exit(EXIT_WRITE if unwritten else EXIT_CONFIG if any(r.error for r in reports) else EXIT_OK)
    if as_json:
        from ..outputs.report.junit import report_json

        print_json(report_json(reports))
        raise typer.Exit(EXIT_FAILED if any(not r.ok for r in reports) else EXIT_OK)
    from ..outputs.report.tables import print_check

    bad_cfg = print_check(console, err, reports, verbose)
    raise typer.Exit(EXIT_FAILED if bad_cfg else EXIT_OK)
