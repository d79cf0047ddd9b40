r"""The closed loop of Luo et al. (2014) assembled from the separate laws, shared by the
RK4 kernel (:mod:`wmrctl.engine.rk4`), the sampled-data kernel
(:mod:`wmrctl.engine.sampled`) and the ``solve_ivp`` cross-check.

The controller (any registered law, :mod:`wmrctl.scenario.controllers`) gives u1 and
u_ND; with the observer on, (19) gives d_hat and (20)-(21) u2 = u_ND - u_D, otherwise u2 = u_ND; the
decoupling (4) gives u_r, u_l; the optional saturation (A1) clips them; the plant (3)
integrates.
"""
from __future__ import annotations

import numpy as np

from ..physics import actuator, observer
from ..physics.disturbances import disturbance
from ..physics.jit import by_code, njit
from ..physics.plant import plant_rhs
from ..physics.references import reference
from ..physics.slots import (
    M_WIDTH, N_OUT, O_ALPHA_F, O_D, O_DHAT, O_KHAT, O_OMEGA, O_PHI, O_PHIREF, O_T, O_TH1N, O_TH2N, O_U1, O_U2, O_UL,
    O_UL_CMD, O_UR, O_UR_CMD, O_V, O_VREF, O_X, O_Y, P_K, P_EXTRA0, P_M, P_N_EXTRA, P_OBS, P_PHIREF, P_S, P_S_ALPHA_F, P_S_KHAT,
    P_S_NTH, P_S_TH1, P_S_TH2, P_SAT, P_SAT_FREEZE, P_STEP_RATE, P_UD_KHAT, P_VREF, X_OMEGA, X_PHI, X_POSX,
    X_POSY, X_S, X_V, X_Z,
)
from ..scenario.controllers import LAWS, PROJECTS, compiled

# the laws by controller code: (u1, u_ND) = law(t, x, r, m, s, p, ds)
controller_law = by_code(LAWS, 7)


@njit(cache=True)
def _no_projection(s, p):
    pass


# the projections of the controllers' states after a step: project(s, p)
project_states = by_code(PROJECTS, 2, _no_projection)


N_AUX = 17  # u1, u2, u_r, u_l, d, d_hat, y_d, y_r; the references [t, r[0:6]]; u_r, u_l commanded
A_R = 9     # aux[A_R:A_R + 6]: the law's r at the time aux[A_R - 1]


@njit(cache=True)
def control_law(t, x, p, dx, aux, ctrl):
    """The controller ``ctrl`` (a code of the registry) and, for the ``*-obs`` types, the
    observer output and compensation at ``(t, x)``: returns ``(u1, u2, d_hat)`` and writes
    the rates of the controller's own states (``x[X_S:]``) into ``dx``: a law writes the
    rate of each of its states at every call (the kernels start ``dx`` at zeros, so a state
    whose rate the law never writes stays constant) and the references into ``aux``.  The rate of the observer state Z (19)
    is the caller's (:func:`closed_loop`, the sampled-data kernel), which knows the inputs
    applied.

    ``x`` is what the controller sees: the true state in continuous control, the
    measured one (:func:`wmrctl.physics.sensors.measure`) in sampled-data control.
    ``ctrl`` is a constant of the compiled kernel, so only its own law is compiled.
    """
    n = x.shape[0]
    dx[X_Z] = 0.0
    # references at t; RK4 asks twice for each time (t + dt/2 in stages 2 and 3, and
    # t + dt as the next step's first stage), so the last time is remembered in aux
    if aux[A_R - 1] != t:
        yd, yd_dot, yd_ddot = reference(t, p, P_VREF)
        yr, yr_dot, yr_ddot = reference(t, p, P_PHIREF)
        aux[A_R - 1] = t
        aux[A_R], aux[A_R + 1], aux[A_R + 2] = yd, yd_dot, yd_ddot
        aux[A_R + 3], aux[A_R + 4], aux[A_R + 5] = yr, yr_dot, yr_ddot
    aux[6] = aux[A_R]
    aux[7] = aux[A_R + 3]
    u1, u_nd = controller_law(ctrl, t, x[:3], aux[A_R:A_R + 6], p[P_M:P_M + M_WIDTH], x[X_S:], p[P_S:],
                              dx[X_S:n])
    u2 = u_nd
    dh = np.nan
    if p[P_OBS] == 1.0:
        # (19) observer output
        dh = observer.d_hat(x, p)
        k_used = x[int(p[P_S_KHAT])] if p[P_UD_KHAT] == 1.0 else p[P_K]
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
    aux[15] = u_r
    aux[16] = u_l
    # the observer (19) is fed u1, u2, or with the saturation (A1) what is applied
    z1 = u1
    z2 = u2
    if p[P_SAT] == 1.0:
        u_r, u_l, saturated = actuator.saturate(u_r, u_l, p)
        z1 = u_r + u_l
        z2 = u_l
        if saturated and p[P_SAT_FREEZE] == 1.0:
            actuator.freeze_adaptation(dx, p)  # (A2)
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
    ctrl = compiled(ctrl).code
    if ctrl not in _RHS:
        @njit(cache=True)
        def f(t, x, p, table, u, dx, aux):
            closed_loop(t, x, p, table, u, dx, aux, ctrl)
        _RHS[ctrl] = f
    return _RHS[ctrl]


@njit(cache=True)
def _record(out, r, t, x, aux, p):
    """Sample ``r`` of ``out``: the time, the state and the controls of ``aux``; the
    controller's states alpha_f, k_hat and the norms of theta1_hat, theta2_hat where it
    has them (NaN otherwise)."""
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
    j = int(p[P_S_KHAT])
    out[r, O_KHAT] = x[j] if j >= 0 else np.nan
    out[r, O_X] = x[X_POSX]
    out[r, O_Y] = x[X_POSY]
    j = int(p[P_S_ALPHA_F])
    out[r, O_ALPHA_F] = x[j] if j >= 0 else np.nan
    out[r, O_UR_CMD] = aux[15]
    out[r, O_UL_CMD] = aux[16]
    # Euclidean norms of the RBF weights theta1_hat, theta2_hat (NaN without them, like k_hat)
    nodes = int(p[P_S_NTH])
    o1 = int(p[P_S_TH1])
    o2 = int(p[P_S_TH2])
    n1 = 0.0
    n2 = 0.0
    for j in range(nodes):
        n1 += x[o1 + j] * x[o1 + j]
        n2 += x[o2 + j] * x[o2 + j]
    out[r, O_TH1N] = np.sqrt(n1) if o1 >= 0 else np.nan
    out[r, O_TH2N] = np.sqrt(n2) if o2 >= 0 else np.nan
    # the controller's other scalar states, by name after the fixed columns
    e0 = int(p[P_EXTRA0])
    ne = int(p[P_N_EXTRA])
    for k in range(out.shape[1] - N_OUT):
        out[r, N_OUT + k] = x[e0 + k] if k < ne else np.nan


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


