"""Viscous pair terms, written for the acceleration of particle a (DualSPHysics' formulation).

Reciprocals shared by several pair terms are computed once per pair by the caller:
``inv_re = 1 / (r^2 + eta^2)`` and ``inv_rsum = 1 / (rho_a + rho_b)``.
"""
from .consts import F0, F2


def artificial_unit(dot, inv_re_rsum, kav):
    """:func:`artificial` per unit neighbour mass: ``kav min(v_ab . r_ab, 0) / ((r^2 + eta^2)(rho_a + rho_b))``
    with ``kav = -2 alpha c0 h`` (``inv_re_rsum = 1 / ((r^2 + eta^2)(rho_a + rho_b))``)."""
    return kav * (dot if dot < F0 else F0) * inv_re_rsum


def artificial(dot, inv_re, h, visco_cbar, inv_rsum, mass_b):
    """Monaghan (1992) artificial viscosity, only for approaching pairs.

    Returns ``pi`` with ``a_a += -pi * grad_a W``:
    ``pi = -alpha c0 (h v.r / (r^2 + eta^2)) / rho_bar * m_b`` when ``v_ab . r_ab < 0``,
    ``rho_bar = (rho_a + rho_b) / 2``.
    """
    amubar = h * (dot if dot < F0 else F0) * inv_re
    return -visco_cbar * amubar * F2 * inv_rsum * mass_b


def laminar(inv_re, nu4, inv_rsum, mass_b, dot_rgradw):
    """Lo & Shao (2002) laminar viscosity (Morris form): returns ``k`` with ``a_a += k v_ab``,
    ``k = m_b 4 nu (r_ab . grad W) / ((rho_a + rho_b)(r^2 + eta^2))``; ``nu4 = 4 nu``."""
    return mass_b * nu4 * dot_rgradw * inv_re * inv_rsum
