"""The engine's laws run as plain Python, from the same source files.

For debugging a law step by step and for the benchmark's interpreted baseline: the
compiled kernels must give the same numbers (tested, to a floating-point tolerance).
"""
from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from pathlib import Path

_PKG = Path(__file__).resolve().parent.parent  # the wmrctl package
NAME = "wmrctl_interpreted"


def plain_python_engine():
    """The package's source files imported a second time, as the package
    ``wmrctl_interpreted``, with ``njit`` the identity: every law runs as plain Python.
    Returns that copy's ``engine.rk4`` module."""
    if NAME + ".engine.rk4" not in sys.modules:
        spec = importlib.util.spec_from_file_location(NAME, _PKG / "__init__.py",
                                                      submodule_search_locations=[str(_PKG)])
        pkg = importlib.util.module_from_spec(spec)
        sys.modules[NAME] = pkg
        spec.loader.exec_module(pkg)
        importlib.import_module(NAME + ".physics")  # the real physics/__init__.py, no numba in it
        jit = types.ModuleType(NAME + ".physics.jit")
        jit.njit = lambda *a, **k: a[0] if a and callable(a[0]) else (lambda f: f)
        jit.borrow = lambda a: a
        jit.by_code = lambda laws, nargs, default=None: lambda code, *args: laws.get(int(code), default)(*args)
        sys.modules[NAME + ".physics.jit"] = jit
    return importlib.import_module(NAME + ".engine.rk4")
