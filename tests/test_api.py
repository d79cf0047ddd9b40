"""The Python API: docs/api.md's examples run as doctests; results read back from disk
are the same doubles; nothing is written unless asked."""
import doctest
import math
from pathlib import Path

import numpy as np
import pytest

import wmrctl

ROOT = Path(__file__).resolve().parent.parent
SHORT = ["simulation.duration=2", "metrics.steady_state_start=1"]


@pytest.mark.slow
def test_docs_api_examples_run(monkeypatch):
    monkeypatch.chdir(ROOT)
    res = doctest.testfile(str(ROOT / "docs" / "api.md"), module_relative=False,
                           optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 10
    assert res.failed == 0


def test_import_is_light():
    import subprocess
    import sys

    code = "import sys, wmrctl; print(any(m in sys.modules for m in ('numba', 'scipy', 'matplotlib', 'pandas')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_simulate_writes_nothing_unless_asked(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = wmrctl.simulate(ROOT / "configs" / "example.yaml", overrides=SHORT)
    assert r.folder is None
    assert list(tmp_path.iterdir()) == []
    assert r.t[0] == 0.0 and math.isclose(r.t[-1], 2.0)


def test_dsc_settling_time_follows_the_closed_form():
    """DSC's velocity error is -0.8 exp(-k1 t) (Section 4, e_v(0) = 0.2 - 1); it enters the
    0.02 band at ln(40)/k1, and the metric reports the first sample after that."""
    for k1 in (4.0, 8.0):
        r = wmrctl.simulate(wmrctl.load_scenario(ROOT / "configs/paper/nominal-dsc.yaml", [f"controller.k1={k1}"] + SHORT))
        t_band = math.log(0.8 / 0.02) / k1
        assert t_band < r.metrics["settling_time_v"] <= t_band + 0.01 + 1e-12


def test_open_run_gives_back_the_engine_doubles(tmp_path):
    saved = wmrctl.simulate(ROOT / "configs" / "example.yaml", overrides=SHORT, save_to=tmp_path, plots=False)
    back = wmrctl.open_run(saved.folder)
    assert back.label == saved.label and back.outcome == saved.outcome
    np.testing.assert_array_equal(back.t, saved.t)
    for name, arr in saved.signals.items():
        np.testing.assert_array_equal(back.signals[name], arr, err_msg=name)
    for k, v in saved.metrics.items():
        assert (math.isnan(v) and math.isnan(back.metrics[k])) or back.metrics[k] == v, k


def test_compare_open_run_and_summary(tmp_path):
    pd = pytest.importorskip("pandas")
    cmp = wmrctl.compare(["dsc", "nndsc"], overrides=SHORT, save_to=tmp_path, plots=False)
    back = wmrctl.open_run(cmp.folder)
    assert [r.label for r in back] == ["dsc", "nndsc"]
    np.testing.assert_array_equal(back["nndsc"].signals["phi"], cmp["nndsc"].signals["phi"])
    df = cmp.summary
    assert isinstance(df, pd.DataFrame) and list(df["run"]) == ["dsc", "nndsc"]
    long = cmp.to_pandas()
    assert set(long["run"]) == {"dsc", "nndsc"} and len(long) == 2 * cmp["dsc"].t.size


def test_to_pandas_has_the_time_series_columns():
    pytest.importorskip("pandas")
    from wmrctl.physics.slots import OUT_COLUMNS

    df = wmrctl.simulate(ROOT / "configs" / "example.yaml", overrides=SHORT).to_pandas()
    assert list(df.columns) == list(OUT_COLUMNS)


def _run_lines(ax):
    return {ln.get_gid()[4:]: ln for ln in ax.get_lines() if (ln.get_gid() or "").startswith("run:")}


def test_plot_returns_a_figure_with_the_runs_own_data():
    r = wmrctl.simulate(ROOT / "configs" / "example.yaml", overrides=SHORT)
    fig = r.plot(("v", "k_hat"))
    ax_v, ax_k = fig.axes[:2]
    np.testing.assert_array_equal(_run_lines(ax_v)[r.label].get_ydata(), r.signals["v"])
    (ref,) = [ln for ln in ax_v.get_lines() if (ln.get_gid() or "").startswith("ref:")]
    np.testing.assert_array_equal(ref.get_ydata(), r.signals["v_ref"])
    np.testing.assert_array_equal(_run_lines(ax_k)[r.label].get_ydata(), r.signals["k_hat"])
    assert [ax.get_ylabel() for ax in (ax_v, ax_k)] == ["$v$ (m/s)", r"$\hat k$ (N m/V)"]


def _figure_of_the_cli(monkeypatch, argv):
    """The :class:`Figure` objects ``wmrctl plot`` draws (the PNG writer intercepted), by
    file stem."""
    from typer.testing import CliRunner

    from wmrctl.cli import app
    from wmrctl.outputs.report.figures import pool

    drawn, save = {}, pool.save

    def keep(fig, stem, formats=("png",)):
        drawn[Path(stem).name] = fig
        return save(fig, stem, formats)

    monkeypatch.setattr(pool, "save", keep)
    res = CliRunner().invoke(app, argv)
    assert res.exit_code == 0, res.output
    return drawn


def _describe(fig, labels):
    """Everything a reader sees of an overlay but its title and run names (``labels``
    maps each run name to a neutral one): axes boxes, axis labels, every line's data,
    colour and style, legend entries, notes."""
    rename = lambda text: labels.get(text, text)  # noqa: E731
    out = [tuple(np.round(fig.get_size_inches(), 9))]
    for ax in fig.axes:
        lines = [(rename(str(ln.get_gid()).split(":", 1)[-1]), str(ln.get_gid()).split(":", 1)[0], ln.get_color(),
                  ln.get_linestyle(), ln.get_linewidth(), tuple(np.asarray(ln.get_ydata(), float).round(12)))
                 for ln in ax.get_lines()]
        notes = [t.get_text() for t in ax.texts if t.get_gid() == "outcome-note"]
        out.append((tuple(np.round(ax.get_position().bounds, 9)), ax.get_ylabel(), ax.get_xlabel(),
                    tuple(np.round(ax.get_ylim(), 9)), lines, notes))
    out.append([rename(t.get_text()) for lg in fig.legends for t in lg.get_texts()])
    return out


@pytest.mark.parametrize("signals", [("v", "phi"), ("u_r", "k_hat", "d_hat")])
@pytest.mark.slow
def test_result_plot_is_the_figure_wmrctl_plot_draws(tmp_path, monkeypatch, signals):
    """The notebook and the command line draw one figure: Result.plot() used matplotlib's
    constrained layout and default colour cycle (blue for a run of the observer
    controller, whose colour is green everywhere else), with no run marks.  Now both go
    through the same overlay: axes, labels, lines, colours, styles, limits and legend
    are the same; only the title's first part and the run's name differ (the command
    names a folder's runs by scenario and overrides)."""
    saved = wmrctl.simulate(ROOT / "configs" / "example.yaml", overrides=SHORT, save_to=tmp_path / "r", plots=False)
    drawn = _figure_of_the_cli(monkeypatch, ["plot", str(saved.folder), "--signals", ",".join(signals),
                                             "--out", str(tmp_path / "o")])
    cli = drawn["overlay-" + "-".join(signals)]
    (cli_label,) = _run_lines(cli.axes[0])
    lib = wmrctl.open_run(saved.folder).plot(signals)
    assert _describe(lib, {saved.label: "run"}) == _describe(cli, {cli_label: "run"})
    assert _run_lines(lib.axes[0])[saved.label].get_color() == "#2ca02c"       # nndsc-obs, as in every figure
    assert lib.get_layout_engine() is None                                      # the fixed layout, no solver
    assert lib.texts[0].get_text() == f"{saved.label}: " + cli.texts[0].get_text().split(": ", 1)[1]


def test_results_plot_marks_a_run_that_is_not_ok_and_keeps_each_runs_colour():
    """A compare's runs in their controllers' colours, and a run that is not ok with its
    cross and its note, as in the folder's figures (the old plot drew neither)."""
    from wmrctl.outputs.report.figures.style import CONTROLLER_COLOURS
    from wmrctl.outputs.storage.result import Result, Results

    t = np.arange(0.0, 4.0 + 1e-9, 0.01)
    ok = Result("dsc", t, {"v": 1 - np.exp(-4 * t), "v_ref": np.ones_like(t)}, scenario={"controller": {"type": "dsc"}})
    lost = Result("nndsc", t, {"v": 1 + 0.1 * np.exp(t), "v_ref": np.ones_like(t)}, outcome="lost_tracking",
                  outcome_time=3.0, scenario={"controller": {"type": "nndsc"}})
    fig = Results("compare", [ok, lost], []).plot("v")
    (ax,) = fig.axes
    runs = _run_lines(ax)
    assert [runs[n].get_color() for n in ("dsc", "nndsc")] == [CONTROLLER_COLOURS["dsc"], CONTROLLER_COLOURS["nndsc"]]
    crosses = [ln for ln in ax.get_lines() if ln.get_gid() == "outcome-marker" and ln.get_marker() == "X"]
    assert len(crosses) == 1 and crosses[0].get_xdata()[0] == pytest.approx(3.0)
    assert [t.get_text() for t in ax.texts if t.get_gid() == "outcome-note"][0].startswith(
        "nndsc: lost tracking at t = 3 s")


def test_plot_draws_into_a_figure_given_and_names_an_unknown_signal():
    from matplotlib.figure import Figure

    r = wmrctl.simulate(ROOT / "configs" / "example.yaml", overrides=SHORT)
    given = Figure(figsize=(6.0, 5.0), dpi=100)
    fig = r.plot("v,phi", fig=given)
    assert fig is given and len(fig.axes) == 2 and tuple(fig.get_size_inches()) == (6.0, 5.0)
    np.testing.assert_array_equal(_run_lines(fig.axes[1])[r.label].get_ydata(), r.signals["phi"])
    assert all(0 < ax.get_position().y0 and ax.get_position().y1 < 1 for ax in fig.axes)
    with pytest.raises(ValueError, match=r"signals: vv not in these runs; they have .*\bv\b"):
        r.plot(("v", "vv"))


def test_sweep_without_a_folder_returns_rows(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = wmrctl.sweep(ROOT / "configs/sweeps/check-robustness-small.yaml")
    assert list(tmp_path.iterdir()) == []
    assert len(res.rows) > 1 and all("job" in row for row in res.rows)


def test_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError):
        wmrctl.no_such_function  # noqa: B018


DSC = str(ROOT / "configs" / "paper" / "nominal-dsc.yaml")
SWEEP = str(ROOT / "configs" / "sweeps" / "gain-tuning.yaml")
WRONG_TYPES = [
    # (call, exception, the start of its message: the argument named, what it takes)
    (lambda: wmrctl.simulate(["a.yaml"]), TypeError, "scenario: expected a Scenario, a path to a YAML file"),
    (lambda: wmrctl.simulate(None), TypeError, "scenario: expected a Scenario"),
    (lambda: wmrctl.simulate(""), ValueError, "scenario: an empty path"),
    (lambda: wmrctl.simulate(DSC, overrides="controller.k1=3"), TypeError,
     "overrides: expected a list of 'dotted.key=value' strings, got one string 'controller.k1=3'; write ['controller.k1=3']"),
    (lambda: wmrctl.simulate(DSC, overrides={"controller.k1": 3}), TypeError,
     "overrides: expected a list of 'dotted.key=value' strings, got a dict; write ['controller.k1=3']"),
    (lambda: wmrctl.simulate(DSC, overrides=[5]), TypeError, "overrides[0]: expected a string, got int 5"),
    (lambda: wmrctl.simulate(DSC, save_to=5), TypeError, "save_to: expected a path (str or pathlib.Path) or None, got int 5"),
    (lambda: wmrctl.simulate(DSC, plots="no"), TypeError, "plots: expected True or False or None, got str 'no'"),
    (lambda: wmrctl.load_scenario({"plant": {}}), TypeError, "path: expected a path (str or pathlib.Path), got dict"),
    (lambda: wmrctl.load_scenario(DSC, overrides="x=1"), TypeError, "overrides: expected a list"),
    (lambda: wmrctl.compare("dsc"), TypeError, "controllers: expected a list of controller names ('dsc', 'nndsc', ...), got one string 'dsc'"),
    (lambda: wmrctl.compare([5]), TypeError, "controllers[0]: expected a string, got int 5"),
    (lambda: wmrctl.compare({"dsc": 1}), TypeError, "controllers: expected a list of controller names ('dsc', 'nndsc', ...), got a dict"),
    (lambda: wmrctl.compare(config=5), TypeError, "config: expected a path"),
    (lambda: wmrctl.compare([]), ValueError, "controllers: an empty list; give at least one controller name, or None"),
    (lambda: wmrctl.compare(["dsc"], plots="yes"), TypeError, "plots: expected True or False, got str 'yes'"),
    (lambda: wmrctl.sweep({"axes": {}}), TypeError, "config: expected a path (str or pathlib.Path), got dict"),
    (lambda: wmrctl.sweep(SWEEP, axes="controller.k1=[1]"), TypeError, "axes: expected a list of 'key=values' strings, got one string"),
    (lambda: wmrctl.sweep(SWEEP, jobs=0), ValueError, "jobs: expected at least 1 worker process, got 0"),
    (lambda: wmrctl.sweep(SWEEP, jobs="2"), TypeError, "jobs: expected a whole number of worker processes, got str '2'"),
    (lambda: wmrctl.sweep(SWEEP, jobs=True), TypeError, "jobs: expected a whole number of worker processes, got bool True"),
    (lambda: wmrctl.sweep(SWEEP, save_timeseries="no"), TypeError, "save_timeseries: expected True or False, got str 'no'"),
    (lambda: wmrctl.open_run(5), TypeError, "folder: expected a path (str or pathlib.Path), got int 5"),
    (lambda: wmrctl.find_runs(5), TypeError, "results_dir: expected a path"),
    (lambda: wmrctl.find_runs(ROOT, outcome=5), TypeError, "outcome: expected a string or None, got int 5"),
    (lambda: wmrctl.find_runs(ROOT, outcome="OK"), ValueError, "outcome 'OK': not an outcome; choose from ok, diverged"),
    (lambda: wmrctl.find_runs(ROOT, command="simulat"), ValueError,
     "command 'simulat': not a command that writes results folders; choose from simulate, compare"),
]


@pytest.mark.parametrize("call, exc, message", WRONG_TYPES, ids=[m.split(":")[0] + "-" + str(i) for i, (_, _, m) in enumerate(WRONG_TYPES)])
def test_an_argument_of_the_wrong_type_is_named(call, exc, message, tmp_path, monkeypatch):
    """Wrong types are refused before anything runs, naming the argument (was: a
    ``TypeError`` from pathlib, ``AttributeError: 'int' object has no attribute 'lower'``,
    overrides iterated letter by letter ("--set 'c': expected dotted.key=value"), ``plots='no'``
    taken as true, ``jobs='2'`` failing inside the executor, ``find_runs(command='simulat')``
    an empty list).  Reliability row 193."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(exc) as info:
        call()
    assert str(info.value).startswith(message), str(info.value)
    assert list(tmp_path.iterdir()) == []


def test_find_runs_skips_a_damaged_folder_with_a_warning(tmp_path):
    """As ``wmrctl runs`` does: the readable folders are listed, the damaged one named."""
    good = wmrctl.simulate(DSC, overrides=SHORT, save_to=tmp_path, plots=False).folder
    bad = tmp_path / "20000101-000000-bad"
    bad.mkdir()
    (bad / "manifest.json").write_text('{"kind": 5}\n')
    with pytest.warns(UserWarning, match=r"skipped: .*20000101-000000-bad/manifest\.json:1: kind: expected text, got 5"):
        found = wmrctl.find_runs(tmp_path)
    assert [r.folder for r in found] == [good]


@pytest.mark.parametrize("field, value, message", [
    ("k1", -5, "<input>: controller.k1: Input should be greater than 0 (got -5"),
    ("k1", "abc", "<input>: controller.k1: Input should be a valid number (got 'abc')"),
])
def test_a_loaded_scenario_changed_by_assignment_is_validated_again(field, value, message):
    """docs/api.md changes a loaded scenario by assigning its fields, which pydantic does
    not check: ``k1 = -5`` ran (and diverged), ``k1 = 'abc'`` failed inside the packing
    with ``could not convert string to float``.  Reliability row 195."""
    from wmrctl.scenario.loader import ConfigError

    sc = wmrctl.load_scenario(DSC)
    setattr(sc.controller, field, value)
    with pytest.raises(ConfigError) as info:
        wmrctl.simulate(sc)
    assert str(info.value).startswith(message), str(info.value)


def test_a_changed_scenario_is_checked_across_fields():
    from wmrctl.scenario.loader import ConfigError

    sc = wmrctl.load_scenario(DSC)
    sc.simulation.duration = 1.0                 # before the default steady-state window starts (5 s)
    with pytest.raises(ConfigError, match=r"metrics\.steady_state_start: 5 must be before the end of the run \(simulation\.duration = 1\)"):
        wmrctl.simulate(sc)
    sc.metrics.steady_state_start = 0.5          # the same object, made consistent, runs
    assert wmrctl.simulate(sc).outcome == "ok"
