"""Pure metric functions against closed forms and their definitions."""
import math

import numpy as np
import pytest

from wmrctl.outputs.analysis import metrics

DT = 0.01  # sample interval of the outputs


def grid(t_end: float = 20.0) -> np.ndarray:
    return np.arange(int(round(t_end / DT)) + 1) * DT


@pytest.mark.parametrize("band", [0.1, 0.02, 0.005, 1e-4])
def test_settling_time_of_an_exponential_is_the_first_sample_after_the_crossing(band):
    # DSC's velocity error on an exact model: e = 0.8 e^{-4t}; it crosses the band at
    # t* = ln(0.8 / band) / 4 and stays inside after, so the settling time is the first
    # sample at or after t*, i.e. the sample just after the last one outside the band.
    t = grid()
    t_star = math.log(0.8 / band) / 4
    expected = math.ceil(t_star / DT - 1e-9) * DT
    assert metrics.settling_time(t, 0.8 * np.exp(-4 * t), band) == pytest.approx(expected, abs=1e-12)
    assert metrics.settling_time(t, -0.8 * np.exp(-4 * t), band) == pytest.approx(expected, abs=1e-12)


def test_settling_time_is_after_the_last_exit_not_the_first_entry():
    t = grid(5.0)
    e = np.full(t.shape, 0.5)
    e[(t >= 1.0 - 1e-9)] = 0.0   # inside from 1 s ...
    e[np.abs(t - 2.5) < 1e-9] = 0.3  # ... out once more at 2.5 s ...
    assert metrics.settling_time(t, e, 0.1) == pytest.approx(2.51)  # ... so settled at the next sample


@pytest.mark.parametrize("e, expected", [
    (np.zeros(11), 0.0),                       # never outside: the first sample
    (np.r_[np.zeros(10), 1.0], math.nan),       # outside at the last sample: not settled
    (np.r_[1.0, np.nan, np.zeros(9)], 0.02),    # a NaN sample counts as outside
])
def test_settling_time_edge_cases(e, expected):
    got = metrics.settling_time(np.arange(11) * DT, e, 0.1)
    assert (math.isnan(got) and math.isnan(expected)) or got == pytest.approx(expected)


def test_window_max_abs_is_half_open_and_the_last_window_includes_the_end():
    t = grid(20.0)
    e = -t  # |e| = t grows: a window's maximum is at its last sample
    assert metrics.window_max_abs(t, e, 5.0, 10.0) == pytest.approx(10.0 - DT)  # t = 10 excluded
    assert metrics.window_max_abs(t, e, 10.0, 15.0) == pytest.approx(15.0 - DT)
    assert metrics.window_max_abs(t, e, 15.0) == pytest.approx(20.0)  # to the end, end included
    assert metrics.window_max_abs(t, e[::-1], 5.0, 10.0) == pytest.approx(15.0)  # the start is included


def test_windows_together_give_the_steady_state_maximum_of_compute():
    t = grid(20.0)
    rng = np.random.default_rng(3)
    phi_ref = np.sin(t)
    phi = phi_ref + 1e-3 * rng.standard_normal(t.size) * np.exp(0.05 * t)
    ts = {"t": t, "v": 1 + 0.8 * np.exp(-4 * t), "v_ref": np.ones_like(t), "phi": phi, "phi_ref": phi_ref,
          "u_r": np.zeros_like(t), "u_l": np.zeros_like(t), "d": np.zeros_like(t), "d_hat": np.zeros_like(t)}
    m = metrics.compute(ts, 0.02, 5.0, False)
    e = phi - phi_ref
    parts = [metrics.window_max_abs(t, e, a, b) for a, b in ((5, 10), (10, 15), (15, math.inf))]
    assert max(parts) == m["ss_max_abs_error_phi"]
    assert metrics.window_max_abs(t, e, 5.0) == m["ss_max_abs_error_phi"]


@pytest.mark.parametrize("a, b", [(21.0, 25.0), (3.0, 3.0), (4.001, 4.009)])
def test_window_with_no_sample_is_nan(a, b):
    assert math.isnan(metrics.window_max_abs(grid(20.0), grid(20.0), a, b))


def test_window_with_a_non_finite_value_is_nan():
    t = grid(2.0)
    e = np.zeros_like(t)
    e[150] = np.inf
    assert math.isnan(metrics.window_max_abs(t, e, 1.0, 2.0))
    assert metrics.window_max_abs(t, e, 0.0, 1.0) == 0.0


@pytest.mark.parametrize("when, expected", [(0.0, 0.0), (5.0, 5.0), (4.999, 5.0), (5.004, 5.01), (20.0, 20.0)])
def test_sample_at_is_the_first_sample_at_or_after(when, expected):
    t = grid(20.0)
    assert metrics.sample_at(t, t, when) == pytest.approx(expected)


def test_sample_at_after_the_end_is_nan():
    assert math.isnan(metrics.sample_at(grid(1.0), grid(1.0), 1.5))
