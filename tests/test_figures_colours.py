"""A run keeps its colour and line style in every figure of its folder
(wmrctl.outputs.report.figures.sets): plant variants share a controller, so their colours come
from one slot per run for the whole folder, not from their place in each figure (Fig. 8
sorts them by scale and adds the x1 baseline; k_hat, inputs and path did not)."""
from pathlib import Path

import pytest

from wmrctl.engine.runner import run_scenarios
from wmrctl.scenario.compare import scenarios as compare_scenarios
from wmrctl.scenario.formats import load_compare
from wmrctl.experiments.simulate import measure
from wmrctl.outputs.report import figures as F
from wmrctl.outputs.report.figures import reproduce_set

PAPER = Path(__file__).resolve().parent.parent / "configs" / "paper"


def _runs(name, extra=()):
    path = PAPER / f"{name}.yaml"
    cfg = load_compare(path, ["simulation.duration=2", "metrics.steady_state_start=1", *extra])
    scs, labels = compare_scenarios(cfg, path)
    runs = run_scenarios(scs, labels)
    measure(runs)
    return runs


@pytest.fixture(scope="module")
def robustness():
    return _runs("5.2-robustness")


@pytest.fixture(scope="module")
def tracking():
    return _runs("5.1-tracking")


def _styles(jobs):
    """label -> {(colour, linestyle) of its run lines} over every figure; and per figure,
    the labels drawn."""
    seen, per_fig = {}, []
    for job in jobs:
        fig = F.figure_of(job)
        drawn = {}
        for ax in fig.axes:
            for ln in ax.get_lines():
                gid = ln.get_gid() or ""
                if gid.startswith("run:"):
                    drawn[gid[4:]] = (ln.get_color(), ln.get_linestyle())
        for lab, st in drawn.items():
            seen.setdefault(lab, set()).add(st)
        per_fig.append((job.stem.name, drawn))
    return seen, per_fig


def _check(jobs, expect_labels):
    seen, per_fig = _styles(jobs)
    assert expect_labels <= set(seen)
    for lab, st in seen.items():
        assert len(st) == 1, (lab, st)            # one colour and style in every figure
    for name, drawn in per_fig:                   # and within a figure, runs told apart
        assert len({c for c, _ in drawn.values()}) == len(drawn), name


def test_reproduce_5_2_fig8_and_k_hat_draw_each_variant_alike(robustness, tracking, tmp_path):
    done = {"5.1-tracking": (None, None, None, tracking), "5.2-robustness": (None, None, None, robustness)}
    jobs = [j for j in reproduce_set.jobs(done, tmp_path, []) if "5.2" in str(j.stem)]
    assert {j.kind for j in jobs} == {"error", "k_hat"}
    _check(jobs, {r.label for r in robustness} | {"nndsc k,c x1 (nominal)"})


def test_reproduce_5_2_k_hat_has_the_x1_baseline_of_fig8(robustness, tracking, tmp_path):
    """Fig. 8 of 5.2 carries the x1 (nominal plant) curve, 5.1's NNDSC run; its k_hat
    figure did not.  Now it does: the baseline's own k_hat, in Fig. 8's colour and line
    style for it, with the variants in the same order by scale (x0.5, x1, x2, x3)."""
    import numpy as np

    done = {"5.1-tracking": (None, None, None, tracking), "5.2-robustness": (None, None, None, robustness)}
    jobs = [j for j in reproduce_set.jobs(done, tmp_path, []) if "5.2" in str(j.stem)]
    base = next(r for r in tracking if r.label == "nndsc")
    x1 = "nndsc k,c x1 (nominal)"
    (fig8,) = [F.figure_of(j) for j in jobs if j.paper_fig == "8"]
    (kfig,) = [F.figure_of(j) for j in jobs if j.kind == "k_hat"]

    def runs_of(ax):
        return {ln.get_gid()[4:]: ln for ln in ax.get_lines() if (ln.get_gid() or "").startswith("run:")}

    in8, ink = runs_of(fig8.axes[0]), runs_of(kfig.axes[0])
    assert x1 in in8 and x1 in ink
    assert (ink[x1].get_color(), ink[x1].get_linestyle()) == (in8[x1].get_color(), in8[x1].get_linestyle())
    np.testing.assert_array_equal(ink[x1].get_ydata(), base.ts["k_hat"])
    np.testing.assert_array_equal(ink[x1].get_xdata(), base.ts["t"])
    assert list(ink) == list(in8) == ["nndsc k,c x0.5", x1, "nndsc k,c x2", "nndsc k,c x3"]


def _dashes(line) -> list:
    """The on-lengths of a line's dash pattern, in line widths ([] for a solid line)."""
    _offset, seq = line._unscaled_dash_pattern        # matplotlib keeps no public getter for it
    return list(seq or ())[0::2]


def test_the_papers_values_are_never_drawn_like_a_run(robustness, tracking, tmp_path):
    """The paper's bands and lines are dotted, in the colour of the run they belong to; a
    variant in the fourth slot was dotted too (':'), so in Fig. 8 'nndsc k,c x3' and
    'paper nndsc k,c x3' looked the same, in the plot and in the legend (and a
    dash-dot-dot paper mark would look like the third controller's dash-dot run).  Every
    run line is solid or has a dash (an on-length of 3 widths or more); every paper mark
    is dots only."""
    from wmrctl.experiments.paper_claims import CLAIMS

    done = {"5.1-tracking": (None, None, None, tracking), "5.2-robustness": (None, None, None, robustness)}
    n_marks = n_runs = 0
    for job in reproduce_set.jobs(done, tmp_path, CLAIMS):
        for ax in F.figure_of(job).axes:
            for ln in ax.get_lines():
                gid, on = ln.get_gid() or "", _dashes(ln)
                if gid.startswith("run:"):
                    n_runs += 1
                    assert not on or max(on) >= 3, (job.stem.name, gid, on)
                elif gid.startswith("paper-"):
                    n_marks += 1
                    assert on and max(on) <= 1.5, (job.stem.name, gid, on)
    assert n_marks >= 6 and n_runs >= 4          # Fig. 8's three bands (two lines each), its four runs


@pytest.mark.parametrize("order", ["as given", "reversed"])
def test_compare_of_variants_draws_each_variant_alike_in_every_figure(robustness, order, tmp_path):
    runs = list(robustness) if order == "as given" else list(reversed(robustness))
    jobs = F.compare(runs, tmp_path, "variants")
    assert any(j.kind == "error" and "fig8" in j.stem.name for j in jobs)
    _check(jobs, {r.label for r in runs})


def test_controllers_keep_their_own_colours(tracking, tmp_path):
    from wmrctl.outputs.report.figures.style import CONTROLLER_COLOURS

    seen, _ = _styles(F.compare(tracking, tmp_path, "t"))
    for r in tracking:
        ((c, _),) = seen[r.label]
        assert c == CONTROLLER_COLOURS[r.scenario.controller.type]


@pytest.mark.parametrize("which", ["tracking", "robustness"])
def test_the_overlay_of_plot_draws_each_run_as_the_other_figures_do(which, request, tmp_path):
    """``wmrctl plot --signals`` drew its overlay in matplotlib's default cycle (blue,
    orange, green, red: the controllers' and the outcome's colours) while the figures
    beside it used the project's: now one slot per run for both."""
    from wmrctl.outputs.report.figures.sets import overlay

    runs = request.getfixturevalue(which)
    jobs = F.compare(runs, tmp_path, "x")
    jobs = [j for j in jobs if j.stem.name in ("fig4_velocity", "k_hat")] + [overlay(runs, tmp_path, ["v", "k_hat"], "x")]
    _check(jobs, {r.label for r in runs})
    fig = F.figure_of(jobs[-1])
    assert [ax.get_ylabel() for ax in fig.axes] == [r"$v$ (m/s)", r"$\hat k$ (N m/V)"]


def test_an_overlay_marks_a_run_that_is_not_ok(tmp_path):
    from wmrctl.outputs.report.figures.sets import overlay

    runs = _runs("5.1-tracking")
    runs[1].outcome = "lost_tracking"
    runs[1].outcome_t = 1.5
    fig = F.figure_of(overlay(runs, tmp_path, ["v", "k_hat"], "x"))
    for ax in fig.axes:
        assert "outcome-marker" in [a.get_gid() for a in ax.get_children()]
        assert [t.get_text() for t in ax.texts if t.get_gid() == "outcome-note"] == [
            f"{runs[1].label}: lost tracking at t = 1.5 s"]


@pytest.mark.slow
def test_plot_writes_the_overlay_in_every_format_asked(tmp_path):
    from typer.testing import CliRunner

    from wmrctl.cli import app

    r = CliRunner()
    ex = str(PAPER.parent / "example.yaml")
    for k in ("1", "2"):
        res = r.invoke(app, ["simulate", ex, "simulation.duration=2", "metrics.steady_state_start=1",
                             f"plant.k_scale={k}", "-o", str(tmp_path / "runs"), "--no-plots"])
        assert res.exit_code == 0, res.output
    folders = sorted(str(p) for p in (tmp_path / "runs").iterdir())
    res = r.invoke(app, ["plot", *folders, "--signals", "v,k_hat", "--out", str(tmp_path / "o"), "--format", "png,svg"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "o" / "overlay-v-k_hat.svg").is_file() and (tmp_path / "o" / "overlay-v-k_hat.png").is_file()
