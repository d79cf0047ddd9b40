"""Field-by-field reference of the config formats, generated from the schema.

The page ``docs/config-reference.md`` is this module's output and nothing else; a test
(``tests/test_docs.py``) fails when the shipped page differs from :func:`markdown`, so the
reference cannot drift from the schema.

    python -m wmrctl.scenario.fieldref                                    # print the page
    python -m wmrctl.scenario.fieldref --write docs/config-reference.md   # rewrite it
    python -m wmrctl.scenario.fieldref --check docs/config-reference.md   # exit 1 if stale
"""
from __future__ import annotations

import re
import typing

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

PAGE = "docs/config-reference.md"
COMMAND = f"python -m wmrctl.scenario.fieldref --write {PAGE}"

INTRO = f"""\
# Config reference

<!-- Generated from the schema by `{COMMAND}`; do not edit by hand. -->

Generated from the schema (`wmrctl/scenario/`) by `{COMMAND}`;
`tests/test_docs.py` fails when this page is out of date.

A scenario file is a YAML mapping. Unknown keys, wrong types, NaN or infinite numbers and
meaningless values are errors naming the file, the line and the field path (exit code 2,
nothing is run). Paths inside a config resolve relative to the config file. YAML is read
with a safe loader only. [`configs/example.yaml`](../configs/example.yaml) shows every
section of a scenario; [`configs/paper/`](../configs/paper/) has the paper's cases,
[`configs/sweeps/`](../configs/sweeps/) the shipped sweeps. Compare and sweep files are
described at the end of this page (see also [sweeps.md](sweeps.md) and
[checks.md](checks.md) for the `expect:` block).

`--set` (in `simulate`, `compare`, `reproduce`, and for the base scenario in `sweep`) takes a dotted
path into the scenario, `controller.k1=8` or `disturbances.0.Fc=3`; the value is read as
YAML. An error in an overridden field is named `--set KEY`, not by a line of the file. In
`compare` a key of the compare file (`scenario.plant.M`, `gains.dsc.k1`, `controllers`,
`variants`) is refused with what to write instead, and so is a field that a variant's
`set:` sets itself (the variant's value would win), in `compare` and in `reproduce` (5.2's
variants set `plant.k_scale` and `plant.c_scale`). `wmrctl validate FILE...` checks files
without running them.

Editors that speak the YAML language server get completion and checking with a first line
`# yaml-language-server: $schema=./scenario.schema.json`, after
`wmrctl schema scenario > scenario.schema.json` (also `compare`, `sweep`).
"""


def _type(tp) -> str:
    origin = typing.get_origin(tp)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return tp.__name__
    if origin is typing.Literal:
        return " \\| ".join(repr(a) for a in typing.get_args(tp)).replace("'", "`")
    if origin is typing.Annotated:
        return _type(typing.get_args(tp)[0])
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        return " or ".join(_type(a) for a in args)
    if origin in (list, dict):
        return f"{origin.__name__}[{', '.join(_type(a) for a in typing.get_args(tp))}]"
    if origin is tuple:  # YAML has no tuple: a list of that many items
        return f"[{', '.join(_type(a) for a in typing.get_args(tp))}]"
    return getattr(tp, "__name__", str(tp))


def _default(f, model=None, name=None) -> str:
    from .plant import PRESETS, Plant

    if model is Plant and f.default is None and name in PRESETS["lab-10kg"]:
        return "from `preset`"
    if f.default_factory is not None:
        try:
            v = f.default_factory()
        except TypeError:
            return "(see section)"
        if isinstance(v, BaseModel):
            return "(see section)"
        return f"`{v!r}`"
    if f.default is PydanticUndefined:
        return "required"
    if isinstance(f.default, tuple):  # as YAML writes it
        return f"`{list(f.default)!r}`"
    return f"`{f.default!r}`"


def _section(model: type[BaseModel], title: str) -> list[str]:
    lead = " ".join((model.__doc__ or "").strip().split("\n\n")[0].split())  # the first paragraph, not its first line
    out = [f"### `{title}` ({model.__name__})", "", lead, "",
           "| field | type | default | meaning |", "|---|---|---|---|"]
    for name, f in model.model_fields.items():
        desc = (f.description or "").replace("|", "\\|")
        out.append(f"| `{name}` | {_type(f.annotation)} | {_default(f, model, name)} | {desc} |")
    return out + [""]


def markdown() -> str:
    from . import schema as C
    from .compare import CompareConfig, Variant

    sections = [
        (C.Scenario, "top level"), (C.Plant, "plant"), (C.Motor, "plant.motor"),
        (C.InitialState, "initial_state"), (C.References, "references"),
        (C.ConstantRef, "references.*: constant"), (C.StepRef, "references.*: step"),
        (C.RampRef, "references.*: ramp"), (C.SineRef, "references.*: sine"),
        (C.Friction, "disturbances[]: friction"), (C.StepDist, "disturbances[]: step"),
        (C.SineDist, "disturbances[]: sine"),
        (C.DSC, "controller: dsc"), (C.DSCObs, "controller: dsc-obs (adds observer)"),
        (C.NNDSC, "controller: nndsc"), (C.NNDSCObs, "controller: nndsc-obs (adds observer)"),
        (C.Rbf, "controller.rbf"), (C.KProjection, "controller.k_projection"),
        (C.Observer, "controller.observer"), (C.Actuator, "actuator"), (C.WheelLimit, "actuator.right / actuator.left"),
        (C.Sensors, "sensors"), (C.Noise, "sensors.noise"), (C.Encoders, "sensors.encoders"),
        (C.Simulation, "simulation"), (C.Output, "output"),
        (C.Metrics, "metrics"), (C.Expect, "expect"), (CompareConfig, "compare file"), (Variant, "compare variants[]"),
    ]
    try:
        from .sweep import Axes, Dist, RandomAxes, SweepConfig

        sections += [(SweepConfig, "sweep file"), (Axes, "sweep axes"),
                     (RandomAxes, "sweep axes.random"), (Dist, "sweep axes.random.params.*")]
        from . import search as S

        sections += [(S.TuneConfig, "tune file"), (S.FalsifyConfig, "falsify file"), (S.Member, "scenarios[] (tune, falsify)"),
                     (S.Bound, "params.* (tune, falsify)"), (S.Objective, "objective (tune)"), (S.Target, "objective.targets[]"),
                     (S.Requirement, "constraints (tune), requirement (falsify)"), (S.MetricBound, "bounds[]"),
                     (S.Search, "search (tune, falsify)")]
    except ImportError:
        pass
    lines = [INTRO, "## Fields", ""]
    for model, title in sections:
        lines += _section(model, title)
    return "\n".join(lines + _presets())


def _presets() -> list[str]:
    """The values each ``plant.preset`` fills in, read from :data:`PRESETS`."""
    from .plant import DEFAULT_PRESET, PRESETS, Plant

    names = list(PRESETS)
    out = ["## Plant presets", "",
           "The paper gives no physical values; `plant.preset` fills every value of `plant` "
           "not given next to it. Where each set comes from: [controllers.md](controllers.md).", "",
           "| value | " + " | ".join(f"`{n}`" + (" (default)" if n == DEFAULT_PRESET else "") for n in names) + " |",
           "|---|" + "---|" * len(names)]
    for key in PRESETS[names[0]]:
        unit = re.search(r"\(([^()]*)\)", Plant.model_fields[key].description or "")
        label = f"{key} ({unit.group(1)})" if unit else key
        out.append(f"| {label} | " + " | ".join(f"{PRESETS[n][key]:g}" for n in names) + " |")
    return out + [""]


def write(path) -> bool:
    """Rewrite ``path`` with :func:`markdown` (atomically); return whether it changed."""
    from pathlib import Path

    from .._fs import write_text

    p = Path(path)
    new = markdown()
    if p.exists() and p.read_text(encoding="utf-8") == new:
        return False
    write_text(p, new)
    return True


def is_current(path) -> bool:
    """Whether ``path`` holds exactly what :func:`markdown` generates now."""
    from pathlib import Path

    p = Path(path)
    return p.exists() and p.read_text(encoding="utf-8") == markdown()


if __name__ == "__main__":
    import sys

    if len(sys.argv) == 3 and sys.argv[1] == "--write":
        print("updated" if write(sys.argv[2]) else "up to date")
    elif len(sys.argv) == 3 and sys.argv[1] == "--check":
        ok = is_current(sys.argv[2])
        print("up to date" if ok else f"stale: run {COMMAND}")
        sys.exit(0 if ok else 1)
    elif len(sys.argv) == 1:
        sys.stdout.write(markdown())
    else:
        sys.exit("usage: python -m wmrctl.scenario.fieldref [--write PATH | --check PATH]")
