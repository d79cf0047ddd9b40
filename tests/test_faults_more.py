"""Faults found by an independent pass over the tool (cases not in the first matrices):
each asserts the exit code, the message naming the problem, no traceback, and no folder."""
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from wmrctl.cli import app

ROOT = Path(__file__).resolve().parent.parent
DSC = str(ROOT / "configs" / "paper" / "nominal-dsc.yaml")
SHORT = ["simulation.duration=1", "metrics.steady_state_start=0.5"]
runner = CliRunner()

TUNE_BAD = """kind: tune
name: t-bad
base: {controller: {type: nndsc}, simulation: {duration: 1}, metrics: {steady_state_start: 0.5}}
params:
  PARAM
objective: {terms: {ss_max_abs_error_phi: 1}}
search: {generations: 1, population: 5}
"""

CASES = {
    # a sample interval longer than the run, or no sample in the steady-state window: metrics of nothing
    "sample-interval-longer-than-run": (["simulate", DSC, *SHORT, "output.sample_interval=2"], 2,
                                        "is longer than the run (simulation.duration = 1): there would be one sample only"),
    "no-sample-in-steady-window": (["simulate", DSC, *SHORT, "output.sample_interval=0.7",
                                    "metrics.steady_state_start=0.8"], 2, "the steady-state window would hold no sample"),
    "compare-no-sample-in-window": (["compare", "dsc", "nndsc", *SHORT, "output.sample_interval=2"], 2,
                                    "is longer than the run"),
    "sweep-no-sample-in-window": (["sweep", DSC, "--axis", "controller.k1=[5,10]", "--set", "simulation.duration=1",
                                   "--set", "metrics.steady_state_start=0.5", "--set", "output.sample_interval=2"], 2,
                                  "is longer than the run"),
    # YAML 1.1 base-60 numbers are strings now (1:20 was read as 80)
    "base-60-number": (["simulate", "{d}/b60.yaml"], 2, "controller.k1"),
    # compare files that would overwrite their own run files, or run nothing
    "compare-duplicate-controllers": (["compare", "--config", "{d}/dup.yaml"], 2, "dsc listed more than once"),
    "compare-no-controllers": (["compare", "--config", "{d}/none.yaml"], 2, "give at least one controller"),
    "compare-labels-same-files": (["compare", "--config", "{d}/slug.yaml"], 2, "name the same files"),
    # searched fields that no candidate could ever take
    "tune-unknown-field": (["tune", "{d}/t1.yaml"], 2, "params.controller.kk1: not a field of the scenario"),
    "tune-not-a-number": (["tune", "{d}/t2.yaml"], 2, "params.controller.type: the field holds 'nndsc', not a number"),
    "tune-beyond-schema": (["tune", "{d}/t3.yaml"], 2, "params.controller.k1: 1e+09 is outside what the schema accepts"),
    "tune-integer-field": (["tune", "{d}/t4.yaml"], 2, "a whole-number field; add integer: true"),
    "falsify-ge-above-le": (["falsify", "{d}/f1.yaml"], 2, "ge (1) above le (0.1) can never hold"),
    "falsify-nothing-to-violate": (["falsify", "{d}/f2.yaml"], 2, "there is nothing to violate"),
}

FILES = {
    "b60.yaml": "controller: {type: dsc, k1: 1:20}\nsimulation: {duration: 1}\nmetrics: {steady_state_start: 0.5}\n",
    "dup.yaml": "controllers: [dsc, dsc]\n",
    "none.yaml": "controllers: []\n",
    "slug.yaml": "controllers: [dsc]\nvariants:\n  - {label: 'k x2', set: {plant.k_scale: 2}}\n"
                 "  - {label: 'k x2 ', set: {plant.k_scale: 3}}\n",
    "t1.yaml": TUNE_BAD.replace("PARAM", "controller.kk1: {low: 1, high: 5}"),
    "t2.yaml": TUNE_BAD.replace("PARAM", "controller.type: {low: 1, high: 5}"),
    "t3.yaml": TUNE_BAD.replace("PARAM", "controller.k1: {low: 1, high: 1.0e+9}"),
    "t4.yaml": TUNE_BAD.replace("PARAM", "controller.rbf.nodes: {low: 3, high: 9}"),
    "f1.yaml": "kind: falsify\nbase: {controller: {type: dsc}}\nparams: {plant.k_scale: {low: 0.5, high: 2}}\n"
               "requirement: {bounds: [{metric: ss_max_abs_error_phi, ge: 1, le: 0.1}]}\n",
    "f2.yaml": "kind: falsify\nbase: {controller: {type: dsc}}\nparams: {plant.k_scale: {low: 0.5, high: 2}}\n"
               "requirement: {outcome_ok: false}\n",
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_refused_with_its_reason_and_no_folder(tmp_path, case):
    argv, code, fragment = CASES[case]
    for name, text in FILES.items():
        (tmp_path / name).write_text(text)
    out = tmp_path / "results"
    args = [a.replace("{d}", str(tmp_path)) for a in argv] + ["-o", str(out)]
    res = runner.invoke(app, args, env={"COLUMNS": "250"})
    assert res.exit_code == code, res.output
    assert "Traceback" not in res.output and not (res.exception and not isinstance(res.exception, SystemExit)), res.output
    assert fragment in res.output, res.output
    assert not out.exists() or list(out.iterdir()) == []


def _simulated(tmp_path) -> Path:
    res = runner.invoke(app, ["simulate", DSC, *SHORT, "-o", str(tmp_path), "--no-plots"])
    assert res.exit_code == 0, res.output
    (folder,) = tmp_path.iterdir()
    return folder


def test_plot_of_a_cut_time_series_names_the_file(tmp_path):
    folder = _simulated(tmp_path / "r")
    ts = folder / "timeseries.csv"
    ts.write_bytes(ts.read_bytes()[:100])
    res = runner.invoke(app, ["plot", str(folder), "-o", str(tmp_path / "p")])
    assert res.exit_code == 2 and "timeseries.csv" in res.output and "Traceback" not in res.output
    assert not (tmp_path / "p").exists()


def test_plot_of_an_unknown_signal_lists_the_signals(tmp_path):
    folder = _simulated(tmp_path / "r")
    res = runner.invoke(app, ["plot", str(folder), "--signals", "bogus", "-o", str(tmp_path / "p")], env={"COLUMNS": "250"})
    assert res.exit_code == 2 and "bogus not in these runs" in res.output
    assert not (tmp_path / "p").exists()


def test_plot_of_a_sweep_without_time_series_says_why(tmp_path):
    res = runner.invoke(app, ["sweep", DSC, "--axis", "controller.k1=[5,10]", "--set", SHORT[0], "--set", SHORT[1],
                              "-o", str(tmp_path / "r"), "--jobs", "1", "--no-plots"])
    assert res.exit_code == 0, res.output
    (folder,) = (tmp_path / "r").iterdir()
    res = runner.invoke(app, ["plot", str(folder), "-o", str(tmp_path / "p")])
    assert res.exit_code == 2 and "--save-timeseries" in res.output


def test_runs_lists_the_good_folders_beside_a_broken_one(tmp_path):
    folder = _simulated(tmp_path / "r")
    broken = tmp_path / "r" / "20261213-000000-broken"
    broken.mkdir()
    (broken / "manifest.json").write_text("")
    res = runner.invoke(app, ["runs", str(tmp_path / "r"), "--json"])
    assert res.exit_code == 0
    out = res.stdout if hasattr(res, "stdout") else res.output
    listed = json.loads(out[out.index("["):])
    assert [r["folder"] for r in listed] == [str(folder)]


def test_check_with_an_expect_label_that_names_no_run_is_an_error_and_update_keeps_the_file(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(Path(DSC).read_text().replace("    nominal-dsc:", "    nominal-dscX:"))
    before = cfg.read_bytes()
    res = runner.invoke(app, ["check", str(cfg)], env={"COLUMNS": "250"})
    assert res.exit_code == 1 and "name no run of this config" in res.output and "drift in" not in res.output
    runner.invoke(app, ["check", str(cfg), "--update"])
    assert cfg.read_bytes() == before


def test_expect_with_an_unknown_metric_is_a_config_error(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("controller: {type: dsc}\nexpect: {values: {scenario: {nonsense_metric: 0.1}}}\n")
    res = runner.invoke(app, ["validate", str(cfg)], env={"COLUMNS": "250"})
    assert res.exit_code == 2 and "unknown metric(s) nonsense_metric" in res.output
