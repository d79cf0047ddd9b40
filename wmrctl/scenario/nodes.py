"""Where each value of a parsed document was written: field path -> line (used by
:mod:`loader` only).  A value reached through an alias is shown at the alias's line, with a
note naming the anchor; keys merged with ``<<`` are ordered as the constructor merges them.
"""
from __future__ import annotations

import yaml

from . import guards

_MERGE = "tag:yaml.org,2002:merge"
_STR = "tag:yaml.org,2002:str"


def _key(k, loader):
    """The key of the data for key node ``k``, as the constructor makes it."""
    if isinstance(k, yaml.ScalarNode) and k.tag != _STR:
        try:
            return loader.construct_object(k, deep=True)
        except (yaml.YAMLError, ValueError, OverflowError, TypeError):
            return k.value
    return k.value if isinstance(k, yaml.ScalarNode) else str(k)


def lines_of(root, aliases: dict) -> tuple[dict[tuple, int], dict[tuple, str]]:
    """``(lines, notes)`` of the node graph ``root``: 1-based line per field path, and a note
    for every path reached through an alias (``aliases`` as :class:`guards.Loader` records them)."""
    loader = guards.Loader("")
    lines: dict[tuple, int] = {}
    notes: dict[tuple, str] = {}
    # (node, path, use): use = (line of the alias use, alias name, anchor line) inside an expansion
    stack = [(root, (), None)]
    while stack:
        node, prefix, use = stack.pop()
        for path, child, line, via in _children(node, prefix, aliases, loader):
            inner = use
            if use is None and via is None:
                lines[path] = line
            elif use is None:
                name, mark, anchor, real = via
                inner = (mark.line + 1, name, anchor)
                lines[path] = inner[0]
                notes[path] = f"through the alias *{name}, anchor &{name} at line {anchor}" + (
                    f"; this value is at line {real}" if real is not None and real != anchor else "")
            else:
                lines[path] = use[0]
                notes[path] = f"through the alias *{use[1]}, anchor &{use[1]} at line {use[2]}" + (
                    f"; this value is at line {line}" if line != use[2] else "")
            stack.append((child, path, inner))
    return lines, notes


def _children(node, prefix, aliases, loader):
    """``(path, child node, line, via)`` of the entries of ``node``, ``via`` = ``(alias name,
    mark of its use, anchor line, value's line or None)`` through an alias; merge keys expanded."""
    if isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            a = aliases.get((id(node), i))
            yield prefix + (i,), v, v.start_mark.line + 1, a and (a[0], a[1], v.start_mark.line + 1, None)
        return
    if not isinstance(node, yaml.MappingNode):
        return
    done: set = set()
    merges = []
    for k, v in node.value:
        if k.tag == _MERGE:
            merges.append((k, v))
            continue
        key = _key(k, loader)
        done.add(key)
        a = aliases.get((id(node), id(k)))
        yield prefix + (key,), v, k.start_mark.line + 1, a and (a[0], a[1], v.start_mark.line + 1, None)
    for k, v in merges:
        seq = isinstance(v, yaml.SequenceNode)
        for j, src in enumerate(v.value if seq else [v]):
            a = aliases.get((id(v), j)) if seq else aliases.get((id(node), id(k)))
            if not isinstance(src, yaml.MappingNode):
                continue
            for sk, sv in src.value:
                key = _key(sk, loader)
                if sk.tag == _MERGE or key in done:
                    continue
                done.add(key)
                via = a and (a[0], a[1], src.start_mark.line + 1, sk.start_mark.line + 1)
                yield prefix + (key,), sv, sk.start_mark.line + 1, via
