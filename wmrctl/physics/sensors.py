r"""Measurements the sampled-data controller sees (project's addition, not in the paper).

At controller sample :math:`k` (time :math:`t_k = kT`) the controller reads

.. math::
    (S1)\quad \tilde v_k = v_k + \sigma_v n_{k,0},\quad
    \tilde\varphi_k = \varphi_k + \sigma_\varphi n_{k,1},\quad
    \tilde\omega_k = \omega_k + \sigma_\omega n_{k,2}

with :math:`n_{k,c}` standard normal numbers from a counter-based generator:
a 32-bit integer hash of ``(seed, k, channel)`` (:func:`mix32`, the "lowbias32" finaliser
of C. Wellons, chained over the words of the key) gives two uniforms, and Box-Muller
turns them into one normal, (S2) :math:`n = \sqrt{-2\ln u_1}\cos(2\pi u_2)`.  A number
depends only on its key, never on what was drawn before, so a scenario sees the same
noise whatever batch, chunk or worker runs it.  The arithmetic is int64 with a 32-bit
mask after every product, so the plain-Python copy of the engine gives the same bits.

With encoders (ticks per wheel revolution :math:`N_e`), v and omega come instead from
the quantised wheel angles :math:`q = \lfloor \theta N_e / 2\pi\rfloor \cdot 2\pi/N_e`
of :math:`\theta_{r,l} = (s \pm L(\varphi - \varphi_0))/r` (s the path length) by a
backward difference over one period, (S3):

.. math::
    \tilde v_k = r\,\frac{\Delta q_r + \Delta q_l}{2T},\qquad
    \tilde\omega_k = r\,\frac{\Delta q_r - \Delta q_l}{2LT}

(the mean over the last period, so half a period late).  At k = 0 there is no previous
angle; the controller starts from the true initial v and omega.  Noise (S1), if set, is
added on top.
"""
from __future__ import annotations

import numpy as np

from .jit import njit
from .slots import (
    P_ENC_TICKS, P_HALF_AXLE, P_NOISE_OMEGA, P_NOISE_PHI, P_NOISE_V, P_SEED, P_WHEEL_R,
    X_OMEGA, X_PHI, X_V,
)

M32 = 0xFFFFFFFF
# measure() walks the three channels by offset
assert (X_PHI, X_OMEGA, P_NOISE_PHI, P_NOISE_OMEGA) == (X_V + 1, X_V + 2, P_NOISE_V + 1, P_NOISE_V + 2)
TWO_PI = 2.0 * np.pi
# encoder work buffer: [s (path length), phi0, previous count right, previous count left]
ENC_S = 0
ENC_PHI0 = 1
ENC_QR = 2
ENC_QL = 3
ENC_WIDTH = 4


@njit(cache=True, inline="always")
def mix32(x):
    """32-bit integer hash ("lowbias32"); int64 in, int64 in [0, 2^32) out."""
    x = x & M32
    x ^= x >> 16
    x = (x * 0x7FEB352D) & M32
    x ^= x >> 15
    x = (x * 0x846CA68B) & M32
    x ^= x >> 16
    return x


@njit(cache=True, inline="always")
def key_hash(seed, k, word):
    """Hash of the key (seed < 2^53, sample index k >= 0, word >= 0)."""
    h = mix32(seed & M32)
    h = mix32(h ^ (seed >> 32) ^ 0x9E3779B9)
    h = mix32(h ^ (k & M32))
    h = mix32(h ^ (k >> 32) ^ 0x85EBCA6B)
    return mix32(h ^ word)


@njit(cache=True, inline="always")
def normal(seed, k, channel):
    """(S2) standard normal number of key ``(seed, k, channel)``."""
    u1 = (key_hash(seed, k, 2 * channel) + 0.5) * 2.3283064365386963e-10    # (0, 1)
    u2 = key_hash(seed, k, 2 * channel + 1) * 2.3283064365386963e-10        # [0, 1)
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(TWO_PI * u2)


@njit(cache=True)
def measure(x, p, k, T, enc, xm):
    """Write the measured v, phi, omega of sample ``k`` into ``xm`` ((S1), (S3))."""
    v = x[X_V]
    w = x[X_OMEGA]
    ticks = p[P_ENC_TICKS]
    if ticks > 0.0:
        r = p[P_WHEEL_R]
        L = p[P_HALF_AXLE]
        dphi = x[X_PHI] - enc[ENC_PHI0]
        qr = np.floor((enc[ENC_S] + L * dphi) / r * ticks / TWO_PI)
        ql = np.floor((enc[ENC_S] - L * dphi) / r * ticks / TWO_PI)
        if k > 0:
            step = TWO_PI / ticks
            dr = (qr - enc[ENC_QR]) * step
            dl = (ql - enc[ENC_QL]) * step
            v = r * (dr + dl) / (2.0 * T)
            w = r * (dr - dl) / (2.0 * L * T)
        enc[ENC_QR] = qr
        enc[ENC_QL] = ql
    xm[X_V] = v
    xm[X_PHI] = x[X_PHI]
    xm[X_OMEGA] = w
    # (S1) the channels v, phi, omega in turn: state slots X_V + c, sigmas P_NOISE_V + c
    seed = int(p[P_SEED])
    for c in range(3):
        sigma = p[P_NOISE_V + c]
        if sigma > 0.0:
            xm[X_V + c] += sigma * normal(seed, k, c)
