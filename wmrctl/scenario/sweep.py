"""Sweep files: grid, paired (zip) and random axes over any dotted scenario field.

A sweep expands into jobs (grid product x zip rows x random samples), each the base
scenario with its values set; a swept ``controller.type`` other than the base's starts
from that type's defaults.  Execution lives in :mod:`wmrctl.engine.executor`.
"""
from __future__ import annotations

import copy
from collections.abc import Iterator
from pathlib import Path
from typing import Any, ClassVar, Literal, Optional, Union

from pydantic import Field, PrivateAttr, ValidationError, field_validator, model_validator

from . import guards, limits, loader, messages
from .document import ConfigError, Document
from .axes import Lazy, Rows, axis_length, parse_values
from .base_scenario import base_document, job_context, options, set_base
from .controllers import CONTROLLER_MODELS
from .schema import Expect, Scenario
from .strict import NAME_RE, BaseRef, Strict, one_of
from .overrides import map_key, parse_value, refuse_expect, set_path

ValueSpec = one_of(Union[list[Any], str], "a list or text")


class Dist(Strict):
    """One random parameter."""

    dist: Literal["uniform", "log-uniform", "normal"] = Field(description="Distribution.")
    low: Optional[float] = Field(None, description="Lower bound (uniform, log-uniform).")
    high: Optional[float] = Field(None, description="Upper bound (uniform, log-uniform).")
    mean: Optional[float] = Field(None, description="Mean (normal).")
    std: Optional[float] = Field(None, ge=0, description="Standard deviation (normal).")

    @model_validator(mode="after")
    def _params(self):
        if self.dist in ("uniform", "log-uniform"):
            if self.low is None or self.high is None or not self.low < self.high:
                raise ValueError(f"{self.dist} needs low < high")
            if self.dist == "log-uniform" and self.low <= 0:
                raise ValueError("log-uniform needs low > 0")
        elif self.mean is None or self.std is None:
            raise ValueError("normal needs mean and std")
        return self


class RandomAxes(Strict):
    """n samples of several parameters, from a recorded seed."""

    DOTTED: ClassVar[tuple] = ("params",)

    n: int = Field(ge=1, le=limits.MAX_RANDOM_SAMPLES,
                   description=f"Number of samples (at most {limits.MAX_RANDOM_SAMPLES:,}: they are drawn at once from the seed).")
    seed: int = Field(0, ge=0, description="Seed of numpy's default_rng; recorded so the sweep reruns.")
    params: dict[str, Dist] = Field(description="dotted.field: distribution.")


class Axes(Strict):
    """The swept fields."""

    DOTTED: ClassVar[tuple] = ("grid", "zip")  # mappings keyed by dotted field names (overrides.key_loc)

    grid: dict[str, ValueSpec] = Field(default_factory=dict, description="Cartesian product: dotted.field -> values.")
    zip: dict[str, ValueSpec] = Field(default_factory=dict, description="Paired axes of equal length: dotted.field -> values.")
    random: Optional[RandomAxes] = Field(None, description="Random samples.")

    @field_validator("grid", "zip")
    @classmethod
    def _values(cls, v):
        for key, spec in v.items():
            parse_values(spec, key)
        return v

    @model_validator(mode="after")
    def _lengths(self):
        lens = {k: axis_length(s, k) for k, s in self.zip.items()}
        if len(set(lens.values())) > 1:
            raise ValueError(f"zip axes must have equal lengths, got {lens}")
        keys = list(self.grid) + list(self.zip) + (list(self.random.params) if self.random else [])
        dup = {k for k in keys if keys.count(k) > 1}
        if dup:
            raise ValueError(f"a field is swept twice: {sorted(dup)}")
        if not keys:
            raise ValueError("no axes: give grid, zip or random")
        return self


class SweepConfig(Strict):
    """A base scenario and the axes swept over it."""

    HOLDS: ClassVar[dict] = {"base": Scenario}  # for the messages: the fields under an inline `base:`

    name: str = Field("sweep", description="Name of the results folder.")
    description: str = Field("", description="Free text.")
    base: BaseRef = Field(default_factory=dict, description="Base scenario: inline, or a path relative to the sweep file.")
    axes: Axes = Field(description="Swept fields.")
    plot_metrics: list[str] = Field(default_factory=lambda: ["ss_max_abs_error_phi", "ss_max_abs_error_v", "settling_time_v"],
                                    description="Metrics drawn against each axis (and as heatmaps for two-axis grids).")
    expect: Optional[Expect] = Field(None, description="Expected metrics for `wmrctl check` (run labels: job ids such as job-00003).")
    _source: Any = PrivateAttr(None)  # the loader's Document: the lines of the file, for the jobs' errors
    _base_set: list = PrivateAttr(default_factory=list)  # --set of the base scenario, applied where it is read (base_scenario.py)

    @model_validator(mode="after")
    def _check(self):
        from .metric_names import METRIC_COLUMNS

        if not NAME_RE.match(self.name):
            raise ValueError(f"name {self.name!r} must be letters, digits, '.', '_' or '-'")
        bad = [m for m in self.plot_metrics if m not in METRIC_COLUMNS]
        if bad:
            raise ValueError(f"unknown plot_metrics {bad}; choose from {list(METRIC_COLUMNS)}")
        return self


class Job:
    """One job: its id, its swept values and its scenario, made and validated when first asked for."""

    __slots__ = ("job_id", "values", "_data", "_scenario", "_path", "_base", "_doc")

    def __init__(self, job_id: str, values: dict[str, Any], scenario: Scenario | None = None,
                 data: dict | None = None, path: Path | None = None, base: tuple[dict, str] | None = None,
                 doc: Optional[tuple] = None):
        self.job_id, self.values, self._scenario, self._data, self._path = job_id, values, scenario, data, path
        self._base = base  # (base data, sweep name): the data are made from them when needed
        self._doc = doc  # (the sweep's document, axis origins, axis paths): where an error of the job points

    @property
    def data(self) -> dict:
        if self._data is None:
            base, name = self._base
            self._data = apply(base, self.values, self._doc[1] if self._doc else None)
            self._data["name"] = f"{name}-{self.job_id}"
        return self._data

    def _document(self) -> Document:
        """The job's data for its errors: each swept field mapped to its axis, the rest to the base."""
        if self._doc is None:
            return Document(self._path, self.data, {})
        src, locs = self._doc[0], self._doc[2]
        remap: dict[tuple, tuple] = {(): ("base",)} | self._doc[3]  # the base's --set options, then the axes
        for k in self.values:
            if k in locs:
                map_key(remap, self._base[0], k, locs[k])
        return src.within(self.data, remap)

    @property
    def scenario(self) -> Scenario:
        if self._scenario is None:
            try:
                self._scenario = Scenario.model_validate(self.data)
            except ValidationError as exc:
                lines = [f"{self.job_id} {self.values}: {ln}" for ln in messages.validation_lines(exc, self._document(), Scenario)]
                raise ConfigError(self._path, lines) from None
        return self._scenario

    @property
    def controller_type(self) -> str:
        """The job's controller type, read without validating."""
        if self._scenario is not None:
            return self._scenario.controller.type
        if "controller.type" in self.values:
            return self.values["controller.type"]
        ctrl = (self._data if self._data is not None else self._base[0]).get("controller")
        return ctrl.get("type", "nndsc") if isinstance(ctrl, dict) else "nndsc"

    def __repr__(self):
        return f"Job({self.job_id!r}, {self.values!r})"


def keys(cfg: SweepConfig) -> list[str]:
    a = cfg.axes
    return list(a.grid) + list(a.zip) + (list(a.random.params) if a.random else [])


def count(cfg: SweepConfig) -> int:
    """The number of jobs, from the axis specifications alone (no value is built)."""
    a = cfg.axes
    n = 1
    for k, s in a.grid.items():
        n *= axis_length(s, k)
    if a.zip:
        k, s = next(iter(a.zip.items()))
        n *= axis_length(s, k)
    if a.random:
        n *= a.random.n
    return n


def apply(base: dict, values: dict[str, Any], origins: dict[str, str] | None = None) -> dict:
    """The base with ``values`` set (dotted keys); ``origins`` name where each key was
    given, for its errors (default ``axis KEY``)."""
    data = copy.deepcopy(base)
    new_type = values.get("controller.type")
    if new_type is not None:
        ctrl = data.get("controller") if isinstance(data.get("controller"), dict) else {}
        if ctrl.get("type", "nndsc") != new_type:
            data["controller"] = {"type": new_type}
            # the k_hat law is a choice of law, not a gain: kept for every type that has it
            if "k_projection" in ctrl and "k_projection" in getattr(CONTROLLER_MODELS.get(new_type), "model_fields", {}):
                data["controller"]["k_projection"] = copy.deepcopy(ctrl["k_projection"])
    for key, value in values.items():
        origin = (origins or {}).get(key, f"axis {key}")
        refuse_expect(key.split("."), origin)
        if key != "controller.type":
            set_path(data, key, value, origin=origin)
        else:
            data.setdefault("controller", {})["type"] = value
    return data


class Jobs(Lazy):
    """The jobs of a sweep as a lazy sequence (job ``i`` made when asked for); sweeps of at
    most ``limits.EXPAND_WINDOW`` jobs are kept once validated."""

    def __init__(self, cfg: SweepConfig, path: Path | None, base: dict, limit: int | None = None,
                 opts: dict[tuple, tuple] | None = None):
        self.cfg, self.path, self.base = cfg, path, base
        self.context = job_context(cfg, path, opts)
        self.rows = Rows(cfg)
        self.total = len(self.rows)
        self.n = self.total if limit is None else min(limit, self.total)
        self.width = max(5, len(str(self.total)))
        self._kept: list[Job] | None = None

    def job(self, i: int) -> Job:
        return Job(f"job-{i:0{self.width}d}", self.rows[i], path=self.path, base=(self.base, self.cfg.name), doc=self.context)

    def item(self, i: int) -> Job:
        return self._kept[i] if self._kept is not None else self.job(i)

    def windows(self, size: int = limits.EXPAND_WINDOW) -> Iterator[tuple[int, list[Job]]]:
        """``(first index, jobs)`` of consecutive windows of at most ``size`` jobs."""
        for start in range(0, self.n, size):
            yield start, [self[i] for i in range(start, min(start + size, self.n))]

    def validate(self) -> Jobs:
        """Validate every job (a config error at the first invalid one), in constant memory."""
        keep = self.n <= limits.EXPAND_WINDOW
        kept = []
        for i in range(self.n):
            j = self[i]
            j.scenario  # noqa: B018 - validates
            if keep:
                kept.append(j)
        if keep:
            self._kept = kept
        return self


def expand(cfg: SweepConfig, path: Path | None = None, limit: int | None = None, check: bool = True) -> Jobs:
    """The jobs of a sweep, lazily; with ``check`` every job is validated now."""
    doc = base_document(cfg, path)
    doc.data.pop("expect", None)
    try:
        Scenario.model_validate(doc.data)
    except ValidationError as exc:
        lines = messages.validation_lines(exc, doc, Scenario)
        raise ConfigError(doc.path, lines if doc.path == path else ["base: " + ln for ln in lines]) from None
    jobs = Jobs(cfg, path, doc.data, limit, options(doc))
    return jobs.validate() if check else jobs


def _name_of(path: Path) -> str:
    """A valid sweep name from a file's name (``my scén.yaml`` -> ``my_sc_n``)."""
    import re

    name = re.sub(r"[^A-Za-z0-9._-]+", "_", path.stem).strip("._-")[:80]
    return name if name and name[0].isalnum() else "sweep"


def load(path: Path, axis_overrides: list[str] | None = None, base_overrides: list[str] | None = None) -> SweepConfig:
    """Read a sweep file (or a scenario file, then the base, its axes from ``--axis``);
    ``--axis key=values`` replaces or adds a grid or zip axis, ``--set`` sets a base field."""
    doc = loader.read(path)
    loader.expect_kind(doc, ("sweep", "scenario"))
    if is_scenario_file(doc.data):
        name = doc.data.get("name") if isinstance(doc.data.get("name"), str) else _name_of(Path(path))
        base = {k: v for k, v in doc.data.items() if k != "expect"}
        doc = Document(doc.path, {"name": name, "base": base, "axes": {}}, doc.lines, doc.notes, {("base",): ()})
        if not axis_overrides:
            raise ConfigError(path, [f"{path}: a scenario file swept directly needs at least one --axis key=values"])
    data = doc.data
    for a in axis_overrides or []:
        key, sep, raw = a.partition("=")
        if not sep or not key.strip():
            raise ConfigError(None, [f"--axis {a!r}: expected key=values"])
        import yaml

        try:
            spec = parse_value(raw)
        except yaml.YAMLError:
            spec = raw
        except (guards.Refused, ValueError, OverflowError, TypeError) as exc:
            raise ConfigError(None, [f"--axis {a!r}: {exc}"]) from None
        try:      # the values' form is checked here, where the option is still known
            axis_length(spec, key.strip())
        except ValueError as exc:
            raise ConfigError(None, [f"--axis {key.strip()}: {str(exc).removeprefix(key.strip() + ': ')}"]) from None
        axes = data.setdefault("axes", {})
        where = "zip" if key.strip() in (axes.get("zip") or {}) else "grid"
        axes.setdefault(where, {})[key.strip()] = spec
        doc.lines.pop(("axes", where, key.strip()), None)  # no longer the file's axis
        doc.remap[("axes", where, key.strip())] = (f"--axis {key.strip()}",)  # its errors are the option's
    cfg = loader.validate(doc, SweepConfig)
    return set_base(cfg, path, base_overrides) if base_overrides else cfg


def is_scenario_file(data) -> bool:
    """A document that is a scenario (no sweep, compare or search keys)."""
    return isinstance(data, dict) and loader.detect(data) == "scenario"
