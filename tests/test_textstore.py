"""The text store (wmrctl.outputs.figures.textstore): what one command's drawing workers
rendered, read back by the next, must give matplotlib's own bytes without rendering or
parsing again; a changed setting, version or font file must not use it; a torn or
planted file is ignored and runs nothing; two workers' additions are merged.

The reference is matplotlib's stock renderer (``glyphcache.install`` made a no-op)
drawing the same figures in this process.
"""
from __future__ import annotations

import dataclasses
import hashlib
import os
import pickle
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

from wmrctl.outputs import figures as F  # noqa: E402
from wmrctl.outputs.figures import glyphcache, mathcache, textstore  # noqa: E402
from helpers import short_example  # noqa: E402

pytestmark = pytest.mark.skipif(not glyphcache.supported(), reason="this matplotlib does not draw glyph by glyph")
ROOT = Path(__file__).resolve().parent.parent


def _forget() -> None:
    """As a new process starts: no cache, no store."""
    glyphcache.clear()
    mathcache._SHARED.clear()
    textstore._STATE.clear()


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setenv("WMRCTL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("WMRCTL_NO_CACHE", raising=False)
    _forget()
    yield tmp_path / "cache" / "text"
    _forget()


@pytest.fixture(scope="module")
def jobs(tmp_path_factory):
    from wmrctl.engine.runner import run_scenarios
    from wmrctl.experiments.simulate import measure
    from wmrctl.scenario.loader import load
    from wmrctl.scenario.schema import Scenario

    cfg = short_example(tmp_path_factory.mktemp("cfg") / "s.yaml")
    run = run_scenarios([load(cfg, Scenario, None)])[0]
    measure([run])
    return F.standard([run], tmp_path_factory.mktemp("jobs"), run.scenario.name)


def _draw_set(jobs, folder: Path) -> dict:
    folder.mkdir()
    for j in jobs:
        F.draw_one(dataclasses.replace(j, stem=folder / Path(j.stem).name))
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.glob("*.png"))}


class _Counting:
    """Counts FreeType glyph renderings and mathtext parses while it is entered."""

    def __enter__(self):
        from matplotlib.ft2font import FT2Font
        from matplotlib.mathtext import MathTextParser

        self.rendered, self.parsed = [], []
        self._render, self._parse = FT2Font._render_glyph, MathTextParser.parse
        render, parse = self._render, self._parse

        def counting_render(font, *a, **k):
            self.rendered.append(1)
            return render(font, *a, **k)

        def counting_parse(parser, *a, **k):
            self.parsed.append(1)
            return parse(parser, *a, **k)

        FT2Font._render_glyph, MathTextParser.parse = counting_render, counting_parse
        return self

    def __exit__(self, *exc):
        from matplotlib.ft2font import FT2Font
        from matplotlib.mathtext import MathTextParser

        FT2Font._render_glyph, MathTextParser.parse = self._render, self._parse


def test_a_store_read_back_draws_matplotlibs_bytes_without_rendering_or_parsing(store, jobs, tmp_path, monkeypatch):
    with monkeypatch.context() as m:
        m.setattr(glyphcache, "install", lambda renderer: None)
        want = _draw_set(jobs, tmp_path / "stock")
    _forget()
    assert textstore.load() == 0                          # nothing kept yet
    with _Counting() as cold:
        assert _draw_set(jobs, tmp_path / "cold") == want
    assert cold.rendered and cold.parsed
    assert textstore.save()
    assert not textstore.save()                           # nothing new since: no second write
    _forget()                                             # the next command
    assert textstore.load() > len(cold.parsed)
    lazy = sum(len(v) == 5 for v in glyphcache._BITMAPS.values())
    assert lazy > 0.9 * len(glyphcache._BITMAPS)          # loaded as stored: arrays only when first drawn
    with _Counting() as warm:
        assert _draw_set(jobs, tmp_path / "warm") == want
    assert warm.rendered == [] and warm.parsed == []
    assert not textstore.save()


def test_another_setting_or_version_uses_another_file(store, monkeypatch):
    import matplotlib

    base = textstore.identity()
    with matplotlib.rc_context({"text.antialiased": False}):
        assert textstore.identity() != base
    with matplotlib.rc_context({"font.sans-serif": ["DejaVu Serif"]}):
        assert textstore.identity() != base
    with matplotlib.rc_context({"mathtext.fontset": "stix"}):
        assert textstore.identity() != base
    with matplotlib.rc_context({"backend": "svg", "lines.linewidth": 3}):   # no bearing on text
        assert textstore.identity() == base
    monkeypatch.setattr(matplotlib, "__version__", matplotlib.__version__ + ".post1")
    assert textstore.identity() != base


def _text_figure(fname: str | None = None):
    from matplotlib.figure import Figure
    from matplotlib.font_manager import FontProperties

    fig = Figure(figsize=(3, 2), dpi=150)
    fig.text(0.1, 0.5, "0.25 Ag", fontproperties=FontProperties(fname=fname, size=9) if fname else None)
    return fig


def _pixels(fig):
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    glyphcache.install(canvas.get_renderer())
    canvas.draw()
    return np.asarray(canvas.buffer_rgba()).copy()


def test_a_changed_font_file_voids_the_store(store, tmp_path):
    import matplotlib

    font = tmp_path / "Copy.ttf"
    shutil.copy(Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf", font)
    textstore.load()
    _pixels(_text_figure(str(font)))
    assert textstore.save()
    stored = textstore._read(textstore._STATE["path"])
    assert str(font) in stored["fonts"]
    os.utime(font, ns=(1_000_000_000, 1_000_000_000))     # the file changed (as an upgrade replaces it)
    _forget()
    assert textstore.load() == 0


@pytest.mark.parametrize("content", [b"", b"\x80\x05not a pickle", pickle.dumps(["a", "list"]),
                                     pickle.dumps({"format": textstore.FORMAT + 1})], ids=["empty", "torn", "foreign", "newer"])
def test_a_torn_or_foreign_file_is_ignored(store, content):
    textstore.load()
    path = textstore._STATE["path"]
    path.parent.mkdir(parents=True)
    path.write_bytes(content)
    _forget()
    assert textstore.load() == 0 and glyphcache.stats()["bitmaps"] == 0


class _Planted:
    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (Path.touch, (Path(self.marker),))


def test_a_planted_file_runs_nothing(store, tmp_path):
    marker = tmp_path / "ran"
    textstore.load()
    path = textstore._STATE["path"]
    path.parent.mkdir(parents=True)
    path.write_bytes(pickle.dumps({"format": textstore.FORMAT, "fonts": {}, "bitmaps": _Planted(marker)}))
    _forget()
    assert textstore.load() == 0
    assert not marker.exists()


def test_the_next_save_removes_a_killed_writers_file_and_long_unused_stores(store):
    textstore.load()
    path = textstore._STATE["path"]
    path.parent.mkdir(parents=True)
    stale = path.parent / f".{path.name}.99999.tmp"
    stale.write_bytes(b"half a store")
    old, recent = path.parent / "text-0000old.pickle", path.parent / "text-0recent.pickle"
    old.write_bytes(b"")
    recent.write_bytes(b"")
    month = time.time() - (textstore.UNUSED_DAYS + 1) * 86400
    os.utime(old, (month, month))                          # another version's store, unused for a month
    _pixels(_text_figure())
    assert textstore.save()
    assert sorted(p.name for p in path.parent.iterdir()) == sorted([".lock", path.name, recent.name])


def test_two_workers_additions_are_merged(store):
    textstore.load()
    _pixels(_text_figure())
    assert textstore.save()
    first = set(textstore._read(textstore._STATE["path"])["bitmaps"])
    path = textstore._STATE["path"]
    _forget()                         # the other worker: forked before the first saved, so it never read it
    textstore._STATE.update(path=path, sizes=None)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 2), dpi=150)
    fig.text(0.3, 0.3, "xyz", fontsize=13)
    _pixels(fig)
    assert textstore.save()
    merged = set(textstore._read(path)["bitmaps"])
    assert first < merged and len(merged) > len(first)


def test_no_cache_and_an_unwritable_folder_keep_nothing(tmp_path, monkeypatch):
    _forget()
    try:
        monkeypatch.setenv("WMRCTL_NO_CACHE", "1")
        assert textstore.folder() is None and textstore.load() == 0
        _pixels(_text_figure())
        assert not textstore.save()
        monkeypatch.delenv("WMRCTL_NO_CACHE")
        (tmp_path / "file").write_text("")
        monkeypatch.setenv("WMRCTL_CACHE_DIR", str(tmp_path / "file"))  # a file where the folder would go
        _forget()
        textstore.load()
        _pixels(_text_figure())
        assert not textstore.save()
    finally:
        _forget()


@pytest.mark.skipif(not hasattr(os, "fork"), reason="the drawing workers are forked")
def test_a_second_command_draws_the_same_bytes_from_the_store(tmp_path):
    """Two ``simulate`` commands, the first writing the store, the second reading it:
    the same figures, byte for byte (the kernels come from the usual cache)."""
    from wmrctl.physics import jit

    env = {**os.environ, "WMRCTL_CACHE_DIR": str(tmp_path / "cache")}
    if jit.CACHING:
        env["NUMBA_CACHE_DIR"] = os.environ.get("NUMBA_CACHE_DIR", str(jit._OURS))
    cfg = short_example(tmp_path / "s.yaml")
    folders = []
    for k in range(2):
        subprocess.run([sys.executable, "-m", "wmrctl", "simulate", str(cfg), "-o", str(tmp_path / f"r{k}")],
                       env=env, check=True, capture_output=True, cwd=tmp_path)
        folders.append(next((tmp_path / f"r{k}").iterdir()))
        if k == 0:
            assert list((tmp_path / "cache" / "text").glob("text-*.pickle"))
    pngs = sorted(p.name for p in folders[0].glob("*.png"))
    assert len(pngs) >= 6
    for name in pngs:
        assert (folders[0] / name).read_bytes() == (folders[1] / name).read_bytes(), name
