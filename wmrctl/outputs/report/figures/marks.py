r"""Marks of the runs that are not ok: a dotted line and a cross at the time of the
outcome, and a note per run, stacked one line each inside the panel (several runs lost
at nearly the same time would otherwise print their notes over each other).

The notes of a panel are placed together by :func:`stack_notes` once the panel is
finished, in the corner of the axes that covers the fewest drawn points.
"""
from __future__ import annotations

import numpy as np

from .layout import text_width_in
from .scales import off_scale_time
from .sets import Series
from .style import OUTCOME_COLOUR

NOTE_SIZE = 7.0                       # points
NOTE_LINE = 1.3 * NOTE_SIZE / 72.0    # inches from one note's baseline to the next
CORNERS = ("upper left", "upper right", "lower left", "lower right")   # preference on a tie


def note_text(s: Series) -> str:
    return f"{s.label}: {s.outcome.replace('_', ' ')} at t = {s.outcome_t:.3g} s"


def mark_outcome(ax, s: Series, y: np.ndarray | None = None, note: bool = True) -> None:
    """A marker at the outcome time of a run that is not ok, and its note (placed by
    :func:`stack_notes`)."""
    if s.ok or s.outcome_t is None:
        return
    t = s.outcome_t
    ax.axvline(t, color=OUTCOME_COLOUR, lw=1.0, ls=":", gid="outcome-marker")
    if y is not None:
        tt = np.asarray(s.ts["t"])
        good = np.isfinite(y) & (tt <= t)
        if good.any():
            k = np.flatnonzero(good)[-1]
            lo, hi = ax.get_ylim()
            yy = min(max(y[k], lo), hi)
            ax.plot([tt[k]], [yy], "X", color=OUTCOME_COLOUR, ms=8, zorder=5, gid="outcome-marker",
                    label=f"_{s.label} {s.outcome}")
    if note:
        off = None if y is None else off_scale_time(s.ts["t"], np.where(np.asarray(s.ts["t"]) <= t, y, np.nan),
                                                     ax.get_ylim())
        add_note(ax, s, off_scale=off)


def add_note(ax, s: Series, text: str | None = None, off_scale: float | None = None) -> None:
    """The note of a run that is not ok (``text``, by default :func:`note_text`), on its
    own line (placed by :func:`stack_notes`), with the time from which its curve leaves
    the panel's scale (``off_scale``: a blow-up, monotone or oscillating, cut off by
    :func:`~.scales.robust_ylim`); a note the panel already carries is not repeated (a
    panel drawing two curves of one run, such as both weight norms: the earlier
    off-scale time is kept)."""
    text = note_text(s) if text is None else text
    for t in ax.texts:
        if t.get_gid() == "outcome-note" and getattr(t, "wmrctl_note", None) == text:
            prev = getattr(t, "wmrctl_off", None)
            if off_scale is not None and (prev is None or off_scale < prev):
                t.set_text(_with_off_scale(text, off_scale))
                t.wmrctl_off = off_scale
            return
    note = ax.text(0.0, 1.0, _with_off_scale(text, off_scale), transform=ax.transAxes, fontsize=NOTE_SIZE,
                   color=OUTCOME_COLOUR, gid="outcome-note", zorder=6,
                   bbox=dict(boxstyle="square,pad=0.15", fc="white", ec="none", alpha=0.8))
    note.wmrctl_note, note.wmrctl_off = text, off_scale


def _with_off_scale(text: str, off: float | None) -> str:
    return text if off is None else f"{text}; off scale from t = {off:.3g} s"


def _fit(t, width_in: float) -> None:
    """Wrap the text of note ``t`` into lines no wider than ``width_in`` (at
    :data:`NOTE_SIZE`), breaking at spaces."""
    import textwrap

    text = t.get_text().replace("\n", " ")
    if text_width_in(text, NOTE_SIZE) <= width_in:
        return
    # 0.85: the width per character is an average; wide letters (a name of m or x) take more
    chars = max(12, int(0.85 * len(text) * width_in / text_width_in(text, NOTE_SIZE)))
    t.set_text("\n".join(textwrap.wrap(text, chars)))


MARKER_WEIGHT = 10_000   # an outcome cross under a note counts as this many points: never hidden if avoidable


def _points_in(ax, box) -> int:
    """Drawn line points inside ``box = (x0, y0, x1, y1)`` (axes fraction); the crosses
    at the outcomes count :data:`MARKER_WEIGHT` each."""
    x0, y0, x1, y1 = box
    n = 0
    for ln in ax.get_lines():
        xy = np.asarray(ln.get_xydata(), float)
        if xy.size == 0:
            continue
        a = (ln.get_transform() - ax.transAxes).transform(xy)
        inside = int(np.count_nonzero((a[:, 0] >= x0) & (a[:, 0] <= x1) & (a[:, 1] >= y0) & (a[:, 1] <= y1)))
        cross = ln.get_gid() == "outcome-marker" and ln.get_marker() == "X"
        n += inside * (MARKER_WEIGHT if cross else 1)
    return n


def stack_notes(ax) -> str | None:
    """Put the outcome notes of ``ax`` one under the other (in the order they were made),
    in the corner of the axes with the fewest data points under them.  Call it once the
    panel's data and limits are final.  Returns the corner chosen, None without notes."""
    notes = [t for t in ax.texts if t.get_gid() == "outcome-note"]
    if not notes:
        return None
    fig = ax.figure
    pos = ax.get_position()
    w_in, h_in = pos.width * fig.get_figwidth(), pos.height * fig.get_figheight()
    pad_x, pad_y = 0.06 / w_in, 0.06 / h_in
    for t in notes:                  # a note wider than the panel (a long run name) is wrapped inside it
        _fit(t, w_in - 0.2)
    lines = [t.get_text().count("\n") + 1 for t in notes]
    bw = min(1.0, max(text_width_in(line, NOTE_SIZE) for t in notes for line in t.get_text().split("\n")) / w_in
             + 2 * pad_x)
    bh = min(1.0, sum(lines) * NOTE_LINE / h_in + 2 * pad_y)
    boxes = {"upper left": (0, 1 - bh, bw, 1), "upper right": (1 - bw, 1 - bh, 1, 1),
             "lower left": (0, 0, bw, bh), "lower right": (1 - bw, 0, 1, bh)}
    corner = min(CORNERS, key=lambda c: _points_in(ax, boxes[c]))   # min keeps the first of equals
    upper, left = corner.startswith("upper"), corner.endswith("left")
    x = pad_x if left else 1 - pad_x
    above = np.concatenate([[0], np.cumsum(lines)])      # lines of the notes before each one
    for i, t in enumerate(notes):
        # the first run's note on top either way
        k = above[i] if upper else above[-1] - above[i + 1]
        y = 1 - pad_y - k * NOTE_LINE / h_in if upper else pad_y + k * NOTE_LINE / h_in
        t.set_position((x, y))
        t.set_horizontalalignment("left" if left else "right")
        t.set_verticalalignment("top" if upper else "bottom")
    return corner
