"""PNG files hold exactly the pixels Agg drew: RGB when the figure is opaque (its white
background), RGBA when it is not, at the figures' resolution, the same bytes each time;
SVG and PDF still go through matplotlib."""
import numpy as np
import pytest

pytest.importorskip("matplotlib")
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from PIL import Image  # noqa: E402

from wmrctl.outputs.figures.common import DPI, save  # noqa: E402
from wmrctl.outputs.figures.layouts import new_figure  # noqa: E402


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


def test_opaque_figure_is_written_as_rgb_with_the_drawn_pixels(tmp_path):
    (p,) = save(_figure(), tmp_path / "f", ("png",))
    ref = _agg_pixels(_figure())
    assert (ref[..., 3] == 255).all()          # the figures' background is opaque white
    im = Image.open(p)
    assert im.mode == "RGB" and im.size == (4 * DPI, 3 * DPI)
    np.testing.assert_array_equal(np.asarray(im), ref[..., :3])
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
    import errno
    import os

    from PIL import Image as PILImage

    def full(im, fp, filename):
        fp.write(b"\x89PNG\r\n\x1a\n")        # a start, then the disk is full
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    PILImage.init()
    monkeypatch.setitem(PILImage.SAVE, "PNG", full)
    with pytest.raises(OSError) as exc:
        save(_figure(), tmp_path / "f", ("png",))
    assert exc.value.errno == errno.ENOSPC and exc.value.filename == str(tmp_path / "f.png")
    assert not (tmp_path / "f.png").exists()
