"""Differences between two results folders: config as dotted paths, metrics as deltas."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

MISSING = object()


def flatten(data: Any, prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}, "l": [x, y]}`` -> ``{"a.b": 1, "l.0": x, "l.1": y}``; an empty
    mapping or list is kept as a value."""
    out: dict[str, Any] = {}
    if isinstance(data, dict) and data:
        for k, v in data.items():
            out.update(flatten(v, f"{prefix}{k}."))
    elif isinstance(data, list) and data:
        for i, v in enumerate(data):
            out.update(flatten(v, f"{prefix}{i}."))
    else:
        out[prefix[:-1]] = data
    return out


@dataclass
class Change:
    path: str
    a: Any
    b: Any


def config_changes(a: dict, b: dict, ignore: tuple[str, ...] = ("name", "description")) -> list[Change]:
    """Every dotted path whose value differs between two configs (added and removed too)."""
    fa, fb = flatten(a), flatten(b)
    out = []
    for key in sorted(set(fa) | set(fb)):
        if key in ignore:
            continue
        va, vb = fa.get(key, MISSING), fb.get(key, MISSING)
        if not _same(va, vb):
            out.append(Change(key, va, vb))
    return out


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return a == b


@dataclass
class Delta:
    run: str
    metric: str
    a: float
    b: float

    @property
    def absolute(self) -> float:
        return self.b - self.a

    @property
    def relative(self) -> float:
        """(b - a) / |a|; NaN when a is 0 or either is undefined."""
        if math.isnan(self.a) or math.isnan(self.b) or self.a == 0:
            return math.nan
        return (self.b - self.a) / abs(self.a)


def metric_deltas(a: dict[str, dict[str, float]], b: dict[str, dict[str, float]]) -> list[Delta]:
    """Per run label present in both, per metric present in both: the change from a to b."""
    out = []
    for run in a:
        if run not in b:
            continue
        for metric, va in a[run].items():
            if metric in b[run]:
                out.append(Delta(run, metric, va, b[run][metric]))
    return out
