"""tune and falsify: scores from the mathematics of the objective, determinism across
workers and executors, reruns of the files they write."""
import json
import math
import shutil
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from wmrctl.cli import app
from wmrctl.outputs.analysis.objectives import PENALTY, robustness, tune_objective, violation, weighted
from wmrctl.scenario.search import FalsifyConfig, MetricBound, Objective, Requirement

ROOT = Path(__file__).resolve().parent.parent
runner = CliRunner()
SHORT = {"simulation": {"duration": 4.0}, "metrics": {"steady_state_start": 2.0}}


def req(*bounds, ok=True):
    return Requirement(bounds=[MetricBound(**b) for b in bounds], outcome_ok=ok)


def test_robustness_is_the_relative_margin_of_the_tightest_bound():
    r = req({"metric": "ss_max_abs_error_phi", "le": 0.01}, {"metric": "settling_time_v", "le": 2.0})
    m = {"ss_max_abs_error_phi": 0.004, "settling_time_v": 1.5}
    assert robustness(True, 20, 20, m, r) == pytest.approx(min((0.01 - 0.004) / 0.01, (2 - 1.5) / 2))
    m["ss_max_abs_error_phi"] = 0.015
    assert robustness(True, 20, 20, m, r) == pytest.approx(-0.5)
    assert violation(True, m, r) == pytest.approx(0.5)
    lower = req({"metric": "settling_time_v", "ge": 0.5})
    assert robustness(True, 20, 20, {"settling_time_v": 0.25}, lower) == pytest.approx(-0.5)


def test_failed_run_is_worse_the_earlier_it_failed():
    r = req({"metric": "ss_max_abs_error_phi", "le": 0.01})
    early, late = robustness(False, 2.0, 20.0, {}, r), robustness(False, 18.0, 20.0, {}, r)
    assert -2 <= early < late <= -1
    assert robustness(True, 20, 20, {"ss_max_abs_error_phi": math.nan}, r) == -1.0  # undefined = violated by 1


def test_tune_objective_normalised_max_and_penalty():
    obj = Objective(terms={"ss_max_abs_error_phi": 1.0, "ss_max_abs_error_v": 2.0}, normalise=True, aggregate="max")
    ref = [{"ss_max_abs_error_phi": 0.01, "ss_max_abs_error_v": 0.1}, {"ss_max_abs_error_phi": 0.02, "ss_max_abs_error_v": 0.1}]
    runs = [(True, {"ss_max_abs_error_phi": 0.005, "ss_max_abs_error_v": 0.1}),
            (True, {"ss_max_abs_error_phi": 0.02, "ss_max_abs_error_v": 0.05})]
    value, raw, feasible = tune_objective(runs, obj, Requirement(), ref)
    assert feasible and value == raw == pytest.approx(max(0.5 + 2.0, 1.0 + 1.0))
    assert tune_objective(ref and [(True, r) for r in ref], obj, Requirement(), ref)[0] == pytest.approx(3.0)
    bad = tune_objective([(False, runs[0][1]), runs[1]], obj, Requirement(), ref)
    assert not bad[2] and bad[0] == pytest.approx(PENALTY * 2)
    assert weighted({"a": 1.0}, {"a": 3.0}) == 3.0


def _falsify_file(tmp_path, safeguard: bool, gens=2, pop=8):
    data = {
        "kind": "falsify", "name": "f-test",
        "base": {"plant": {"preset": "pioneer-3dx"}, "controller": {"type": "nndsc", "k_projection": {"enabled": safeguard}},
                 "disturbances": [{"type": "friction"}], **SHORT},
        "requirement": {"outcome_ok": True, "bounds": [{"metric": "ss_max_abs_error_phi", "le": 0.5}]},
        "params": {"plant.k_scale": {"low": 0.5, "high": 3.0}, "disturbances.0.B": {"low": 0.0, "high": 1.6}},
        "search": {"seed": 3, "generations": gens, "population": pop},
    }
    p = tmp_path / "f.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_falsify_finds_the_printed_law_divergence_and_its_worst_case_reruns(tmp_path):
    """The printed law on the Pioneer-like preset fails (k_hat collapses; see docs/paper.md);
    the worst-case file, given to simulate, reproduces the reported violation exactly."""
    f = _falsify_file(tmp_path, safeguard=False)
    res = runner.invoke(app, ["falsify", str(f), "-o", str(tmp_path / "r"), "-j", "1", "--no-plots"])
    assert res.exit_code == 1, res.output
    assert "violated" in res.output
    (folder,) = (tmp_path / "r").iterdir()
    m = json.loads((folder / "manifest.json").read_text())
    assert m["violated"] and m["robustness"] < 0
    again = runner.invoke(app, ["simulate", str(folder / "worst-case.yaml"), "-o", str(tmp_path / "s"), "--no-plots"])
    (sim,) = (tmp_path / "s").iterdir()
    row = list(__import__("csv").DictReader(open(sim / "metrics.csv")))[0]
    assert again.exit_code == (0 if row["outcome"] == "ok" else 1)
    t_event = float(row["outcome_t"]) if row["outcome"] != "ok" else float(row["t_end"])
    rerun = robustness(row["outcome"] == "ok", t_event, 4.0,
                       {"ss_max_abs_error_phi": float(row["ss_max_abs_error_phi"] or "nan")}, req(
                           {"metric": "ss_max_abs_error_phi", "le": 0.5}))
    assert rerun == m["robustness"], again.output
    # the verdict names the worst case's outcome and time as the rerun measured them
    if row["outcome"] != "ok":
        verdict = (folder / "verdict.txt").read_text()
        assert f"the run is {row['outcome']} at t = {float(row['outcome_t']):.4g} s" in verdict and "rerun" not in verdict


@pytest.mark.slow
def test_falsify_under_the_safeguard_reports_none_found(tmp_path):
    f = _falsify_file(tmp_path, safeguard=True)
    res = runner.invoke(app, ["falsify", str(f), "-o", str(tmp_path / "r"), "-j", "1"])  # with its figures
    assert res.exit_code == 0, res.output
    assert "no violation found in" in res.output and "not a proof" in res.output
    (folder,) = (tmp_path / "r").iterdir()
    assert (folder / "robustness.png").is_file() and (folder / "worst-case" / "fig4_velocity.png").is_file()
    # the folder is a past run like any other: listed by its command, read back
    listed = json.loads(runner.invoke(app, ["runs", str(tmp_path / "r"), "--json", "--command", "falsify"]).output)
    assert [r["command"] for r in listed] == ["falsify"]
    import wmrctl

    back = wmrctl.open_run(folder)
    assert back.command == "falsify" and [r.label for r in back] == ["worst-case"]


def _tune_file(tmp_path, gens=2, pop=8):
    data = {
        "kind": "tune", "name": "t-test",
        "base": {"controller": {"type": "nndsc-obs"}, "disturbances": [{"type": "friction"}], **SHORT},
        "scenarios": [{"label": "nominal"}, {"label": "kc2", "set": {"plant.k_scale": 2.0, "plant.c_scale": 2.0}}],
        "params": {"controller.k1": {"low": 2, "high": 60, "scale": "log"}, "controller.k3": {"low": 2, "high": 60, "scale": "log"}},
        "objective": {"terms": {"ss_max_abs_error_phi": 1.0, "ss_max_abs_error_v": 1.0}},
        "constraints": {"bounds": [{"metric": "max_abs_u_r", "le": 12}, {"metric": "max_abs_u_l", "le": 12}]},
        "search": {"seed": 5, "generations": gens, "population": pop},
    }
    p = tmp_path / "t.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


@pytest.mark.slow
def test_tune_without_a_feasible_candidate_does_not_call_it_best(tmp_path):
    """A voltage bound no candidate can meet (0.01 V): exit 1, and the printed gains are
    named the least infeasible, not the best."""
    f = _tune_file(tmp_path, gens=1, pop=5)
    res = runner.invoke(app, ["tune", str(f), "-o", str(tmp_path / "r"), "--no-plots",
                              "--set", "constraints.bounds.0.le=0.01"])
    assert res.exit_code == 1, res.output
    assert "no feasible candidate; the least infeasible: controller.k1 = " in res.output
    assert "\nbest: " not in res.output and "no candidate met the constraints" in res.output


def _tune(tmp_path, *extra):
    f = _tune_file(tmp_path)
    out = tmp_path / f"r{len(list(tmp_path.iterdir()))}"
    res = runner.invoke(app, ["tune", str(f), "-o", str(out), "--no-plots", *extra])
    assert res.exit_code == 0, res.output
    (folder,) = out.iterdir()
    return folder


def test_tune_improves_on_the_base_and_its_best_file_reruns_exactly(tmp_path):
    folder = _tune(tmp_path, "-j", "1")
    m = json.loads((folder / "manifest.json").read_text())
    assert m["best_objective"] <= m["reference_objective"]  # the base gains are in the box's reach, not worse
    assert m["reference_objective"] == pytest.approx(2.0)  # normalised by itself: 1 + 1 on every member
    assert m["conclusion"] is None and not (folder / "conclusion.txt").exists()   # no targets: nothing to conclude
    rows = list(__import__("csv").DictReader(open(folder / "comparison.csv")))
    best_nominal = [r for r in rows if r["member"] == "nominal" and r["gains"] == "best"][0]
    res = runner.invoke(app, ["simulate", str(folder / "best-scenario.yaml"), "-o", str(tmp_path / "s"), "--no-plots"])
    assert res.exit_code == 0, res.output
    (sim,) = (tmp_path / "s").iterdir()
    got = list(__import__("csv").DictReader(open(sim / "metrics.csv")))[0]
    for k in ("ss_max_abs_error_phi", "ss_max_abs_error_v", "max_abs_u_r"):
        assert float(got[k]) == float(best_nominal[k]), k  # exactly: batched == single
    hist = (folder / "history.csv").read_text().splitlines()
    assert hist[0].startswith("generation,candidate,controller.k1,controller.k3,score")
    assert len(hist) - 1 == 3 * 8  # (generations + initial) x population
    # diff labels every row, member x base/best (was: one run "?", 3 of 4 rows dropped); runs shows the best's errors
    diffed = json.loads(runner.invoke(app, ["diff", str(folder), str(folder), "--json"]).output)
    assert {d["run"] for d in diffed["metrics"]} == {"nominal base", "nominal best", "kc2 base", "kc2 best"}
    (listed,) = json.loads(runner.invoke(app, ["runs", str(folder.parent), "--json"]).output)
    best = [r for r in rows if r["gains"] == "best"]
    assert listed["metrics"]["ss_max_abs_error_v"] == max(float(r["ss_max_abs_error_v"]) for r in best)
    res = runner.invoke(app, ["plot", str(folder), "-o", str(tmp_path / "p")])
    assert res.exit_code == 2 and "a tune folder holds no time series; draw its best gains with wmrctl simulate" in res.output


@pytest.mark.slow
def test_same_seed_same_best_with_one_and_two_workers_and_dask(tmp_path):
    bests = []
    for extra in (["-j", "1"], ["-j", "2"], ["--executor", "dask", "-j", "2"]):
        folder = _tune(tmp_path, *extra)
        bests.append(json.loads((folder / "manifest.json").read_text())["best"])
        shutil.rmtree(folder)
    assert bests[0] == bests[1] == bests[2]


def test_search_file_errors_name_the_field(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("kind: falsify\nrequirement: {bounds: [{metric: nope, le: 1}]}\nparams: {plant.k_scale: {low: 2, high: 1}}\n")
    res = runner.invoke(app, ["falsify", str(f), "-o", str(tmp_path / "r")])
    assert res.exit_code == 2
    assert "unknown metric 'nope'" in res.output and "low (2.0) must be below high (1.0)" in res.output
    assert not (tmp_path / "r").exists()
    assert FalsifyConfig.model_json_schema()["title"] == "FalsifyConfig"


def test_shipped_search_files_validate():
    for p in sorted((ROOT / "configs" / "search").glob("*.yaml")):
        res = runner.invoke(app, ["validate", str(p)])
        assert res.exit_code == 0, res.output


@pytest.mark.parametrize("reference, drawn", [(0.8, True), (4e9, False), (float("inf"), False)])
def test_convergence_draws_a_base_score_but_never_a_penalty(reference, drawn):
    """Base gains that miss the constraints score PENALTY * (1 + violation) = 4e9: drawn on
    a log axis they squashed the real convergence (0.29 to 0.5) into a flat line."""
    from wmrctl.outputs.report.search_figures import convergence_figure

    gens = [dict(generation=i + 1, best=0.5 / (i + 1), best_so_far=0.5 / (i + 1), median=0.6 / (i + 1)) for i in range(5)]
    fig = convergence_figure(gens, "objective", "t", reference=reference, log=True)
    ax = fig.axes[0]
    lines = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert bool(lines) is drawn
    assert ax.get_ylim()[1] < (reference if drawn else 1.0) * 10
    labels = [t.get_text() for t in fig.legends[0].get_texts()]     # one legend for the figure, above the axes
    assert any("infeasible" in t for t in labels) is (not drawn)


@pytest.mark.parametrize("body, says", [
    ("scenarios: [{label: a, set: {plant.k_scale: -2}}]\nparams:\n  controller.k1: {low: 1, high: 5}\n",
     "scenarios[a]: "),
    ("params:\n  controller.k9: {low: 1, high: 5}\n", "params.controller.k9: not a field of the scenario"),
    ("params:\n  controller.k1: {low: -1, high: 5}\n", "controller.k1"),
])
def test_validate_checks_a_search_files_members_and_fields_as_tune_does(tmp_path, body, says):
    """validate said ok for a tune file that tune itself refuses before starting."""
    f = tmp_path / "t.yaml"
    f.write_text("kind: tune\nname: t\nbase: {name: b}\n" + body + "objective: {terms: {ss_max_abs_error_phi: 1}}\n")
    r = runner.invoke(app, ["validate", str(f)])
    assert r.exit_code == 2 and says in r.output, r.output
    t = runner.invoke(app, ["tune", str(f), "-o", str(tmp_path / "r")])
    assert t.exit_code == 2 and not (tmp_path / "r").exists()


@pytest.mark.parametrize("gens, feasible", [
    ([dict(generation=0, best=4e9, best_so_far=4e9, median=None)], False),
    ([dict(generation=i, best=4e9 * (1 + i), best_so_far=4e9, median=5e9) for i in range(4)], False),
    ([dict(generation=i, best=-1.8 - 0.01 * i, best_so_far=-1.8 - 0.01 * i, median=-1.7) for i in range(4)], True),
])
def test_a_search_figure_without_a_feasible_score_says_so_on_a_fixed_layout(gens, feasible):
    """A tune whose every candidate missed the constraints drew empty axes (x from -0.04
    to 0.04) and said nothing; generations got ticks at 0.5.  Now the figure says there
    is nothing to draw and why, generations tick at whole numbers, and the layout is the
    figures' fixed one (no layout engine) with the overrides on the second title line."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from wmrctl.outputs.report.search_figures import convergence_figure

    fig = convergence_figure(gens, "objective", "tune t: convergence", reference=4e9, log=True,
                             subtitle="overrides: search.generations=3")
    assert fig.get_layout_engine() is None
    ax = fig.axes[0]
    said = [t for t in ax.texts if t.get_gid() == "nothing-drawn"]
    assert bool(said) is not feasible
    if said:
        assert "no feasible candidate" in said[0].get_text()
    FigureCanvasAgg(fig).draw()
    ticks = ax.get_xticks()
    shown = ticks[(ticks >= ax.get_xlim()[0]) & (ticks <= ax.get_xlim()[1])]
    assert len(shown) and all(float(t).is_integer() for t in shown)
    assert any(t.get_text() == "overrides: search.generations=3" for t in fig.texts)
