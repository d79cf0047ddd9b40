r"""Drawing figures: a :class:`~.sets.FigJob` (plain data) to its figure and files, in this
process or in worker processes (:class:`Drawer`): a ``ProcessPoolExecutor`` on a
``forkserver`` context whose server imports the figure modules once (:data:`PRELOAD`).
A drawer starts when the command line names a command that draws (:func:`prestart`), so
that import overlaps the command's own; jobs go heaviest first (:func:`cost`).  A drawing
that raises carries the figure and where (``exc.wmrctl_drawing``); a dead worker is
:class:`WorkerDied`; where no worker can start, the figures are drawn here.
``figures="paper"`` (:data:`CHOICES`, the default ``--figures``) draws only the paper's
numbered figures: k_hat, inputs and path cost a third of the drawing of ``simulate``.
"""
from __future__ import annotations

import atexit

import errno
import multiprocessing as mp
import os
import signal
import sys
import threading
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from ...._process import draws
from .style import DPI

FORMATS = ("png", "svg", "pdf")
CHOICES = ("paper", "all")      # --figures: the paper's Figures 4-10 only, or every figure

# kind -> (module, function) of the drawing functions
DRAW = {
    "tracking": ("paper", "tracking"), "error": ("paper", "error"), "disturbance": ("paper", "disturbance"),
    "k_hat": ("extra", "k_hat"), "inputs": ("extra", "inputs"), "path": ("extra", "path"),
    "metric_vs_axis": ("sweep", "metric_vs_axis"), "heatmap": ("sweep", "heatmap"),
    "distribution": ("ecdf", "distribution"), "overlay": ("overlay", "overlay"),
}
PRELOAD = [f"{__package__}.warm"]    # what the forkserver imports before it forks a worker
# The pool's queues hold named semaphores, which multiprocessing's resource tracker removes
# when a command leaves by os._exit (a signal), with a warning per leak on stderr: it
# removes them either way, so its warnings alone are silenced (its -W options come from
# sys.warnoptions).
QUIET_TRACKER = "ignore::UserWarning:multiprocessing.resource_tracker"
MIN_FDS = 64     # the server and the workers' pipes need a few dozen descriptors; under a lower limit
                 # (ulimit -n) the figures are drawn in the command's process


def _fd_limit() -> int:
    try:
        import resource

        return resource.getrlimit(resource.RLIMIT_NOFILE)[0]
    except (ImportError, OSError, ValueError):
        return MIN_FDS


def cost(job) -> int:
    """A job's rough drawing cost, to submit the heaviest first: its panels, plus one for
    what every figure has (titles, legend, saving)."""
    k = job.kwargs
    panels = {"tracking": 4 if k.get("error_panel") else 2, "error": 3, "disturbance": 4, "k_hat": 2,
              "inputs": 4, "path": 1, "overlay": len(k.get("signals", ())) or 1,
              "heatmap": len({r.get("controller") for r in k.get("table", ())}) or 1}
    return panels.get(job.kind, 1) + 1


def figure_of(job):
    """The :class:`matplotlib.figure.Figure` of one job (drawn, not saved)."""
    import importlib

    mod, fn = DRAW[job.kind]
    return getattr(importlib.import_module(f"{__package__}.{mod}"), fn)(**job.kwargs)


# this process's one mathtext parser (that of its first Agg renderer): its cache of parsed
# labels serves every figure, not only the one whose renderer made it
_MATHTEXT: list = []
os.register_at_fork(after_in_child=_MATHTEXT.clear)


def save(fig, stem: Path, formats=("png",)) -> list[Path]:
    """Write ``stem.<fmt>`` for each format (no creation date, and SVG ids hashed with a
    fixed salt instead of a random one, so the bytes repeat).  PNG goes from the Agg
    buffer (:mod:`.png`) when the figure is at :data:`DPI`; SVG and PDF through ``savefig``."""
    from contextlib import nullcontext

    import matplotlib
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from . import png

    canvas = FigureCanvasAgg(fig)
    out = []
    for fmt in formats:
        p = Path(stem).parent / f"{Path(stem).name}.{fmt}"   # stems may hold dots (plant.k_scale)
        meta = {"Date": None} if fmt == "svg" else {"CreationDate": None}
        try:
            if fmt == "png" and fig.dpi == DPI:
                renderer = canvas.get_renderer()
                if not _MATHTEXT:
                    _MATHTEXT.append(renderer.mathtext_parser)
                renderer.mathtext_parser = _MATHTEXT[0]
                canvas.draw()
                png.write(p, png.encode(np.asarray(canvas.buffer_rgba()), DPI))
            elif fmt == "png":          # a figure made at another resolution: savefig redraws it at DPI
                fig.savefig(p, format=fmt, dpi=DPI, metadata={"Software": None}, pil_kwargs={"compress_level": 1})
            else:
                with matplotlib.rc_context({"svg.hashsalt": "wmrctl"}) if fmt == "svg" else nullcontext():
                    fig.savefig(p, format=fmt, dpi=DPI, metadata=meta)
        except OSError as exc:         # a full disk: the writer's error names no file
            if not exc.filename:
                exc.filename = str(p)
            raise
        out.append(p)
    return out


def parse_formats(text: str | None) -> tuple[str, ...]:
    """``"png,svg"`` -> ``("png", "svg")``; an unknown format is a ValueError naming it."""
    if text is None:
        return ("png",)
    if not text.replace(",", "").strip():   # "" or ",": an unset variable, not a choice of the default
        raise ValueError(f"--format: no format given ({text!r}); choose from {', '.join(FORMATS)}")
    fmts = tuple(dict.fromkeys(f.strip().lower() for f in text.split(",") if f.strip()))
    bad = [f for f in fmts if f not in FORMATS]
    if bad or not fmts:
        raise ValueError(f"--format: unknown format {', '.join(bad) or repr(text)}; choose from {', '.join(FORMATS)}")
    return fmts


def draw_one(job, formats=("png",)) -> list[Path]:
    """Draw one job and write it in every format; return the paths.  An error carries, as
    ``exc.wmrctl_drawing`` (plain strings, which survive pickling), the figure, where in
    wmrctl it was raised and the traceback, for the command's error message."""
    try:
        return save(figure_of(job), job.stem, formats)
    except Exception as exc:
        import traceback

        from ...._process import raised_at

        try:
            exc.wmrctl_drawing = {"figure": os.path.basename(str(job.stem)), "where": raised_at(exc.__traceback__),
                                  "traceback": "".join(traceback.format_exception(exc))}
        except (AttributeError, TypeError):   # an exception that takes no attributes: it goes as it is
            pass
        raise


class WorkerDied(OSError):
    """A figure-drawing worker ended before it answered: the figures were not written."""

    def __init__(self, pid, how: str):
        super().__init__(errno.EPIPE, f"a figure-drawing worker (pid {pid}) {how}; the figures were not drawn")
        self.pid = pid

    def __str__(self) -> str:
        return self.strerror


def _how(code) -> str:
    """A process's exit code (negative: the signal) as words."""
    if code is None or code >= 0:
        return "ended" if code is None else f"exited with code {code}"
    try:
        return f"was killed by {signal.Signals(-code).name}"
    except ValueError:
        return f"was killed by signal {-code}"


def _init() -> None:
    """A worker leaves Ctrl-C and hang-ups to the command and ends when the command's
    process ends (a forkserver worker is not its child and would wait for ever)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGHUP, signal.SIG_IGN)
    threading.Thread(target=_end_with, args=(mp.parent_process(),), daemon=True).start()


def _end_with(parent) -> None:
    parent.join()                      # returns when the command's process has ended
    os._exit(1)


def _pid() -> int:
    return os.getpid()


class Drawer:
    """Worker processes that draw figures; ``workers=0`` draws in the calling process."""

    def __init__(self, workers: int = 1, formats=("png",), figures: str = "all"):
        self.formats = tuple(formats or ("png",))
        self.figures = figures
        self.workers = max(0, int(workers))
        self._pool, self._procs, self._open, self._released = None, [], False, False
        self._starting = None
        if self.workers:                   # in a thread: the forkserver's imports take a second
            self._starting = threading.Thread(target=self._start, daemon=True)
            self._starting.start()

    def _start(self) -> None:
        before = set(mp.active_children())
        try:
            if _fd_limit() < MIN_FDS:
                raise OSError(errno.EMFILE, "too few file descriptors for the drawing workers")
            ctx = mp.get_context("forkserver")
            ctx.set_forkserver_preload(PRELOAD)
            if QUIET_TRACKER not in sys.warnoptions:   # read by the resource tracker, started below
                sys.warnoptions.append(QUIET_TRACKER)
            self._pool = ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_init)
            for _ in range(self.workers):      # start the server and every worker now
                self._pool.submit(_pid)
        except Exception:  # noqa: BLE001 - no pipe, no process, no descriptor: draw here
            if self._pool is not None:
                self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
        self._before = before
        self._procs = [p for p in mp.active_children() if p not in before]
        if self._pool is not None and self._released:     # killed while starting
            self._pool.shutdown(wait=False, cancel_futures=True)
            for p in self._procs:
                p.kill()

    def _started(self) -> bool:
        """Whether there are workers (waits for their start)."""
        if self._starting is not None:
            self._starting.join()
            self._starting = None
            if self._pool is None:
                self.workers = 0
        return self._pool is not None

    def draw(self, jobs, formats=None) -> list[list]:
        """Write every job's files; return one list of paths per job, in order."""
        return self.result(self.submit(jobs, formats))

    def submit(self, jobs, formats=None):
        """Hand the :meth:`chosen` of ``jobs`` to the workers, heaviest first, and return at
        once (the caller can write its other files meanwhile); :meth:`result` waits for
        them.  Without workers the jobs are drawn here, now.  One batch at a time."""
        jobs, formats = self.chosen(jobs), tuple(formats or self.formats)
        if not jobs or not self._started():
            return [draw_one(j, formats) for j in jobs]
        if self._open:
            raise RuntimeError("the figures of the previous batch have not been collected (Drawer.result)")
        if self._released:
            raise RuntimeError("the drawing workers were released (Drawer.release): nothing more can be drawn")
        order = sorted(range(len(jobs)), key=lambda k: -cost(jobs[k]))
        futures = [None] * len(jobs)
        try:
            for k in order:
                futures[k] = self._pool.submit(draw_one, jobs[k], formats)
        except BrokenProcessPool:
            raise self._died() from None
        self._procs += [p for p in mp.active_children() if p not in self._before and p not in self._procs]
        self._open = True
        return futures

    def chosen(self, jobs) -> list:
        """The jobs this drawer draws: all, or with ``figures="paper"`` those with a paper number."""
        return [j for j in jobs if self.figures == "all" or j.paper_fig]

    def result(self, ticket) -> list[list]:
        """The paths of a :meth:`submit`, in the order of its jobs; re-raises a drawing's error."""
        if self._pool is None or not self._open:
            return ticket
        try:
            return [f.result() for f in ticket]
        except BrokenProcessPool:
            raise self._died() from None
        finally:
            self._open = False

    def _died(self) -> WorkerDied:
        """A broken pool's error: the worker that ended first (the pool SIGTERMs the rest)."""
        for p in self._procs:
            p.join(1.0)
        dead = [p for p in self._procs if p.exitcode is not None]
        first = next((p for p in dead if p.exitcode != -signal.SIGTERM), dead[0] if dead else None)
        return WorkerDied(first.pid if first else "unknown", _how(first.exitcode if first else None))

    def release(self) -> None:
        """Let the workers end once idle, without waiting; nothing can be drawn after it."""
        if self._started() and not self._released:
            self._released = True
            self._pool.shutdown(wait=False)

    def close(self) -> None:
        """Stop the workers and wait for them; one that does not stop within 5 s is killed."""
        if not self._started():
            return
        self.release()
        for p in self._procs:
            p.join(5)
            if p.exitcode is None:
                p.kill()
        self._pool.shutdown(wait=True)
        self._pool, self._procs = None, []

    def kill(self) -> None:
        """Stop at once; workers still starting are waited for first (a worker forked
        while this process leaves finds its queues gone and prints a traceback)."""
        if self._started():
            self._pool.shutdown(wait=False, cancel_futures=True)
        for p in self._procs:
            p.kill()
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
    """Start the drawing workers first thing when the command line names a command that
    draws (and not ``--no-plots``): the server's matplotlib import then overlaps the
    command's own imports and simulation instead of following them."""
    global _PRESTARTED
    if _PRESTARTED is None and draws(argv):
        _PRESTARTED = Drawer(workers)
        atexit.register(_unclaimed)


def _unclaimed() -> None:
    """At exit: stop a prestarted drawer no command claimed (a usage or config error)."""
    if _PRESTARTED is not None:
        _PRESTARTED.kill()


def drawer(workers: int, formats=None, figures: str = "paper") -> Drawer:
    """The prestarted drawer when there is one and workers are wanted, else a new one."""
    global _PRESTARTED
    d, _PRESTARTED = _PRESTARTED, None
    if d is not None:
        if workers:
            d.formats, d.figures = tuple(formats or ("png",)), figures
            return d
        d.kill()
    return Drawer(workers, formats, figures)
