"""The words of a validation error: one line per error, ``file:line: field.path: message``.

Used by :mod:`loader` only (it re-exports :func:`validation_lines`).  The field path is the
path in the file (a document built from several places, such as a compare's run or a
sweep's job, maps its paths back through ``Document.remap``); an unknown key is checked
against the fields of the section it is in, and of the other types of that section
(``rbf`` under a ``dsc`` controller belongs to nndsc and nndsc-obs), never suggested as
itself.
"""
from __future__ import annotations

import difflib
import re
import typing
from pathlib import Path

from pydantic import BaseModel, ValidationError

from . import guards


def where(path: Path | None, line: int | None, col: int | None = None) -> str:
    s = str(path) if path is not None else "<input>"
    if line is not None:
        s += f":{line}"
        if col is not None:
            s += f":{col}"
    return s


def dotted(loc, data=None, skip: int = 0, head: str = "") -> str:
    """``disturbances[0].Fc``: list indices in brackets, every other key after a dot.  With
    ``data``, an integer is an index only where the data hold a list there (a key ``2`` of a
    mapping is shown as ``.2``, not as ``[2]``).  The first ``skip`` parts are shown as
    ``head`` instead."""
    out = head
    cur = data
    for i, part in enumerate(loc):
        is_index = isinstance(part, int) and not isinstance(part, bool) and (data is None or isinstance(cur, list))
        if i >= skip:
            out += f"[{part}]" if is_index else ("." if out else "") + str(part)
        if isinstance(cur, dict):
            cur = cur.get(part)
        elif isinstance(cur, list) and is_index and 0 <= part < len(cur):
            cur = cur[part]
        else:
            cur = None
    return out or "(top level)"


def _data_loc(data, loc) -> tuple:
    """Drop the entries of a pydantic error location that are not in the data
    (discriminator tags such as ``controller.nndsc.k1`` -> ``controller.k1``); a key that
    pydantic gives as text (``'None'``, ``'1.5'``) is mapped back to the key of the data."""
    cur = data
    out = []
    for part in loc:
        if isinstance(cur, dict) and part not in cur and isinstance(part, str):
            part = next((k for k in cur if not isinstance(k, str) and part in (str(k), repr(k))), part)
        if isinstance(cur, dict) and part in cur:
            out.append(part)
            cur = cur[part]
        elif isinstance(cur, list) and isinstance(part, int) and 0 <= part < len(cur):
            out.append(part)
            cur = cur[part]
        elif isinstance(cur, dict) or isinstance(cur, list):
            if isinstance(part, str) and (part.startswith(("function-", "tagged-union")) or part == "[key]"):
                continue
            if isinstance(cur, dict) and isinstance(part, str) and part not in cur and _is_tag(part):
                continue
            out.append(part)
            cur = None
        else:
            out.append(part)
            cur = None
    return tuple(out)


def _tags_for(loc: tuple) -> str:
    """The types a tagged section takes, when pydantic does not say (a missing tag)."""
    from .schema import CONTROLLER_TYPES

    names = [p for p in loc if isinstance(p, str)]
    if names and names[-1] == "controller":
        return ", ".join(f"'{t}'" for t in CONTROLLER_TYPES)
    if "disturbances" in names:
        return "'friction', 'step', 'sine'"
    return "'constant', 'step', 'ramp', 'sine'"


def _is_tag(part: str) -> bool:
    from .schema import CONTROLLER_TYPES

    return part in CONTROLLER_TYPES or part in {"constant", "step", "ramp", "sine", "friction"}


def _all_fields(model: type[BaseModel], seen=None) -> set[str]:
    seen = set() if seen is None else seen
    if model in seen:
        return set()
    seen.add(model)
    names = set(model.model_fields)
    for f in model.model_fields.values():
        for sub in _models_in(f.annotation):
            names |= _all_fields(sub, seen)
    return names


def _models_in(tp) -> list[type[BaseModel]]:
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [tp]
    out = []
    for a in typing.get_args(tp):
        out += _models_in(a)
    return out


# --- the section an error is in ----------------------------------------------------


def _choices(tp) -> list[type[BaseModel]]:
    """The models a value of annotation ``tp`` can be (a union's members; not the items
    of a list or a mapping)."""
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [tp]
    if typing.get_origin(tp) in (typing.Union, typing.Annotated) or type(tp).__name__ == "UnionType":
        args = typing.get_args(tp)
        return [m for a in (args[:1] if typing.get_origin(tp) is typing.Annotated else args) for m in _choices(a)]
    return []


def _tag(model: type[BaseModel]) -> str | None:
    f = model.model_fields.get("type")
    return f.default if f is not None and isinstance(f.default, str) else None


def _pick(tp, value) -> type[BaseModel] | None:
    """The model of annotation ``tp`` that ``value`` is validated as (by its ``type``)."""
    models = _choices(tp)
    if len(models) == 1:
        return models[0]
    tag = value.get("type") if isinstance(value, dict) else None
    return next((m for m in models if tag is not None and _tag(m) == tag), None)


def section(root: type[BaseModel], data, loc: tuple):
    """``(model, annotation)`` of the mapping at data path ``loc`` (``(None, None)`` where
    the schema holds free data there)."""
    tp, cur = root, data
    for part in loc:
        model = _pick(tp, cur)
        if model is not None:
            if part not in model.model_fields:
                return None, None
            tp = model.model_fields[part].annotation
        else:
            origin, args = typing.get_origin(tp), typing.get_args(tp)
            if origin is list and isinstance(part, int):
                tp = args[0]
            elif origin is dict and len(args) == 2:
                tp = args[1]
            else:
                return None, None
        cur = cur.get(part) if isinstance(cur, dict) else (
            cur[part] if isinstance(cur, list) and isinstance(part, int) and 0 <= part < len(cur) else None)
    return _pick(tp, cur), tp


def unknown_key(root: type[BaseModel], data, loc: tuple) -> str:
    """The message of a key that its section does not have."""
    key = loc[-1] if loc else ""
    model, tp = section(root, data, loc[:-1])
    if model is not None:
        tag = _tag(model)
        owners = [_tag(m) for m in _choices(tp) if m is not model and key in m.model_fields and _tag(m)]
        if tag and owners:
            from .controllers import CONTROLLER_MODELS

            noun = f"the {tag} controller" if model in CONTROLLER_MODELS.values() else f"type {tag!r}"
            return (f"not a field of {noun}; {', '.join(owners)} {'has' if len(owners) == 1 else 'have'} it "
                    "(choose one of them as type, or remove the key)")
        names = [n for n in model.model_fields if n != key]
    else:
        names = sorted(_all_fields(root) - {key})
    guess = difflib.get_close_matches(str(key), names, n=1, cutoff=0.6)
    return "unknown key" + (f"; did you mean '{guess[0]}'?" if guess else "")


_KINDS = {bool: "a boolean", int: "an integer", float: "a number"}


def _bad_key(key) -> str:
    kind = "null" if key is None else f"{_KINDS.get(type(key), 'a ' + type(key).__name__)} ({key})"
    return f"a key must be a name (text), not {kind}; quote it if a name is meant"


def validation_lines(exc: ValidationError, doc, model: type[BaseModel]) -> list[str]:
    """One line per error: ``file:line: field.path: message``."""
    lines = []
    for err in exc.errors(include_url=False):
        loc = _data_loc(doc.data, err["loc"])
        msg = err["msg"]
        is_key = err["type"] == "invalid_key" or (err["type"] == "string_type" and err["loc"][-1:] == ("[key]",))
        if err["type"] == "extra_forbidden":
            msg = unknown_key(model, doc.data, loc)
        elif is_key:  # a key that is not text (1:, true:, null:)
            loc = loc[:-1] + (err["input"],) if err["type"] == "invalid_key" else loc
            msg = _bad_key(err["input"])
        elif err["type"] == "missing":
            msg = "required field is missing"
        elif err["type"] == "union_tag_invalid":
            loc = loc + ("type",)
            ctx = err.get("ctx", {})
            msg = f"unknown type {ctx.get('tag')!r}; expected one of {ctx.get('expected_tags')}"
        elif err["type"] == "union_tag_not_found":
            tags = err.get("ctx", {}).get("expected_tags") or _tags_for(loc)
            msg = f"'type' is missing; expected one of {tags}"
        elif err["type"] in ("float_type", "int_type", "bool_type") and isinstance(err.get("input"), str) \
                and guards.is_number(err["input"]):
            msg = f"a number given as a quoted string; write it without quotes (got {err['input']!r})"
            lines.append(line(doc, loc, msg))
            continue
        elif msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
            named = re.match(r"^([a-z_]+(?:\.[a-z_0-9]+)+) ", msg)
            if named:  # a cross-field check that names its field: point at that field
                loc = loc + tuple(named[1].split("."))
                msg = msg[len(named[1]):].lstrip()
        if "input" in err and not is_key and err["type"] not in ("missing", "extra_forbidden") \
                and not isinstance(err["input"], (dict, list)):
            msg += f" (got {err['input']!r})"
        lines.append(line(doc, loc, msg))
    return lines


def shown(doc, loc: tuple) -> str:
    """The field path of data path ``loc`` in the file (through ``doc.remap``).  A field
    beside an option's key, in a section the option created (``--set a.b.c`` makes ``a.b``,
    whose default ``a.b.d`` fails a check), is named by the option and its own path."""
    prefix, n = doc.source(loc)
    if len(prefix) == 1 and isinstance(prefix[0], str) and prefix[0].startswith("--"):
        key = prefix[0].partition(" ")[2]
        own = tuple(int(x) if x.isdigit() else x for x in key.split("."))
        loc = tuple(loc)
        if key and loc[:len(own)] != own and own[:len(loc)] != loc:   # neither the key, inside it, nor its section
            return f"{prefix[0]} ({dotted(loc, doc.data)})"
    return dotted(loc, doc.data, skip=n, head=dotted(prefix) if prefix else "")


def line(doc, loc: tuple, msg: str) -> str:
    """``file:line: field.path: msg`` for data path ``loc`` of ``doc`` (with how the value
    was reached, e.g. through an alias)."""
    note = doc.note_of(loc)
    return f"{where(doc.path, doc.line_of(loc))}: {shown(doc, loc)}: {msg}" + (f" ({note})" if note else "")
