"""The njit wrapper every law compiles with: the one place that imports numba.

Compiled kernels are cached on disk (``cache=True``).  numba invalidates a cached kernel
only when the file of the kernel itself changes, not when a law it calls in another module
does; so the cache directory is keyed by a hash of every compiled module's source, and an
edit anywhere gives a fresh compile.  ``WMRCTL_CACHE_DIR`` (or ``NUMBA_CACHE_DIR``)
overrides the location; ``WMRCTL_NO_CACHE=1`` compiles in memory for each process.

A hostile environment never stops a run: when the cache folder cannot be written
(``HOME`` unset, a read-only home, a user without a home), the kernels are cached in a
private temporary folder (``<tmp>/wmrctl-<uid>``, mode 0700) or, failing that, compiled
without a cache; one line on stderr says which.  A cache folder that fills up while a
kernel is saved (a full disk) costs only the saved copy, with one line.
"""
from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

from .._fs import home_folder, user_folder

_PKG = Path(__file__).resolve().parent.parent  # the wmrctl package


# the engine's modules that hold compiled kernels
KERNEL_MODULES = ("loop.py", "rk4.py", "sampled.py")


def jit_sources() -> list[Path]:
    """Every source file that goes into a compiled kernel: all of ``physics/`` and the
    engine's kernel modules (``engine/loop.py``, ``rk4.py``, ``sampled.py``), sorted."""
    files = sorted((_PKG / "physics").rglob("*.py")) + [_PKG / "engine" / f for f in KERNEL_MODULES]
    return [f for f in files if "__pycache__" not in f.parts]


def source_hash() -> str:
    """sha256 (first 16 hex digits) of the sources that make up the compiled engine."""
    h = hashlib.sha256()
    for p in jit_sources():
        h.update(p.relative_to(_PKG).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    """Where the compiled kernels are cached: ``$WMRCTL_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/wmrctl`` or ``~/.cache/wmrctl``, in a folder named by the sources'
    hash.  Raises ``RuntimeError`` or ``KeyError`` when no home directory can be found."""
    base = os.environ.get("WMRCTL_CACHE_DIR")
    root = Path(base) if base else home_folder("XDG_CACHE_HOME", ".cache") / "wmrctl"
    return root / f"numba-{source_hash()}"


def _choose_cache() -> tuple[Path | None, str | None]:
    """The cache folder to use (None: compile in memory, no cache) and the one line to
    print when it is not the usual one (:func:`wmrctl._fs.user_folder`)."""
    if os.environ.get("WMRCTL_NO_CACHE") == "1":
        return None, None
    given = os.environ.get("NUMBA_CACHE_DIR")
    folder, where = user_folder(Path(given) if given else cache_dir, f"numba-{source_hash()}")
    if where is None:
        return folder, None
    if folder is not None:
        return folder, f"note: kernel cache: {where}; using {folder}"
    os.environ["WMRCTL_NO_CACHE"] = "1"  # worker processes: same choice, no second note
    return None, f"note: kernel cache: {where}, nor is a private temporary folder; compiling without a cache"


_OURS, _NOTE = _choose_cache()
CACHING = _OURS is not None
if _OURS is not None:
    os.environ["NUMBA_CACHE_DIR"] = str(_OURS)  # worker processes inherit the choice
if _NOTE is not None:
    try:
        sys.stderr.write(f"wmrctl: {_NOTE}\n")
    except (OSError, ValueError, AttributeError):  # no stderr at all: stay quiet
        pass

import numba  # noqa: E402
import numba.extending  # noqa: E402

if _OURS is not None:
    # numba reads NUMBA_CACHE_DIR once, at its own import; if something imported it
    # before wmrctl, set the location directly (it is read when each cache is created)
    numba.config.CACHE_DIR = str(_OURS)

from numba.core import event as _event  # noqa: E402

from . import compiling  # noqa: E402


class _Announce(_event.Listener):
    """numba's compile events (fired only when a function is compiled, not when it is
    loaded from the cache) of wmrctl's own functions: the line before the first, the
    count after each (:mod:`wmrctl.physics.compiling`)."""

    def __init__(self):
        self.n = 0

    @staticmethod
    def _ours(event) -> bool:
        func = getattr(event.data.get("dispatcher"), "py_func", None)
        return (getattr(func, "__module__", None) or "").split(".")[0] == __name__.split(".")[0]

    def on_start(self, event):
        if self._ours(event):
            compiling.started(str(_OURS) if _OURS is not None else None)

    def on_end(self, event):
        if self._ours(event):
            self.n += 1
            compiling.compiled(self.n)


_event.register("numba:compile", _Announce())

import llvmlite.binding as _llvm  # noqa: E402

# numba compiles every function on its own and leaves LLVM to inline calls between them,
# at LLVM's default threshold (225): the closed loop, the NNDSC law and the two networks
# stayed real calls, each passing its arrays as exploded structs, about 10 % of a run.
# A high threshold inlines the whole right-hand side into the RK4 kernel (14.0 ms instead
# of 15.6 ms for the 20-s benchmark case, about 1 s more on the first compile).  It is an
# LLVM option of the process, so it also applies to other numba code compiled after
# wmrctl is imported; it changes what is inlined, never an arithmetic result.
INLINE_THRESHOLD = 10_000
_llvm.set_option("wmrctl", f"-inline-threshold={INLINE_THRESHOLD}")


def njit(*args, **kwargs):
    """numba.njit with NumPy's error model: a division by zero gives inf or NaN (which the
    divergence check catches) instead of a Python exception, so no zero test is compiled
    into every division of the laws."""
    kwargs.setdefault("error_model", "numpy")
    if not CACHING:
        kwargs["cache"] = False  # numba would else fall back to __pycache__, not keyed by source
    return numba.njit(*args, **kwargs)


def _borrow_typer(typingctx, arr):
    from llvmlite import ir

    def codegen(context, builder, sig, args):
        # an array is (meminfo, parent, nitems, itemsize, data, shape, strides): the same
        # with no meminfo and no parent, so that nothing derived from it counts references
        value = args[0]
        for field in (0, 1):
            value = builder.insert_value(value, ir.Constant(value.type.elements[field], None), field)
        return value

    return arr(arr), codegen


borrow = numba.extending.intrinsic(_borrow_typer)
borrow.__doc__ = """``borrow(a)``, in compiled code: the array ``a`` itself, not reference counted.
For the kernels' arrays, which the caller owns for the whole call: numba otherwise counts
references to each array (atomic operations) wherever a law receives it, which cost the
kernels about a third of their time."""


def by_code(laws: dict, nargs: int, default=None):
    """A function ``call(code, a0, ..., a{nargs-1})`` that runs ``laws[code](a0, ...)``.  In
    compiled code called with ``code`` a constant of the kernel (a literal argument), only
    that law is compiled into it: one kernel per controller, none of the others' code.
    ``laws`` is read when a kernel is compiled, so laws added to it later are found; a
    code it does not hold runs ``default``."""
    from numba import types
    from numba.extending import overload

    names = ", ".join(f"a{i}" for i in range(nargs))
    ns = {"laws": laws, "types": types, "default": default, "__name__": __name__}
    exec(f"def call(code, {names}):\n    return laws.get(int(code), default)({names})\n"  # noqa: S102 (fixed text)
         f"def typer(code, {names}):\n"
         f"    if not isinstance(code, types.IntegerLiteral):\n        return None\n"
         f"    law = laws.get(code.literal_value, default)\n"
         f"    def impl(code, {names}):\n        return law({names})\n    return impl\n", ns)
    overload(ns["call"], prefer_literal=True)(ns["typer"])
    return ns["call"]


__all__ = ["njit", "borrow", "by_code", "cache_dir", "source_hash", "jit_sources"]
