"""Results folders and their files.

A folder is built under a hidden temporary name (``.tmp-<name>-<pid>-<random>``) inside
the results directory and published under ``<YYYYmmdd-HHMMSS>-<name>[-N]`` only when
every file is written, by one atomic no-replace rename (:func:`finalize`).  The rules:

* **A final name appears only on a complete folder.**  No name is claimed in advance:
  the temporary folder is renamed onto a name that does not exist yet
  (``renameat2(RENAME_NOREPLACE)``, see :func:`~wmrctl.outputs.atomic.rename_noreplace`);
  if a run of the same second took it, the next suffix (``-2``, ``-3``, ...) is tried.
  A kill at any instant leaves either no final name or a complete folder.
* **Live work is never cleaned up.**  A run holds an exclusive ``flock`` on
  ``.tmp-*/.lock`` for as long as it lives (the kernel drops it when the process ends,
  however it ends, SIGKILL included).  :func:`clean_stale` removes a temporary folder
  only after taking that lock itself, that is only when its run is dead; never by age.
* **Every file is written atomically** (:mod:`wmrctl.outputs.atomic`); the files of a
  folder are synced once, just before it is published.

CSV numbers are written in their shortest round-trip form (``repr(float)``, without a
trailing ``.0``): exact, readable, and the same scenario gives the same bytes.
"""
from __future__ import annotations

import csv
import errno
import fcntl
import io
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import uuid
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path

import numpy as np

from .._version import __version__
from .atomic import WriteError, atomic_write_text, fsync_dir, rename_noreplace, sync_tree
from .saved import RESULTS_FORMAT
from .._process import Terminated
from .resultsdir import _RD, Anchor, _signals_deferred, check_writable, verify_destination  # noqa: F401 - re-exported

TMP_PREFIX = ".tmp-"
LOCK_NAME = ".lock"  # inside every temporary folder; flock-ed by its run while it lives

# Folders published by this process, in order: lets the CLI say what was kept when a
# signal arrives after a folder was made final.
PUBLISHED: list[Path] = []
# Temporary folders a failed run could not remove (the next run in the directory does).
LEFT: list[Path] = []


def _staged(path: Path) -> bool:
    """Whether ``path`` lies inside a temporary (staging) folder: its files are synced
    once when the folder is published, not one by one."""
    return any(p.name.startswith(TMP_PREFIX) for p in list(Path(path).parents)[:3])


def write_text(path: Path, text: str) -> None:
    """Write a text file atomically (see :mod:`wmrctl.outputs.atomic`)."""
    atomic_write_text(path, text, durable=not _staged(path))


def fmt(x) -> str:
    """Deterministic text of one CSV cell: empty for NaN/None, JSON for a list or mapping."""
    if x is None:
        return ""
    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        xf = float(x)
        if math.isnan(xf):
            return ""
        if xf == 0.0:
            return "0"
        text = repr(xf)  # the shortest text that reads back as the same double
        return text[:-2] if text.endswith(".0") else text
    if isinstance(x, (list, tuple, dict)):   # a list or a section (a swept disturbances list): JSON, as compare writes it
        return json.dumps(x, separators=(", ", ": "))
    return str(x)


def write_csv(path: Path, header: list[str], rows) -> None:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for row in rows:
        w.writerow([fmt(v) for v in row])
    write_text(path, buf.getvalue())


def write_columns(path: Path, columns: dict[str, np.ndarray]) -> None:
    """Write equal-length columns; NaN cells are left empty."""
    names = list(columns)
    n = len(next(iter(columns.values()))) if columns else 0
    cols = [[fmt(v) for v in np.asarray(columns[c]).tolist()] for c in names]
    buf = io.StringIO()
    buf.write(",".join(names) + "\n")
    for i in range(n):
        buf.write(",".join(col[i] for col in cols) + "\n")
    write_text(path, buf.getvalue())


def git_state(here: Path | None = None) -> tuple[str | None, bool | None]:
    """``(commit, dirty)`` of the git checkout this package runs from: the commit, and
    whether the package's source (``wmrctl/``, untracked files in it included) differs
    from it.  ``(None, None)`` when the package is not the checkout's own (an install in
    ``site-packages``, even inside someone's repository) or git cannot tell."""
    here = Path(here) if here is not None else Path(__file__).resolve().parents[2]   # the folder holding wmrctl/

    def git(*args):
        return subprocess.run(["git", "-C", str(here), *args], capture_output=True, text=True, timeout=5)

    try:
        out = git("rev-parse", "--show-toplevel", "HEAD")
        lines = out.stdout.splitlines()
        if out.returncode != 0 or len(lines) != 2 or Path(lines[0]).resolve() != here.resolve():
            return None, None
        status = git("status", "--porcelain", "--", "wmrctl")
    except (OSError, subprocess.SubprocessError, ValueError):
        return None, None
    return lines[1].strip() or None, (bool(status.stdout.strip()) if status.returncode == 0 else None)


def package_versions() -> dict[str, str]:
    from importlib import metadata

    out = {}
    for name in ("numpy", "scipy", "numba", "llvmlite", "pydantic", "pyyaml", "typer", "rich", "matplotlib"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def aware(t: datetime) -> datetime:
    """``t`` with its UTC offset: a naive time (``datetime.now()``) is local time."""
    return t if t.tzinfo is not None else t.astimezone()


def manifest(command: list[str], started: datetime, timings: dict, extra: dict | None = None) -> dict:
    commit, dirty = git_state()
    m = {
        "format": RESULTS_FORMAT,   # the folder's layout: readers refuse a format newer than theirs
        "wmrctl_version": __version__,
        "git_commit": commit,
        "git_dirty": dirty,         # wmrctl/ differs from that commit (None: not run from a git checkout)
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "packages": package_versions(),
        "command": command,
        "started": aware(started).isoformat(timespec="seconds"),   # with its UTC offset: "...T10:00:00+01:00"
        "timings": timings,
    }
    m.update(extra or {})
    return m


def write_json(path: Path, data) -> None:
    """JSON of ``data``; a string that is not UTF-8 (a file name) is written readable and
    recorded exactly under ``"undecodable"`` (:func:`wmrctl.outputs.names.json_ready`)."""
    from .names import json_ready

    write_text(path, json.dumps(json_ready(data), indent=2, sort_keys=False, default=str) + "\n")


def _same_file(fd: int, path: Path) -> bool:
    try:
        a, b = os.fstat(fd), os.stat(path)
    except OSError:
        return False
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


def _take_lock(folder: Path, create: bool) -> int | None:
    """An fd holding the exclusive lock of ``folder/.lock``, or None if it is held
    elsewhere (or the folder went away meanwhile)."""
    flags = os.O_RDWR | getattr(os, "O_CLOEXEC", 0) | (os.O_CREAT if create else 0)
    try:
        fd = os.open(folder / LOCK_NAME, flags, 0o644)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    if not _same_file(fd, folder / LOCK_NAME):  # removed (and maybe re-made) meanwhile
        os.close(fd)
        return None
    return fd


def clean_stale(results_dir: Path) -> list[Path]:
    """Remove the temporary folders of dead runs; return them.

    The rule: a ``.tmp-*`` folder is removed only while this process holds the
    exclusive lock on its ``.lock`` file.  A live run holds that lock from the instant
    its folder is made until it is published or removed, so a live run's folder is never
    touched, whatever its age.  A dead run's lock was released by the kernel with the
    process.  A folder without a ``.lock`` (killed between ``mkdir`` and the lock, or
    made by an older wmrctl) gets one created here and locked, which also stops a run
    that is just starting in it (it then retries under another name).  The age of a
    folder is never looked at.
    """
    removed = []
    for p in sorted(Path(results_dir).glob(TMP_PREFIX + "*")):
        try:
            if p.is_symlink() or not p.is_dir():
                continue
        except OSError:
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


def _new_tmp(results_dir: Path, name: str) -> tuple[Path, int]:
    for _ in range(100):
        tmp = results_dir / f"{TMP_PREFIX}{name}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        try:
            tmp.mkdir()
        except FileExistsError:
            continue
        except OSError as exc:
            raise WriteError(tmp, exc.strerror or str(exc), exc.errno) from None
        fd = _take_lock(tmp, create=True)
        if fd is not None:
            return tmp, fd
        # another run's clean-up took the lock in the instant between mkdir and lock; it
        # removes that folder: start again under a new name
    raise WriteError(results_dir, "could not create a locked temporary folder", errno.EAGAIN)


@contextmanager
def staging(results_dir: Path, name: str, stamp: datetime | None = None):
    """Yield a temporary folder; on success rename it to its final, unique name.

    The run holds the folder's lock (see :func:`clean_stale`) until the end.  On any
    exception (including KeyboardInterrupt) the temporary folder is removed and nothing
    with a final name is left behind.  The final path is stored in ``holder["path"]``
    of the yielded ``(tmp, holder)``.
    """
    results_dir = check_writable(Path(results_dir))
    clean_stale(results_dir)
    tmp, fd = _new_tmp(results_dir, name)
    anchor = Anchor(results_dir)     # the directory itself, wherever it goes meanwhile
    holder: dict = {}
    try:
        try:
            yield tmp, holder
            holder["path"] = finalize(tmp, results_dir, name, stamp or datetime.now())
        except BaseException as exc:
            # stopping already: a second Ctrl-C must not cut the clean-up short (dropped)
            with _signals_deferred(drop=isinstance(exc, (KeyboardInterrupt, Terminated))):
                gone = anchor.discard(tmp.name, exc)  # a no-op once the folder is published
            if not gone:
                LEFT.append(tmp)
            if isinstance(exc, OSError) and anchor.moved():
                raise WriteError(results_dir, "it was removed, renamed or replaced while the run was writing into "
                                 "it; nothing was kept", exc.errno, _RD) from None
            raise
    finally:
        os.close(fd)
        anchor.close()


def finalize(tmp: Path, results_dir: Path, name: str, stamp: datetime) -> Path:
    """Publish ``tmp`` under ``<stamp>-<name>[-N]``: sync its files, then one atomic
    no-replace rename onto the first name that does not exist (``-2``, ``-3``, ... for
    runs of the same second).  SIGINT and SIGTERM are deferred from just before the
    rename until the folder is recorded in :data:`PUBLISHED`, so a signal in that
    instant is reported as arriving after the folder was kept."""
    try:
        sync_tree(tmp)
    except OSError as exc:
        raise WriteError(tmp, f"cannot flush the results to the disk: {exc.strerror or exc}", exc.errno) from None
    base = f"{stamp.strftime('%Y%m%d-%H%M%S')}-{name}"
    for n in range(1, 10_000):
        final = results_dir / (base if n == 1 else f"{base}-{n}")
        with _signals_deferred():
            try:
                rename_noreplace(tmp, final)
            except FileExistsError:
                continue
            except OSError as exc:
                raise WriteError(final, exc.strerror or str(exc), exc.errno) from None
            PUBLISHED.append(final)
            try:
                os.unlink(final / LOCK_NAME)  # the lock is only for temporary folders
            except OSError:
                pass
        try:
            fsync_dir(results_dir)
        except OSError:
            pass  # the folder is complete and renamed; only its durability is at stake
        return final
    raise WriteError(results_dir / base, "no free results folder name", errno.EEXIST)
