r"""One mathtext parse cache per drawing process, kept across a ``fork``.

matplotlib's Agg renderer parses each mathtext label (``time $t$ (s)``, ``$\hat k$``) with
its own :class:`matplotlib.mathtext.MathTextParser`, and each figure makes a new renderer,
so every figure parsed the same labels again (pyparsing: about 4 ms a label).  Every
renderer of this process is given one :class:`SharedParser` instead (:func:`share`).

A parsed label (a ``VectorParse``) holds the ``FT2Font`` objects of its glyphs.  Those must
not cross a ``fork``: an ``FT2Font`` reads its file through a descriptor whose offset the
parent and the child share, so two processes drawing at once could read each other's
glyphs (matplotlib drops its own font cache in a forked child for that reason).  A forked
child therefore keeps the parsed layout (boxes, glyph indices, offsets: plain numbers) and
swaps each glyph's font for its own ``get_font`` of the same file, opened in the child, on
first use.  The glyphs are drawn from the same file at the same size, so the pixels are
the same bytes (``tests/test_mathcache.py``).
"""
from __future__ import annotations

import os

_SHARED: list = []          # the process's SharedParser, made on first use
_MATH_RC = ("mathtext.rm", "mathtext.it", "mathtext.bf", "mathtext.bfit", "mathtext.sf", "mathtext.tt",
            "mathtext.cal", "mathtext.fallback", "mathtext.default")


OUTPUTS = {"vector": "path", "raster": "agg"}   # a parser's output type -> the name MathTextParser takes


class SharedParser:
    """A stand-in for the renderer's ``MathTextParser`` with one cache for all: of the
    same output, ``"path"`` (matplotlib 3.11: a ``VectorParse`` of glyphs) or ``"agg"``
    (before: a ``RasterParse`` with the label drawn to an image)."""

    def __init__(self, output: str = "path"):
        from matplotlib.mathtext import MathTextParser

        self.output = output
        self._parser = MathTextParser(output)
        self._fonts = None            # the mathtext.* settings self._parser has parsed under
        self._cache: dict = {}
        self._foreign: set = set()     # keys whose layouts hold a parent process's fonts
        self._own_fonts: dict = {}
        self._pid = os.getpid()

    def parse(self, s, dpi=72, prop=None, *, antialiased=None):
        """As :meth:`matplotlib.mathtext.MathTextParser.parse` (same arguments, same
        result), cached by everything the result depends on: the text, the dpi, a copy of
        the font properties (with their math font set), antialiasing, the hinting flag and
        the ``mathtext.*`` fonts of the moment."""
        from matplotlib import rcParams
        from matplotlib.backends.backend_agg import get_hinting_flag

        if self._pid != os.getpid():
            self._adopt()
        aa = rcParams["text.antialiased"] if antialiased is None else antialiased
        fonts = tuple(str(rcParams.get(k)) for k in _MATH_RC)   # the fonts of a "custom" set, the fallback
        key = (s, dpi, prop.copy() if prop is not None else None, aa, get_hinting_flag(), fonts)
        hit = self._cache.get(key)
        if hit is not None and key in self._foreign:
            hit = self._own(key, hit)
        if hit is None:
            if fonts != self._fonts:   # matplotlib's own cache in a parser is keyed without them: a new parser
                from matplotlib.mathtext import MathTextParser

                self._parser, self._fonts = MathTextParser(self.output), fonts
            hit = self._cache[key] = self._parser.parse(s, dpi, prop, antialiased=antialiased)
        return hit

    def _adopt(self) -> None:
        """In a forked child: its own parser (matplotlib's cache of the parent's would hand
        back the parent's fonts); every cached layout is marked as holding the parent's
        fonts, swapped for the child's own when it is first used (:meth:`_own`): a child
        opens only the fonts of the labels it draws."""
        from matplotlib.mathtext import MathTextParser

        self._parser = MathTextParser(self.output)
        self._pid = os.getpid()
        self._own_fonts = {}
        self._foreign = {k for k, parsed in self._cache.items() if hasattr(parsed, "glyphs")}   # a RasterParse: pixels, no fonts

    def _own(self, key, parsed):
        """``parsed`` with each glyph's font swapped for this process's ``get_font`` of the
        same file; None (parsed again) when a font cannot be swapped."""
        from matplotlib.font_manager import get_font

        self._foreign.discard(key)
        fonts = self._own_fonts

        def own(font):
            name = font.fname
            if name not in fonts:
                fonts[name] = get_font(name)
            return fonts[name]

        try:
            mine = parsed._replace(glyphs=[(own(font), *rest) for font, *rest in parsed.glyphs])
        except (AttributeError, TypeError, ValueError, OSError):
            del self._cache[key]
            return None
        self._cache[key] = mine
        return mine


def share(renderer) -> None:
    """Give ``renderer`` (an Agg renderer) this process's :class:`SharedParser`, when it
    parses to the same output as the renderer's own parser (else it keeps its own)."""
    own = getattr(renderer, "mathtext_parser", None)
    output = OUTPUTS.get(getattr(own, "_output_type", None))   # unknown: the renderer keeps its own
    if isinstance(own, SharedParser) or output is None:
        return
    if not _SHARED:
        _SHARED.append(SharedParser(output))
    if _SHARED[0].output == output:
        renderer.mathtext_parser = _SHARED[0]
