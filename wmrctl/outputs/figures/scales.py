r"""y-limits that fit the data: every ok run whole, a run that is not ok without its
blow-up (so one exploding run flattens neither the others nor its own earlier part)."""
from __future__ import annotations

import numpy as np

FENCE = 3.0   # Tukey's "far out" fences: quartiles -/+ 3 interquartile ranges


def before_blow_up(y: np.ndarray) -> np.ndarray:
    """The samples of a run that is not ok without its blow-up: the last stretch of
    samples, up to the end, that lie outside Tukey's far-out fences of the run's own
    samples (quartiles -/+ :data:`FENCE` interquartile ranges) is cut off.  A transient
    at the start stays (the run came back inside the fences after it)."""
    q1, q3 = np.percentile(y, [25, 75])
    inside = (y >= q1 - FENCE * (q3 - q1)) & (y <= q3 + FENCE * (q3 - q1))
    last = np.flatnonzero(inside)
    return y[: last[-1] + 1] if last.size else y


def robust_ylim(ax, arrays, ok_flags, pad: float = 0.08, include=()) -> None:
    """y-limits from the ok runs' data; a run that is not ok adds its data before its
    blow-up (:func:`before_blow_up`), so neither one exploding run flattens the others
    nor its own blow-up flattens the part of it that came before (the tail leaves the
    plot; its outcome cross sits on the edge)."""
    lo, hi = [], []
    for y, ok in zip(arrays, ok_flags):
        y = np.asarray(y, float)
        y = y[np.isfinite(y)]
        if y.size == 0:
            continue
        if not ok:
            y = before_blow_up(y)
        a, b = y.min(), y.max()
        lo.append(a)
        hi.append(b)
    lo += list(include)
    hi += list(include)
    if not lo:
        return
    a, b = min(lo), max(hi)
    span = (b - a) or (abs(a) or 1.0) * 0.1
    ax.set_ylim(a - pad * span, b + pad * span)
