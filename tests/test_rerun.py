"""Every results folder reruns: its config.yaml, given back to the command that wrote it,
is accepted and gives the same metrics byte for byte (same machine, same versions: the
engine is deterministic), and carries no stale ``expect:`` block."""
import csv
from pathlib import Path

import pytest
import yaml

from wmrctl.cli import app

ROOT = Path(__file__).resolve().parent.parent


def _only_folder(d: Path) -> Path:
    (folder,) = [p for p in d.iterdir() if p.is_dir()]
    return folder


def _run(runner, args):
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    return res


def _no_expect(node) -> bool:
    if isinstance(node, dict):
        return "expect" not in node and all(_no_expect(v) for v in node.values())
    if isinstance(node, list):
        return all(_no_expect(v) for v in node)
    return True


def test_simulate_folder_reruns_and_has_no_expect(runner, tmp_path):
    src = ROOT / "configs" / "paper" / "nominal-nndsc-obs.yaml"
    assert "expect" in yaml.safe_load(src.read_text())
    _run(runner, ["simulate", str(src), "-o", str(tmp_path / "a"), "--no-plots",
                  "--set", "simulation.duration=6", "--set", "controller.k3=15"])
    a = _only_folder(tmp_path / "a")
    assert _no_expect(yaml.safe_load((a / "config.yaml").read_text()))
    _run(runner, ["simulate", str(a / "config.yaml"), "-o", str(tmp_path / "b"), "--no-plots"])
    b = _only_folder(tmp_path / "b")
    assert (a / "metrics.csv").read_bytes() == (b / "metrics.csv").read_bytes()
    assert (a / "timeseries.csv").read_bytes() == (b / "timeseries.csv").read_bytes()
    assert (a / "config.yaml").read_bytes() == (b / "config.yaml").read_bytes()  # a fixed point


@pytest.mark.slow
def test_compare_folder_with_variants_and_overrides_reruns(runner, tmp_path):
    src = ROOT / "configs" / "paper" / "5.2-robustness.yaml"
    _run(runner, ["compare", "nndsc", "dsc", "--config", str(src), "-o", str(tmp_path / "a"), "--no-plots",
                  "--set", "simulation.duration=6", "--set", "nndsc.k1=10", "--set", "controller.tau=0.02"])
    a = _only_folder(tmp_path / "a")
    cfg = yaml.safe_load((a / "config.yaml").read_text())
    assert _no_expect(cfg) and "resolved_scenarios" not in cfg
    assert cfg["controllers"] == ["nndsc", "dsc"] and cfg["gains"]["nndsc"]["k1"] == 10 and cfg["gains"]["dsc"]["tau"] == 0.02
    _run(runner, ["compare", "--config", str(a / "config.yaml"), "-o", str(tmp_path / "b"), "--no-plots"])
    b = _only_folder(tmp_path / "b")
    assert (a / "metrics.csv").read_bytes() == (b / "metrics.csv").read_bytes()
    assert len((a / "metrics.csv").read_text().splitlines()) == 1 + 2 * 3  # 2 controllers x 3 variants
    # each run's scenario-<run>.yaml is a scenario file that simulate reruns to the same metrics
    rows = {r["run"]: r for r in csv.DictReader((a / "metrics.csv").open())}
    for label, slug in (("nndsc k,c x3", "nndsc_k_c_x3"), ("dsc k,c x0.5", "dsc_k_c_x0.5")):
        _run(runner, ["simulate", str(a / f"scenario-{slug}.yaml"), "-o", str(tmp_path / slug), "--no-plots"])
        row = list(csv.DictReader((_only_folder(tmp_path / slug) / "metrics.csv").open()))[0]
        # every column of simulate's metrics.csv but the label, byte for byte (compare adds the variant's columns)
        assert {k: v for k, v in row.items() if k != "run"} == {k: rows[label][k] for k in row if k != "run"}


def test_sweep_folder_reruns_with_base_from_a_file(runner, tmp_path):
    base = tmp_path / "base.yaml"
    data = yaml.safe_load((ROOT / "configs" / "paper" / "nominal-dsc.yaml").read_text())
    assert "expect" in data
    data["simulation"]["duration"] = 6
    base.write_text(yaml.safe_dump(data))
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("name: rerun\nbase: base.yaml\naxes:\n  grid:\n    controller.type: [dsc, nndsc]\n"
                     "  random:\n    n: 2\n    seed: 7\n    params:\n      plant.k_scale: {dist: uniform, low: 0.5, high: 2}\n")
    _run(runner, ["sweep", str(sweep), "-o", str(tmp_path / "a"), "--no-plots", "-j", "1"])
    a = _only_folder(tmp_path / "a")
    cfg = yaml.safe_load((a / "config.yaml").read_text())
    assert _no_expect(cfg) and "job_count" not in cfg and isinstance(cfg["base"], dict)
    import json

    assert json.loads((a / "manifest.json").read_text())["job_count"] == 4
    _run(runner, ["sweep", str(a / "config.yaml"), "-o", str(tmp_path / "b"), "--no-plots", "-j", "1"])
    b = _only_folder(tmp_path / "b")
    assert (a / "summary.csv").read_bytes() == (b / "summary.csv").read_bytes()
    assert len((a / "summary.csv").read_text().splitlines()) == 1 + 4


@pytest.mark.slow
def test_reproduce_folder_reruns(runner, tmp_path):
    res = _run(runner, ["reproduce", "-o", str(tmp_path / "a"), "--no-plots", "--set", "simulation.duration=6",
                        "--set", "dsc.k2=5"])
    assert "5.1-tracking dsc: k2 = 5 (paper 4)" in res.output and "5.3-friction dsc: k2 = 5 (paper 4)" in res.output
    a = _only_folder(tmp_path / "a")
    for name in ("5.1-tracking", "5.2-robustness", "5.3-friction"):
        assert _no_expect(yaml.safe_load((a / name / "config.yaml").read_text()))
    _run(runner, ["reproduce", "--configs", str(a), "-o", str(tmp_path / "b"), "--no-plots"])
    b = _only_folder(tmp_path / "b")
    assert (a / "metrics.csv").read_bytes() == (b / "metrics.csv").read_bytes()
    for name in ("5.1-tracking", "5.2-robustness", "5.3-friction"):
        assert (a / name / "metrics.csv").read_bytes() == (b / name / "metrics.csv").read_bytes()
    # the report says what it measured: it said "on the configs in configs/paper/" whatever ran
    head_a, head_b = ((f / "report.md").read_text().splitlines()[2] for f in (a, b))
    assert "`--set simulation.duration=6`, `--set dsc.k2=5`" in head_a and "not the shipped experiments' numbers" in head_a
    assert f"the experiment files in `{a}`" in head_b and "--set" not in head_b


@pytest.mark.parametrize("kind, extra", [
    ("tune", {"objective": {"terms": {"ss_max_abs_error_phi": 1.0}}}),
    ("falsify", {"requirement": {"bounds": [{"metric": "ss_max_abs_error_phi", "le": 0.02}]}}),
])
def test_search_folder_reruns_with_its_dithering_pair(runner, tmp_path, kind, extra):
    """A tune or falsify folder's config.yaml writes search.mutation as a YAML list (YAML
    has no tuple); the strict schema refused that list, so no search folder could be rerun,
    and no search file could set mutation at all."""
    src = tmp_path / "s.yaml"
    src.write_text(yaml.safe_dump({
        "kind": kind, "name": "rerun-search",
        "base": {"controller": {"type": "nndsc"}, "simulation": {"duration": 4.0}, "metrics": {"steady_state_start": 2.0}},
        "params": {"controller.k1": {"low": 5, "high": 40, "scale": "log"}},
        "search": {"seed": 3, "generations": 1, "population": 5, "mutation": [0.4, 0.9]}, **extra}))
    res = runner.invoke(app, [kind, str(src), "-o", str(tmp_path / "a"), "--no-plots", "-j", "1"])
    assert res.exit_code in (0, 1), res.output
    a = _only_folder(tmp_path / "a")
    assert yaml.safe_load((a / "config.yaml").read_text())["search"]["mutation"] == [0.4, 0.9]
    again = runner.invoke(app, [kind, str(a / "config.yaml"), "-o", str(tmp_path / "b"), "--no-plots", "-j", "1"])
    assert again.exit_code == res.exit_code, again.output
    b = _only_folder(tmp_path / "b")
    assert (a / "history.csv").read_bytes() == (b / "history.csv").read_bytes()


@pytest.mark.parametrize("value, says", [
    ("0.7", "a pair [min, max] is needed"),
    ("[0.4]", "a pair [min, max] is needed"),
    ("[0.4, 2.5]", "0 <= min <= max < 2"),
    ("[0.9, 0.4]", "0 <= min <= max < 2"),
])
def test_a_bad_dithering_pair_is_a_config_error(runner, tmp_path, value, says):
    res = runner.invoke(app, ["tune", str(ROOT / "configs" / "search" / "tune-nndsc-obs-friction.yaml"),
                              "--set", f"search.mutation={value}", "-o", str(tmp_path / "r")])
    assert res.exit_code == 2 and says in res.output and "--set search.mutation" in res.output, res.output
    assert not (tmp_path / "r").exists()
