"""Worker processes that never outlive the process that started them."""
from __future__ import annotations

import os
import signal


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


# The signals a command turns into a clean stop (temporary folder removed, one line, the
# exit code 128 + the signal's number): Ctrl-C, a kill, and a closed terminal (SIGHUP,
# whose default action killed the process without a word, its temporary folder left).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
_STOPPED = {signal.SIGINT: (130, "interrupted"), signal.SIGTERM: (143, "terminated"),
            signal.SIGHUP: (129, "hung up")}


def stop_of(signum: int) -> tuple[int, str]:
    """The exit code and the word for a stop by ``signum``: SIGINT 130 ``interrupted``,
    SIGTERM 143 ``terminated``, SIGHUP 129 ``hung up``."""
    return _STOPPED.get(signum, (143, "terminated"))


# Every SIGINT / SIGTERM / SIGHUP the handlers have seen, in order: a library that catches the
# handler's exception and raises another one (numpy's import turns it into an ImportError)
# must not turn an interrupted run into a crash report.
SIGNALS: list[int] = []


class Terminated(BaseException):
    """Raised from the SIGTERM (and SIGHUP) handler so that clean-up runs as for Ctrl-C;
    which signal it was is the last one in :data:`SIGNALS`."""


class Interrupted(BaseException):
    """Raised from the console script's SIGINT handler outside a command's guarded block
    (not a KeyboardInterrupt, which click catches while it parses the command line)."""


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
    path from the package, ``outputs/figures/paper.py:88``), else of the innermost frame;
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


def writable_dir(d) -> str | None:
    """None if ``d`` (a path) is, or can be made, a folder this process can create files in;
    else why not (matplotlib's folder here, numba's kernel cache in :mod:`wmrctl.physics.jit`)."""
    import tempfile

    try:
        os.makedirs(d, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=d, prefix=".probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        return exc.strerror or str(exc)
    return None


def sane_mplconfigdir() -> str | None:
    """Where matplotlib keeps its font cache: ``MPLCONFIGDIR``, else
    ``$XDG_CONFIG_HOME/matplotlib`` or ``~/.config/matplotlib``.  When that folder cannot be
    written, matplotlib prints two long lines (the failed ``mkdir`` and advice) in every
    process that imports it; instead ``MPLCONFIGDIR`` is pointed at a private temporary
    folder, ``<tmp>/wmrctl-<uid>/matplotlib`` (mode 0700, owned by this user, writable by
    nobody else; inherited by the drawing workers), and one line says so.  Returns that
    line, or None when nothing was changed."""
    import stat
    import tempfile

    given = os.environ.get("MPLCONFIGDIR")
    if given:
        wanted = given
    else:
        try:
            base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
        except (KeyError, RuntimeError):
            return None                    # no home at all: matplotlib makes its own temporary folder
        wanted = os.path.join(base, "matplotlib")
    why = writable_dir(wanted)
    if why is None:
        return None
    root = os.path.join(tempfile.gettempdir(), f"wmrctl-{os.geteuid()}")
    try:
        os.makedirs(root, mode=0o700, exist_ok=True)
        st = os.lstat(root)
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.geteuid() or st.st_mode & 0o022:
        return None                        # not ours alone: leave matplotlib to its own fallback
    private = os.path.join(root, "matplotlib")
    if writable_dir(private) is not None:
        return None
    os.environ["MPLCONFIGDIR"] = private
    return f"wmrctl: note: matplotlib's folder {wanted} is not writable ({why}); using {private}"


def leaving() -> None:
    """The process is stopping (a first Ctrl-C, SIGTERM or SIGHUP is being handled): a
    second one, pressed while it cleans up and says what was kept, is ignored; it would
    else cut the clean-up or the one line short (SIGKILL still ends it)."""
    for s in STOP_SIGNALS:
        try:
            signal.signal(s, signal.SIG_IGN)
        except (ValueError, OSError):   # not the main thread
            pass
