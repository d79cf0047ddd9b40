"""Terminal tables of metrics (rich).  Printing only: the numbers come from metrics."""
from __future__ import annotations

import math

from rich.table import Table

SHOWN = (
    ("settling_time_v", "t_s v (s)"),
    ("ss_max_abs_error_v", "max|e_v| ss"),
    ("ss_max_abs_error_phi", "max|e_phi| ss"),
    ("ss_mean_abs_error_phi", "mean|e_phi| ss"),
    ("rms_error_phi", "rms e_phi"),
    ("iae_phi", "IAE phi"),
    ("max_abs_u_r", "max|u_r|"),
    ("max_abs_u_l", "max|u_l|"),
    ("control_energy", "energy"),
    ("rms_error_d", "rms e_d ss"),
)


def _cell(x: float) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.4g}"


def print_metrics(console, runs, mark_best: bool = False) -> None:
    """One row per run; with ``mark_best`` the smallest value per column is marked."""
    table = Table(title="metrics", header_style="bold")
    table.add_column("run")
    table.add_column("controller")
    table.add_column("status")
    for _, head in SHOWN:
        table.add_column(head, justify="right")
    best = {}
    if mark_best and len(runs) > 1:
        for key, _ in SHOWN:
            vals = [r.metrics.get(key, math.nan) for r in runs if r.status == "ok"]
            vals = [v for v in vals if not math.isnan(v)]
            if vals:
                best[key] = min(vals)
    for r in runs:
        cells = []
        for key, _ in SHOWN:
            v = r.metrics.get(key, math.nan)
            c = _cell(v)
            if key in best and not math.isnan(v) and v == best[key]:
                c = f"[bold green]{c} *[/]"
            cells.append(c)
        status = r.status if r.status == "ok" else f"[red]{r.status} at {r.t_end:.3g} s[/]"
        table.add_row(r.label, r.scenario.controller.type, status, *cells)
    console.print(table)
    if best:
        console.print("* best (smallest) value in its column")
