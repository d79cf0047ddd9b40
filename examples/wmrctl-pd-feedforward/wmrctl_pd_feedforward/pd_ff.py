r"""PD with feedforward on the nominal model: an example wmrctl controller plug-in.

Velocity: the model's inverse for the reference plus a proportional term,
:math:`u_1 = (\dot v_d - a_1c\,v_d + k_v(v_d - v))/b_1k`.  Heading: the same for the
heading input :math:`w = u_1 - 2u_2` of the decoupling (4), a PD on the heading error
with the reference's acceleration fed forward,
:math:`w = (\ddot\phi_d - a_2c\,\dot\phi_d + k_p e_\phi + k_d \dot e_\phi + k_i z)/b_2k`
with :math:`e_\phi = \phi_d - \phi`, :math:`\dot e_\phi = \dot\phi_d - \omega` and
:math:`\dot z = e_\phi` (the integral, off with ``ki = 0``, the default).
"""
from numba import njit
from pydantic import BaseModel, Field

ID = "pd-ff"


class Params(BaseModel):
    """Gains of the PD with feedforward (the law's p, in this order)."""

    kv: float = Field(4.0, gt=0, description="Velocity gain (1/s).")
    kp: float = Field(64.0, gt=0, description="Heading proportional gain (1/s^2): the error's natural frequency squared.")
    kd: float = Field(16.0, gt=0, description="Heading derivative gain (1/s): twice the damping times the frequency.")
    ki: float = Field(0.0, ge=0, description="Heading integral gain (1/s^3); 0: a plain PD.")


STATES = {"z_phi": 0.0}  # the integral of the heading error


@njit(cache=True)
def law(t, x, r, m, s, p, ds):
    kv, kp, kd, ki = p[0], p[1], p[2], p[3]
    u1 = (r[1] - m[0] * r[0] + kv * (r[0] - x[0])) / m[1]
    e_phi = r[3] - x[1]
    w = (r[5] - m[2] * r[4] + kp * e_phi + kd * (r[4] - x[2]) + ki * s[0]) / m[3]
    ds[0] = e_phi
    return u1, 0.5 * (u1 - w)
