"""Outcome notes (wmrctl.outputs.report.figures.marks): with many runs not ok at nearly the same
time, each run keeps its own readable line inside its panel; no note hides another,
none runs past the axes, and none hides an outcome cross when a corner is free."""
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from wmrctl.outputs.report.figures import paper
from wmrctl.outputs.report.figures.sets import Series


def _runs(n, t_lost, noisy=False):
    t = np.linspace(0.0, 20.0, 2001)
    rng = np.random.default_rng(0)
    out = []
    for i in range(n):
        v_ref = np.full_like(t, 0.5)
        v = v_ref - 0.3 * np.exp(-3 * t) + (0.05 * rng.standard_normal(t.size) if noisy else 0.001 * i)
        out.append(Series(label=f"run {i} with a long label", controller="variant",
                          ts={"t": t, "v": v, "v_ref": v_ref}, outcome="lost_tracking", outcome_t=t_lost + 0.05 * i))
    return out


def _boxes(fig, ax):
    FigureCanvasAgg(fig).draw()
    r = fig.canvas.get_renderer()
    return [t.get_window_extent(r) for t in ax.texts if t.get_gid() == "outcome-note"], ax.get_window_extent(r)


@pytest.mark.parametrize("n", [4, 8])
@pytest.mark.parametrize("noisy", [False, True])
def test_notes_of_runs_lost_together_are_stacked_inside_the_panel(n, noisy):
    runs = _runs(n, 5.8, noisy)
    fig = paper.error(runs, "v", "v_ref", "notes")
    full = fig.axes[0]
    boxes, frame = _boxes(fig, full)
    assert len(boxes) == n                       # one note per run, each its own line
    texts = [t.get_text() for t in full.texts if t.get_gid() == "outcome-note"]
    assert texts == [f"{s.label}: lost tracking at t = {s.outcome_t:.3g} s" for s in runs]
    for b in boxes:                               # inside the axes (the old notes ran past the figure's edge)
        assert frame.x0 - 0.5 <= b.x0 and b.x1 <= frame.x1 + 0.5 and frame.y0 - 0.5 <= b.y0 and b.y1 <= frame.y1 + 0.5
    for i, a in enumerate(boxes):                 # no two notes overlap (1 px for the boxes' antialiased edges)
        for b in boxes[i + 1:]:
            assert min(a.x1, b.x1) - max(a.x0, b.x0) <= 1 or min(a.y1, b.y1) - max(a.y0, b.y0) <= 1
    ys = [b.y0 for b in boxes]
    assert ys == sorted(ys, reverse=True)         # in the runs' order, top to bottom


def test_notes_keep_clear_of_the_outcome_crosses():
    """The corner with the fewest points wins, but an outcome cross outweighs any number
    of line points: here the emptiest corner (upper right) holds the cross, so the
    notes go to the next emptiest (upper left, 10 points) instead."""
    from wmrctl.outputs.report.figures.layout import new_figure
    from wmrctl.outputs.report.figures.marks import mark_outcome, stack_notes

    fig, axes = new_figure(6, 4, 1, 1)
    ax = axes[0, 0]
    ax.plot(np.linspace(0, 2, 1000), np.linspace(0, 0.1, 1000))      # lower left: 1000 points
    ax.plot(np.linspace(0, 1, 10), np.full(10, 0.95))                # upper left: 10 points
    ax.plot(np.linspace(9, 10, 50), np.full(50, 0.05))               # lower right: 50 points
    ax.set(xlim=(0, 10), ylim=(0, 1))
    t = np.arange(11.0)
    y = np.full(11, np.nan)
    y[9] = 1.0                                                       # the cross: upper right
    mark_outcome(ax, Series("r", "dsc", {"t": t}, outcome="lost_tracking", outcome_t=9.5), y)
    assert stack_notes(ax) == "upper left"
    boxes, _ = _boxes(fig, ax)
    (cross,) = [ln for ln in ax.get_lines() if ln.get_gid() == "outcome-marker" and ln.get_marker() == "X"]
    x, yy = ax.transData.transform(cross.get_xydata()[0])
    assert not any(b.x0 <= x <= b.x1 and b.y0 <= yy <= b.y1 for b in boxes)


def test_path_notes_of_runs_ending_at_one_place_are_stacked_too():
    from wmrctl.outputs.report.figures.extra import path

    t = np.linspace(0.0, 6.0, 601)
    runs = [Series(f"run {i}", "variant", {"t": t, "x": 0.5 * t, "y": 0.2 * np.sin(t) + 1e-3 * i},
                   outcome="lost_tracking", outcome_t=5.8 + 0.05 * i) for i in range(6)]
    fig = path(runs, "notes")
    boxes, frame = _boxes(fig, fig.axes[0])
    assert len(boxes) == 6
    for i, a in enumerate(boxes):
        assert frame.x0 - 0.5 <= a.x0 and a.x1 <= frame.x1 + 0.5
        for b in boxes[i + 1:]:
            assert min(a.x1, b.x1) - max(a.x0, b.x0) <= 1 or min(a.y1, b.y1) - max(a.y0, b.y0) <= 1
