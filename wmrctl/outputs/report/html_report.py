r"""A self-contained ``report.html`` (PNG figures embedded as data URIs, else linked):
figures grouped by the paper's figure numbers with captions, the claims table, notes,
the command and versions.
"""
from __future__ import annotations

import base64
import html
import math
import platform
from importlib import metadata
from pathlib import Path

CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1180px;margin:24px auto;padding:0 16px;color:#222}
h1{font-size:1.5em}h2{border-bottom:1px solid #ccc;padding-bottom:4px;margin-top:1.8em}
figure{margin:12px 0 28px}figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.92em;color:#333;margin-top:4px}
table{border-collapse:collapse;font-size:.9em;margin:8px 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}
td:first-child,th:first-child,td.l{text-align:left}.no{color:#b00;font-weight:bold}.yes{color:#070}
code,pre{background:#f4f4f4;padding:1px 4px}pre{padding:8px;white-space:pre-wrap}
nav a{margin-right:10px}
"""

PAPER_CAPTIONS = {
    "4": "Figure 4 (5.1): velocity tracking",
    "5": "Figure 5 (5.1): heading (orientation angle) tracking",
    "6": "Figure 6 (5.1): velocity tracking error",
    "7": "Figure 7 (5.1): heading tracking error",
    "8": "Figure 8 (5.2): robustness analysis, velocity error under scaled k and c",
    "9": "Figure 9 (5.3): real friction and the observer's estimate",
    "10": "Figure 10 (5.3): heading tracking error under friction",
}


def versions() -> dict[str, str]:
    """Python and the versions of the packages that made the figures and numbers."""
    out = {"python": platform.python_version()}
    for pkg in ("wmrctl", "numpy", "scipy", "numba", "matplotlib", "pydantic"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def _written(stem: Path) -> Path | None:
    """The figure's file shown: its PNG, else its SVG or PDF; None when it was not drawn."""
    return next((p for ext in (".png", ".svg", ".pdf") if (p := Path(stem).parent / (Path(stem).name + ext)).exists()),
                None)


def _img(folder: Path, p: Path) -> str:
    if p.suffix == ".png":
        data = base64.b64encode(p.read_bytes()).decode("ascii")
        return f'<img alt="{html.escape(p.name)}" src="data:image/png;base64,{data}">'
    rel = p.relative_to(folder).as_posix()
    if p.suffix == ".svg":
        return f'<img alt="{html.escape(p.name)}" src="{html.escape(rel)}">'
    return f'<a href="{html.escape(rel)}">{html.escape(rel)}</a>'


def _num(x) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "not reached"
    return f"{x:.4g}" if isinstance(x, (int, float)) else html.escape(str(x))


def _claims_html(rows) -> str:
    head = "<tr><th>section</th><th>claim</th><th>run</th><th>paper</th><th>ours</th><th>ratio</th><th>verdict</th></tr>"
    body = []
    for r in rows:
        c = r["claim"]
        verdict = r.get("verdict") or ("within x3" if r.get("within3") else "outside x3")
        bad = not r.get("within3", verdict.startswith("within"))
        body.append(
            f"<tr><td>{html.escape(str(c.section))}</td><td class=l>{html.escape(c.what)}</td>"
            f"<td class=l><code>{html.escape(c.run)}</code></td><td>{c.paper:g} {html.escape(c.unit)}</td>"
            f"<td>{_num(r['measured'])} {html.escape(c.unit)}</td><td>{_num(r['ratio'])}</td>"
            f"<td class={'no' if bad else 'yes'}>{html.escape(verdict)}</td></tr>")
    return f"<table>{head}{''.join(body)}</table>"


def write_html(folder: Path, title: str, figures, claims=None, notes=(), command=None,
               intro: str = "", name: str = "report.html") -> Path:
    """Write ``folder/name``: ``figures`` (``FigJob``) grouped by paper figure, then "Beyond
    the paper" (a figure not drawn, ``--figures paper``, is left out); ``claims`` rows of
    the claims table; ``notes`` plain-text paragraphs.
    """
    folder = Path(folder)
    groups: dict[str, list] = {}
    for j in figures:
        if (p := _written(j.stem)) is not None:
            groups.setdefault(j.paper_fig or "", []).append((j, p))
    order = sorted((k for k in groups if k), key=int) + ([""] if "" in groups else [])
    parts = [f"<!doctype html><html lang=en><head><meta charset=utf-8><title>{html.escape(title)}</title>",
             f"<style>{CSS}</style></head><body><h1>{html.escape(title)}</h1>"]
    if intro:
        parts.append(f"<p>{html.escape(intro)}</p>")
    nav = ['<a href="#claims">claims</a>'] if claims else []
    nav += [f'<a href="#fig{k}">Fig. {k}</a>' if k else '<a href="#beyond">beyond the paper</a>' for k in order]
    parts.append(f"<nav>{''.join(nav)}</nav>")
    if claims:
        parts.append('<h2 id="claims">The paper\'s numbers and ours</h2>' + _claims_html(claims))
    if notes:
        parts.append("<h2>Interpretation notes</h2>" + "".join(f"<p>{html.escape(n)}</p>" for n in notes))
    for k in order:
        head = PAPER_CAPTIONS.get(k, f"Figure {k}") if k else "Beyond the paper"
        parts.append(f'<h2 id="{"fig" + k if k else "beyond"}">{html.escape(head)}</h2>')
        for j, p in groups[k]:
            rel = Path(j.stem).relative_to(folder).as_posix()
            parts.append(f"<figure>{_img(folder, p)}<figcaption><b>{html.escape(rel)}</b>: "
                         f"{html.escape(j.caption)}</figcaption></figure>")
    v = versions()
    parts.append("<h2>How this was made</h2>")
    if command:
        parts.append(f"<pre>{html.escape(' '.join(str(a) for a in command))}</pre>")
    parts.append("<p>" + ", ".join(f"{html.escape(k)} {html.escape(val)}" for k, val in v.items()) + "</p>")
    parts.append("</body></html>\n")
    path = folder / name
    from ..storage.folders import write_text

    write_text(path, "".join(parts))   # atomic, and a failure names the file
    return path
