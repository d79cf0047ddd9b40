"""`wmrctl warmup`: every kernel a config can use is built once, in parallel, into the
disk cache; later commands (and a second warmup) then compile nothing."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from wmrctl.cli import app

ROOT = Path(__file__).resolve().parent.parent
COMPILE_LINE = "compiling the simulation kernels once for this machine"


def _wmrctl(args, env_extra, tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("WMRCTL_CACHE_DIR", "NUMBA_CACHE_DIR", "WMRCTL_NO_CACHE")}
    env.update(env_extra)
    return subprocess.run([sys.executable, "-m", "wmrctl", *args], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=900)


def _shipped_scenarios():
    from wmrctl.scenario.compare import scenarios
    from wmrctl.scenario.formats import load_compare, validate_any
    from wmrctl.scenario.loader import load, read
    from wmrctl.scenario.schema import Scenario

    for path in sorted((ROOT / "configs").rglob("*.yaml")):
        kind = validate_any(read(path))
        if kind == "scenario":
            yield path, load(path, Scenario, None)
        elif kind == "compare":
            for sc in scenarios(load_compare(path, []), path)[0]:
                yield path, sc


def test_warmup_builds_the_kernel_of_every_shipped_scenario_and_compare():
    from wmrctl.engine.pack import params
    from wmrctl.engine.warmup import kernel_scenarios
    from wmrctl.physics.slots import P_CTRL, P_CTRL_EVERY

    built = kernel_scenarios()
    seen = set()
    for path, sc in _shipped_scenarios():
        p = params(sc)
        key = (int(p[P_CTRL]), bool(p[P_CTRL_EVERY] > 0.0))
        assert key in built, f"{path}: {sc.name} runs a kernel warmup does not build: {key}"
        seen.add(key)
    assert len(seen) >= 4          # both controllers' codes, continuous and sampled-data, are shipped
    for key, sc in built.items():  # each scenario warmup runs selects the kernel it is listed for
        p = params(sc)
        assert (int(p[P_CTRL]), bool(p[P_CTRL_EVERY] > 0.0)) == key


def test_warmup_jobs_below_one_is_a_usage_error(runner):
    res = runner.invoke(app, ["warmup", "--jobs", "0"])
    assert res.exit_code == 2


def test_warmup_without_a_kernel_cache_says_so_compiles_nothing_and_succeeds(tmp_path):
    res = _wmrctl(["warmup"], {"WMRCTL_NO_CACHE": "1"}, tmp_path)
    assert res.returncode == 0, res.stderr
    assert "no kernel cache" in res.stderr and "live only there" in res.stderr
    assert COMPILE_LINE not in res.stderr


@pytest.mark.slow
def test_after_warmup_neither_a_second_warmup_nor_simulate_compiles(tmp_path):
    env = {"WMRCTL_CACHE_DIR": str(tmp_path / "cache")}
    first = _wmrctl(["warmup", "--jobs", "2"], env, tmp_path)
    assert first.returncode == 0, first.stderr
    assert first.stderr.count(COMPILE_LINE) == 1           # one line, though two workers compiled
    from wmrctl.scenario import schema  # noqa: F401 - registers the baselines
    from wmrctl.scenario.controllers import REGISTRY

    n = 2 * len({spec.code for spec in REGISTRY.values()})   # continuous and sampled-data; *-obs shares its base's law
    assert f"compiled {n} of {n} kernels" in first.stdout
    assert str(tmp_path / "cache") in first.stdout          # says where the cache is

    again = _wmrctl(["warmup"], env, tmp_path)
    assert again.returncode == 0, again.stderr
    assert COMPILE_LINE not in again.stderr
    assert f"already compiled: {n} loaded" in again.stdout

    for args in (["simulate", "configs/example.yaml"], ["compare", "--config", "configs/robot/pioneer-3dx-100hz.yaml"]):
        run = _wmrctl([*args, "--no-plots", "-o", str(tmp_path / "results")], env, tmp_path)
        assert run.returncode in (0, 1), run.stderr
        assert COMPILE_LINE not in run.stderr, f"{args} compiled after warmup"
