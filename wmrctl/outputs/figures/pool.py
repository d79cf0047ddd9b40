r"""Drawing figures: in this process, or in worker processes started early.

A :class:`Drawer` with workers forks one *leader* process when it is created (before
the caller loads the engine).  The leader imports matplotlib and warms its caches
(fonts, the mathtext parser, the axis labels every figure uses) while the caller runs
its simulation on the other core; only then does it fork its sibling workers, which
inherit that warm state instead of paying for it again on a busy core.  The caller's
process never imports matplotlib.  ``draw`` sends the batch of :class:`~.common.FigJob`
objects (plain data) over each worker's pipe; each worker that is free takes the next job
not yet taken, heaviest first (``worker.claims``), and ``draw`` returns the written paths
in the jobs' order.

A worker that dies makes ``submit`` or ``result`` raise :class:`WorkerDied`, naming the
worker and how it ended (its pipe reaches end of file: each pipe end is held by one
process only); every worker dies with its parent, however the parent ends.  Where no
worker can be started (no ``fork``, no free file descriptor, a process limit), the
figures are drawn in the calling process; where the leader cannot fork a sibling, it
serves that sibling's pipe itself.
"""
from __future__ import annotations

import errno
import multiprocessing as mp
import os
import signal
import time

from ..._process import DRAWING_COMMANDS, draws  # noqa: F401 - the rule, where the console script reads it
from .worker import DRAW, cost, draw_all, draw_one, figure_of  # noqa: F401 - the drawing functions, re-exported
from .worker import _leader as _lead


class WorkerDied(OSError):
    """A figure-drawing worker ended before it answered: the figures were not written."""

    def __init__(self, pid, how: str):
        super().__init__(errno.EPIPE, f"a figure-drawing worker (pid {pid}) {how}; the figures were not drawn")
        self.pid = pid

    def __str__(self) -> str:
        return self.strerror


def _how(code) -> str:
    """``multiprocessing`` exit code (negative: the signal) as words."""
    if code is None:
        return "ended (how is not known)"
    if code < 0:
        try:
            return f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with code {code}"


def _zombie_status(pid: int, wait_s: float = 1.0):
    """The exit code (as :func:`_how` takes it) of a dead sibling: it is not our child,
    but it stays a zombie of the leader, whose ``/proc/<pid>/stat`` keeps its wait
    status (Linux); None when that cannot be read."""
    deadline = time.monotonic() + wait_s
    while True:
        try:
            fields = open(f"/proc/{pid}/stat", encoding="ascii").read().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            return None
        if fields[0] == "Z" and len(fields) >= 50:
            status = int(fields[-1])
            return -(status & 0x7F) if status & 0x7F else (status >> 8) & 0xFF
        if time.monotonic() > deadline:
            return None
        time.sleep(0.01)


def _children(pid: int) -> list[int]:
    try:
        return [int(k) for k in open(f"/proc/{pid}/task/{pid}/children", encoding="ascii").read().split()]
    except OSError:
        return []


class Drawer:
    """Worker processes that draw figures; ``workers=0`` draws in the calling process."""

    def __init__(self, workers: int = 1, formats=("png",)):
        self.formats = tuple(formats or ("png",))
        self.workers = max(0, int(workers))
        self._conns = []
        self._pids = []
        self._leader = None
        self._turn = None              # how many jobs of the batch being drawn the workers have taken
        self._open = False             # a batch was submitted and its result not yet asked for
        self._released = False         # the workers were asked to stop
        if self.workers:
            try:
                self._start()
            except OSError:                # no pipe or no process to be had: draw here
                self.workers, self._leader, self._conns, self._pids = 0, None, [], []

    def _start(self) -> None:
        methods = mp.get_all_start_methods()
        ctx = mp.get_context("fork" if "fork" in methods else methods[0])
        pairs = []
        try:
            for _ in range(self.workers if ctx.get_start_method() == "fork" else 1):  # no fork: no siblings
                pairs.append(ctx.Pipe())
            mine, theirs = [a for a, _ in pairs], [b for _, b in pairs]
            turn = ctx.Value("q", 0)
            leader = ctx.Process(target=_lead, args=(theirs, mine, os.getpid(), turn), daemon=True)
            leader.start()
        except BaseException:
            for c in (c for pair in pairs for c in pair):
                c.close()
            raise
        for c in theirs:
            c.close()
        self.workers, self._leader, self._conns, self._pids = len(mine), leader, mine, [None] * len(mine)
        self._turn = turn

    def _recv(self, i):
        """The next reply of worker ``i`` (its id, sent first, is kept on the way)."""
        while True:
            msg = self._conns[i].recv()
            if isinstance(msg, tuple) and msg[0] == "pid":
                self._pids[i] = msg[1]
                continue
            return msg

    def _died(self, i) -> WorkerDied:
        """The error for worker ``i``, whose pipe broke: the leader's death (which takes
        every sibling with it) if the leader is dead, else that worker's own end."""
        conn = self._conns[i]
        try:
            while self._pids[i] is None and conn.poll(0):
                self._recv(i)
        except (EOFError, OSError):
            pass
        self._leader.join(0.2 if i else 1.0)
        code, pid = self._leader.exitcode, self._pids[i]
        if code is not None or i == 0 or pid == self._leader.pid:
            return WorkerDied(self._leader.pid, _how(code))
        if pid is None:                # died before it said its id: a dead child of the leader
            dead = [k for k in _children(self._leader.pid) if _zombie_status(k, 0) is not None]
            pid = dead[0] if len(dead) == 1 else "unknown"
        return WorkerDied(pid, _how(_zombie_status(pid) if isinstance(pid, int) else None))

    def draw(self, jobs, formats=None) -> list[list]:
        """Write every job's files; return one list of paths per job, in order."""
        return self.result(self.submit(jobs, formats))

    def submit(self, jobs, formats=None):
        """Hand ``jobs`` to the workers and return at once (the caller can write its
        other files meanwhile); :meth:`result` waits for them.  Every worker is sent the
        whole batch and draws the jobs it claims (:func:`~.worker.claims`), heaviest
        first (:func:`cost`), until none is left.  Without workers the jobs are drawn
        here, now.  One batch at a time: its :meth:`result` comes before the next."""
        jobs = list(jobs)
        formats = tuple(formats or self.formats)
        if not jobs or not self._conns:
            return ("done", draw_all(jobs, formats))
        if self._open:
            raise RuntimeError("the figures of the previous batch have not been collected (Drawer.result)")
        if self._released:
            raise RuntimeError("the drawing workers were released (Drawer.release): nothing more can be drawn")
        costs = [cost(j) for j in jobs]
        order = sorted(range(len(jobs)), key=lambda k: (-costs[k], k))
        with self._turn.get_lock():    # no worker is claiming: the last batch's result is in
            self._turn.value = 0
        self._open = True
        for i in range(len(self._conns)):
            try:
                self._conns[i].send((jobs, formats, order))
            except OSError:
                self._open = False
                raise self._died(i) from None
        return ("sent", len(jobs))

    def result(self, ticket) -> list[list]:
        """The paths of a :meth:`submit`, in the order of its jobs; re-raises a worker's error."""
        state, data = ticket
        if state == "done":
            return data
        out = [None] * data
        error = None
        try:
            for i in range(len(self._conns)):
                try:
                    ok, paths = self._recv(i)
                except (EOFError, OSError):
                    ok, paths = False, self._died(i)
                if not ok:
                    error = error or paths
                    continue
                for k, p in paths:
                    out[k] = p
        finally:
            self._open = False
        if error is not None:
            raise error
        return out

    def release(self) -> None:
        """Ask every worker to stop, without waiting: they end while the caller goes on
        (printing its summary); :meth:`close` then finds them gone.  Nothing can be drawn
        after it."""
        if self._leader is None or self._released:
            return
        self._released = True
        for c in self._conns:
            try:
                c.send(None)
            except (BrokenPipeError, OSError):
                pass

    def close(self) -> None:
        """Ask every worker to stop (unless :meth:`release` did) and wait for the leader
        (which waits for its siblings); a worker that does not stop within 5 s is killed."""
        if self._leader is None:
            return
        self.release()
        for c in self._conns:
            c.close()
        self._leader.join(5)
        if self._leader.is_alive():
            self._leader.kill()          # its siblings die with it
            self._leader.join()
        self._leader, self._conns, self._pids = None, [], []

    def kill(self) -> None:
        """Stop at once, whatever the workers are doing (their siblings die with the leader)."""
        if self._leader is not None and self._leader.is_alive():
            self._leader.kill()
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if exc[0] is not None:
            self.kill()                  # interrupted or failed: do not wait for drawings
        else:
            self.close()


# A drawer started by :func:`prestart` before the command line was parsed, waiting for
# the command to claim it with :func:`drawer`.
_PRESTARTED: Drawer | None = None


def prestart(argv: list[str], workers: int = 2) -> None:
    """Start the drawing workers first thing, when the command line names a command that
    draws and does not say ``--no-plots``: their matplotlib import then overlaps the
    command's own imports and simulation instead of following them.  Unclaimed workers
    end with the process (they are daemons, and die with their parent)."""
    global _PRESTARTED
    if _PRESTARTED is not None or not draws(argv):
        return
    _PRESTARTED = Drawer(workers)    # no fork, no pipes: a drawer that draws in the command's process


def drawer(workers: int, formats=None) -> Drawer:
    """The prestarted drawer when there is one and workers are wanted, else a new one."""
    global _PRESTARTED
    d, _PRESTARTED = _PRESTARTED, None
    if d is not None:
        if workers:
            d.formats = tuple(formats or ("png",))
            return d
        d.kill()
    return Drawer(workers, formats)
