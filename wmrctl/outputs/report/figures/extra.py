r"""Figures beyond the paper: the adaptive gain k_hat, the wheel inputs and the path."""
from __future__ import annotations

import numpy as np

from .layout import figure_for, layout, legend_above, panel_title, titles
from .marks import add_note, stack_notes
from .paper import _finish, _window
from .scales import robust_ylim
from .sets import Series
from .style import OUTCOME_COLOUR, REF_COLOUR, colour, label, style

# The fixed layouts of these figures
K_HAT = {norms: layout(10, 3.9 + (2.2 if norms else 0), 2 if norms else 1, 1, top=0.80,
                       bottom=0.08 if norms else 0.12, sharex_cols=True, left=0.08) for norms in (False, True)}
INPUTS = layout(10, 5.6, 2, 2, width_ratios=[1.6, 1], top=0.83, bottom=0.09, sharex_cols=True)
PATH = layout(8, 5.2, 1, 1, top=0.80, left=0.11, right=0.97)


OFF_SCALE = 0.5   # k_max is drawn when it lies within this fraction of the plot's height above its top


def _at_bound(k, lo) -> bool:
    """k_hat ends resting on its lower bound (the safeguard holds it there)."""
    k = np.asarray(k, float)
    k = k[np.isfinite(k)]
    return bool(k.size) and abs(k[-1] - lo) <= 1e-9 * max(abs(lo), 1e-300)


def _law_note(runs, k_bounds) -> str:
    r"""What the figure says about the law: the printed law's drift toward 0 where it runs
    unguarded, and, where the safeguard holds k_hat at k_min, that it does."""
    if k_bounds is None:
        return r"$\hat k$ drifting toward 0 collapses the velocity loop's gain"
    printed = [s for s in runs if k_bounds.get(s.label) is None]
    guarded = [s for s in runs if k_bounds.get(s.label) is not None]
    resting = [s for s in guarded if _at_bound(s.ts["k_hat"], k_bounds[s.label][0])]
    names = lambda ss: "" if len(ss) == len(runs) else " (" + ", ".join(s.label for s in ss) + ")"  # noqa: E731
    out = []
    if printed:
        out.append(r"printed law (26)/(33), no safeguard" + names(printed) + r": $\hat k$ drifting toward 0 "
                   "collapses the velocity loop's gain")
    if resting:
        ok = all(s.ok for s in resting)
        out.append(r"the printed law drives $\hat k$ toward 0; the safeguard holds it at $k_{min}$" + names(resting)
                   + (", and the loop keeps its gain (outcome ok)" if ok else ""))
    if guarded and not resting:
        out.append(r"safeguard on: $\hat k$ kept in [$k_{min}$, $k_{max}$]" + names(guarded))
    return "; ".join(out)


def _bounds(ax, runs, k_bounds, lims) -> list:
    r"""The safeguard's k_min and k_max as labelled lines (one pair when the runs share
    them, else one per run in its colour); k_max only when it is within :data:`OFF_SCALE`
    of the plot, else the legend gives its value.  Returns the values drawn."""
    pairs: dict = {}
    for i, s in enumerate(runs):
        b = (k_bounds or {}).get(s.label)
        if b is not None:
            pairs.setdefault(tuple(b), []).append((i, s))
    lo, hi = lims
    drawn = []
    for (kmin, kmax), who in pairs.items():
        one = len(pairs) == 1
        c = "0.35" if one else colour(who[0][1], who[0][0])
        tag = "" if one else " (" + ", ".join(s.label for _, s in who) + ")"
        ax.axhline(kmin, color=c, lw=1.0, ls=(0, (5, 2, 1, 2)), zorder=2.5, gid="k-bound:min",
                   label=rf"safeguard $k_{{min}}$ = {kmin:.3g} N m/V{tag}")
        drawn.append(kmin)
        if kmax <= hi + OFF_SCALE * (hi - lo):
            ax.axhline(kmax, color=c, lw=1.0, ls=(0, (5, 2, 1, 2, 1, 2)), zorder=2.5, gid="k-bound:max",
                       label=rf"safeguard $k_{{max}}$ = {kmax:.3g} N m/V{tag}")
            drawn.append(kmax)
        else:
            ax.plot([], [], ls="none", gid="k-bound:max-off-scale",
                    label=rf"$k_{{max}}$ = {kmax:.3g} N m/V{tag}: off scale, {kmax / hi:.2g}x the plot's top")
    return drawn


def k_hat(runs: list[Series], title: str, subtitle: str = "", k_nominal: float | None = None,
          k_bounds: dict | None = None):
    r"""The adaptive estimate k_hat of (26)/(33) for the NN controllers, against the
    nominal k, and the norms of the RBF weights theta1_hat, theta2_hat when the time
    series carries them (columns ``theta1_norm``, ``theta2_norm``).

    ``k_bounds`` maps each run's label to its safeguard's ``(k_min, k_max)``, or None
    under the printed law; the bounds are drawn as lines and the note says which law ran."""
    runs = [s for s in runs if np.isfinite(s.ts["k_hat"]).any()]
    norms = any("theta1_norm" in s.ts for s in runs)
    fig, axes = figure_for(K_HAT[norms])
    ax = axes[0, 0]
    if k_nominal is not None:
        ax.axhline(k_nominal, color=REF_COLOUR, lw=0.9, ls="--", label=rf"nominal $k$ = {k_nominal:.4g} N m/V")
        ax.axhline(0.0, color="0.5", lw=0.6)
    ys = []
    for i, s in enumerate(runs):
        ax.plot(s.ts["t"], s.ts["k_hat"], ls=style(s, i), color=colour(s, i), lw=1.2, label=s.label, gid=f"run:{s.label}")
        ys.append(s.ts["k_hat"])
    include = (0.0,) + ((k_nominal,) if k_nominal else ())
    if k_bounds:
        robust_ylim(ax, ys, [s.ok for s in runs], include=include)   # the plot's range without the bounds
        include += tuple(_bounds(ax, runs, k_bounds, ax.get_ylim()))
    _finish(ax, runs, ys, None, label("k_hat"), include=include, xlabel=not norms)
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
    titles(fig, title, "; ".join(t for t in [subtitle, _law_note(runs, k_bounds)] + same if t))
    legend_above(fig, axes, y=0.875 if not norms else 0.86)   # room for a second line of notes
    return fig


CMD_STYLE = dict(lw=0.6, ls=(0, (3, 2)), alpha=0.9)   # commanded voltage: thin dashed, the run's colour


def _saturated(s: Series, col: str) -> bool:
    """The run's commanded ``col`` differs from the applied one somewhere (saturation)."""
    cmd = s.ts.get(f"{col}_cmd")
    if cmd is None:
        return False
    a, c = np.asarray(s.ts[col], float), np.asarray(cmd, float)
    both = np.isfinite(a) & np.isfinite(c)
    return bool(np.any(a[both] != c[both]))


def _limit_lines(ax, runs, u_limits, r, lims, full: bool) -> list:
    r"""The voltage limits of wheel ``r`` (0: u_r, 1: u_l) as lines: one pair when the runs
    share them, else one per run in its colour; a limit far outside the panel's range
    (:data:`OFF_SCALE`) is named in the legend instead (full-run panel) or left out."""
    pairs: dict = {}
    for i, s in enumerate(runs):
        lim = (u_limits or {}).get(s.label)
        if lim is not None:
            pairs.setdefault((lim[2 * r], lim[2 * r + 1]), []).append((i, s))
    lo, hi = lims
    span, drawn = hi - lo, []
    for (umin, umax), who in pairs.items():
        one = len(pairs) == 1
        c = "0.35" if one else colour(who[0][1], who[0][0])
        tag = "" if one else " (" + ", ".join(s.label for _, s in who) + ")"
        sym = "u_r" if r == 0 else "u_l"
        for v, name in ((umin, "min"), (umax, "max")):
            if lo - OFF_SCALE * span <= v <= hi + OFF_SCALE * span:
                ax.axhline(v, color=c, lw=0.9, ls=(0, (6, 2, 1, 2)), zorder=2.5, gid=f"u-limit:{name}",
                           label=(f"voltage limits \u00b1{umax:g} V" if umin == -umax else
                                  f"voltage limits {umin:g} / {umax:g} V") + tag if full else "_")
                drawn.append(v)
            elif full:
                ax.plot([], [], ls="none", gid=f"u-limit:{name}-off-scale",
                        label=rf"${sym}$ limit {v:g} V{tag}: off scale")
    return drawn


def inputs(runs: list[Series], title: str, subtitle: str = "", ss_start: float = 5.0, u_limits: dict | None = None):
    r"""Wheel inputs u_r and u_l of (4): the full run (start-up spike) and the steady part.

    Where a run's commanded voltage (``u_r_cmd``, ``u_l_cmd``) differs from the applied
    one (actuator saturation), the commanded one is drawn too, thin and dashed in the
    run's colour; ``u_limits`` maps each run's label to its ``(u_r_min, u_r_max, u_l_min,
    u_l_max)`` at the plant input (or None), drawn as lines."""
    fig, axes = figure_for(INPUTS)
    tmax = max(float(np.nanmax(s.ts["t"])) for s in runs)
    tmax = max(tmax, ss_start + 1.0)      # runs that all ended before the steady window: an empty panel, not a reversed axis
    any_cmd = False
    for r, col in enumerate(("u_r", "u_l")):
        for c, m in enumerate((None, (ss_start, tmax))):
            ax = axes[r, c]
            ys = []
            for i, s in enumerate(runs):
                sel = slice(None) if m is None else _window(s.ts, *m)
                ax.plot(s.ts["t"][sel], s.ts[col][sel], ls=style(s, i), color=colour(s, i), lw=1.0,
                        label=s.label, gid=f"run:{s.label}")
                ys.append(s.ts[col][sel])
            shown, oks = list(runs), [s.ok for s in runs]
            for i, s in enumerate(runs):
                if _saturated(s, col):
                    any_cmd = True
                    sel = slice(None) if m is None else _window(s.ts, *m)
                    cmd = s.ts[f"{col}_cmd"][sel]
                    ax.plot(s.ts["t"][sel], cmd, color=colour(s, i), label="_", gid=f"cmd:{s.label}", **CMD_STYLE)
                    ys.append(cmd)           # a 2-98 % range: a command's spikes do not flatten the rest
                    shown.append(s)
                    oks.append(False)
            include = ()
            if u_limits:
                robust_ylim(ax, ys, oks)
                include = tuple(_limit_lines(ax, runs, u_limits, r, ax.get_ylim(), m is None))
            _finish(ax, runs, ys, m, label(col), include=include, xlabel=r == 1, oks=oks)
            if r == 0:
                panel_title(ax, "full run" if m is None else f"steady state, t $\\geq$ {ss_start:g} s")
    if any_cmd:
        axes[0, 0].plot([], [], color="0.3", label="commanded (thin dashed; applied: as the run)", **CMD_STYLE)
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
        ax.plot(x, y, ls=style(s, i), color=colour(s, i), lw=1.2, label=s.label, gid=f"run:{s.label}")
        good = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
        if good.size:
            ax.plot(x[good[0]], y[good[0]], "o", color=colour(s, i), ms=6, mfc="white", label="_start")
            ax.plot(x[good[-1]], y[good[-1]], "s" if s.ok else "X", color=colour(s, i) if s.ok else OUTCOME_COLOUR,
                    ms=6 if s.ok else 9, label="_end", gid=None if s.ok else "outcome-marker")
            if not s.ok and s.outcome_t is not None:
                add_note(ax, s)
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
    stack_notes(ax)
    titles(fig, title, (subtitle + "; " if subtitle else "") + note)
    legend_above(fig, axes, y=0.875)
    return fig
