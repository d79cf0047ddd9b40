"""Terminal tables of metrics (rich): metrics as rows, runs as columns, the best of a row marked."""
from __future__ import annotations

import math

from rich.table import Table

SHOWN = (
    ("settling_time_v", "settling time v (s)"),
    ("ss_max_abs_error_v", "ss max |e_v| (m/s)"),
    ("ss_mean_abs_error_v", "ss mean |e_v| (m/s)"),
    ("ss_max_abs_error_phi", "ss max |e_phi| (rad)"),
    ("ss_mean_abs_error_phi", "ss mean |e_phi| (rad)"),
    ("rms_error_v", "rms e_v (m/s)"),
    ("rms_error_phi", "rms e_phi (rad)"),
    ("iae_phi", "IAE phi (rad*s)"),
    ("max_abs_u_r", "max |u_r| (V)"),
    ("max_abs_u_l", "max |u_l| (V)"),
    ("control_energy", "energy int(u_r^2+u_l^2) (V^2*s)"),
    ("rms_error_d", "ss rms d - d_hat (rad/s^2)"),
)


def _cell(x: float) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.4g}"


def outcome_cell(outcome: str, t: float) -> str:
    """``ok``, or the outcome and the time of its event in red."""
    return "ok" if outcome == "ok" else f"[bold red]{outcome}[/]" + ("" if t is None or math.isnan(t) else f"[red] at {t:.4g} s[/]")


def print_metrics(console, runs, mark_best: bool = False) -> None:
    """Print the outcome and metrics of ``runs`` (objects with label, outcome, outcome_t,
    reason, metrics); the reason of every run that is not ok follows the table."""
    table = Table(title="metrics", header_style="bold")
    table.add_column("metric")
    for r in runs:
        table.add_column(r.label, justify="right")
    table.add_row("outcome", *[outcome_cell(r.outcome, r.outcome_t) for r in runs])
    mark = mark_best and len(runs) > 1
    for key, head in SHOWN:
        vals = [r.metrics.get(key, math.nan) for r in runs]
        ok = [v for v, r in zip(vals, runs) if r.outcome == "ok" and not math.isnan(v)]
        best = min(ok) if (mark and len(ok) > 1) else None
        cells = []
        for v, r in zip(vals, runs):
            c = _cell(v)
            if best is not None and r.outcome == "ok" and not math.isnan(v) and c == _cell(best):  # ties as printed
                c = f"[bold green]{c} *[/]"
            cells.append(c)
        table.add_row(head, *cells)
    console.print(table)
    if mark:
        console.print("* best (smallest) value of the row among the runs that are ok; ss = steady-state window")
    for r in runs:
        if r.outcome != "ok":
            console.print(f"{r.label}: {r.outcome} ({r.reason})", markup=False, soft_wrap=True)


def print_dry_run(console, cfg, config, n, estimate: dict | None = None) -> None:
    """The first jobs of a sweep, its job count (``--dry-run``) and, when given, the wall
    time estimated from a calibration run of the engine."""
    from ...scenario.sweep import expand, keys

    shown = expand(cfg, config, limit=min(n, 20))
    table = Table(title=f"{cfg.name}: {n:,} jobs (dry run, nothing written)", header_style="bold")
    table.add_column("job")
    for k in keys(cfg):
        table.add_column(k, justify="right")
    for j in shown:
        table.add_row(j.job_id, *[f"{j.values[k]:.6g}" if isinstance(j.values[k], float) else str(j.values[k]) for k in keys(cfg)])
    console.print(table)
    if n > len(shown):
        console.print(f"... and {n - len(shown):,} more")
    console.print(f"{n} jobs")
    if estimate:
        console.print(f"estimated engine time: about {estimate['seconds']:.3g} s on {estimate['workers']} worker(s) "
                      f"({estimate['us_per_step']:.3g} us per RK4 step on average, from calibration runs of "
                      f"{estimate['job']}; start-up, writing and plots come on top)", markup=False)
    elif n > 100_000:
        console.print("no time estimate for a sweep of this size", markup=False)


def print_outcome_counts(console, counts: dict[str, dict[str, int]]) -> None:
    """Jobs per controller and outcome (columns: the outcomes that occur, ok first)."""
    names = [n for n in next(iter(counts.values()), {}) if n == "ok" or any(c.get(n) for c in counts.values())]
    names += [n for c in counts.values() for n in c if n not in names and c[n]]
    table = Table(title="outcomes per controller", header_style="bold")
    table.add_column("controller")
    for n in names + ["total"]:
        table.add_column(n, justify="right")
    for ctrl, c in counts.items():
        cells = [(str(c.get(n, 0)) if n == "ok" or not c.get(n) else f"[red]{c[n]}[/]") for n in names]
        table.add_row(ctrl, *cells, str(sum(c.values())))
    console.print(table)


def print_sweep(console, cfg, jobs_list, outcomes, tm, counts=None) -> None:
    """Outcomes per controller, best and worst jobs (that are ok) by the first plotted
    metric, the first jobs that are not ok, and where the time went."""
    metric = cfg.plot_metrics[0]
    by_ctrl: dict[str, list] = {}
    for j, o in zip(jobs_list, outcomes):
        v = o.metrics.get(metric, math.nan)
        if o.outcome == "ok" and not math.isnan(v):
            by_ctrl.setdefault(j.controller_type, []).append((v, j.job_id, j))
    bad = [(j, o) for j, o in zip(jobs_list, outcomes) if o.outcome != "ok"]
    table = Table(title=f"best and worst jobs by {metric}, within each controller (jobs that are ok)", header_style="bold")
    for col in ("controller", "", "job", "values", metric):
        table.add_column(col)
    n_show = 5 if len(by_ctrl) <= 1 else 3
    for ctrl, rows in by_ctrl.items():
        ranked = sorted(rows)
        k = min(n_show, (len(ranked) + 1) // 2)  # few jobs: the better half best, the rest worst
        best, worst = ranked[:k], ranked[k:][::-1][:n_show]
        for tag, part in (("best", best), ("worst", worst)):
            for v, jid, j in part:
                vals = ", ".join(f"{k}={j.values[k]:.4g}" if isinstance(j.values[k], float) else f"{k}={j.values[k]}"
                                 for k in j.values)
                table.add_row(ctrl, tag, jid, vals, f"{v:.4g}")
    console.print(table)
    if counts:
        print_outcome_counts(console, counts)
    console.print(f"{len(outcomes)} jobs: {len(outcomes) - len(bad)} ok, {len(bad)} not ok; "
                  f"run {tm['run_s']:.2f} s (engine {tm['engine_s']:.2f} s summed over workers), "
                  f"writing {tm['write_s'] + tm['plot_s']:.2f} s, total {tm['total_s']:.2f} s")
    for j, o in bad[:5]:
        console.print(f"  {j.job_id}: {o.outcome} ({o.reason})", markup=False, soft_wrap=True)
    if len(bad) > 5:
        console.print(f"  ... and {len(bad) - 5} more not ok: every job's outcome and reason are in summary.csv",
                      markup=False, soft_wrap=True)


def print_check(console, err, reports, verbose: bool) -> list:
    """The drift table of ``wmrctl check``; returns the failing reports."""
    table = Table(title="wmrctl check", header_style="bold")
    for col in ("config", "run", "metric", "expected", "measured", "tolerance", "verdict"):
        table.add_column(col, justify="right" if col in ("expected", "measured") else "left", overflow="fold")

    from .junit import number as num

    n_rows = n_bad = 0
    for rep in reports:
        for r in rep.rows:
            n_rows += 1
            bad = r.verdict != "pass"
            n_bad += bad
            if bad or verbose:
                style = "[bold red]" if bad else "[green]"
                table.add_row(str(rep.path), r.run, r.metric, num(r.expected), num(r.measured), r.tolerance, f"{style}{r.verdict}[/]")
        passed = sum(r.verdict == "pass" for r in rep.rows)
        if not verbose or rep.error:  # a config that could not be read or run never shows as pass
            table.add_row(str(rep.path), "(all)", f"{len(rep.rows)} values", "", "", "",
                          "[bold red]ERROR[/]" if rep.error else
                          "[green]pass[/]" if passed == len(rep.rows) else f"[bold red]{len(rep.rows) - passed} DRIFT[/]")
    console.print(table)
    for rep in reports:
        if rep.error:
            err.print(f"[bold red]error[/] {rep.path}: {rep.error}")
        for what, ok, detail in rep.determinism:
            console.print(f"{'[green]ok[/]' if ok else '[bold red]FAIL[/]'}  {rep.path}: {what}: {detail}", soft_wrap=True)
    bad_cfg = [r for r in reports if not r.ok]
    console.print(f"{len(reports)} configs, {n_rows} values: {n_rows - n_bad} pass, {n_bad} drift; "
                  f"{len(bad_cfg)} config(s) failing")
    for rep in bad_cfg:
        names = sorted({f"{r.run}.{r.metric}" for r in rep.rows if r.verdict != "pass"})
        if names:  # a config that could not run has its error above, not a drift
            err.print(f"drift in {rep.path}: {', '.join(names[:10])}{' ...' if len(names) > 10 else ''}", markup=False)
    return bad_cfg
