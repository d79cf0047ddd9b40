r"""Nonlinear disturbance observer (10)-(19) and compensation (20)-(22), Luo et al. (2014).

The observer knows only the nominal model: a2*c and b2*k below are nominal, so any
plant mismatch lands in d_hat.  With p(X) = c1 x2 + c2 x3 (18) (the paper reuses the
symbol u2 for this function in (13)-(18); it is not the control input u2):

.. math::
    \hat d = Z + c_1 x_2 + c_2 x_3,\qquad
    \dot Z = -c_1 x_3 + c_2\left[-a_2 c x_3 - b_2 k u_1 + 2 b_2 k u_2 - Z - c_1 x_2 - c_2 x_3\right]

so that, on the exact model, :math:`\dot{\hat d} = c_2 (d - \hat d)`: the estimation
error decays at rate c2 under a constant disturbance.  The observer is a component of
its own: any controller (``dsc-obs``, ``nndsc-obs``) uses it through :func:`compensation`.
"""
from __future__ import annotations

from .jit import njit
from .slots import P_A2, P_B2, P_C, P_C1, P_C2, P_K, X_OMEGA, X_PHI, X_Z


@njit(cache=True, inline="always")
def d_hat(x, p):
    """(19) first line: d_hat = Z + c1 x2 + c2 x3."""
    return x[X_Z] + p[P_C1] * x[X_PHI] + p[P_C2] * x[X_OMEGA]


@njit(cache=True, inline="always")
def Z_dot(x, u1, u2, p):
    """(19) second line, with the nominal a2 c and b2 k; u2 is the applied control input."""
    c1 = p[P_C1]
    c2 = p[P_C2]
    a2c = p[P_A2] * p[P_C]
    b2k = p[P_B2] * p[P_K]
    x2 = x[X_PHI]
    x3 = x[X_OMEGA]
    Z = x[X_Z]
    return -c1 * x3 + c2 * (-a2c * x3 - b2k * u1 + 2.0 * b2k * u2 - Z - c1 * x2 - c2 * x3)


@njit(cache=True, inline="always")
def Z0(x, p, d_hat0):
    """Initial Z that makes d_hat(0) = d_hat0 (the paper gives no initial value)."""
    return d_hat0 - p[P_C1] * x[X_PHI] - p[P_C2] * x[X_OMEGA]


@njit(cache=True, inline="always")
def compensation(dh, k_used, p):
    """(21) u_D = -d_hat / (2 b2 k); the control applied is u2 = u_ND - u_D (20)."""
    return -dh / (2.0 * p[P_B2] * k_used)
