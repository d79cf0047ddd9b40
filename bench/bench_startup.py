"""Start-up benchmark.  In one run, against ``python -c "import numba"`` and ``python -c
"import numba; numba.njit(lambda: 0)()"`` (min of ``--runs``):

1. the README's set-up: on an empty kernel cache (``WMRCTL_CACHE_DIR`` pointed at a fresh
   folder), ``wmrctl warmup`` (wall and CPU), then a second ``warmup`` (warm); then the
   first ``simulate configs/example.yaml --no-plots`` after it (target: at most 5 s and at
   most 3x the warm run), the first ``compare dsc nndsc nndsc-obs --no-plots`` and the first
   robot-loop compare ``configs/robot/pioneer-3dx-100hz.yaml``, each then warm (min of
   ``--runs``), with whether any of them printed the compile line; on the warm runs, the
   ``total`` a command prints against the wall time the benchmark measures;
2. without the pre-build step: the same three commands each first on another empty cache,
   then warm, with the compile line's place in the cold run's stderr.

Then `wmrctl --help` and `wmrctl validate` against a bare `python -c pass` (the
baseline, run the same way in the same process), and which heavy modules each command
imports (none of numba, matplotlib, scipy may load).

    python bench/bench_startup.py [--runs 5]
"""
from __future__ import annotations

import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

from benchenv import print_header

ROOT = Path(__file__).resolve().parent.parent
HEAVY = ("numba", "matplotlib", "scipy", "llvmlite", "dask")


def wall(args: list[str], runs: int = 7) -> float:
    ts = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def heavy_imports(argv: list[str]) -> list[str]:
    code = ("import sys; from wmrctl.cli import app\n"
            f"try:\n    app({argv!r})\nexcept SystemExit:\n    pass\n"
            f"print('HEAVY:' + ','.join(m for m in {HEAVY!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("HEAVY:")][-1]
    return [m for m in line[len("HEAVY:"):].split(",") if m]


def _timed(args: list[str], env: dict, out: bool = False) -> tuple:
    """Wall and CPU seconds (user + system, children included) of one run, and its stderr
    (``out``: and its stdout)."""
    import os
    import resource

    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(args, stdout=subprocess.PIPE if out else subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True, env={**os.environ, **env}, cwd=ROOT, check=False)
    t = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return (t, cpu, done.stderr, done.stdout) if out else (t, cpu, done.stderr)


COMPILE_LINE = "compiling the simulation kernels"
TOTAL = re.compile(r"total (\d+\.\d+) s")


def _total(text: str) -> float | None:
    """The ``total`` a command printed, in seconds (None: it prints none)."""
    found = TOTAL.findall(text)
    return float(found[-1]) if found else None


def _warm(args: list[str], env: dict, runs: int) -> tuple[float, bool, list[float]]:
    """Min wall of ``runs`` warm runs; whether any printed the compile line; wall less the
    printed total of each run that prints one."""
    walls, said, gaps = [], False, []
    for _ in range(runs):
        t, _c, err, out = _timed(args, env, out=True)
        walls.append(t)
        said |= COMPILE_LINE in err
        total = _total(out + err)
        if total is not None:
            gaps.append(t - total)
    return min(walls), said, gaps


def first_runs(runs: int) -> None:
    """The README's set-up (warmup, then each command's first run and warm runs), then each
    command first on an empty kernel cache without it; the numba baselines."""
    import os
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "results")
        wm = [sys.executable, "-m", "wmrctl"]
        cases = {
            "simulate configs/example.yaml --no-plots": wm + ["simulate", "configs/example.yaml", "--no-plots", "-o", out],
            "compare dsc nndsc nndsc-obs --no-plots": wm + ["compare", "dsc", "nndsc", "nndsc-obs", "--no-plots",
                                                            "-o", out],
            "compare robot/pioneer-3dx-100hz --no-plots": wm + ["compare", "--config",
                                                                "configs/robot/pioneer-3dx-100hz.yaml", "--no-plots",
                                                                "-o", out],
        }
        load0 = os.getloadavg()
        env = {"WMRCTL_CACHE_DIR": str(Path(tmp) / "cache-warmup")}
        imp = min(_timed([sys.executable, "-c", "import numba"], env)[0] for _ in range(runs))
        njit = min(_timed([sys.executable, "-c", "import numba; numba.njit(lambda: 0)()"], env)[0]
                   for _ in range(runs))
        for label, t in (('python -c "import numba"', imp), ('python -c "import numba; numba.njit(lambda: 0)()"', njit)):
            print(f"{label:52s} {t:6.2f}s (min of {runs})")

        print("\n1. the README's set-up: wmrctl warmup on an empty kernel cache, then each command")
        tw, cw, err, said = _timed(wm + ["warmup"], env, out=True)
        lines = [ln for ln in err.splitlines() if COMPILE_LINE in ln]
        print(f"{'wmrctl warmup (empty cache)':52s} {tw:6.2f}s {cw:5.1f}s CPU; compile line printed {len(lines)} time(s); "
              f"{said.strip().split('; cache ')[0]}")
        tw2, warm_said, _ = _warm(wm + ["warmup"], env, runs)
        print(f"{'wmrctl warmup again (warm cache)':52s} {tw2:6.2f}s (min of {runs})"
              f"{'; printed the compile line' if warm_said else ''}")
        print(f"{'command, after warmup':52s} {'first':>7s} {'warm':>7s} {'first/warm':>10s} {'warm/njit':>9s}  "
              f"{'compile line':14s} {'wall - total (warm)':s}")
        for name, args in cases.items():
            t1, _c, err = _timed(args, env)
            warm, again, gaps = _warm(args, env, runs)
            said = COMPILE_LINE in err or again
            gap = (f"median {statistics.median(gaps):+.3f} s, largest {max(gaps, key=abs):+.3f} s of {len(gaps)}"
                   if gaps else "prints no total")
            target = (f"; target <= 5 s and <= 3x warm: {'met' if t1 <= 5.0 and t1 <= 3 * warm else 'missed'}"
                      if name.startswith("simulate") else "")
            print(f"{name:52s} {t1:6.2f}s {warm:6.2f}s {t1 / warm:9.1f}x {warm / njit:8.2f}x  "
                  f"{'printed' if said else 'not printed':14s} {gap}{target}")

        print("\n2. without the pre-build step: each command first on another empty kernel cache, then warm")
        env = {"WMRCTL_CACHE_DIR": str(Path(tmp) / "cache-cold")}
        print(f"{'command (empty kernel cache first)':52s} {'first':>7s} {'CPU':>6s} {'warm':>7s} {'first/warm':>10s} "
              f"{'warm/njit':>9s}  compile line")
        for name, args in cases.items():
            t1, c1, err = _timed(args, env)
            said = [ln for ln in err.splitlines() if COMPILE_LINE in ln]
            warm, again, _ = _warm(args, env, runs)
            print(f"{name:52s} {t1:6.2f}s {c1:5.1f}s {warm:6.2f}s {t1 / warm:9.1f}x {warm / njit:8.2f}x  "
                  f"{'printed once' if len(said) == 1 else f'printed {len(said)} times'}"
                  f"{', and again when warm' if again else ''}")
        load1 = os.getloadavg()
    print(f"load average (1, 5, 15 min) before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, "
          f"after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} on {os.cpu_count()} cores")


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="warm runs of each command (min)")
    args = ap.parse_args()
    print_header("bench/bench_startup.py")
    first_runs(args.runs)
    base = wall([sys.executable, "-c", "pass"])
    cfg = str(ROOT / "configs" / "paper" / "5.3-friction.yaml")
    cases = {
        "wmrctl --help": [sys.executable, "-m", "wmrctl", "--help"],
        "wmrctl validate 5.3-friction.yaml": [sys.executable, "-m", "wmrctl", "validate", cfg],
    }
    print(f"\n{'command':36s} {'median (s)':>10s} {'x python -c pass':>17s}  heavy modules imported")
    print(f"{'python -c pass (baseline)':36s} {base:10.3f} {1.0:16.1f}x")
    for name, args in cases.items():
        t = wall(args)
        mods = heavy_imports(args[3:])
        print(f"{name:36s} {t:10.3f} {t / base:16.1f}x  {', '.join(mods) or 'none'}")
    exit_freeze()
    blas_threads()


# The console script, run with its exit handler that freezes the collector left out.
WITHOUT_FREEZE = ("import atexit, sys\n"
                  "import wmrctl._entry as e\n"
                  "reg = atexit.register\n"
                  "atexit.register = lambda f, *a, **k: f if f is e._freeze_at_exit else reg(f, *a, **k)\n"
                  "sys.argv = ['wmrctl'] + sys.argv[1:]\n"
                  "e.main()\n")


def exit_freeze(runs: int = 9) -> None:
    """What the exit handler that freezes the collector saves: ``simulate --no-plots`` of
    configs/example.yaml through the console script with it and without it, interleaved
    (the same work; only the interpreter's finalization differs)."""
    import tempfile

    cfg = str(ROOT / "configs" / "example.yaml")
    with tempfile.TemporaryDirectory() as out:
        args = ["simulate", cfg, "-o", out, "--no-plots"]
        with_, without = [sys.executable, "-m", "wmrctl", *args], [sys.executable, "-c", WITHOUT_FREEZE, *args]
        wall(with_, 1), wall(without, 1)             # kernel cache and OS file cache warm
        a, b = [], []
        for _ in range(runs):
            a.append(wall(with_, 1))
            b.append(wall(without, 1))
    ma, mb = statistics.median(a), statistics.median(b)
    print(f"{'simulate --no-plots, exit freeze':36s} {ma:10.3f}   without it {mb:.3f} s: "
          f"{mb - ma:.3f} s saved (median of {runs}, interleaved)")


def _run(args: list[str], env: dict) -> tuple[float, float]:
    """Wall and CPU (user + system, of the process and every child it waited for) seconds."""
    import os
    import resource

    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, env={**os.environ, **env})
    t = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return t, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def blas_threads(runs: int = 9) -> None:
    """What one OpenBLAS thread per process (the console script's default) saves against
    OpenBLAS's own default, one thread per core (``OPENBLAS_NUM_THREADS`` set to the core
    count): ``simulate`` of configs/example.yaml with and without figures, interleaved."""
    import os
    import tempfile

    cfg = str(ROOT / "configs" / "example.yaml")
    cores = {"OPENBLAS_NUM_THREADS": str(os.cpu_count() or 1)}
    clean = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS",
                                                               "OMP_NUM_THREADS")}
    with tempfile.TemporaryDirectory() as out:
        for label, extra in (("simulate --no-plots", ["--no-plots"]), ("simulate (figures)", [])):
            args = [sys.executable, "-m", "wmrctl", "simulate", cfg, "-o", out, *extra]
            saved = os.environ.copy()
            os.environ.clear()
            os.environ.update(clean)
            try:
                _run(args, {}), _run(args, cores)        # caches warm
                one, per_core = [], []
                for _ in range(runs):
                    one.append(_run(args, {}))
                    per_core.append(_run(args, cores))
            finally:
                os.environ.clear()
                os.environ.update(saved)
            md = statistics.median
            w1, c1 = md(t for t, _ in one), md(c for _, c in one)
            wn, cn = md(t for t, _ in per_core), md(c for _, c in per_core)
            print(f"{label + ', 1 BLAS thread':36s} {w1:10.3f}   {cn - c1:.3f} s less CPU ({c1:.2f} against {cn:.2f}), "
                  f"wall {wn:.3f} s with {cores['OPENBLAS_NUM_THREADS']} (median of {runs}, interleaved)")


if __name__ == "__main__":
    main()
