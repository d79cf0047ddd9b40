"""The controller interface and its registry: every registered controller runs through the
same engine, its states appear in the time series by name, and the commands that run
scenarios take every id."""
import csv
import math

import numpy as np
import pytest

from helpers import scenario, simulate
from wmrctl.cli import app
from wmrctl.engine import pack, rk4
from wmrctl.outputs.analysis.outcomes import has_k_hat
from wmrctl.physics import slots
from wmrctl.physics.controllers import nndsc
from wmrctl.scenario.controllers import REGISTRY, spec_of

BUILT_INS = ("dsc", "dsc-obs", "nndsc", "nndsc-obs", "pid", "smc", "backstepping")


def test_every_built_in_is_registered_with_its_own_model():
    assert tuple(REGISTRY) == BUILT_INS
    for cid, spec in REGISTRY.items():
        assert spec.model.model_fields["type"].default == cid
        sc = scenario(controller={"type": cid})
        names = set(spec.states(sc.controller, sc))
        assert not names & set(slots.PLANT_SIGNALS), cid


def test_a_law_and_its_observer_variant_share_one_kernel_and_others_do_not():
    codes = {cid: spec_of(cid).code for cid in BUILT_INS}
    assert codes["dsc"] == codes["dsc-obs"] and codes["nndsc"] == codes["nndsc-obs"]
    assert len(set(codes.values())) == 5
    assert rk4.kernel("pid", False) is rk4.kernel(codes["pid"], False)
    assert rk4.kernel("pid", True) is not rk4.kernel("pid", False)


def test_nndsc_bounds_slots_are_its_own_parameters():
    sc = scenario(controller={"type": "nndsc"})
    p = pack.params(sc)
    assert p[slots.P_S + nndsc.P_K_MIN] == p[slots.P_K_MIN] == sc.k_bounds[0]
    assert p[slots.P_S + nndsc.P_K_MAX] == p[slots.P_K_MAX] == sc.k_bounds[1]


def test_pid_integrators_are_in_the_time_series_by_name_and_integrate_the_errors():
    """i_v and i_phi are the integrals of e_v = v_d - v and e_phi = phi_d - phi while no
    wheel is at the limit (back-calculation adds nothing then): the recorded columns
    match the trapezoidal integral of the recorded errors to the trapezoid's error."""
    sc = scenario(controller={"type": "pid"}, simulation={"duration": 2.0},
                  output={"sample_interval": 0.001})
    ts = simulate(sc).ts
    assert pack.columns(sc)[-3:] == ("i_v", "i_phi", "d_phi")
    assert np.nanmax(np.abs(ts["u_r"])) < 12.0 and np.nanmax(np.abs(ts["u_l"])) < 12.0
    t = ts["t"]
    for col, ref, sig in (("i_v", "v_ref", "v"), ("i_phi", "phi_ref", "phi")):
        e = ts[ref] - ts[sig]
        integral = np.concatenate([[0.0], np.cumsum(0.5 * (e[1:] + e[:-1]) * np.diff(t))])
        scale = np.max(np.abs(ts[col]))
        assert scale > 1e-3
        assert np.max(np.abs(ts[col] - integral)) < 1e-4 * scale, col
    # the controllers without such states have no such columns
    assert pack.columns(scenario(controller={"type": "dsc"})) == slots.OUT_COLUMNS


def test_pid_integrator_in_the_robot_loop_is_a_forward_euler_sum_at_the_controller_rate():
    """Sampled-data control (D1): i_v(k+1) = i_v(k) + T e_v(k) at the controller instants,
    held in between."""
    sc = scenario(controller={"type": "pid", "rate_hz": 100}, simulation={"duration": 1.0},
                  output={"sample_interval": 0.01})
    ts = simulate(sc).ts
    e = ts["v_ref"] - ts["v"]
    i_v = ts["i_v"]
    assert np.allclose(np.diff(i_v), 0.01 * e[:-1], rtol=0, atol=1e-12)


def test_adaptation_collapse_applies_only_to_controllers_with_a_k_hat():
    assert [cid for cid in BUILT_INS if has_k_hat(scenario(controller={"type": cid}))] == ["nndsc", "nndsc-obs"]
    ts = simulate(scenario(controller={"type": "smc"}, simulation={"duration": 2.0})).ts
    assert np.all(np.isnan(ts["k_hat"])) and np.all(np.isnan(ts["alpha_f"]))


@pytest.mark.parametrize("config", [None, "configs/paper/5.3-friction.yaml"])
def test_compare_runs_the_paper_controllers_beside_the_baselines(runner, tmp_path, config):
    ids = ["dsc", "nndsc", "nndsc-obs", "pid", "smc", "backstepping"]
    args = ["compare", *ids, "--figures", "all", "-o", str(tmp_path), "--set", "simulation.duration=6",
            "--set", "metrics.steady_state_start=3"] + (["-c", config] if config else [])
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    (folder,) = tmp_path.iterdir()
    with open(folder / "metrics.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["controller"] for r in rows] == ids
    assert all(r["outcome"] == "ok" for r in rows)
    html = (folder / "report.html").read_text()
    figures = sorted(folder.glob("*.png"))
    assert {"fig4_velocity.png", "fig5_heading.png", "inputs.png"} <= {f.name for f in figures}
    assert all(f.stem in html for f in figures)
    for cid in ids:
        assert (folder / f"timeseries-{cid}.csv").is_file()


def test_sweep_takes_a_baseline_parameter_as_axis(runner, tmp_path):
    cfg = tmp_path / "pid.yaml"
    cfg.write_text("controller: {type: pid}\nsimulation: {duration: 6}\nmetrics: {steady_state_start: 3}\n")
    res = runner.invoke(app, ["sweep", str(cfg), "--axis", "controller.kp_v=[5,10]", "-o", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    (folder,) = (tmp_path / "r").iterdir()
    with open(folder / "summary.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["controller.kp_v"]) for r in rows] == [5.0, 10.0]
    # a stiffer velocity PI settles faster
    t5, t10 = (float(r["settling_time_v"]) for r in rows)
    assert not math.isnan(t5) and t10 < t5
