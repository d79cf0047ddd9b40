"""Overrides in compare apply to the controllers that run, or fail; never dropped.

The numbers come from the closed form of DSC's velocity loop: on an exact model (no
disturbance, nominal plant) the velocity error of DSC (34) obeys de/dt = -k1 e, so from
v(0) = 0.2 and v_d = 1 it is e(t) = -0.8 e^{-k1 t}.  It enters the 0.02 m/s band at
t* = ln(0.8/0.02)/k1 = ln(40)/k1 (0.922 s for the paper's k1 = 4, 0.461 s for k1 = 8);
settling_time_v is the first sample of the 0.01 s output grid at which the error is
inside the band for good, so it lies in (t*, t* + 0.01]: 0.93 s and 0.47 s.
"""
import math
from pathlib import Path

import pytest
import yaml

from wmrctl.cli import app
from wmrctl.scenario.compare import scenarios
from wmrctl.scenario.formats import load_compare
from wmrctl.scenario.compare import CompareConfig, apply_overrides, changed_settings, has_field
from wmrctl.scenario.loader import ConfigError

SHORT = ["--set", "simulation.duration=6", "--no-plots"]
SAMPLE = 0.01  # output.sample_interval, the grid settling_time_v is read on


def _folders(d: Path):
    return sorted(p for p in d.iterdir() if p.is_dir()) if d.exists() else []


def _settling_bounds(k1: float, band: float = 0.02) -> tuple[float, float]:
    t_star = math.log(0.8 / band) / k1  # -0.8 e^{-k1 t} reaches the band
    return t_star, t_star + SAMPLE


def _metrics(folder: Path) -> dict[str, dict[str, str]]:
    lines = (folder / "metrics.csv").read_text().splitlines()
    head = lines[0].split(",")
    return {row.split(",")[0]: dict(zip(head, row.split(","))) for row in lines[1:]}


def _gains(cfg):
    scs, labels = scenarios(cfg)
    return {lab: sc.controller for lab, sc in zip(labels, scs)}


def test_common_override_runs_every_compared_controller_with_it(runner, tmp_path):
    res = runner.invoke(app, ["compare", "dsc", "nndsc", "--set", "controller.k1=8", "-o", str(tmp_path), *SHORT])
    assert res.exit_code == 0, res.output
    (folder,) = _folders(tmp_path)
    m = _metrics(folder)
    lo, hi = _settling_bounds(8.0)
    assert lo < float(m["dsc"]["settling_time_v"]) <= hi + 1e-12  # 0.47 s, not the 0.93 s of k1 = 4
    cfg = yaml.safe_load((folder / "config.yaml").read_text())
    assert cfg["gains"]["dsc"]["k1"] == 8 and cfg["gains"]["nndsc"]["k1"] == 8
    assert cfg["gains"]["dsc"]["k3"] == 12 and cfg["gains"]["nndsc"]["k3"] == 20  # the rest: each one's own paper gains
    for lab in ("dsc", "nndsc"):
        run = yaml.safe_load((folder / f"scenario-{lab}.yaml").read_text())
        assert run["controller"]["type"] == lab and run["controller"]["k1"] == 8
    assert "k1 = 8 (paper 4)" in res.output and "k1 = 8 (paper 20)" in res.output


def test_paper_gains_give_the_closed_form_settling_and_no_marks(runner, tmp_path):
    res = runner.invoke(app, ["compare", "dsc", "nndsc", "-o", str(tmp_path), *SHORT])
    assert res.exit_code == 0, res.output
    lo, hi = _settling_bounds(4.0)
    assert lo < float(_metrics(_folders(tmp_path)[0])["dsc"]["settling_time_v"]) <= hi + 1e-12
    assert "differ from the paper" not in res.output


@pytest.mark.parametrize("sets,ctrls,expected", [
    (["nndsc.k1=8"], ["dsc", "nndsc"], {"nndsc": {"k1": 8.0}}),
    (["controller.k1=8", "dsc.k1=2"], ["dsc", "nndsc"], {"dsc": {"k1": 2.0}, "nndsc": {"k1": 8.0}}),
    (["controller.m1=0.1"], ["dsc", "nndsc"], {"nndsc": {"m1": 0.1}}),  # dsc has no m1
    (["nndsc-obs.observer.c2=30"], ["nndsc", "nndsc-obs"], {"nndsc-obs": {"observer.c2": 30.0}}),
    (["controller.observer.c1=25"], ["dsc-obs", "nndsc-obs", "dsc"], {"dsc-obs": {"observer.c1": 25.0}, "nndsc-obs": {"observer.c1": 25.0}}),
    (["controller.rbf.nodes=21"], ["nndsc", "dsc"], {"nndsc": {"rbf.nodes": 21}}),
])
def test_override_forms_reach_exactly_the_controllers_that_have_the_field(sets, ctrls, expected):
    cfg = load_compare(None, sets, ctrls)
    got = _gains(cfg)
    for lab, fields in expected.items():
        for path, value in fields.items():
            obj = got[lab]
            for part in path.split("."):
                obj = getattr(obj, part)
            assert obj == value, (lab, path)
    for lab, ctrl in got.items():  # and nothing else moved from the defaults
        assert {k for k, _, _ in changed_settings(ctrl)} == set(expected.get(lab, {})), lab


@pytest.mark.parametrize("sets,ctrls,needle", [
    (["controller.kk1=8"], ["dsc", "nndsc"], "none of the compared controllers (dsc, nndsc) has the field kk1; did you mean k1?"),
    (["controller.m1=0.1"], ["dsc"], "none of the compared controllers (dsc) has the field m1; nndsc, nndsc-obs have it"),
    (["controller.c2=30"], ["dsc", "nndsc"], "did you mean observer.c2 (dsc-obs, nndsc-obs)?"),
    (["nndsc-obs.k1=3"], ["dsc", "nndsc"], "nndsc-obs is not among the compared controllers (dsc, nndsc)"),
    (["dsc.observer.c2=30"], ["dsc"], "controller dsc has no field observer.c2"),
    (["dsc.kk1=3"], ["dsc"], "did you mean dsc.k1?"),
    (["controller.type=dsc"], ["nndsc"], "not by controller.type"),
    (["controller=3"], ["nndsc"], "give a field"),
    (["controller.k1=-1"], ["dsc", "nndsc"], "[dsc] <input>: --set controller.k1: Input should be greater than 0"),
])
def test_override_nobody_can_take_is_a_config_error_and_writes_nothing(runner, tmp_path, sets, ctrls, needle):
    args = ["compare", *ctrls, "-o", str(tmp_path / "r"), *SHORT]
    for s in sets:
        args += ["--set", s]
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    assert needle in res.output
    assert not _folders(tmp_path / "r")


def test_typeless_controller_block_of_the_base_applies_to_all_that_have_the_field(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("name: c\ncontrollers: [dsc, nndsc-obs]\nscenario:\n  controller: {k1: 6, observer: {c2: 25}}\n")
    got = _gains(load_compare(path))
    assert got["dsc"].k1 == 6 and got["nndsc-obs"].k1 == 6 and got["nndsc-obs"].observer.c2 == 25
    path.write_text("name: c\ncontrollers: [dsc]\nscenario:\n  controller: {m1: 0.1}\n")
    with pytest.raises(ConfigError, match=r"c.yaml:4: scenario.controller.m1: none of the compared controllers .dsc. has the field m1"):
        scenarios(load_compare(path), path)


def test_nested_gains_merge_field_by_field(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("name: c\ncontrollers: [nndsc-obs]\ngains:\n  nndsc-obs: {observer: {c1: 30}}\n"
                    "scenario:\n  controller: {type: nndsc-obs, k2: 15, observer: {d_hat0: 0.5}}\n")
    obs = _gains(load_compare(path, ["nndsc-obs.observer.c2=25"]))["nndsc-obs"]
    assert (obs.k2, obs.observer.c1, obs.observer.c2, obs.observer.d_hat0) == (15, 30, 25, 0.5)


def test_lenient_mode_skips_controllers_not_compared_but_not_unknown_fields():
    cfg = CompareConfig(controllers=["nndsc"])
    new, applied = apply_overrides(cfg, ["dsc.k1=8", "controller.observer.c2=30", "simulation.dt=0.002"], strict=False)
    assert applied == {"dsc.k1=8": [], "controller.observer.c2=30": [], "simulation.dt=0.002": ["scenario"]}
    assert new.gains == {} and new.scenario == {"simulation": {"dt": 0.002}}
    with pytest.raises(ConfigError, match="has the field kk1"):
        apply_overrides(cfg, ["controller.kk1=8"], strict=False)


def test_reproduce_override_must_apply_to_some_experiment():
    from wmrctl.experiments.reproduce import load_all
    from wmrctl.scenario.shipped import shipped_dir

    done = load_all(shipped_dir() / "paper", ["dsc.k1=8"])  # 5.2 compares only nndsc: fine
    assert done["5.1-tracking"][0].gains["dsc"]["k1"] == 8
    assert "dsc" not in done["5.2-robustness"][0].gains
    with pytest.raises(ConfigError, match="dsc-obs.k1=8: no controller of the experiments"):
        load_all(shipped_dir() / "paper", ["dsc-obs.k1=8"])


def test_changed_settings_and_has_field():
    from wmrctl.scenario.schema import DSC, NNDSCObs

    assert changed_settings(DSC()) == [] and changed_settings(NNDSCObs()) == []
    assert changed_settings(DSC(k1=8)) == [("k1", 8.0, 4.0)]
    assert changed_settings(NNDSCObs.model_validate({"observer": {"c2": 30}})) == [("observer.c2", 30.0, 20.0)]
    assert has_field("nndsc-obs", ["observer", "c2"]) and not has_field("nndsc", ["observer", "c2"])
    assert not has_field("dsc", ["type"]) and not has_field("dsc", ["k1", "x"])


@pytest.mark.parametrize("word, hint", [
    ("configs/example.yaml", "is a file: pass it with --config/-c configs/example.yaml"),
    ("nnsdc", "did you mean 'nndsc'?"),
    ("NNDSC-OBS", "did you mean 'nndsc-obs'?"),
])
def test_a_word_that_is_not_a_controller_says_what_it_looks_like(runner, tmp_path, word, hint):
    r = runner.invoke(app, ["compare", word, "-o", str(tmp_path / "r"), "--no-plots"])
    assert r.exit_code == 2
    assert f"controller {word!r} is unknown" in r.output and hint in r.output
    assert not (tmp_path / "r").exists()


@pytest.mark.slow
def test_variant_columns_say_what_each_run_ran_with(runner, tmp_path):
    """A variant that sets a list, a section or a preset value: its metrics.csv column
    holds the run's value (JSON for a list or a section, the number a 'preset' stood for,
    null where the section is absent), never an empty cell that hides a friction."""
    import csv
    import json

    cfg = tmp_path / "c.yaml"
    cfg.write_text("controllers: [dsc]\n"
                   "scenario:\n  plant: {preset: pioneer-3dx}\n  controller: {rate_hz: preset}\n"
                   "  sensors: {encoders: {ticks_per_rev: preset}}\n  simulation: {duration: 6, dt: 0.0005}\n"
                   "variants:\n  - {label: nominal, set: {}}\n"
                   "  - {label: friction, set: {disturbances: [{type: friction, Fc: 0.5, B: 0.2}]}}\n"
                   "  - {label: ideal, set: {sensors.encoders: null, controller.rate_hz: null}}\n")
    res = runner.invoke(app, ["compare", "-c", str(cfg), "-o", str(tmp_path / "out"), "--no-plots"])
    assert res.exit_code in (0, 1), res.output
    (folder,) = _folders(tmp_path / "out")
    rows = {r["run"]: r for r in csv.DictReader((folder / "metrics.csv").open())}
    assert rows["dsc nominal"]["disturbances"] == "[]"
    (fr,) = json.loads(rows["dsc friction"]["disturbances"])
    assert (fr["type"], fr["Fc"], fr["B"]) == ("friction", 0.5, 0.2)
    from wmrctl.scenario.schema import HARDWARE

    hw = HARDWARE["pioneer-3dx"]
    assert json.loads(rows["dsc nominal"]["sensors.encoders"]) == {"ticks_per_rev": hw["ticks_per_rev"]}
    assert float(rows["dsc nominal"]["controller.rate_hz"]) == hw["rate_hz"]
    assert rows["dsc ideal"]["sensors.encoders"] == "null" and rows["dsc ideal"]["controller.rate_hz"] == "null"


def test_a_controller_named_twice_is_refused(tmp_path):
    """``compare nndsc nndsc`` ran one run without a word."""
    from typer.testing import CliRunner

    from wmrctl.cli import app

    res = CliRunner().invoke(app, ["compare", "nndsc", "dsc", "nndsc", "-o", str(tmp_path), "--no-plots"])
    assert res.exit_code == 2 and "controllers: nndsc given more than once" in res.output, res.output
    assert list(tmp_path.iterdir()) == []
