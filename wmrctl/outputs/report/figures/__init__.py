r"""Figures like the paper's (Figures 4-10 of Luo et al. 2014) and sweep figures.

- :mod:`.sets`: which figures a folder gets, as :class:`FigJob` lists of run data
  (:class:`Series`); :mod:`.reproduce_set`: those of ``reproduce`` (no matplotlib);
- :mod:`.style`: colours, line styles, labels with units (no matplotlib);
- :mod:`.paper`: Figures 4-10; :mod:`.extra`: k_hat, wheel inputs, path;
- :mod:`.sweep`: metric against an axis, heatmaps; :mod:`.ecdf`: distributions;
  :mod:`.overlay`: chosen signals (``plot --signals``);
- :mod:`.layout`: fixed grids, titles, legends, ticks; :mod:`.marks`: runs that are not ok;
  :mod:`.scales`: y-limits;
- :mod:`.pool`: drawing and saving them, here or in worker processes (:class:`Drawer`);
  :mod:`.png`: the PNG writer.

Figures only draw: they take finished columns and never compute a metric.  Importing
this package does not import matplotlib.
"""
from __future__ import annotations

from .pool import FORMATS, Drawer, draw_one, figure_of, parse_formats
from .sets import FigJob, Series, compare, outcome_of, overrides_text, series, standard, variants
from .style import DPI


def draw(jobs, formats=("png",), drawer=None):
    """Draw ``jobs`` with ``drawer`` (worker processes), or in this process without one."""
    return (drawer or Drawer(0, formats)).draw(jobs, formats)


__all__ = ["DPI", "FORMATS", "FigJob", "Series", "Drawer", "draw_one", "figure_of", "outcome_of",
           "parse_formats", "series", "draw", "standard", "variants", "compare", "overrides_text"]
