"""PNG files hold exactly the pixels Agg drew (read back with Pillow, an independent
decoder): RGB when the figure is opaque (its white background), RGBA when it is not, at
the figures' resolution, the same bytes each time; SVG and PDF still go through matplotlib."""
import numpy as np
import pytest

pytest.importorskip("matplotlib")
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from PIL import Image  # noqa: E402

from wmrctl.outputs.report.figures.pool import save  # noqa: E402
from wmrctl.outputs.report.figures.style import DPI  # noqa: E402
from wmrctl.outputs.report.figures.layout import new_figure  # noqa: E402


def _figure(facecolor=None):
    fig, axes = new_figure(4, 3, 1, 1)
    if facecolor is not None:
        fig.set_facecolor(facecolor)
    t = np.linspace(0, 2, 200)
    axes[0, 0].plot(t, np.sin(3 * t), lw=1.5)
    axes[0, 0].set(xlabel=r"time $t$ (s)", ylabel=r"$\varphi$ (rad)")
    return fig


def _agg_pixels(fig):
    c = FigureCanvasAgg(fig)
    c.draw()
    return np.asarray(c.buffer_rgba()).copy()


def test_opaque_figure_is_written_with_the_drawn_pixels(tmp_path):
    (p,) = save(_figure(), tmp_path / "f", ("png",))
    ref = _agg_pixels(_figure())
    assert (ref[..., 3] == 255).all()          # the figures' background is opaque white
    im = Image.open(p)
    assert im.mode == "RGBA" and im.size == (4 * DPI, 3 * DPI)   # RGBA, as matplotlib's own PNG files
    np.testing.assert_array_equal(np.asarray(im), ref)
    assert im.info["dpi"] == pytest.approx((DPI, DPI), abs=0.05)   # pHYs stores pixels per metre
    assert not any(k in im.info for k in ("Software", "Creation Time"))


def test_transparent_figure_keeps_its_alpha(tmp_path):
    (p,) = save(_figure((1, 1, 1, 0.5)), tmp_path / "f", ("png",))
    ref = _agg_pixels(_figure((1, 1, 1, 0.5)))
    im = Image.open(p)
    assert im.mode == "RGBA"
    np.testing.assert_array_equal(np.asarray(im), ref)


def test_same_bytes_each_time_and_every_format(tmp_path):
    a = save(_figure(), tmp_path / "a", ("png", "svg", "pdf"))
    b = save(_figure(), tmp_path / "b", ("png", "svg", "pdf"))
    assert [p.suffix for p in a] == [".png", ".svg", ".pdf"]
    for x, y in zip(a, b):
        assert x.read_bytes() == y.read_bytes(), x.name
    assert a[1].read_text().lstrip().startswith("<?xml") and a[2].read_bytes().startswith(b"%PDF")


def test_a_full_disk_names_the_png_and_leaves_no_partial_file(monkeypatch, tmp_path):
    import builtins
    import errno
    import os

    real_open = builtins.open

    class Full:
        def __init__(self, f):
            self.f = f

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.f.close()

        def write(self, data):
            self.f.write(data[:8])           # a start, then the disk is full
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def opener(path, mode="r", *a, **k):
        f = real_open(path, mode, *a, **k)
        return Full(f) if str(path).endswith(".png") and "w" in mode else f

    monkeypatch.setattr(builtins, "open", opener)
    with pytest.raises(OSError) as exc:
        save(_figure(), tmp_path / "f", ("png",))
    assert exc.value.errno == errno.ENOSPC and exc.value.filename == str(tmp_path / "f.png")
    assert not (tmp_path / "f.png").exists()


@pytest.mark.parametrize("shape", [(1, 1), (1, 7), (5, 1), (37, 23)])
@pytest.mark.parametrize("alpha", [False, True])
def test_png_encoder_round_trips_random_pixels(shape, alpha):
    """Random bytes (no structure for a filter to exploit, every value 0..255, rows that
    wrap modulo 256 under the Up filter) decode, through Pillow's independent decoder, to
    exactly the image given, alpha channel and all."""
    import io

    from wmrctl.outputs.report.figures import png

    rng = np.random.default_rng(len(shape) + shape[0] * 31 + shape[1])
    a = rng.integers(0, 256, size=(*shape, 4), dtype=np.uint8)
    if not alpha:
        a[..., 3] = 255
    else:
        a[0, 0, 3] = 254
    data = png.encode(a, DPI)
    Image.open(io.BytesIO(data)).verify()     # CRCs and the zlib stream check out
    im = Image.open(io.BytesIO(data))
    assert im.size == (shape[1], shape[0]) and im.mode == "RGBA"
    np.testing.assert_array_equal(np.asarray(im), a)


def test_png_encoder_gives_a_drawn_figures_pixels():
    """A drawn figure decodes, through Pillow, to its own pixels."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from wmrctl.outputs.report.figures import png

    canvas = FigureCanvasAgg(_figure())
    canvas.draw()
    px = np.asarray(canvas.buffer_rgba())
    data = png.encode(px, DPI)
    np.testing.assert_array_equal(np.asarray(Image.open(io.BytesIO(data))), px)


def test_png_encoder_refuses_what_is_not_rgba8():
    from wmrctl.outputs.report.figures import png

    with pytest.raises(ValueError, match="uint8"):
        png.encode(np.zeros((4, 4, 3), np.uint8), DPI)
    with pytest.raises(ValueError, match="uint8"):
        png.encode(np.zeros((4, 4, 4), np.float64), DPI)
