r"""Which figures a folder gets, as :class:`FigJob` lists (plain data, no
matplotlib): one simulate run, a compare, the paper's reproduction, a sweep.

Each figure gets the series of the runs it shows, each with its own columns; a figure
with nothing to show (no disturbance, no observer, no adaptive gain) is not listed.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .style import SYMBOL, colour

@dataclass
class FigJob:
    """One figure to draw: the drawing function's name in :data:`DRAW`, its arguments, the
    file stem, and what the report says about it."""

    kind: str
    stem: Path
    kwargs: dict = field(default_factory=dict)
    paper_fig: str = ""          # "4".."10", or "" for a figure beyond the paper
    caption: str = ""


@dataclass
class Series:
    """One finished run as a figure sees it: columns, controller, outcome."""

    label: str
    controller: str
    ts: dict
    outcome: str = "ok"
    outcome_t: float | None = None
    note: str = ""
    slot: int | None = None      # the run's place among the runs of its folder: its colour and line style there


    @property
    def ok(self) -> bool:
        return self.outcome == "ok"


def outcome_of(run) -> tuple[str, float | None]:
    """``(outcome, time)`` of a run: its ``outcome`` when it has one, else status/t_end."""
    o = getattr(run, "outcome", None)
    if o is None:
        status = getattr(run, "status", "ok")
        return status, (None if status == "ok" else float(getattr(run, "t_end", np.nan)))
    if isinstance(o, str):
        name = o
        t = getattr(run, "outcome_t", None)
        if t is None:
            t = getattr(run, "t_outcome", None)
    else:
        name = next((str(getattr(o, a)) for a in ("name", "kind", "outcome", "value") if hasattr(o, a)), str(o))
        t = next((getattr(o, a) for a in ("t", "time", "t_event") if getattr(o, a, None) is not None), None)
    if name != "ok" and t is None:
        t = float(getattr(run, "t_end", np.nan))
    return name, (None if t is None or name == "ok" else float(t))


def series(run, label: str | None = None) -> Series:
    """A :class:`Series` from an engine ``Run`` (its own columns, never another run's)."""
    name, t = outcome_of(run)
    return Series(label=label or run.label, controller=run.scenario.controller.type, ts=run.ts,
                  outcome=name, outcome_t=t)


ZOOM = (0.0, 2.0)


def reference_path(ts) -> tuple[np.ndarray, np.ndarray]:
    r"""Path of the reference, x_d' = v_d cos(phi_d), y_d' = v_d sin(phi_d), from the run's
    start point (trapezoidal sums of the sampled references; drawn, not measured)."""
    t, v, p = ts["t"], ts["v_ref"], ts["phi_ref"]
    dt = np.diff(t)
    fx, fy = v * np.cos(p), v * np.sin(p)
    x = np.concatenate([[0.0], np.cumsum(0.5 * dt * (fx[1:] + fx[:-1]))]) + ts["x"][0]
    y = np.concatenate([[0.0], np.cumsum(0.5 * dt * (fy[1:] + fy[:-1]))]) + ts["y"][0]
    return x, y


def _has_dist(run) -> bool:
    return bool(getattr(run.scenario, "disturbances", None))


def _is_nn(run) -> bool:
    return run.scenario.controller.type.startswith("nndsc")


def _k_nominal(run):
    try:
        return float(run.scenario.plant.k)
    except (AttributeError, TypeError, ValueError):
        return None


def k_bounds(run) -> tuple[float, float] | None:
    """``(k_min, k_max)`` of a run's k_hat safeguard, None under the printed law (26)/(33)."""
    kp = getattr(run.scenario.controller, "k_projection", None)
    if kp is None or not kp.enabled:
        return None
    lo, hi = run.scenario.k_bounds
    return float(lo), float(hi)


def u_limits(run) -> tuple[float, float, float, float] | None:
    """``(u_r_min, u_r_max, u_l_min, u_l_max)`` at the plant input, None without saturation."""
    lim = run.scenario.u_limits
    return None if lim is None else tuple(float(v) for v in lim)


def _scale(run) -> tuple:
    p = getattr(run.scenario, "plant", None)
    return tuple(float(getattr(p, f, 1.0) or 1.0) for f in ("k_scale", "c_scale"))


def slots(pairs) -> dict:
    r"""One slot (colour and line style) per run label for every figure of a folder whose
    runs share a controller (plant variants): ``pairs`` of ``(label, run)``, ordered by
    the plant's (k_scale, c_scale), then as given.  Fig. 8 (with its x1 baseline) and
    k_hat, inputs, path of the same folder then draw each variant alike."""
    order = sorted(range(len(pairs)), key=lambda i: (_scale(pairs[i][1]), i))
    return {pairs[i][0]: n for n, i in enumerate(order)}


def folder_series(runs, slot_of: dict | None = None) -> list[Series]:
    """The runs' :class:`Series` for the figures of one folder: each with its slot
    (``slot_of``, label -> slot; by default :func:`slots` when the runs share a
    controller, else their order), so a run looks the same in every figure."""
    S = [series(r) for r in runs]
    variant = len({s.controller for s in S}) < len(S)    # variants share a controller: colour by slot
    slot_of = slot_of or (slots([(r.label, r) for r in runs]) if variant else {s.label: i for i, s in enumerate(S)})
    for s in S:
        s.slot = slot_of.get(s.label)
        if variant:
            s.controller = "variant"
    return S


def overlay(runs, folder: Path, signals, experiment: str, subtitle: str = "") -> FigJob:
    """The overlay of ``signals`` of ``runs`` (``wmrctl plot --signals``), each run as in
    the folder's other figures."""
    names = ", ".join(SYMBOL.get(s, (s,))[0] for s in signals)
    return FigJob("overlay", Path(folder) / f"overlay-{'-'.join(signals)}", dict(
        runs=folder_series(runs), signals=list(signals), title=f"{experiment}: {names} against time",
        subtitle=subtitle), "", "The chosen signals of every run, overlaid.")


def standard(runs, folder: Path, experiment: str, subtitle: str = "", paper: dict | None = None,
             ss_start: float | None = None, path_plot: bool = True, slot_of: dict | None = None) -> list[FigJob]:
    """Figures 4-7 (or 10 under a disturbance), 9 with an observer, k_hat, inputs, path.

    Runs that share a controller are coloured by their slot (``slot_of``, label -> slot;
    by default :func:`slots` of ``runs``)."""
    folder = Path(folder)
    paper = paper or {}
    S = folder_series(runs, slot_of)
    ss = runs[0].scenario.metrics.steady_state_start if ss_start is None else ss_start
    dist = any(_has_dist(r) for r in runs)
    head = f"{experiment}: " if experiment else ""
    jobs = [
        FigJob("tracking", folder / "fig4_velocity", dict(
            runs=S, col="v", ref="v_ref", title=f"{head}velocity tracking (cf. paper Fig. 4)", subtitle=subtitle,
            zoom=ZOOM), "4", "Velocity v against its reference v_d; the right panel zooms on the start-up, "
            "where the controllers differ."),
        FigJob("tracking", folder / "fig5_heading", dict(
            runs=S, col="phi", ref="phi_ref", title=f"{head}heading tracking (cf. paper Fig. 5)", subtitle=subtitle,
            zoom=ZOOM, error_panel=True), "5", "Heading phi against its reference phi_d; the lower row is the error "
            "phi - phi_d, invisible on the upper scale."),
        FigJob("error", folder / "fig6_velocity_error", dict(
            runs=S, col="v", ref="v_ref", title=f"{head}velocity error (cf. paper Fig. 6)", subtitle=subtitle,
            zoom=(0.0, 2.5), ss_start=ss, paper=paper.get("6"), paper_panel="transient"), "6",
            "Velocity error: the transient panel carries the paper's response times as vertical lines; "
            "compare where each curve enters its band."),
    ]
    if dist:
        jobs.append(FigJob("error", folder / "fig10_heading_error_friction", dict(
            runs=S, col="phi", ref="phi_ref", title=f"{head}heading error under the disturbance (cf. paper Fig. 10)",
            subtitle=subtitle, zoom=ZOOM, ss_start=ss, paper=paper.get("10")), "10",
            "Heading error under friction; the steady-state panel carries the paper's \u00b1 bands per controller."))
    else:
        jobs.append(FigJob("error", folder / "fig7_heading_error", dict(
            runs=S, col="phi", ref="phi_ref", title=f"{head}heading error (cf. paper Fig. 7)", subtitle=subtitle,
            zoom=ZOOM, ss_start=ss, paper=paper.get("7")), "7",
            "Heading error; the steady-state panel carries the paper's \u00b1 bands per controller."))
    obs = [s for s, r in zip(S, runs) if r.scenario.has_observer and _has_dist(r)]
    for s in obs:
        suffix = "" if len(obs) == 1 else "-" + _slug(s.label)
        who = "" if s.label == experiment else f", {s.label}"    # a single run is the experiment
        jobs.append(FigJob("disturbance", folder / f"fig9_disturbance_observer{suffix}", dict(
            obs=s, title=f"{head}real and observed disturbance{who} (cf. paper Fig. 9)", subtitle=subtitle, zoom=ZOOM),
            "9", "d and d\u0302 of the observer run, and the observer error d \u2212 d\u0302 (lower row); d = \u2212F, "
            "the paper plots F."))
    job = k_hat_job(S, runs, folder, head, subtitle)
    if job is not None:
        jobs.append(job)
    jobs.append(FigJob("inputs", folder / "inputs", dict(
        runs=S, title=f"{head}wheel inputs (4)", subtitle=subtitle, ss_start=ss,
        **({"u_limits": {s.label: u_limits(r) for s, r in zip(S, runs)}} if any(u_limits(r) for r in runs) else {})),
        "", "Wheel voltages: the start-up spike (left) and the steady part on its own scale (right); with "
        "saturation, the commanded voltages (thin dashed) beside the applied ones, and the limits."))
    if path_plot:
        jobs.append(FigJob("path", folder / "path", dict(
            runs=S, title=f"{head}path in the plane", subtitle=subtitle, reference=reference_path(runs[0].ts)), "",
            "Path of each run against the reference path integrated from v_d and phi_d."))
    return jobs


def k_hat_job(S: list[Series], runs, folder: Path, head: str, subtitle: str = "") -> FigJob | None:
    """The k_hat figure of the NN runs among ``runs`` (``S``: their series, in the same
    order), None without one."""
    nn = [(s, r) for s, r in zip(S, runs) if _is_nn(r)]
    if not nn:
        return None
    return FigJob("k_hat", Path(folder) / "k_hat", dict(
        runs=[s for s, _ in nn], title=f"{head}adaptive gain " + r"$\hat k$ (26)/(33)", subtitle=subtitle,
        k_nominal=_k_nominal(nn[0][1]), k_bounds={s.label: k_bounds(r) for s, r in nn}), "",
        "The NN controllers' estimate k\u0302 against the nominal k (and the safeguard's k_min, k_max where "
        "it is on), and the norms of the RBF weights; a drift of k\u0302 toward 0 is the paper's weakness.")


def variant_series(runs, baseline=None, slot_of: dict | None = None) -> list[tuple[Series, object]]:
    """``(series, run)`` of plant variants sharing a controller, with the x1 ``baseline``
    run (labelled :func:`baseline_label`) among them when given, sorted by the plant's
    (k_scale, c_scale); each coloured by its slot (``slot_of``; by default :func:`slots`
    of the baseline and the runs), so Fig. 8 and k_hat draw each variant alike."""
    base = [] if baseline is None else [(baseline_label(baseline.scenario.controller.type), baseline)]
    pairs = base + [(r.label, r) for r in runs]
    slot_of = slot_of or slots(pairs)
    pairs.sort(key=lambda p: (_scale(p[1]), 0))
    out = []
    for lab, r in pairs:
        s = series(r, lab)
        s.controller = "variant"   # the variants share a controller: colours by slot
        s.slot = slot_of.get(lab)
        out.append((s, r))
    return out


def variants_k_hat(runs, folder: Path, experiment: str, subtitle: str = "", baseline=None,
                   slot_of: dict | None = None) -> list[FigJob]:
    """The k_hat figure of plant variants, with the x1 ``baseline`` run when given, each
    variant in its colour and line style of Fig. 8 (:func:`variant_series`)."""
    pairs = variant_series(runs, baseline, slot_of)
    job = k_hat_job([s for s, _ in pairs], [r for _, r in pairs], folder, f"{experiment}: " if experiment else "",
                    subtitle)
    return [] if job is None else [job]


def baseline_label(ctype: str) -> str:
    return f"{ctype} k,c x1 (nominal)"


def variants(runs, folder: Path, experiment: str, subtitle: str = "", paper: list | None = None,
             baseline=None, ss_start: float | None = None, slot_of: dict | None = None) -> list[FigJob]:
    """Figure 8: velocity error of the plant variants, one file per controller, sorted
    by scale, with a x1 baseline when one is given (``baseline``: a run).  Each run's
    colour is its slot (``slot_of``; by default :func:`slots` of the runs and baseline)."""
    jobs = []
    ss = runs[0].scenario.metrics.steady_state_start if ss_start is None else ss_start
    if slot_of is None:
        base = [] if baseline is None else [(baseline_label(baseline.scenario.controller.type), baseline)]
        slot_of = slots(base + [(r.label, r) for r in runs])
    for ctype in dict.fromkeys(r.scenario.controller.type for r in runs):
        sel = [r for r in runs if r.scenario.controller.type == ctype]
        base = baseline if baseline is not None and baseline.scenario.controller.type == ctype else None
        S = [s for s, _ in variant_series(sel, base, slot_of)]
        marks = None
        if paper:
            by = {s.label: (i, s) for i, s in enumerate(S)}
            order = {s.label: i for i, s in enumerate(S)}     # the legend in the curves' order
            marks = [dict(p, colour=colour(by[p["run"]][1], by[p["run"]][0]))
                     for p in sorted(paper, key=lambda p: order.get(p.get("run"), len(S))) if p.get("run") in by]
        suffix = "" if len({r.scenario.controller.type for r in runs}) == 1 else "-" + _slug(ctype)
        jobs.append(FigJob("error", Path(folder) / f"fig8_velocity_error_variants{suffix}", dict(
            runs=S, col="v", ref="v_ref", title=f"{experiment}: velocity error of the plant variants, {ctype} (cf. paper Fig. 8)",
            subtitle=subtitle, zoom=ZOOM, ss_start=ss, paper=marks), "8",
            "Velocity error when the true k and c are scaled; the steady-state panel carries the paper's "
            "0.007 / 0.011 / 0.008 m/s as bands in each variant's colour."))
    return jobs


def compare(runs, folder: Path, name: str, subtitle: str = "", variants_figure: bool = False) -> list[FigJob]:
    """A compare folder: the standard figures over all runs, and Figure 8 with variants."""
    slot_of = slots([(r.label, r) for r in runs])
    jobs = standard(runs, folder, name, subtitle, slot_of=slot_of)
    labels = {r.label for r in runs}
    if variants_figure or len(labels) > len({r.scenario.controller.type for r in runs}):
        jobs += variants(runs, folder, name, subtitle, slot_of=slot_of)
    return jobs


def _slug(label: str) -> str:
    import re

    return re.sub(r"[^A-Za-z0-9._-]+", "_", label).strip("_") or "run"


def overrides_text(command) -> str:
    """The ``--set`` overrides of a command line, for a figure's second title line."""
    out, argv = [], list(command or [])
    for i, a in enumerate(argv):
        if a in ("--set", "-s", "--base-set") and i + 1 < len(argv):
            out.append(argv[i + 1])
        elif a.startswith("--set="):
            out.append(a[len("--set="):])
    return ("overrides: " + ", ".join(out)) if out else ""


