"""A configuration error, and a parsed document with where its fields were written."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


class ConfigError(Exception):
    """A configuration problem; ``lines`` are the one-per-field messages."""

    def __init__(self, path: Path | str | None, lines: list[str]):
        self.path = Path(path) if path is not None else None
        self.lines = lines
        super().__init__("\n".join(lines))


@dataclass
class Document:
    """Parsed data, and where their fields were written: ``lines`` and ``notes`` (e.g. through an
    alias) by field paths of the *file*; ``remap`` maps a data path prefix to its path in the
    file, for data built from several places (a compare's run, a sweep's job)."""

    path: Path | None
    data: Any
    lines: dict[tuple, int] = field(default_factory=dict)  # field path -> 1-based line
    notes: dict[tuple, str] = field(default_factory=dict)
    remap: dict[tuple, tuple] = field(default_factory=dict)

    def source(self, loc: tuple) -> tuple[tuple, int]:
        """``(file path of the longest remapped prefix of loc, its length)``; ``((), 0)``
        without a remap."""
        loc = tuple(loc)
        for n in range(len(loc), -1, -1):
            if loc[:n] in self.remap:
                return self.remap[loc[:n]], n
        return (), 0

    def _up(self, table: dict, loc: tuple):
        prefix, n = self.source(loc)
        loc = prefix + tuple(loc)[n:]
        while loc:
            if loc in table:
                return table[loc]
            loc = loc[:-1]
        return table.get(())

    def within(self, data, remap: dict[tuple, tuple]) -> Document:
        """A document of ``data`` whose paths ``remap`` maps to paths of this one, and on to the
        file's; what this one maps below a target is mapped below it too, unless a longer
        path of ``remap`` covers it."""
        out = {}
        for k, t in remap.items():
            prefix, n = self.source(t)
            out[k] = prefix + t[n:]
        for k, t in remap.items():
            for s, u in self.remap.items():
                sub = k + s[len(t):]
                if len(s) > len(t) and s[:len(t)] == t and sub not in out and not any(
                        len(k) < len(r) <= len(sub) and sub[:len(r)] == r for r in remap):
                    out[sub] = u
        return Document(self.path, data, self.lines, self.notes, out)

    def line_of(self, loc: tuple) -> int | None:
        return self._up(self.lines, loc)

    def note_of(self, loc: tuple) -> str | None:
        return self._up(self.notes, loc)
