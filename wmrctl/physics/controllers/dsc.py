r"""Conventional, model-based DSC: (34), (28), (29), (35) of Luo et al. (2014).

Uses the nominal a1 c, b1 k, a2 c, b2 k.  The printed (35) contains the disturbance
error d~, which no controller can know; it is left out here (a conventional DSC has no
disturbance term; with the observer on, the compensation (20)-(22) plays that role).

.. math::
    u_1 = \frac{1}{b_1 k}\left(-k_1 S_1 - a_1 c x_1 + \dot y_d\right),\qquad
    u_{ND} = \frac{1}{2 b_2 k}\left(k_3 S_3 + a_2 c x_3 + b_2 k u_1 - \dot\alpha_f\right)
"""
from __future__ import annotations

from ..jit import njit
from ..slots import P_A1, P_A2, P_B1, P_B2, P_C, P_K, P_K1, P_K3, X_ALPHA_F, X_OMEGA, X_V
from .common import filter_rate, virtual_control


@njit(cache=True)
def law(t, x, p, yd, yd_dot, yr, yr_dot, dx):
    """Return ``(u1, u_ND)`` and write alpha_f' into ``dx``."""
    k = p[P_K]
    c = p[P_C]
    # (23) velocity surface
    S1 = x[X_V] - yd
    # (34) velocity control
    u1 = (-p[P_K1] * S1 - p[P_A1] * c * x[X_V] + yd_dot) / (p[P_B1] * k)
    # (28) virtual control and (29) filter
    alpha = virtual_control(x, p, yr, yr_dot)
    alpha_f_dot = filter_rate(x, p, alpha)
    dx[X_ALPHA_F] = alpha_f_dot
    # (30) heading-rate surface
    S3 = x[X_OMEGA] - x[X_ALPHA_F]
    # (35) without d~
    b2k = p[P_B2] * k
    u_nd = (p[P_K3] * S3 + p[P_A2] * c * x[X_OMEGA] + b2k * u1 - alpha_f_dot) / (2.0 * b2k)
    return u1, u_nd
