import numpy as np
import pytest

from wmrctl import rbf


@pytest.mark.parametrize("n", [1, 5, 11, 21])
def test_basis_is_gaussian_8(n):
    z = 0.37
    xi = np.empty(n)
    rbf.basis(z, -5.0, 5.0, 1.5, xi)
    mu = np.linspace(-5, 5, n) if n > 1 else np.array([0.0])
    np.testing.assert_allclose(xi, np.exp(-(z - mu) ** 2 / 1.5**2), rtol=1e-14)
    np.testing.assert_allclose(rbf.centres(-5.0, 5.0, n), mu)
    theta = np.arange(n, dtype=float)
    assert rbf.output(theta, xi) == pytest.approx(theta @ xi)
