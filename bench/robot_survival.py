"""Which controller survives what: the outcome table of the robot sweep
(``configs/robot/sweep-rates-seeds.yaml``) from its ``summary.csv``.

The outcome of a job is the ``outcome`` column the sweep wrote (wmrctl's own judgement,
docs/results.md: ``diverged``, ``adaptation_collapsed``, ``lost_tracking`` when over the
steady-state window t >= 5 s max |phi - phi_d| > 0.5 rad or max |v - v_d| > 0.5 v_d, and
``ok``).  Prints, per preset, controller and rate, how many of the noise seeds ended ok,
the outcome counts, and the median of the two tracking errors over the jobs that ran to
the end.

    wmrctl sweep configs/robot/sweep-rates-seeds.yaml -o /tmp/r
    python bench/robot_survival.py /tmp/r/<folder>/summary.csv
"""
from __future__ import annotations

import csv
import statistics
import sys
from collections import defaultdict

OUTCOMES = ("ok", "lost_tracking", "adaptation_collapsed", "diverged")


def main(path: str) -> None:
    groups = defaultdict(list)
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            groups[(row["plant.preset"], row["controller.type"], float(row["controller.rate_hz"]))].append(row)
    print("| preset | controller | rate (Hz) | ok / seeds | outcomes | median max \\|e_v\\| (m/s) | median max \\|e_φ\\| (rad) |")
    print("|---|---|---|---|---|---|---|")
    for (preset, ctl, rate), rows in sorted(groups.items()):
        outs = [r["outcome"] for r in rows]
        counts = ", ".join(f"{o} {outs.count(o)}" for o in OUTCOMES if outs.count(o))
        ran = [r for r in rows if r["outcome"] != "diverged"]
        ev = [float(r["ss_max_abs_error_v"]) for r in ran]
        ep = [float(r["ss_max_abs_error_phi"]) for r in ran]
        mv = f"{statistics.median(ev):.3g}" if ev else "-"
        mp = f"{statistics.median(ep):.3g}" if ep else "-"
        print(f"| {preset} | {ctl} | {rate:g} | {outs.count('ok')} / {len(rows)} | {counts} | {mv} | {mp} |")


if __name__ == "__main__":
    main(sys.argv[1])
