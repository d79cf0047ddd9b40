r"""The Python API: the same functions the command line calls, returning data objects.

>>> import wmrctl
>>> res = wmrctl.simulate("configs/example.yaml", overrides=["simulation.duration=2"])
>>> res.outcome, round(float(res.t[-1]), 6)
('ok', 2.0)

Nothing is written unless asked (``save_to=DIR``); :func:`open_run` reads a results folder
back into the same objects.  See ``docs/api.md``.
"""
from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Union

from .outputs.storage.catalog import RunRecord, find, record, select
from .outputs.storage.reopen import open_folder
from .outputs.storage.result import Result, Results
from .scenario.schema import Scenario

ScenarioLike = Union[Scenario, str, Path, dict]

__all__ = ["load_scenario", "simulate", "compare", "sweep", "open_run", "find_runs", "Result", "Results"]


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _got(value) -> str:
    return f"{type(value).__name__} {_shown(value)}"


def _path(name: str, value, optional: bool = False) -> Path | None:
    """An argument that names a file or folder: a ``str`` or ``os.PathLike``, not empty;
    ``~`` is the user's home, as on the command line."""
    if value is None and optional:
        return None
    if isinstance(value, bytes) or not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{name}: expected a path (str or pathlib.Path){' or None' if optional else ''}, got {_got(value)}")
    if os.fspath(value) == "":
        raise ValueError(f"{name}: an empty path")
    return Path(value).expanduser()


def _texts(name: str, value, what: str) -> list[str]:
    """An argument that takes a list of strings (``overrides``, ``axes``, ``controllers``):
    one string or a mapping is refused, since iterating it would give characters or keys."""
    if value is None:
        return []
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name}: expected a list of {what}, got one string {_shown(value)}; write [{value!r}]")
    if isinstance(value, Mapping):
        hint = f"; write {[f'{k}={v}' for k, v in value.items()]!r}" if what.startswith("'") else ""
        raise TypeError(f"{name}: expected a list of {what}, got a {type(value).__name__}{hint}")
    if not isinstance(value, Iterable):
        raise TypeError(f"{name}: expected a list of {what}, got {_got(value)}")
    items = list(value)
    for i, x in enumerate(items):
        if not isinstance(x, str):
            raise TypeError(f"{name}[{i}]: expected a string, got {_got(x)}")
    return items


def _flag(name: str, value, optional: bool = False):
    if (value is None and optional) or isinstance(value, bool):
        return value
    if type(value).__name__ == "bool_":   # numpy's
        return bool(value)
    raise TypeError(f"{name}: expected True or False{' or None' if optional else ''}, got {_got(value)}")


def _jobs(value) -> int:
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"jobs: expected a whole number of worker processes, got {_got(value)}")
    if value < 1:
        raise ValueError(f"jobs: expected at least 1 worker process, got {value}")
    return int(value)


_OVERRIDES = "'dotted.key=value' strings"


def load_plugin(path: str | Path) -> str:
    """Load the controller plug-in file ``path`` (docs/controllers.md) and return its id,
    the ``controller.type`` that scenarios then take.  A plug-in that cannot be used
    raises ``ValueError`` with one line naming it.  Installed plug-ins (entry points of
    the group ``wmrctl.controllers``) need no call."""
    from .scenario.plugins import PluginError, load_file

    path = _path("path", path)
    try:
        return load_file(path).id
    except PluginError as e:
        raise ValueError(str(e)) from None


def load_scenario(path: str | Path, overrides: Iterable[str] = ()) -> Scenario:
    """Read and validate a scenario file, with ``dotted.key=value`` overrides applied; raises
    :class:`wmrctl.scenario.loader.ConfigError` naming file, line and field."""
    from .scenario.loader import load

    return load(_path("path", path), Scenario, _texts("overrides", overrides, _OVERRIDES))


def _scenario(s: ScenarioLike, overrides: Iterable[str]) -> Scenario:
    overrides = _texts("overrides", overrides, _OVERRIDES)
    if not isinstance(s, (Scenario, Mapping, str, os.PathLike)):
        raise TypeError(f"scenario: expected a Scenario, a path to a YAML file (str or pathlib.Path) or a mapping "
                        f"of settings, got {_got(s)}")
    if isinstance(s, Scenario):
        # validated again: assigning a field (sc.controller.k1 = -5) is not checked by pydantic
        s = s.model_dump(mode="json", warnings=False)
    if isinstance(s, Mapping):
        from .scenario import loader
        from .scenario.overrides import set_dotted

        data = dict(s)
        for a in overrides:
            set_dotted(data, a)
        return loader.validate(loader.Document(None, data, {}), Scenario)
    return load_scenario(_path("scenario", s), overrides)


def _result(run, folder: Path | None = None) -> Result:
    return Result.from_columns(run.label, run.ts, metrics=dict(run.metrics), outcome=run.outcome,
                               outcome_time=float(run.outcome_t), scenario=run.scenario, folder=folder)


def simulate(scenario: ScenarioLike, overrides: Iterable[str] = (), save_to: str | Path | None = None,
             plots: bool | None = None) -> Result:
    """Run one scenario (a :class:`Scenario`, a file path or plain data).

    Parameters
    ----------
    scenario : the scenario, or the path of its YAML file
    overrides : ``dotted.key=value`` strings, as ``--set`` takes them
    save_to : results directory; when given, the run's folder is written there
    plots : draw the figures into the folder (default: the scenario's ``output.plots``)
    """
    overrides = _texts("overrides", overrides, _OVERRIDES)
    save_to, plots = _path("save_to", save_to, optional=True), _flag("plots", plots, optional=True)
    sc = _scenario(scenario, overrides)
    if save_to is not None:
        from .experiments.simulate import simulate_to_folder

        folder, run, _ = simulate_to_folder(sc, Path(save_to), command=["wmrctl.simulate"], plots=plots,
                                            overrides=overrides)
        return _result(run, folder)
    from .experiments.simulate import measure, run_scenarios

    run = run_scenarios([sc])[0]
    measure([run])
    return _result(run)


def compare(controllers: Iterable[str] | None = None, config: str | Path | None = None,
            overrides: Iterable[str] = (), save_to: str | Path | None = None, plots: bool = True) -> Results:
    """Run one scenario under several controllers (and the file's plant variants).

    ``config`` is a compare or scenario file (default: the paper's nominal case);
    ``controllers`` defaults to the file's list."""
    from .experiments import compare as C
    from .scenario.formats import load_compare

    overrides = _texts("overrides", overrides, _OVERRIDES)
    ctrls = _texts("controllers", controllers, "controller names ('dsc', 'nndsc', ...)") or None
    if controllers is not None and not ctrls:
        raise ValueError("controllers: an empty list; give at least one controller name, or None for the file's list")
    path = _path("config", config, optional=True)
    save_to, plots = _path("save_to", save_to, optional=True), _flag("plots", plots)
    cfg = load_compare(path, overrides, ctrls)
    if save_to is not None:
        folder, runs, _ = C.compare_to_folder(cfg, Path(save_to), path, ["wmrctl.compare"], plots,
                                              overrides=overrides)
    else:
        folder = None
        _, _, runs = C.run_compare(cfg, path)
    rows = [{"run": r.label, "controller": r.scenario.controller.type, "outcome": r.outcome,
             "outcome_t": float(r.outcome_t), "reason": r.reason, **r.metrics} for r in runs]
    return Results("compare", [_result(r, folder) for r in runs], rows, folder)


def sweep(config: str | Path, axes: Iterable[str] = (), overrides: Iterable[str] = (), jobs: int = 1,
          save_to: str | Path | None = None, plots: bool = False, save_timeseries: bool = False) -> Results:
    """Run a sweep file.  ``axes`` replace or add axes (``key=values``); ``overrides`` set
    fields of the base scenario.  Without ``save_to`` nothing is written and the summary
    rows are returned; ``.summary`` is them as a DataFrame."""
    from .experiments.sweep import run_jobs, summary_header, summary_rows, sweep_to_folder
    from .scenario.sweep import load

    path = _path("config", config)
    axes, overrides = _texts("axes", axes, "'key=values' strings"), _texts("overrides", overrides, _OVERRIDES)
    jobs, save_to = _jobs(jobs), _path("save_to", save_to, optional=True)
    plots, save_timeseries = _flag("plots", plots), _flag("save_timeseries", save_timeseries)
    cfg = load(path, axes, overrides)
    if save_to is not None:
        folder, _, _, _ = sweep_to_folder(cfg, path, Path(save_to), jobs=jobs, plots=plots,
                                          save_timeseries=save_timeseries, command=["wmrctl.sweep"])
        return open_folder(folder)
    job_list, outcomes = run_jobs(cfg, path, jobs)
    header = summary_header(cfg)
    return Results("sweep", [], [dict(zip(header, row)) for row in summary_rows(cfg, job_list, outcomes)], None)


def open_run(folder: str | Path) -> Result | Results:
    """A results folder read back: a :class:`Result` for ``simulate``, a
    :class:`Results` for ``compare``, ``sweep`` and ``reproduce``."""
    return open_folder(_path("folder", folder))


def find_runs(results_dir: str | Path = "results", name: str | None = None, since: str | None = None,
              outcome: str | None = None, command: str | None = None) -> list[RunRecord]:
    """The results folders under ``results_dir`` (what ``wmrctl runs`` lists), filtered.
    A folder that cannot be read is skipped with a warning naming its file and line."""
    for arg, v in (("name", name), ("since", since), ("outcome", outcome), ("command", command)):
        if v is not None and not isinstance(v, str):
            raise TypeError(f"{arg}: expected a string or None, got {_got(v)}")
    import warnings

    from .outputs.storage.catalog import NotARun, check_filters

    check_filters(outcome, command, prefix="")
    records = []
    for f in find(_path("results_dir", results_dir)):
        try:
            records.append(record(f))
        except NotARun as exc:   # one damaged folder does not hide the others (as in wmrctl runs)
            warnings.warn(f"skipped: {exc}", stacklevel=2)
    return select(records, name, since, outcome, command)
