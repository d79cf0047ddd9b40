r"""Search files: ``wmrctl tune`` (best gains over a scenario set) and ``wmrctl falsify``
(the worst case within bounds for a requirement).

Both search a box of dotted scenario fields with differential evolution over the batched
engine.  A tune file names an objective (a weighted sum of metrics, aggregated over the
scenario set by max or mean) and constraints; a falsify file names a requirement (metric
bounds and, optionally, outcome ok) and minimises its robustness

.. math:: \rho = \min_i \frac{b_i - m_i}{|b_i|},

which is negative exactly when some bound is violated.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar, Literal, Optional

from pydantic import Field, PrivateAttr, field_validator, model_validator

from .strict import NAME_RE, BaseRef, Strict
from .metric_names import METRIC_COLUMNS
from .schema import Scenario


class Bound(Strict):
    """Search interval of one dotted scenario field."""

    low: float = Field(description="Lower end of the interval.")
    high: float = Field(description="Upper end of the interval.")
    scale: Literal["linear", "log"] = Field("linear", description="Search the value (linear) or its logarithm (log: low > 0).")
    integer: bool = Field(False, description="Round to a whole number (e.g. an RBF node count or a seed).")

    @model_validator(mode="after")
    def _order(self):
        if not self.low < self.high:
            raise ValueError(f"low ({self.low}) must be below high ({self.high})")
        if self.scale == "log" and self.low <= 0:
            raise ValueError("a log scale needs low > 0")
        return self


class MetricBound(Strict):
    """``metric <= le`` and/or ``metric >= ge`` on every scenario of the set."""

    metric: str = Field(description="Metric name, as in metrics.csv.")
    le: Optional[float] = Field(None, description="Upper bound.")
    ge: Optional[float] = Field(None, description="Lower bound.")

    @model_validator(mode="after")
    def _one(self):
        if self.metric not in METRIC_COLUMNS:
            raise ValueError(f"unknown metric {self.metric!r}; choose from {', '.join(METRIC_COLUMNS)}")
        if self.le is None and self.ge is None:
            raise ValueError("give le (upper bound), ge (lower bound) or both")
        for b in (self.le, self.ge):
            if b is not None and b == 0:
                raise ValueError("a bound of 0 leaves no scale for the robustness; use a small positive number")
        if self.le is not None and self.ge is not None and self.ge > self.le:
            raise ValueError(f"{self.metric}: ge ({self.ge:g}) above le ({self.le:g}) can never hold")
        return self


class Requirement(Strict):
    """What every run must satisfy: metric bounds, and outcome ok if asked."""

    bounds: list[MetricBound] = Field(default_factory=list, description="Metric bounds.")
    outcome_ok: bool = Field(True, description="Require the run's outcome to be ok (not diverged or otherwise failed).")


class Member(Strict):
    """One scenario of the set: the base with these overrides."""

    DOTTED: ClassVar[tuple] = ("set",)  # mappings keyed by dotted field names (overrides.key_loc)

    label: str = Field(description="Label in tables.")
    set: dict[str, Any] = Field(default_factory=dict, description="dotted.key: value overrides of the base scenario.")


class Target(Strict):
    """A number to match: one metric of one member of the scenario set."""

    member: str = Field(description="Label of the member (in `scenarios`).")
    metric: str = Field(description="Metric name, as in metrics.csv.")
    value: float = Field(gt=0, description="The value to match (for example the paper's reported number).")
    what: str = Field("", description="What the number is, for tables.")

    @model_validator(mode="after")
    def _metric(self):
        if self.metric not in METRIC_COLUMNS:
            raise ValueError(f"unknown metric {self.metric!r}; choose from {', '.join(METRIC_COLUMNS)}")
        return self


class Objective(Strict):
    """What ``tune`` minimises: a weighted sum of metrics, or (with ``targets``) the worst
    |log(measured / target)| over a list of numbers to match."""

    terms: dict[str, float] = Field(default_factory=dict, description="metric: weight; the objective of a run is the weighted sum.")
    targets: list[Target] = Field(default_factory=list, description="Numbers to match; the objective is max |log(measured / value)| "
                                                                     "(a fit: 0 matches all, log 3 = 1.1 is a factor 3).")
    normalise: bool = Field(True, description="Divide each metric by its value with the base scenario's own gains on the same member, "
                                               "so that weights compare metrics of different units (each term is its weight "
                                               "with the base gains: the base scores the sum of the weights).")
    aggregate: Literal["max", "mean"] = Field("max", description="Over the scenario set: the worst member (max) or the mean.")

    @model_validator(mode="after")
    def _metrics(self):
        bad = [m for m in self.terms if m not in METRIC_COLUMNS]
        if bad:
            raise ValueError(f"unknown metric(s) {bad}; choose from {', '.join(METRIC_COLUMNS)}")
        if bool(self.terms) == bool(self.targets):
            raise ValueError("give either terms (metric: weight) or targets (numbers to match), not both and not neither")
        return self


class Search(Strict):
    """Budget and determinism of the optimiser (scipy's differential evolution)."""

    seed: int = Field(0, ge=0, description="Seed of the optimiser: the same seed gives the same result with any workers or executor.")
    generations: int = Field(30, ge=1, le=10_000, description="Generations (maxiter of differential_evolution).")
    population: int = Field(64, ge=5, le=100_000, description="Candidates per generation (rounded up to a multiple of the number of fields).")
    mutation: tuple[float, float] = Field((0.5, 1.0), description="Differential weight range [min, max] (dithering: each generation "
                                                                   "draws it from U[min, max)); both in [0, 2), as scipy requires.")
    recombination: float = Field(0.7, ge=0, le=1, description="Crossover probability.")

    @field_validator("mutation", mode="before")
    @classmethod
    def _pair(cls, v):
        """YAML has no tuple: a two-item list ``[0.5, 1.0]`` (as a results folder's config.yaml writes it) is the pair."""
        if isinstance(v, list) and len(v) == 2:
            return tuple(v)
        if not isinstance(v, tuple):
            raise ValueError("a pair [min, max] is needed, such as [0.5, 1.0] (for a fixed weight F: [F, F])")
        return v

    @field_validator("mutation")
    @classmethod
    def _range(cls, v):
        lo, hi = v
        if not (0 <= lo <= hi < 2):
            raise ValueError(f"needs 0 <= min <= max < 2 (scipy's differential evolution), got [{lo:g}, {hi:g}]")
        return v


class _SearchFile(Strict):
    HOLDS: ClassVar[dict] = {"base": Scenario}  # for the messages: the fields under an inline `base:`
    DOTTED: ClassVar[tuple] = ("params",)  # mappings keyed by dotted field names (overrides.key_loc)
    name: str = Field("search", description="Name of the results folder.")
    description: str = Field("", description="Free text.")
    base: BaseRef = Field(default_factory=dict, description="Base scenario: inline, or a path relative to this file.")
    scenarios: list[Member] = Field(default_factory=list, description="The scenario set (none: the base alone).")
    params: dict[str, Bound] = Field(description="Searched fields: dotted.field -> interval.")
    search: Search = Field(default_factory=Search, description="Optimiser budget and seed.")
    _source: Any = PrivateAttr(None)  # the loader's Document: the line of `base:` for its errors
    _base_set: list = PrivateAttr(default_factory=list)  # --set base.KEY of a base file, applied where it is read (base_scenario.py)

    @model_validator(mode="after")
    def _check(self):
        targets = getattr(getattr(self, "objective", None), "targets", [])
        labels = {m.label for m in self.scenarios} or {"base"}
        missing = sorted({t.member for t in targets} - labels)
        if missing:
            raise ValueError(f"objective.targets name members that are not in scenarios: {missing}")
        if not NAME_RE.match(self.name):
            raise ValueError(f"name {self.name!r} must be letters, digits, '.', '_' or '-'")
        if not self.params:
            raise ValueError("params: give at least one field to search")
        labels = [m.label for m in self.scenarios]
        if len(set(labels)) != len(labels):
            raise ValueError("scenario labels must be unique")
        return self


class TuneConfig(_SearchFile):
    """``wmrctl tune``: the gains that minimise an objective over a scenario set."""

    kind: Literal["tune"] = Field("tune", description="File kind.")
    objective: Objective = Field(description="What is minimised.")
    constraints: Requirement = Field(default_factory=Requirement, description="Every member must satisfy these; an infeasible "
                                                                               "candidate is penalised (and marked in history.csv), not dropped.")


class FalsifyConfig(_SearchFile):
    """``wmrctl falsify``: the scenario within bounds that most violates a requirement."""

    kind: Literal["falsify"] = Field("falsify", description="File kind.")
    requirement: Requirement = Field(description="What every run should satisfy.")

    @model_validator(mode="after")
    def _something_to_falsify(self):
        if not self.requirement.bounds and not self.requirement.outcome_ok:
            raise ValueError("requirement: give metric bounds or outcome_ok: true (there is nothing to violate)")
        return self


def base_doc(cfg, path: Path | None):
    """The base scenario of a search as a document, with its ``--set base.KEY`` overrides
    (:func:`base_scenario.base_document`); without ``expect:``."""
    from .base_scenario import base_document

    owner = cfg._source
    doc = base_document(cfg, path, of=f"a {owner.data.get('kind', 'search') if owner is not None else 'search'} file", head="base.")
    doc.data.pop("expect", None)
    return doc


def resolve_base(cfg, path: Path | None) -> tuple[dict, Path | None]:
    """The base scenario of a search as data, and the file it was read from (see :func:`base_doc`)."""
    doc = base_doc(cfg, path)
    return doc.data, doc.path


def load(path: Path, model, overrides: list[str] | None = None):
    """A search file through the one YAML entry point, overrides applied; a scenario field
    given at the top (``--set plant.M=3``) is an error saying it goes under ``base.``."""
    from . import loader
    from .overrides import parse_value, refuse_misplaced, refuse_overwritten

    kind = model.model_fields["kind"].default
    for a in overrides or []:
        refuse_misplaced(a, model, kind, None)
    cfg = loader.load(path, model, overrides)
    setters = [(f"the {kind}", ["name"], f"every member is named after the {kind} (its name, then the member), so the "
                "base's name is never used")]
    setters += [(f"member of scenarios {m.label!r}", list(m.set), f"change it in the {kind} file") for m in cfg.scenarios]
    for a in overrides or []:
        key, _, raw = (x.strip() for x in a.partition("="))
        if key.startswith("base."):   # the value was read by loader.load above
            refuse_overwritten(f"--set {key}", key[len("base."):], setters, parse_value(raw) if raw else None)
    return cfg
