"""Scales and notes of figures with a run that is not ok (wmrctl.outputs.report.figures): the
part of a run before it blew up stays readable, a window the run never reached says so,
and a panel carries each run's note once."""
import numpy as np
import pytest

from wmrctl.outputs.report.figures import extra, paper
from wmrctl.outputs.report.figures.sets import Series

T_OUT = 3.3


def _blowup(kind: str, t_end: float = T_OUT, growth: float = 30.0) -> Series:
    r"""A run that tracks phi_d = sin(t) (error 0.2 e^{-5t}), then blows up as
    e^{growth (t - 0.9 t_end)} from 90 % of its length until ``t_end`` (``kind``: the
    outcome), and has no samples after it."""
    t = np.arange(0.0, t_end + 1e-9, 1e-3)
    blow = np.where(t > 0.9 * t_end, np.expm1(growth * (t - 0.9 * t_end)), 0.0)
    phi_ref = np.sin(t)
    phi = phi_ref + 0.2 * np.exp(-5 * t) + blow
    v_ref = np.ones_like(t)
    u = 0.5 * np.sin(t) + blow
    ts = {"t": t, "phi": phi, "phi_ref": phi_ref, "v": v_ref - 0.8 * np.exp(-8 * t) + blow, "v_ref": v_ref,
          "u_r": u, "u_l": -u, "k_hat": 2.0 * np.exp(-t) - 1e-3 * blow}
    return Series(label="blown", controller="nndsc", ts=ts, outcome=kind, outcome_t=t_end)


def _full_run_axes(fig):
    return [ax for ax in fig.axes if ax.get_xlim()[0] <= 0.0 and ax.get_xlim()[1] >= T_OUT * 0.99]


@pytest.mark.parametrize("kind", ["diverged", "lost_tracking"])
@pytest.mark.parametrize("growth", [30.0, 60.0, 12.0])
def test_a_blow_up_does_not_flatten_what_came_before_it(kind, growth):
    """Before the blow-up (90 % of the run) phi moves over [-0.2, 1.2] rad and u over
    +-0.5 V; its tail reaches e^{growth * 0.33} - 1 (> 50).  Tukey's far-out fences of the
    run's own samples cut the tail, so the full-run panels span at most 10x what came
    before (it was 2-98 % of the samples: thousands), and still hold all of it."""
    s = _blowup(kind, growth=growth)
    pre = s.ts["t"] <= 0.9 * T_OUT
    figs = [paper.tracking([s], "phi", "phi_ref", "t", error_panel=True), paper.tracking([s], "v", "v_ref", "t"),
            paper.error([s], "phi", "phi_ref", "t"), extra.inputs([s], "t", ss_start=1.0)]
    for fig in figs:
        for ax in _full_run_axes(fig):
            lo, hi = ax.get_ylim()
            ys = [ln.get_ydata() for ln in ax.get_lines() if str(ln.get_gid()).startswith("run:")]
            assert ys, ax.get_ylabel()
            y = np.asarray(ys[0], float)
            before = y[: pre.sum()] if y.size == s.ts["t"].size else y
            span = np.ptp(before)
            assert hi - lo <= 10 * span, (ax.get_ylabel(), lo, hi, span)
            assert lo <= before.min() and before.max() <= hi, ax.get_ylabel()


def _notes(ax):
    return [t.get_text().replace("\n", " ") for t in ax.texts if t.get_gid() == "outcome-note"]


@pytest.mark.parametrize("draw", ["error", "inputs"])
def test_a_window_the_run_never_reached_says_why_it_is_empty(draw):
    """The run ended at 3.3 s: its steady-state panel (t >= 5 s) has no curve, and says the
    run ended before it instead of showing an empty axis; the axis runs forward."""
    s = _blowup("diverged")
    fig = (paper.error([s], "phi", "phi_ref", "t", ss_start=5.0) if draw == "error"
           else extra.inputs([s], "t", ss_start=5.0))
    steady = [ax for ax in fig.axes if ax.get_xlim()[0] == 5.0]
    assert steady
    for ax in steady:
        lo, hi = ax.get_xlim()
        assert hi > lo
        assert _notes(ax) == ["blown: diverged at t = 3.3 s: no data after it"]


def test_a_panel_with_two_curves_of_one_run_notes_it_once():
    """The weight-norm panel draws both norms of each run: one note per run, not per curve."""
    s = _blowup("diverged")
    s.ts["theta1_norm"] = np.linspace(0, 7, s.ts["t"].size)
    s.ts["theta2_norm"] = np.linspace(0, 3, s.ts["t"].size)
    fig = extra.k_hat([s], "t")
    assert [len(_notes(ax)) for ax in fig.axes] == [1, 1]
    two = _blowup("lost_tracking")
    two.label = "other"
    two.ts = dict(s.ts)
    fig = extra.k_hat([s, two], "t")
    assert [len(_notes(ax)) for ax in fig.axes] == [2, 2]


@pytest.mark.parametrize("n, width, ncol", [(3, 9, 1), (4, 12, None), (6, 12, None), (2, 6, 1), (3, 14, None)])
def test_a_legend_too_long_for_one_row_takes_rows_above_the_panels_when_they_fit(n, width, ncol):
    """Entries too long for one row used to send the legend to the side, squeezing the
    panels to a third of the figure (Monte Carlo ECDFs, Fig. 8).  When their rows fit in
    the strip under the titles, they go there: the panels keep their width, and the
    legend overlaps neither the titles nor the panels (drawn extents)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from wmrctl.outputs.report.figures.layout import legend_above, titles
    from wmrctl.outputs.report.figures.layout import new_figure

    fig, axes = new_figure(width, 4.6, 1, 1, top=0.76, left=0.10, right=0.97)
    right = axes[0, 0].get_position().x1
    for i in range(n):
        axes[0, 0].plot([0, 1], [0, i], label=f"controller {i}: ok 25, adaptation_collapsed 25, diverged 10; ok 25")
    titles(fig, "a sweep: distribution of a metric", "a second line of notes")
    legend_above(fig, axes, y=0.855, ncol=ncol)
    assert axes[0, 0].get_position().x1 == right          # not narrowed: the legend is not at the side
    FigureCanvasAgg(fig).draw()
    r = fig.canvas.get_renderer()
    leg = fig.legends[0].get_window_extent(r)
    for box in [t.get_window_extent(r) for t in fig.texts] + [axes[0, 0].get_window_extent(r)]:
        assert leg.y1 <= box.y0 + 0.5 or leg.y0 >= box.y1 - 0.5, (leg, box)


@pytest.mark.parametrize("name", ["a run with a rather long name from a falsification worst case",
                                  "x" * 70, "short"])
def test_every_note_stays_inside_its_panel_whatever_the_run_name(name):
    """A note wider than a narrow panel (the steady-state panel, a long run name) is
    wrapped onto more lines inside it, and stacked notes still do not overlap."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    a, b = _blowup("diverged"), _blowup("lost_tracking", t_end=3.0)
    a.label, b.label = name, name + " (2)"
    b.ts = {k: v[: b.ts["t"].size] for k, v in b.ts.items()}
    fig = extra.inputs([a, b], "t", ss_start=5.0)
    FigureCanvasAgg(fig).draw()
    r = fig.canvas.get_renderer()
    for ax in fig.axes:
        frame = ax.get_window_extent(r)
        boxes = [t.get_window_extent(r) for t in ax.texts if t.get_gid() == "outcome-note"]
        assert len(boxes) == 2
        for bx in boxes:
            assert frame.x0 - 0.5 <= bx.x0 and bx.x1 <= frame.x1 + 0.5 and frame.y0 - 0.5 <= bx.y0 <= frame.y1 + 0.5
            assert bx.y1 <= frame.y1 + 0.5
        assert min(boxes[0].y1, boxes[1].y1) - max(boxes[0].y0, boxes[1].y0) <= 1 or \
            min(boxes[0].x1, boxes[1].x1) - max(boxes[0].x0, boxes[1].x0) <= 1


@pytest.mark.parametrize("n_sets", [0, 3, 6, 12])
@pytest.mark.slow
def test_the_legend_never_covers_a_second_title_line_however_long(n_sets):
    """Several --set overrides make the second title line two or three lines long: the
    one-row legend at its fixed height covered them (Fig. 9, k_hat).  It moves into what
    is free between the titles and the panels, or aside when nothing is."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    s = _blowup("ok")
    s.outcome, s.outcome_t = "ok", None
    s.ts["d"] = np.sin(s.ts["t"])
    s.ts["d_hat"] = 0.9 * s.ts["d"]
    sub = "overrides: " + ", ".join(f"controller.gain_number_{i}={i * 1.5}" for i in range(n_sets))
    figs = [paper.disturbance(s, "t: real and observed disturbance", sub if n_sets else ""),
            paper.tracking([s], "v", "v_ref", "t: velocity", sub if n_sets else ""),
            paper.error([s], "phi", "phi_ref", "t: heading error", sub if n_sets else "", ss_start=1.0)]
    for fig in figs:
        if n_sets:
            assert any(t.get_text().replace("\n", " ").startswith(sub[:60]) for t in fig.texts)
        FigureCanvasAgg(fig).draw()
        r = fig.canvas.get_renderer()
        leg = fig.legends[0].get_window_extent(r)
        others = [t.get_window_extent(r) for t in fig.texts] + [ax.get_window_extent(r) for ax in fig.axes]
        others += [t.get_window_extent(r) for ax in fig.axes for t in ax.texts]      # panel titles
        for b in others:
            apart = leg.y1 <= b.y0 + 0.5 or leg.y0 >= b.y1 - 0.5 or leg.x1 <= b.x0 + 0.5 or leg.x0 >= b.x1 - 0.5
            assert apart, (leg, b)


@pytest.mark.parametrize("n_runs", [1, 3, 4])
def test_every_paper_layout_keeps_its_legend_above_with_one_line_of_overrides(n_runs):
    """Each fixed layout leaves room above its panels for a one-row legend under a
    one-line second title (Fig. 4's 3.9-in layout did not: its legend went aside)."""
    base = _blowup("ok")
    runs = []
    for c in ["dsc", "nndsc", "nndsc-obs", "dsc-obs"][:n_runs]:
        s = Series(label=c, controller=c, ts=dict(base.ts, d=np.sin(base.ts["t"]), d_hat=np.sin(base.ts["t"]),
                                                         x=base.ts["t"], y=np.sin(base.ts["t"]),
                                                         theta1_norm=base.ts["t"], theta2_norm=base.ts["t"]))
        runs.append(s)
    sub = "overrides: simulation.duration=10"
    figs = [paper.tracking(runs, "v", "v_ref", "c: velocity", sub), paper.tracking(runs, "phi", "phi_ref", "c", sub,
                                                                                    error_panel=True),
            paper.error(runs, "v", "v_ref", "c", sub, ss_start=1.0), paper.disturbance(runs[-1], "c", sub),
            extra.k_hat(runs, "c", sub, k_nominal=2.0), extra.inputs(runs, "c", sub, ss_start=1.0), extra.path(runs, "c", sub)]
    for fig in figs:
        gs = fig.axes[0].get_subplotspec().get_gridspec()
        assert max(ax.get_position().x1 for ax in fig.axes) == pytest.approx(0.98 if fig.get_figwidth() != 8 else 0.97)
        assert gs.right == pytest.approx(0.98 if fig.get_figwidth() != 8 else 0.97)      # no legend aside
        (leg,) = fig.legends
        assert leg.get_bbox_to_anchor().transformed(fig.transFigure.inverted()).y0 > gs.top


def _oscillating(t0: float, growth: float, omega: float, t_end: float) -> Series:
    r"""A run that tracks phi_d = sin(t) (error 0.2 e^{-5t}) until ``t0``, then blows up
    oscillating: (e^{growth (t - t0)} - 1) sin(omega t), which changes sign on every swing
    and comes back through zero (inside any fences) until ``t_end``, its outcome."""
    t = np.arange(0.0, t_end + 1e-9, 1e-3)
    blow = np.where(t > t0, np.expm1(growth * (t - t0)) * np.sin(omega * t), 0.0)
    phi_ref = np.sin(t)
    ts = {"t": t, "phi": phi_ref + 0.2 * np.exp(-5 * t) + blow, "phi_ref": phi_ref,
          "v": 1.0 - 0.8 * np.exp(-8 * t) + blow, "v_ref": np.ones_like(t), "u_r": 0.5 * np.sin(t) + blow,
          "u_l": -0.5 * np.sin(t) - blow, "k_hat": 2.0 * np.exp(-t) + 1e-3 * blow}
    return Series(label="swinging", controller="nndsc", ts=ts, outcome="diverged", outcome_t=t_end)


# (t0, growth, omega, t_end): e^t sin(20 t) after 8 s (amplitude e^2 - 1 = 6.4 at the end:
# just past the fences), faster growth, and runs that end at a zero crossing of the swing
# (20 t_end a multiple of pi: the last sample is back at the bounded part's level)
OSCILLATING = [(8.0, 1.0, 20.0, 12.0), (8.0, 3.0, 20.0, 10.0), (6.0, 4.0, 20.0, 9.5 * np.pi / 3.0),
               (5.0, 2.0, 35.0, 8.0 * np.pi / 3.5 + 1e-3)]


@pytest.mark.parametrize("t0, growth, omega, t_end", OSCILLATING)
@pytest.mark.slow
def test_an_oscillating_blow_up_does_not_widen_the_scale_and_is_marked_off_scale(t0, growth, omega, t_end):
    r"""A blow-up that changes sign on every swing comes back inside Tukey's fences at
    each zero crossing, so cutting only the last stretch outside them kept all of it (a
    +-200 rad scale for +-1 rad of tracking).  The full-run panels now span at most 10x
    what came before the blow-up (as a monotone one), hold all of it, and the run's note
    says from when its curve is off scale (after t0, before the outcome)."""
    s = _oscillating(t0, growth, omega, t_end)
    pre = s.ts["t"] <= t0
    assert np.abs(s.ts["phi"][~pre]).max() > 15 * np.ptp(s.ts["phi"][pre])     # it would flatten them
    figs = [paper.tracking([s], "phi", "phi_ref", "t", error_panel=True), paper.tracking([s], "v", "v_ref", "t"),
            paper.error([s], "phi", "phi_ref", "t"), extra.inputs([s], "t", ss_start=1.0), extra.k_hat([s], "t")]
    for fig in figs:
        for ax in [ax for ax in fig.axes if ax.get_xlim()[0] <= 0.0 and ax.get_xlim()[1] >= t_end * 0.99]:
            lo, hi = ax.get_ylim()
            (line,) = [ln for ln in ax.get_lines() if str(ln.get_gid()).startswith("run:")]
            y = np.asarray(line.get_ydata(), float)
            before = y[: pre.sum()]
            assert hi - lo <= 10 * np.ptp(before), (ax.get_ylabel(), lo, hi, np.ptp(before))
            assert lo <= before.min() and before.max() <= hi, ax.get_ylabel()
            if y.min() < lo or y.max() > hi:          # what leaves the plot is said to
                (note,) = _notes(ax)
                t_first = s.ts["t"][np.flatnonzero((y < lo) | (y > hi))[0]]     # the first sample off the plot
                assert t0 < t_first <= t_end and note.endswith(f"; off scale from t = {t_first:.3g} s"), note


@pytest.mark.parametrize("case", ["transient", "ringing", "monotone"])
def test_what_is_not_an_oscillating_blow_up_keeps_its_scale(case):
    r"""The oscillating rule cuts only swings that grow to the end: a start-up transient
    the run came back from (a swinging one), and a ringing that dies down but is still
    outside the fences at the end, keep their whole range; a monotone blow-up is cut
    where it leaves the upper fence, as it was."""
    from wmrctl.outputs.report.figures.scales import before_blow_up, blow_up_start

    t = np.arange(0.0, 10.0, 1e-3)
    if case == "transient":       # e^{-2t} sin(20t) x 30 around a bounded sin(t)
        y = np.sin(t) + 30 * np.exp(-2 * t) * np.sin(20 * t)
        assert blow_up_start(y) == t.size
    elif case == "ringing":       # bounded, then a ring of amplitude 30 dying down as e^{-(t - 8)/2}, still
        # outside the fences at the end (11 > 4.9); each swing e^{pi/40} = 1.08 times the next
        y = np.sin(t) + np.where(t > 8, 30 * np.exp(-0.5 * (t - 8)) * np.sin(20 * (t - 8)), 0.0)
        kept = before_blow_up(y)
        assert kept.min() == y.min() and kept.max() == y.max()
    else:
        y = np.sin(t) + np.where(t > 9, np.expm1(8 * (t - 9)), 0.0)
        k = blow_up_start(y)
        q1, q3 = np.percentile(y, [25, 75])
        assert 9.0 < t[k] < 9.5 and y[k - 1] <= q3 + 3 * (q3 - q1) < y[k] and np.all(np.diff(y[k:]) > 0)


def test_a_blow_up_longer_than_a_quarter_of_the_run_is_cut_too():
    r"""A sampled-data run (zero-order hold, 10 Hz) that tracks within +-50 V for 0.5 s,
    then swings x(-5) per hold until it diverges at 1.07 s: more than half of its
    samples are the blow-up, whose swings move the quartiles to about -2,100 / +600 V
    and so the fences to -10,000 / +8,700 V, which held the swings of -4,200 and +700 V.
    Applied again to what it kept, the rule finds them: the scale is the tracking part's."""
    t = np.round(np.arange(0.0, 1.07, 0.01), 2)
    hold = np.floor(t * 10 + 1e-9)                         # sample-and-hold index, 0.1 s each
    track = 45.0 * np.sin(2.0 * hold + 1.0)                # +-45 V while it tracks
    u = np.where(t < 0.5, track, 576.0 * (-5.0) ** np.maximum(hold - 5, 0))
    s = Series(label="held", controller="dsc", outcome="diverged", outcome_t=1.069,
               ts={"t": t, "u_r": u, "u_l": -u, "v": np.ones_like(t), "v_ref": np.ones_like(t)})
    q1, q3 = np.percentile(u, [25, 75])
    assert q3 + 3 * (q3 - q1) > 576.0 and q1 - 3 * (q3 - q1) < -2880.0     # the first swings are inside the fences
    fig = extra.inputs([s], "t", ss_start=5.0)
    ax = [a for a in fig.axes if a.get_xlim()[0] <= 0.0][0]
    lo, hi = ax.get_ylim()
    before = u[t < 0.5]
    assert lo <= before.min() and before.max() <= hi and hi - lo <= 2 * np.ptp(before), (lo, hi)


@pytest.mark.parametrize("amps, oks, expect", [
    ([0.047, 0.0042, 0.0012], [True] * 3, 1e-3),       # Fig. 10 under friction: DSC, NNDSC, NNDSC-obs
    ([0.0024, 0.0011], [True] * 2, None),              # Fig. 7: within a decade, linear
    ([0.008, 0.008, 1e-9], [True] * 3, None),          # Fig. 6: DSC's exact cancellation is the 0 it is
    ([500.0, 0.004, 0.0012], [False, True, True], None),   # a run that is not ok sets no scale
    ([0.01], [True], None),                             # one run
    ([0.01, 0.0], [True] * 2, None),                    # a run that is exactly 0
])
def test_a_symmetric_log_scale_only_where_a_run_would_be_squeezed_flat(amps, oks, expect):
    """Amplitudes between 0.1 % and 10 % of the largest ok one are unreadable on a linear
    scale; the threshold is the power of ten at or below the smallest of them."""
    from wmrctl.outputs.report.figures.scales import symlog_threshold

    t = np.linspace(0.0, 20.0, 401)
    arrays = [a * np.sin(t) / np.abs(np.sin(t)).max() for a in amps]
    got = symlog_threshold(arrays, oks)
    assert got == (None if expect is None else pytest.approx(expect, rel=1e-12))
