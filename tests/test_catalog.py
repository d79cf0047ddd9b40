"""Past results folders: ``runs``, ``show``, ``diff``, ``plot``, names with overrides,
readable CSV numbers, ``--json`` and ``--junit``."""
import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from typer.testing import CliRunner

from wmrctl.cli import app
from wmrctl.outputs.storage.catalog import run_name
from wmrctl.outputs.report.diffing import config_changes, flatten
from wmrctl.outputs.storage.folders import fmt

ROOT = Path(__file__).resolve().parent.parent
EX = str(ROOT / "configs" / "example.yaml")
SHORT = ["simulation.duration=2", "metrics.steady_state_start=1"]
runner = CliRunner()


def invoke(*args):
    res = runner.invoke(app, [str(a) for a in args], catch_exceptions=False)
    return res


@pytest.fixture(scope="module")
def five(tmp_path_factory):
    """Five different runs into one directory."""
    d = tmp_path_factory.mktemp("runs")
    cmds = [
        ["simulate", EX, *SHORT],
        ["simulate", EX, *SHORT, "controller.k1=8"],
        ["simulate", ROOT / "configs/paper/nominal-dsc.yaml", *SHORT],
        ["compare", "dsc", "nndsc", *SHORT],
        ["sweep", ROOT / "configs/sweeps/check-robustness-small.yaml", "--jobs", "1"],  # the folder is the same with workers
    ]
    for c in cmds:
        res = invoke(*c, "-o", d, "--no-plots")
        assert res.exit_code == 0, res.output
    return d


def test_runs_lists_all_five_with_outcomes(five):
    res = invoke("runs", five, "--json")
    assert res.exit_code == 0
    data = json.loads(res.output)
    assert len(data) == 5
    assert sorted(r["command"] for r in data) == ["compare", "simulate", "simulate", "simulate", "sweep"]
    assert all(sum(r["outcomes"].values()) >= 1 for r in data)
    only = json.loads(invoke("runs", five, "--json", "--command", "compare").output)
    assert [r["command"] for r in only] == ["compare"]
    named = json.loads(invoke("runs", five, "--json", "--name", "nominal-dsc").output)
    assert len(named) == 1
    assert json.loads(invoke("runs", five, "--json", "--since", "2999-01-01").output) == []


def test_folder_names_and_manifest_carry_the_overrides(five):
    names = sorted(p.name for p in five.iterdir())
    assert any(n.endswith("example-nndsc-obs-friction-duration=2-steady_state_start=1-k1=8") for n in names)
    folder = next(p for p in five.iterdir() if p.name.endswith("k1=8"))
    m = json.loads((folder / "manifest.json").read_text())
    assert m["overrides"] == SHORT + ["controller.k1=8"]
    assert m["kind"] == "simulate"


def test_diff_names_exactly_the_changed_path(five):
    a = next(p for p in five.iterdir() if p.name.endswith("steady_state_start=1") and "example" in p.name)
    b = next(p for p in five.iterdir() if p.name.endswith("k1=8"))
    data = json.loads(invoke("diff", a, b, "--json").output)
    assert [c["path"] for c in data["config"]] == ["controller.k1"]
    assert data["config"][0]["a"] == 20.0 and data["config"][0]["b"] == 8.0
    st = [d for d in data["metrics"] if d["metric"] == "settling_time_v"][0]
    assert st["absolute"] == pytest.approx(st["b"] - st["a"])


def test_diff_of_two_single_runs_with_other_names_still_gives_metric_deltas(five):
    a = next(p for p in five.iterdir() if "nominal-dsc" in p.name)
    b = next(p for p in five.iterdir() if p.name.endswith("k1=8"))
    data = json.loads(invoke("diff", a, b, "--json").output)
    assert data["metrics"] and all(d["run"] == "nominal-dsc / example-nndsc-obs-friction" for d in data["metrics"])


@pytest.mark.slow
def test_plot_overlays_without_running_the_engine(five, tmp_path):
    a = next(p for p in five.iterdir() if p.name.endswith("steady_state_start=1") and "example" in p.name)
    b = next(p for p in five.iterdir() if p.name.endswith("k1=8"))
    res = invoke("plot", a, b, "-o", tmp_path, "--signals", "v,k_hat")
    assert res.exit_code == 0, res.output
    (out,) = [p for p in tmp_path.iterdir() if p.name.count("plot-")]
    m = json.loads((out / "manifest.json").read_text())
    assert m["kind"] == "plot" and m["timings"]["engine_s"] == 0.0
    assert (out / "fig4_velocity.png").is_file() and (out / "overlay-v-k_hat.png").is_file()


def test_show_prints_config_and_metrics(five):
    folder = next(p for p in five.iterdir() if p.name.endswith("k1=8"))
    res = invoke("show", folder.name, "-o", five)
    assert res.exit_code == 0
    assert "controller.k1" in res.output and "settling_time_v" in res.output


def test_unknown_run_is_a_clear_error(five):
    res = invoke("show", "no-such-folder", "-o", five)
    assert res.exit_code == 2 and "no results folder" in res.output


def test_timeseries_numbers_are_short_and_exact(five):
    folder = next(p for p in five.iterdir() if p.name.endswith("k1=8"))
    lines = (folder / "timeseries.csv").read_text().splitlines()
    t = [ln.split(",")[0] for ln in lines[1:]]
    assert t[:4] == ["0", "0.01", "0.02", "0.03"]
    # every sample time is the decimal time itself (step i at i / 1000 s, not i * 0.001,
    # which prints 0.35000000000000003 for i = 350), and reads back as the same double
    assert t == [repr(k / 100).removesuffix(".0") for k in range(len(t))]
    assert [float(x) for x in t] == [k / 100 for k in range(len(t))]


@pytest.mark.parametrize("x", [0.1, 1 / 3, 2.0, -1e-300, 1e16, 123456789.123456789, math.pi * 1e-7, 5e-324])
def test_fmt_round_trips(x):
    assert float(fmt(x)) == x
    assert len(fmt(x)) <= len(f"{x:.17g}") + 1


def test_run_name_is_short_or_hashed():
    assert run_name("nominal-nndsc", ["plant.k_scale=2", "plant.c_scale=2"]) == "nominal-nndsc-k_scale=2-c_scale=2"
    long = run_name("x", [f"controller.k{i}=1234567" for i in range(20)])
    assert len(long) <= 80 and "-o" in long
    assert run_name("x", [f"controller.k{i}=1234567" for i in range(20)]) == long  # deterministic


def test_flatten_and_config_changes():
    assert flatten({"a": {"b": 1, "c": [1, {"d": 2}]}}) == {"a.b": 1, "a.c.0": 1, "a.c.1.d": 2}
    ch = config_changes({"a": {"b": 1.0}, "x": 1}, {"a": {"b": 1}, "y": 2})
    assert [c.path for c in ch] == ["x", "y"]


def test_check_junit_names_each_config_and_metric(tmp_path):
    out = tmp_path / "check.xml"
    res = invoke("check", ROOT / "configs/paper/nominal-dsc.yaml", "--junit", out)
    assert res.exit_code == 0
    root = ET.parse(out).getroot()
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == [str(ROOT / "configs/paper/nominal-dsc.yaml")]
    names = {c.get("name") for c in suites[0].findall("testcase")}
    assert "nominal-dsc.settling_time_v" in names and root.get("failures") == "0"


def test_check_junit_records_a_drift_as_failure(tmp_path):
    cfg = tmp_path / "drift.yaml"
    text = (ROOT / "configs/paper/nominal-dsc.yaml").read_text().replace("settling_time_v: 0.93", "settling_time_v: 0.5")
    assert "settling_time_v: 0.5" in text
    cfg.write_text(text)
    res = invoke("check", cfg, "--junit", tmp_path / "x.xml", "--json")
    assert res.exit_code == 1
    root = ET.parse(tmp_path / "x.xml").getroot()
    failed = [c.get("name") for c in root.iter("testcase") if c.find("failure") is not None]
    assert failed == ["nominal-dsc.settling_time_v"]
    assert json.loads(res.output)[0]["ok"] is False


def test_dash_h_and_env_results_dir(tmp_path, monkeypatch):
    assert invoke("-h").exit_code == 0
    assert "Usage" in invoke("simulate", "-h").output
    monkeypatch.setenv("WMRCTL_RESULTS_DIR", str(tmp_path / "env"))
    res = invoke("simulate", EX, *SHORT, "--no-plots")
    assert res.exit_code == 0
    assert len(list((tmp_path / "env").iterdir())) == 1


def test_positional_override_without_equals_is_a_config_error(tmp_path):
    res = invoke("simulate", EX, "controller.k1", "-o", tmp_path)
    assert res.exit_code == 2 and "KEY=VALUE" in res.output
    assert not any(tmp_path.iterdir())


def test_a_value_given_to_a_flag_says_flags_take_none(tmp_path):
    """The help shows flags as ``--no-plots <bool>``, so ``--no-plots true`` is a natural try."""
    res = invoke("simulate", EX, "--no-plots", "true", "-o", tmp_path)
    assert res.exit_code == 2 and "a flag such as --no-plots or --json takes no value" in res.output, res.output
    assert "takes no value" not in invoke("simulate", EX, "controller.k1", "-o", tmp_path).output
    assert not any(tmp_path.iterdir())


def test_compare_metrics_carry_the_varied_fields_as_columns(tmp_path):
    res = invoke("compare", "--config", ROOT / "configs/paper/5.2-robustness.yaml", "-o", tmp_path, "--no-plots",
                 "--set", "simulation.duration=2", "--set", "metrics.steady_state_start=1")
    assert res.exit_code == 0, res.output
    (folder,) = tmp_path.iterdir()
    import csv

    rows = list(csv.DictReader(open(folder / "metrics.csv")))
    assert [(r["run"], r["plant.k_scale"], r["plant.c_scale"]) for r in rows] == [
        ("nndsc k,c x2", "2", "2"), ("nndsc k,c x3", "3", "3"), ("nndsc k,c x0.5", "0.5", "0.5")]


def test_folder_names_of_list_overrides_keep_the_values_readable():
    from wmrctl.outputs.storage.catalog import run_name

    assert run_name("gain-tuning", ["controller.k1=[5, 20]", "controller.k3=[5,20]"]) == "gain-tuning-k1=5,20-k3=5,20"
    assert run_name("x", ["a.b=q r"]) == "x-b=q_r"     # words stay apart


@pytest.mark.parametrize("option, value, message", [
    ("--command", "SIMULATE", "error: --command 'SIMULATE': not a command that writes results folders; choose from simulate, compare"),
    ("--command", "simulat", "error: --command 'simulat': not a command that writes results folders"),
    ("--outcome", "bogus", "error: --outcome 'bogus': not an outcome; choose from ok, diverged, adaptation_collapsed, lost_tracking, failed"),
])
def test_runs_filter_that_matches_nothing_by_its_name_is_an_error(tmp_path, option, value, message):
    """A filter naming a command or outcome that does not exist is exit 2 (was: exit 0,
    "0 results folder(s)", as if there were none).  Reliability row 194."""
    res = invoke("runs", tmp_path, option, value)
    assert res.exit_code == 2, res.output
    assert res.output.startswith(message), res.output


@pytest.mark.parametrize("since, count", [("2000-01-01T00:00Z", 5), ("2999-01-01T00:00+02:00", 0), ("2000-01-01", 5)])
def test_runs_since_a_time_with_a_zone(five, since, count):
    """A ``--since`` with a zone (``Z``, ``+02:00``) is compared with the manifests' local
    start times (was: exit 70, "can't compare offset-naive and offset-aware datetimes").
    Reliability row 199."""
    res = invoke("runs", five, "--json", "--since", since)
    assert res.exit_code == 0, res.output
    assert len(json.loads(res.stdout)) == count


def test_diff_and_plot_refuse_folders_of_kinds_they_cannot_set_side_by_side(five, tmp_path):
    """A simulate folder against a sweep exited 0 with "83 difference(s)", one of them with an
    empty field name; now one line naming both kinds, exit 2."""
    sim = next(p for p in five.iterdir() if "nominal-dsc" in p.name)
    swept = next(p for p in five.iterdir() if "robustness" in p.name)
    for cmd in (["diff", sim, swept], ["plot", sim, swept, "-o", tmp_path]):
        res = invoke(*cmd)
        assert res.exit_code == 2, res.output
        assert res.output.strip().splitlines() == [
            f"error: {cmd[0]} cannot set a simulate folder and a sweep folder side by side; give folders of one kind "
            "(simulate and compare folders go together)"]
    assert list(tmp_path.iterdir()) == []
    compared = next(p for p in five.iterdir() if "compare" in p.name)
    assert invoke("diff", sim, compared).exit_code == 0


def test_runs_never_wraps_a_folder_name(five, monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    out = invoke("runs", five).output
    names = [p.name for p in five.iterdir()]
    assert all(n in out for n in names), out          # each whole, on one line, to copy
    assert "controllers" not in out and "controllers" in invoke("runs", five, "--wide").output
