"""Checks before a run (scenario/prerun.py): the loop rates through the true drive gain.

The laws invert the drive gain they believe in (the nominal k for DSC, k_hat for NNDSC),
so a plant whose true k is ``k_scale`` times the nominal one runs the velocity and
heading-rate loops ``kappa`` times faster.  A step-size warning that ignored it let
``plant.k_scale: 100`` diverge at 0.009 s without a word.
"""
from __future__ import annotations

import numpy as np
import pytest
from helpers import scenario
from typer.testing import CliRunner

from wmrctl.cli.app import app
from wmrctl.engine.runner import run_scenarios
from wmrctl.experiments.simulate import measure
from wmrctl.physics.coefficients import coefficients
from wmrctl.scenario import prerun

# |1 + z + z^2/2 + z^3/6 + z^4/24| = 1 at z = -2.78529...: classical RK4's real-axis limit
RK4_LIMIT = 2.785293563405282


def test_the_rk4_limit_is_where_its_amplification_reaches_one():
    z = -RK4_LIMIT
    assert abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) == pytest.approx(1.0, abs=1e-12)
    assert prerun.RK4_REAL_AXIS_LIMIT == pytest.approx(RK4_LIMIT, abs=1e-3)


@pytest.mark.parametrize("k_scale", [0.5, 1.0, 2.0, 100.0])
def test_dsc_loop_gain_is_the_true_k_over_the_nominal(k_scale):
    assert prerun.loop_gain(scenario(controller={"type": "dsc"}, plant={"k_scale": k_scale})) == pytest.approx(k_scale, rel=1e-12)


@pytest.mark.parametrize("k_hat0, eps, projection", [(None, 0.01, False), (0.5, 0.01, False), (3.0, 1.0, False),
                                                     (3.0, 0.01, True)])
def test_nndsc_loop_gain_is_k_true_times_its_inverse_gain_at_the_start(k_hat0, eps, projection):
    ct = {"type": "nndsc", "eps": eps, "k_hat0": k_hat0,
          "k_projection": {"enabled": projection, "k_min": 0.1, "k_max": 2.5}}
    sc = scenario(controller=ct, plant={"k_scale": 3.0})
    k0 = sc.plant.k_nominal if k_hat0 is None else k_hat0
    if projection:
        k0 = min(max(k0, 0.1), 2.5)          # (P2): the state starts inside [k_min, k_max]
    k_true = 3.0 * sc.plant.k_nominal
    assert prerun.loop_gain(sc) == pytest.approx(k_true * k0 / (k0 * k0 + eps), rel=1e-12)


def _critical_k_scale(sc) -> float:
    """DSC's heading-rate loop lambda3 = kappa (k3 + a2 c) - a2 c (c_scale = 1, kappa =
    k_scale) times dt reaches RK4's limit at this k_scale."""
    pl = sc.plant
    a2c = coefficients(pl.M, pl.r, pl.Iw, pl.Iv, pl.L).a2 * pl.c
    return (RK4_LIMIT / sc.simulation.dt + a2c) / (sc.controller.k3 + a2c)


@pytest.mark.parametrize("side", [0.97, 1.03])
def test_the_predicted_rk4_limit_separates_runs_that_diverge_from_runs_that_do_not(side):
    """3 % below the k_scale where lambda3 dt reaches RK4's limit the run stays finite; 3 %
    above it, it diverges, and only there does the warning say it will.  The margin: the
    one-loop rate leaves out the loop's coupling to the filter (29) and the heading loop,
    which moves the engine's limit (between k_scale 238.5 and 239, by bisection) 1.3 %
    above the predicted 235.7; at +-3 % RK4's amplification per step is about 0.88 and
    1.13, so 6,000 steps separate the two cases by many orders of magnitude."""
    base = scenario(controller={"type": "dsc"}, simulation={"duration": 6.0})
    ks = side * _critical_k_scale(base)
    assert 200 < ks < 260                      # the paper's DSC gains on lab-10kg: about 232
    sc = scenario(controller={"type": "dsc"}, plant={"k_scale": ks}, simulation={"duration": 6.0})
    (warning,) = prerun.step_warnings(sc)
    assert "plant.k_scale" in warning and "controller.k3" in warning
    run = run_scenarios([sc])[0]
    measure([run])                             # the outcome
    if side > 1:
        assert run.outcome == "diverged" and "will diverge" in warning
    else:
        assert run.outcome != "diverged" and np.isfinite(run.ts["phi"]).all() and "will diverge" not in warning


def test_nominal_plant_rates_are_the_gains():
    """k_scale = c_scale = 1: DSC cancels the plant's term exactly, lambda1 = k1, lambda3 = k3."""
    sc = scenario(controller={"type": "dsc", "k1": 7.0, "k3": 9.0})
    r = prerun.rates(sc)
    assert r["controller.k1 (velocity loop)"] == pytest.approx(7.0, rel=1e-12)
    assert r["controller.k3 (heading-rate loop)"] == pytest.approx(9.0, rel=1e-12)


def test_a_k_scale_of_100_is_warned_on_the_command_line(tmp_path):
    """The case that diverged without a word: the paper's NNDSC-obs on a plant whose k is
    100 times the nominal (200 % written as 200 %, not 2)."""
    cfg = tmp_path / "s.yaml"
    cfg.write_text("name: s\ncontroller: {type: nndsc-obs}\nplant: {k_scale: 100}\nsimulation: {duration: 6}\n")
    res = CliRunner().invoke(app, ["simulate", str(cfg), "-o", str(tmp_path / "r"), "--no-plots"])
    out = " ".join(res.output.split())
    assert "simulation.dt = 0.001 s is large" in out and "plant.k_scale = 100" in out
    assert "200 % is plant.k_scale: 2" in out
    pl = scenario().plant
    a1c = coefficients(pl.M, pl.r, pl.Iw, pl.Iv, pl.L).a1 * pl.c
    kappa = 100 * pl.k_nominal * pl.k_nominal / (pl.k_nominal**2 + 0.01)   # k_true k_hat0 / (k_hat0^2 + eps)
    lam = kappa * 20.0 - a1c                           # NNDSC's velocity loop: kappa k1 - a1 c_true
    assert f"= {lam:g} 1/s; keep dt below {0.5 / lam:.3g} s" in out


@pytest.mark.parametrize("field, value, warned", [("k_scale", 9.99, False), ("k_scale", 10.0, True),
                                                  ("c_scale", 25.0, True), ("c_scale", 3.0, False)])
def test_a_scale_that_reads_like_per_cent_is_warned(field, value, warned):
    w = prerun.scale_warnings(scenario(plant={field: value}))
    assert bool(w) == warned
    if warned:
        assert f"plant.{field} = {value:g}" in w[0] and f"plant.{field}: 2" in w[0]


def test_a_loop_gain_made_by_k_hat0_and_eps_names_them():
    """k_hat(0) = 0.05 with eps = 1e-4 makes NNDSC's loop gain 2 x 0.05 / (0.0025 + 0.0001)
    = 38.5 on a nominal plant: the warning must say where the 770 1/s comes from."""
    ct = {"type": "nndsc", "k_hat0": 0.05, "eps": 1e-4, "k_projection": {"enabled": False}}
    sc = scenario(controller=ct, simulation={"duration": 6.0})
    kappa = sc.plant.k_nominal * 0.05 / (0.05**2 + 1e-4)
    assert prerun.loop_gain(sc) == pytest.approx(kappa, rel=1e-12)
    (w,) = prerun.step_warnings(sc)
    assert f"= {kappa:.3g}" in w and "controller.k_hat0" in w and "controller.eps" in w
