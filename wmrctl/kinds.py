"""Which format a config file is (scenario, compare or sweep), and its schema model."""
from __future__ import annotations


def _scenario():
    from .config import Scenario
    return Scenario


def _compare():
    from .compare import CompareConfig
    return CompareConfig


def _sweep():
    from .sweep import SweepConfig
    return SweepConfig


MODELS = {"scenario": _scenario, "compare": _compare, "sweep": _sweep}


def detect(data: dict) -> str:
    """``sweep`` if it has ``axes`` or ``base``; ``compare`` if ``controllers``,
    ``variants``, ``gains`` or ``scenario``; otherwise ``scenario``."""
    if not isinstance(data, dict):
        return "scenario"
    if "axes" in data or "base" in data:
        return "sweep"
    if any(k in data for k in ("controllers", "variants", "gains", "scenario")):
        return "compare"
    return "scenario"


def validate_any(doc) -> str:
    """Validate a parsed document as whatever format it is; return the format name."""
    from . import yamlio

    kind = detect(doc.data)
    cfg = yamlio.validate(doc, MODELS[kind]())
    if kind == "compare":
        from .compare import scenarios
        scenarios(cfg, doc.path)
    elif kind == "sweep":
        from .sweep import expand
        expand(cfg, doc.path)
    return kind
