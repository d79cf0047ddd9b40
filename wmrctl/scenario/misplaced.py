"""A ``--set`` key that names a key of the command's own file format instead of a field of
what ``--set`` sets there: what ``--set`` does in that command, and what to use instead.

``--set`` sets a field of the scenario in ``simulate``; of the base scenario in ``sweep``
(``plant.M=3``, not ``base.plant.M=3``; axes come with ``--axis``); of the base scenario,
or a controller's gain, in ``compare``; a key of the search file in ``tune`` and
``falsify`` (``base.plant.M=3``).  Each function returns the message of a misplaced key,
or None; the key and value are the option's, as given.
"""
from __future__ import annotations

# keys of a sweep, compare or search file that are not fields of a scenario (name,
# description and expect are both)
SWEEP_KEYS = ("base", "axes", "plot_metrics")
COMPARE_KEYS = ("scenario", "controllers", "gains", "variants", "figures")


def _split(assignment: str) -> tuple[str, str, list[str]]:
    key, _, raw = assignment.partition("=")
    key = key.strip()
    return key, raw.strip(), key.split(".")


def sweep(assignment: str) -> str | None:
    """``--set axes.grid.K=V``, ``--set base.K=V``, ``--set plot_metrics=...`` in a sweep."""
    key, raw, parts = _split(assignment)
    head = parts[0]
    if key == "name":
        return unused_name(key, "job", "sweep")
    if head not in SWEEP_KEYS:
        return None
    does = f"--set {key}: --set sets a field of the base scenario"
    if head == "base":
        return f"{does}, so its key starts inside the base: write --set {'.'.join(parts[1:]) or 'KEY'}={raw or 'VALUE'}"
    if head == "axes":
        if len(parts) >= 3 and parts[1] in ("grid", "zip"):
            return f"{does}, and axes is not one: replace or add an axis with --axis {'.'.join(parts[2:])}={raw or 'VALUES'}"
        if len(parts) >= 2 and parts[1] == "random":
            return (f"{does}, and axes is not one: random axes are changed in the sweep file "
                    "(--axis KEY=VALUES replaces or adds a grid or zip axis)")
        return f"{does}, and axes is not one: give an axis with --axis KEY=VALUES"
    return f"{does}, and {head} is not one (it is a key of the sweep file): change it in the file"


def compare(assignment: str) -> str | None:
    """``--set scenario.K=V``, ``gains.T.K=V``, ``controllers=...``, ``variants...``, ``figures=...``."""
    key, raw, parts = _split(assignment)
    head, rest = parts[0], ".".join(parts[1:])
    if head not in COMPARE_KEYS:
        return None
    does = f"--set {key}: --set sets a field of the compared scenario (plant.M=3) or a gain (controller.k1=8, nndsc.k1=8)"
    if head == "scenario":
        return f"{does}, so its key starts inside the scenario: write --set {rest or 'KEY'}={raw or 'VALUE'}"
    if head == "gains":
        if len(parts) >= 3:
            return f"{does}: write --set {rest}={raw or 'VALUE'}"
        return f"{does}: give one gain of one controller, e.g. --set nndsc.k1=8"
    if head == "controllers":
        return f"{does}; the controllers are chosen by name: wmrctl compare dsc nndsc --config FILE"
    if head == "variants":
        return f"{does}, for every variant; a variant's own set: is changed in the compare file"
    return f"{does}; {head} is a key of the compare file: change it in the file"


def search(assignment: str, kind: str, file_keys, scenario_keys) -> str | None:
    """A scenario field at the top of a ``tune`` or ``falsify`` file's ``--set``
    (``plant.M=3``): the key goes under ``base.``."""
    key, raw, parts = _split(assignment)
    if parts[0] in file_keys or parts[0] not in scenario_keys or parts[0] == "expect":   # expect: refused as such
        return None
    return (f"--set {key}: --set in {kind} sets a key of the {kind} file; {parts[0]} is a field of its base scenario: "
            f"write --set base.{key}={raw or 'VALUE'}")


def variant_wins(option: str, path: str, variants, of: str = "compare", value=None) -> str | None:
    """A ``--set`` of the base scenario's ``path`` that a variant of a compare (or a member
    of a search's ``scenarios``) sets itself (the key or a section holding it): its
    ``set:`` wins, so the option would be dropped there without a word; or a ``value``
    that is not a section where a variant sets a field inside ``path``."""
    what, file = ("variant", "compare file") if of == "compare" else ("member of scenarios", f"{of} file")
    for v in variants:
        hit = next((k for k in v.set if path == k or path.startswith(k + ".")), None)
        if hit is not None:
            return (f"{option}: {what} {v.label!r} sets {hit} itself, and its set: wins over --set (which sets the base "
                    f"scenario of every {what.split()[0]}); change it in the {file}")
        inside = next((k for k in v.set if k.startswith(path + ".")), None)
        if inside is not None and not isinstance(value, dict):  # the variant's key could not be set in a value
            return (f"{option}: {what} {v.label!r} sets {inside}, inside {path}, so {path} must stay a section: "
                    f"give a mapping or one of its fields")
        given = next((k for k in v.set if k.startswith(path + ".") and _holds(value, k[len(path) + 1:])), None)
        if given is not None:                                   # a mapping that gives the variant's key
            return (f"{option}: {what} {v.label!r} sets {given} itself, and its set: wins over the "
                    f"{given[len(path) + 1:]} this --set gives; change it in the {file}")
    return None


def _holds(value, dotted: str) -> bool:
    """Whether the mapping ``value`` gives the dotted key (``{k_scale: 2}`` gives ``k_scale``)."""
    for part in dotted.split("."):
        if not isinstance(value, dict) or part not in value:
            return False
        value = value[part]
    return True


def axis_wins(option: str, path: str, axes: list[str], random: list[str] = ()) -> str | None:
    """A sweep's ``--set`` of a field that an axis (grid, zip; or ``random``) sets in every
    job (the key or a section holding it): the option would be dropped without a word."""
    hit = next((k for k in [*axes, *random] if path == k or path.startswith(k + ".")), None)
    if hit is None:
        return None
    how = (f"change the axis with --axis {hit}=VALUES" if hit not in random
           else "change its distribution in the sweep file (axes.random.params)")
    return f"{option}: the axis {hit} sets it in every job, so this --set would never be used; {how}, or leave out the --set"


def unused_name(key: str, what: str, kind: str) -> str:
    """``--set name=...`` of a sweep's base (``--set base.name=...`` of a search): every
    job (member) is named after the file, so the value would never be used."""
    return (f"--set {key}: every {what} is named after the {kind} (its name, then the {what}), so the base's name is never "
            f"used; the {kind}'s name (and its results folder's) is changed in the {kind} file")


def type_axis(key: str, raw: str, own: str, missed: list[str]) -> str:
    """A sweep's ``--set controller.FIELD`` that an axis ``controller.type`` keeps from
    the jobs of other types (they start from their own gains)."""
    return (f"--set {key}: the axis controller.type starts {', '.join(missed)} from {'its' if len(missed) == 1 else 'their'} "
            f"own gains (only jobs of the base's type, {own}, keep its controller block), so this --set would reach the "
            f"{own} jobs only; to set it in every job give a one-value axis: --axis {key}=[{raw or 'VALUE'}]")
