"""What every config model shares: unknown keys refused, no NaN or inf, defaults validated,
and strict types: a number given as a quoted string ("20") or a boolean given for a number
is an error, not silently converted (pydantic's strict mode; an integer is still a valid float)."""
from __future__ import annotations

import re
import typing
from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError, WrapValidator
from pydantic_core import PydanticCustomError

NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,79}$")


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_default=True, strict=True)


Pos = Annotated[float, Field(gt=0)]
NonNeg = Annotated[float, Field(ge=0)]


def one_of(tp, words: str):
    """Annotation ``tp`` (a union of plain kinds) whose value no member takes is one error
    (type ``one_of``) worded ``words``, not one per member; a member that failed inside
    its value keeps its own errors."""
    def one(value, handler):
        try:
            return handler(value)
        except ValidationError as exc:
            if any(len(e["loc"]) > 1 for e in exc.errors()):
                raise
            raise PydanticCustomError("one_of", words) from None
    return Annotated[tp, WrapValidator(one)]


_KINDS = {int: "a whole number", float: "a number"}
_BOUNDS = (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="))


def _said(tp) -> str:
    """A number type in words, from its constraints: ``a number > 0``, ``a whole number from 1 to 10``."""
    tp, *meta = typing.get_args(tp) if typing.get_origin(tp) is Annotated else (tp,)
    bounds = {n: getattr(m, n) for f in meta for m in (getattr(f, "metadata", None) or [f]) for n, _ in _BOUNDS
              if getattr(m, n, None) is not None}
    num = {k: str(v) if isinstance(v, int) else f"{v:g}" for k, v in bounds.items()}
    if set(bounds) == {"ge", "le"}:
        return f"{_KINDS[tp]} from {num['ge']} to {num['le']}"
    return " ".join([_KINDS[tp], " and ".join(f"{op} {num[n]}" for n, op in _BOUNDS if n in bounds)]).strip()


BaseRef = one_of(Union[str, dict[str, typing.Any]], "text or a mapping")
"""A base scenario: a path to its file (relative to the file that names it), or inline."""


class PresetOr:
    """``PresetOr[Pos]``: ``'preset'`` (the robot preset's value) or a number of that type;
    ``PresetOr[Pos, None]``: or null.  A value neither takes is one error saying what the
    field takes: ``'preset', a number > 0 or null``."""

    def __class_getitem__(cls, args):
        tp, *null = args if isinstance(args, tuple) else (args,)
        words = ["'preset'", _said(tp)] + ["null"] * bool(null)
        return one_of(Union[(Literal["preset"], tp, *null)], ", ".join(words[:-1]) + " or " + words[-1])


class CrossFieldError(ValueError):
    r"""A check across fields: ``text`` holds ``{a.b}`` for each dotted path of ``fields``
    (path -> value).  Shown at the first of ``fields`` the data give, whose value begins the
    sentence; the others read ``a.b = value`` (``the default a.b = value`` if not given)."""

    _FIELD = re.compile(r"\{([A-Za-z_][A-Za-z_0-9]*(?:\.[A-Za-z_][A-Za-z_0-9]*)*)\}")

    def __init__(self, model: BaseModel, text: str, fields: dict[str, object]):
        self.text, self.fields = text, fields
        self.given = {p: _given(model, p) for p in fields}
        super().__init__(self.render(named=True))

    def __reduce__(self):  # pickled (to another process) as the plain ValueError it reads as
        return ValueError, (str(self),)

    @property
    def subject(self) -> str:
        """The path the error is shown at."""
        return next((p for p in self.fields if self.given[p]), next(iter(self.fields)))

    def render(self, named: bool = False) -> str:
        def one(m):
            p, v = m[1], self.fields[m[1]]
            v = f"{v:g}" if isinstance(v, float) else v
            if p == self.subject and m.start() == 0 and not named:  # the sentence's subject: the path is the bullet's
                return f"{v}" + ("" if self.given[p] else " (the default)")
            return ("" if self.given[p] else "the default ") + f"{p} = {v}"

        return self._FIELD.sub(one, self.text)


def _given(model: BaseModel, path: str) -> bool:
    """Whether the data gave the field at dotted ``path`` of ``model`` (not its default)."""
    cur = model
    for part in path.split("."):
        if not isinstance(cur, BaseModel) or part not in cur.model_fields_set:
            return False
        cur = getattr(cur, part)
    return True
