r"""The drawing workers' text caches, kept on disk from one command to the next.

A drawing worker renders each glyph, lays out each string and parses each mathtext label
once per process (:mod:`.glyphcache`, :mod:`.mathcache`); a new command starts them
empty, and filling them again was a quarter to a third of a worker's CPU time for the simulate
figures of a scenario drawn before (``python bench/bench_plots.py`` prints both).  The
same figures, or a scenario with a gain changed, draw mostly the same text at the same
places, so the leader loads what earlier commands kept (:func:`load`, before it forks its
siblings, who inherit it) and each worker adds what it rendered anew (:func:`save`,
after it has answered a batch).

What is kept is plain data: the glyph bitmaps (bytes) with their keys, the text sizes,
the fonts' line metrics, and the parsed mathtext layouts with each glyph's font named by
its file (reopened by :func:`matplotlib.font_manager.get_font` on load).  The file is
read with an unpickler that refuses every class, so a planted file cannot run code.

When it is used: the file's name is a digest of this store's format, matplotlib's and
FreeType's versions and every ``font.*``, ``text.*`` and ``mathtext.*`` rcParam at the
leader's start, so another version or a changed text setting (a ``matplotlibrc``) uses
another file; and the device, inode, size and
modification time of every font file the entries came from are stored and checked, the
whole file being ignored when one differs.  A bitmap is FreeType's rendering of one glyph of one
font file at one size, position fraction and transform, so within those bounds a loaded
entry is the bytes a fresh rendering gives (``tests/test_textstore.py``).

Where: ``$WMRCTL_CACHE_DIR/text``, else ``$XDG_CACHE_HOME/wmrctl/text`` or
``~/.cache/wmrctl/text``; ``WMRCTL_NO_CACHE=1`` keeps nothing.  A folder that cannot be
written, a file that cannot be read: the figures are drawn without the store, as before.
Another version's or setting's store not written for 30 days is removed by the next save.
"""
from __future__ import annotations

import hashlib
import io
import os
import pickle
import time
from pathlib import Path

from . import glyphcache, mathcache

FORMAT = 2
MAX_BITMAPS = 10_000          # kept on disk at most (the newest): a full store, about 1.4 MB, reads in 10-25 ms
MAX_OTHER = 20_000            # text sizes, line metrics, mathtext layouts, each
UNUSED_DAYS = 30              # another store not written for this long is removed by the next save
_STATE: dict = {}             # the file this process uses, and the cache sizes it last loaded or saved


def folder() -> Path | None:
    """The store's folder (see the module's text); None when caching is off or there is
    no home directory."""
    if os.environ.get("WMRCTL_NO_CACHE") == "1":
        return None
    base = os.environ.get("WMRCTL_CACHE_DIR")
    if base:
        return Path(base) / "text"
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg and os.path.isabs(xdg):
        return Path(xdg) / "wmrctl" / "text"
    try:
        return Path.home() / ".cache" / "wmrctl" / "text"
    except (RuntimeError, KeyError):
        return None


TEXT_RC = ("font.", "text.", "mathtext.")     # the rcParams that bear on drawing text


def identity() -> str:
    """A digest of what every entry depends on besides its own key: this format,
    matplotlib's and FreeType's versions, and every ``font.*``, ``text.*`` and
    ``mathtext.*`` rcParam of now (the backend's name and the like do not count)."""
    import matplotlib
    from matplotlib import ft2font

    h = hashlib.sha256(f"{FORMAT} {matplotlib.__version__} {ft2font.__freetype_version__}".encode())
    for k in sorted(matplotlib.rcParams):
        if k.startswith(TEXT_RC):
            h.update(f"{k}={matplotlib.rcParams[k]!r};".encode())
    return h.hexdigest()[:20]


class _PlainData(pickle.Unpickler):
    """Builds dicts, tuples, lists, numbers, strings and bytes only."""

    def find_class(self, module, name):
        raise pickle.UnpicklingError(f"the text store holds plain data only, not {module}.{name}")


_FONTPATH = "\0FontPath"       # marks a matplotlib FontPath (a path and a face index) in a key
_FLAGS = "\0LoadFlags"         # marks FreeType load flags (matplotlib.ft2font.LoadFlags), the hinting
_PLAIN = (str, bytes, int, float, bool, type(None))


def _enc(v):
    """``v`` as plain data: numpy scalars as Python numbers, a ``FontPath`` (whose hash
    is not its string's) and load flags as marked tuples, containers element by element;
    ``TypeError`` for anything else (that entry is not kept)."""
    import enum

    import numpy as np
    from matplotlib import font_manager

    if isinstance(v, getattr(font_manager, "FontPath", ())):
        return (_FONTPATH, str(v), v.face_index)
    if isinstance(v, enum.Enum):
        if type(v).__name__ != "LoadFlags" or type(v).__module__ != "matplotlib.ft2font":
            raise TypeError(f"not kept: {v!r}")
        return (_FLAGS, v.value)
    if isinstance(v, tuple):
        return tuple(_enc(x) for x in v)
    if isinstance(v, list):
        return [_enc(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, _PLAIN):
        return v
    raise TypeError(f"not kept: {type(v).__name__}")


def _dec(v):
    """The inverse of :func:`_enc`."""
    if isinstance(v, tuple):
        if len(v) == 3 and v[0] == _FONTPATH:
            from matplotlib.font_manager import FontPath

            return FontPath(v[1], v[2])
        if len(v) == 2 and v[0] == _FLAGS:
            from matplotlib.ft2font import LoadFlags

            return LoadFlags(v[1])
        return tuple(_dec(x) for x in v)
    if isinstance(v, list):
        return [_dec(x) for x in v]
    return v


def _kept(cache: dict, value=lambda v: v) -> dict:
    """The entries of ``cache`` as plain data, each key checked to come back equal."""
    out = {}
    for k, v in cache.items():
        try:
            plain = _enc(k)
            if _dec(plain) == k:
                out[plain] = value(v)
        except TypeError:
            continue
    return out


def _font_stat(fname: str):
    """What says a font file is the one an entry was rendered from: its device, inode,
    size and modification time (a reinstall or an upgrade writes a new file)."""
    st = os.stat(fname)
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)


def _prop_state(prop) -> tuple:
    """The attributes of ``prop`` in their order (its hash is of their values in order)."""
    return tuple((k, _enc(v)) for k, v in vars(prop).items())


def _prop(state: tuple):
    from matplotlib.font_manager import FontProperties

    prop = FontProperties.__new__(FontProperties)
    prop.__dict__.update(dict(_dec(state)))
    return prop


def _snapshot() -> dict:
    """This process's text caches as plain data (entries that cannot be, are left out)."""
    bitmaps = {}
    for k, v in glyphcache._BITMAPS.items():     # keys of plain numbers, bytes and strings: kept as they are
        if len(v) == 5:                          # loaded from the store and not used since
            bitmaps[k] = v
        elif all(type(x) in _PLAIN for x in k) and v[0].ndim == 2 and str(v[0].dtype) == "uint8":
            bitmaps[k] = (v[0].tobytes(), *v[0].shape, _enc(v[1]), _enc(v[2]))
    extents = _kept(glyphcache._EXTENTS, _enc)
    heights = _kept(glyphcache._HEIGHTS, _enc)
    math = {}
    parser = mathcache._SHARED[0] if mathcache._SHARED else None
    if parser is not None and parser.output == "path":
        for (s, dpi, prop, *rest), parsed in parser._cache.items():
            if prop is None or not hasattr(parsed, "glyphs"):
                continue
            try:
                state = _prop_state(prop)
                key = _enc((s, dpi, state, *rest))
                if _prop(state) != prop or _dec(key)[3:] != tuple(rest):
                    continue
                glyphs = tuple((str(font.fname), *_enc(tuple(g))) for font, *g in parsed.glyphs)
                math[key] = (*_enc((parsed.width, parsed.height, parsed.depth)), glyphs,
                             _enc(tuple(map(tuple, parsed.rects))))
            except TypeError:
                continue
    fonts = {k[0] for k in bitmaps} | {g[0] for v in math.values() for g in v[3]}
    fonts |= {f[1] for (_, key) in extents for f in key[0]} | {f[1] for key in heights for f in key[0]}
    return {"bitmaps": bitmaps, "extents": extents, "heights": heights, "math": math,
            "fonts": {f: _font_stat(f) for f in fonts if isinstance(f, str) and os.path.isfile(f)}}


def _sizes() -> tuple:
    parser = mathcache._SHARED[0] if mathcache._SHARED else None
    return (len(glyphcache._BITMAPS), len(glyphcache._EXTENTS), len(glyphcache._HEIGHTS),
            len(parser._cache) if parser is not None else 0)


def _read(path: Path) -> dict | None:
    """The store at ``path`` if it is whole and its fonts are unchanged, else None."""
    try:
        data = _PlainData(io.BytesIO(path.read_bytes())).load()
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            return None
        for fname, stat in data["fonts"].items():
            if _font_stat(fname) != tuple(stat):
                return None
        return data
    except Exception:  # noqa: BLE001 - a torn, foreign or stale file: drawn without it
        return None


def load() -> int:
    """Add the stored entries to this process's text caches; return how many.  Called
    by the drawing leader after matplotlib is warm, before its siblings are forked.  The
    bitmaps go in as stored (their keys are plain data), each made an array when first
    drawn: loading costs no more than reading the file."""
    where = folder()
    if where is None or not glyphcache.supported():
        return 0
    path = where / f"text-{identity()}.pickle"
    _STATE["path"] = path
    data = _read(path)
    n = 0
    if data is not None:
        live = dict(glyphcache._BITMAPS)       # the warm-up's own: kept over the stored ones
        glyphcache._BITMAPS.update(data["bitmaps"])   # made arrays on first use (glyphcache._draw_glyphs)
        glyphcache._BITMAPS.update(live)
        for mine, stored in ((glyphcache._EXTENTS, data["extents"]), (glyphcache._HEIGHTS, data["heights"])):
            for k, v in stored.items():
                mine.setdefault(_dec(k), _dec(v))
        n = len(data["bitmaps"]) + len(data["extents"]) + len(data["heights"]) + _load_math(data["math"])
    _STATE["sizes"] = _sizes()
    return n


def _load_math(math: dict) -> int:
    from matplotlib.font_manager import get_font
    from matplotlib.mathtext import VectorParse

    if not mathcache._SHARED:
        mathcache._SHARED.append(mathcache.SharedParser("path"))
    parser = mathcache._SHARED[0]
    if parser.output != "path":
        return 0
    fonts: dict = {}

    def own(fname):
        if fname not in fonts:
            fonts[fname] = get_font(fname)
        return fonts[fname]

    for key, (width, height, depth, glyphs, rects) in math.items():
        s, dpi, state, *rest = _dec(key)
        try:
            glyphs = [(own(g[0]), *g[1:]) for g in glyphs]
        except (OSError, RuntimeError):
            continue
        parser._cache.setdefault((s, dpi, _prop(state), *rest), VectorParse(width, height, depth, glyphs, [tuple(r) for r in rects]))
    return len(math)


def _newest(d: dict, n: int) -> dict:
    return d if len(d) <= n else dict(list(d.items())[-n:])


def save() -> bool:
    """Merge what this process rendered anew into the store (nothing to do when its
    caches are as loaded); return whether a file was written.  Each worker calls it after
    answering a batch; a lock keeps two workers' merges apart, and the file is replaced
    whole (a reader sees the old one or the new one)."""
    path = _STATE.get("path")
    if path is None or _sizes() == _STATE.get("sizes"):
        return False
    try:
        import fcntl

        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path.parent / ".lock", "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            for stale in path.parent.glob(".text-*.tmp"):   # a writer killed mid-write (only writers hold the lock)
                stale.unlink(missing_ok=True)
            for other in path.parent.glob("text-*.pickle"):  # another version's or setting's, unused for long
                if other != path and other.stat().st_mtime < time.time() - UNUSED_DAYS * 86400:
                    other.unlink(missing_ok=True)
            mine = _snapshot()
            old = _read(path) or {}
            data = {"format": FORMAT, "fonts": {**old.get("fonts", {}), **mine["fonts"]}}
            for part, cap in (("bitmaps", MAX_BITMAPS), ("extents", MAX_OTHER), ("heights", MAX_OTHER), ("math", MAX_OTHER)):
                data[part] = _newest({**old.get(part, {}), **mine[part]}, cap)
            tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
            try:
                tmp.write_bytes(pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL))
                os.replace(tmp, path)
            finally:
                tmp.unlink(missing_ok=True)
    except (OSError, ImportError):   # a read-only or full disk, no fcntl: drawn without the store next time
        return False
    _STATE["sizes"] = _sizes()
    return True
