r"""``wmrctl falsify``: search the uncertain fields for the run that most violates a
requirement, in the manner of Breach and S-TaLiRo.

It minimises the robustness :math:`\rho` (:mod:`wmrctl.outputs.analysis.objectives`) over
the box; a negative :math:`\rho` is a counterexample, written as a scenario file that
``wmrctl simulate`` reruns to the same violation.  Finding none is not a proof.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

from ..engine.evaluate import Evaluator
from .._fs import verify_destination
from ..outputs.storage import folders as results
from ..outputs.analysis.objectives import margins, robustness
from ..scenario import loader
from ..scenario.search import FalsifyConfig, resolve_base
from ..scenario.search import load as load_search
from ..scenario.sweep import apply
from .search import Evaluation, members, run_search, search_folder

EXTRA = ["worst_member"]


@dataclass
class FalsifyResult:
    worst: dict
    worst_member: str
    rho: float
    violated: bool
    detail: str
    trace: object
    evaluations: int
    wall_s: float


def load(path: Path, overrides: list[str] | None = None) -> FalsifyConfig:
    """The search file, through the one YAML entry point (overrides applied, validated)."""
    return load_search(path, FalsifyConfig, overrides)


def describe(cfg: FalsifyConfig, ok: bool, t_end: float, metrics: dict) -> str:
    """Which part of the requirement a run misses, in words."""
    req = cfg.requirement
    if req.outcome_ok and not ok:
        return f"the run is not ok from t = {t_end:.4g} s (rerun the worst case to see its outcome)"
    parts = []
    pairs = [(b, op, lim) for b in req.bounds for op, lim in (("<=", b.le), (">=", b.ge)) if lim is not None]
    for (b, op, lim), m in zip(pairs, margins(metrics, req.bounds)):
        if m < 0:
            parts.append(f"{b.metric} = {metrics.get(b.metric, math.nan):.4g} against {op} {lim:g}")
    return "; ".join(parts)


def falsify(cfg: FalsifyConfig, path: Path | None, jobs: int = 1, executor: str = "local", scheduler: str | None = None,
            progress=None) -> FalsifyResult:
    t0 = time.perf_counter()
    mem = members(cfg, path)
    labels = [m.label for m in mem]

    def score(e: Evaluation):
        if e.invalid or len(e.runs) != len(mem):
            return math.inf, {"worst_member": ""}
        rhos = [robustness(ok, te, dur, m, cfg.requirement) for ok, te, dur, m in e.runs]
        i = min(range(len(rhos)), key=lambda k: rhos[k])
        return rhos[i], {"worst_member": labels[i]}

    with Evaluator(jobs, executor, scheduler) as ev:
        trace, _ = run_search(cfg, mem, ev, score, progress)
    best = trace.best()
    worst = {k: best[k] for k in trace.keys}
    violated = best["score"] < 0
    detail = ""
    if violated:
        from .search import evaluate

        with Evaluator(1, "local") as ev1:
            (e,) = evaluate(ev1, [m for m in mem if m.label == best["worst_member"]], [worst])
        ok, te, _, m = e.runs[0]
        detail = describe(cfg, ok, te, m)
    return FalsifyResult(worst, best["worst_member"], best["score"], violated, detail, trace,
                         trace.n_evaluations, time.perf_counter() - t0)


def counterexample(cfg: FalsifyConfig, path: Path | None, res: FalsifyResult) -> dict:
    """The worst case as a scenario: the base, the worst member's overrides, the values."""
    base, _ = resolve_base(cfg, path)
    member = next((m for m in cfg.scenarios if m.label == res.worst_member), None)
    data = apply(base, dict(member.set)) if member is not None else base
    data = apply(data, res.worst)
    data["name"] = f"{cfg.name}-worst"
    data["description"] = (f"Worst case found by `wmrctl falsify` ({cfg.name}), robustness {res.rho:.4g}: " +
                           ", ".join(f"{k} = {v!r}" for k, v in res.worst.items()))
    return data


def verdict(res: FalsifyResult) -> str:
    if res.violated:
        vals = ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}" for k, v in res.worst.items())
        who = "" if res.worst_member == "base" else f" on {res.worst_member}"
        return f"violated{who} with {vals}: {res.detail} (robustness {res.rho:.4g})"
    return (f"no violation found in {res.evaluations:,} evaluations (smallest robustness {res.rho:.4g}); "
            "a search, not a proof")


def falsify_to_folder(cfg: FalsifyConfig, path: Path | None, results_dir: Path, jobs: int = 1, executor: str = "local",
                      scheduler: str | None = None, command: list[str] | None = None, progress=None, plots: bool = True,
                      formats=("png",)):
    """Run the search and write its folder; return ``(folder, FalsifyResult)``."""
    from ..scenario.schema import Scenario
    from .simulate import METRICS_HEADER, measure, metrics_rows, run_scenarios

    verify_destination(results_dir)   # before the search: an unusable folder is known now, not after it
    res = falsify(cfg, path, jobs, executor, scheduler, progress)
    with search_folder("falsify", cfg, path, results_dir, res, EXTRA, command, jobs, executor) as w:
        data = counterexample(cfg, path, res)
        results.write_text(w.tmp / "worst-case.yaml",
                           "# Worst case of `wmrctl falsify`; rerun with `wmrctl simulate worst-case.yaml`.\n" +
                           loader.dump(data))
        sc = Scenario.model_validate(data)
        run = run_scenarios([sc])[0]
        measure([run])
        if res.violated and cfg.requirement.outcome_ok and run.outcome != "ok":
            # the rerun of the worst case names its outcome (the search only knew "not ok")
            res.detail = f"the run is {run.outcome} at t = {run.outcome_t:.4g} s ({run.reason})"
        results.write_text(w.tmp / "verdict.txt", verdict(res) + "\n")
        sub = w.tmp / "worst-case"
        sub.mkdir()
        results.write_columns(sub / "timeseries.csv", run.ts)
        results.write_csv(sub / "metrics.csv", METRICS_HEADER, metrics_rows([run]))
        if plots:
            t1 = time.perf_counter()
            from ..outputs.report import figures as P
            from ..outputs.report.search_figures import convergence

            overrides = P.overrides_text(w.command)
            convergence(res.trace.generations, r"robustness $\rho$ (negative: violated)",
                        f"falsify {cfg.name}: robustness per generation", w.tmp / "robustness.png", threshold=0.0,
                        subtitle=overrides, formats=formats)
            P.draw(P.standard([run], sub, sc.name, "; ".join(t for t in ("worst case found by falsify", overrides) if t)),
                   formats)
            w.plot_s = time.perf_counter() - t1
        w.extra.update(violated=res.violated, robustness=res.rho, worst=res.worst, worst_member=res.worst_member,
                       verdict=verdict(res))
    return w.path, res
