"""Evidence for the k_hat safeguard default (docs/paper.md, "k̂ collapse: the evidence").

600-s runs of NNDSC and NNDSC + observer on every plant preset, in four cases (the
paper's nominal case, friction (51), k and c scaled x2, and the nominal case at
v_d = 0.15 m/s), under the printed law (26)/(33)
(``k_projection: {enabled: false}``) and under the project's safeguard (``enabled:
true``, default bounds [k/20, 50 k] of the preset's nominal k).  On turtlebot3-burger,
whose drive gain the paper's gains cannot invert (docs/robots.md), the same is run with
the project's design for it (the gains of configs/robot/turtlebot3-burger-nndsc-designed.yaml)
at v_d = 0.15 m/s.  Prints one markdown table row per run.

The outcome of a run is wmrctl's own (``wmrctl.outputs.analysis.outcomes``, docs/results.md):
``diverged``, ``adaptation_collapsed`` (k_hat <= 0.01 of the nominal k at some sample),
``lost_tracking`` (over t >= 5 s, |phi - phi_d| or |v - v_d| beyond its bound), ``ok``.
The columns add the smallest k_hat and the largest heading error over t >= 5 s and over
the last 100 s.

    python bench/kproj_evidence.py [--duration 600]
"""
from __future__ import annotations

import argparse
import math

from pathlib import Path

import numpy as np
import yaml

from wmrctl.engine.runner import run_scenarios
from wmrctl.experiments.simulate import measure
from wmrctl.scenario.schema import PRESETS
from wmrctl.scenario.schema import Scenario

ROOT = Path(__file__).resolve().parent.parent

CASES = {
    "nominal": {},
    "friction": {"disturbances": [{"type": "friction", "Fc": 1.5, "B": 0.8}]},
    "k,c x2": {"plant": {"k_scale": 2.0, "c_scale": 2.0}},
    # within every preset's reach (the Burger's top speed is 0.22 m/s)
    "nominal, v_d 0.15": {"references": {"v": {"type": "constant", "value": 0.15}}},
}
AFTER_S = 5.0
# The project's design for a preset on which the paper's gains cannot work (the gains of
# its compare file; docs/robots.md), run in the same cases at a speed the robot reaches
# and a step fine enough for its k, c x2 variant (|a2 c| = 1704 1/s).
DESIGNS = {"turtlebot3-burger": ROOT / "configs" / "robot" / "turtlebot3-burger-nndsc-designed.yaml"}
DESIGN_CASES = {
    "nominal, v_d 0.15": {},
    "friction, v_d 0.15": {"disturbances": [{"type": "friction", "Fc": 1.5, "B": 0.8}]},
    "k,c x2, v_d 0.15": {"plant": {"k_scale": 2.0, "c_scale": 2.0}},
}


def extremes(run) -> tuple[float, float, float]:
    """min k_hat and max |e_phi| over t >= 5 s, and max |e_phi| over the last 100 s."""
    t = run.ts["t"]
    e_phi = np.abs(run.ts["phi"] - run.ts["phi_ref"])
    late, last = t >= AFTER_S, t >= t[-1] - 100.0

    def pick(x, sel, f):
        x = x[sel]
        return float(f(x[np.isfinite(x)])) if np.isfinite(x).any() else math.nan

    return pick(run.ts["k_hat"], late, np.min), pick(e_phi, late, np.max), pick(e_phi, last, np.max)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=600.0)
    args = ap.parse_args()
    rows = []
    scenarios = []
    for preset in PRESETS:
        for case, extra in CASES.items():
            for ctl in ("nndsc", "nndsc-obs"):
                for law, enabled in (("printed", False), ("safeguard", True)):
                    d = {"name": "evidence", "controller": {"type": ctl, "k_projection": {"enabled": enabled}},
                         "plant": {"preset": preset, **extra.get("plant", {})},
                         "disturbances": extra.get("disturbances", []),
                         "references": extra.get("references", {}),
                         "simulation": {"duration": args.duration}, "output": {"sample_interval": 0.01}}
                    sc = Scenario.model_validate(d)
                    scenarios.append(sc)
                    rows.append((preset, case, ctl, law))
    for preset, path in DESIGNS.items():
        gains = {k: v for k, v in yaml.safe_load(path.read_text())["gains"]["nndsc"].items() if k != "rate_hz"}
        for case, extra in DESIGN_CASES.items():
            for ctl in ("nndsc", "nndsc-obs"):
                for law, enabled in (("printed", False), ("safeguard", True)):
                    d = {"name": "evidence", "controller": {"type": ctl, **gains, "k_projection": {"enabled": enabled}},
                         "plant": {"preset": preset, **extra.get("plant", {})},
                         "disturbances": extra.get("disturbances", []),
                         "references": {"v": {"type": "constant", "value": 0.15}},
                         "simulation": {"duration": args.duration, "dt": 0.00025}, "output": {"sample_interval": 0.01}}
                    scenarios.append(Scenario.model_validate(d))
                    rows.append((f"{preset} (design gains)", case, ctl, law))
    print("| preset | case | controller | k̂ law | outcome | t_end (s) | min k̂ (t ≥ 5 s) | max \\|e_φ\\| (t ≥ 5 s) | max \\|e_φ\\| (last 100 s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for sc, (preset, case, ctl, law) in zip(scenarios, rows):
        (run,) = run_scenarios([sc])
        measure([run])
        kmin, emax, elate = extremes(run) if run.outcome != "diverged" else (math.nan,) * 3
        print(f"| {preset} | {case} | {ctl} | {law} | {run.outcome} | {run.t_end:.2f} | {kmin:.4g} | {emax:.3g} | {elate:.3g} |",
              flush=True)


if __name__ == "__main__":
    main()
