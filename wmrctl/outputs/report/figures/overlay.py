r"""The overlay of chosen signals of saved runs (``wmrctl plot --signals``): one panel per
signal against time, each run in the colour and line style it has in the folder's other
figures, references where the runs carry them, and the marks of runs that are not ok.
``Result.plot()`` and ``plot_runs`` of the Python API draw this same figure
(:func:`wmrctl.outputs.storage.result.plot_runs`)."""
from __future__ import annotations

from .layout import grid_in, legend_above, new_figure, titles
from .paper import _finish, _reference
from .sets import Series
from .style import colour, label, style

REFERENCE = {"v": "v_ref", "phi": "phi_ref"}


def overlay(runs: list[Series], signals, title: str, subtitle: str = "", fig=None):
    """One panel per signal in ``signals`` (a column of the runs' time series), shared
    time axis; a run without that column is left out of its panel.  The figure is new
    (10 in wide, 2.1 in per panel), or ``fig`` (a :class:`matplotlib.figure.Figure` the
    caller made), drawn with the same margins at its own size."""
    rows = len(signals)
    if fig is None:
        h = 1.3 + 2.1 * rows
        fig, axes = new_figure(10, h, rows, 1, top=1 - 1.25 / h, bottom=0.6 / h, left=0.08, right=0.97,
                               sharex_cols=True)
    else:
        h = float(fig.get_size_inches()[1])
        axes = grid_in(fig, rows, 1, top=1 - 1.25 / h, bottom=0.6 / h, left=0.08, right=0.97, sharex_cols=True)
    for r, sig in enumerate(signals):
        ax = axes[r, 0]
        have = [s for s in runs if sig in s.ts]
        ref = REFERENCE.get(sig)
        include = ()
        if ref and have and all(ref in s.ts for s in have):
            _reference(ax, have, ref, label(ref).split(" (")[0])
            include = [float(f(s.ts[ref])) for s in have for f in (min, max)]
        ys = []
        for s in have:
            i = runs.index(s)
            ax.plot(s.ts["t"], s.ts[sig], ls=style(s, i), color=colour(s, i), lw=1.1, label=s.label, gid=f"run:{s.label}")
            ys.append(s.ts[sig])
        _finish(ax, have, ys, None, label(sig), include=include, xlabel=r == rows - 1)
    titles(fig, title, subtitle)
    legend_above(fig, axes, y=1 - 0.8 / h)
    return fig
