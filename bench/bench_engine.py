"""Engine benchmark: wmrctl's compiled RK4 against python-control and scipy, same loop.

All three integrate the same closed loop (the compiled ``engine.closed_loop``, the
paper's friction case under NNDSC with observer, 20 s): wmrctl with its fixed-step RK4
kernel (dt = 1e-3, 20,000 steps), python-control's ``input_output_response`` (its
default, scipy RK45) and scipy's ``solve_ivp`` (RK45, default tolerances).  Times are
medians over ``--runs`` runs in this one process, after one warm-up run; ratios are to
python-control (given the compiled right-hand side, and, in a second process with
NUMBA_DISABLE_JIT=1, the same laws run as plain Python).  Agreement is checked on the heading phi(t) at the 0.01-s samples:
on a smooth case (no friction) RK4 must match solve_ivp DOP853 at rtol 1e-10 within
1e-7 rad; with the sgn() friction the differences are reported (adaptive solvers at
default tolerances are known to be off by about 1e-3 rad there).

    python bench/bench_engine.py            # needs the bench extra: pip install -e ".[bench]"
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from wmrctl import assemble, engine
from wmrctl.config import Scenario
from wmrctl.layout import OUT_COLUMNS

PHI = OUT_COLUMNS.index("phi")
SMOOTH_TOL = 1e-7


def scenario(friction: bool) -> Scenario:
    dist = [{"type": "friction", "Fc": 1.5, "B": 0.8}] if friction else [{"type": "sine", "amplitude": 0.5}]
    return Scenario.model_validate({"name": "bench", "controller": {"type": "nndsc-obs"}, "disturbances": dist})


def median_time(fn, runs: int) -> tuple[float, object]:
    out = fn()  # warm-up (compilation for the kernel)
    ts = []
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), out


def python_control(batch: engine.Batch):
    import control as ct

    p, table = batch.P[0], batch.D[0]
    n = batch.x0.shape[1]
    u = np.empty(3)
    aux = np.full(engine.N_AUX, np.nan)

    def updfcn(t, x, u_in, params):
        dx = np.empty(n)
        engine.closed_loop(t, x, p, table, u, dx, aux)
        return dx

    sys = ct.nlsys(updfcn, None, states=n, inputs=0, outputs=n, name="wmr")
    T = np.arange(batch.n_samples) * batch.sample_every * batch.dt

    def run():
        return ct.input_output_response(sys, T, 0, X0=batch.x0[0])

    return run, T


def interpreted_baseline(runs: int) -> float | None:
    """python-control on the same laws run as plain Python (NUMBA_DISABLE_JIT=1, the
    same source files): what a control engineer gets from a Python model.  Needs its own
    process, since numba reads that switch at import."""
    import json
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    out = subprocess.run([sys.executable, __file__, "--baseline-only", "--slow-runs", str(runs)],
                         capture_output=True, text=True, env=env)
    try:
        return json.loads(out.stdout.strip().splitlines()[-1])["python_control_s"]
    except (IndexError, ValueError, KeyError):
        return None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="timed runs per method (median)")
    ap.add_argument("--slow-runs", type=int, default=3, help="timed runs for python-control and solve_ivp")
    ap.add_argument("--baseline-only", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.baseline_only:
        import json

        run_pc, _ = python_control(assemble.batch([scenario(friction=True)]))
        t, _ = median_time(run_pc, args.slow_runs)
        print(json.dumps({"python_control_s": t}))
        return

    b = assemble.batch([scenario(friction=True)])
    steps = b.n_steps
    t_rk4, res = median_time(lambda: engine.run_rk4(b), args.runs)
    t_eng = statistics.median([engine.run_rk4(b).engine_s for _ in range(args.runs)])
    phi_rk4 = res.out[0, :, PHI]

    rows = [("wmrctl RK4 (numba), engine_s", t_eng, steps), ("wmrctl RK4 (numba), whole call", t_rk4, steps)]
    t_ivp, ivp = median_time(lambda: engine.run_solve_ivp(b, method="RK45", rtol=1e-3, atol=1e-6), args.slow_runs)
    rows.append(("scipy solve_ivp RK45 (default tol)", t_ivp, None))
    pc_note = ""
    try:
        run_pc, T = python_control(b)
        t_pc, pc = median_time(run_pc, args.slow_runs)
        rows.append(("python-control input_output_response", t_pc, None))
        phi_pc = pc.states[1]
    except ImportError:
        t_pc, phi_pc = float("nan"), None
        pc_note = " (python-control not installed: pip install -e '.[bench]')"

    t_interp = interpreted_baseline(args.slow_runs) if t_pc == t_pc else None
    if t_interp is not None:
        rows.append(("python-control, same laws as plain Python", t_interp, None))
    print(f"closed loop: NNDSC + observer, friction (51), 20 s, {steps} RK4 steps of 1e-3 s{pc_note}")
    print(f"{'method':44s} {'wall (s)':>9s} {'steps/s':>10s} {'pc(compiled rhs)/this':>22s} {'pc(python rhs)/this':>20s}")
    for name, t, n in rows:
        sps = f"{n / t:,.0f}" if n else "adaptive"
        r1 = f"{t_pc / t:,.1f}x" if t_pc == t_pc else "-"
        r2 = f"{t_interp / t:,.1f}x" if t_interp else "-"
        print(f"{name:44s} {t:9.4f} {sps:>10s} {r1:>22s} {r2:>20s}")

    print("\nagreement on phi(t), friction case (sgn() makes adaptive solvers inexact):")
    print(f"  max |RK4 - solve_ivp RK45|      = {np.max(np.abs(phi_rk4 - ivp.out[0, :, PHI])):.3g} rad")
    if phi_pc is not None:
        print(f"  max |RK4 - python-control|      = {np.max(np.abs(phi_rk4 - phi_pc)):.3g} rad")

    s = assemble.batch([scenario(friction=False)])
    a = engine.run_rk4(s).out[0, :, PHI]
    c = engine.run_solve_ivp(s, method="DOP853", rtol=1e-10, atol=1e-12).out[0, :, PHI]
    d = float(np.max(np.abs(a - c)))
    print(f"smooth case (sine disturbance): max |RK4 - DOP853 rtol 1e-10| = {d:.3g} rad "
          f"(tolerance {SMOOTH_TOL:g}): {'agree' if d <= SMOOTH_TOL else 'DISAGREE'}")

    single = engine.run_rk4(s).out[0]
    together = engine.run_rk4(assemble.batch([scenario(False), scenario(True), scenario(False)])).out[0]
    print(f"batched == single: {np.array_equal(single, together, equal_nan=True)}")


if __name__ == "__main__":
    main()
