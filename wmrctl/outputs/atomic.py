r"""Atomic file writes and the no-replace rename that publishes a results folder.

Every file wmrctl writes or rewrites goes through :func:`atomic_write_bytes` (or its text
form): the new content is written to a temporary file in the same directory, flushed
to the disk (``fsync``), and renamed onto the target (``os.replace``, atomic on POSIX
within one file system); then the directory itself is synced so that the rename
survives a crash.  A reader, a crash or a full disk therefore sees either the old file,
byte for byte, or the complete new one, never a file cut in the middle.  On any failure
the temporary file is removed and a :class:`WriteError` names the target.

Rewriting keeps what the user set on the file: its permission bits (and owner, when
the process may set it), and a symbolic link stays a link (the file it points to is
rewritten).  A file without write permission for its owner is refused even when the
process could replace it (root, or a writable directory): read-only means do not touch.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import errno
import os
import stat
import uuid
from pathlib import Path

__all__ = ["WriteError", "atomic_write_bytes", "atomic_write_text", "fsync_dir", "rename_noreplace",
           "sync_tree"]

PART_SUFFIX = ".part"


class WriteError(OSError):
    """A file could not be written; the message names it and the original is intact."""

    def __init__(self, path: Path | str, reason: str, err: int | None = None, what: str = ""):
        super().__init__(err if err is not None else errno.EIO,
                         f"cannot write {what + ' ' if what else ''}{path}: {reason}")
        self.filename = str(path)
        self.reason = reason

    def __str__(self) -> str:  # OSError's own form would repeat the errno and the file
        return self.strerror


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def fsync_dir(d: Path | str) -> None:
    """Flush a directory's entries (a rename or a new file in it) to the disk.

    File systems that cannot sync a directory (``EINVAL``, some network ones) are left as
    they are: the rename itself is still atomic there."""
    try:
        fd = os.open(d, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError as exc:
        if exc.errno not in (errno.EINVAL, errno.ENOTSUP, errno.EBADF):
            raise
    finally:
        os.close(fd)


def refuse_read_only(target: Path) -> os.stat_result | None:
    try:
        st = os.stat(target)
    except (FileNotFoundError, NotADirectoryError):   # a new file (a parent at fault is named when it is opened)
        return None
    if stat.S_ISDIR(st.st_mode):
        raise WriteError(target, "is a directory", errno.EISDIR)
    if not stat.S_ISREG(st.st_mode):
        raise WriteError(target, "is not a regular file", errno.EINVAL)
    if not (st.st_mode & stat.S_IWUSR):
        raise WriteError(target, "the file is read-only (left unchanged)", errno.EACCES)
    if not os.access(target, os.W_OK):
        try:
            ro_fs = bool(os.statvfs(target.parent).f_flag & os.ST_RDONLY)
        except (OSError, AttributeError):
            ro_fs = False
        if ro_fs:
            raise WriteError(target, os.strerror(errno.EROFS), errno.EROFS)
        raise WriteError(target, "no permission to write the file (left unchanged)", errno.EACCES)
    return st


def atomic_write_bytes(path: Path | str, data: bytes, *, durable: bool = True) -> Path:
    r"""Write ``data`` to ``path`` atomically; return the path written.

    Steps: temporary ``.<name>.<random>.part`` beside the target, write all, ``fsync``,
    copy the old file's mode (and owner), ``os.replace`` onto the target, ``fsync`` the
    directory.  ``durable=False`` skips both syncs (for files inside a staging folder
    whose publication syncs the whole tree once, see :func:`sync_tree`).

    Raises
    ------
    WriteError
        On any failure (full disk, read-only file or file system, missing directory);
        the target is untouched and no temporary file is left.
    """
    target = Path(os.path.realpath(path))  # a symlink stays a link: rewrite what it points to
    old = refuse_read_only(target)
    tmp = target.parent / f".{target.name}.{uuid.uuid4().hex[:12]}{PART_SUFFIX}"
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666)
    except OSError as exc:
        why = None
        if exc.errno in (errno.ENOENT, errno.ENOTDIR, errno.ELOOP):   # name the part of the path at fault
            from ..scenario.guards import blocked_by

            why = blocked_by(Path(path))
        raise WriteError(path, why or _reason(exc), exc.errno) from None
    try:
        try:
            view = memoryview(data)
            while view:
                n = os.write(fd, view)
                view = view[n:]
            if durable:
                os.fsync(fd)
            if old is not None:
                os.fchmod(fd, stat.S_IMODE(old.st_mode))
                if (old.st_uid, old.st_gid) != (os.geteuid(), os.getegid()):
                    try:
                        os.fchown(fd, old.st_uid, old.st_gid)
                    except OSError:
                        pass  # not permitted: the file becomes ours, as with any editor
        finally:
            os.close(fd)
        os.replace(tmp, target)
    except BaseException as exc:  # also Ctrl-C: never leave the temporary file behind
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise WriteError(path, _reason(exc), exc.errno) from None
        raise
    if durable:
        try:
            fsync_dir(target.parent)
        except OSError as exc:
            raise WriteError(path, f"written, but the directory could not be synced: {_reason(exc)}",
                             exc.errno) from None
    return Path(path)


def atomic_write_text(path: Path | str, text: str, *, encoding: str = "utf-8", durable: bool = True) -> Path:
    """:func:`atomic_write_bytes` of ``text`` encoded (UTF-8 by default); a byte of a
    file name that is not UTF-8 (a lone surrogate) is written as U+FFFD, so that the file
    is valid UTF-8 (:mod:`wmrctl.outputs.names`)."""
    from .names import readable

    return atomic_write_bytes(path, readable(text).encode(encoding), durable=durable)


def sync_tree(root: Path) -> None:
    """``fsync`` every file and directory under ``root`` (and ``root``), deepest first.

    Publishing a folder by rename is atomic, but without this a power loss just after
    the rename could leave files of the final folder empty (their data not yet on disk)."""
    for dirpath, _dirs, files in os.walk(root, topdown=False):
        for f in files:
            p = os.path.join(dirpath, f)
            fd = os.open(p, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        fsync_dir(dirpath)


# renameat2(2) with RENAME_NOREPLACE (Linux >= 3.15, glibc >= 2.28)
_AT_FDCWD = -100
_RENAME_NOREPLACE = 1
_renameat2 = None
try:  # pragma: no branch - depends on the platform
    _libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
    _renameat2 = _libc.renameat2
    _renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    _renameat2.restype = ctypes.c_int
except (OSError, AttributeError):
    _renameat2 = None


def rename_noreplace(src: Path | str, dst: Path | str) -> None:
    r"""Rename ``src`` to ``dst`` only if ``dst`` does not exist; else ``FileExistsError``.

    On Linux this is one system call, ``renameat2(..., RENAME_NOREPLACE)``: the kernel
    checks and renames atomically, so a name is never taken from another run.  Where the
    call or the flag is not available (another OS, an old kernel, a file system without
    the flag), the fallback is ``os.rename`` after a check.  For a directory ``src`` that
    fallback is still safe for results folders: POSIX ``rename`` fails with
    ``ENOTEMPTY``/``EEXIST`` onto a non-empty directory and with ``ENOTDIR`` onto a file,
    so it can replace at most an *empty* directory created in the instant between the
    check and the rename (nothing is lost; every results folder has files).
    """
    s, d = os.fsencode(src), os.fsencode(dst)
    if _renameat2 is not None:
        if _renameat2(_AT_FDCWD, s, _AT_FDCWD, d, _RENAME_NOREPLACE) == 0:
            return
        e = ctypes.get_errno()
        if e == errno.EEXIST:
            raise FileExistsError(e, os.strerror(e), os.fsdecode(d))
        if e not in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
            raise OSError(e, os.strerror(e), os.fsdecode(s), None, os.fsdecode(d))
    if os.path.lexists(d):
        raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), os.fsdecode(d))
    try:
        os.rename(s, d)
    except OSError as exc:
        if exc.errno in (errno.ENOTEMPTY, errno.EEXIST, errno.ENOTDIR, errno.EISDIR):
            raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), os.fsdecode(d)) from None
        raise
