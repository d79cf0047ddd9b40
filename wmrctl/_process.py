"""The process itself: the stop signals (the one place they are handled), worker
processes that never outlive the process that started them, standard streams, memory."""
from __future__ import annotations

import os
import signal
from contextlib import contextmanager
from pathlib import Path


def die_with_parent(parent: int) -> None:
    """Worker initializer: on Linux, ask the kernel to kill this worker when the process
    that started it dies, however it dies (SIGKILL included), so that no orphan keeps a
    core busy or a pipe open; leave at once if the parent is already gone."""
    try:
        import ctypes

        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, 9)
    except (OSError, AttributeError):  # not Linux: the worker ends when its queue breaks
        pass
    if os.getppid() != parent:
        os._exit(1)


def reopen_closed_fds() -> None:
    """Put ``/dev/null`` on a closed fd 0, 1 or 2.

    Otherwise the next file the process opens (a results file, a numba cache file) would
    get that number, and anything written to "stdout" would land in it."""
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            nfd = os.open(os.devnull, os.O_RDWR)
            if nfd != fd:
                os.dup2(nfd, fd)
                os.close(nfd)


# Ctrl-C is Python's KeyboardInterrupt, handled by click and by the command's guard;
# SIGTERM (a kill) and SIGHUP (a closed terminal) raise :class:`Stopped` in the same
# places, so that the same clean-up runs (the temporary folder removed, one line).
_STOPS = {signal.SIGINT: (130, "interrupted"), signal.SIGTERM: (143, "terminated"),
          signal.SIGHUP: (129, "hung up")}


class Stopped(BaseException):
    """Raised by the SIGTERM and SIGHUP handlers (not a KeyboardInterrupt, which click
    would turn into its own "Aborted!" and exit 1)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _raise_stopped(signum, frame):  # pragma: no cover - exercised in subprocess tests
    raise Stopped(signum)


def handle_stops() -> None:
    """SIGTERM and SIGHUP raise :class:`Stopped` from now on (the console script's first step)."""
    for s in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, _raise_stopped)


def stop_of(exc: BaseException) -> tuple[int, str]:
    """The exit code and the word for a stop: Ctrl-C 130 ``interrupted``, SIGTERM 143
    ``terminated``, SIGHUP 129 ``hung up``."""
    return _STOPS[exc.signum if isinstance(exc, Stopped) else signal.SIGINT]


def kept_line(word: str, since: int = 0) -> str:
    """The one line a stopped command prints: what it kept (the results folders published
    since ``since``), or that nothing was, or which unfinished folder is left."""
    from . import _fs

    kept = _fs.PUBLISHED[since:]
    left = [p for p in _fs.STAGING if os.path.lexists(p)]
    if kept:
        return f"{word} after the results were written: kept {', '.join(map(str, kept))}"
    if left:
        return (f"{word}: nothing was kept; the unfinished folder {left[-1]} could not be removed (the next "
                "run in that directory removes it)")
    return f"{word}: nothing was kept (the unfinished results folder was removed)"


@contextmanager
def quiet_children():
    """Start child processes inside this block with SIGINT and SIGHUP ignored: a Ctrl-C or
    a closed terminal reaches the whole process group, and this process stops its
    children itself (an ignored signal stays ignored across ``exec``, so a worker still
    importing numba prints no traceback of its own).  The stop signals are held back
    meanwhile, so that one sent to this process is not lost while it ignores them."""
    held = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}
    old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    old = {s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGHUP)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)


DRAWING_COMMANDS = ("simulate", "compare", "reproduce")


def draws(argv: list[str]) -> bool:
    """Whether a command line names a command that draws figures and does not say
    ``--no-plots`` (nor asks for help): then the console script starts the drawing
    workers first thing; any other command does not even import the drawing code."""
    words = [a for a in argv if not a.startswith("-")]
    if not words or words[0] not in DRAWING_COMMANDS:
        return False
    return not any(a in ("--no-plots", "-h", "--help", "--version") for a in argv)


def raised_at(tb) -> str:
    """``path:line`` of the innermost frame of traceback ``tb`` in wmrctl's own files (the
    path from the package, ``outputs/report/figures/paper.py:88``), else of the innermost frame;
    "" for no traceback."""
    import traceback

    frames = traceback.extract_tb(tb)
    own = [f for f in frames if f"{os.sep}wmrctl{os.sep}" in f.filename] or frames
    return f"{own[-1].filename.rsplit(os.sep + 'wmrctl' + os.sep, 1)[-1]}:{own[-1].lineno}" if own else ""


def memory_limit() -> str:
    """`` (the address-space limit, ulimit -v, is N MiB)`` when one is set, else ``""``."""
    try:
        import resource

        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
    except (ImportError, OSError, ValueError):
        return ""
    return "" if soft == resource.RLIM_INFINITY else f" (the address-space limit, ulimit -v, is {soft // 2**20} MiB)"


def out_of_memory(exc: BaseException | None) -> bool:
    """Whether ``exc``, or an exception it was raised while handling, is a MemoryError."""
    seen = 0
    while exc is not None and seen < 20:
        if isinstance(exc, MemoryError):
            return True
        exc, seen = exc.__context__, seen + 1
    return False


def free_frames(exc: BaseException | None) -> None:
    """Drop the local variables of the finished frames of ``exc``'s traceback (and of the
    exceptions it was raised while handling): after a MemoryError they hold the run's
    arrays, and nothing (not even the clean-up, nor one line of message) could be
    allocated while they live."""
    import gc
    import traceback

    seen = 0
    while exc is not None and seen < 20:
        traceback.clear_frames(exc.__traceback__)
        exc, seen = exc.__context__, seen + 1
    gc.collect()


def sane_mplconfigdir() -> str | None:
    """Where matplotlib keeps its font cache: ``MPLCONFIGDIR``, else
    ``$XDG_CONFIG_HOME/matplotlib`` or ``~/.config/matplotlib``.  When that folder cannot be
    written, matplotlib prints two long lines in every process that imports it; instead
    ``MPLCONFIGDIR`` is pointed at ``<tmp>/wmrctl-<uid>/matplotlib``
    (:func:`wmrctl._fs.user_folder`; inherited by the drawing workers), and one line says
    so.  Returns that line, or None when nothing was changed."""
    from ._fs import home_folder, user_folder

    try:
        wanted = Path(os.environ.get("MPLCONFIGDIR") or home_folder("XDG_CONFIG_HOME", ".config") / "matplotlib")
    except (KeyError, RuntimeError):
        return None                        # no home at all: matplotlib makes its own temporary folder
    folder, why = user_folder(wanted, "matplotlib")
    if why is None or folder is None:
        return None
    os.environ["MPLCONFIGDIR"] = str(folder)
    return f"wmrctl: note: matplotlib's folder {why}; using {folder}"
