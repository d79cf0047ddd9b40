"""The words of a validation error: one line per field path, ``file:line: field.path: message``.

The structure comes from pydantic's error location (the tag of a tagged section names the
model); an unknown key is looked up in the other types of its section and in the other
sections of the format, the path in the file through ``Document.remap``.
"""
from __future__ import annotations

import difflib
import re
import typing
from pathlib import Path

from pydantic import BaseModel, ValidationError

from . import guards
from .controllers import CONTROLLER_MODELS
from .strict import CrossFieldError


def where(path: Path | None, line: int | None, col: int | None = None) -> str:
    s = str(path) if path is not None else "<input>"
    if line is not None:
        s += f":{line}"
        if col is not None:
            s += f":{col}"
    return s


def dotted(loc, data=None, skip: int = 0, head: str = "") -> str:
    """``disturbances[0].Fc``: list indices in brackets (with ``data``, only where the data
    hold a list), every other key after a dot; the first ``skip`` parts shown as ``head``."""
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


def _choices(tp) -> list[type[BaseModel]]:
    """The models a value of annotation ``tp`` can be (a union's members)."""
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [tp]
    if typing.get_origin(tp) in (typing.Union, typing.Annotated) or type(tp).__name__ == "UnionType":
        args = typing.get_args(tp)
        return [m for a in (args[:1] if typing.get_origin(tp) is typing.Annotated else args) for m in _choices(a)]
    return []


def _tag(model: type[BaseModel]) -> str | None:
    f = model.model_fields.get("type")
    return f.default if f is not None and isinstance(f.default, str) else None


def _tags(tp) -> list[str]:
    """The ``type`` values of a tagged union annotation (none for anything else)."""
    return [t for t in map(_tag, _choices(tp)) if t] if len(_choices(tp)) > 1 else []


def _walk(root: type[BaseModel], data, loc) -> tuple[tuple, type[BaseModel] | None, object, object, int | None]:
    """``(data path, model of the section holding its last part, that section's annotation,
    annotation of the value, data path length at a plain union's member)`` of a pydantic
    error location, whose union members, tags, validator labels and ``[key]`` are not in the data."""
    tp, cur, out, model, holder, member = root, data, [], None, None, None
    for part in loc:
        if isinstance(part, str) and (part == "[key]" or part.startswith("function-")):
            continue
        ms = _choices(tp)
        if isinstance(part, str) and part in _tags(tp):
            holder, tp = tp, next(m for m in ms if _tag(m) == part)
            continue
        if isinstance(part, str) and typing.get_origin(tp) is typing.Union and not (isinstance(cur, dict) and part in cur):
            tp, member = None, len(out)  # a plain union's member (str, dict[str,any]): free data from here
            continue
        if isinstance(cur, dict) and isinstance(part, str) and part not in cur:
            part = next((k for k in cur if not isinstance(k, str) and part in (str(k), repr(k))), part)
        out.append(part)
        model, holder = (ms[0], holder if holder is not None else tp) if len(ms) == 1 else (None, None)
        origin, args = typing.get_origin(tp), typing.get_args(tp)
        tp = (model.model_fields[part].annotation if part in model.model_fields else None) if model is not None else (
            args[0] if origin is list else args[1] if origin is dict and len(args) == 2 else None)
        cur = cur.get(part) if isinstance(cur, dict) else (
            cur[part] if isinstance(cur, list) and isinstance(part, int) and 0 <= part < len(cur) else None)
    return tuple(out), model, holder, tp, member


def _shape_needed(kind: str, tp, value) -> str:
    """A single value where a section (or a list) belongs, and what to write instead."""
    if kind == "list_type":
        item = typing.get_args(tp)[0] if typing.get_origin(tp) is list else None
        first = _choices(item)[0] if _tags(item) else None
        eg = ", ".join([f"type: {_tag(first)}"] + [f"{n}: {f.default}" for n, f in list(first.model_fields.items())[1:3]]) if first else ""
        return "a list is needed here (lines starting with '- ', or [a, b, ...])" + (f"; for example [{{{eg}}}]" if eg else "")
    msg = "a section of fields is needed here (key: value lines, or {key: value, ...}), not a single value"
    if _tags(tp):
        one = [m for m in _choices(tp) if [n for n, f in m.model_fields.items() if f.is_required()] != []]
        eg = (f"{{type: {value}}}" if value in _tags(tp) else
              f"{{type: {_tag(one[0])}, {next(n for n, f in one[0].model_fields.items() if f.is_required())}: {value!r}}}"
              if one and type(value) in (int, float) else "")
        msg += f"; its 'type' is one of {', '.join(map(repr, _tags(tp)))}" + (f", for example {eg}" if eg else "")
    return msg


def close(word: str, names) -> str | None:
    """The name closest to ``word``, letter case aside (``K1`` -> ``k1``, ``fc`` -> ``Fc``, ``DSC`` -> ``dsc``)."""
    by_lower = {str(n).lower(): n for n in names}
    guess = difflib.get_close_matches(str(word).lower(), by_lower, n=1, cutoff=0.6)
    return by_lower[guess[0]] if guess else None


def _all_fields(model: type[BaseModel], seen=None) -> set[str]:
    """Every field name of ``model`` and the sections below it."""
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
    return [m for a in typing.get_args(tp) for m in _models_in(a)]


def homes(root: type[BaseModel], key: str) -> list[tuple[str, list[str]]]:
    """Where a field named ``key`` lives in the format of ``root``: ``(dotted path, types of a
    tagged section that have it, empty for all)``, shortest first; free mappings hold no
    fields, except those a model's ``HOLDS`` maps to a model (a sweep's ``base``)."""
    found: dict[str, list[str]] = {}

    def walk(tp, path: str, seen: frozenset) -> None:
        origin = typing.get_origin(tp)
        if origin is list:
            walk(typing.get_args(tp)[0], path + "[i]", seen)
            return
        if origin is dict:
            return
        models = [m for m in _choices(tp) if m not in seen]
        if not models:
            for a in typing.get_args(tp) if origin is not typing.Literal else ():
                walk(a, path, seen)
            return
        having = [m for m in models if key in m.model_fields]
        if having:
            types = [_tag(m) for m in having] if len(having) < len(models) else []
            found.setdefault(f"{path}.{key}" if path else key, [t for t in types if t])
        for m in models:
            for name, f in m.model_fields.items():
                held = getattr(m, "HOLDS", {}).get(name)
                walk(f.annotation if held is None else held, f"{path}.{name}" if path else name, seen | {m})

    walk(root, "", frozenset())
    return sorted(found.items(), key=lambda kv: (kv[0].count(".") + kv[0].count("["), kv[0]))


def _numbered(key: str, names) -> str:
    """For a numbered key the section lacks (``m4``: too short for a close match), its
    fields of the same name and another number."""
    m = re.fullmatch(r"([A-Za-z_]+?)(\d+)", key)
    kin = sorted(n for n in names if m and re.fullmatch(re.escape(m.group(1)) + r"\d+", n))
    return f"the section has {', '.join(kin)}" if kin else ""


def unknown_key(root: type[BaseModel], data, loc: tuple, model, holder, doc=None) -> str:
    """The message of a key its section lacks: a field of another type of the section, of
    another section of the format, or the closest name."""
    key = loc[-1] if loc else ""
    names = sorted(_all_fields(root) - {key})
    if model is not None:
        tag = _tag(model)
        owners = [_tag(m) for m in _choices(holder) if m is not model and key in m.model_fields and _tag(m)]
        if tag and owners:
            noun = f"the {tag} controller" if model in CONTROLLER_MODELS.values() else f"type {tag!r}"
            return (f"not a field of {noun}; {', '.join(owners)} {'has' if len(owners) == 1 else 'have'} it "
                    "(choose one of them as type, or remove the key)")
        names = [n for n in model.model_fields if n != key]
    guess = close(key, names)
    mean = f"did you mean '{guess}'?" if guess else _numbered(str(key), names)
    own = re.sub(r"\[\d+\]", "[i]", dotted(loc, data))  # disturbances[i].Fc is the place of disturbances[0].Fc
    places = [(p, t) for p, t in homes(root, key) if p != own] if model is not None else []
    if not places:
        return "unknown key" + (f"; {mean}" if mean else "")
    prefix, _ = doc.source(()) if doc is not None else ((), 0)
    head = dotted(prefix) + "." if prefix and not str(prefix[0]).startswith("--") else ""
    shown_places = [head + p + (f" (type {' or '.join(t)})" if t else "") for p, t in places[:3]]
    parent = head + places[0][0].rpartition(".")[0]
    full = shown(doc, loc) if doc is not None else dotted(loc, data)
    sec = full[:-len(str(key)) - 1] if full.endswith(f".{key}") and not full.startswith("--") else dotted(loc[:-1], data)
    where_ = f"not a field of {sec}" if loc[:-1] else "not a top-level field"
    also = f"; also {', '.join(shown_places[1:])}" if len(shown_places) > 1 else ""
    return f"{where_}; it is a field of {parent}: {shown_places[0]}{also}" + (f" (or did you mean '{guess}'?)" if guess else "")


_KINDS = {bool: "a boolean", int: "an integer", float: "a number"}


def _bad_key(key) -> str:
    kind = "null" if key is None else f"{_KINDS.get(type(key), 'a ' + type(key).__name__)} ({key})"
    return f"a key must be a name (text), not {kind}; quote it if a name is meant"


def _typed_scalar(value) -> str | None:
    """What a plain YAML value that is not text was read as (``no`` -> a boolean), or ``None``."""
    import datetime

    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()}: yes, no, on, off, true and false are booleans)"
    if isinstance(value, (datetime.date, datetime.datetime)):
        return f"a date ({value.isoformat()})"
    if isinstance(value, (int, float)):
        return f"a number ({value!r})"
    return None


def validation_lines(exc: ValidationError, doc, model: type[BaseModel]) -> list[str]:
    """One line per error: ``file:line: field.path: message``."""
    found: list[tuple[tuple, str]] = []
    walked = [(err, *_walk(model, doc.data, err["loc"])) for err in exc.errors(include_url=False)]
    inside = {w[1][:w[5]] for w in walked if w[5] is not None and len(w[1]) > w[5]}  # a member that failed inside
    for err, loc, section, holder, tp, member in walked:
        if member == len(loc) and loc in inside:   # the other members of that union: not what the data meant
            continue
        msg, kind, value = err["msg"], err["type"], err.get("input")
        is_key = kind == "invalid_key" or (kind == "string_type" and err["loc"][-1:] == ("[key]",))
        if kind == "extra_forbidden":
            msg = unknown_key(model, doc.data, loc, section, holder, doc)
        elif is_key:  # a key that is not text (1:, true:, null:)
            loc = loc[:-1] + (value,) if kind == "invalid_key" else loc
            msg = _bad_key(value)
        elif kind == "missing":
            msg = "required field is missing"
        elif kind == "union_tag_invalid":
            loc, tag = loc + ("type",), err.get("ctx", {}).get("tag")
            guess = close(tag, _tags(tp))
            msg = f"unknown type {tag!r}; expected one of {err['ctx']['expected_tags']}" + (f"; did you mean {guess!r}?" if guess else "")
        elif kind in ("model_type", "model_attributes_type", "dict_type", "list_type") and not \
                isinstance(value, list if kind == "list_type" else (dict, list)):  # controller: nndsc
            msg = _shape_needed(kind, tp, value)
        elif kind == "union_tag_not_found":
            msg = f"'type' is missing; expected one of {', '.join(map(repr, _tags(tp)))}"
        elif kind == "string_type" and _typed_scalar(value):   # name: no, name: 2026-12-13
            found.append((loc, f"text is needed, and YAML reads this value as {_typed_scalar(value)}; "
                               "put it in quotes to mean text"))
            continue
        elif isinstance(value, str) and guards.yaml11_number(value) and (
                kind in ("float_type", "int_type", "bool_type") or (kind == "one_of" and guards.is_number(value))):
            # 010, 1:20: read as text (YAML 1.1 and 1.2 differ)
            found.append((loc, guards.yaml11_number(value) if kind != "one_of" else
                          f"{msg} (got {value!r}); {guards.yaml11_number(value).split('; ', 1)[0].replace('a number is needed, and ', '')}: "
                          "write the number without the leading zero"))
            continue
        elif kind in ("float_type", "int_type", "bool_type") and isinstance(value, str) and guards.is_number(value):
            found.append((loc, f"a number given as a quoted string; write it without quotes (got {value!r})"))
            continue
        elif isinstance(err.get("ctx", {}).get("error"), CrossFieldError):  # shown at the field the data give
            exc_ = err["ctx"]["error"]
            at, loc, msg = loc, loc + tuple(exc_.subject.split(".")), exc_.render()
            opts = [f"{p} from {_option(doc, at + tuple(p.split('.')))}" for p in exc_.fields
                    if p != exc_.subject and _option(doc, at + tuple(p.split(".")))]
            found.append((loc, msg + (f" ({'; '.join(opts)})" if opts else "")))
            continue
        elif msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
            named = re.match(r"^([a-z_]+(?:\.[a-z_0-9]+)+) ", msg)
            if named:  # a cross-field check that names its field: point at that field
                loc = loc + tuple(named[1].split("."))
                msg = msg[len(named[1]):].lstrip()
        if "input" in err and not is_key and kind not in ("missing", "extra_forbidden") and not isinstance(value, (dict, list)):
            msg += f" (got {value!r})"
        if kind == "one_of" and isinstance(value, str) and guards.is_number(value):
            msg += "; a number given as a quoted string: write it without quotes"
        found.append((loc, msg))
    return _one_per_path(doc, found)


def _option(doc, loc: tuple) -> str | None:
    """The command-line option that set data path ``loc`` of ``doc`` (``--set KEY``), if one did."""
    prefix, _ = doc.source(loc)
    return prefix[0] if len(prefix) == 1 and isinstance(prefix[0], str) and prefix[0].startswith("--") else None


def _one_per_path(doc, found: list[tuple[tuple, str]]) -> list[str]:
    """One line per field path, the messages of one path joined."""
    merged: dict[str, tuple[tuple, list[str]]] = {}
    for loc, msg in found:
        key = f"{doc.line_of(loc)}:{shown(doc, loc)}"
        merged.setdefault(key, (loc, []))[1].append(msg)
    return [line(doc, loc, "; ".join(dict.fromkeys(msgs))) for loc, msgs in merged.values()]


def shown(doc, loc: tuple) -> str:
    """The field path of data path ``loc`` in the file (through ``doc.remap``); a field in a
    section an option made is named by the option and its own path."""
    prefix, n = doc.source(loc)
    if len(prefix) == 1 and isinstance(prefix[0], str) and prefix[0].startswith("--"):
        key = prefix[0].partition(" ")[2]
        given = tuple(int(x) if x.isdigit() else x for x in key.split("."))
        # the key's own path: the longest one mapped to the option (the others are sections it made)
        own = max((k for k, t in doc.remap.items() if t == prefix), key=len, default=given)
        parts = sum(len(str(p).split(".")) if isinstance(p, str) else 1 for p in own)
        head = dotted(given[:len(given) - parts]) if len(given) > parts else ""
        loc = tuple(loc)
        if key and loc[:len(own)] != own and own[:len(loc)] != loc:   # neither the key, inside it, nor its section
            return f"{prefix[0]} ({dotted(loc, doc.data, head=head)})"
    return dotted(loc, doc.data, skip=n, head=dotted(prefix) if prefix else "")


def line(doc, loc: tuple, msg: str) -> str:
    """``file:line: field.path: msg`` for data path ``loc`` of ``doc``, with any note (an alias)."""
    note = doc.note_of(loc)
    loc = tuple(loc)
    if loc and not _option(doc, loc):  # a section of the file holding fields set by options
        given = [t[0] for k, t in doc.remap.items() if len(k) > len(loc) and k[:len(loc)] == loc and _option(doc, k)]
        note = "; ".join([*([note] if note else []), *([f"with {', '.join(dict.fromkeys(given))}"] if given else [])])
    return f"{where(doc.path, doc.line_of(loc))}: {shown(doc, loc)}: {msg}" + (f" ({note})" if note else "")
