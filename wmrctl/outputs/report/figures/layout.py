r"""The frame of every figure: fixed grids of axes (set margins, no tight_layout), the
title in lines that fit (never broken inside a mathtext formula) with a second line of
notes, panel titles, one legend in a strip above the panels, and the tick locator of the
linear axes.  Imports matplotlib: only the drawing functions import it.

Tick locations are matplotlib's own choice (``MaxNLocator`` with the steps of its
``AutoLocator``) without the location it returns beyond each end of the view: the axis
builds a ``Tick`` (three lines, two texts) for every location it is given, drawn or not.
"""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from .style import DPI


def layout(width: float, height: float, rows: int, cols: int, left=0.09, right=0.98, bottom=0.11, top=0.80,
           wspace=0.28, hspace=None, width_ratios=None, sharex_cols=False) -> tuple:
    """The arguments of :func:`new_figure` as one hashable key (every default filled in)."""
    return (width, height, rows, cols, left, right, bottom, top, wspace, hspace,
            tuple(width_ratios) if width_ratios is not None else None, bool(sharex_cols))


def new_figure(width: float, height: float, rows: int, cols: int, **kw):
    """A figure with a fixed grid of axes (no tight_layout: the margins are set here);
    keyword arguments as :func:`layout`.

    With ``sharex_cols`` the rows of each column share one x-axis, whose tick labels
    (and axis label, set by the caller) are drawn under the bottom row only."""
    return figure_for(layout(width, height, rows, cols, **kw))


def grid_in(fig, rows: int, cols: int, **kw):
    """The grid of :func:`new_figure` drawn into a figure the caller made (a notebook's
    ``plt.figure()``), at that figure's size and resolution; returns ``axes``."""
    w, h = fig.get_size_inches()
    return figure_for(layout(float(w), float(h), rows, cols, **kw), fig)[1]


def figure_for(key: tuple, fig=None):
    """``(fig, axes)`` of the layout ``key`` (see :func:`layout`), in ``fig`` when given."""
    width, height, rows, cols, left, right, bottom, top, wspace, hspace, width_ratios, sharex_cols = key
    if fig is None:
        fig = Figure(figsize=(width, height), dpi=DPI)
    if hspace is None:                 # rows sharing a time axis need no room for its tick labels
        hspace = 0.12 if sharex_cols else 0.35
    gs = fig.add_gridspec(rows, cols, left=left, right=right, bottom=bottom, top=top,
                          wspace=wspace, hspace=hspace, width_ratios=list(width_ratios) if width_ratios else None)
    axes = np.empty((rows, cols), dtype=object)
    for r in range(rows):
        for c in range(cols):
            share = axes[0, c] if (sharex_cols and r > 0) else None
            axes[r, c] = fig.add_subplot(gs[r, c], sharex=share)
            axes[r, c].grid(alpha=0.3)
            for axis in (axes[r, c].xaxis, axes[r, c].yaxis):   # at most 7 ticks; none built beyond the view
                axis.set_major_locator(InViewLocator(nbins=6))
            if sharex_cols and r < rows - 1:   # the bottom row's time axis says it for the column
                axes[r, c].xaxis.set_tick_params(labelbottom=False)
    return fig, axes


STEPS = (1, 2, 2.5, 5, 10)      # those of matplotlib's AutoLocator
RTOL = 1e-9                     # kept inside the view when this close to it (matplotlib draws within 1e-10)


class InViewLocator(MaxNLocator):
    """``MaxNLocator(nbins, steps=STEPS)`` keeping only the locations inside the view
    interval (within ``RTOL`` of its span).  A narrow axis gets fewer intervals, as many
    as matplotlib's ``nbins="auto"`` gives it (``Axis.get_tick_space``: three label
    heights per tick along x, two along y), so its labels do not run into each other."""

    def __init__(self, nbins: int = 6):
        super().__init__(nbins=nbins, steps=list(STEPS))
        self.max_bins = nbins

    def __call__(self):
        self.set_params(nbins=max(1, min(self.max_bins, self.axis.get_tick_space())))
        locs = np.asarray(super().__call__())
        lo, hi = sorted(self.axis.get_view_interval())
        tol = RTOL * (hi - lo)
        return locs[(locs >= lo - tol) & (locs <= hi + tol)]


TITLE_LINE_IN = 1.2 * 11 / 72.0    # one more line of the 11-pt title
SUB_LINE_IN = 1.2 * 8 / 72.0       # one more line of the 8-pt second line


def title_text(width_in: float, title: str) -> str:
    """The title in lines that fit a figure ``width_in`` wide at 11 pt bold: broken at
    spaces, never inside a ``$...$`` formula (a title with mathtext ran off the right
    edge of a narrow figure: a one-controller heatmap); widths as printed, formulas'
    commands and markup not counted."""
    width = max(40, int(width_in * 10.5))  # printed characters that fit at 11 pt bold
    if _printed_len(title) <= width:
        return title
    lines, line = [], ""
    for word in _words(title):
        if line and _printed_len(line + " " + word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    return "\n".join(lines + [line])


def _words(text: str) -> list[str]:
    """``text`` split at spaces outside ``$...$`` formulas."""
    parts = text.split("$")
    keep = "$".join(p.replace(" ", "\0") if k % 2 else p for k, p in enumerate(parts))
    return [w.replace("\0", " ") for w in keep.split(" ") if w]


def _printed_len(text: str) -> int:
    """Characters printed of ``text``: a formula's commands and markup (``\\varphi``, ``_d``,
    braces) count as one character or none, plain text as written."""
    import re

    parts = text.split("$")
    return sum(len(re.sub(r"[{}^_\\]", "", re.sub(r"\\[a-zA-Z]+", "x", p))) if k % 2 else len(p)
               for k, p in enumerate(parts))


def titles(fig, title: str, subtitle: str = "") -> None:
    """Figure title (what and which experiment) and a second line (overrides, notes),
    under the title's last line when the title takes more than one."""
    title = title_text(fig.get_figwidth(), title)
    fig.suptitle(title, x=0.01, y=0.995, ha="left", va="top", fontsize=11, fontweight="bold")
    if subtitle:
        y = 0.935 - title.count("\n") * TITLE_LINE_IN / fig.get_figheight()
        fig.text(0.01, y, _wrap(subtitle, int(fig.get_figwidth() * 16)), ha="left", va="top", fontsize=8,
                 color="0.3")


def _wrap(text: str, width: int) -> str:
    """``text`` in lines of at most ``width`` characters (8 pt), never broken inside a
    ``$...$`` formula."""
    import textwrap

    if len(text) <= width:
        return text
    parts = text.split("$")
    keep = "$".join(p.replace(" ", "\0") if k % 2 else p for k, p in enumerate(parts))   # no break in a formula
    return "\n".join(textwrap.wrap(keep, width)).replace("\0", " ")


def panel_title(ax, text: str) -> None:
    """A panel's title as plain text above it (``set_title`` re-measures the axes on every draw)."""
    ax.text(0.5, 1.015, text, transform=ax.transAxes, ha="center", va="bottom", fontsize=9)


def text_width_in(text: str, size: float = 8.0) -> float:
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
    entry = max(text_width_in(lab) for lab in labels) + 0.55     # handle, gap, text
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
