"""Turn validated scenarios into the flat arrays the compiled engine reads.

Scenarios that share ``(dt, n_steps, sample_every, RBF node count)`` go into one
:class:`~wmrctl.engine.Batch`; :func:`group` does the grouping for ``compare`` and
``sweep``.
"""
from __future__ import annotations

from collections import defaultdict

import numpy as np

from ..physics import slots as L
from ..physics.plant import coefficients
from ..scenario.schema import NNDSC, ConstantRef, Friction, RampRef, Scenario, SineDist, SineRef, StepDist, StepRef


def _ref(ref) -> list[float]:
    if isinstance(ref, ConstantRef):
        return [L.REF_CONSTANT, ref.value, 0.0, 0.0, 0.0, 0.0]
    if isinstance(ref, StepRef):
        return [L.REF_STEP, ref.initial, ref.final - ref.initial, 0.0, 0.0, ref.time]
    if isinstance(ref, RampRef):
        return [L.REF_RAMP, ref.initial, ref.slope, 0.0, 0.0, ref.start]
    if isinstance(ref, SineRef):
        return [L.REF_SINE, ref.offset, ref.amplitude, ref.omega, ref.phase, 0.0]
    raise TypeError(type(ref))


def _dist(dist) -> list[float]:
    if isinstance(dist, Friction):
        src = L.FRICTION_ON_LINEAR_VELOCITY if dist.velocity == "linear" else L.FRICTION_ON_HEADING_RATE
        return [L.DIST_FRICTION, dist.start, dist.Fc, dist.B, src, 1.0 if dist.enters_as == "+F" else 0.0]
    if isinstance(dist, StepDist):
        return [L.DIST_STEP, dist.start, dist.amplitude, 0.0, 0.0, 0.0]
    if isinstance(dist, SineDist):
        return [L.DIST_SINE, dist.start, dist.amplitude, dist.omega, dist.phase, dist.offset]
    raise TypeError(type(dist))


def rbf_constants(r) -> tuple[float, float, float, float]:
    """First centre, spacing, 1/sigma^2 and the recurrence factor exp(-2 h^2/sigma^2)."""
    import math

    mu0 = r.centre_min if r.nodes > 1 else 0.5 * (r.centre_min + r.centre_max)
    h = (r.centre_max - r.centre_min) / (r.nodes - 1) if r.nodes > 1 else 0.0
    inv = 1.0 / (r.sigma * r.sigma)
    return mu0, h, inv, math.exp(-2.0 * h * h * inv)


def n_nodes(sc: Scenario) -> int:
    return sc.controller.rbf.nodes if isinstance(sc.controller, NNDSC) else 0


def step_rate(dt: float) -> float:
    """N when ``dt`` is the double nearest to 1/N for a whole N (then step ``i`` is at time
    ``i / N``, the decimal time itself), else 0.0 (times ``i * dt``)."""
    n = round(1.0 / dt)
    return float(n) if n >= 1 and 1.0 / n == dt else 0.0


def params(sc: Scenario) -> np.ndarray:
    """Parameter vector of one scenario (layout in :mod:`wmrctl.physics.slots`)."""
    pl = sc.plant
    co = coefficients(pl.M, pl.r, pl.Iw, pl.Iv, pl.L)
    k = pl.k_nominal
    c = pl.c
    k_true = k * pl.k_scale
    c_true = c * pl.c_scale
    ct = sc.controller
    p = np.zeros(L.N_PARAMS)
    p[L.P_A1C_TRUE] = co.a1 * c_true
    p[L.P_B1K_TRUE] = co.b1 * k_true
    p[L.P_A2C_TRUE] = co.a2 * c_true
    p[L.P_B2K_TRUE] = co.b2 * k_true
    p[L.P_A1], p[L.P_B1], p[L.P_A2], p[L.P_B2] = co.a1, co.b1, co.a2, co.b2
    p[L.P_K] = k
    p[L.P_C] = c
    p[L.P_K1], p[L.P_K2], p[L.P_K3], p[L.P_TAU] = ct.k1, ct.k2, ct.k3, ct.tau
    if isinstance(ct, NNDSC):
        p[L.P_CTRL] = L.CTRL_NNDSC
        p[L.P_M1], p[L.P_M2], p[L.P_M3] = ct.m1, ct.m2, ct.m3
        p[L.P_ETA1], p[L.P_ETA2], p[L.P_ETA3] = ct.eta1, ct.eta2, ct.eta3
        p[L.P_EPS] = ct.eps
        p[L.P_NODES] = ct.rbf.nodes
        p[L.P_MU_MIN], p[L.P_MU_MAX], p[L.P_SIGMA] = ct.rbf.centre_min, ct.rbf.centre_max, ct.rbf.sigma
        p[L.P_RBF_MU0], p[L.P_RBF_H], p[L.P_RBF_INV], p[L.P_RBF_Q] = rbf_constants(ct.rbf)
        if ct.k_projection.enabled:
            p[L.P_KPROJ] = 1.0
        p[L.P_K_MIN], p[L.P_K_MAX] = sc.k_bounds
    else:
        p[L.P_CTRL] = L.CTRL_DSC
    obs = getattr(ct, "observer", None)
    if obs is not None:
        p[L.P_OBS] = 1.0
        p[L.P_C1], p[L.P_C2] = obs.c1, obs.c2
        p[L.P_UD_KHAT] = 1.0 if (obs.compensation_k == "k_hat" and isinstance(ct, NNDSC)) else 0.0
    p[L.P_DIV_LIMIT] = sc.simulation.divergence_limit
    p[L.P_PATH] = 1.0
    p[L.P_STEP_RATE] = step_rate(sc.simulation.dt)
    lim = sc.u_limits
    if lim is not None:
        p[L.P_SAT] = 1.0
        p[L.P_UR_MIN], p[L.P_UR_MAX], p[L.P_UL_MIN], p[L.P_UL_MAX] = lim
        p[L.P_SAT_FREEZE] = 1.0 if sc.actuator.freeze_adaptation else 0.0
    p[L.P_CTRL_EVERY] = sc.ctrl_every
    p[L.P_DELAY] = ct.delay_samples
    noise = sc.sensors.noise
    p[L.P_NOISE_V], p[L.P_NOISE_PHI], p[L.P_NOISE_OMEGA] = noise.v, noise.phi, noise.omega
    p[L.P_SEED] = noise.seed
    p[L.P_ENC_TICKS] = sc.encoder_ticks
    p[L.P_WHEEL_R], p[L.P_HALF_AXLE] = pl.r, pl.L
    p[L.P_VREF:L.P_VREF + L.REF_WIDTH] = _ref(sc.references.v)
    p[L.P_PHIREF:L.P_PHIREF + L.REF_WIDTH] = _ref(sc.references.phi)
    return p


def disturbance_table(sc: Scenario, rows: int | None = None) -> np.ndarray:
    rows = max(len(sc.disturbances), 1) if rows is None else rows
    table = np.zeros((rows, L.DIST_WIDTH))
    for j, dist in enumerate(sc.disturbances):
        table[j] = _dist(dist)
    return table


def initial(sc: Scenario, p: np.ndarray) -> np.ndarray:
    from .rk4 import initial_state

    s0 = sc.initial_state
    ct = sc.controller
    n = n_nodes(sc)
    k_hat0 = 0.0
    th1 = th2 = 0.0
    if isinstance(ct, NNDSC):
        k_hat0 = sc.plant.k_nominal if ct.k_hat0 is None else ct.k_hat0
        if ct.k_projection.enabled:  # (P2) the state starts inside [k_min, k_max]
            lo, hi = sc.k_bounds
            k_hat0 = min(max(k_hat0, lo), hi)
        th1, th2 = ct.theta1_hat0, ct.theta2_hat0
    obs = getattr(ct, "observer", None)
    d_hat0 = obs.d_hat0 if obs is not None else 0.0
    x = np.zeros(L.N_FIXED + 2 * n)
    x[L.X_V], x[L.X_PHI], x[L.X_OMEGA], x[L.X_POSX], x[L.X_POSY] = s0.v, s0.phi, s0.omega, s0.x, s0.y
    x[L.X_K_HAT] = k_hat0
    x[L.N_FIXED:L.N_FIXED + n] = th1
    x[L.N_FIXED + n:] = th2
    initial_state(x, p, d_hat0)  # alpha_f(0) and Z(0), by the laws themselves
    return x


def group_key(sc: Scenario) -> tuple:
    return (sc.simulation.dt, sc.simulation.n_steps, sc.sample_every, n_nodes(sc))


def batch(scenarios: list[Scenario]):
    """One :class:`Batch` of scenarios that share a group key."""
    from .rk4 import Batch

    keys = {group_key(s) for s in scenarios}
    if len(keys) != 1:
        raise ValueError(f"scenarios of one batch must share dt, steps, sampling and node count; got {sorted(keys)}")
    rows = max(max(len(s.disturbances) for s in scenarios), 1)
    P = np.stack([params(s) for s in scenarios])
    D = np.stack([disturbance_table(s, rows) for s in scenarios])
    X0 = np.stack([initial(s, P[i]) for i, s in enumerate(scenarios)])
    sc = scenarios[0]
    return Batch(x0=X0, P=P, D=D, dt=sc.simulation.dt, n_steps=sc.simulation.n_steps,
                 sample_every=sc.sample_every)


def group(scenarios: list[Scenario]) -> dict[tuple, list[int]]:
    """Indices of ``scenarios`` by group key, in first-seen order."""
    out: dict[tuple, list[int]] = defaultdict(list)
    for i, s in enumerate(scenarios):
        out[group_key(s)].append(i)
    return dict(out)
