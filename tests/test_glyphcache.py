"""Text drawn from cached glyph bitmaps must be matplotlib's own pixels.

The reference in every test is matplotlib's stock Agg renderer (``glyphcache.install``
made a no-op), drawing the same figure in the same process: the cached drawing must give
the same bytes, whatever the text's sub-pixel position, rotation, antialiasing, mathtext
rules or font settings, and across a ``fork`` (a drawing sibling inherits the bitmaps,
not the fonts).  Each test fails when the cache key drops what it tests.
"""
from __future__ import annotations

import dataclasses
import hashlib
import os
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from wmrctl.outputs import figures as F  # noqa: E402
from wmrctl.outputs.figures import glyphcache  # noqa: E402

pytestmark = pytest.mark.skipif(not glyphcache.supported(), reason="this matplotlib does not draw glyph by glyph")


def _pixels(fig) -> np.ndarray:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from wmrctl.outputs.figures.common import share_mathtext

    canvas = FigureCanvasAgg(fig)
    share_mathtext(canvas)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba()).copy()


def _stock(monkeypatch, make):
    """The pixels of ``make()`` drawn by matplotlib's own renderer."""
    with monkeypatch.context() as m:
        m.setattr(glyphcache, "install", lambda renderer: None)
        return _pixels(make())


def _texts(fig_kw=None, **text_kw):
    """A figure with one string at many sub-pixel positions and four angles, a
    mathtext label with a fraction bar (drawn as a box) and an accent."""
    from matplotlib.figure import Figure

    def make():
        fig = Figure(figsize=(4, 3), dpi=150, **(fig_kw or {}))
        for k in range(16):                       # 1/16 of a pixel apart, in x and in y
            fig.text(0.05 + k * (1 / 16) / 600, 0.05 + k * 0.055 + k * (1 / 16) / 450, "-0.25 Ag",
                     fontsize=7 + k % 3, **text_kw)
        for k, angle in enumerate((0, 30, 90, 271)):
            fig.text(0.6, 0.15 + 0.2 * k, "tilt 12.5", rotation=angle, **text_kw)
        fig.text(0.35, 0.5, r"$\frac{\hat k}{\varphi_d} - \overline{d}$", fontsize=11, **text_kw)
        return fig
    return make


@pytest.mark.parametrize("kw", [{}, {"antialiased": False}, {"fontfamily": "monospace"}, {"fontweight": "bold"}],
                         ids=["plain", "not-antialiased", "monospace", "bold"])
def test_text_at_any_sub_pixel_position_is_matplotlibs_own(monkeypatch, kw):
    make = _texts(**kw)
    want = _stock(monkeypatch, make)
    glyphcache.clear()
    first = _pixels(make())          # every glyph rendered and kept
    again = _pixels(make())          # every glyph from the cache
    assert (first == want).all() and (again == want).all()
    assert glyphcache.stats()["bitmaps"] > 0


def test_one_glyph_is_kept_once_per_fractional_position(monkeypatch):
    """Sixteen '5's 1/16 pixel apart: 16 bitmaps, one per fractional pen position (in
    1/64 pixel, 4 apart), and matplotlib's pixels for each."""
    from matplotlib.figure import Figure

    def make():
        fig = Figure(figsize=(4, 3), dpi=150)                      # 600 pixels wide
        for k in range(16):
            fig.text(0.1 + 0.05 * k + k * (1 / 16) / 600, 0.5, "5", fontsize=8)
        return fig

    want = _stock(monkeypatch, make)
    glyphcache.clear()
    assert (_pixels(make()) == want).all()
    fives = [k for k in glyphcache._BITMAPS if k[2] == 8.0]
    assert len({k[4] for k in fives}) == 1                         # one glyph
    assert len({k[6] for k in fives}) == 16 and len({k[7] for k in fives}) == 1


def test_a_font_setting_changed_between_figures_is_drawn_with_the_new_font(monkeypatch):
    """The layout cache is keyed by the font files the properties resolve to now: the
    text's font family stays "sans-serif", but a changed ``font.sans-serif`` list makes it
    another file, whose layouts (glyph indices, advances) must not be the old font's."""
    import matplotlib

    make = _texts()
    glyphcache.clear()
    _pixels(make())                                   # layouts of the default font kept
    with matplotlib.rc_context({"font.sans-serif": ["DejaVu Serif"]}):
        want = _stock(monkeypatch, make)
        got = _pixels(make())
    assert (got == want).all()
    assert not (got == _pixels(make())).all()         # and that file's figure differs from the default one


def test_a_full_cache_starts_again_and_draws_the_same(monkeypatch):
    make = _texts()
    want = _stock(monkeypatch, make)
    monkeypatch.setattr(glyphcache, "LIMIT", 20)
    glyphcache.clear()
    assert (_pixels(make()) == want).all()
    assert all(0 < n <= 20 for n in glyphcache.stats().values())


def test_where_matplotlib_draws_otherwise_the_renderer_is_left_alone(monkeypatch):
    from matplotlib.backends.backend_agg import RendererAgg

    monkeypatch.setattr(glyphcache, "supported", lambda: False)
    r = RendererAgg(10, 10, 72)
    glyphcache.install(r)
    assert not {"draw_text", "_draw_text_glyphs_and_boxes", "get_text_width_height_descent",
                "_get_font_height_metrics"} & set(vars(r))


@pytest.fixture(scope="module")
def run():
    from wmrctl.engine.runner import run_scenarios
    from wmrctl.experiments.simulate import measure
    from wmrctl.scenario.loader import load
    from wmrctl.scenario.schema import Scenario

    out = run_scenarios([load(Path(__file__).parents[1] / "configs" / "example.yaml", Scenario, None)])[0]
    measure([out])
    return out


def _digests(folder: Path) -> dict:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.glob("*.png"))}


def _draw_set(jobs, folder: Path) -> dict:
    folder.mkdir()
    for j in jobs:
        F.draw_one(dataclasses.replace(j, stem=folder / Path(j.stem).name))
    return _digests(folder)


def test_the_simulate_figures_are_the_bytes_matplotlib_writes(run, tmp_path, monkeypatch):
    jobs = F.standard([run], tmp_path, run.scenario.name)
    with monkeypatch.context() as m:
        m.setattr(glyphcache, "install", lambda renderer: None)
        want = _draw_set(jobs, tmp_path / "stock")
    glyphcache.clear()
    assert _draw_set(jobs, tmp_path / "cold") == want and len(want) == len(jobs)
    assert _draw_set(jobs, tmp_path / "warm") == want


@pytest.mark.skipif(not hasattr(os, "fork"), reason="the drawing workers are forked")
def test_a_forked_child_keeps_the_bitmaps_drops_the_fonts_and_draws_the_same_bytes(run, tmp_path):
    from test_mathcache import _in_child

    jobs = F.standard([run], tmp_path, run.scenario.name)
    glyphcache.clear()
    want = _draw_set(jobs, tmp_path / "parent")
    before = glyphcache.stats()
    assert before["layouts"] > 0

    def child():
        after_fork = glyphcache.stats()
        rendered = []
        from matplotlib.ft2font import FT2Font

        real = FT2Font._render_glyph

        def counting(self, *a, **k):
            rendered.append(1)
            return real(self, *a, **k)

        FT2Font._render_glyph = counting
        try:
            digests = _draw_set(jobs, tmp_path / "child")
        finally:
            FT2Font._render_glyph = real
        return {"after_fork": after_fork, "rendered": len(rendered), "digests": digests}

    out = _in_child(child)
    assert out["after_fork"]["layouts"] == 0                       # the parent's FT2Font objects: dropped
    assert out["after_fork"]["bitmaps"] == before["bitmaps"]       # plain arrays: kept
    assert out["rendered"] == 0                                    # every glyph came from the parent's bitmaps
    assert out["digests"] == want
