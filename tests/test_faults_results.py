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
    from wmrctl.outputs.report import figures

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
    if kind == "device":                       # found after the fix, as the next two: a character device
        return Path("/dev/null"), "it exists and is not a directory", tmp_path
    if kind == "no-inodes":                    # blocks free, but no inode for a new file or folder
        d = tmp_path / "small"
        mount_tmpfs(d, "1m,nr_inodes=3")
        n = 0
        while True:
            try:
                (d / f"f{n}").touch()
                n += 1
            except OSError:
                break
        return d, "No space left on device", d
    d = tmp_path / "small"                     # full: a 64 KiB tmpfs filled up
    mount_tmpfs(d)
    fill(d)
    return d, "No space left on device", d


@pytest.mark.parametrize("kind", ["read-only", "file", "dangling-parent", "full", "device", "no-inodes"])
@pytest.mark.parametrize("command", [pytest.param(c, marks=pytest.mark.slow) if c == "plot" else c for c in COMMANDS])  # plot: a saved run made in a subprocess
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
        if kind in ("read-only", "full", "no-inodes") and os.geteuid() == 0:
            umount(d)
    if command == "check":                      # a file: the reason of the file's own write
        why = {"read-only": "Read-only file system" if os.geteuid() == 0 else "Permission denied",
               "file": f"{d} exists and is not a directory", "device": f"{d} exists and is not a directory"}.get(kind, why)
    head = f"{d}/j.xml" if command == "check" else f"results directory {d}"
    lines = [ln for ln in res.output.splitlines() if ln.strip() and not ln.startswith("experiments from ")]
    assert (res.exit_code, lines[:1]) == (3, [f"error: cannot write {head}: {why}"]), res.output
    assert work == [], res.output               # no run, no worker, no figure (was: all the jobs, then exit 3)
    assert len(lines) == 1, res.output          # the one line: no progress bar, no job line before it
    no_traceback(res.output)
    assert after == before                      # nothing made, nothing left (the probe file removed)


def test_a_dry_run_checks_no_destination(tmp_path, runner):
    """A dry run writes nothing: an unusable results directory does not stop it."""
    from wmrctl.cli import app

    res = runner.invoke(app, ["sweep", str(short_cfg(tmp_path)), "--axis", "controller.k1=[5,10]", "--dry-run",
                              "-o", "/dev/null"])
    assert res.exit_code == 0, res.output


def test_a_start_in_utc_written_with_z_is_read_on_every_python(tmp_path, monkeypatch):
    """A start edited by hand to ``...Z`` is UTC for ``--since`` and for the order, also
    on Python 3.10 (the oldest supported), whose ``fromisoformat`` refuses the ``Z``: its
    behaviour is put in place here, so the case is tested on any Python."""
    from datetime import datetime

    from wmrctl.outputs.storage import catalog

    class Py310(datetime):
        @classmethod
        def fromisoformat(cls, text):
            if text.endswith("Z"):
                raise ValueError(f"Invalid isoformat string: {text!r}")
            return datetime.fromisoformat(text)

    monkeypatch.setattr(catalog, "datetime", Py310)

    rec = lambda t: catalog.RunRecord(folder=tmp_path, command="simulate", name="x", controllers=[], outcomes={},
                                      metrics={}, started=t, wall_s=0.0, overrides=[])
    z, later = rec("2026-12-13T10:00:00Z"), rec("2026-12-13T10:30:00+00:00")
    assert catalog.select([later, z], since="2026-12-13T09:59+00:00") == [z, later]
    assert catalog.select([z], since="2026-12-13T10:01+00:00") == []


def test_the_check_leaves_no_probe_and_makes_no_folder(tmp_path):
    """The check before the run writes a probe into the deepest folder that exists and
    removes it; a missing results directory is not made by it (a config error after it
    must leave no folder)."""
    from wmrctl._fs import verify_destination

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


@pytest.mark.slow
def test_manifest_start_carries_its_offset_and_runs_orders_by_instant(tmp_path, runner, zone):
    """Tokyo (UTC+9, no summer time) runs first, New York (UTC-5 in December) second: by
    their folder names (local times) New York's comes first; by their start instants,
    which the offsets make comparable, Tokyo's.  ``runs`` lists them in the order they ran."""
    import json
    import time
    from datetime import datetime, timedelta

    from wmrctl.cli import app

    cfg, out = str(short_cfg(tmp_path)), tmp_path / "r"
    zone("Asia/Tokyo")
    assert runner.invoke(app, ["simulate", cfg, "--no-plots", "-o", str(out)]).exit_code == 0
    time.sleep(1.1)                                         # a later second: the two starts are not equal
    zone("America/New_York")
    assert runner.invoke(app, ["simulate", cfg, "--no-plots", "-o", str(out)]).exit_code == 0
    starts = {}
    for f in out.iterdir():
        t = datetime.fromisoformat(_manifest(f)["started"])
        assert t.tzinfo is not None, f                      # was: a naive local time
        starts[t.utcoffset()] = (t, f.name)
    tokyo, new_york = starts[timedelta(hours=9)], starts[timedelta(hours=-5)]   # each zone's own offset
    assert tokyo[0] < new_york[0] and new_york[1] < tokyo[1]   # ran first, but its local name sorts last
    res = runner.invoke(app, ["runs", str(out), "--json"])
    assert res.exit_code == 0, res.output
    assert [Path(r["folder"]).name for r in json.loads(res.output)] == [tokyo[1], new_york[1]]


def test_the_repeated_hour_at_the_end_of_summer_time_gets_both_offsets(zone):
    """New York, 1 November 2026: 01:30 happens twice, at 05:30Z (EDT, -04:00) and at
    06:30Z (EST, -05:00).  The two starts have the same local time and folder stamp;
    their offsets tell them apart and put them in order."""
    from datetime import datetime, timezone

    from wmrctl.outputs.storage.folders import manifest

    zone("America/New_York")
    first, second = (datetime(2026, 11, 1, h, 30, tzinfo=timezone.utc).timestamp() for h in (5, 6))
    starts = [manifest([], datetime.fromtimestamp(ts), {})["started"] for ts in (first, second)]  # naive, as now() gives
    assert starts == ["2026-11-01T01:30:00-04:00", "2026-11-01T01:30:00-05:00"]
    a, b = (datetime.fromisoformat(s) for s in starts)
    assert (b - a).total_seconds() == 3600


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


# ---------------------------------------------------------------- 86. file names that are not UTF-8
def _bytes_named(tmp_path: Path) -> tuple[str, str, str]:
    """A folder ``d<0xfe>`` holding a scenario ``c<0xff>.yaml`` and the paper's configs,
    and a results path ``out<0xff>``: real names whose bytes are not UTF-8, as Python gives
    them (a lone surrogate for each such byte)."""
    import shutil

    raw = os.fsencode(tmp_path) + b"/d\xfe"
    os.mkdir(raw)
    with open(raw + b"/c\xff.yaml", "w", encoding="utf-8") as f:
        f.write((ROOT / "tests" / "test_faults_io.py").read_text(encoding="utf-8").split('SHORT = (')[1].split(')')[0]
                .replace('"\n         "', "").strip().strip('"').encode().decode("unicode_escape"))
    os.mkdir(raw + b"/paper")
    for p in (ROOT / "configs" / "paper").glob("*.yaml"):
        shutil.copy(p, raw + b"/paper/" + os.fsencode(p.name))
    return os.fsdecode(raw), os.fsdecode(raw + b"/c\xff.yaml"), os.fsdecode(os.fsencode(tmp_path) + b"/out\xff")


def _strict(b: bytes):
    """What a strict reader of another language does: UTF-8 or fail, and for JSON no
    string that is not Unicode text (a lone surrogate, even escaped)."""
    import json

    text = b.decode("utf-8")            # raises on a byte that is not UTF-8
    assert "\\udc" not in text.lower(), "an escaped lone surrogate"
    return text, json.loads


def _written(root: Path):
    for dirpath, _dirs, files in os.walk(os.fsencode(root)):
        for f in files:
            if not f.endswith((b".png", b".pdf")):
                yield os.path.join(dirpath, f)


def _wmrctl(*args) -> subprocess.CompletedProcess:
    """The console script on a UTF-8 terminal that takes only Unicode text (``strict``):
    what a desktop terminal is; under ``LANG=C`` Python would pass the bytes through."""
    return subprocess.run([sys.executable, "-m", "wmrctl", *args], capture_output=True, timeout=300,
                          env=env(PYTHONIOENCODING="utf-8:strict", COLUMNS="200"))


@pytest.mark.slow
def test_names_that_are_not_utf8_are_written_as_valid_utf8_and_recoverable(tmp_path):
    import json
    import shutil
    from urllib.parse import unquote_to_bytes

    from wmrctl.outputs.storage.saved import read_manifest

    d, cfg, out = _bytes_named(tmp_path)
    runs = [["simulate", cfg, "--no-plots", "-o", out],
            ["compare", "dsc", "nndsc", "--config", cfg, "--no-plots", "-o", out],
            ["sweep", cfg, "--axis", "controller.k1=[5,10]", "--jobs", "1", "--no-plots", "-o", out],
            ["reproduce", "--configs", d + "/paper", "--set", "simulation.duration=6", "-o", out],
            ["check", d + "/paper/nominal-dsc.yaml", "--junit", d + "/j.xml"]]
    for args in runs:                   # was: reproduce and check --junit exit 70 (UnicodeEncodeError)
        p = _wmrctl(*args)
        assert p.returncode in (0, 1), (args[0], p.stderr)
        assert b"Traceback" not in p.stderr
        if args[0] != "check":          # the last line names the folder, each odd byte as \xNN (was: lost)
            assert p.stdout.decode("utf-8").splitlines()[-1].startswith(out.replace("\udcff", "\\xff")), p.stdout
    sim = next(p for p in Path(out).iterdir() if read_manifest(p)["kind"] == "simulate")
    p = _wmrctl("plot", str(sim), "-o", out)
    assert p.returncode == 0, p.stderr
    texts = 0
    for f in [*_written(Path(out)), os.fsencode(d) + b"/j.xml"]:
        with open(f, "rb") as fh:
            text, _ = _strict(fh.read())   # every file: UTF-8, no escaped surrogate (was: every manifest)
        texts += 1
        if f.endswith(b"manifest.json"):
            m = json.loads(text)
            assert m.get("undecodable"), f   # every command line names a path with those bytes
            for ptr in m["undecodable"]:  # each pointer names a string shown with U+FFFD
                node = m
                for step in ptr.split("/")[1:]:
                    node = node[int(step)] if isinstance(node, list) else node[step]
                assert "\ufffd" in node
            if m["kind"] == "simulate":
                assert unquote_to_bytes(m["undecodable"]["/command/2"]) == os.fsencode(cfg)
                assert m["command"][2].endswith("/d\ufffd/c\ufffd.yaml")
    assert texts > 20
    assert read_manifest(sim)["command"][2] == cfg           # the strict reader gives back the exact name
    if shutil.which("jq"):                                   # a strict reader of another language
        q = subprocess.run(["jq", "-r", '.undecodable["/command/2"]', os.fsencode(sim) + b"/manifest.json"],
                           capture_output=True)
        assert q.returncode == 0 and q.stdout.strip() == os.fsencode(cfg).replace(b"\xfe", b"%FE").replace(b"\xff", b"%FF")
    # the readers: runs (and its JSON), show, diff, plot (above), open_run
    p = _wmrctl("runs", out, "--json")
    assert p.returncode == 0, p.stderr
    listed = json.loads(p.stdout.decode("utf-8"))
    assert len(listed) == 5 and all(unquote_to_bytes(r["undecodable"]["/folder"]).startswith(os.fsencode(out))
                                    for r in listed)
    for args in (["runs", out], ["show", str(sim)], ["diff", str(sim), str(sim)]):
        p = _wmrctl(*args)
        assert p.returncode == 0 and b"Traceback" not in p.stderr, (args, p.stderr)
    import wmrctl

    assert wmrctl.open_run(sim).outcome == "ok"
    blocked = os.fsdecode(os.fsencode(tmp_path) + b"/file\xff")   # a message on stderr: the byte as \xff too
    Path(blocked).write_text("x\n")
    p = _wmrctl("simulate", cfg, "--no-plots", "-o", blocked)
    assert (p.returncode, p.stderr.decode("utf-8").splitlines()[0]) == (
        3, f"error: cannot write results directory {tmp_path}/file\\xff: it exists and is not a directory")


def test_restore_is_the_inverse_of_json_ready():
    from wmrctl.outputs.storage.names import json_ready, restore

    data = {"command": ["wmrctl", os.fsdecode(b"/a\xff/b%c.yaml"), "plain"], "a/b~c": os.fsdecode(b"\x80"),
            "nested": [{"x": os.fsdecode(b"\xfe\xff")}]}
    ready = json_ready(data)
    assert ready["command"] == ["wmrctl", "/a\ufffd/b%c.yaml", "plain"]
    assert ready["undecodable"] == {"/command/1": "/a%FF/b%25c.yaml", "/a~1b~0c": "%80", "/nested/0/x": "%FE%FF"}
    assert restore(ready) == data
    assert json_ready({"k": "fine"}) == {"k": "fine"}
