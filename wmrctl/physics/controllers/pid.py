r"""Model-free PI on the velocity and PID on the heading, with the decoupling (4) of
Luo et al. (2014) and anti-windup by back-calculation: a classical baseline.

Textbook form: Åström & Murray, *Feedback Systems*, 2nd ed. (2021), ch. 11 (PID control:
integrator windup and back-calculation; the filtered derivative); Åström & Hägglund,
*Advanced PID Control* (2006), ch. 3 (windup; the tracking time constant :math:`T_t`).

Errors are reference minus measurement.  Velocity, PI:

.. math::
    e_v = v_d - v,\qquad u_1 = K_{p,v}\,e_v + K_{i,v}\,i_v

Heading, PID with the heading input :math:`w = u_1 - 2u_2` of (3)-(4) (the plant reads
:math:`\dot\omega = a_2c\,\omega + b_2k\,w + d`); the derivative of the error,
:math:`\dot e_\phi = \dot\phi_d - \omega` (the reference's derivative and the measured
heading rate), passes a first-order filter :math:`T_f\dot D + D = K_{d}\dot e_\phi`,
:math:`D(0) = 0` (no derivative kick at the start):

.. math::
    e_\phi = \phi_d - \phi,\qquad w = K_{p,\phi}\,e_\phi + K_{i,\phi}\,i_\phi + D,\qquad
    u_2 = \frac{u_1 - w}{2}

Saturation and back-calculation: the wheel voltages :math:`u_r = (u_1 + w)/2`,
:math:`u_l = (u_1 - w)/2` of (4) are clipped to :math:`\pm u_{\max}`, giving
:math:`\bar u_1 = \bar u_r + \bar u_l`, :math:`\bar w = \bar u_r - \bar u_l`; each integrator
is driven back by the excess of its channel with the tracking time :math:`T_t`
(:math:`T_t = T_i = K_p/K_i` for the PI, :math:`T_t = \sqrt{T_i T_d}` with
:math:`T_d = K_d/K_p` for the PID, Åström & Hägglund's rules of thumb):

.. math::
    \dot i_v = e_v + \frac{\bar u_1 - u_1}{K_{i,v} T_{t,v}} = e_v + \frac{\bar u_1 - u_1}{K_{p,v}},\qquad
    \dot i_\phi = e_\phi + \frac{\bar w - w}{\sqrt{K_{i,\phi} K_{d}}}

The law returns the clipped :math:`(\bar u_1, \bar u_2 = \bar u_l)`.
"""
from __future__ import annotations

import math

from ..jit import njit

STATES = {"i_v": 0.0, "i_phi": 0.0, "d_phi": 0.0}  # the integrals of e_v, e_phi; the filtered derivative term D
S_IV, S_IPHI, S_D = 0, 1, 2
# p: the fields of wmrctl.scenario.baselines.PID in order
P_KPV, P_KIV, P_KPPHI, P_KIPHI, P_KDPHI, P_TF, P_UMAX = 0, 1, 2, 3, 4, 5, 6


@njit(cache=True)
def law(t, x, r, m, s, p, ds):
    r"""PI on v, PID on phi, decoupling (4), back-calculation; returns ``(u1, u2)``, writes ``ds``.

    t : time (s); x : [v, phi, omega]; r : [v_d, v_d', v_d'', phi_d, phi_d', phi_d''];
    m : nominal [a1c, b1k, a2c, b2k] (unused: the law is model-free); s : [i_v, i_phi, d_phi];
    p : [kp_v, ki_v, kp_phi, ki_phi, kd_phi, tf, u_max]; ds : the rates of s.
    """
    kp_v = p[P_KPV]
    ki_v = p[P_KIV]
    kp_phi = p[P_KPPHI]
    ki_phi = p[P_KIPHI]
    kd = p[P_KDPHI]
    u_max = p[P_UMAX]
    e_v = r[0] - x[0]
    e_phi = r[3] - x[1]
    e_phi_dot = r[4] - x[2]
    u1 = kp_v * e_v + ki_v * s[S_IV]
    w = kp_phi * e_phi + ki_phi * s[S_IPHI] + s[S_D]
    # (4): wheel voltages, clipped to the driver's limit
    u_r = min(max(0.5 * (u1 + w), -u_max), u_max)
    u_l = min(max(0.5 * (u1 - w), -u_max), u_max)
    u1_bar = u_r + u_l
    w_bar = u_r - u_l
    ds[S_IV] = e_v + (u1_bar - u1) / kp_v
    ds[S_IPHI] = e_phi + (w_bar - w) / math.sqrt(ki_phi * kd)
    ds[S_D] = (kd * e_phi_dot - s[S_D]) / p[P_TF]
    return u1_bar, u_l
