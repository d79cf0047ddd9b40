"""The figure-drawing workers (wmrctl.outputs.report.figures.pool): the same files as drawing in
this process, in the jobs' order; a drawing's error reaches the caller naming the figure;
a dead worker is an error naming it, not a hang; no worker outlives the drawer; the
prestarted drawer is started only for commands that draw and is claimed by them."""
import multiprocessing as mp
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wmrctl.engine.runner import run_scenarios
from wmrctl.experiments.simulate import measure
from wmrctl.outputs.report import figures as F
from wmrctl.outputs.report.figures import pool
from wmrctl.scenario.loader import load
from wmrctl.scenario.schema import Scenario

from helpers import short_example

ROOT = Path(__file__).resolve().parent.parent
linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forkserver and PR_SET_PDEATHSIG")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    cfg = short_example(tmp_path_factory.mktemp("cfg") / "s.yaml")
    r = run_scenarios([load(cfg, Scenario, None)])[0]
    measure([r])
    return r


def _jobs(run, folder):
    folder.mkdir()
    return F.standard([run], folder, "pool-test")


def _workers(before: set) -> list:
    """The worker processes started since ``before`` (a set of ``mp.active_children()``)."""
    deadline = time.monotonic() + 60
    while True:
        new = [p for p in mp.active_children() if p not in before]
        if new or time.monotonic() > deadline:
            return new
        time.sleep(0.05)


@linux
@pytest.mark.slow
def test_workers_write_the_same_bytes_in_the_jobs_order(run, tmp_path):
    here = _jobs(run, tmp_path / "here")
    there = _jobs(run, tmp_path / "there")
    assert len(here) >= 6            # enough jobs that both workers draw several
    inline = pool.Drawer(0).draw(here)
    with pool.Drawer(2) as d:
        paths = d.draw(there)
        assert d.workers == 2
    assert [[p.name for p in ps] for ps in paths] == [[p.name for p in ps] for ps in inline]
    assert [p[0].name for p in paths] == [f"{j.stem.name}.png" for j in there]
    for a, b in zip(inline, paths):   # same machine, same versions: same bytes
        assert a[0].read_bytes() == b[0].read_bytes(), a[0].name


def test_paper_choice_draws_the_numbered_figures_and_the_html_shows_what_was_drawn(run, tmp_path):
    from wmrctl.outputs.report.html_report import write_html

    jobs = _jobs(run, tmp_path / "f")
    assert {j.kind for j in jobs} >= {"k_hat", "inputs", "path"}   # beyond the paper: no number
    pool.Drawer(0, figures="paper").draw(jobs)
    drawn = sorted(p.name for p in (tmp_path / "f").glob("*.png"))
    assert drawn == sorted(f"{j.stem.name}.png" for j in jobs if j.paper_fig) and drawn
    text = write_html(tmp_path / "f", "t", jobs).read_text()
    assert text.count("<figure>") == len(drawn) and "Beyond the paper" not in text
    pool.Drawer(0, figures="all").draw(jobs)
    assert len(list((tmp_path / "f").glob("*.png"))) == len(jobs)


@linux
def test_released_workers_draw_nothing_more(run, tmp_path):
    with pool.Drawer(1) as d:
        assert len(d.draw(_jobs(run, tmp_path / "a"))) >= 6
        d.release()
        with pytest.raises(RuntimeError, match="released"):
            d.submit(_jobs(run, tmp_path / "b"))


@linux
@pytest.mark.slow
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


@linux
def test_a_drawings_error_names_the_figure_and_the_workers_go_on(run, tmp_path):
    jobs = _jobs(run, tmp_path / "f")
    broken = type(jobs[0])("tracking", tmp_path / "f" / "broken", {"runs": [], "no_such_argument": 1})
    with pool.Drawer(2) as d:
        with pytest.raises(TypeError, match="no_such_argument") as got:
            d.draw([jobs[0], broken, jobs[1]])
        assert [p[0].exists() for p in d.draw(jobs[:2])] == [True, True]   # the workers still serve
    with pytest.raises(TypeError, match="no_such_argument") as here:       # drawn in this process
        pool.Drawer(0).draw([jobs[0], broken])
    for exc in (got.value, here.value):       # which figure, where, and the drawing's traceback (it was pickled)
        info = exc.wmrctl_drawing
        assert info["figure"] == "broken" and info["where"].startswith("outputs/report/figures/pool.py:")
        assert "no_such_argument" in info["traceback"] and "in figure_of" in info["traceback"]


@linux
def test_a_killed_worker_is_an_error_naming_it_not_a_hang(run, tmp_path):
    jobs = _jobs(run, tmp_path / "f")
    before = set(mp.active_children())
    d = pool.Drawer(2)
    d.draw(jobs[:1])                   # started: the worker dies while it waits for work
    victim = _workers(before)[0]
    os.kill(victim.pid, signal.SIGKILL)
    t0 = time.monotonic()
    with pytest.raises(pool.WorkerDied, match=rf"\(pid {victim.pid}\) was killed by SIGKILL"):
        d.draw(jobs)
    assert time.monotonic() - t0 < 30
    d.kill()


@linux
def test_no_worker_outlives_the_drawer(run, tmp_path):
    before = set(mp.active_children())
    d = pool.Drawer(2)
    d.draw(_jobs(run, tmp_path / "f")[:2])
    kids = _workers(before)
    assert len(kids) == 2
    d.close()
    for p in kids:
        with pytest.raises(ProcessLookupError):
            os.kill(p.pid, 0)


@linux
@pytest.mark.parametrize("what", ["pipe", "process"])
def test_no_pipe_or_no_process_draws_here(monkeypatch, run, tmp_path, what):
    import errno
    import multiprocessing.connection as MC
    import multiprocessing.process as MP

    def refuse(*a, **k):
        raise OSError(errno.EMFILE if what == "pipe" else errno.EAGAIN, "refused")

    monkeypatch.setattr(MC, "Pipe", refuse) if what == "pipe" else monkeypatch.setattr(MP.BaseProcess, "start", refuse)
    with pool.Drawer(2) as d:
        paths = d.draw(_jobs(run, tmp_path / "f")[:2])
        assert d.workers == 0
    assert all(p[0].stat().st_size > 10_000 for p in paths)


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
def test_the_command_claims_the_prestarted_drawer_and_no_plots_stops_it(monkeypatch, run, tmp_path):
    monkeypatch.setattr(pool, "_PRESTARTED", None)
    pool.prestart(["simulate", "x.yaml"])
    first = pool._PRESTARTED
    assert pool.drawer(2, ("svg",)) is first and first.formats == ("svg",) and pool._PRESTARTED is None
    first.close()
    before = set(mp.active_children())
    pool.prestart(["compare"])
    second = pool._PRESTARTED
    kids = _workers(before)
    inline = pool.drawer(0)
    assert inline is not second and inline.workers == 0
    assert [p[0].exists() for p in inline.draw(_jobs(run, tmp_path / "f")[:1])] == [True]
    for p in kids:                       # a prestarted drawer that is not wanted is stopped
        p.join(10)
        assert p.exitcode is not None


@linux
@pytest.mark.slow
def test_console_script_with_closed_stdout_still_writes_its_figures(tmp_path):
    """The workers start before the command line repairs the standard streams: with fd 1
    closed, a pipe must not take its number (prints would land in a worker's pipe)."""
    cfg = short_example(tmp_path / "s.yaml")
    out = tmp_path / "r"
    p = subprocess.run(f'"{sys.executable}" -m wmrctl simulate "{cfg}" -o "{out}" >&-', shell=True,
                       capture_output=False, stderr=subprocess.PIPE, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    (folder,) = out.iterdir()
    assert (folder / "fig4_velocity.png").stat().st_size > 10_000 and (folder / "metrics.csv").exists()
