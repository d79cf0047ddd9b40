"""The base scenario of a sweep or search (inline or its own file), and where its parts, a
sweep's axes and a search's members were written, for the errors of its jobs and members."""
from __future__ import annotations

import copy
from pathlib import Path

from . import loader, messages
from .document import ConfigError, Document
from .overrides import map_key, override, parse_value, refuse_misplaced, refuse_overwritten, set_dotted


def base_data(cfg, path: Path | None) -> tuple[dict, Path | None]:
    """The base scenario as plain data (reading it if ``base`` is a path)."""
    doc = base_document(cfg, path)
    return doc.data, doc.path


def _source(cfg, path: Path | None) -> Document:
    return cfg._source if cfg._source is not None else Document(path, {})


def options(doc: Document) -> dict[tuple, tuple]:
    """The paths of ``doc`` that command-line options set (``--set KEY``)."""
    return {k: t for k, t in doc.remap.items() if t and isinstance(t[0], str) and t[0].startswith("--")}


def base_document(cfg, path: Path | None, of: str = "a sweep file", head: str = "") -> Document:
    """A copy of the base scenario with the lines where it was written, then its ``--set``
    overrides (``cfg._base_set``), each mapped to its option (``--set HEAD.KEY``)."""
    src = _source(cfg, path)
    if isinstance(cfg.base, str):
        got = loader.read_base(cfg.base, path, src, of=of)
        doc = Document(got.path, copy.deepcopy(got.data), got.lines, got.notes)
    else:
        loader.not_a_base(cfg.base, path, f"{messages.where(path, src.line_of(('base',)))}: base", None, of)
        doc = src.within(copy.deepcopy(cfg.base), {(): ("base",)})
    return override(doc, getattr(cfg, "_base_set", None), head=head)


def set_base(cfg, path: Path | None, overrides: list[str]):
    """A sweep with ``--set`` overrides of its base scenario, kept as ``_base_set`` (applied by
    :func:`base_document`); a key of the sweep file or a list of values is refused, saying
    what to write instead."""
    ax = cfg.axes
    axes = [(f"the axis {k}", [k], f"change the axis with --axis {k}=VALUES, or leave out the --set") for k in [*ax.grid, *ax.zip]]
    axes += [(f"the random axis {k}", [k], "change its distribution in the sweep file (axes.random.params)")
             for k in (ax.random.params if ax.random else ())]
    for a in overrides:
        refuse_misplaced(a, type(cfg), "sweep", "base")
        set_dotted({}, a)  # key=value, with its errors
        key, _, text = (x.strip() for x in a.partition("="))
        try:
            value = parse_value(text) if text else None
        except Exception:  # noqa: BLE001 - set_dotted above reported a bad value
            value = None
        if text.startswith(("linspace(", "range(")) or (
                isinstance(value, list) and value and all(isinstance(v, (int, float, str)) for v in value)):
            raise ConfigError(None, [f"--set {a!r}: --set sets one value of the base scenario; "
                                            f"to sweep over these values use --axis {a}"])
        refuse_overwritten(f"--set {key}", key, [*axes, ("the sweep", ["name"], "every job is named after the sweep (its name, "
                                                       "then the job), so the base's name is never used")])
    out = cfg.model_copy()
    out._base_set = list(getattr(cfg, "_base_set", None) or []) + list(overrides)
    base = base_document(out, path).data  # a key into a list that is not there, a value that is not a section: now
    _type_axis(ax, base, overrides)
    return out


def _type_axis(ax, base: dict, overrides: list[str]) -> None:
    """A ``--set controller.FIELD`` that an axis ``controller.type`` would keep from the other
    types' jobs (:func:`sweep.apply`): an error naming the one-value axis that reaches them all."""
    from .axes import parse_values
    from .compare import CONTROLLER_TYPES, has_field

    spec = ax.grid.get("controller.type", ax.zip.get("controller.type"))
    if spec is None:
        return
    ctrl = base.get("controller") if isinstance(base.get("controller"), dict) else {}
    own = ctrl.get("type", "nndsc")
    others = [t for t in dict.fromkeys(parse_values(spec, "controller.type")) if t != own and t in CONTROLLER_TYPES]
    for a in overrides:
        key, _, raw = (x.strip() for x in a.partition("="))
        field = key.split(".")[1:] if key.startswith("controller.") else []
        missed = [t for t in others if field and has_field(t, field)
                  and not field[0] == "k_projection"]  # kept for every type that has it (sweep.apply)
        if missed:
            raise ConfigError(None, [
                f"--set {key}: the axis controller.type starts {', '.join(missed)} from {'its' if len(missed) == 1 else 'their'} "
                f"own gains (only jobs of the base's type, {own}, keep its controller block), so this --set would reach the "
                f"{own} jobs only; to set it in every job give a one-value axis: --axis {key}=[{raw or 'VALUE'}]"])


def job_context(cfg, path: Path | None, opts: dict[tuple, tuple] | None = None
                ) -> tuple[Document, dict[str, str], dict[str, tuple], dict[tuple, tuple]]:
    """``(the sweep's document, origins, paths, options)``: each swept key's path in the file
    (or ``--axis KEY``) and ``file:line: axes.grid.KEY``; the paths ``--set`` options set."""
    src, a = _source(cfg, path), cfg.axes
    locs = {k: ("axes", "grid", k) for k in a.grid} | {k: ("axes", "zip", k) for k in a.zip}
    locs |= {k: ("axes", "random", "params", k) for k in (a.random.params if a.random else {})}
    for k, loc in locs.items():
        prefix, n = src.source(loc)
        if prefix + loc[n:] not in src.lines:  # given with --axis: no line of a file
            locs[k] = (f"--axis {k}",)
    origins = {k: f"{messages.where(path, src.line_of(loc))}: {messages.dotted(loc)}" if len(loc) > 1 else loc[0]
               for k, loc in locs.items()}
    return src, origins, locs, dict(opts or {})


def member_document(cfg, path: Path | None, base: dict, data: dict, index: int | None,
                    opts: dict[tuple, tuple] | None = None) -> Document:
    """A search member's data (``base`` with its ``set``) for its errors: its keys at
    ``scenarios[i].set.KEY``, the options' paths at the options, the rest at the base."""
    remap = {(): ("base",)} | dict(opts or {})
    for key in cfg.scenarios[index].set if index is not None else ():
        map_key(remap, base, key, ("scenarios", index, "set", key))
    return _source(cfg, path).within(data, remap)
