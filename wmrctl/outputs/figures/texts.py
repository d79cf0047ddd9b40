r"""Figure titles: the title in lines that fit the figure (never broken inside a mathtext
formula) and the second line of notes under it."""
from __future__ import annotations

TITLE_LINE_IN = 1.2 * 11 / 72.0    # one more line of the 11-pt title
SUB_LINE_IN = 1.2 * 8 / 72.0       # one more line of the 8-pt second line


def title_text(width_in: float, title: str) -> str:
    """The title in lines that fit a figure ``width_in`` wide at 11 pt bold: broken at
    spaces, never inside a ``$...$`` formula (a title with mathtext ran off the right
    edge of a narrow figure: a one-controller heatmap); widths as printed, formulas'
    commands and markup not counted."""
    width = max(40, int(width_in * 10.5))  # printed characters that fit at 11 pt bold
    if _printed_len(title) <= width:
        return title
    lines, line = [], ""
    for word in _words(title):
        if line and _printed_len(line + " " + word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    return "\n".join(lines + [line])


def _words(text: str) -> list[str]:
    """``text`` split at spaces outside ``$...$`` formulas."""
    parts = text.split("$")
    keep = "$".join(p.replace(" ", "\0") if k % 2 else p for k, p in enumerate(parts))
    return [w.replace("\0", " ") for w in keep.split(" ") if w]


def _printed_len(text: str) -> int:
    """Characters printed of ``text``: a formula's commands and markup (``\\varphi``, ``_d``,
    braces) count as one character or none, plain text as written."""
    import re

    parts = text.split("$")
    return sum(len(re.sub(r"[{}^_\\]", "", re.sub(r"\\[a-zA-Z]+", "x", p))) if k % 2 else len(p)
               for k, p in enumerate(parts))


def titles(fig, title: str, subtitle: str = "") -> None:
    """Figure title (what and which experiment) and a second line (overrides, notes),
    under the title's last line when the title takes more than one."""
    title = title_text(fig.get_figwidth(), title)
    fig.suptitle(title, x=0.01, y=0.995, ha="left", va="top", fontsize=11, fontweight="bold")
    if subtitle:
        y = 0.935 - title.count("\n") * TITLE_LINE_IN / fig.get_figheight()
        fig.text(0.01, y, _wrap(subtitle, int(fig.get_figwidth() * 16)), ha="left", va="top", fontsize=8,
                 color="0.3")


def _wrap(text: str, width: int) -> str:
    """``text`` in lines of at most ``width`` characters (8 pt), never broken inside a
    ``$...$`` formula."""
    import textwrap

    if len(text) <= width:
        return text
    parts = text.split("$")
    keep = "$".join(p.replace(" ", "\0") if k % 2 else p for k, p in enumerate(parts))   # no break in a formula
    return "\n".join(textwrap.wrap(keep, width)).replace("\0", " ")
