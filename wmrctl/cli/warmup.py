"""``warmup``: compile the kernels once, after the install."""
from __future__ import annotations

from typing import Annotated, Optional

import typer

from .app import app, console, err, guarded

LOOPS = {False: "continuous", True: "sampled-data"}


@app.command(epilog="Example: python3 -m pip install -e . && wmrctl warmup && wmrctl simulate configs/example.yaml")
def warmup(
    jobs: Annotated[Optional[int], typer.Option("--jobs", "-j", min=1,
                                                help="Worker processes compiling at once (default: all cores).")] = None,
):
    """Compile every simulation kernel (each controller, continuous and sampled-data) into the
    disk cache, in parallel, so that later commands start without compiling."""
    import os
    import time

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with guarded():
        from ..engine.warmup import warm_up
        from ..physics import compiling

        bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                       console=err, transient=True)
        task = [None]

        def on_event(what: str, n: int, total: int) -> None:
            if what == "compiling":
                compiling.started(os.environ.get("NUMBA_CACHE_DIR"))
            if task[0] is None:      # started only now: the workers are forked before any thread runs
                bar.start()
                task[0] = bar.add_task("loading the kernels", total=total)
            if what == "compiling":
                bar.update(task[0], description="compiling the kernels")
            elif what == "compiled":
                bar.update(task[0], description=f"compiling the kernels: {n} functions")
            else:
                bar.update(task[0], completed=n)

        try:
            built = warm_up(jobs, on_event)
        finally:
            bar.stop()
    for note in built.notes:
        err.print(note, markup=False)
    if built.cache is None:
        err.print("wmrctl: no kernel cache can be written (see the note above): nothing compiled; each command "
                  "compiles the kernels it uses in its own process, and they live only there", markup=False)
        return
    from ..engine.runner import command_start

    took = f"total {time.perf_counter() - command_start():.2f} s"
    names = ", ".join(f"{name} {LOOPS[s]}" for name, s, _, _ in sorted(built.kernels))
    if built.compiled == 0:
        console.print(f"kernels already compiled: {len(built.kernels)} loaded ({names}), {took}; "
                      f"cache {built.cache}", markup=False, highlight=False)
    else:
        fresh = [k for k in built.kernels if k[2]]
        console.print(f"compiled {len(fresh)} of {len(built.kernels)} kernels ({names}; {built.compiled} functions), "
                      f"{took}; cache {built.cache}", markup=False, highlight=False)
