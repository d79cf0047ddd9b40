r"""Objectives, constraint violations and robustness: pure functions of runs' metrics.

Robustness of a requirement with bounds :math:`m_i \le b_i` (or :math:`m_i \ge b_i`)
on one run is

.. math:: \rho = \min_i \frac{b_i - m_i}{|b_i|} \quad\text{(or } \frac{m_i - b_i}{|b_i|}\text{)},

negative when one is violated.  A run required to end ok that does not gets
:math:`\rho = -1 - (1 - t_{end}/T)`; a bound on an undefined metric counts as violated by 1.
"""
from __future__ import annotations

import math

PENALTY = 1e9  # objective of an infeasible candidate: PENALTY * (1 + total violation)


def margins(metrics: dict[str, float], bounds) -> list[float]:
    """Signed relative margin of each bound (positive: satisfied)."""
    out = []
    for b in bounds:
        m = metrics.get(b.metric, math.nan)
        for limit, sign in ((b.le, 1.0), (b.ge, -1.0)):
            if limit is None:
                continue
            if m is None or math.isnan(m):
                out.append(-1.0)
            else:
                out.append(sign * (limit - m) / abs(limit))
    return out


def robustness(ok: bool, t_end: float, duration: float, metrics: dict[str, float], requirement) -> float:
    """:math:`\rho` of one run against ``requirement`` (see the module docstring)."""
    if requirement.outcome_ok and not ok:
        frac = t_end / duration if duration > 0 and math.isfinite(t_end) else 0.0
        return -1.0 - (1.0 - min(max(frac, 0.0), 1.0))
    ms = margins(metrics, requirement.bounds)
    return min(ms) if ms else math.inf


def violation(ok: bool, metrics: dict[str, float], requirement) -> float:
    """Total amount by which a run misses ``requirement`` (0 when it satisfies it)."""
    v = 0.0
    if requirement.outcome_ok and not ok:
        v += 1.0
    v += sum(-m for m in margins(metrics, requirement.bounds) if m < 0)
    return v


def weighted(metrics: dict[str, float], terms: dict[str, float], reference: dict[str, float] | None = None) -> float:
    r""":math:`\sum_k w_k m_k` or, with a ``reference`` run, :math:`\sum_k w_k m_k / m_k^{ref}`
    (NaN if a metric is undefined)."""
    total = 0.0
    for k, w in terms.items():
        m = metrics.get(k, math.nan)
        if reference is not None:
            r = reference.get(k, math.nan)
            if not (r and math.isfinite(r)):
                return math.nan
            m = m / abs(r)
        total += w * m
    return total


def aggregate(values: list[float], how: str) -> float:
    """Over the scenario set: the worst member (``max``) or the ``mean``; NaN if any is NaN."""
    if any(math.isnan(v) for v in values):
        return math.nan
    return max(values) if how == "max" else sum(values) / len(values)


def tune_objective(runs: list[tuple[bool, dict[str, float]]], objective, constraints,
                   references: list[dict[str, float]] | None = None) -> tuple[float, float, bool]:
    """``(objective, raw objective, feasible)`` of one candidate over its scenario set.

    ``runs`` holds ``(ok, metrics)`` per member; ``references`` the base gains' metrics per
    member when the objective is normalised.  An infeasible candidate (a constraint
    missed, or an undefined objective) gets ``PENALTY * (1 + violation)``."""
    per = [weighted(m, objective.terms, references[i] if references is not None else None)
           for i, (_, m) in enumerate(runs)]
    raw = aggregate(per, objective.aggregate)
    v = sum(violation(ok, m, constraints) for ok, m in runs)
    feasible = v == 0 and not math.isnan(raw)
    return (raw if feasible else PENALTY * (1.0 + v)), raw, feasible


def log_ratio_max(measured: dict[str, dict[str, float]], targets) -> tuple[float, list[float]]:
    r"""Worst :math:`|\log(m / v)|` over ``targets`` (each names a member, a metric and a
    value), and each target's ratio :math:`m / v`; NaN (a metric undefined) counts as
    infinitely far."""
    ratios, worst = [], 0.0
    for t in targets:
        m = measured.get(t.member, {}).get(t.metric, math.nan)
        r = m / t.value if (m is not None and math.isfinite(m) and m > 0) else math.nan
        ratios.append(r)
        worst = max(worst, abs(math.log(r)) if math.isfinite(r) else math.inf)
    return worst, ratios
