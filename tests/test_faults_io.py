"""Fault matrix, input/output side: atomic writes, full and read-only disks, live-run
locks, publication by rename, signals and SIGKILL at every phase, concurrent runs, closed
streams and a hostile environment.  Listed in docs/reliability.md.

Each case asserts the exit code, the first line of the message, that no traceback is
printed, and the exact listing of the results directory.  Signals are sent by the
process to itself at the start of the phase under test (a wrapper installed by a small
driver before ``wmrctl.cli.main`` runs), so that the phase is hit deterministically and
the real signal handling runs.  Full disks are small tmpfs mounts (root only; skipped
otherwise, "run as root" in the skip reason), read-only file systems are tmpfs remounted
read-only.  Cases that run wmrctl in a subprocess are marked slow.
"""
from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import threading
import time
from datetime import datetime
from pathlib import Path

import pytest

from wmrctl.cli import app
from wmrctl import _fs
from wmrctl.outputs.storage import folders

ROOT = Path(__file__).resolve().parent.parent
FILES = ["config.yaml", "manifest.json", "metrics.csv", "timeseries.csv"]  # simulate --no-plots
SHORT = ("name: f\ncontroller: {type: dsc}\nsimulation: {duration: 0.5}\n"
         "metrics: {steady_state_start: 0.2}\n")
DIVERGES = ("name: bad\nplant: {preset: pioneer-3dx}\ncontroller: {type: nndsc, k_projection: {enabled: false}}\n"
            "disturbances: [{type: friction}]\n")


# ---------------------------------------------------------------- helpers
def listing(d: Path) -> list[str]:
    """Every entry under ``d``, relative, sorted; folders end with '/'."""
    if not d.exists():
        return ["<absent>"]
    out = []
    for p in sorted(d.rglob("*")):
        rel = p.relative_to(d).as_posix()
        out.append(rel + "/" if p.is_dir() and not p.is_symlink() else rel)
    return out


def folder_of(d: Path, files=FILES) -> list[str]:
    """The listing of ``d`` holding exactly one complete simulate folder."""
    finals = [p for p in d.iterdir() if not p.name.startswith(".")]
    assert len(finals) == 1, listing(d)
    name = finals[0].name
    return [name + "/"] + [f"{name}/{f}" for f in files]


def first_line(text: str) -> str:
    return next((ln for ln in text.splitlines() if ln.strip()), "")


def no_traceback(*texts):
    for t in texts:
        assert "Traceback" not in t, t


def short_cfg(tmp_path: Path, text: str = SHORT, name: str = "s.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def mount_tmpfs(d: Path, size: str = "64k") -> None:
    d.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(d)], capture_output=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({r.stderr.decode().strip()}); run as root")


def umount(d: Path) -> None:
    subprocess.run(["umount", "-l", str(d)], capture_output=True)


@pytest.fixture
def small_fs(tmp_path):
    """A 64 KiB tmpfs: a real full disk (ENOSPC) once it is filled."""
    d = tmp_path / "small"
    mount_tmpfs(d)
    yield d
    umount(d)


def fill(d: Path, leave: int = 0) -> None:
    """Fill the file system of ``d`` up to ``leave`` bytes free."""
    with open(d / "filler", "wb") as f:
        try:
            while True:
                st = os.statvfs(d)
                free = st.f_bavail * st.f_frsize - leave
                if free <= 0:
                    break
                f.write(b"x" * min(free, 4096))
                f.flush()
        except OSError as exc:
            assert exc.errno == errno.ENOSPC


def remount_ro(d: Path) -> None:
    r = subprocess.run(["mount", "-o", "remount,ro", str(d)], capture_output=True)
    if r.returncode != 0:
        pytest.skip(f"cannot remount read-only ({r.stderr.decode().strip()}); run as root")


def env(**kw) -> dict:
    e = {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "200"}
    for k, v in kw.items():
        if v is None:
            e.pop(k, None)
        else:
            e[k] = v
    return e


def wmrctl(args, timeout=90, **popen):
    popen.setdefault("env", env())
    popen.setdefault("stdout", subprocess.PIPE)
    popen.setdefault("stderr", subprocess.PIPE)
    p = subprocess.run([sys.executable, "-m", "wmrctl", *map(str, args)], timeout=timeout, text=True, **popen)
    return p.returncode, p.stdout or "", p.stderr or ""


# The driver: signal SIG to this very process at the first entry into PHASE, then run
# the console script's entry.  Phases: compile (numba compiles or loads a kernel), write
# (first CSV), plot (first figure), print (the metrics table, after publication), wait (a
# sweep's parent waiting for its workers), summary (a sweep's summary.csv).
DRIVER = r"""
import os, sys


def before(obj, name, sig, fired=[]):
    orig = getattr(obj, name)

    def wrapped(*a, **k):
        if not fired:
            fired.append(1)
            os.kill(os.getpid(), sig)
        return orig(*a, **k)
    setattr(obj, name, wrapped)


def install(phase, sig):
    import wmrctl.outputs.storage.folders as F
    if phase == "compile":
        from numba.core.dispatcher import Dispatcher
        before(Dispatcher, "_compile_for_args", sig)
    elif phase == "write":
        before(F, "write_columns", sig)
    elif phase == "summary":
        before(F, "write_csv", sig)
    elif phase == "plot":
        import wmrctl.outputs.report.figures.pool as P
        before(P.Drawer, "submit", sig)  # the figures of the run are being handed to the drawers
    elif phase == "print":
        import wmrctl.outputs.report.tables as T
        before(T, "print_metrics", sig)
    elif phase == "wait":
        import concurrent.futures as C
        before(C, "wait", sig)


if __name__ == "__main__":  # spawned sweep workers import this file too
    phase, sig = sys.argv[1], int(sys.argv[2])
    del sys.argv[1:3]
    install(phase, sig)
    from wmrctl._entry import main
    main()
"""


def driven(tmp_path, phase, sig, args, **kw):
    drv = tmp_path / "driver.py"
    drv.write_text(DRIVER)
    p = subprocess.run([sys.executable, str(drv), phase, str(int(sig)), *map(str, args)], capture_output=True,
                       text=True, timeout=120, **kw)
    return p.returncode, p.stdout, p.stderr


# ---------------------------------------------------------------- 1. atomic writes (library)
def _raise(err_no):
    def f(*a, **k):
        raise OSError(err_no, os.strerror(err_no))
    return f


@pytest.mark.parametrize("what,patch,err_no", [
    ("full disk during write", "write", errno.ENOSPC),
    ("I/O error at fsync", "fsync", errno.EIO),
    ("rename refused", "replace", errno.EPERM),
], ids=["enospc-write", "eio-fsync", "eperm-rename"])
def test_atomic_rewrite_failure_leaves_original(tmp_path, monkeypatch, what, patch, err_no):
    target = tmp_path / "cfg.yaml"
    original = b"name: keep\n" * 500
    target.write_bytes(original)
    monkeypatch.setattr(_fs.os, patch, _raise(err_no))
    with pytest.raises(_fs.WriteError) as exc:
        _fs.write_text(target, "name: new\n" * 900)
    assert str(exc.value).startswith(f"cannot write {target}: {os.strerror(err_no)}")
    assert target.read_bytes() == original
    assert listing(tmp_path) == ["cfg.yaml"]  # no temporary file left


def test_atomic_rewrite_interrupted_leaves_original(tmp_path, monkeypatch):
    target = tmp_path / "cfg.yaml"
    target.write_bytes(b"old\n")
    calls = []

    def write(fd, data):
        calls.append(1)
        raise KeyboardInterrupt

    monkeypatch.setattr(_fs.os, "write", write)
    with pytest.raises(KeyboardInterrupt):
        _fs.write_text(target, "new\n")
    assert calls and target.read_bytes() == b"old\n" and listing(tmp_path) == ["cfg.yaml"]


def test_atomic_rewrite_refuses_a_read_only_file_even_as_root(tmp_path):
    target = tmp_path / "cfg.yaml"
    target.write_bytes(b"old\n")
    target.chmod(0o444)
    with pytest.raises(_fs.WriteError, match=r"read-only \(left unchanged\)"):
        _fs.write_text(target, "new\n")
    assert target.read_bytes() == b"old\n" and listing(tmp_path) == ["cfg.yaml"]


def test_atomic_rewrite_keeps_mode_and_symlink(tmp_path):
    real = tmp_path / "real.yaml"
    real.write_text("old\n")
    real.chmod(0o640)
    link = tmp_path / "link.yaml"
    link.symlink_to(real.name)
    _fs.write_text(link, "new\n")
    assert link.is_symlink() and real.read_text() == "new\n"
    assert (real.stat().st_mode & 0o777) == 0o640
    assert listing(tmp_path) == ["link.yaml", "real.yaml"]


def test_atomic_write_into_a_missing_folder_names_the_file(tmp_path):
    with pytest.raises(_fs.WriteError) as exc:
        _fs.write_text(tmp_path / "nope" / "f.csv", "x")
    assert str(exc.value) == f"cannot write {tmp_path / 'nope' / 'f.csv'}: No such file or directory"
    assert listing(tmp_path) == []


# ---------------------------------------------------------------- 2. check --update
def _check_config(tmp_path, runner) -> bytes:
    """A config whose expect: block was written by a real ``check --update``."""
    cfg = short_cfg(tmp_path, SHORT + "expect: {values: {}}\n", "c.yaml")
    res = runner.invoke(app, ["check", str(cfg), "--update"])
    assert res.exit_code == 0, res.output
    data = cfg.read_bytes()
    assert b"control_energy" in data
    # make the next update change something, so that it really has to write: a value far
    # outside its tolerance (check --update leaves values within it as they are)
    import re

    changed = re.sub(rb"control_energy: [0-9.e+-]+", b"control_energy: 123.0", data)
    assert changed != data
    return changed


def test_check_update_on_a_full_disk_leaves_the_config_byte_identical(tmp_path, runner, small_fs):
    data = _check_config(tmp_path, runner)
    cfg = small_fs / "c.yaml"
    cfg.write_bytes(data)
    fill(small_fs, leave=0)
    res = runner.invoke(app, ["check", str(cfg), "--update"])
    assert res.exit_code == 3, res.output
    assert first_line(res.output) == f"error: cannot write {cfg}: No space left on device; {cfg} was not changed"
    no_traceback(res.output)
    assert cfg.read_bytes() == data
    assert listing(small_fs) == ["c.yaml", "filler"]


def test_check_update_on_a_read_only_file(tmp_path, runner):
    data = _check_config(tmp_path, runner)
    cfg = tmp_path / "ro.yaml"
    cfg.write_bytes(data)
    cfg.chmod(0o444)
    res = runner.invoke(app, ["check", str(cfg), "--update"])
    assert res.exit_code == 3, res.output
    assert first_line(res.output) == (f"error: cannot write {cfg}: the file is read-only (left unchanged); "
                                      f"{cfg} was not changed")
    assert cfg.read_bytes() == data and listing(tmp_path) == ["c.yaml", "ro.yaml"]


def test_check_update_on_a_read_only_file_system(tmp_path, runner, small_fs):
    data = _check_config(tmp_path, runner)
    cfg = small_fs / "c.yaml"
    cfg.write_bytes(data)
    remount_ro(small_fs)
    res = runner.invoke(app, ["check", str(cfg), "--update"])
    assert res.exit_code == 3, res.output
    assert first_line(res.output) == f"error: cannot write {cfg}: Read-only file system; {cfg} was not changed"
    assert cfg.read_bytes() == data and listing(small_fs) == ["c.yaml"]


# ---------------------------------------------------------------- 3. results directory
def test_simulate_into_a_full_disk(tmp_path, runner, small_fs):
    fill(small_fs, leave=8192)
    res = runner.invoke(app, ["simulate", str(short_cfg(tmp_path)), "-o", str(small_fs / "r"), "--no-plots"])
    assert res.exit_code == 3, res.output
    assert first_line(res.output).startswith("error: cannot write ") and \
        first_line(res.output).endswith(": No space left on device")
    no_traceback(res.output)
    assert listing(small_fs / "r") == []


def test_simulate_into_a_read_only_file_system(tmp_path, runner, small_fs):
    remount_ro(small_fs)
    res = runner.invoke(app, ["simulate", str(short_cfg(tmp_path)), "-o", str(small_fs / "r"), "--no-plots"])
    assert res.exit_code == 3, res.output
    assert first_line(res.output) == f"error: cannot write results directory {small_fs / 'r'}: Read-only file system"
    assert listing(small_fs) == []


@pytest.mark.parametrize("kind", ["file", "dangling-symlink", "symlink-loop"])
def test_results_dir_that_is_not_a_directory(tmp_path, runner, kind):
    out = tmp_path / "out"
    if kind == "file":
        out.write_text("x")
        expected = f"error: cannot write results directory {out}: it exists and is not a directory"
    elif kind == "symlink-loop":  # ELOOP: not a link to something missing
        out.symlink_to(tmp_path / "back")
        (tmp_path / "back").symlink_to(out)
        expected = (f"error: cannot write results directory {out}: it is a symbolic link loop ({out} -> {tmp_path / 'back'} -> "
                    f"{out}); replace the link by a folder or by a link to one")
    else:
        out.symlink_to(tmp_path / "gone")
        expected = (f"error: cannot write results directory {out}: it is a symbolic link to {tmp_path / 'gone'}, "
                    "which does not exist (create the target or remove the link)")
    res = runner.invoke(app, ["simulate", str(short_cfg(tmp_path)), "-o", str(out), "--no-plots"])
    assert res.exit_code == 3, res.output
    assert first_line(res.output) == expected
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["out", "s.yaml"] + (["back"] if kind == "symlink-loop" else []))


def test_results_dir_as_a_symlink_to_a_directory_works(tmp_path, runner):
    (tmp_path / "real").mkdir()
    (tmp_path / "out").symlink_to("real")
    res = runner.invoke(app, ["simulate", str(short_cfg(tmp_path)), "-o", str(tmp_path / "out"), "--no-plots"])
    assert res.exit_code == 0, res.output
    assert listing(tmp_path / "real") == folder_of(tmp_path / "real")


# ---------------------------------------------------------------- 4. clean-up never touches live work
HOLD = ("import fcntl, os, sys, time\nfd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT)\n"
        "fcntl.flock(fd, fcntl.LOCK_EX)\nprint('held', flush=True)\ntime.sleep(60)\n")


def test_live_temporary_folder_survives_clean_up_whatever_its_age(tmp_path, runner):
    out = tmp_path / "r"
    live, dead = out / ".tmp-live-1-aaaa", out / ".tmp-dead-2-bbbb"
    for d in (live, dead):
        d.mkdir(parents=True)
        (d / "work.csv").write_text("1\n")
    (dead / ".lock").write_text("")
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(live / ".lock")], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        last_year = time.time() - 365 * 86400
        for d in (live, dead):
            os.utime(d, (last_year, last_year))
        res = runner.invoke(app, ["simulate", str(short_cfg(tmp_path)), "-o", str(out), "--no-plots"])
        assert res.exit_code == 0, res.output
        final = folder_of(out)
        assert listing(out) == [".tmp-live-1-aaaa/", ".tmp-live-1-aaaa/.lock", ".tmp-live-1-aaaa/work.csv"] + final
    finally:
        holder.kill()
        holder.wait()


def test_folder_of_an_older_version_without_lock_is_removed_and_symlinks_are_not_followed(tmp_path):
    out = tmp_path / "r"
    (out / ".tmp-old-1-cccc").mkdir(parents=True)
    (out / ".tmp-old-1-cccc" / "x.csv").write_text("1")
    elsewhere = tmp_path / "precious"
    elsewhere.mkdir()
    (elsewhere / "data").write_text("keep")
    (out / ".tmp-link-2-dddd").symlink_to(elsewhere)
    removed = _fs.clean_stale(out)
    assert [p.name for p in removed] == [".tmp-old-1-cccc"]
    assert listing(out) == [".tmp-link-2-dddd"] and (elsewhere / "data").read_text() == "keep"


def test_clean_up_racing_many_starting_runs_never_takes_a_live_folder(tmp_path):
    """Eight runs stage and publish while a cleaner sweeps the same directory in a loop:
    every run ends with a complete folder (flock locks conflict between open files, so
    threads of one process are as separate as processes here)."""
    stop = threading.Event()

    def cleaner():
        while not stop.is_set():
            _fs.clean_stale(tmp_path)

    t = threading.Thread(target=cleaner)
    t.start()
    errors, paths = [], []

    def run(i):
        try:
            for _ in range(10):
                with folders.staging(tmp_path, "race", datetime(2026, 1, 1)) as (tmp, holder):
                    (tmp / "a.csv").write_text("1\n")
                    time.sleep(0.001)
                    (tmp / "b.csv").write_text("2\n")
                paths.append(holder["path"])
        except Exception as exc:  # noqa: BLE001
            errors.append(exc)

    runs = [threading.Thread(target=run, args=(i,)) for i in range(8)]
    for r in runs:
        r.start()
    for r in runs:
        r.join()
    stop.set()
    t.join()
    assert errors == []
    assert len(set(paths)) == 80
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(p.name for p in paths)  # no temporary folder left
    assert all(sorted(os.listdir(p)) == ["a.csv", "b.csv"] for p in paths)


# ---------------------------------------------------------------- 5. publication: no name claimed in advance
@pytest.mark.parametrize("squatter", ["complete-folder", "empty-folder", "file"])
def test_final_name_taken_meanwhile_is_never_replaced(tmp_path, squatter):
    stamp = datetime(2026, 1, 1, 12, 0, 0)
    taken = tmp_path / "20260101-120000-x"
    if squatter == "complete-folder":
        taken.mkdir()
        (taken / "manifest.json").write_text("{}")
    elif squatter == "empty-folder":
        taken.mkdir()
    else:
        taken.write_text("not a folder")
    before = listing(tmp_path)
    with folders.staging(tmp_path, "x", stamp) as (tmp, holder):
        (tmp / "m.csv").write_text("1\n")
    assert holder["path"].name == "20260101-120000-x-2"
    assert listing(tmp_path) == before + ["20260101-120000-x-2/", "20260101-120000-x-2/m.csv"]


@pytest.mark.slow
def test_two_processes_into_one_results_dir(tmp_path):
    out = tmp_path / "r"
    cfg = short_cfg(tmp_path)
    args = [sys.executable, "-m", "wmrctl", "simulate", str(cfg), "-o", str(out), "--no-plots"]
    procs = [subprocess.Popen(args, env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    results = [p.communicate(timeout=90) + (p.returncode,) for p in procs]
    assert [r[2] for r in results] == [0, 0], results
    names = sorted(os.listdir(out))
    assert len(names) == 2 and not any(n.startswith(".") for n in names)
    for n in names:
        assert sorted(os.listdir(out / n)) == FILES


@pytest.mark.slow
def test_live_wmrctl_run_survives_another_runs_clean_up(tmp_path, runner):
    out = tmp_path / "r"
    long = short_cfg(tmp_path, "name: long\ncontroller: {type: nndsc-obs}\nsimulation: {duration: 600}\n", "l.yaml")
    a = subprocess.Popen([sys.executable, "-m", "wmrctl", "simulate", str(long), "-o", str(out), "--no-plots"],
                         env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 60
        while time.time() < deadline and not (out.exists() and any(n.startswith(".tmp-") for n in os.listdir(out))):
            time.sleep(0.05)
        (tmp_a,) = [p for p in out.iterdir() if p.name.startswith(".tmp-")]
        last_year = time.time() - 365 * 86400
        os.utime(tmp_a, (last_year, last_year))
        res = runner.invoke(app, ["simulate", str(short_cfg(tmp_path)), "-o", str(out), "--no-plots"])
        assert res.exit_code == 0, res.output
        assert tmp_a.is_dir() and a.poll() is None
        a.send_signal(signal.SIGTERM)
        _, err = a.communicate(timeout=60)
        assert a.returncode == 143 and first_line(err).startswith("terminated: nothing was kept"), err
        assert listing(out) == folder_of(out)
    finally:
        if a.poll() is None:
            a.kill()


# ---------------------------------------------------------------- 6. signals at every phase
KEPT = "after the results were written: kept "
GONE = ": nothing was kept (the unfinished results folder was removed)"


@pytest.mark.parametrize("stop,code,word", [
    (KeyboardInterrupt(), 130, "interrupted"), (signal.SIGTERM, 143, "terminated"), (signal.SIGHUP, 129, "hung up"),
], ids=["ctrl-c", "SIGTERM", "SIGHUP"])
@pytest.mark.parametrize("published", [False, True])
def test_a_stop_inside_a_command_is_one_clean_up_its_code_and_one_line(tmp_path, capsys, stop, code, word, published):
    """In this process, what the handlers raise (Ctrl-C: KeyboardInterrupt; SIGTERM and
    SIGHUP: Stopped) inside a command's guard: the temporary folder removed by the
    folder's own clean-up, then the code and the one line; a folder published before is named."""
    import typer

    from wmrctl._process import Stopped
    from wmrctl.cli.app import guarded

    exc = stop if isinstance(stop, BaseException) else Stopped(stop)
    with pytest.raises(typer.Exit) as out:
        with guarded():
            if published:
                with folders.staging(tmp_path, "done", datetime(2026, 1, 1)) as (tmp, holder):
                    (tmp / "m.csv").write_text("1\n")
            with folders.staging(tmp_path, "x") as (tmp, holder):
                (tmp / "m.csv").write_text("1\n")
                raise exc
    assert out.value.exit_code == code
    err = capsys.readouterr().err
    if published:
        assert listing(tmp_path) == ["20260101-000000-done/", "20260101-000000-done/m.csv"]
        assert first_line(err) == f"{word} {KEPT}{tmp_path / '20260101-000000-done'}"
    else:
        assert listing(tmp_path) == [] and first_line(err) == f"{word}{GONE}"


@pytest.mark.slow
@pytest.mark.parametrize("phase,sig,kept", [
    ("compile", signal.SIGTERM, False), ("compile", signal.SIGINT, False),
    ("write", signal.SIGTERM, False), ("write", signal.SIGINT, False),
    ("plot", signal.SIGTERM, False),
    ("print", signal.SIGTERM, True), ("print", signal.SIGINT, True),
], ids=lambda v: v.name if isinstance(v, signal.Signals) else str(v))
def test_signal_at_each_phase(tmp_path, phase, sig, kept):
    out = tmp_path / "r"
    extra = {}
    if phase.startswith("compile"):  # a cold cache: numba really compiles when the signal lands
        extra["env"] = env(NUMBA_CACHE_DIR=None, WMRCTL_CACHE_DIR=str(tmp_path / "cache"))
    args = ["simulate", short_cfg(tmp_path), "-o", out] + ([] if phase == "plot" else ["--no-plots"])
    code, stdout, stderr = driven(tmp_path, phase, sig, args, **extra)
    word = "interrupted" if sig == signal.SIGINT else "terminated"
    assert code == (130 if sig == signal.SIGINT else 143), (stdout, stderr)
    no_traceback(stdout, stderr)
    if kept:
        (final,) = [p for p in out.iterdir()]
        assert first_line(stderr) == f"{word} {KEPT}{final}"
        assert listing(out) == folder_of(out)
    else:
        assert first_line(stderr) == f"{word}{GONE}"
        assert listing(out) == []


@pytest.mark.slow
@pytest.mark.parametrize("phase", ["compile", "write", "plot", "print"])
def test_sigkill_at_each_phase_then_a_clean_rerun(tmp_path, runner, phase):
    out = tmp_path / "r"
    cfg = short_cfg(tmp_path)
    extra = {}
    if phase == "compile":
        extra["env"] = env(NUMBA_CACHE_DIR=None, WMRCTL_CACHE_DIR=str(tmp_path / "cache"))
    code, stdout, stderr = driven(tmp_path, phase, signal.SIGKILL,
                                  ["simulate", cfg, "-o", out] + ([] if phase == "plot" else ["--no-plots"]), **extra)
    assert code == -signal.SIGKILL and stderr == "", stderr
    names = os.listdir(out)
    if phase == "print":  # killed after the rename: a complete folder, nothing else
        assert listing(out) == folder_of(out)
    else:  # killed before: only the dead run's temporary folder, no final name
        assert len(names) == 1 and names[0].startswith(".tmp-f-"), names
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(out), "--no-plots"])
    assert res.exit_code == 0, res.output
    finals = sorted(n for n in os.listdir(out))
    assert not any(n.startswith(".") for n in finals), finals
    assert len(finals) == (2 if phase == "print" else 1)
    for n in finals:
        assert sorted(os.listdir(out / n)) == FILES


SWEEP = ("name: sw\nbase: {controller: {type: dsc}, simulation: {duration: 0.5}, "
         "metrics: {steady_state_start: 0.2}}\naxes: {grid: {plant.k_scale: 'linspace(0.5, 3, 8)'}}\n")


@pytest.mark.slow
@pytest.mark.parametrize("phase,sig", [("summary", signal.SIGTERM), ("wait", signal.SIGINT)],
                         ids=["summary-SIGTERM", "workers-SIGINT"])
def test_sweep_with_workers_signal(tmp_path, phase, sig):
    out = tmp_path / "r"
    cfg = short_cfg(tmp_path, SWEEP, "sw.yaml")
    code, stdout, stderr = driven(tmp_path, phase, sig, ["sweep", cfg, "--jobs", "2", "-o", out, "--no-plots"])
    no_traceback(stdout, stderr)
    assert code == (130 if sig == signal.SIGINT else 143), stderr
    word = "interrupted" if sig == signal.SIGINT else "terminated"
    assert first_line(stderr) == f"{word}{GONE}"
    assert listing(out) == []


# two jobs of about half a minute each (4e7 steps), few samples: busy workers
BUSY_SWEEP = ("name: sw\nbase: {controller: {type: dsc}, simulation: {duration: 40000}, "
              "output: {sample_interval: 100}}\naxes: {grid: {plant.k_scale: [1, 2]}}\n")


def _children(pid: int) -> set[int]:
    try:
        return {int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()}
    except OSError:
        return set()


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] not in "ZX"
    except (OSError, IndexError):
        return False


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
def test_sweep_sigkill_while_workers_integrate_then_a_clean_rerun(tmp_path, runner):
    """The parent is SIGKILLed while both workers are inside a long integration: the
    workers die with it (they would otherwise integrate on, unseen, for half a minute),
    its temporary folder is left dead, and the next run removes it."""
    out = tmp_path / "r"
    cfg = short_cfg(tmp_path, BUSY_SWEEP, "sw.yaml")
    p = subprocess.Popen([sys.executable, "-m", "wmrctl", "sweep", str(cfg), "--jobs", "2", "-o", str(out),
                          "--no-plots"], env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    kids: set[int] = set()
    try:
        deadline = time.time() + 60
        while time.time() < deadline:
            kids = _children(p.pid)
            if len(kids) >= 3 and out.exists() and any(n.startswith(".tmp-") for n in os.listdir(out)):
                break  # two workers and the resource tracker, and the jobs handed out
            time.sleep(0.1)
        time.sleep(5.0)  # the workers have loaded the kernels and are integrating
        assert p.poll() is None and len(kids) >= 3
        p.kill()
        p.wait()
        deadline = time.time() + 10
        while time.time() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.1)
        assert not any(_alive(k) for k in kids), "workers outlived their parent"
        names = os.listdir(out)
        assert len(names) == 1 and names[0].startswith(".tmp-sw-"), names
        res = runner.invoke(app, ["simulate", str(short_cfg(tmp_path)), "-o", str(out), "--no-plots"])
        assert res.exit_code == 0, res.output
        assert listing(out) == folder_of(out)
    finally:
        if p.poll() is None:
            p.kill()
        for k in kids:  # never leave a worker behind, even when the test fails
            if _alive(k):
                os.kill(k, signal.SIGKILL)


# ---------------------------------------------------------------- 7. closed and broken streams
@pytest.mark.slow
@pytest.mark.parametrize("case,cfg_text,code", [
    ("stdout-closed", SHORT, 0), ("stdout-broken-pipe", SHORT, 0), ("stdout-dev-full", SHORT, 0),
    ("broken-pipe-diverged", DIVERGES, 1), ("stderr-closed-config-error", "name: [x\n", 2),
])
def test_streams_never_change_the_exit_code(tmp_path, case, cfg_text, code):
    out = tmp_path / "r"
    cfg = short_cfg(tmp_path, cfg_text)
    kw = {}
    if case == "stdout-closed":
        kw = dict(stdout=None, preexec_fn=lambda: os.close(1))
    elif case in ("stdout-broken-pipe", "broken-pipe-diverged"):
        r, w = os.pipe()
        os.close(r)  # the reader has gone before anything is written
        kw = dict(stdout=w)
    elif case == "stdout-dev-full":
        kw = dict(stdout=open("/dev/full", "w"))  # noqa: SIM115
    else:
        kw = dict(stderr=None, preexec_fn=lambda: os.close(2))
    try:
        got, stdout, stderr = wmrctl(["simulate", cfg, "-o", out, "--no-plots"], **kw)
    finally:
        s = kw.get("stdout")
        if isinstance(s, int):
            os.close(s)
        elif s is not None:
            s.close()
    assert got == code, stderr
    no_traceback(stdout, stderr)
    if code == 2:
        assert listing(out) == ["<absent>"]
    else:
        assert listing(out) == folder_of(out)
        assert stderr == ""


@pytest.mark.slow
def test_columns_zero_gives_a_readable_table(tmp_path):
    code, stdout, stderr = wmrctl(["simulate", short_cfg(tmp_path), "-o", tmp_path / "r", "--no-plots"],
                                  env=env(COLUMNS="0"))
    assert code == 0 and "settling time v" in stdout and stderr == ""
    assert listing(tmp_path / "r") == folder_of(tmp_path / "r")


@pytest.mark.slow
def test_bad_mplbackend_is_ignored_with_one_line(tmp_path):
    code, stdout, stderr = wmrctl(["simulate", short_cfg(tmp_path), "-o", tmp_path / "r"],
                                  env=env(MPLBACKEND="nonsense"))
    assert code == 0, stderr
    assert stderr == ("warning: MPLBACKEND='nonsense' is not a matplotlib backend; ignored "
                      "(wmrctl draws its figures into files with Agg)\n")
    (final,) = os.listdir(tmp_path / "r")
    assert {"fig4_velocity.png", "fig5_heading.png", "manifest.json"} <= set(os.listdir(tmp_path / "r" / final))


# ---------------------------------------------------------------- 8. no writable kernel cache
PROBE = "import wmrctl.engine.rk4 as k, wmrctl.physics.jit as j; print(j.CACHING, j._OURS)"


@pytest.mark.slow
@pytest.mark.parametrize("case", ["xdg-is-a-file", "home-empty", "read-only-cache-fs", "unsafe-private-tmp"])
def test_no_writable_cache_falls_back_with_one_line(tmp_path, case):
    blocker = tmp_path / "file"
    blocker.write_text("")
    tmpdir = tmp_path / "t"
    tmpdir.mkdir()
    e = env(NUMBA_CACHE_DIR=None, WMRCTL_CACHE_DIR=None, WMRCTL_NO_CACHE=None, TMPDIR=str(tmpdir),
            XDG_CACHE_HOME=str(blocker))
    caching = True
    if case == "home-empty":
        e.pop("XDG_CACHE_HOME")
        e["HOME"] = ""
        why = "no home directory (HOME is '', not an absolute path)"
    elif case == "read-only-cache-fs":
        ro = tmp_path / "ro"
        mount_tmpfs(ro)
        remount_ro(ro)
        e["WMRCTL_CACHE_DIR"] = str(ro)
        why = None
    else:
        why = None
        if case == "unsafe-private-tmp":
            (tmpdir / f"wmrctl-{os.geteuid()}").mkdir(mode=0o777)
            os.chmod(tmpdir / f"wmrctl-{os.geteuid()}", 0o777)
            caching = False
    try:
        p = subprocess.run([sys.executable, "-c", PROBE], env=e, capture_output=True, text=True, timeout=60)
    finally:
        if case == "read-only-cache-fs":
            umount(tmp_path / "ro")
    no_traceback(p.stderr)
    assert p.returncode == 0, p.stderr
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("wmrctl: note: kernel cache: "), p.stderr
    if why:
        assert why in lines[0]
    if caching:
        assert lines[0].endswith(f"; using {p.stdout.split()[1]}") and str(tmpdir) in lines[0]
        assert p.stdout.startswith("True")
    else:
        assert lines[0].endswith("compiling without a cache") and p.stdout.startswith("False None")


def test_a_per_user_folder_that_cannot_be_written_falls_back_to_a_private_one(tmp_path, monkeypatch):
    """The one resolver (kernel cache, matplotlib's folder): the wanted folder, else
    <tmp>/wmrctl-<uid>/<name> only while that folder is this user's alone, else none."""
    import tempfile

    (tmp_path / "t").mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "t"))
    blocker = tmp_path / "f"
    blocker.write_text("")
    assert _fs.user_folder(tmp_path / "ok", "x") == (tmp_path / "ok", None)
    folder, why = _fs.user_folder(blocker / "cache", "numba-x")
    assert folder == tmp_path / "t" / f"wmrctl-{os.geteuid()}" / "numba-x" and folder.is_dir()
    assert why == f"{blocker / 'cache'} is not writable ({blocker} exists and is not a directory)"
    os.chmod(folder.parent, 0o777)   # writable by others: never used
    assert _fs.user_folder(blocker / "cache", "numba-x") == (None, why)
    assert blocker.read_text() == ""


# ---------------------------------------------------------------- 9. malformed Dask addresses
@pytest.mark.parametrize("address,why", [
    ("tcp://localhost", "missing port number"), ("localhost:abc", "invalid literal"),
    ("http://h:1", "unknown address scheme 'http'"), ("tcp://h:99999", "port 99999 is not in 1..65535"),
])
def test_malformed_dask_scheduler_is_a_usage_error(tmp_path, runner, address, why):
    pytest.importorskip("distributed")
    out = tmp_path / "r"
    cfg = short_cfg(tmp_path, SWEEP, "sw.yaml")
    res = runner.invoke(app, ["sweep", str(cfg), "--executor", "dask", "--scheduler", address, "-o", str(out),
                              "--no-plots"])
    assert res.exit_code == 2, res.output
    line = first_line(res.stderr)
    assert line.startswith(f"error: --scheduler {address!r} is not a Dask scheduler address: ") and why in line
    no_traceback(res.output)
    assert listing(out) in ([], ["<absent>"])
