"""``wmrctl check``: reproducibility checks on configs that carry an ``expect:`` block.

Each config is run and every expected metric compared within ``atol + rtol * |expected|``
(``null``: undefined); a second run must give the same sha256 of every CSV (sweeps: with
one worker and with two), and a batched run must equal each scenario run alone.
``--update`` rewrites the values that moved beyond the tolerance (docs/checks.md).
"""
from __future__ import annotations

import hashlib
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..outputs.storage import folders as results
from ..outputs.analysis import metrics
from .._fs import TMP_PREFIX, write_text
from ..scenario import loader
from ..scenario.loader import detect, model_of


@dataclass
class Row:
    config: str
    run: str
    metric: str
    expected: float | None
    measured: float | None
    tolerance: str
    verdict: str  # pass, DRIFT, missing, error


@dataclass
class ConfigReport:
    path: Path
    kind: str
    rows: list[Row] = field(default_factory=list)
    determinism: list[tuple[str, bool, str]] = field(default_factory=list)
    measured: dict[str, dict[str, float]] = field(default_factory=dict)
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None and all(r.verdict == "pass" for r in self.rows) and all(ok for _, ok, _ in self.determinism)


def find_configs(paths: list[Path]) -> list[Path]:
    """YAML files under ``paths`` (recursively), sorted; results folders are skipped."""
    out = []
    for p in paths:
        p = Path(p)
        if p.is_dir():
            out += [f for f in sorted(p.rglob("*.y*ml")) if f.suffix in (".yaml", ".yml") and not any(
                part.startswith(TMP_PREFIX) for part in f.parts)]
        else:
            out.append(p)
    return out


def has_expect(path: Path) -> bool:
    try:
        doc = loader.read(path)
    except loader.ConfigError:
        return True  # let check report the error
    return isinstance(doc.data, dict) and "expect" in doc.data


def _hash_dir(d: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(d.glob("*.csv"))}


def _run_scenarios_kind(path: Path, kind: str):
    """Scenario or compare: returns (measured, artifacts hashes run1, run2, batch==single)."""
    from ..scenario.compare import scenarios as expand_compare
    from ..scenario.formats import load_compare
    from .simulate import METRICS_HEADER, measure, metrics_rows, run_scenarios

    if kind == "scenario":
        sc = loader.load(path, model_of("scenario"))
        scs, labels = [sc], [sc.name]
    else:
        cfg = load_compare(path)
        scs, labels = expand_compare(cfg, path)
    hashes, first = [], None
    for _ in range(2):
        runs = run_scenarios(scs, labels)
        measure(runs)
        first = first or runs
        with tempfile.TemporaryDirectory() as tmp:
            for r in runs:
                results.write_columns(Path(tmp) / f"timeseries-{r.label}.csv", r.ts)
            results.write_csv(Path(tmp) / "metrics.csv", METRICS_HEADER, metrics_rows(runs))
            hashes.append(_hash_dir(Path(tmp)))
    same_batch, detail = True, "single scenario"
    if len(scs) > 1:
        mismatched = []
        for sc, lab, r in zip(scs, labels, first):
            alone = run_scenarios([sc], [lab])[0]
            for k in r.ts:
                if not np.array_equal(r.ts[k], alone.ts[k], equal_nan=True):
                    mismatched.append(f"{lab}.{k}")
                    break
        same_batch = not mismatched
        detail = f"{len(scs)} runs batched = run alone" if same_batch else f"differ: {', '.join(mismatched)}"
    return {r.label: {k: r.metrics[k] for k in metrics.METRIC_COLUMNS} for r in first}, hashes, (same_batch, detail)


def _run_sweep_kind(path: Path):
    from ..scenario.sweep import expand, load
    from .sweep import run_jobs, summary_header, summary_rows

    cfg = load(path)
    jobs = expand(cfg, path)
    hashes, measured = [], None
    for workers in (1, 2):
        _, outcomes = run_jobs(cfg, path, workers, jobs)
        with tempfile.TemporaryDirectory() as tmp:
            results.write_csv(Path(tmp) / "summary.csv", summary_header(cfg), summary_rows(cfg, jobs, outcomes))
            hashes.append(_hash_dir(Path(tmp)))
        measured = measured or {j.job_id: dict(o.metrics) for j, o in zip(jobs, outcomes)}
    return measured, hashes


def _close(expected, measured, rtol, atol) -> bool:
    if expected is None:
        return measured is None or (isinstance(measured, float) and math.isnan(measured))
    if measured is None or math.isnan(measured):
        return False
    return abs(measured - expected) <= atol + rtol * abs(expected)


def check_one(path: Path) -> ConfigReport:
    """Run every check on one config file."""
    rep = ConfigReport(path=path, kind="?")
    try:
        doc = loader.read(path)
        rep.kind = kind = detect(doc.data)
        model = model_of(kind)
        cfg = loader.validate(doc, model)
        if kind == "sweep":
            measured, hashes = _run_sweep_kind(path)
            rep.determinism.append(("summary.csv with 1 and 2 workers", hashes[0] == hashes[1],
                                    "identical sha256" if hashes[0] == hashes[1] else "sha256 differs"))
        else:
            measured, hashes, (same, detail) = _run_scenarios_kind(path, kind)
            diff = [n for n in hashes[0] if hashes[0][n] != hashes[1].get(n)]
            rep.determinism.append((f"{len(hashes[0])} CSV files, two runs", not diff,
                                    "identical sha256" if not diff else f"differ: {', '.join(diff)}"))
            rep.determinism.append(("batched = single", same, detail))
    except loader.ConfigError as exc:
        rep.error = "; ".join(exc.lines)
        return rep
    rep.measured = measured
    exp = cfg.expect
    if exp is None:
        return rep
    unknown = [run for run in exp.values if run not in measured]
    if unknown:  # a label that names no run checks nothing: an error in the file, not a drift
        rep.error = (f"expect.values: {', '.join(map(repr, unknown))} name no run of this config; "
                     f"its runs are {', '.join(map(repr, measured))}")
        return rep
    tol = f"{exp.atol:g} + {exp.rtol:g}*|x|"
    for run, vals in exp.values.items():
        got = measured.get(run)
        for metric, expected in vals.items():
            if got is None or metric not in got:
                rep.rows.append(Row(str(path), run, metric, expected, None, tol, "missing"))
                continue
            m = got[metric]
            m = None if (isinstance(m, float) and math.isnan(m)) else m
            ok = _close(expected, m, exp.rtol, exp.atol)
            rep.rows.append(Row(str(path), run, metric, expected, m, tol, "pass" if ok else "DRIFT"))
    return rep


def _clean(v: float):
    return None if (isinstance(v, float) and math.isnan(v)) else float(v)


_ABSENT = object()


def _old_text(text_lines: list[str], line: int | None, key: str, value) -> str | None:
    """The source text of ``key: value`` on 1-based ``line``, if it is a plain one-line
    entry whose text reads back as ``value``; else None."""
    import re

    import yaml

    if line is None or not 0 < line <= len(text_lines):
        return None
    m = re.match(rf"^\s*{re.escape(key)}:\s+([^#{{}}\[\],]+?)\s*$", text_lines[line - 1].rstrip("\r\n"))
    if not m:
        return None
    try:
        back = yaml.safe_load(m[1])
    except yaml.YAMLError:
        return None
    same = back == value or (value is None and back is None)
    return m[1] if same and isinstance(back, (int, float, type(None))) and not isinstance(back, bool) else None


def update_file(path: Path, measured: dict[str, dict[str, float]], runs: list[str] | None = None,
                rtol: float | None = None, atol: float | None = None) -> list[str]:
    r"""Rewrite the top-level ``expect:`` block of ``path``; return the changes, one per line.

    Only values with :math:`|x_{new} - x_{old}| > atol + rtol\,|x_{old}|` are rewritten (a
    value within keeps its text); new metrics are added, gone ones removed; an unchanged
    file is not written.
    """
    import yaml

    text = path.read_text(encoding="utf-8")
    doc = loader.parse(text, path)
    text_lines = text.splitlines(keepends=True)
    old = doc.data.get("expect") or {}
    old_vals = old.get("values") or {}
    new_rtol = rtol if rtol is not None else old.get("rtol", 1e-6)
    new_atol = atol if atol is not None else old.get("atol", 1e-9)
    keep_runs = runs or list(old_vals) or list(measured)
    new_vals: dict[str, dict] = {}
    kept_text: dict[tuple[str, str], str] = {}
    changes = []
    for run in keep_runs:
        if run not in measured:
            continue
        before_run = old_vals.get(run) or {}
        vals = new_vals[run] = {}
        for k, v in measured[run].items():
            v = _clean(v)
            before = before_run.get(k, _ABSENT)
            if before is not _ABSENT and (before is None or isinstance(before, (int, float))) and \
                    _close(before, v if v is not None else math.nan, new_rtol, new_atol):
                vals[k] = before
                src = _old_text(text_lines, doc.lines.get(("expect", "values", run, k)), k, before)
                if src is not None:
                    kept_text[(run, k)] = src
            else:
                vals[k] = v
                changes.append(f"{path}: {run}.{k}: {'absent' if before is _ABSENT else before} -> {v}")
        changes += [f"{path}: {run}.{k}: {before_run[k]} -> removed (no longer measured)" for k in before_run if k not in vals]
    changes += [f"{path}: {run}: removed (no longer measured)" for run in old_vals if run not in new_vals]
    if not changes and old and new_rtol == old.get("rtol") and new_atol == old.get("atol"):
        return []  # every value within tolerance, same tolerances: the file is left as it is
    block = {"expect": {"rtol": new_rtol, "atol": new_atol, "values": new_vals}}
    block_text = yaml.safe_dump(block, sort_keys=False, default_flow_style=False)
    if kept_text:  # put back the old text of every value that stayed within tolerance
        blines = block_text.splitlines(keepends=True)
        where = loader.parse(block_text).lines
        for (run, k), src in kept_text.items():
            i = where[("expect", "values", run, k)] - 1
            head = blines[i][: blines[i].index(f"{k}:") + len(k) + 1]
            blines[i] = f"{head} {src}\n"
        block_text = "".join(blines)
    lines = text.splitlines(keepends=True)
    start = next((i for i, ln in enumerate(lines) if ln.startswith("expect:")), None)
    if start is not None:
        if start > 0 and lines[start - 1].startswith("# Expected metrics for `wmrctl check`"):
            start -= 1
        first_body = start + 2 if lines[start].startswith("#") else start + 1
        end = next((j for j in range(first_body, len(lines))
                    if lines[j].strip() and not lines[j].startswith((" ", "#", "\t"))), len(lines))
        lines = lines[:start] + lines[end:]
    body = "".join(lines).rstrip("\n") + "\n"
    body += "# Expected metrics for `wmrctl check`; regenerate with `wmrctl check --update`.\n"
    body += block_text
    # atomic: a full disk, a read-only file or a kill leaves the file as it was, byte for byte
    write_text(path, body)
    return changes
