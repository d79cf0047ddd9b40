"""wmrctl check: drift fails loudly and names config and metric; restoring passes."""
import shutil
from pathlib import Path

import pytest

import yaml

from wmrctl.cli import app
from wmrctl.experiments.check import check_one, update_file

ROOT = Path(__file__).resolve().parent.parent


def _copy(tmp_path, rel="configs/paper/nominal-dsc.yaml"):
    dst = tmp_path / Path(rel).name
    shutil.copy(ROOT / rel, dst)
    return dst


def _shorten(path: Path, duration=6):
    """Shorter run, expectations regenerated: keeps the test quick."""
    data = yaml.safe_load(path.read_text())
    data["simulation"]["duration"] = duration
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    update_file(path, check_one(path).measured)


def test_shipped_configs_carry_expectations():
    from wmrctl.experiments.check import find_configs, has_expect

    with_expect = [p.name for p in find_configs([ROOT / "configs"]) if has_expect(p)]
    for name in ("nominal-dsc.yaml", "nominal-nndsc.yaml", "nominal-nndsc-obs.yaml", "5.1-tracking.yaml",
                 "5.2-robustness.yaml", "5.3-friction.yaml", "check-robustness-small.yaml"):
        assert name in with_expect


def test_changed_gain_fails_naming_config_and_metric_and_restoring_passes(runner, tmp_path):
    cfg = _copy(tmp_path)
    _shorten(cfg)
    good = cfg.read_text()
    assert runner.invoke(app, ["check", str(cfg)]).exit_code == 0
    cfg.write_text(good.replace("  type: dsc\n", "  type: dsc\n  k1: 5\n", 1))
    res = runner.invoke(app, ["check", str(cfg)])
    assert res.exit_code == 1, res.output
    assert f"drift in {cfg}" in res.output
    assert "nominal-dsc.settling_time_v" in res.output
    assert "DRIFT" in res.output
    cfg.write_text(good)
    res = runner.invoke(app, ["check", str(cfg)])
    assert res.exit_code == 0, res.output


def test_update_rewrites_expectations_and_reports_changes(runner, tmp_path):
    cfg = _copy(tmp_path)
    _shorten(cfg)
    cfg.write_text(cfg.read_text().replace("  type: dsc\n", "  type: dsc\n  k1: 6\n", 1))
    res = runner.invoke(app, ["check", str(cfg), "--update"])
    assert res.exit_code == 0, res.output
    assert "settling_time_v" in res.output
    text = cfg.read_text()
    assert text.count("expect:") == 1 and text.count("# Expected metrics") == 1
    assert "  k1: 6" in text  # the rest of the file is kept
    assert runner.invoke(app, ["check", str(cfg)]).exit_code == 0
    # e_v = 0.8 e^{-6t} leaves the 0.02 band at ln(40)/6 = 0.615 s
    data = yaml.safe_load(text)
    assert abs(data["expect"]["values"]["nominal-dsc"]["settling_time_v"] - 0.62) < 0.011


def test_tolerance_is_honoured(runner, tmp_path):
    cfg = _copy(tmp_path)
    _shorten(cfg)
    data = yaml.safe_load(cfg.read_text())
    v = data["expect"]["values"]["nominal-dsc"]
    v["ss_max_abs_error_phi"] *= 1 + 1e-3
    cfg.write_text(yaml.safe_dump(data, sort_keys=False))
    assert runner.invoke(app, ["check", str(cfg)]).exit_code == 1
    data["expect"]["rtol"] = 1e-2
    cfg.write_text(yaml.safe_dump(data, sort_keys=False))
    assert runner.invoke(app, ["check", str(cfg)]).exit_code == 0


def test_no_expectations_is_an_error(runner, tmp_path):
    (tmp_path / "a.yaml").write_text("name: a\n")
    res = runner.invoke(app, ["check", str(tmp_path)])
    assert res.exit_code == 2


# --- check --update: only values beyond the tolerance move ---------------------------
# These feed update_file "measurements" made from the file's own expectations, moved by
# known amounts relative to the tolerance atol + rtol*|x| the file carries
# (rtol 1e-6, atol 1e-9 in the shipped files).

def _expect(path):
    return yaml.safe_load(path.read_text())["expect"]


def _moved(values, by):
    """Every value moved by ``by(x)``; None (NaN expected) stays NaN."""
    return {run: {k: (float("nan") if x is None else x + by(x)) for k, x in vals.items()} for run, vals in values.items()}


def _tol(exp, x):
    return exp["atol"] + exp["rtol"] * abs(x)


def test_update_with_last_bit_differences_leaves_the_file_untouched(tmp_path):
    import numpy as np

    cfg = _copy(tmp_path, "configs/paper/5.1-tracking.yaml")
    before = cfg.read_bytes()
    exp = _expect(cfg)
    for by in (lambda x: float(np.nextafter(x, np.inf)) - x,   # 1 ulp, as on another CPU
               lambda x: 0.9 * _tol(exp, x),                    # just inside the tolerance
               lambda x: -0.9 * _tol(exp, x)):
        assert update_file(cfg, _moved(exp["values"], by)) == []
        assert cfg.read_bytes() == before


def test_update_rewrites_only_the_values_beyond_the_tolerance(tmp_path):
    cfg = _copy(tmp_path, "configs/paper/5.1-tracking.yaml")
    # a hand-written value: within the tolerance it must keep this exact text
    cfg.write_text(cfg.read_text().replace("settling_time_v: 0.93\n", "settling_time_v: 0.930\n", 1))
    before = cfg.read_text().splitlines()
    exp = _expect(cfg)
    measured = _moved(exp["values"], lambda x: 0.5 * _tol(exp, x))
    far = exp["values"]["nndsc"]["ss_max_abs_error_phi"]
    measured["nndsc"]["ss_max_abs_error_phi"] = far + 2 * _tol(exp, far)  # beyond: must be rewritten
    measured["dsc"]["rms_error_d"] = 0.5  # was null (NaN), now a number: must be rewritten
    changes = update_file(cfg, measured)
    assert len(changes) == 2
    assert "nndsc.ss_max_abs_error_phi" in changes[1] or "nndsc.ss_max_abs_error_phi" in changes[0]
    after = cfg.read_text().splitlines()
    assert len(after) == len(before)
    diff = [(a, b) for a, b in zip(before, after) if a != b]
    assert len(diff) == 2, diff
    assert "      settling_time_v: 0.930" in after  # old text kept
    new = _expect(cfg)["values"]
    assert new["nndsc"]["ss_max_abs_error_phi"] == measured["nndsc"]["ss_max_abs_error_phi"]
    assert new["dsc"]["rms_error_d"] == 0.5
    assert new["nndsc"]["rms_error_v"] == exp["values"]["nndsc"]["rms_error_v"]  # within: the old value


def test_update_with_a_new_tolerance_judges_by_it_and_records_it(tmp_path):
    cfg = _copy(tmp_path, "configs/paper/5.1-tracking.yaml")
    exp = _expect(cfg)
    measured = _moved(exp["values"], lambda x: 5 * exp["rtol"] * abs(x))  # beyond rtol 1e-6 (where x is not tiny), within 1e-4
    assert update_file(cfg, measured) != []  # judged by the file's own tolerance: some moved
    cfg = _copy(tmp_path, "configs/paper/5.1-tracking.yaml")
    assert update_file(cfg, measured, rtol=1e-4) == []  # none moved beyond the new tolerance
    new = _expect(cfg)
    assert new["rtol"] == 1e-4 and new["values"] == exp["values"]


def test_update_adds_new_metrics_and_removes_gone_ones(tmp_path):
    cfg = _copy(tmp_path, "configs/paper/5.1-tracking.yaml")
    exp = _expect(cfg)
    measured = _moved(exp["values"], lambda x: 0.0)
    for vals in measured.values():
        vals.pop("iae_phi")
        vals["new_metric"] = 1.25
    changes = update_file(cfg, measured)
    assert sorted(c.split(": ")[1] for c in changes) == ["dsc.iae_phi", "dsc.new_metric", "nndsc.iae_phi", "nndsc.new_metric"]
    new = _expect(cfg)["values"]
    assert "iae_phi" not in new["dsc"] and new["nndsc"]["new_metric"] == 1.25


def test_a_config_that_cannot_be_read_is_never_shown_as_pass(runner, tmp_path):
    """A symbolic link loop among the configs: its row in the table says ERROR (it said
    "pass" with 0 values), the error names the loop, and the exit code is 1."""
    (tmp_path / "a.yaml").symlink_to(tmp_path / "b.yaml")
    (tmp_path / "b.yaml").symlink_to(tmp_path / "a.yaml")
    res = runner.invoke(app, ["check", str(tmp_path)], env={"COLUMNS": "250"})
    assert res.exit_code == 1, res.output
    rows = [ln for ln in res.output.splitlines() if "(all)" in ln]
    assert len(rows) == 2 and all("ERROR" in ln and "pass" not in ln for ln in rows), res.output
    assert f"{tmp_path / 'a.yaml'}: a symbolic link loop" in res.output
    assert "0 pass, 0 drift; 2 config(s) failing" in res.output


@pytest.mark.parametrize("args", [["nowhere/"], ["configs/example.yaml", "missing.yaml"]])
def test_a_path_that_is_not_there_is_a_usage_error_and_nothing_runs(runner, tmp_path, args, monkeypatch):
    monkeypatch.chdir(ROOT)
    res = runner.invoke(app, ["check", *args])
    assert res.exit_code == 2, res.output
    missing = [a for a in args if not (ROOT / a).exists()]
    assert all(f"error: {Path(a)}: no such file or folder" in res.output for a in missing)
    assert "checking" not in res.output and "values:" not in res.output
