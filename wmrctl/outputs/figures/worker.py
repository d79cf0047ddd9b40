r"""What runs in the figure-drawing processes of :class:`~.pool.Drawer` (and, for
``draw_one``, in the calling process when there are none): the leader warms matplotlib,
builds the blank figures of a simulate folder ahead (until the first job arrives), forks
its siblings, which inherit them, and serves its pipe; each sibling serves its own, and
of each batch every worker draws the jobs it claims in turn with the others.
"""
from __future__ import annotations

import os

# kind -> (module, function) of the drawing functions
DRAW = {
    "tracking": ("paper", "tracking"), "error": ("paper", "error"), "disturbance": ("paper", "disturbance"),
    "k_hat": ("extra", "k_hat"), "inputs": ("extra", "inputs"), "path": ("extra", "path"),
    "metric_vs_axis": ("sweep", "metric_vs_axis"), "heatmap": ("sweep", "heatmap"),
    "distribution": ("ecdf", "distribution"), "overlay": ("overlay", "overlay"),
}


def cost(job) -> int:
    """A job's rough drawing cost, to share the jobs out: its panels, plus one for what
    every figure has (titles, legend, saving).  Measured on the simulate set, a figure
    costs about 40 ms plus 30 ms per panel."""
    k = job.kwargs
    panels = {"tracking": 4 if k.get("error_panel") else 2, "error": 3, "disturbance": 4, "k_hat": 2,
              "inputs": 4, "path": 1, "overlay": len(k.get("signals", ())) or 1, "heatmap": len({r.get("controller") for r in k.get("table", ())}) or 1}
    return panels.get(job.kind, 1) + 1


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
    """A drawing worker leaves Ctrl-C and a hang-up (SIGHUP, sent to the whole group when
    the terminal closes) to its parent, which shuts it down, and dies with
    its parent however the parent ends (no orphan holds the terminal's pipes)."""
    import signal

    from ..._process import die_with_parent

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGHUP, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent(parent)
    keep_freed_memory()


M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3      # glibc's mallopt parameters (malloc.h)


def keep_freed_memory() -> bool:
    """Have glibc's malloc keep what this process frees for its next allocations, instead
    of handing it back to the system: every figure allocates its ~5 MB pixel buffer and
    the PNG encoder's row buffer, and each came fresh from the system (malloc maps a
    block that large on its own and unmaps it when freed), so each page of it was
    faulted in and zeroed again, figure after figure: about 9,000 of a drawing worker's
    28,000 page faults for the simulate set.  Blocks up to 32 MB (the most glibc allows)
    now come from the heap, which is never trimmed.  A worker's memory stays at its
    peak, which it reaches with its first figures.  Returns whether the C library took
    the settings (not glibc: nothing is changed)."""
    import ctypes

    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    return bool(mallopt(M_TRIM_THRESHOLD, 1 << 30) and mallopt(M_MMAP_THRESHOLD, 32 << 20))


def _warm() -> None:
    """Import matplotlib and the drawing modules, and draw one small figure with the time
    label most figures carry (loads the fonts and builds the mathtext grammar, cached per
    process; the parsed label stays in the parse cache this process's figures share,
    :mod:`.mathcache`, which a forked sibling inherits with fonts of its own).  The worker draws
    with Agg whatever ``MPLBACKEND`` says (an unknown name would make the import fail)."""
    os.environ["MPLBACKEND"] = "Agg"
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from . import extra, paper, sweep  # noqa: F401
    from .common import DPI, label, share_mathtext

    fig = Figure(dpi=DPI)
    ax = fig.add_subplot()
    ax.plot([0, 1])
    ax.set_xlabel(label("t"))
    canvas = FigureCanvasAgg(fig)
    share_mathtext(canvas)
    canvas.draw()


def head_start(stop=lambda: False) -> None:
    """What the leader does before its first job, in the time the caller still loads and
    simulates: :func:`_warm`, then the blank figures of a simulate folder
    (``layouts.prebuild``, until ``stop()``: a job has arrived), then ``gc.freeze()``;
    after the warm-up it loads the text earlier commands drew (:mod:`.textstore`).
    Done before the siblings are forked, so that each inherits all of it.

    The freeze moves the ~120,000 objects of matplotlib, numpy and the warm caches out of
    the collector's reach.  A full collection in a forked worker walks every one of them,
    and writing each object's collector header copies its memory page from the leader:
    timed with a ``gc.callbacks`` clock in the workers of ``wmrctl simulate
    configs/example.yaml``, such a collection fell in a worker's batch in about half the
    runs and took 0.06-0.08 s of that worker's 0.3-0.4 s; with the freeze, none did.
    What the workers allocate while drawing is still collected; what is frozen (the
    modules, the caches, the blank figures) lives as long as the worker anyway."""
    import gc

    _warm()                            # first: it imports matplotlib, with the Agg backend set
    from . import extra, paper, textstore
    from .layouts import prebuild

    textstore.load()
    prebuild(paper.LAYOUTS + extra.LAYOUTS, stop=stop)
    gc.freeze()


def _serve(conns, turn) -> None:
    """Say this process's id on each of ``conns``, then draw what arrives on them until
    ``None`` or end of file: of each batch, the jobs this process claims (:func:`claims`,
    with ``turn`` shared by every worker); answer with ``(True, [(index, paths), ...])``
    or ``(False, exception)``."""
    from multiprocessing.connection import wait

    live = []
    for c in conns:
        try:
            c.send(("pid", os.getpid()))
            live.append(c)
        except OSError:
            pass
    while live:
        for conn in wait(live):
            try:
                msg = conn.recv()
            except (EOFError, OSError):
                msg = None
            if msg is None:
                live.remove(conn)
            else:
                _answer(conn, turn, *msg)


def draw_all(jobs, formats=("png",)) -> list:
    """:func:`draw_one` for each job, in order; an error says which figure it was drawing
    (:func:`mark_drawing`)."""
    return [_drawn(j, formats) for j in jobs]


def _drawn(job, formats):
    """:func:`draw_one`, its error marked with the figure (:func:`mark_drawing`)."""
    try:
        return draw_one(job, formats)
    except Exception as exc:
        mark_drawing(exc, job)
        raise


def mark_drawing(exc: BaseException, job) -> BaseException:
    """Attach to ``exc``, as ``exc.wmrctl_drawing`` (plain strings, which cross the pipe
    with it: a pickled exception loses its traceback), the figure being drawn, where in
    wmrctl it was raised and the traceback, for the command's error message."""
    import traceback

    from ..._process import raised_at

    try:
        exc.wmrctl_drawing = {"figure": os.path.basename(str(job.stem)), "where": raised_at(exc.__traceback__),
                              "traceback": "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))}
    except (AttributeError, TypeError):   # an exception that takes no attributes: it goes as it is
        pass
    return exc


def claims(order, turn):
    """The job indices of ``order`` this worker draws, one at a time: each worker that is
    free takes the next one not yet taken (``turn``: a shared ``multiprocessing.Value``
    holding how many are taken).  With ``order`` heaviest first this is longest
    processing time first on the times the jobs really take, not on an estimate: a worker
    slowed down by the machine, or by an expensive figure, simply takes fewer."""
    while True:
        with turn.get_lock():
            n = turn.value
            if n >= len(order):
                return
            turn.value = n + 1
        yield order[n]


def _answer(conn, turn, jobs, formats, order) -> None:
    done = []
    try:
        for k in claims(order, turn):
            done.append((k, _drawn(jobs[k], formats)))
        reply = (True, done)
    except BaseException as exc:  # noqa: BLE001 - the caller re-raises it
        reply = (False, exc)
    try:
        conn.send(reply)
    except OSError:                    # the caller has gone
        return
    except Exception:  # noqa: BLE001 - an exception that does not pickle
        import traceback

        conn.send((False, RuntimeError("".join(traceback.format_exception(reply[1])))))
    _keep_text()


def _keep_text() -> None:
    """Add what this worker rendered anew to the text store (:mod:`.textstore`), once
    its answer is on its way: the caller writes its manifest meanwhile."""
    try:
        from . import textstore

        textstore.save()
    except Exception:  # noqa: BLE001 - only a head start for the next command
        pass


def _leader(conns, others, parent: int, turn) -> None:
    """Warm, fork one sibling per further pipe, then serve the first pipe (and the pipes
    of siblings that could not be forked)."""
    _init(parent)
    for c in others:                   # the caller's ends: only the caller holds them
        c.close()
    try:
        head_start(stop=lambda: any(c.poll(0) for c in conns))
    except Exception:  # noqa: BLE001 - only a head start: the drawing reports the real error
        pass
    kids, mine = [], [conns[0]]
    for i, c in enumerate(conns[1:], 1):
        try:
            pid = os.fork()
        except OSError:                # a process limit: this process serves the pipe too
            mine.append(c)
            continue
        if pid == 0:                   # sibling: keep only its own pipe end
            code = 0
            try:
                for j, cc in enumerate(conns):
                    if j != i:
                        cc.close()
                _init(os.getppid())
                _serve([c], turn)
            except BaseException:  # noqa: BLE001
                code = 1
            finally:
                os._exit(code)
        kids.append(pid)
        c.close()
    try:
        _serve(mine, turn)
    finally:
        for pid in kids:
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass
