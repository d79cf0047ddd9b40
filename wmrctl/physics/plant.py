r"""Plant of Luo, Wu, Liu, Guan (2014), "Wheeled Mobile Robot RBFNN Dynamic Surface
Control Based on Disturbance Observer", ISRN Applied Mathematics, doi:10.1155/2014/634936.

Physical model (1), coefficients (2), state model (3) and the decoupling (4)-(6).
The plant uses the *true* k and c (nominal values times ``k_scale`` and ``c_scale``,
the paper's 5.2); controllers and observer only ever see the nominal ones.
"""
from __future__ import annotations

import numpy as np

from .coefficients import Coefficients, coefficients  # noqa: F401 - (2), numba-free
from .jit import njit
from .slots import (
    P_A1C_TRUE, P_A2C_TRUE, P_B1K_TRUE, P_B2K_TRUE, P_PATH, X_OMEGA, X_PHI, X_POSX, X_POSY,
    X_V,
)


def drive_gain(i: float, km: float, Ra: float) -> float:
    """(1) driving gain k = i * km / Ra."""
    return i * km / Ra


def decouple(u1, u2):
    """(4) u_r = u1 - u2, u_l = u2 (works on scalars and arrays)."""
    return u1 - u2, u2


def coupled_rhs(x, u_r, u_l, d, M, r, Iw, Iv, L, k, c):
    r"""(1) written in physical form, for checking (3)-(6): returns (v', phi'').

    .. math::
        \dot v = -\frac{2c}{Mr^2+2I_w} v + \frac{kr}{Mr^2+2I_w}(u_r+u_l),\quad
        \ddot\phi = -\frac{2cL^2}{I_v r^2+2I_wL^2}\dot\phi + \frac{krL}{I_v r^2+2I_wL^2}(u_r-u_l) + d
    """
    den1 = M * r**2 + 2.0 * Iw
    den2 = Iv * r**2 + 2.0 * Iw * L**2
    v_dot = -2.0 * c / den1 * x[..., X_V] + k * r / den1 * (u_r + u_l)
    w_dot = -2.0 * c * L**2 / den2 * x[..., X_OMEGA] + k * r * L / den2 * (u_r - u_l) + d
    return v_dot, w_dot


@njit(cache=True)
def plant_rhs(t, x, u, p, dx):
    r"""State model (3) plus the path, for one scenario; writes into ``dx``.

    ``u = [u_r, u_l, d]``: wheel inputs after the decoupling (4) and the lumped
    disturbance of the heading channel.

    .. math::
        \dot x_1 = a_1 c x_1 + b_1 k (u_r + u_l),\quad \dot x_2 = x_3,\quad
        \dot x_3 = a_2 c x_3 + b_2 k (u_r - u_l) + d,\quad
        \dot X = x_1\cos x_2,\quad \dot Y = x_1 \sin x_2
    """
    u_r = u[0]
    u_l = u[1]
    d = u[2]
    v = x[X_V]
    phi = x[X_PHI]
    w = x[X_OMEGA]
    # (3) velocity channel
    dx[X_V] = p[P_A1C_TRUE] * v + p[P_B1K_TRUE] * (u_r + u_l)
    # (3) heading channel, d the lumped disturbance
    dx[X_PHI] = w
    dx[X_OMEGA] = p[P_A2C_TRUE] * w + p[P_B2K_TRUE] * (u_r - u_l) + d
    # path in the plane (not in the paper): x' = v cos(phi), y' = v sin(phi); it feeds
    # nothing back, so runs that will not show it (sweeps without time series) skip it
    if p[P_PATH] == 1.0:
        dx[X_POSX] = v * np.cos(phi)
        dx[X_POSY] = v * np.sin(phi)
    else:
        dx[X_POSX] = 0.0
        dx[X_POSY] = 0.0
