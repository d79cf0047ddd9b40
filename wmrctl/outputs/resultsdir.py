"""The results directory as a run sees it: why its path cannot hold a folder (a parent
that is a dangling link, a link loop, a file, a current folder that was removed, a
read-only or full disk), checked before a run starts (:func:`verify_destination`) and
again when its folder is made (:func:`check_writable`), and its identity while a run
writes into it (removed, renamed or replaced meanwhile).

Used through :mod:`wmrctl.outputs.folders`, which re-exports what the experiments call.
"""
from __future__ import annotations

import errno
import os
import shutil
import signal
import threading
import uuid
from contextlib import contextmanager
from pathlib import Path

from .atomic import WriteError, refuse_read_only
from ..scenario import guards
from ..scenario.guards import blocked_by  # noqa: F401 - re-exported: the part of a path at fault

_RD = "results directory"
PROBE_PREFIX = ".tmp-probe-"   # the write probe's file: a file, so clean_stale never takes it for a run's folder
PROBE_BYTES = 4096             # one page: a disk that cannot take it cannot take any results folder


def _refuse_path(d: Path, what: str) -> None:
    """The folder ``d`` itself cannot be one: a dangling link, a link loop, a file."""
    why = guards.missing(d) if d.is_symlink() else None
    if why is not None and why.startswith("a symbolic link loop"):
        raise WriteError(d, f"it is {why}; replace the link by a folder or by a link to one", errno.ELOOP, what)
    if why is not None:
        raise WriteError(d, f"it is a symbolic link to {os.readlink(d)}, which does not "
                            "exist (create the target or remove the link)", errno.ENOENT, what)
    if d.exists() and not d.is_dir():
        raise WriteError(d, "it exists and is not a directory", errno.ENOTDIR, what)


def _nearest_folder(d: Path) -> Path:
    """The deepest folder of ``d``'s path that exists: where ``mkdir -p`` makes the first one."""
    p = d
    while not p.is_dir() and p != p.parent:
        p = p.parent
    return p


@contextmanager
def _signals_deferred(drop: bool = False):
    """SIGINT, SIGTERM and SIGHUP received inside the block are acted on at its end.

    Blocking the signals (``pthread_sigmask``) is not enough in Python: a signal sent to
    the process can be caught by any other thread (rich's spinner, numba's pool) and the
    Python handler then still runs in the main thread.  So the handlers themselves are
    replaced by ones that only record the signal; at the end the old handlers are put
    back and each recorded signal is raised again for them."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[int] = []
    old = {}
    for s in _HELD:
        h = signal.getsignal(s)
        if h is not None:  # None: a handler set outside Python, left alone
            old[s] = signal.signal(s, lambda n, _f: got.append(n))
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        for n in ([] if drop else got):     # drop: the process is stopping for one already
            signal.raise_signal(n)


_HELD = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _probe(folder: Path) -> None:
    """Write :data:`PROBE_BYTES` into a new hidden file of ``folder``, flush it to the
    disk and remove it: what any results folder needs first (make an entry, write, sync).
    A read-only file system, a folder without write permission and a full disk (its last
    page taken: ``ENOSPC`` at the write or at the ``fsync``) fail here.  Signals wait
    until the file is removed, so it is never left."""
    name = folder / f"{PROBE_PREFIX}{os.getpid()}-{uuid.uuid4().hex[:8]}"
    with _signals_deferred():
        fd = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o600)
        try:
            os.write(fd, b"\0" * PROBE_BYTES)
            os.fsync(fd)
        finally:
            os.close(fd)
            try:
                os.unlink(name)
            except OSError:
                pass


def verify_destination(d: Path | str, what: str = _RD, file: bool = False) -> Path:
    """Check, before a run spends anything, that a results folder (``file=True``: the
    file) ``d`` can be written; raise the :class:`WriteError` (exit 3) the write itself
    would raise; make nothing that stays.

    The same causes, in the same words, as :func:`check_writable` when the folder is made
    at the end (which still runs: the directory can change during the run): a path that
    is a dangling link, a link loop or a file; a part of it that cannot hold a folder; a
    folder without write permission; then a real write (:func:`_probe`) into the deepest
    folder of the path that exists, which finds a read-only file system and a full disk.
    Nothing is created: a missing results directory is made when the folder is."""
    d = Path(d)
    if file:
        return _verify_file(d)
    _refuse_path(d, what)
    if not d.is_dir():
        why = blocked_by(d)
        if why is not None:
            raise WriteError(d, why, errno.ENOTDIR, what)
    elif not os.access(d, os.W_OK | os.X_OK):
        raise WriteError(d, "not writable", errno.EACCES, what)
    try:
        _probe(_nearest_folder(d))
    except OSError as exc:
        raise WriteError(d, exc.strerror or str(exc), exc.errno, what) from None
    return d


def _verify_file(f: Path) -> Path:
    """:func:`verify_destination` of a file written atomically into its folder (``check
    --junit F``): the messages of :func:`~wmrctl.outputs.atomic.atomic_write_bytes`."""
    why = blocked_by(f)
    if why is not None:
        raise WriteError(f, why, errno.ENOTDIR)
    try:
        refuse_read_only(Path(os.path.realpath(f)))   # a folder, a device, a read-only file
    except WriteError:
        raise
    except OSError as exc:
        raise WriteError(f, exc.strerror or str(exc), exc.errno) from None
    if not f.parent.is_dir():                         # the file's folder is not made for it
        raise WriteError(f, os.strerror(errno.ENOENT), errno.ENOENT)
    try:
        _probe(f.parent)
    except OSError as exc:
        raise WriteError(f, exc.strerror or str(exc), exc.errno) from None
    return f


def check_writable(results_dir: Path, what: str = _RD) -> Path:
    """Create ``results_dir`` if needed and make sure a folder can be made in it (the
    check when the folder is made; :func:`verify_destination` is the one before the run)."""
    results_dir = Path(results_dir)
    _refuse_path(results_dir, what)
    try:
        results_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:   # a parent at fault is named (mkdir -p said "File exists" of a dangling link)
        raise WriteError(results_dir, blocked_by(results_dir) or exc.strerror or str(exc), exc.errno, what) from None
    if not os.access(results_dir, os.W_OK | os.X_OK):
        raise WriteError(results_dir, "not writable", errno.EACCES, what)
    try:
        _probe(results_dir)
    except OSError as exc:
        raise WriteError(results_dir, exc.strerror or str(exc), exc.errno, what) from None
    return results_dir


class Anchor:
    """An open descriptor on the results directory, taken when a run starts, so that the
    run's temporary folder can be removed wherever the directory has gone (renamed: its
    temporary folder went with it) and a failure can be told apart from a directory that
    was moved or removed under the run."""

    def __init__(self, results_dir: Path):
        self.path = Path(results_dir)
        self.fd = os.open(self.path, os.O_RDONLY | os.O_DIRECTORY | getattr(os, "O_CLOEXEC", 0))
        st = os.fstat(self.fd)
        self.key = (st.st_dev, st.st_ino)

    def moved(self) -> bool:
        """Whether the path no longer names the directory the run started in (removed,
        renamed, or replaced by another folder or a file)."""
        try:
            st = os.stat(self.path)
        except OSError:
            return True
        return (st.st_dev, st.st_ino) != self.key

    def remove(self, name: str) -> None:
        """Remove the folder ``name`` inside the directory, wherever it is now."""
        try:
            shutil.rmtree(name, dir_fd=self.fd)
        except FileNotFoundError:
            pass
        except OSError:
            shutil.rmtree(name, ignore_errors=True, dir_fd=self.fd)

    def discard(self, name: str, exc: BaseException) -> bool:
        """Remove the folder ``name`` after ``exc`` ended its run; whether it is gone.

        After a MemoryError the clean-up itself may find no memory: the frames of the
        traceback, which hold the run's arrays, are then freed and it is tried again."""
        try:
            self.remove(name)
        except MemoryError:
            from .._process import free_frames

            free_frames(exc)
            try:
                self.remove(name)
            except MemoryError:
                pass
        return not self.holds(name)

    def holds(self, name: str) -> bool:
        try:
            os.lstat(name, dir_fd=self.fd)
            return True
        except OSError:
            return False

    def close(self) -> None:
        os.close(self.fd)


def remove_left(left: list) -> None:
    """Try again to remove the temporary folders a failed run could not remove (out of
    memory: called once the run's frames are gone); keep in ``left`` those still there."""
    for tmp in list(left):
        shutil.rmtree(tmp, ignore_errors=True)
        if not os.path.lexists(tmp):
            left.remove(tmp)
