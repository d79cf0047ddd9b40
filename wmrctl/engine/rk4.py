r"""Closed-loop simulator: fixed-step RK4 over the whole state (plant, filter, RBF
weights, k_hat, observer), compiled with numba, over a batch of scenarios.

The right-hand side is :func:`wmrctl.engine.loop.closed_loop` (each law written once, in
its own module; the ``solve_ivp`` cross-check, :mod:`wmrctl.engine.crosscheck`, calls
the same function).  With ``controller.rate_hz`` set, a scenario runs in the
sampled-data kernel of :mod:`wmrctl.engine.sampled` instead.

One kernel per controller and loop kind (:func:`kernel`), compiled when a command first
uses it and cached on disk: a command compiles only what it runs.  A kernel integrates
the rows of a batch one after the other, in work arrays its caller allocates (it
allocates nothing itself); a batch of several rows runs as slices on threads
(:func:`set_threads`), each scenario on its own, so the results do not depend on the
slicing.

A scenario whose state becomes non-finite or leaves ``|x| < divergence_limit`` stops
there and is marked ``STATUS_DIVERGED`` with its time; the other scenarios go on.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np

from ..physics.jit import borrow, njit
from ..physics.sensors import ENC_WIDTH
from ..physics.slots import N_OUT, P_CTRL, P_CTRL_EVERY, P_DELAY, P_DIV_LIMIT, P_N_EXTRA, P_S, STATUS_DIVERGED, STATUS_OK, X_S
from ..scenario.controllers import compiled
from .loop import N_AUX, _fill_diverged, _record, closed_loop, project_states, step_time


@njit(cache=True)
def rk4_core(x, xt, dx, acc, u, aux, p, table, dt, n_steps, sample_every, out, ctrl):
    """Classical RK4 over the closed loop of controller ``ctrl``, in place, with no
    allocation and no array views: ``xt`` the stage's state, ``dx`` its derivative,
    ``acc`` the sum k1 + 2 k2 + 2 k3 + k4 (summed in that order).

    The four stages share one call site of :func:`closed_loop` (stage ``s`` evaluates
    at ``t + c_s dt`` and ``x + a_s dt k_{s-1}``, the first stage at a copy of ``x``);
    the first stage of a step is the state at a sample time, so its ``aux`` is what
    gets recorded.
    """
    x, xt, dx, acc, u, aux, p, table, out = (borrow(x), borrow(xt), borrow(dx), borrow(acc), borrow(u),
                                              borrow(aux), borrow(p), borrow(table), borrow(out))
    n = x.shape[0]
    limit = p[P_DIV_LIMIT]
    h6 = dt / 6.0
    next_sample = 0  # step index of the next sample (no modulo in the loop)
    for i in range(n_steps + 1):
        t = step_time(i, dt, p)
        for s in range(4):
            a = 0.0
            if s == 0:
                for j in range(n):
                    xt[j] = x[j]
            else:
                a = dt if s == 3 else 0.5 * dt
                for j in range(n):
                    xt[j] = x[j] + a * dx[j]
            closed_loop(t + a, xt, p, table, u, dx, aux, ctrl)
            if s == 0:
                if i == next_sample:
                    _record(out, i // sample_every, t, x, aux, p)
                    next_sample += sample_every
                if i == n_steps:
                    break
                for j in range(n):
                    acc[j] = dx[j]
            elif s == 3:
                for j in range(n):
                    acc[j] += dx[j]
            else:
                for j in range(n):
                    acc[j] += 2.0 * dx[j]
        if i == n_steps:
            break
        bad = False
        for j in range(n):
            x[j] = x[j] + h6 * acc[j]
            if not (abs(x[j]) < limit):  # also catches NaN
                bad = True
        project_states(ctrl, x[X_S:], p[P_S:])  # the controller's projection, e.g. NNDSC's (P2)
        if bad:
            _fill_diverged(out, i, sample_every, dt, p)
            return STATUS_DIVERGED, step_time(i + 1, dt, p)
    return STATUS_OK, step_time(n_steps, dt, p)


def _continuous(ctrl: int):
    """The continuous-control kernel of controller ``ctrl``: RK4 over rows of a batch."""

    @njit(cache=True, nogil=True)
    def run(X0, P, D, dt, n_steps, sample_every, out, status, t_end, x, xt, dx, acc, u, aux):
        for b in range(X0.shape[0]):
            for j in range(x.shape[0]):
                x[j] = X0[b, j]
                dx[j] = 0.0  # a rate no law writes stays 0
            aux[8] = np.nan
            status[b], t_end[b] = rk4_core(x, xt, dx, acc, u, aux, P[b], D[b], dt, n_steps, sample_every,
                                           out[b], ctrl)

    return run


def _work(n: int, sampled: bool, delay: int) -> tuple:
    """The work arrays of one kernel call (one thread) for states of size ``n``."""
    w = (np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(3), np.empty(N_AUX))
    if sampled:
        w += (np.empty(n), np.empty(n), np.empty((delay + 1, 2)), np.empty(ENC_WIDTH))
    return w


_KERNELS: dict = {}


def kernel(ctrl, sampled: bool):
    """The compiled kernel of controller ``ctrl`` (a registered id, or its code) for the
    loop kind (sampled-data or continuous); made, and compiled or loaded from the disk
    cache, when first asked for.  The ids: ``wmrctl.scenario.controllers.REGISTRY``."""
    key = (compiled(ctrl).code, bool(sampled))
    k = _KERNELS.get(key)
    if k is None:
        from .sampled import make_sampled

        k = _KERNELS[key] = (make_sampled if sampled else _continuous)(key[0])
    return k


_THREADS = [os.cpu_count() or 1]


def set_threads(n: int) -> None:
    """Threads a batch of several rows runs on (default: one per CPU; a sweep worker uses 1)."""
    _THREADS[0] = max(1, int(n))


def get_threads() -> int:
    return _THREADS[0]


def _run_rows(ctrl: int, sampled: bool, x0, P, D, dt, n_steps, sample_every, out, status, t_end) -> None:
    """Rows of one kernel, in slices on up to :func:`get_threads` threads."""
    run = kernel(ctrl, sampled)
    B, n = x0.shape
    delay = int(P[:, P_DELAY].max()) if sampled else 0
    slices = min(get_threads(), B)
    if slices == 1:
        run(x0, P, D, dt, n_steps, sample_every, out, status, t_end, *_work(n, sampled, delay))
        return
    from concurrent.futures import ThreadPoolExecutor

    edges = np.linspace(0, B, slices + 1).astype(int)
    with ThreadPoolExecutor(slices) as pool:
        jobs = [pool.submit(run, x0[lo:hi], P[lo:hi], D[lo:hi], dt, n_steps, sample_every, out[lo:hi],
                            status[lo:hi], t_end[lo:hi], *_work(n, sampled, delay))
                for lo, hi in zip(edges[:-1], edges[1:])]
        for j in jobs:
            j.result()


def rk4_one(x0, p, table, dt, n_steps, sample_every, out):
    """Integrate one scenario into ``out`` (samples x N_OUT); returns ``(status, t_end)``."""
    status, t_end = np.zeros(1, dtype=np.int64), np.zeros(1)
    _run_rows(int(p[P_CTRL]), p[P_CTRL_EVERY] > 0.0, x0[None], p[None], table[None], dt, n_steps, sample_every,
              out[None], status, t_end)
    return status[0], t_end[0]


@dataclass
class Batch:
    """Scenarios that share a time grid and a state size, as flat arrays."""

    x0: np.ndarray          # (B, n)
    P: np.ndarray           # (B, N_PARAMS)
    D: np.ndarray           # (B, n_dist, 6)
    dt: float
    n_steps: int
    sample_every: int

    @property
    def n_samples(self) -> int:
        return self.n_steps // self.sample_every + 1


@dataclass
class Result:
    """Sampled trajectories of a batch: ``out[b, s, OUT_COLUMNS.index(name)]``."""

    out: np.ndarray         # (B, n_samples, N_OUT + the controllers' own columns)
    status: np.ndarray      # (B,) int
    t_end: np.ndarray       # (B,) time reached (duration, or divergence time)
    engine_s: float = 0.0
    info: dict = field(default_factory=dict)


def run_rk4(batch: Batch) -> Result:
    """Advance every scenario of ``batch`` with the compiled kernels of its controllers
    and loop kinds."""
    B = batch.x0.shape[0]
    x0, P, D = (np.ascontiguousarray(a) for a in (batch.x0, batch.P, batch.D))
    dt, n_steps, every = float(batch.dt), int(batch.n_steps), int(batch.sample_every)
    extra = int(P[:, P_N_EXTRA].max()) if B else 0  # the controllers' own columns after OUT_COLUMNS
    out = np.empty((B, batch.n_samples, N_OUT + extra))
    status = np.zeros(B, dtype=np.int64)
    t_end = np.zeros(B)
    kinds: dict[tuple, list[int]] = {}
    for b in range(B):
        kinds.setdefault((int(P[b, P_CTRL]), bool(P[b, P_CTRL_EVERY] > 0.0)), []).append(b)
    compile_s = engine_s = 0.0
    for (ctrl, sampled), rows in kinds.items():
        if not kernel(ctrl, sampled).signatures:
            # first call in this process: compile, or load from the disk cache, on a
            # zero-step run, so that engine_s is the integration alone
            t0 = time.perf_counter()
            _run_rows(ctrl, sampled, x0[rows[:1]], P[rows[:1]], D[rows[:1]], dt, 0, 1, np.empty((1, 1, N_OUT)),
                      np.zeros(1, dtype=np.int64), np.zeros(1))
            compile_s += time.perf_counter() - t0
        whole = len(rows) == B
        o, st, te = (out, status, t_end) if whole else (np.empty((len(rows),) + out.shape[1:]),
                                                         np.zeros(len(rows), dtype=np.int64), np.zeros(len(rows)))
        t0 = time.perf_counter()
        _run_rows(ctrl, sampled, x0 if whole else x0[rows], P if whole else P[rows], D if whole else D[rows],
                  dt, n_steps, every, o, st, te)
        engine_s += time.perf_counter() - t0
        if not whole:
            out[rows], status[rows], t_end[rows] = o, st, te
    return Result(out=out, status=status, t_end=t_end, engine_s=engine_s, info={"compile_s": compile_s})
