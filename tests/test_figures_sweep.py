"""Sweep heatmaps (wmrctl.outputs.report.figures.sweep.heatmap) never show a run that is not ok
as an ordinary cell: every such cell, with a value or without, carries the not-ok hatch
over exactly its own rectangle, no ok cell does, and the legend says what it means; a
cell shared by several jobs (seeds) is marked when any of them is not ok, and says how
many."""
import numpy as np
import pytest
from matplotlib.colors import to_rgba

from wmrctl.outputs.report.figures.style import CONTROLLER_COLOURS, OUTCOME_COLOUR
from wmrctl.outputs.report.figures.sweep import heatmap

X, Y = "controller.rate_hz", "sensors.noise.seed"
RATES, SEEDS = [50, 100, 200, 500, 1000], [1, 2, 3]


def _row(c, rate, seed, value, outcome, **extra):
    return dict(values={X: rate, Y: seed, **extra}, controller=c, metrics={"ss_max_abs_error_v": value},
                outcome=outcome)


def _lost(c, rate, seed):
    """The robot sweep's pattern: NNDSC loses tracking at the low rates, DSC never."""
    return c != "dsc" and rate <= 100


def _table(lost=_lost, extra=None):
    rows = []
    for c in ("dsc", "nndsc"):
        for rate in RATES:
            for seed in SEEDS:
                # lost runs keep a finite value (the metric of a run that lost tracking):
                # drawn as colour, it looks like any other cell
                v = 0.01 * rate ** 0.5 * seed
                rows.append(_row(c, rate, seed, v, "lost_tracking" if lost(c, rate, seed) else "ok", **(extra or {})))
    return rows


def _panels(fig):
    return {c.get_gid().split(":", 1)[1]: ax for ax in fig.axes for c in ax.collections
            if (c.get_gid() or "").startswith("heatmap:")}


def _cell_of(ax, patch):
    """(rate, seed) whose cell the patch covers exactly."""
    x0, y0 = patch.get_xy()
    x1, y1 = x0 + patch.get_width(), y0 + patch.get_height()
    (rate,) = [r for r in RATES if x0 < r < x1]
    (seed,) = [s for s in SEEDS if y0 < s < y1]
    return rate, seed, (x0, x1, y0, y1)


def test_every_cell_not_ok_is_marked_and_no_ok_cell_is():
    table = _table()
    fig = heatmap(table, X, Y, "ss_max_abs_error_v")
    for c, ax in _panels(fig).items():
        marked = {}
        for p in ax.patches:
            if p.get_gid() == "not-ok:lost_tracking":
                rate, seed, box = _cell_of(ax, p)
                marked[(rate, seed)] = box
                assert p.get_hatch() and p.get_edgecolor() == pytest.approx(to_rgba(OUTCOME_COLOUR))
        expect = {(r["values"][X], r["values"][Y]) for r in table if r["controller"] == c and r["outcome"] != "ok"}
        assert set(marked) == expect, c
        assert (c == "dsc") == (not expect)
        # the colour is kept: the lost cells still show their value
        Z = ax.collections[0].get_array()
        assert np.ma.count(Z) == len(RATES) * len(SEEDS)
    texts = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert texts == ["not ok: lost tracking"]


def test_a_cell_of_several_jobs_is_marked_when_any_is_not_ok_and_counts_them():
    """Five seeds share each (rate, k scale) cell; one seed is lost."""
    rows = []
    for c in ("dsc", "nndsc"):
        for rate in RATES:
            for p in (1.0, 2.0):
                for seed in range(5):
                    lost = c == "nndsc" and rate == 100 and p == 2.0 and seed == 3
                    rows.append(dict(values={X: rate, "plant.k_scale": p}, controller=c,
                                     metrics={"m": float(seed + 1)}, outcome="lost_tracking" if lost else "ok"))
    fig = heatmap(rows, X, "plant.k_scale", "m")
    panels = _panels(fig)
    marks = [p for p in panels["nndsc"].patches if (p.get_gid() or "").startswith("not-ok:")]
    assert len(marks) == 1
    x0 = marks[0].get_xy()[0]
    assert x0 < 100 < x0 + marks[0].get_width()
    assert not [p for p in panels["dsc"].patches if (p.get_gid() or "").startswith("not-ok:")]
    (count,) = [t for t in panels["nndsc"].texts if t.get_gid() == "not-ok-count"]
    assert count.get_text() == "1/5"
    # the colour is the median of the five seeds' values 1..5
    assert set(np.ravel(panels["nndsc"].collections[0].get_array())) == {3.0}
    (legend,) = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert legend.startswith("not ok: lost tracking") and "any of the cell's jobs" in legend
    assert any("several jobs per cell (up to 5)" in t.get_text() for t in fig.texts)


def test_cells_without_a_value_say_why():
    table = _table(lost=lambda c, rate, seed: c == "nndsc" and rate == 1000 and seed == 1)
    for r in table:
        if r["values"][X] == 1000 and r["values"][Y] == 1:
            r["metrics"]["ss_max_abs_error_v"] = float("nan")     # dsc: ok, never settled; nndsc: lost
    fig = heatmap(table, X, Y, "ss_max_abs_error_v")
    p = _panels(fig)
    assert [q.get_gid() for q in p["nndsc"].patches] == ["nan:lost_tracking"]
    assert [q.get_gid() for q in p["dsc"].patches] == ["nan:no value (never settled)"]
    texts = {t.get_text() for lg in fig.legends for t in lg.get_texts()}
    assert texts == {"not ok: lost tracking", "no value (never settled)"}


def test_a_median_line_marks_the_levels_whose_jobs_are_not_all_ok():
    from wmrctl.outputs.report.figures.sweep import metric_vs_axis

    fig = metric_vs_axis(_table(), X, "ss_max_abs_error_v")
    lines = {ln.get_gid(): ln for ln in fig.axes[0].get_lines()}
    assert "not-ok-level:dsc" not in lines                      # every dsc job ok: a plain line
    crossed = lines["not-ok-level:nndsc"]
    assert list(crossed.get_xdata()) == [50, 100]               # the levels with lost jobs, and only those
    np.testing.assert_array_equal(crossed.get_ydata(), lines["median:nndsc"].get_ydata()[:2])
    assert "level with jobs not ok (in its median)" in [t.get_text() for lg in fig.legends for t in lg.get_texts()]


def test_a_text_axis_gets_one_cell_per_name_in_grid_order():
    """A grid over presets (text) and k1: the heatmap draws (it raised on the names),
    one cell per name in the grid's order, ticks named, and the not-ok run is marked."""
    presets = ["pioneer-3dx", "turtlebot3-burger", "lab-10kg"]
    rows = [dict(values={"plant.preset": p, "controller.k1": k}, controller="dsc",
                 metrics={"ss_max_abs_error_v": 0.01 * (i + 1) * k}, outcome="lost_tracking" if (i, k) == (1, 8) else "ok")
            for i, p in enumerate(presets) for k in (4, 8)]
    fig = heatmap(rows, "plant.preset", "controller.k1", "ss_max_abs_error_v")
    (ax,) = _panels(fig).values()
    assert [t.get_text() for t in ax.get_xticklabels()] == presets
    assert ax.get_xlim() == (-0.5, 2.5)
    (mesh,) = [c for c in ax.collections if (c.get_gid() or "").startswith("heatmap:")]
    assert mesh.get_array().shape == (2, 3)
    bad = [p for p in ax.patches if (p.get_gid() or "").startswith("not-ok:")]
    assert len(bad) == 1 and bad[0].get_xy()[0] == 0.5        # the Burger's column, k1 = 8 row
    assert bad[0].get_xy()[1] > 4


def test_list_valued_axes_are_one_level_each_not_a_crash():
    """A grid over `disturbances` (lists: unhashable) draws: one level or cell per
    distinct list, named by its JSON text."""
    from wmrctl.outputs.report.figures.sweep import metric_vs_axis

    lists = [[], [{"type": "friction"}]]
    rows = [dict(values={"disturbances": d, "controller.k1": k}, controller="dsc",
                 metrics={"ss_max_abs_error_v": 0.01 * (i + 1) * k}, outcome="ok")
            for i, d in enumerate(lists) for k in (4, 8)]
    fig = metric_vs_axis(rows, "disturbances", "ss_max_abs_error_v")
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["[]", '[{"type": "friction"}]']
    fig = heatmap(rows, "disturbances", "controller.k1", "ss_max_abs_error_v")
    (ax,) = _panels(fig).values()
    assert [t.get_text() for t in ax.get_xticklabels()] == ["[]", '[{"type": "friction"}]']


def test_a_text_axis_has_no_line_or_band_between_its_names():
    """Presets have no order and nothing lies between two of them: each controller gets
    a marker and a min-max bar per name, offset side by side, and no connecting line."""
    from wmrctl.outputs.report.figures.sweep import metric_vs_axis

    presets = ["pioneer-3dx", "turtlebot3-burger", "lab-10kg"]
    rows = [dict(values={"plant.preset": p, "controller.k1": k}, controller=c,
                 metrics={"ss_max_abs_error_v": 0.01 * (i + 1) * k * (2 if c == "nndsc" else 1)}, outcome="ok")
            for c in ("dsc", "nndsc") for i, p in enumerate(presets) for k in (4, 8)]
    ax = metric_vs_axis(rows, "plant.preset", "ss_max_abs_error_v").axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == presets
    np.testing.assert_allclose(ax.get_xticks(), [0, 1, 2])
    lines = {ln.get_gid(): ln for ln in ax.get_lines()}
    for c in ("dsc", "nndsc"):
        assert lines[f"median:{c}"].get_linestyle() == "None"
    xd, xn = lines["median:dsc"].get_xdata(), lines["median:nndsc"].get_xdata()
    assert np.all(np.asarray(xd) < np.asarray(xn)) and np.all(np.abs(np.asarray(xn) - [0, 1, 2]) < 0.5)
    np.testing.assert_allclose(lines["median:dsc"].get_ydata(), [0.06 * (i + 1) for i in range(3)])
    assert not [c for c in ax.collections if c.__class__.__name__ == "PolyCollection"]   # no band
    from matplotlib.container import ErrorbarContainer

    bars = [c for c in ax.containers if isinstance(c, ErrorbarContainer)]
    assert len(bars) == 2                                   # one per controller
    (segs,) = [c.lines[2][0].get_segments() for c in bars if c.lines[2][0].get_color()[0].tolist()
               == list(to_rgba(CONTROLLER_COLOURS["dsc"]))]
    np.testing.assert_allclose([seg[:, 1] for seg in segs], [[0.04 * (i + 1), 0.08 * (i + 1)] for i in range(3)])


@pytest.mark.parametrize("sweep, overrides", [
    ("gain-tuning.yaml", ["simulation.duration=6"]),
    ("monte-carlo-physical.yaml", ["simulation.duration=8", "plant.preset=pioneer-3dx"]),
    ("check-robustness-small.yaml", ["controller.type=[dsc,nndsc]", "simulation.duration=6",
                                     "disturbances.0.Fc=2.5", "metrics.steady_state_start=2"]),
])
def test_every_sweep_figure_names_the_overrides_it_ran_with(sweep, overrides, tmp_path):
    """Sweep figures were titled by the file's name only: a figure of a sweep shortened
    or changed with --set/--axis read as the shipped one.  Each carries the overrides,
    every one of them, on its second title line, inside the figure."""
    from pathlib import Path

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from wmrctl.experiments.sweep import plot_jobs
    from wmrctl.outputs.report.figures import figure_of
    from wmrctl.scenario.sweep import expand
    from wmrctl.scenario.sweep import load as load_sweep

    path = Path(__file__).resolve().parent.parent / "configs" / "sweeps" / sweep
    cfg = load_sweep(path, [])
    jobs = expand(cfg, path, check=False)
    js = [jobs.job(i) for i in range(min(len(jobs), 120))]

    class Out:
        def __init__(self, i):
            self.metrics = {m: 1.0 + i for m in cfg.plot_metrics}
            self.outcome = "ok"

    figs = plot_jobs(cfg, js, [Out(i) for i in range(len(js))], tmp_path, overrides)
    assert {f.kind for f in figs} >= {"metric_vs_axis"}
    for kind in {f.kind for f in figs}:
        fig = figure_of(next(f for f in figs if f.kind == kind))
        text = " ".join(t.get_text().replace("\n", " ") for t in fig.texts)
        assert "overrides: " + ", ".join(overrides) in text, (kind, text)
        FigureCanvasAgg(fig).draw()
        for t in fig.texts:                          # inside the figure, not cut at its edge
            b = t.get_window_extent(fig.canvas.get_renderer())
            assert b.x1 <= fig.bbox.x1 + 0.5 and b.y0 >= 0, (kind, t.get_text())


@pytest.mark.parametrize("n_ctrl", [2, 3, 4])
def test_a_monte_carlo_distribution_keeps_its_legend_above_with_overrides(n_ctrl):
    """The ECDF's legend (one long line per controller, every outcome counted) went to
    the side once an overrides line made the second title two lines, leaving the curves
    a third of the figure's width."""
    from wmrctl.outputs.report.figures.ecdf import distribution

    rng = np.random.default_rng(1)
    names = ["dsc", "nndsc", "nndsc-obs", "dsc-obs"][:n_ctrl]
    outs = ["ok"] * 5 + ["adaptation_collapsed"] * 3 + ["diverged"] * 2
    table = [dict(values={"plant.M": float(i)}, controller=c, metrics={"ss_max_abs_error_phi": float(rng.uniform(1e-3, 1))},
                  outcome=outs[i % len(outs)]) for c in names for i in range(30)]
    fig = distribution(table, "ss_max_abs_error_phi", "monte-carlo-physical",
                       "overrides: simulation.duration=8, plant.preset=pioneer-3dx")
    assert fig.axes[0].get_position().x1 == pytest.approx(0.97)      # the layout's right: the legend is above


@pytest.mark.parametrize("xs", [list(np.linspace(0.5, 3.0, 8)), [2, 3.5, 5, 10, 15, 20, 40, 60],
                                list(np.geomspace(1e-5, 3.3e-3, 6)), list(np.linspace(0.1, 0.2, 26))])
@pytest.mark.slow
def test_heatmap_tick_labels_are_short_distinct_and_the_axis_label_fits(xs):
    """linspace grids printed 0.857143, 2.64286 rotated, and pushed the x axis label out
    of the figure: ticks now carry the fewest digits that tell the levels apart, and the
    room under the panels follows the longest one."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    ys = [1.0, 2.0, 3.0]
    table = [dict(values={"controller.k1": x, "controller.k3": y}, controller=c,
                  metrics={"ss_max_abs_error_phi": (1e-3 if c == "nndsc" else 3e-2) * (1 + i + j)}, outcome="ok")
             for c in ("dsc", "nndsc") for i, x in enumerate(xs) for j, y in enumerate(ys)]
    fig = heatmap(table, "controller.k1", "controller.k3", "ss_max_abs_error_phi", "t")
    FigureCanvasAgg(fig).draw()
    r = fig.canvas.get_renderer()
    for ax in fig.axes[:2]:
        texts = [t.get_text() for t in ax.get_xticklabels()]
        assert len(set(texts)) == len(texts) and max(len(t) for t in texts) <= 8, texts
        for t in [ax.xaxis.label] + ax.get_xticklabels():
            assert t.get_window_extent(r).y0 >= 0, t.get_text()          # inside the figure
    # dsc's errors are 30x nndsc's: a linear scale painted nndsc one colour; over a decade, log
    from matplotlib.colors import LogNorm

    assert isinstance(fig.axes[0].collections[0].norm, LogNorm)


@pytest.mark.parametrize("ctrls", [("nndsc",), ("dsc", "nndsc"), ("dsc", "nndsc", "nndsc-obs")])
@pytest.mark.parametrize("title", ["robustness-kc", "a sweep with a rather long name (plant.preset = turtlebot3-burger)"])
def test_a_heatmap_is_laid_out_for_its_controllers_and_its_title_fits(ctrls, title):
    r"""One panel per controller present, and everything a reader needs inside the figure:
    a one-controller heatmap is 6.5 in wide, and its title with mathtext ($|v - v_d|$,
    $k$, $c$) was never wrapped (mathtext was not), so it ran off the right edge.  Now the
    title takes as many lines as it needs, no text leaves the figure, none overlaps
    another, the legend or a panel, and the note on a shared colour scale is there only
    when there are controllers to share it."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    rows = [dict(values={"plant.k_scale": k, "plant.c_scale": c}, controller=ctrl,
                 metrics={"ss_max_abs_error_v": 0.01 * (i + 1) * k * c}, outcome="lost_tracking" if k == c == 2 else "ok")
            for i, ctrl in enumerate(ctrls) for k in (0.5, 1.0, 2.0) for c in (0.5, 1.0, 2.0)]
    fig = heatmap(rows, "plant.k_scale", "plant.c_scale", "ss_max_abs_error_v", title,
                  "overrides: controller.type=[nndsc], plant.k_scale=[0.5,1,2], plant.c_scale=[0.5,1,2]")
    assert list(_panels(fig)) == list(ctrls)
    FigureCanvasAgg(fig).draw()
    r = fig.canvas.get_renderer()
    W, H = fig.bbox.width, fig.bbox.height
    texts = [t for t in fig.texts if t.get_text()]
    boxes = [t.get_window_extent(r) for t in texts] + [lg.get_window_extent(r) for lg in fig.legends]
    for b in boxes:
        assert 0 <= b.x0 and b.x1 <= W + 0.5 and 0 <= b.y0 and b.y1 <= H + 0.5, (b, W, H)
    panels = [ax.get_window_extent(r) for ax in fig.axes]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:] + panels:
            assert a.y1 <= b.y0 + 0.5 or b.y1 <= a.y0 + 0.5 or a.x1 <= b.x0 + 0.5 or b.x1 <= a.x0 + 0.5, (a, b)
    shared = any("one colour scale for all controllers" in t.get_text() for t in texts)
    assert shared == (len(ctrls) > 1)
