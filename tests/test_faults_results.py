"""Fault cases of the results folders (docs/reliability.md, fault rows 84 on): an
unusable destination found before any work, manifest times with their UTC offset, and
file names that are not UTF-8.

As in ``tests/test_faults_io.py``, each case asserts the exit code, the first line of
the message, that no traceback is printed and the listing of what is left.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from test_faults_io import ROOT, env, fill, listing, mount_tmpfs, no_traceback, remount_ro, short_cfg, umount

# ---------------------------------------------------------------- 84. the destination, before the work
# Every command that writes results, and its destination option.  The engine entry
# (every run packs a batch first), the sweep's worker pool and the figure drawing are
# replaced by a recorder that refuses: a command that started any work before finding
# its destination unusable records it (and fails with another exit code).
COMMANDS = {
    "sweep": lambda cfg, d: ["sweep", cfg, "--axis", "controller.k1=[5,10]", "--jobs", "2", "--no-plots", "-o", d],
    "simulate": lambda cfg, d: ["simulate", cfg, "--no-plots", "-o", d],
    "compare": lambda cfg, d: ["compare", "dsc", "nndsc", "--config", cfg, "--no-plots", "-o", d],
    "reproduce": lambda cfg, d: ["reproduce", "--no-plots", "-o", d],
    "tune": lambda cfg, d: ["tune", str(ROOT / "configs/search/tune-nndsc-obs-friction.yaml"), "--jobs", "1", "-o", d],
    "falsify": lambda cfg, d: ["falsify", str(ROOT / "configs/search/falsify-printed-law.yaml"), "--jobs", "1", "-o", d],
    "check": lambda cfg, d: ["check", str(ROOT / "configs/paper/nominal-dsc.yaml"), "--junit", f"{d}/j.xml"],
    "plot": lambda run, d: ["plot", run, "-o", d],
}


@pytest.fixture
def work(monkeypatch):
    """What ran: each entry names a piece of work that started."""
    from wmrctl.engine import executor, pack
    from wmrctl.outputs import figures

    started: list[str] = []

    def refuse(what):
        def f(*a, **k):
            started.append(what)
            raise RuntimeError(f"{what} started before the destination was checked")
        return f

    monkeypatch.setattr(pack, "batch", refuse("engine"))
    monkeypatch.setattr(executor, "local_pool", refuse("worker pool"))
    monkeypatch.setattr(figures, "draw", refuse("figures"))
    return started


def _destination(tmp_path: Path, kind: str) -> tuple[Path, str, Path]:
    """``(results dir, the reason the message gives, the folder whose listing must not
    change)``; a read-only folder is a read-only tmpfs for root (who may write into a
    0555 folder), a 0555 folder otherwise."""
    if kind == "read-only":
        d = tmp_path / "ro"
        if os.geteuid() == 0:
            mount_tmpfs(d)
            remount_ro(d)
        else:
            d.mkdir()
            d.chmod(0o555)
        return d, "not writable", d
    if kind == "file":
        d = tmp_path / "out"
        d.write_text("precious\n")
        return d, "it exists and is not a directory", tmp_path
    if kind == "dangling-parent":
        p = tmp_path / "p"
        p.symlink_to(tmp_path / "nowhere")
        return (p / "a" / "b", f"{p} is a symbolic link to {tmp_path / 'nowhere'}, which does not exist "
                               "(create the target or remove the link)", tmp_path)
    d = tmp_path / "small"                     # full: a 64 KiB tmpfs filled up
    mount_tmpfs(d)
    fill(d)
    return d, "No space left on device", d


@pytest.mark.parametrize("kind", ["read-only", "file", "dangling-parent", "full"])
@pytest.mark.parametrize("command", list(COMMANDS))
def test_an_unusable_destination_is_found_before_any_work(tmp_path, runner, work, command, kind):
    from wmrctl.cli import app

    cfg = str(short_cfg(tmp_path))
    if command == "plot":                      # a saved run to draw again, made before the engine is refused
        out = subprocess.run([sys.executable, "-m", "wmrctl", "simulate", cfg, "--no-plots", "-o", str(tmp_path / "r")],
                             capture_output=True, text=True, env=env(), timeout=120)
        assert out.returncode == 0, out.stderr
        (run,) = (tmp_path / "r").iterdir()
        cfg = str(run)
    d, why, watched = _destination(tmp_path, kind)
    try:
        before = listing(watched)
        res = runner.invoke(app, COMMANDS[command](cfg, str(d)))
        after = listing(watched)
    finally:
        if kind in ("read-only", "full") and os.geteuid() == 0:
            umount(d)
    if command == "check":                      # a file: the reason of the file's own write
        why = {"read-only": "Read-only file system" if os.geteuid() == 0 else "Permission denied",
               "file": f"{d} exists and is not a directory"}.get(kind, why)
    head = f"{d}/j.xml" if command == "check" else f"results directory {d}"
    lines = [ln for ln in res.output.splitlines() if ln.strip() and not ln.startswith("experiments from ")]
    assert (res.exit_code, lines[:1]) == (3, [f"error: cannot write {head}: {why}"]), res.output
    assert work == [], res.output               # no run, no worker, no figure (was: all the jobs, then exit 3)
    assert len(lines) == 1, res.output          # the one line: no progress bar, no job line before it
    no_traceback(res.output)
    assert after == before                      # nothing made, nothing left (the probe file removed)


def test_the_check_leaves_no_probe_and_makes_no_folder(tmp_path):
    """The check before the run writes a probe into the deepest folder that exists and
    removes it; a missing results directory is not made by it (a config error after it
    must leave no folder)."""
    from wmrctl.outputs.folders import verify_destination

    d = tmp_path / "a" / "b"
    assert verify_destination(d) == d
    assert listing(tmp_path) == []
    f = tmp_path / "x.xml"
    assert verify_destination(f, file=True) == f and listing(tmp_path) == []


def test_the_check_at_the_end_still_runs(tmp_path, runner, monkeypatch):
    """The directory can change during a run: a results directory that became a file
    while ``tune`` searched is still exit 3 when the folder is made, the file untouched."""
    from wmrctl.cli import app
    from wmrctl.experiments import tune

    d = tmp_path / "out"
    d.mkdir()

    def search_then_replaced(*a, **k):          # the search (not run here), during which d is replaced
        d.rmdir()
        d.write_text("precious\n")

    monkeypatch.setattr(tune, "tune", search_then_replaced)
    res = runner.invoke(app, ["tune", str(ROOT / "configs/search/tune-nndsc-obs-friction.yaml"), "-j", "1", "-o", str(d)])
    assert res.exit_code == 3, res.output
    assert res.output.splitlines()[-1] == f"error: cannot write results directory {d}: it exists and is not a directory"
    assert d.read_text() == "precious\n"


# ---------------------------------------------------------------- 85. manifest times with their UTC offset
@pytest.fixture
def zone(monkeypatch):
    """``zone(name)`` makes ``name`` the local time zone of this process (``TZ`` and
    ``time.tzset``); the original zone is put back afterwards."""
    import time

    def set_zone(name: str) -> None:
        monkeypatch.setenv("TZ", name)
        time.tzset()

    yield set_zone
    monkeypatch.undo()
    time.tzset()


def _manifest(folder: Path) -> dict:
    import json

    return json.loads((folder / "manifest.json").read_text(encoding="utf-8"))


def test_manifest_start_carries_its_offset_and_runs_orders_by_instant(tmp_path, runner, zone):
    """Tokyo (UTC+9, no summer time) runs first, New York (UTC-5 in December) second: by
    their folder names (local times) New York's comes first; by their start instants,
    which the offsets make comparable, Tokyo's.  ``runs`` lists them in the order they ran."""
    import json
    from datetime import datetime, timedelta

    from wmrctl.cli import app

    cfg, out = str(short_cfg(tmp_path)), tmp_path / "r"
    zone("Asia/Tokyo")
    assert runner.invoke(app, ["simulate", cfg, "--no-plots", "-o", str(out)]).exit_code == 0
    zone("America/New_York")
    assert runner.invoke(app, ["simulate", cfg, "--no-plots", "-o", str(out)]).exit_code == 0
    starts = {}
    for f in out.iterdir():
        t = datetime.fromisoformat(_manifest(f)["started"])
        assert t.tzinfo is not None, f                      # was: a naive local time
        starts[t.utcoffset()] = (t, f.name)
    tokyo, new_york = starts[timedelta(hours=9)], starts[timedelta(hours=-5)]   # each zone's own offset
    assert tokyo[0] <= new_york[0] and new_york[1] < tokyo[1]   # ran first, but its local name sorts last
    res = runner.invoke(app, ["runs", str(out), "--json"])
    assert res.exit_code == 0, res.output
    assert [Path(r["folder"]).name for r in json.loads(res.output)] == [tokyo[1], new_york[1]]


@pytest.mark.parametrize("tz, kept", [("UTC", True), ("Asia/Tokyo", False)])
def test_a_start_without_offset_is_local_time(tmp_path, runner, zone, tz, kept):
    """A format 1 manifest written before the offset (``"started": "2026-12-13T10:00:00"``)
    is read as local time: 10:00 in UTC is after 09:30Z, 10:00 in Tokyo (01:00Z) is not."""
    import json

    from wmrctl.cli import app

    out = tmp_path / "r"
    assert runner.invoke(app, ["simulate", str(short_cfg(tmp_path)), "--no-plots", "-o", str(out)]).exit_code == 0
    (f,) = out.iterdir()
    m = _manifest(f)
    m["started"] = "2026-12-13T10:00:00"
    (f / "manifest.json").write_text(json.dumps(m, indent=2) + "\n", encoding="utf-8")
    zone(tz)
    res = runner.invoke(app, ["runs", str(out), "--since", "2026-12-13T09:30+00:00", "--json"])
    assert res.exit_code == 0, res.output
    assert len(json.loads(res.output)) == (1 if kept else 0)
