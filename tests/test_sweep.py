"""Sweeps: expansion, equality with single runs, executors bit for bit, failures, dry run."""
import csv
from pathlib import Path

import pytest
import yaml

from wmrctl.cli import app
from wmrctl.scenario.axes import Rows, parse_values
from wmrctl.scenario.sweep import SweepConfig, count, expand

ROOT = Path(__file__).resolve().parent.parent

SMALL = {
    "name": "small",
    "base": {"name": "b", "controller": {"type": "nndsc-obs"}, "disturbances": [{"type": "friction"}],
             "simulation": {"duration": 4.0}, "metrics": {"steady_state_start": 2.0}},
    "axes": {"grid": {"controller.type": ["dsc", "nndsc-obs"], "plant.k_scale": "linspace(0.5, 2.0, 3)"},
             "zip": {"controller.k3": [12, 20], "controller.tau": [0.01, 0.02]}},
}


def _write(tmp_path, data, name="sweep.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


def _folders(d):
    return sorted(p for p in Path(d).iterdir() if p.is_dir()) if Path(d).exists() else []


def _summary(folder):
    with open(folder / "summary.csv") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("spec,expected", [
    ([1, 2], [1, 2]), ("linspace(0, 1, 3)", [0.0, 0.5, 1.0]), ("range(0, 10, 3)", [0, 3, 6, 9]),
    ("range(1, 2, 0.25)", [1.0, 1.25, 1.5, 1.75]), ("range(5, 0, -2)", [5, 3, 1]),
])
def test_value_specs(spec, expected):
    assert parse_values(spec) == pytest.approx(expected)


@pytest.mark.parametrize("bad", ["linspace(0, 1)", "__import__('os')", "range(0, 1, 0)", []])
def test_bad_value_specs_are_rejected(bad):
    with pytest.raises(ValueError):
        parse_values(bad, "axis")


def test_grid_times_zip_times_random_count_and_seeded_samples():
    data = {**SMALL, "axes": {**SMALL["axes"], "random": {"n": 4, "seed": 7, "params": {
        "plant.M": {"dist": "uniform", "low": 5, "high": 15},
        "plant.c": {"dist": "log-uniform", "low": 0.001, "high": 1.0},
        "plant.Iv": {"dist": "normal", "mean": 2.5, "std": 0.1}}}}}
    cfg = SweepConfig.model_validate(data)
    assert count(cfg) == 2 * 3 * 2 * 4
    rows = list(Rows(cfg))
    assert len(rows) == 48
    assert list(Rows(cfg)) == rows  # same seed, same samples
    Ms = [r["plant.M"] for r in rows]
    assert all(5 <= m <= 15 for m in Ms)
    assert all(0.001 <= r["plant.c"] <= 1.0 for r in rows)
    # zip axes stay paired
    assert {(r["controller.k3"], r["controller.tau"]) for r in rows} == {(12, 0.01), (20, 0.02)}


def test_unequal_zip_is_an_error():
    with pytest.raises(Exception, match="equal lengths"):
        SweepConfig.model_validate({**SMALL, "axes": {"zip": {"a.b": [1, 2], "c.d": [1]}}})


def test_each_row_equals_the_same_scenario_run_alone(runner, tmp_path):
    sw = _write(tmp_path, SMALL)
    res = runner.invoke(app, ["sweep", str(sw), "--jobs", "1", "-o", str(tmp_path / "s"), "--no-plots"])
    assert res.exit_code == 0, res.output
    (folder,) = _folders(tmp_path / "s")
    rows = _summary(folder)
    assert len(rows) == 12
    jobs = expand(SweepConfig.model_validate(SMALL), sw)
    for i in (0, 5, 11):
        cfg = _write(tmp_path, jobs[i].scenario.model_dump(mode="json"), f"job{i}.yaml")
        out = tmp_path / f"single{i}"
        assert runner.invoke(app, ["simulate", str(cfg), "-o", str(out), "--no-plots"]).exit_code == 0
        (single,) = _folders(out)
        with open(single / "metrics.csv") as f:
            m = next(csv.DictReader(f))
        for key in ("settling_time_v", "ss_max_abs_error_phi", "rms_error_d", "control_energy", "outcome", "outcome_t"):
            assert rows[i][key] == m[key], (i, key)


@pytest.mark.slow
def test_jobs_1_jobs_2_and_dask_give_identical_summary(runner, tmp_path):
    pytest.importorskip("distributed")
    sw = _write(tmp_path, SMALL)
    outs = []
    for extra in (["--jobs", "1"], ["--jobs", "2"], ["--executor", "dask", "--jobs", "2"]):
        d = tmp_path / "_".join(extra)
        res = runner.invoke(app, ["sweep", str(sw), "-o", str(d), "--no-plots", *extra])
        assert res.exit_code == 0, res.output
        (folder,) = _folders(d)
        outs.append((folder / "summary.csv").read_bytes())
    assert outs[0] == outs[1] == outs[2]


def test_a_diverged_job_is_reported_and_the_others_go_on(runner, tmp_path):
    data = {"name": "div", "base": {"controller": {"type": "nndsc", "k_projection": {"enabled": False}},
                                    "disturbances": [{"type": "friction"}],
                                    "simulation": {"duration": 8.0}},
            "axes": {"grid": {"plant.preset": ["lab-10kg", "pioneer-3dx"]}}}
    sw = _write(tmp_path, data)
    res = runner.invoke(app, ["sweep", str(sw), "-o", str(tmp_path / "s"), "--jobs", "1"])
    assert res.exit_code == 0, res.output
    (folder,) = _folders(tmp_path / "s")
    rows = _summary(folder)
    assert [r["outcome"] for r in rows] == ["ok", "diverged"]
    assert "t =" in rows[1]["reason"]
    assert rows[0]["ss_max_abs_error_phi"] != ""
    res = runner.invoke(app, ["sweep", str(sw), "-o", str(tmp_path / "ff"), "--jobs", "1", "--fail-fast"])
    assert res.exit_code == 1 and "job-00001" in res.output
    assert not _folders(tmp_path / "ff")


def test_dry_run_writes_nothing(runner, tmp_path):
    sw = _write(tmp_path, SMALL)
    res = runner.invoke(app, ["sweep", str(sw), "--dry-run", "-o", str(tmp_path / "s")])
    assert res.exit_code == 0, res.output
    assert "12 jobs" in res.output
    assert not (tmp_path / "s").exists()


@pytest.mark.slow
def test_save_timeseries_and_plots(runner, tmp_path):
    sw = _write(tmp_path, SMALL)
    res = runner.invoke(app, ["sweep", str(sw), "-o", str(tmp_path / "s"), "--jobs", "1", "--save-timeseries"])
    assert res.exit_code == 0, res.output
    (folder,) = _folders(tmp_path / "s")
    assert len(list((folder / "timeseries").glob("job-*.csv"))) == 12
    assert (folder / "ss_max_abs_error_phi-vs-plant.k_scale.png").exists()


def test_base_path_resolves_relative_to_the_sweep_file(tmp_path, runner):
    sub = tmp_path / "a" / "b"
    sub.mkdir(parents=True)
    (tmp_path / "a" / "base.yaml").write_text("name: base\ncontroller: {type: dsc}\nsimulation: {duration: 6}\n")
    sw = _write(sub, {"name": "rel", "base": "../base.yaml", "axes": {"grid": {"controller.k1": [2, 4]}}})
    res = runner.invoke(app, ["sweep", str(sw), "--dry-run"])
    assert res.exit_code == 0, res.output


@pytest.mark.slow
def test_shipped_sweeps_validate(runner):
    files = sorted((ROOT / "configs" / "sweeps").glob("*.yaml"))
    assert len(files) >= 3
    res = runner.invoke(app, ["validate", *map(str, files)])
    assert res.exit_code == 0, res.output


# --- counting and lazy expansion ---------------------------------------------------------

@pytest.mark.parametrize("a,b,n", [
    (0.0, 1.0, 3), (0.5, 3.0, 26), (-5.0, 5.0, 11), (1.0, 1.0, 4), (3.0, -2.0, 7), (0.1, 0.7, 1000),
    (1e-310, 3e-310, 5),  # denormal step: numpy's own path (gh-5437)
    (-1e300, 1e300, 9), (0.0, 1.0, 1), (2.5, 7.5, 1),
])
def test_lazy_linspace_is_numpy_linspace_bit_for_bit(a, b, n):
    import numpy as np

    lazy = parse_values(f"linspace({a!r}, {b!r}, {n})")
    assert len(lazy) == n
    assert [v.hex() for v in lazy] == [float(v).hex() for v in np.linspace(a, b, n)]
    assert lazy[-1] == lazy[n - 1] and lazy[1:3] == list(lazy)[1:3]


@pytest.mark.parametrize("spec", ["range(0, 10, 3)", "range(1, 2, 0.25)", "range(5, 0, -2)", "range(0.1, 0.95, 0.1)", "range(0, 7)"])
def test_lazy_range_is_the_list_it_replaced(spec):
    import math
    import re

    m = re.match(r"range\(([^,]+), ([^,)]+)(?:, ([^)]+))?\)", spec)
    start, stop, step = float(m[1]), float(m[2]), float(m[3] or 1)
    n = int(math.ceil((stop - start) / step - 1e-9))
    expected = [start + i * step for i in range(n)]
    if start.is_integer() and step.is_integer():
        expected = [int(v) for v in expected]
    got = list(parse_values(spec))
    assert got == expected and [type(v) for v in got] == [type(v) for v in expected]


def test_count_of_a_huge_grid_builds_nothing():
    import tracemalloc

    cfg = SweepConfig.model_validate({"name": "h", "axes": {"grid": {
        "plant.k_scale": "linspace(0.5, 3, 1000000)", "plant.c_scale": "linspace(0.5, 3, 1000000)",
        "controller.k1": "range(1, 1000001)"}}})
    tracemalloc.start()
    n = count(cfg)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert n == 10**18
    assert peak < 1_000_000  # bytes: one million values as floats alone would be 24 MB


def test_rows_by_index_follow_the_nested_loops():
    import itertools

    data = {**SMALL, "axes": {**SMALL["axes"], "random": {"n": 3, "seed": 1, "params": {
        "plant.M": {"dist": "normal", "mean": 10, "std": 1}}}}}
    cfg = SweepConfig.model_validate(data)
    rows = list(Rows(cfg))
    grid = list(itertools.product(["dsc", "nndsc-obs"], [0.5, 1.25, 2.0]))
    zipped = [(12, 0.01), (20, 0.02)]
    expected = [(g, z, r) for g in grid for z in zipped for r in range(3)]
    assert len(rows) == len(expected) == count(cfg)
    for row, (g, z, r) in zip(rows, expected):
        assert (row["controller.type"], row["plant.k_scale"]) == g
        assert (row["controller.k3"], row["controller.tau"]) == z
        assert row["plant.M"] == rows[r]["plant.M"]  # the r-th sample, the same for every grid point


def test_windowed_run_gives_the_same_summary_bytes(runner, tmp_path, monkeypatch):
    """Expanding, packing and running 5 jobs at a time changes nothing in summary.csv."""
    import wmrctl.experiments.sweep as S
    import wmrctl.scenario.limits as limits

    sw = _write(tmp_path, SMALL)
    outs = []
    for window in (limits.EXPAND_WINDOW, 5):
        monkeypatch.setattr(S, "EXPAND_WINDOW", window)
        monkeypatch.setattr(limits, "EXPAND_WINDOW", window)
        d = tmp_path / f"w{window}"
        res = runner.invoke(app, ["sweep", str(sw), "--jobs", "1", "-o", str(d), "--no-plots"])
        assert res.exit_code == 0, res.output
        (folder,) = _folders(d)
        outs.append((folder / "summary.csv").read_bytes())
    assert outs[0] == outs[1]


def test_a_large_sweep_is_not_kept_in_memory():
    from wmrctl.scenario import limits
    from wmrctl.scenario.sweep import Jobs

    cfg = SweepConfig.model_validate({"name": "l", "axes": {"grid": {"plant.k_scale": f"linspace(0.5, 3, {limits.EXPAND_WINDOW + 1})"}}})
    jobs = expand(cfg, check=False)
    assert isinstance(jobs, Jobs) and len(jobs) == limits.EXPAND_WINDOW + 1 and jobs._kept is None
    assert jobs[0] is not jobs[0]  # made on demand
    assert jobs[-1].job_id == "job-04096" and jobs[-1].values["plant.k_scale"] == 3.0


@pytest.mark.parametrize("requested,n,cpus,expected,note", [
    (8, 3, 4, 3, "--jobs 8 lowered to 3 (3 jobs)"), (8, 100, 2, 2, "--jobs 8 lowered to 2 (2 CPUs)"),
    (2, 100, 4, 2, None), (4, 1, 1, 1, "--jobs 4 lowered to 1 (1 job)"),
])
def test_jobs_are_capped_at_the_job_and_cpu_count(monkeypatch, requested, n, cpus, expected, note):
    import os

    from wmrctl.engine.executor import capped_workers

    monkeypatch.setattr(os, "cpu_count", lambda: cpus)
    assert capped_workers(requested, n) == (expected, note)


def test_a_scenario_file_is_swept_directly_with_axis_and_a_time_estimate(runner, tmp_path):
    """Hydra-style multirun: the scenario is the base, --axis gives the axes."""
    res = runner.invoke(app, ["sweep", str(ROOT / "configs" / "example.yaml"), "--axis", "controller.k1=[5,10,20]",
                              "--dry-run"], env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    assert "3 jobs" in res.output and "estimated engine time" in res.output
    assert not (tmp_path / "results").exists()


def test_set_means_a_field_and_a_list_points_to_axis(runner, tmp_path):
    res = runner.invoke(app, ["sweep", str(ROOT / "configs/sweeps/gain-tuning.yaml"), "--set", "controller.k1=[5, 20]",
                              "--dry-run"], env={"COLUMNS": "200"})
    assert res.exit_code == 2 and "use --axis controller.k1=[5, 20]" in res.output
    ok = runner.invoke(app, ["sweep", str(ROOT / "configs/sweeps/gain-tuning.yaml"), "--set", "simulation.duration=2",
                             "--set", "metrics.steady_state_start=1", "--axis", "controller.k1=[5, 20]",
                             "--axis", "controller.k3=[5]", "-o", str(tmp_path), "--jobs", "1", "--no-plots"],
                       env={"COLUMNS": "200"})
    assert ok.exit_code == 0, ok.output
    (folder,) = tmp_path.iterdir()
    import yaml

    cfg = yaml.safe_load((folder / "config.yaml").read_text())
    assert cfg["base"]["simulation"]["duration"] == 2 and cfg["axes"]["grid"]["controller.k1"] == [5, 20]


def test_a_scenario_file_without_axis_is_a_clear_error(runner):
    res = runner.invoke(app, ["sweep", str(ROOT / "configs" / "example.yaml"), "--dry-run"])
    assert res.exit_code == 2 and "needs at least one --axis" in res.output


@pytest.mark.parametrize("value, says", [
    ("[5,10", "expected a list"),
    ("linspace(1,2)", "expected a list"),
    ("range(1,2,0)", "range step must not be 0"),
    ("[]", "the list of values is empty"),
    ("[-5,10]", "Input should be greater than 0"),
])
def test_a_bad_axis_option_is_named_as_the_option_not_as_a_line_of_the_file(runner, tmp_path, value, says):
    out = tmp_path / "r"
    r = runner.invoke(app, ["sweep", str(ROOT / "configs" / "sweeps" / "gain-tuning.yaml"), "--axis",
                            f"controller.k1={value}", "-o", str(out), "--dry-run"])
    assert r.exit_code == 2, r.output
    (line,) = [ln for ln in r.output.splitlines() if says in ln]
    assert "--axis controller.k1:" in line
    assert "gain-tuning.yaml:12" not in line and "axes.grid" not in line and not out.exists()


def test_the_not_ok_list_says_how_many_it_left_out(runner, tmp_path):
    """Seven jobs that cannot track (k1 tiny, a 5-s window): five are listed, and the
    line after them counts the two that are not, instead of the list just stopping."""
    s = tmp_path / "s.yaml"
    s.write_text("name: many-bad\nbase:\n  name: b\n  controller: {type: dsc}\n  simulation: {duration: 6}\n"
                 "axes:\n  grid:\n    controller.k1: [0.001, 0.0012, 0.0014, 0.0016, 0.0018, 0.002, 0.0022]\n")
    r = runner.invoke(app, ["sweep", str(s), "-o", str(tmp_path / "r"), "--no-plots", "--jobs", "1"])
    assert r.exit_code == 0, r.output
    listed = [ln for ln in r.output.splitlines() if ln.strip().startswith("job-")]
    assert len(listed) == 5 and "... and 2 more not ok" in r.output


def test_dry_run_estimate_calibrates_every_controller_type_of_the_sweep():
    """The calibration ran only job 0 (DSC), so a sweep that is mostly NNDSC-obs (about
    four times the cost per step) was estimated 2.3x too fast; the sample now spans the
    whole sweep and each controller type is timed."""
    from wmrctl.experiments.sweep import estimate_wall
    from wmrctl.scenario.sweep import count, load as load_sweep

    path = ROOT / "configs" / "sweeps" / "robustness-kc.yaml"
    cfg = load_sweep(path, [])
    est = estimate_wall(cfg, path, count(cfg), 2, steps=2000)
    assert all(f"({c})" in est["job"] for c in ("dsc", "nndsc", "nndsc-obs"))
    assert est["seconds"] > 0 and est["workers"] == 2


@pytest.mark.slow
def test_a_list_axis_value_is_written_as_json_in_the_summary(tmp_path):
    """A swept disturbances list: its summary.csv cell is JSON that reads back as the list."""
    import csv
    import json

    from typer.testing import CliRunner

    from wmrctl.cli import app

    f = tmp_path / "s.yaml"
    f.write_text("name: s\nbase:\n  controller: {type: dsc}\n  simulation: {duration: 6}\n"
                 "axes:\n  grid:\n    disturbances: [[], [{type: friction, Fc: 0.5, B: 0.2}]]\n")
    res = CliRunner().invoke(app, ["sweep", str(f), "-o", str(tmp_path / "r"), "--no-plots"])
    assert res.exit_code == 0, res.output
    (folder,) = (tmp_path / "r").iterdir()
    rows = list(csv.DictReader((folder / "summary.csv").open()))
    assert [json.loads(r["disturbances"]) for r in rows] == [[], [{"type": "friction", "Fc": 0.5, "B": 0.2}]]


@pytest.mark.parametrize("stem, name", [("my scén", "my_sc_n"), ("üé", "sweep"), ("_x y", "x_y")])
def test_a_scenario_file_swept_directly_is_named_from_its_file_name_made_valid(runner, tmp_path, stem, name):
    """A scenario file without ``name:`` swept with ``--axis``: its file name with a space
    or letters outside ASCII was refused as "name 'my scén' must be letters, digits, ..."
    (a name the file never gave).  Reliability row 202."""
    from wmrctl.cli import app

    cfg = tmp_path / f"{stem}.yaml"
    cfg.write_text("controller: {type: dsc}\nsimulation: {duration: 1}\nmetrics: {steady_state_start: 0.5}\n")
    res = runner.invoke(app, ["sweep", str(cfg), "--axis", "controller.k1=[5]", "-o", str(tmp_path / "r"),
                              "--no-plots", "--jobs", "1"])
    assert res.exit_code == 0, res.output
    [folder] = list((tmp_path / "r").iterdir())
    assert folder.name.endswith(f"-{name}-k1=5"), folder.name
