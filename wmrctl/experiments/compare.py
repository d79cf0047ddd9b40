"""``wmrctl compare``: run the scenarios of a compare file and write one folder.

The file format and its expansion into scenarios live in :mod:`wmrctl.scenario.compare`.
"""
from __future__ import annotations

import time
from pathlib import Path

from ..outputs.storage import folders as results
from ..outputs.storage.saved import slug
from ..scenario import loader
from ..scenario.compare import CompareConfig, scenarios
from ..scenario.compare import resolved as resolved_compare


def run_compare(cfg: CompareConfig, path: Path | None = None, timings=None):
    """Simulate and measure every run of a compare; return ``(scenarios, labels, runs)``."""
    from .simulate import measure, run_scenarios

    scs, labels = scenarios(cfg, path)
    runs = run_scenarios(scs, labels, timings)
    measure(runs, timings)
    return scs, labels, runs


def write_compare(folder: Path, cfg: CompareConfig, scs, labels, runs, plots: bool = True,
                  timings=None, formats=("png",), drawer=None, subtitle: str = "") -> list:
    """Write config, time series, metrics and figures of a compare into ``folder``; return
    the figure jobs drawn.  ``metrics.csv`` has a column per field a variant sets;
    ``config.yaml`` (the compare as it ran) and ``scenario-<run>.yaml`` are valid config files."""
    from .simulate import METRICS_HEADER, metrics_rows, resolved

    t0 = time.perf_counter()
    results.write_text(folder / "config.yaml", loader.dump(resolved_compare(cfg)))
    for lab, s in zip(labels, scs):
        results.write_text(folder / f"scenario-{slug(lab)}.yaml", loader.dump(resolved(s)))
    for r in runs:
        results.write_columns(folder / f"timeseries-{slug(r.label)}.csv", r.ts)
    varied = list(dict.fromkeys(k for v in cfg.variants for k in v.set))
    rows = []
    for row, run in zip(metrics_rows(runs), runs):
        ran = resolved(run.scenario)     # 'preset' and the default k_hat bounds as the numbers that ran
        # a variant's field as the run had it: "null" where the section is absent
        rows.append(row[:2] + ["null" if (v := value_at(ran, k)) is None else v for k in varied] + row[2:])
    results.write_csv(folder / "metrics.csv", METRICS_HEADER[:2] + varied + METRICS_HEADER[2:], rows)
    if timings is not None:
        timings.write_s += time.perf_counter() - t0
    jobs = []
    if plots:
        t0 = time.perf_counter()
        from ..outputs.report import figures as P

        jobs = P.compare(runs, folder, cfg.name, subtitle, "velocity_error_variants" in cfg.figures)
        P.draw(jobs, formats, drawer)
        if timings is not None:
            timings.plot_s += time.perf_counter() - t0
    return jobs


def compare_to_folder(cfg: CompareConfig, results_dir: Path, path: Path | None = None,
                      command: list[str] | None = None, plots: bool = True,
                      overrides: list[str] | None = None, formats=("png",), drawer=None):
    """Run a compare and write its complete folder; return ``(folder, runs, timings)``."""
    from .simulate import results_folder

    scenarios(cfg, path)  # config errors before any folder exists
    resolved_compare(cfg, path)
    with results_folder(results_dir, "compare", cfg.name, overrides or [], command) as w:
        scs, labels, runs = run_compare(cfg, path, w.timings)
        from ..outputs.report.figures.sets import overrides_text

        figs = write_compare(w.tmp, cfg, scs, labels, runs, plots, w.timings, formats, drawer,
                             overrides_text(w.command))
        if figs:
            from ..outputs.report.html_report import write_html

            write_html(w.tmp, f"wmrctl compare: {cfg.name}", figs, command=w.command, intro=cfg.description or "")
        w.extra["noise_seed"] = {lab: sc.sensors.noise.seed for lab, sc in zip(labels, scs)}  # of every run
    return w.path, runs, w.timings


def value_at(data, key: str):
    """The value at a dotted path (``disturbances.0.fc``) of plain data, or ``None``."""
    cur = data
    for part in key.split("."):
        if isinstance(cur, list) and part.lstrip("-").isdigit() and -len(cur) <= int(part) < len(cur):
            cur = cur[int(part)]
        elif isinstance(cur, dict):
            cur = cur.get(part)
        else:
            return None
    return cur
