"""The paper's headline numbers (its Section 5) and ours measured against them: claims,
steady-state windows, orderings and settling-time bands, as pure functions of finished
runs (``done``: experiment -> ``(cfg, scenarios, labels, runs)``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..outputs.analysis import metrics

@dataclass(frozen=True)
class Claim:
    section: str
    what: str
    experiment: str
    run: str
    metric: str
    paper: float
    unit: str


CLAIMS = (
    Claim("5.1", "velocity response time, NNDSC", "5.1-tracking", "nndsc", "settling_time_v", 1.2, "s"),
    Claim("5.1", "velocity response time, DSC", "5.1-tracking", "dsc", "settling_time_v", 2.2, "s"),
    Claim("5.1", "heading steady-state error, NNDSC (+-)", "5.1-tracking", "nndsc", "ss_max_abs_error_phi", 0.0003, "rad"),
    Claim("5.1", "heading steady-state error, DSC (+-)", "5.1-tracking", "dsc", "ss_max_abs_error_phi", 0.003, "rad"),
    Claim("5.2", "velocity tracking error, k and c at 200 %", "5.2-robustness", "nndsc k,c x2", "ss_max_abs_error_v", 0.007, "m/s"),
    Claim("5.2", "velocity tracking error, k and c at 300 %", "5.2-robustness", "nndsc k,c x3", "ss_max_abs_error_v", 0.011, "m/s"),
    Claim("5.2", "velocity tracking error, k and c at 50 %", "5.2-robustness", "nndsc k,c x0.5", "ss_max_abs_error_v", 0.008, "m/s"),
    Claim("5.3", "heading error under friction, DSC (+-)", "5.3-friction", "dsc", "ss_max_abs_error_phi", 0.0695, "rad"),
    Claim("5.3", "heading error under friction, NNDSC (+-)", "5.3-friction", "nndsc", "ss_max_abs_error_phi", 0.0175, "rad"),
    Claim("5.3", "heading error under friction, NNDSC + observer (+-)", "5.3-friction", "nndsc-obs", "ss_max_abs_error_phi", 0.0023, "rad"),
)


HOW = {
    "settling_time_v": "first sample from which |v - v_d| stays within {band} m/s to the end",
    "ss_max_abs_error_phi": "max |phi - phi_d| over t >= {ss} s",
    "ss_max_abs_error_v": "max |v - v_d| over t >= {ss} s",
}


BANDS = (0.1, 0.05, 0.02, 0.01, 0.005, 0.003, 0.002, 1e-3, 1e-4)


WINDOW_S = 5.0  # width of the steady-state windows of the window table


ERRORS = {"ss_max_abs_error_phi": ("phi", "phi_ref"), "ss_max_abs_error_v": ("v", "v_ref")}


CLAIMS_CSV = ["kind", "claim", "paper", "ours", "unit", "ratio", "verdict", "section", "experiment", "run",
              "metric", "window_start_s", "window_end_s"]


def _by_label(runs):
    return {r.label: r for r in runs}


def claims_table(done) -> list[dict]:
    rows = []
    for c in CLAIMS:
        run = _by_label(done[c.experiment][3]).get(c.run)
        measured = run.metrics[c.metric] if run is not None else math.nan
        sc = run.scenario if run is not None else None
        how = HOW[c.metric].format(band=sc.metrics.settling_band_v if sc else "?",
                                   ss=sc.metrics.steady_state_start if sc else "?")
        ratio = measured / c.paper if not math.isnan(measured) else math.nan
        rows.append(dict(claim=c, measured=measured, ratio=ratio, how=how,
                         within3=(not math.isnan(ratio)) and (1 / 3 <= ratio <= 3), verdict=verdict(ratio)))
    return rows


def verdict(ratio: float) -> str:
    """``within_x3`` if 1/3 <= ratio <= 3, ``outside_x3`` otherwise, ``not_measured`` for NaN."""
    if math.isnan(ratio):
        return "not_measured"
    return "within_x3" if 1 / 3 <= ratio <= 3 else "outside_x3"


def windows(start: float, end: float, width: float = WINDOW_S) -> list[tuple[float, float]]:
    """Consecutive windows ``[a, a + width)`` from ``start``; the last one runs to ``end``
    and includes it, so together they are the steady-state window ``t >= start``."""
    edges = [start]
    while edges[-1] + width < end - 1e-9:
        edges.append(edges[-1] + width)
    return [(a, b) for a, b in zip(edges, edges[1:])] + [(edges[-1], math.inf)]


def window_table(done) -> list[dict]:
    """Every steady-state claim measured over each window of :func:`windows`:
    ``dict(claim, t_end, cells=[(a, b, value, ratio)])``, ``b = inf`` for the last window."""
    rows = []
    for c in CLAIMS:
        if c.metric not in ERRORS:
            continue
        run = _by_label(done[c.experiment][3]).get(c.run)
        if run is None:
            continue
        y, ref = ERRORS[c.metric]
        t = run.ts["t"]
        e = run.ts[y] - run.ts[ref]
        cells = []
        for a, b in windows(run.scenario.metrics.steady_state_start, float(t[-1])):
            value = metrics.window_max_abs(t, e, a, b)
            cells.append((a, b, value, value / c.paper))
        rows.append(dict(claim=c, t_end=float(t[-1]), cells=cells))
    return rows


def k_hat_drift(done, experiment: str = "5.1-tracking", run: str = "nndsc") -> list[tuple[float, float]]:
    """k_hat of one NN run at the window edges: what moves the window numbers."""
    r = _by_label(done[experiment][3]).get(run)
    if r is None or "k_hat" not in r.ts:
        return []
    t = r.ts["t"]
    edges = [a for a, _ in windows(r.scenario.metrics.steady_state_start, float(t[-1]))] + [float(t[-1])]
    return [(a, metrics.sample_at(t, r.ts["k_hat"], a)) for a in edges]


def window_label(a: float, b: float, t_end: float) -> str:
    return f"[{a:g}, {b:g}) s" if b != math.inf else f"[{a:g}, {t_end:g}] s"


def claims_csv_rows(done) -> list[list]:
    """``claims.csv``: one ``headline`` row per claim, then one ``window`` row per claim and window."""
    out = []
    for row in claims_table(done):
        c = row["claim"]
        run = _by_label(done[c.experiment][3]).get(c.run)
        t_end = float(run.ts["t"][-1]) if run is not None else math.nan
        start = run.scenario.metrics.steady_state_start if run is not None and c.metric in ERRORS else 0.0
        out.append(["headline", f"{c.section} {c.what}", c.paper, row["measured"], c.unit, row["ratio"],
                    row["verdict"], c.section, c.experiment, c.run, c.metric, start, t_end])
    for row in window_table(done):
        c = row["claim"]
        for a, b, value, ratio in row["cells"]:
            b_ = row["t_end"] if b == math.inf else b
            out.append(["window", f"{c.section} {c.what} on {window_label(a, b, row['t_end'])}", c.paper, value,
                        c.unit, ratio, verdict(ratio), c.section, c.experiment, c.run, c.metric, a, b_])
    return out


def orderings(done) -> list[tuple[str, bool, str]]:
    """The orderings the paper claims, each with its evidence."""
    t = _by_label(done["5.1-tracking"][3])
    f = _by_label(done["5.3-friction"][3])
    out = []
    a, b = t["nndsc"].metrics["settling_time_v"], t["dsc"].metrics["settling_time_v"]
    out.append(("5.1 NNDSC settles faster than DSC", a < b, f"{a:.3g} s < {b:.3g} s"))
    a, b = t["nndsc"].metrics["ss_max_abs_error_phi"], t["dsc"].metrics["ss_max_abs_error_phi"]
    out.append(("5.1 NNDSC steady heading error below DSC's", a < b, f"{a:.3g} < {b:.3g} rad"))
    d, n, o = (f[k].metrics["ss_max_abs_error_phi"] for k in ("dsc", "nndsc", "nndsc-obs"))
    out.append(("5.3 under friction DSC > NNDSC > NNDSC + observer", d > n > o, f"{d:.3g} > {n:.3g} > {o:.3g} rad"))
    r = f["nndsc-obs"]
    ss = r.ts["t"] >= r.scenario.metrics.steady_state_start
    corr = metrics.correlation(r.ts["d"][ss], r.ts["d_hat"][ss])
    rel = metrics.relative_rms_error(r.ts["d"][ss], r.ts["d_hat"][ss])
    out.append(("5.3 the observer's d_hat follows the friction", corr > 0.9 and rel < 0.5,
                f"correlation {corr:.3f}, rms(d - d_hat)/rms(d) = {rel:.3f} over t >= {r.scenario.metrics.steady_state_start:g} s"))
    return out


def band_table(done) -> list[tuple[float, float, float]]:
    """Settling time of DSC and NNDSC for several bands: what 'response time' can mean."""
    t = _by_label(done["5.1-tracking"][3])
    rows = []
    for band in BANDS:
        vals = []
        for k in ("nndsc", "dsc"):
            ts = t[k].ts
            vals.append(metrics.settling_time(ts["t"], ts["v"] - ts["v_ref"], band))
        rows.append((band, vals[0], vals[1]))
    return rows
