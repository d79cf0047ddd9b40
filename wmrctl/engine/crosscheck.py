"""Cross-check of the RK4 engine with ``scipy.integrate.solve_ivp`` on the same laws."""
from __future__ import annotations

import time

import numpy as np

from ..physics.slots import N_OUT, O_T, P_CTRL, P_DIV_LIMIT, P_N_EXTRA, P_S, P_STEP_RATE, STATUS_DIVERGED, STATUS_OK, X_S
from ..scenario.controllers import compiled
from .loop import N_AUX, _record, rhs
from .rk4 import Batch, Result


def run_solve_ivp(batch: Batch, method: str = "RK45", rtol: float = 1e-6,
                  atol: float = 1e-9, max_step: float = np.inf) -> Result:
    """Cross-check: integrate each scenario with ``scipy.integrate.solve_ivp``.

    The right-hand side is the same compiled :func:`~wmrctl.engine.loop.closed_loop`; only the integrator
    differs.  Slow (one Python call per evaluation) and, with the sgn() friction, prone
    to stalling at tight tolerances: meant for checking, not for sweeps.
    """
    from scipy.integrate import solve_ivp

    B, n = batch.x0.shape
    S = batch.n_samples
    rate = batch.P[0, P_STEP_RATE] if batch.P.shape[0] else 0.0
    steps = np.arange(S) * batch.sample_every
    t_eval = steps / rate if rate > 0.0 else steps * batch.dt  # the sample times of the RK4 engine
    T = batch.n_steps * batch.dt
    extra = int(batch.P[:, P_N_EXTRA].max()) if B else 0
    out = np.full((B, S, N_OUT + extra), np.nan)
    status = np.zeros(B, dtype=np.int64)
    t_end = np.zeros(B)
    t0 = time.perf_counter()
    for b in range(B):
        p = batch.P[b]
        table = batch.D[b]
        u = np.empty(3)
        aux = np.full(N_AUX, np.nan)
        limit = p[P_DIV_LIMIT]
        ctrl = int(p[P_CTRL])
        closed = rhs(ctrl)

        def f(t, x, p=p, table=table, u=u, aux=aux, closed=closed):
            dx = np.zeros(n)  # a rate no law writes stays 0
            closed(t, x, p, table, u, dx, aux)
            return dx

        def blow_up(t, x, limit=limit):
            return limit - np.max(np.abs(x))
        blow_up.terminal = True

        sol = solve_ivp(f, (0.0, T), batch.x0[b], method=method, t_eval=t_eval,
                        rtol=rtol, atol=atol, max_step=max_step, events=blow_up)
        dx = np.zeros(n)
        project = compiled(ctrl).project
        for s in range(sol.t.shape[0]):
            y = np.ascontiguousarray(sol.y[:, s])
            if project is not None:
                # as the RK4 engine projects its states after every step (NNDSC's (P2): the
                # projected law (P1) keeps the exact k_hat inside [k_min, k_max]; an
                # adaptive step may overshoot)
                project(y[X_S:], p[P_S:])
            closed(sol.t[s], y, p, table, u, dx, aux)
            _record(out[b], s, sol.t[s], y, aux, p)
        out[b, :, O_T] = t_eval
        ok = sol.status == 0 and sol.t.shape[0] == S and np.all(np.isfinite(sol.y))
        status[b] = STATUS_OK if ok else STATUS_DIVERGED
        t_end[b] = sol.t[-1] if sol.t.shape[0] else 0.0
    return Result(out=out, status=status, t_end=t_end, engine_s=time.perf_counter() - t0,
                  info={"method": method, "rtol": rtol, "atol": atol})
