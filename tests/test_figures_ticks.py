"""The figures' tick locator draws exactly the ticks matplotlib's own locator draws, and
builds no Tick object for a location outside the view."""
import numpy as np
import pytest

pytest.importorskip("matplotlib")
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from wmrctl.outputs.report.figures.layout import InViewLocator  # noqa: E402

LIMITS = [(-1.0, 21.0), (0.0, 2.0), (5.0, 20.0), (-1.15, 1.15), (-0.0013, 0.00111), (-0.85, 0.06),
          (1e5, 1e5 + 3), (0.0, 1e-12), (2.0, -3.0), (-2.5, 2.5), (0.999999, 1.000001)]


def _drawn(ax):
    """Locations of the x ticks the axis draws (matplotlib's own selection)."""
    return [t.get_loc() for t in ax.xaxis._update_ticks()]


def _axes(locator, lim):
    fig = Figure(figsize=(6, 3), dpi=100)
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 1])
    if locator is None:
        ax.locator_params(axis="x", nbins=6)   # matplotlib's AutoLocator, as the figures had it
    else:
        ax.xaxis.set_major_locator(locator)
    ax.set_xlim(*lim)
    FigureCanvasAgg(fig).draw()
    return ax


@pytest.mark.parametrize("lim", LIMITS)
def test_same_ticks_drawn_and_none_built_outside_the_view(lim):
    ref = _axes(None, lim)
    ours = _axes(InViewLocator(nbins=6), lim)
    assert _drawn(ours) == _drawn(ref)
    assert [t.get_text() for t in ours.get_xticklabels()] == \
        [t.label1.get_text() for t in ref.xaxis.get_major_ticks() if t.get_loc() in _drawn(ref)]
    lo, hi = sorted(ours.get_xlim())
    locs = np.asarray(ours.get_xticks())
    assert np.all((locs >= lo - 1e-9 * (hi - lo)) & (locs <= hi + 1e-9 * (hi - lo)))
    assert len(ours.xaxis.majorTicks) == len(_drawn(ours))   # no Tick built for nothing


def test_the_default_locator_does_build_ticks_outside_the_view():
    # what the locator is for: on a padded 0-20 s axis matplotlib's own builds 7 ticks, draws 5
    ref = _axes(None, (-1.0, 21.0))
    assert len(ref.xaxis.majorTicks) == 7 and len(_drawn(ref)) == 5


def test_a_narrow_axis_gets_fewer_ticks_whose_labels_do_not_collide():
    def labels(locator):
        fig = Figure(figsize=(2.0, 2.0), dpi=150)
        ax = fig.add_axes((0.25, 0.2, 0.7, 0.7))      # 1.4 in wide, like a panel beside a legend
        ax.plot([5, 20], [0, 1])
        if locator is None:
            ax.locator_params(axis="x", nbins=6)
        else:
            ax.xaxis.set_major_locator(locator)
        ax.set_xlim(5, 20)
        c = FigureCanvasAgg(fig)
        c.draw()
        r = c.get_renderer()
        return [t.label1.get_window_extent(r) for t in ax.xaxis._update_ticks()]

    def collide(boxes):
        return any(a.x1 > b.x0 for a, b in zip(boxes, boxes[1:]))

    assert collide(labels(None))               # 5.0, 7.5, ..., 20.0 run into each other at 6 bins
    ours = labels(InViewLocator(nbins=6))
    assert len(ours) >= 3 and not collide(ours)
