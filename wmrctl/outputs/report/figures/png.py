r"""PNG files from an Agg buffer.

Pillow's PNG encoder tries four row filters on every row and keeps the best (its
adaptive filter choice, which cannot be switched off); on this project's figures that
choice takes most of its time.  Here every row gets filter 2 ("Up", the byte above
subtracted), done for the whole image at once with numpy on the RGBA buffer as Agg
draws it (dropping the alpha channel first was a strided copy that cost as much as the
filter and the compression together), then zlib at its fastest level, 1.  The file is a plain PNG (PNG specification,
2nd ed., sections 5, 9 and 11): IHDR (RGBA, 8 bits per sample, as matplotlib's own PNG
files), pHYs with the resolution, one IDAT, IEND; no text chunk, so the bytes repeat run
to run.
"""
from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
UP = 2           # filter type 2: Up
RGBA = 6         # colour type 6: red, green, blue, alpha


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode(rgba: np.ndarray, dpi: float) -> bytes:
    r"""PNG bytes of an ``(h, w, 4)`` uint8 image: colour type 6 (RGBA), 8 bits per
    sample; every row filtered with Up,
    :math:`\mathrm{Up}(x) = \mathrm{Raw}(x) - \mathrm{Prior}(x) \bmod 256` (the first row
    has a prior row of zeros, so it is stored as it is)."""
    a = np.asarray(rgba)
    if a.ndim != 3 or a.shape[2] != 4 or a.dtype != np.uint8:
        raise ValueError(f"an (h, w, 4) uint8 image is needed, not {a.dtype} {a.shape}")
    h, w, _ = a.shape
    px = np.ascontiguousarray(a).reshape(h, w * 4)     # Agg's buffer is contiguous already: no copy
    rows = np.empty((h, 1 + w * 4), np.uint8)
    rows[:, 0] = UP
    if h:
        rows[0, 1:] = px[0]
        np.subtract(px[1:], px[:-1], out=rows[1:, 1:])     # uint8 arithmetic wraps modulo 256
    ppm = int(dpi / 0.0254 + 0.5)                        # pHYs: pixels per metre
    return b"".join((
        SIGNATURE,
        _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, RGBA, 0, 0, 0)),
        _chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1)),
        _chunk(b"IDAT", zlib.compress(rows, 1)),
        _chunk(b"IEND", b""),
    ))


def write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path``; on an error (a full disk) remove what was written and
    re-raise it with the file's name."""
    try:
        with open(path, "wb") as f:
            f.write(data)
    except OSError as exc:
        try:
            os.unlink(path)
        except OSError:
            pass
        if not exc.filename:
            exc.filename = str(path)
        raise
