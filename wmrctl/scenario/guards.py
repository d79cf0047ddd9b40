"""Guards of the YAML reader (used by :mod:`loader` only): what is refused before it is
read or built (special files, size, depth, alias expansion, duplicate keys); every limit
is in :mod:`limits`."""
from __future__ import annotations

import errno
import os
import re
import stat
from pathlib import Path

import yaml

from .._fs import link_chain
from . import limits


class Loader(yaml.SafeLoader):
    """PyYAML's safe loader, reading numbers as YAML 1.2 does (``1e-3`` is a number, not a
    string).  While composing, the nesting depth is checked before the composer recurses, and
    each alias use is recorded in ``alias_uses``: ``(id(parent node), id(key node) or index)
    -> (alias name, mark of the use)``; the node graph keeps only the anchor's mark."""

    alias_uses: dict | None = None
    depth = 0

    def compose_node(self, parent, index):
        event = self.peek_event()
        if self.alias_uses is not None and parent is not None and index is not None and isinstance(event, yaml.AliasEvent):
            self.alias_uses[(id(parent), index if isinstance(index, int) else id(index))] = (event.anchor, event.start_mark)
        opens = isinstance(event, yaml.CollectionStartEvent)
        self.depth += opens
        if self.depth > limits.MAX_YAML_DEPTH:
            raise Refused(f"nested more than {limits.MAX_YAML_DEPTH} levels deep (the limit of a config)", event.start_mark.line + 1)
        try:
            return super().compose_node(parent, index)
        finally:
            self.depth -= opens


Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag not in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
# YAML 1.1's ints and floats without base-60 (``1:20``) and leading-zero octal (``010``): such a
# value stays a string, which the strict models refuse, saying why (:func:`yaml11_number`)
Loader.add_implicit_resolver(
    "tag:yaml.org,2002:int",
    re.compile(r"^(?:[-+]?0b[0-1_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+)$"),
    list("-+0123456789"))
Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+][0-9]+)?|\.[0-9_]+(?:[eE][-+][0-9]+)?"
               r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"),
    list("-+0123456789."))
Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def load(text: str, walk=None):
    """``(walk(nodes, alias uses), data)`` of ``text`` (``(None, None)`` if empty), parsed once:
    :func:`check_nodes` on the node graph, ``walk`` reads it, then the data are built from it."""
    loader = Loader(text)
    loader.alias_uses = {}
    try:
        node = loader.get_single_node()
        if node is None:
            return None, None
        check_nodes(node)
        seen = walk(node, loader.alias_uses) if walk is not None else None
        return seen, loader.construct_document(node)
    finally:
        loader.dispose()


class Refused(Exception):
    """Input refused; ``line`` is 1-based when known."""

    def __init__(self, message: str, line: int | None = None):
        super().__init__(message)
        self.line = line


_KINDS = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def read_regular(p: Path) -> bytes:
    """The bytes of a regular file of at most ``limits.MAX_YAML_BYTES``; :class:`Refused` otherwise."""
    fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    try:
        st = os.fstat(fd)
        for test, kind in _KINDS:
            if test(st.st_mode):
                raise Refused(f"is {kind}, not a regular file; give a YAML file")
        if not stat.S_ISREG(st.st_mode):
            raise Refused("is not a regular file; give a YAML file")
        if st.st_size > limits.MAX_YAML_BYTES:
            raise Refused(f"{st.st_size:,} bytes is larger than {limits.MAX_YAML_BYTES:,} bytes (the limit of a config)")
        chunks, left = [], limits.MAX_YAML_BYTES + 1
        while left > 0:  # bounded even if the file grows while it is read
            chunk = os.read(fd, min(left, 1 << 16))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
    finally:
        os.close(fd)
    raw = b"".join(chunks)
    if len(raw) > limits.MAX_YAML_BYTES:
        raise Refused(f"larger than {limits.MAX_YAML_BYTES:,} bytes (the limit of a config)")
    return raw


def missing(p: Path) -> str | None:
    """Why ``p`` names no file (no such file, a dangling link, a link loop, ...), or ``None``."""
    try:
        os.stat(p)
        return None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            return "a symbolic link loop" + (f" ({link_chain(p)})" if p.is_symlink() else " in its path")
        if exc.errno == errno.ENOENT:
            return "no such file" + (" (a dangling symbolic link)" if p.is_symlink() else "")
        if exc.errno == errno.ENOTDIR:
            return "no such file (a part of its path is not a directory)"
        return f"cannot be read ({exc.strerror})"


def check_nodes(root) -> None:
    """Size and depth after alias expansion (an alias counts the whole tree it points to),
    recursive aliases and duplicate keys, on the node graph: linear in the text, nothing built."""
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    busy: set[int] = set()
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            busy.discard(key)
            kids = _children(node)
            size[key] = 1 + sum(size[id(k)] for k in kids)
            depth[key] = (1 if kids else 0) + max((depth[id(k)] for k in kids), default=0)
            if size[key] > limits.MAX_YAML_NODES:
                raise Refused(f"expands to more than {limits.MAX_YAML_NODES:,} values through aliases "
                              "(the limit of a config)", node.start_mark.line + 1)
            if depth[key] > limits.MAX_YAML_DEPTH:
                raise Refused(f"nested more than {limits.MAX_YAML_DEPTH} levels deep through aliases "
                              "(the limit of a config)", node.start_mark.line + 1)
            continue
        if key in size:
            continue
        if key in busy:
            raise Refused("an alias refers to the collection that contains it (a recursive structure)",
                          node.start_mark.line + 1)
        busy.add(key)
        if isinstance(node, yaml.MappingNode):
            _duplicates(node)
        stack.append((node, True))
        stack.extend((k, False) for k in _children(node) if id(k) not in size)


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [x for kv in node.value for x in kv]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _duplicates(node) -> None:
    first: dict = {}
    for k, _ in node.value:
        if not isinstance(k, yaml.ScalarNode) or k.tag == "tag:yaml.org,2002:merge":
            continue
        name, here = k.value, (k.start_mark.line + 1, k.start_mark.column + 1)
        if name in first:
            (l0, c0), (l1, c1) = first[name], here
            where = (f"first at line {l0}, again at line {l1}" if l0 != l1 else
                     f"first at line {l0} column {c0}, again at column {c1}")
            raise Refused(f"key {name!r} is given twice in one mapping ({where})", l1)
        first[name] = here


_LEADING_ZERO = re.compile(r"^[-+]?0[0-9_]+$")
_OCTAL_12 = re.compile(r"^[-+]?0o[0-7_]+$")
_BASE_60 = re.compile(r"^[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?$")


def yaml11_number(text: str) -> str | None:
    """Why a plain value that YAML 1.1 and 1.2 read as different numbers is kept as text, or ``None``."""
    if _LEADING_ZERO.match(text):
        digits = text.lstrip("+-").replace("_", "")
        sign = -1 if text.startswith("-") else 1
        octal = f" as octal ({sign * int(digits, 8)})" if set(digits) <= set("01234567") else " as text"
        as_12 = "as text" if "_" in text else f"as {sign * int(digits)}"
        return (f"a number is needed, and {text} starts with a 0: YAML 1.1 reads it{octal}, YAML 1.2 {as_12}; "
                f"write the number without the leading zero (and without quotes)")
    if _OCTAL_12.match(text):
        value = int(text.replace("0o", "").replace("_", ""), 8)
        return (f"a number is needed, and {text} is octal in YAML 1.2 ({value}) and text in YAML 1.1; "
                f"write the number in decimal ({value})")
    if _BASE_60.match(text):
        head, *rest = text.lstrip("+-").replace("_", "").split(":")
        value = float(head)
        for part in rest:
            value = value * 60 + float(part)
        value = -value if text.startswith("-") else value
        return (f"a number is needed, and {text} is a base-60 number in YAML 1.1 ({value:g}) and text in "
                f"YAML 1.2; write the number itself")
    return None


def is_number(text: str) -> bool:
    """Whether a string reads as a number (for the message on quoted numbers)."""
    try:
        float(text)
    except ValueError:
        return False
    return True
