"""The baseline laws (PID, SMC, backstepping) against closed forms and invariants of their
own, each on the nominal lab-10kg plant of (3) with the decoupling (4), integrated here by
RK4 with the compiled law (docs/baselines.md)."""
import math

import numpy as np
import pytest

from wmrctl.physics.coefficients import coefficients
from wmrctl.physics.controllers import backstepping, pid, smc
from wmrctl.scenario.baselines import PID, SMC, Backstepping
from wmrctl.scenario.controllers import spec_of
from wmrctl.scenario.plant import Plant


def nominal() -> np.ndarray:
    """[a1c, b1k, a2c, b2k] of the lab-10kg preset, (2) with its nominal k and c."""
    pl = Plant()
    co = coefficients(pl.M, pl.r, pl.Iw, pl.Iv, pl.L)
    k, c = pl.k_nominal, pl.c
    return np.array([co.a1 * c, co.b1 * k, co.a2 * c, co.b2 * k])


M = nominal()


def pack(model) -> np.ndarray:
    """The law's p, as the engine packs it: the model's fields in their order, without
    the engine's (type, rate_hz, delay_samples)."""
    return np.array(spec_of(model).params(model, None))


def ref(vd=1.0, phi=lambda t: (0.0, 0.0, 0.0)):
    """r(t) = [v_d, v_d', v_d'', phi_d, phi_d', phi_d''] for a constant v_d."""
    return lambda t: np.array([vd, 0.0, 0.0, *phi(t)])


SINE = lambda t: (math.sin(t), math.cos(t), -math.sin(t))  # phi_d = sin t, the paper's 5


def run(mod, params, x0, r, T, dt=1e-3, d=lambda t, x: 0.0, true=M):
    """RK4 of the plant (3)-(4) (``true``: its [a1c, b1k, a2c, b2k], the nominal by default)
    with ``mod.law`` (compiled, knowing the nominal model) from ``x0`` and the law's initial
    states: times, the plant state, the law's states and (u1, u2)."""
    p, n_s = pack(params), len(mod.STATES)
    z = np.array([*x0, *mod.STATES.values()], dtype=float)
    ds = np.zeros(n_s)

    def f(t, z):
        x, s = z[:3].copy(), z[3:].copy()
        u1, u2 = mod.law(t, x, r(t), M, s, p, ds)
        return np.array([true[0] * x[0] + true[1] * u1,                           # (3), u_r + u_l = u1
                         x[2],
                         true[2] * x[2] + true[3] * (u1 - 2.0 * u2) + d(t, x),  # (3), u_r - u_l = u1 - 2 u2
                         *ds]), (u1, u2)

    n = int(round(T / dt))
    ts, zs, us = np.arange(n + 1) * dt, np.empty((n + 1, z.size)), np.empty((n + 1, 2))
    for i in range(n + 1):
        t = ts[i]
        zs[i] = z
        k1, us[i] = f(t, z)
        if i == n:
            break
        k2, _ = f(t + dt / 2, z + dt / 2 * k1)
        k3, _ = f(t + dt / 2, z + dt / 2 * k2)
        k4, _ = f(t + dt, z + dt * k3)
        z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ts, zs[:, :3], zs[:, 3:], us


@pytest.mark.parametrize("mod, model", [(pid, PID()), (smc, SMC()), (backstepping, Backstepping())],
                         ids=["pid", "smc", "backstepping"])
def test_compiled_law_is_its_python_source(mod, model):
    """numba compiles each law with the signature of the interface, and the compiled law
    computes what its Python source does (the tests below run the compiled one)."""
    rng = np.random.default_rng(7)
    p, n_s = pack(model), len(mod.STATES)
    for _ in range(20):
        t, x, r, s = rng.uniform(0, 10), rng.normal(size=3), rng.normal(size=6), rng.normal(size=n_s)
        ds_c, ds_py = np.zeros(n_s), np.zeros(n_s)
        got = mod.law(t, x, r, M, s, p, ds_c)
        want = mod.law.py_func(t, x, r, M, s, p, ds_py)
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(ds_c, ds_py, rtol=1e-13, atol=1e-13)


# --- PID ------------------------------------------------------------------------------

def test_pi_velocity_error_is_the_designed_second_order_response():
    """On v' = a v + b u1 with u1 = Kp e + Ki i, i' = e, e = v_d - v, v_d constant, the
    error obeys e'' + (b Kp - a) e' + b Ki e = 0: wn^2 = b Ki, 2 zeta wn = b Kp - a (the
    design: wn = 4 rad/s, zeta = 1/sqrt 2, up to the 3-digit rounding of the gains), and
    e(t) is the damped oscillation from e(0) = v_d - v0, e'(0) = -(a v0 + b Kp e(0))."""
    g = PID()
    a, b = M[0], M[1]
    wn = math.sqrt(b * g.ki_v)
    zeta = (b * g.kp_v - a) / (2 * wn)
    assert wn == pytest.approx(4.0, rel=1e-3) and zeta == pytest.approx(1 / math.sqrt(2), rel=1e-3)
    v0, vd = 0.2, 1.0
    ts, x, _, us = run(pid, g, (v0, 0.0, 0.0), ref(vd), T=4.0)
    assert np.abs(us).max() < g.u_max  # linear: the limit never acts
    e0, de0 = vd - v0, -(a * v0 + b * g.kp_v * (vd - v0))
    sig, wd = zeta * wn, wn * math.sqrt(1 - zeta**2)
    closed = np.exp(-sig * ts) * (e0 * np.cos(wd * ts) + (de0 + sig * e0) / wd * np.sin(wd * ts))
    # RK4 at dt = 1e-3 on poles of modulus 4: local error ~ (4e-3)^5, far below 1e-8
    np.testing.assert_allclose(vd - x[:, 0], closed, atol=1e-8)
    # the undershoot of e (the overshoot of v) and its time, the second-order closed form
    i = np.argmin(closed)
    assert ts[np.argmin(vd - x[:, 0])] == pytest.approx(ts[i], abs=2e-3)


def test_pid_heading_sine_error_is_the_closed_loop_gain():
    """phi_d = sin t on phi'' = a omega + b w: E/Phi_d = s(s - a)/(s(s - a) + b C(s)),
    C = Kp + Ki/s + Kd s/(1 + Tf s) (the derivative filter); after the transients the
    error is a sine of amplitude |E/Phi_d(j)|, through the decoupling u2 = (u1 - w)/2."""
    g = PID()
    a, b = M[2], M[3]
    s = 1j
    C = g.kp_phi + g.ki_phi / s + g.kd_phi * s / (1 + g.tf * s)
    amp = abs(s * (s - a) / (s * (s - a) + b * C))
    # closed-loop poles: s^2 (s - a)(1 + Tf s) + b ((Kp s + Ki)(1 + Tf s) + Kd s^2) = 0
    poly = np.polyadd(np.polymul([1, -a, 0, 0], [g.tf, 1]),
                      b * np.polyadd(np.polymul([g.kp_phi, g.ki_phi], [g.tf, 1]), [g.kd_phi, 0, 0]))
    poles = np.sort_complex(np.roots(poly))
    design = np.sort_complex(np.array([-80, -8, 8 * (-1 - 1j) / math.sqrt(2), 8 * (-1 + 1j) / math.sqrt(2)]))
    np.testing.assert_allclose(poles, design, rtol=1e-2)  # the design, up to the 3-digit rounding of the gains
    slowest = -poles.real.max()
    T = 2 * math.pi * math.ceil((30 / slowest + 2 * math.pi) / (2 * math.pi))  # e^-30 of the transient left
    ts, x, _, us = run(pid, g, (1.0, 0.0, 0.0), ref(1.0, SINE), T=T)
    assert np.abs(us).max() < g.u_max
    last = ts >= T - 2 * math.pi
    err = np.sin(ts[last]) - x[last, 1]
    assert np.abs(err).max() == pytest.approx(amp, rel=1e-4)


def test_pid_integral_rejects_a_constant_disturbance():
    """A constant d in the heading channel: the integral takes it up, phi -> phi_d and
    i_phi -> -d/(b2k Ki) (at rest w = Ki i_phi and 0 = b2k w + d)."""
    g, dist, phid = PID(), 1.5, 0.5
    ts, x, s, _ = run(pid, g, (1.0, 0.0, 0.0), ref(1.0, lambda t: (phid, 0.0, 0.0)), T=15.0, d=lambda t, x: dist)
    assert x[-1, 1] == pytest.approx(phid, abs=1e-7)
    assert s[-1, 1] == pytest.approx(-dist / (M[3] * g.ki_phi), rel=1e-5)


def test_back_calculation_holds_the_integrator_at_its_closed_form_under_saturation():
    """v_d = 20 m/s is out of reach with 1 V per wheel (v tops out at -2 b1k/a1c = 10 m/s):
    both wheels stay clipped (u1 = 2 u_max, u2 = u_max), and with back-calculation
    i_v' = e + (2 u_max - Kp e - Ki i_v)/Kp = (2 u_max - Ki i_v)/Kp, whatever e is:
    i_v(t) = (2 u_max/Ki)(1 - exp(-Ki t/Kp)), bounded by 2 u_max/Ki, where a plain
    integral of e would pass 100 within 10 s."""
    g = PID(u_max=1.0)
    ts, x, s, us = run(pid, g, (0.0, 0.0, 0.0), ref(20.0), T=10.0)
    np.testing.assert_allclose(us, np.tile([2.0, 1.0], (ts.size, 1)), rtol=0, atol=1e-15)
    np.testing.assert_allclose(x[:, 0], -2 * M[1] / M[0] * (1 - np.exp(M[0] * ts)), atol=1e-9)
    np.testing.assert_allclose(s[:, 0], 2.0 / g.ki_v * (1 - np.exp(-g.ki_v * ts / g.kp_v)), atol=1e-9)
    assert (20.0 - x[:-1, 0]).sum() * 1e-3 > 100  # the integral of e a plain PI would hold


def test_back_calculation_holds_the_heading_integrator_at_its_closed_form_under_saturation():
    """The heading pushes against a torque it balances exactly at the limit, d = -b2k 2 u_max
    (v_d = v = 0: u1 = 0, the wheels clipped at +-u_max, w = 2 u_max): phi, omega = 0 and
    e_phi stay put, D stays 0, and back-calculation gives the linear
    i_phi' = e + (2 u_max - Kp e - Ki i_phi)/sqrt(Ki Kd): i_phi(t) = i* (1 - exp(-sqrt(Ki/Kd) t)),
    i* = (2 u_max - (Kp - sqrt(Ki Kd)) e)/Ki; a plain integral of e = 1 rad would reach 10."""
    g, e = PID(u_max=1.0), 1.0
    ts, x, s, us = run(pid, g, (0.0, 0.0, 0.0), ref(0.0, lambda t: (e, 0.0, 0.0)), T=10.0, d=lambda t, x: -M[3] * 2.0)
    np.testing.assert_allclose(us, np.tile([0.0, -1.0], (ts.size, 1)), rtol=0, atol=1e-15)
    np.testing.assert_allclose(x, 0.0, atol=1e-15)
    tt = math.sqrt(g.ki_phi * g.kd_phi)
    i_star = (2.0 - (g.kp_phi - tt) * e) / g.ki_phi
    np.testing.assert_allclose(s[:, 1], i_star * (1 - np.exp(-g.ki_phi / tt * ts)), atol=1e-9)


# --- SMC ------------------------------------------------------------------------------

@pytest.mark.parametrize("c_scale", [1.0, 3.0])
def test_smc_reaches_the_boundary_layer_within_the_bound_and_stays(c_scale):
    """Slotine & Li 7.1: with |Delta| <= K - eta in s', |s| falls to the layer |s| <= Phi
    within t_r <= |s(0)|/eta and stays in it.  Heading: a disturbance d = D sin(3t),
    D = K2/2.  The plant's c is c_scale times the nominal (the paper's 5.2 goes to 3), so
    Delta1 = (c_scale - 1) a1c v and Delta2 = (c_scale - 1) a2c omega + d, bounded here by
    their largest value along the run (the design's margin covers it: docs/baselines.md)."""
    g = SMC()
    D = g.K2 / 2
    true = M * [c_scale, 1.0, c_scale, 1.0]
    x0 = (0.2, 0.2, 0.2)  # the paper's 5; v_d = 1, phi_d = sin t
    ts, x, _, _ = run(smc, g, x0, ref(1.0, SINE), T=3.0, d=lambda t, x: D * math.sin(3 * t), true=true)
    s1 = x[:, 0] - 1.0
    s2 = (x[:, 2] - np.cos(ts)) + g.lam * (x[:, 1] - np.sin(ts))
    eta1 = g.K1 - np.abs((true[0] - M[0]) * x[:, 0]).max()
    eta2 = g.K2 - D - np.abs((true[2] - M[2]) * x[:, 2]).max()
    assert eta1 > 0.5 and eta2 > 0.5
    for s, Phi, eta in ((s1, g.Phi1, eta1), (s2, g.Phi2, eta2)):
        assert abs(s[0]) > 2 * Phi  # starts well outside
        inside = np.abs(s) <= Phi
        r = np.argmax(inside)
        assert inside[r] and ts[r] <= abs(s[0]) / eta
        assert np.all(np.abs(s[r:]) <= Phi * (1 + 1e-9))
        assert np.all(np.diff(np.abs(s[:r])) < 0)  # |s| falls all the way in
    if c_scale == 1.0:  # the exact velocity model: s1' = -K1 outside the layer
        r1 = np.argmax(np.abs(s1) <= g.Phi1)
        assert ts[r1] == pytest.approx((abs(s1[0]) - g.Phi1) / g.K1, abs=1.5e-3)


def test_smc_surfaces_decay_at_k_over_phi_inside_the_layer_on_the_exact_model():
    """With no disturbance and the plant the model, the equivalent control cancels all of
    s' but the switching term: inside the layer s' = -(K/Phi) s, so from the first sample
    inside, s(t) = s(t_r) exp(-(K/Phi)(t - t_r)) for both surfaces."""
    g = SMC()
    ts, x, _, _ = run(smc, g, (0.2, 0.2, 0.2), ref(1.0, SINE), T=1.5)
    s1 = x[:, 0] - 1.0
    s2 = (x[:, 2] - np.cos(ts)) + g.lam * (x[:, 1] - np.sin(ts))
    for s, K, Phi in ((s1, g.K1, g.Phi1), (s2, g.K2, g.Phi2)):
        r = np.argmax(np.abs(s) <= Phi)
        assert 0 < r and ts[r] < 0.5
        # RK4's error (the step that crosses the kink of sat, then the forced sine) stays below 1e-8
        np.testing.assert_allclose(s[r:], s[r] * np.exp(-K / Phi * (ts[r:] - ts[r])), rtol=1e-5, atol=1e-8)


# --- backstepping -----------------------------------------------------------------------

def surfaces(g, t, x, r):
    S1 = x[0] - r[0]
    S2 = x[1] - r[3]
    S3 = x[2] - (-g.k2 * S2 + r[4])
    return S1, S2, S3


def test_backstepping_lyapunov_rate_is_the_closed_form_at_any_state():
    """On the nominal plant without disturbance, along the closed loop
    V' = S1 S1' + S2 S2' + S3 S3' = -k1 S1^2 - k2 S2^2 - k3 S3^2, at every state, time and
    reference (S1' = v' - v_d', S2' = omega - phi_d', S3' = omega' - alpha',
    alpha' = -k2 (omega - phi_d') + phi_d'')."""
    g = Backstepping(k1=3.0, k2=5.0, k3=7.0)
    p, s = pack(g), np.zeros(0)
    rng = np.random.default_rng(3)
    for _ in range(200):
        t, x, r = rng.uniform(0, 10), rng.normal(size=3) * 3, rng.normal(size=6) * 3
        u1, u2 = backstepping.law(t, x, r, M, s, p, s)
        v_dot = M[0] * x[0] + M[1] * u1
        w_dot = M[2] * x[2] + M[3] * (u1 - 2 * u2)
        S1, S2, S3 = surfaces(g, t, x, r)
        alpha_dot = -g.k2 * (x[2] - r[4]) + r[5]
        V_dot = S1 * (v_dot - r[1]) + S2 * (x[2] - r[4]) + S3 * (w_dot - alpha_dot)
        assert V_dot == pytest.approx(-(g.k1 * S1**2 + g.k2 * S2**2 + g.k3 * S3**2), rel=1e-9, abs=1e-9)


def test_backstepping_lyapunov_function_decays_at_twice_the_smallest_gain():
    """Integrated with the paper's references and DSC's (50) gains from a state with all
    three surfaces away from 0: V(t + dt) <= V(t) exp(-2 min(k) dt) at every step."""
    g = Backstepping()
    r = ref(1.0, SINE)
    ts, x, _, _ = run(backstepping, g, (0.2, 0.5, 1.5), r, T=2.0)
    S = np.array([surfaces(g, t, xi, r(t)) for t, xi in zip(ts, x)])
    assert np.all(np.abs(S[0]) > 0.3)
    V = 0.5 * (S**2).sum(axis=1)
    rate = 2 * min(g.k1, g.k2, g.k3)
    assert np.all(V[1:] <= V[:-1] * math.exp(-rate * 1e-3) * (1 + 1e-8))
