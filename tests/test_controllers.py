"""Closed-form behaviour of the controllers on an exact model."""
import numpy as np
import pytest
from helpers import err, scenario, simulate

PLANTS = [{"preset": "lab-10kg"}, {"preset": "pioneer-3dx"},
          {"M": 3.3, "r": 0.11, "Iw": 0.02, "Iv": 0.7, "L": 0.4, "k": 0.3, "c": 0.2}]


@pytest.mark.parametrize("plant", PLANTS)
def test_dsc_velocity_error_is_0p8_exp_minus_4t(plant):
    """(34) on an exact model: S1' = -k1 S1, so e_v = (0.2 - 1) e^{-4 t} with (50)."""
    r = simulate(scenario(plant=plant, controller={"type": "dsc"}, simulation={"duration": 3.0}))
    t = r.ts["t"]
    np.testing.assert_allclose(err(r.ts, "v", "v_ref"), -0.8 * np.exp(-4.0 * t), atol=1e-10)


def _dsc_heading_amplitude(tau, k2, A=1.0, w=1.0):
    """tau e'' + e' + k2 e = -tau y_r''  (S3 -> 0): amplitude of e for y_r = A sin(w t)."""
    return tau * A * w**2 / np.hypot(k2 - tau * w**2, w)


@pytest.mark.parametrize("tau,k2", [(0.01, 4.0), (0.02, 4.0), (0.01, 8.0)])
def test_dsc_steady_heading_error_is_set_by_tau_alone(tau, k2):
    """The steady heading error of DSC follows from the filter (29) and k2 only, for any plant."""
    errors = []
    for plant in PLANTS:
        r = simulate(scenario(plant=plant, controller={"type": "dsc", "tau": tau, "k2": k2},
                              simulation={"duration": 16.0}, output={"sample_interval": 0.001}))
        e = err(r.ts, "phi", "phi_ref")
        errors.append(e)
        ss = r.ts["t"] >= 10.0
        assert np.max(np.abs(e[ss])) == pytest.approx(_dsc_heading_amplitude(tau, k2), rel=2e-3)
    np.testing.assert_allclose(errors[0][10000:], errors[1][10000:], atol=1e-9)
    np.testing.assert_allclose(errors[0][10000:], errors[2][10000:], atol=1e-9)


def test_paper_dsc_heading_error_close_to_paper_0p003():
    """With (50), tau = 0.01: amplitude 0.0024 rad (the paper reads +-0.003 off its Fig. 7)."""
    assert _dsc_heading_amplitude(0.01, 4.0) == pytest.approx(0.00243, abs=1e-5)


def test_nndsc_tracks_without_a_model_and_beats_dsc_on_heading():
    dsc = simulate(scenario(controller={"type": "dsc"}))
    nn = simulate(scenario(controller={"type": "nndsc"}))
    assert nn.outcome == "ok"
    assert nn.metrics["ss_max_abs_error_phi"] < dsc.metrics["ss_max_abs_error_phi"]
    assert nn.metrics["settling_time_v"] < dsc.metrics["settling_time_v"]


def test_printed_k_hat_law_decays_like_exp_minus_eta3_m3_t():
    """Once S1 ~ 0, (26) leaves k_hat' ~ -eta3 m3 k_hat: k_hat(40)/k_hat(20) ~ e^{-0.06*20}."""
    r = simulate(scenario(controller={"type": "nndsc", "k_projection": {"enabled": False}}, simulation={"duration": 40.0}))
    kh = r.ts["k_hat"]
    t = r.ts["t"]
    ratio = kh[np.searchsorted(t, 40.0)] / kh[np.searchsorted(t, 20.0)]
    assert ratio == pytest.approx(np.exp(-1.2 * 0.05 * 20.0), rel=0.05)


def test_printed_nndsc_diverges_on_pioneer_and_projection_keeps_it():
    """The reading notes: the printed law collapses k_hat on a Pioneer-like robot; the safeguard holds."""
    base = dict(plant={"preset": "pioneer-3dx"}, disturbances=[{"type": "friction"}],
                simulation={"duration": 10.0})
    printed = simulate(scenario(controller={"type": "nndsc", "k_projection": {"enabled": False}}, **base))
    assert printed.outcome == "diverged"
    guarded = simulate(scenario(controller={"type": "nndsc", "k_projection": {"enabled": True, "k_min": 0.5}}, **base))
    assert guarded.outcome == "ok"
    assert np.nanmin(guarded.ts["k_hat"]) > 0.49
