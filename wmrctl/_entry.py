"""The ``wmrctl`` console script: stop signals handled from the start, the drawing workers
started (when the command draws) before the command line is imported, then the command.
A stop outside a command's guarded block ends the process here (130/143/129, one line).
"""
from __future__ import annotations

import time

# the start of the process: this first line less the CPU time the interpreter took to get here
_IMPORTED = time.perf_counter() - time.process_time()
STARTED: float | None = None     # set by main(): where a command's printed and recorded total starts

import os  # noqa: E402
import sys  # noqa: E402


def _freeze_at_exit() -> None:
    """The last exit handler: freeze every object, so that finalization's collections do not
    walk what numpy, numba, pydantic and rich leave (``bench/bench_startup.py`` measures it)."""
    import gc

    gc.freeze()


# What OpenBLAS reads for its thread count, in its order; any of them set is the user's choice.
BLAS_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def _one_blas_thread() -> None:
    """One OpenBLAS thread per process unless the user set a count: the arrays are tiny, the
    parallelism is the worker processes, and idle BLAS threads spin (set before numpy loads)."""
    if not any(v in os.environ for v in BLAS_THREAD_VARS):
        os.environ["OPENBLAS_NUM_THREADS"] = "1"


def main() -> None:
    global STARTED
    STARTED = _IMPORTED
    import atexit

    from ._process import Stopped, draws, handle_stops, kept_line, reopen_closed_fds, sane_mplconfigdir, stop_of

    handle_stops()
    atexit.register(_freeze_at_exit)
    _one_blas_thread()
    try:
        reopen_closed_fds()          # before any pipe is opened: a closed fd 1 must not become one
        note = sane_mplconfigdir()   # before the drawing workers import matplotlib
        if note:
            sys.stderr.write(note + "\n")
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
