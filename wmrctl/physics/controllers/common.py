r"""Laws shared by DSC and NNDSC: the heading virtual control (28) and filter (29).

.. math::
    S_2 = x_2 - y_r,\quad \alpha = -k_2 S_2 + \dot y_r,\quad
    \tau\dot\alpha_f + \alpha_f = \alpha,\ \alpha_f(0) = \alpha(0)
"""
from __future__ import annotations

from ..jit import njit
from ..slots import P_K2, P_TAU, X_ALPHA_F, X_PHI


@njit(cache=True, inline="always")
def virtual_control(x, p, yr, yr_dot):
    """(27)-(28): alpha = -k2 S2 + yr', with S2 = x2 - yr."""
    S2 = x[X_PHI] - yr
    return -p[P_K2] * S2 + yr_dot


@njit(cache=True, inline="always")
def filter_rate(x, p, alpha):
    """(29) first-order filter: tau * alpha_f' + alpha_f = alpha, returns alpha_f'."""
    return (alpha - x[X_ALPHA_F]) / p[P_TAU]
