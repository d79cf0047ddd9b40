r"""Sampled-data control (project's addition, not in the paper): the controller runs at
its own period :math:`T = N\,dt`, its outputs are held (zero-order hold), the plant stays
classical RK4 at ``dt``.

At each controller instant :math:`t_k = kT` (``k`` the sample index):

1. the controller reads the measurements (:func:`wmrctl.physics.sensors.measure`: the
   true v, phi, omega, or their noisy / encoder estimates);
2. it evaluates its laws once, on the measured plant state and its own states
   :math:`x_c = (\alpha_f, \hat k, Z, \hat\theta_1, \hat\theta_2)`: u1, u2 and the
   rates :math:`\dot x_c = f_c(x_c, y_k, t_k)` of (26), (29), (33), (19);
3. the commanded :math:`(u_r, u_l)` of (4) enters a delay line of ``delay`` samples;
   what leaves it is saturated (A1) and held on the plant input until :math:`t_{k+1}`
   (before the first command arrives the motors get 0 V);
4. the controller states advance by one period, (D1):

   .. math::
       x_{c,k+1} = x_{c,k} + T\,f_c(x_{c,k}, y_k, t_k)\quad(\text{forward Euler}),\qquad
       \alpha_{f,k+1} = \alpha_{f,k} + (1 - e^{-T/\tau})(\alpha_k - \alpha_{f,k})

   and, with ``k_projection``, :math:`\hat k_{k+1}` is clamped to :math:`[k_{\min},
   k_{\max}]`.

Why this discretisation: it is what a controller on a microcontroller executes, one law
evaluation per period on one set of measurements (an RK4 step of the controller would
need the measurements between samples, which a sampled controller does not have).
Forward Euler is stable for the adaptive laws and the observer as long as
:math:`T\eta m \ll 1` and :math:`c_2 T < 2` (0.4 at 50 Hz with the paper's c2 = 20);
the filter (29) is the exception: its pole :math:`1/\tau` = 100 1/s makes forward Euler
unstable for T > 2 tau (below 50 Hz with tau = 0.01 s), so it uses its exact
discretisation under a held input (its ZOH equivalent), stable at every rate.  The
:math:`\dot\alpha_f` of (32), (35) is the law's own :math:`(\alpha - \alpha_f)/\tau` at
the sample.  As T -> 0 both updates tend to the continuous laws (tested: the sampled
run converges to the continuous one at first order in T).
"""
from __future__ import annotations

import numpy as np

from ..physics import actuator, observer, sensors
from ..physics.disturbances import disturbance
from ..physics.jit import borrow, njit
from ..physics.plant import plant_rhs
from ..physics.references import reference
from ..physics.slots import (
    P_CTRL_EVERY, P_DELAY, P_DIV_LIMIT, P_FILT, P_FILT_TAU, P_OBS, P_PHIREF, P_S, P_SAT, P_SAT_FREEZE, P_VREF,
    STATUS_DIVERGED, STATUS_OK, X_PHI, X_POSX, X_S, X_V, X_Z,
)
from .loop import _fill_diverged, _record, control_law, project_states, step_time

N_PLANT = X_POSX + 2  # v, phi, omega, x, y: the slots the plant integrates


@njit(cache=True)
def sampled_core(x, xt, dx, acc, u, aux, xm, dxc, ubuf, enc, p, table, dt, n_steps, sample_every, out, ctrl):
    """Sampled-data closed loop of controller ``ctrl``, in place, no allocation; same
    outputs as :func:`wmrctl.engine.rk4.rk4_core`.  ``xm``, ``dxc``: state-sized scratch,
    ``dxc`` zeros; ``ubuf``: the delay line, at least ``(delay + 1, 2)``, zeros; ``enc``:
    ``sensors.ENC_WIDTH`` zeros."""
    x, xt, dx, acc, u, aux, xm, dxc = (borrow(x), borrow(xt), borrow(dx), borrow(acc), borrow(u), borrow(aux),
                                       borrow(xm), borrow(dxc))
    ubuf, enc, p, table, out = borrow(ubuf), borrow(enc), borrow(p), borrow(table), borrow(out)
    n = x.shape[0]
    N = int(p[P_CTRL_EVERY])
    T = N * dt
    D = int(p[P_DELAY])
    sat_on = p[P_SAT] == 1.0
    obs = p[P_OBS] == 1.0
    obs_applied = sat_on or D > 0  # the observer is fed what is applied, when it differs
    freeze = p[P_SAT_FREEZE] == 1.0
    limit = p[P_DIV_LIMIT]
    f = int(p[P_FILT])  # the controller's filter state (alpha_f), -1: none
    tau = p[P_FILT_TAU]
    filt = tau * (1.0 - np.exp(-T / tau))  # (D1) exact filter step: alpha_f += filt * alpha_f'
    h6 = dt / 6.0
    enc[sensors.ENC_PHI0] = x[X_PHI]
    ur_a = 0.0
    ul_a = 0.0
    next_ctrl = 0
    next_sample = 0
    for i in range(n_steps + 1):
        t = step_time(i, dt, p)
        ctrl_now = i == next_ctrl
        if ctrl_now:
            k = i // N  # the controller sample's index
            for j in range(n):
                xm[j] = x[j]
            sensors.measure(x, p, k, T, enc, xm)                # (S1)-(S3)
            u1, u2, dh = control_law(t, xm, p, dxc, aux, ctrl)  # rates of x_c into dxc
            ur_c = u1 - u2                                       # (4)
            ul_c = u2
            slot = k % (D + 1)
            ubuf[slot, 0] = ur_c
            ubuf[slot, 1] = ul_c
            if k >= D:
                old = (k - D) % (D + 1)
                ur_a = ubuf[old, 0]
                ul_a = ubuf[old, 1]
            saturated = False
            if sat_on:
                ur_a, ul_a, saturated = actuator.saturate(ur_a, ul_a, p)  # (A1)
            if obs:
                z1, z2 = (ur_a + ul_a, ul_a) if obs_applied else (u1, u2)
                dxc[X_Z] = observer.Z_dot(xm, z1, z2, p)  # (19)
            if saturated and freeze:
                actuator.freeze_adaptation(dxc, p)  # (A2)
            aux[0] = u1
            aux[1] = u2
            aux[2] = ur_a
            aux[3] = ul_a
            aux[5] = dh
            aux[15] = ur_c
            aux[16] = ul_c
        if i == next_sample:
            aux[4] = disturbance(t, x, table)
            aux[6] = reference(t, p, P_VREF)[0]
            aux[7] = reference(t, p, P_PHIREF)[0]
            _record(out, i // sample_every, t, x, aux, p)
            next_sample += sample_every
        if ctrl_now:
            # (D1) the controller states advance by one period
            x[X_Z] += T * dxc[X_Z]
            for j in range(X_S, n):
                x[j] += (filt if j == f else T) * dxc[j]
            project_states(ctrl, x[X_S:], p[P_S:])  # e.g. NNDSC's (P2)
            next_ctrl += N
        if i == n_steps:
            break
        # plant (3): classical RK4 at dt with the held inputs (one call site per stage law)
        u[0] = ur_a
        u[1] = ul_a
        ds = 0.0
        for s in range(4):
            a = 0.0
            if s == 0:
                for j in range(N_PLANT):
                    xt[j] = x[j]
            else:
                a = dt if s == 3 else 0.5 * dt
                for j in range(N_PLANT):
                    xt[j] = x[j] + a * dx[j]
            u[2] = disturbance(t + a, xt, table)
            plant_rhs(t + a, xt, u, p, dx)
            if s == 0:
                ds = xt[X_V]
                for j in range(N_PLANT):
                    acc[j] = dx[j]
            elif s == 3:
                ds += xt[X_V]
                for j in range(N_PLANT):
                    acc[j] += dx[j]
            else:
                ds += 2.0 * xt[X_V]
                for j in range(N_PLANT):
                    acc[j] += 2.0 * dx[j]
        # path length s' = v integrated by the same RK4 stages (for the encoders)
        enc[sensors.ENC_S] += h6 * ds
        bad = False
        for j in range(N_PLANT):
            x[j] = x[j] + h6 * acc[j]
        for j in range(n):
            if not (abs(x[j]) < limit):  # also catches NaN
                bad = True
        if bad:
            _fill_diverged(out, i, sample_every, dt, p)
            return STATUS_DIVERGED, step_time(i + 1, dt, p)
    return STATUS_OK, step_time(n_steps, dt, p)


def make_sampled(ctrl: int):
    """The sampled-data kernel of controller ``ctrl`` over rows of a batch."""

    @njit(cache=True, nogil=True)
    def run(X0, P, D, dt, n_steps, sample_every, out, status, t_end, x, xt, dx, acc, u, aux, xm, dxc, ubuf, enc):
        for b in range(X0.shape[0]):
            for j in range(x.shape[0]):
                x[j] = X0[b, j]
                dxc[j] = 0.0
            for r in range(ubuf.shape[0]):
                ubuf[r, 0] = 0.0
                ubuf[r, 1] = 0.0
            for j in range(enc.shape[0]):
                enc[j] = 0.0
            aux[8] = np.nan
            status[b], t_end[b] = sampled_core(x, xt, dx, acc, u, aux, xm, dxc, ubuf, enc, P[b], D[b], dt, n_steps,
                                               sample_every, out[b], ctrl)

    return run
