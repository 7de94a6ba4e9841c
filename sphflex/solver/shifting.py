"""Particle shifting (Lind et al., JCP 2012; DualSPHysics' ``Shifting``, ``ShiftCoef``, ``ShiftTFS``).

After the update of a step, every fluid particle moves by

    dr_a = ShiftCoef * h * |v_a| * dt * grad C_a,      grad C_a = sum_b V_b grad_a W_ab

(``ShiftCoef < 0``, default -2: Lind's ``dr = -A h |v| dt grad C`` with ``A = -ShiftCoef``), down
the gradient of the particle concentration: clumps spread out and voids close, while the flow
itself (velocity, density) is left as it is. The gradient is taken in the last interaction of
the step (the corrector's for the Symplectic scheme), from the fluid and, by mode, from the
boundary: ``Shifting`` 1 fluid only, 2 fluid and the moving boundary (structures included), 3
every particle. Mode 4 (DualSPHysics' advanced shifting, ``ShiftAdv*``) is refused by the run.

Free surface (``ShiftTFS > 0``): where the divergence of position ``div r_a = -sum_b V_b F r^2``
(``dim`` in the bulk) falls below ``ShiftTFS``, the particle is at a free surface and is not
shifted (a shift along ``grad C`` there would pull it out of the fluid).

Particles of inlet/outlet zones are neighbours but are not shifted (their motion is imposed).
"""
from __future__ import annotations

import math

import numpy as np
from numba import get_thread_id, literally, prange

from ._numba import njit
from .interactions import _ranges, _shape
from .physics import cpu as phys


@njit(inline="always")
def _pad(buf, n, npad, px, py, pz, zero):
    """Candidates ``n .. npad`` of a cell buffer: still particles 100 h away with no volume."""
    for k in range(n, npad):
        buf[0, k] = px
        buf[1, k] = py
        buf[2, k] = pz
        buf[3, k] = zero


@njit(inline="always")
def _buffer_sums(KER, DIM, xi, yi, zi, buf, n, C):
    """``sum shape * (V dx, V dy, V dz, -V r^2)`` of particle ``(xi, yi, zi)`` over the first
    ``n`` candidates of a cell buffer (rows x, y, z, V); contiguous and branch-free."""
    zero = C.one - C.one
    gx = zero
    gy = zero
    gz = zero
    dv = zero
    for k in range(n):
        dx = xi - buf[0, k]
        dy = zero if DIM == 2 else yi - buf[1, k]
        dz = zi - buf[2, k]
        rr2 = dx * dx + dy * dy + dz * dz
        a, b, cc, d = phys.shift_concentration_terms(dx, dy, dz, rr2, _shape(KER, rr2, C), buf[3, k])
        gx += a
        gy += b
        gz += cc
        dv += d
    return gx, gy, gz, dv


@njit(parallel=True)
def concentration(KER, DIM, BOUND, VW, fpos, frho, fcellstart, focc, bpos, brho, bcellstart, bmask,
                  ncx, ncy, ncz, R, C, bufs, bufb, grad, divr):
    """``grad C`` and ``div r`` of every fluid particle, one gather per particle. ``BOUND``:
    0 fluid neighbours only, 1 boundary neighbours weighted by ``bmask`` (1 or 0), 2 every
    boundary neighbour.

    Laid out as the fluid pair loop (:func:`sphflex.solver.interactions.fluid_forces`, whose
    per-thread buffers it borrows): the candidates of a cell are copied once into a
    structure-of-arrays buffer padded to the vector width ``VW`` with particles far away, so
    the inner loop is contiguous and branch-free (the kernel shape is 0 beyond 2h and every term
    carries ``r_ab``, so the self pair adds 0) and vectorises; ``bfac`` and the mass are applied
    once per particle."""
    literally(KER)
    literally(DIM)
    literally(BOUND)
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
                    buf[1, nf] = fpos[j, 1]
                    buf[2, nf] = fpos[j, 2]
                    buf[3, nf] = C.massf / frho[j]
                    nf += np.uint64(1)
                if BOUND > 0:
                    for j in range(bcellstart[base + x0], bcellstart[base + x1 + 1]):
                        bb[0, nb] = bpos[j, 0]
                        bb[1, nb] = bpos[j, 1]
                        bb[2, nb] = bpos[j, 2]
                        vol = C.massb / brho[j]
                        if BOUND == 1:
                            vol = vol * bmask[j]
                        bb[3, nb] = vol
                        nb += np.uint64(1)
        i0 = fcellstart[c]
        px = fpos[i0, 0] + C.pad
        vw = np.uint64(VW)
        nfp = (nf + vw - np.uint64(1)) // vw * vw
        nbp = (nb + vw - np.uint64(1)) // vw * vw
        _pad(buf, nf, nfp, px, fpos[i0, 1], fpos[i0, 2], zero)
        _pad(bb, nb, nbp, px, fpos[i0, 1], fpos[i0, 2], zero)
        for i in range(fcellstart[c], fcellstart[c + 1]):
            xi = fpos[i, 0]
            yi = fpos[i, 1]
            zi = fpos[i, 2]
            gx, gy, gz, dv = _buffer_sums(KER, DIM, xi, yi, zi, buf, nfp, C)
            if BOUND > 0:
                bx, by, bz, bd = _buffer_sums(KER, DIM, xi, yi, zi, bb, nbp, C)
                gx += bx
                gy += by
                gz += bz
                dv += bd
            grad[i, 0] = gx * C.bfac
            grad[i, 1] = gy * C.bfac
            grad[i, 2] = gz * C.bfac
            divr[i] = dv * C.bfac


@njit(parallel=True)
def apply_shift(pos, vel, grad, divr, zone, coef_h_dt, tfs, SURFACE, stats):
    """Move the fluid particles by ``coef*h*dt*|v| grad C`` (see the module text). ``SURFACE``:
    0 no free-surface detection, 1 particles with ``divr < tfs`` are not shifted. ``zone`` (length 0 without inlet/outlet zones): zone particles stay.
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
            sx = 0.0
            sy = 0.0
            sz = 0.0
        pos[i, 0] += sx
        pos[i, 1] += sy
        pos[i, 2] += sz
        stats[i] = math.sqrt(sx * sx + sy * sy + sz * sz)
