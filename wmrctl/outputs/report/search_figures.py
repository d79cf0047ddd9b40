"""Figures of a search (``tune``, ``falsify``): drawn with matplotlib's object API on a
fixed layout from the recorded generations; nothing is computed here."""
from __future__ import annotations

import math
from pathlib import Path


def convergence(generations: list[dict], ylabel: str, title: str, path: Path, reference: float | None = None,
                log: bool = False, threshold: float | None = None, subtitle: str = "",
                formats=("png",)) -> list[Path]:
    """Best and median score per generation, the best so far, and an optional reference
    line (the base gains' objective, or a falsification's threshold 0), written to
    ``path`` (its suffix replaced by each of ``formats``); returns the files."""
    from .figures.pool import save

    fig = convergence_figure(generations, ylabel, title, reference, log, threshold, subtitle)
    return save(fig, Path(path).with_suffix(""), formats)


def convergence_figure(generations: list[dict], ylabel: str, title: str, reference: float | None = None,
                       log: bool = False, threshold: float | None = None, subtitle: str = ""):
    """The :class:`~matplotlib.figure.Figure` of :func:`convergence`; a penalised
    (infeasible) reference is named in the legend, not drawn at its penalty value, and
    a search without one feasible score says so instead of drawing empty axes."""
    from matplotlib.ticker import MaxNLocator

    from .figures.layout import legend_above, new_figure, titles
    from ..analysis.objectives import PENALTY

    def shown(v):
        return v if v is not None and math.isfinite(v) and v < PENALTY else math.nan

    generations = [{**r, "best": shown(r["best"]), "best_so_far": shown(r["best_so_far"])} for r in generations]
    g = [r["generation"] for r in generations]
    fig, axes = new_figure(9, 4.6, 1, 1, top=0.76, left=0.10, right=0.97, bottom=0.12)
    ax = axes[0, 0]
    med = [shown(r.get("median")) for r in generations]
    ax.plot(g, [r["best"] for r in generations], "o", ms=3, color="C0", label="best trial of the generation")
    if any(math.isfinite(m) for m in med):
        ax.plot(g, med, "-", lw=1.0, color="C1", label="median of the generation")
    ax.step(g, [r["best_so_far"] for r in generations], where="post", color="k", lw=1.4, label="best so far")
    if reference is not None and math.isfinite(reference) and reference < PENALTY:
        ax.axhline(reference, color="C2", ls="--", lw=1.0, label=f"base gains ({reference:.4g})")
    elif reference is not None:     # a penalty, not a score: drawn, it would flatten the curve
        ax.plot([], [], " ", label="base gains: infeasible (not drawn)")
    if threshold is not None:
        ax.axhline(threshold, color="C3", ls=":", lw=1.0, label="requirement boundary")
    vals = [r["best"] for r in generations] + [r["best_so_far"] for r in generations]
    vals = [v for v in vals if math.isfinite(v)]
    if not vals:
        ax.text(0.5, 0.5, f"no feasible candidate in {len(g)} generation{'s' if len(g) != 1 else ''}: every score is "
                "a penalty\n(constraints missed), so there is no curve to draw; history.csv lists them",
                transform=ax.transAxes, ha="center", va="center", fontsize=9, color="#d62728", gid="nothing-drawn")
        ax.set_yticks([])               # no score to read off: no numbers that look like one
    if g:
        ax.set_xlim(min(g) - 0.5, max(g) + 0.5)
    ax.xaxis.set_major_locator(MaxNLocator(nbins=8, integer=True, min_n_ticks=1))    # generations are whole numbers
    if log and vals and all(v > 0 for v in vals):
        ax.set_yscale("log")
    ax.set(xlabel="generation", ylabel=ylabel)
    titles(fig, title, subtitle)
    legend_above(fig, axes, y=0.86)
    return fig
