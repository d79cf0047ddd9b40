"""Faults: signals, full disks, unwritable places, stale temporary folders, odd names."""
import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from wmrctl.cli import app

ROOT = Path(__file__).resolve().parent.parent


def _entries(d: Path):
    return sorted(p.name for p in d.iterdir()) if d.exists() else []


def _long_scenario(tmp_path) -> Path:
    cfg = tmp_path / "long.yaml"
    cfg.write_text("name: long\ncontroller: {type: nndsc-obs}\ndisturbances: [{type: friction}]\n"
                   "simulation: {duration: 600}\noutput: {sample_interval: 0.001}\n")
    return cfg


def _long_sweep(tmp_path) -> Path:
    cfg = tmp_path / "sweep.yaml"
    cfg.write_text(yaml.safe_dump({"name": "long", "base": {"controller": {"type": "nndsc-obs"}, "simulation": {"duration": 20}},
                                   "axes": {"grid": {"plant.k_scale": "linspace(0.5, 3, 400)"}}}))
    return cfg


CASES = {
    "simulate": lambda tmp: ["simulate", str(_long_scenario(tmp))],
    "compare": lambda tmp: ["compare", "dsc", "nndsc", "nndsc-obs", "--config", str(_long_scenario(tmp))],
    "sweep": lambda tmp: ["sweep", str(_long_sweep(tmp)), "--jobs", "2"],
}


@pytest.mark.slow
@pytest.mark.parametrize("command", sorted(CASES))
@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_signal_leaves_no_folder(tmp_path, command, sig, code):
    out = tmp_path / "results"
    args = [sys.executable, "-m", "wmrctl", *CASES[command](tmp_path), "--results-dir", str(out)]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "COLUMNS": "200"})
    deadline = time.time() + 120
    while time.time() < deadline and not any(n.startswith(".tmp-") for n in _entries(out)):
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()
    time.sleep(0.5)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == code, (stdout, stderr)
    assert "nothing was kept" in stderr
    assert "Traceback" not in stderr and "Warning" not in stderr, stderr
    assert _entries(out) == [], _entries(out)


def test_full_disk_while_writing_leaves_nothing(runner, tmp_path, monkeypatch):
    import wmrctl.outputs.storage.folders as R

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(R, "write_columns", full)
    out = tmp_path / "r"
    res = runner.invoke(app, ["simulate", str(ROOT / "configs" / "paper" / "nominal-dsc.yaml"), "-o", str(out)])
    assert res.exit_code == 3, res.output
    assert "No space left on device" in res.output
    assert _entries(out) == []


def test_results_dir_that_cannot_be_made(runner, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = runner.invoke(app, ["simulate", str(ROOT / "configs" / "paper" / "nominal-dsc.yaml"), "-o", str(blocker / "sub")])
    assert res.exit_code == 3, res.output
    assert "cannot write results" in res.output


def test_dead_temporary_folders_are_removed_whatever_their_age(runner, tmp_path):
    """No process holds their lock: both are dead runs' leftovers, old or fresh (the rule
    is the lock, never the age; a live run's folder is kept: tests/test_faults_io.py)."""
    out = tmp_path / "r"
    stale = out / ".tmp-old-1-abc"
    fresh = out / ".tmp-other-2-def"
    stale.mkdir(parents=True)
    fresh.mkdir()
    (fresh / ".lock").write_text("")
    old = time.time() - 7200
    os.utime(stale, (old, old))
    cfg = tmp_path / "s.yaml"
    cfg.write_text("name: s\ncontroller: {type: dsc}\nsimulation: {duration: 6}\n")
    assert runner.invoke(app, ["simulate", str(cfg), "-o", str(out), "--no-plots"]).exit_code == 0
    names = _entries(out)
    assert [n for n in names if n.startswith(".")] == []
    assert len(names) == 1 and names[0].endswith("-s")


def test_two_runs_in_the_same_second_get_distinct_folders(tmp_path):
    from datetime import datetime

    from wmrctl.outputs.storage import folders as results

    stamp = datetime(2026, 1, 1, 12, 0, 0)
    paths = []
    for _ in range(3):
        with results.staging(tmp_path, "same", stamp) as (tmp, holder):
            (tmp / "f").write_text("x")
        paths.append(holder["path"].name)
    assert paths == ["20260101-120000-same", "20260101-120000-same-2", "20260101-120000-same-3"]


@pytest.mark.parametrize("name", ["../up", "/abs", "a/b", "a b", ".hidden", "", "x" * 81, "ä"])
def test_names_that_would_escape_or_confuse_the_results_dir(runner, tmp_path, name):
    cfg = tmp_path / "n.yaml"
    cfg.write_text(yaml.safe_dump({"name": name}))
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(tmp_path / "r")])
    assert res.exit_code == 2, res.output
    assert "name" in res.output
    assert not (tmp_path / "r").exists()


def test_step_too_large_warns_and_names_the_bound(runner, tmp_path):
    cfg = tmp_path / "s.yaml"
    cfg.write_text("name: s\ncontroller: {type: nndsc}\nsimulation: {dt: 0.01, duration: 6}\n")
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(tmp_path / "r"), "--no-plots"])
    assert "warning" in res.output and "controller.tau" in res.output and "0.005" in res.output


def test_output_of_gigabytes_is_refused(runner, tmp_path):
    cfg = tmp_path / "s.yaml"
    cfg.write_text("name: s\nsimulation: {duration: 20000}\noutput: {sample_interval: 0.001}\n")
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(tmp_path / "r")])
    assert res.exit_code == 2 and "GiB" in res.output and "output.sample_interval" in res.output
    assert not (tmp_path / "r").exists()


def test_huge_sweep_needs_yes(runner, tmp_path):
    cfg = tmp_path / "sw.yaml"
    cfg.write_text(yaml.safe_dump({"name": "huge", "axes": {"grid": {
        "plant.k_scale": "linspace(0.5, 3, 1000)", "plant.c_scale": "linspace(0.5, 3, 1000)"}}}))
    res = runner.invoke(app, ["sweep", str(cfg), "-o", str(tmp_path / "r")])
    assert res.exit_code == 2 and "1,000,000 jobs" in res.output and "--yes" in res.output
    assert not (tmp_path / "r").exists()


def test_every_command_has_help_with_an_example(runner):
    for cmd in ("simulate", "compare", "sweep", "check", "reproduce", "validate", "schema"):
        res = runner.invoke(app, [cmd, "--help"])
        assert res.exit_code == 0 and "Example: wmrctl" in res.output, cmd
