r"""Coefficients (2) of the state model (3) from the physical parameters of (1): plain
Python, importable without numba (the scenario checks and warnings use them).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Coefficients:
    r"""Coefficients (2) of the state model (3).

    .. math::
        a_1 = -\frac{2}{M r^2 + 2 I_w},\quad b_1 = \frac{r}{M r^2 + 2 I_w},\quad
        a_2 = -\frac{2 L^2}{I_v r^2 + 2 I_w L^2},\quad b_2 = \frac{r L}{I_v r^2 + 2 I_w L^2}
    """

    a1: float
    b1: float
    a2: float
    b2: float


def coefficients(M: float, r: float, Iw: float, Iv: float, L: float) -> Coefficients:
    """(2) from the physical parameters of (1)."""
    den1 = M * r**2 + 2.0 * Iw
    den2 = Iv * r**2 + 2.0 * Iw * L**2
    return Coefficients(a1=-2.0 / den1, b1=r / den1, a2=-2.0 * L**2 / den2, b2=r * L / den2)
