r"""What the forkserver of the drawing workers imports (:data:`.pool.PRELOAD`) before it
forks any of them: matplotlib, the drawing modules, and one small figure drawn with a
mathtext label, so that the font list and the mathtext grammar are loaded once and every
worker inherits them.  (Each worker opens the font files again: matplotlib clears its font
cache in a forked child, and :mod:`.pool` its shared mathtext parser, whose parsed labels
hold fonts.)  It draws with Agg, whatever ``MPLBACKEND`` says."""
from __future__ import annotations

import os

os.environ["MPLBACKEND"] = "Agg"     # before matplotlib's import, which an unknown name would fail

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from . import ecdf, extra, overlay, paper, sweep  # noqa: F401 - imported once, in the server
from .style import DPI, label

_fig = Figure(dpi=DPI)
_fig.add_subplot().set_xlabel(label("t"))
FigureCanvasAgg(_fig).draw()
del _fig
