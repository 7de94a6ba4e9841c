"""Pair terms of the fluid's momentum and continuity equations (DualSPHysics' WCSPH formulation,
``docs/physics.md``), in the forms the pair loops sum.

The fluid loops sum *kernel-shape weighted* terms: every term is linear in the kernel gradient
factor ``F = bfac * shape(r)`` and in the neighbour mass, so the loops add ``shape * term`` and
apply ``bfac * m_b`` (and the other constant factors) once per particle. The functions here are
those per-pair terms, written for particle ``a`` and one neighbour ``b``
(``r_ab = r_a - r_b``, ``v_ab = v_a - v_b``). The kernel values they need (``shape``, ``W/W(dp)``,
``F``) and the viscosity coefficients of :mod:`.viscosity` are the caller's arguments: physics
functions do not call each other, so that each compiles alone for every backend.

Model choices are plain int arguments that the callers pass as compile-time constants (numba
literals on the CPU, closure constants in the CUDA kernels), so the branches on them fold away:
``KER`` 1 cubic spline, 2 Wendland; ``VISC`` 0 none, 1 artificial, 2 laminar + SPS, 3 laminar;
``DDT`` 0 none, 1 Molteni, 2 Fourtakas, 3 Fourtakas full.
"""
from .consts import F0, F1


def vel_dot_r(dx, dy, dz, dvx, dvy, dvz):
    """``v_ab . r_ab``: with the shape it is the continuity term (``drho_a/dt += m_b v_ab . grad_a W_ab``),
    and it enters the artificial viscosity and the viscous dt term."""
    return dx * dvx + dy * dvy + dz * dvz


def tensile(KER, p, rho, tens_pos, tens_neg):
    """Monaghan's (2000) tensile-correction coefficient of a particle, ``R = eps p / rho^2`` with
    ``eps = tens_pos`` (0.01) for ``p > 0`` and ``tens_neg`` (-0.2) otherwise; 0 unless ``KER == 1``
    (the cubic spline)."""
    if KER == 1:
        return p / (rho * rho) * (tens_pos if p > F0 else tens_neg)
    return F0


def reciprocals(VISC, rr2, rho_a, rho_b, eta2):
    """``(1 / (r^2 + eta^2), 1 / ((r^2 + eta^2)(rho_a + rho_b)))`` of a pair, with one division
    (``1/a = b/(ab)``); without viscosity (``VISC == 0``) only the first, the second is 0."""
    re = rr2 + eta2
    if VISC > 0:
        rsum = rho_a + rho_b
        inv_both = F1 / (re * rsum)
        return rsum * inv_both, inv_both
    return F1 / re, F0 * re


def visc_dt_quantum(dot, inv_re, rr2, fourh2, vq_scale, vq_cap):
    """The viscous dt term ``max(v_ab . r_ab, 0) / (r^2 + eta^2)`` of a pair in units of
    ``1 / vq_scale``, capped at ``vq_cap`` (below 2^31) and 0 outside the support: the loops take
    the maximum of its integer part, an integer reduction that vectorises (a float max does not
    without ``nnan``)."""
    q = (dot if dot > F0 else F0) * inv_re * vq_scale
    q = q if q < vq_cap else vq_cap
    return q if rr2 <= fourh2 else F0


def force_unit(KER, VISC, dx, dy, dz, dvx, dvy, dvz, rr2, p_a, p_b, inv_rho_a, inv_rho_b, tens_a, wr,
               pav, inv_both, nu4, sxx, sxy, sxz, syy, syz, szz, tens_pos, tens_neg):
    """Momentum pair term of particle a per unit ``bfac m_b shape``: ``a_a += bfac m_b shape * f``.

    * pressure, ``-(p_a + p_b) / (rho_a rho_b) r_ab``, with the cubic spline's tensile
      correction ``(W/W(dp))^4 (R_a + R_b)`` added to the coefficient (``wr = W/W(dp)``,
      ``tens_a = R_a`` from :func:`tensile`);
    * artificial viscosity (``VISC == 1``): ``pav`` from
      :func:`~sphflex.solver.physics.viscosity.artificial_unit`, added to the pressure coefficient;
    * laminar viscosity (``VISC >= 2``): ``4 nu r^2 / ((r^2 + eta^2)(rho_a + rho_b)) v_ab``
      (``nu4 = 4 nu``, ``inv_both`` from :func:`reciprocals`), Lo & Shao's term since
      ``r_ab . grad W = F r^2``;
    * SPS stress (``VISC == 2``): ``s . r_ab`` with ``s = tau_a / rho_a^2 + tau_b / rho_b^2``
      (``sxx .. szz``; a wall neighbour carries no stress of its own).

    Returns ``(fx, fy, fz)``.
    """
    prs = (p_a + p_b) * inv_rho_a * inv_rho_b
    if KER == 1:
        w = wr * wr
        tens_b = p_b * inv_rho_b * inv_rho_b * (tens_pos if p_b > F0 else tens_neg)
        prs += w * w * (tens_a + tens_b)
    if VISC == 1:
        prs += pav
    fx = -prs * dx
    fy = -prs * dy
    fz = -prs * dz
    if VISC >= 2:
        kv = nu4 * rr2 * inv_both
        fx += kv * dvx
        fy += kv * dvy
        fz += kv * dvz
    if VISC == 2:
        fx += sxx * dx + sxy * dy + sxz * dz
        fy += sxy * dx + syy * dy + syz * dz
        fz += sxz * dx + syz * dy + szz * dz
    return fx, fy, fz


def velgrad_unit(dx, dy, dz, dvx, dvy, dvz, sv):
    """Velocity-gradient pair terms of the SPS closure per unit ``-bfac m_b``, ``sv = shape / rho_b``:
    ``(dudx, du/dy + dv/dx, du/dz + dw/dx, dvdy, dv/dz + dw/dy, dwdz)`` (the engineering shear
    rates :func:`~sphflex.solver.physics.sps.sps_tau` takes)."""
    return (dvx * sv * dx, (dvx * dy + dvy * dx) * sv, (dvx * dz + dvz * dx) * sv,
            dvy * sv * dy, (dvy * dz + dvz * dy) * sv, dvz * sv * dz)


def ddt_unit(psi, shape, rr2, inv_re, inv_rho_b):
    """Density-diffusion pair term per unit ``2 delta h c0 m_b bfac``:
    ``psi (r_ab . grad W) / (r^2 + eta^2) / rho_b / bfac`` with ``psi = rho_a - rho_b`` (Molteni)
    or :func:`~sphflex.solver.physics.density_diffusion.fourtakas_psi` (Fourtakas)."""
    return psi * shape * rr2 * inv_re * inv_rho_b


def reaction_unit(KER, VISC, dx, dy, dz, dvx, dvy, dvz, rr2, fac, wr, rho_a, p_a, tens_a, rho_b, p_b,
                  pav, kv, txx, txy, txz, tyy, tyz, tzz, mass_b, tens_pos, tens_neg):
    """What a boundary particle a feels from a fluid neighbour b, per unit of a's mass: minus
    ``m_b / m_a`` times what b feels from a in the fluid loop, so the pair forces are equal and
    opposite (``m_a`` times the result is the force on a). Pressure with the tensile correction
    (``wr = W/W(dp)``, ``tens_a = R_a``), artificial viscosity ``pav`` (``VISC == 1``, from
    :func:`~sphflex.solver.physics.viscosity.artificial` with the neighbour mass ``m_b``), laminar
    ``kv`` (``VISC >= 2``, from :func:`~sphflex.solver.physics.viscosity.laminar`) and the fluid's SPS
    stress ``t..`` (``VISC == 2``); ``fac = F(r)`` (not the shape: this is a per-pair sum),
    ``d = r_a - r_b``, ``dv = v_a - v_b``. Returns ``(ax, ay, az)``."""
    prs = (p_a + p_b) / (rho_a * rho_b)
    if KER == 1:
        w = wr * wr
        tens_b = p_b / (rho_b * rho_b) * (tens_pos if p_b > F0 else tens_neg)
        prs += w * w * (tens_a + tens_b)
    cr = prs * mass_b
    if VISC == 1:
        cr += pav
    cr = -cr * fac
    ax = cr * dx
    ay = cr * dy
    az = cr * dz
    if VISC >= 2:
        ax += kv * dvx
        ay += kv * dvy
        az += kv * dvz
    if VISC == 2:
        frx = fac * dx
        fry = fac * dy
        frz = fac * dz
        ax += mass_b * (txx * frx + txy * fry + txz * frz)
        ay += mass_b * (txy * frx + tyy * fry + tyz * frz)
        az += mass_b * (txz * frx + tyz * fry + tzz * frz)
    return ax, ay, az
