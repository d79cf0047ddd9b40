"""The one place that reads YAML: a safe loader only (:mod:`guards`), every key's line
remembered so that a validation error names the file, the line and the field path."""
from __future__ import annotations

import importlib
import math
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from . import guards, limits, messages, nodes
from .document import ConfigError, Document


def parse(text: str, path: Path | None = None) -> Document:
    """Parse YAML text into data plus a map of field path to line, within :mod:`limits`."""
    if len(text) > limits.MAX_YAML_BYTES:
        raise ConfigError(path, [f"{messages.where(path, None)}: larger than {limits.MAX_YAML_BYTES:,} bytes (the limit of a config)"])
    text = text.removeprefix("\ufeff")  # a UTF-8 byte-order mark is not part of the YAML
    for n, line in enumerate(text.splitlines(), start=1):
        stripped = line.lstrip(" ")
        if stripped.startswith("\t"):
            raise ConfigError(path, [f"{messages.where(path, n, len(line) - len(stripped) + 1)}: tab used for indentation; YAML needs spaces"])
    try:
        found, data = guards.load(text, nodes.lines_of)
    except guards.Refused as exc:
        raise ConfigError(path, [f"{messages.where(path, exc.line)}: {exc}"]) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        col = mark.column + 1 if mark else None
        what = exc.problem or exc.context or "invalid YAML"
        if "could not determine a constructor" in str(exc):
            what = f"tag refused ({what.strip()}): only plain YAML is read, with a safe loader"
        raise ConfigError(path, [f"{messages.where(path, line, col)}: invalid YAML: {what}"]) from None
    except yaml.reader.ReaderError as exc:  # a control character: no mark, a position
        line = text.count("\n", 0, exc.position) + 1
        col = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        raise ConfigError(path, [f"{messages.where(path, line, col)}: invalid YAML: control character #x{exc.character:04x} "
                                 "is not allowed in YAML text"]) from None
    except (yaml.YAMLError, ValueError, OverflowError, TypeError) as exc:
        # plain YAML with values no Python object can hold: a timestamp out of range, ...
        raise ConfigError(path, [f"{messages.where(path, None)}: invalid YAML: {exc}"]) from None
    if data is None:
        raise ConfigError(path, [f"{messages.where(path, None)}: the file is empty; expected a mapping of settings"])
    if not isinstance(data, dict):
        raise ConfigError(path, [f"{messages.where(path, 1)}: expected a mapping of settings at the top level, found {type(data).__name__}"])
    lines, notes = found or ({}, {})
    doc = Document(path=path, data=data, lines=lines, notes=notes)
    bad = _non_finite(data, ())
    if bad:
        raise ConfigError(path, [messages.line(doc, loc, f"{v} is not a finite number") for loc, v in bad])
    return doc


def _non_finite(data, prefix):
    out = []
    if isinstance(data, dict):
        for k, v in data.items():
            out += _non_finite(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _non_finite(v, prefix + (i,))
    elif isinstance(data, float) and not math.isfinite(data):
        out.append((prefix, data))
    return out


def read(path: Path | str) -> Document:
    """Read and parse one YAML file, with clear errors for missing, empty and odd files."""
    return parse(read_text(path), Path(path))


# kind -> (model as module:class, the command that runs it), in the order a document is recognised;
# named, not imported: those modules import this one
KINDS = {"tune": ("search:TuneConfig", "wmrctl tune"), "falsify": ("search:FalsifyConfig", "wmrctl falsify"),
         "sweep": ("sweep:SweepConfig", "wmrctl sweep"), "compare": ("compare:CompareConfig", "wmrctl compare --config"),
         "scenario": ("schema:Scenario", "wmrctl simulate")}


def model_of(kind: str) -> type[BaseModel]:
    module, name = KINDS[kind][0].split(":")
    return getattr(importlib.import_module(f"{__package__}.{module}"), name)


def kind_of(model) -> str | None:
    return next((k for k in KINDS if model_of(k) is model), None)


def keys(kind: str) -> tuple[str, ...]:
    """The top-level keys that make a document of ``kind`` (``kind`` for a search file)."""
    fields = model_of(kind).model_fields
    return ("kind",) if "kind" in fields else tuple(k for k in fields if k not in model_of("scenario").model_fields)


def _has(kind: str) -> str:
    """What makes a document of ``kind``, in words: ``kind: tune``, ``base, axes or plot_metrics``."""
    if keys(kind) == ("kind",):
        return f"kind: {kind}"
    *most, last = keys(kind)
    return f"{', '.join(most)} or {last}" if most else last


def detect(data) -> str:
    """The kind of a parsed document, from its top-level keys (``scenario`` for anything else)."""
    for kind in KINDS if isinstance(data, dict) else ():
        if kind != "scenario" and (data.get("kind") == kind if keys(kind) == ("kind",) else any(k in data for k in keys(kind))):
            return kind
    return "scenario"


def evidence(data: dict, kind: str):
    """The first top-level key of ``data`` that makes it a ``kind`` document."""
    return next((k for k in data if k in keys(kind)), None) if isinstance(data, dict) and kind != "scenario" else None


def expect_kind(doc: Document, kinds: tuple[str, ...]) -> None:
    """A file of another kind (``wmrctl simulate sweep.yaml``) is an error at the key that
    makes it that kind, naming the command that runs it."""
    kind = detect(doc.data)
    if kinds in (("tune",), ("falsify",)) and doc.data.get("kind") is None and "params" in doc.data:
        return  # a search file may leave out its kind (the command says which)
    if kind not in kinds:
        key = evidence(doc.data, kind)
        raise ConfigError(doc.path, [
            f"{messages.where(doc.path, doc.line_of((key,)) if key else None)}: {key}: this is a {kind} file (it has "
            f"{_has(kind)}), not a {' or '.join(kinds)} file; run it with {KINDS[kind][1]} {doc.path}"])


def not_a_base(data, path: Path | None, at: str, ref: str | None, of: str) -> None:
    """A base scenario (file ``ref``, or inline: ``None``) that is not a scenario: an error at ``at``."""
    kind = detect(data)
    if kind != "scenario":
        said = f"an inline {kind}" if ref is None else f"{ref} is a {kind} file"
        raise ConfigError(path, [f"{at}: {said} (it has {_has(kind)}); the base of {of} must be a scenario"
                                        + " file" * (ref is not None)])


def read_base(ref: str, path: Path | None, owner: Document | None = None, field: tuple = ("base",), of: str = "a sweep file") -> Document:
    """The scenario file that ``field`` of the file at ``path`` names (relative to that file)."""
    p = Path(ref)
    if not p.is_absolute():
        p = (path.parent if path is not None else Path.cwd()) / p
    at = f"{messages.where(path, owner.line_of(field) if owner is not None else None)}: {messages.dotted(field)}"
    try:
        text = read_text(p)
    except ConfigError as exc:  # missing, a link loop, not a regular file, ...: say who refers to it
        raise ConfigError(p, [f"{at}: {ln}" for ln in exc.lines]) from None
    doc = parse(text, p)
    not_a_base(doc.data, path, at, ref, of)
    return doc


def read_text(path: Path | str) -> str:
    """The text of one config file (a regular file of at most :data:`limits.MAX_YAML_BYTES`),
    for every reader of a user's file."""
    p = Path(path)
    why = guards.missing(p)
    if why is not None:
        near = _near(p) if why == "no such file" else None
        raise ConfigError(p, [f"{p}: {why}" + (f"; did you mean {near}?" if near else "")])
    if p.is_dir():
        hint = (f" (a results folder: the config it ran is {p / 'config.yaml'})"
                if (p / "manifest.json").exists() and (p / "config.yaml").is_file() else "")
        raise ConfigError(p, [f"{p}: is a directory, expected a YAML file{hint}"])
    try:
        raw = guards.read_regular(p)
    except guards.Refused as exc:
        raise ConfigError(p, [f"{p}: {exc}"]) from None
    except OSError as exc:
        raise ConfigError(p, [f"{p}: cannot be read ({exc.strerror})"]) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(p, [f"{p}: not UTF-8 text (byte {exc.start})"]) from None
    if not text.strip().lstrip("\ufeff").strip():
        raise ConfigError(p, [f"{p}: the file is empty; expected a mapping of settings"])
    return text


def _near(p: Path, most: int = 2000) -> str | None:
    """A YAML file beside missing ``p`` or one folder down whose name is close to its name."""
    def name(q) -> str:
        return q.name.lower().replace(".yml", ".yaml")

    try:
        found = [q for _, q in zip(range(most), (*p.parent.glob("*.y*ml"), *p.parent.glob("*/*.y*ml"))) if q.is_file()]
    except OSError:
        return None
    same = [q for q in found if name(q) == name(p)]
    guess = same[0].name if same else messages.close(name(p), [q.name for q in found])
    return next((str(q) for q in (same or found) if q.name == guess), None)


def validate(doc: Document, model: type[BaseModel]):
    """Validate a parsed document against ``model``; raise :class:`ConfigError`.  A model with
    a private ``_source`` keeps the document, for the errors of what it expands into."""
    try:
        obj = model.model_validate(doc.data)
    except ValidationError as exc:
        raise ConfigError(doc.path, messages.validation_lines(exc, doc, model)) from None
    if "_source" in getattr(model, "__private_attributes__", {}):
        obj._source = doc
    return obj


def dump(data: Any) -> str:
    """YAML text of plain data, keys in schema order (deterministic)."""
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=False, allow_unicode=True)


def load(path: Path | str, model: type[BaseModel], overrides: list[str] | None = None):
    """Read, override (``--set``) and validate one file: the single entry point for configs.
    A ``--set base.KEY`` of a file whose base is another file is kept (``_base_set``) and
    applied when that file is read, so that its errors keep its lines."""
    from .overrides import override, set_dotted

    doc = read(path)
    if kind_of(model):
        expect_kind(doc, (kind_of(model),))
    held = []
    for assignment in overrides or []:
        key = assignment.partition("=")[0].strip()
        if "base" in getattr(model, "HOLDS", {}) and key.startswith("base.") and isinstance(doc.data.get("base"), str):
            set_dotted({}, assignment)  # its form checked now
            held.append(key[len("base."):] + "=" + assignment.partition("=")[2])
            continue
        override(doc, [assignment], model)
    obj = validate(doc, model)
    if held:
        obj._base_set = held
    return obj
