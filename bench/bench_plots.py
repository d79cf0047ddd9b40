"""Plotting benchmark: wall time of `wmrctl simulate` with figures against `--no-plots`
(the baseline, run interleaved in the same loop), and of `wmrctl reproduce` with a warm
kernel cache.  Targets (issue 14): ratio <= 1.3, reproduce <= 3 s on 2 cores.

    python bench/bench_plots.py [--repeat 5]

Prints min and median of each; on a shared machine compare the ratios of one run.

It then measures, in this process, what drawing costs: the CPU time to draw and save the
simulate figure set (every figure of ``configs/example.yaml``; and with matplotlib's own
text rendering, without figures/glyphcache.py's bitmaps), the part the drawing
workers do ahead (the blank figures of its layouts, built while the command simulates),
the part left after the hand-over (drawn in a process forked after the blank figures are
built, the text store of earlier commands loaded and the collector's objects frozen, as
the sibling worker draws it, in a fresh process; and without the store), and matplotlib's own floor on this machine, the cost
of a figure and of one axes (a line of 2001 points, labels and a grid, this project's
layout and 150-dpi PNG save; fitted from figures of 1 and 4 axes).  The part left after
the hand-over, shared by the two drawing workers, gives the smallest ratio this drawing
of that set can reach here.
"""
from __future__ import annotations

import argparse
import os
import pickle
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    exe = [sys.executable, "-m", "wmrctl"]
    cfg = str(ROOT / "configs" / "example.yaml")
    with tempfile.TemporaryDirectory() as out:
        sim = exe + ["simulate", cfg, "-o", out]
        wall(sim + ["--no-plots"])           # warm the kernel cache and the OS file cache
        wall(sim)
        base, plots = [], []
        for _ in range(a.repeat):
            base.append(wall(sim + ["--no-plots"]))
            plots.append(wall(sim))
        rep = exe + ["reproduce", "-o", out]
        wall(rep)
        repro = [wall(rep) for _ in range(max(3, a.repeat // 2))]
        repro_np = [wall(rep + ["--no-plots"]) for _ in range(max(3, a.repeat // 2))]
    try:
        cpu = next(ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name"))
    except (OSError, StopIteration):
        cpu = platform.processor()
    import matplotlib
    import numpy

    print(f"# bench_plots  {datetime.now():%Y-%m-%d %H:%M}  cpu: {cpu} x{os.cpu_count()}  load: "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"# python {platform.python_version()}, numpy {numpy.__version__}, matplotlib {matplotlib.__version__}")
    md = statistics.median
    print(f"simulate --no-plots      min {min(base):6.2f} s  median {md(base):6.2f} s  (n={len(base)})")
    print(f"simulate (figures)       min {min(plots):6.2f} s  median {md(plots):6.2f} s")
    print(f"ratio figures/no-plots   min/min {min(plots) / min(base):5.2f}   median/median {md(plots) / md(base):5.2f}"
          "   (target <= 1.3)")
    pairs = sorted(p / b for p, b in zip(plots, base))
    print(f"ratio, pair by pair      median {md(pairs):5.2f}   min {pairs[0]:.2f}   max {pairs[-1]:.2f}"
          "   (each figures run over the no-plots run just before it: robust to the machine's drift)")
    print(f"reproduce (figures+html) min {min(repro):6.2f} s  median {md(repro):6.2f} s  (n={len(repro)}, target <= 3 s)")
    print(f"reproduce --no-plots     min {min(repro_np):6.2f} s  median {md(repro_np):6.2f} s")
    floor(cfg, min(base), min(plots))


def _cpu(fn, repeat=3) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


AFTER = r"""
import gc, os, pickle, resource, sys, time
mode, jobs_file = sys.argv[1], sys.argv[2]
if mode == "no-store":
    os.environ["WMRCTL_NO_CACHE"] = "1"
import matplotlib
matplotlib.use("Agg")
from wmrctl.outputs import figures as F
from wmrctl.outputs.figures import worker
jobs = pickle.loads(open(jobs_file, "rb").read())
worker.keep_freed_memory()                      # as the leader's _init
worker.head_start()
r, w = os.pipe()
if os.fork() == 0:
    spent, began = [0.0], [0.0]
    def clock(phase, info):
        if phase == "start":
            began[0] = time.process_time()
        else:
            spent[0] += time.process_time() - began[0]
    gc.callbacks.append(clock)
    f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    t0 = time.process_time()
    for j in jobs:
        F.draw_one(j)
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0
    os.write(w, repr((time.process_time() - t0, spent[0], faults)).encode())
    os._exit(0)
os.close(w)
print(os.read(r, 1000).decode())
os.wait()
"""


def after(mode: str, jobs_file: Path) -> tuple:
    """As a sibling worker draws, in a fresh process: the leader's head start (its warm-up,
    which parses the time label only, the text store of earlier commands, the blank
    figures and the collector's freeze), then a fork, whose drawing of the whole set is
    timed: CPU seconds, the garbage collector's part of them, page faults.  ``mode``:
    ``leader`` as the leader does it; ``no-store`` without the text store."""
    out = subprocess.run([sys.executable, "-c", AFTER, mode, str(jobs_file)], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    return tuple(float(x) for x in out.stdout.strip().strip("()").split(","))


def floor(cfg: str, base: float, plots: float) -> None:
    """The drawing cost of the simulate figure set, split into what the workers build ahead
    (blank figures of the set's layouts, while the command still simulates) and what is
    left after the hand-over, against matplotlib's per-figure and per-axes floor with the
    project's own layout and save (all measured here, warm, in CPU seconds)."""
    import matplotlib
    matplotlib.use("Agg")
    import numpy as np

    from wmrctl.engine.runner import run_scenarios
    from wmrctl.experiments.simulate import measure
    from wmrctl.outputs import figures as F
    from wmrctl.outputs.figures import extra, layouts, paper
    from wmrctl.outputs.figures.common import label, save
    from wmrctl.scenario.loader import load
    from wmrctl.scenario.schema import Scenario

    run = run_scenarios([load(Path(cfg), Scenario, None)])[0]
    measure([run])
    keys = paper.LAYOUTS + extra.LAYOUTS
    with tempfile.TemporaryDirectory() as out:
        jobs = F.standard([run], Path(out), run.scenario.name)
        n_axes = sum(len(F.figure_of(j).axes) for j in jobs)
        draw_set = lambda: [F.draw_one(j) for j in jobs]  # noqa: E731
        ours, stock = [], []
        for _ in range(7):            # interleaved pairs: the host's speed drifts between them
            ours.append(_cpu(draw_set, 1))
            with _stock_text():
                stock.append(_cpu(draw_set, 1))
        set_cpu, stock_cpu = min(ours), min(stock)
        text_ratio = statistics.median(a / b for a, b in zip(ours, stock))
        ahead = _cpu(lambda: (layouts.prebuild(keys), layouts._STOCK.clear()))

        jobs_file = Path(out) / "jobs.pickle"
        jobs_file.write_bytes(pickle.dumps(jobs))
        runs = {mode: [] for mode in ("leader", "no-store")}
        for _ in range(3):            # interleaved: the host's speed drifts between them
            for mode in runs:
                runs[mode].append(after(mode, jobs_file))
        left, left_gc, left_faults = min(runs["leader"])
        t = np.linspace(0, 20, 2001)

        def one(k):
            fig, axes = layouts.new_figure(10, 4, 1, k)
            for ax in np.ravel(axes):
                ax.plot(t, np.sin(t))
                ax.set(xlabel=label("t"), ylabel=label("v"))
            save(fig, Path(out) / "floor", ("png",))

        one(1)
        c1, c4 = _cpu(lambda: [one(1) for _ in range(5)]) / 5, _cpu(lambda: [one(4) for _ in range(5)]) / 5
        pngs = _png_encoders([F.figure_of(j) for j in jobs])
    per_axes = (c4 - c1) / 3
    per_fig = c1 - per_axes
    fl = len(jobs) * per_fig + n_axes * per_axes
    print(f"figure set of simulate   {len(jobs)} figures, {n_axes} axes: {set_cpu:.2f} s CPU to draw and save (warm)")
    print(f"  text as matplotlib     {stock_cpu:.2f} s CPU for the same set with each glyph rendered every time "
          f"(figures/glyphcache.py off; the same bytes); with the caches {text_ratio:.2f} of that, median of 7 "
          "interleaved pairs")
    print(f"  built ahead            {ahead:.2f} s CPU (blank figures and their ticks, while the command simulates)")
    print(f"  left after hand-over   {left:.2f} s CPU, {left / 2:.2f} s on each of 2 workers at best "
          f"(garbage collector {left_gc:.3f} s of it; {int(left_faults)} page faults)")
    cold = min(runs["no-store"])
    print(f"  without the text store {cold[0]:.2f} s CPU: every glyph rendered and every mathtext label parsed again "
          "(figures/textstore.py; WMRCTL_NO_CACHE=1)")
    print(f"matplotlib floor here    {per_fig * 1e3:.0f} ms per figure + {per_axes * 1e3:.0f} ms per axes "
          f"-> {fl:.2f} s CPU for that set (one line per axes, labels, grid, this project's layout and PNG save)")
    (ours, ours_b), (pil, pil_b) = pngs
    from wmrctl.outputs.figures.png import COMPRESSOR
    print(f"PNG encoding of that set {ours:.3f} s CPU, {ours_b / 1e3:.0f} kB (RGBA rows Up-filtered with numpy, {COMPRESSOR}); "
          f"Pillow {pil:.3f} s, {pil_b / 1e3:.0f} kB (its adaptive filters, zlib 1); same pixels")
    print(f"smallest ratio possible  (no-plots + left / 2 workers) / no-plots = {(base + left / 2) / base:.2f}"
          f"   (measured {plots / base:.2f})")


def _stock_text():
    """A context in which figures draw their text with matplotlib's own renderer."""
    from unittest import mock

    from wmrctl.outputs.figures import glyphcache

    return mock.patch.object(glyphcache, "install", lambda renderer: None)


def _png_encoders(figs):
    """CPU time and bytes to encode the set's drawn pixels: the project's PNG writer
    (RGBA) against Pillow's (RGBA, as matplotlib's own savefig, zlib level 1); both must
    decode to the same pixels."""
    import io

    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    from wmrctl.outputs.figures import png
    from wmrctl.outputs.figures.common import DPI

    bufs = []
    for fig in figs:
        c = FigureCanvasAgg(fig)
        c.draw()
        bufs.append(np.asarray(c.buffer_rgba()).copy())
    ours = [png.encode(b, DPI) for b in bufs]

    def pil(b):
        f = io.BytesIO()
        Image.fromarray(b).save(f, format="png", compress_level=1, dpi=(DPI, DPI))
        return f.getvalue()

    theirs = [pil(b) for b in bufs]
    for a, b, px in zip(ours, theirs, bufs):
        assert (np.asarray(Image.open(io.BytesIO(a))) == np.asarray(Image.open(io.BytesIO(b)))).all()
        assert (np.asarray(Image.open(io.BytesIO(a))) == px).all()
    return ((_cpu(lambda: [png.encode(b, DPI) for b in bufs], 5), sum(map(len, ours))),
            (_cpu(lambda: [pil(b) for b in bufs], 5), sum(map(len, theirs))))


if __name__ == "__main__":
    main()
