"""k_hat and wheel-input figures (wmrctl.outputs.report.figures.extra): the safeguard's bounds
drawn where they are (k_max named when off scale), a note that says which law ran and
never a collapse where the safeguard holds k_hat at k_min; commanded voltages beside the
applied ones where they differ (saturation), with the limits, and nothing new without."""
from pathlib import Path

import numpy as np
import pytest

from wmrctl.engine.runner import run_scenarios
from wmrctl.experiments.simulate import measure
from wmrctl.outputs.report import figures as F
from wmrctl.outputs.report.figures.sets import Series
from wmrctl.outputs.report.figures.extra import inputs, k_hat
from wmrctl.scenario.loader import load
from wmrctl.scenario.schema import Scenario

ROOT = Path(__file__).resolve().parent.parent
T = np.linspace(0.0, 30.0, 3001)
K0, KMIN = 0.1261, 0.0063


def _k_run(label, k, outcome="ok"):
    ts = {"t": T, "k_hat": k, "theta1_norm": np.zeros_like(T), "theta2_norm": np.zeros_like(T)}
    return Series(label, "nndsc", ts, outcome=outcome, outcome_t=None if outcome == "ok" else 20.0)


def _resting():
    """k_hat falling from the nominal k onto k_min, where the safeguard holds it."""
    return np.maximum(K0 * np.exp(-8 * T), KMIN)


def _texts(fig):
    return " ".join(t.get_text() for t in fig.texts)


def _legend(fig):
    return [t.get_text() for lg in fig.legends for t in lg.get_texts()]


def _hlines(fig, gid):
    return [float(ln.get_ydata()[0]) for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == gid]


def test_k_min_is_drawn_and_an_off_scale_k_max_is_named_not_drawn():
    fig = k_hat([_k_run("a", _resting())], "t", k_nominal=K0, k_bounds={"a": (KMIN, 50 * K0)})
    assert _hlines(fig, "k-bound:min") == [pytest.approx(KMIN)]
    assert _hlines(fig, "k-bound:max") == []                       # 50 x k: would flatten k_hat 50-fold
    assert fig.axes[0].get_ylim()[1] < 2 * K0
    legend = _legend(fig)
    assert any("k_{min}" in t and "0.0063" in t for t in legend)
    assert any("k_{max}" in t and "6.3" in t and "off scale" in t for t in legend)


def test_k_max_within_reach_is_drawn_as_a_line():
    fig = k_hat([_k_run("a", _resting())], "t", k_nominal=K0, k_bounds={"a": (KMIN, 1.2 * K0)})
    assert _hlines(fig, "k-bound:max") == [pytest.approx(1.2 * K0)]
    lo, hi = fig.axes[0].get_ylim()
    assert lo < KMIN and hi > 1.2 * K0                              # both bounds inside the plot
    assert not any("off scale" in t for t in _legend(fig))


def test_a_k_hat_resting_on_k_min_with_outcome_ok_is_not_called_a_collapse():
    fig = k_hat([_k_run("a", _resting())], "t", subtitle="overrides: x=1", k_nominal=K0,
                k_bounds={"a": (KMIN, 50 * K0)})
    text = _texts(fig)
    assert "collapse" not in text
    assert "holds it at $k_{min}$" in text and "keeps its gain" in text and "overrides: x=1" in text


def test_the_printed_law_keeps_its_warning_and_a_lost_run_is_not_called_fine():
    printed = k_hat([_k_run("a", K0 * np.exp(-0.05 * T))], "t", k_nominal=K0, k_bounds={"a": None})
    assert "collapses the velocity loop's gain" in _texts(printed) and "printed law" in _texts(printed)
    assert _hlines(printed, "k-bound:min") == []
    lost = k_hat([_k_run("a", _resting(), outcome="lost_tracking")], "t", k_nominal=K0,
                 k_bounds={"a": (KMIN, 50 * K0)})
    assert "holds it at" in _texts(lost) and "keeps its gain" not in _texts(lost)
    mixed = k_hat([_k_run("a", K0 * np.exp(-0.05 * T)), _k_run("b", _resting())], "t", k_nominal=K0,
                  k_bounds={"a": None, "b": (KMIN, 50 * K0)})
    assert "no safeguard (a)" in _texts(mixed) and "$k_{min}$ (b)" in _texts(mixed)


def _u_run(label, u_max=None):
    u = 8.0 * np.sin(T)
    ts = {"t": T, "u_r": u, "u_l": -u, "u_r_cmd": u.copy(), "u_l_cmd": -u.copy()}
    if u_max is not None:
        ts["u_r"], ts["u_l"] = np.clip(ts["u_r_cmd"], -u_max, u_max), np.clip(ts["u_l_cmd"], -u_max, u_max)
    return Series(label, "dsc", ts)


def _lines(fig, prefix):
    return [ln for ax in fig.axes for ln in ax.get_lines() if (ln.get_gid() or "").startswith(prefix)]


def test_saturated_inputs_show_the_commanded_voltage_and_the_limits():
    s = _u_run("sat", u_max=6.0)
    fig = inputs([s], "t", ss_start=5.0, u_limits={"sat": (-6.0, 6.0, -6.0, 6.0)})
    cmd = _lines(fig, "cmd:sat")
    assert len(cmd) == 4                                        # u_r, u_l; full run and steady part
    full = [ln for ln in cmd if len(ln.get_xdata()) == T.size]
    assert sorted(float(ln.get_ydata().max()) for ln in full) == pytest.approx([8.0, 8.0], abs=1e-3)
    np.testing.assert_array_equal(full[0].get_ydata(), s.ts["u_r_cmd"])
    np.testing.assert_array_equal(full[1].get_ydata(), s.ts["u_l_cmd"])
    (applied,) = [ln for ln in _lines(fig, "run:sat") if len(ln.get_xdata()) == T.size][:1]
    assert np.abs(applied.get_ydata()).max() == pytest.approx(6.0)
    run_colour = applied.get_color()
    assert all(ln.get_color() == run_colour and ln.get_linewidth() < applied.get_linewidth() for ln in cmd)
    assert sorted(float(ln.get_ydata()[0]) for ln in _lines(fig, "u-limit:") if ln.get_xydata().size) \
        == [-6.0] * 4 + [6.0] * 4                              # both limits in all four panels
    legend = _legend(fig)
    assert legend.count("commanded (thin dashed; applied: as the run)") == 1
    assert "voltage limits \u00b16 V" in legend


def test_unsaturated_inputs_draw_no_commanded_curve():
    fig = inputs([_u_run("free")], "t", ss_start=5.0)
    assert not _lines(fig, "cmd:") and not _lines(fig, "u-limit:")
    assert not any("commanded" in t for t in _legend(fig))


def test_the_figure_set_hands_over_the_bounds_and_limits_as_plain_numbers(tmp_path):
    yaml = tmp_path / "s.yaml"
    yaml.write_text("name: sat\ncontroller: {type: nndsc}\nactuator: {u_max: 6}\nsimulation: {duration: 0.5}\nmetrics: {steady_state_start: 0.25}\n")
    run = run_scenarios([load(yaml, Scenario, None)])[0]
    measure([run])
    jobs = {j.kind: j for j in F.standard([run], tmp_path, "sat")}
    lo, hi = run.scenario.k_bounds
    assert jobs["k_hat"].kwargs["k_bounds"] == {run.label: (lo, hi)}
    assert all(type(v) is float for v in jobs["k_hat"].kwargs["k_bounds"][run.label])
    assert jobs["inputs"].kwargs["u_limits"] == {run.label: (-6.0, 6.0, -6.0, 6.0)}
    printed = tmp_path / "p.yaml"
    printed.write_text("name: p\ncontroller: {type: nndsc, k_projection: {enabled: false}}\n"
                       "simulation: {duration: 0.5}\nmetrics: {steady_state_start: 0.25}\n")
    run = run_scenarios([load(printed, Scenario, None)])[0]
    measure([run])
    jobs = {j.kind: j for j in F.standard([run], tmp_path, "p")}
    assert jobs["k_hat"].kwargs["k_bounds"] == {run.label: None}
    assert "u_limits" not in jobs["inputs"].kwargs              # no saturation: the figure as before


def test_a_long_note_line_is_wrapped_inside_the_figure_never_inside_a_formula():
    fig = k_hat([_k_run("a", _resting()), _k_run("b with a long label", _resting())], "t",
                subtitle="overrides: " + ", ".join(f"plant.k_scale={i}" for i in range(8)), k_nominal=K0,
                k_bounds={"a": (KMIN, 50 * K0), "b with a long label": (KMIN, 50 * K0)})
    (sub,) = [t for t in fig.texts if "overrides" in t.get_text()]
    lines = sub.get_text().split("\n")
    assert len(lines) > 1
    assert all(line.count("$") % 2 == 0 for line in lines)     # each formula whole on its line
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    assert sub.get_window_extent().x1 <= fig.bbox.x1            # inside the figure
