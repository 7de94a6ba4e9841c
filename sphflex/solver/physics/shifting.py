"""Pair term of particle shifting (Lind, Xu, Stansby & Rogers, JCP 2012).

For particle ``a`` and neighbour ``b`` with volume ``V_b = m_b / rho_b`` and kernel gradient
factor ``F = (1/r) dW/dr``: the concentration gradient ``grad C_a = sum_b V_b F r_ab`` and the
divergence of position ``div r_a = -sum_b V_b F |r_ab|^2`` (``dim`` inside the fluid, less at a
free surface). Allocation-free scalars, compiled for the CPU here and for CUDA alike.
"""


def concentration_terms(dx, dy, dz, rr2, fac, vol):
    """``(V F dx, V F dy, V F dz, -V F r^2)``: one pair's share of ``grad C`` and ``div r``."""
    t = vol * fac
    return t * dx, t * dy, t * dz, -t * rr2
