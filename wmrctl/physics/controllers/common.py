r"""Laws shared by DSC and NNDSC: the heading virtual control (28) and filter (29).

.. math::
    S_2 = x_2 - y_r,\quad \alpha = -k_2 S_2 + \dot y_r,\quad
    \tau\dot\alpha_f + \alpha_f = \alpha,\ \alpha_f(0) = \alpha(0)
"""
from __future__ import annotations

from ..jit import njit


@njit(cache=True, inline="always")
def virtual_control(x, r, k2):
    """(27)-(28): alpha = -k2 S2 + yr', with S2 = x2 - yr (``r`` the law's references)."""
    S2 = x[1] - r[3]
    return -k2 * S2 + r[4]


@njit(cache=True, inline="always")
def filter_rate(alpha, alpha_f, tau):
    """(29) first-order filter: tau * alpha_f' + alpha_f = alpha, returns alpha_f'."""
    return (alpha - alpha_f) / tau


@njit(cache=True)
def init_filter(x, r, m, s, p):
    """(29) alpha_f(0) = alpha(0): the initial state of the filter, ``s[0]``, with k2 = ``p[1]``."""
    s[0] = virtual_control(x, r, p[1])
