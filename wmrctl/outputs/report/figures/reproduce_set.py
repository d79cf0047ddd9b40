r"""The figures of ``wmrctl reproduce``: the paper's Figures 4-10, each from the
experiment it belongs to, with the paper's reported values drawn in.

``done`` maps an experiment name to ``(cfg, scenarios, labels, runs)``; ``claims`` are
objects with ``experiment``, ``run``, ``metric``, ``paper``, ``unit`` (the paper's
numbers).  Fig. 8's x1 baseline is 5.1's NNDSC run: same plant preset, references, gains
and time grid, with the nominal k and c; the k_hat figure of 5.2 carries it too, in the
same colour and line style.
"""
from __future__ import annotations

from pathlib import Path

from .sets import baseline_label, slots, standard, variants, variants_k_hat
from .style import CONTROLLER_COLOURS

EXPERIMENT_TITLE = {"5.1-tracking": "paper 5.1 tracking", "5.2-robustness": "paper 5.2 robustness",
                    "5.3-friction": "paper 5.3 friction"}


def _marks(claims, experiment, metric, kind):
    out = []
    for c in claims:
        if c.experiment == experiment and c.metric == metric:
            ctrl = c.run.split(" ")[0]
            sign = "\u00b1" if kind == "band" else ""
            out.append(dict(kind=kind, value=c.paper, run=c.run, colour=CONTROLLER_COLOURS.get(ctrl, "0.4"),
                            label=f"paper {c.run}: {sign}{c.paper:g} {c.unit}"))
    return out


def jobs(done: dict, folder: Path, claims, subtitle: str = "") -> list:
    """All figures of the reproduction, in the paper's order."""
    folder = Path(folder)
    out = []
    if "5.1-tracking" in done:
        runs = done["5.1-tracking"][3]
        paper = {"6": _marks(claims, "5.1-tracking", "settling_time_v", "vline"),
                 "7": _marks(claims, "5.1-tracking", "ss_max_abs_error_phi", "band")}
        out += standard(runs, folder / "5.1-tracking", EXPERIMENT_TITLE["5.1-tracking"], subtitle, paper)
    if "5.2-robustness" in done:
        runs = done["5.2-robustness"][3]
        base = None
        if "5.1-tracking" in done:
            base = next((r for r in done["5.1-tracking"][3] if r.label == "nndsc"), None)
        marks = [dict(m, shade=False) for m in _marks(claims, "5.2-robustness", "ss_max_abs_error_v", "band")]
        pairs = ([] if base is None else [(baseline_label(base.scenario.controller.type), base)])
        slot_of = slots(pairs + [(r.label, r) for r in runs])     # Fig. 8 and k_hat colour each variant alike
        out += variants(runs, folder / "5.2-robustness", EXPERIMENT_TITLE["5.2-robustness"], subtitle, marks, base,
                        slot_of=slot_of)
        out += variants_k_hat(runs, folder / "5.2-robustness", EXPERIMENT_TITLE["5.2-robustness"], subtitle, base,
                              slot_of=slot_of)       # with the x1 baseline, as Fig. 8
    if "5.3-friction" in done:
        runs = done["5.3-friction"][3]
        paper = {"10": _marks(claims, "5.3-friction", "ss_max_abs_error_phi", "band")}
        out += [j for j in standard(runs, folder / "5.3-friction", EXPERIMENT_TITLE["5.3-friction"], subtitle, paper)
                if j.paper_fig in ("9", "10") or j.kind in ("k_hat", "inputs")]
    return out
