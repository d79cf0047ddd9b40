r"""Gaussian RBF network (7), (8) of Luo et al. (2014) on a scalar input.

.. math::
    f_m(\theta, z) = \theta^T \xi(z),\qquad
    \xi_i(z) = \exp\left[-\frac{(z-\mu_i)^2}{\sigma^2}\right],\quad i = 1..l

with centres ``mu_i`` spread uniformly over ``[mu_min, mu_max]`` (the paper: [-5, 5],
sigma = 1.5).
"""
from __future__ import annotations

import numpy as np

from ._jit import njit


@njit(cache=True)
def centres(mu_min, mu_max, n):
    """Uniformly spread centres, as ``numpy.linspace(mu_min, mu_max, n)``."""
    out = np.empty(n)
    if n == 1:
        out[0] = 0.5 * (mu_min + mu_max)
        return out
    h = (mu_max - mu_min) / (n - 1)
    for i in range(n):
        out[i] = mu_min + i * h
    return out


@njit(cache=True)
def basis(z, mu_min, mu_max, sigma, xi):
    """(8) fill ``xi`` with the Gaussian basis at ``z``; returns nothing."""
    n = xi.shape[0]
    h = 0.0 if n == 1 else (mu_max - mu_min) / (n - 1)
    inv = 1.0 / (sigma * sigma)
    for i in range(n):
        mu = 0.5 * (mu_min + mu_max) if n == 1 else mu_min + i * h
        e = z - mu
        xi[i] = np.exp(-e * e * inv)


@njit(cache=True)
def output(theta, xi):
    """(7) theta^T xi."""
    s = 0.0
    for i in range(xi.shape[0]):
        s += theta[i] * xi[i]
    return s
