r"""What every figure shares: the run data handed to a drawing process, labels with units,
colours, fixed layouts and saving in several formats (outcome marks: :mod:`.marks`).

Figures only draw.  A :class:`Series` carries one run's finished columns (the
``timeseries.csv`` content) and its outcome; nothing here computes a metric.  This module
imports matplotlib only inside the functions that draw, so the process that prepares the
figures does not load it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .scales import FENCE, before_blow_up, robust_ylim  # noqa: F401 - the figures import them from here
from .texts import _wrap, title_text, titles  # noqa: F401 - as above

DPI = 150
FORMATS = ("png", "svg", "pdf")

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


@dataclass
class Series:
    """One finished run as a figure sees it: columns, controller, outcome."""

    label: str
    controller: str
    ts: dict
    outcome: str = "ok"
    outcome_t: float | None = None
    note: str = ""
    slot: int | None = None      # the run's place among the runs of its folder: its colour and line style there


    @property
    def ok(self) -> bool:
        return self.outcome == "ok"


def outcome_of(run) -> tuple[str, float | None]:
    """``(outcome, time)`` of a run: its ``outcome`` when it has one, else status/t_end."""
    o = getattr(run, "outcome", None)
    if o is None:
        status = getattr(run, "status", "ok")
        return status, (None if status == "ok" else float(getattr(run, "t_end", np.nan)))
    if isinstance(o, str):
        name = o
        t = getattr(run, "outcome_t", None)
        if t is None:
            t = getattr(run, "t_outcome", None)
    else:
        name = next((str(getattr(o, a)) for a in ("name", "kind", "outcome", "value") if hasattr(o, a)), str(o))
        t = next((getattr(o, a) for a in ("t", "time", "t_event") if getattr(o, a, None) is not None), None)
    if name != "ok" and t is None:
        t = float(getattr(run, "t_end", np.nan))
    return name, (None if t is None or name == "ok" else float(t))


def series(run, label: str | None = None) -> Series:
    """A :class:`Series` from an engine ``Run`` (its own columns, never another run's)."""
    name, t = outcome_of(run)
    return Series(label=label or run.label, controller=run.scenario.controller.type, ts=run.ts,
                  outcome=name, outcome_t=t)


STYLES = ("-", "--", "-.", (0, (5, 1.5, 1, 1.5, 1, 1.5)))   # solid, dashed, dash-dot, dash-dot-dot: none dotted like the paper's values


def colour(s: Series, i: int = 0) -> str:
    """The run's controller colour; runs that share a controller (variants) take theirs
    from their :attr:`Series.slot` in the folder, so they keep it in every figure, else
    from their position ``i`` in the figure."""
    i = i if s.slot is None else s.slot
    return CONTROLLER_COLOURS.get(s.controller, EXTRA_COLOURS[i % len(EXTRA_COLOURS)])


def style(s: Series, i: int = 0):
    """The run's line style: from its :attr:`Series.slot` when it has one, else from ``i``."""
    return STYLES[(i if s.slot is None else s.slot) % len(STYLES)]


def panel_title(ax, text: str) -> None:
    """A panel's title as plain text above it (``set_title`` re-measures the axes on every draw)."""
    ax.text(0.5, 1.015, text, transform=ax.transAxes, ha="center", va="bottom", fontsize=9)


def _text_width_in(text: str, size: float = 8.0) -> float:
    """Rough printed width (inches) of a label: mathtext commands and markup removed,
    0.55 em per character."""
    import re

    plain = re.sub(r"\\[a-zA-Z]+|[${}^_\\]", "", text)
    return 0.55 * size / 72.0 * len(plain)


# measured on the Agg renderer at 8 pt, frameon=False: a legend of n rows is at most
# LEGEND_PAD_IN + n LEGEND_ROW_IN high (0.033 in of pad with plain labels, 0.073 with
# mathtext such as $\hat d$); a panel title's top is PANEL_TITLE_IN above its axes
LEGEND_ROW_IN, LEGEND_PAD_IN = 0.169, 0.073
PANEL_TITLE_IN = 0.17


def _strip(fig, axes, gs) -> tuple[float, float]:
    """The figure fractions ``(lo, hi)`` free between the top of the panels (and their
    panel titles) and the bottom of the figure's texts above them (:func:`titles`)."""
    h_in = fig.get_figheight()
    titled = any(t.get_position()[1] > 1.0 for ax in np.ravel(axes) for t in ax.texts)
    lo = gs.top + PANEL_TITLE_IN / h_in * titled
    hi = 1.0
    for t in fig.texts:               # the title and its second line, top-aligned
        y0 = t.get_position()[1]
        if y0 > lo:
            # measured: the first line reaches 1.02 em below its top, each further one 1.2 em more;
            # with mathtext in it ($\hat d$, $\varphi_d$) 1.45 em and 1.4 em
            lines, math = t.get_text().count("\n") + 1, "$" in t.get_text()
            depth = (1.45 + 1.4 * (lines - 1)) if math else (1.02 + 1.2 * (lines - 1))
            hi = min(hi, y0 - depth * t.get_fontsize() / 72.0 / h_in)
    return lo, hi


def legend_above(fig, axes, y: float = 0.885, ncol: int | None = None) -> None:
    """One legend for the whole figure, in its own strip above the axes (hides no data).

    When its entries do not fit on one line of that strip (many runs, long labels), they
    go in as many rows as the strip between the panels and the titles holds; when they
    do not fit there either, the legend goes to the right of the axes instead, in one column (two if it would be
    taller than the axes), and the axes are narrowed to make room: it never overlaps the
    notes, the panel titles or the data."""
    handles, labels, seen = [], [], set()
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in seen and not lab.startswith("_"):
                seen.add(lab)
                handles.append(h)
                labels.append(lab)
    if not handles:
        return
    w_in, h_in = fig.get_figwidth(), fig.get_figheight()
    entry = max(_text_width_in(lab) for lab in labels) + 0.55     # handle, gap, text
    n = ncol or min(len(labels), 5)
    gs = np.ravel(axes)[0].get_subplotspec().get_gridspec()
    lo, hi = _strip(fig, axes, gs)            # the free strip between the panels and the titles
    room = (hi - lo) * h_in
    if len(labels) <= n and n * entry <= 0.96 * w_in and room >= LEGEND_PAD_IN + LEGEND_ROW_IN + 0.005:
        # one row; at ``y`` unless the titles' lines reach down to it: then in the middle of what is free
        half = ((LEGEND_PAD_IN + LEGEND_ROW_IN) / 2 + 0.0025) / h_in
        yc = y if lo + half <= y <= hi - half else 0.5 * (lo + hi)
        fig.legend(handles, labels, loc="center", bbox_to_anchor=(0.5, yc), ncol=n, fontsize=8, frameon=False)
        return
    cols = max(1, min(n if ncol else len(labels), int(0.96 * w_in // entry)))
    rows = -(-len(labels) // cols)
    if LEGEND_PAD_IN + rows * LEGEND_ROW_IN + 0.005 <= room:     # a few rows above the panels still hide nothing
        fig.legend(handles, labels, loc="center", bbox_to_anchor=(0.5, 0.5 * (lo + hi)), ncol=cols, fontsize=8,
                   frameon=False)
        return
    cols = 1 if len(labels) * 0.17 <= (gs.top - gs.bottom) * h_in else 2
    room = (cols * entry + 0.2) / w_in
    right = min(gs.right, 1.0 - room)
    n = gs.get_geometry()[1]
    ws = gs.wspace or 0.0            # keep the gap between columns as wide (in inches) as it was:
    gap = ws * (gs.right - gs.left) / (n + (n - 1) * ws)      # room for a panel's y tick and axis labels
    gs.update(right=right, wspace=gap * n / ((right - gs.left) - (n - 1) * gap) if n > 1 else ws)
    for ax in fig.axes:              # update() moves only the axes it knows of; move every one of this grid
        spec = ax.get_subplotspec()
        if spec is not None and spec.get_gridspec() is gs:
            ax.set_position(spec.get_position(fig))
    fig.legend(handles, labels, loc="center left", bbox_to_anchor=(1.0 - room + 0.1 / w_in, 0.5 * (gs.top + gs.bottom)),
               ncol=cols, fontsize=8, frameon=False)


def share_mathtext(canvas) -> None:
    """Give ``canvas``'s Agg renderer this process's one mathtext parse cache
    (:mod:`.mathcache`, kept across a fork with the child's own fonts)."""
    from . import glyphcache
    from .mathcache import share

    renderer = canvas.get_renderer()
    share(renderer)
    glyphcache.install(renderer)


def _write_png(canvas, path: Path) -> None:
    r"""Draw ``canvas`` with Agg and write its pixels as PNG (:mod:`.png`: RGB when every
    pixel is opaque, the figures' white background; RGBA otherwise; the resolution in
    the file, no text chunks, so the bytes repeat run to run)."""
    from . import png

    share_mathtext(canvas)
    canvas.draw()
    png.write(path, png.encode(np.asarray(canvas.buffer_rgba()), DPI))


def save(fig, stem: Path, formats=("png",)) -> list[Path]:
    """Write ``stem.<fmt>`` for each format (no creation date, and SVG ids hashed with a
    fixed salt instead of a random one, so the bytes repeat).  PNG goes from the Agg
    buffer (:func:`_write_png`); SVG and PDF through ``savefig``."""
    from contextlib import nullcontext

    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    out = []
    for fmt in formats:
        p = Path(stem).parent / f"{Path(stem).name}.{fmt}"   # stems may hold dots (plant.k_scale)
        meta = {"Date": None} if fmt == "svg" else {"CreationDate": None}
        try:
            if fmt == "png" and fig.dpi == DPI:
                _write_png(canvas, p)
            elif fmt == "png":          # a figure made at another resolution: savefig redraws it at DPI
                fig.savefig(p, format=fmt, dpi=DPI, metadata={"Software": None}, pil_kwargs={"compress_level": 1})
            else:
                with matplotlib.rc_context({"svg.hashsalt": "wmrctl"}) if fmt == "svg" else nullcontext():
                    fig.savefig(p, format=fmt, dpi=DPI, metadata=meta)
        except OSError as exc:         # a full disk: the writer's error names no file
            if not exc.filename:
                exc.filename = str(p)
            raise
        out.append(p)
    return out


def parse_formats(text: str | None) -> tuple[str, ...]:
    """``"png,svg"`` -> ``("png", "svg")``; an unknown format is a ValueError naming it."""
    if text is None:
        return ("png",)
    if not text.replace(",", "").strip():   # "" or ",": an unset variable, not a choice of the default
        raise ValueError(f"--format: no format given ({text!r}); choose from {', '.join(FORMATS)}")
    fmts = tuple(dict.fromkeys(f.strip().lower() for f in text.split(",") if f.strip()))
    bad = [f for f in fmts if f not in FORMATS]
    if bad or not fmts:
        raise ValueError(f"--format: unknown format {', '.join(bad) or repr(text)}; choose from {', '.join(FORMATS)}")
    return fmts


@dataclass
class FigJob:
    """One figure to draw: the drawing function's name in :data:`DRAW`, its arguments, the
    file stem, and what the report says about it."""

    kind: str
    stem: Path
    kwargs: dict = field(default_factory=dict)
    paper_fig: str = ""          # "4".."10", or "" for a figure beyond the paper
    caption: str = ""
