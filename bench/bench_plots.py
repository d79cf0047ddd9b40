"""Plotting benchmark: wall time of ``wmrctl simulate configs/example.yaml`` with figures
against ``--no-plots`` (the baseline, run just before it in the same loop), and of
``wmrctl reproduce`` with a warm kernel cache, both with the default figures
(``--figures paper``) and with ``--figures all``.  Targets (default figures): ratio <= 1.6,
reproduce <= 3 s on 2 cores.

    python bench/bench_plots.py [--repeat 15]

Ratios are given three ways: min over min, median over median, and pair by pair (each
figures run over the no-plots run just before it, the most robust to a machine whose
load drifts).  For the question whether drawing in worker processes pays, it also times
``wmrctl plot FOLDER --out DIR``, which draws the same figures of the saved run in its
own process (no workers), against ``wmrctl runs DIR`` (the command line's import and a
folder read, no figure).
Public tools only: ``time.perf_counter`` around subprocesses.
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def wall(args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, cwd=ROOT)
    return time.perf_counter() - t0


def line(name: str, xs: list[float]) -> str:
    return f"{name:34s} min {min(xs):6.2f} s  median {statistics.median(xs):6.2f} s  (n={len(xs)})"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=15)
    a = ap.parse_args()
    exe = [sys.executable, "-m", "wmrctl"]
    cfg = str(ROOT / "configs" / "example.yaml")
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as out:
        sim = exe + ["simulate", cfg, "-o", out]
        wall(sim + ["--no-plots"])           # warm the kernel cache and the OS file cache
        wall(sim)
        base, plots, every = [], [], []
        for _ in range(a.repeat):
            base.append(wall(sim + ["--no-plots"]))
            plots.append(wall(sim))
            every.append(wall(sim + ["--figures", "all"]))
        n_paper = len(list(next(p for p in sorted(Path(out).iterdir()) if (p / "fig4_velocity.png").exists()).glob("*.png")))
        folder = next(p for p in sorted(Path(out).iterdir()) if (p / "path.png").exists())
        redraw = [wall(exe + ["plot", str(folder), "--out", str(Path(out) / f"redraw{i}")])
                  for i in range(max(3, a.repeat // 3))]
        floor = [wall(exe + ["runs", out]) for _ in range(max(3, a.repeat // 3))]
        n_figs = len(list(folder.glob("*.png")))
        rep = exe + ["reproduce", "-o", out]
        wall(rep)
        repro, repro_np, repro_all = [], [], []
        for _ in range(max(3, a.repeat // 3)):
            repro_np.append(wall(rep + ["--no-plots"]))
            repro.append(wall(rep))
            repro_all.append(wall(rep + ["--figures", "all"]))
    load1 = os.getloadavg()
    try:
        cpu = next(ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name"))
    except (OSError, StopIteration):
        cpu = platform.processor()
    import matplotlib
    import numpy

    md = statistics.median
    print(f"# bench_plots  {datetime.now():%Y-%m-%d %H:%M}  cpu: {cpu} x{os.cpu_count()}")
    print(f"# load average (1, 5, 15 min) before {' '.join(f'{x:.2f}' for x in load0)}, "
          f"after {' '.join(f'{x:.2f}' for x in load1)}")
    print(f"# python {platform.python_version()}, numpy {numpy.__version__}, matplotlib {matplotlib.__version__}")
    print(line("simulate --no-plots", base))
    for name, xs, target in ((f"simulate ({n_paper} figures, default)", plots, "   (target <= 1.6)"),
                             (f"simulate --figures all ({n_figs})", every, "")):
        print(line(name, xs))
        pairs = sorted(p / b for p, b in zip(xs, base))
        print(f"ratio figures / no-plots           min/min {min(xs) / min(base):.2f}   median/median "
              f"{md(xs) / md(base):.2f}   pair by pair median {md(pairs):.2f} ({pairs[0]:.2f}-{pairs[-1]:.2f})"
              + target)
    print(line("plot FOLDER --out (in-process)", redraw))
    print(line("runs (the command line's floor)", floor))
    print(f"drawing the set in the command's own process costs about {md(redraw) - md(floor):.2f} s "
          f"(median plot - median runs); with workers simulate costs {md(every) - md(base):.2f} s more "
          "than --no-plots (medians, --figures all)")
    print(line("reproduce --no-plots", repro_np))
    print(line("reproduce (figures + report.html)", repro) + "   (target <= 3 s)")
    print(line("reproduce --figures all", repro_all))


if __name__ == "__main__":
    main()
