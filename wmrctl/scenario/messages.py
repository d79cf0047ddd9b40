"""The words of a validation error: one line per error, ``file:line: field.path: message``.

Used by :mod:`loader` only (it re-exports :func:`validation_lines`).  The field path is the
path in the file (a document built from several places, such as a compare's run or a
sweep's job, maps its paths back through ``Document.remap``); an unknown key is checked
against the fields of the section it is in, and of the other types of that section
(``rbf`` under a ``dsc`` controller belongs to nndsc and nndsc-obs), and of the other
sections of the format (``freeze_adaptation`` under ``controller`` is a field of
``actuator``), never suggested as itself.  The errors of a plain union's members are one
line saying what the field takes (:mod:`accepts`); a check across fields
(:class:`strict.CrossFieldError`) is shown at the field the data give.  One line per field
path.
"""
from __future__ import annotations

import difflib
import re
import typing
from pathlib import Path

from pydantic import BaseModel, ValidationError

from . import accepts, guards
from .strict import CrossFieldError
from .sections import _all_fields, _choices, _numbered, _same_place, _tag, homes, section  # noqa: F401 (_choices, _tag: tests)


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
        if part == "[key]":  # the key itself is the error's place, whatever its value
            continue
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


def _shape_needed(kind: str, loc: tuple, value) -> str:
    """A single value where a section (or a list) belongs, and what to write instead."""
    names = [p for p in loc if isinstance(p, str)][-2:]
    if kind == "list_type":
        eg = "; for example [{type: friction, Fc: 1.5, B: 0.8}]" if names[-1:] == ["disturbances"] else ""
        return "a list is needed here (lines starting with '- ', or [a, b, ...])" + eg
    msg = "a section of fields is needed here (key: value lines, or {key: value, ...}), not a single value"
    if names[-1:] in (["controller"], ["disturbances"]) or names[-2:-1] == ["references"]:
        eg = (f"{{type: constant, value: {value!r}}}" if names[-2:-1] == ["references"] and type(value) in (int, float)
              else f"{{type: {value}}}" if isinstance(value, str) and _is_tag(value) else "")
        msg += f"; its 'type' is one of {_tags_for(loc)}" + (f", for example {eg}" if eg else "")
    return msg


def _is_tag(part: str) -> bool:
    from .schema import CONTROLLER_TYPES

    return part in CONTROLLER_TYPES or part in {"constant", "step", "ramp", "sine", "friction"}


def unknown_key(root: type[BaseModel], data, loc: tuple, doc=None) -> str:
    """The message of a key that its section does not have: a field of another type of
    the section (``rbf`` under dsc), a field of another section of the format (with its
    path in the file, through ``doc``), or the closest name of the section."""
    key = loc[-1] if loc else ""
    model, tp = section(root, data, loc[:-1])
    names = sorted(_all_fields(root) - {key})
    if model is not None:
        tag = _tag(model)
        owners = [_tag(m) for m in _choices(tp) if m is not model and key in m.model_fields and _tag(m)]
        if tag and owners:
            from .controllers import CONTROLLER_MODELS

            noun = f"the {tag} controller" if model in CONTROLLER_MODELS.values() else f"type {tag!r}"
            return (f"not a field of {noun}; {', '.join(owners)} {'has' if len(owners) == 1 else 'have'} it "
                    "(choose one of them as type, or remove the key)")
        names = [n for n in model.model_fields if n != key]
    guess = difflib.get_close_matches(str(key), names, n=1, cutoff=0.6)
    mean = f"did you mean '{guess[0]}'?" if guess else _numbered(str(key), names)
    own = dotted(loc, data).replace("[", ".[")
    places = [(p, t) for p, t in homes(root, key) if not _same_place(p, own)] if model is not None else []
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
    return f"{where_}; it is a field of {parent}: {shown_places[0]}{also}" + (f" (or did you mean '{guess[0]}'?)" if guess else "")


_KINDS = {bool: "a boolean", int: "an integer", float: "a number"}


def _bad_key(key) -> str:
    kind = "null" if key is None else f"{_KINDS.get(type(key), 'a ' + type(key).__name__)} ({key})"
    return f"a key must be a name (text), not {kind}; quote it if a name is meant"


def _annotation(root: type[BaseModel], data, loc: tuple):
    """The annotation of the value at data path ``loc``: a model's field, an item of a
    list or a value of a mapping (None where the schema holds free data)."""
    model, tp = section(root, data, loc[:-1]) if loc else (None, None)
    if model is not None:
        f = model.model_fields.get(loc[-1])
        return f.annotation if f is not None else None
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    return args[-1] if (origin is dict and len(args) == 2) or (origin is list and args) else None


def _at(data, loc: tuple):
    for part in loc:
        data = data.get(part) if isinstance(data, dict) else (
            data[part] if isinstance(data, list) and isinstance(part, int) and 0 <= part < len(data) else None)
    return data


def _union_member(root, data, loc: tuple) -> int | None:
    """The index in ``loc`` of a plain union's member label (``actuator.u_max.constrained-float``: 2)."""
    for i in range(len(loc) - 1, 0, -1):
        here = _at(data, loc[:i])
        if isinstance(loc[i], str) and not (isinstance(here, dict) and loc[i] in here):
            tp = _annotation(root, data, loc[:i])
            if tp is not None and accepts.is_plain_union(tp):
                return i
    return None


def _errors(exc: ValidationError, data, model) -> list[tuple[dict, tuple]]:
    """``(error, data path)`` of every error; the errors of a plain union's members become
    one error of its field, ``type`` ``union_plain`` (a member that failed inside, such as a
    mapping with a bad key, keeps its own errors instead)."""
    out, groups = [], {}
    for err in exc.errors(include_url=False):
        loc = _data_loc(data, err["loc"])
        i = _union_member(model, data, loc)
        if i is None:
            out.append((err, loc))
            continue
        if loc[:i] not in groups:
            groups[loc[:i]] = []
            out.append((None, loc[:i]))
        raw = tuple(err["loc"])
        j = raw.index(loc[i]) if loc[i] in raw else len(raw)
        groups[loc[:i]].append((err, _data_loc(data, raw[:j] + raw[j + 1:]), len(loc) > i + 1))
    merged = []
    for err, loc in out:
        if err is not None:
            merged.append((err, loc))
            continue
        group = groups[loc]
        inside = [(e, lc) for e, lc, deeper in group if deeper]
        if inside:
            merged += inside
            continue
        quoted = any(e["type"] in ("float_type", "int_type") and isinstance(e.get("input"), str) and guards.is_number(e["input"])
                     for e, _, _ in group)
        text = group[0][0].get("input")
        if quoted and isinstance(text, str) and guards.yaml11_number(text):   # 012: not quoted, read as text
            quoted = guards.yaml11_number(text).split("; ", 1)[0].replace("a number is needed, and ", "")
        what = accepts.accepts(_annotation(model, data, loc))
        merged.append(({"type": "union_plain", "msg": what, "input": group[0][0].get("input"), "quoted": quoted}, loc))
    return merged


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
    for err, loc in _errors(exc, doc.data, model):
        msg = err["msg"]
        is_key = err["type"] == "invalid_key" or (err["type"] == "string_type" and err["loc"][-1:] == ("[key]",))
        if err["type"] == "extra_forbidden":
            msg = unknown_key(model, doc.data, loc, doc)
        elif is_key:  # a key that is not text (1:, true:, null:)
            loc = loc[:-1] + (err["input"],) if err["type"] == "invalid_key" else loc
            msg = _bad_key(err["input"])
        elif err["type"] == "missing":
            msg = "required field is missing"
        elif err["type"] == "union_tag_invalid":
            loc = loc + ("type",)
            ctx = err.get("ctx", {})
            msg = f"unknown type {ctx.get('tag')!r}; expected one of {ctx.get('expected_tags')}"
        elif err["type"] in ("model_type", "model_attributes_type", "dict_type", "list_type") and not \
                isinstance(err.get("input"), list if err["type"] == "list_type" else (dict, list)):  # controller: nndsc
            msg = _shape_needed(err["type"], loc, err.get("input"))
        elif err["type"] == "union_tag_not_found":
            tags = err.get("ctx", {}).get("expected_tags") or _tags_for(loc)
            msg = f"'type' is missing; expected one of {tags}"
        elif err["type"] == "string_type" and _typed_scalar(err.get("input")):   # name: no, name: 2026-12-13
            found.append((loc, f"text is needed, and YAML reads this value as {_typed_scalar(err['input'])}; "
                               "put it in quotes to mean text"))
            continue
        elif err["type"] in ("float_type", "int_type", "bool_type") and isinstance(err.get("input"), str) \
                and guards.yaml11_number(err["input"]):   # 010, 1:20: read as text (YAML 1.1 and 1.2 differ)
            found.append((loc, guards.yaml11_number(err["input"])))
            continue
        elif err["type"] in ("float_type", "int_type", "bool_type") and isinstance(err.get("input"), str) \
                and guards.is_number(err["input"]):
            msg = f"a number given as a quoted string; write it without quotes (got {err['input']!r})"
            found.append((loc, msg))
            continue
        elif isinstance(err.get("ctx", {}).get("error"), CrossFieldError):  # shown at the field the data give
            exc_ = err["ctx"]["error"]
            at, loc, msg = loc, loc + tuple(exc_.subject.split(".")), exc_.render()
            opts = [f"{p} from {_option(doc, at + tuple(p.split('.')))}" for p in exc_.fields
                    if p != exc_.subject and _option(doc, at + tuple(p.split(".")))]
            msg += f" ({'; '.join(opts)})" if opts else ""
            found.append((loc, msg))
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
        if isinstance(err.get("quoted"), str):
            msg += f"; {err['quoted']}: write the number without the leading zero"
        elif err.get("quoted"):
            msg += "; a number given as a quoted string: write it without quotes"
        found.append((loc, msg))
    return _one_per_path(doc, found)


def _option(doc, loc: tuple) -> str | None:
    """The command-line option that set data path ``loc`` of ``doc`` (``--set KEY``), if one did."""
    prefix, _ = doc.source(loc)
    return prefix[0] if len(prefix) == 1 and isinstance(prefix[0], str) and prefix[0].startswith("--") else None


def _one_per_path(doc, found: list[tuple[tuple, str]]) -> list[str]:
    """One line per field path: two problems of one path (a key that is not text, and a
    value of the wrong kind) are one line, their messages joined."""
    merged: dict[str, tuple[tuple, list[str]]] = {}
    for loc, msg in found:
        key = f"{doc.line_of(loc)}:{shown(doc, loc)}"
        merged.setdefault(key, (loc, []))[1].append(msg)
    return [line(doc, loc, "; ".join(dict.fromkeys(msgs))) for loc, msgs in merged.values()]


def shown(doc, loc: tuple) -> str:
    """The field path of data path ``loc`` in the file (through ``doc.remap``).  A field
    beside an option's key, in a section the option created (``--set a.b.c`` makes ``a.b``,
    whose default ``a.b.d`` fails a check), is named by the option and its own path."""
    prefix, n = doc.source(loc)
    if len(prefix) == 1 and isinstance(prefix[0], str) and prefix[0].startswith("--"):
        key = prefix[0].partition(" ")[2]
        given = tuple(int(x) if x.isdigit() else x for x in key.split("."))
        # the key's own path in these data: the longest path mapped to the option (the
        # others are sections it made); a document built on a base (a search's member)
        # holds ``base.KEY`` at ``KEY``, so the option's path of ``loc`` keeps that head
        own = max((k for k, t in doc.remap.items() if t == prefix), key=len, default=given)
        parts = sum(len(str(p).split(".")) if isinstance(p, str) else 1 for p in own)
        head = dotted(given[:len(given) - parts]) if len(given) > parts else ""
        loc = tuple(loc)
        if key and loc[:len(own)] != own and own[:len(loc)] != loc:   # neither the key, inside it, nor its section
            return f"{prefix[0]} ({dotted(loc, doc.data, head=head)})"
    return dotted(loc, doc.data, skip=n, head=dotted(prefix) if prefix else "")


def line(doc, loc: tuple, msg: str) -> str:
    """``file:line: field.path: msg`` for data path ``loc`` of ``doc`` (with how the value
    was reached, e.g. through an alias)."""
    note = doc.note_of(loc)
    loc = tuple(loc)
    if loc and not _option(doc, loc):  # a section of the file holding fields set by options
        given = [t[0] for k, t in doc.remap.items() if len(k) > len(loc) and k[:len(loc)] == loc and _option(doc, k)]
        note = "; ".join([*([note] if note else []), *([f"with {', '.join(dict.fromkeys(given))}"] if given else [])])
    return f"{where(doc.path, doc.line_of(loc))}: {shown(doc, loc)}: {msg}" + (f" ({note})" if note else "")
