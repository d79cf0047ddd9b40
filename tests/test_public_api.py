"""wmrctl uses its dependencies through their public names only: no ``from X import _y``,
no ``import X._y``, no ``X._y`` (also ``X.f()._y``) on a name imported from a dependency,
and no underscored keyword (``_nrt=False``) passed to a dependency's callable or to a
wmrctl name (which may forward it: ``physics.jit.njit`` passes its keywords to numba).
A dependency is any top-level module outside wmrctl and the standard library."""
from __future__ import annotations

import ast
import sys
from pathlib import Path


PKG = Path(__file__).resolve().parent.parent / "wmrctl"


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _dependency(top: str) -> bool:
    return top != "wmrctl" and top not in sys.stdlib_module_names


def _root(node):
    """The name an attribute chain, call or subscript starts from (``a`` of ``a.b().c[0]``)."""
    while isinstance(node, (ast.Attribute, ast.Call, ast.Subscript)):
        node = node.func if isinstance(node, ast.Call) else node.value
    return node.id if isinstance(node, ast.Name) else None


def private_uses(source: str, where: str = "<source>") -> list[tuple[str, str]]:
    """``(dependency, "where:line: what")`` for each use of an underscored name of a
    dependency in ``source``."""
    tree = ast.parse(source)
    bound, out = {}, []                 # local name -> the dependency it was imported from

    def flag(top, node, what):
        out.append((top, f"{where}:{node.lineno}: {what}"))

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                top = a.name.split(".")[0]
                if _dependency(top):
                    if any(_private(p) for p in a.name.split(".")):
                        flag(top, node, f"import {a.name}")
                    bound[a.asname or top] = top
        elif isinstance(node, ast.ImportFrom) and (node.level or node.module.split(".")[0] == "wmrctl"):
            for a in node.names:          # wmrctl's own: a wrapper may pass keywords on to a dependency
                bound.setdefault(a.asname or a.name, f"a wmrctl wrapper ({'.' * node.level}{node.module or ''})")
        elif isinstance(node, ast.ImportFrom) and node.module:
            top = node.module.split(".")[0]
            if _dependency(top):
                if any(_private(p) for p in node.module.split(".")):
                    flag(top, node, f"from {node.module} import ...")
                for a in node.names:
                    if _private(a.name):
                        flag(top, node, f"from {node.module} import {a.name}")
                    bound[a.asname or a.name] = top
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _private(node.attr) and bound.get(_root(node.value), " ").isidentifier():
            flag(bound[_root(node.value)], node, f"{_root(node.value)}...{node.attr}")
        elif isinstance(node, ast.Call) and _root(node.func) in bound:
            for kw in node.keywords:
                if kw.arg and _private(kw.arg):
                    flag(bound[_root(node.func)], node, f"{_root(node.func)}(..., {kw.arg}=...)")
    return out


def _all_uses() -> list[tuple[str, str]]:
    out = []
    for f in sorted(PKG.rglob("*.py")):
        out += private_uses(f.read_text(encoding="utf-8"), str(f.relative_to(PKG.parent)))
    return out


def test_the_check_finds_planted_private_uses():
    planted = """
import numpy as np
import matplotlib._api
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.font_manager import _get_font
from numba import njit
from .jit import jit
from . import app

@njit(cache=True, _nrt=False)
def f(x):
    return x

@jit(_nrt=False)
def h(x):
    return app._stopped(x)

def g(canvas):
    RendererAgg._draw_text_glyphs_and_boxes = None
    return np.core._multiarray_umath, canvas._renderer, RendererAgg.draw_text(1).__class__
"""
    got = sorted(w.split(": ", 1)[1] for _, w in private_uses(planted))
    assert got == ["RendererAgg..._draw_text_glyphs_and_boxes", "from matplotlib.font_manager import _get_font",
                   "import matplotlib._api", "jit(..., _nrt=...)", "njit(..., _nrt=...)", "np..._multiarray_umath"]
    # canvas._renderer is on an object whose type the check cannot see; __class__ is public;
    # app._stopped is wmrctl's own


def test_no_private_matplotlib_name():
    assert [w for dep, w in _all_uses() if dep == "matplotlib"] == []


def test_no_private_name_of_any_dependency():
    assert [w for _, w in _all_uses()] == []
