r"""Disturbance d in the heading channel of (3), Luo et al. (2014).

Rows of a disturbance table are ``[type, start, p1, p2, p3, p4]`` and are summed; each
acts from its ``start`` time on:

- friction (51): ``d = -(Fc * sgn(w) + B * w)``, opposing the motion it acts on (``p4 = 0``,
  the default), or ``d = +F`` (``p4 = 1``, for the sign experiment of docs/paper.md); ``w``
  is the heading rate x3 (default, ``p3 = 0``: d lives in the heading channel and Remark 1
  writes d(phi', phi, t)) or the linear velocity x1 (``p3 = 1``); ``p1 = Fc``, ``p2 = B``;
- step: ``d = p1``;
- sine: ``d = p4 + p1 * sin(p2 * t + p3)``.
"""
from __future__ import annotations

import numpy as np

from .jit import njit
from .slots import DIST_FRICTION, DIST_SINE, DIST_STEP, X_OMEGA, X_V


@njit(cache=True)
def disturbance(t, x, table):
    """Sum of the rows of ``table`` (shape ``(n, 6)``) at time ``t`` and state ``x``."""
    d = 0.0
    for j in range(table.shape[0]):
        kind = int(table[j, 0])
        if kind == 0 or t < table[j, 1]:
            continue
        if kind == DIST_FRICTION:
            w = x[X_V] if table[j, 4] == 1.0 else x[X_OMEGA]
            # (51) F = Fc sgn(w) + B w, acting against the motion (d = -F), or d = +F
            if table[j, 5] == 1.0:
                d += table[j, 2] * np.sign(w) + table[j, 3] * w
            else:
                d -= table[j, 2] * np.sign(w) + table[j, 3] * w
        elif kind == DIST_STEP:
            d += table[j, 2]
        elif kind == DIST_SINE:
            d += table[j, 5] + table[j, 2] * np.sin(table[j, 3] * t + table[j, 4])
    return d
