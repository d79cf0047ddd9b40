"""``wmrctl check`` results as JUnit XML: a ``<testsuite>`` per config, a ``<testcase>`` per
value and determinism check, a drift a ``<failure>``, a config that could not run an ``<error>``.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET


def number(v, form: str = ".10g") -> str:
    """A compared value as text (``form`` ``"r"``: its repr, every digit); ``NaN`` for an undefined one."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "NaN"
    return repr(float(v)) if form == "r" else format(float(v), form)


def junit_xml(reports, seconds: dict | None = None) -> str:
    """XML text for ``reports`` (objects with ``path``, ``kind``, ``rows``, ``determinism``,
    ``error``, as :class:`wmrctl.experiments.check.ConfigReport`)."""
    seconds = seconds or {}
    root = ET.Element("testsuites", name="wmrctl check")
    totals = {"tests": 0, "failures": 0, "errors": 0}
    for rep in reports:
        suite = ET.SubElement(root, "testsuite", name=str(rep.path))
        n = f = e = 0
        if rep.error:
            case = ET.SubElement(suite, "testcase", classname=str(rep.path), name="run")
            ET.SubElement(case, "error", message=rep.error[:500]).text = rep.error
            n += 1
            e += 1
        for r in rep.rows:
            case = ET.SubElement(suite, "testcase", classname=str(rep.path), name=f"{r.run}.{r.metric}")
            n += 1
            if r.verdict != "pass":
                f += 1
                msg = f"{r.verdict}: expected {number(r.expected, 'r')}, measured {number(r.measured, 'r')} (tolerance {r.tolerance})"
                ET.SubElement(case, "failure", message=msg, type=r.verdict).text = msg
        for what, ok, detail in rep.determinism:
            case = ET.SubElement(suite, "testcase", classname=str(rep.path), name=f"determinism: {what}")
            n += 1
            if not ok:
                f += 1
                ET.SubElement(case, "failure", message=detail, type="determinism").text = detail
        suite.set("tests", str(n))
        suite.set("failures", str(f))
        suite.set("errors", str(e))
        if str(rep.path) in seconds:
            suite.set("time", f"{seconds[str(rep.path)]:.3f}")
        totals["tests"] += n
        totals["failures"] += f
        totals["errors"] += e
    for k, v in totals.items():
        root.set(k, str(v))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def report_json(reports) -> list[dict]:
    """The same content as plain data, for ``--json``."""
    out = []
    for rep in reports:
        out.append({
            "config": str(rep.path), "kind": rep.kind, "ok": rep.ok, "error": rep.error,
            "values": [{"run": r.run, "metric": r.metric, "expected": r.expected, "measured": r.measured,
                        "tolerance": r.tolerance, "verdict": r.verdict} for r in rep.rows],
            "determinism": [{"check": w, "ok": ok, "detail": d} for w, ok, d in rep.determinism],
        })
    return out
