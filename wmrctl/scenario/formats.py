"""The kinds of config file, in one table (:data:`KINDS`): which kind a document is, from
its top-level keys, the schema model of each kind and the command that runs it."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from . import compare, loader, messages
from .schema import Scenario
from .search import FalsifyConfig, TuneConfig
from .sweep import SweepConfig

# kind -> (model, command), in the order a document is recognised: a search file by its
# ``kind``, then a sweep or compare file by a top-level key that a scenario lacks
KINDS = {"tune": (TuneConfig, "wmrctl tune"), "falsify": (FalsifyConfig, "wmrctl falsify"),
         "sweep": (SweepConfig, "wmrctl sweep"), "compare": (compare.CompareConfig, "wmrctl compare --config"),
         "scenario": (Scenario, "wmrctl simulate")}
MODELS = {kind: model for kind, (model, _) in KINDS.items()}


def keys(kind: str) -> tuple[str, ...]:
    """The top-level keys that make a document of ``kind``: ``kind`` for a search file,
    otherwise the fields of its model that a scenario does not have."""
    fields = MODELS[kind].model_fields
    return ("kind",) if "kind" in fields else tuple(k for k in fields if k not in Scenario.model_fields)


def _has(kind: str) -> str:
    """What makes a document of ``kind``, in words: ``kind: tune``, ``base, axes or plot_metrics``."""
    if "kind" in MODELS[kind].model_fields:
        return f"kind: {kind}"
    *most, last = keys(kind)
    return f"{', '.join(most)} or {last}" if most else last


def detect(data) -> str:
    """The kind of a parsed document (``scenario`` for anything else)."""
    for kind, (model, _) in KINDS.items():
        if not isinstance(data, dict) or kind == "scenario":
            break
        if data.get("kind") == kind if "kind" in model.model_fields else any(k in data for k in keys(kind)):
            return kind
    return "scenario"


def evidence(data: dict, kind: str):
    """The first top-level key of ``data`` that makes it a ``kind`` document."""
    return next((k for k in data if k in keys(kind)), None) if isinstance(data, dict) and kind != "scenario" else None


def kind_of(model) -> str | None:
    return next((k for k, m in MODELS.items() if m is model), None)


def expect_kind(doc: loader.Document, kinds: tuple[str, ...]) -> None:
    """A file given to a command of another kind (``wmrctl simulate sweep.yaml``) is an
    error at the key that makes it that kind, naming the command that runs it."""
    kind = detect(doc.data)
    if kinds in (("tune",), ("falsify",)) and doc.data.get("kind") is None and "params" in doc.data:
        return  # a search file may leave out its kind (the command says which)
    if kind not in kinds:
        key = evidence(doc.data, kind)
        raise loader.ConfigError(doc.path, [
            f"{messages.where(doc.path, doc.line_of((key,)) if key else None)}: {key}: this is a {kind} file (it has "
            f"{_has(kind)}), not a {' or '.join(kinds)} file; run it with {KINDS[kind][1]} {doc.path}"])


def not_a_base(data, path: Path | None, at: str, ref: str | None, of: str) -> None:
    """A base scenario (read from file ``ref``, or inline: ``None``) that is a sweep,
    compare or search file: an error at ``at`` (``file:line: base``) of the file at ``path``."""
    kind = detect(data)
    if kind != "scenario":
        said = f"an inline {kind}" if ref is None else f"{ref} is a {kind} file"
        raise loader.ConfigError(path, [f"{at}: {said} (it has {_has(kind)}); the base of {of} must be a scenario"
                                        + " file" * (ref is not None)])


def validate_any(doc) -> str:
    """Validate a parsed document as whatever format it is; return the format name.  A sweep
    of more than ``limits.MAX_JOBS_WITHOUT_YES`` jobs has its first window and its last job
    validated (the name then says so); ``wmrctl sweep`` validates every job before it runs."""
    kind = detect(doc.data)
    cfg = loader.validate(doc, MODELS[kind])
    if kind == "compare":
        compare.scenarios(cfg, doc.path)
    elif kind == "sweep":
        from .limits import EXPAND_WINDOW, MAX_JOBS_WITHOUT_YES
        from .sweep import expand

        jobs = expand(cfg, doc.path, check=False)
        n = len(jobs)
        if n <= MAX_JOBS_WITHOUT_YES:
            jobs.validate()
        else:  # every job would take hours or years: the first window and the last job
            for i in [*range(EXPAND_WINDOW), n - 1]:
                jobs[i].scenario  # noqa: B018 - validates
            return f"sweep; {n:,} jobs, the first {EXPAND_WINDOW:,} and the last validated"
    return kind


def load_compare(path: Optional[Path], overrides: list[str] | None = None, controllers: Optional[list[str]] = None,
                 strict: bool = True) -> compare.CompareConfig:
    """A compare file, a plain scenario file used as base, or (no path) the paper's nominal case.

    ``controllers`` (the command line's) replace the file's list before the overrides are
    applied, so that ``--set controller.k1=8`` reaches exactly the controllers that run;
    see :func:`~wmrctl.scenario.compare.apply_overrides` for the override forms.
    """
    if path is None:
        cfg = compare.CompareConfig(name="compare")
    else:
        doc = loader.read(path)
        expect_kind(doc, ("compare", "scenario"))
        if detect(doc.data) == "scenario":
            data = {"name": doc.data.get("name", "compare"), "scenario": doc.data}
        else:
            data = doc.data
        # a scenario file as the base: its paths are the compare's scenario.*
        cfg = loader.validate(doc if data is doc.data else loader.Document(path, data, doc.lines, doc.notes, {("scenario",): ()}),
                              compare.CompareConfig)
    if controllers:
        bad = [c for c in controllers if c not in compare.CONTROLLER_TYPES]
        if bad:
            raise loader.ConfigError(path, [_unknown_controller(c) for c in bad])
        cfg = cfg.model_copy(update={"controllers": list(dict.fromkeys(controllers))})
    cfg, _ = compare.apply_overrides(cfg, overrides, strict=strict)
    return cfg


def _unknown_controller(word: str) -> str:
    """The message for a controller word that is not one; a file named where a controller
    goes (``wmrctl compare my.yaml``) is told to come with ``--config``."""
    msg = f"controller {word!r} is unknown; choose from {', '.join(compare.CONTROLLER_TYPES)}"
    if word.lower().endswith((".yaml", ".yml")) or Path(word).is_file():
        return msg + f" ({word!r} is a file: pass it with --config/-c {word})"
    guess = messages.close(word, compare.CONTROLLER_TYPES)
    return msg + (f"; did you mean {guess!r}?" if guess else "")
