"""Where the parts of a file built on a base scenario (a sweep, a tune or falsify search)
were written: its base scenario (read from its own file, or inline) with its lines, and
the lines of a sweep's axes and a search's members, so that an error of the base or of
any job or member names the file, the line and the field."""
from __future__ import annotations

import copy
from pathlib import Path

from . import loader as yamlio
from .detect import detect


def base_data(cfg, path: Path | None) -> tuple[dict, Path | None]:
    """The base scenario as plain data (reading it if ``base`` is a path)."""
    doc = base_document(cfg, path)
    return doc.data, doc.path


def _source(cfg, path: Path | None) -> yamlio.Document:
    return cfg._source if cfg._source is not None else yamlio.Document(path, {})


def in_file(src: yamlio.Document, data, remap: dict[tuple, tuple]) -> yamlio.Document:
    """A document of ``data`` whose paths ``remap`` maps to paths of the sweep (or search),
    and on to the file's (a scenario file swept directly has no `base:` of its own)."""
    out = {}
    for k, t in remap.items():
        prefix, n = src.source(t)
        out[k] = prefix + t[n:]
    return yamlio.Document(src.path, data, src.lines, src.notes, out)


def base_document(cfg, path: Path | None, of: str = "a sweep file") -> yamlio.Document:
    """The base scenario (a copy of its data) with the lines where it was written: its
    own file's, or the sweep file's for an inline base.  A base must be a scenario: a
    sweep or compare file (or an inline base with their keys) is an error at `base:`."""
    src = _source(cfg, path)
    if isinstance(cfg.base, str):
        doc = yamlio.read_base(cfg.base, path, src, of=of)
        return yamlio.Document(doc.path, copy.deepcopy(doc.data), doc.lines, doc.notes)
    if detect(cfg.base) != "scenario":
        at = yamlio.messages.where(path, src.line_of(("base",)))
        raise yamlio.ConfigError(path, [f"{at}: base: an inline {detect(cfg.base)} (it has "
                                        f"{yamlio.KIND_KEYS[detect(cfg.base)]}); the base of {of} must be a scenario"])
    return in_file(src, copy.deepcopy(cfg.base), {(): ("base",)})


def job_context(cfg, path: Path | None) -> tuple[yamlio.Document, dict[str, str], dict[str, tuple]]:
    """``(the sweep's document, origins, paths)``: for each swept key its path in the sweep
    file (``axes.grid.KEY``) and ``file:line: axes.grid.KEY``, where its errors point
    (``--axis KEY`` for an axis given on the command line)."""
    src, a = _source(cfg, path), cfg.axes
    locs = {k: ("axes", "grid", k) for k in a.grid} | {k: ("axes", "zip", k) for k in a.zip}
    locs |= {k: ("axes", "random", "params", k) for k in (a.random.params if a.random else {})}
    for k, loc in locs.items():
        prefix, n = src.source(loc)
        if prefix + loc[n:] not in src.lines:  # given with --axis: no line of a file
            locs[k] = (f"--axis {k}",)
    origins = {k: f"{yamlio.messages.where(path, src.line_of(loc))}: {yamlio.messages.dotted(loc)}" if len(loc) > 1 else loc[0]
               for k, loc in locs.items()}
    return src, origins, locs


def member_document(cfg, path: Path | None, base: dict, data: dict, index: int | None) -> yamlio.Document:
    """A search member's data (``base`` with its ``set``) for its errors: its keys at their lines in the search
    file (``scenarios[i].set.KEY``), the rest where the base was written (inline: its own
    line; a base file: the line of `base:`)."""
    remap = {(): ("base",)}
    for key in cfg.scenarios[index].set if index is not None else ():
        yamlio.map_key(remap, base, key, ("scenarios", index, "set", key))
    return in_file(_source(cfg, path), data, remap)
