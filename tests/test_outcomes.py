"""Outcomes from constructed trajectories whose events happen at known times, and the
outcome of real runs whose fate the mathematics predicts."""
import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from wmrctl.cli import app
from wmrctl.outputs.analysis import outcomes as oc

DT = 0.01
LIMITS = dict(steady_state_start=5.0, tracking_bound_v=0.5, tracking_bound_phi=0.5, k_hat_collapse_fraction=0.01,
              k_nominal=2.0, adaptive=True, divergence_limit=1e6)


def trajectory(duration=20.0, e_v=None, e_phi=None, k_hat=None):
    """A perfect tracker (v = v_d = 1, phi = phi_d = sin t, k_hat = k) with the given
    errors and k_hat written over it (callables of t)."""
    t = np.arange(int(round(duration / DT)) + 1) * DT
    ts = dict(t=t, v_ref=np.ones_like(t), phi_ref=np.sin(t), omega=np.cos(t), alpha_f=np.cos(t),
              k_hat=np.full_like(t, 2.0))
    ts["v"] = ts["v_ref"] + (e_v(t) if e_v else 0.0)
    ts["phi"] = ts["phi_ref"] + (e_phi(t) if e_phi else 0.0)
    if k_hat:
        ts["k_hat"] = k_hat(t)
    return ts


def first_sample_after(t_event):
    """The first sample time strictly after ``t_event`` on the DT grid."""
    return (math.floor(t_event / DT + 1e-9) + 1) * DT


def test_a_perfect_tracker_is_ok_with_no_event():
    v = oc.classify(trajectory(), **LIMITS)
    assert v.outcome == "ok" and v.ok and math.isnan(v.t) and v.reason == ""
    assert all(math.isnan(x) for x in v.events.values())


@pytest.mark.parametrize("signal, bound", [("v", 0.5), ("phi", 0.5), ("phi", 0.2), ("v", 0.05)])
def test_error_growing_like_a_ramp_loses_tracking_when_it_crosses_the_bound(signal, bound):
    # e(t) = 0.1 (t - 8.003): |e| > bound first for t > 8.003 + 10 bound (between samples)
    ramp = lambda t: 0.1 * np.maximum(t - 8.003, 0.0)  # noqa: E731
    ts = trajectory(**{f"e_{signal}": ramp})
    v = oc.classify(ts, **{**LIMITS, f"tracking_bound_{signal}": bound})
    assert v.outcome == "lost_tracking"
    assert v.t == pytest.approx(first_sample_after(8.003 + 10 * bound), abs=1e-9)
    assert f"|e_{signal}|" in v.reason


@pytest.mark.parametrize("v_d, e, fraction, lost", [
    (0.15, -0.15, 0.5, True),    # a slow robot standing still: |e_v| = v_d > 0.5 v_d = 0.075 m/s
    (0.15, -0.07, 0.5, False),   # under half its speed
    (0.15, -0.15, 0.0, False),   # fraction 0: the absolute 0.5 m/s alone (the old rule)
    (1.0, -0.45, 0.5, False),    # the paper's v_d = 1 m/s: min(0.5, 0.5) = 0.5 m/s, as before
    (1.0, -0.55, 0.5, True),
    (2.0, -0.55, 0.5, True),     # fast: the absolute 0.5 m/s is the smaller bound
    (0.0, 0.3, 0.5, False),      # v_d = 0 (turning on the spot): the absolute bound alone
])
def test_velocity_bound_is_the_smaller_of_absolute_and_a_fraction_of_the_reference(v_d, e, fraction, lost):
    ts = trajectory(e_v=lambda t: np.where(t >= 10.0, e, 0.0))
    ts["v_ref"] = np.full_like(ts["t"], v_d)
    ts["v"] = ts["v_ref"] + np.where(ts["t"] >= 10.0, e, 0.0)
    v = oc.classify(ts, **LIMITS, tracking_bound_v_fraction=fraction)
    assert (v.outcome == "lost_tracking") is lost, v.reason
    if lost:
        assert v.t == pytest.approx(10.0) and f"> {min(0.5, fraction * v_d) or 0.5:.4g} m/s" in v.reason


def test_the_bounds_apply_only_after_the_settling_window():
    # a 2 m/s transient error before t = 5 s is allowed; 0.6 m/s at t = 5 s is not
    e = lambda t: np.where(t < 4.99, 2.0, 0.0) + np.where(np.abs(t - 6.0) < 1e-9, 0.6, 0.0)  # noqa: E731
    v = oc.classify(trajectory(e_v=e), **LIMITS)
    assert v.outcome == "lost_tracking" and v.t == pytest.approx(6.0)
    v = oc.classify(trajectory(e_v=lambda t: np.where(t < 4.99, 2.0, 0.0)), **LIMITS)
    assert v.outcome == "ok"


@pytest.mark.parametrize("windows, n, back", [
    ([(6.0, 8.0)], 1, 8.0),                      # one excursion, over by t = 8 s: back from the sample at 8 s
    ([(6.0, 8.0), (9.0, 9.5)], 2, 9.5),          # two: back after the second
    ([(6.0, 8.0), (15.0, 99.0)], 2, None),       # the second lasts to the end
])
def test_a_run_back_within_the_bounds_is_still_lost_tracking_and_says_when_it_came_back(windows, n, back):
    """e_phi = 0.8 rad on the open windows (a, b), 0 elsewhere; on the 0.01-s grid the
    last sample out of a window (a, b) is b - 0.01, so the run is back from b."""
    bump = lambda t: sum(np.where((t > a + 1e-9) & (t < b - 1e-9), 0.8, 0.0) for a, b in windows)  # noqa: E731
    v = oc.classify(trajectory(e_phi=bump), **LIMITS)
    assert v.outcome == "lost_tracking" and v.t == pytest.approx(6.01)
    assert "largest |e_phi| 0.8 rad at t = " in v.reason
    assert f"; {n} excursion{'s' if n > 1 else ''}, " in v.reason
    if back is None:
        assert v.reason.endswith("still out of the bounds at the end, t = 20 s)")
    else:
        assert v.reason.endswith(f"back within the bounds from t = {back:g} s to the end)")


def test_the_largest_error_is_named_with_its_time_for_each_quantity_out():
    """e_v = 0.1 (t - 8.003) grows to its largest at the last sample, 1.1997 m/s at 20 s;
    e_phi is out (0.7 rad) only on (12, 13)."""
    ts = trajectory(e_v=lambda t: 0.1 * np.maximum(t - 8.003, 0.0),
                    e_phi=lambda t: np.where((t > 12.0) & (t < 13.0), 0.7, 0.0))
    v = oc.classify(ts, **LIMITS)
    assert v.reason.startswith("|e_phi| = 0.7 > 0.5 rad at t = 12.01 s (")     # e_v crosses 0.5 only at 13.003
    assert "(largest |e_v| 1.2 m/s at t = 20 s, largest |e_phi| 0.7 rad at t = " in v.reason
    assert v.reason.endswith("still out of the bounds at the end, t = 20 s)")


def test_an_error_equal_to_the_bound_has_not_left_it():
    ts = trajectory()
    ts["phi_ref"][:] = 0.0
    ts["phi"][:] = 0.5  # |e_phi| = 0.5 exactly
    assert oc.classify(ts, **LIMITS).outcome == "ok"
    ts["phi"][-1] = np.nextafter(0.5, 1.0)
    assert oc.classify(ts, **LIMITS).t == pytest.approx(20.0)


def test_k_hat_decaying_like_the_printed_law_collapses_at_ln_100_over_eta3_m3():
    # (26) with S1 = 0: k_hat = k e^{-eta3 m3 t}; 1 % of k at t = ln(100) / 0.06 = 76.75 s
    rate = 1.2 * 0.05
    ts = trajectory(duration=90.0, k_hat=lambda t: 2.0 * np.exp(-rate * t))
    v = oc.classify(ts, **LIMITS)
    assert v.outcome == "adaptation_collapsed"
    assert v.t == pytest.approx(first_sample_after(math.log(100.0) / rate), abs=1e-9)
    # a fraction of 0.1: ln(10) / 0.06 = 38.38 s
    v = oc.classify(ts, **{**LIMITS, "k_hat_collapse_fraction": 0.1})
    assert v.t == pytest.approx(first_sample_after(math.log(10.0) / rate), abs=1e-9)


def test_k_hat_crossing_zero_is_a_collapse_even_with_fraction_zero():
    # k_hat = 2 - 0.25 t - 0.0005: zero at t = 7.998 s, negative from the sample at 8 s
    ts = trajectory(k_hat=lambda t: 2.0 - 0.25 * t - 0.0005)
    v = oc.classify(ts, **{**LIMITS, "k_hat_collapse_fraction": 0.0})
    assert v.outcome == "adaptation_collapsed" and v.t == pytest.approx(8.0)


def test_k_hat_is_ignored_for_controllers_without_one():
    ts = trajectory(k_hat=lambda t: np.full_like(t, np.nan))  # DSC writes no k_hat
    assert oc.classify(ts, **{**LIMITS, "adaptive": False}).outcome == "ok"
    ts = trajectory(k_hat=lambda t: np.zeros_like(t))
    assert oc.classify(ts, **{**LIMITS, "adaptive": False}).outcome == "ok"
    assert oc.classify(ts, **LIMITS).outcome == "adaptation_collapsed"


def test_a_nan_state_diverges_at_its_first_sample():
    ts = trajectory()
    ts["omega"][1234:] = np.nan
    v = oc.classify(ts, **LIMITS)
    assert v.outcome == "diverged" and v.t == pytest.approx(12.34)


def test_a_state_beyond_the_divergence_limit_diverges():
    ts = trajectory()
    ts["phi"][700:] = 2e6
    v = oc.classify(ts, **LIMITS)
    assert v.outcome == "diverged" and v.t == pytest.approx(7.0)


def test_the_engine_stop_time_is_the_divergence_time():
    ts = trajectory()
    ts["v"][1001:] = np.nan  # the engine fills the samples after the step that left the limit
    v = oc.classify(ts, **LIMITS, stopped_at=10.003)
    assert v.outcome == "diverged" and v.t == pytest.approx(10.003)


def test_precedence_diverged_then_collapsed_then_lost_tracking_and_every_event_reported():
    # collapse: k_hat = 2.001 - t/3 <= 0.02 for t >= 5.943; tracking lost at 7 s; NaN at 9 s
    ts = trajectory(e_v=lambda t: np.where(t >= 7.0 - 1e-9, 1.0, 0.0), k_hat=lambda t: 2.001 - t / 3.0)
    ts["v"][900:] = np.nan
    v = oc.classify(ts, **LIMITS)
    assert v.outcome == "diverged" and v.t == pytest.approx(9.0)
    assert v.events["adaptation_collapsed"] == pytest.approx(5.95)
    assert v.events["lost_tracking"] == pytest.approx(7.0)
    assert "also adaptation_collapsed" in v.reason and "also lost_tracking" in v.reason
    ts["v"][900:] = 1.0 + 1.0
    v = oc.classify(ts, **LIMITS)
    assert v.outcome == "adaptation_collapsed" and v.t == pytest.approx(5.95)
    v = oc.classify(ts, **{**LIMITS, "adaptive": False})
    assert v.outcome == "lost_tracking" and v.t == pytest.approx(7.0)


def test_schema_defaults_and_bounds():
    from wmrctl.scenario.schema import Metrics

    m = Metrics()
    assert (m.tracking_bound_v, m.tracking_bound_phi, m.k_hat_collapse_fraction) == (0.5, 0.5, 0.01)
    for bad in ({"tracking_bound_v": 0}, {"tracking_bound_phi": -1}, {"k_hat_collapse_fraction": 1.0},
                {"k_hat_collapse_fraction": -0.1}, {"tracking_bound_v": float("inf")}):
        with pytest.raises(ValueError):
            Metrics.model_validate(bad)


# --- real runs ------------------------------------------------------------------------


def test_80_s_printed_nndsc_collapses_and_then_loses_tracking():
    """k_hat ~ k e^{-0.06 t}: 1 % of k near ln(100)/0.06 = 77 s (70.02 s measured, the
    transient lowers k_hat early); the robot then stops and the heading error grows."""
    from helpers import scenario, simulate

    r = simulate(scenario(controller={"type": "nndsc", "k_projection": {"enabled": False}}, simulation={"duration": 80.0}))  # printed law
    assert r.outcome == "adaptation_collapsed"
    assert 60.0 < r.outcome_t < math.log(100.0) / 0.06
    assert r.ts["k_hat"][np.searchsorted(r.ts["t"], r.outcome_t)] <= 0.02
    assert "also lost_tracking" in r.reason


def test_printed_nndsc_on_pioneer_diverges_at_the_engine_stop_time():
    from helpers import scenario, simulate

    r = simulate(scenario(controller={"type": "nndsc", "k_projection": {"enabled": False}}, plant={"preset": "pioneer-3dx"},
                          disturbances=[{"type": "friction"}], simulation={"duration": 10.0}))
    assert r.stopped and r.outcome == "diverged" and r.outcome_t == r.t_end < 10.0


@pytest.mark.parametrize("ctrl", ["dsc", "nndsc", "nndsc-obs"])
def test_paper_nominal_20_s_runs_are_ok(ctrl):
    from helpers import scenario, simulate

    r = simulate(scenario(controller={"type": ctrl}, disturbances=[{"type": "friction"}]))
    assert r.outcome == "ok", r.reason


# --- the command line: outcomes in tables and files, one exit-code rule -------------------

ROOT = Path(__file__).resolve().parent.parent


def _folders(d):
    return sorted(p for p in Path(d).iterdir() if p.is_dir()) if Path(d).exists() else []


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_80_s_nominal_nndsc_is_not_ok_and_exits_1(tmp_path):
    """The issue's case, as a user runs it (subprocess: the real exit code)."""
    cmd = [sys.executable, "-m", "wmrctl", "simulate", str(ROOT / "configs/paper/nominal-nndsc.yaml"),
           "--set", "simulation.duration=80", "-o", str(tmp_path), "--no-plots"]
    res = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "COLUMNS": "200"}, timeout=600)
    assert res.returncode == 1, res.stdout + res.stderr
    assert "adaptation_collapsed at 70.02 s" in res.stdout
    (folder,) = _folders(tmp_path)
    (row,) = _rows(folder / "metrics.csv")
    assert row["outcome"] == "adaptation_collapsed"
    assert float(row["outcome_t"]) == pytest.approx(70.02)
    assert "lost_tracking" in row["reason"]


@pytest.mark.parametrize("bound, outcome, code", [(0.002, "lost_tracking", 1), (0.003, "ok", 0)])
def test_dsc_heading_amplitude_against_the_bound(runner, tmp_path, bound, outcome, code):
    """DSC's steady heading error is a sinusoid of amplitude tau / sqrt((k2 - tau)^2 + 1)
    = 0.00243 rad (50): a 0.002 bound is left within one period after t = 5 s, 0.003 never."""
    res = runner.invoke(app, ["simulate", str(ROOT / "configs/paper/nominal-dsc.yaml"), "-o", str(tmp_path),
                              "--no-plots", "--set", "simulation.duration=12",
                              "--set", f"metrics.tracking_bound_phi={bound}"])
    assert res.exit_code == code, res.output
    (row,) = _rows(_folders(tmp_path)[0] / "metrics.csv")
    assert row["outcome"] == outcome
    if outcome == "ok":
        assert row["outcome_t"] == "" and row["reason"] == ""
    else:
        assert 5.0 <= float(row["outcome_t"]) < 5.0 + 2 * math.pi
        assert "|e_phi|" in row["reason"]


def test_compare_marks_the_run_that_is_not_ok_and_exits_1(runner, tmp_path):
    res = runner.invoke(app, ["compare", "dsc", "nndsc", "-o", str(tmp_path), "--no-plots",
                              "--set", "simulation.duration=10", "--set", "metrics.tracking_bound_phi=0.002"])
    assert res.exit_code == 1, res.output
    assert "lost_tracking at" in res.output
    rows = {r["run"]: r for r in _rows(_folders(tmp_path)[0] / "metrics.csv")}
    assert rows["dsc"]["outcome"] == "lost_tracking" and rows["nndsc"]["outcome"] == "ok"


PIONEER = {"name": "div", "base": {"controller": {"type": "nndsc", "k_projection": {"enabled": False}}, "disturbances": [{"type": "friction"}],
                                   "simulation": {"duration": 8.0}},
           "axes": {"grid": {"plant.preset": ["lab-10kg", "pioneer-3dx"]}}}


@pytest.mark.parametrize("fail_on, code", [(None, 0), ("diverged", 1), ("lost_tracking,adaptation_collapsed", 0),
                                           ("not-ok", 1)])
def test_sweep_exits_0_unless_a_job_has_a_fail_on_outcome(runner, tmp_path, fail_on, code):
    sw = tmp_path / "sweep.yaml"
    sw.write_text(yaml.safe_dump(PIONEER))
    args = ["sweep", str(sw), "-o", str(tmp_path / "s"), "--jobs", "1", "--no-plots"]
    res = runner.invoke(app, args + (["--fail-on", fail_on] if fail_on else []))
    assert res.exit_code == code, res.output
    (folder,) = _folders(tmp_path / "s")  # written either way
    assert [r["outcome"] for r in _rows(folder / "summary.csv")] == ["ok", "diverged"]
    counts = json.loads((folder / "manifest.json").read_text())["outcomes"]
    assert counts == {"nndsc": {"ok": 1, "diverged": 1, "adaptation_collapsed": 0, "lost_tracking": 0, "failed": 0}}
    assert "outcomes per controller" in res.output


def test_sweep_fail_on_an_unknown_outcome_is_a_usage_error(runner, tmp_path):
    sw = tmp_path / "sweep.yaml"
    sw.write_text(yaml.safe_dump(PIONEER))
    res = runner.invoke(app, ["sweep", str(sw), "-o", str(tmp_path / "s"), "--fail-on", "diverged,exploded"])
    assert res.exit_code == 2 and "exploded" in res.output
    assert not _folders(tmp_path / "s")


def test_sweep_fail_fast_stops_at_a_fail_on_outcome_only(runner, tmp_path):
    sw = tmp_path / "sweep.yaml"
    sw.write_text(yaml.safe_dump(PIONEER))
    args = ["sweep", str(sw), "--jobs", "1", "--no-plots", "--fail-fast"]
    res = runner.invoke(app, args + ["-o", str(tmp_path / "a"), "--fail-on", "lost_tracking"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, args + ["-o", str(tmp_path / "b")])
    assert res.exit_code == 1 and "job-00001: diverged" in res.output
    assert not _folders(tmp_path / "b")


def test_reproduce_exits_1_when_a_run_is_not_ok_and_still_writes_the_report(runner, tmp_path):
    # DSC under friction has a heading error of ~0.07 rad (the paper: 0.0695): above 0.01
    res = runner.invoke(app, ["reproduce", "--configs", str(ROOT / "configs" / "paper"), "-o", str(tmp_path),
                              "--no-plots", "--set", "simulation.duration=6",
                              "--set", "metrics.steady_state_start=3", "--set", "metrics.tracking_bound_phi=0.01"])
    assert res.exit_code == 1, res.output
    assert "5.3-friction dsc: lost_tracking" in res.output
    (folder,) = _folders(tmp_path)
    assert (folder / "report.md").is_file()
    rows = _rows(folder / "metrics.csv")
    assert {r["outcome"] for r in rows if r["experiment"] == "5.3-friction" and r["run"] == "dsc"} == {"lost_tracking"}


MC_ROBOT = {"M": 25.138047545312855, "r": 0.13087903382110275, "Iv": 0.14206013860437011,
            "L": 0.34997905740299484, "k": 0.76340347356952221, "c": 0.28984710856315438}


def test_a_monte_carlo_robot_that_spins_is_not_ok():
    """monte-carlo-physical job-00439: the printed NNDSC drives k_hat through 0 in the
    transient, the sign of u1 flips and the heading error reaches 1.7e4 rad (it was
    reported ok before outcomes existed).  DSC on the same robot tracks."""
    from helpers import scenario, simulate

    base = dict(plant=MC_ROBOT, disturbances=[{"type": "friction", "Fc": 1.5, "B": 0.8}])
    nn = simulate(scenario(controller={"type": "nndsc", "k_projection": {"enabled": False}}, **base))  # printed law
    assert nn.metrics["ss_max_abs_error_phi"] > 1e4
    assert np.nanmin(nn.ts["k_hat"]) < 0
    assert nn.outcome == "adaptation_collapsed" and nn.outcome_t < 1.0
    assert "also lost_tracking" in nn.reason
    assert simulate(scenario(controller={"type": "dsc"}, **base)).outcome == "ok"


# configs/robot/ is where the paper's gains are shown to fail on real robots (docs/robots.md)
SHIPPED = sorted(p for p in (ROOT / "configs").rglob("*.yaml") if not {"sweeps", "search", "robot"} & set(p.parts)) + \
    [ROOT / "configs" / "sweeps" / "check-robustness-small.yaml"]


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.relative_to(ROOT / "configs").as_posix())
def test_every_run_of_the_shipped_configs_is_ok(path):
    """The defaults must not flag the shipped configs (the large sweeps are measured by
    hand: robustness-kc 2,028 of 2,028 ok, gain-tuning 64 of 64)."""
    from wmrctl.engine import executor as ex
    from wmrctl.scenario.formats import load_compare
    from wmrctl.experiments.compare import run_compare
    from wmrctl.experiments.simulate import measure, run_scenarios
    from wmrctl.scenario.loader import detect, model_of
    from wmrctl.scenario.loader import load, read
    from wmrctl.scenario.sweep import expand
    from wmrctl.scenario.sweep import load as load_sweep

    kind = detect(read(path).data)
    if kind == "scenario":
        runs = run_scenarios([load(path, model_of("scenario"))])
        measure(runs)
        got = {r.label: (r.outcome, r.reason) for r in runs}
    elif kind == "compare":
        _, _, runs = run_compare(load_compare(path), path)
        got = {r.label: (r.outcome, r.reason) for r in runs}
    else:
        jobs = expand(load_sweep(path), path)
        outs = [ex.Outcome() for _ in jobs]
        ex.execute(ex.make_tasks([j.scenario for j in jobs], [j.job_id for j in jobs], 1, None), outs)
        got = {j.job_id: (o.outcome, o.reason) for j, o in zip(jobs, outs)}
    assert got and all(o == "ok" for o, _ in got.values()), got
