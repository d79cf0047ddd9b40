"""From paper to robot: k_hat projection, saturation, sampled-data control, sensors, delay."""
import math

import numpy as np
import pytest
from helpers import scenario
from pydantic import ValidationError

from wmrctl.engine import pack as assemble
from wmrctl.engine import rk4 as engine
from wmrctl.physics import sensors
from wmrctl.physics.slots import OUT_COLUMNS
from wmrctl.scenario.schema import HARDWARE

C = {c: i for i, c in enumerate(OUT_COLUMNS)}


def _out(sc):
    res = engine.run_rk4(assemble.batch([sc]))
    return res.out[0], int(res.status[0])


# --- (P1)-(P2) projection of k_hat ---------------------------------------------------


@pytest.mark.parametrize("rate", [None, 100.0])
@pytest.mark.slow
def test_projected_k_hat_state_never_leaves_its_interval(rate):
    """pioneer-3dx with friction drives k_hat down onto k_min (the old clamp recorded
    0.0988 < 0.1); the state itself must stay in [k_min, k_max] and reach the bound."""
    sc = scenario(plant={"preset": "pioneer-3dx"}, disturbances=[{"type": "friction"}],
                  controller={"type": "nndsc", "k_projection": {"enabled": True, "k_min": 0.1}, "rate_hz": rate},
                  simulation={"duration": 20.0}, output={"sample_interval": 0.001})
    out, status = _out(sc)
    assert status == 0
    k_hat = out[:, C["k_hat"]]
    assert np.min(k_hat) >= 0.1 and np.max(k_hat) <= 100.0
    assert np.min(k_hat) == 0.1  # the bound is active: the test would see an overshoot


@pytest.mark.parametrize("ctl", ["nndsc", "nndsc-obs"])
def test_projected_k_hat_stays_in_its_interval_under_solve_ivp_too(ctl):
    """The solve_ivp cross-check had (P1) but not (P2): its adaptive steps left the
    recorded k_hat at 0.099989 < k_min = 0.1 on the same run.

    One second is enough: friction drives k_hat onto k_min at t = 0.257 s and holds it
    there, and the unclipped steps already undershoot (0.0999889) before t = 1 s; the 20 s
    of the other test cost over a minute under solve_ivp (its steps shrink after 1 s)."""
    from wmrctl.engine.runner import run_scenarios

    sc = scenario(plant={"preset": "pioneer-3dx"}, disturbances=[{"type": "friction"}],
                  controller={"type": ctl, "k_projection": {"enabled": True, "k_min": 0.1}},
                  simulation={"duration": 1.0, "integrator": "solve_ivp"}, output={"sample_interval": 0.001})
    (run,) = run_scenarios([sc])
    k_hat = run.ts["k_hat"]
    assert np.nanmin(k_hat) >= 0.1 and np.nanmax(k_hat) <= 100.0
    assert np.nanmin(k_hat) == 0.1     # the bound is reached: an overshoot would show


def test_upper_bound_holds_too():
    sc = scenario(controller={"type": "nndsc", "k_hat0": 3.0, "k_projection": {"enabled": True, "k_min": 0.1, "k_max": 2.5}},
                  simulation={"duration": 2.0}, output={"sample_interval": 0.001})
    k_hat = _out(sc)[0][:, C["k_hat"]]
    assert k_hat[0] == 2.5 and np.max(k_hat) <= 2.5


# --- (A1)-(A2) saturation ------------------------------------------------------------


def test_applied_voltages_stay_within_u_max_while_commanded_exceed_it():
    sc = scenario(controller={"type": "nndsc"}, actuator={"u_max": 6.0}, output={"sample_interval": 0.001},
                  simulation={"duration": 5.0})
    out, status = _out(sc)
    assert status == 0
    for w in ("r", "l"):
        assert np.max(np.abs(out[:, C[f"u_{w}"]])) <= 6.0
    assert max(np.max(np.abs(out[:, C["u_r_cmd"]])), np.max(np.abs(out[:, C["u_l_cmd"]]))) > 6.0
    sat = np.abs(out[:, C["u_l_cmd"]]) > 6.0
    assert np.all(np.abs(out[sat, C["u_l"]]) == 6.0)


def test_asymmetric_per_wheel_limits():
    sc = scenario(controller={"type": "dsc"}, actuator={"right": {"u_min": -0.2, "u_max": 0.9}, "left": {"u_min": 0.1, "u_max": 0.5}},
                  simulation={"duration": 3.0}, output={"sample_interval": 0.001})
    out = _out(sc)[0]
    assert out[:, C["u_r"]].min() >= -0.2 and out[:, C["u_r"]].max() <= 0.9
    assert out[:, C["u_l"]].min() >= 0.1 and out[:, C["u_l"]].max() <= 0.5
    assert out[:, C["u_r_cmd"]].max() > 0.9 and out[:, C["u_l_cmd"]].max() > 0.5


def test_without_limits_applied_equals_commanded():
    out = _out(scenario(controller={"type": "nndsc-obs"}, simulation={"duration": 1.0}))[0]
    assert np.array_equal(out[:, C["u_r"]], out[:, C["u_r_cmd"]])
    assert np.array_equal(out[:, C["u_l"]], out[:, C["u_l_cmd"]])


def test_freeze_holds_the_adaptation_while_saturated():
    """At 100 Hz each sample row is a controller instant: k_hat(k+1) = k_hat(k) + T k_hat'(k),
    so a frozen law leaves it exactly equal across every saturated sample."""
    base = dict(controller={"type": "nndsc", "rate_hz": 100.0}, simulation={"duration": 3.0},
                output={"sample_interval": 0.01})
    out = _out(scenario(actuator={"u_max": 1.5, "freeze_adaptation": True}, **base))[0]
    sat = (out[:-1, C["u_l"]] != out[:-1, C["u_l_cmd"]]) | (out[:-1, C["u_r"]] != out[:-1, C["u_r_cmd"]])
    assert sat.sum() > 3
    dk = np.diff(out[:, C["k_hat"]])
    assert np.all(dk[sat] == 0.0) and np.any(dk[~sat] != 0.0)
    free = _out(scenario(actuator={"u_max": 1.5}, **base))[0]
    assert np.any(np.diff(free[:, C["k_hat"]])[sat] != 0.0)


@pytest.mark.parametrize("rate", [None, 100.0])
def test_observer_is_fed_the_applied_voltages(rate):
    """Exact model, constant disturbance d = 0.5, wheels saturated most of the run: the
    observer (19) driven by what the plant really gets still gives d_hat -> d at rate
    c2 (an observer fed the commanded voltages would be off by b2 k (u_cmd - u) terms)."""
    sc = scenario(controller={"type": "dsc-obs", "rate_hz": rate}, actuator={"u_max": 0.1},
                  disturbances=[{"type": "step", "amplitude": 0.5}], simulation={"duration": 3.0})
    out = _out(sc)[0]
    t = out[:, C["t"]]
    sat = (out[:, C["u_r_cmd"]] != out[:, C["u_r"]]) | (out[:, C["u_l_cmd"]] != out[:, C["u_l"]])
    assert sat[t > 1.0].mean() > 0.5
    err = np.abs(out[t > 2.0, C["d_hat"]] - 0.5)
    # continuous: the estimation error decays like e^{-c2 t} (e^{-40} at t = 2 s); sampled:
    # forward Euler (D1) of the observer at T = 0.01 s leaves an O(T) error (about 1e-3)
    assert np.max(err) < (1e-9 if rate is None else 5e-3)


# --- sampled-data control ------------------------------------------------------------


def test_zero_order_hold_at_100_hz():
    sc = scenario(controller={"type": "nndsc-obs", "rate_hz": 100.0}, disturbances=[{"type": "friction"}],
                  simulation={"duration": 2.0}, output={"sample_interval": 0.001})
    out, status = _out(sc)
    assert status == 0
    for col in ("u_r", "u_l", "u1", "u2"):
        u = out[:-1, C[col]].reshape(-1, 10)
        assert np.all(u == u[:, :1]), col             # constant over each 0.01-s interval
        assert np.all(np.diff(u[:, 0]) != 0.0), col   # and a new value at each sample


def test_sampled_control_converges_to_continuous_at_first_order():
    """Holding the input for T costs O(T): halving the period halves the deviation from
    the continuous loop (DSC, exact model, smooth references)."""
    base = dict(controller={"type": "dsc"}, simulation={"duration": 2.0, "dt": 0.0005}, output={"sample_interval": 0.01})
    cont = _out(scenario(**base))[0]
    errs = []
    for rate in (250.0, 500.0, 1000.0):
        out = _out(scenario(**{**base, "controller": {"type": "dsc", "rate_hz": rate}}))[0]
        errs.append(np.max(np.abs(out[:, C["phi"]] - cont[:, C["phi"]]) + np.abs(out[:, C["v"]] - cont[:, C["v"]])))
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all(ratios > 1.7) and np.all(ratios < 2.4), (errs, ratios)


def test_input_delay_is_whole_samples():
    D = 3
    sc = scenario(controller={"type": "dsc", "rate_hz": 50.0, "delay_samples": D}, simulation={"duration": 1.0},
                  output={"sample_interval": 0.02})
    out = _out(sc)[0]
    assert np.all(out[:D, C["u_r"]] == 0.0) and np.all(out[:D, C["u_l"]] == 0.0)
    assert np.array_equal(out[D:, C["u_r"]], out[:-D, C["u_r_cmd"]])
    assert np.array_equal(out[D:, C["u_l"]], out[:-D, C["u_l_cmd"]])


@pytest.mark.parametrize("bad, msg", [
    ({"controller": {"type": "dsc", "rate_hz": 300.0}}, "whole number"),
    ({"sensors": {"noise": {"v": 0.01}}}, "rate_hz"),
    ({"controller": {"type": "dsc", "delay_samples": 1}}, "rate_hz"),
    ({"actuator": {"u_max": "preset"}}, "no u_max"),
    ({"sensors": {"encoders": {}}}, "rate_hz"),
    ({"controller": {"type": "dsc", "rate_hz": "preset"}}, "no rate_hz"),
    ({"actuator": {"u_min": -1.0}}, "needs u_max"),
    ({"actuator": {"right": {"u_min": 1.0, "u_max": -1.0}}}, "below"),
    ({"controller": {"type": "nndsc", "k_projection": {"k_min": 2.0, "k_max": 1.0}}}, "above"),
    ({"controller": {"type": "dsc", "rate_hz": 100.0}, "simulation": {"integrator": "solve_ivp"}}, "integrator"),
    ({"sensors": {"noise": {"seed": 2**53}}}, "less than"),
])
def test_invalid_robot_settings_are_refused(bad, msg):
    with pytest.raises(ValidationError, match=msg):
        scenario(**bad)


# --- sensors -------------------------------------------------------------------------


@pytest.mark.slow
def test_counter_based_normals_are_standard_normal_and_keyed():
    from scipy import stats

    z = np.array([sensors.normal(7, k, 1) for k in range(20000)])
    assert abs(z.mean()) < 4.0 / math.sqrt(z.size)
    assert abs(z.var() - 1.0) < 0.05
    assert stats.kstest(z, "norm").pvalue > 1e-3
    assert sensors.normal(7, 5, 1) == sensors.normal(7, 5, 1)
    assert sensors.normal(7, 5, 1) != sensors.normal(8, 5, 1) != sensors.normal(7, 5, 2)
    big = 2**53 - 1  # the largest seed the schema allows still hashes both words
    assert sensors.normal(big, 3, 0) != sensors.normal(big - 2**32, 3, 0)


def _noisy(seed, name="n"):
    return scenario(name=name, controller={"type": "nndsc-obs", "rate_hz": 100.0},
                    sensors={"noise": {"v": 0.01, "phi": 0.002, "omega": 0.02, "seed": seed}},
                    simulation={"duration": 2.0})


def test_same_seed_same_bytes_in_any_batch_and_thread_count():
    alone = _out(_noisy(3))[0]
    others = [_noisy(1, "a"), _noisy(3, "b"), scenario(controller={"type": "nndsc-obs"}, simulation={"duration": 2.0})]
    threads = engine.get_threads()
    try:
        for n in sorted({1, min(2, threads)}):
            engine.set_threads(n)
            batched = engine.run_rk4(assemble.batch(others)).out
            assert np.array_equal(batched[1], alone)
            assert not np.array_equal(batched[0], alone)
    finally:
        engine.set_threads(threads)
    clean = _out(scenario(controller={"type": "nndsc-obs", "rate_hz": 100.0}, simulation={"duration": 2.0}))[0]
    assert not np.array_equal(clean, alone)


def test_encoder_estimate_is_within_one_tick_per_period():
    """Constant v and omega: the backward difference of quantised angles is off by at most
    one tick per wheel and period, |v~ - v| <= r (2 pi / N) / T."""
    from wmrctl.physics import slots as L

    p = np.zeros(L.N_PARAMS)
    ticks, r, half, T = 512.0, 0.05, 0.2, 0.01
    p[L.P_ENC_TICKS], p[L.P_WHEEL_R], p[L.P_HALF_AXLE] = ticks, r, half
    v, w = 0.37, 0.8
    enc = np.zeros(sensors.ENC_WIDTH)
    x = np.zeros(8)
    xm = np.zeros(8)
    worst_v = worst_w = 0.0
    for k in range(200):
        t = k * T
        enc[sensors.ENC_S] = v * t
        x[L.X_V], x[L.X_PHI], x[L.X_OMEGA] = v, w * t, w
        sensors.measure(x, p, k, T, enc, xm)
        if k > 0:
            worst_v = max(worst_v, abs(xm[L.X_V] - v))
            worst_w = max(worst_w, abs(xm[L.X_OMEGA] - w))
        else:
            assert xm[L.X_V] == v and xm[L.X_OMEGA] == w
    tick = 2 * math.pi / ticks
    assert 0 < worst_v <= r * tick / T + 1e-12
    assert 0 < worst_w <= r * tick / (half * T) + 1e-12


def test_encoders_from_the_preset_run():
    sc = scenario(plant={"preset": "turtlebot3-burger"}, references={"v": {"type": "constant", "value": 0.1}},
                  controller={"type": "dsc", "rate_hz": "preset"}, sensors={"encoders": {}},
                  actuator={"u_max": "preset"}, simulation={"duration": 2.0})
    assert sc.encoder_ticks == 4096 and sc.ctrl_every == 10 and sc.u_limits == (-11.1, 11.1, -11.1, 11.1)
    out, status = _out(sc)
    assert status == 0
    assert np.max(np.abs(out[:, [C["u_r"], C["u_l"]]])) <= 11.1


# --- compiled == interpreted for the new code -----------------------------------------


def test_new_kernel_code_runs_the_same_as_plain_python():
    """Same tolerance argument as tests/test_engine.py (last-bit FMA/libm differences over
    a short stable run); the encoder quantisation is a floor of a smooth signal, so a
    last-bit difference could move a tick only on a tick boundary, which these short runs
    do not hit (they agree exactly)."""
    from wmrctl.engine.interpreted import plain_python_engine

    py = plain_python_engine()
    scs = [
        scenario(controller={"type": "nndsc-obs", "rate_hz": 100.0, "delay_samples": 2},
                 sensors={"noise": {"v": 0.01, "phi": 0.002, "omega": 0.02, "seed": 11}, "encoders": {"ticks_per_rev": 2000}},
                 actuator={"u_max": 6.0, "freeze_adaptation": True}, disturbances=[{"type": "friction"}],
                 simulation={"duration": 0.3}),
        scenario(controller={"type": "nndsc", "k_projection": {"enabled": True, "k_min": 1.9}},
                 actuator={"u_max": 5.0}, simulation={"duration": 0.3}),
    ]
    for sc in scs:
        b = assemble.batch([sc])
        compiled = engine.run_rk4(b).out[0]
        out = np.empty_like(compiled)
        py.rk4_one(b.x0[0], b.P[0], b.D[0], b.dt, b.n_steps, b.sample_every, out)
        scale = np.max(np.where(np.isnan(compiled), 0.0, np.abs(compiled)), axis=0, keepdims=True)
        ok = (np.isnan(out) & np.isnan(compiled)) | (np.abs(out - compiled) <= 1e-12 * scale + 1e-300)
        assert np.all(ok)


def test_noise_does_not_depend_on_the_chunking_of_a_sweep():
    """A sweep chunk integrates each scenario on its own and the noise is keyed by
    (seed, sample, channel): chunks of 1 and of 4 give the same metrics, bit for bit."""
    from wmrctl.engine import executor

    scs = [_noisy(s, f"j{s}") for s in (1, 2, 3, 1)]
    ids = [f"job-{i}" for i in range(len(scs))]
    by_size = {}
    for size in (1, 4):
        rows = {}
        for task in executor.make_tasks(scs, ids, workers=1, save_dir=None, chunk_size=size):
            for i, row in zip(task["idx"], executor.run_chunk(task)["rows"]):
                rows[i] = row["metrics"]
        by_size[size] = rows
    assert by_size[1] == by_size[4]
    assert by_size[1][0] == by_size[1][3] and by_size[1][0] != by_size[1][1]


@pytest.mark.parametrize("rate, warned", [(10.0, True), (50.0, False)])
def test_slow_controller_rate_is_warned(rate, warned):
    """NNDSC's fastest own rate is k1 = k3 = c2 = 20 1/s: 20 x 0.1 s = 2 (Euler's stability
    limit) at 10 Hz is warned, 20 x 0.02 s = 0.4 at 50 Hz is not."""
    from wmrctl.scenario.prerun import sampling_warnings

    w = sampling_warnings(scenario(controller={"type": "nndsc-obs", "rate_hz": rate}))
    assert bool(w) == warned
    if warned:
        assert "controller.rate_hz = 10 Hz" in w[0] and "below 10 Hz" in w[0]


@pytest.mark.parametrize("preset, k", [("lab-10kg", 2.0), ("pioneer-3dx", 1.56), ("turtlebot3-burger", 0.12613)])
def test_default_k_hat_bounds_follow_the_nominal_k(preset, k):
    """The safeguard's default bounds are [k/20, 50 k] of the preset's nominal k (the
    controller's only knowledge of the drive gain, so k_scale does not move them); on
    lab-10kg they are the former absolute [0.1, 100] to the bit, so its runs do not
    change.  Given bounds win, and the engine packs the resolved values."""
    sc = scenario(plant={"preset": preset, "k_scale": 2.0}, controller={"type": "nndsc"})
    assert sc.plant.k_nominal == k
    assert sc.k_bounds == (k / 20, 50 * k)
    if preset == "lab-10kg":
        assert sc.k_bounds == (0.1, 100.0)
    p = assemble.params(sc)
    assert (p[assemble.L.P_K_MIN], p[assemble.L.P_K_MAX]) == sc.k_bounds
    given = scenario(plant={"preset": preset}, controller={"type": "nndsc", "k_projection": {"k_min": 0.001, "k_max": 7.0}})
    assert given.k_bounds == (0.001, 7.0)


@pytest.mark.parametrize("eps", [1e-2, 1.7e-4, 4.0])
def test_nndsc_gain_is_capped_at_one_over_two_root_eps(eps):
    """max over k_hat > 0 of k_hat/(k_hat^2 + eps) is 1/(2 sqrt(eps)), at k_hat = sqrt(eps)
    (AM-GM); checked on a dense grid, the closed form the gain warning uses."""
    k_hat = np.geomspace(1e-6, 1e3, 200_001)
    g = k_hat / (k_hat ** 2 + eps)
    assert g.max() == pytest.approx(0.5 / math.sqrt(eps), rel=1e-8)
    assert k_hat[g.argmax()] == pytest.approx(math.sqrt(eps), rel=1e-3)


@pytest.mark.parametrize("plant, controller, share", [
    ({"preset": "lab-10kg"}, {}, None),                              # k/(2 sqrt eps) = 2/0.2 = 10
    ({"preset": "pioneer-3dx"}, {}, None),                           # 1.56/0.2 = 7.8
    ({"preset": "turtlebot3-burger"}, {}, "63%"),                    # 0.12613/0.2 = 0.63
    ({"preset": "turtlebot3-burger"}, {"eps": 0.00017}, None),        # the Burger's design: 4.8
    ({"preset": "lab-10kg", "k_scale": 0.05}, {}, "50%"),            # true k = 0.1: 0.1/0.2
])
def test_gain_cap_below_the_inverse_drive_gain_is_warned(plant, controller, share):
    """The warning appears exactly when k_true/(2 sqrt(eps)) < 1, and says that share."""
    from wmrctl.scenario.prerun import gain_warnings

    w = gain_warnings(scenario(plant=plant, controller={"type": "nndsc", **controller}))
    assert bool(w) == (share is not None)
    if share:
        assert f"at most {share} of what the laws ask" in w[0] and "controller.eps" in w[0]
    assert not gain_warnings(scenario(plant=plant, controller={"type": "dsc"}))


def test_gain_cap_warning_is_given_once_for_jobs_that_share_it():
    """A sweep's Burger jobs (other names, initial states, rates) share one warning; a job with
    another true k (its own share) gets its own."""
    from wmrctl.scenario.prerun import advise

    burger = [scenario(name=f"job-{i}", plant={"preset": "turtlebot3-burger"}, initial_state={"v": 0.1 * i},
                       controller={"type": "nndsc", "rate_hz": [None, 100.0, 200.0][i]}) for i in range(3)]
    other = scenario(name="half", plant={"preset": "turtlebot3-burger", "k_scale": 0.5}, controller={"type": "nndsc"})
    caps = [w for w in advise(burger + [other], None) if "caps the NNDSC gain" in w]
    assert len(caps) == 2 and "63%" in caps[0] and "32%" in caps[1]


def test_the_written_scenario_names_what_preset_and_default_bounds_stood_for():
    """The scenario file of a results folder writes 'preset' hardware values and the
    default k_hat bounds as the numbers that ran; read back, it packs the same engine
    parameters to the bit."""
    from wmrctl.experiments.simulate import resolved
    from wmrctl.scenario.schema import Scenario

    sc = scenario(plant={"preset": "turtlebot3-burger"}, controller={"type": "nndsc", "rate_hz": "preset"},
                  actuator={"u_max": "preset"}, sensors={"encoders": {"ticks_per_rev": "preset"}},
                  simulation={"dt": 0.0005, "duration": 6})
    data = resolved(sc)
    assert data["controller"]["rate_hz"] == 100.0 and data["actuator"]["u_max"] == 11.1
    assert data["sensors"]["encoders"]["ticks_per_rev"] == 4096
    assert (data["controller"]["k_projection"]["k_min"], data["controller"]["k_projection"]["k_max"]) == sc.k_bounds
    back = Scenario.model_validate(data)
    assert np.array_equal(assemble.params(back), assemble.params(sc))


# --- a design for the Burger (docs/robots.md) ----------------------------------------


@pytest.fixture(scope="module")
def burger_design():
    from pathlib import Path

    from wmrctl.scenario.formats import load_compare

    path = Path(__file__).resolve().parent.parent / "configs" / "robot" / "turtlebot3-burger-nndsc-designed.yaml"
    return path, load_compare(path, [])


def _judged(scs, labels):
    from wmrctl.engine.runner import run_scenarios
    from wmrctl.experiments.simulate import measure

    runs = run_scenarios(scs, labels)
    measure(runs)
    return runs


def test_burger_designed_nndsc_ends_ok_after_600_s_with_k_hat_inside_its_bounds(burger_design):
    """The shipped design, on the real loop (100 Hz, 11.1 V, encoders, noise), with the
    default safeguard (bounds [k/20, 50 k] of the Burger's nominal k = 0.12613): both NN
    controllers end ok after 600 s, and the k_hat state stays in [k_min, k_max]."""
    from wmrctl.scenario.compare import scenarios

    path, cfg = burger_design
    scs, labels = scenarios(cfg, path)
    pick = [i for i, lab in enumerate(labels) if lab.endswith("nominal")]
    assert len(pick) == 2
    runs = _judged([scs[i] for i in pick], [labels[i] for i in pick])
    for r in runs:
        proj = r.scenario.controller.k_projection
        assert proj.enabled and proj.k_min is None and proj.k_max is None      # the defaults
        k_min, k_max = r.scenario.k_bounds
        assert (k_min, k_max) == pytest.approx((0.12613 / 20, 0.12613 * 50), rel=1e-12)
        assert r.scenario.simulation.duration == 600 and r.scenario.controller.rate_hz == "preset"
        assert HARDWARE["turtlebot3-burger"]["rate_hz"] == 100.0
        assert r.outcome == "ok", (r.label, r.outcome)
        k_hat = r.ts["k_hat"]
        assert k_min <= k_hat.min() and k_hat.max() <= k_max
        assert np.abs(r.ts["u_r"]).max() <= 11.1 and np.abs(r.ts["u_l"]).max() <= 11.1


def test_burger_with_the_papers_gains_loses_tracking_on_the_same_loop(burger_design):
    """The contrast that makes the design necessary: the paper's gains (49) with the
    default safeguard, same robot, loop and reference."""
    from wmrctl.scenario.compare import scenarios

    path, cfg = burger_design
    cfg = cfg.model_copy(update={"gains": {"nndsc": {"rate_hz": "preset"}}, "controllers": ["nndsc"]})
    scs, labels = scenarios(cfg, path)
    (i,) = [i for i, lab in enumerate(labels) if lab.endswith("nominal")]
    sc = scs[i].model_copy(update={"simulation": scs[i].simulation.model_copy(update={"duration": 60.0})})
    (run,) = _judged([sc], [labels[i]])
    assert run.outcome == "lost_tracking", run.outcome
