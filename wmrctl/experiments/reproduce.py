"""``wmrctl reproduce``: the paper's Section 5 experiments, with its numbers beside ours.

Runs ``configs/paper/5.1-tracking.yaml``, ``5.2-robustness.yaml`` and ``5.3-friction.yaml``
into one folder (a subfolder each) and writes ``report.md`` (each headline number beside
ours, with ratio, 5-s windows, orderings and figures) and ``claims.csv``.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

from ..outputs.storage import folders as results
from ..scenario.compare import scenarios
from ..scenario.formats import load_compare
from .compare import run_compare, write_compare
from .paper_claims import (CLAIMS, CLAIMS_CSV, band_table, claims_csv_rows, claims_table, k_hat_drift, orderings,
                           window_label, window_table)

EXPERIMENTS = ("5.1-tracking", "5.2-robustness", "5.3-friction")


def default_config_dir() -> Path:
    """``configs/paper`` of the working directory if it holds the three experiments
    (a source tree, or a folder made by ``wmrctl init``), else the shipped ones."""
    from ..scenario.shipped import shipped_dir

    here = Path.cwd() / "configs" / "paper"
    if all((here / f"{name}.yaml").is_file() for name in EXPERIMENTS):
        return here
    return shipped_dir() / "paper"


def experiment_file(config_dir: Path, name: str) -> Path:
    """``<dir>/<name>.yaml``, or ``<dir>/<name>/config.yaml`` in a reproduce results folder
    (so that ``wmrctl reproduce --configs <that folder>`` reruns it)."""
    flat = Path(config_dir) / f"{name}.yaml"
    folder = Path(config_dir) / name / "config.yaml"
    return folder if not flat.exists() and folder.is_file() else flat


def load_all(config_dir: Path, overrides: list[str] | None = None) -> dict:
    """The three experiments with ``--set`` overrides applied; ``{experiment: (cfg, path)}``.

    A controller override applies to every experiment with a controller that has the
    field; one that applies nowhere, or that a variant sets itself, is a config error.
    """
    from ..scenario.compare import apply_overrides
    from ..scenario.loader import ConfigError

    out, used = {}, {a: [] for a in overrides or []}
    for name in EXPERIMENTS:
        path = experiment_file(config_dir, name)
        try:
            cfg, applied = apply_overrides(load_compare(path), overrides, strict=False)
        except ConfigError as exc:      # say which experiment (a --set that its variants set themselves)
            raise ConfigError(exc.path or path, [f"{name} ({path.name}): {ln}" for ln in exc.lines]) from None
        for a, targets in applied.items():
            used[a] += targets
        out[name] = (cfg, path)
    unused = [a for a, targets in used.items() if not targets]
    if unused:
        raise ConfigError(None, [f"--set {a}: no controller of the experiments {', '.join(EXPERIMENTS)} takes it" for a in unused])
    return out


def run_all(config_dir: Path, overrides: list[str] | None = None, timings=None):
    """Run the three experiments; return ``{experiment: (cfg, scs, labels, runs)}``."""
    out = {}
    for name, (cfg, path) in load_all(config_dir, overrides).items():
        scs, labels, runs = run_compare(cfg, path, timings)
        out[name] = (cfg, scs, labels, runs)
    return out


def _md(text: str) -> str:
    """Escape the pipes of a table cell."""
    return text.replace("|", "\\|")


def _num(x: float) -> str:
    return "not reached" if math.isnan(x) else f"{x:.4g}"


def _window_section(done) -> list[str]:
    rows = window_table(done)
    if not rows:
        return []
    cols = [window_label(a, b, rows[0]["t_end"]) for a, b, _, _ in rows[0]["cells"]]
    lines = ["## Steady-state numbers by window", "",
             "Each steady-state number above is a maximum over t >= the window start to the end of the "
             "run. Over consecutive windows (largest \\|e\\| in each, and its ratio to the paper's number):", "",
             "| claim | paper | " + " | ".join(cols) + " |", "|---|---|" + "---|" * len(cols)]
    for row in rows:
        c = row["claim"]
        cells = ["n/a (no finite value)" if math.isnan(v) else f"{v:.4g} ({r:.4g}x)" for _, _, v, r in row["cells"]]
        lines.append(f"| {c.section} {c.what} | {c.paper:g} {c.unit} | " + " | ".join(cells) + " |")
    drift = k_hat_drift(done)
    if drift and not all(math.isfinite(k) for _, k in drift):
        lines += ["", "The 5.1 NNDSC run has no finite k_hat at every window edge (it did not run to the end)."]
    elif drift:
        lines += ["", "The NN rows move from window to window because k_hat drifts down under the printed "
                  "law (26) (k_hat' = -eta3 m3 k_hat once S1 is near 0), which changes the gain "
                  "k_hat/(k_hat^2 + eps) of (25) and (32): k_hat of the 5.1 NNDSC run is "
                  + ", ".join(f"{k:.3g} at {a:g} s" for a, k in drift)
                  + ". A ratio to the paper therefore holds only with its window. DSC has no adaptive "
                  "parameter: its rows change only through the transient's tail."]
    return lines


def provenance(config_dir: Path | None = None, overrides: list[str] | None = None) -> tuple[str, str]:
    """Which files the numbers were measured on, and a sentence naming the ``--set``
    overrides on top of them (empty without)."""
    given = config_dir is not None and Path(config_dir).resolve() != default_config_dir().resolve()
    where = f"the experiment files in `{config_dir}`" if given else "the configs in `configs/paper/`"
    note = ("Measured with the overrides " + ", ".join(f"`--set {o}`" for o in overrides)
            + " on top of them: not the shipped experiments' numbers. ") if overrides else ""
    return where, note


def write_report(folder: Path, done, config_dir: Path | None = None, overrides: list[str] | None = None) -> Path:
    where, note = provenance(config_dir, overrides)
    lines = ["# Reproduction of Luo, Wu, Liu, Guan (2014), Section 5", "",
             f"Each number below is measured by `wmrctl` on {where} "
             "(physical values: preset `lab-10kg`, which the paper does not give; see docs/controllers.md and "
             f"docs/paper.md). {note}Ratio = measured / paper. A ratio outside [1/3, 3] is explained in "
             "docs/paper.md.", "", "## Headline numbers", "",
             "| section | claim | paper | measured | ratio | within x3 | how measured |",
             "|---|---|---|---|---|---|---|"]
    for row in claims_table(done):
        c = row["claim"]
        lines.append(f"| {c.section} | {c.what} | {c.paper:g} {c.unit} | {_num(row['measured'])} {c.unit} | "
                     f"{_num(row['ratio'])} | {'yes' if row['within3'] else '**no**'} | {_md(row['how'])} (run `{c.run}`) |")
    lines += ["", "The same numbers are in `claims.csv` (`kind` = `headline`), with the window rows "
              "below (`kind` = `window`); verdict `within_x3` means 1/3 <= ratio <= 3.", ""]
    lines += _window_section(done)
    lines += ["", "## Orderings claimed by the paper", "", "| claim | holds | evidence |", "|---|---|---|"]
    for what, ok, ev in orderings(done):
        lines.append(f"| {what} | {'yes' if ok else '**no**'} | {_md(ev)} |")
    lines += ["", "## What 'response time' can mean", "",
              "The paper gives no band. Settling time of the velocity error for several bands: the "
              "first output sample from which \\|v - v_d\\| stays within the band to the end of the run "
              "(the sample just after the last one outside it, so resolved to the sample interval; "
              "'not reached' if the last sample is outside):", "",
              "| band (m/s) | NNDSC (s) | DSC (s) |", "|---|---|---|"]
    for band, a, b in band_table(done):
        lines.append(f"| {band:g} | {_num(a)} | {_num(b)} |")
    lines += ["", "DSC's error is 0.8 e^(-4t) exactly, so its settling time is ln(0.8/band)/4, rounded up "
              "to the next sample (2.25 s at 1e-4, the paper's 2.2 s). NNDSC's velocity error has no "
              "steady value within the run: it keeps falling (the velocity rows of the window table, and "
              "the band table, which it enters band after band), so its settling time depends on the band "
              "and on the run's length as well; no single band gives both 1.2 s and 2.2 s.", "",
              "## Figures", ""]
    for name in EXPERIMENTS:
        sub = folder / name
        for png in sorted(sub.rglob("*.png")):
            rel = png.relative_to(folder).as_posix()
            lines.append(f"![{rel}]({rel})")
    lines.append("")
    path = folder / "report.md"
    results.write_text(path, "\n".join(lines))
    return path


def _figures(folder: Path, done, formats, drawer, command, tm):
    """Hand the paper's Figures 4-10, with its values drawn in, to ``drawer`` (the caller
    writes its other files meanwhile); return ``(drawer, ticket, jobs)`` for :func:`_html`."""
    from ..outputs.report import figures as P
    from ..outputs.report.figures.reproduce_set import jobs as figure_jobs

    t0 = time.perf_counter()
    figs = figure_jobs(done, folder, CLAIMS, P.overrides_text(command))
    d = drawer or P.Drawer(0, formats)
    ticket = d.submit(figs, formats)
    tm.plot_s += time.perf_counter() - t0
    return d, ticket, figs


def _html(folder: Path, done, drawn, command, tm, where: tuple[str, str]) -> None:
    """Wait for the figures of :func:`_figures`, then write ``report.html``."""
    from ..outputs.report.html_report import write_html

    t0 = time.perf_counter()
    d, ticket, figs = drawn
    d.result(ticket)
    notes = [f"{what}: {'holds' if ok else 'does not hold'} ({ev})." for what, ok, ev in orderings(done)]
    write_html(folder, "Reproduction of Luo, Wu, Liu, Guan (2014), Section 5", figs, claims_table(done), notes,
               command, intro=f"Every number is measured by wmrctl on {where[0]}. {where[1]}".replace("`", "") + "Ratio = ours / paper. "
               "Dotted lines and shaded bands in the figures are the paper's reported values (runs are solid or dashed).")
    tm.plot_s += time.perf_counter() - t0


def reproduce_to_folder(config_dir: Path, results_dir: Path, overrides: list[str] | None = None,
                        command: list[str] | None = None, plots: bool = True, formats=("png",), drawer=None):
    from .simulate import METRICS_HEADER, metrics_rows, results_folder

    for cfg, path in load_all(config_dir, overrides).values():  # config errors before any folder exists
        scenarios(cfg, path)
    with results_folder(results_dir, "reproduce", "paper-reproduction", overrides or [], command) as w:
        done = run_all(config_dir, overrides, w.timings)
        for name in done:
            (w.tmp / name).mkdir()
        drawn = _figures(w.tmp, done, formats, drawer, w.command, w.timings) if plots else None
        all_runs = []
        for name, (cfg, scs, labels, runs) in done.items():
            write_compare(w.tmp / name, cfg, scs, labels, runs, False, w.timings)
            all_runs += [(name, r) for r in runs]
        rows = [[name] + row for (name, _), row in zip(all_runs, metrics_rows([r for _, r in all_runs]))]
        results.write_csv(w.tmp / "metrics.csv", ["experiment"] + METRICS_HEADER, rows)
        results.write_csv(w.tmp / "claims.csv", CLAIMS_CSV, claims_csv_rows(done))
        if plots:
            _html(w.tmp, done, drawn, w.command, w.timings, provenance(config_dir, overrides))
        write_report(w.tmp, done, config_dir, overrides)
    return w.path, done, w.timings
