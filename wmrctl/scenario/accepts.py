"""What a field of a plain union accepts, in words, from its annotation.

A field such as ``u_max: Optional[Union[Literal["preset"], Pos]]`` fails in each member
of its union (pydantic gives one error per member, under its own labels
``literal['preset']``, ``constrained-float``); its message is one sentence made from the
members and their constraints: ``'preset', a number > 0 or null``.  Unions of models
(the tagged controller, disturbance and reference types) are not plain unions.
"""
from __future__ import annotations

import types
import typing

from pydantic import BaseModel

_KINDS = {bool: "true or false", int: "a whole number", float: "a number", str: "text", list: "a list",
          dict: "a mapping"}
_BOUNDS = (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="))


def members(tp) -> list:
    """The members of a union annotation (``Optional`` gives ``NoneType``); ``[tp]`` if it
    is not a union."""
    if typing.get_origin(tp) is typing.Union or isinstance(tp, types.UnionType):
        return [m for a in typing.get_args(tp) for m in members(a)]
    return [tp]


def is_plain_union(tp) -> bool:
    """Two or more members besides null, none of them a model."""
    ms = [m for m in members(tp) if m is not type(None)]
    return len(ms) > 1 and not any(isinstance(_base(m)[0], type) and issubclass(_base(m)[0], BaseModel) for m in ms)


def _base(tp) -> tuple:
    """``(type, constraints)`` of a member: ``Annotated[float, Field(gt=0)]`` -> ``(float, [Gt(0)])``."""
    meta: list = []
    while typing.get_origin(tp) is typing.Annotated:
        tp, *extra = typing.get_args(tp)
        for m in extra:
            meta += list(getattr(m, "metadata", None) or [m])
    return tp, meta


def _number(v) -> str:
    return str(v) if isinstance(v, int) else f"{v:g}"


def member(tp) -> str:
    """One member in words: ``'preset'``, ``a number > 0``, ``a whole number from 1 to 1000000000``, ``null``."""
    if tp is type(None):
        return "null"
    tp, meta = _base(tp)
    if typing.get_origin(tp) is typing.Literal:
        return " or ".join(repr(v) for v in typing.get_args(tp))
    kind = _KINDS.get(typing.get_origin(tp) or tp, getattr(tp, "__name__", str(tp)))
    bounds = {name: getattr(m, name) for m in meta for name, _ in _BOUNDS if getattr(m, name, None) is not None}
    if "ge" in bounds and "le" in bounds and len(bounds) == 2:
        return f"{kind} from {_number(bounds['ge'])} to {_number(bounds['le'])}"
    said = [f"{op} {_number(bounds[name])}" for name, op in _BOUNDS if name in bounds]
    return f"{kind} {' and '.join(said)}" if said else kind


def accepts(tp) -> str:
    """The members of union ``tp`` in words, null last: ``'preset', a number > 0 or null``."""
    ms = members(tp)
    words = [member(m) for m in ms if m is not type(None)] + (["null"] if type(None) in ms else [])
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]
