"""Small helpers shared by the tests (building scenarios in code)."""
from pathlib import Path

import numpy as np

from wmrctl.experiments import simulate as run
from wmrctl.scenario.schema import Scenario


def scenario(**data) -> Scenario:
    """A validated scenario; short runs get a steady-state window in their second half."""
    dur = data.get("simulation", {}).get("duration", 20.0)
    if dur <= 5.0:
        data.setdefault("metrics", {}).setdefault("steady_state_start", dur / 2)
    return Scenario.model_validate(data)


def simulate(sc: Scenario):
    r = run.run_scenarios([sc])[0]
    run.measure([r])
    return r


def err(ts, sig, ref):
    return np.asarray(ts[sig]) - np.asarray(ts[ref])


EXAMPLE = Path(__file__).resolve().parent.parent / "configs" / "example.yaml"


def short_example(path: Path, duration: float = 6) -> Path:
    """``configs/example.yaml`` without its expectations, cut to ``duration`` seconds,
    written to ``path`` (a run that draws every figure of a simulate folder, quickly)."""
    path.write_text(EXAMPLE.read_text().split("\nexpect:")[0].replace("duration: 20", f"duration: {duration:g}"))
    return path
