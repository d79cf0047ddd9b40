r"""y-limits that fit the data: every ok run whole, a run that is not ok without its
blow-up (so one exploding run flattens neither the others nor its own earlier part).

A blow-up is found in the run's own samples, against Tukey's far-out fences (quartiles
-/+ :data:`FENCE` interquartile ranges): it is the last stretch outside them that runs to
the end, or, for a blow-up that oscillates (``e^{t} sin(20 t)`` crosses zero and comes back
inside the fences on every swing), the chain of excursions outside them, each no wider
than the next, that follow one another to the end.
"""
from __future__ import annotations

import numpy as np

FENCE = 3.0   # Tukey's "far out" fences: quartiles -/+ 3 interquartile ranges
GROWTH_TOL = 1.02  # a swing of a growing blow-up may look up to 2 % wider than the next one (sampled
                  # peaks: 1 - cos(omega dt / 2), 5e-5 at 20 rad/s and 1 ms; the rest is margin)


def _excursions(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(starts, ends)`` (end exclusive) of the stretches of ``y`` outside its far-out fences."""
    q1, q3 = np.percentile(y, [25, 75])
    out = (y < q1 - FENCE * (q3 - q1)) | (y > q3 + FENCE * (q3 - q1))
    edges = np.diff(np.concatenate([[0], out.astype(np.int8), [0]]))
    return np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)


def blow_up_start(y: np.ndarray) -> int:
    r"""Index of the first sample of a run's blow-up (``len(y)`` when it has none).

    The blow-up is the last excursion outside the fences, and, walking back, every
    earlier one that is no wider (within :data:`GROWTH_TOL`) than the ones after it on
    the same side (the swings of a blow-up grow) and whose gap to the next is no longer than what follows
    that next one to the end (one swing, not the calm part before the blow-up).  The run
    must end in it: the samples after its last excursion are no more than the widest gap
    between its own swings (none for a monotone blow-up).  A start-up transient the run
    came back from, or a ringing that dies down, is no blow-up: it stays on the scale."""
    y = np.asarray(y, float)
    starts, ends = _excursions(y)
    if starts.size == 0:
        return y.size
    dev = np.abs(y - np.median(y))
    peaks = np.array([dev[a:b].max() for a, b in zip(starts, ends)])
    above = y[starts] > np.median(y)        # which fence each excursion crosses
    k = starts.size - 1
    # the narrowest swing of the chain on each side (an offset makes the two sides differ);
    # one cut short by the end of the data does not count
    narrowest = {True: np.inf, False: np.inf}
    if ends[k] < y.size:
        narrowest[bool(above[k])] = peaks[k]
    widest_gap = 0
    while k > 0:
        gap = starts[k] - ends[k - 1]
        if gap > y.size - starts[k] or peaks[k - 1] > GROWTH_TOL * narrowest[bool(above[k - 1])]:
            break
        k -= 1
        widest_gap = max(widest_gap, gap)
        narrowest[bool(above[k])] = min(narrowest[bool(above[k])], peaks[k])
    if y.size - ends[-1] > widest_gap:        # the run came back inside and stayed there
        return y.size
    return int(starts[k])


ROUNDS = 8   # at most this many cuts (each on the samples the one before kept)


def before_blow_up(y: np.ndarray) -> np.ndarray:
    """The samples of a run that is not ok without its blow-up (:func:`blow_up_start`),
    monotone or oscillating; a transient at the start stays (the run came back inside
    the fences after it).

    A blow-up that takes a large part of the run (more than a quarter of its samples)
    moves the quartiles themselves, and the fences then hold its first swings (a
    sampled-data run at 10 Hz swung to -4,000 V within +-10,000 V fences, after +-50 V
    of tracking): the rule is applied again to what it kept, until it cuts nothing
    (at most :data:`ROUNDS` times)."""
    y = np.asarray(y)
    n = y.size
    for _ in range(ROUNDS):
        k = blow_up_start(y[:n]) if n else n
        if k >= n or k == 0:
            break
        n = k
    return y[:n]


def robust_ylim(ax, arrays, ok_flags, pad: float = 0.08, include=()) -> None:
    """y-limits from the ok runs' data; a run that is not ok adds its data before its
    blow-up (:func:`before_blow_up`), so neither one exploding run flattens the others
    nor its own blow-up flattens the part of it that came before (the tail leaves the
    plot; its outcome cross sits on the edge and its note says from when it is off scale)."""
    lo, hi = [], []
    for y, ok in zip(arrays, ok_flags):
        y = np.asarray(y, float)
        y = y[np.isfinite(y)]
        if y.size == 0:
            continue
        if not ok:
            y = before_blow_up(y)
            if y.size == 0:
                continue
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


SQUEEZED = (1e-3, 0.1)   # amplitudes, as fractions of the largest, drawn too small to read on a linear scale


def symlog_threshold(arrays, ok_flags) -> float | None:
    r"""The linear threshold of a symmetric log scale for a panel where an ok run's
    amplitude (max :math:`|y|`) lies between 0.1 % and 10 % of the largest one (a flat
    line near 0 on a linear scale, though it is not 0), else None: the power of ten at
    or below the smallest such amplitude.  Under friction DSC's heading error is 10 to
    40 times NNDSC's and NNDSC-obs's, which could not be told apart.  A run below 0.1 %
    (DSC's velocity error of 1e-9 m/s, its exact cancellation) is drawn as the 0 it is,
    and leaves the scale linear."""
    amps = []
    for y, ok in zip(arrays, ok_flags):
        y = np.abs(np.asarray(y, float))
        y = y[np.isfinite(y)]
        if ok and y.size and y.max() > 0:
            amps.append(float(y.max()))
    if len(amps) < 2:
        return None
    top = max(amps)
    squeezed = [a for a in amps if SQUEEZED[0] * top < a < SQUEEZED[1] * top]
    if not squeezed:
        return None
    return float(10.0 ** np.floor(np.log10(min(squeezed))))


def off_scale_time(t: np.ndarray, y: np.ndarray, ylim) -> float | None:
    """The first time at which ``y`` lies outside ``ylim`` (its samples that are finite),
    None when it never does."""
    y = np.asarray(y, float)
    lo, hi = ylim
    with np.errstate(invalid="ignore"):
        out = np.flatnonzero(np.isfinite(y) & ((y < lo) | (y > hi)))
    return float(np.asarray(t)[out[0]]) if out.size else None
