r"""Monte Carlo sweeps: the empirical distribution (ECDF) of a metric per controller, over
the jobs that did their job, with every outcome counted.  Rows as in :mod:`.sweep`."""
from __future__ import annotations

import numpy as np

from .layout import legend_above, new_figure, titles
from .style import OUTCOME_COLOUR, label
from .sweep import _colour, _controllers, _counts, _title


def distribution(table: list[dict], metric: str, title: str = "", subtitle: str = ""):
    """Empirical CDF of a metric per controller over its jobs that ended ok: a curve ends
    at the fraction of its jobs that are ok and have a value (dotted line).  A job that is
    not ok never counts toward a curve; its value, when it has one, is a red mark on the
    controller's rug below 0.  The legend counts every outcome."""
    fig, axes = new_figure(9, 4.6, 1, 1, top=0.70, left=0.10, right=0.97)   # room for a row per controller above
    ax = axes[0, 0]
    allv, ctrls = [], _controllers(table)
    for i, c in enumerate(ctrls):
        rows = [r for r in table if r["controller"] == c]
        y = np.array([r["metrics"].get(metric, np.nan) for r in rows], float)
        ok = np.array([r.get("outcome", "ok") == "ok" for r in rows]) & np.isfinite(y)
        fin, bad = np.sort(y[ok]), y[~ok & np.isfinite(y)]
        ax.step(fin, np.arange(1, fin.size + 1) / len(rows), where="post", color=_colour(c, i), lw=1.4,
                ls=("-", "--", "-.", ":")[i % 4], label=f"{c}: {_counts(table, c)}; ok with a value {fin.size}",
                gid=f"ecdf:{c}")
        if fin.size < len(rows):
            ax.axhline(fin.size / len(rows), color=_colour(c, i), lw=0.6, ls=":")
        if bad.size:
            ax.plot(bad, np.full(bad.size, -0.03 * (i + 1)), ls="", marker="|", ms=7, color=OUTCOME_COLOUR,
                    gid=f"not_ok:{c}")
        allv += [fin, bad]
    allv = np.concatenate(allv) if allv else np.array([])
    if allv.size and allv.min() > 0 and allv.max() / allv.min() > 100:
        ax.set_xscale("log")
    ax.set_ylim(-0.03 * (len(ctrls) + 1), 1.02)
    ax.set(xlabel=label(metric), ylabel="fraction of jobs ok with value $\\leq$ x")
    titles(fig, _title(title, f"distribution of {label(metric)} per controller"),
           (subtitle + "; " if subtitle else "") + "curves: jobs that ended ok, up to the fraction that did (dotted); red marks below 0: "
           "values of jobs that are not ok")
    legend_above(fig, axes, y=0.855, ncol=1)
    return fig
