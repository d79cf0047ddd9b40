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

(P2) is :func:`project`, which the engine applies after every step; within an RK4 step the law
uses the clamped value, so the stages never see k_hat outside the interval either.
"""
from __future__ import annotations

from .. import rbf
from ..jit import njit
from .common import filter_rate, virtual_control

# states: alpha_f, k_hat, theta1_hat[l], theta2_hat[l] (wmrctl.scenario.controllers.NNDSC)
S_ALPHA_F, S_KHAT, S_TH = 0, 1, 2
# p: k1, k2, k3, tau, m1, m2, m3, eta1, eta2, eta3, eps, then the RBF constants (first
# centre, spacing, 1/sigma^2, recurrence factor) and the projection (on, k_min, k_max)
(P_K1, P_K2, P_K3, P_TAU, P_M1, P_M2, P_M3, P_ETA1, P_ETA2, P_ETA3, P_EPS,
 P_MU0, P_H, P_INV, P_Q, P_KPROJ, P_K_MIN, P_K_MAX) = range(18)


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
def law(t, x, r, m, s, p, ds):
    """Return ``(u1, u_ND)``; write the rates of alpha_f, k_hat, theta1_hat, theta2_hat.

    theta1_hat is ``s[2:2 + l]``, theta2_hat the next l entries, read by index; the basis
    is generated on the fly, never stored.  b1, b2 are the nominal ``m[5]``, ``m[7]``.
    """
    n = (s.shape[0] - S_TH) // 2
    o2 = S_TH + n         # theta2_hat offset
    o1 = o2 - n           # theta1_hat offset, S_TH (a variable: numba compiles a callee
    #                       once per constant argument value, and the networks would twice)
    k_hat = s[S_KHAT]
    if p[P_KPROJ] == 1.0:
        k_hat = min(max(k_hat, p[P_K_MIN]), p[P_K_MAX])
    gain = k_hat / (k_hat * k_hat + p[P_EPS])

    # (23) velocity surface S1 and (30) heading-rate surface S3
    S1 = x[0] - r[0]
    S3 = x[2] - s[S_ALPHA_F]
    # (7), (8) theta1_hat^T xi_1(S1), theta2_hat^T xi_2(S3), with the weight laws
    # (26) theta1_hat' = eta1 (xi_1 S1 - m1 theta1_hat), (33) theta2_hat' = eta2 (xi_2 S3 - m2 theta2_hat)
    f1_hat, f2_hat = rbf.two_networks(S1, S3, s, o1, o2, n, p[P_MU0], p[P_H], p[P_INV], p[P_Q],
                                      p[P_ETA1], p[P_M1], p[P_ETA2], p[P_M2], ds)
    # (25) velocity control
    u1 = gain / m[5] * (-f1_hat - p[P_K1] * S1)
    # (26)/(33) k_hat law
    ds[S_KHAT] = k_hat_rate(S1, u1, s[S_KHAT], p)
    # (28) virtual control and (29) filter
    alpha = virtual_control(x, r, p[P_K2])
    alpha_f_dot = filter_rate(alpha, s[S_ALPHA_F], p[P_TAU])
    ds[S_ALPHA_F] = alpha_f_dot
    b2 = m[7]
    # (32) heading control
    u_nd = gain / (2.0 * b2) * (f2_hat + p[P_K3] * S3 + b2 * k_hat * u1 - alpha_f_dot)
    return u1, u_nd


@njit(cache=True)
def project(s, p):
    """(P2) project's safeguard: the k_hat state itself stays in [k_min, k_max]."""
    if p[P_KPROJ] == 1.0:
        s[S_KHAT] = min(max(s[S_KHAT], p[P_K_MIN]), p[P_K_MAX])
