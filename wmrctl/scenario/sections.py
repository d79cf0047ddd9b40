"""The sections of a file format, from its schema: which model a mapping of the data is
validated as (by its ``type`` where a tagged union holds it), and where else a field of
that name lives (``freeze_adaptation`` written under ``controller`` is a field of
``actuator``).  Used by :mod:`messages`.
"""
from __future__ import annotations

import re
import typing

from pydantic import BaseModel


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




def homes(root: type[BaseModel], key: str) -> list[tuple[str, list[str]]]:
    """Where a field named ``key`` lives in the format of ``root``: ``(dotted path, types)``,
    shortest path first; ``types`` are the types of a tagged section that have the field
    (empty: every type, or an untagged section).  A list's items are shown as ``[i]``; the
    free mappings (``dict``) hold no fields, except those a model's class attribute
    ``HOLDS`` (field name -> model) says hold a model: a compare's ``scenario``, a
    sweep's ``base``."""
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
            tags = [_tag(m) for m in having] if len(having) < len(models) else []
            found.setdefault(f"{path}.{key}" if path else key, [t for t in tags if t])
        for m in models:
            for name, f in m.model_fields.items():  # HOLDS: the model a free mapping holds (a compare's scenario)
                held = getattr(m, "HOLDS", {}).get(name)
                walk(f.annotation if held is None else held, f"{path}.{name}" if path else name, seen | {m})

    walk(root, "", frozenset())
    return sorted(found.items(), key=lambda kv: (kv[0].count(".") + kv[0].count("["), kv[0]))


def _numbered(key: str, names) -> str:
    """For a numbered key the section lacks (``m4``, ``k5``: too short for a close match),
    the section's fields of the same name and another number."""
    m = re.fullmatch(r"([A-Za-z_]+?)(\d+)", key)
    kin = sorted(n for n in names if m and re.fullmatch(re.escape(m.group(1)) + r"\d+", n))
    return f"the section has {', '.join(kin)}" if kin else ""


def _same_place(path: str, own: str) -> bool:
    """``disturbances[i].Fc`` is the place of ``disturbances.[0].Fc``."""
    return re.sub(r"\[\d+\]", "[i]", own).replace(".[", "[") == path
