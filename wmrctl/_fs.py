"""Files and folders, one mechanism for each job (importing nothing from wmrctl's layers):
the atomic file write (:func:`write_bytes`), the atomic results folder
(:func:`atomic_folder`), the check that a destination can be written
(:func:`verify_destination`) and the resolver of a per-user folder (:func:`user_folder`).
"""
from __future__ import annotations

import errno
import fcntl
import os
import re
import shutil
import stat
import tempfile
import uuid
from contextlib import contextmanager, suppress
from pathlib import Path

RD = "results directory"
TMP_PREFIX = ".tmp-"      # a run's folder while it is written (and the probe's file)
LOCK_NAME = ".lock"       # inside every temporary folder; flock-ed by its run while it lives
PROBE_BYTES = 4096        # one page: a disk that cannot take it cannot take any results folder
PUBLISHED: list[Path] = []   # the folders this process published, in order (what a stop kept)
STAGING: list[Path] = []     # its temporary folders that still exist (what a stop left)


class WriteError(OSError):
    """A file or folder could not be written; the message names it; nothing was changed."""

    def __init__(self, path, reason: str, err: int | None = None, what: str = ""):
        super().__init__(err if err is not None else errno.EIO,
                         f"cannot write {what + ' ' if what else ''}{path}: {reason}")
        self.filename = str(path)
        self.reason = reason

    def __str__(self) -> str:  # OSError's own form would repeat the errno and the file
        return self.strerror


def _why(exc: OSError) -> str:
    return exc.strerror or str(exc)


def link_chain(p: Path, limit: int = 8) -> str:
    """``a -> b -> a``: the links from ``p`` until one repeats (at most ``limit`` shown)."""
    seen, names, cur = set(), [str(p)], Path(p)
    while cur.is_symlink() and len(names) <= limit:
        key = os.path.realpath(cur.parent) + os.sep + cur.name
        if key in seen:
            break
        seen.add(key)
        target = Path(os.readlink(cur))
        names.append(str(target))
        cur = target if target.is_absolute() else cur.parent / target
    else:
        names.append("...")
    return " -> ".join(names)


def blocked_by(path, folder: bool = False) -> str | None:
    """Why ``path`` cannot be made (``folder``: nor be a folder), naming the part of its path
    at fault (a file, a dangling link, a link loop, a removed current folder), or ``None``."""
    p = Path(path)
    if not p.is_absolute():
        try:
            os.getcwd()
        except FileNotFoundError:
            return ("the current folder was removed (a relative path is read from it); "
                    "cd to a folder that exists, or give an absolute path")
    parts = p.parts
    for i in range(len(parts)):
        part, last = Path(*parts[:i + 1]), i == len(parts) - 1
        who = "it" if last else str(part)
        try:
            st = os.lstat(part)
            if stat.S_ISLNK(st.st_mode):
                st = os.stat(part)
        except FileNotFoundError:
            if os.path.islink(part):
                return (f"{who} is a symbolic link to {os.readlink(part)}, which does not exist "
                        "(create the target or remove the link)")
            return None                      # from here on mkdir creates the rest
        except OSError as exc:
            if exc.errno == errno.ELOOP:
                return (f"{who} is a symbolic link loop ({link_chain(part)}); replace "
                        f"{'the link' if last else 'it'} by a folder or by a link to one")
            return f"{part}: {exc.strerror}"
        if not stat.S_ISDIR(st.st_mode) and (folder or not last):
            return f"{who} exists and is not a directory"
    return None


def probe(folder) -> None:
    """Write, flush and remove one page in ``folder``: ``OSError`` if it cannot be written."""
    name = Path(folder) / f"{TMP_PREFIX}probe-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    fd = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
    try:
        os.write(fd, b"\0" * PROBE_BYTES)
        os.fsync(fd)
    finally:
        os.close(fd)
        os.unlink(name)


def verify_destination(d, what: str = RD, file: bool = False, make: bool = False) -> Path:
    """Check that a results folder (``file``: a file) ``d`` can be written (its path, the
    permission, a real write), or raise the :class:`WriteError` the write would; ``make``: make ``d``."""
    d = Path(d)
    why = blocked_by(d, folder=not file)
    if why is not None:
        raise WriteError(d, why, errno.ENOTDIR, "" if file else what)
    if file:
        _refuse_read_only(d)                                # a folder, a device, a read-only file
        if not d.parent.is_dir():
            raise WriteError(d, os.strerror(errno.ENOENT), errno.ENOENT)
        where, what = d.parent, ""
    else:
        if make and not d.is_dir():
            try:
                d.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise WriteError(d, _why(exc), exc.errno, what) from None
        if d.is_dir() and not os.access(d, os.W_OK | os.X_OK):
            raise WriteError(d, "not writable", errno.EACCES, what)
        where = d
        while not where.is_dir() and where != where.parent:   # where mkdir -p makes the first folder
            where = where.parent
    try:
        probe(where)
    except OSError as exc:
        raise WriteError(d, _why(exc), exc.errno, what) from None
    return d


def _refuse_read_only(path) -> tuple[Path, os.stat_result | None]:
    """The file ``path`` names and its status (None: new); a :class:`WriteError` when it must
    not be written."""
    target = Path(os.path.realpath(path))
    try:
        st = os.stat(target)
    except (FileNotFoundError, NotADirectoryError):   # a new file (a parent at fault is named when it is opened)
        return target, None
    except OSError as exc:                            # a link loop on the way
        raise WriteError(path, blocked_by(path) or _why(exc), exc.errno) from None
    if stat.S_ISDIR(st.st_mode):
        raise WriteError(path, "is a directory", errno.EISDIR)
    if not stat.S_ISREG(st.st_mode):
        raise WriteError(path, "is not a regular file", errno.EINVAL)
    if not st.st_mode & stat.S_IWUSR:
        raise WriteError(path, "the file is read-only (left unchanged)", errno.EACCES)
    if not os.access(target, os.W_OK):
        if os.statvfs(target.parent).f_flag & os.ST_RDONLY:
            raise WriteError(path, os.strerror(errno.EROFS), errno.EROFS)
        raise WriteError(path, "no permission to write the file (left unchanged)", errno.EACCES)
    return target, st


def write_bytes(path, data: bytes, *, new: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically (a temporary file beside it, renamed onto it,
    keeping mode and owner; ``new``: only if no such file exists).  A failure leaves the
    target untouched and no temporary file."""
    target, old = _refuse_read_only(path)
    tmp = target.parent / f".{target.name}.{uuid.uuid4().hex[:12]}.part"
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o666)
    except OSError as exc:
        raise WriteError(path, blocked_by(path) or _why(exc), exc.errno) from None
    try:
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
            os.fsync(fd)
            if old is not None:
                os.fchmod(fd, stat.S_IMODE(old.st_mode))
                with suppress(OSError):   # not permitted: the file becomes ours, as with any editor
                    os.fchown(fd, old.st_uid, old.st_gid)
        finally:
            os.close(fd)
        if not new:
            os.replace(tmp, target)
        else:
            try:
                os.link(tmp, target)      # fails if the name exists: never replaces
            except FileExistsError:
                raise
            except OSError:               # a file system without hard links
                os.replace(tmp, target)
    except BaseException as exc:          # Ctrl-C too: never leave the temporary file
        if isinstance(exc, OSError):
            raise WriteError(path, _why(exc), exc.errno) from None
        raise
    finally:
        with suppress(OSError):
            os.unlink(tmp)                # gone once renamed; a hard link's other name
    return Path(path)


LONE_SURROGATE = re.compile("[\ud800-\udfff]")   # a byte of a file name that is not UTF-8 (PEP 383)


def readable(text: str) -> str:
    """``text`` with every lone surrogate (an undecodable byte of a file name) as U+FFFD."""
    return LONE_SURROGATE.sub("\ufffd", text)


def write_text(path, text: str, *, new: bool = False) -> Path:
    """:func:`write_bytes` of :func:`readable` ``text`` in UTF-8."""
    return write_bytes(path, readable(text).encode("utf-8"), new=new)


def _take_lock(folder: Path, create: bool) -> int | None:
    """An fd holding the lock of ``folder/.lock``, or None (held elsewhere, or gone)."""
    try:
        fd = os.open(folder / LOCK_NAME, os.O_RDWR | os.O_CLOEXEC | (os.O_CREAT if create else 0), 0o644)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        a, b = os.fstat(fd), os.stat(folder / LOCK_NAME)
        if (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino):   # not removed (and re-made) meanwhile
            return fd
    except OSError:
        pass
    os.close(fd)
    return None


def clean_stale(parent) -> list[Path]:
    """Remove the temporary folders of dead runs in ``parent`` (a live run holds its lock);
    return them."""
    removed = []
    for p in sorted(Path(parent).glob(TMP_PREFIX + "*")):
        if p.is_symlink() or not p.is_dir():
            continue
        fd = _take_lock(p, create=True)
        if fd is None:
            continue
        shutil.rmtree(p, ignore_errors=True)
        os.close(fd)
        if not p.exists():
            removed.append(p)
    return removed


def remove_staging() -> None:
    """Remove this process's temporary folders still there (out of memory at the clean-up)."""
    for tmp in list(STAGING):
        shutil.rmtree(tmp, ignore_errors=True)
        if not os.path.lexists(tmp):
            STAGING.remove(tmp)


@contextmanager
def atomic_folder(parent, name: str, finals):
    """Yield ``(tmp, holder)``: a new locked temporary folder in ``parent``, renamed when the
    block ends onto the first free name of ``finals`` (``holder["path"]``), removed however
    else it ends (a rename never replaces a non-empty folder)."""
    parent = verify_destination(parent, make=True)
    clean_stale(parent)
    for _ in range(100):
        tmp = parent / f"{TMP_PREFIX}{name}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        try:
            tmp.mkdir()
        except FileExistsError:
            continue
        except OSError as exc:
            raise WriteError(tmp, _why(exc), exc.errno) from None
        STAGING.append(tmp)
        fd = _take_lock(tmp, create=True)
        if fd is not None:
            break
        STAGING.remove(tmp)   # another run's clean-up took it between mkdir and lock: it removes it
    else:
        raise WriteError(parent, "could not create a locked temporary folder", errno.EAGAIN)
    holder: dict = {}
    try:
        yield tmp, holder
        for final in (parent / f for f in finals):
            if os.path.lexists(final):
                continue
            try:
                os.rename(tmp, final)
            except OSError as exc:
                if exc.errno in (errno.ENOTEMPTY, errno.EEXIST, errno.ENOTDIR, errno.EISDIR):
                    continue
                raise WriteError(final, _why(exc), exc.errno) from None
            PUBLISHED.append(final)
            holder["path"] = final
            with suppress(OSError):
                os.unlink(final / LOCK_NAME)   # the lock is only for temporary folders
            break
        else:
            raise WriteError(parent / name, "no free results folder name", errno.EEXIST)
    finally:                                   # the one clean-up, whatever ended the block
        try:
            shutil.rmtree(tmp, ignore_errors=True)   # nothing there once it is published
        except MemoryError:
            pass                               # named as left; tried again (remove_staging)
        os.close(fd)
        if not os.path.lexists(tmp):
            STAGING.remove(tmp)


def home_folder(var: str, default: str) -> Path:
    """``$var`` if absolute, else ``~/<default>``; ``RuntimeError``/``KeyError`` without a home."""
    given = os.environ.get(var)
    if given and os.path.isabs(given):
        return Path(given)
    home = os.environ.get("HOME")
    if home is not None and not os.path.isabs(home):
        raise RuntimeError(f"HOME is {home!r}, not an absolute path")
    return Path.home() / default


def user_folder(wanted, private: str) -> tuple[Path | None, str | None]:
    """``(folder, why)``: ``wanted`` (or a function giving it) if writable (``why`` None), else
    ``<tmp>/wmrctl-<uid>/<private>`` if that is this user's alone (a cache holds pickles), else None."""
    try:
        folder = Path(wanted() if callable(wanted) else wanted)
        verify_destination(folder, make=True)
        return folder, None
    except WriteError as exc:
        where = f"{folder} is not writable ({exc.reason})"
    except (RuntimeError, KeyError) as exc:
        where = f"no home directory ({exc})"
    root = Path(tempfile.gettempdir()) / f"wmrctl-{os.geteuid()}"
    try:
        root.mkdir(mode=0o700, exist_ok=True)
        st = os.lstat(root)
        if stat.S_ISDIR(st.st_mode) and st.st_uid == os.geteuid() and not st.st_mode & 0o022:
            return verify_destination(root / private, make=True), where
    except OSError:
        pass
    return None, where
