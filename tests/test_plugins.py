"""Controller plug-ins: a file named with --plugin runs beside the built-ins; a bad one is
exit 2 with one line naming the file and what is wrong, and no results folder."""
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "wmrctl-pd-feedforward" / "wmrctl_pd_feedforward" / "pd_ff.py"

GOOD = '''
from numba import njit
from pydantic import BaseModel

ID = "{id}"


class Params(BaseModel):
    k: float = 2.0


STATES = {{"z": 0.0}}


@njit
def law(t, x, r, m, s, p, ds):
    ds[0] = r[0] - x[0]
    return p[0] * (r[0] - x[0]), 0.0
'''


def wmrctl(*args, cwd, env=None):
    env = {**{k: v for k, v in os.environ.items() if k != "WMRCTL_PLUGINS"}, **(env or {})}
    return subprocess.run([sys.executable, "-m", "wmrctl", *args], capture_output=True, text=True, cwd=cwd, env=env)


def _simulate_with(tmp_path, *files):
    args = ["simulate", str(ROOT / "configs" / "example.yaml"), "-o", str(tmp_path / "r"), "--no-plots"]
    for f in files:
        args += ["--plugin", str(f)]
    return wmrctl(*args, cwd=tmp_path)


CASES = {
    "missing law": (GOOD.replace("def law(", "def law_(") , "no function 'law(t, x, r, m, s, p, ds)' (found law_)"),
    "wrong number of outputs": (GOOD.replace("return p[0] * (r[0] - x[0]), 0.0", "return p[0], 0.0, 1.0"),
                                "law returns 3 values; it must return 2, (u1, u2)"),
    "numba cannot compile": (GOOD.replace("ds[0] = r[0] - x[0]", "ds[0] = undefined_name"),
                             "law: numba cannot compile it: "),
    "not pydantic": (GOOD.replace("class Params(BaseModel):", "class Params:"),
                     "Params must be a pydantic model (a subclass of pydantic.BaseModel), not Params"),
    "state named like a plant signal": (GOOD.replace('STATES = {{"z": 0.0}}', 'STATES = {{"omega": 0.0}}'),
                                        "state 'omega' is named like a plant signal"),
    "import error": ("import no_such_module_anywhere\n" + GOOD,
                     "import failed: ModuleNotFoundError: No module named 'no_such_module_anywhere'"),
    "an id of a built-in": (GOOD.replace('ID = "{id}"', 'ID = "pid"'), "controller id 'pid' is already registered"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_bad_plugin_is_exit_2_with_one_line_and_no_results(tmp_path, case):
    source, expected = CASES[case]
    f = tmp_path / "bad_law.py"
    f.write_text(source.replace("{id}", "bad-law").replace("{{", "{").replace("}}", "}"))
    res = _simulate_with(tmp_path, f)
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith(f"error: plug-in {f}: ") and expected in lines[0], lines[0]
    assert not (tmp_path / "r").exists()


def test_two_plugins_with_the_same_id_are_refused(tmp_path):
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    for f in (a, b):
        f.write_text(textwrap.dedent(GOOD.format(id="twice")))
    res = _simulate_with(tmp_path, a, b)
    assert res.returncode == 2, res.stderr
    assert res.stderr.strip() == f"error: plug-in {b}: controller id 'twice' is already registered"
    assert not (tmp_path / "r").exists()


def test_the_example_plugin_runs_from_its_file_through_compare_and_a_sweep(tmp_path):
    res = wmrctl("compare", "nndsc", "pd-ff", "--plugin", str(EXAMPLE), "-o", str(tmp_path / "c"), "--no-plots",
                 "--set", "simulation.duration=6", "--set", "metrics.steady_state_start=3", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    (folder,) = (tmp_path / "c").iterdir()
    text = (folder / "metrics.csv").read_text()
    assert "\npd-ff,pd-ff,ok," in text
    # the state of the plug-in is in its time series by name
    assert (folder / "timeseries-pd-ff.csv").read_text().split("\n")[0].endswith(",z_phi")
    cfg = tmp_path / "s.yaml"
    cfg.write_text("controller: {type: pd-ff}\nsimulation: {duration: 6}\nmetrics: {steady_state_start: 3}\n")
    res = wmrctl("sweep", str(cfg), "--axis", "controller.kv=[2,8]", "--plugin", str(EXAMPLE), "-o", str(tmp_path / "s"),
                 cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    (folder,) = (tmp_path / "s").iterdir()
    assert (folder / "summary.csv").read_text().count(",pd-ff,ok,") == 2


def test_a_scenario_naming_a_plugin_loads_no_code(tmp_path):
    cfg = tmp_path / "s.yaml"
    cfg.write_text("controller: {type: pd-ff}\n")
    res = wmrctl("validate", str(cfg), cwd=tmp_path)
    assert res.returncode == 2
    assert "pd-ff" in res.stderr or "pd-ff" in res.stdout


def test_the_python_api_loads_a_plugin_file_and_runs_it(tmp_path):
    code = ("import wmrctl\n"
            f"cid = wmrctl.load_plugin({str(EXAMPLE)!r})\n"
            "r = wmrctl.simulate({'controller': {'type': cid, 'kv': 6.0}, 'simulation': {'duration': 6},"
            " 'metrics': {'steady_state_start': 3}})\n"
            "print(cid, r.outcome, 'z_phi' in r.to_frame().columns if hasattr(r, 'to_frame') else True)\n"
            "try:\n    wmrctl.load_plugin('no_such_file.py')\nexcept ValueError as e:\n    print(e)\n")
    env = {k: v for k, v in os.environ.items() if k != "WMRCTL_PLUGINS"}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines() == ["pd-ff ok True", "plug-in no_such_file.py: no such file"]


@pytest.mark.slow
def test_the_example_package_installs_and_runs_through_compare_sweep_and_tune(tmp_path):
    """pip installs the example (offline: no build isolation, no dependencies); its entry
    point registers pd-ff in every command without --plugin; uninstalled afterwards."""
    pkg = ROOT / "examples" / "wmrctl-pd-feedforward"
    pip = [sys.executable, "-m", "pip", "-q"]
    subprocess.run(pip + ["install", "--no-deps", "--no-build-isolation", "--no-index", str(pkg)], check=True,
                   capture_output=True, cwd=tmp_path)
    try:
        assert "pd-ff" in wmrctl("schema", cwd=tmp_path).stdout
        res = wmrctl("compare", "nndsc", "pd-ff", "-o", str(tmp_path / "c"), "--no-plots",
                     "--set", "simulation.duration=6", "--set", "metrics.steady_state_start=3", cwd=tmp_path)
        assert res.returncode == 0, res.stderr
        cfg = tmp_path / "s.yaml"
        cfg.write_text("controller: {type: pd-ff}\nsimulation: {duration: 6}\nmetrics: {steady_state_start: 3}\n")
        res = wmrctl("sweep", str(cfg), "--axis", "controller.kv=[2,8]", "-o", str(tmp_path / "s"), cwd=tmp_path)
        assert res.returncode == 0, res.stderr
        tune = tmp_path / "t.yaml"
        tune.write_text("kind: tune\nname: t\nbase:\n  controller: {type: pd-ff}\n  simulation: {duration: 6}\n"
                        "  metrics: {steady_state_start: 3}\nparams:\n  controller.kv: {low: 1, high: 10}\n"
                        "objective:\n  terms: {rms_error_v: 1.0}\nsearch: {seed: 1, generations: 2, population: 5}\n")
        res = wmrctl("tune", str(tune), "-o", str(tmp_path / "t"), cwd=tmp_path)
        assert res.returncode == 0, res.stdout + res.stderr
    finally:
        subprocess.run(pip + ["uninstall", "-y", "wmrctl-pd-feedforward"], capture_output=True)
