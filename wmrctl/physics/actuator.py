r"""Actuator saturation at the plant input (project's addition, not in the paper).

The controller computes the wheel voltages :math:`u_r, u_l` of the decoupling (4)
unsaturated; the plant (3) sees

.. math::
    (A1)\quad \bar u_r = \min(\max(u_r, u_{r,\min}), u_{r,\max}),\qquad
    \bar u_l = \min(\max(u_l, u_{l,\min}), u_{l,\max})

with per-wheel limits (symmetric, :math:`u_{\min} = -u_{\max}`, or not).  With
``freeze_adaptation`` the adaptive laws (26), (33) of theta1_hat, theta2_hat and k_hat are
held while a wheel saturates (a simple anti-windup, (A2): :math:`\dot{\hat\theta} = 0,
\dot{\hat k} = 0` while :math:`\bar u \ne u`).
"""
from __future__ import annotations

from .jit import njit
from .slots import P_FREEZE_HI, P_FREEZE_LO, P_UL_MAX, P_UL_MIN, P_UR_MAX, P_UR_MIN


@njit(cache=True, inline="always")
def saturate(u_r, u_l, p):
    """(A1) returns ``(u_r applied, u_l applied, saturated)``."""
    ar = min(max(u_r, p[P_UR_MIN]), p[P_UR_MAX])
    al = min(max(u_l, p[P_UL_MIN]), p[P_UL_MAX])
    return ar, al, (ar != u_r) or (al != u_l)


@njit(cache=True, inline="always")
def freeze_adaptation(dx, p):
    """(A2) zero the rates of the controller's adaptive states (k_hat and every theta_hat
    entry of NNDSC), ``dx[P_FREEZE_LO:P_FREEZE_HI]``."""
    for j in range(int(p[P_FREEZE_LO]), int(p[P_FREEZE_HI])):
        dx[j] = 0.0
