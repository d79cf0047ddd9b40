"""Which format a parsed config document is, from its top-level keys alone."""
from __future__ import annotations


def detect(data: dict) -> str:
    """``tune`` or ``falsify`` if its ``kind`` says so; ``sweep`` if it has ``axes`` or ``base``; ``compare`` if ``controllers``,
    ``variants``, ``gains`` or ``scenario``; otherwise ``scenario``."""
    if not isinstance(data, dict):
        return "scenario"
    if data.get("kind") in ("tune", "falsify"):
        return data["kind"]
    if "axes" in data or "base" in data:
        return "sweep"
    if any(k in data for k in ("controllers", "variants", "gains", "scenario")):
        return "compare"
    return "scenario"


# the top-level keys that make a document of each kind (see :func:`detect`)
KEYS = {"sweep": ("axes", "base"), "compare": ("controllers", "variants", "gains", "scenario"), "tune": ("kind",), "falsify": ("kind",)}
COMMANDS = {"scenario": "wmrctl simulate", "compare": "wmrctl compare --config", "sweep": "wmrctl sweep", "tune": "wmrctl tune",
            "falsify": "wmrctl falsify"}


def evidence(data: dict, kind: str):
    """The first top-level key of ``data`` that makes it a ``kind`` document."""
    return next((k for k in data if k in KEYS.get(kind, ())), None) if isinstance(data, dict) else None
