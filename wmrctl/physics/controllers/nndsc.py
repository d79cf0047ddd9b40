r"""RBF neural-network DSC: (25), (26), (28), (29), (32), (33) of Luo et al. (2014).

.. math::
    u_1 &= \frac{\hat k}{(\hat k^2+\varepsilon) b_1}\left(-\hat\theta_1^T\xi_1(S_1) - k_1 S_1\right) \\
    \dot{\hat\theta}_1 &= \eta_1(\xi_1 S_1 - m_1\hat\theta_1),\qquad
    \dot{\hat k} = \eta_3(S_1 u_1 - m_3 \hat k) \\
    u_{ND} &= \frac{\hat k}{(\hat k^2+\varepsilon) 2 b_2}
        \left(\hat\theta_2^T\xi_2(S_3) + k_3 S_3 + b_2\hat k u_1 - \dot\alpha_f\right) \\
    \dot{\hat\theta}_2 &= \eta_2(\xi_2 S_3 - m_2\hat\theta_2)

b1 and b2 are nominal.  As printed, (26) drives k_hat to the attracting equilibrium
k_hat = 0 (see docs/paper.md); the project's safeguard ``k_projection`` (on by default;
configs/paper/ pins the printed law) keeps k_hat in [k_min, k_max]:

.. math::
    (P1)\quad \dot{\hat k} = 0 \text{ if } (\hat k \le k_{\min} \wedge \eta_3(S_1u_1 - m_3\hat k) < 0)
    \vee (\hat k \ge k_{\max} \wedge \eta_3(S_1u_1 - m_3\hat k) > 0),\qquad
    (P2)\quad \hat k \leftarrow \min(\max(\hat k, k_{\min}), k_{\max}) \text{ after every step}

(P2) is applied by the engine (``rk4_core``, ``sampled_core``); within an RK4 step the law
uses the clamped value, so the stages never see k_hat outside the interval either.
"""
from __future__ import annotations

from .. import rbf
from ..jit import njit
from ..slots import (
    N_FIXED, P_B1, P_B2, P_EPS, P_ETA1, P_ETA2, P_ETA3, P_K1, P_K3, P_K_MAX, P_K_MIN,
    P_KPROJ, P_M1, P_M2, P_M3, P_RBF_H, P_RBF_INV, P_RBF_MU0, P_RBF_Q, X_ALPHA_F, X_K_HAT,
    X_OMEGA, X_V,
)
from .common import filter_rate, virtual_control


@njit(cache=True, inline="always")
def k_hat_rate(S1, u1, k_hat, p):
    """(26)/(33) k_hat' = eta3 (S1 u1 - m3 k_hat), with the optional projection."""
    rate = p[P_ETA3] * (S1 * u1 - p[P_M3] * k_hat)
    if p[P_KPROJ] == 1.0:
        # (P1) project's safeguard, not in the paper: keep k_hat inside [k_min, k_max]
        if (k_hat <= p[P_K_MIN] and rate < 0.0) or (k_hat >= p[P_K_MAX] and rate > 0.0):
            rate = 0.0
    return rate


@njit(cache=True)
def law(t, x, p, yd, yd_dot, yr, yr_dot, dx):
    """Return ``(u1, u_ND)``; write the rates of alpha_f, k_hat, theta1_hat, theta2_hat.

    theta1_hat is ``x[N_FIXED:N_FIXED + l]``, theta2_hat the next l entries, read by
    index; the basis is generated on the fly, never stored.
    """
    n = (x.shape[0] - N_FIXED) // 2
    o2 = N_FIXED + n      # theta2_hat offset
    o1 = o2 - n           # theta1_hat offset, N_FIXED (a variable: numba compiles a callee
    #                       once per constant argument value, and the networks would twice)
    k_hat = x[X_K_HAT]
    if p[P_KPROJ] == 1.0:
        k_hat = min(max(k_hat, p[P_K_MIN]), p[P_K_MAX])
    gain = k_hat / (k_hat * k_hat + p[P_EPS])
    mu0 = p[P_RBF_MU0]
    h = p[P_RBF_H]
    inv = p[P_RBF_INV]
    q = p[P_RBF_Q]

    # (23) velocity surface S1 and (30) heading-rate surface S3
    S1 = x[X_V] - yd
    S3 = x[X_OMEGA] - x[X_ALPHA_F]
    # (7), (8) theta1_hat^T xi_1(S1), theta2_hat^T xi_2(S3), with the weight laws
    # (26) theta1_hat' = eta1 (xi_1 S1 - m1 theta1_hat), (33) theta2_hat' = eta2 (xi_2 S3 - m2 theta2_hat)
    f1_hat, f2_hat = rbf.two_networks(S1, S3, x, o1, o2, n, mu0, h, inv, q,
                                      p[P_ETA1], p[P_M1], p[P_ETA2], p[P_M2], dx)
    # (25) velocity control
    u1 = gain / p[P_B1] * (-f1_hat - p[P_K1] * S1)
    # (26)/(33) k_hat law
    dx[X_K_HAT] = k_hat_rate(S1, u1, x[X_K_HAT], p)
    # (28) virtual control and (29) filter
    alpha = virtual_control(x, p, yr, yr_dot)
    alpha_f_dot = filter_rate(x, p, alpha)
    dx[X_ALPHA_F] = alpha_f_dot
    b2 = p[P_B2]
    # (32) heading control
    u_nd = gain / (2.0 * b2) * (f2_hat + p[P_K3] * S3 + b2 * k_hat * u1 - alpha_f_dot)
    return u1, u_nd
