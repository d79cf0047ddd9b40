r"""Figures beyond the paper: the adaptive gain k_hat, the wheel inputs and the path."""
from __future__ import annotations

import numpy as np

from .layouts import figure_for, layout
from .common import (panel_title, OUTCOME_COLOUR, REF_COLOUR, Series, colour, label, legend_above,
                     robust_ylim, titles)
from .paper import STYLES, _finish, _window

# The fixed layouts of these figures (see paper.LAYOUTS)
K_HAT = {norms: layout(10, 3.9 + (2.2 if norms else 0), 2 if norms else 1, 1, top=0.82 if norms else 0.80,
                       bottom=0.08 if norms else 0.12, sharex_cols=True, left=0.08) for norms in (False, True)}
INPUTS = layout(10, 5.6, 2, 2, width_ratios=[1.6, 1], top=0.83, bottom=0.09, sharex_cols=True)
PATH = layout(8, 5.2, 1, 1, top=0.80, left=0.11, right=0.97)
LAYOUTS = [K_HAT[True], INPUTS, PATH]


def k_hat(runs: list[Series], title: str, subtitle: str = "", k_nominal: float | None = None):
    r"""The adaptive estimate k_hat of (26)/(33) for the NN controllers, against the
    nominal k, and the norms of the RBF weights theta1_hat, theta2_hat when the time
    series carries them (columns ``theta1_norm``, ``theta2_norm``)."""
    runs = [s for s in runs if np.isfinite(s.ts["k_hat"]).any()]
    norms = any("theta1_norm" in s.ts for s in runs)
    fig, axes = figure_for(K_HAT[norms])
    ax = axes[0, 0]
    if k_nominal is not None:
        ax.axhline(k_nominal, color=REF_COLOUR, lw=0.9, ls="--", label=rf"nominal $k$ = {k_nominal:.4g} N m/V")
        ax.axhline(0.0, color="0.5", lw=0.6)
    ys = []
    for i, s in enumerate(runs):
        ax.plot(s.ts["t"], s.ts["k_hat"], STYLES[i % 4], color=colour(s, i), lw=1.2, label=s.label, gid=f"run:{s.label}")
        ys.append(s.ts["k_hat"])
    _finish(ax, runs, ys, None, label("k_hat"), include=(0.0,) + ((k_nominal,) if k_nominal else ()),
            xlabel=not norms)
    if norms:
        ax2 = axes[1, 0]
        ys = []
        norm_styles = (("theta1_norm", "-", r"$\|\hat\theta_1\|$"), ("theta2_norm", ":", r"$\|\hat\theta_2\|$"))
        for i, s in enumerate(runs):
            for col, ls, sym in norm_styles:
                # one colour per run (as above); with several runs the style says which norm
                ax2.plot(s.ts["t"], s.ts[col], ls, color=colour(s, i), lw=1.1, label=sym if len(runs) == 1 else "_",
                         gid=f"{col}:{s.label}")
                ys.append(s.ts[col])
        if len(runs) > 1:
            for _, ls, sym in norm_styles:
                ax2.plot([], [], ls, color="0.3", lw=1.1, label=f"{sym} (style)")
        _finish(ax2, runs * 2, ys, None, "weight norm (-)")
    same = [f"{a.label} and {b.label} coincide" for i, a in enumerate(runs) for b in runs[i + 1:]
            if np.array_equal(a.ts["k_hat"], b.ts["k_hat"], equal_nan=True)]
    note = r"$\hat k$ drifting toward 0 collapses the velocity loop's gain"
    titles(fig, title, "; ".join([subtitle or note] + same))
    legend_above(fig, axes, y=0.875 if not norms else 0.875)
    return fig


def inputs(runs: list[Series], title: str, subtitle: str = "", ss_start: float = 5.0):
    """Wheel inputs u_r and u_l of (4): the full run (start-up spike) and the steady part."""
    fig, axes = figure_for(INPUTS)
    tmax = max(float(np.nanmax(s.ts["t"])) for s in runs)
    for r, col in enumerate(("u_r", "u_l")):
        for c, m in enumerate((None, (ss_start, tmax))):
            ax = axes[r, c]
            ys = []
            for i, s in enumerate(runs):
                sel = slice(None) if m is None else _window(s.ts, *m)
                ax.plot(s.ts["t"][sel], s.ts[col][sel], STYLES[i % 4], color=colour(s, i), lw=1.0,
                        label=s.label, gid=f"run:{s.label}")
                ys.append(s.ts[col][sel])
            _finish(ax, runs, ys, m, label(col), xlabel=r == 1)
            if r == 0:
                panel_title(ax, "full run" if m is None else f"steady state, t $\\geq$ {ss_start:g} s")
    titles(fig, title, subtitle)
    legend_above(fig, axes, y=0.90)
    return fig


def path(runs: list[Series], title: str, subtitle: str = "", reference=None):
    r"""Path in the plane (x' = v cos phi, y' = v sin phi), the reference path
    (``reference = (x_d, y_d)``, from v_d and phi_d), start and end markers."""
    fig, axes = figure_for(PATH)
    ax = axes[0, 0]
    xs, ys = [], []
    if reference is not None:
        ax.plot(reference[0], reference[1], color=REF_COLOUR, lw=0.9, ls="--", label=r"reference ($v_d$, $\varphi_d$)")
        xs.append(reference[0])
        ys.append(reference[1])
    for i, s in enumerate(runs):
        x, y = s.ts["x"], s.ts["y"]
        ax.plot(x, y, STYLES[i % 4], color=colour(s, i), lw=1.2, label=s.label, gid=f"run:{s.label}")
        good = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
        if good.size:
            ax.plot(x[good[0]], y[good[0]], "o", color=colour(s, i), ms=6, mfc="white", label="_start")
            ax.plot(x[good[-1]], y[good[-1]], "s" if s.ok else "X", color=colour(s, i) if s.ok else OUTCOME_COLOUR,
                    ms=6 if s.ok else 9, label="_end", gid=None if s.ok else "outcome-marker")
            if not s.ok:
                ax.annotate(f"{s.label}: {s.outcome.replace('_', ' ')} at t = {s.outcome_t:.3g} s",
                            (x[good[-1]], y[good[-1]]), xytext=(6, 6), textcoords="offset points", fontsize=7,
                            color=OUTCOME_COLOUR, gid="outcome-note")
        xs.append(x)
        ys.append(y)
    ax.plot([], [], "o", color="0.3", mfc="white", label="start")
    ax.plot([], [], "s", color="0.3", label="end")
    robust_ylim(ax, ys, [True] * (reference is not None) + [s.ok for s in runs])
    fx = [np.asarray(a)[np.isfinite(a)] for a in xs]
    fx = np.concatenate([a for a in fx if a.size]) if any(a.size for a in fx) else np.array([0.0, 1.0])
    span = (fx.max() - fx.min()) or 1.0
    ax.set_xlim(fx.min() - 0.04 * span, fx.max() + 0.04 * span)
    lo, hi = ax.get_ylim()
    pos = ax.get_position()
    w_in, h_in = pos.width * fig.get_figwidth(), pos.height * fig.get_figheight()
    stretch = (h_in / (hi - lo)) / (w_in / span)  # screen length of 1 m in y over 1 m in x
    if 1 / 3 <= stretch <= 3:
        ax.set_aspect("equal", adjustable="box")  # keeps the limits set above (datalim would warn and move them)
        note = "equal scales"
    else:
        note = f"not to scale: 1 m in y is drawn {stretch:.2g}x as long as 1 m in x"
    ax.set(xlabel=label("x"), ylabel=label("y"))
    titles(fig, title, (subtitle + "; " if subtitle else "") + note)
    legend_above(fig, axes, y=0.875)
    return fig
