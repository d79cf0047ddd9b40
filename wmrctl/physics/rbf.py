r"""Gaussian RBF network (7), (8) of Luo et al. (2014) on a scalar input.

.. math::
    f_m(\theta, z) = \theta^T \xi(z),\qquad
    \xi_i(z) = \exp\left[-\frac{(z-\mu_i)^2}{\sigma^2}\right],\quad i = 1..l

with centres ``mu_i`` spread uniformly over ``[mu_min, mu_max]`` (the paper: [-5, 5],
sigma = 1.5).
"""
from __future__ import annotations

import numpy as np

from .jit import njit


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
    """(8) fill ``xi`` with the Gaussian basis at ``z``, one exp per node.

    The reference form of (8); the engine generates the same values by recurrence
    (:func:`output_and_adapt`, :func:`two_networks`), tested against this.
    """
    n = xi.shape[0]
    h = 0.0 if n == 1 else (mu_max - mu_min) / (n - 1)
    inv = 1.0 / (sigma * sigma)
    for i in range(n):
        mu = 0.5 * (mu_min + mu_max) if n == 1 else mu_min + i * h
        e = z - mu
        xi[i] = np.exp(-e * e * inv)


@njit(cache=True)
def output_and_adapt(S, x, offset, n, mu0, h, inv, q, eta, m, dx):
    r"""One network of NNDSC in a single pass: returns (7) :math:`\hat\theta^T\xi(S)` and
    writes the sigma-modified weight law of (26)/(33),
    :math:`\dot{\hat\theta} = \eta(\xi(S)\, S - m\hat\theta)`, into ``dx``.

    ``theta_hat = x[offset:offset + n]``.  The basis (8) is generated without being
    stored, by recurrence from the centre nearest to S: with :math:`e_k = S - \mu_k`,

    .. math::
        \xi_{i\pm1} = \xi_i\, r^\pm_i,\quad
        r^\pm_k = \exp\left[\frac{\pm 2 e_k h - h^2}{\sigma^2}\right],\quad
        r^\pm_{i\pm1} = r^\pm_i\, q,\quad q = e^{-2h^2/\sigma^2}

    so every factor is at most 1 and values far from S underflow gracefully to 0: two exp
    calls instead of one per node, equal to :func:`basis` to about 1e-13 relative (tested).
    """
    if n == 1:
        e = S - mu0
        xi = np.exp(-e * e * inv)
        th = x[offset]
        dx[offset] = eta * (xi * S - m * th)
        return th * xi
    k = int(np.floor((S - mu0) / h + 0.5)) if np.isfinite(S) else 0
    if k < 0:
        k = 0
    elif k > n - 1:
        k = n - 1
    e = S - (mu0 + k * h)
    xk = np.exp(-e * e * inv)
    up = np.exp((2.0 * e * h - h * h) * inv)
    dn = q / up if up > 0.0 else 0.0
    th = x[offset + k]
    out = th * xk
    dx[offset + k] = eta * (xk * S - m * th)
    v = xk
    for i in range(k + 1, n):
        v *= up
        up *= q
        th = x[offset + i]
        out += th * v
        dx[offset + i] = eta * (v * S - m * th)
    v = xk
    for i in range(k - 1, -1, -1):
        v *= dn
        dn *= q
        th = x[offset + i]
        out += th * v
        dx[offset + i] = eta * (v * S - m * th)
    return out


FORWARD_LIMIT = 700.0  # largest (z - mu_0)^2 / sigma^2 for which exp() does not underflow


@njit(cache=True)
def two_networks(S1, S3, x, o1, o2, n, mu0, h, inv, q, eta1, m1, eta2, m2, dx):
    r"""Both networks of NNDSC in one pass: returns (f1_hat, f2_hat) =
    (:math:`\hat\theta_1^T\xi(S_1)`, :math:`\hat\theta_2^T\xi(S_3)`) of (7) and writes the
    weight laws (26), (33) into ``dx`` -- the same values as two calls of
    :func:`output_and_adapt`, computed together so that the two recurrences overlap.

    The recurrence runs upward from the first centre,
    :math:`\xi_{i+1} = \xi_i r_i,\ r_{i+1} = r_i q`, which is exact in exact arithmetic and
    needs :math:`\xi_0` not to underflow; for inputs farther than that from the centres
    (only in runs that are diverging) it falls back to :func:`output_and_adapt`.
    """
    e1 = S1 - mu0
    e3 = S3 - mu0
    if n == 1 or not (e1 * e1 * inv < FORWARD_LIMIT and e3 * e3 * inv < FORWARD_LIMIT):
        f1 = output_and_adapt(S1, x, o1, n, mu0, h, inv, q, eta1, m1, dx)
        f2 = output_and_adapt(S3, x, o2, n, mu0, h, inv, q, eta2, m2, dx)
        return f1, f2
    v1 = np.exp(-e1 * e1 * inv)
    v3 = np.exp(-e3 * e3 * inv)
    r1 = np.exp((2.0 * e1 * h - h * h) * inv)
    r3 = np.exp((2.0 * e3 * h - h * h) * inv)
    f1 = 0.0
    f2 = 0.0
    for i in range(n):
        t1 = x[o1 + i]
        t3 = x[o2 + i]
        f1 += t1 * v1
        f2 += t3 * v3
        dx[o1 + i] = eta1 * (v1 * S1 - m1 * t1)
        dx[o2 + i] = eta2 * (v3 * S3 - m2 * t3)
        v1 *= r1
        v3 *= r3
        r1 *= q
        r3 *= q
    return f1, f2


@njit(cache=True)
def output(theta, xi):
    """(7) theta^T xi."""
    s = 0.0
    for i in range(xi.shape[0]):
        s += theta[i] * xi[i]
    return s
