r"""Reference signals v_d(t) and phi_d(t) with analytic first and second derivatives
(Assumption 2 of Luo et al. 2014 asks for bounded y, y', y'').

Each reference is packed as ``[type, offset, amplitude, omega, phase, t0]``:

- constant: ``y = offset``
- step:     ``y = offset + amplitude * H(t - t0)`` (derivatives 0; the impulse is not fed forward)
- ramp:     ``y = offset + amplitude * max(t - t0, 0)`` (amplitude is the slope)
- sine:     ``y = offset + amplitude * sin(omega * t + phase)``
"""
from __future__ import annotations

import numpy as np

from .jit import njit
from .slots import REF_RAMP, REF_SINE, REF_STEP


@njit(cache=True, inline="always")
def reference(t, p, base):
    """Return ``(y, y', y'')`` of the reference packed at ``p[base:base + 6]``."""
    kind = int(p[base])
    offset = p[base + 1]
    amp = p[base + 2]
    om = p[base + 3]
    phase = p[base + 4]
    t0 = p[base + 5]
    if kind == REF_SINE:
        s = np.sin(om * t + phase)
        c = np.cos(om * t + phase)
        return offset + amp * s, amp * om * c, -amp * om * om * s
    if kind == REF_STEP:
        if t >= t0:
            return offset + amp, 0.0, 0.0
        return offset, 0.0, 0.0
    if kind == REF_RAMP:
        if t >= t0:
            return offset + amp * (t - t0), amp, 0.0
        return offset, 0.0, 0.0
    return offset, 0.0, 0.0
