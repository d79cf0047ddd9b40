r"""Fixed figure layouts: a grid of axes with set margins (no tight_layout), keyed by its
arguments, and blank figures of those layouts built ahead by a drawing worker while the
command still simulates (:func:`prebuild`), which :func:`new_figure` hands out once each.
"""
from __future__ import annotations

import numpy as np

from .common import DPI


def layout(width: float, height: float, rows: int, cols: int, left=0.09, right=0.98, bottom=0.11, top=0.80,
           wspace=0.28, hspace=None, width_ratios=None, sharex_cols=False) -> tuple:
    """The arguments of :func:`new_figure` as one hashable key (every default filled in)."""
    return (width, height, rows, cols, left, right, bottom, top, wspace, hspace,
            tuple(width_ratios) if width_ratios is not None else None, bool(sharex_cols))


# Blank figures built ahead by a drawing worker while it waits for its first job
# (:func:`prebuild`), by layout key; :func:`new_figure` hands them out once each.
_STOCK: dict[tuple, list] = {}
PREBUILT_TICKS = 7   # Tick objects made ahead per axis (InViewLocator(nbins=6) places at most 7)


def new_figure(width: float, height: float, rows: int, cols: int, **kw):
    """A figure with a fixed grid of axes (no tight_layout: the margins are set here);
    keyword arguments as :func:`layout`.  A blank figure of the same layout built ahead
    by :func:`prebuild` is used when there is one: the same objects, made earlier, so the
    files are the same bytes.

    With ``sharex_cols`` the rows of each column share one x-axis, whose tick labels
    (and axis label, set by the caller) are drawn under the bottom row only."""
    return figure_for(layout(width, height, rows, cols, **kw))


def figure_for(key: tuple):
    """``(fig, axes)`` of the layout ``key`` (see :func:`layout`): a prebuilt one if any."""
    stock = _STOCK.get(key)
    if stock:
        return stock.pop()
    return _build(key)


def grid_in(fig, rows: int, cols: int, **kw):
    """The grid of :func:`new_figure` drawn into a figure the caller made (a notebook's
    ``plt.figure()``), at that figure's size and resolution; returns ``axes``."""
    w, h = fig.get_size_inches()
    return _build(layout(float(w), float(h), rows, cols, **kw), fig)[1]


def _build(key: tuple, fig=None):
    from matplotlib.figure import Figure

    from .ticks import InViewLocator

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


def prebuild(keys, stop=lambda: False) -> int:
    """Build one blank figure per layout key, with the Tick objects its axes will need
    (making them is about a third of drawing a figure), for :func:`new_figure` to use.
    A drawing worker calls this in the time it waits for the caller's simulation; it
    stops as soon as ``stop()`` is true (a job has arrived).  Returns how many it built."""
    n = 0
    for key in keys:
        if stop():
            break
        fig, axes = _build(key)
        for ax in fig.axes:
            ax.xaxis.get_major_ticks(PREBUILT_TICKS)
            ax.yaxis.get_major_ticks(PREBUILT_TICKS)
        _STOCK.setdefault(key, []).append((fig, axes))
        n += 1
    return n
