"""The figure-drawing workers (wmrctl.outputs.figures.pool): the same files as drawing in
this process, in the jobs' order; a worker's error reaches the caller with its type; a
dead worker is an error, not a hang; no worker outlives the drawer; the prestarted drawer
is started only for commands that draw and is claimed by them."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wmrctl.engine.runner import run_scenarios
from wmrctl.experiments.simulate import measure
from wmrctl.outputs import figures as F
from wmrctl.outputs.figures import pool
from wmrctl.scenario.loader import load
from wmrctl.scenario.schema import Scenario

from helpers import short_example

ROOT = Path(__file__).resolve().parent.parent
linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork and /proc")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    cfg = short_example(tmp_path_factory.mktemp("cfg") / "s.yaml")
    r = run_scenarios([load(cfg, Scenario, None)])[0]
    measure([r])
    return r


def _jobs(run, folder):
    folder.mkdir()
    return F.standard([run], folder, "pool-test")


def _children(pid):
    try:
        return [int(p) for p in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


@linux
def test_workers_write_the_same_bytes_in_the_jobs_order(run, tmp_path):
    here = _jobs(run, tmp_path / "here")
    there = _jobs(run, tmp_path / "there")
    assert len(here) >= 6            # enough jobs that both workers draw several
    inline = pool.Drawer(0).draw(here)
    with pool.Drawer(2) as d:
        assert len(d._conns) == 2
        paths = d.draw(there)
    # each job's own file, in order: the split between the workers is undone
    assert [[p.name for p in ps] for ps in paths] == [[p.name for p in ps] for ps in inline]
    assert [p[0].name for p in paths] == [f"{j.stem.name}.png" for j in there]
    for a, b in zip(inline, paths):   # same machine, same versions: same bytes
        assert a[0].read_bytes() == b[0].read_bytes(), a[0].name


@pytest.mark.parametrize("pulls", ["ABABAB", "AAAAAB", "BAABBA", "A"])
def test_claims_give_each_job_once_in_order_to_whichever_worker_asks(pulls):
    import multiprocessing as mp

    from wmrctl.outputs.figures.worker import claims

    turn = mp.get_context("fork").Value("q", 0)
    order = [4, 0, 3, 1, 2]
    workers = {"A": claims(order, turn), "B": claims(order, turn)}
    got = []
    for w in pulls * len(order):
        k = next(workers[w], None)
        if k is not None:
            got.append(k)
    assert got == order                   # all of them, each once, heaviest (first in order) first
    assert turn.value == len(order)


def _slow_draw(job, formats):
    """A stand-in for drawing: sleeps for the job's seconds, says which process drew it."""
    time.sleep(job.kwargs["seconds"])
    return [f"{job.stem}:{os.getpid()}"]


@linux
def test_a_free_worker_takes_the_next_job(monkeypatch, tmp_path):
    """Jobs go to whichever worker is free, not by a split made beforehand: one long job
    and four short ones of the same estimated cost end up with the long one on one
    worker and all the short ones on the other (a split by the estimate, 3 and 2, would
    leave the long job's worker with short ones too, the batch taking 0.9 s, not 0.6)."""
    from wmrctl.outputs.figures import worker
    from wmrctl.outputs.figures.common import FigJob

    monkeypatch.setattr(worker, "draw_one", _slow_draw)     # the workers fork from this process
    jobs = [FigJob("path", tmp_path / "long", {"seconds": 0.6})]
    jobs += [FigJob("path", tmp_path / f"short{i}", {"seconds": 0.05}) for i in range(4)]
    with pool.Drawer(2) as d:
        assert len(d._conns) == 2
        paths = d.draw(jobs)
        again = d.draw(jobs[:1])           # the next batch starts its turns from the first job
    by = [p[0].rsplit(":", 1) for p in paths]
    assert [name for name, _ in by] == [str(j.stem) for j in jobs]     # in the jobs' order
    assert {pid for _, pid in by[1:]} == {pid for _, pid in by[1:2]} != {by[0][1]}
    assert again[0][0].startswith(str(jobs[0].stem))


@linux
def test_released_workers_end_on_their_own_and_draw_nothing_more(run, tmp_path):
    d = pool.Drawer(2)
    try:
        assert len(d.draw(_jobs(run, tmp_path / "a"))) >= 6
        d.release()
        d._leader.join(10)                 # not closed, not killed: the workers stop by themselves
        assert d._leader.exitcode == 0
        with pytest.raises(RuntimeError, match="released"):
            d.submit(_jobs(run, tmp_path / "b"))
    finally:
        d.close()
    assert d._leader is None


def test_a_second_batch_waits_for_the_first_to_be_collected(run, tmp_path):
    with pool.Drawer(1) as d:
        ticket = d.submit(_jobs(run, tmp_path / "a"))
        with pytest.raises(RuntimeError, match="previous batch"):
            d.submit(_jobs(run, tmp_path / "b"))
        assert len(d.result(ticket)) == len(_jobs(run, tmp_path / "c"))


def test_cost_counts_each_figures_panels(run, tmp_path):
    jobs = _jobs(run, tmp_path / "f")
    assert {j.kind for j in jobs} >= {"tracking", "error", "disturbance", "k_hat", "inputs", "path"}
    for j in jobs:
        assert pool.cost(j) == len(F.figure_of(j).axes) + 1, j.stem.name


def test_prebuilt_figures_give_the_same_bytes_and_cover_a_simulate_folder(run, tmp_path):
    """A worker builds the blank figures of a simulate folder ahead (layouts.prebuild):
    the files are the same bytes as without, and every figure of the folder is one of
    them (the layouts listed for prebuilding are those the drawing functions use)."""
    from wmrctl.outputs.figures import extra, paper
    from wmrctl.outputs.figures import layouts as common

    plain = pool.Drawer(0).draw(_jobs(run, tmp_path / "plain"))
    assert not common._STOCK
    keys = paper.LAYOUTS + extra.LAYOUTS
    try:
        assert common.prebuild(keys) == len(keys)
        ahead = pool.Drawer(0).draw(_jobs(run, tmp_path / "ahead"))
        left = sum(len(v) for v in common._STOCK.values())
    finally:
        common._STOCK.clear()
    assert len(plain) == len(keys) and left == 0
    for a, b in zip(plain, ahead):
        assert a[0].read_bytes() == b[0].read_bytes(), a[0].name


def test_prebuild_stops_as_soon_as_a_job_arrives():
    from wmrctl.outputs.figures import paper
    from wmrctl.outputs.figures import layouts as common

    answers = iter([False, False, True])
    try:
        assert common.prebuild(paper.LAYOUTS, stop=lambda: next(answers)) == 2
        assert sum(len(v) for v in common._STOCK.values()) == 2
    finally:
        common._STOCK.clear()


def test_the_head_start_leaves_the_collector_nothing_of_the_leaders_to_walk():
    """After the leader's head start (matplotlib imported, warmed, the blank figures
    built) every object then alive is frozen: a full collection in a forked worker walks
    none of them (walking them copied the leader's pages into each worker).  What is
    made afterwards is still collected.  In a fresh process: the freeze is process-wide."""
    code = ("import gc\n"
            "from wmrctl.outputs.figures import layouts\n"
            "from wmrctl.outputs.figures.worker import head_start\n"
            "head_start()\n"
            "assert layouts._STOCK, 'no blank figures were built'\n"
            "print(gc.get_freeze_count(), len(gc.get_objects()))\n"
            "class Cycle:\n"
            "    pass\n"
            "c = Cycle(); c.me = c; del c\n"
            "print(gc.collect())\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    frozen, tracked, collected = map(int, out.stdout.split())
    assert frozen > 50_000               # matplotlib alone: well over that many tracked objects
    assert tracked < 100                 # left for a collection to walk: what the print itself made
    assert collected >= 1                # a cycle made after the freeze is still freed


FREED = """
import resource, sys
import numpy as np
from wmrctl.outputs.figures.worker import keep_freed_memory
if sys.argv[1] == "keep":
    assert keep_freed_memory()
a = np.ones(5 << 20, np.uint8); del a                 # the first one may fault its pages in
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(10):                                   # a figure's pixel buffer, ten times
    a = np.ones(5 << 20, np.uint8); del a
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


@pytest.mark.skipif(__import__("platform").libc_ver()[0] != "glibc", reason="glibc's mallopt")
def test_a_worker_reuses_the_memory_it_freed_without_faulting_it_in_again():
    """Ten 5-MB buffers, allocated and freed in turn: with the worker's malloc settings
    the pages of the first are reused (no page fault at all); without them each buffer
    is mapped afresh and faulted in (dozens of faults each, hundreds in all, even with
    transparent huge pages)."""
    faults = {how: int(subprocess.run([sys.executable, "-c", FREED, how], capture_output=True, text=True,
                                      check=True).stdout) for how in ("keep", "default")}
    assert faults["keep"] < 10 < 100 < faults["default"]


@linux
def test_a_workers_error_reaches_the_caller_and_the_worker_goes_on(run, tmp_path):
    jobs = _jobs(run, tmp_path / "f")
    broken = type(jobs[0])("tracking", tmp_path / "f" / "broken", {"runs": [], "no_such_argument": 1})
    with pool.Drawer(2) as d:
        with pytest.raises(TypeError, match="no_such_argument") as got:
            d.draw([jobs[0], broken, jobs[1]])
        assert [p[0].exists() for p in d.draw(jobs[:2])] == [True, True]   # the workers still serve
    with pytest.raises(TypeError, match="no_such_argument") as here:       # drawn in this process
        pool.Drawer(0).draw([jobs[0], broken])
    for exc in (got.value, here.value):       # which figure, where, and the drawing's traceback (it crossed the pipe)
        info = exc.wmrctl_drawing
        assert info["figure"] == "broken" and info["where"].startswith("outputs/figures/worker.py:")
        assert "no_such_argument" in info["traceback"] and "in figure_of" in info["traceback"]


@linux
def test_a_dead_worker_is_an_error_not_a_hang(run, tmp_path):
    jobs = _jobs(run, tmp_path / "f")
    d = pool.Drawer(2)
    deadline = time.monotonic() + 30
    while len(_children(d._leader.pid)) < 1 and time.monotonic() < deadline:   # the sibling is forked after warming
        time.sleep(0.05)
    os.kill(d._leader.pid, signal.SIGKILL)    # the sibling dies with it
    t0 = time.monotonic()
    with pytest.raises(pool.WorkerDied, match=rf"\(pid {d._leader.pid}\) was killed by SIGKILL"):
        d.draw(jobs)
    assert time.monotonic() - t0 < 10
    d.close()


@linux
def test_no_worker_outlives_the_drawer():
    d = pool.Drawer(3)
    leader = d._leader.pid
    deadline = time.monotonic() + 30
    while len(_children(leader)) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    kids = _children(leader)
    assert len(kids) == 2
    d.close()
    for pid in [leader, *kids]:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


@pytest.mark.parametrize("argv,started", [
    (["simulate", "x.yaml"], True),
    (["compare", "dsc", "nndsc", "-o", "out"], True),
    (["reproduce"], True),
    (["simulate", "x.yaml", "--no-plots"], False),
    (["simulate", "--help"], False),
    (["runs"], False),
    (["check", "configs/"], False),
    ([], False),
])
def test_prestart_only_for_commands_that_draw(monkeypatch, argv, started):
    made = []
    monkeypatch.setattr(pool, "Drawer", lambda workers=1, formats=None: made.append(workers) or ("drawer", workers))
    monkeypatch.setattr(pool, "_PRESTARTED", None)
    pool.prestart(argv)
    assert (pool._PRESTARTED is not None) is started
    assert made == ([2] if started else [])


@linux
def test_the_command_claims_the_prestarted_drawer_and_no_plots_kills_it(monkeypatch):
    monkeypatch.setattr(pool, "_PRESTARTED", None)
    pool.prestart(["simulate", "x.yaml"])
    first = pool._PRESTARTED
    assert pool.drawer(2, ("svg",)) is first and first.formats == ("svg",) and pool._PRESTARTED is None
    first.close()
    pool.prestart(["compare"])
    second = pool._PRESTARTED
    inline = pool.drawer(0)
    assert inline is not second and inline._leader is None
    assert second._leader is None, "a prestarted drawer that is not wanted must be stopped"


@linux
def test_console_script_with_closed_stdout_still_writes_its_figures(tmp_path):
    """The workers are forked before the command line repairs the standard streams: with
    fd 1 closed, a pipe must not take its number (prints would land in a worker's pipe)."""
    cfg = short_example(tmp_path / "s.yaml")
    out = tmp_path / "r"
    p = subprocess.run(f'"{sys.executable}" -m wmrctl simulate "{cfg}" -o "{out}" >&-', shell=True,
                       capture_output=False, stderr=subprocess.PIPE, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    (folder,) = out.iterdir()
    assert (folder / "fig4_velocity.png").stat().st_size > 10_000 and (folder / "metrics.csv").exists()


@linux
def test_entry_repairs_a_closed_stdout_before_the_workers_pipes_are_opened():
    code = ("import os, sys\n"
            "sys.argv = ['wmrctl', 'simulate', 'x.yaml']\n"
            "import wmrctl.cli as cli\n"
            "from wmrctl.outputs.figures import pool\n"
            "def fake():\n"
            "    sys.stderr.write(os.readlink('/proc/self/fd/1') + '\\n')\n"
            "    pool.drawer(0)\n"          # stop the prestarted workers
            "cli.main = fake\n"
            "from wmrctl import _entry\n"
            "_entry.main()\n")
    p = subprocess.run(f'"{sys.executable}" -c "$CODE" >&-', shell=True, env={**os.environ, "CODE": code},
                       stderr=subprocess.PIPE, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert p.stderr.strip() == os.devnull     # not a socket of the drawing workers
