r"""How a figure shows a run: its colour and line style, and the label with unit of each
column, metric and swept field (mathtext), the same in every figure.  No matplotlib."""
from __future__ import annotations

DPI = 150

# one colour per controller, everywhere (tracking, errors, sweeps)
CONTROLLER_COLOURS = {"dsc": "#1f77b4", "dsc-obs": "#17becf", "nndsc": "#ff7f0e", "nndsc-obs": "#2ca02c"}
EXTRA_COLOURS = ("#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#393b79")  # none is a controller's, the reference's or the outcome red
REF_COLOUR = "k"
OUTCOME_COLOUR = "#d62728"

# mathtext label and unit of each column and metric
SYMBOL = {
    "v": (r"$v$", "m/s"), "v_ref": (r"$v_d$", "m/s"), "phi": (r"$\varphi$", "rad"),
    "phi_ref": (r"$\varphi_d$", "rad"), "omega": (r"$\dot\varphi$", "rad/s"),
    "u_r": (r"$u_r$", "V"), "u_l": (r"$u_l$", "V"), "d": (r"$d$", r"rad/s$^2$"),
    "d_hat": (r"$\hat d$", r"rad/s$^2$"), "k_hat": (r"$\hat k$", "N m/V"),
    "x": (r"$x$", "m"), "y": (r"$y$", "m"), "t": (r"time $t$", "s"),
}
METRIC_LABEL = {
    "settling_time_v": (r"settling time of $v$", "s"),
    "ss_max_abs_error_v": (r"steady max $|v - v_d|$", "m/s"),
    "ss_mean_abs_error_v": (r"steady mean $|v - v_d|$", "m/s"),
    "ss_max_abs_error_phi": (r"steady max $|\varphi - \varphi_d|$", "rad"),
    "ss_mean_abs_error_phi": (r"steady mean $|\varphi - \varphi_d|$", "rad"),
    "rms_error_v": (r"rms $(v - v_d)$", "m/s"),
    "rms_error_phi": (r"rms $(\varphi - \varphi_d)$", "rad"),
    "iae_phi": (r"$\int |\varphi - \varphi_d|\,dt$", "rad s"),
    "max_abs_u_r": (r"max $|u_r|$", "V"), "max_abs_u_l": (r"max $|u_l|$", "V"),
    "control_energy": (r"$\int (u_r^2 + u_l^2)\,dt$", r"V$^2$ s"),
    "rms_error_d": (r"rms $(d - \hat d)$", r"rad/s$^2$"),
}
AXIS_LABEL = {
    "plant.k_scale": (r"$k$ scale (true $k$ / nominal)", "-"),
    "plant.c_scale": (r"$c$ scale (true $c$ / nominal)", "-"),
    "plant.M": (r"mass $M$", "kg"), "plant.r": (r"wheel radius $r$", "m"),
    "plant.Iv": (r"inertia $I_v$", r"kg m$^2$"), "plant.L": (r"half axle $L$", "m"),
    "plant.k": (r"drive gain $k$", "N m/V"), "plant.c": (r"friction $c$", "N m s"),
    "controller.k1": (r"$k_1$", "1/s"), "controller.k2": (r"$k_2$", "1/s"),
    "controller.k3": (r"$k_3$", "1/s"), "controller.tau": (r"$\tau$", "s"),
}


def label(name: str) -> str:
    """Axis label "symbol (unit)" of a column, a metric or a swept field."""
    for table in (SYMBOL, METRIC_LABEL, AXIS_LABEL):
        if name in table:
            sym, unit = table[name]
            return sym if unit == "-" else f"{sym} ({unit})"
    return name


STYLES = ("-", "--", "-.", (0, (5, 1.5, 1, 1.5, 1, 1.5)))   # solid, dashed, dash-dot, dash-dot-dot: none dotted like the paper's values


def colour(s, i: int = 0) -> str:
    """The run's controller colour; runs that share a controller (variants) take theirs
    from their :attr:`Series.slot` in the folder, so they keep it in every figure, else
    from their position ``i`` in the figure."""
    i = i if s.slot is None else s.slot
    return CONTROLLER_COLOURS.get(s.controller, EXTRA_COLOURS[i % len(EXTRA_COLOURS)])


def style(s, i: int = 0):
    """The run's line style: from its :attr:`Series.slot` when it has one, else from ``i``."""
    return STYLES[(i if s.slot is None else s.slot) % len(STYLES)]
