"""The signal handlers :func:`~wmrctl.cli.app.guarded` installs: a signal becomes an
exception in the main thread, and one that lands where an exception cannot propagate (a
ctypes callback, ``sys.unraisablehook``) is sent again a moment later.
"""
from __future__ import annotations

import os
import signal
import sys

from .._process import SIGNALS, Terminated


def _on_signal(signum, frame):  # pragma: no cover - exercised in subprocess tests
    SIGNALS.append(signum)
    if _in_unraisable_hook(frame):  # raised here, it would be lost too: "Exception ignored in sys.unraisablehook"
        _send_again(signum)
        return
    raise KeyboardInterrupt() if signum == signal.SIGINT else Terminated()


def _send_again(signum: int) -> None:
    import threading

    threading.Timer(0.01, os.kill, (os.getpid(), signum)).start()


def _in_unraisable_hook(frame) -> bool:
    """Whether ``frame`` runs inside ``sys.unraisablehook`` (an exception raised there is printed and dropped)."""
    hooks = {_ON_UNRAISABLE, getattr(sys.unraisablehook, "__code__", None)}
    while frame is not None:
        if frame.f_code in hooks:
            return True
        frame = frame.f_back
    return False


def _unraisable(hook):
    """A ``sys.unraisablehook`` that does not let a signal's exception be lost.

    A signal's Python handler runs at the next bytecode of the main thread, which may be
    inside a ctypes callback (numba's compiler is called back from LLVM through
    llvmlite).  An exception raised there cannot propagate: Python prints "Exception
    ignored" and the run would go on as if nothing happened.  This hook sends the same
    signal again instead (quietly), from another thread a moment later, until its exception
    lands where it can propagate (the handler sends it again if it lands in this hook)."""

    def on_unraisable(u):
        if isinstance(u.exc_value, (Terminated, KeyboardInterrupt)):
            _send_again((SIGNALS[-1] if SIGNALS else signal.SIGTERM) if isinstance(u.exc_value, Terminated) else signal.SIGINT)
        else:
            hook(u)

    return on_unraisable


_ON_UNRAISABLE = _unraisable(None).__code__
