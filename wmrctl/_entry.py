"""The ``wmrctl`` console script: SIGTERM and SIGHUP raise :class:`~wmrctl._process.Stopped`
from the start, the figure-drawing workers start (when the command draws) before the
command line is imported, then the command line runs.

A Ctrl-C, SIGTERM or SIGHUP that lands outside a command's guarded block (while the
command line is imported, or after the command) ends the process here, with 130 / 143 /
129 and one line, without the interpreter's exit handlers.
"""
from __future__ import annotations

import time

# The start of the process, as near as public clocks tell: the console script's first line,
# less the CPU time the interpreter used to get there (its start-up and imports, 20-40 ms).
_IMPORTED = time.perf_counter() - time.process_time()
STARTED: float | None = None     # set by main(): where a command's printed and recorded total starts

import os  # noqa: E402
import sys  # noqa: E402


def _freeze_at_exit() -> None:
    """The last exit handler (registered first): move every object to the collector's
    permanent generation.  The interpreter's finalization then still runs (modules
    cleared, objects freed by their reference counts, standard streams flushed), but its
    collections no longer walk the ~130,000 objects numpy, numba, pydantic and rich leave:
    they took 0.09-0.17 s of every command after its work was done (``python
    bench/bench_startup.py`` prints it).
    Every results file is closed before this (written through :mod:`wmrctl._fs`)."""
    import gc

    gc.freeze()


# What OpenBLAS reads for its thread count, in its order; any of them set is the user's choice.
BLAS_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def _one_blas_thread() -> None:
    """One OpenBLAS thread per process, unless the user set a thread count.

    numpy's OpenBLAS starts one thread per core when numpy is imported, and those threads
    spin for about 0.1 s of CPU waiting for work that never comes: this project's arrays
    are elementwise or tiny, and its parallelism is its own worker processes (sweeps,
    figures), each of which would start its own set.  On 2 cores that spinning took CPU
    from the drawing workers and the sweep workers; ``python bench/bench_startup.py``
    prints what it costs.  Set before numpy is imported; inherited by every worker.
    One thread also keeps any BLAS sum in one order, run to run."""
    if not any(v in os.environ for v in BLAS_THREAD_VARS):
        os.environ["OPENBLAS_NUM_THREADS"] = "1"


def main() -> None:
    global STARTED
    STARTED = _IMPORTED
    import atexit

    from ._process import Stopped, handle_stops, kept_line, stop_of

    handle_stops()
    atexit.register(_freeze_at_exit)
    _one_blas_thread()
    try:
        from ._process import reopen_closed_fds

        reopen_closed_fds()          # before any pipe is opened: a closed fd 1 must not become one
        from ._process import sane_mplconfigdir

        note = sane_mplconfigdir()   # before the drawing workers import matplotlib
        if note:
            sys.stderr.write(note + "\n")
        from ._process import draws

        if draws(sys.argv[1:]):          # other commands do not import the drawing code (numpy)
            from .outputs.report.figures.pool import prestart

            prestart(sys.argv[1:])
        from .cli import main as cli_main

        cli_main()
    except (KeyboardInterrupt, Stopped) as exc:
        code, word = stop_of(exc)
        try:
            sys.stderr.write(kept_line(word) + "\n")
            sys.stderr.flush()
        except BaseException:  # noqa: BLE001, S110 - a closed stderr, a second signal: leave anyway
            pass
        os._exit(code)
