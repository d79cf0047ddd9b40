"""Figures of a search (``tune``, ``falsify``): drawn with matplotlib's object API from
the recorded generations; nothing is computed here."""
from __future__ import annotations

import math
from pathlib import Path


def convergence(generations: list[dict], ylabel: str, title: str, path: Path, reference: float | None = None,
                log: bool = False, threshold: float | None = None) -> Path:
    """Best and median score per generation, the best so far, and an optional reference
    line (the base gains' objective, or a falsification's threshold 0), written to ``path``."""
    fig = convergence_figure(generations, ylabel, title, reference, log, threshold)
    fig.savefig(path, dpi=150, metadata={"Software": None})
    return path


def convergence_figure(generations: list[dict], ylabel: str, title: str, reference: float | None = None,
                       log: bool = False, threshold: float | None = None):
    """The :class:`~matplotlib.figure.Figure` of :func:`convergence`; a penalised
    (infeasible) reference is named in the legend, not drawn at its penalty value."""
    from matplotlib.figure import Figure

    from .objectives import PENALTY

    def shown(v):
        return v if math.isfinite(v) and v < PENALTY else math.nan

    generations = [{**r, "best": shown(r["best"]), "best_so_far": shown(r["best_so_far"])} for r in generations]
    g = [r["generation"] for r in generations]
    fig = Figure(figsize=(7.5, 4.2), layout="constrained")
    ax = fig.subplots()
    med = [r["median"] for r in generations]
    ax.plot(g, [r["best"] for r in generations], "o", ms=3, color="C0", label="best of the generation")
    if any(math.isfinite(m) for m in med):
        ax.plot(g, med, "-", lw=1.0, color="C1", label="median of the generation")
    ax.step(g, [r["best_so_far"] for r in generations], where="post", color="k", lw=1.4, label="best so far")
    if reference is not None and math.isfinite(reference) and reference < PENALTY:
        ax.axhline(reference, color="C2", ls="--", lw=1.0, label=f"base gains ({reference:.4g})")
    elif reference is not None:     # a penalty, not a score: drawn, it would flatten the curve
        ax.plot([], [], " ", label="base gains: infeasible\n(not drawn)")
    if threshold is not None:
        ax.axhline(threshold, color="C3", ls=":", lw=1.0, label="requirement boundary")
    vals = [r["best"] for r in generations] + [r["best_so_far"] for r in generations]
    vals = [v for v in vals if math.isfinite(v)]
    if log and vals and all(v > 0 for v in vals):
        ax.set_yscale("log")
    ax.set(title=title, xlabel="generation", ylabel=ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig
