r"""Text drawn from cached glyph bitmaps: the same pixels, rendered once per process.

Since matplotlib 3.11 the Agg renderer draws text glyph by glyph: for each glyph it sets
a FreeType transform (the rotation, and the pen position in 1/64 pixel), renders the
glyph to a bitmap and composites it.  A figure's tick labels, titles and axis labels
repeat the same few glyphs at the same sizes, and each figure has a new renderer that
renders them again (``python bench/bench_plots.py`` prints what the set of
``configs/example.yaml`` costs to draw with these caches and without).  Here each rendered
bitmap is kept, for the process, by what FreeType's result depends on: the font file and
face, the size and resolution, the glyph, the rotation matrix, the fractional part of the
pen position (in 1/64 pixel), the hinting flags and the antialiasing.  The whole-pixel
part of the position only moves the bitmap (FreeType applies the transform after hinting
and rasterizes on a 1/64-pixel grid), so the bitmap is drawn at the same place with the
same pixels: the files are the same bytes as matplotlib's own drawing
(``tests/test_glyphcache.py`` compares them).

The layout of a plain string (which glyphs, where) and its size are kept too, by the
string, the font files its properties resolve to, the size, the resolution, the hinting
flags and the kerning factor.  A layout holds the process's ``FT2Font`` objects, which must
not cross a ``fork`` (see :mod:`.mathcache`), so a forked child drops the layouts; the
bitmaps and sizes are plain data and are kept, so a sibling forked from the warm leader
starts with the leader's glyphs.  So are a font's line metrics (ascent, descent, line
gap), which every text's layout reads from the font's tables unless the renderer gives
them.

Where the renderer has no glyph-by-glyph drawing (matplotlib before 3.11), nothing is
changed.
"""
from __future__ import annotations

import math
import os
from types import MethodType

import numpy as np
from matplotlib import font_manager, rcParams
from matplotlib.backends.backend_agg import RendererAgg, get_hinting_flag
from matplotlib.ft2font import FT2Font

# (only the drawing processes import this module: common.share_mathtext imports it)

_BITMAPS: dict = {}          # glyph key -> (bitmap, left, top) rendered at the fractional pen offset, or
                             # (bytes, rows, cols, left, top) as the text store keeps it until first used
_LAYOUTS: dict = {}          # (text, font files, size, dpi, flags, ...) -> glyph tuples (with FT2Font objects)
_EXTENTS: dict = {}          # (text, font files, size, dpi, flags, kerning) -> (width, height, descent)
_HEIGHTS: dict = {}          # (font files, size, dpi, flags, kerning) -> (ascent, descent, line gap)
_FONT_KEYS: dict = {}        # (font properties, dpi, font settings) -> that key of theirs
LIMIT = 100_000              # entries per cache; a full cache starts again (a long sweep draws many figures)


def _forget_fonts() -> None:
    """In a forked child: drop the layouts (they hold the parent's ``FT2Font`` objects)."""
    _LAYOUTS.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_fonts)


def clear() -> None:
    """Empty every cache of this process."""
    _BITMAPS.clear()
    _LAYOUTS.clear()
    _EXTENTS.clear()
    _HEIGHTS.clear()
    _FONT_KEYS.clear()


def stats() -> dict:
    """How many bitmaps, layouts and text sizes this process holds."""
    return {"bitmaps": len(_BITMAPS), "layouts": len(_LAYOUTS), "extents": len(_EXTENTS), "heights": len(_HEIGHTS)}


def _put(cache: dict, key, value):
    if len(cache) >= LIMIT:
        cache.clear()
    cache[key] = value
    return value


_FONT_RC = ("font.family", "font.sans-serif", "font.serif", "font.monospace", "font.cursive", "font.fantasy",
            "text.kerning_factor", "text.hinting")


def _frozen(v):
    return tuple(v) if isinstance(v, list) else v


def _font_key(prop, dpi):
    """What a plain-text layout depends on besides the text: the font files the
    properties resolve to now (through rcParams' font lists and the font manager's
    fonts), the size, the resolution, the hinting flags and the kerning factor.  The
    files are looked up once per properties and settings."""
    fm = font_manager.fontManager
    memo = (prop.copy(), dpi, tuple(_frozen(rcParams[k]) for k in _FONT_RC), id(fm), len(fm.ttflist))
    key = _FONT_KEYS.get(memo)
    if key is None:
        key = _put(_FONT_KEYS, memo, (tuple(fm._find_fonts_by_props(prop)), prop.get_size_in_points(), dpi,
                                      get_hinting_flag(), rcParams["text.kerning_factor"]))
    return key


def _draw_glyphs(self, gc, x, y, angle, glyphs, boxes):
    """:meth:`RendererAgg._draw_text_glyphs_and_boxes` with each glyph's bitmap cached."""
    from matplotlib.ft2font import RenderMode     # matplotlib 3.10 and later

    cos = math.cos(math.radians(angle))
    sin = math.sin(math.radians(angle))
    flags = get_hinting_flag()
    flag_bits = getattr(flags, "value", flags)     # the key holds plain numbers (the text store keeps keys as they are)
    aa = bool(gc.get_antialiased())
    mode = RenderMode.NORMAL if aa else RenderMode.MONO
    height, ih = self.height, int(self.height)
    shape = None
    for font, size, glyph_index, slant, extend, dx, dy in glyphs:  # dy is upwards
        if shape is None or shape[0] != (slant, extend):
            m = (0x10000 * np.array([[cos, -sin], [sin, cos]]) @ [[extend, extend * slant], [0, 1]]).round().astype(int)
            shape = ((slant, extend), m, m.tobytes())
        px = round(0x40 * (x + dx * cos - dy * sin))               # the pen, in 1/64 pixel
        py = round(0x40 * (height - y + dx * sin + dy * cos))      # FreeType's y is upwards
        key = (font.fname, font.face_index, size, self.dpi, glyph_index, shape[2], px & 63, py & 63, flag_bits, aa)
        hit = _BITMAPS.get(key)
        if hit is not None and len(hit) == 5:     # as the text store keeps it: made an array on first use
            raw, rows, cols, left, top = hit
            hit = _BITMAPS[key] = (np.frombuffer(bytearray(raw), np.uint8).reshape(rows, cols), left, top)
        if hit is None:                # rendered at the fractional offset; whole pixels move it
            font.set_size(size, self.dpi)
            font._set_transform(shape[1], [px & 63, py & 63])
            bitmap = font._render_glyph(glyph_index, flags, mode)
            buffer = bitmap.buffer
            if not aa:
                buffer *= 0xff
            hit = _put(_BITMAPS, key, (buffer, bitmap.left, bitmap.top))
        buffer, left, top = hit
        # draw_text_image's y is downwards & the bitmap bottom side
        self._renderer.draw_text_image(buffer, left + (px >> 6), ih - (top + (py >> 6)) + buffer.shape[0], 0, gc)
    if boxes:                          # mathtext's rules (fraction bars, overlines): as matplotlib draws them
        RendererAgg._draw_text_glyphs_and_boxes(self, gc, x, y, angle, (), boxes)


def _draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):
    """:meth:`RendererAgg.draw_text` with each string's layout cached."""
    if ismath:
        return self.draw_mathtext(gc, x, y, s, prop, angle)
    features = mtext.get_fontfeatures() if mtext is not None else None
    language = mtext.get_language() if mtext is not None else None
    key = (s, _font_key(prop, self.dpi), features, language)
    try:
        glyphs = _LAYOUTS.get(key)
    except TypeError:                  # a language given as a list: not a key; laid out each time
        key, glyphs = None, None
    if glyphs is None:
        font = self._prepare_font(prop)
        size = prop.get_size_in_points()
        glyphs = tuple((item.ft_object, size, item.glyph_index, 0, 1, item.x, item.y)
                       for item in font._layout(s, flags=get_hinting_flag(), features=features, language=language))
        if key is not None:
            _put(_LAYOUTS, key, glyphs)
    _draw_glyphs(self, gc, x, y, angle, glyphs, ())


def _extent(self, s, prop, ismath):
    """:meth:`RendererAgg.get_text_width_height_descent`, cached for plain text."""
    if ismath is not False:
        return RendererAgg.get_text_width_height_descent(self, s, prop, ismath)
    key = (s, _font_key(prop, self.dpi))
    hit = _EXTENTS.get(key)
    if hit is None:
        hit = _put(_EXTENTS, key, RendererAgg.get_text_width_height_descent(self, s, prop, ismath))
    return hit


def _heights(self, prop):
    """The font's line metrics ``(ascent, descent, line gap)`` in pixels, which
    :meth:`matplotlib.text.Text._get_layout` asks a renderer for when it has this method
    (else it reads them from the font's OS/2 or hhea table, the same way, for every text
    it lays out): read once per font file, size and resolution.  ``(None, None, None)``
    where the font has neither table, as matplotlib then measures the text instead."""
    key = _font_key(prop, self.dpi)
    hit = _HEIGHTS.get(key)
    if hit is None:
        font = font_manager.get_font(font_manager.fontManager._find_fonts_by_props(prop))
        hit = (None, None, None)
        for table_name, gap, ascent, descent in (("OS/2", "sTypoLineGap", "sTypoAscender", "sTypoDescender"),
                                                 ("hhea", "lineGap", "ascent", "descent")):
            table = font.get_sfnt_table(table_name)
            if table is None:
                continue
            scale = 1 / font.get_sfnt_table("head")["unitsPerEm"] * prop.get_size_in_points() * self.dpi / 72
            hit = (table[ascent] * scale, -table[descent] * scale, table[gap] * scale)
            break
        _put(_HEIGHTS, key, hit)
    return hit


def supported() -> bool:
    """Whether this matplotlib draws text glyph by glyph (3.11 and later)."""

    return (all(hasattr(RendererAgg, a) for a in ("_draw_text_glyphs_and_boxes", "_prepare_font"))
            and all(hasattr(FT2Font, a) for a in ("_render_glyph", "_set_transform", "_layout"))
            and hasattr(font_manager.fontManager, "_find_fonts_by_props"))


def install(renderer) -> None:
    """Make ``renderer`` (an Agg renderer) draw text through this process's caches; where
    this matplotlib draws text otherwise, leave it as it is."""
    if not supported():
        return
    renderer._draw_text_glyphs_and_boxes = MethodType(_draw_glyphs, renderer)
    renderer.draw_text = MethodType(_draw_text, renderer)
    renderer.get_text_width_height_descent = MethodType(_extent, renderer)
    if not hasattr(RendererAgg, "_get_font_height_metrics"):    # a renderer's own is not replaced
        renderer._get_font_height_metrics = MethodType(_heights, renderer)

