"""Closed or broken standard streams, and environment variables that would break a library:
neither changes what a command does nor the meaning of its exit code."""
from __future__ import annotations

import os
import sys

from .._fs import LONE_SURROGATE
from .._process import reopen_closed_fds

# matplotlib's own backend names (matplotlib.rcsetup); anything else is looked up there
_MPL_BACKENDS = {
    "agg", "cairo", "pdf", "pgf", "ps", "svg", "template", "gtk3agg", "gtk3cairo", "gtk4agg",
    "gtk4cairo", "macosx", "nbagg", "notebook", "qtagg", "qtcairo", "qt5agg", "qt5cairo", "tkagg",
    "tkcairo", "webagg", "wx", "wxagg", "wxcairo", "inline", "ipympl", "widget",
}


class SafeStream:
    """A text stream that stops writing quietly once its reader has gone (a closed pipe, a
    full device: it becomes a sink, ``/dev/null`` on its fd), and shows a byte of a file
    name that is not UTF-8 as ``\\xNN`` unless the stream passes such bytes through."""

    def __init__(self, stream):
        self._s = stream
        self.dead = False

    def _die(self) -> None:
        self.dead = True
        try:
            fd = self._s.fileno()
            nfd = os.open(os.devnull, os.O_WRONLY)
            os.dup2(nfd, fd)
            os.close(nfd)
        except (OSError, ValueError, AttributeError):
            pass
        try:
            self._s = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115 - lives with the process
        except OSError:
            self._s = None

    def write(self, text: str) -> int:
        if not self.dead and self._s is not None:
            if LONE_SURROGATE.search(text) and getattr(self._s, "errors", None) != "surrogateescape":
                from ..outputs.storage.names import shown   # a file name that is not UTF-8: its bytes as \xNN

                n, text = len(text), shown(text)
            else:
                n = len(text)
            try:
                self._s.write(text)
            except (OSError, ValueError):
                self._die()
            return n
        return len(text)

    def flush(self) -> None:
        if not self.dead and self._s is not None:
            try:
                self._s.flush()
            except (OSError, ValueError):
                self._die()

    def isatty(self) -> bool:
        try:
            return not self.dead and self._s is not None and self._s.isatty()
        except (OSError, ValueError):
            return False

    def __getattr__(self, name):  # encoding, fileno, buffer, ...
        return getattr(self._s, name)


def protect_streams() -> None:
    """Reopen closed fds and wrap ``sys.stdout`` / ``sys.stderr`` in :class:`SafeStream`."""
    reopen_closed_fds()
    for name in ("stdout", "stderr"):
        s = getattr(sys, name)
        if s is not None and not isinstance(s, SafeStream):
            setattr(sys, name, SafeStream(s))


def sane_mplbackend() -> str | None:
    """An ``MPLBACKEND`` that matplotlib would reject makes ``import matplotlib`` itself
    fail; wmrctl only writes figures to files (with Agg), so such a value is dropped,
    with one line saying so.  Returns that line, or None."""
    value = os.environ.get("MPLBACKEND")
    if value is None or value.lower() in _MPL_BACKENDS:
        return None
    del os.environ["MPLBACKEND"]
    if value.startswith("module://"):
        try:
            from matplotlib import rcsetup

            rcsetup.validate_backend(value)
            os.environ["MPLBACKEND"] = value
            return None
        except (ValueError, ImportError):
            pass
    return (f"warning: MPLBACKEND={value!r} is not a matplotlib backend; ignored "
            "(wmrctl draws its figures into files with Agg)")
