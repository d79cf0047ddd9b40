r"""What ``tune`` and ``falsify`` share: the search space, the scenario set, and the
differential-evolution driver over the batched engine.

Each generation of :func:`scipy.optimize.differential_evolution` (``vectorized=True``) runs
as one batch, every candidate times every member, on the
:class:`~wmrctl.engine.evaluate.Evaluator`'s workers.
"""
from __future__ import annotations

import math
import re
import statistics
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from collections.abc import Callable

import numpy as np
from pydantic import ValidationError

from ..engine.evaluate import Evaluator
from ..outputs.analysis.objectives import PENALTY
from ..scenario import loader, messages
from ..scenario.schema import Scenario
from ..scenario.base_scenario import member_document, options
from ..scenario.search import Bound, base_doc, resolve_base
from ..scenario.sweep import apply


@dataclass
class Space:
    """The searched box: optimiser coordinates ``u`` <-> field values."""

    keys: list[str]
    bounds: list[Bound]

    @classmethod
    def of(cls, params: dict[str, Bound]) -> Space:
        return cls(list(params), list(params.values()))

    def de_bounds(self) -> list[tuple[float, float]]:
        return [(math.log10(b.low), math.log10(b.high)) if b.scale == "log" else (b.low, b.high) for b in self.bounds]

    def coordinates(self, values: dict) -> list[float] | None:
        """``u`` of given field values, or None if one is missing or outside its interval."""
        out = []
        for key, b in zip(self.keys, self.bounds):
            v = values.get(key)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not (b.low <= v <= b.high):
                return None
            out.append(math.log10(v) if b.scale == "log" else float(v))
        return out

    def values(self, u) -> dict[str, float | int]:
        out: dict[str, float | int] = {}
        for key, b, x in zip(self.keys, self.bounds, u):
            v = 10.0 ** float(x) if b.scale == "log" else float(x)
            v = min(max(v, b.low), b.high)
            out[key] = int(round(v)) if b.integer else v
        return out


@dataclass
class Member:
    label: str
    data: dict


def members(cfg, path: Path | None) -> list[Member]:
    """The scenario set: the base with each member's overrides (the base alone if none);
    each is validated here, so a bad set is a config error before anything runs."""
    bdoc = base_doc(cfg, path)
    base, opts = bdoc.data, options(bdoc)
    if bdoc.path != path:  # a base file: its own errors at its lines (its --set at the options), before any member
        try:
            Scenario.model_validate(base)
        except ValidationError as exc:
            lines = messages.validation_lines(exc, bdoc, Scenario)
            raise loader.ConfigError(bdoc.path, [f"base: {ln}" for ln in lines]) from None
    out = []
    for i, m in enumerate(cfg.scenarios or [None]):
        label = m.label if m is not None else "base"
        src = cfg._source if cfg._source is not None else loader.Document(path, {})
        origins = {k: f"{messages.where(path, src.line_of(('scenarios', i, 'set', k)))}: scenarios[{i}].set.{k}"
                   for k in (m.set if m is not None else ())}
        data = apply(base, dict(m.set), origins) if m is not None else dict(base)
        data["name"] = re.sub(r"[^A-Za-z0-9._-]+", "_", f"{cfg.name}-{label}")[:80]
        try:
            Scenario.model_validate(data)
        except ValidationError as exc:  # reported as a config error
            doc = member_document(cfg, path, base, data, i if m is not None else None, opts)
            raise loader.ConfigError(path, [f"scenarios[{label}]: {ln}" for ln in messages.validation_lines(exc, doc, Scenario)]) from None
        out.append(Member(label, data))
    check_params(cfg, out[0], path)
    return out


def check_params(cfg, member: Member, path: Path | None) -> None:
    """Every searched field must be a number of the scenario that the schema accepts at
    both ends of its interval: a config error naming the field, before anything runs
    (instead of a search whose every candidate is invalid)."""
    from pydantic import ValidationError

    current = current_values(member, list(cfg.params))
    lines = []

    def at(key: str, msg: str) -> str:  # file:line: params.KEY (a --set params.KEY: the option)
        if cfg._source is None:
            return f"{path}: params.{key}: {msg}" if path else f"params.{key}: {msg}"
        return messages.line(cfg._source, ("params", key), msg)

    for key, b in cfg.params.items():
        if key not in current:
            lines.append(at(key, "not a field of the scenario"))
            continue
        v = current[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            lines.append(at(key, f"the field holds {v!r}, not a number to search"))
            continue
        if isinstance(v, int) and not b.integer and "nodes" in key:
            lines.append(at(key, "a whole-number field; add integer: true"))
            continue
        for end in (b.low, b.high):
            value = int(round(end)) if b.integer else end
            try:
                scenario_for(member, {key: value})
            except ValidationError as exc:
                first = exc.errors()[0]
                lines.append(at(key, f"{value:g} is outside what the schema accepts ({first['msg']})"))
                break
    if lines:
        raise loader.ConfigError(path, lines)


def current_values(member: Member, keys: list[str]) -> dict:
    """The values the member's scenario has for ``keys`` (defaults filled in)."""
    from .compare import value_at

    data = Scenario.model_validate(member.data).model_dump(mode="json")
    return {k: v for k in keys if (v := value_at(data, k)) is not None}


def scenario_for(member: Member, values: dict) -> Scenario:
    """The member's scenario with the searched fields set (raises on an invalid combination)."""
    data = apply(member.data, values)
    return Scenario.model_validate(data)


@dataclass
class Evaluation:
    """One candidate's runs on every member: ``(ok, t, duration, metrics)`` each, ``t`` the
    time of the outcome's event for a run that is not ok, else the end of the run."""

    values: dict
    runs: list[tuple[bool, float, float, dict]]
    invalid: str = ""


@dataclass
class Trace:
    """Everything a search evaluated, generation by generation."""

    keys: list[str]
    rows: list[dict] = field(default_factory=list)   # one per candidate
    generations: list[dict] = field(default_factory=list)  # best, median per generation
    n_evaluations: int = 0

    def best(self) -> dict:
        return min(self.rows, key=lambda r: (r["score"], r["generation"], r["candidate"]))


def evaluate(ev: Evaluator, members_: list[Member], candidates: list[dict]) -> list[Evaluation]:
    """Run every candidate on every member, as one batch."""
    scs, where, out = [], [], []
    for ci, values in enumerate(candidates):
        e = Evaluation(values, [])
        built = []
        for m in members_:
            try:
                built.append(scenario_for(m, values))
            except Exception as exc:  # noqa: BLE001 - an invalid combination is penalised, with its reason
                e.invalid = f"{m.label}: {str(exc).splitlines()[0]}"
                built = []
                break
        for j, sc in enumerate(built):
            scs.append(sc)
            where.append((ci, j))
        out.append(e)
    outcomes = ev.run(scs) if scs else []
    per: dict[int, list] = {}
    for (ci, _j), sc, o in zip(where, scs, outcomes):
        ok = o.outcome == "ok"
        # a run that is not ok counts from the time of its event (the engine's stop, the
        # collapse of k_hat, the loss of tracking), not from the end of the run
        t = o.t_end if ok or not math.isfinite(o.outcome_t) else o.outcome_t
        per.setdefault(ci, []).append((ok, t, sc.simulation.duration, o.metrics))
    for ci, e in enumerate(out):
        e.runs = per.get(ci, [])
    return out


def run_search(cfg, members_: list[Member], ev: Evaluator, score: Callable[[Evaluation], tuple[float, dict]],
               progress: Callable[[int, float], None] | None = None) -> tuple[Trace, object]:
    """Minimise ``score`` over ``cfg.params`` with differential evolution; return the trace
    of every candidate and scipy's result."""
    from scipy.optimize import differential_evolution

    space = Space.of(cfg.params)
    trace = Trace(space.keys)
    s = cfg.search
    n = len(space.keys)
    popsize = max(1, math.ceil(s.population / n))

    def func(X):
        U = np.atleast_2d(X).T if X.ndim == 2 else X[None, :]
        gen = len(trace.generations)
        cands = [space.values(u) for u in U]
        evals = evaluate(ev, members_, cands)
        scores = []
        for i, e in enumerate(evals):
            value, extra = score(e)
            scores.append(value)
            trace.rows.append({"generation": gen, "candidate": i, **e.values, "score": value, **extra,
                               "invalid": e.invalid})
        trace.n_evaluations += sum(len(e.runs) for e in evals)
        finite = [v for v in scores if math.isfinite(v) and v < PENALTY]  # penalised candidates apart
        best_so_far = min(r["score"] for r in trace.rows)
        trace.generations.append({"generation": gen, "best": min(scores), "median": statistics.median(finite) if finite else math.nan,
                                  "best_so_far": best_so_far, "evaluations": trace.n_evaluations,
                                  "penalised": len(scores) - len(finite)})
        if progress is not None:
            progress(gen, best_so_far)
        return np.asarray(scores, dtype=float)

    # the base scenario's own values start in the population (when inside the box): the
    # result is then never worse than what the search started from
    x0 = space.coordinates(current_values(members_[0], space.keys))
    res = differential_evolution(
        func, space.de_bounds(), vectorized=True, updating="deferred", popsize=popsize, x0=x0,
        maxiter=s.generations, seed=s.seed, polish=False, tol=0.0, atol=0.0, init="latinhypercube",
        mutation=tuple(s.mutation), recombination=s.recombination)
    return trace, res


def _history(trace: Trace, extra: list[str]) -> tuple[list[str], list[list]]:
    """``history.csv``: every candidate, with its generation's best, median and best so far."""
    gen = {g["generation"]: g for g in trace.generations}
    head = ["generation", "candidate"] + trace.keys + ["score"] + extra + ["invalid", "generation_best",
                                                                          "generation_median", "best_so_far"]
    rows = [[r["generation"], r["candidate"]] + [r[k] for k in trace.keys] + [r["score"]] +
            [r.get(k, math.nan) for k in extra] + [r["invalid"]] +
            [gen[r["generation"]][k] for k in ("best", "median", "best_so_far")] for r in trace.rows]
    return head, rows


@contextmanager
def search_folder(kind: str, cfg, path: Path | None, results_dir: Path, res, extra: list[str], command, jobs: int,
                  executor: str):
    """The folder of a tune or falsify: ``config.yaml`` (the base inline), ``history.csv``,
    what the caller writes into ``w.tmp`` (its drawing time in ``w.plot_s``), the manifest
    with the seed and the search's timings."""
    from ..outputs.storage import folders as results
    from .simulate import results_folder

    with results_folder(results_dir, kind, cfg.name, (), command) as w:
        resolved = cfg.model_dump(mode="json")
        resolved["base"], _ = resolve_base(cfg, path)
        results.write_text(w.tmp / "config.yaml", loader.dump(resolved))
        results.write_csv(w.tmp / "history.csv", *_history(res.trace, extra))
        w.extra["seed"], w.plot_s = cfg.search.seed, 0.0
        yield w
        w.timings = {"total_s": round(res.wall_s + w.plot_s, 6), "search_s": round(res.wall_s, 6),
                     "plot_s": round(w.plot_s, 6), "evaluations": res.evaluations,
                     "evaluations_per_s": round(res.evaluations / res.wall_s, 1), "workers": jobs, "executor": executor}
