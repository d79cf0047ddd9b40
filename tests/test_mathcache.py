"""The one mathtext parse cache of a drawing process, and what a forked sibling inherits.

A figure-drawing sibling is forked from the leader after the leader has parsed labels.
It must (1) not parse them again, (2) draw every glyph with fonts it opened itself (an
``FT2Font`` of the parent reads through a file offset both processes share), and (3)
write the same bytes as a process that parsed everything itself.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import dataclasses

import pytest

pytest.importorskip("matplotlib")
pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="the drawing workers are forked")

from wmrctl.outputs import figures as F  # noqa: E402
from wmrctl.outputs.figures import mathcache  # noqa: E402


def _in_child(fn):
    """Run ``fn()`` in a forked child; return what it returned (JSON through a pipe)."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:                                   # pragma: no cover - the child
        os.close(r)
        code = 0
        try:
            out = json.dumps({"ok": fn()})
        except BaseException as exc:  # noqa: BLE001
            out, code = json.dumps({"error": repr(exc)}), 1
        os.write(w, out.encode())
        os._exit(code)
    os.close(w)
    with os.fdopen(r) as f:
        data = json.loads(f.read())
    os.waitpid(pid, 0)
    assert "error" not in data, data.get("error")
    return data["ok"]


def _digests(folder: Path) -> dict:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.glob("*.png"))}


@pytest.fixture(scope="module")
def run():
    from wmrctl.engine.runner import run_scenarios
    from wmrctl.experiments.simulate import measure
    from wmrctl.scenario.loader import load
    from wmrctl.scenario.schema import Scenario

    out = run_scenarios([load(Path(__file__).parents[1] / "configs" / "example.yaml", Scenario, None)])[0]
    measure([out])
    return out


@pytest.fixture()
def drawn(run, tmp_path):
    """The simulate figure set of one run, drawn here (which fills this process's cache)."""
    jobs = F.standard([run], tmp_path / "parent", run.scenario.name)
    (tmp_path / "parent").mkdir()
    for j in jobs:
        F.draw_one(j)
    assert mathcache._SHARED and mathcache._SHARED[0]._cache, "drawing the set parsed no mathtext"
    return jobs, tmp_path


def test_a_label_is_parsed_once_per_process_and_keyed_by_its_font(drawn):
    from matplotlib.font_manager import FontProperties

    shared = mathcache._SHARED[0]
    a = shared.parse(r"$\hat k$ (N m/V)", 150, FontProperties(size=10))
    assert shared.parse(r"$\hat k$ (N m/V)", 150, FontProperties(size=10)) is a
    bigger = shared.parse(r"$\hat k$ (N m/V)", 150, FontProperties(size=20))
    assert bigger is not a and bigger.width > 1.8 * a.width   # twice the size: twice as wide (rounding aside)


def test_a_changed_custom_math_font_is_parsed_again(drawn):
    """With ``mathtext.fontset: custom`` the glyphs' fonts come from ``mathtext.rm`` and
    friends, which the font properties do not carry: the cache key must."""
    import matplotlib
    from matplotlib.font_manager import FontProperties

    shared, widths = mathcache._SHARED[0], []
    for face in ("DejaVu Sans", "DejaVu Serif"):
        with matplotlib.rc_context({"mathtext.fontset": "custom", "mathtext.rm": face, "mathtext.it": f"{face}:italic"}):
            parsed = shared.parse("$x + y = 2$", 150, FontProperties(size=10))
            want = type(shared._parser)(shared.output).parse("$x + y = 2$", 150, FontProperties(size=10))
            assert parsed.width == want.width            # what matplotlib's own parser gives under these settings
            widths.append(parsed.width)
    assert widths[0] != widths[1]                        # the two faces are laid out differently


def test_a_forked_child_parses_nothing_again_and_draws_the_same_bytes(drawn):
    jobs, tmp = drawn
    parent = _digests(tmp / "parent")

    def child():
        shared = mathcache._SHARED[0]
        calls = []
        real = type(shared._parser).parse

        def counting(self, *a, **k):
            calls.append(a[0])
            return real(self, *a, **k)

        type(shared._parser).parse = counting
        try:
            (tmp / "child").mkdir()
            for j in jobs:
                F.draw_one(dataclasses.replace(j, stem=tmp / "child" / Path(j.stem).name))
        finally:
            type(shared._parser).parse = real
        return {"parsed_again": calls, "digests": _digests(tmp / "child")}

    out = _in_child(child)
    assert out["parsed_again"] == []
    assert out["digests"] == parent and len(parent) == len(jobs)


def test_a_forked_child_draws_with_fonts_it_opened_itself_when_first_used(drawn):
    if mathcache._SHARED[0].output != "path":
        pytest.skip("this matplotlib (before 3.11) parses mathtext for Agg to pixels: no fonts to adopt")
    parent_fonts = {id(font) for parsed in mathcache._SHARED[0]._cache.values() for font, *_ in parsed.glyphs}
    assert parent_fonts

    def child():
        from matplotlib.font_manager import get_font

        shared = mathcache._SHARED[0]
        keys = list(shared._cache)
        shared.parse(keys[0][0], keys[0][1], keys[0][2], antialiased=keys[0][3])   # first use in the child: adopt
        untouched = sum(k in shared._foreign for k in keys[1:])                   # swapped only when used
        got = [shared.parse(k[0], k[1], k[2], antialiased=k[3]) for k in keys]
        fonts = [font for parsed in got for font, *_ in parsed.glyphs]
        return {"keys": len(keys), "untouched": untouched, "n": len(fonts),
                "parents": sum(id(f) in parent_fonts for f in fonts),
                "not_own": sum(f is not get_font(f.fname) for f in fonts)}

    out = _in_child(child)
    assert out["keys"] > 1 and out["untouched"] == out["keys"] - 1
    assert out["n"] > 0 and out["parents"] == 0 and out["not_own"] == 0
