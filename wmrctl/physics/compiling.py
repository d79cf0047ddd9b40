"""What a command shows while numba compiles the kernels (numba-free, so that the command
line can register before anything is compiled).

:mod:`wmrctl.physics.jit` calls :func:`started` at the first compile of a process (a
kernel missing from the disk cache: a first run on this machine, or edited sources) and
:func:`compiled` after each compiled function; loading cached kernels calls neither, so
a warm run says nothing.  A watcher (the command line's spinner) is called with the
number of functions compiled so far and the seconds since the first.
"""
from __future__ import annotations

import sys
import time
from contextlib import contextmanager

# Wall time of a first compile of one kernel (controller and loop kind) with its laws,
# measured by bench/bench_startup.py on the 2-core reference machine (RESULTS-startup.txt).
ESTIMATE_S = 10

watchers: list = []   # callables (n_compiled, seconds)
_t0: list[float] = []


def started(where: str | None) -> None:
    """The one line, before the first compile of this process."""
    if _t0:
        return
    _t0.append(time.perf_counter())
    cached = f"cached in {where}" if where else "not cached (see the note above)"
    try:
        sys.stderr.write(f"wmrctl: compiling the simulation kernels once for this machine "
                         f"(about {ESTIMATE_S} s per controller and loop kind); {cached}\n")
        sys.stderr.flush()
    except (OSError, ValueError, AttributeError):  # no stderr at all: stay quiet
        pass


def compiled(n: int) -> None:
    for w in list(watchers):
        w(n, time.perf_counter() - _t0[0])


@contextmanager
def showing(status, text: str):
    """``status`` (a rich spinner, with ``text``) shows the compile's progress while it
    lasts more than a few seconds: the functions compiled so far and the time."""
    def watch(n: int, seconds: float) -> None:
        if seconds > 3.0:
            status.update(f"{text}: compiling the kernels once, {n} functions, {seconds:.0f} s")

    watchers.append(watch)
    try:
        with status:
            yield status
    finally:
        watchers.remove(watch)
