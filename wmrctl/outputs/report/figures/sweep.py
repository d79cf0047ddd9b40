r"""Sweep figures: a metric against one axis, and heatmaps over a two-axis grid (one colour
scale per metric, shared by the controllers), with outcome counts (the per-controller
distributions of Monte Carlo sweeps: :mod:`.ecdf`).

``table`` rows are ``dict(values=..., controller=..., metrics=..., outcome=...)``; the
values drawn are the jobs' metrics as the sweep computed them.
"""
from __future__ import annotations

import numpy as np

from .layout import SUB_LINE_IN, TITLE_LINE_IN, _wrap, legend_above, new_figure, panel_title, title_text, titles
from .style import CONTROLLER_COLOURS, EXTRA_COLOURS, OUTCOME_COLOUR, label

MARKERS = ("o", "s", "^", "D", "v", "P")


def _title(experiment: str, what: str) -> str:
    return f"{experiment}: {what}" if experiment else what


def _controllers(table):
    return list(dict.fromkeys(r["controller"] for r in table))


def _colour(c, i):
    return CONTROLLER_COLOURS.get(c, EXTRA_COLOURS[i % len(EXTRA_COLOURS)])


def _numeric(vals) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals)


def log_spaced(levels) -> bool:
    """True for positive values spaced evenly in log (a geomspace grid), spanning more
    than a factor 50 (a log-uniform draw), or spanning a factor 4 or more with steps that
    are more even in log than in value (a 1-2-5 grid such as 50, 100, 200, 500, 1000)."""
    v = np.sort(np.asarray([x for x in levels], float))
    if v.size < 2 or v.min() <= 0:
        return False
    if v.max() / v.min() > 50:
        return True
    if v.size < 3:
        return False
    dl, d = np.diff(np.log(v)), np.diff(v)
    if np.allclose(d, d[0], rtol=1e-6):
        return False
    if np.allclose(dl, dl[0], rtol=1e-6):
        return True
    spread = lambda x: float(np.std(x) / np.mean(x))  # noqa: E731 - relative spread of the steps
    return bool(v.max() / v.min() >= 4 and spread(dl) < 0.5 * spread(d))


def tick_texts(levels) -> list[str]:
    """The grid values as tick labels with the fewest significant digits (3 to 6) that
    keep them apart: linspace(0.5, 3, 8) reads 0.5, 0.857, 1.21, ... (not 0.857143)."""
    for d in range(3, 7):
        out = [f"{v:.{d}g}" for v in levels]
        if len(set(out)) == len(out):
            return out
    return [f"{v:g}" for v in levels]


def _shown_levels(levels) -> list:
    levels = sorted(levels)
    return levels[::max(1, int(np.ceil(len(levels) / 10)))]


def _grid_ticks(ax, levels, which="x"):
    shown = _shown_levels(levels)
    setter = ax.set_xticks if which == "x" else ax.set_yticks
    setter(shown, tick_texts(shown))
    (ax.xaxis if which == "x" else ax.yaxis).set_minor_locator(__import__("matplotlib").ticker.NullLocator())


def _counts(table, c) -> str:
    outs: dict = {}
    for r in table:
        if r["controller"] == c:
            outs[r.get("outcome", "ok")] = outs.get(r.get("outcome", "ok"), 0) + 1
    return ", ".join(f"{k} {n}" for k, n in sorted(outs.items(), key=lambda kv: (kv[0] != "ok", kv[0])))


def metric_vs_axis(table: list[dict], axis: str, metric: str, title: str = "", max_levels: int = 60,
                   random: bool = False, subtitle: str = ""):
    """A metric against one swept axis, one colour per controller.

    Few levels (grid or zip): median over the other axes, band from min to max (names, such
    as presets, get a marker and a min-max bar each, no line between them).  A random
    axis (``random``) or many levels: every job a point; jobs that are not ok are crosses
    on the top edge.
    """
    table = _plain(table)
    fig, axes = new_figure(9, 4.6, 1, 1, top=0.78, left=0.10, right=0.97)
    ax = axes[0, 0]
    levels = {r["values"][axis] for r in table}
    numeric = _numeric(levels)
    scatter = numeric and (random or len(levels) > max_levels)
    meds, any_bad = {}, False
    for i, c in enumerate(_controllers(table)):
        rows = [r for r in table if r["controller"] == c]
        col = _colour(c, i)
        lab = f"{c} ({_counts(table, c)})"
        if scatter:
            x = np.array([r["values"][axis] for r in rows], float)
            y = np.array([r["metrics"].get(metric, np.nan) for r in rows], float)
            bad = np.array([r.get("outcome", "ok") != "ok" for r in rows])
            ok = ~bad & np.isfinite(y)
            ax.plot(x[ok], y[ok], MARKERS[i % 6], ms=3, alpha=0.55, color=col, mfc="none" if i % 2 else col,
                    label=lab, gid=f"jobs:{c}")
            if bad.any():
                ax.plot(x[bad], np.ones(bad.sum()), "x", ms=4, color=col, transform=ax.get_xaxis_transform(),
                        clip_on=False, label=f"_{c} not ok", gid=f"not-ok:{c}")
            continue
        g: dict = {}
        bad: dict = {}
        for r in rows:
            g.setdefault(r["values"][axis], []).append(r["metrics"].get(metric, np.nan))
            bad[r["values"][axis]] = bad.get(r["values"][axis], 0) + (r.get("outcome", "ok") != "ok")
        xs = sorted(g) if numeric else list(g)
        st = []
        for x in xs:
            ys = np.asarray(g[x], float)
            ys = ys[np.isfinite(ys)]
            st.append((np.median(ys), ys.min(), ys.max()) if ys.size else (np.nan,) * 3)
        med, lo, hi = (np.array(v) for v in zip(*st))
        # names (presets, lists) have no order: side-by-side markers and min-max bars, no line
        pos = xs if numeric else list(np.arange(len(xs)) + 0.12 * (i - (len(_controllers(table)) - 1) / 2))
        ax.plot(pos, med, marker=MARKERS[i % 6], ms=4 if numeric else 6, color=col, lw=1.3,
                ls=("-", "--", "-.", ":")[i % 4] if numeric else "none", label=lab, gid=f"median:{c}")
        if np.any(lo != hi) and numeric:
            ax.fill_between(pos, lo, hi, alpha=0.12, color=col, lw=0)
        elif np.any(lo != hi):
            ax.errorbar(pos, med, yerr=[med - lo, hi - med], fmt="none", ecolor=col, capsize=3, lw=1,
                        gid=f"range:{c}")
        hit = np.array([bad[x] > 0 for x in xs]) & np.isfinite(med)
        if hit.any():                 # the median of a level holds jobs that are not ok: say so on the line
            any_bad = True
            ax.plot(np.asarray(pos, float)[hit], med[hit], "x", ms=7, mew=1.6, color=OUTCOME_COLOUR, zorder=4,
                    label="_", gid=f"not-ok-level:{c}")
        if not numeric:
            ax.set_xticks(range(len(xs)), [str(x) for x in xs])
        meds[c] = med
    notes = []
    names = list(meds)
    for a in range(len(names)):
        for b in range(a + 1, len(names)):
            ma, mb = meds[names[a]], meds[names[b]]
            if ma.shape == mb.shape and np.allclose(ma, mb, rtol=1e-9, atol=0, equal_nan=True):
                notes.append(f"{names[a]} and {names[b]} coincide")
    if numeric and levels:
        if log_spaced(levels):
            ax.set_xscale("log")
        if not scatter:
            _grid_ticks(ax, levels)
    finite = [r["metrics"].get(metric, np.nan) for r in table]
    finite = [y for y in finite if np.isfinite(y)]
    if finite and min(finite) > 0 and max(finite) / min(finite) > 1e3:
        ax.set_yscale("log")
    if any_bad:
        ax.plot([], [], "x", ms=7, mew=1.6, color=OUTCOME_COLOUR, label="level with jobs not ok (in its median)")
    ax.set(xlabel=label(axis), ylabel=label(metric))
    titles(fig, _title(title, f"{label(metric)} against {label(axis)}"),
           "; ".join(([subtitle] if subtitle else []) + notes + ([("line" if numeric else "marker") + ": median over the other axes, "
                               + ("band" if numeric else "bar") + ": min-max"] if not scatter else
                              ["one point per job; x on the top edge: job not ok"])))
    legend_above(fig, axes, y=0.86, ncol=3)
    return fig


def _plain(table: list[dict]) -> list[dict]:
    """The rows with every axis value hashable: a list or a mapping (a ``disturbances``
    axis) becomes its compact JSON text, one level per distinct value."""
    import json

    def plain(v):
        return v if v is None or isinstance(v, (str, int, float, bool)) else json.dumps(v, separators=(", ", ": "))

    return [{**r, "values": {k: plain(v) for k, v in r["values"].items()}} for r in table]


def _axis_levels(table, axis) -> list:
    """The distinct values of a swept axis: numbers sorted, anything else in grid order."""
    vals = list(dict.fromkeys(r["values"][axis] for r in table))
    return sorted(vals) if _numeric(vals) else vals


def _edges(v, log):
    v = np.asarray(v, float)
    if log:
        return np.exp(_edges(np.log(v), False))
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


NEVER_SETTLED = "no value (never settled)"
NO_JOB = "no job in this cell"


def _cells(rows, cell, shape, metric):
    r"""One controller's grid: the metric per cell (the median of the cell's jobs that
    have a value; one job: its value), the jobs per cell, the jobs not ok per cell, and
    their outcomes (``cell(row) -> (j, i)``)."""
    Z, N, B = np.full(shape, np.nan), np.zeros(shape, int), np.zeros(shape, int)
    W = np.empty(shape, dtype=object)
    got: dict = {}
    for r in rows:
        got.setdefault(cell(r), []).append(r)
    for (j, i), rs in got.items():
        v = np.asarray([r["metrics"].get(metric, np.nan) for r in rs], float)
        v = v[np.isfinite(v)]
        Z[j, i] = np.median(v) if v.size else np.nan
        bad = [r.get("outcome", "ok") for r in rs if r.get("outcome", "ok") != "ok"]
        N[j, i], B[j, i], W[j, i] = len(rs), len(bad), tuple(sorted(set(bad)))
    return Z, N, B, W


def _hatch_cell(ax, ex, ey, j, i, hatch, colour, gid, halo=False):
    from matplotlib.patches import Rectangle

    box = ((ex[i], ey[j]), ex[i + 1] - ex[i], ey[j + 1] - ey[j])
    if halo:      # a white line under each hatch line: the mark shows on dark and bright colours alike
        ax.add_patch(Rectangle(*box, fill=False, hatch=hatch, edgecolor="white", lw=0, hatch_linewidth=2.6,
                               gid=f"halo:{gid}"))
    ax.add_patch(Rectangle(*box, fill=False, hatch=hatch, edgecolor=colour, lw=0, hatch_linewidth=1.2, gid=gid))


def heatmap(table: list[dict], ax_x: str, ax_y: str, metric: str, title: str = "", subtitle: str = ""):
    """A metric over a two-axis grid, one panel per controller, one shared colour scale.

    A cell whose job (or any of its jobs, when several share it) is not ok carries a red
    cross hatch over its colour (the value is still drawn: it says how far off it went);
    a cell without a value is white, hatched grey when its jobs are ok (never settled).
    When several jobs share a cell its colour is their median, and a cell with some of
    them not ok says how many."""
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.patches import Patch

    table = _plain(table)
    ctrls = _controllers(table)
    n = len(ctrls)
    xs, ys = _axis_levels(table, ax_x), _axis_levels(table, ax_y)
    width = max(6.5, 3.6 * n + 2.4)  # room for the y label and the colour bar's numbers and label
    # room under the panels for the x tick labels (numbers rotated 60 degrees: 7 pt, about
    # 0.06 in a character) and the axis label: the longest label sets it
    texts = tick_texts(_shown_levels(xs)) if _numeric(xs) else [str(v) for v in xs]
    drop = 0.052 * max((len(t) for t in texts), default=1) if _numeric(xs) else 0.12
    ix, iy = {v: i for i, v in enumerate(xs)}, {v: i for i, v in enumerate(ys)}
    cell = lambda r: (iy[r["values"][ax_y]], ix[r["values"][ax_x]])  # noqa: E731
    grids = {c: _cells([r for r in table if r["controller"] == c], cell, (len(ys), len(xs)), metric) for c in ctrls}
    njobs = max((int(g[1].max()) for g in grids.values() if g[1].size), default=1)
    note = "one colour scale for all controllers" if n > 1 else ""     # nothing to share with one controller
    if any(((g[2] > 0) & np.isfinite(g[0])).any() for g in grids.values()):
        note += "; a crossed cell keeps the colour of its value, but its run did not do its job"
    if njobs > 1:
        note += f"; several jobs per cell (up to {njobs}): colour = their median"
    head = _title(title, f"{label(metric)} over {label(ax_x)} and {label(ax_y)}")
    sub = "; ".join(t for t in (subtitle, note.lstrip("; ")) if t)
    # a title or a second line too long for the figure's width takes more lines: the figure grows
    # by them above the panels (the panels, the legend and the colour bar keep their size and places)
    extra = (title_text(width, head).count("\n") * TITLE_LINE_IN
             + (_wrap(sub, int(width * 16)).count("\n") if sub else 0) * SUB_LINE_IN)
    height = 4.4 + extra
    bottom = max(0.14, (0.12 + drop + 0.30) / 4.4) * 4.4 / height
    top = 0.76 * 4.4 / height
    fig, axes = new_figure(width, height, 1, n, top=top, bottom=bottom, left=0.95 / width, right=1 - 1.75 / width,
                           wspace=0.30)
    finite = np.concatenate([g[0][np.isfinite(g[0])] for g in grids.values()]) if grids else np.array([])
    if finite.size and finite.min() > 0 and finite.max() / finite.min() > 10:   # over a decade: log colours
        norm = LogNorm(finite.min(), finite.max())
    elif finite.size:
        norm = Normalize(finite.min(), finite.max())
    else:
        norm = Normalize(0, 1)
    numx, numy = _numeric(xs), _numeric(ys)      # text levels (presets, types): one cell each, in grid order
    logx, logy = numx and log_spaced(xs), numy and log_spaced(ys)
    ex = _edges(xs if numx else range(len(xs)), logx)
    ey = _edges(ys if numy else range(len(ys)), logy)
    bad_outcomes, reasons, valued_bad, shared = set(), set(), False, False
    im = None
    for k, c in enumerate(ctrls):
        ax = axes[0, k]
        ax.grid(False)
        Z, N, B, W = grids[c]
        im = ax.pcolormesh(ex, ey, np.ma.masked_invalid(Z), shading="flat", norm=norm, cmap="viridis",
                           gid=f"heatmap:{c}")
        for j, i in zip(*np.nonzero(B > 0)):
            outs = "+".join(W[j, i])
            bad_outcomes.update(W[j, i])
            valued = bool(np.isfinite(Z[j, i]))
            valued_bad |= valued
            _hatch_cell(ax, ex, ey, j, i, "xx", OUTCOME_COLOUR, f"not-ok:{outs}" if valued else f"nan:{outs}",
                        halo=valued)
            if N[j, i] > 1:
                shared = True
                ax.text(np.sqrt(ex[i] * ex[i + 1]) if logx else 0.5 * (ex[i] + ex[i + 1]),
                        np.sqrt(ey[j] * ey[j + 1]) if logy else 0.5 * (ey[j] + ey[j + 1]), f"{B[j, i]}/{N[j, i]}",
                        ha="center", va="center", fontsize=6.5, color="k", gid="not-ok-count",
                        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
        for j, i in zip(*np.nonzero((B == 0) & ~np.isfinite(Z))):
            reason = NEVER_SETTLED if N[j, i] else NO_JOB
            reasons.add(reason)
            _hatch_cell(ax, ex, ey, j, i, "////" if N[j, i] else "..", "0.45", f"nan:{reason}")
        if logx:
            ax.set_xscale("log")
        if logy:
            ax.set_yscale("log")
        for levels, numeric, which in ((xs, numx, "x"), (ys, numy, "y")):
            if numeric:
                _grid_ticks(ax, levels, which)
            else:
                (ax.set_xticks if which == "x" else ax.set_yticks)(range(len(levels)), [str(v) for v in levels])
        ax.set_xlim(ex[0], ex[-1])
        ax.set_ylim(ey[0], ey[-1])
        ax.tick_params(axis="x", labelrotation=60 if numx else 0, labelsize=7)   # names read level
        ax.tick_params(axis="y", labelsize=7)
        panel_title(ax, f"{c} ({_counts(table, c)})")
        ax.set_xlabel(label(ax_x))
        if k == 0:
            ax.set_ylabel(label(ax_y))
    cax = fig.add_axes([1 - 1.5 / width, bottom, 0.14 / width, top - bottom])
    cb = fig.colorbar(im, cax=cax, label=label(metric))
    if not isinstance(norm, LogNorm):  # 3 significant digits, not the "0.0" of a small range
        from matplotlib.ticker import FuncFormatter

        cb.formatter = FuncFormatter(lambda v, _: f"{v:.3g}")
        cb.update_ticks()
    handles = []
    if bad_outcomes:
        what = "not ok: " + ", ".join(o.replace("_", " ") for o in sorted(bad_outcomes))
        if shared:
            what += " (any of the cell's jobs; count: not ok / jobs)"
        handles.append(Patch(facecolor="0.75" if valued_bad else "white", edgecolor=OUTCOME_COLOUR, hatch="xx",
                             label=what))
    handles += [Patch(facecolor="white", edgecolor="0.45", hatch="////" if r == NEVER_SETTLED else "..", label=r)
                for r in sorted(reasons)]
    if handles:
        fig.legend(handles=handles, loc="center", bbox_to_anchor=(0.5, 0.855 * 4.4 / height), ncol=len(handles),
                   fontsize=8, frameon=False)
    titles(fig, head, sub)
    return fig
