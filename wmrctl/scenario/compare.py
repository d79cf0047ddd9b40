"""Compare files: one scenario under several controllers and plant variants.

The controller block of one run is built, later entries winning field by field: the
defaults of its type (the paper's gains (49), (50)); the base scenario's ``controller``
block if its ``type`` is that controller (without ``type``: for every controller that has
the field); ``gains[<type>]``; the command line's overrides (:func:`apply_overrides`).
``variants`` apply dotted overrides (the paper's 5.2 plant scalings) to every controller.
"""
from __future__ import annotations

import copy
import typing
from pathlib import Path
from typing import Any, ClassVar, Optional

from pydantic import BaseModel, Field, PrivateAttr, ValidationError, model_validator

from . import messages
from .document import ConfigError, Document
from .controllers import CONTROLLER_MODELS, CONTROLLER_TYPES
from .schema import Expect, Scenario
from .strict import NAME_RE, Strict
from .overrides import map_key, refuse_misplaced, refuse_overwritten, set_dotted, set_path


class Variant(Strict):
    """A plant or scenario variant: dotted overrides applied to the base scenario."""

    label: str = Field(description="Label of the variant in tables and legends.")
    set: dict[str, Any] = Field(default_factory=dict, description="dotted.key: value overrides, e.g. plant.k_scale: 2.")


class CompareConfig(Strict):
    """Several controllers (and variants) on one scenario."""

    HOLDS: ClassVar[dict] = {"scenario": Scenario}  # for the messages: the fields under `scenario:`

    name: str = Field("compare", description="Name of the results folder.")
    description: str = Field("", description="Free text.")
    scenario: dict[str, Any] = Field(default_factory=dict, description=(
        "Base scenario (same format as a scenario file). Its controller block applies to the controller of its type; "
        "without a type, to every compared controller that has the field."))
    controllers: list[str] = Field(default_factory=lambda: ["dsc", "nndsc", "nndsc-obs"], description="Controllers to run, by id (dsc, nndsc, pid, ...).")
    gains: dict[str, dict[str, Any]] = Field(default_factory=dict, description=(
        "Per-controller overrides of the controller block, keyed by controller type (nested fields such as observer.c2 merge field by field)."))
    variants: list[Variant] = Field(default_factory=list, description="Variants run for every controller; none means the base scenario only.")
    figures: list[str] = Field(default_factory=lambda: ["standard"], description="Figure sets: standard, velocity_error_variants.")
    expect: Optional[Expect] = Field(None, description="Expected metrics for `wmrctl check` (run labels as in metrics.csv).")
    _source: Any = PrivateAttr(None)  # the loader's Document: the lines of the file, for the runs' errors
    _overrides: dict = PrivateAttr(default_factory=dict)  # ("scenario",) | ("gains", type) -> {data path: ("--set KEY",)}

    @model_validator(mode="after")
    def _check(self):
        if not NAME_RE.match(self.name):
            raise ValueError(f"name {self.name!r} must be letters, digits, '.', '_' or '-'")
        for c in self.controllers:
            if c not in CONTROLLER_TYPES:
                raise ValueError(f"unknown controller {c!r}; choose from {', '.join(CONTROLLER_TYPES)}")
        for c in self.gains:
            if c not in CONTROLLER_TYPES:
                raise ValueError(f"gains for unknown controller {c!r}")
        if not self.controllers:
            raise ValueError("controllers: give at least one controller to compare")
        dup = sorted({c for c in self.controllers if self.controllers.count(c) > 1})
        if dup:
            raise ValueError(f"controllers: {', '.join(dup)} listed more than once")
        import re

        # run files are named after the label: two labels of one file name would overwrite each other
        slugs: dict[str, str] = {}
        for v in self.variants:
            key = re.sub(r"[^A-Za-z0-9._-]+", "_", v.label).strip("_")
            if key in slugs:
                raise ValueError(f"variant labels {slugs[key]!r} and {v.label!r} name the same files ({key!r}); "
                                 "make them differ in letters or digits")
            slugs[key] = v.label
        return self


# --- controller fields --------------------------------------------------------------


def _field_names(ctype: str) -> list[str]:
    """The dotted fields of controller type ``ctype`` (``k1``, ``observer.c2``), its ``type`` aside."""
    def walk(model, prefix):
        for name, f in model.model_fields.items():
            sub = [m for m in (f.annotation, *typing.get_args(f.annotation)) if isinstance(m, type) and issubclass(m, BaseModel)]
            yield from [prefix + name] * (name != "type") + (list(walk(sub[0], f"{prefix}{name}.")) if sub else [])
    return list(walk(CONTROLLER_MODELS[ctype], ""))


def has_field(ctype: str, path: list[str]) -> bool:
    """Whether controller type ``ctype`` has the (dotted) field ``path``, e.g. ``["observer", "c2"]``."""
    return ".".join(path) in _field_names(ctype)


def _no_such_field(origin: str, field: str, ctrls: list[str]) -> str:
    others = [c for c in CONTROLLER_TYPES if c not in ctrls and has_field(c, field.split("."))]
    msg = f"{origin}: none of the compared controllers ({', '.join(ctrls)}) has the field {field}"
    if others:
        return msg + f"; {', '.join(others)} {'has' if len(others) == 1 else 'have'} it"
    nested = sorted({n for c in CONTROLLER_TYPES for n in _field_names(c) if n.endswith("." + field)})
    if nested:
        owners = [c for c in CONTROLLER_TYPES if has_field(c, nested[0].split("."))]
        return msg + f"; did you mean {nested[0]} ({', '.join(owners)})?"
    names = sorted({n for c in ctrls for n in _field_names(c)})
    guess = messages.close(field, names)
    return msg + (f"; did you mean {guess}?" if guess else "")


def _merge(dst: dict, src: dict) -> dict:
    """Merge ``src`` into ``dst`` field by field (nested sections too); return ``dst``."""
    for k, v in src.items():
        if isinstance(v, dict) and isinstance(dst.get(k), dict):
            _merge(dst[k], v)
        else:
            dst[k] = copy.deepcopy(v)
    return dst


def apply_overrides(cfg: CompareConfig, overrides: list[str] | None, strict: bool = True
                    ) -> tuple[CompareConfig, dict[str, list[str]]]:
    r"""Apply ``--set`` overrides to a compare; return the new config and, per override, the
    controllers it applied to (``["scenario"]`` for a scenario field).

    ``controller.FIELD=V`` goes to ``gains`` of every compared controller that has ``FIELD``,
    ``<type>.FIELD=V`` to that controller's, anything else to the base scenario.  With
    ``strict`` (not in ``reproduce``) an override that no compared controller takes is a
    :class:`ConfigError`; a field the named type lacks, or one a variant sets, always is.
    """
    scenario = copy.deepcopy(cfg.scenario)
    gains = copy.deepcopy(cfg.gains)
    ctrls = list(cfg.controllers)
    applied: dict[str, list[str]] = {}
    set_by: dict[tuple, str] = {}
    variants = [(f"variant {v.label!r}", list(v.set), "change it in the compare file") for v in cfg.variants]
    for a in overrides or []:
        refuse_misplaced(a, CompareConfig, "compare", "scenario")  # a key of the compare file (scenario.K, gains.T.K, variants, ...)
        holder: dict = {}
        set_dotted(holder, a)  # parses key=value, with its errors
        key = a.partition("=")[0].strip()
        parts = key.split(".")
        value: Any = holder
        for p in parts:
            value = value[p]
        head, rest = parts[0], parts[1:]
        origin = f"--set {key}"
        if head == "controller" or head in CONTROLLER_TYPES:
            if not rest:
                raise ConfigError(None, [f"{origin}: give a field, e.g. {head}.k1=8"])
            field = ".".join(rest)
            if head == "controller" and rest[0] == "type":
                raise ConfigError(None, [f"{origin}: compare chooses its controllers by name "
                                                f"(wmrctl compare dsc nndsc ... or `controllers:`), not by controller.type"])
            if head == "controller":
                targets = [c for c in ctrls if has_field(c, rest)]
                if not targets:
                    if strict or not any(has_field(c, rest) for c in CONTROLLER_TYPES):
                        raise ConfigError(None, [_no_such_field(origin, field, ctrls)])
            else:
                if not has_field(head, rest):
                    guess = messages.close(field, _field_names(head))
                    raise ConfigError(None, [f"{origin}: controller {head} has no field {field}"
                                                    + (f"; did you mean {head}.{guess}?" if guess else "")])
                targets = [head] if head in ctrls else []
                if not targets and strict:
                    raise ConfigError(None, [f"{origin}: {head} is not among the compared controllers ({', '.join(ctrls)})"])
            if targets:
                refuse_overwritten(origin, f"controller.{field}", variants)
            for c in targets:
                block = gains.setdefault(c, {})
                map_key(set_by.setdefault(("gains", c), {}), block, field, (origin,))
                set_path(block, field, copy.deepcopy(value), origin=origin)
            applied[a] = targets
        else:
            refuse_overwritten(origin, key, variants, value)   # dropped there: in both modes
            map_key(set_by.setdefault(("scenario",), {}), scenario, key, (origin,))
            set_path(scenario, key, value, origin=origin)
            applied[a] = ["scenario"]
    out = cfg.model_copy(update={"scenario": scenario, "gains": gains})
    out._overrides = {k: {**cfg._overrides.get(k, {}), **v} for k, v in {**cfg._overrides, **set_by}.items()}
    return out, applied


def controller_block(cfg: CompareConfig, c: str, path: Path | None = None) -> dict:
    """The controller block of controller ``c`` before variants (see the module docstring)."""
    base = cfg.scenario.get("controller")
    base = base if isinstance(base, dict) else {}
    if "type" in base:
        block = copy.deepcopy(base) if base.get("type") == c else {}
    else:
        block = {}
        for k, v in base.items():
            if has_field(c, [k]):
                block[k] = copy.deepcopy(v)
            elif not any(has_field(x, [k]) for x in cfg.controllers):
                at = _file_document(cfg, path, {"controller": base}, {(): ("scenario",)})
                where = f"{messages.where(path, at.line_of(('controller', k)))}: {messages.shown(at, ('controller', k))}"
                raise ConfigError(path, [_no_such_field(where, k, list(cfg.controllers))])
    _merge(block, cfg.gains.get(c, {}))
    block["type"] = c
    return block


def scenarios(cfg: CompareConfig, path: Path | None = None, controllers: Optional[list[str]] = None) -> tuple[list[Scenario], list[str]]:
    """Expand a compare config into validated scenarios and their labels."""
    ctrls = controllers or cfg.controllers
    for c in ctrls:
        if c not in CONTROLLER_TYPES:
            raise ConfigError(path, [f"controller {c!r} is unknown; choose from {', '.join(CONTROLLER_TYPES)}"])
    if controllers:
        cfg = cfg.model_copy(update={"controllers": list(controllers)})
    variants = cfg.variants or [Variant(label="", set={})]
    out, labels = [], []
    for vi, v in enumerate(variants):
        for c in ctrls:
            data = copy.deepcopy(cfg.scenario)
            data.pop("expect", None)  # a scenario file used as base: its expectations are not the compare's
            data["controller"] = controller_block(cfg, c, path)
            data.setdefault("name", cfg.name)
            before = copy.deepcopy(data) if v.set else data
            for key, value in v.set.items():
                at = cfg._source.line_of(("variants", vi, "set", key)) if cfg._source is not None and cfg.variants else None
                set_path(data, key, value, origin=f"{messages.where(path, at)}: variants[{vi}].set.{key}")
            label = c if not v.label else f"{c} {v.label}"
            doc = _run_document(cfg, path, before, data, c, vi if cfg.variants else None)
            try:
                out.append(Scenario.model_validate(data))
            except ValidationError as exc:
                lines = [f"[{label}] {ln}" for ln in messages.validation_lines(exc, doc, Scenario)]
                raise ConfigError(path, lines) from None
            labels.append(label)
    return out, labels


def _paths(block, prefix: tuple) -> list[tuple]:
    out = []
    for k, v in block.items() if isinstance(block, dict) else ():
        out.append(prefix + (k,))
        out += _paths(v, prefix + (k,))
    return out


def _run_document(cfg: CompareConfig, path: Path | None, before: dict, data: dict, c: str, variant: int | None) -> Document:
    """The document of one run for its errors: each part of its data mapped to where the
    compare file (or the command line) wrote it, later entries winning."""
    src = cfg._source if cfg._source is not None else Document(path, {})
    remap: dict[tuple, tuple] = {(): ("scenario",), ("controller",): ("scenario", "controller")}
    if c in cfg.controllers and "controllers" in (src.data or {}):
        remap[("controller", "type")] = ("controllers", cfg.controllers.index(c))
    for p in _paths(cfg.gains.get(c, {}), ()):
        prefix, n = src.source(("gains", c) + p)
        if prefix + (("gains", c) + p)[n:] in src.lines:  # written in the file (not a --set folded into gains)
            remap[("controller",) + p] = ("gains", c) + p
    for loc, origin in cfg._overrides.get(("scenario",), {}).items():  # from the command line: shown as given there
        remap[loc] = origin
    for loc, origin in cfg._overrides.get(("gains", c), {}).items():
        remap[("controller",) + loc] = origin
    for key in cfg.variants[variant].set if variant is not None else ():
        map_key(remap, before, key, ("variants", variant, "set", key))
    return _file_document(cfg, path, data, remap)


def _file_document(cfg: CompareConfig, path: Path | None, data: dict, remap: dict[tuple, tuple]) -> Document:
    """A document of ``data`` whose paths ``remap`` maps to paths of the compare file."""
    if cfg._source is None:
        return Document(path, {}).within(data, {k: t for k, t in remap.items() if t[0].startswith("--set")})
    return cfg._source.within(data, remap)


def resolved(cfg: CompareConfig, path: Path | None = None) -> dict:
    """The compare as it ran, as a valid compare file: each controller's full block under
    ``gains``, the base scenario without its controller block, no ``expect:``."""
    data = cfg.model_dump(mode="json", exclude={"expect"})
    scenario = copy.deepcopy(cfg.scenario)
    scenario.pop("controller", None)
    scenario.pop("expect", None)
    data["scenario"] = scenario
    gains = {}
    for c in cfg.controllers:
        block = CONTROLLER_MODELS[c].model_validate(controller_block(cfg, c, path)).model_dump(mode="json")
        block.pop("type")
        gains[c] = block
    data["gains"] = gains
    return data


def changed_settings(controller: BaseModel) -> list[tuple[str, Any, Any]]:
    """``(field, value, default)`` of every controller setting that differs from its type's default."""
    ours = controller.model_dump(mode="json")
    paper = type(controller)().model_dump(mode="json")
    out: list[tuple[str, Any, Any]] = []

    def walk(a: dict, b: dict, prefix: str) -> None:
        for k, v in a.items():
            if isinstance(v, dict) and isinstance(b.get(k), dict):
                walk(v, b[k], f"{prefix}{k}.")
            elif v != b.get(k):
                out.append((prefix + k, v, b.get(k)))

    walk(ours, paper, "")
    return out
