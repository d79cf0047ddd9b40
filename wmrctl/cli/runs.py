"""``runs``, ``show``, ``diff`` and ``plot``: past results folders, without running anything."""
from __future__ import annotations

import math
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Optional

import typer

from ..outputs.storage.catalog import resolve
from ..outputs.storage.saved import KINDS, NotARun, comparable, read_folder
from .app import EXIT_CONFIG, ResultsDir, app, console, err, guarded, out_path, print_json

RunArg = Annotated[str, typer.Argument(help="A results folder: its path, or its name (or a unique prefix/suffix) under --results-dir.")]


@contextmanager
def _refused():
    """A folder that cannot be read (or compared): one line naming it, exit 2."""
    try:
        yield
    except (NotARun, ValueError) as exc:
        err.print(f"[bold red]error:[/] {exc}", soft_wrap=True)
        raise typer.Exit(EXIT_CONFIG) from None


def _num(x) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.4g}"


@app.command(epilog="Example: wmrctl runs results --command compare --since 2026-12-01 --json")
def runs(
    results_dir: Annotated[Path, typer.Argument(help="Directory of results folders.", envvar="WMRCTL_RESULTS_DIR",
                                                parser=out_path, metavar="results_dir")] = Path("results"),
    name: Annotated[Optional[str], typer.Option("--name", help="Only folders whose name contains this.")] = None,
    since: Annotated[Optional[str], typer.Option("--since", help="Only runs started at or after this ISO date/time.")] = None,
    outcome: Annotated[Optional[str], typer.Option("--outcome", help="Only folders with at least one run of this outcome.")] = None,
    command: Annotated[Optional[str], typer.Option("--command", help="Only folders written by this command.",
                                                   autocompletion=lambda: list(KINDS))] = None,
    wide: Annotated[bool, typer.Option("--wide", help="Also show the name, controllers and start of each folder.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON for scripts instead of a table.")] = False,
):
    """List results folders (read from their files; no index to keep in sync).  A folder
    that cannot be read is named as skipped, with its file and line."""
    from rich.table import Table

    from ..outputs.storage.catalog import check_filters, find, record, select

    with guarded(), _refused():
        check_filters(outcome, command)
        recs = []
        for f in find(results_dir):
            try:
                recs.append(record(f))
            except NotARun as exc:  # one unreadable folder does not hide the others
                err.print(f"[yellow]skipped:[/] {exc}", markup=True, soft_wrap=True)
        recs = select(recs, name, since, outcome, command)
        if as_json:
            return print_json([r.as_dict() for r in recs])
        table = Table(title=f"{len(recs)} results folder(s) in {results_dir}", header_style="bold")
        cols = ["folder", "command", "outcomes", "max ss |e_phi| (rad)", "max ss |e_v| (m/s)", "wall (s)"]
        if wide:
            cols[2:2] = ["name", "controllers", "started"]
        for col in cols:   # a folder's name is never wrapped, so that it can be copied
            table.add_column(col, no_wrap=col == "folder", overflow="fold")
        for r in recs:
            cells = {"folder": r.folder.name, "command": r.command, "name": r.name, "controllers": ", ".join(r.controllers),
                     "outcomes": ", ".join(f"{k} {v}" for k, v in sorted(r.outcomes.items())), "started": r.started,
                     "max ss |e_phi| (rad)": _num(r.metrics.get("ss_max_abs_error_phi")),
                     "max ss |e_v| (m/s)": _num(r.metrics.get("ss_max_abs_error_v")), "wall (s)": _num(r.wall_s)}
            table.add_row(*[cells[c] for c in cols])
        console.print(table)


def _defaults_for(command: str) -> dict:
    """The shipped defaults of the format a folder's config.yaml is written in."""
    from ..scenario.loader import model_of

    kind = {"simulate": "scenario", "compare": "compare"}.get(command)
    return model_of(kind)().model_dump(mode="json") if kind else {}


@app.command(epilog="Example: wmrctl show 20261213-101150-example   |   wmrctl show results/<folder> --json")
def show(
    run: RunArg,
    results_dir: ResultsDir = Path("results"),
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON for scripts.")] = False,
):
    """A results folder: its manifest, metrics and resolved config (values that differ from
    the shipped defaults are highlighted)."""
    from rich.table import Table

    from ..outputs.report.diffing import MISSING, flatten
    from ..scenario.metric_names import METRIC_COLUMNS

    with guarded():
        with _refused():
            s = read_folder(resolve(run, results_dir))
        m, rows, cfg = s.manifest, s.rows, s.config or {}
        if as_json:
            return print_json({"folder": str(s.folder), "manifest": m, "metrics": rows, "config": cfg})
        console.print(f"[bold]{s.folder}[/]  ({s.kind}, started {m.get('started', '?')}, wmrctl {m.get('wmrctl_version', '?')})")
        console.print(f"command: {' '.join(map(str, m.get('command') or []))}", markup=False, soft_wrap=True)
        if m.get("overrides"):
            console.print("overrides: " + ", ".join(m["overrides"]), markup=False)
        console.print("timings: " + ", ".join(f"{k} {v}" for k, v in (m.get("timings") or {}).items()), markup=False,
                      soft_wrap=True)
        if rows:
            table = Table(title="metrics", header_style="bold")
            table.add_column("metric")
            shown = rows[:12]
            for r in shown:
                table.add_column(s.label_of(r), justify="right")
            for key in ("outcome", "outcome_t", "reason"):
                if key in rows[0]:
                    table.add_row(key, *[r.get(key, "") for r in shown])
            for k in METRIC_COLUMNS:
                if k in rows[0]:
                    table.add_row(k, *[_num(float(r[k])) if r.get(k) else "-" for r in shown])
            console.print(table)
            if len(rows) > len(shown):
                console.print(f"... and {len(rows) - len(shown)} more rows in {s.folder}", markup=False)
        defaults, flat = flatten(_defaults_for(s.kind)), flatten(cfg)
        table = Table(title="resolved config (bold: differs from the shipped default)", header_style="bold")
        table.add_column("field")
        table.add_column("value", overflow="fold")
        table.add_column("default", overflow="fold")
        for key, value in flat.items():
            d = defaults.get(key, MISSING)
            differs = d is not MISSING and d != value
            table.add_row(f"[bold yellow]{key}[/]" if differs else key, f"[bold yellow]{value}[/]" if differs else str(value),
                          "" if not differs else str(d))
        console.print(table)


@app.command(epilog="Example: wmrctl diff <folder A> <folder B>")
def diff(
    run_a: RunArg,
    run_b: RunArg,
    results_dir: ResultsDir = Path("results"),
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON for scripts.")] = False,
):
    """What differs between two results folders: config as dotted paths with both values,
    then every metric's change per run, absolute and relative."""
    from rich.table import Table

    from ..outputs.storage.catalog import number
    from ..outputs.report.diffing import MISSING, config_changes, metric_deltas
    from ..scenario.metric_names import METRIC_COLUMNS

    with guarded():
        with _refused():
            sa, sb = (read_folder(resolve(r, results_dir)) for r in (run_a, run_b))
            comparable([sa.kind, sb.kind], "diff")
        ma, mb = ({s.label_of(r): {k: number(r.get(k)) for k in METRIC_COLUMNS if k in r} for r in s.rows} for s in (sa, sb))
        if len(ma) == 1 and len(mb) == 1 and set(ma) != set(mb):
            # one run on each side (two simulate folders): compare them whatever their names
            (la, va), (lb, vb) = next(iter(ma.items())), next(iter(mb.items()))
            ma, mb = {f"{la} / {lb}": va}, {f"{la} / {lb}": vb}
        changes = config_changes(sa.config or {}, sb.config or {})
        deltas = metric_deltas(ma, mb)
        if as_json:
            def js(v):
                return None if v is MISSING else v

            return print_json({"a": str(sa.folder), "b": str(sb.folder),
                               "config": [{"path": c.path, "a": js(c.a), "b": js(c.b)} for c in changes],
                               "metrics": [{"run": d.run, "metric": d.metric, "a": d.a, "b": d.b,
                                            "absolute": d.absolute, "relative": d.relative} for d in deltas]})
        console.print(f"A = {sa.folder}\nB = {sb.folder}", markup=False, soft_wrap=True)
        t = Table(title=f"config: {len(changes)} difference(s)", header_style="bold")
        for col in ("field", "A", "B"):
            t.add_column(col, overflow="fold")
        for c in changes:
            t.add_row(c.path, "(absent)" if c.a is MISSING else str(c.a), "(absent)" if c.b is MISSING else str(c.b))
        console.print(t)
        t = Table(title="metrics (B - A)", header_style="bold")
        for col in ("run", "metric", "A", "B", "B - A", "relative"):
            t.add_column(col, justify="left" if col in ("run", "metric") else "right")
        same = 0
        for d in deltas:
            if d.a == d.b or (math.isnan(d.a) and math.isnan(d.b)):
                same += 1
                continue
            rel = "-" if math.isnan(d.relative) else f"{d.relative:+.2%}"
            t.add_row(d.run, d.metric, _num(d.a), _num(d.b), "-" if math.isnan(d.absolute) else f"{d.absolute:+.4g}", rel)
        console.print(t)
        console.print(f"{same} of {len(deltas)} metric values are identical in both.")
        only = sorted(set(ma) ^ set(mb))
        if only:
            console.print("runs in only one of them: " + ", ".join(only), markup=False)


@app.command(epilog="Example: wmrctl plot <folder A> <folder B> --signals v,phi,k_hat --format png,svg")
def plot(
    runs_: Annotated[list[str], typer.Argument(metavar="RUN...", help="Results folders to draw (overlaid).")],
    results_dir: ResultsDir = Path("results"),
    signals: Annotated[Optional[str], typer.Option("--signals", help="Comma-separated signals for an extra overlay figure, e.g. v,phi,k_hat.")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", parser=out_path, metavar="<path>",
                                                help="Write the figures into this folder instead of a new results folder.")] = None,
    format_: Annotated[Optional[str], typer.Option("--format", help="Figure formats, comma-separated: png (150 dpi), svg, pdf.")] = None,
):
    """Re-draw saved runs from their CSV files, overlaid, without running the engine."""
    from ..experiments.replot import plot_folders
    from ..outputs.report.figures import parse_formats

    with guarded():
        with _refused():   # a folder that cannot be read or drawn, an unknown signal
            folders = [resolve(r, results_dir) for r in runs_]
            target, n, tm = plot_folders(folders, results_dir, out=out, signals=signals, formats=parse_formats(format_))
        console.print(f"{n} figure(s) from {len(folders)} folder(s), drawing {tm['plot_s']:.2f} s, engine 0 s")
        console.print(str(target), markup=False, soft_wrap=True)

