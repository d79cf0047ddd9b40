r"""Integrator backstepping on the nominal model of (3) of Luo et al. (2014): the law DSC
is derived from, without the first-order filter (29).

Krstić, Kanellakopoulos & Kokotović, *Nonlinear and Adaptive Control Design* (1995),
ch. 2 (integrator backstepping); Khalil, *Nonlinear Systems*, 3rd ed. (2002), 14.3
(backstepping): for :math:`\dot\eta = f + g\xi`, :math:`\dot\xi = f_a + g_a u` with a
stabilising :math:`\xi = \phi(\eta)` and Lyapunov :math:`V(\eta)`,

.. math::
    u = \frac{1}{g_a}\left[\frac{\partial\phi}{\partial\eta}(f + g\xi)
        - \frac{\partial V}{\partial\eta}g - k(\xi - \phi(\eta)) - f_a\right].

Velocity, as DSC's (34) (the surface (23), one step, nothing to differentiate):

.. math::
    S_1 = v - v_d,\qquad u_1 = \frac{1}{b_1k}\left(-k_1S_1 - a_1c\,v + \dot v_d\right)

Heading, two steps.  The virtual control (28), :math:`\alpha = -k_2S_2 + \dot\phi_d` with
:math:`S_2 = \phi - \phi_d`, is used itself (no filter (29)), so its derivative is
computed along the plant, which needs the measured :math:`\omega` and :math:`\ddot\phi_d`
(the explosion of complexity DSC removes: one more term per step of a longer chain):

.. math::
    S_3 = \omega - \alpha,\qquad \dot\alpha = -k_2(\omega - \dot\phi_d) + \ddot\phi_d,\qquad
    u_2 = \frac{1}{2b_2k}\left(k_3S_3 + S_2 + a_2c\,\omega + b_2k\,u_1 - \dot\alpha\right)

The :math:`S_2` term is Khalil's :math:`-\partial V/\partial\eta\,g` with
:math:`V_2 = S_2^2/2`: it cancels the cross term :math:`S_2S_3` of :math:`\dot V` (DSC's
(35) has none; its proof bounds the term instead).  On the nominal plant without
disturbance, :math:`V = (S_1^2 + S_2^2 + S_3^2)/2` obeys

.. math::
    \dot V = -k_1S_1^2 - k_2S_2^2 - k_3S_3^2 \le -2\min(k_1, k_2, k_3)\,V.

No states.
"""
from __future__ import annotations

from ..jit import njit

STATES: dict[str, float] = {}
# p: the fields of wmrctl.scenario.baselines.Backstepping in order
P_K1, P_K2, P_K3 = 0, 1, 2


@njit(cache=True)
def law(t, x, r, m, s, p, ds):
    r"""Integrator backstepping, nominal model; returns ``(u1, u2)``; no states (``ds`` untouched).

    t : time (s); x : [v, phi, omega]; r : [v_d, v_d', v_d'', phi_d, phi_d', phi_d''];
    m : nominal [a1c, b1k, a2c, b2k]; s, ds : empty; p : [k1, k2, k3].
    """
    v = x[0]
    omega = x[2]
    k2 = p[P_K2]
    b2k = m[3]
    # (23), (34): the velocity step
    S1 = v - r[0]
    u1 = (-p[P_K1] * S1 - m[0] * v + r[1]) / m[1]
    # (27), (28): the virtual control, unfiltered
    S2 = x[1] - r[3]
    alpha = -k2 * S2 + r[4]
    # its derivative along the plant: d/dt(-k2 (phi - phi_d) + phi_d')
    alpha_dot = -k2 * (omega - r[4]) + r[5]
    # (30) with alpha for alpha_f, and the backstepping cross term S2
    S3 = omega - alpha
    u2 = (p[P_K3] * S3 + S2 + m[2] * omega + b2k * u1 - alpha_dot) / (2.0 * b2k)
    return u1, u2
