"""Turn validated scenarios into the flat arrays the compiled engine reads.

Scenarios that share ``(dt, n_steps, sample_every, number of controller states)`` go into one
:class:`~wmrctl.engine.Batch`; :func:`group` does the grouping for ``compare`` and
``sweep``.
"""
from __future__ import annotations

from collections import defaultdict

import numpy as np

from ..physics import slots as L
from ..physics.plant import coefficients
from ..scenario.controllers import compiled, spec_of
from ..scenario.schema import ConstantRef, Friction, RampRef, Scenario, SineDist, SineRef, StepDist, StepRef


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


def n_states(sc: Scenario) -> int:
    """The number of the controller's own states."""
    return sum(spec_of(sc.controller).state_sizes(sc.controller, sc).values())


def layout(sc: Scenario) -> dict[str, tuple[int, int]]:
    """Where each state of the controller is in the state vector: name -> (index, size)."""
    out, j = {}, L.X_S
    for name, size in spec_of(sc.controller).state_sizes(sc.controller, sc).items():
        out[name] = (j, size)
        j += size
    return out


FIXED_STATE_COLUMNS = ("alpha_f", "k_hat")  # states with a column of OUT_COLUMNS


def extra_columns(sc: Scenario) -> tuple[str, ...]:
    """The controller's scalar states recorded after OUT_COLUMNS, by name: the run of
    state slots from its first scalar state without a fixed column to its last."""
    lay = layout(sc)
    own = [n for n, (_, size) in lay.items() if size == 1 and n not in FIXED_STATE_COLUMNS]
    if not own:
        return ()
    names = list(lay)
    return tuple(names[names.index(own[0]):names.index(own[-1]) + 1])


def columns(sc: Scenario) -> tuple[str, ...]:
    """The time-series columns of a run of ``sc``: OUT_COLUMNS, then its controller's own."""
    return L.OUT_COLUMNS + extra_columns(sc)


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
    spec = spec_of(ct)
    own = [float(v) for v in spec.params(ct, sc)]
    p = np.zeros(L.N_PARAMS + len(own))
    p[L.P_A1C_TRUE] = co.a1 * c_true
    p[L.P_B1K_TRUE] = co.b1 * k_true
    p[L.P_A2C_TRUE] = co.a2 * c_true
    p[L.P_B2K_TRUE] = co.b2 * k_true
    p[L.P_M:L.P_M + 4] = co.a1 * c, co.b1 * k, co.a2 * c, co.b2 * k
    p[L.P_A1], p[L.P_B1], p[L.P_A2], p[L.P_B2] = co.a1, co.b1, co.a2, co.b2
    p[L.P_K] = k
    p[L.P_C] = c
    p[L.P_CTRL] = spec.code
    lay = layout(sc)
    for slot, name in ((L.P_S_ALPHA_F, "alpha_f"), (L.P_S_KHAT, "k_hat"), (L.P_S_TH1, "theta1_hat"),
                       (L.P_S_TH2, "theta2_hat")):
        p[slot] = lay[name][0] if name in lay else -1.0
    p[L.P_S_NTH] = lay["theta1_hat"][1] if "theta1_hat" in lay else 0.0
    p[L.P_FILT], p[L.P_FILT_TAU] = -1.0, 0.0
    if spec.filter is not None:
        p[L.P_FILT], p[L.P_FILT_TAU] = lay[spec.filter[0]][0], getattr(ct, spec.filter[1])
    p[L.P_FREEZE_LO] = p[L.P_FREEZE_HI] = L.X_S
    if spec.adaptive:
        spans = [lay[n] for n in spec.adaptive]
        p[L.P_FREEZE_LO] = min(i for i, _ in spans)
        p[L.P_FREEZE_HI] = max(i + size for i, size in spans)
    p[L.P_N_S] = sum(size for _, size in lay.values())
    extra = extra_columns(sc)
    p[L.P_EXTRA0] = lay[extra[0]][0] if extra else L.X_S
    p[L.P_N_EXTRA] = len(extra)
    p[L.P_S:] = own
    obs = getattr(ct, "observer", None)
    if obs is not None:
        p[L.P_OBS] = 1.0
        p[L.P_C1], p[L.P_C2] = obs.c1, obs.c2
        p[L.P_UD_KHAT] = 1.0 if (obs.compensation_k == "k_hat" and "k_hat" in lay) else 0.0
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
    """The initial state: the plant's, the controller's declared initial values completed
    by its ``init`` at t = 0 (DSC's alpha_f(0) = alpha(0)), and Z(0) from d_hat(0)."""
    from ..physics import observer
    from ..physics.references import reference

    s0 = sc.initial_state
    spec = compiled(sc.controller)
    values = [np.atleast_1d(np.asarray(v, dtype=float)) for v in spec.states(sc.controller, sc).values()]
    x = np.zeros(L.X_S + sum(v.size for v in values))
    x[L.X_V], x[L.X_PHI], x[L.X_OMEGA], x[L.X_POSX], x[L.X_POSY] = s0.v, s0.phi, s0.omega, s0.x, s0.y
    if values:
        x[L.X_S:] = np.concatenate(values)
    if spec.init is not None:
        r = np.array(reference(0.0, p, L.P_VREF) + reference(0.0, p, L.P_PHIREF))
        spec.init(x[:3], r, p[L.P_M:L.P_M + L.M_WIDTH], x[L.X_S:], p[L.P_S:])
    obs = getattr(sc.controller, "observer", None)
    x[L.X_Z] = observer.Z0(x, p, obs.d_hat0 if obs is not None else 0.0)
    return x


def group_key(sc: Scenario) -> tuple:
    return (sc.simulation.dt, sc.simulation.n_steps, sc.sample_every, n_states(sc))


def batch(scenarios: list[Scenario]):
    """One :class:`Batch` of scenarios that share a group key."""
    from .rk4 import Batch

    keys = {group_key(s) for s in scenarios}
    if len(keys) != 1:
        raise ValueError(f"scenarios of one batch must share dt, steps, sampling and state count; got {sorted(keys)}")
    rows = max(max(len(s.disturbances) for s in scenarios), 1)
    own = [params(s) for s in scenarios]
    P = np.zeros((len(own), max(q.size for q in own)))
    for i, q in enumerate(own):
        P[i, :q.size] = q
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
