"""SPH kernels: Wendland C2 and the cubic spline, 2-D and 3-D, support 2h.

``*_fac`` return F = (1/r) dW/dr, so that grad_a W_ab = F * (r_a - r_b). Branch-free where
possible: out-of-support pairs (q >= 2) contribute exactly zero, and so does the self pair in
every product with r_ab. Constants come from :func:`kernel_constants`.
"""
import math

from .consts import F0, F025, F05, F075, F1, F15, F2, F225, F3

WENDLAND = 2
CUBIC = 1


def kernel_constants(kind: int, dim: int, h: float, dp: float) -> dict:
    """Normalisation constants (Wendland 1995; Monaghan & Lattanzio 1985) as used by DualSPHysics."""
    if kind == WENDLAND:
        alpha = 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h ** 3)
        c = {"alpha": alpha, "bfac": -5.0 * alpha / (h * h)}
    elif kind == CUBIC:
        alpha = 10.0 / (7.0 * math.pi * h * h) if dim == 2 else 1.0 / (math.pi * h ** 3)
        c = {"alpha": alpha, "bfac": alpha / (h * h)}
    else:
        raise ValueError(f"unknown kernel {kind}")
    c["inv_h"] = 1.0 / h
    c["wdp"] = kernel_w(kind, dp / h, c["alpha"])
    return c


def kernel_w(kind, q, alpha):
    """Host-side W(q) (for constants and tests)."""
    if kind == WENDLAND:
        t = max(1.0 - 0.5 * q, 0.0)
        return alpha * t ** 4 * (2.0 * q + 1.0)
    if q <= 1.0:
        return alpha * (1.0 - 1.5 * q * q + 0.75 * q ** 3)
    if q <= 2.0:
        return alpha * 0.25 * (2.0 - q) ** 3
    return 0.0


def wendland_shape(rr2, half_inv_h):
    """F(r) / bfac of Wendland C2, ``(1 - q/2)^3`` (0 for q >= 2); ``half_inv_h = 1 / (2h)``.
    The pair loops sum it and multiply by ``bfac`` (and the mass) once per particle."""
    t = F1 - math.sqrt(rr2) * half_inv_h
    t = t if t > F0 else F0   # (no max(): CUDA's needs a device at compile time)
    return t * t * t


def wendland_fac(rr2, inv_h, bfac):
    """F(r) of Wendland C2: ``bfac * (1 - q/2)^3`` for q < 2, with ``bfac = -5 alpha_D / h^2``.
    (Physics functions do not call each other: each compiles alone for every backend.)"""
    q = math.sqrt(rr2) * inv_h
    t = F1 - q * F05
    t = t if t > F0 else F0   # (no max(): CUDA's needs a device at compile time)
    return bfac * t * t * t


def wendland_w(rr2, inv_h, alpha):
    """W(r) of Wendland C2: ``alpha_D (1 - q/2)^4 (2q + 1)``."""
    q = math.sqrt(rr2) * inv_h
    t = F1 - q * F05
    t = t if t > F0 else F0   # (no max(): CUDA's needs a device at compile time)
    return alpha * t * t * t * t * (q * F2 + F1)


def cubic_shape(rr2, inv_h):
    """F(r) / bfac of the cubic spline: ``2.25 q - 3`` for q <= 1, ``-0.75 (2 - q)^2 / q`` for
    1 < q < 2, 0 beyond."""
    q = math.sqrt(rr2) * inv_h
    if q <= F1:
        return F225 * q - F3
    t = F2 - q
    t = t if t > F0 else F0
    return -F075 * t * t / q


def cubic_fac(rr2, inv_h, bfac):
    """F(r) of the cubic spline, ``bfac = alpha_D / h^2``: ``bfac`` times :func:`cubic_shape`."""
    q = math.sqrt(rr2) * inv_h
    if q <= F1:
        return bfac * (F225 * q - F3)
    t = F2 - q
    t = t if t > F0 else F0
    return -F075 * bfac * t * t / q


def cubic_w(rr2, inv_h, alpha):
    q = math.sqrt(rr2) * inv_h
    if q <= F1:
        return alpha * (F1 - F15 * q * q + F075 * q * q * q)
    t = F2 - q
    t = t if t > F0 else F0
    return alpha * F025 * t * t * t

