"""Files and folders, one mechanism for each job (it imports nothing from wmrctl's layers).

- :func:`write_bytes` / :func:`write_text`: the one atomic file write.  The new content
  goes to a temporary ``.<name>.<random>.part`` in the same folder, is flushed to the disk
  and renamed onto the target (``os.replace``); on any failure (a full disk, a read-only
  file or file system, Ctrl-C) the temporary file is removed and the old file is left
  byte for byte.  A rewrite keeps the file's mode (and owner, where allowed), a symbolic
  link stays a link, and a file without write permission for its owner is refused, even
  for root.
- :func:`atomic_folder`: the one atomic results folder.  It is built under a hidden
  ``.tmp-<name>-<pid>-<random>`` and renamed onto its final name when complete; a final
  name never appears on an incomplete folder.  Its run holds a ``flock`` on its ``.lock``
  while it lives, so :func:`clean_stale` removes only the temporary folders of dead runs.
- :func:`verify_destination`: the one "can this be written" check (the part of the path
  at fault, the permission, then a real write of one page, :func:`probe`).
- :func:`user_folder`: the one resolver of a per-user folder (the kernel cache,
  matplotlib's folder), with its fallback ``<tmp>/wmrctl-<uid>/...``.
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
from contextlib import contextmanager
from pathlib import Path

RD = "results directory"
TMP_PREFIX = ".tmp-"      # a run's folder while it is written (and the probe's file)
LOCK_NAME = ".lock"       # inside every temporary folder; flock-ed by its run while it lives
PROBE_BYTES = 4096        # one page: a disk that cannot take it cannot take any results folder

# Folders published by this process, in order (the command line says which were kept
# when a signal arrives after one was published), and the temporary folders of this
# process that still exist (one that could not be removed is named as left).
PUBLISHED: list[Path] = []
STAGING: list[Path] = []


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


# ---------------------------------------------------------------- paths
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


def blocked_by(path) -> str | None:
    """Why ``path`` (a folder or file to be made) cannot be, naming the part of its path at
    fault, or ``None`` when no part is (the system's own reason then stands).

    Every part is checked, the first one of a relative path included: a part that is a
    file, a dangling symbolic link or a link loop, and a current folder that was removed
    (``mkdir -p`` said "File exists" of a dangling link, "Not a directory" of a file)."""
    p = Path(path)
    if not p.is_absolute():
        try:
            os.getcwd()
        except FileNotFoundError:
            return ("the current folder was removed (a relative path is read from it); "
                    "cd to a folder that exists, or give an absolute path")
    parts = p.parts
    for i in range(len(parts)):              # every part: the first of a relative path too
        part = Path(*parts[:i + 1])
        try:
            st = os.lstat(part)
        except FileNotFoundError:
            return None                      # from here on mkdir creates the rest
        except OSError as exc:
            return f"{part}: {exc.strerror}"
        if stat.S_ISLNK(st.st_mode):
            try:
                st = os.stat(part)
            except OSError as exc:
                if exc.errno == errno.ELOOP:
                    return f"{part} is a symbolic link loop ({link_chain(part)}); replace it by a folder or by a link to one"
                return (f"{part} is a symbolic link to {os.readlink(part)}, which does not exist "
                        "(create the target or remove the link)")
        if not stat.S_ISDIR(st.st_mode) and i < len(parts) - 1:   # the path itself may be a file
            return f"{part} exists and is not a directory"
    return None


def _refuse_folder(d: Path, what: str) -> None:
    """``d`` itself cannot be a folder: a dangling link, a link loop, a file."""
    if d.is_symlink():
        try:
            os.stat(d)
        except OSError as exc:
            if exc.errno == errno.ELOOP:
                raise WriteError(d, f"it is a symbolic link loop ({link_chain(d)}); replace the link by a "
                                    "folder or by a link to one", errno.ELOOP, what) from None
            raise WriteError(d, f"it is a symbolic link to {os.readlink(d)}, which does not exist "
                                "(create the target or remove the link)", errno.ENOENT, what) from None
    if d.exists() and not d.is_dir():
        raise WriteError(d, "it exists and is not a directory", errno.ENOTDIR, what)


# ---------------------------------------------------------------- the writability check
def probe(folder) -> None:
    """Write one page into a new hidden file of ``folder``, flush it to the disk and remove
    it: what any results folder needs first.  A read-only file system, a folder without
    write permission and a full disk fail here (``OSError``)."""
    name = Path(folder) / f"{TMP_PREFIX}probe-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    fd = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
    try:
        os.write(fd, b"\0" * PROBE_BYTES)
        os.fsync(fd)
    finally:
        os.close(fd)
        os.unlink(name)


def writable(d) -> str | None:
    """None if ``d`` is, or can be made, a folder this process can write in; else why not."""
    try:
        os.makedirs(d, exist_ok=True)
        probe(d)
    except OSError as exc:
        return blocked_by(d) or _why(exc)
    return None


def verify_destination(d, what: str = RD, file: bool = False, make: bool = False) -> Path:
    """Check that a results folder (``file=True``: a file) ``d`` can be written, before a
    run spends anything; raise the :class:`WriteError` the write would raise (exit 3).

    The causes, named: a path that is a dangling link, a link loop or a file; a part of
    the path that cannot hold a folder; a folder without write permission; then a real
    write (:func:`probe`) into the deepest folder of the path that exists (a read-only
    file system, a full disk).  Nothing is made unless ``make`` (then ``d`` is created,
    as when its results folder is made)."""
    d = Path(d)
    if file:
        why = blocked_by(d)
        if why is not None:
            raise WriteError(d, why, errno.ENOTDIR)
        _refuse_read_only(d)                                # a folder, a device, a read-only file
        if not d.parent.is_dir():
            raise WriteError(d, os.strerror(errno.ENOENT), errno.ENOENT)
        where, what = d.parent, ""
    else:
        _refuse_folder(d, what)
        if not d.is_dir():
            why = blocked_by(d)
            if why is not None:
                raise WriteError(d, why, errno.ENOTDIR, what)
            if make:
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


# ---------------------------------------------------------------- the atomic file write
def _refuse_read_only(path) -> tuple[Path, os.stat_result | None]:
    """The file ``path`` names (a symbolic link stays a link: what it points to is
    rewritten) and its status (None: a new file), or a :class:`WriteError` naming
    ``path`` when it must not be written."""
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
    """Write ``data`` to ``path`` atomically; return ``path``.  ``new``: only if no file
    of that name exists (``WriteError`` with ``errno.EEXIST`` otherwise), never replacing
    one that appears meanwhile.  Any failure is a :class:`WriteError` naming ``path``;
    the target is then untouched and no temporary file is left."""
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
                if (old.st_uid, old.st_gid) != (os.geteuid(), os.getegid()):
                    try:
                        os.fchown(fd, old.st_uid, old.st_gid)
                    except OSError:
                        pass  # not permitted: the file becomes ours, as with any editor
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
        try:
            os.unlink(tmp)
        except OSError:
            pass
    return Path(path)


_LONE = re.compile("[\ud800-\udfff]")   # a lone surrogate: a byte of a file name that is not UTF-8


def write_text(path, text: str, *, new: bool = False) -> Path:
    """:func:`write_bytes` of ``text`` in UTF-8; a byte of a file name that is not UTF-8
    (a lone surrogate, PEP 383) is written as U+FFFD, so that the file is valid UTF-8."""
    return write_bytes(path, _LONE.sub("\ufffd", text).encode("utf-8"), new=new)


# ---------------------------------------------------------------- the atomic results folder
def _take_lock(folder: Path, create: bool) -> int | None:
    """An fd holding the exclusive lock of ``folder/.lock``, or None if it is held
    elsewhere (or the folder went away meanwhile)."""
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
    """Remove the temporary folders of dead runs in ``parent``; return them.

    A ``.tmp-*`` folder is removed only while this process holds the lock on its
    ``.lock``; a live run holds it from the instant its folder is made, so its folder is
    never touched, whatever its age (which is never looked at).  A folder without a
    ``.lock`` (a run killed between ``mkdir`` and the lock) gets one, which also stops a
    run just starting in it (it starts again under another name).  Links are not followed."""
    removed = []
    for p in sorted(Path(parent).glob(TMP_PREFIX + "*")):
        if p.is_symlink() or not p.is_dir():
            continue
        fd = _take_lock(p, create=True)
        if fd is None:
            continue
        try:
            shutil.rmtree(p, ignore_errors=True)
        finally:
            os.close(fd)
        if not p.exists():
            removed.append(p)
    return removed


def remove_staging() -> None:
    """Remove this process's temporary folders that are still there (a clean-up that
    failed for want of memory, tried again once the run's frames are freed)."""
    for tmp in list(STAGING):
        shutil.rmtree(tmp, ignore_errors=True)
        if not os.path.lexists(tmp):
            STAGING.remove(tmp)


@contextmanager
def atomic_folder(parent, name: str, finals):
    """Yield ``(tmp, holder)``: a new locked temporary folder in ``parent`` (made, and
    checked with :func:`verify_destination`).  When the block ends normally, the folder
    is renamed onto the first name of ``finals`` (an iterable of names) that is free and
    ``holder["path"]`` is set; however the block ends otherwise (an error, Ctrl-C,
    SIGTERM), the temporary folder is removed and no final name appears.

    The rename: ``os.rename`` of a folder cannot replace a folder that holds files, nor a
    file (POSIX); a name that exists is skipped (at worst an empty folder made in the
    same instant is replaced)."""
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
            try:
                os.unlink(final / LOCK_NAME)   # the lock is only for temporary folders
            except OSError:
                pass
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


# ---------------------------------------------------------------- per-user folders
def home_folder(var: str, default: str) -> Path:
    """``$var`` if it is an absolute path (the XDG rule: a relative value is ignored), else
    ``~/<default>``.  ``RuntimeError`` or ``KeyError`` when there is no home (``HOME=""``
    means "/" to Python, and is refused)."""
    given = os.environ.get(var)
    if given and os.path.isabs(given):
        return Path(given)
    home = os.environ.get("HOME")
    if home is not None and not os.path.isabs(home):
        raise RuntimeError(f"HOME is {home!r}, not an absolute path")
    return Path.home() / default


def user_folder(wanted, private: str) -> tuple[Path | None, str | None]:
    """The folder to use for ``wanted`` (a path, or a function giving one, which raises
    ``RuntimeError``/``KeyError`` when there is no home) and, when it is not ``wanted``,
    why: ``wanted`` if it can be written; else ``<tmp>/wmrctl-<uid>/<private>``, used only
    if ``<tmp>/wmrctl-<uid>`` is a real folder of this user that nobody else can write
    (mode 0700: a cache holds pickles, a folder others could plant files in would run
    their code); else None."""
    try:
        folder = Path(wanted() if callable(wanted) else wanted)
        why = writable(folder)
    except (OSError, RuntimeError, KeyError) as exc:
        folder, why = None, f"no home directory ({exc})"
    if why is None:
        return folder, None
    where = f"{folder} is not writable ({why})" if folder is not None else why
    root = Path(tempfile.gettempdir()) / f"wmrctl-{os.geteuid()}"
    try:
        root.mkdir(mode=0o700, exist_ok=True)
        st = os.lstat(root)
    except OSError:
        return None, where
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.geteuid() or st.st_mode & 0o022:
        return None, where
    return (root / private if writable(root / private) is None else None), where
