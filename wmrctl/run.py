"""Running scenarios and writing their folders: the library behind ``wmrctl simulate``.

Running (engine) and measuring (metrics) stay apart: :func:`run_scenarios` returns the
finished time series, :func:`measure` turns each into metrics.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

import numpy as np

from . import assemble, metrics, results, yamlio
from .config import Scenario
from .layout import OUT_COLUMNS, STATUS_OK

TS_COLUMNS = OUT_COLUMNS
METRICS_HEADER = ["run", "controller", "status", "t_end"] + list(metrics.METRIC_COLUMNS)


@dataclass
class Run:
    scenario: Scenario
    label: str
    ts: dict[str, np.ndarray]
    status: str
    t_end: float
    metrics: dict[str, float] = field(default_factory=dict)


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


def run_scenarios(scenarios: list[Scenario], labels: list[str] | None = None,
                  timings: Timings | None = None) -> list[Run]:
    """Simulate every scenario; scenarios with a common time grid share one batch."""
    from . import engine

    labels = labels or [s.name for s in scenarios]
    runs: list[Run | None] = [None] * len(scenarios)
    for key, idx in assemble.group(scenarios).items():
        rk4 = [i for i in idx if scenarios[i].simulation.integrator == "rk4"]
        ivp = [i for i in idx if scenarios[i].simulation.integrator == "solve_ivp"]
        for members, solve in ((rk4, None), (ivp, "ivp")):
            if not members:
                continue
            b = assemble.batch([scenarios[i] for i in members])
            if solve is None:
                res = engine.run_rk4(b)
            else:
                sim = scenarios[members[0]].simulation
                res = engine.run_solve_ivp(b, method=sim.method, rtol=sim.rtol, atol=sim.atol)
            if timings is not None:
                timings.engine_s += res.engine_s
                timings.compile_s += res.info.get("compile_s", 0.0)
                timings.n_scenarios += len(members)
                timings.n_steps += len(members) * b.n_steps
            for j, i in enumerate(members):
                ts = {c: res.out[j, :, k].copy() for k, c in enumerate(TS_COLUMNS)}
                runs[i] = Run(scenario=scenarios[i], label=labels[i], ts=ts,
                              status="ok" if res.status[j] == STATUS_OK else "diverged",
                              t_end=float(res.t_end[j]))
    return runs  # type: ignore[return-value]


def measure(runs: list[Run], timings: Timings | None = None) -> None:
    """Fill ``run.metrics`` for every run (pure functions of the time series)."""
    t0 = time.perf_counter()
    for r in runs:
        m = r.scenario.metrics
        r.metrics = metrics.compute(r.ts, m.settling_band_v, m.steady_state_start, r.scenario.has_observer)
    if timings is not None:
        timings.metrics_s += time.perf_counter() - t0


def metrics_rows(runs: list[Run]) -> list[list]:
    return [[r.label, r.scenario.controller.type, r.status, r.t_end] + [r.metrics[k] for k in metrics.METRIC_COLUMNS]
            for r in runs]


def resolved(scenario: Scenario) -> dict:
    return scenario.model_dump(mode="json")


def write_timeseries(path: Path, run: Run) -> None:
    results.write_columns(path, run.ts)


def simulate_to_folder(scenario: Scenario, results_dir: Path, command: list[str] | None = None,
                       plots: bool | None = None) -> tuple[Path, Run, Timings]:
    """Run one scenario and write its complete results folder; return its path."""
    started = datetime.now()
    t_start = time.perf_counter()
    tm = Timings()
    with results.staging(Path(results_dir), scenario.name, started) as (tmp, holder):
        run = run_scenarios([scenario], timings=tm)[0]
        measure([run], tm)
        t0 = time.perf_counter()
        (tmp / "config.yaml").write_text(yamlio.dump(resolved(scenario)), encoding="utf-8")
        write_timeseries(tmp / "timeseries.csv", run)
        results.write_csv(tmp / "metrics.csv", METRICS_HEADER, metrics_rows([run]))
        tm.write_s += time.perf_counter() - t0
        if scenario.output.plots if plots is None else plots:
            t0 = time.perf_counter()
            from . import plots as P

            P.standard_set({scenario.controller.type: run.ts}, tmp, f" - {scenario.name}",
                           scenario.has_observer, scenario.metrics.steady_state_start)
            tm.plot_s += time.perf_counter() - t0
        tm.total_s = time.perf_counter() - t_start
        results.write_json(tmp / "manifest.json", results.manifest(command or sys.argv, started, tm.as_dict()))
    return holder["path"], run, tm
