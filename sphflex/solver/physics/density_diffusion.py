"""Density diffusion terms for the continuity equation of particle a.

Both return the contribution ``D`` to ``drho_a/dt``; the caller multiplies by ``delta h c0``
(folded into ``dkc``) and sums over fluid neighbours.
"""
from .consts import F2


def molteni(rho_a, rho_b, inv_re, dot_rgradw, vol_b, dkc):
    """Molteni & Colagrossi (2009): ``delta h c0 * 2 (rho_a - rho_b) (r_ab . grad W) / (r^2 + eta^2) * V_b``
    (``inv_re = 1 / (r^2 + eta^2)``)."""
    return dkc * F2 * (rho_a - rho_b) * dot_rgradw * inv_re * vol_b


def fourtakas(rho_a, rho_b, g_dot_r, inv_re, dot_rgradw, vol_b, dkc, rho0_over_b, h1, h2, h3):
    """Fourtakas et al. (2019): the same term on the dynamic part of the density difference,
    ``(rho_a - rho_b) - rho_H``, ``rho_H = rho0 ((1 + x)^(1/gamma) - 1)``, ``x = rho0 (g . r_ab) / B``.

    ``rho_H`` is evaluated by its third-order series ``h1 x + h2 x^2 + h3 x^3`` (``h_k = rho0``
    times the binomial coefficients of ``1/gamma``): within the kernel support
    ``|x| <= 2 gamma |g| h / c0^2``, below 1e-3 in any weakly compressible case, so the truncation
    is below 1e-10 rho0 while a ``pow`` per pair would triple the cost of the pair loop.
    """
    x = rho0_over_b * g_dot_r
    rho_h = x * (h1 + x * (h2 + x * h3))
    return dkc * F2 * ((rho_a - rho_b) - rho_h) * dot_rgradw * inv_re * vol_b


def fourtakas_psi(rho_a, rho_b, g_dot_r, rho0_over_b, h1, h2, h3):
    """The dynamic density difference ``(rho_a - rho_b) - rho_H`` of :func:`fourtakas` (Molteni's
    term uses ``rho_a - rho_b`` itself); the pair loops multiply it by the kernel terms."""
    x = rho0_over_b * g_dot_r
    rho_h = x * (h1 + x * (h2 + x * h3))
    return (rho_a - rho_b) - rho_h
