"""The fluid operators as CUDA kernels: equation of state, the fluid and boundary pair loops,
the SPS stress update and the structure rows' density.

Each kernel is the GPU form of the CPU function of the same name in
:mod:`sphflex.solver.interactions`, with the same arguments (less the CPU's work lists and
buffers) and the same semantics; the pair terms are the same source,
:mod:`sphflex.solver.physics.fluid` and the other physics modules, compiled as device functions.

* One thread per target particle; every pair loop is a gather (each thread writes only its own
  particle's outputs), so results do not depend on the launch configuration.
* The particles are sorted by cell (``sphflex.solver.neighbours.cell_list`` and
  ``Group.permute``, as ``CPUState.sort_fluid`` does): a thread finds its own cell by a binary
  search of its index in ``cellstart`` (length ``ncells + 1``), so the kernels need no per-particle
  cell array; it then visits the neighbour cells in the CPU's order (``_ranges``: z rows, then y
  rows, each row's x range contiguous in memory), the fluid neighbours first, then the boundary
  ones. The CPU's candidate buffers and their padding particles (which add exact zeros) have no
  GPU counterpart.
* ``C`` is the :class:`~sphflex.solver.interactions.PairConstants` namedtuple in the compute
  precision; numba-cuda passes a namedtuple of floats to a kernel by value.
* Precision: the compute type ``FT`` is the dtype of the density array; positions may be float64
  with everything else float32 ("mixed", as DualSPHysics' GPU solver): every position difference
  is taken in the positions' precision and cast to ``FT``.
* The viscous dt term is the CPU's integer-quantised maximum (``vq_scale`` units). In float32 the
  CPU divides the integer by ``vq_scale`` in float64 and rounds; the kernel divides in float32
  (no float64 instruction), which may differ by one float32 rounding.
"""
from __future__ import annotations

import types

import numba
from numba import cuda

from ..solver.interactions import PairConstants
from ..solver.physics import fluid as _fluid_src
from . import _cuda

_FLUID = None


def _fl():
    """The device functions of :mod:`sphflex.solver.physics.fluid` and this module's helpers."""
    global _FLUID
    if _FLUID is None:
        d = _cuda.device
        _FLUID = types.SimpleNamespace(
            vel_dot_r=d(_fluid_src.vel_dot_r), tensile=d(_fluid_src.tensile), reciprocals=d(_fluid_src.reciprocals),
            visc_dt_quantum=d(_fluid_src.visc_dt_quantum), force_unit=d(_fluid_src.force_unit),
            velgrad_unit=d(_fluid_src.velgrad_unit), ddt_unit=d(_fluid_src.ddt_unit),
            reaction_unit=d(_fluid_src.reaction_unit), cell_of=d(cell_of), ranges=d(ranges))
    return _FLUID


def cell_of(cellstart, i):
    """The cell ``c`` of sorted particle ``i``: ``cellstart[c] <= i < cellstart[c + 1]`` (the last
    cell whose start is not after ``i``; empty cells share their start with the next one)."""
    lo = 0
    hi = cellstart.shape[0] - 2
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if cellstart[mid] <= i:
            lo = mid
        else:
            hi = mid - 1
    return lo


def ranges(c, ncx, ncy, ncz, DIM, R):
    """Neighbour cells of cell ``c`` (``R`` cells on each side): the CPU's ``interactions._ranges``."""
    cx = c % ncx
    rest = c // ncx
    cy = rest % ncy
    cz = rest // ncy
    x0 = cx - R if cx > R else 0
    x1 = cx + R if cx + R < ncx - 1 else ncx - 1
    y0 = 0
    y1 = 0
    if DIM != 2:
        y0 = cy - R if cy > R else 0
        y1 = cy + R if cy + R < ncy - 1 else ncy - 1
    z0 = cz - R if cz > R else 0
    z1 = cz + R if cz + R < ncz - 1 else ncz - 1
    return x0, x1, y0, y1, z0, z1


# -- factories ------------------------------------------------------------------------------------

def make_pressure(FT):
    """Tait pressure of every particle (``gamma = 7`` by multiplications, as the CPU)."""
    tait = _cuda.phys().tait_pressure
    seven = FT(7.0)

    def pressure(rho, C, out):
        i = cuda.grid(1)
        if i < rho.shape[0]:
            if C.gamma == seven:
                x = rho[i] * C.inv_rho0
                x2 = x * x
                out[i] = C.cteb * (x2 * x2 * x2 * x - C.one)
            else:
                out[i] = tait(rho[i], C.cteb, C.inv_rho0, C.gamma, C.one)

    return pressure


def make_fluid_forces(KER, VISC, DDT, DIM, FT):
    """Acceleration, density rate, viscous dt term (and velocity gradient, ``VISC == 2``) of every
    fluid particle from its fluid and boundary neighbours."""
    p = _cuda.phys()
    f = _fl()
    wshape, cshape, cubic_w = p.wendland_shape, p.cubic_shape, p.cubic_w
    av_unit, fourtakas_psi = p.visc_artificial_unit, p.ddt_fourtakas_psi
    vel_dot_r, tensile, reciprocals, vdt_q = f.vel_dot_r, f.tensile, f.reciprocals, f.visc_dt_quantum
    force_unit, velgrad_unit, ddt_unit = f.force_unit, f.velgrad_unit, f.ddt_unit
    cell_of_, ranges_ = f.cell_of, f.ranges
    zero = FT(0.0)
    one = FT(1.0)
    I32 = numba.int32

    def fluid_forces(fpos, fvel, frho, fpress, ftau, fcellstart, bpos, bvel, brho, bpress, bcellstart,
                     ncx, ncy, ncz, R, C, vq_scale, ace, drho, viscdt, gradvel):
        i = cuda.grid(1)
        if i < frho.shape[0]:
            c = cell_of_(fcellstart, i)
            x0, x1, y0, y1, z0, z1 = ranges_(c, ncx, ncy, ncz, DIM, R)
            xi = fpos[i, 0]
            yi = fpos[i, 1]
            zi = fpos[i, 2]
            vxi = fvel[i, 0]
            vyi = fvel[i, 1]
            vzi = fvel[i, 2]
            rhoi = frho[i]
            inv_rhoi = one / rhoi
            pi_ = fpress[i]
            tensi = tensile(KER, pi_, rhoi, C.tens_pos, C.tens_neg)
            txx = txy = txz = tyy = tyz = tzz = zero
            if VISC == 2:
                txx = ftau[i, 0]
                txy = ftau[i, 1]
                txz = ftau[i, 2]
                tyy = ftau[i, 3]
                tyz = ftau[i, 4]
                tzz = ftau[i, 5]
            ax = ay = az = ar = dd = zero
            gxx = gxy = gxz = gyy = gyz = gzz = zero
            vq = I32(0)
            # -- fluid neighbours
            for zz in range(z0, z1 + 1):
                for yy in range(y0, y1 + 1):
                    base = ncx * (yy + ncy * zz)
                    for j in range(fcellstart[base + x0], fcellstart[base + x1 + 1]):
                        dx = FT(xi - fpos[j, 0])
                        dy = zero if DIM == 2 else FT(yi - fpos[j, 1])   # (2-D: the plane is x-z)
                        dz = FT(zi - fpos[j, 2])
                        rr2 = dx * dx + dy * dy + dz * dz
                        sh = wshape(rr2, C.half_inv_h) if KER == 2 else cshape(rr2, C.inv_h)
                        wr = cubic_w(rr2, C.inv_h, C.alpha) * C.inv_wdp if KER == 1 else zero
                        rhoj = frho[j]
                        pj = fpress[j]
                        inv_rhoj = one / rhoj
                        dvx = vxi - fvel[j, 0]
                        dvy = zero if DIM == 2 else vyi - fvel[j, 1]
                        dvz = vzi - fvel[j, 2]
                        dot = vel_dot_r(dx, dy, dz, dvx, dvy, dvz)
                        ar += sh * dot
                        inv_re, inv_both = reciprocals(VISC, rr2, rhoi, rhoj, C.eta2)
                        q = I32(vdt_q(dot, inv_re, rr2, C.fourh2, vq_scale, C.vq_cap))
                        vq = q if q > vq else vq
                        pav = av_unit(dot, inv_both, C.kav_ff) if VISC == 1 else zero
                        sxx = sxy = sxz = syy = syz = szz = zero
                        if VISC == 2:
                            sxx = txx + ftau[j, 0]
                            sxy = txy + ftau[j, 1]
                            sxz = txz + ftau[j, 2]
                            syy = tyy + ftau[j, 3]
                            syz = tyz + ftau[j, 4]
                            szz = tzz + ftau[j, 5]
                        fx, fy, fz = force_unit(KER, VISC, dx, dy, dz, dvx, dvy, dvz, rr2, pi_, pj, inv_rhoi,
                                                inv_rhoj, tensi, wr, pav, inv_both, C.visc_ff,
                                                sxx, sxy, sxz, syy, syz, szz, C.tens_pos, C.tens_neg)
                        ax += sh * fx
                        ay += sh * fy
                        az += sh * fz
                        if VISC == 2:
                            u0, u1, u2, u3, u4, u5 = velgrad_unit(dx, dy, dz, dvx, dvy, dvz, sh * inv_rhoj)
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
                                psi = fourtakas_psi(rhoi, rhoj, C.gx * dx + C.gy * dy + C.gz * dz, C.rho0_over_b,
                                                    C.rh1, C.rh2, C.rh3)
                            dd += ddt_unit(psi, sh, rr2, inv_re, inv_rhoj)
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
            nbound = 0
            bx = by = bz = br = zero
            hxx = hxy = hxz = hyy = hyz = hzz = zero
            for zz in range(z0, z1 + 1):
                for yy in range(y0, y1 + 1):
                    base = ncx * (yy + ncy * zz)
                    for j in range(bcellstart[base + x0], bcellstart[base + x1 + 1]):
                        dx = FT(xi - bpos[j, 0])
                        dy = zero if DIM == 2 else FT(yi - bpos[j, 1])
                        dz = FT(zi - bpos[j, 2])
                        rr2 = dx * dx + dy * dy + dz * dz
                        sh = wshape(rr2, C.half_inv_h) if KER == 2 else cshape(rr2, C.inv_h)
                        wr = cubic_w(rr2, C.inv_h, C.alpha) * C.inv_wdp if KER == 1 else zero
                        rhoj = brho[j]
                        pj = bpress[j]
                        inv_rhoj = one / rhoj
                        dvx = vxi - bvel[j, 0]
                        dvy = zero if DIM == 2 else vyi - bvel[j, 1]
                        dvz = vzi - bvel[j, 2]
                        dot = vel_dot_r(dx, dy, dz, dvx, dvy, dvz)
                        br += sh * dot
                        inv_re, inv_both = reciprocals(VISC, rr2, rhoi, rhoj, C.eta2)
                        q = I32(vdt_q(dot, inv_re, rr2, C.fourh2, vq_scale, C.vq_cap))
                        vq = q if q > vq else vq
                        if rr2 <= C.fourh2:
                            nbound += 1
                        pav = av_unit(dot, inv_both, C.kav_fb) if VISC == 1 else zero
                        # a wall carries no SPS stress of its own
                        fx, fy, fz = force_unit(KER, VISC, dx, dy, dz, dvx, dvy, dvz, rr2, pi_, pj, inv_rhoi,
                                                inv_rhoj, tensi, wr, pav, inv_both, C.visc_fb,
                                                txx, txy, txz, tyy, tyz, tzz, C.tens_pos, C.tens_neg)
                        bx += sh * fx
                        by += sh * fy
                        bz += sh * fz
                        if VISC == 2:
                            u0, u1, u2, u3, u4, u5 = velgrad_unit(dx, dy, dz, dvx, dvy, dvz, sh * inv_rhoj)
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
            viscdt[i] = FT(vq) / vq_scale
            if VISC == 2:
                gradvel[i, 0] = gxx - C.mbf_b * hxx
                gradvel[i, 1] = gxy - C.mbf_b * hxy
                gradvel[i, 2] = gxz - C.mbf_b * hxz
                gradvel[i, 3] = gyy - C.mbf_b * hyy
                gradvel[i, 4] = gyz - C.mbf_b * hyz
                gradvel[i, 5] = gzz - C.mbf_b * hzz

    return fluid_forces


def make_bound_interaction(KER, VISC, DIM, FSI, FT):
    """Density rate of every boundary particle (DBC continuity with the fluid) and, with ``FSI``,
    the reaction acceleration and the density-rate coefficient rows of the structure particles."""
    p = _cuda.phys()
    f = _fl()
    wfac, cfac, cubic_w = p.wendland_fac, p.cubic_fac, p.cubic_w
    artificial, laminar = p.visc_artificial, p.visc_laminar
    vel_dot_r, tensile, reaction_unit = f.vel_dot_r, f.tensile, f.reaction_unit
    cell_of_, ranges_ = f.cell_of, f.ranges
    zero = FT(0.0)
    one = FT(1.0)

    def bound_interaction(bpos, bvel, brho, bpress, bcellstart, fsirow, fpos, fvel, frho, fpress, ftau,
                          fcellstart, ncx, ncy, ncz, R, C, drho, facc):
        i = cuda.grid(1)
        if i < brho.shape[0]:
            c = cell_of_(bcellstart, i)
            x0, x1, y0, y1, z0, z1 = ranges_(c, ncx, ncy, ncz, DIM, R)
            xi = bpos[i, 0]
            yi = bpos[i, 1]
            zi = bpos[i, 2]
            vxi = bvel[i, 0]
            vyi = bvel[i, 1]
            vzi = bvel[i, 2]
            force = False
            if FSI:
                force = fsirow[i] >= 0
            ar = ax = ay = az = gx = gy = gz = zero
            rhoi = brho[i]
            pi_ = bpress[i]
            tensi = tensile(KER, pi_, rhoi, C.tens_pos, C.tens_neg)
            for zz in range(z0, z1 + 1):
                for yy in range(y0, y1 + 1):
                    base = ncx * (yy + ncy * zz)
                    for j in range(fcellstart[base + x0], fcellstart[base + x1 + 1]):
                        dx = FT(xi - fpos[j, 0])
                        dy = FT(yi - fpos[j, 1])
                        dz = FT(zi - fpos[j, 2])
                        rr2 = dx * dx + dy * dy + dz * dz
                        dvx = vxi - fvel[j, 0]
                        dvy = vyi - fvel[j, 1]
                        dvz = vzi - fvel[j, 2]
                        fac = wfac(rr2, C.inv_h, C.bfac) if KER == 2 else cfac(rr2, C.inv_h, C.bfac)
                        ar += C.massf * vel_dot_r(dx, dy, dz, dvx, dvy, dvz) * fac
                        if force:
                            gx += C.massf * dx * fac
                            gy += C.massf * dy * fac
                            gz += C.massf * dz * fac
                            if rr2 < C.fourh2:
                                t0 = t1 = t2 = t3 = t4 = t5 = zero
                                if VISC == 2:
                                    t0 = ftau[j, 0]
                                    t1 = ftau[j, 1]
                                    t2 = ftau[j, 2]
                                    t3 = ftau[j, 3]
                                    t4 = ftau[j, 4]
                                    t5 = ftau[j, 5]
                                rhoj = frho[j]
                                wr = cubic_w(rr2, C.inv_h, C.alpha) * C.inv_wdp if KER == 1 else zero
                                inv_re = one / (rr2 + C.eta2)
                                inv_rsum = one / (rhoi + rhoj)
                                pav = zero
                                if VISC == 1:
                                    pav = artificial(vel_dot_r(dx, dy, dz, dvx, dvy, dvz), inv_re, C.h, C.visc_fb,
                                                     inv_rsum, C.massf)
                                kv = zero
                                if VISC >= 2:
                                    kv = laminar(inv_re, C.visc_fb, inv_rsum, C.massf, fac * rr2)
                                rx, ry, rz = reaction_unit(KER, VISC, dx, dy, dz, dvx, dvy, dvz, rr2, fac, wr, rhoi,
                                                           pi_, tensi, rhoj, fpress[j], pav, kv,
                                                           t0, t1, t2, t3, t4, t5, C.massf, C.tens_pos, C.tens_neg)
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

    return bound_interaction


def make_sps_update(FT):
    """SPS stress (over rho^2) of every fluid particle from its velocity gradient."""
    sps_tau = _cuda.phys().sps_tau
    one = FT(1.0)

    def sps_update(frho, gradvel, C, tau):
        i = cuda.grid(1)
        if i < frho.shape[0]:
            t0, t1, t2, t3, t4, t5 = sps_tau(gradvel[i, 0], gradvel[i, 1], gradvel[i, 2], gradvel[i, 3],
                                             gradvel[i, 4], gradvel[i, 5], C.smag, C.blin, one / frho[i],
                                             C.two_thirds)
            tau[i, 0] = t0
            tau[i, 1] = t1
            tau[i, 2] = t2
            tau[i, 3] = t3
            tau[i, 4] = t4
            tau[i, 5] = t5

    return sps_update


def make_structure_density(FT):
    """Density of the structure rows (``fsirow >= 0``) after a Verlet step, floored at ``rho0``."""

    def structure_density(rho, rho_m1, drho, bvel, fsirow, vbar, facc, dt, rho0):
        i = cuda.grid(1)
        if i < rho.shape[0]:
            r = fsirow[i]
            if r >= 0:
                d = drho[i]
                for c in range(3):
                    d += (vbar[r, c] - bvel[i, c]) * facc[r, 3 + c]
                rn = rho_m1[i] + d * dt
                rho[i] = rn if rn > rho0 else rho0

    return structure_density


# -- launchers ------------------------------------------------------------------------------------

def _launch(k, n, *args):
    if n:
        k[_cuda.blocks(n), _cuda.THREADS](*args)


def _ft(arr):
    return _cuda.numba_type(arr.dtype)


def pressure(rho, C, out):
    """Tait pressure ``out[i]`` of every particle from ``rho`` (``interactions.pressure``)."""
    _launch(_cuda.kernel(make_pressure, _ft(rho)), rho.shape[0], rho, C, out)


def fluid_forces(KER, VISC, DDT, DIM, fpos, fvel, frho, fpress, ftau, fcellstart, bpos, bvel, brho, bpress,
                 bcellstart, ncx, ncy, ncz, R, C, vq_scale, ace, drho, viscdt, gradvel):
    """``interactions.fluid_forces`` on the GPU: into ``ace`` (n, 3), ``drho``, ``viscdt`` (n,) and,
    with ``VISC == 2``, ``gradvel`` (n, 6) of the fluid particles, sorted by cell with
    ``fcellstart`` (``bcellstart`` for the boundary particles), from their fluid and boundary
    neighbours. ``ftau`` / ``gradvel`` may be empty (0, 6) unless ``VISC == 2``. Grid ``ncx x ncy x
    ncz`` cells of ``2h / R``; ``C`` the pair constants and ``vq_scale`` the quantum of the viscous
    dt term, both in the compute precision (the dtype of ``frho``)."""
    _launch(_cuda.kernel(make_fluid_forces, int(KER), int(VISC), int(DDT), int(DIM), _ft(frho)), frho.shape[0],
            fpos, fvel, frho, fpress, ftau, fcellstart, bpos, bvel, brho, bpress, bcellstart,
            int(ncx), int(ncy), int(ncz), int(R), C, vq_scale, ace, drho, viscdt, gradvel)


def bound_interaction(KER, VISC, DIM, FSI, bpos, bvel, brho, bpress, bcellstart, fsirow, fpos, fvel, frho, fpress,
                      ftau, fcellstart, ncx, ncy, ncz, R, C, drho, facc):
    """``interactions.bound_interaction`` on the GPU: the DBC density rate ``drho`` of every boundary
    particle; with ``FSI``, rows with ``fsirow >= 0`` also get the reaction acceleration per unit
    boundary mass in ``facc[fsirow, :3]`` and the coefficient of their own velocity in their
    density rate in ``facc[fsirow, 3:]``."""
    _launch(_cuda.kernel(make_bound_interaction, int(KER), int(VISC), int(DIM), bool(FSI), _ft(brho)),
            brho.shape[0], bpos, bvel, brho, bpress, bcellstart, fsirow, fpos, fvel, frho, fpress, ftau,
            fcellstart, int(ncx), int(ncy), int(ncz), int(R), C, drho, facc)


def sps_update(frho, gradvel, C, tau):
    """SPS stress over rho^2 ``tau`` (n, 6) from the velocity gradients ``gradvel`` (``interactions.sps_update``)."""
    _launch(_cuda.kernel(make_sps_update, _ft(frho)), frho.shape[0], frho, gradvel, C, tau)


def structure_density(rho, rho_m1, drho, bvel, fsirow, vbar, facc, dt, rho0):
    """Density of the structure rows after a Verlet step (``interactions.structure_density``);
    ``dt`` and ``rho0`` in the compute precision."""
    _launch(_cuda.kernel(make_structure_density, _ft(rho)), rho.shape[0], rho, rho_m1, drho, bvel, fsirow, vbar,
            facc, dt, rho0)


# -- PTX cases ------------------------------------------------------------------------------------

#: precision modes: (name, position type, compute type)
PRECISIONS = (("f64", numba.float64, numba.float64), ("f32", numba.float32, numba.float32),
              ("mixed", numba.float64, numba.float32))


def _arr(t, nd):
    return numba.types.Array(t, nd, "C")


def _consts(FT):
    return numba.types.NamedUniTuple(FT, len(PairConstants._fields), PairConstants)


def fluid_forces_types(PT, FT):
    i64 = numba.int64
    a1, a2, p2, c1 = _arr(FT, 1), _arr(FT, 2), _arr(PT, 2), _arr(i64, 1)
    return (p2, a2, a1, a1, a2, c1, p2, a2, a1, a1, c1, i64, i64, i64, i64, _consts(FT), FT, a2, a1, a1, a2)


def bound_interaction_types(PT, FT):
    i64 = numba.int64
    a1, a2, p2, c1 = _arr(FT, 1), _arr(FT, 2), _arr(PT, 2), _arr(i64, 1)
    return (p2, a2, a1, a1, c1, c1, p2, a2, a1, a1, a2, c1, i64, i64, i64, i64, _consts(FT), a1, a2)


#: (KER, VISC, DDT, DIM) of the fluid loop compiled by :func:`ptx_cases`: every value of every flag
#: (and each VISC with each DDT of its row), each dimension with both kernels
FLUID_FLAGS = ((2, 1, 2, 2), (2, 2, 1, 2), (2, 3, 3, 3), (2, 0, 0, 3), (1, 1, 1, 3), (1, 2, 3, 2), (1, 3, 0, 2),
               (1, 0, 2, 3))
#: (KER, VISC, DIM, FSI) of the boundary loop
BOUND_FLAGS = ((2, 1, 2, True), (2, 2, 3, True), (1, 3, 3, False), (1, 0, 2, True), (2, 0, 3, False))


def ptx_cases():
    """``(name, pyfunc, argtypes)`` of every kernel of this module for :func:`_cuda.compile_ptx`:
    every flag value of the pair loops at least once (:data:`FLUID_FLAGS`, :data:`BOUND_FLAGS`),
    the first combination in the three precisions and each other one in one of them, and each
    small kernel in the three precisions."""
    i64 = numba.int64
    for pname, PT, FT in PRECISIONS:
        a1, a2 = _arr(FT, 1), _arr(FT, 2)
        yield f"pressure-{pname}", make_pressure(FT), (a1, _consts(FT), a1)
        yield f"sps_update-{pname}", make_sps_update(FT), (a1, a2, _consts(FT), a2)
        yield (f"structure_density-{pname}", make_structure_density(FT),
               (a1, a1, a1, a2, _arr(i64, 1), a2, a2, FT, FT))
    for n, (KER, VISC, DDT, DIM) in enumerate(FLUID_FLAGS):
        # the dam break's choice in every precision, the others in one each, rotating
        modes = PRECISIONS if n == 0 else (PRECISIONS[n % 3],)
        for pname, PT, FT in modes:
            yield (f"fluid_forces-K{KER}V{VISC}D{DDT}-{DIM}d-{pname}", make_fluid_forces(KER, VISC, DDT, DIM, FT),
                   fluid_forces_types(PT, FT))
    for n, (KER, VISC, DIM, FSI) in enumerate(BOUND_FLAGS):
        modes = PRECISIONS if n == 0 else (PRECISIONS[n % 3],)
        for pname, PT, FT in modes:
            yield (f"bound_interaction-K{KER}V{VISC}-{DIM}d-{'fsi' if FSI else 'dbc'}-{pname}",
                   make_bound_interaction(KER, VISC, DIM, FSI, FT), bound_interaction_types(PT, FT))
