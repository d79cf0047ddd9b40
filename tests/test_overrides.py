"""``--set`` overrides in every command that takes them (simulate, compare, sweep, tune,
falsify), and the other places a value is set on a base (a search member's ``set:``): an error of an overridden key, or of a section an override made, is named by
the option (``--set KEY``), never by a line of the file that did not say it; the file's
own errors keep their lines (also in a base read from its own file); a key of the
command's own file format (axes, base, scenario, gains, variants, ...) says what --set
does there and what to use instead; an override that something else would overwrite
without a word is an error.  Each case: exit 2, the option named, no results folder.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from wmrctl.cli import app
from wmrctl.scenario import messages, overrides
from wmrctl.scenario.document import Document
from wmrctl.scenario.search import TuneConfig

CFG = "error: invalid configuration"
SHORT = {"simulation": {"duration": 0.2}, "metrics": {"steady_state_start": 0.1}}
SEARCH = {"search": {"generations": 1, "population": 5}}


def _files(d: Path) -> None:
    """The configs of the cases: a scenario (good.yaml) and one with a bad field on line 5
    (bad.yaml), a sweep, tune and falsify over each, inline or as a base file, a compare."""
    (d / "good.yaml").write_text("name: good\ncontroller: {type: dsc}\nsimulation: {duration: 0.2}\n"
                                 "metrics: {steady_state_start: 0.1}\n")
    (d / "bad.yaml").write_text("name: bad\ncontroller: {type: dsc}\nsimulation: {duration: 0.2}\n"
                                "metrics: {steady_state_start: 0.1}\nplant: {M: -1}\n")
    dump = lambda name, data: (d / name).write_text(yaml.safe_dump(data, sort_keys=False))  # noqa: E731
    axes = {"grid": {"controller.k1": [5, 10]}}
    dump("inline.yaml", {"name": "sw", "base": {"controller": {"type": "dsc"}, **SHORT}, "axes": axes})
    dump("onfile.yaml", {"name": "sw", "base": "good.yaml", "axes": axes})
    dump("onbad.yaml", {"name": "sw", "base": "bad.yaml", "axes": axes})
    dump("random.yaml", {"name": "sw", "base": {"controller": {"type": "dsc"}, **SHORT},
                         "axes": {"random": {"n": 2, "params": {"plant.M": {"dist": "uniform", "low": 2, "high": 3}}}}})
    dump("types.yaml", {"name": "sw", "base": {"controller": {"type": "nndsc"}, **SHORT},
                        "axes": {"grid": {"controller.type": ["dsc", "nndsc", "nndsc-obs"]}}})
    tune = {"kind": "tune", "name": "t", "base": {"controller": {"type": "dsc"}, **SHORT},
            "scenarios": [{"label": "one"}, {"label": "two", "set": {"controller.k2": 3}}],
            "params": {"controller.k1": {"low": 1, "high": 10}}, "objective": {"terms": {"ss_max_abs_error_v": 1}}, **SEARCH}
    dump("tune.yaml", tune)
    dump("tune-onfile.yaml", {**tune, "base": "good.yaml"})
    dump("tune-onbad.yaml", {**tune, "base": "bad.yaml", "scenarios": []})
    dump("tune-value.yaml", {**tune, "base": {"controller": {"type": "dsc"}, "plant": 3, **SHORT},
                             "scenarios": [{"label": "one", "set": {"plant.k_scale": 2}}]})
    dump("falsify.yaml", {"kind": "falsify", "name": "f", "base": {"controller": {"type": "dsc"}, **SHORT},
                          "params": {"plant.k_scale": {"low": 0.5, "high": 2}},
                          "requirement": {"bounds": [{"metric": "ss_max_abs_error_v", "le": 0.1}]}, **SEARCH})
    dump("compare.yaml", {"name": "c", "scenario": SHORT, "controllers": ["dsc", "nndsc"],
                          "variants": [{"label": "a", "set": {"plant.k_scale": 2}},
                                       {"label": "b", "set": {"disturbances": [{"type": "friction", "Fc": 1}]}}]})


def _line(d: Path, name: str, key: str) -> int:
    """The 1-based line of top-level ``key:`` in file ``name``."""
    return next(i for i, ln in enumerate((d / name).read_text().splitlines(), 1) if ln.startswith(f"{key}:"))


# id: (argv with {d} = the folder of the configs, fragments that must be in the message,
#      (file, top-level key) whose line must NOT be named for the overridden key, or None)
CASES = {
    # --- sweep: --set sets the base scenario ------------------------------------------------
    "sweep-unknown-key": (["sweep", "{d}/inline.yaml", "--set", "foo=1"], ["inline.yaml: --set foo: unknown key"], ("inline.yaml", "base")),
    "sweep-wrong-type": (["sweep", "{d}/inline.yaml", "--set", "controller.k2=x"],
                         ["inline.yaml: --set controller.k2: Input should be a valid number (got 'x')"], ("inline.yaml", "base")),
    "sweep-section-made": (["sweep", "{d}/inline.yaml", "--set", "controller.k_projection.k_min=200"],
                           ["--set controller.k_projection.k_min: not a field of the dsc controller"], ("inline.yaml", "base")),
    "sweep-cross-field": (["sweep", "{d}/inline.yaml", "--set", "simulation.duration=0.05"],
                          ["(simulation.duration from --set simulation.duration)"], None),
    "sweep-in-a-job": (["sweep", "{d}/inline.yaml", "--axis", "simulation.duration=[0.2, 0.05]", "--set", "metrics.steady_state_start=0.1"],
                       ["--set metrics.steady_state_start: 0.1 must be before the end of the run",
                        "(simulation.duration from --axis simulation.duration)"], ("inline.yaml", "base")),
    "sweep-random-axis": (["sweep", "{d}/inline.yaml", "--set", "axes.random.n=60"],
                          ["--set axes.random.n: --set in sweep sets a field of the scenario under base:, and axes is a key of the sweep file",
                           "random axes: in the sweep file"], ("inline.yaml", "base")),
    "sweep-grid-axis": (["sweep", "{d}/inline.yaml", "--set", "axes.grid.controller.k2=[1, 2]"],
                        ["--set axes.grid.controller.k2:", "replace or add a grid or zip axis with --axis KEY=VALUES"], ("inline.yaml", "base")),
    "sweep-base-head": (["sweep", "{d}/inline.yaml", "--set", "base.plant.M=3"],
                        ["--set base.plant.M:", "write --set plant.M=3"], ("inline.yaml", "base")),
    "sweep-plot-metrics": (["sweep", "{d}/inline.yaml", "--set", "plot_metrics=[settling_time_v]"],
                           ["--set plot_metrics:", "plot_metrics is a key of the sweep file: change it in the file"], None),
    "sweep-swept-key": (["sweep", "{d}/inline.yaml", "--set", "controller.k1=3"],
                        ["--set controller.k1: the axis controller.k1 sets controller.k1 itself, and its value wins over --set",
                         "--axis controller.k1=VALUES"], None),
    "sweep-random-key": (["sweep", "{d}/random.yaml", "--set", "plant.M=3"],
                         ["--set plant.M: the random axis plant.M sets plant.M itself", "axes.random.params"], None),
    "sweep-name": (["sweep", "{d}/inline.yaml", "--set", "name=x"],
                   ["--set name: the sweep sets name itself", "every job is named after the sweep", "so the base's name is never used"], None),
    "sweep-type-axis": (["sweep", "{d}/types.yaml", "--set", "controller.k1=8"],
                        ["--set controller.k1: the axis controller.type starts dsc, nndsc-obs from their own gains",
                         "--axis controller.k1=[8]"], ("types.yaml", "base")),
    "sweep-base-file": (["sweep", "{d}/onfile.yaml", "--set", "plant.M=-1"], ["good.yaml: --set plant.M: Input should be greater"],
                        ("onfile.yaml", "base")),
    "sweep-base-file-own-error": (["sweep", "{d}/onbad.yaml", "--set", "foo=1"],
                                  ["bad.yaml:5: plant.M: Input should be greater", "bad.yaml: --set foo: unknown key"], ("onbad.yaml", "base")),
    # --- tune, falsify: --set sets a key of the search file ---------------------------------
    "tune-base-key": (["tune", "{d}/tune.yaml", "--set", "base.foo=1"], ["tune.yaml: --set base.foo: unknown key"], ("tune.yaml", "base")),
    "tune-scenario-key-at-top": (["tune", "{d}/tune.yaml", "--set", "plant.M=3"], ["--set plant.M:", "write --set base.plant.M=3"], None),
    "tune-base-file": (["tune", "{d}/tune-onfile.yaml", "--set", "base.plant.M=-3"],
                       ["good.yaml: --set base.plant.M: Input should be greater than or equal to 0.001"], ("tune-onfile.yaml", "base")),
    "tune-base-file-own-error": (["tune", "{d}/tune-onbad.yaml", "--set", "base.foo=1"],
                                 ["bad.yaml:5: plant.M: Input should be greater", "bad.yaml: --set base.foo: unknown key"],
                                 ("tune-onbad.yaml", "base")),
    "tune-base-name": (["tune", "{d}/tune.yaml", "--set", "base.name=x"],
                       ["--set base.name: the tune sets name itself", "every member is named after the tune", "so the base's name is never used"], None),
    "tune-member-set": (["tune", "{d}/tune.yaml", "--set", "scenarios.1.set.controller.k2=-3"],
                        ["tune.yaml: --set scenarios.1.set.controller.k2: Input should be greater than 0 (got -3)"], ("tune.yaml", "scenarios")),
    "tune-member-wins": (["tune", "{d}/tune.yaml", "--set", "base.controller.k2=1"],
                         ["--set base.controller.k2: member of scenarios 'two' sets controller.k2 itself"], None),
    "tune-base-value-under-a-member": (["tune", "{d}/tune.yaml", "--set", "base.controller=3"],
                                       ["--set base.controller: member of scenarios 'two' sets controller.k2, inside controller, "
                                        "so controller must stay a section"], None),
    "tune-member-into-a-value": (["tune", "{d}/tune-value.yaml"], ["tune-value.yaml:{line}: scenarios[0].set.plant.k_scale: plant is a value, "
                                                                    "not a section"], None),
    "tune-params-entry": (["tune", "{d}/tune.yaml", "--set", "params.controller.k1.low=20"],
                          ["params.controller.k1: low (20.0) must be below high (10.0) (with --set params.controller.k1.low)"], None),
    "tune-params-new": (["tune", "{d}/tune.yaml", "--set", "params.controller.k9={low: 1, high: 2}"],
                        ["tune.yaml: --set params.controller.k9: not a field of the scenario"], ("tune.yaml", "params")),
    "falsify-base-key": (["falsify", "{d}/falsify.yaml", "--set", "base.foo=1"], ["falsify.yaml: --set base.foo: unknown key"],
                         ("falsify.yaml", "base")),
    # --- compare: --set sets the compared scenario or a gain ---------------------------------
    "compare-scenario-head": (["compare", "-c", "{d}/compare.yaml", "--set", "scenario.plant.M=3"],
                              ["--set scenario.plant.M:", "write --set plant.M=3"], ("compare.yaml", "scenario")),
    "compare-gains-head": (["compare", "-c", "{d}/compare.yaml", "--set", "gains.dsc.k1=3"], ["--set gains.dsc.k1:", "write --set dsc.k1=3"], None),
    "compare-controllers": (["compare", "-c", "{d}/compare.yaml", "--set", "controllers=[dsc]"],
                            ["--set controllers:", "the controllers are chosen by name"], None),
    "compare-variants": (["compare", "-c", "{d}/compare.yaml", "--set", "variants.0.set.plant.k_scale=3"],
                         ["--set variants.0.set.plant.k_scale:", "variants is a key of the compare file: change it in the file"], None),
    "compare-variant-wins": (["compare", "-c", "{d}/compare.yaml", "--set", "plant.k_scale=3"],
                             ["--set plant.k_scale: variant 'a' sets plant.k_scale itself"], None),
    "compare-value-under-a-variant": (["compare", "-c", "{d}/compare.yaml", "--set", "plant=3"],
                                      ["--set plant: variant 'a' sets plant.k_scale, inside plant, so plant must stay a section"], None),
    "compare-variant-replaces": (["compare", "-c", "{d}/compare.yaml", "--set", "disturbances=[]"],
                                 ["--set disturbances: variant 'b' sets disturbances itself"], None),
    "compare-mapping-gives-a-variants-key": (["compare", "-c", "{d}/compare.yaml", "--set", "plant={M: 12, k_scale: 3}"],
                                             ["--set plant: variant 'a' sets plant.k_scale itself", "over the k_scale"], None),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_an_override_is_named_as_the_option(runner, tmp_path, case):
    argv, fragments, not_at = CASES[case]
    d = tmp_path / "in"
    d.mkdir()
    _files(d)
    out = tmp_path / "results"
    res = runner.invoke(app, [a.replace("{d}", str(d)) for a in argv] + ["-o", str(out)], env={"COLUMNS": "300"})
    text = res.output
    assert res.exit_code == 2, text
    assert text.splitlines()[0] == CFG, text
    assert "Traceback" not in text, text
    for f in fragments:
        if "{line}" in f:  # the line that wrote the member's key
            f = f.replace("{line}", str(next(i for i, ln in enumerate((d / "tune-value.yaml").read_text().splitlines(), 1)
                                             if "plant.k_scale:" in ln)))
        assert f in text, (f, text)
    if not_at is not None:  # the file's line is not named for the overridden key
        name, key = not_at
        assert not re.search(rf"{re.escape(name)}:{_line(d, name, key)}: ", text), text
    assert not out.exists() or list(out.iterdir()) == []


def test_an_override_that_is_fine_runs(runner, tmp_path):
    """The same mechanism lets good overrides through: a --set of a base read from its file
    runs, and the resolved config.yaml of the sweep holds the value set."""
    d = tmp_path / "in"
    d.mkdir()
    _files(d)
    res = runner.invoke(app, ["sweep", str(d / "onfile.yaml"), "--set", "controller.k2=7", "-o", str(tmp_path / "r"), "--no-plots",
                              "--jobs", "1"])  # the override is resolved in the parent: no worker needed
    assert res.exit_code == 0, res.output
    (folder,) = (tmp_path / "r").iterdir()
    assert yaml.safe_load((folder / "config.yaml").read_text())["base"]["controller"]["k2"] == 7


def test_a_type_axis_keeps_what_reaches_every_type(runner, tmp_path):
    """k_projection is kept for every NNDSC type and DSC has none: such a --set reaches all
    the jobs that have the field, so it is not refused."""
    d = tmp_path / "in"
    d.mkdir()
    _files(d)
    res = runner.invoke(app, ["sweep", str(d / "types.yaml"), "--set", "controller.k_projection.k_min=0.05", "--dry-run"])
    assert res.exit_code == 0, res.output


def test_a_key_into_a_mapping_of_dotted_names_is_one_entry():
    data = {"params": {"controller.k1": {"low": 1, "high": 2}}, "scenarios": [{"label": "a", "set": {}}]}
    assert overrides.key_loc("params.controller.k1.low", TuneConfig, data) == ("params", "controller.k1", "low")
    assert overrides.key_loc("params.plant.M", TuneConfig, data) == ("params", "plant.M")  # a new entry: the rest of the key
    assert overrides.key_loc("scenarios.0.set.sensors.noise.seed", TuneConfig, data) == ("scenarios", 0, "set", "sensors.noise.seed")
    assert overrides.key_loc("base.sensors.noise.seed", TuneConfig, data) == ("base", "sensors", "noise", "seed")
    overrides.set_dotted(data, "scenarios.0.set.sensors.noise.seed=4", TuneConfig)
    assert data["scenarios"][0]["set"] == {"sensors.noise.seed": 4}


def test_a_document_built_on_another_keeps_the_options_of_its_source():
    """A member's data (``base`` of the search file, at the top) keep the option that set
    ``base.foo`` in the file; a path that the member maps itself wins."""
    src = Document(Path("t.yaml"), {}, {("base",): 3}, {}, {("base", "foo"): ("--set base.foo",), ("base", "k"): ("--set base.k",)})
    doc = src.within({"foo": 1, "k": 2}, {(): ("base",), ("k",): ("scenarios", 0, "set", "k")})
    assert doc.source(("foo",)) == (("--set base.foo",), 1)
    assert doc.source(("k",)) == (("scenarios", 0, "set", "k"), 1)
    assert messages.shown(doc, ("foo",)) == "--set base.foo"
    assert doc.line_of(("other",)) == 3  # the rest: where the base was written


def test_a_mapping_without_a_variants_key_still_runs(runner, tmp_path):
    """``--set plant={M: 12}`` gives no key a variant sets (k_scale): it runs."""
    _files(tmp_path)
    res = runner.invoke(app, ["compare", "-c", str(tmp_path / "compare.yaml"), "--set", "plant={M: 12}",
                              "--no-plots", "-o", str(tmp_path / "r")])
    assert res.exit_code in (0, 1), res.output          # ran (1: a run not ok), not refused
    (folder,) = list((tmp_path / "r").iterdir())
    assert "M: 12" in (folder / "config.yaml").read_text()


EXPECT = "expectations are read from the file by wmrctl check, and no run uses them"


@pytest.mark.parametrize("argv, option", [
    (["simulate", "{root}/configs/paper/nominal-dsc.yaml", "--set", "expect.rtol=1"], "--set expect.rtol"),
    (["simulate", "{root}/configs/paper/nominal-dsc.yaml", "expect={{}}"], "--set expect"),
    (["compare", "dsc", "--set", "expect.rtol=1"], "--set expect.rtol"),
    (["reproduce", "--set", "expect.values={{}}"], "--set expect.values"),
    (["sweep", "{d}/inline.yaml", "--set", "expect.rtol=1"], "--set expect.rtol"),
    (["sweep", "{d}/inline.yaml", "--axis", "expect.rtol=[1,2]"], "--axis expect.rtol"),
    (["tune", "{d}/tune.yaml", "--set", "base.expect.rtol=1"], "--set base.expect.rtol"),
    (["tune", "{d}/tune.yaml", "--set", "expect.rtol=1"], "--set expect.rtol"),
    (["falsify", "{d}/falsify.yaml", "--set", "base.expect.atol=1"], "--set base.expect.atol"),
])
def test_an_override_of_the_expectations_is_refused(runner, tmp_path, argv, option):
    """``expect:`` is what `wmrctl check` compares against, read from the file; no run
    reads it, so an override of it changed nothing but the folder's name (it ran, exit 0,
    in every command)."""
    _files(tmp_path)
    root = Path(__file__).resolve().parent.parent
    out = tmp_path / "r"
    res = runner.invoke(app, [a.format(d=tmp_path, root=root) for a in argv] + ["-o", str(out)])
    assert res.exit_code == 2, res.output
    assert f"{option}: {EXPECT}" in " ".join(res.output.split())
    assert not out.exists() or not any(out.iterdir())


def test_an_axis_of_the_expectations_in_a_sweep_file_is_named_at_its_line(runner, tmp_path):
    (tmp_path / "sw.yaml").write_text(yaml.safe_dump(
        {"name": "sw", "base": {"controller": {"type": "dsc"}, **SHORT}, "axes": {"grid": {"expect.rtol": [1, 2]}}},
        sort_keys=False))
    res = runner.invoke(app, ["sweep", str(tmp_path / "sw.yaml"), "-o", str(tmp_path / "r")])
    assert res.exit_code == 2, res.output
    line = _line_of(tmp_path / "sw.yaml", "expect.rtol")
    assert f"sw.yaml:{line}: axes.grid.expect.rtol: {EXPECT}" in " ".join(res.output.split())


def _line_of(path: Path, text: str) -> int:
    return next(i for i, ln in enumerate(path.read_text().splitlines(), 1) if text in ln)
