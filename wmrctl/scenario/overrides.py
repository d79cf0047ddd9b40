"""Command-line overrides (``--set dotted.key=value``): applied to a document's data and
mapped in its ``remap`` to the option, so that their errors are named ``--set KEY``."""
from __future__ import annotations

import math
import typing
from typing import Any

import yaml
from pydantic import BaseModel

from . import guards, limits
from .document import ConfigError, Document


def parse_value(raw: str):
    """One value given on the command line, read as YAML within the limits of a file."""
    if len(raw) > limits.MAX_YAML_BYTES:
        raise guards.Refused(f"larger than {limits.MAX_YAML_BYTES:,} bytes")
    return guards.load(raw)[1]


def set_dotted(data: dict, assignment: str, root: type[BaseModel] | None = None) -> None:
    """Apply one ``dotted.key=value`` override in place (``root``: the model of ``data``, see
    :func:`key_loc`)."""
    if "=" not in assignment:
        raise ConfigError(None, [f"--set {assignment!r}: expected dotted.key=value"])
    key, _, raw = assignment.partition("=")
    key = key.strip()
    if not key:
        raise ConfigError(None, [f"--set {assignment!r}: the key is empty"])
    try:
        value = parse_value(raw) if raw.strip() else None
    except (yaml.YAMLError, guards.Refused, ValueError, OverflowError, TypeError) as exc:
        why = f": {exc}" if isinstance(exc, guards.Refused) else ""
        raise ConfigError(None, [f"--set {assignment!r}: value is not valid YAML{why}"]) from None
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(None, [f"--set {assignment!r}: {value} is not a finite number"])
    refuse_expect(key.split("."), f"--set {key}")
    set_path(data, key, value, origin=f"--set {key}", parts=[str(p) for p in key_loc(key, root, data)])


def refuse_expect(parts, origin: str) -> None:
    """Refuse an override or axis of ``expect``: only ``wmrctl check`` reads it, from the file."""
    if list(parts[:1]) == ["expect"] or list(parts[:2]) == ["base", "expect"]:
        raise ConfigError(None, [f"{origin}: expectations are read from the file by wmrctl check, and no run uses "
                                 "them; edit the file's expect: block (wmrctl check --update rewrites it)"])


def set_path(data: dict, key: str, value: Any, origin: str | None = None, parts: list[str] | None = None) -> None:
    """Set ``data[a][b]... = value`` for a dotted ``key`` (``parts``: the key already split).
    A missing section is made; a list is never made or grown (an error says its length)."""
    origin = origin or key
    parts = parts or key.split(".")
    cur: Any = data
    for i, part in enumerate(parts):
        here, last = ".".join(parts[:i]), i == len(parts) - 1
        if isinstance(cur, list):
            part = _index(cur, part, here, origin)
        elif not last:
            nxt = cur.get(part)
            if nxt is None and parts[i + 1].isdigit():
                what = "is null" if part in cur else "does not exist"
                raise ConfigError(None, [f"{origin}: {'.'.join(parts[:i + 1])} {what}, so it has no entry {parts[i + 1]}; "
                                         f"give the whole list (e.g. {'.'.join(parts[:i + 1])}=[...])"])
            if nxt is None:
                cur[part] = {}
        if last:
            cur[part] = value
            return
        if not isinstance(cur[part], (dict, list)):
            raise ConfigError(None, [f"{origin}: {'.'.join(parts[:i + 1])} is a value, not a section"])
        cur = cur[part]


def _index(items: list, part: str, here: str, origin: str) -> int:
    n = len(items)
    has = f"{here} has {n} entr{'y' if n == 1 else 'ies'}" + (f" (indices 0 to {n - 1})" if n > 1 else " (index 0)" if n else "")
    try:
        i = int(part)
    except ValueError:
        raise ConfigError(None, [f"{origin}: {here} is a list: give an index, not {part!r}; {has}"]) from None
    if not -n <= i < n:
        raise ConfigError(None, [f"{origin}: {has}; index {i} was asked for"])
    return i


def key_loc(key: str, root: type[BaseModel] | None = None, data: Any = None) -> tuple:
    """The data path of a dotted key (``disturbances.0.Fc`` -> ``('disturbances', 0, 'Fc')``).
    With ``root``, the model of ``data``, a key entering a ``DOTTED`` mapping (keys that are
    dotted names) takes the longest existing key, else the rest, as one part
    (``params.controller.k1.low`` -> ``('params', 'controller.k1', 'low')``)."""
    parts = key.split(".")
    out: list = []
    i = 0
    while i < len(parts):
        part = parts[i]
        out.append(int(part) if part.isdigit() else part)
        i += 1
        if root is None or i == len(parts):
            continue
        if part not in getattr(_model_at(root, out[:-1]), "DOTTED", ()):
            continue
        held = _at(data, tuple(out))
        names = held if isinstance(held, dict) else {}
        j = next((j for j in range(len(parts), i, -1) if ".".join(parts[i:j]) in names), len(parts))
        out.append(".".join(parts[i:j]))
        i = j
    return tuple(out)


def _model_at(root: type[BaseModel], loc) -> type[BaseModel] | None:
    """The model of the section at data path ``loc`` (no tagged unions on the way)."""
    tp = root
    for part in loc:
        origin, args = typing.get_origin(tp), typing.get_args(tp)
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            tp = tp.model_fields[part].annotation if part in tp.model_fields else None
        else:
            tp = args[0] if origin is list else args[1] if origin is dict and len(args) == 2 else None
    return tp if isinstance(tp, type) and issubclass(tp, BaseModel) else None


def _at(data, loc: tuple):
    for part in loc:
        data = data.get(part) if isinstance(data, dict) else (
            data[part] if isinstance(data, list) and isinstance(part, int) and -len(data) <= part < len(data) else None)
    return data


def map_key(remap: dict, base: Any, key: str, target: tuple, root: type[BaseModel] | None = None) -> None:
    """Map the data path of dotted ``key``, and every section on its way that ``base`` lacks
    (setting the key makes them), to ``target`` in ``remap``."""
    loc, cur = key_loc(key, root, base), base
    for n, part in enumerate(loc, start=1):
        present = (isinstance(cur, dict) and part in cur) or (
            isinstance(cur, list) and isinstance(part, int) and -len(cur) <= part < len(cur))
        if not present or n == len(loc):
            remap[loc[:n]] = target
        cur = cur[part] if present else None


def override(doc: Document, overrides: list[str] | None, root: type[BaseModel] | None = None, head: str = "") -> Document:
    """Apply ``--set`` overrides to ``doc.data`` in place, each key mapped to its option
    (``--set HEAD.KEY``, as given)."""
    for assignment in overrides or []:
        key = assignment.partition("=")[0].strip()
        if key and "=" in assignment:
            map_key(doc.remap, doc.data, key, (f"--set {head}{key}",), root)
        set_dotted(doc.data, assignment, root)
    return doc


# a key of the file whose scenario --set sets, and what takes it instead of --set
_INSTEAD = {"axes": "replace or add a grid or zip axis with --axis KEY=VALUES (random axes: in the sweep file)",
            "controllers": "the controllers are chosen by name: wmrctl compare dsc nndsc --config FILE"}


def refuse_misplaced(assignment: str, model: type[BaseModel], kind: str, into: str | None) -> None:
    """Refuse a ``--set`` key that the file format ``model`` (of ``kind``) places elsewhere,
    saying what to write instead; ``into`` is the field whose scenario ``--set`` sets (a
    sweep's ``base``), ``None`` when ``--set`` sets the file itself (a search)."""
    from .schema import Scenario

    key, _, raw = (x.strip() for x in assignment.partition("="))
    head, _, rest = key.partition(".")
    value = raw or "VALUE"
    if into is None:
        if head not in model.model_fields and head in Scenario.model_fields and head != "expect":  # expect: refused as such
            raise ConfigError(None, [f"--set {key}: --set in {kind} sets a key of the {kind} file; {head} is a field of its "
                                     f"base scenario: write --set base.{key}={value}"])
        return
    if head not in model.model_fields or head in Scenario.model_fields:
        return
    does = f"--set {key}: --set in {kind} sets a field of the scenario under {into}:, and {head} is a key of the {kind} file"
    mapping = head == into or typing.get_origin(model.model_fields[head].annotation) is dict
    raise ConfigError(None, [f"{does}: write --set {rest}={value}" if rest and mapping
                             else f"{does}: {_INSTEAD.get(head, 'change it in the file')}"])


def refuse_overwritten(option: str, path: str, setters, value=None) -> None:
    """Refuse a ``--set`` of ``path`` that ``setters`` (``(who, keys, what to do instead)``: an
    axis, a variant, a member) set in every run, where it would be dropped without a word."""
    for who, keys, instead in setters:
        hit = next((k for k in keys if path == k or path.startswith(k + ".")), None)
        inside = next((k for k in keys if k.startswith(path + ".")), None)
        given = next((k for k in keys if k.startswith(path + ".") and _holds(value, k[len(path) + 1:])), None)
        if hit is not None:
            raise ConfigError(None, [f"{option}: {who} sets {hit} itself, and its value wins over --set; {instead}"])
        if inside is not None and not isinstance(value, dict):
            raise ConfigError(None, [f"{option}: {who} sets {inside}, inside {path}, so {path} must stay a section: "
                                     "give a mapping or one of its fields"])
        if given is not None:
            raise ConfigError(None, [f"{option}: {who} sets {given} itself, and its value wins over the "
                                     f"{given[len(path) + 1:]} this --set gives; {instead}"])


def _holds(value, dotted: str) -> bool:
    """Whether the mapping ``value`` gives the dotted key (``{k_scale: 2}`` gives ``k_scale``)."""
    for part in dotted.split("."):
        if not isinstance(value, dict) or part not in value:
            return False
        value = value[part]
    return True
