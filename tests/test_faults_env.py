"""Fault cases of a second adversarial pass (docs/reliability.md): a closed terminal
(SIGHUP), a results path a part of which cannot hold a folder, and running out of memory.

As in ``tests/test_faults_io.py``, each case asserts the exit code, the first line of
the message, that no traceback is printed and the listing of the results directory;
signals are sent at the first entry into a phase by a driver (no timing).  Cases that run
wmrctl in a subprocess are marked slow.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys

from pathlib import Path

import pytest

from test_faults_io import DRIVER, env, fill, first_line, folder_of, listing, mount_tmpfs, no_traceback, short_cfg, umount

GONE = ": nothing was kept (the unfinished results folder was removed)"


def _driven(tmp_path, phase, sig, args, group=False, **kw):
    """The driver of test_faults_io; with ``group``, the signal goes to the whole
    process group (as a closed terminal sends SIGHUP), workers included."""
    drv = tmp_path / "driver.py"
    text = DRIVER.replace("os.kill(os.getpid(), sig)", "os.killpg(0, sig)") if group else DRIVER
    drv.write_text(text)
    p = subprocess.Popen([sys.executable, str(drv), phase, str(int(sig)), *map(str, args)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=group, **kw)
    stdout, stderr = p.communicate(timeout=120)
    return p.returncode, stdout, stderr, p.pid


def _session_left(sid: int) -> list[str]:
    """Processes still alive in session ``sid`` (the command's workers, if any)."""
    out = subprocess.run(["ps", "-eo", "pid=,sid=,stat="], capture_output=True, text=True).stdout
    return [ln for ln in out.splitlines() if ln.split()[1] == str(sid) and not ln.split()[2].startswith("Z")]


# ---------------------------------------------------------------- 75-77. SIGHUP (a closed terminal)
@pytest.mark.slow
@pytest.mark.parametrize("phase,kept", [("write", False), ("plot", False), ("print", True)])
def test_sighup_cleans_up_as_sigterm_does(tmp_path, phase, kept):
    out = tmp_path / "r"
    args = ["simulate", short_cfg(tmp_path), "-o", out] + ([] if phase == "plot" else ["--no-plots"])
    code, stdout, stderr, _ = _driven(tmp_path, phase, signal.SIGHUP, args)
    assert code == 129, (code, stdout, stderr)   # was -1: killed by SIGHUP, no word, its .tmp-* folder left
    no_traceback(stdout, stderr)
    if kept:
        (final,) = list(out.iterdir())
        assert first_line(stderr) == f"hung up after the results were written: kept {final}"
        assert listing(out) == folder_of(out)
    else:
        assert first_line(stderr) == f"hung up{GONE}"
        assert listing(out) == []


@pytest.mark.slow
def test_sighup_to_the_whole_group_while_sweep_workers_run(tmp_path):
    """A closed terminal hangs up the whole group: the workers ignore it and die with
    their parent, which cleans up and says so (was: everything killed, a folder left)."""
    cfg = short_cfg(tmp_path)
    out = tmp_path / "r"
    code, stdout, stderr, sid = _driven(tmp_path, "wait", signal.SIGHUP,
                                        ["sweep", cfg, "--axis", "controller.k1=[5,6,7,8]", "--jobs", "2",
                                         "--no-plots", "-o", out], group=True)
    assert code == 129, (code, stdout, stderr)
    no_traceback(stdout, stderr)
    assert first_line(stderr) == f"hung up{GONE}"
    assert listing(out) == []
    # the workers die with their parent (PR_SET_PDEATHSIG); wait for that, no timing asserted
    for _ in range(600):
        if not _session_left(sid):
            break
        subprocess.run(["sleep", "0.05"])
    assert _session_left(sid) == []


# ---------------------------------------------------------------- 78. a part of the results path at fault
@pytest.mark.parametrize("kind", ["dangling", "loop", "file"])
@pytest.mark.parametrize("command", ["simulate", "plot", "init"])
def test_a_parent_of_the_results_path_that_cannot_hold_a_folder(tmp_path, runner, command, kind):
    from wmrctl.cli import app

    bad = tmp_path / "p"
    if kind == "dangling":
        bad.symlink_to(tmp_path / "nowhere")
        why = f"{bad} is a symbolic link to {tmp_path / 'nowhere'}, which does not exist (create the target or remove the link)"
    elif kind == "loop":
        bad.symlink_to(tmp_path / "q")
        (tmp_path / "q").symlink_to(bad)
        why = f"{bad} is a symbolic link loop ({bad} -> {tmp_path / 'q'} -> {bad}); replace it by a folder or by a link to one"
    else:
        bad.write_text("x\n")
        why = f"{bad} exists and is not a directory"
    target = bad / "a" / "b"
    if command == "simulate":
        args, head = ["simulate", str(short_cfg(tmp_path)), "--no-plots", "-o", str(target)], f"results directory {target}"
    elif command == "plot":
        res = runner.invoke(app, ["simulate", str(short_cfg(tmp_path)), "--no-plots", "-o", str(tmp_path / "r")])
        assert res.exit_code == 0, res.output
        (run,) = (tmp_path / "r").iterdir()
        args, head = ["plot", str(run), "--out", str(target)], f"folder {target}"
    else:
        # init makes the folders one by one: it names the one it could not make
        args, head = ["init", str(target)], str(bad if kind != "file" else bad / "a")
    before = sorted(os.listdir(tmp_path))
    res = runner.invoke(app, args)
    assert res.exit_code == 3, res.output
    assert first_line(res.output) == f"error: cannot write {head}: {why}"   # was: "File exists", "Not a directory"
    assert sorted(os.listdir(tmp_path)) == before


def _first_part(kind: str) -> str:
    """Make ``afile`` (in the current folder) a part that cannot hold a folder; say why."""
    if kind == "dangling":
        os.symlink("nowhere", "afile")
        return "afile is a symbolic link to nowhere, which does not exist (create the target or remove the link)"
    if kind == "loop":
        os.symlink("q", "afile")
        os.symlink("afile", "q")
        return "afile is a symbolic link loop (afile -> q -> afile); replace it by a folder or by a link to one"
    Path("afile").write_text("x\n")
    return "afile exists and is not a directory"


@pytest.mark.parametrize("kind", ["file", "dangling", "loop"])
@pytest.mark.parametrize("command", ["simulate", "plot", "init"])
def test_a_relative_path_whose_first_part_cannot_hold_a_folder(tmp_path, runner, monkeypatch, command, kind):
    """``-o afile/a/b``: the first part of a relative path is checked as every other part
    (was: the raw "Not a directory" of afile/a, the first part never looked at)."""
    from wmrctl.cli import app

    monkeypatch.chdir(tmp_path)
    cfg = short_cfg(tmp_path)
    if command == "plot":
        res = runner.invoke(app, ["simulate", str(cfg), "--no-plots", "-o", str(tmp_path / "r")])
        assert res.exit_code == 0, res.output
        (run,) = (tmp_path / "r").iterdir()
    why = _first_part(kind)
    if command == "simulate":
        args, head = ["simulate", str(cfg), "--no-plots", "-o", "afile/a/b"], "results directory afile/a/b"
    elif command == "plot":
        args, head = ["plot", str(run), "--out", "afile/a/b"], "folder afile/a/b"
    else:   # init makes the folders one by one: it names the one it could not make
        args, head = ["init", "afile/a/b"], "afile/a" if kind == "file" else "afile"
    before = sorted(os.listdir(tmp_path))
    res = runner.invoke(app, args)
    assert res.exit_code == 3, res.output
    assert first_line(res.output) == f"error: cannot write {head}: {why}"
    no_traceback(res.output)
    assert sorted(os.listdir(tmp_path)) == before


@pytest.mark.parametrize("kind", ["file", "dangling", "loop"])
def test_a_relative_file_path_whose_first_part_cannot_hold_it(tmp_path, monkeypatch, kind):
    """The same for a file (``check --junit afile/j.xml``): the check before the runs and
    the write itself name the first part."""
    from wmrctl import _fs

    monkeypatch.chdir(tmp_path)
    why = _first_part(kind)
    for attempt in (lambda: _fs.verify_destination("afile/j.xml", file=True), lambda: _fs.write_text("afile/j.xml", "<x/>")):
        with pytest.raises(_fs.WriteError) as exc:
            attempt()
        assert str(exc.value) == f"cannot write afile/j.xml: {why}"


@pytest.mark.slow
def test_a_relative_results_path_after_the_current_folder_was_removed(tmp_path):
    gone = tmp_path / "gone"
    gone.mkdir()
    cfg = short_cfg(tmp_path)
    p = subprocess.run(f"cd {gone} && rmdir {gone} && exec {sys.executable} -m wmrctl simulate {cfg} --no-plots -o rel",
                       shell=True, capture_output=True, text=True, timeout=120, env=env())
    assert p.returncode == 3, (p.stdout, p.stderr)
    assert first_line(p.stderr) == ("error: cannot write results directory rel: the current folder was removed (a "
                                    "relative path is read from it); cd to a folder that exists, or give an absolute path")


@pytest.mark.parametrize("kind", ["dangling", "file"])
def test_a_file_written_under_a_parent_that_cannot_hold_it(tmp_path, kind):
    """Any file wmrctl writes (``check --junit``, a report) names the part at fault."""
    from wmrctl import _fs

    bad = tmp_path / "p"
    if kind == "dangling":
        bad.symlink_to(tmp_path / "nowhere")
        why = f"{bad} is a symbolic link to {tmp_path / 'nowhere'}, which does not exist (create the target or remove the link)"
    else:
        bad.write_text("x\n")
        why = f"{bad} exists and is not a directory"
    with pytest.raises(_fs.WriteError) as exc:
        _fs.write_text(bad / "j.xml", "<x/>")
    assert str(exc.value) == f"cannot write {bad / 'j.xml'}: {why}"   # was: "No such file or directory", "Not a directory"
    assert sorted(os.listdir(tmp_path)) == ["p"]


# ---------------------------------------------------------------- 80. out of memory
STARVED = r"""
import shutil, sys

def install(mode):
    import wmrctl.outputs.storage.folders as F

    def starved(*a, **k):
        raise MemoryError()
    F.write_columns = starved                   # the run's first time series finds no memory
    if mode == "cleanup":                       # nor does the clean-up, the first time
        orig, calls = shutil.rmtree, []

        def rmtree(*a, **k):
            if not calls:
                calls.append(1)
                raise MemoryError()
            return orig(*a, **k)
        shutil.rmtree = rmtree
    elif mode == "escape":                      # nor does the first line of the message: it escapes the guard
        import importlib
        A = importlib.import_module("wmrctl.cli.app")   # (wmrctl.cli.app is also the Typer object's name)
        orig_exit = A.out_of_memory_exit

        def exit_(exc, mark):
            A.out_of_memory_exit = orig_exit
            raise MemoryError()
        A.out_of_memory_exit = exit_

if __name__ == "__main__":
    mode = sys.argv[1]
    del sys.argv[1]
    install(mode)
    from wmrctl.cli import main
    main()
"""


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["run", "cleanup", "escape"])
def test_out_of_memory_is_one_line_exit_3_and_leaves_nothing(tmp_path, mode):
    out = tmp_path / "r"
    drv = tmp_path / "starved.py"
    drv.write_text(STARVED)
    p = subprocess.run([sys.executable, str(drv), mode, "simulate", str(short_cfg(tmp_path)), "--no-plots", "-o", str(out)],
                       capture_output=True, text=True, timeout=120, env=env())
    # was: exit 70 "internal error, a bug in wmrctl: MemoryError", or a traceback and exit 1, and under
    # `ulimit -v` a .tmp-* folder left while the message said nothing was kept
    assert p.returncode == 3, (p.stdout, p.stderr)
    no_traceback(p.stdout, p.stderr)
    assert first_line(p.stderr).startswith("error: cannot write results: out of memory"), p.stderr
    assert len([ln for ln in p.stderr.splitlines() if ln.strip()]) <= 2, p.stderr
    assert "nothing was kept" in p.stderr
    assert listing(out) == []


# ---------------------------------------------------------------- 81. matplotlib's folder not writable
@pytest.mark.slow
@pytest.mark.parametrize("var", ["MPLCONFIGDIR", "XDG_CONFIG_HOME"])
def test_matplotlib_folder_that_cannot_be_written_is_one_note(tmp_path, var):
    blocker = tmp_path / "a-file"
    blocker.write_text("x\n")
    out = tmp_path / "r"
    extra = {"MPLCONFIGDIR": None, var: str(blocker)}
    p = subprocess.run([sys.executable, "-m", "wmrctl", "simulate", str(short_cfg(tmp_path)), "-o", str(out)],
                       capture_output=True, text=True, timeout=120, env=env(**extra))
    assert p.returncode == 0, p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    # was: matplotlib's two lines ("mkdir -p failed for path ...", "Matplotlib created a temporary cache directory ...")
    wanted = blocker if var == "MPLCONFIGDIR" else blocker / "matplotlib"
    why = "it exists and is not a directory" if var == "MPLCONFIGDIR" else f"{blocker} exists and is not a directory"
    assert len(lines) == 1 and lines[0].startswith(f"wmrctl: note: matplotlib's folder {wanted} is not writable ({why}); "
                                                   "using "), lines
    (run,) = out.iterdir()
    assert any(f.suffix == ".png" for f in run.iterdir())
    assert blocker.read_text() == "x\n"


# ---------------------------------------------------------------- 83. the kernel cache on a full disk
@pytest.fixture
def cache_fs(tmp_path):
    """A 64 KiB tmpfs (root only: skipped otherwise), for the kernel cache."""
    d = tmp_path / "small"
    mount_tmpfs(d)
    yield d
    umount(d)


@pytest.mark.slow
def test_kernel_cache_on_a_full_disk_costs_only_the_cache(tmp_path, cache_fs):
    small_fs = cache_fs
    fill(small_fs)     # the writability check (one page written) fails: the private folder is used
    out = tmp_path / "r"
    p = subprocess.run([sys.executable, "-m", "wmrctl", "simulate", str(short_cfg(tmp_path)), "--no-plots",
                        "-o", str(out)], capture_output=True, text=True, timeout=300,
                       env=env(XDG_CACHE_HOME=str(small_fs), NUMBA_CACHE_DIR=None, WMRCTL_CACHE_DIR=None))
    # was: exit 3, "error: cannot write results: [Errno 28] No space left on device", nothing written
    assert p.returncode == 0, p.stderr
    notes = [ln for ln in p.stderr.splitlines() if ln.strip() and "compiling the simulation kernels" not in ln]
    assert len(notes) == 1 and notes[0].startswith(f"wmrctl: note: kernel cache: {small_fs}"), notes
    assert "No space left on device" in notes[0]
    assert listing(out) == folder_of(out)
    assert [f for f in small_fs.rglob("*") if ".tmp." in f.name] == []   # numba's temporary cache files
