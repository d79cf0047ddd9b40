"""Figures hold what they claim: each line is its own run's data, axes carry symbols and
units, log-spaced sweeps get log axes with ticks at the grid values, one colour scale per
metric, runs that are not ok carry a marker, every format is written."""
from pathlib import Path

import numpy as np
import pytest

from wmrctl.cli import app
from wmrctl.engine.runner import run_scenarios
from wmrctl.scenario.compare import scenarios as compare_scenarios
from wmrctl.scenario.formats import load_compare
from wmrctl.experiments.simulate import measure
from wmrctl.outputs.report import figures as F
from wmrctl.outputs.report.figures.sweep import log_spaced
from wmrctl.scenario.loader import load
from wmrctl.scenario.schema import Scenario

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "configs" / "paper"


def _compare(name, duration=7):
    path = PAPER / f"{name}.yaml"
    cfg = load_compare(path, [f"simulation.duration={duration}"])
    scs, labels = compare_scenarios(cfg, path)
    runs = run_scenarios(scs, labels)
    measure(runs)  # outcomes, as the commands have them when they draw
    return cfg, runs


@pytest.fixture(scope="module")
def friction():
    return _compare("5.3-friction")


@pytest.fixture(scope="module")
def tracking():
    return _compare("5.1-tracking")


def _job(jobs, name):
    (j,) = [j for j in jobs if j.stem.name == name]
    return j


def _lines(fig, prefix):
    return {ln.get_gid().split(":", 1)[1]: ln for ax in fig.axes for ln in ax.get_lines()
            if (ln.get_gid() or "").startswith(prefix + ":")}


def test_fig9_draws_d_and_d_hat_from_the_observer_run(friction, tmp_path):
    cfg, runs = friction
    obs = next(r for r in runs if r.label == "nndsc-obs")
    dsc = next(r for r in runs if r.label == "dsc")
    # the runs' disturbances differ (friction depends on each run's heading rate), so a
    # curve taken from the wrong run cannot pass
    assert not np.allclose(obs.ts["d"], dsc.ts["d"])
    fig = F.figure_of(_job(F.compare(runs, tmp_path, cfg.name), "fig9_disturbance_observer"))
    full = lambda ln: len(ln.get_xdata()) == len(obs.ts["t"])  # noqa: E731
    (d,) = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "d:nndsc-obs" and full(ln)]
    (dh,) = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "d_hat:nndsc-obs" and full(ln)]
    (de,) = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "d_err:nndsc-obs" and full(ln)]
    np.testing.assert_array_equal(d.get_ydata(), obs.ts["d"])
    np.testing.assert_array_equal(dh.get_ydata(), obs.ts["d_hat"])
    np.testing.assert_array_equal(de.get_ydata(), obs.ts["d"] - obs.ts["d_hat"])
    np.testing.assert_array_equal(d.get_xdata(), obs.ts["t"])


def test_fig9_title_names_the_observer_run_once(friction, tmp_path):
    """A compare names the observer run beside the experiment; a single run is the
    experiment, so its name is not said twice."""
    cfg, runs = friction
    title = _job(F.compare(runs, tmp_path, cfg.name), "fig9_disturbance_observer").kwargs["title"]
    assert title.count("nndsc-obs") == 1 and title.startswith(f"{cfg.name}: ")
    obs = next(r for r in runs if r.label == "nndsc-obs")
    obs.label = "solo"
    try:
        title = _job(F.standard([obs], tmp_path, "solo"), "fig9_disturbance_observer").kwargs["title"]
    finally:
        obs.label = "nndsc-obs"
    assert title.count("solo") == 1


@pytest.mark.parametrize("exp", ["tracking", "friction"])
def test_every_run_line_is_that_runs_own_signal(exp, request, tmp_path):
    cfg, runs = request.getfixturevalue(exp)
    by = {r.label: r for r in runs}
    jobs = F.compare(runs, tmp_path, cfg.name)
    checked = 0
    for job in jobs:
        if job.kind not in ("tracking", "error", "inputs", "k_hat"):
            continue
        fig = F.figure_of(job)
        for ax in fig.axes:
            for ln in ax.get_lines():
                gid = ln.get_gid() or ""
                if not gid.startswith("run:"):
                    continue
                run = by[gid[4:]]
                t = np.asarray(ln.get_xdata())
                sel = np.isin(run.ts["t"], t)
                assert sel.sum() == t.size
                y = np.asarray(ln.get_ydata())
                col, ref = job.kwargs.get("col"), job.kwargs.get("ref")
                cands = {c: run.ts[c] for c in ("u_r", "u_l", "k_hat", col) if c in run.ts}
                if ref:
                    cands["error"] = run.ts[col] - run.ts[ref]
                match = [k for k, c in cands.items() if np.array_equal(y, c[sel], equal_nan=True)]
                assert match, (job.stem.name, gid)
                for o in runs:   # a run whose same signal differs on this window must not match
                    oy = (o.ts[col] - o.ts[ref]) if match[0] == "error" else o.ts[match[0]]
                    if o is not run and not np.array_equal(oy[sel], cands[match[0]][sel], equal_nan=True):
                        assert not np.array_equal(y, oy[sel], equal_nan=True), (job.stem.name, gid, o.label)
                checked += 1
    assert checked > 20


def test_paper_figure_numbers_and_nothing_without_content(tracking, friction, tmp_path):
    names = {j.stem.name for j in F.compare(tracking[1], tmp_path, "t")}
    assert {"fig4_velocity", "fig5_heading", "fig6_velocity_error", "fig7_heading_error"} <= names
    assert not any(n.startswith(("fig9", "fig10")) for n in names)   # no disturbance, no observer
    names = {j.stem.name for j in F.compare(friction[1], tmp_path, "f")}
    assert {"fig10_heading_error_friction", "fig9_disturbance_observer", "k_hat"} <= names
    assert "fig7_heading_error" not in names
    dsc = [r for r in friction[1] if r.label == "dsc"]
    names = {j.stem.name for j in F.compare(dsc, tmp_path, "f")}
    assert "k_hat" not in names and not any(n.startswith("fig9") for n in names)


def test_axes_carry_mathtext_symbols_and_units(friction, tmp_path):
    cfg, runs = friction
    jobs = {j.stem.name: j for j in F.compare(runs, tmp_path, cfg.name, "overrides: x=1")}
    fig = F.figure_of(jobs["fig5_heading"])
    ylabels = [ax.get_ylabel() for ax in fig.axes]
    assert r"$\varphi$ (rad)" in ylabels and any(r"$\varphi_d$" in y and "(rad)" in y for y in ylabels)
    assert r"$\hat d$" in " ".join(ln.get_label() for ax in F.figure_of(jobs["fig9_disturbance_observer"]).axes
                                   for ln in ax.get_lines())
    for job in jobs.values():
        fig = F.figure_of(job)
        assert cfg.name in fig._suptitle.get_text()
        for ax in fig.axes:
            if not ax.get_lines():
                continue
            # an axis that prints tick values says what they are and in which unit
            if ax.xaxis.get_tick_params()["labelbottom"]:
                assert ax.get_xlabel().endswith(("(s)", "(m)")), (job.stem.name, ax.get_xlabel())
            else:   # a panel above another on the same time axis: the lower one shows it
                assert not ax.get_xlabel(), job.stem.name
                below = [o for o in fig.axes if o is not ax and ax.get_shared_x_axes().joined(ax, o)
                         and o.get_position().y1 <= ax.get_position().y0
                         and o.xaxis.get_tick_params()["labelbottom"] and o.get_xlabel().endswith("(s)")]
                assert below, job.stem.name
                np.testing.assert_array_equal(ax.get_xlim(), below[0].get_xlim())
            if ax.yaxis.get_tick_params()["labelleft"]:
                assert ax.get_ylabel().endswith(("(s)", "(m/s)", "(rad)", "(V)", "(m)", "(rad/s$^2$)", "(N m/V)",
                                                 "(-)")), (job.stem.name, ax.get_ylabel())
        assert any(t.get_text().startswith("overrides: x=1") for t in fig.texts), job.stem.name   # Fig. 9 too


def test_diverged_run_carries_a_marker_and_note(tmp_path):
    cfg = tmp_path / "div.yaml"
    cfg.write_text("name: div\nplant: {preset: pioneer-3dx}\ndisturbances: [{type: friction}]\n"
                   "controller: {type: nndsc, k_projection: {enabled: false}}\nsimulation: {duration: 8}\n")
    run = run_scenarios([load(cfg, Scenario, None)])[0]
    measure([run])
    assert run.outcome == "diverged"
    for job in F.standard([run], tmp_path, "div"):
        fig = F.figure_of(job)
        gids = [a.get_gid() for ax in fig.axes for a in ax.get_children()]
        assert "outcome-marker" in gids, job.stem.name
        if True:
            notes = [a for ax in fig.axes for a in ax.texts if a.get_gid() == "outcome-note"]
            assert notes and "diverged" in notes[0].get_text(), job.stem.name
    # the scale stays readable: the exploding tail does not set the limits
    fig = F.figure_of(_job(F.standard([run], tmp_path, "div"), "fig4_velocity"))
    lo, hi = fig.axes[0].get_ylim()
    assert hi - lo < 10


def test_healthy_run_has_no_outcome_marker(tracking, tmp_path):
    for job in F.compare(tracking[1], tmp_path, "t"):
        fig = F.figure_of(job)
        assert "outcome-marker" not in [a.get_gid() for ax in fig.axes for a in ax.get_children()]


def test_paper_values_are_drawn_in_reproduce_figures(tracking, friction, tmp_path):
    from wmrctl.experiments.reproduce import CLAIMS
    from wmrctl.outputs.report.figures.reproduce_set import jobs

    done = {"5.1-tracking": (None, None, None, tracking[1]), "5.3-friction": (None, None, None, friction[1])}
    js = {j.stem.name: j for j in jobs(done, tmp_path, CLAIMS)}
    fig = F.figure_of(js["fig7_heading_error"])
    ys = sorted({round(float(ln.get_ydata()[0]), 6) for ax in fig.axes for ln in ax.get_lines()
                 if ln.get_gid() == "paper-band"})
    assert ys == [-0.003, -0.0003, 0.0003, 0.003]
    fig = F.figure_of(js["fig10_heading_error_friction"])
    ys = {round(abs(float(ln.get_ydata()[0])), 6) for ax in fig.axes for ln in ax.get_lines()
          if ln.get_gid() == "paper-band"}
    assert ys == {0.0695, 0.0175, 0.0023}
    fig = F.figure_of(js["fig6_velocity_error"])
    xs = {round(float(ln.get_xdata()[0]), 6) for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "paper-line"}
    assert xs == {1.2, 2.2}


def test_fig10_steady_panel_shows_the_nn_controllers_on_a_symmetric_log_scale(friction, tracking, tmp_path):
    """Under friction DSC's steady heading error is about ten times NNDSC's and forty
    times NNDSC-obs's: on DSC's linear scale the two NN curves were one flat line.  The
    steady-state panel of Fig. 10 is symmetric-log, its linear part no wider than the
    smallest run's swing; Fig. 7 (errors within a decade) stays linear."""
    cfg, runs = friction
    fig = F.figure_of(_job(F.compare(runs, tmp_path, cfg.name), "fig10_heading_error_friction"))
    steady = fig.axes[2]
    assert steady.get_yscale() == "symlog"
    amps = {r.label: float(np.nanmax(np.abs((r.ts["phi"] - r.ts["phi_ref"])[r.ts["t"] >= r.scenario.metrics.steady_state_start])))
            for r in runs}
    assert amps["dsc"] > 10 * amps["nndsc-obs"]                       # what makes the log scale needed
    assert steady.yaxis.get_transform().linthresh <= min(amps.values())
    assert all(ax.get_yscale() == "linear" for ax in fig.axes[:2])
    cfg7, runs7 = tracking
    fig7 = F.figure_of(_job(F.compare(runs7, tmp_path / "t", cfg7.name), "fig7_heading_error"))
    assert all(ax.get_yscale() == "linear" for ax in fig7.axes)


def _table(xs, ys, ctrls=("dsc", "nndsc")):
    rows = []
    for c_i, c in enumerate(ctrls):
        for x in xs:
            for y in ys:
                m = (1 + c_i) * x * y
                out = "ok"
                if x == xs[-1] and y == ys[-1]:
                    m, out = float("nan"), "diverged"
                elif x == xs[0] and y == ys[0]:
                    m = float("nan")       # ok but never settled
                rows.append(dict(values={"plant.k_scale": x, "plant.c_scale": y}, controller=c,
                                 metrics={"settling_time_v": m}, outcome=out))
    return rows


def test_log_spacing_detection():
    assert log_spaced(np.geomspace(0.1, 10, 7)) and not log_spaced(np.linspace(0.5, 3, 6))
    assert not log_spaced([1.0, 2.0]) and log_spaced([0.01, 1.0])
    # a 1-2-5 grid (the robot sweep's controller rates) is drawn in log: its steps are far
    # more even in log (0.69, 0.69, 0.92, 0.69) than in value (50, 100, 300, 500)
    assert log_spaced([50, 100, 200, 500, 1000])
    assert not log_spaced([1, 2, 3, 4, 6]) and not log_spaced([5, 10, 15])


def test_heatmap_log_axes_grid_ticks_shared_scale_and_hatched_nan():
    from wmrctl.outputs.report.figures.sweep import heatmap

    xs, ys = list(np.geomspace(0.25, 4, 5)), [0.5, 1.0, 1.5, 2.0]
    fig = heatmap(_table(xs, ys), "plant.k_scale", "plant.c_scale", "settling_time_v")
    panels = [ax for ax in fig.axes if any((c.get_gid() or "").startswith("heatmap:") for c in ax.collections)]
    assert len(panels) == 2
    assert all(ax.get_xscale() == "log" and ax.get_yscale() == "linear" for ax in panels)
    np.testing.assert_allclose(panels[0].get_xticks(), xs)
    np.testing.assert_allclose(panels[0].get_yticks(), ys)
    norms = {(ax.collections[0].norm.vmin, ax.collections[0].norm.vmax) for ax in panels}
    assert len(norms) == 1                       # one colour scale for both controllers
    vmin, vmax = norms.pop()
    assert vmax == pytest.approx(2 * xs[-1] * ys[-2])   # the larger controller's largest finite value
    hatches = [p.get_gid() for ax in panels for p in ax.patches]
    assert hatches.count("nan:diverged") == 2 and hatches.count("nan:no value (never settled)") == 2
    assert {t.get_text() for lg in fig.legends for t in lg.get_texts()} == {"not ok: diverged", "no value (never settled)"}
    assert any(ax.get_ylabel() == "settling time of $v$ (s)" for ax in fig.axes)   # the colour bar


def test_metric_vs_axis_one_colour_per_controller_and_counts():
    from wmrctl.outputs.report.figures.style import CONTROLLER_COLOURS
    from wmrctl.outputs.report.figures.ecdf import distribution
    from wmrctl.outputs.report.figures.sweep import metric_vs_axis

    fig = metric_vs_axis(_table([1.0, 2.0, 3.0, 4.0, 5.0], [1.0]), "plant.k_scale", "settling_time_v")
    lines = {ln.get_gid(): ln for ln in fig.axes[0].get_lines()}
    assert lines["median:dsc"].get_color() == CONTROLLER_COLOURS["dsc"]
    assert lines["median:nndsc"].get_color() == CONTROLLER_COLOURS["nndsc"]
    assert fig.axes[0].get_xscale() == "linear"
    labels = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert any("diverged 1" in lab and "ok 4" in lab for lab in labels)
    fig = distribution(_table([1.0, 2.0, 3.0, 4.0], [1.0, 2.0]), "settling_time_v")
    (ln,) = [ln for ln in fig.axes[0].get_lines() if ln.get_gid() == "ecdf:dsc"]
    assert max(ln.get_ydata()) == pytest.approx(6 / 8)   # 2 of 8 jobs have no value


def test_distribution_counts_only_ok_jobs_and_marks_the_others():
    """A job that lost tracking still has a value; it must not count toward the ECDF of
    jobs that did their job, but be shown (and counted) apart."""
    from wmrctl.outputs.report.figures.ecdf import distribution

    table = _table([1.0, 2.0, 3.0, 4.0], [1.0, 2.0])
    lost = next(r for r in table if r["controller"] == "dsc" and r["values"]["plant.k_scale"] == 3.0)
    lost["outcome"] = "lost_tracking"
    fig = distribution(table, "settling_time_v")
    lines = {ln.get_gid(): ln for ln in fig.axes[0].get_lines()}
    ok_vals = sorted(r["metrics"]["settling_time_v"] for r in table if r["controller"] == "dsc"
                     and r["outcome"] == "ok" and np.isfinite(r["metrics"]["settling_time_v"]))
    np.testing.assert_array_equal(lines["ecdf:dsc"].get_xdata(), ok_vals)
    assert max(lines["ecdf:dsc"].get_ydata()) == pytest.approx(5 / 8)
    np.testing.assert_array_equal(lines["not_ok:dsc"].get_xdata(), [lost["metrics"]["settling_time_v"]])
    assert max(lines["not_ok:dsc"].get_ydata()) < 0          # below the curves, on the rug
    assert "not_ok:nndsc" not in lines                       # its not-ok job has no value
    labels = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert any(lab.startswith("dsc:") and "lost_tracking 1" in lab and "ok with a value 5" in lab for lab in labels)


@pytest.mark.slow
def test_format_svg_writes_every_figure_and_bad_format_exits_2(runner, tmp_path):
    cfg = tmp_path / "s.yaml"
    cfg.write_text((ROOT / "configs" / "example.yaml").read_text().split("# Expected")[0]
                   .replace("duration: 20", "duration: 6"))
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(tmp_path / "r"), "--format", "svg,png", "--figures", "all"])
    assert res.exit_code == 0, res.output
    (folder,) = list((tmp_path / "r").iterdir())
    svgs, pngs = sorted(p.stem for p in folder.glob("*.svg")), sorted(p.stem for p in folder.glob("*.png"))
    assert svgs == pngs and len(svgs) == 8
    assert all(p.read_text()[:200].lstrip().startswith("<?xml") for p in folder.glob("*.svg"))
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(tmp_path / "bad"), "--format", "png,gif"])
    assert res.exit_code == 2 and "gif" in res.output and not (tmp_path / "bad").exists()


def test_compare_writes_a_self_contained_html(runner, tmp_path):
    res = runner.invoke(app, ["compare", "dsc", "nndsc-obs", "--config", str(PAPER / "5.3-friction.yaml"),
                              "-o", str(tmp_path), "--set", "simulation.duration=6", "--format", "svg"])
    assert res.exit_code == 0, res.output
    (folder,) = list(tmp_path.iterdir())
    text = (folder / "report.html").read_text()
    assert "http://" not in text and "https://" not in text
    for svg in folder.glob("*.svg"):
        assert f'src="{svg.name}"' in text
    assert "Figure 9" in text and "Figure 10" in text


def test_k_hat_figure_shows_each_runs_k_hat_and_weight_norms(friction, tmp_path):
    cfg, runs = friction
    by = {r.label: r for r in runs}
    # the weights start at zero, and DSC has none (NaN, like its k_hat)
    assert by["nndsc"].ts["theta1_norm"][0] == 0.0 and by["nndsc"].ts["theta2_norm"][-1] > 0
    assert np.isnan(by["dsc"].ts["theta1_norm"]).all() and np.isnan(by["dsc"].ts["k_hat"]).all()
    fig = F.figure_of(_job(F.compare(runs, tmp_path, cfg.name), "k_hat"))
    for col in ("theta1_norm", "theta2_norm"):
        lines = _lines(fig, col)
        assert set(lines) == {"nndsc", "nndsc-obs"}
        for lab, ln in lines.items():
            np.testing.assert_array_equal(ln.get_ydata(), by[lab].ts[col])
    assert set(_lines(fig, "run")) == {"nndsc", "nndsc-obs"}


def test_random_axis_is_a_scatter_with_not_ok_jobs_on_the_edge():
    from wmrctl.outputs.report.figures.sweep import metric_vs_axis

    table = _table([0.3, 0.7, 1.9, 2.2], [1.0])   # four random draws: still one point per job
    fig = metric_vs_axis(table, "plant.k_scale", "settling_time_v", random=True)
    gids = {ln.get_gid(): ln for ln in fig.axes[0].get_lines()}
    assert "median:dsc" not in gids and "jobs:dsc" in gids
    assert len(gids["jobs:dsc"].get_xdata()) == 2       # 4 jobs: 1 diverged, 1 without a value
    assert len(gids["not-ok:dsc"].get_xdata()) == 1


def test_a_sweep_with_a_zip_axis_gets_one_heatmap_per_zipped_value(tmp_path):
    """The robot sweep zips the preset with v_d over a rate x seed grid: drawn on one
    heatmap, the two robots' cells landed on each other (only the last was visible)."""
    from wmrctl.experiments.sweep import plot_jobs
    from wmrctl.scenario.sweep import expand
    from wmrctl.scenario.sweep import load as load_sweep

    path = ROOT / "configs" / "robot" / "sweep-rates-seeds.yaml"
    cfg = load_sweep(path, [])
    jobs = expand(cfg, path, check=False)
    js = [jobs.job(i) for i in range(len(jobs))]

    class Out:                        # what the drawing reads of each job's outcome
        def __init__(self, i):
            self.metrics = {m: float(i) for m in cfg.plot_metrics}
            self.outcome = "ok"

    heat = [f for f in plot_jobs(cfg, js, [Out(i) for i in range(len(js))], tmp_path) if f.kind == "heatmap"]
    assert len(heat) == 2 * len(cfg.plot_metrics)
    for f in heat:
        presets = {r["values"]["plant.preset"] for r in f.kwargs["table"]}
        assert len(presets) == 1 and presets.pop() in f.stem.name
        cells = [(r["controller"], r["values"]["controller.rate_hz"], r["values"]["sensors.noise.seed"])
                 for r in f.kwargs["table"]]
        assert len(cells) == len(set(cells))      # one job per cell: nothing drawn over


def test_a_legend_moved_beside_the_panels_keeps_the_gaps_between_them():
    """The gap between panels holds the next panel's y tick and axis labels: when a long
    legend narrows the panels, the gap keeps its width in inches."""
    from wmrctl.outputs.report.figures.layout import legend_above
    from wmrctl.outputs.report.figures.layout import new_figure

    fig, axes = new_figure(12, 4.0, 1, 3, width_ratios=[1.6, 1, 1], wspace=0.32, left=0.07)

    def gaps():
        boxes = [ax.get_position() for ax in axes[0]]
        return [(b.x0 - a.x1) * fig.get_figwidth() for a, b in zip(boxes, boxes[1:])]

    before, right = gaps(), axes[0, 2].get_position().x1
    for i in range(20):              # more rows than the strip above the panels holds
        axes[0, 0].plot([0, 1], [0, i], label=f"a rather long legend entry number {i}")
    legend_above(fig, axes)
    assert axes[0, 2].get_position().x1 < right - 0.1      # the legend went to the right
    np.testing.assert_allclose(gaps(), before, rtol=1e-9)


def test_no_two_roles_share_a_colour():
    """Every controller colour, every colour of further runs, the reference's and the red
    of a run that is not ok are told apart: pairwise RGB distance at least 0.25 (of 1.73
    across the cube; the closest pair of matplotlib's tab10, gray and brown, is 0.26).
    Before, the sixth further run was drawn in the outcome red."""
    import itertools
    import math

    from matplotlib.colors import to_rgb

    from wmrctl.outputs.report.figures.style import CONTROLLER_COLOURS, EXTRA_COLOURS, OUTCOME_COLOUR, REF_COLOUR

    roles = {**CONTROLLER_COLOURS, **{f"run {i + 1}": c for i, c in enumerate(EXTRA_COLOURS)},
             "reference": REF_COLOUR, "not ok": OUTCOME_COLOUR}
    for (a, ca), (b, cb) in itertools.combinations(roles.items(), 2):
        assert math.dist(to_rgb(ca), to_rgb(cb)) >= 0.25, (a, b)
