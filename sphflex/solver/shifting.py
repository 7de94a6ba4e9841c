"""Particle shifting (Lind et al., JCP 2012; DualSPHysics' ``Shifting``, ``ShiftCoef``, ``ShiftTFS``).

After the update of a step, every fluid particle moves by

    dr_a = ShiftCoef * h * |v_a| * dt * grad C_a,      grad C_a = sum_b V_b grad_a W_ab

(``ShiftCoef < 0``, default -2: Lind's ``dr = -A h |v| dt grad C`` with ``A = -ShiftCoef``), down
the gradient of the particle concentration: clumps spread out and voids close, while the flow
itself (velocity, density) is left as it is. The gradient is taken in the last interaction of
the step (the corrector's for the Symplectic scheme), from the fluid and, by mode, from the
boundary: ``Shifting`` 1 fluid only, 2 fluid and the moving boundary (structures included), 3 and
4 every particle.

Free surface (``ShiftTFS > 0``): where the divergence of position ``div r_a = -sum_b V_b F r^2``
(``dim`` in the bulk) falls below ``ShiftTFS``, the particle is at a free surface and modes 1-3
do not shift it; mode 4 ("full advanced") shifts it along the surface only, its displacement
less its component along ``grad C`` (Lind et al.'s surface treatment, sec. 3.2; sphflex's own
form, not DualSPHysics' ``ShiftAdv*`` scheme, whose options are refused).

Particles of inlet/outlet zones are neighbours but are not shifted (their motion is imposed).
"""
from __future__ import annotations

import math

from numba import literally, prange

from ._numba import njit
from .interactions import _fac, _ranges
from .physics import cpu as phys


@njit(parallel=True)
def concentration(KER, DIM, BOUND, fpos, frho, fcellstart, focc, bpos, brho, bcellstart, bmask,
                  ncx, ncy, ncz, R, inv_h, bfac, fourh2, massf, massb, grad, divr):
    """``grad C`` and ``div r`` of every fluid particle, one gather per particle. ``BOUND``:
    0 fluid neighbours only, 1 boundary neighbours where ``bmask`` is 1, 2 every boundary
    neighbour."""
    literally(KER)
    literally(DIM)
    literally(BOUND)
    for oc in prange(focc.shape[0]):
        c = focc[oc]
        x0, x1, y0, y1, z0, z1 = _ranges(c, ncx, ncy, ncz, DIM, R)
        for i in range(fcellstart[c], fcellstart[c + 1]):
            xi = fpos[i, 0]
            yi = fpos[i, 1]
            zi = fpos[i, 2]
            gx = 0.0
            gy = 0.0
            gz = 0.0
            dv = 0.0
            for zz in range(z0, z1 + 1):
                for yy in range(y0, y1 + 1):
                    base = ncx * (yy + ncy * zz)
                    for j in range(fcellstart[base + x0], fcellstart[base + x1 + 1]):
                        dx = xi - fpos[j, 0]
                        dy = yi - fpos[j, 1]
                        dz = zi - fpos[j, 2]
                        rr2 = dx * dx + dy * dy + dz * dz
                        if rr2 < fourh2 and rr2 > 0.0:
                            a, b, cc, d = phys.shift_concentration_terms(
                                dx, dy, dz, rr2, _fac(KER, rr2, inv_h, bfac), massf / frho[j])
                            gx += a
                            gy += b
                            gz += cc
                            dv += d
                    if BOUND > 0:
                        for j in range(bcellstart[base + x0], bcellstart[base + x1 + 1]):
                            if BOUND == 1 and bmask[j] == 0:
                                continue
                            dx = xi - bpos[j, 0]
                            dy = yi - bpos[j, 1]
                            dz = zi - bpos[j, 2]
                            rr2 = dx * dx + dy * dy + dz * dz
                            if rr2 < fourh2:
                                a, b, cc, d = phys.shift_concentration_terms(
                                    dx, dy, dz, rr2, _fac(KER, rr2, inv_h, bfac), massb / brho[j])
                                gx += a
                                gy += b
                                gz += cc
                                dv += d
            grad[i, 0] = gx
            grad[i, 1] = gy
            grad[i, 2] = gz
            divr[i] = dv


@njit(parallel=True)
def apply_shift(pos, vel, grad, divr, zone, coef_h_dt, tfs, SURFACE, stats):
    """Move the fluid particles by ``coef*h*dt*|v| grad C`` (see the module text). ``SURFACE``:
    0 no free-surface detection, 1 surface particles are not shifted, 2 they are shifted along
    the surface only. ``zone`` (length 0 without inlet/outlet zones): zone particles stay.
    ``stats[i]``: the shift's length (for the run's report)."""
    nz = zone.shape[0]
    for i in prange(pos.shape[0]):
        if nz and zone[i] >= 0:
            stats[i] = 0.0
            continue
        v = math.sqrt(vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2])
        k = coef_h_dt * v
        sx = k * grad[i, 0]
        sy = k * grad[i, 1]
        sz = k * grad[i, 2]
        if SURFACE > 0 and divr[i] < tfs:
            if SURFACE == 1:
                sx = 0.0
                sy = 0.0
                sz = 0.0
            else:
                g2 = grad[i, 0] * grad[i, 0] + grad[i, 1] * grad[i, 1] + grad[i, 2] * grad[i, 2]
                if g2 > 0.0:
                    p = (sx * grad[i, 0] + sy * grad[i, 1] + sz * grad[i, 2]) / g2
                    sx -= p * grad[i, 0]
                    sy -= p * grad[i, 1]
                    sz -= p * grad[i, 2]
        pos[i, 0] += sx
        pos[i, 1] += sy
        pos[i, 2] += sz
        stats[i] = math.sqrt(sx * sx + sy * sy + sz * sz)
