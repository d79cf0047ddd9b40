r"""The closed loop of Luo et al. (2014) assembled from the separate laws, shared by the
RK4 kernel (:mod:`wmrctl.engine.rk4`), the sampled-data kernel
(:mod:`wmrctl.engine.sampled`) and the ``solve_ivp`` cross-check.

The controller (``controllers.dsc`` or ``controllers.nndsc``) gives u1 and u_ND; with the
observer on, (19) gives d_hat and (20)-(21) u2 = u_ND - u_D, otherwise u2 = u_ND; the
decoupling (4) gives u_r, u_l; the optional saturation (A1) clips them; the plant (3)
integrates.
"""
from __future__ import annotations

import numpy as np

from ..physics import actuator, observer
from ..physics.controllers import dsc, nndsc
from ..physics.disturbances import disturbance
from ..physics.jit import by_code, njit
from ..physics.plant import plant_rhs
from ..physics.references import reference
from ..physics.slots import (
    CTRL_DSC, CTRL_NNDSC, N_FIXED, O_ALPHA_F, O_D, O_DHAT, O_KHAT, O_OMEGA, O_PHI, O_PHIREF, O_T, O_U1, O_U2,
    O_TH1N, O_TH2N, O_UL, O_UL_CMD, O_UR, O_UR_CMD, O_V, O_VREF, O_X, O_Y, P_K, P_OBS, P_PHIREF,
    P_SAT, P_SAT_FREEZE, P_STEP_RATE, P_UD_KHAT, P_VREF, X_ALPHA_F, X_K_HAT, X_OMEGA, X_PHI, X_POSX,
    X_POSY, X_V, X_Z,
)

# the laws by controller code: (u1, u_ND) = law(t, x, p, y_d, y_d', y_r, y_r', dx)
controller_law = by_code({CTRL_DSC: dsc.law, CTRL_NNDSC: nndsc.law})

N_AUX = 15  # u1, u2, u_r, u_l, d, d_hat, y_d, y_r; the reference cache [t, y_d, y_d', y_r, y_r']; u_r, u_l commanded


@njit(cache=True)
def control_law(t, x, p, dx, aux, ctrl):
    """The controller ``ctrl`` (``CTRL_DSC``, ``CTRL_NNDSC``) and, for the ``*-obs`` types,
    the observer output and compensation at ``(t, x)``: returns ``(u1, u2, d_hat)`` and
    writes the rates of the controller's own states (alpha_f, k_hat, theta_hat) into
    ``dx`` and the references into ``aux[6:13]``.  The rate of the observer state Z (19)
    is the caller's (:func:`closed_loop`, the sampled-data kernel), which knows the
    inputs applied.

    ``x`` is what the controller sees: the true state in continuous control, the
    measured one (:func:`wmrctl.physics.sensors.measure`) in sampled-data control.
    ``ctrl`` is a constant of the compiled kernel, so only its own law is compiled.
    """
    # every controller slot is written below except k_hat (DSC) and Z (no observer)
    dx[X_K_HAT] = 0.0
    dx[X_Z] = 0.0
    # references at t; RK4 asks twice for each time (t + dt/2 in stages 2 and 3, and
    # t + dt as the next step's first stage), so the last time is remembered in aux
    if aux[8] == t:
        yd, yd_dot, yr, yr_dot = aux[9], aux[10], aux[11], aux[12]
    else:
        yd, yd_dot, _ = reference(t, p, P_VREF)
        yr, yr_dot, _ = reference(t, p, P_PHIREF)
        aux[8], aux[9], aux[10], aux[11], aux[12] = t, yd, yd_dot, yr, yr_dot
    aux[6] = yd
    aux[7] = yr
    u1, u_nd = controller_law(ctrl, t, x, p, yd, yd_dot, yr, yr_dot, dx)
    u2 = u_nd
    dh = np.nan
    if p[P_OBS] == 1.0:
        # (19) observer output
        dh = observer.d_hat(x, p)
        k_used = x[X_K_HAT] if p[P_UD_KHAT] == 1.0 else p[P_K]
        # (20), (21) u2 = u_ND - u_D, u_D = -d_hat / (2 b2 k)
        u2 = u_nd - observer.compensation(dh, k_used, p)
    return u1, u2, dh


@njit(cache=True)
def closed_loop(t, x, p, table, u, dx, aux, ctrl):
    """Right-hand side of the whole closed loop for one scenario, ``(t, x, ., params)``,
    under the controller ``ctrl``.

    Writes the state derivative into ``dx`` and ``[u1, u2, u_r, u_l, d, d_hat, y_d, y_r]``
    into ``aux[:8]`` (u_r, u_l as applied) and the commanded u_r, u_l into ``aux[13:15]``;
    ``aux[8:13]`` caches the references of the last time asked for (start it with
    ``aux[8] = nan``); ``u`` is a scratch buffer.
    """
    u1, u2, dh = control_law(t, x, p, dx, aux, ctrl)
    # (4) decoupling
    u_r = u1 - u2
    u_l = u2
    aux[13] = u_r
    aux[14] = u_l
    # the observer (19) is fed u1, u2, or with the saturation (A1) what is applied
    z1 = u1
    z2 = u2
    if p[P_SAT] == 1.0:
        u_r, u_l, saturated = actuator.saturate(u_r, u_l, p)
        z1 = u_r + u_l
        z2 = u_l
        if saturated and p[P_SAT_FREEZE] == 1.0:
            actuator.freeze_adaptation(dx)  # (A2)
    if p[P_OBS] == 1.0:
        dx[X_Z] = observer.Z_dot(x, z1, z2, p)
    d = disturbance(t, x, table)
    u[0] = u_r
    u[1] = u_l
    u[2] = d
    plant_rhs(t, x, u, p, dx)
    aux[0] = u1
    aux[1] = u2
    aux[2] = u_r
    aux[3] = u_l
    aux[4] = d
    aux[5] = dh


_RHS: dict = {}


def rhs(ctrl: int):
    """:func:`closed_loop` of controller ``ctrl`` as a function to call from Python,
    ``f(t, x, p, table, u, dx, aux)`` (the ``solve_ivp`` cross-check, the benchmarks)."""
    ctrl = int(ctrl)
    if ctrl not in _RHS:
        @njit(cache=True)
        def f(t, x, p, table, u, dx, aux):
            closed_loop(t, x, p, table, u, dx, aux, ctrl)
        _RHS[ctrl] = f
    return _RHS[ctrl]


@njit(cache=True)
def _record(out, r, t, x, aux, has_khat):
    """Sample ``r`` of ``out``: the time, the state and the controls of ``aux``."""
    out[r, O_T] = t
    out[r, O_V] = x[X_V]
    out[r, O_VREF] = aux[6]
    out[r, O_PHI] = x[X_PHI]
    out[r, O_PHIREF] = aux[7]
    out[r, O_OMEGA] = x[X_OMEGA]
    out[r, O_U1] = aux[0]
    out[r, O_U2] = aux[1]
    out[r, O_UR] = aux[2]
    out[r, O_UL] = aux[3]
    out[r, O_D] = aux[4]
    out[r, O_DHAT] = aux[5]
    out[r, O_KHAT] = x[X_K_HAT] if has_khat else np.nan
    out[r, O_X] = x[X_POSX]
    out[r, O_Y] = x[X_POSY]
    out[r, O_ALPHA_F] = x[X_ALPHA_F]
    out[r, O_UR_CMD] = aux[13]
    out[r, O_UL_CMD] = aux[14]
    # Euclidean norms of the RBF weights theta1_hat, theta2_hat (NaN without them, like k_hat)
    nodes = (x.shape[0] - N_FIXED) // 2
    n1 = 0.0
    n2 = 0.0
    for j in range(nodes):
        n1 += x[N_FIXED + j] * x[N_FIXED + j]
        n2 += x[N_FIXED + nodes + j] * x[N_FIXED + nodes + j]
    out[r, O_TH1N] = np.sqrt(n1) if has_khat else np.nan
    out[r, O_TH2N] = np.sqrt(n2) if has_khat else np.nan


@njit(cache=True, inline="always")
def step_time(i, dt, p):
    """Time of step ``i``: ``i / N`` when ``dt`` is the double nearest to 1/N for a whole N
    (dt = 1e-3: N = 1000), so that sample times are the decimal times themselves (0.35,
    not 0.35000000000000003, which ``i * dt`` gives); otherwise ``i * dt``."""
    rate = p[P_STEP_RATE]
    return i / rate if rate > 0.0 else i * dt


@njit(cache=True)
def _fill_diverged(out, i, sample_every, dt, p):
    """NaN every sample after step ``i`` (the last good state), keeping the times."""
    first = (i + 1) // sample_every
    if (i + 1) % sample_every != 0:
        first += 1
    for s in range(first, out.shape[0]):
        for c in range(out.shape[1]):
            out[s, c] = np.nan
        out[s, O_T] = step_time(s * sample_every, dt, p)


