"""Running scenarios and writing their folders: the library behind ``wmrctl simulate``.

Running (engine) and measuring (metrics) stay apart: :func:`~wmrctl.engine.runner.run_scenarios`
returns the finished time series, :func:`measure` turns each into metrics.
"""
from __future__ import annotations

import sys
import time
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path

from ..engine.runner import Run, Timings, command_start, run_scenarios
from ..outputs.storage import folders as results
from ..outputs.analysis import metrics, outcomes
from ..outputs.storage.catalog import run_name
from ..scenario import loader
from ..scenario.metric_names import OUTCOME_COLUMNS
from ..scenario.schema import Scenario

METRICS_HEADER = ["run", "controller", *OUTCOME_COLUMNS] + list(metrics.METRIC_COLUMNS)


def measure(runs: list[Run], timings: Timings | None = None) -> None:
    """Fill ``run.metrics`` and the outcome of every run (pure functions of the time series)."""
    t0 = time.perf_counter()
    for r in runs:
        m = r.scenario.metrics
        r.metrics = metrics.compute(r.ts, m.settling_band_v, m.steady_state_start, r.scenario.has_observer)
        v = outcomes.classify(r.ts, stopped_at=r.t_end if r.stopped else None, **outcomes.limits(r.scenario))
        r.outcome, r.outcome_t, r.reason = v.outcome, v.t, r.fault or v.reason
    if timings is not None:
        timings.metrics_s += time.perf_counter() - t0


def metrics_rows(runs: list[Run]) -> list[list]:
    return [[r.label, r.scenario.controller.type, r.outcome, r.outcome_t, r.reason, r.t_end] +
            [r.metrics[k] for k in metrics.METRIC_COLUMNS] for r in runs]


def resolved(scenario: Scenario) -> dict:
    """The scenario as it ran, as a valid scenario file: ``preset`` values and the default
    k_hat bounds written as the numbers that ran; no ``expect:`` (it belongs to the source file)."""
    data = scenario.model_dump(mode="json", exclude={"expect"})
    ctrl, act, enc = data["controller"], data["actuator"], data["sensors"].get("encoders")
    if ctrl.get("rate_hz") == "preset":
        ctrl["rate_hz"] = scenario.rate_hz
    if act.get("u_max") == "preset":
        act["u_max"] = scenario.u_max
    if enc and enc.get("ticks_per_rev") == "preset":
        enc["ticks_per_rev"] = scenario.encoder_ticks
    kp = ctrl.get("k_projection")
    if kp and kp.get("enabled"):
        kp["k_min"], kp["k_max"] = scenario.k_bounds
    return data


class Writing:
    """A results folder being written (:func:`results_folder`): ``tmp`` is where its files
    go, ``extra`` the manifest's keys besides versions and timings, ``timings`` a
    :class:`Timings` or a dict; ``path`` is the published folder once it is complete."""

    def __init__(self, command, extra: dict):
        self.started, self.t0 = datetime.now(), command_start()   # the total counts from the process start
        self.command, self.extra, self.timings = list(command or sys.argv), extra, Timings()
        self.tmp = self.path = None


@contextmanager
def results_folder(results_dir: Path, kind: str, name: str, overrides=(), command=None, folder: str | None = None):
    """Write one results folder: files into ``w.tmp``, then the manifest, then the folder
    under its final name (nothing under a final name is ever incomplete)."""
    w = Writing(command, {"kind": kind, "name": name, "overrides": list(overrides)})
    with results.staging(Path(results_dir), folder or run_name(name, list(overrides)), w.started) as (tmp, holder):
        w.tmp = tmp
        yield w
        tm = w.timings
        if isinstance(tm, Timings):
            tm.total_s = time.perf_counter() - w.t0
            tm = tm.as_dict()
        results.write_json(tmp / "manifest.json", results.manifest(w.command, w.started, tm, extra=w.extra))
    w.path = holder["path"]


def simulate_to_folder(scenario: Scenario, results_dir: Path, command: list[str] | None = None,
                       plots: bool | None = None, overrides: list[str] | None = None, formats=("png",),
                       drawer=None) -> tuple[Path, Run, Timings]:
    """Run one scenario and write its results folder; ``overrides`` (already applied) name
    the folder and are recorded in the manifest."""
    with results_folder(results_dir, "simulate", scenario.name, overrides or [], command) as w:
        tm, tmp = w.timings, w.tmp
        run = run_scenarios([scenario], timings=tm)[0]
        measure([run], tm)
        ticket = None
        if scenario.output.plots if plots is None else plots:
            t0 = time.perf_counter()
            from ..outputs.report import figures as P

            # the workers draw while this process writes the other files
            d = drawer or P.Drawer(0, formats)
            ticket = d.submit(P.standard([run], tmp, scenario.name, P.overrides_text(w.command)), formats)
            tm.plot_s += time.perf_counter() - t0
        t0 = time.perf_counter()
        results.write_text(tmp / "config.yaml", loader.dump(resolved(scenario)))
        results.write_columns(tmp / "timeseries.csv", run.ts)
        results.write_csv(tmp / "metrics.csv", METRICS_HEADER, metrics_rows([run]))
        tm.write_s += time.perf_counter() - t0
        if ticket is not None:
            t0 = time.perf_counter()
            d.result(ticket)
            tm.plot_s += time.perf_counter() - t0
        w.extra["noise_seed"] = scenario.sensors.noise.seed
    return w.path, run, tm
