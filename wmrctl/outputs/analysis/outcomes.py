r"""Outcomes: one verdict per run, a pure function of its finished, sampled trajectory.

Every run gets exactly one outcome, with the time of its event (the first sample at
which the condition holds; for ``diverged``, the engine's step time):

``diverged``
    the engine stopped the run because its state became non-finite or left
    ``|x| < simulation.divergence_limit``; or a sample of v, phi, omega, alpha_f (and
    k_hat for the NN controllers) is non-finite or at least that limit.
``adaptation_collapsed`` (NNDSC and NNDSC-obs only)
    .. math:: \hat k(t) \le f\,k_\text{nominal}, \qquad f = \texttt{metrics.k\_hat\_collapse\_fraction}

    at any sample of the run (under (26)/(33) k_hat decays towards 0 once S1 ~ 0).
``lost_tracking``
    .. math:: |v - v_d| > \min(b_v,\; q \max |v_d|) \quad\text{or}\quad
              |\varphi - \varphi_d| > \texttt{metrics.tracking\_bound\_phi}

    at any sample with ``t >= metrics.steady_state_start`` (after the settling window);
    b_v = ``metrics.tracking_bound_v`` (m/s), q = ``metrics.tracking_bound_v_fraction``
    and max |v_d| over that window (b_v alone when q max |v_d| = 0); the reason says the
    largest error, the excursions and whether the run came back within the bounds.
``ok``
    none of the above.

Precedence: ``diverged > adaptation_collapsed > lost_tracking > ok`` (a collapse causes the
tracking loss that follows it); the reason lists every event that holds.  A sweep job whose
worker raised is ``failed``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

OK = "ok"
DIVERGED = "diverged"
ADAPTATION_COLLAPSED = "adaptation_collapsed"
LOST_TRACKING = "lost_tracking"
FAILED = "failed"
PRECEDENCE = (DIVERGED, ADAPTATION_COLLAPSED, LOST_TRACKING)
"""Outcomes of a trajectory other than ``ok``, most severe first."""
OUTCOMES = (OK,) + PRECEDENCE
"""Every outcome a trajectory can have."""
JOB_OUTCOMES = OUTCOMES + (FAILED,)
"""Every outcome a sweep job can have (``failed``: the worker raised, no trajectory)."""

__all__ = ["OK", "DIVERGED", "ADAPTATION_COLLAPSED", "LOST_TRACKING", "FAILED", "PRECEDENCE",
           "OUTCOMES", "JOB_OUTCOMES", "Verdict", "classify", "limits", "first_time"]


@dataclass(frozen=True)
class Verdict:
    """The outcome of one run: its name, the time of its event and every event's time."""

    outcome: str
    t: float = math.nan
    reason: str = ""
    events: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.outcome == OK


def first_time(t: np.ndarray, condition: np.ndarray) -> float:
    """Time of the first sample where ``condition`` holds; NaN if it never does."""
    hit = np.flatnonzero(condition)
    return float(t[hit[0]]) if hit.size else math.nan


def _excursions(t, out, e_v, e_phi, out_v, out_phi) -> str:
    """What followed the loss of tracking: the largest error of each quantity that left
    its bound (with its time), how many separate excursions there were, and whether the
    run was back within the bounds at its end (from which sample) or still out."""
    worst = []
    for name, unit, e, o in (("e_v", "m/s", e_v, out_v), ("e_phi", "rad", e_phi, out_phi)):
        if o.any():
            k = int(np.flatnonzero(o)[np.nanargmax(e[o])]) if np.isfinite(e[o]).any() else int(np.flatnonzero(o)[0])
            worst.append(f"largest |{name}| {e[k]:.4g} {unit} at t = {t[k]:.6g} s")
    idx = np.flatnonzero(out)
    n = 1 + int(np.count_nonzero(np.diff(idx) > 1))     # runs of consecutive samples out of the bounds
    times = f"{n} excursions" if n > 1 else "1 excursion"
    if idx[-1] == len(t) - 1:
        end = f"still out of the bounds at the end, t = {t[-1]:.6g} s"
    else:
        end = f"back within the bounds from t = {t[idx[-1] + 1]:.6g} s to the end"
    return ", ".join(worst) + f"; {times}, {end}"


def has_k_hat(scenario) -> bool:
    """The scenario's controller has a state k_hat (NNDSC, NNDSC-obs)."""
    from ...scenario.controllers import spec_of

    return "k_hat" in spec_of(scenario.controller).state_sizes(scenario.controller, scenario)


def limits(scenario) -> dict:
    """The keyword arguments of :func:`classify` for a scenario (plain, picklable floats)."""
    m = scenario.metrics
    return dict(steady_state_start=m.steady_state_start, tracking_bound_v=m.tracking_bound_v,
                tracking_bound_v_fraction=m.tracking_bound_v_fraction,
                tracking_bound_phi=m.tracking_bound_phi, k_hat_collapse_fraction=m.k_hat_collapse_fraction,
                k_nominal=scenario.plant.k_nominal, adaptive=has_k_hat(scenario),
                divergence_limit=scenario.simulation.divergence_limit)


def classify(ts: dict[str, np.ndarray], *, steady_state_start: float, tracking_bound_v: float,
             tracking_bound_phi: float, k_hat_collapse_fraction: float, k_nominal: float, adaptive: bool,
             divergence_limit: float = math.inf, stopped_at: float | None = None,
             tracking_bound_v_fraction: float = 0.0) -> Verdict:
    r"""The outcome of one finished trajectory (see the module docstring for the rules).

    Parameters
    ----------
    ts : mapping of column name to 1-D array (``t, v, v_ref, phi, phi_ref, omega, alpha_f, k_hat``)
    steady_state_start : start of the window in which the tracking bounds apply (s)
    tracking_bound_v, tracking_bound_phi : bounds of |v - v_d| (m/s) and |phi - phi_d| (rad)
    tracking_bound_v_fraction : q; the velocity bound is min(tracking_bound_v, q * max |v_d|)
        over the window when q * max |v_d| > 0 (so that a slow robot standing still is not ok)
    k_hat_collapse_fraction : f, the collapse threshold is f * k_nominal
    k_nominal : nominal drive gain k, the value k_hat estimates (N*m/V)
    adaptive : the controller has a k_hat (NNDSC, NNDSC-obs)
    divergence_limit : a sample with |state| >= this counts as diverged
    stopped_at : the engine's stop time if it stopped the run for divergence, else None

    Returns
    -------
    Verdict with the outcome of highest precedence, its time, and the time of every event
    (NaN for events that did not occur).
    """
    t = np.asarray(ts["t"], float)
    own = [ts["alpha_f"]] if not math.isnan(ts["alpha_f"][0]) else []  # NaN from the start: no such state
    state = [ts["v"], ts["phi"], ts["omega"]] + own + ([ts["k_hat"]] if adaptive else [])
    bad = np.zeros(t.shape, bool)
    for col in state:
        bad |= ~(np.abs(np.asarray(col, float)) < divergence_limit)  # also NaN, inf
    t_div = first_time(t, bad)
    if stopped_at is not None:
        t_div = float(stopped_at) if math.isnan(t_div) else min(float(stopped_at), t_div)
    events = {DIVERGED: t_div, ADAPTATION_COLLAPSED: math.nan, LOST_TRACKING: math.nan}
    texts = {DIVERGED: f"state became non-finite or left |x| < {divergence_limit:g} at t = {t_div:.6g} s"}

    if adaptive:
        k_hat = np.asarray(ts["k_hat"], float)
        threshold = k_hat_collapse_fraction * k_nominal
        # (26)/(33) k_hat at or below f * k_nominal (k_hat <= 0 for f = 0)
        t_col = first_time(t, k_hat <= threshold)
        events[ADAPTATION_COLLAPSED] = t_col
        if not math.isnan(t_col):
            i = int(np.searchsorted(t, t_col))
            texts[ADAPTATION_COLLAPSED] = (f"k_hat = {k_hat[i]:.6g} <= {k_hat_collapse_fraction:g} * k "
                                           f"({threshold:.4g}) at t = {t_col:.6g} s")

    window = t >= steady_state_start - 1e-12
    e_v = np.abs(np.asarray(ts["v"], float) - np.asarray(ts["v_ref"], float))
    e_phi = np.abs(np.asarray(ts["phi"], float) - np.asarray(ts["phi_ref"], float))
    v_ref = np.abs(np.asarray(ts["v_ref"], float))[window]
    relative = tracking_bound_v_fraction * (float(np.nanmax(v_ref)) if v_ref.size and np.isfinite(v_ref).any() else 0.0)
    bound_v = min(tracking_bound_v, relative) if relative > 0 else tracking_bound_v
    out_v = window & (e_v > bound_v)
    out_phi = window & (e_phi > tracking_bound_phi)
    out = out_v | out_phi
    t_lost = first_time(t, out)
    events[LOST_TRACKING] = t_lost
    if not math.isnan(t_lost):
        i = int(np.searchsorted(t, t_lost))
        what = (f"|e_v| = {e_v[i]:.4g} > {bound_v:.4g} m/s" if out_v[i]
                else f"|e_phi| = {e_phi[i]:.4g} > {tracking_bound_phi:g} rad")
        texts[LOST_TRACKING] = f"{what} at t = {t_lost:.6g} s (" + _excursions(t, out, e_v, e_phi, out_v, out_phi) + ")"

    held = [name for name in PRECEDENCE if not math.isnan(events[name])]
    if not held:
        return Verdict(OK, math.nan, "", events)
    first, rest = held[0], held[1:]
    reason = texts[first] + "".join(f"; also {name}: {texts[name]}" for name in rest)
    return Verdict(first, events[first], reason, events)
