import numpy as np
import pytest

from wmrctl.scenario.controllers import rbf_constants
from wmrctl.physics import rbf
from wmrctl.scenario.schema import Rbf


@pytest.mark.parametrize("n", [1, 5, 11, 21])
def test_basis_is_gaussian_8(n):
    z = 0.37
    xi = np.empty(n)
    rbf.basis(z, -5.0, 5.0, 1.5, xi)
    mu = np.linspace(-5, 5, n) if n > 1 else np.array([0.0])
    np.testing.assert_allclose(xi, np.exp(-(z - mu) ** 2 / 1.5**2), rtol=1e-13)
    np.testing.assert_allclose(rbf.centres(-5.0, 5.0, n), mu)
    theta = np.arange(n, dtype=float)
    assert rbf.output(theta, xi) == pytest.approx(theta @ xi)


@pytest.mark.parametrize("n", [1, 2, 11, 51])
@pytest.mark.parametrize("z", [-1e3, -12.0, -5.0, -0.75, 0.0, 0.25, 4.99, 5.0, 7.5, 1e3])
def test_recurrence_matches_one_exp_per_node(n, z):
    """The engine's recurrence gives (8): with theta_hat = e_i, theta_hat^T xi = xi_i."""
    mu0, h, inv, q = rbf_constants(Rbf(nodes=n))
    a = np.empty(n)
    for i in range(n):
        x = np.zeros(n)
        x[i] = 1.0
        a[i] = rbf.output_and_adapt(z, x, 0, n, mu0, h, inv, q, 1.0, 0.0, np.zeros(n))
    b = np.empty(n)
    rbf.basis(z, -5.0, 5.0, 1.5, b)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize("n", [1, 11, 21])
@pytest.mark.parametrize("S", [-3.3, 0.0, 0.8, 6.0])
def test_fused_network_output_and_weight_law(n, S):
    """output_and_adapt returns theta^T xi(S) and writes eta (xi S - m theta), (26)/(33)."""
    rng = np.random.default_rng(n)
    off = 8
    x = rng.normal(size=off + n)
    dx = np.zeros_like(x)
    mu0, h, inv, q = rbf_constants(Rbf(nodes=n))
    out = rbf.output_and_adapt(S, x, off, n, mu0, h, inv, q, 1.8, 0.06, dx)
    xi = np.empty(n)
    rbf.basis(S, -5.0, 5.0, 1.5, xi)
    theta = x[off:]
    assert out == pytest.approx(theta @ xi, rel=1e-12, abs=1e-15)
    np.testing.assert_allclose(dx[off:], 1.8 * (xi * S - 0.06 * theta), rtol=1e-12, atol=1e-15)
    assert np.all(dx[:off] == 0)


@pytest.mark.parametrize("n", [1, 11, 21])
@pytest.mark.parametrize("S1,S3", [(-3.3, 0.2), (0.0, 0.0), (6.0, -7.5), (45.0, 0.1), (-1e3, 2.0)])
def test_both_networks_in_one_pass_equal_two_single_passes(n, S1, S3):
    rng = np.random.default_rng(7 * n)
    off1, off2 = 8, 8 + n
    x = rng.normal(size=off1 + 2 * n)
    mu0, h, inv, q = rbf_constants(Rbf(nodes=n))
    dx_a, dx_b = np.zeros_like(x), np.zeros_like(x)
    f1, f2 = rbf.two_networks(S1, S3, x, off1, off2, n, mu0, h, inv, q, 1.8, 0.06, 1.2, 0.05, dx_a)
    g1 = rbf.output_and_adapt(S1, x, off1, n, mu0, h, inv, q, 1.8, 0.06, dx_b)
    g2 = rbf.output_and_adapt(S3, x, off2, n, mu0, h, inv, q, 1.2, 0.05, dx_b)
    assert f1 == pytest.approx(g1, rel=1e-12, abs=1e-300)
    assert f2 == pytest.approx(g2, rel=1e-12, abs=1e-300)
    np.testing.assert_allclose(dx_a, dx_b, rtol=1e-12, atol=1e-300)
