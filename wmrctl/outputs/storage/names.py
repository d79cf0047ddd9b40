r"""Text from the file system or the command line, written into files that must be UTF-8.

A byte of a file name that is not UTF-8 reaches Python as a lone surrogate (PEP 383); every
text file shows it as U+FFFD (:func:`wmrctl._fs.readable`), and every JSON object records
the exact bytes under ``"undecodable"``: a JSON pointer (RFC 6901) mapped to the string's
bytes percent-encoded (RFC 3986), ``{"/command/2": "/data/run%FF/c.yaml"}``, which
:func:`restore` puts back.
"""
from __future__ import annotations

import os
from urllib.parse import quote_from_bytes, unquote_to_bytes

from ..._fs import LONE_SURROGATE as _LONE
from ..._fs import readable

KEY = "undecodable"


def shown(text: str) -> str:
    r"""``text`` for a terminal that takes only Unicode text: each undecodable byte as
    ``\xNN`` (``dir\xff/c.yaml``), so that a human sees which byte it is."""
    def one(m):
        c = ord(m.group())
        return f"\\x{c - 0xDC00:02x}" if 0xDC80 <= c <= 0xDCFF else f"\\u{c:04x}"

    return _LONE.sub(one, text)


def exact_form(text: str) -> str:
    """The bytes ``text`` stands for (``os.fsencode``), percent-encoded."""
    try:
        raw = os.fsencode(text)
    except UnicodeEncodeError:          # a surrogate that is no escaped byte: its UTF-8 form
        raw = text.encode("utf-8", "surrogatepass")
    return quote_from_bytes(raw, safe="/")


def exact_text(form: str) -> str:
    """The text :func:`exact_form` was made from (lone surrogates for its undecodable bytes)."""
    return os.fsdecode(unquote_to_bytes(form))


def _step(key) -> str:
    return str(key).replace("~", "~0").replace("/", "~1")


def _clean(data, pointer: str, found: dict):
    if isinstance(data, str):
        if _LONE.search(data):
            found[pointer] = exact_form(data)
            return readable(data)
        return data
    if isinstance(data, dict):
        return {(readable(k) if isinstance(k, str) else k): _clean(v, f"{pointer}/{_step(readable(str(k)))}", found)
                for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [_clean(v, f"{pointer}/{i}", found) for i, v in enumerate(data)]
    if isinstance(data, os.PathLike):
        return _clean(os.fspath(data), pointer, found)
    return data


def json_ready(data):
    """``data`` (a JSON object) with every string readable and, when any was not,
    ``"undecodable"``: pointer -> exact bytes (see the module).  A list of objects (what
    ``wmrctl runs --json`` prints) gets the key in each object."""
    if isinstance(data, list) and all(isinstance(x, dict) for x in data):
        return [json_ready(x) for x in data]
    found: dict[str, str] = {}
    out = _clean(data, "", found)
    if found and isinstance(out, dict):
        out[KEY] = {**out.get(KEY, {}), **found} if isinstance(out.get(KEY), dict) else found
    return out


def restore(data: dict) -> dict:
    """A copy of a JSON object read back, with each string named under ``"undecodable"``
    put back to its exact text (so a path in it opens the same file); the key removed."""
    import copy

    forms = data.get(KEY)
    if not isinstance(forms, dict):
        return data
    out = copy.deepcopy({k: v for k, v in data.items() if k != KEY})
    for pointer, form in forms.items():
        steps = [s.replace("~1", "/").replace("~0", "~") for s in pointer.split("/")[1:]]
        node = out
        try:
            for s in steps[:-1]:
                node = node[int(s)] if isinstance(node, list) else node[s]
            last = int(steps[-1]) if isinstance(node, list) else steps[-1]
            node[last] = exact_text(form)
        except (KeyError, IndexError, ValueError, TypeError):
            continue                    # a pointer to nothing (an edited file): the readable text stays
    return out
