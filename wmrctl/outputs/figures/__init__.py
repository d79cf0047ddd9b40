r"""Figures like the paper's (Figures 4-10 of Luo et al. 2014) and sweep figures.

- :mod:`.common`: run data (:class:`Series`), labels and units, layout, saving;
- :mod:`.marks`: markers and notes of runs that are not ok;
- :mod:`.paper`: Figures 4-10; :mod:`.extra`: k_hat, wheel inputs, path;
- :mod:`.sweep`: metric against an axis, heatmaps; :mod:`.ecdf`: distributions;
- :mod:`.sets`: which figures a folder gets, as :class:`FigJob` lists (no matplotlib);
- :mod:`.pool`: drawing them here or in worker processes (:class:`Drawer`).

Figures only draw: they take finished columns and never compute a metric.  Importing
this package does not import matplotlib.
"""
from __future__ import annotations

from .common import DPI, FORMATS, FigJob, Series, outcome_of, parse_formats, series
from .pool import Drawer, draw_one, figure_of
from .sets import compare, overrides_text, standard, variants


def draw(jobs, formats=("png",), drawer=None):
    """Draw ``jobs`` with ``drawer`` (worker processes), or in this process without one."""
    return (drawer or Drawer(0, formats)).draw(jobs, formats)


def standard_set(runs, folder, caption: str = "", formats=("png",), drawer=None, subtitle: str = ""):
    """Draw the standard figures of engine ``runs`` into ``folder``; return the jobs drawn."""
    jobs = standard(runs, folder, caption, subtitle)
    (drawer or Drawer(0, formats)).draw(jobs)
    return jobs


__all__ = ["DPI", "FORMATS", "FigJob", "Series", "Drawer", "draw_one", "figure_of", "outcome_of",
           "parse_formats", "series", "draw", "standard", "variants", "compare", "overrides_text", "standard_set"]
