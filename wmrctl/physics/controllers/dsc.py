r"""Conventional, model-based DSC: (34), (28), (29), (35) of Luo et al. (2014).

Uses the nominal a1 c, b1 k, a2 c, b2 k.  The printed (35) contains the disturbance
error d~, which no controller can know; it is left out here (a conventional DSC has no
disturbance term; with the observer on, the compensation (20)-(22) plays that role).

.. math::
    u_1 = \frac{1}{b_1 k}\left(-k_1 S_1 - a_1 c x_1 + \dot y_d\right),\qquad
    u_{ND} = \frac{1}{2 b_2 k}\left(k_3 S_3 + a_2 c x_3 + b_2 k u_1 - \dot\alpha_f\right)

States: the filter alpha_f (29), alpha_f(0) = alpha(0) (:func:`.common.init_filter`).
"""
from __future__ import annotations

from ..jit import njit
from .common import filter_rate, virtual_control

STATES = {"alpha_f": 0.0}
# p: the fields of wmrctl.scenario.controllers.DSC in order
P_K1, P_K2, P_K3, P_TAU = 0, 1, 2, 3


@njit(cache=True)
def law(t, x, r, m, s, p, ds):
    """Return ``(u1, u_ND)`` and write alpha_f' into ``ds``."""
    # (23) velocity surface
    S1 = x[0] - r[0]
    # (34) velocity control
    u1 = (-p[P_K1] * S1 - m[0] * x[0] + r[1]) / m[1]
    # (28) virtual control and (29) filter
    alpha = virtual_control(x, r, p[P_K2])
    alpha_f_dot = filter_rate(alpha, s[0], p[P_TAU])
    ds[0] = alpha_f_dot
    # (30) heading-rate surface
    S3 = x[2] - s[0]
    # (35) without d~
    b2k = m[3]
    u_nd = (p[P_K3] * S3 + m[2] * x[2] + b2k * u1 - alpha_f_dot) / (2.0 * b2k)
    return u1, u_nd
