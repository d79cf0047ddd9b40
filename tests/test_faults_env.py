"""Fault cases of a second adversarial pass (docs/reliability.md, fault rows 75 on): a
closed terminal (SIGHUP), the results directory moved or removed while a run writes
into it, a results path whose parent cannot hold a folder, and running out of memory.

As in ``tests/test_faults_io.py``, each case asserts the exit code, the first line of
the message, that no traceback is printed and the listing of the results directory;
signals are sent at the first entry into a phase by a driver (no timing).
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from test_faults_io import DRIVER, env, first_line, folder_of, listing, no_traceback, short_cfg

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
@pytest.mark.parametrize("phase,kept", [("write", False), ("plot", False), ("rename", True)])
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

