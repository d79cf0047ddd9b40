"""What the glyph cache (wmrctl/outputs/figures/glyphcache.py) saves a drawing worker, in
instructions executed, which do not drift with the host's speed as CPU seconds do.

    python bench/bench_text.py            # needs valgrind (cachegrind); about 3 minutes on 2 cores

For each of the two drawing workers' shares of the simulate figure set of
``configs/example.yaml`` (as the workers' claiming splits it when every job takes the time its cost estimate says), a fresh process warms matplotlib
builds the blank figures and freezes the collector as the leader does (worker.head_start), then draws its share; the same process
without drawing is the baseline, so the difference is the drawing after the hand-over
(caches cold but for the warm-up, as in a worker of a first command: the text store
of earlier commands is off, ``WMRCTL_NO_CACHE=1``; ``bench_plots.py`` measures it).  Each is run with the caches and with
matplotlib's own text rendering (``glyphcache.install`` made a no-op); the figures are
the same bytes either way (tests/test_glyphcache.py).  The instruction counts are
cachegrind's "I refs" of the whole process.
"""
from __future__ import annotations

import os
import pickle
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from datetime import datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import pickle, sys
import matplotlib
matplotlib.use("Agg")
from wmrctl.outputs import figures as F
from wmrctl.outputs.figures import glyphcache
from wmrctl.outputs.figures.worker import cost
from wmrctl.outputs.figures.worker import head_start
mode, draw, part, jobs_file = sys.argv[1], sys.argv[2] == "draw", int(sys.argv[3]), sys.argv[4]
if mode == "stock":
    glyphcache.install = lambda renderer: None
jobs = pickle.load(open(jobs_file, "rb"))
head_start()
def shares(jobs, n=2):
    # longest processing time first on the cost estimate: the split the workers' claiming
    # (worker.claims, heaviest first) gives when each job takes the time its cost says
    load, parts = [0] * n, [[] for _ in range(n)]
    for k in sorted(range(len(jobs)), key=lambda k: (-cost(jobs[k]), k)):
        i = load.index(min(load))
        parts[i].append(k)
        load[i] += cost(jobs[k])
    return parts
if draw:
    for k in shares(jobs)[part]:
        F.draw_one(jobs[k])
"""


def jobs_file(out: Path) -> Path:
    """The figure jobs of one simulate run, pickled (the child processes do not load the
    engine: under valgrind its kernels would be compiled again)."""
    from wmrctl.engine.runner import run_scenarios
    from wmrctl.experiments.simulate import measure
    from wmrctl.outputs import figures as F
    from wmrctl.scenario.loader import load
    from wmrctl.scenario.schema import Scenario

    run = run_scenarios([load(ROOT / "configs" / "example.yaml", Scenario, None)])[0]
    measure([run])
    (out / "figs").mkdir()
    jobs = F.standard([run], out / "figs", run.scenario.name)
    path = out / "jobs.pkl"
    path.write_bytes(pickle.dumps(jobs))
    return path


def instructions(args: list[str]) -> int:
    env = {**os.environ, "WMRCTL_NO_CACHE": "1"}   # the glyph cache alone: no text store of earlier commands
    p = subprocess.run(["valgrind", "--tool=cachegrind", "--cache-sim=no", "--cachegrind-out-file=/dev/null",
                        sys.executable, "-c", CHILD, *args], capture_output=True, text=True, cwd=ROOT, check=True, env=env)
    return int(re.search(r"I\s+refs:\s+([\d,]+)", p.stderr).group(1).replace(",", ""))


def main() -> None:
    if shutil.which("valgrind") is None:
        sys.exit("bench_text.py needs valgrind (cachegrind)")
    import matplotlib

    with tempfile.TemporaryDirectory() as out:
        jf = str(jobs_file(Path(out)))
        runs = [(mode, draw, part) for part in (0, 1) for mode in ("cached", "stock") for draw in ("nodraw", "draw")]
        with ThreadPoolExecutor(2) as pool:
            counts = dict(zip(runs, pool.map(lambda r: instructions([r[0], r[1], str(r[2]), jf]), runs)))
    print(f"# bench_text  {datetime.now():%Y-%m-%d %H:%M}  python {platform.python_version()}, "
          f"matplotlib {matplotlib.__version__}; instructions (cachegrind I refs), not seconds")
    for part in (0, 1):
        d = {m: counts[(m, "draw", part)] - counts[(m, "nodraw", part)] for m in ("cached", "stock")}
        print(f"worker {part} share: drawing {d['cached'] / 1e9:.3f} G instructions with the glyph cache, "
              f"{d['stock'] / 1e9:.3f} G with matplotlib's text rendering: ratio {d['cached'] / d['stock']:.3f}")


if __name__ == "__main__":
    main()
