"""Engine benchmark: wmrctl's compiled RK4 against fixed-step plain Python, python-control
and scipy, on the same closed loop, in one process.

All integrate the same closed loop (``engine.loop.closed_loop``, the paper's friction case
under NNDSC with observer, 20 s): wmrctl with its compiled fixed-step RK4 kernel
(dt = 1e-3, 20,000 steps); the stable baseline, the same laws as plain Python (the
engine's source files imported a second time in this process with ``njit`` the
identity, see ``wmrctl.engine.interpreted.plain_python_engine``) in a plain
Python/numpy RK4 loop over the same 20,000 steps, so it does the same 80,000
right-hand-side calls on every machine; python-control's ``input_output_response``
(its default, scipy RK45), given the compiled right-hand side and the plain-Python
one; and scipy's ``solve_ivp`` (RK45, default tolerances).  The adaptive solvers take
a number of steps that depends on the machine's last bits under the sgn() friction,
so their ratios move from machine to machine; the fixed-step ratio does not depend
on any step count.  Times are medians over ``--runs`` runs in this one process, after
one warm-up run (none for the plain-Python loop, which compiles nothing), of wall and
CPU time; the ratios are taken on CPU time (``time.process_time``), which on a shared
machine does not count the time other processes held the CPU (it still feels their
use of the shared caches).  Agreement is checked on the heading phi(t) at the 0.01-s
samples: the fixed-step baseline must give the kernel's trajectory (same formulas,
same order of operations) to 1e-12 rad; on a smooth case (no friction) RK4 must match solve_ivp DOP853 at rtol 1e-10 within
1e-7 rad; with the sgn() friction the differences are reported (adaptive solvers at
default tolerances are known to be off by about 1e-3 rad there).

    python bench/bench_engine.py            # needs the bench extra: pip install ".[bench]"
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np
from benchenv import print_header

from wmrctl.engine import crosscheck
from wmrctl.engine import pack as assemble
from wmrctl.engine import rk4 as engine
from wmrctl.engine.interpreted import plain_python_engine
from wmrctl.engine.loop import rhs
from wmrctl.physics.slots import OUT_COLUMNS, P_CTRL, X_PHI
from wmrctl.scenario.schema import Scenario

PHI = OUT_COLUMNS.index("phi")
SMOOTH_TOL = 1e-7
SAME_LAWS_TOL = 1e-12  # compiled vs interpreted laws: last-bit differences only (FMA, libm)


def scenario(friction: bool) -> Scenario:
    dist = [{"type": "friction", "Fc": 1.5, "B": 0.8}] if friction else [{"type": "sine", "amplitude": 0.5}]
    return Scenario.model_validate({"name": "bench", "controller": {"type": "nndsc-obs"}, "disturbances": dist})


class Timed(NamedTuple):
    wall: float  # median wall time (s), time.perf_counter
    cpu: float   # median CPU time of this process (s), time.process_time
    out: object


def median_time(fn, runs: int, warmup: bool = True) -> Timed:
    """Median wall and CPU time of ``fn()`` over ``runs`` calls, after one warm-up call.

    Every method here runs on one thread, so its CPU time is its work; on a shared
    machine the wall time also counts the time other processes held the CPU, the CPU
    time does not.  The ratios are therefore taken on CPU time."""
    out = fn() if warmup else None  # warm-up (compilation for the kernel)
    wall, cpu = [], []
    for _ in range(runs):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return Timed(statistics.median(wall), statistics.median(cpu), out)


def rk4_plain(batch: engine.Batch, eng):
    """Classical RK4 in a plain Python/numpy loop over ``eng.closed_loop``: the same
    ``n_steps`` steps of ``dt`` as the kernel, the same stage formulas
    (x + a k_{s-1}, x + dt/6 (k0 + 2 k1 + 2 k2 + k3)); returns phi at the samples."""
    p, table = batch.P[0], batch.D[0]
    ctrl = int(p[P_CTRL])
    eng.kernel(ctrl, False)  # enters the controller's law in the registry's table
    dt, n_steps, every = float(batch.dt), int(batch.n_steps), int(batch.sample_every)
    u = np.empty(3)
    aux = np.full(engine.N_AUX, np.nan)
    K = np.empty((4, batch.x0.shape[1]))
    h6 = dt / 6.0

    def run():
        x = batch.x0[0].copy()
        phi = np.empty(batch.n_samples)
        for i in range(n_steps + 1):
            t = i * dt
            if i % every == 0:
                phi[i // every] = x[X_PHI]
            if i == n_steps:
                break
            eng.closed_loop(t, x, p, table, u, K[0], aux, ctrl)
            eng.closed_loop(t + 0.5 * dt, x + 0.5 * dt * K[0], p, table, u, K[1], aux, ctrl)
            eng.closed_loop(t + 0.5 * dt, x + 0.5 * dt * K[1], p, table, u, K[2], aux, ctrl)
            eng.closed_loop(t + dt, x + dt * K[2], p, table, u, K[3], aux, ctrl)
            x = x + h6 * (K[0] + 2.0 * K[1] + 2.0 * K[2] + K[3])
        return phi

    return run


def python_control(batch: engine.Batch, eng=engine):
    """python-control's ``input_output_response`` on the closed loop ``eng.closed_loop``
    (the compiled one by default; ``plain_python_engine()`` for plain Python)."""
    import control as ct

    p, table = batch.P[0], batch.D[0]
    n = batch.x0.shape[1]
    u = np.empty(3)
    aux = np.full(engine.N_AUX, np.nan)
    ctrl = int(p[P_CTRL])
    closed = rhs(ctrl) if eng is engine else (lambda *a: eng.closed_loop(*a, ctrl))

    def updfcn(t, x, u_in, params):
        dx = np.empty(n)
        closed(t, x, p, table, u, dx, aux)
        return dx

    sys = ct.nlsys(updfcn, None, states=n, inputs=0, outputs=n, name="wmr")
    T = np.arange(batch.n_samples) * batch.sample_every * batch.dt

    def run():
        return ct.input_output_response(sys, T, 0, X0=batch.x0[0])

    return run, T


ROBOT = {"controller": {"type": "nndsc-obs", "rate_hz": 100.0, "delay_samples": 1},
         "plant": {"preset": "pioneer-3dx"}, "actuator": {"u_max": 12.0},
         "sensors": {"noise": {"v": 0.01, "phi": 0.002, "omega": 0.02, "seed": 7}, "encoders": {"ticks_per_rev": 2000}}}


def against_tree(root: Path, runs: int) -> None:
    """This tree's engine against another tree's, alternately in this process (so that
    the load of a shared machine hits both alike): engine_s of run_rk4 per step, the
    benchmark's continuous case, a robot-loop (sampled-data) case, and a batch of 12
    continuous runs (this tree: threads over a serial kernel)."""
    from bench_vs_tree import load_tree

    b_rk4, b_pack, b_schema = load_tree(root.resolve(), "wmrctl_baseline")
    cont = {"name": "bench", "controller": {"type": "nndsc-obs"}, "disturbances": [{"type": "friction", "Fc": 1.5, "B": 0.8}]}
    cases = {"continuous, 1 run": [cont], "robot loop (100 Hz, noise, encoders), 1 run": [{**cont, **ROBOT}],
             "continuous, batch of 12": [{**cont, "plant": {"k_scale": 0.5 + 0.1 * i}} for i in range(12)]}
    print(f"\nagainst the --baseline tree: engine_s per RK4 step (median of {runs} alternating runs; the two trees' "
          "trajectories compared bit for bit)")
    for name, docs in cases.items():
        this = assemble.batch([Scenario.model_validate(d) for d in docs])
        base = b_pack.batch([b_schema.Scenario.model_validate(d) for d in docs])
        engine.run_rk4(this), b_rk4.run_rk4(base)  # compile or load both
        t_this, t_base = [], []
        for _ in range(runs):
            t_base.append(b_rk4.run_rk4(base).engine_s)
            t_this.append(engine.run_rk4(this).engine_s)
        same = np.array_equal(engine.run_rk4(this).out[..., :16], b_rk4.run_rk4(base).out[..., :16], equal_nan=True)
        steps = this.n_steps * this.x0.shape[0]
        mb, mt = statistics.median(t_base), statistics.median(t_this)
        print(f"  {name:46s} baseline {1e9 * mb / steps:7.1f} ns  this {1e9 * mt / steps:7.1f} ns  "
              f"this/baseline {mt / mb:5.3f}  identical: {same}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=21, help="timed runs of the compiled kernel (median)")
    ap.add_argument("--slow-runs", type=int, default=3, help="timed runs of the plain-Python RK4 loop, python-control and solve_ivp (median)")
    ap.add_argument("--baseline", type=Path, default=None,
                    help="root of another source tree of wmrctl (git archive <commit> | tar -x -C DIR): its engine "
                         "timed against this one's, alternately, in this process")
    args = ap.parse_args()

    b = assemble.batch([scenario(friction=True)])
    steps = b.n_steps
    rk4 = median_time(lambda: engine.run_rk4(b), args.runs)
    t_eng = statistics.median([engine.run_rk4(b).engine_s for _ in range(args.runs)])
    phi_rk4 = rk4.out.out[0, :, PHI]

    plain = plain_python_engine()
    fix = median_time(rk4_plain(b, plain), args.slow_runs, warmup=False)
    phi_fix = fix.out
    rows = [("wmrctl RK4 (numba), run_rk4 call", rk4, steps), ("plain Python RK4 loop, same laws, same steps", fix, steps)]
    ivp = median_time(lambda: crosscheck.run_solve_ivp(b, method="RK45", rtol=1e-3, atol=1e-6), args.slow_runs)
    rows.append(("scipy solve_ivp RK45 (default tol)", ivp, None))
    nan = Timed(float("nan"), float("nan"), None)
    pc, pi, pc_note = nan, nan, ""
    try:
        run_pc, T = python_control(b)
        pc = median_time(run_pc, args.slow_runs)
        rows.append(("python-control input_output_response", pc, None))
    except ImportError:
        pc_note = " (python-control not installed: pip install '.[bench]')"
    if pc.out is not None:
        run_pi, _ = python_control(b, plain)
        pi = median_time(run_pi, args.slow_runs)
        rows.append(("python-control, same laws as plain Python", pi, None))
    phi_pc = pc.out.states[1] if pc.out is not None else None
    print_header("bench/bench_engine.py")
    print(f"closed loop: NNDSC + observer, friction (51), 20 s, {steps} RK4 steps of 1e-3 s{pc_note}")
    print("medians; ratios = the column's baseline CPU time / this row's CPU time, all measured in this\n"
          "process; the fixed-step column does not depend on an adaptive solver's step count, the\n"
          "python-control columns do")
    print(f"{'method':46s} {'wall (s)':>9s} {'CPU (s)':>9s} {'steps/s CPU':>12s} {'RK4 python/this':>16s} "
          f"{'pc(compiled rhs)/this':>22s} {'pc(python rhs)/this':>20s}")

    def ratio(base, t):
        return f"{base.cpu / t.cpu:,.1f}x" if base.cpu == base.cpu else "-"

    for name, t, n in rows:
        sps = f"{n / t.cpu:,.0f}" if n else "adaptive"
        print(f"{name:46s} {t.wall:9.4f} {t.cpu:9.4f} {sps:>12s} {ratio(fix, t):>16s} {ratio(pc, t):>22s} {ratio(pi, t):>20s}")
    print(f"engine_s (wall time inside the kernel call, as manifests record it): median {1e3 * t_eng:.1f} ms")

    d_fix = float(np.max(np.abs(phi_rk4 - phi_fix)))
    print("\nagreement on phi(t), friction case (sgn() makes adaptive solvers inexact):")
    print(f"  max |RK4 numba - RK4 plain Python| = {d_fix:.3g} rad (tolerance {SAME_LAWS_TOL:g}): "
          f"{'agree' if d_fix <= SAME_LAWS_TOL else 'DISAGREE'}")
    print(f"  max |RK4 - solve_ivp RK45|      = {np.max(np.abs(phi_rk4 - ivp.out.out[0, :, PHI])):.3g} rad")
    if phi_pc is not None:
        print(f"  max |RK4 - python-control|      = {np.max(np.abs(phi_rk4 - phi_pc)):.3g} rad")
        print(f"  max |python-control: compiled - plain Python laws| = {np.max(np.abs(phi_pc - pi.out.states[1])):.3g} rad"
              f" (the fixed-step loops above agree to {d_fix:.3g} rad; python-control's two adaptive runs do not)")

    s = assemble.batch([scenario(friction=False)])
    a = engine.run_rk4(s).out[0, :, PHI]
    c = crosscheck.run_solve_ivp(s, method="DOP853", rtol=1e-10, atol=1e-12).out[0, :, PHI]
    d = float(np.max(np.abs(a - c)))
    print(f"smooth case (sine disturbance): max |RK4 - DOP853 rtol 1e-10| = {d:.3g} rad "
          f"(tolerance {SMOOTH_TOL:g}): {'agree' if d <= SMOOTH_TOL else 'DISAGREE'}")

    if args.baseline is not None:
        against_tree(args.baseline, args.runs)

    single = engine.run_rk4(s).out[0]
    together = engine.run_rk4(assemble.batch([scenario(False), scenario(True), scenario(False)])).out[0]
    print(f"batched == single: {np.array_equal(single, together, equal_nan=True)}")


if __name__ == "__main__":
    main()
