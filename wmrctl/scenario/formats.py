"""Any kind of config file: validated as whatever kind it is, and a compare from a compare
file, a scenario file or the paper's nominal case."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from . import compare, loader, messages
from .document import ConfigError, Document
from .loader import detect, expect_kind



def validate_any(doc) -> str:
    """Validate a parsed document as whatever format it is; return the format name.  A sweep
    of more than ``limits.MAX_JOBS_WITHOUT_YES`` jobs has its first window and its last job
    validated (the name then says so); ``wmrctl sweep`` validates every job before it runs."""
    kind = detect(doc.data)
    cfg = loader.validate(doc, loader.model_of(kind))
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

    ``controllers`` (the command line's, each once) replace the file's list before the
    overrides (:func:`~wmrctl.scenario.compare.apply_overrides`) are applied.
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
        cfg = loader.validate(doc if data is doc.data else Document(path, data, doc.lines, doc.notes, {("scenario",): ()}),
                              compare.CompareConfig)
    twice = [c for c in dict.fromkeys(controllers or []) if controllers.count(c) > 1]
    if twice:
        raise ConfigError(None, [f"controllers: {', '.join(twice)} given more than once; each controller runs once "
                                 "(to compare gain sets of one controller, give them as variants in a compare file)"])
    if controllers:
        bad = [c for c in controllers if c not in compare.CONTROLLER_TYPES]
        if bad:
            raise ConfigError(path, [_unknown_controller(c) for c in bad])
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
