r"""Drawing figures: in this process, or in worker processes started early.

A :class:`Drawer` with workers forks one *leader* process when it is created (before
the caller loads the engine).  The leader imports matplotlib and warms its caches
(fonts, the mathtext parser, the axis labels every figure uses) while the caller runs
its simulation on the other core; only then does it fork its sibling workers, which
inherit that warm state instead of paying for it again on a busy core.  The caller's
process never imports matplotlib.  ``draw`` sends :class:`~.common.FigJob` objects
(plain data) over one pipe per worker and returns the written paths in order.

A worker that dies makes ``draw`` raise (its pipe reaches end of file: each pipe end is
held by one process only); every worker dies with its parent, however the parent ends.
"""
from __future__ import annotations

import multiprocessing as mp
import os

# kind -> (module, function) of the drawing functions
DRAW = {
    "tracking": ("paper", "tracking"), "error": ("paper", "error"), "disturbance": ("paper", "disturbance"),
    "k_hat": ("extra", "k_hat"), "inputs": ("extra", "inputs"), "path": ("extra", "path"),
    "metric_vs_axis": ("sweep", "metric_vs_axis"), "heatmap": ("sweep", "heatmap"),
    "distribution": ("sweep", "distribution"),
}


def figure_of(job):
    """The :class:`matplotlib.figure.Figure` of one job (drawn, not saved)."""
    import importlib

    mod, fn = DRAW[job.kind]
    return getattr(importlib.import_module(f"{__package__}.{mod}"), fn)(**job.kwargs)


def draw_one(job, formats=("png",)):
    """Draw one job and write it in every format; return the paths."""
    from .common import save

    fig = figure_of(job)
    return save(fig, job.stem, formats)


def _init(parent: int) -> None:
    """A drawing worker leaves Ctrl-C to its parent, which shuts it down, and dies with
    its parent however the parent ends (no orphan holds the terminal's pipes)."""
    import signal

    from ..._process import die_with_parent

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent(parent)


def _warm() -> None:
    """Import matplotlib and the drawing modules, load the fonts, and parse the axis
    labels of the units table once (the mathtext parser caches what it has parsed).
    The worker draws with Agg whatever ``MPLBACKEND`` says (an unknown name would make
    the import itself fail)."""
    os.environ["MPLBACKEND"] = "Agg"
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from . import extra, paper, sweep  # noqa: F401
    from .common import DPI, SYMBOL, label

    fig = Figure(dpi=DPI)
    ax = fig.add_subplot()
    ax.plot([0, 1])
    ax.set_xlabel(label("t"))
    for name in SYMBOL:                # axis labels (10 pt), drawn by most figures
        fig.text(0, 0, label(name))
    FigureCanvasAgg(fig).draw()


def _serve(conn) -> None:
    """Draw what arrives on ``conn`` until ``None`` or end of file; answer each batch with
    ``(True, paths)`` or ``(False, exception)``."""
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        jobs, formats = msg
        try:
            reply = (True, [draw_one(j, formats) for j in jobs])
        except BaseException as exc:  # noqa: BLE001 - the caller re-raises it
            reply = (False, exc)
        try:
            conn.send(reply)
        except Exception:  # noqa: BLE001 - an exception that does not pickle
            import traceback

            conn.send((False, RuntimeError("".join(traceback.format_exception(reply[1])))))


def _leader(conns, others, parent: int) -> None:
    """Warm, fork one sibling per further pipe, then serve the first pipe."""
    _init(parent)
    for c in others:                   # the caller's ends: only the caller holds them
        c.close()
    _warm()
    kids = []
    for i, c in enumerate(conns[1:], 1):
        pid = os.fork()
        if pid == 0:                   # sibling: keep only its own pipe end
            code = 0
            try:
                for j, cc in enumerate(conns):
                    if j != i:
                        cc.close()
                _init(os.getppid())
                _serve(c)
            except BaseException:  # noqa: BLE001
                code = 1
            finally:
                os._exit(code)
        kids.append(pid)
        c.close()
    try:
        _serve(conns[0])
    finally:
        for pid in kids:
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass


class Drawer:
    """Worker processes that draw figures; ``workers=0`` draws in the calling process."""

    def __init__(self, workers: int = 1, formats=("png",)):
        self.formats = tuple(formats or ("png",))
        self.workers = max(0, int(workers))
        self._conns = []
        self._leader = None
        if self.workers:
            methods = mp.get_all_start_methods()
            ctx = mp.get_context("fork" if "fork" in methods else methods[0])
            pairs = [ctx.Pipe() for _ in range(self.workers)]
            mine, theirs = [a for a, _ in pairs], [b for _, b in pairs]
            if ctx.get_start_method() != "fork":   # no fork: one worker, no siblings
                mine, theirs = mine[:1], theirs[:1]
                self.workers = 1
            self._leader = ctx.Process(target=_leader, args=(theirs, mine, os.getpid()), daemon=True)
            self._leader.start()
            for c in theirs:
                c.close()
            self._conns = mine

    def draw(self, jobs, formats=None) -> list[list]:
        """Write every job's files; return one list of paths per job, in order."""
        return self.result(self.submit(jobs, formats))

    def submit(self, jobs, formats=None):
        """Hand ``jobs`` to the workers and return at once (the caller can write its
        other files meanwhile); :meth:`result` waits for them.  Without workers the jobs
        are drawn here, now."""
        jobs = list(jobs)
        formats = tuple(formats or self.formats)
        if not jobs or not self._conns:
            return ("done", [draw_one(j, formats) for j in jobs])
        n = len(self._conns)
        batches = [jobs[i::n] for i in range(n)]    # one message per worker; heavy figures spread round-robin
        busy = [i for i, b in enumerate(batches) if b]
        for i in busy:
            self._conns[i].send((batches[i], formats))
        return ("sent", (len(jobs), n, busy))

    def result(self, ticket) -> list[list]:
        """The paths of a :meth:`submit`, in the order of its jobs; re-raises a worker's error."""
        state, data = ticket
        if state == "done":
            return data
        count, n, busy = data
        out = [None] * count
        error = None
        for i in busy:
            try:
                ok, paths = self._conns[i].recv()
            except (EOFError, OSError):
                ok, paths = False, RuntimeError(f"a figure-drawing worker died (exit code {self._exitcode()})")
            if not ok:
                error = error or paths
                continue
            for k, p in enumerate(paths):
                out[i + k * n] = p
        if error is not None:
            raise error
        return out

    def _exitcode(self):
        if self._leader is not None:
            self._leader.join(0.5)
            return self._leader.exitcode
        return None

    def close(self) -> None:
        """Ask every worker to stop and wait for the leader (which waits for its
        siblings); a worker that does not stop within 5 s is killed."""
        if self._leader is None:
            return
        for c in self._conns:
            try:
                c.send(None)
            except (BrokenPipeError, OSError):
                pass
            c.close()
        self._leader.join(5)
        if self._leader.is_alive():
            self._leader.kill()          # its siblings die with it
            self._leader.join()
        self._leader, self._conns = None, []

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
DRAWING_COMMANDS = ("simulate", "compare", "reproduce")


def prestart(argv: list[str], workers: int = 2) -> None:
    """Start the drawing workers first thing, when the command line names a command that
    draws and does not say ``--no-plots``: their matplotlib import then overlaps the
    command's own imports and simulation instead of following them.  Unclaimed workers
    end with the process (they are daemons, and die with their parent)."""
    global _PRESTARTED
    words = [a for a in argv if not a.startswith("-")]
    if _PRESTARTED is not None or not words or words[0] not in DRAWING_COMMANDS:
        return
    if any(a in ("--no-plots", "-h", "--help", "--version") for a in argv):
        return
    try:
        _PRESTARTED = Drawer(workers)
    except OSError:          # no fork, no pipes: the command starts its own drawer
        _PRESTARTED = None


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
