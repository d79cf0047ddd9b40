r"""Sliding-mode control with a boundary layer on the nominal model of (3) of Luo et al.
(2014): a robust baseline.

Slotine & Li, *Applied Nonlinear Control* (1991), ch. 7: 7.1, the sliding surface
:math:`s = (d/dt + \lambda)^{n-1}\tilde x`, the equivalent control :math:`\hat u` that
makes :math:`\dot s = 0` on the model, the switching term :math:`K\,\mathrm{sgn}(s)` for
the sliding condition :math:`\tfrac12\,d(s^2)/dt \le -\eta|s|` and its reaching time;
7.2, the boundary layer: :math:`\mathrm{sgn}(s)` replaced by :math:`\mathrm{sat}(s/\Phi)`.

Velocity (first order, :math:`n = 1`), with the nominal :math:`a_1c, b_1k`:

.. math::
    s_1 = v - v_d,\qquad
    u_1 = \frac{1}{b_1k}\left(-a_1c\,v + \dot v_d - K_1\,\mathrm{sat}(s_1/\Phi_1)\right)

Heading (second order, :math:`n = 2`), on the heading input :math:`w = u_1 - 2u_2` of
(3)-(4), with the nominal :math:`a_2c, b_2k`:

.. math::
    s_2 = \dot{\tilde\phi} + \lambda\tilde\phi = (\omega - \dot\phi_d) + \lambda(\phi - \phi_d),\qquad
    w = \frac{1}{b_2k}\left(-a_2c\,\omega + \ddot\phi_d - \lambda(\omega - \dot\phi_d)
        - K_2\,\mathrm{sat}(s_2/\Phi_2)\right),\qquad u_2 = \frac{u_1 - w}{2}

On a plant whose dynamics differ from the model by :math:`\Delta_i` (in :math:`\dot s_i`),
:math:`|\Delta_i| \le K_i - \eta_i` gives the sliding condition outside the layer, so :math:`|s_i|` reaches
:math:`\Phi_i` within :math:`t_r \le |s_i(0)|/\eta_i` and stays inside.  No states.
"""
from __future__ import annotations

from ..jit import njit

STATES: dict[str, float] = {}
# p: the fields of wmrctl.scenario.baselines.SMC in order
P_K1, P_PHI1, P_LAM, P_K2, P_PHI2 = 0, 1, 2, 3, 4


@njit(cache=True)
def law(t, x, r, m, s, p, ds):
    r"""Boundary-layer SMC on the nominal model; returns ``(u1, u2)``; no states (``ds`` untouched).

    t : time (s); x : [v, phi, omega]; r : [v_d, v_d', v_d'', phi_d, phi_d', phi_d''];
    m : nominal [a1c, b1k, a2c, b2k]; s, ds : empty; p : [K1, Phi1, lam, K2, Phi2].
    """
    v = x[0]
    w_rate = x[2]
    lam = p[P_LAM]
    # the velocity surface (n = 1)
    s1 = v - r[0]
    sat1 = min(max(s1 / p[P_PHI1], -1.0), 1.0)
    u1 = (-m[0] * v + r[1] - p[P_K1] * sat1) / m[1]
    # the heading surface (n = 2)
    e_omega = w_rate - r[4]
    s2 = e_omega + lam * (x[1] - r[3])
    sat2 = min(max(s2 / p[P_PHI2], -1.0), 1.0)
    w = (-m[2] * w_rate + r[5] - lam * e_omega - p[P_K2] * sat2) / m[3]
    return u1, 0.5 * (u1 - w)
