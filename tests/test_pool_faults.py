"""The figure-drawing workers under a hostile user and environment, through the console
script's own entry (``wmrctl._entry.main``, which prestarts the workers): a worker that
dies is exit 3 and one line naming it; a signal
before a command's guarded block is 130 / 143 and one line; no process is left behind and
nothing half-written is kept.  The cases are the figure-drawing worker rows of docs/reliability.md."""
from __future__ import annotations

import errno
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wmrctl.outputs.report import figures as F

from helpers import short_example

ROOT = Path(__file__).resolve().parent.parent
linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc and PR_SET_PDEATHSIG")

# Runs the console script's entry with one fault installed first (in the main process:
# the workers are forked from a fresh forkserver and never see the patches).
DRIVER = r"""
import os, signal, sys, time

def kill_self_before(obj, name, sig):
    orig = getattr(obj, name)

    def wrapped(*a, **k):
        os.kill(os.getpid(), sig)
        return orig(*a, **k)
    setattr(obj, name, wrapped)


def workers():
    import multiprocessing as mp

    deadline = time.monotonic() + 60
    while not mp.active_children() and time.monotonic() < deadline:   # the workers start in a thread
        time.sleep(0.01)
    return mp.active_children()


def install(fault):
    import wmrctl.outputs.report.figures.pool as P
    if fault in ("worker-killed-drawing", "worker-killed-before-submit"):
        orig = P.Drawer.submit
        def submit(self, jobs, formats=None):
            victim = workers()[0]
            open("victim", "w").write(str(victim.pid))
            if fault.endswith("before-submit"):
                os.kill(victim.pid, signal.SIGKILL)
                victim.join(10)
            ticket = orig(self, jobs, formats)
            if victim.exitcode is None:
                os.kill(victim.pid, signal.SIGKILL)     # while the workers draw
            return ticket
        P.Drawer.submit = submit
    elif fault in ("term-after-prestart", "int-after-prestart"):
        kill_self_before(P, "prestart", signal.SIGTERM if fault.startswith("term") else signal.SIGINT)
    elif fault in ("int-while-parsing", "term-while-parsing"):
        try:
            from typer._click import core   # typer's own copy of click
        except ImportError:
            from click import core
        kill_self_before(core.Command, "parse_args", signal.SIGINT if fault.startswith("int") else signal.SIGTERM)
    elif fault in ("term-in-numpy-import", "int-in-numpy-import"):
        sig = signal.SIGTERM if fault.startswith("term") else signal.SIGINT

        class Finder:   # the signal lands inside numpy's C-level import of datetime
            def find_spec(self, name, path=None, target=None):
                if name == "datetime":
                    sys.meta_path.remove(self)
                    os.kill(os.getpid(), sig)
                return None
        sys.modules.pop("datetime", None)
        sys.meta_path.insert(0, Finder())


if __name__ == "__main__":
    fault = sys.argv.pop(1)
    install(fault)
    sys.argv[0] = "wmrctl"
    from wmrctl._entry import main
    main()
"""


def _config(tmp_path: Path) -> Path:
    cfg = short_example(tmp_path / "s.yaml")
    return cfg


def _session(sid: int) -> list[int]:
    """Processes (not zombies) of the session ``sid``: what the run left behind."""
    left = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                fields = Path(f"/proc/{d}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[3]) == sid and fields[0] != "Z":
                left.append(int(d))
    return left


def drive(tmp_path: Path, fault: str, args: list[str], limit_fds: int | None = None):
    """Run the entry with ``fault`` in its own session; return (code, stderr, results
    listing, processes of its session still alive 1.5 s after it ended)."""
    drv = tmp_path / "driver.py"
    drv.write_text(DRIVER)
    out = tmp_path / "r"

    def limits():
        if limit_fds is not None:
            import resource

            resource.setrlimit(resource.RLIMIT_NOFILE, (limit_fds, limit_fds))

    p = subprocess.Popen([sys.executable, str(drv), fault, *args, "-o", str(out)], cwd=tmp_path,
                         env={**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "200"}, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True, start_new_session=True, preexec_fn=limits)
    try:
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    deadline = time.monotonic() + 1.5
    while _session(p.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    left = _session(p.pid)
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    listing = sorted(str(f.relative_to(out)) for f in out.rglob("*")) if out.exists() else []
    return p.returncode, err, listing, left


@linux
@pytest.mark.slow
@pytest.mark.parametrize("fault", ["worker-killed-drawing", "worker-killed-before-submit"])
def test_a_dead_worker_is_exit_3_and_one_line(tmp_path, fault):
    code, err, listing, left = drive(tmp_path, fault, ["simulate", str(_config(tmp_path))])
    assert code == 3, err
    victim = (tmp_path / "victim").read_text()
    assert err.strip() == (f"error: cannot write results: a figure-drawing worker (pid {victim}) was killed by "
                           "SIGKILL; the figures were not drawn"), err
    assert listing == [] and left == []        # the staging folder removed, no worker left


@linux
@pytest.mark.parametrize("fault,code,line", [
    ("term-after-prestart", 143, "terminated: nothing was kept"),   # was killed by SIGTERM: -15, no line
    ("int-after-prestart", 130, "interrupted: nothing was kept"),   # was a KeyboardInterrupt traceback
    ("term-while-parsing", 143, "terminated: nothing was kept"),
    ("term-in-numpy-import", 143, "terminated: nothing was kept"),  # numpy turned it into an ImportError
    ("int-in-numpy-import", 130, "interrupted: nothing was kept"),
])
@pytest.mark.slow
def test_a_signal_before_the_guarded_block_is_its_exit_code_and_one_line(tmp_path, fault, code, line):
    got, err, listing, left = drive(tmp_path, fault, ["simulate", str(_config(tmp_path))])
    assert got == code, err
    assert err.strip().startswith(line) and len(err.strip().splitlines()) == 1, err   # no traceback
    assert listing == [] and left == []


@linux
@pytest.mark.slow
def test_too_many_open_files_names_the_limit(tmp_path):
    """Under such a limit no worker is started (the figures are drawn in the command's
    process), and under a low enough one the fonts (or a file) cannot be opened.  How low depends on matplotlib (3.11 fails at
    16, 3.10 draws at 16), so the limit comes down from 16: each run either writes its
    complete folder or fails with exit 3 and a line that names the limit (it said
    "cannot write <font>"), leaving nothing; and one of them fails."""
    failed = []
    for n in (16, 14, 12, 10):
        (tmp_path / str(n)).mkdir()
        code, err, listing, left = drive(tmp_path / str(n), "none", ["simulate", str(_config(tmp_path)), "--figures", "all"],
                                         limit_fds=n)
        assert left == [], n
        if code == 0:
            (folder,) = {p.split("/")[0] for p in listing}
            assert {"metrics.csv", "timeseries.csv", "manifest.json"} <= {p.split("/")[-1] for p in listing}, listing
            assert len([p for p in listing if p.endswith(".png")]) == 8, listing
            continue
        assert code == 3, err
        assert re.fullmatch(rf"error: cannot write results: too many open files \(the limit, ulimit -n, is {n}\)"
                            r"( when opening \S+)?", err.strip()), err
        assert not [p for p in listing if not p.startswith(".tmp")]
        failed.append(n)
        break
    assert failed, "no limit down to 10 descriptors made simulate fail"


# ------------------------------------------------------------------ the Drawer itself
def _jobs(tmp_path, n=4):
    from wmrctl.engine.runner import run_scenarios
    from wmrctl.experiments.simulate import measure
    from wmrctl.scenario.loader import load
    from wmrctl.scenario.schema import Scenario

    r = run_scenarios([load(_config(tmp_path), Scenario, None)])[0]
    measure([r])
    (tmp_path / "f").mkdir()
    return F.standard([r], tmp_path / "f", "faults")[:n]


def test_svg_bytes_repeat(tmp_path):
    """matplotlib salts the ids of an SVG's clip paths and markers with a random uuid
    unless ``svg.hashsalt`` is set: two drawings of one figure differed in ~20 ids."""
    (job,) = _jobs(tmp_path, 1)
    a = F.draw_one(job, ("svg",))[0].read_bytes()
    b = F.draw_one(job, ("svg",))[0].read_bytes()
    assert b"clip-path" in a and a == b


def test_a_full_disk_names_the_figure(monkeypatch, tmp_path):
    """matplotlib's writers raise ENOSPC without a file name; the error, sent back from a
    worker, said only "cannot write results: [Errno 28] No space left on device"."""
    from matplotlib.figure import Figure

    (job,) = _jobs(tmp_path, 1)

    def full(self, *a, **k):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Figure, "savefig", full)
    with pytest.raises(OSError) as exc:
        F.draw_one(job, ("svg",))
    assert exc.value.filename == f"{job.stem}.svg" and exc.value.errno == errno.ENOSPC
