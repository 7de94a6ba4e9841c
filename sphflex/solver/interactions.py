"""Pair loops of the fluid: gathers over cell-sorted particles, one ``prange`` per loop.

Every loop accumulates into its target particle only (never ``out[j] +=``), so results are
bitwise identical for any number of threads. Model choices are numba *literal* arguments
(``KER``, ``VISC``, ``DDT``, ``DIM``): each combination compiles once into its own cached
specialisation, and the branches on them vanish at compile time, so an absent effect costs
nothing in the inner loop.

``KER``: 1 cubic spline, 2 Wendland.  ``VISC``: 0 none, 1 artificial, 2 laminar + SPS,
3 laminar.  ``DDT``: 0 none, 1 Molteni, 2 Fourtakas, 3 Fourtakas full.

Constants arrive as a tuple ``C`` in the working precision (:func:`pair_constants`). The pair
terms are the scalar functions of :mod:`sphflex.solver.physics.fluid` (shared with the CUDA
kernels of :mod:`sphflex.cuda.fluid`); the loops here own the neighbour search, the buffers and
the per-particle assembly.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import get_thread_id, literally, prange

from ._numba import njit
from .physics import cpu as phys

PairConstants = namedtuple("PairConstants", [
    "h", "inv_h", "bfac", "eta2", "fourh2", "massf", "massb", "cbar", "visc_ff", "visc_fb",
    "dkc", "rho0", "rho0_over_b", "inv_gamma", "gx", "gy", "gz", "alpha", "inv_wdp",
    "cteb", "inv_rho0", "gamma", "smag", "blin", "two_thirds", "one", "tens_pos", "tens_neg",
    "rh1", "rh2", "rh3", "vq_cap", "pad", "half_inv_h", "mbf_f", "mbf_b", "kav_ff", "kav_fb", "ddk"])


def pair_constants(case, kernel_consts, dtype) -> PairConstants:
    """Constants of the pair loops in the working precision."""
    c = case.constants
    p = case.parameters
    h = c.h
    visc = p["Visco"]
    vt = p["ViscoTreatment"]
    if vt == 1:      # artificial: alpha * c0 enters
        vff = visc * c.cs0
    else:            # laminar: 4 nu enters
        vff = 4.0 * visc
    vfb = vff * p["ViscoBoundFactor"]
    t = dtype.type
    vals = dict(
        h=h, inv_h=1.0 / h, bfac=kernel_consts["bfac"], eta2=0.01 * h * h, fourh2=4.0 * h * h,
        massf=c.massfluid, massb=c.massbound, cbar=c.cs0, visc_ff=vff, visc_fb=vfb,
        dkc=p["DensityDTvalue"] * h * c.cs0, rho0=c.rhop0, rho0_over_b=c.rhop0 / c.b if c.b else 0.0,
        inv_gamma=1.0 / c.gamma, gx=c.gravity[0], gy=c.gravity[1], gz=c.gravity[2],
        alpha=kernel_consts["alpha"], inv_wdp=1.0 / kernel_consts["wdp"], cteb=c.b,
        inv_rho0=1.0 / c.rhop0, gamma=c.gamma, smag=(0.12 * c.dp) ** 2,
        blin=(2.0 / 3.0) * 0.0066 * c.dp ** 2, two_thirds=2.0 / 3.0, one=1.0, tens_pos=0.01, tens_neg=-0.2,
        rh1=c.rhop0 / c.gamma, rh2=c.rhop0 * (1 / c.gamma) * (1 / c.gamma - 1) / 2,
        rh3=c.rhop0 * (1 / c.gamma) * (1 / c.gamma - 1) * (1 / c.gamma - 2) / 6, vq_cap=2e9, pad=100.0 * h,
        # the fluid pair loop applies these once per particle (kernel factor bfac times the mass;
        # artificial viscosity -2 alpha c0 h per unit mass; density diffusion 2 delta h c0 m bfac)
        half_inv_h=0.5 / h, mbf_f=c.massfluid * kernel_consts["bfac"], mbf_b=c.massbound * kernel_consts["bfac"],
        kav_ff=-2.0 * h * vff, kav_fb=-2.0 * h * vfb,
        ddk=2.0 * p["DensityDTvalue"] * h * c.cs0 * c.massfluid * kernel_consts["bfac"])
    return PairConstants(**{k: t(v) for k, v in vals.items()})


def vector_width(dtype) -> int:
    """Lanes of a 512-bit vector in ``dtype``: the block length of the fluid pair loop."""
    return 64 // np.dtype(dtype).itemsize


def buffer_len(candidates: int, vw: int) -> int:
    """Length of a candidate buffer for up to ``candidates`` neighbours, padded to whole blocks."""
    return (candidates + vw - 1) // vw * vw + vw


@njit()
def _shape(KER, rr2, C):
    """Kernel gradient factor over ``bfac`` (see :func:`_fac`)."""
    if KER == 2:
        return phys.wendland_shape(rr2, C.half_inv_h)
    return phys.cubic_shape(rr2, C.inv_h)


@njit()
def _fac(KER, rr2, inv_h, bfac):
    if KER == 2:
        return phys.wendland_fac(rr2, inv_h, bfac)
    return phys.cubic_fac(rr2, inv_h, bfac)


@njit(parallel=True)
def pressure(rho, C, out):
    """Tait pressure of every particle (``gamma = 7`` by multiplications, exact to rounding)."""
    if C.gamma == 7:
        for i in prange(rho.shape[0]):
            x = rho[i] * C.inv_rho0
            x2 = x * x
            out[i] = C.cteb * (x2 * x2 * x2 * x - C.one)
    else:
        for i in prange(rho.shape[0]):
            out[i] = phys.tait_pressure(rho[i], C.cteb, C.inv_rho0, C.gamma, C.one)


@njit()
def _ranges(c, ncx, ncy, ncz, DIM, R):
    """Neighbour cells of cell ``c``: ``R`` cells on each side (cells of size 2h/R)."""
    cx = c % ncx
    rest = c // ncx
    cy = rest % ncy
    cz = rest // ncy
    x0 = max(cx - R, 0)
    x1 = min(cx + R, ncx - 1)
    if DIM == 2:
        y0 = 0
        y1 = 0
    else:
        y0 = max(cy - R, 0)
        y1 = min(cy + R, ncy - 1)
    z0 = max(cz - R, 0)
    z1 = min(cz + R, ncz - 1)
    return x0, x1, y0, y1, z0, z1


@njit()
def max_candidates(cellstart, occ, ncx, ncy, ncz, R, DIM, other):
    """Largest number of candidate neighbours (from ``other``'s cells) of any cell in ``occ``."""
    m = 0
    for oc in range(occ.shape[0]):
        c = occ[oc]
        x0, x1, y0, y1, z0, z1 = _ranges(c, ncx, ncy, ncz, DIM, R)
        n = 0
        for zz in range(z0, z1 + 1):
            for yy in range(y0, y1 + 1):
                base = ncx * (yy + ncy * zz)
                n += other[base + x1 + 1] - other[base + x0]
        m = max(m, n)
    return m


@njit(parallel=True)
def fluid_forces(KER, VISC, DDT, DIM, VW,
                 fpos, fvel, frho, fpress, ftau, fcellstart, focc,
                 bpos, bvel, brho, bpress, bcellstart,
                 ncx, ncy, ncz, R, C, bufs, bufb, vq_scale,
                 ace, drho, viscdt, gradvel):
    """Acceleration, density rate and viscous dt term of every fluid particle.

    Momentum (pressure, viscosity, SPS), continuity and density diffusion with its fluid and
    boundary neighbours (DualSPHysics' formulation, see ``docs/physics.md``).

    Work goes cell by cell: the candidate neighbours of a cell (3 row ranges in 2-D, 9 in 3-D)
    are copied once into a per-thread structure-of-arrays buffer (``bufs`` fluid, ``bufb``
    boundary, shape (threads, fields, candidates)), so the inner loop runs over contiguous
    memory with unsigned indices and no branches; it vectorises (``VW``: lanes per vector, the
    padding of the buffers). The maximum of the viscous dt term is reduced as an integer
    (``vq_scale`` units) for the same reason. The sums are kernel-shape weighted: ``bfac`` times
    the neighbour mass (and the other constant factors) are applied once per particle. The pair
    terms are the functions of :mod:`sphflex.solver.physics.fluid` (inlined: the loop compiles
    to the same vector code as when they were written out here).
    """
    literally(KER)
    literally(VISC)
    literally(DDT)
    literally(DIM)
    literally(VW)
    zero = C.one - C.one
    for oc in prange(focc.shape[0]):
        tid = get_thread_id()
        buf = bufs[tid]
        bb = bufb[tid]
        c = focc[oc]
        x0, x1, y0, y1, z0, z1 = _ranges(c, ncx, ncy, ncz, DIM, R)
        nf = np.uint64(0)
        nb = np.uint64(0)
        for zz in range(z0, z1 + 1):
            for yy in range(y0, y1 + 1):
                base = ncx * (yy + ncy * zz)
                for j in range(fcellstart[base + x0], fcellstart[base + x1 + 1]):
                    buf[0, nf] = fpos[j, 0]
                    buf[2, nf] = fpos[j, 2]
                    buf[3, nf] = fvel[j, 0]
                    buf[5, nf] = fvel[j, 2]
                    if DIM != 2:
                        buf[1, nf] = fpos[j, 1]
                        buf[4, nf] = fvel[j, 1]
                    buf[6, nf] = frho[j]
                    buf[7, nf] = fpress[j]
                    buf[8, nf] = C.one / frho[j]
                    if VISC == 2:
                        for k in range(6):
                            buf[9 + k, nf] = ftau[j, k]
                    nf += np.uint64(1)
                for j in range(bcellstart[base + x0], bcellstart[base + x1 + 1]):
                    bb[0, nb] = bpos[j, 0]
                    bb[2, nb] = bpos[j, 2]
                    bb[3, nb] = bvel[j, 0]
                    bb[5, nb] = bvel[j, 2]
                    if DIM != 2:
                        bb[1, nb] = bpos[j, 1]
                        bb[4, nb] = bvel[j, 1]
                    bb[6, nb] = brho[j]
                    bb[7, nb] = bpress[j]
                    bb[8, nb] = C.one / brho[j]
                    nb += np.uint64(1)
        # pad both buffers to a multiple of the vector width VW with still particles 100 h away:
        # they add exact zeros, and the vectorised inner loops need no scalar remainder
        i0 = fcellstart[c]
        px = fpos[i0, 0] + C.pad
        vw = np.uint64(VW)
        nfp = (nf + vw - np.uint64(1)) // vw * vw
        nbp = (nb + vw - np.uint64(1)) // vw * vw
        for k in range(nf, nfp):
            for m in range(buf.shape[0]):
                buf[m, k] = zero
            buf[0, k] = px
            buf[2, k] = fpos[i0, 2]
            buf[6, k] = C.rho0
            buf[8, k] = C.inv_rho0
        for k in range(nb, nbp):
            for m in range(bb.shape[0]):
                bb[m, k] = zero
            bb[0, k] = px
            bb[2, k] = fpos[i0, 2]
            bb[6, k] = C.rho0
            bb[8, k] = C.inv_rho0
        for i in range(fcellstart[c], fcellstart[c + 1]):
            xi = fpos[i, 0]
            yi = fpos[i, 1]
            zi = fpos[i, 2]
            vxi = fvel[i, 0]
            vyi = fvel[i, 1]
            vzi = fvel[i, 2]
            rhoi = frho[i]
            inv_rhoi = C.one / rhoi
            pi_ = fpress[i]
            tensi = phys.fluid_tensile(KER, pi_, rhoi, C.tens_pos, C.tens_neg)   # (cubic spline only)
            txx = zero
            txy = zero
            txz = zero
            tyy = zero
            tyz = zero
            tzz = zero
            if VISC == 2:
                txx = ftau[i, 0]
                txy = ftau[i, 1]
                txz = ftau[i, 2]
                tyy = ftau[i, 3]
                tyz = ftau[i, 4]
                tzz = ftau[i, 5]
            # sums of kernel-shape-weighted pair terms: every term is linear in F = bfac * shape
            # and in the neighbour mass, so bfac * m is applied once per particle (below)
            ax = zero
            ay = zero
            az = zero
            ar = zero
            dd = zero
            vq = np.int32(0)
            gxx = zero
            gxy = zero
            gxz = zero
            gyy = zero
            gyz = zero
            gzz = zero
            # -- fluid neighbours
            for k in range(nfp):
                dx = xi - buf[0, k]
                dy = zero if DIM == 2 else yi - buf[1, k]   # (2-D: the plane is x-z)
                dz = zi - buf[2, k]
                rr2 = dx * dx + dy * dy + dz * dz
                sh = _shape(KER, rr2, C)
                rhoj = buf[6, k]
                pj = buf[7, k]
                inv_rhoj = buf[8, k]
                dvx = vxi - buf[3, k]
                dvy = zero if DIM == 2 else vyi - buf[4, k]
                dvz = vzi - buf[5, k]
                dot = phys.fluid_vel_dot_r(dx, dy, dz, dvx, dvy, dvz)
                # (W / W(dp) of the tensile correction taken here, where the loop took it before
                # its terms moved to physics.fluid: with the reassoc/contract flags the order of the
                # instructions decides the rounding, and this order gives the same bits)
                wr = zero
                if KER == 1:
                    wr = phys.cubic_w(rr2, C.inv_h, C.alpha) * C.inv_wdp
                ar += sh * dot                        # v_ab . grad_a W_ab / bfac
                inv_re, inv_both = phys.fluid_reciprocals(VISC, rr2, rhoi, rhoj, C.eta2)
                qv = phys.fluid_visc_dt_quantum(dot, inv_re, rr2, C.fourh2, vq_scale, C.vq_cap)
                vq = max(vq, np.int32(qv))
                pav = phys.visc_artificial_unit(dot, inv_both, C.kav_ff) if VISC == 1 else zero
                sxx = sxy = sxz = syy = syz = szz = zero
                if VISC == 2:
                    sxx = txx + buf[9, k]
                    sxy = txy + buf[10, k]
                    sxz = txz + buf[11, k]
                    syy = tyy + buf[12, k]
                    syz = tyz + buf[13, k]
                    szz = tzz + buf[14, k]
                fx, fy, fz = phys.fluid_force_unit(KER, VISC, dx, dy, dz, dvx, dvy, dvz, rr2, pi_, pj, inv_rhoi,
                                                   inv_rhoj, tensi, wr, pav, inv_both, C.visc_ff,
                                                   sxx, sxy, sxz, syy, syz, szz, C.tens_pos, C.tens_neg)
                ax += sh * fx
                ay += sh * fy
                az += sh * fz
                if VISC == 2:
                    u0, u1, u2, u3, u4, u5 = phys.fluid_velgrad_unit(dx, dy, dz, dvx, dvy, dvz, sh * inv_rhoj)
                    gxx += u0
                    gxy += u1
                    gxz += u2
                    gyy += u3
                    gyz += u4
                    gzz += u5
                if DDT > 0:
                    if DDT == 1:
                        psi = rhoi - rhoj
                    else:
                        psi = phys.ddt_fourtakas_psi(rhoi, rhoj, C.gx * dx + C.gy * dy + C.gz * dz, C.rho0_over_b,
                                                     C.rh1, C.rh2, C.rh3)
                    dd += phys.fluid_ddt_unit(psi, sh, rr2, inv_re, inv_rhoj)
            ax *= C.mbf_f
            ay *= C.mbf_f
            az *= C.mbf_f
            ar *= C.mbf_f
            dd *= C.ddk
            if VISC == 2:
                gxx *= -C.mbf_f
                gxy *= -C.mbf_f
                gxz *= -C.mbf_f
                gyy *= -C.mbf_f
                gyz *= -C.mbf_f
                gzz *= -C.mbf_f
            # -- boundary neighbours (DBC: they push with their pressure and friction)
            nbound = np.int32(0)
            bx = zero
            by = zero
            bz = zero
            br = zero
            hxx = zero
            hxy = zero
            hxz = zero
            hyy = zero
            hyz = zero
            hzz = zero
            for k in range(nbp):
                dx = xi - bb[0, k]
                dy = zero if DIM == 2 else yi - bb[1, k]   # (2-D: the plane is x-z)
                dz = zi - bb[2, k]
                rr2 = dx * dx + dy * dy + dz * dz
                sh = _shape(KER, rr2, C)
                rhoj = bb[6, k]
                pj = bb[7, k]
                inv_rhoj = bb[8, k]
                dvx = vxi - bb[3, k]
                dvy = zero if DIM == 2 else vyi - bb[4, k]
                dvz = vzi - bb[5, k]
                dot = phys.fluid_vel_dot_r(dx, dy, dz, dvx, dvy, dvz)
                wr = zero
                if KER == 1:
                    wr = phys.cubic_w(rr2, C.inv_h, C.alpha) * C.inv_wdp
                br += sh * dot
                inv_re, inv_both = phys.fluid_reciprocals(VISC, rr2, rhoi, rhoj, C.eta2)
                qv = phys.fluid_visc_dt_quantum(dot, inv_re, rr2, C.fourh2, vq_scale, C.vq_cap)
                vq = max(vq, np.int32(qv))
                nbound += np.int32(rr2 <= C.fourh2)
                pav = phys.visc_artificial_unit(dot, inv_both, C.kav_fb) if VISC == 1 else zero
                # a wall carries no SPS stress of its own
                fx, fy, fz = phys.fluid_force_unit(KER, VISC, dx, dy, dz, dvx, dvy, dvz, rr2, pi_, pj, inv_rhoi,
                                                   inv_rhoj, tensi, wr, pav, inv_both, C.visc_fb,
                                                   txx, txy, txz, tyy, tyz, tzz, C.tens_pos, C.tens_neg)
                bx += sh * fx
                by += sh * fy
                bz += sh * fz
                if VISC == 2:
                    u0, u1, u2, u3, u4, u5 = phys.fluid_velgrad_unit(dx, dy, dz, dvx, dvy, dvz, sh * inv_rhoj)
                    hxx += u0
                    hxy += u1
                    hxz += u2
                    hyy += u3
                    hyz += u4
                    hzz += u5
            ace[i, 0] = ax + C.mbf_b * bx + C.gx
            ace[i, 1] = ay + C.mbf_b * by + C.gy
            ace[i, 2] = az + C.mbf_b * bz + C.gz
            if (DDT == 1 or DDT == 2) and nbound > 0:
                dd = zero   # DualSPHysics: no diffusion for fluid next to DBC walls (except "full")
            drho[i] = ar + C.mbf_b * br + dd
            viscdt[i] = vq / vq_scale
            if VISC == 2:
                gradvel[i, 0] = gxx - C.mbf_b * hxx
                gradvel[i, 1] = gxy - C.mbf_b * hxy
                gradvel[i, 2] = gxz - C.mbf_b * hxz
                gradvel[i, 3] = gyy - C.mbf_b * hyy
                gradvel[i, 4] = gyz - C.mbf_b * hyz
                gradvel[i, 5] = gzz - C.mbf_b * hzz


@njit(parallel=True)
def sps_update(frho, gradvel, C, tau):
    """SPS stress (over rho^2) from the velocity gradients of the last interaction."""
    for i in prange(frho.shape[0]):
        t = phys.sps_tau(gradvel[i, 0], gradvel[i, 1], gradvel[i, 2], gradvel[i, 3], gradvel[i, 4],
                         gradvel[i, 5], C.smag, C.blin, C.one / frho[i], C.two_thirds)
        for k in range(6):
            tau[i, k] = t[k]


@njit()
def reaction(KER, VISC, dx, dy, dz, rr2, rhoi, pi_, tensi, rhoj, pj, dvx, dvy, dvz,
             txx, txy, txz, tyy, tyz, tzz, C):
    """Acceleration of a boundary particle i (per unit of its mass ``massb``) from one fluid
    neighbour j: minus ``m_f / m_b`` times what j feels from i in :func:`fluid_forces`, so the pair
    forces are equal and opposite. ``d = x_i - x_j``, ``dv = v_i - v_j``, ``t..`` the fluid's SPS
    stress (``VISC == 2``)."""
    zero = C.one - C.one
    fac = _fac(KER, rr2, C.inv_h, C.bfac)
    wr = zero
    if KER == 1:
        wr = phys.cubic_w(rr2, C.inv_h, C.alpha) * C.inv_wdp
    inv_re = C.one / (rr2 + C.eta2)
    inv_rsum = C.one / (rhoi + rhoj)
    pav = zero
    if VISC == 1:
        pav = phys.visc_artificial(phys.fluid_vel_dot_r(dx, dy, dz, dvx, dvy, dvz), inv_re, C.h, C.visc_fb,
                                   inv_rsum, C.massf)
    kv = zero
    if VISC >= 2:
        kv = phys.visc_laminar(inv_re, C.visc_fb, inv_rsum, C.massf, fac * rr2)
    return phys.fluid_reaction_unit(KER, VISC, dx, dy, dz, dvx, dvy, dvz, rr2, fac, wr, rhoi, pi_, tensi, rhoj, pj,
                                    pav, kv, txx, txy, txz, tyy, tyz, tzz, C.massf, C.tens_pos, C.tens_neg)


@njit(parallel=True)
def bound_interaction(KER, VISC, DIM, FSI, bpos, bvel, brho, bpress, bcellstart, bocc, fsirow,
                      fpos, fvel, frho, fpress, ftau, fcellstart, ncx, ncy, ncz, R, C, drho, facc):
    """Boundary particles from the fluid around them, one gather per boundary particle.

    Every row: the density rate of the dynamic boundary condition (continuity with the fluid).
    With ``FSI``, rows with ``fsirow >= 0`` (structure particles) also get the acceleration per
    unit boundary mass from the fluid's pressure and viscous pair forces, into
    ``facc[fsirow, :3]`` (:func:`reaction`: the exact opposite of what the fluid feels), and in
    ``facc[fsirow, 3:]`` the coefficient of their own velocity in their density rate,
    ``sum_j m_j grad_i W_ij``, with which the integrator takes their density over the step with
    the velocity the structure actually moved at (:func:`structure_density`).
    """
    literally(KER)
    literally(VISC)
    literally(DIM)
    literally(FSI)
    zero = C.one - C.one
    for oc in prange(bocc.shape[0]):
        c = bocc[oc]
        x0, x1, y0, y1, z0, z1 = _ranges(c, ncx, ncy, ncz, DIM, R)
        for i in range(bcellstart[c], bcellstart[c + 1]):
            xi = bpos[i, 0]
            yi = bpos[i, 1]
            zi = bpos[i, 2]
            vxi = bvel[i, 0]
            vyi = bvel[i, 1]
            vzi = bvel[i, 2]
            ar = zero
            force = FSI and fsirow[i] >= 0
            ax = zero
            ay = zero
            az = zero
            gx = zero
            gy = zero
            gz = zero
            rhoi = brho[i]
            pi_ = bpress[i]
            tensi = phys.fluid_tensile(KER, pi_, rhoi, C.tens_pos, C.tens_neg)
            for zz in range(z0, z1 + 1):
                for yy in range(y0, y1 + 1):
                    base = ncx * (yy + ncy * zz)
                    for j in range(fcellstart[base + x0], fcellstart[base + x1 + 1]):
                        dx = xi - fpos[j, 0]
                        dy = yi - fpos[j, 1]
                        dz = zi - fpos[j, 2]
                        rr2 = dx * dx + dy * dy + dz * dz
                        dvx = vxi - fvel[j, 0]
                        dvy = vyi - fvel[j, 1]
                        dvz = vzi - fvel[j, 2]
                        fac = _fac(KER, rr2, C.inv_h, C.bfac)
                        ar += C.massf * phys.fluid_vel_dot_r(dx, dy, dz, dvx, dvy, dvz) * fac
                        if FSI:
                            if force:
                                gx += C.massf * dx * fac
                                gy += C.massf * dy * fac
                                gz += C.massf * dz * fac
                            if force and rr2 < C.fourh2:
                                t0 = t1 = t2 = t3 = t4 = t5 = zero
                                if VISC == 2:
                                    t0 = ftau[j, 0]
                                    t1 = ftau[j, 1]
                                    t2 = ftau[j, 2]
                                    t3 = ftau[j, 3]
                                    t4 = ftau[j, 4]
                                    t5 = ftau[j, 5]
                                rx, ry, rz = reaction(KER, VISC, dx, dy, dz, rr2, rhoi, pi_, tensi, frho[j],
                                                      fpress[j], dvx, dvy, dvz, t0, t1, t2, t3, t4, t5, C)
                                ax += rx
                                ay += ry
                                az += rz
            drho[i] = ar
            if force:
                r = fsirow[i]
                facc[r, 0] = ax
                facc[r, 1] = ay
                facc[r, 2] = az
                facc[r, 3] = gx
                facc[r, 4] = gy
                facc[r, 5] = gz


@njit(parallel=True)
def structure_density(rho, rho_m1, drho, bvel, fsirow, vbar, facc, dt, rho0):
    """Density of the structure rows (``fsirow >= 0``) after a Verlet step: ``rho^n + dt (D +
    (vbar - v^n) . G)``, ``D`` the continuity rate of the interaction (taken at ``v^n``), ``G =
    facc[:, 3:]`` its coefficient of the particle's own velocity, ``vbar`` the velocity the
    particle moved at over the step; floored at ``rho0``. ``rho_m1`` holds ``rho^n``."""
    for i in prange(rho.shape[0]):
        r = fsirow[i]
        if r >= 0:
            d = drho[i]
            for c in range(3):
                d += (vbar[r, c] - bvel[i, c]) * facc[r, 3 + c]
            rn = rho_m1[i] + d * dt
            rho[i] = rn if rn > rho0 else rho0


def occupied(cellstart):
    """Cells that hold at least one particle."""
    return np.nonzero(cellstart[1:] > cellstart[:-1])[0].astype(np.int64)
