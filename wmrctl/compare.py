"""``wmrctl compare``: one scenario under several controllers and plant variants.

Each controller gets its own gains: the paper's (49) for NNDSC, (50) for DSC, unless
the compare file overrides them under ``gains``.  ``variants`` apply dotted overrides
(for example the paper's 5.2 plant scalings) to every controller.
"""
from __future__ import annotations

import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Any, Optional

from pydantic import Field, model_validator

from . import results, yamlio
from .config import CONTROLLER_TYPES, NAME_RE, Expect, Scenario, Strict


class Variant(Strict):
    """A plant or scenario variant: dotted overrides applied to the base scenario."""

    label: str = Field(description="Label of the variant in tables and legends.")
    set: dict[str, Any] = Field(default_factory=dict, description="dotted.key: value overrides, e.g. plant.k_scale: 2.")


class CompareConfig(Strict):
    """Several controllers (and variants) on one scenario."""

    name: str = Field("compare", description="Name of the results folder.")
    description: str = Field("", description="Free text.")
    scenario: dict[str, Any] = Field(default_factory=dict, description="Base scenario (same format as a scenario file; its controller is ignored unless listed).")
    controllers: list[str] = Field(default_factory=lambda: ["dsc", "nndsc", "nndsc-obs"], description="Controllers to run (dsc, dsc-obs, nndsc, nndsc-obs).")
    gains: dict[str, dict[str, Any]] = Field(default_factory=dict, description="Per-controller overrides of the controller block, keyed by controller type.")
    variants: list[Variant] = Field(default_factory=list, description="Variants run for every controller; none means the base scenario only.")
    figures: list[str] = Field(default_factory=lambda: ["standard"], description="Figure sets: standard, velocity_error_variants.")
    expect: Optional[Expect] = Field(None, description="Expected metrics for `wmrctl check` (run labels as in metrics.csv).")

    @model_validator(mode="after")
    def _check(self):
        if not NAME_RE.match(self.name):
            raise ValueError(f"name {self.name!r} must be letters, digits, '.', '_' or '-'")
        for c in self.controllers:
            if c not in CONTROLLER_TYPES:
                raise ValueError(f"unknown controller {c!r}; choose from {', '.join(CONTROLLER_TYPES)}")
        for c in self.gains:
            if c not in CONTROLLER_TYPES:
                raise ValueError(f"gains for unknown controller {c!r}")
        labels = [v.label for v in self.variants]
        if len(set(labels)) != len(labels):
            raise ValueError("variant labels must be unique")
        return self


def scenarios(cfg: CompareConfig, path: Path | None = None, controllers: Optional[list[str]] = None) -> tuple[list[Scenario], list[str]]:
    """Expand a compare config into validated scenarios and their labels."""
    import copy

    ctrls = controllers or cfg.controllers
    variants = cfg.variants or [Variant(label="", set={})]
    out, labels = [], []
    for v in variants:
        for c in ctrls:
            if c not in CONTROLLER_TYPES:
                raise yamlio.ConfigError(path, [f"controller {c!r} is unknown; choose from {', '.join(CONTROLLER_TYPES)}"])
            data = copy.deepcopy(cfg.scenario)
            base_ctrl = data.get("controller") if isinstance(data.get("controller"), dict) else {}
            block = dict(base_ctrl) if base_ctrl.get("type") == c else {}
            block.update(cfg.gains.get(c, {}))
            block["type"] = c
            data["controller"] = block
            data.setdefault("name", cfg.name)
            for key, value in v.set.items():
                yamlio.set_path(data, key, value, origin=f"variants[{v.label}].set.{key}")
            label = c if not v.label else f"{c} {v.label}"
            doc = yamlio.Document(path=path, data=data, lines={})
            try:
                out.append(Scenario.model_validate(data))
            except Exception as exc:  # noqa: BLE001
                from pydantic import ValidationError

                if isinstance(exc, ValidationError):
                    lines = [f"[{label}] {ln}" for ln in yamlio.validation_lines(exc, doc, Scenario)]
                    raise yamlio.ConfigError(path, lines) from None
                raise
            labels.append(label)
    return out, labels


def load(path: Optional[Path], overrides: list[str] | None = None) -> CompareConfig:
    """A compare file, a plain scenario file used as base, or (no path) the paper's nominal case."""
    if path is None:
        cfg = CompareConfig(name="compare")
        data = {"name": "compare", "scenario": {}}
    else:
        doc = yamlio.read(path)
        from .kinds import detect

        if detect(doc.data) == "scenario":
            data = {"name": doc.data.get("name", "compare"), "scenario": doc.data}
        else:
            data = doc.data
        cfg = yamlio.validate(yamlio.Document(path, data, doc.lines if data is doc.data else
                                              {("scenario",) + k: v for k, v in doc.lines.items()}), CompareConfig)
    for a in overrides or []:
        yamlio.set_dotted(cfg.scenario, a)
    return cfg


def run_compare(cfg: CompareConfig, controllers: Optional[list[str]] = None, path: Path | None = None,
                timings=None):
    """Simulate and measure every run of a compare; return ``(scenarios, labels, runs)``."""
    from .run import measure, run_scenarios

    scs, labels = scenarios(cfg, path, controllers)
    runs = run_scenarios(scs, labels, timings)
    measure(runs, timings)
    return scs, labels, runs


def write_compare(folder: Path, cfg: CompareConfig, controllers, scs, labels, runs, plots: bool = True,
                  timings=None) -> None:
    """Write config, time series, metrics and figures of a compare into ``folder``."""
    from .run import METRICS_HEADER, metrics_rows, resolved

    t0 = time.perf_counter()
    resolved_cfg = cfg.model_dump(mode="json")
    resolved_cfg["controllers"] = list(controllers or cfg.controllers)
    resolved_cfg["resolved_scenarios"] = {lab: resolved(s) for lab, s in zip(labels, scs)}
    (folder / "config.yaml").write_text(yamlio.dump(resolved_cfg), encoding="utf-8")
    for r in runs:
        results.write_columns(folder / f"timeseries-{_slug(r.label)}.csv", r.ts)
    results.write_csv(folder / "metrics.csv", METRICS_HEADER, metrics_rows(runs))
    if timings is not None:
        timings.write_s += time.perf_counter() - t0
    if plots:
        t0 = time.perf_counter()
        write_figures(cfg, runs, folder)
        if timings is not None:
            timings.plot_s += time.perf_counter() - t0


def compare_to_folder(cfg: CompareConfig, results_dir: Path, controllers: Optional[list[str]] = None,
                      path: Path | None = None, command: list[str] | None = None, plots: bool = True):
    """Run a compare and write its complete folder; return ``(folder, runs, timings)``."""
    from .run import Timings

    started = datetime.now()
    t_start = time.perf_counter()
    tm = Timings()
    scs, labels = scenarios(cfg, path, controllers)  # config errors before any folder exists
    with results.staging(Path(results_dir), cfg.name, started) as (tmp, holder):
        scs, labels, runs = run_compare(cfg, controllers, path, tm)
        write_compare(tmp, cfg, controllers, scs, labels, runs, plots, tm)
        tm.total_s = time.perf_counter() - t_start
        results.write_json(tmp / "manifest.json", results.manifest(command or sys.argv, started, tm.as_dict()))
    return holder["path"], runs, tm


def _slug(label: str) -> str:
    import re

    return re.sub(r"[^A-Za-z0-9._-]+", "_", label).strip("_") or "run"


def write_figures(cfg: CompareConfig, runs, folder: Path) -> list[Path]:
    from . import plots as P

    ss = runs[0].scenario.metrics.steady_state_start
    obs = any(r.scenario.has_observer for r in runs)
    out = []
    groups: dict[str, dict] = {}
    for r in runs:
        var = r.label[len(r.scenario.controller.type):].strip()
        groups.setdefault(var, {})[r.scenario.controller.type] = r.ts
    for var, g in groups.items():
        sub = folder if len(groups) == 1 else folder / _slug(var)
        sub.mkdir(exist_ok=True)
        out += P.standard_set(g, sub, f" - {cfg.name}{' ' + var if var else ''}", obs, ss)
    if "velocity_error_variants" in cfg.figures or len(groups) > 1:
        for ctype in dict.fromkeys(r.scenario.controller.type for r in runs):
            sel = {r.label: r.ts for r in runs if r.scenario.controller.type == ctype}
            out.append(P.error(sel, "v", "v_ref", "v - v_d (m/s)",
                               f"Velocity error of the plant variants, {ctype} (cf. paper Fig. 8)",
                               folder / f"fig8_velocity_error_variants-{_slug(ctype)}.png", inset_from=ss))
    return out
