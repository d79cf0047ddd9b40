"""The process itself: the stop signals (the one place they are handled), worker
processes that never outlive the process that started them, standard streams, memory."""
from __future__ import annotations

import os
import signal
from contextlib import contextmanager
from pathlib import Path


def die_with_parent(parent: int) -> None:
    """Worker initializer: the kernel kills this worker when its parent dies, however it dies
    (Linux); leave at once if the parent is already gone."""
    try:
        import ctypes

        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, 9)
    except (OSError, AttributeError):  # not Linux: the worker ends when its queue breaks
        pass
    if os.getppid() != parent:
        os._exit(1)


def reopen_closed_fds() -> None:
    """Put ``/dev/null`` on a closed fd 0, 1 or 2, which the next file opened would get otherwise."""
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            nfd = os.open(os.devnull, os.O_RDWR)
            if nfd != fd:
                os.dup2(nfd, fd)
                os.close(nfd)


# SIGTERM and SIGHUP raise Stopped where Ctrl-C raises KeyboardInterrupt: the same clean-up runs
_STOPS = {signal.SIGINT: (130, "interrupted"), signal.SIGTERM: (143, "terminated"),
          signal.SIGHUP: (129, "hung up")}


class Stopped(BaseException):
    """Raised by the SIGTERM and SIGHUP handlers (a KeyboardInterrupt would be click's "Aborted!", exit 1)."""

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
    """The one line a stopped command prints: the folders published since ``since``, or that
    nothing was kept, or which unfinished folder is left."""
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
    """Start child processes with SIGINT and SIGHUP ignored (they reach the whole process group;
    this process stops its children itself), the stop signals held back meanwhile."""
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
    """Whether a command line draws figures (then the drawing workers start first thing)."""
    words = [a for a in argv if not a.startswith("-")]
    if not words or words[0] not in DRAWING_COMMANDS:
        return False
    return not any(a in ("--no-plots", "-h", "--help", "--version") for a in argv)


def raised_at(tb) -> str:
    """``path:line`` of the innermost frame of ``tb`` in wmrctl's own files (else the innermost)."""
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
    """Drop the locals of the frames of ``exc``'s traceback (and its context's): after a
    MemoryError they hold the run's arrays, and nothing else could be allocated."""
    import gc
    import traceback

    seen = 0
    while exc is not None and seen < 20:
        traceback.clear_frames(exc.__traceback__)
        exc, seen = exc.__context__, seen + 1
    gc.collect()


def sane_mplconfigdir() -> str | None:
    """Point ``MPLCONFIGDIR`` at ``<tmp>/wmrctl-<uid>/matplotlib`` when matplotlib's own folder
    cannot be written (it would warn in every process); return the one line saying so, or None."""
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
