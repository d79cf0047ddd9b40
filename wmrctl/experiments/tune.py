r"""``wmrctl tune``: the gains that minimise an objective over a scenario set.

The base scenario's own gains are the reference: run first on every member, they
normalise the objective when asked and stand beside the best candidate in the final table.
The best gains are written as a scenario file whose rerun gives the reported metrics.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

from ..engine.evaluate import Evaluator
from .._fs import verify_destination
from ..outputs.storage import folders as results
from ..outputs.analysis.objectives import PENALTY, log_ratio_max, tune_objective, violation
from ..scenario import loader
from ..scenario.search import TuneConfig, resolve_base
from ..scenario.search import load as load_search
from ..scenario.sweep import apply
from .search import Evaluation, evaluate, members, run_search, search_folder

EXTRA = ["objective_raw", "feasible"]


@dataclass
class TuneResult:
    best: dict
    best_score: float
    reference_score: float
    feasible: bool
    table: list[dict]
    trace: object
    evaluations: int
    wall_s: float


def load(path: Path, overrides: list[str] | None = None) -> TuneConfig:
    """The search file, through the one YAML entry point (overrides applied, validated)."""
    return load_search(path, TuneConfig, overrides)


def tune(cfg: TuneConfig, path: Path | None, jobs: int = 1, executor: str = "local", scheduler: str | None = None,
         progress=None) -> TuneResult:
    """Run the search; nothing is written (see :func:`tune_to_folder`)."""
    t0 = time.perf_counter()
    mem = members(cfg, path)
    with Evaluator(jobs, executor, scheduler) as ev:
        (ref,) = evaluate(ev, mem, [{}])
        refs = [m for _, _, _, m in ref.runs] if cfg.objective.normalise else None
        labels = [m.label for m in mem]

        def objective(runs):
            if cfg.objective.targets:
                worst, _ = log_ratio_max({lab: m for lab, (_, _, _, m) in zip(labels, runs)}, cfg.objective.targets)
                v = sum(violation(ok, m, cfg.constraints) for ok, _, _, m in runs)
                feasible = v == 0 and math.isfinite(worst)
                return (worst if feasible else PENALTY * (1.0 + v)), worst, feasible
            return tune_objective([(ok, m) for ok, _, _, m in runs], cfg.objective, cfg.constraints, refs)

        ref_score, _, _ = objective(ref.runs)

        def score(e: Evaluation):
            if e.invalid or len(e.runs) != len(mem):
                return math.inf, {"objective_raw": math.nan, "feasible": False}
            value, raw, feasible = objective(e.runs)
            return value, {"objective_raw": raw, "feasible": feasible}

        trace, _ = run_search(cfg, mem, ev, score, progress)
        best_row = trace.best()
        best = {k: best_row[k] for k in trace.keys}
        (again,) = evaluate(ev, mem, [best])
    table = []
    for m, (ok_r, te_r, _, mr), (ok_b, te_b, _, mb) in zip(mem, ref.runs, again.runs):
        table.append({"member": m.label, "gains": "base", "ok": ok_r, "t_end": te_r, **mr})
        table.append({"member": m.label, "gains": "best", "ok": ok_b, "t_end": te_b, **mb})
    return TuneResult(best=best, best_score=best_row["score"], reference_score=ref_score,
                      feasible=bool(best_row["feasible"]), table=table, trace=trace,
                      evaluations=trace.n_evaluations + 2 * len(mem), wall_s=time.perf_counter() - t0)


def target_rows(cfg: TuneConfig, res: TuneResult) -> list[dict]:
    """Each target with its value under the base and the best parameters, and the ratios."""
    got = {(r["member"], r["gains"]): r for r in res.table}
    rows = []
    for t in cfg.objective.targets:
        base, best = got.get((t.member, "base"), {}), got.get((t.member, "best"), {})
        mb, mx = base.get(t.metric, math.nan), best.get(t.metric, math.nan)
        rows.append({"what": t.what or f"{t.member} {t.metric}", "member": t.member, "metric": t.metric, "target": t.value,
                     "base": mb, "base_ratio": mb / t.value, "best": mx, "best_ratio": mx / t.value})
    return rows


def fit_conclusion(rows: list[dict]) -> str:
    """One sentence on how close the best parameters bring every target."""
    if not rows:
        return ""
    far = [r for r in rows if not (math.isfinite(r["best_ratio"]) and 1 / 3 <= r["best_ratio"] <= 3)]
    worst = max((abs(math.log(r["best_ratio"])) if math.isfinite(r["best_ratio"]) and r["best_ratio"] > 0 else math.inf) for r in rows)
    if not far:
        return f"a robot within these bounds reproduces all {len(rows)} numbers within a factor {math.exp(worst):.3g}"
    names = "; ".join(f"{r['what']} (ratio {r['best_ratio']:.3g})" for r in far)
    return f"no robot found within these bounds brings {len(far)} of {len(rows)} numbers within 3x: {names}"


def best_scenario(cfg: TuneConfig, path: Path | None, best: dict) -> dict:
    """The base scenario with the best values set: a file ``wmrctl simulate`` runs."""
    base, _ = resolve_base(cfg, path)
    data = apply(base, best)
    data["name"] = f"{cfg.name}-best"
    data["description"] = (f"Gains found by `wmrctl tune` ({cfg.name}): " +
                           ", ".join(f"{k} = {v!r}" for k, v in best.items()))
    return data


def tune_to_folder(cfg: TuneConfig, path: Path | None, results_dir: Path, jobs: int = 1, executor: str = "local",
                   scheduler: str | None = None, command: list[str] | None = None, progress=None,
                   plots: bool = True, formats=("png",)):
    """Run the search and write its folder; return ``(folder, TuneResult)``."""
    verify_destination(results_dir)   # before the search: an unusable folder is known now, not after it
    res = tune(cfg, path, jobs, executor, scheduler, progress)
    metric_keys = list(dict.fromkeys(list(cfg.objective.terms) + [t.metric for t in cfg.objective.targets] +
                                     [b.metric for b in cfg.constraints.bounds]))
    with search_folder("tune", cfg, path, results_dir, res, EXTRA, command, jobs, executor) as w:
        results.write_text(w.tmp / "best-scenario.yaml",
                           "# Best gains of `wmrctl tune`; rerun with `wmrctl simulate best-scenario.yaml`.\n" +
                           loader.dump(best_scenario(cfg, path, res.best)))
        results.write_csv(w.tmp / "comparison.csv", ["member", "gains", "outcome", "t_end"] + metric_keys,
                          [[r["member"], r["gains"], "ok" if r["ok"] else "not ok", r["t_end"]] +
                           [r.get(k, math.nan) for k in metric_keys] for r in res.table])
        trows = target_rows(cfg, res)
        if trows:
            results.write_csv(w.tmp / "targets.csv", list(trows[0]), [list(r.values()) for r in trows])
            results.write_text(w.tmp / "conclusion.txt", fit_conclusion(trows) + "\n")
        if plots:
            t1 = time.perf_counter()
            from ..outputs.report.figures.sets import overrides_text
            from ..outputs.report.search_figures import convergence

            convergence(res.trace.generations, "objective (lower is better)", f"tune {cfg.name}: convergence",
                        w.tmp / "convergence.png", reference=res.reference_score if math.isfinite(res.reference_score) else None,
                        log=True, subtitle=overrides_text(w.command), formats=formats)
            w.plot_s = time.perf_counter() - t1
        w.extra.update(best=res.best, conclusion=fit_conclusion(trows) or None,   # None: no targets to match
                       best_objective=res.best_score, reference_objective=res.reference_score, feasible=res.feasible)
    return w.path, res
