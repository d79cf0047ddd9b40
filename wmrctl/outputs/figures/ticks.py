r"""Tick locations for the figures' linear axes: matplotlib's own choice, without the
locations it would not draw, and fewer on a narrow axis.

Matplotlib's default locator (``MaxNLocator`` with steps 1, 2, 2.5, 5, 10) returns one
location beyond each end of the view, and the axis builds a ``Tick`` (three lines, two
texts) for every location it is given, drawn or not; the first draw of a figure spends
about a third of its time building them.  :class:`InViewLocator` returns the same
locations with those beyond the view removed, so the axis shows the ticks it showed
before and builds about a quarter fewer; on an axis too narrow for six intervals (a
panel beside a legend) it asks for as many as fit.  This module imports matplotlib: only the
drawing functions import it.
"""
from __future__ import annotations

import numpy as np
from matplotlib.ticker import MaxNLocator

STEPS = (1, 2, 2.5, 5, 10)      # those of matplotlib's AutoLocator
RTOL = 1e-9                     # kept inside the view when this close to it (matplotlib draws within 1e-10)


class InViewLocator(MaxNLocator):
    """``MaxNLocator(nbins, steps=STEPS)`` keeping only the locations inside the view
    interval (within ``RTOL`` of its span).  A narrow axis gets fewer intervals, as many
    as matplotlib's ``nbins="auto"`` gives it (``Axis.get_tick_space``: three label
    heights per tick along x, two along y), so its labels do not run into each other."""

    def __init__(self, nbins: int = 6):
        super().__init__(nbins=nbins, steps=list(STEPS))
        self.max_bins = nbins

    def __call__(self):
        self.set_params(nbins=max(1, min(self.max_bins, self.axis.get_tick_space())))
        locs = np.asarray(super().__call__())
        lo, hi = sorted(self.axis.get_view_interval())
        tol = RTOL * (hi - lo)
        return locs[(locs >= lo - tol) & (locs <= hi + tol)]
