"""The results directory as a run sees it: why its path cannot hold a folder (a parent
that is a dangling link, a link loop, a file, a current folder that was removed), and
its identity while a run writes into it (removed, renamed or replaced meanwhile).

Used by :mod:`wmrctl.outputs.folders` only.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

from ..scenario.guards import blocked_by  # noqa: F401 - re-exported: the part of a path at fault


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
