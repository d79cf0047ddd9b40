"""Running many scenarios: chunks of the engine's batch on local processes or on Dask.

Jobs that share a time grid and state size are packed into chunks (rows of one
:class:`~wmrctl.engine.Batch`); each chunk runs in a worker (``run_chunk``), which
integrates, measures and, if asked, writes each job's time series, and sends back only
the metrics.  Every scenario is integrated on its own inside the kernel, so the results
do not depend on the chunking, the number of workers or the executor: bit for bit.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from ..outputs.analysis import metrics
from ..outputs.analysis import outcomes as oc
from ..physics.slots import P_PATH
from . import pack as assemble

# Scenarios per chunk at most: small enough that the last chunks do not leave a worker
# idle for long and that a chunk's trajectories (64 x samples x 16 floats) stay small.
MAX_CHUNK = 64


@dataclass
class Outcome:
    """What a sweep keeps of one job: its outcome (:mod:`wmrctl.outputs.analysis.outcomes`, or
    ``failed`` when the worker raised), the time of the outcome's event, why, the time
    the run reached and its metrics."""

    outcome: str = "pending"
    outcome_t: float = math.nan
    reason: str = ""
    t_end: float = math.nan
    metrics: dict[str, float] = field(default_factory=dict)


def make_tasks(scenarios: list, job_ids: list[str], workers: int, save_dir: Path | None,
               chunk_size: int | None = None, offset: int = 0) -> list[dict]:
    """Chunks of scenarios with a common group key, as picklable arrays; a task's ``idx``
    are the scenarios' positions plus ``offset`` (a window's first index in a sweep)."""
    tasks = []
    for _, idx in assemble.group(scenarios).items():
        size = chunk_size or max(1, min(MAX_CHUNK, math.ceil(len(idx) / max(1, workers * 4))))
        for s in range(0, len(idx), size):
            part = idx[s:s + size]
            scs = [scenarios[i] for i in part]
            b = assemble.batch(scs)
            if save_dir is None:
                b.P[:, P_PATH] = 0.0  # the path feeds nothing back and will not be written
            tasks.append(dict(
                idx=[offset + i for i in part], job_ids=[job_ids[i] for i in part], x0=b.x0, P=b.P, D=b.D, dt=b.dt,
                n_steps=b.n_steps, sample_every=b.sample_every,
                bands=[sc.metrics.settling_band_v for sc in scs],
                ss=[sc.metrics.steady_state_start for sc in scs],
                obs=[sc.has_observer for sc in scs],
                cols=[assemble.columns(sc) for sc in scs],
                limits=[oc.limits(sc) for sc in scs],
                save_dir=str(save_dir) if save_dir is not None else None,
            ))
    return tasks


def run_chunk(task: dict) -> dict:
    """Integrate, measure (and optionally write) one chunk; runs inside a worker."""
    from ..physics.slots import STATUS_OK
    from . import rk4 as engine
    from .runner import output_fault

    engine.set_threads(1)
    t0 = time.perf_counter()
    b = engine.Batch(x0=task["x0"], P=task["P"], D=task["D"], dt=task["dt"], n_steps=task["n_steps"],
                     sample_every=task["sample_every"])
    res = engine.run_rk4(b)
    t1 = time.perf_counter()
    rows = []
    for j in range(len(task["idx"])):
        ok = res.status[j] == STATUS_OK
        cols = task["cols"][j]
        fault = output_fault(res.out[j], cols) if ok else None  # NaN from the fault on, as the kernel does
        ts = {c: res.out[j, :, k] for k, c in enumerate(cols)}
        ok = ok and fault is None
        m = metrics.compute(ts, task["bands"][j], task["ss"][j], task["obs"][j]) if ok else \
            {k: math.nan for k in metrics.METRIC_COLUMNS}
        stopped_at = None if ok else (fault[1] if fault else float(res.t_end[j]))
        v = oc.classify(ts, stopped_at=stopped_at, **task["limits"][j])
        rows.append(dict(outcome=v.outcome, outcome_t=v.t, reason=fault[0] if fault else v.reason,
                         t_end=fault[1] if fault else float(res.t_end[j]), metrics=m))
    t2 = time.perf_counter()
    if task["save_dir"] is not None:
        from ..outputs.storage.folders import write_columns

        d = Path(task["save_dir"])
        for j, jid in enumerate(task["job_ids"]):
            write_columns(d / f"{jid}.csv", {c: res.out[j, :, k] for k, c in enumerate(task["cols"][j])})
    t3 = time.perf_counter()
    return dict(idx=task["idx"], rows=rows, engine_s=res.engine_s, chunk_s=t1 - t0,
                metrics_s=t2 - t1, write_s=t3 - t2)


class Aborted(Exception):
    """--fail-fast: a job had one of the outcomes to stop at; carries its description."""


def _failed(task, exc) -> dict:
    reason = f"{type(exc).__name__}: {exc}"
    return dict(idx=task["idx"], rows=[dict(outcome=oc.FAILED, reason=reason, t_end=math.nan,
                                            metrics={k: math.nan for k in metrics.METRIC_COLUMNS})] * len(task["idx"]),
                engine_s=0.0, chunk_s=0.0, metrics_s=0.0, write_s=0.0)


def warm_up() -> bool:
    """Runs in a new worker: load the compiled kernels (from the disk cache) with a
    two-step run, so that the first real chunk does not pay for it."""
    from . import pack as A
    from . import rk4 as engine

    engine.set_threads(1)
    engine.run_rk4(A.batch([_warm_up_scenario()]))
    return True


def _warm_up_scenario():
    from ..scenario.schema import Scenario

    return Scenario.model_validate({"controller": {"type": "nndsc-obs"}, "disturbances": [{"type": "friction"}],
                                    "simulation": {"dt": 0.001, "duration": 0.002},
                                    "output": {"sample_interval": 0.001}, "metrics": {"steady_state_start": 0.0}})


def ensure_kernels(task: dict, done: set) -> None:
    """In this process (the parent of the workers): compile the kernels ``task`` needs,
    or load them from the disk cache, unless done already (``done`` holds their keys).
    On an empty cache the kernels are then compiled once, here, and every worker loads
    them from the cache, silently, instead of each compiling the same ones."""
    from ..physics.slots import P_CTRL, P_CTRL_EVERY
    from . import rk4 as engine

    P = task["P"]
    for b in range(P.shape[0]):
        key = (int(P[b, P_CTRL]), bool(P[b, P_CTRL_EVERY] > 0.0))
        if key not in done:
            done.add(key)
            engine.run_rk4(engine.Batch(x0=task["x0"][b:b + 1], P=P[b:b + 1], D=task["D"][b:b + 1], dt=task["dt"],
                                        n_steps=0, sample_every=1))


def _die_with_parent(parent: int) -> None:
    from .._process import die_with_parent

    die_with_parent(parent)


def _new_pool(jobs: int):
    import multiprocessing as mp

    # After an interrupt the parent leaves at once (cli.main); the semaphores of the pool's
    # queues are then removed by multiprocessing's resource tracker, which would warn
    # about each.  That clean-up is expected: keep the tracker quiet about it.
    import os
    from concurrent.futures import ProcessPoolExecutor

    from .._process import quiet_children
    # the kernel the workers warm up with, compiled here first (loaded, on a warm cache)
    ensure_kernels(make_tasks([_warm_up_scenario()], ["warm-up"], 1, None)[0], set())

    quiet = "ignore:resource_tracker:UserWarning"
    current = os.environ.get("PYTHONWARNINGS", "")
    if quiet not in current:
        os.environ["PYTHONWARNINGS"] = f"{current},{quiet}" if current else quiet
    with quiet_children():       # a Ctrl-C of the terminal: this process stops the workers
        pool = ProcessPoolExecutor(max_workers=jobs, mp_context=mp.get_context("spawn"),
                                   initializer=_die_with_parent, initargs=(os.getpid(),))
        for _ in range(jobs):
            pool.submit(warm_up)
    return pool


def _kill(pool) -> None:
    """Stop the workers at once (interrupt or failure).  The pool's manager thread may
    then fail on the queues of the killed workers; that is expected here, so its error
    is not printed over the one-line message of the interrupt."""
    import threading

    manager = getattr(pool, "_executor_manager_thread", None)
    previous = threading.excepthook

    def quiet(args):
        if manager is None or args.thread is not manager:
            previous(args)

    threading.excepthook = quiet
    for p in list((getattr(pool, "_processes", None) or {}).values()):
        p.kill()
    pool.shutdown(wait=False, cancel_futures=True)


@contextmanager
def local_pool(jobs: int):
    """Worker processes started (and warmed up) now, while the caller prepares the jobs;
    pass the pool to :func:`execute`.  On any exception the workers are killed."""
    pool = _new_pool(jobs)
    try:
        yield pool
    except BaseException:
        _kill(pool)
        raise
    pool.shutdown(wait=True)


def capped_workers(requested: int, n_jobs: int) -> tuple[int, str | None]:
    """``--jobs`` capped at the job count and the CPU count; the message says why it was lowered."""
    import os

    cpus = os.cpu_count() or 1
    workers = max(1, min(requested, n_jobs, cpus))
    if workers == requested:
        return workers, None
    why = f"{n_jobs:,} job{'s' if n_jobs != 1 else ''}" if workers == n_jobs else f"{cpus} CPU{'s' if cpus != 1 else ''}"
    return workers, f"--jobs {requested} lowered to {workers} ({why})"


def execute(tasks, outcomes: list[Outcome], executor: str = "local", jobs: int = 1,
            scheduler: str | None = None, on_done: Callable[[dict], None] | None = None,
            fail_fast: bool = False, job_ids: list[str] | None = None, pool=None,
            stop_on: frozenset[str] | None = None, client=None) -> dict:
    """Run every task, fill ``outcomes``; return summed worker timings.  ``tasks`` may be
    any iterable (a generator that packs the next window of jobs): it is consumed as the
    workers need it, at most ``4 * jobs`` tasks being in flight at a time.

    With ``fail_fast``, raise :class:`Aborted` at the first job whose outcome is in
    ``stop_on`` (default: any outcome other than ok).  ``pool`` (local) or ``client``
    (Dask) are kept by the caller across calls, so that a search with many batches starts
    its workers once."""
    stop = stop_on if stop_on is not None else frozenset(oc.JOB_OUTCOMES) - {oc.OK}
    tm = dict(engine_s=0.0, metrics_s=0.0, write_s=0.0, workers=jobs, executor=executor)

    def take(out: dict):
        for i, row in zip(out["idx"], out["rows"]):
            outcomes[i] = Outcome(**row)
        tm["engine_s"] += out["engine_s"]
        tm["metrics_s"] += out["metrics_s"]
        tm["write_s"] += out["write_s"]
        if on_done is not None:
            on_done(out)
        if fail_fast:
            for i, row in zip(out["idx"], out["rows"]):
                if row["outcome"] in stop:
                    jid = job_ids[i] if job_ids else str(i)
                    raise Aborted(f"{jid}: {row['outcome']} ({row['reason']})")

    if executor == "dask":
        from .dask_cluster import _run_dask

        _run_dask(tasks, take, jobs, scheduler, client, run_chunk, _failed)
    elif jobs <= 1:
        for task in tasks:
            try:
                out = run_chunk(task)
            except Exception as exc:  # noqa: BLE001 - recorded as the jobs' reason
                out = _failed(task, exc)
            take(out)
    else:
        _run_local(tasks, take, jobs, pool)
    return tm


def _run_local(tasks: list[dict], take, jobs: int, pool=None) -> None:
    from concurrent.futures import FIRST_COMPLETED, wait

    own = pool is None
    if own:
        pool = _new_pool(jobs)
    pending: dict = {}
    try:
        source = iter(tasks)
        ready: set = set()

        def refill():      # a signal meanwhile ends the sweep: the pool is killed below
            while len(pending) < 4 * jobs:
                t = next(source, None)
                if t is None:
                    return
                ensure_kernels(t, ready)  # compiled here once, not in every worker
                pending[pool.submit(run_chunk, t)] = t

        refill()
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                task = pending.pop(fut)
                try:
                    out = fut.result()
                except Exception as exc:  # noqa: BLE001
                    out = _failed(task, exc)
                take(out)
            refill()
    except BaseException:
        for fut in list(pending):
            fut.cancel()
        _kill(pool)
        raise
    if own:
        pool.shutdown(wait=True)


def peak_rss_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


