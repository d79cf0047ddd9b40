"""``wmrctl warmup``: compile (or load) every built-in kernel into the disk cache, in
parallel worker processes, so that the first command after an install starts warm.

The kernels are one per controller code and loop kind (:func:`wmrctl.engine.rk4.kernel`);
:func:`kernel_scenarios` says which ones a config can use.  Each worker builds distinct
kernels; functions the kernels share (the laws, the RK4 cores) may be compiled in two
workers at once, and numba's cache saves are not safe against that (two saves into one
index can give one key another's data file), so the workers take turns to *save*: a
lock file in the cache folder is held from the end of each compile (numba's
``numba:compile`` event) to the end of its save (the compiler lock's release that
follows it), and nothing else.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field


def kernel_scenarios() -> dict:
    """``{(controller code, sampled): scenario}``: one small scenario for each kernel a
    config can use, every controller type continuous and sampled-data."""
    from ..physics.slots import P_CTRL, P_CTRL_EVERY
    from ..scenario import schema   # registers the baselines (and the registry has the plug-ins)
    from ..scenario.schema import Scenario
    from .pack import params

    out: dict = {}
    for kind in schema.CONTROLLER_TYPES:
        for rate_hz in (None, 100.0):
            sc = Scenario.model_validate({"controller": {"type": kind, "rate_hz": rate_hz},
                                          "simulation": {"dt": 0.001, "duration": 0.002},
                                          "output": {"sample_interval": 0.001},
                                          "metrics": {"steady_state_start": 0.0}})
            p = params(sc)
            out.setdefault((int(p[P_CTRL]), bool(p[P_CTRL_EVERY] > 0.0)), sc)
    return out


@dataclass
class Built:
    """What :func:`warm_up` did."""

    kernels: list = field(default_factory=list)   # (controller type, sampled, functions compiled, seconds)
    cache: str | None = None                      # the cache folder; None: no cache (nothing kept)
    notes: list = field(default_factory=list)     # what the workers printed on stderr, besides the compile line

    @property
    def compiled(self) -> int:
        return sum(k[2] for k in self.kernels)


class _TakeTurns:
    """numba event listener, in a worker: hold the save lock (``flock`` of a file in the
    cache folder) from the end of a compile to the end of the cache save that follows it
    (numba releases its compiler lock, taken once per compile, after the save); count the
    compiles and report each on ``queue``."""

    def __init__(self, queue, lock_path: str):
        self.queue = queue
        self.fd = os.open(lock_path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
        self.n = 0
        self.depth = 0                   # compiler-lock nesting
        self.held_at: int | None = None  # the nesting at which the save lock was taken

    def compile_start(self) -> None:
        self.queue.put("compiling")

    def compile_end(self) -> None:
        import fcntl

        self.n += 1
        self.queue.put("compiled")
        if self.held_at is None:
            fcntl.flock(self.fd, fcntl.LOCK_EX)
            self.held_at = self.depth

    def lock_start(self) -> None:
        self.depth += 1

    def lock_end(self) -> None:
        import fcntl

        if self.held_at is not None and self.depth == self.held_at:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            self.held_at = None
        self.depth -= 1


_TURNS: list = []   # in a worker: its _TakeTurns


def _init(parent: int, queue, lock_path: str) -> None:
    from numba.core import event

    from .._process import die_with_parent

    die_with_parent(parent)
    turns = _TakeTurns(queue, lock_path)
    _TURNS.append(turns)

    class Compiles(event.Listener):
        def on_start(self, ev):
            turns.compile_start()

        def on_end(self, ev):
            turns.compile_end()

    class Locks(event.Listener):
        def on_start(self, ev):
            turns.lock_start()

        def on_end(self, ev):
            turns.lock_end()

    event.register("numba:compile", Compiles())
    event.register("numba:compiler_lock", Locks())


def _build(key: tuple, sc) -> tuple:
    """In a worker: compile (or load) the kernel ``key`` with a two-step run of ``sc``;
    ``(key, functions compiled, seconds, stderr)``, the compile line left out of stderr
    (this process prints it once)."""
    import contextlib
    import io

    from . import pack, rk4

    rk4.set_threads(1)
    before = _TURNS[0].n
    buf = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stderr(buf):
        rk4.run_rk4(pack.batch([sc]))
    said = "".join(ln for ln in buf.getvalue().splitlines(keepends=True)
                   if "compiling the simulation kernels" not in ln)
    return key, _TURNS[0].n - before, time.perf_counter() - t0, said


def _set_up_numba() -> None:
    """numba's per-process set-up (its typing and target contexts, 0.7 s), which its first
    compile or cache load does: done here, by compiling a trivial function, so that the
    workers forked after it inherit it instead of each doing it."""
    import numba

    def nothing():
        return 0

    nothing.__module__ = "numba"   # not a wmrctl function: no compile line for it
    numba.njit(nothing)()


def warm_up(jobs: int | None = None, on_event=None) -> Built:
    """Compile, or load from the disk cache, every kernel of :func:`kernel_scenarios` in
    up to ``jobs`` worker processes (default: one per CPU).  ``on_event(what, n, total)``
    is called in this process: ``"compiling"`` once, before the first function is compiled
    (never on a warm cache), ``"compiled"`` after each function (``n`` so far), ``"kernel"``
    after each kernel (``n`` done of ``total``).  Without a disk cache (none could be
    written) nothing is built: the kernels would live only in the worker that compiled them."""
    import multiprocessing as mp
    import queue as queues
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    from ..physics import jit

    cache = os.environ.get("NUMBA_CACHE_DIR") if jit.CACHING else None
    built = Built(cache=cache)
    if cache is None:
        return built
    todo = kernel_scenarios()
    order = sorted(todo, key=lambda k: (-k[0], not k[1]))   # the largest first: NNDSC, sampled-data
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(order)))
    notify = on_event or (lambda *a: None)
    _set_up_numba()
    ctx = mp.get_context("fork")   # no thread runs yet; the workers inherit numba, imported and set up
    events = ctx.Queue()
    n_compiled, told = 0, False
    pool = ProcessPoolExecutor(jobs, mp_context=ctx, initializer=_init,
                               initargs=(os.getpid(), events, os.path.join(cache, ".warmup.lock")))
    try:
        pending = {pool.submit(_build, k, todo[k]) for k in order}
        while pending:
            done, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
            while True:
                try:
                    what = events.get_nowait()
                except queues.Empty:
                    break
                if not told:
                    told = True
                    notify("compiling", 0, len(order))
                if what == "compiled":
                    n_compiled += 1
                    notify("compiled", n_compiled, len(order))
            for f in done:
                key, n, seconds, said = f.result()
                built.kernels.append((todo[key].controller.type, key[1], n, seconds))
                if said.strip():
                    built.notes.append(said.rstrip("\n"))
                notify("kernel", len(built.kernels), len(order))
    except BaseException:
        # interrupted (or a worker failed): do not wait for the other compiles; the
        # workers end with this process (die_with_parent), a save in progress is atomic
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return built
