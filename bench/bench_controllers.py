"""Per-step cost of each built-in controller, this tree against another source tree.

Loads a second copy of the package from ``--baseline`` (for example the commit before the
controller interface, unpacked with ``git archive <commit> | tar -x -C /tmp/before``)
under another module name and times ``run_rk4`` of the two trees alternately in this one
process, so that the load of a shared machine hits both alike.  Each controller runs the
engine benchmark's case (friction (51), 20 s, dt = 1e-3, 20,000 RK4 steps), in
continuous control and in the robot loop (100 Hz, one sample of delay, saturation,
encoders, noise).  Prints the median engine_s per step of each tree, their ratio and
whether the two trees' trajectories are identical to the bit.  A controller the other
tree does not know (the baselines before the interface) is timed in this tree alone.

    git archive <commit> | tar -x -C /tmp/before
    python bench/bench_controllers.py --baseline /tmp/before [--runs 15]
"""
from __future__ import annotations

import argparse
import statistics
from pathlib import Path

import numpy as np
from bench_vs_tree import load_tree
from benchenv import print_header

from wmrctl.engine import pack, rk4
from wmrctl.physics.slots import N_OUT
from wmrctl.scenario.controllers import REGISTRY
from wmrctl.scenario.schema import Scenario

ROBOT = {"plant": {"preset": "pioneer-3dx"}, "actuator": {"u_max": 12.0},
         "sensors": {"noise": {"v": 0.01, "phi": 0.002, "omega": 0.02, "seed": 7}, "encoders": {"ticks_per_rev": 2000}}}


def case(cid: str, robot: bool) -> dict:
    ctrl = {"type": cid, **({"rate_hz": 100.0, "delay_samples": 1} if robot else {})}
    return {"name": "bench", "controller": ctrl, "disturbances": [{"type": "friction", "Fc": 1.5, "B": 0.8}],
            **(ROBOT if robot else {})}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--baseline", type=Path, required=True, help="root of the other source tree")
    ap.add_argument("--runs", type=int, default=15)
    ap.add_argument("--only", nargs="*", default=None, help="controller ids to time (default: every registered one)")
    args = ap.parse_args()
    b_rk4, b_pack, b_schema = load_tree(args.baseline.resolve(), "wmrctl_before")
    known = set(b_schema.CONTROLLER_TYPES)
    print_header("controllers: engine_s per RK4 step, this tree against --baseline")
    print(f"median of {args.runs} alternating runs; identical: the two trees' trajectories (the columns both "
          "record) equal to the bit")
    print(f"  {'controller':14s} {'loop':10s} {'baseline':>11s} {'this':>11s} {'this/baseline':>14s}  identical")
    for cid in args.only or REGISTRY:
        for robot in (False, True):
            doc = case(cid, robot)
            this = pack.batch([Scenario.model_validate(doc)])
            rk4.run_rk4(this)  # compile or load
            base = None
            if cid in known:
                base = b_pack.batch([b_schema.Scenario.model_validate(doc)])
                b_rk4.run_rk4(base)
            t_this, t_base = [], []
            for _ in range(args.runs):
                if base is not None:
                    t_base.append(b_rk4.run_rk4(base).engine_s)
                t_this.append(rk4.run_rk4(this).engine_s)
            steps = this.n_steps
            mt = statistics.median(t_this)
            loop = "robot" if robot else "continuous"
            if base is None:
                print(f"  {cid:14s} {loop:10s} {'-':>11s} {1e9 * mt / steps:8.1f} ns {'-':>14s}  -")
                continue
            mb = statistics.median(t_base)
            same = np.array_equal(rk4.run_rk4(this).out[..., :N_OUT], b_rk4.run_rk4(base).out[..., :N_OUT],
                                  equal_nan=True)
            print(f"  {cid:14s} {loop:10s} {1e9 * mb / steps:8.1f} ns {1e9 * mt / steps:8.1f} ns "
                  f"{mt / mb:14.3f}  {same}")


if __name__ == "__main__":
    main()
