"""Terminal tables of metrics (rich).  Printing only: the numbers come from metrics.

Metrics are rows and runs are columns, so the table fits a terminal for any number
of metrics; with several runs the best (smallest) value of each row is marked.
"""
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
    ("control_energy", "energy int(u_r^2+u_l^2)"),
    ("rms_error_d", "ss rms d - d_hat"),
)


def _cell(x: float) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.4g}"


def print_metrics(console, runs, mark_best: bool = False) -> None:
    """Print the metrics of ``runs`` (objects with label, status, t_end, metrics)."""
    table = Table(title="metrics", header_style="bold")
    table.add_column("metric")
    for r in runs:
        table.add_column(r.label, justify="right")
    status = []
    for r in runs:
        status.append("ok" if r.status == "ok" else f"[red]{r.status} at {r.t_end:.3g} s[/]")
    table.add_row("status", *status)
    mark = mark_best and len(runs) > 1
    for key, head in SHOWN:
        vals = [r.metrics.get(key, math.nan) for r in runs]
        ok = [v for v, r in zip(vals, runs) if r.status == "ok" and not math.isnan(v)]
        best = min(ok) if (mark and len(ok) > 1) else None
        cells = []
        for v in vals:
            c = _cell(v)
            if best is not None and not math.isnan(v) and v == best:
                c = f"[bold green]{c} *[/]"
            cells.append(c)
        table.add_row(head, *cells)
    console.print(table)
    if mark:
        console.print("* best (smallest) value of the row; ss = steady-state window")
