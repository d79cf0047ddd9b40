"""Scenarios in, finished time series out: batches by time grid, RK4 or ``solve_ivp``."""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from ..physics.slots import OUT_COLUMNS, STATUS_OK
from ..scenario.schema import Scenario
from . import crosscheck, pack, rk4


# |output| beyond which its square (control energy, RMS errors) is not representable:
# sqrt(1.8e308) = 1.3e154, with room for the sums over samples.
OUTPUT_LIMIT = 1e150


def output_fault(out: np.ndarray, columns: tuple[str, ...] = OUT_COLUMNS) -> tuple[str, float] | None:
    r"""Floating-point trouble in a run the kernel finished: ``(reason, t)`` of the first
    sample where an output (a control, an error, an estimate) is infinite, NaN or beyond
    :data:`OUTPUT_LIMIT`, or ``None``.  ``out`` is one run's ``(samples, columns)``; a
    column that is NaN throughout does not apply to the controller (``d_hat`` without an
    observer) and is skipped.  The kernel stops on a non-finite *state*; this catches the
    outputs, which a state within the divergence limit can still drive out of range
    (e.g. u ~ 1/k_hat).  As the kernel does for a run it stops, every column but ``t`` is
    set to NaN from that sample on (in place), so that nothing downstream measures or
    squares the values that are out of range."""
    with np.errstate(invalid="ignore"):
        used = ~np.all(np.isnan(out), axis=0)
        bad = ~(np.abs(out[:, used]) <= OUTPUT_LIMIT)
    if not bad.any():
        return None
    rows = np.flatnonzero(bad.any(axis=1))
    i = int(rows[0])
    col = [c for c, u in zip(columns, used) if u][int(np.flatnonzero(bad[i])[0])]
    v = out[i, columns.index(col)]
    t = float(out[i, 0])
    what = "became non-finite" if not np.isfinite(v) else f"reached {v:.3g} (beyond {OUTPUT_LIMIT:g})"
    out[i:, 1:] = np.nan
    return f"output {col} {what} at t = {t:.6g} s", t


def command_start() -> float:
    """``time.perf_counter()`` at the start of the command, where its ``total`` starts:
    for the ``wmrctl`` console script, the start of the process (its first line less the
    CPU time used before it, so that the interpreter's start-up, the imports, the kernels'
    loading or compiling and the writing of the results are all counted); for the Python
    API, now."""
    entry = sys.modules.get(__name__.split(".")[0] + "._entry")
    started = getattr(entry, "STARTED", None)
    return started if started is not None else time.perf_counter()


@dataclass
class Timings:
    engine_s: float = 0.0
    compile_s: float = 0.0
    metrics_s: float = 0.0
    write_s: float = 0.0
    plot_s: float = 0.0
    total_s: float = 0.0
    n_scenarios: int = 0
    n_steps: int = 0

    def as_dict(self) -> dict:
        return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in self.__dict__.items()}


@dataclass
class Run:
    """One finished run.  ``stopped``: the engine stopped it early (state non-finite or
    beyond the divergence limit), or its outputs left the representable range (``fault``),
    at ``t_end``.  ``outcome``, ``outcome_t`` and ``reason``
    are filled with the metrics (:func:`wmrctl.outputs.analysis.outcomes.classify`)."""

    scenario: Scenario
    label: str
    ts: dict[str, np.ndarray]
    stopped: bool
    t_end: float
    fault: str = ""   # a finished run whose outputs left the representable range: which and when
    metrics: dict[str, float] = field(default_factory=dict)
    outcome: str = "pending"
    outcome_t: float = math.nan
    reason: str = ""


def run_scenarios(scenarios: list[Scenario], labels: list[str] | None = None,
                  timings: Timings | None = None) -> list[Run]:
    """Simulate every scenario; scenarios with a common time grid share one batch."""
    labels = labels or [s.name for s in scenarios]
    runs: list[Run | None] = [None] * len(scenarios)
    for idx in pack.group(scenarios).values():
        fixed = [i for i in idx if scenarios[i].simulation.integrator == "rk4"]
        ivp = [i for i in idx if scenarios[i].simulation.integrator == "solve_ivp"]
        for members, solve in ((fixed, None), (ivp, "ivp")):
            if not members:
                continue
            b = pack.batch([scenarios[i] for i in members])
            if solve is None:
                res = rk4.run_rk4(b)
            else:
                sim = scenarios[members[0]].simulation
                res = crosscheck.run_solve_ivp(b, method=sim.method, rtol=sim.rtol, atol=sim.atol)
            if timings is not None:
                timings.engine_s += res.engine_s
                timings.compile_s += res.info.get("compile_s", 0.0)
                timings.n_scenarios += len(members)
                timings.n_steps += len(members) * b.n_steps
            for j, i in enumerate(members):
                ok, t_end = res.status[j] == STATUS_OK, float(res.t_end[j])
                cols = pack.columns(scenarios[i])
                fault = output_fault(res.out[j], cols) if ok else None
                ts = {c: res.out[j, :, k].copy() for k, c in enumerate(cols)}
                if fault is not None:
                    ok, t_end = False, fault[1]
                runs[i] = Run(scenario=scenarios[i], label=labels[i], ts=ts,
                              stopped=not ok, t_end=t_end, fault=fault[0] if fault else "")
    return runs  # type: ignore[return-value]
