r"""The paper's Figures 4-10 (Luo et al. 2014, Section 5), each from its own runs.

Every function takes :class:`~.sets.Series` (one per run, each carrying its own
columns) and returns a :class:`matplotlib.figure.Figure`.  Full runs sit beside a
transient zoom or the steady-state window; the paper's reported values are drawn as
bands or lines when given (``paper=[{"kind": "band", "value": 0.003, "label": ...}]``).
"""
from __future__ import annotations

import numpy as np

from .layout import figure_for, layout, legend_above, panel_title, titles
from .marks import add_note, mark_outcome, note_text, stack_notes
from .scales import robust_ylim, symlog_threshold
from .sets import Series
from .style import OUTCOME_COLOUR, REF_COLOUR, STYLES, colour, label, style


# The fixed layouts of these figures (:func:`~.layout.layout` keys)
TRACKING = {rows: layout(10, 3.9 + 2.2 * (rows - 1), rows, 2, width_ratios=[2.2, 1], top=0.78 if rows == 1 else 0.84,
                         bottom=0.12 if rows == 1 else 0.08, sharex_cols=True) for rows in (1, 2)}
ERROR = layout(12, 4.0, 1, 3, width_ratios=[1.6, 1, 1], top=0.78, wspace=0.32, left=0.07)
DISTURBANCE = layout(10, 6.0, 2, 2, width_ratios=[2.2, 1], top=0.82, bottom=0.08, sharex_cols=True)


def _window(ts, lo, hi):
    t = ts["t"]
    return (t >= lo) & (t <= hi)


def _reference(ax, runs: list[Series], ref: str, sym: str, m=None):
    """Each run's own reference; drawn once when all runs share it exactly."""
    refs = [s.ts[ref] for s in runs]
    same = all(np.array_equal(refs[0], r, equal_nan=True) and np.array_equal(runs[0].ts["t"], s.ts["t"])
               for r, s in zip(refs, runs))
    for i, s in enumerate(runs[:1] if same else runs):
        sel = slice(None) if m is None else _window(s.ts, *m)
        ax.plot(s.ts["t"][sel], s.ts[ref][sel], color=REF_COLOUR, lw=0.9, ls=STYLES[i % 4] if not same else "-",
                label=f"reference {sym}" + ("" if same else f" ({s.label})"), gid=f"ref:{s.label}")


# The paper's values: dotted, a pattern no run has (runs: style.STYLES, each solid or
# with a dash), so that a band in a run's colour is not read as that run.
PAPER_DASHES = (0, (1, 1.5))


def _paper_marks(ax, paper, horizontal=True):
    """The paper's reported values: +-value bands, lines at a value, or vertical times."""
    for p in paper or ():
        c = p.get("colour", "0.4")
        if p["kind"] == "band":
            if p.get("shade", True):
                ax.axhspan(-p["value"], p["value"], color=c, alpha=0.08, lw=0, gid="paper-band")
            for s in (-1, 1):
                ax.axhline(s * p["value"], color=c, lw=1.0, ls=PAPER_DASHES, gid="paper-band",
                           label=p["label"] if s == 1 else "_")
        elif p["kind"] == "hline":
            ax.axhline(p["value"], color=c, lw=1.0, ls=PAPER_DASHES, label=p["label"], gid="paper-line")
        elif p["kind"] == "vline":
            ax.axvline(p["value"], color=c, lw=1.0, ls=PAPER_DASHES, label=p["label"], gid="paper-line")


def _signal_panel(ax, runs, col, m=None, err_of=None):
    ys = []
    for i, s in enumerate(runs):
        sel = slice(None) if m is None else _window(s.ts, *m)
        y = s.ts[col] - s.ts[err_of] if err_of else s.ts[col]
        ax.plot(s.ts["t"][sel], y[sel], ls=style(s, i), color=colour(s, i), lw=1.2, label=s.label,
                gid=f"run:{s.label}")
        ys.append(y[sel])
    return ys


def _finish(ax, runs, ys, m=None, ylabel="", include=(), xlabel=True, oks=None):
    """Limits (``ys`` with ``oks``, the runs' outcomes by default; ``ys`` may hold more
    curves than runs), outcome marks on the runs' curves, axis labels, notes."""
    robust_ylim(ax, ys, [s.ok for s in runs] if oks is None else oks, include=include)
    if m is not None:
        ax.set_xlim(*m)
    for s, y in zip(runs, ys):
        _mark(ax, s, y, slice(None) if m is None else _window(s.ts, *m), m)
    ax.set_ylabel(ylabel)
    stack_notes(ax)                  # after the limits: the notes go where they cover the least data
    if xlabel:
        ax.set_xlabel(label("t"))


def _mark(ax, s, y, sel, m):
    if s.ok or s.outcome_t is None:
        return
    if m is not None and s.outcome_t < m[0] and not np.isfinite(y).any():   # the run never reached this window
        add_note(ax, s, f"{note_text(s)}: no data after it")
        return
    if m is not None and not (m[0] <= s.outcome_t <= m[1]):
        return
    full = np.full(len(s.ts["t"]), np.nan)
    full[sel] = y
    mark_outcome(ax, s, full, note=m is None)


def tracking(runs: list[Series], col: str, ref: str, title: str, subtitle: str = "",
             zoom=(0.0, 2.0), error_panel: bool = False):
    """Signal against its reference, full run and transient zoom (Figures 4, 5).

    With ``error_panel`` a second row shows ``col - ref``, where response and reference
    overlap on the scale of the first row.
    """
    rows = 2 if error_panel else 1
    fig, axes = figure_for(TRACKING[rows])
    sym, esym = label(col).split(" (")[0], label(ref).split(" (")[0]
    for c, m in enumerate((None, zoom)):
        ax = axes[0, c]
        _reference(ax, runs, ref, esym, m)
        ys = _signal_panel(ax, runs, col, m)
        refs = [s.ts[ref][slice(None) if m is None else _window(s.ts, *m)] for s in runs]
        rng = [float(f(r[np.isfinite(r)])) for r in refs if np.isfinite(r).any() for f in (np.min, np.max)]
        _finish(ax, runs, ys, m, label(col), include=rng, xlabel=rows == 1)
        panel_title(ax, "full run" if m is None else f"transient, {m[0]:g}-{m[1]:g} s")
        if error_panel:
            ax2 = axes[1, c]
            ax2.axhline(0.0, color="k", lw=0.6)
            ys = _signal_panel(ax2, runs, col, m, err_of=ref)
            _finish(ax2, runs, ys, m, f"{sym} $-$ {esym} ({label(col).split(' (')[1]}")
    titles(fig, title, subtitle)
    legend_above(fig, axes, y=0.885 if rows == 1 else 0.905)
    return fig


def error(runs: list[Series], col: str, ref: str, title: str, subtitle: str = "", zoom=(0.0, 2.0),
          ss_start: float = 5.0, paper=None, paper_panel: str = "steady"):
    r"""Tracking error ``col - ref``: full run, transient zoom, steady-state window
    (Figures 6, 7, 8 and 10).  The paper's values are drawn in ``paper_panel``."""
    fig, axes = figure_for(ERROR)
    sym, esym = label(col).split(" (")[0], label(ref).split(" (")[0]
    unit = label(col).split(" (")[1]
    tmax = max(float(np.nanmax(s.ts["t"])) for s in runs)
    tmax = max(tmax, ss_start + 1.0)      # runs that all ended before the steady window: an empty panel, not a reversed axis
    windows = (("full run", None), (f"transient, {zoom[0]:g}-{zoom[1]:g} s", zoom),
               (f"steady state, t $\\geq$ {ss_start:g} s", (ss_start, tmax)))
    for c, (name, m) in enumerate(windows):
        ax = axes[0, c]
        ax.axhline(0.0, color="k", lw=0.6)
        panel = "transient" if c == 1 else ("steady" if c == 2 else "full")
        include = ()
        if paper and panel == paper_panel:
            _paper_marks(ax, paper)
            include = [v for p in paper if p["kind"] == "band" for v in (-p["value"], p["value"])]
            include += [p["value"] for p in paper if p["kind"] == "hline"]
        ys = _signal_panel(ax, runs, col, m, err_of=ref)
        _finish(ax, runs, ys, m, f"{sym} $-$ {esym} ({unit}", include=include)   # each panel its own y scale
        lt = symlog_threshold(ys, [s.ok for s in runs]) if panel == "steady" else None
        if lt is not None:             # amplitudes decades apart: each run at its own size
            lim = ax.get_ylim()
            ax.set_yscale("symlog", linthresh=lt, linscale=0.5)
            ax.set_ylim(*lim)
            name += ", symmetric log scale"
        panel_title(ax, name)
    titles(fig, title, subtitle)
    legend_above(fig, axes, y=0.875, ncol=4)
    return fig


def disturbance(obs: Series, title: str, subtitle: str = "", zoom=(0.0, 2.0)):
    r"""Real disturbance ``d`` and the observer's ``d_hat``, both from the observer run,
    and ``d - d_hat`` (Figure 9).

    ``d`` is the lumped disturbance of (3); friction (51) enters it as ``d = -F``
    (opposing the motion), so this curve is the paper's friction with its sign turned.
    """
    fig, axes = figure_for(DISTURBANCE)
    ts = obs.ts
    for c, m in enumerate((None, zoom)):
        sel = slice(None) if m is None else _window(ts, *m)
        ax = axes[0, c]
        ax.plot(ts["t"][sel], ts["d"][sel], color=REF_COLOUR, lw=1.2, label=r"real $d = -F$ (51)", gid=f"d:{obs.label}")
        ax.plot(ts["t"][sel], ts["d_hat"][sel], "--", color=colour(obs), lw=1.2,
                label=rf"observed $\hat d$ ({obs.label})", gid=f"d_hat:{obs.label}")
        _finish(ax, [obs, obs], [ts["d"][sel], ts["d_hat"][sel]], m, label("d"), xlabel=False)
        panel_title(ax, "full run" if m is None else f"transient, {m[0]:g}-{m[1]:g} s")
        ax2 = axes[1, c]
        ax2.axhline(0.0, color="k", lw=0.6)
        e = (ts["d"] - ts["d_hat"])[sel]
        ax2.plot(ts["t"][sel], e, color=OUTCOME_COLOUR if not obs.ok else "#444444", lw=1.0,
                 label=r"observer error $d - \hat d$", gid=f"d_err:{obs.label}")
        _finish(ax2, [obs], [e], m, r"$d - \hat d$ (rad/s$^2$)")
    note = r"$d$ and $\hat d$ from the same run; the paper's Fig. 9 plots the friction $F = -d$"
    titles(fig, title, "; ".join(t for t in (subtitle, note) if t))
    legend_above(fig, axes, y=0.895, ncol=3)
    return fig
