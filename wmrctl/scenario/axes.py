r"""Sweep axis values as lazy sequences: counted from their specification, built one by one.

``linspace(a, b, n)`` and ``range(start, stop, step)`` are never materialised; item ``i``
is computed bit for bit as ``np.linspace`` computes it:

.. math::  x_i = i \cdot \frac{b - a}{n - 1} + a \quad (x_{n-1} = b), \qquad
           r_i = \mathrm{start} + i \cdot \mathrm{step}
"""
from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from .limits import MAX_AXIS_VALUES

_NUM = r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*"
_LINSPACE = re.compile(rf"^linspace\({_NUM},{_NUM},{_NUM}\)$")
_RANGE = re.compile(rf"^range\({_NUM},{_NUM}(?:,{_NUM})?\)$")
_EXPECTED = "expected a list, 'linspace(a, b, n)' or 'range(start, stop, step)'"


class Lazy(Sequence):
    """An immutable sequence whose items are computed on access."""

    n: int

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(self.n))]
        if i < 0:
            i += self.n
        if not 0 <= i < self.n:
            raise IndexError(i)
        return self.item(i)

    def __eq__(self, other):
        if not isinstance(other, Sequence):
            return NotImplemented
        return len(other) == self.n and all(a == b for a, b in zip(self, other))

    __hash__ = None

    def item(self, i: int):  # pragma: no cover - abstract
        raise NotImplementedError


class Linspace(Lazy):
    """``np.linspace(a, b, n)``, item by item, bit for bit."""

    def __init__(self, a: float, b: float, n: int):
        self.a, self.b, self.n = a, b, n
        self.delta = b - a
        self.div = n - 1
        self.step = self.delta / self.div if self.div > 0 else math.nan

    def item(self, i: int) -> float:
        if self.div > 0 and i == self.div:
            return self.b
        if self.div <= 0:
            return float(i) * self.delta + self.a
        if self.step == 0:  # numpy's path for denormal steps (gh-5437)
            return float(i) / self.div * self.delta + self.a
        return float(i) * self.step + self.a

    def __repr__(self):
        return f"linspace({self.a!r}, {self.b!r}, {self.n})"


class Range(Lazy):
    """``start + i * step`` for ``i < n``; integers when start and step are whole."""

    def __init__(self, start: float, step: float, n: int):
        self.start, self.step, self.n = start, step, n
        self.whole = float(start).is_integer() and float(step).is_integer()

    def item(self, i: int):
        v = self.start + i * self.step
        return int(v) if self.whole else v

    def __repr__(self):
        return f"range({self.start!r}, step {self.step!r}, {self.n} values)"


def _count(what: str, n: float, where: str) -> int:
    if not math.isfinite(n) or n > MAX_AXIS_VALUES:
        raise ValueError(f"{where}: {what} has more than {MAX_AXIS_VALUES:,} values (2^53, the limit of one axis)")
    return int(n)


def parse_values(spec: Any, where: str = "") -> Sequence:
    """A list, ``linspace(a, b, n)`` or ``range(start, stop, step)`` -> a sequence of values
    (lists as given; the two forms as lazy sequences, counted without being built)."""
    if isinstance(spec, list):
        if not spec:
            raise ValueError(f"{where}: the list of values is empty")
        return spec
    if not isinstance(spec, str):
        raise ValueError(f"{where}: {_EXPECTED}, got {spec!r}")
    s = spec.strip()
    m = _LINSPACE.match(s)
    if m:
        a, b, n = float(m[1]), float(m[2]), float(m[3])
        if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(b - a)):
            raise ValueError(f"{where}: linspace({m[1]}, {m[2]}, ...) needs finite ends whose difference is finite")
        if n < 1 or n != int(n):
            raise ValueError(f"{where}: linspace needs a whole n >= 1, got {m[3]}")
        return Linspace(a, b, _count("linspace", n, where))
    m = _RANGE.match(s)
    if m:
        start, stop = float(m[1]), float(m[2])
        step = float(m[3]) if m[3] is not None else 1.0
        if step == 0:
            raise ValueError(f"{where}: range step must not be 0")
        q = (stop - start) / step
        if q < 0:
            raise ValueError(f"{where}: range({m[1]}, {m[2]}) is empty")
        if not (math.isfinite(start) and math.isfinite(stop) and math.isfinite(step)):
            raise ValueError(f"{where}: range({m[1]}, {m[2]}, ...) needs finite numbers")
        n = _count("range", math.ceil(q - 1e-9) if math.isfinite(q) else q, where)
        if n <= 0:
            raise ValueError(f"{where}: range({m[1]}, {m[2]}) is empty")
        last = start + (n - 1) * step
        if not math.isfinite(last):
            raise ValueError(f"{where}: range({m[1]}, {m[2]}, ...) reaches a non-finite value")
        return Range(start, step, n)
    raise ValueError(f"{where}: {_EXPECTED}, got {spec!r}")


def axis_length(spec: Any, where: str = "") -> int:
    """The number of values of an axis, from its specification alone."""
    return len(parse_values(spec, where))


class Rows(Lazy):
    """Every job's swept values, in a fixed order (grid with its last axis fastest, then
    zip, then random), computed from the job's index: nothing is built in advance but
    the random samples (at most ``limits.MAX_RANDOM_SAMPLES`` per parameter)."""

    def __init__(self, cfg):
        a = cfg.axes
        self.grid_keys, self.zkeys = list(a.grid), list(a.zip)
        self.rkeys = list(a.random.params) if a.random else []
        self.grid = [parse_values(a.grid[k], k) for k in self.grid_keys]
        self.zcols = [parse_values(a.zip[k], k) for k in self.zkeys]
        self.nz = len(self.zcols[0]) if self.zcols else 1
        self.nr = a.random.n if a.random else 1
        self._random = a.random
        self._rcols = None
        self.n = math.prod([len(v) for v in self.grid]) * (self.nz if self.zcols else 1) * self.nr

    def _samples(self):
        if self._rcols is None:
            r = self._random
            rng = np.random.default_rng(r.seed)
            cols = []
            for k in self.rkeys:  # one column after the other: the order the seed was recorded with
                d = r.params[k]
                if d.dist == "uniform":
                    cols.append(rng.uniform(d.low, d.high, r.n))
                elif d.dist == "log-uniform":
                    cols.append(np.exp(rng.uniform(math.log(d.low), math.log(d.high), r.n)))
                else:
                    cols.append(rng.normal(d.mean, d.std, r.n))
            self._rcols = cols
        return self._rcols

    def item(self, i: int) -> dict:
        rest, ri = divmod(i, self.nr)
        gi, zi = divmod(rest, self.nz)
        g = []
        for vals in reversed(self.grid):
            gi, k = divmod(gi, len(vals))
            g.append(vals[k])
        out = dict(zip(self.grid_keys, reversed(g)))
        out.update(zip(self.zkeys, (c[zi] for c in self.zcols)))
        if self.rkeys:
            out.update(zip(self.rkeys, (float(c[ri]) for c in self._samples())))
        return out
