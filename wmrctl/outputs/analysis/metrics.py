"""Metrics: pure functions of a finished, sampled trajectory (``e_v = v - v_ref``,
``e_phi = phi - phi_ref``; integrals by the trapezoid rule, maxima and means over the samples).
"""
from __future__ import annotations

import math

import numpy as np

from ...scenario.metric_names import METRIC_COLUMNS

__all__ = ["METRIC_COLUMNS", "compute", "settling_time", "window_max_abs", "sample_at", "correlation",
           "relative_rms_error"]

_T_EPS = 1e-12  # sample times are i * dt: a window edge at a sample time includes it


def settling_time(t: np.ndarray, e: np.ndarray, band: float) -> float:
    r"""Settling time: the first sample time from which ``|e|`` stays within ``band``.

    .. math:: T_s = \min\{t_i : |e(t_j)| \le \text{band for every } j \ge i\}

    ``t[0]`` if ``|e|`` is never outside; NaN if the last sample is outside.
    """
    outside = np.flatnonzero(~(np.abs(e) <= band))
    if outside.size == 0:
        return float(t[0])
    last = outside[-1]
    if last == t.size - 1:
        return math.nan
    return float(t[last + 1])


def window_max_abs(t: np.ndarray, e: np.ndarray, start: float, end: float = math.inf) -> float:
    r"""Largest ``|e|`` over the samples of the window ``start <= t < end``.

    .. math:: \max_{t_i \in [a, b)} |e(t_i)|

    NaN if the window holds no sample or a non-finite value.
    """
    t = np.asarray(t, float)
    e = np.asarray(e, float)
    inside = (t >= start - _T_EPS) & (t < end - _T_EPS)
    if not np.any(inside):
        return math.nan
    w = np.abs(e[inside])
    return float(np.max(w)) if np.all(np.isfinite(w)) else math.nan


def sample_at(t: np.ndarray, y: np.ndarray, when: float) -> float:
    """Value of ``y`` at the first sample with ``t >= when``; NaN if there is none."""
    t = np.asarray(t, float)
    i = int(np.searchsorted(t, when - _T_EPS, side="left"))
    return float(y[i]) if i < t.size else math.nan


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if t.size > 1 else 0.0


def compute(ts: dict[str, np.ndarray], settling_band_v: float, steady_state_start: float,
            has_observer: bool) -> dict[str, float]:
    """Every metric of :data:`METRIC_COLUMNS` for one trajectory.

    Parameters
    ----------
    ts : mapping of column name to 1-D array (``t, v, v_ref, phi, phi_ref, u_r, u_l, d, d_hat``)
    settling_band_v : band of the velocity settling time (m/s)
    steady_state_start : start of the steady-state window (s)
    has_observer : whether ``d_hat`` is meaningful (``rms_error_d`` is NaN otherwise)

    Returns
    -------
    dict of metric name to float; NaN where undefined (for a diverged run: all).
    """
    t = ts["t"]
    e_v = ts["v"] - ts["v_ref"]
    e_phi = ts["phi"] - ts["phi_ref"]
    if not (np.all(np.isfinite(e_v)) and np.all(np.isfinite(e_phi))):
        return {k: math.nan for k in METRIC_COLUMNS}
    ss = t >= steady_state_start - 1e-12
    if not ss.any():  # no sample in the steady-state window (the schema refuses this): undefined
        return {k: math.nan for k in METRIC_COLUMNS}
    out = {
        "settling_time_v": settling_time(t, e_v, settling_band_v),
        "ss_max_abs_error_v": float(np.max(np.abs(e_v[ss]))),
        "ss_mean_abs_error_v": float(np.mean(np.abs(e_v[ss]))),
        "ss_max_abs_error_phi": float(np.max(np.abs(e_phi[ss]))),
        "ss_mean_abs_error_phi": float(np.mean(np.abs(e_phi[ss]))),
        "rms_error_v": float(np.sqrt(np.mean(e_v**2))),
        "rms_error_phi": float(np.sqrt(np.mean(e_phi**2))),
        "iae_phi": _trapz(np.abs(e_phi), t),
        "max_abs_u_r": float(np.max(np.abs(ts["u_r"]))),
        "max_abs_u_l": float(np.max(np.abs(ts["u_l"]))),
        "control_energy": _trapz(ts["u_r"] ** 2 + ts["u_l"] ** 2, t),
        "rms_error_d": math.nan,
    }
    if has_observer:
        e_d = ts["d"][ss] - ts["d_hat"][ss]
        out["rms_error_d"] = float(np.sqrt(np.mean(e_d**2)))
    return out


def correlation(a: np.ndarray, b: np.ndarray) -> float:
    """Pearson correlation of two sampled signals (NaN if either is constant)."""
    a = np.asarray(a, float) - np.mean(a)
    b = np.asarray(b, float) - np.mean(b)
    den = math.sqrt(float(np.sum(a * a) * np.sum(b * b)))
    return float(np.sum(a * b) / den) if den > 0 else math.nan


def relative_rms_error(ref: np.ndarray, est: np.ndarray) -> float:
    """rms(ref - est) / rms(ref)."""
    den = math.sqrt(float(np.mean(np.asarray(ref) ** 2)))
    return math.sqrt(float(np.mean((np.asarray(ref) - np.asarray(est)) ** 2))) / den if den > 0 else math.nan
