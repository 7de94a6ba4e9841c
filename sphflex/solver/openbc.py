"""Inlet/outlet zones at run time (Tafuni, Dominguez, Vacondio & Crespo, CMAME 2018), CPU backend.

The zones' particles are fluid particles of the fluid group with ``zone[i] = k`` (``-1``: an
ordinary fluid particle) and ``col[i]``, the column (first-layer lattice point) they belong to.
They take part in every pair loop as fluid neighbours, so the fluid next to a zone sees a full
kernel support; their own accelerations and density rates are discarded (:meth:`InOutRuntime.zero`):
their velocity and density are *imposed* at the start of every step (:meth:`InOutRuntime.impose`,
in the step's first interaction), held over the step, and they move with that velocity.

* velocity ``mode 0/1``: ``v(z, t) n`` (uniform, linear or parabolic in z, fixed or linear in
  time between the table's rows); ``mode 2``: extrapolated from the fluid;
* density ``mode 0``: ``rhop0``; ``1``: hydrostatic below ``zsurf``; ``2``: extrapolated.

Extrapolation (Tafuni et al. 2018, sec. 3.2): a zone particle at depth ``s < 0`` behind the
interface has its ghost node ``x_g = x - 2 s n`` mirrored into the fluid. From the fluid
particles around the ghost node the first-order corrected SPH system (Liu & Liu 2006)
``A [f_g, grad f_g] = b``, ``A = sum_j V_j [W, W d^T; grad W, grad W d^T]``, ``b = sum_j V_j f_j
[W; grad W]`` with ``d = x_j - x_g`` gives the value and gradient at the ghost node; the
particle takes ``f_g + grad f_g . (x - x_g)``. Where ``|det A| < determlimit`` (DualSPHysics'
option: ``1e-3`` for first order, the default ``1e+3`` for zeroth order), it takes the Shepard
value ``sum V_j f_j W / sum V_j W``. Always computed in float64 (``extrapolatemode`` 1-3 choose
float precisions on DualSPHysics' GPU; sphflex accepts them all).

Once per step (:meth:`InOutRuntime.step`, after the update and the checks):

* a zone particle that crossed the interface (``s > 0``) becomes fluid;
* a zone particle beyond the back of its zone (``s <= -depth``) is removed;
* a fluid particle inside a zone: ``inputtreatment`` 0 nothing, 1 it joins the zone (an
  outlet), 2 it is removed (an inlet);
* refilling: where the back-most particle of a column is more than ``dp`` from the back of the
  zone and moves inward (``v . n > 0``), a new particle is made ``dp`` behind it, a copy of it
  (so every carried array, the integrator's included, holds sensible values); ``refilling 1``
  makes none at or above ``zsurf``. This one rule serves DualSPHysics' modes 0 and 2 (a reverse
  flow through an outlet opens gaps at its back, which it fills). A column of a zone with an
  imposed inward velocity that has emptied gets a particle at its back.

New particles get ids from ``next_id`` on (the case's particle count at the start), so ids stay
unique over a run; the counters (``created``, ``removed``, ...) and ``next_id`` are checkpointed.
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from ..cases.inout import check_inside, initial_layers, transverse_basis
from ._numba import njit
from .physics import cpu as phys


@njit(parallel=True)
def _classify(pos, zone, zn, zo, zdepth, zt, ze1, ze2, action):
    """Per particle: 0 nothing, 1 zone particle -> fluid, 2 remove, 3 + k fluid -> zone k."""
    nz = zn.shape[0]
    for i in prange(pos.shape[0]):
        a = 0
        k = zone[i]
        if k >= 0:
            s = ((pos[i, 0] - zo[k, 0]) * zn[k, 0] + (pos[i, 1] - zo[k, 1]) * zn[k, 1]
                 + (pos[i, 2] - zo[k, 2]) * zn[k, 2])
            if s > 0.0:
                a = 1
            elif s <= -zdepth[k]:
                a = 2
        else:
            for kk in range(nz):
                dx = pos[i, 0] - zo[kk, 0]
                dy = pos[i, 1] - zo[kk, 1]
                dz = pos[i, 2] - zo[kk, 2]
                s = dx * zn[kk, 0] + dy * zn[kk, 1] + dz * zn[kk, 2]
                if s <= 0.0 and s > -zdepth[kk]:
                    t1 = dx * ze1[kk, 0] + dy * ze1[kk, 1] + dz * ze1[kk, 2]
                    t2 = dx * ze2[kk, 0] + dy * ze2[kk, 1] + dz * ze2[kk, 2]
                    if t1 >= zt[kk, 0] and t1 <= zt[kk, 1] and t2 >= zt[kk, 2] and t2 <= zt[kk, 3]:
                        a = 3 + kk
                        break
        action[i] = a


@njit()
def _column_backs(pos, zone, col, rows, k, zn, zo, back_s, back_row):
    """Deepest (most negative ``s``) particle of every column of zone ``k`` among ``rows``."""
    for c in range(back_s.shape[0]):
        back_s[c] = 1e300
        back_row[c] = -1
    for r in range(rows.shape[0]):
        i = rows[r]
        if zone[i] == k:
            s = ((pos[i, 0] - zo[0]) * zn[0] + (pos[i, 1] - zo[1]) * zn[1] + (pos[i, 2] - zo[2]) * zn[2])
            c = col[i]
            if s < back_s[c]:
                back_s[c] = s
                back_row[c] = i


@njit()
def _nearest_seed(pos, rows, seeds, out):
    for r in range(rows.shape[0]):
        i = rows[r]
        best = 1e300
        bc = 0
        for c in range(seeds.shape[0]):
            d0 = pos[i, 0] - seeds[c, 0]
            d1 = pos[i, 1] - seeds[c, 1]
            d2 = pos[i, 2] - seeds[c, 2]
            d = d0 * d0 + d1 * d1 + d2 * d2
            if d < best:
                best = d
                bc = c
        out[r] = bc


@njit()
def _w(KER, rr2, inv_h, alpha):
    if KER == 2:
        return phys.wendland_w(rr2, inv_h, alpha)
    return phys.cubic_w(rr2, inv_h, alpha)


@njit()
def _fac64(KER, rr2, inv_h, bfac):
    if KER == 2:
        return phys.wendland_fac(rr2, inv_h, bfac)
    return phys.cubic_fac(rr2, inv_h, bfac)


@njit()
def _solve_multi(A, B, m):
    """Gaussian elimination with partial pivoting of ``A X = B`` (``m x m``, 4 right-hand
    sides) in place: ``B`` becomes ``X``. Returns the determinant of ``A`` (0: singular)."""
    det = 1.0
    for c in range(m):
        p = c
        for r in range(c + 1, m):
            if abs(A[r, c]) > abs(A[p, c]):
                p = r
        if A[p, c] == 0.0:
            return 0.0
        if p != c:
            for k in range(m):
                t = A[c, k]
                A[c, k] = A[p, k]
                A[p, k] = t
            for q in range(4):
                t = B[c, q]
                B[c, q] = B[p, q]
                B[p, q] = t
            det = -det
        det *= A[c, c]
        for r in range(c + 1, m):
            f = A[r, c] / A[c, c]
            for k in range(c, m):
                A[r, k] -= f * A[c, k]
            for q in range(4):
                B[r, q] -= f * B[c, q]
    for q in range(4):
        for c in range(m - 1, -1, -1):
            s = B[c, q]
            for k in range(c + 1, m):
                s -= A[c, k] * B[k, q]
            B[c, q] = s / A[c, c]
    return det


@njit(parallel=True)
def _impose(KER, DIM, rows, pos, vel, rho, zone, fcellstart, origin, inv_cell, ncx, ncy, ncz, R,
            zn, zo, vmode, vcoef, rmode, zsurf, hydro, inv_gamma, rho0, massf, inv_h, alpha, bfac, fourh2,
            determlimit, nlow, work):
    """Velocity and density of the zone particles ``rows`` (see the module text). ``work``:
    ``(len(rows), 4, 17)`` scratch (the systems of every particle, allocated once per call)."""
    m = DIM + 1
    for r in prange(rows.shape[0]):
        i = rows[r]
        k = zone[i]
        xi = np.float64(pos[i, 0])
        yi = np.float64(pos[i, 1])
        zi = np.float64(pos[i, 2])
        if vmode[k] != 2:
            v = vcoef[k, 0] + vcoef[k, 1] * zi + vcoef[k, 2] * zi * zi
            vel[i, 0] = v * zn[k, 0]
            vel[i, 1] = v * zn[k, 1]
            vel[i, 2] = v * zn[k, 2]
        if rmode[k] == 0:
            rho[i] = rho0
        elif rmode[k] == 1:
            dz = zsurf[k] - zi
            rho[i] = rho0 * (1.0 + hydro * dz) ** inv_gamma if dz > 0.0 else rho0
        if vmode[k] != 2 and rmode[k] != 2:
            continue
        # the ghost node, mirrored across the interface into the fluid
        s = (xi - zo[k, 0]) * zn[k, 0] + (yi - zo[k, 1]) * zn[k, 1] + (zi - zo[k, 2]) * zn[k, 2]
        gx = xi - 2.0 * s * zn[k, 0]
        gy = yi - 2.0 * s * zn[k, 1]
        gz = zi - 2.0 * s * zn[k, 2]
        cx = min(max(int((gx - origin[0]) * inv_cell), 0), ncx - 1)
        cy = min(max(int((gy - origin[1]) * inv_cell), 0), ncy - 1)
        cz = min(max(int((gz - origin[2]) * inv_cell), 0), ncz - 1)
        A = work[r, :, 0:4]
        B = work[r, :, 4:8]       # right-hand sides: rho, vx, vy, vz
        Mq = work[r, :, 8:12]
        X = work[r, :, 12:16]
        vals = work[r, :, 16]
        for a in range(4):
            for q in range(17):
                work[r, a, q] = 0.0
        x0 = max(cx - R, 0)
        x1 = min(cx + R, ncx - 1)
        y0 = 0
        y1 = 0
        if DIM == 3:
            y0 = max(cy - R, 0)
            y1 = min(cy + R, ncy - 1)
        z0 = max(cz - R, 0)
        z1 = min(cz + R, ncz - 1)
        for zz in range(z0, z1 + 1):
            for yy in range(y0, y1 + 1):
                base = ncx * (yy + ncy * zz)
                for j in range(fcellstart[base + x0], fcellstart[base + x1 + 1]):
                    if zone[j] >= 0:
                        continue
                    dx = np.float64(pos[j, 0]) - gx
                    dy = np.float64(pos[j, 1]) - gy
                    dz = np.float64(pos[j, 2]) - gz
                    rr2 = dx * dx + dy * dy + dz * dz
                    if rr2 >= fourh2:
                        continue
                    vj = massf / np.float64(rho[j])
                    w = _w(KER, rr2, inv_h, alpha) * vj
                    f = _fac64(KER, rr2, inv_h, bfac) * vj   # grad_g W = -F d
                    if DIM == 2:
                        d0 = dx
                        d1 = dz
                        g0 = -f * dx
                        g1 = -f * dz
                        row = (w, g0, g1, 0.0)
                        dd = (1.0, d0, d1, 0.0)
                    else:
                        g0 = -f * dx
                        g1 = -f * dy
                        g2 = -f * dz
                        row = (w, g0, g1, g2)
                        dd = (1.0, dx, dy, dz)
                    fj = (np.float64(rho[j]), np.float64(vel[j, 0]), np.float64(vel[j, 1]), np.float64(vel[j, 2]))
                    for a in range(m):
                        for c in range(m):
                            A[a, c] += row[a] * dd[c]
                        for q in range(4):
                            B[a, q] += row[a] * fj[q]
        if A[0, 0] <= 0.0:
            # no fluid around the ghost node: rhop0 and the velocity it has
            if rmode[k] == 2:
                rho[i] = rho0
            continue
        # the ghost node's offset to the particle
        ox = xi - gx
        oy = yi - gy
        oz = zi - gz
        first = False
        if determlimit < 1e2:
            # one elimination for the four right-hand sides, on copies (the Shepard fallback
            # needs the sums)
            for a in range(m):
                for cc in range(m):
                    Mq[a, cc] = A[a, cc]
                for q in range(4):
                    X[a, q] = B[a, q]
            det = _solve_multi(Mq, X, m)
            if abs(det) >= determlimit:
                first = True
                for q in range(4):
                    if DIM == 2:
                        vals[q] = X[0, q] + X[1, q] * ox + X[2, q] * oz
                    else:
                        vals[q] = X[0, q] + X[1, q] * ox + X[2, q] * oy + X[3, q] * oz
        if not first:
            nlow[r] = 1
            for q in range(4):
                vals[q] = B[0, q] / A[0, 0]
        if rmode[k] == 2:
            rho[i] = vals[0]
        if vmode[k] == 2:
            vel[i, 0] = vals[1]
            vel[i, 1] = vals[2]
            vel[i, 2] = vals[3]


@njit(parallel=True)
def _zero_rows(rows, ace, drho):
    for r in prange(rows.shape[0]):
        i = rows[r]
        ace[i, 0] = 0.0
        ace[i, 1] = 0.0
        ace[i, 2] = 0.0
        drho[i] = 0.0


class InOutRuntime:
    """The inlet/outlet zones of a run on host groups (the CPU backend's)."""

    COUNTERS = ("created", "removed_back", "released", "converted", "removed_input", "removed_zsurf")

    def __init__(self, case, io, fluid, grid, kc, scene, dtype):
        self.case, self.io, self.fluid, self.grid = case, io, fluid, grid
        c = case.constants
        self.dp, self.rho0, self.h = c.dp, c.rhop0, c.h
        self.kernel, self.dim = scene.kernel, case.dim
        self.kc = kc
        zs = io.zones
        nz = len(zs)
        for z in zs:
            check_inside(z, case.domain, case.source)
        self.zn = np.array([z.normal for z in zs], dtype=np.float64)
        self.zo = np.array([z.origin for z in zs], dtype=np.float64)
        self.zdepth = np.array([z.depth for z in zs], dtype=np.float64)
        self.ze1 = np.zeros((nz, 3))
        self.ze2 = np.zeros((nz, 3))
        self.zt = np.zeros((nz, 4))
        for k, z in enumerate(zs):
            e1, e2 = transverse_basis(z.normal)
            self.ze1[k], self.ze2[k] = e1, e2
            d = z.seeds - z.origin
            t1, t2 = d @ e1, d @ e2
            h = 0.5 * self.dp
            self.zt[k] = (t1.min() - h, t1.max() + h, t2.min() - h, t2.max() + h)
        self.vmode = np.array([z.vel_mode for z in zs], dtype=np.int64)
        self.rmode = np.array([z.rhop_mode for z in zs], dtype=np.int64)
        self.vcoef = np.zeros((nz, 3))
        self.zsurf = np.zeros(nz)
        g = abs(c.gravity[2])
        self.hydro = c.rhop0 * g / c.b if c.b else 0.0
        self.counts = dict.fromkeys(self.COUNTERS, 0)
        self.low_order = 0            # extrapolations that fell back to zeroth order
        ps = case.particles
        self.next_id = int(len(ps.mk))
        # the zone arrays of the fluid group; then the layers made at the start
        f = fluid
        f.add("zone", dtype=np.int32, fill=-1)
        f.add("col", dtype=np.int32, fill=-1)
        f.add("mk", dtype=np.int32, values=ps.mk[f.id])
        extra = sum(len(z.seeds) * z.layers for z in zs)
        f.make_resizable(int(1.25 * (f.n + extra)) + 64)
        for k, z in enumerate(zs):
            if z.from_mk:
                rows = np.nonzero(f.mk == z.mk)[0]
                # the case's particles of the zone's mk are its first layer, one per column
                f.zone[rows] = k
                cols = np.empty(len(rows), dtype=np.int64)
                _nearest_seed(f.pos.astype(np.float64), rows, z.seeds, cols)
                f.col[rows] = cols
            pos, col = initial_layers(z, self.dp)
            if not len(pos):
                continue
            start = f.append(np.zeros(len(pos), dtype=np.int64))
            new = slice(start, f.n)
            f.pos[new] = pos
            f.vel[new] = 0.0
            f.rho[new] = self.rho0
            if f.has("tau"):
                f.tau[new] = 0.0
            f.zone[new] = k
            f.col[new] = col
            f.mk[new] = z.mk
            f.id[new] = np.arange(self.next_id, self.next_id + len(pos))
            self.next_id += len(pos)
        self._rows = np.zeros(0, dtype=np.int64)
        self._work = np.empty((0, 4, 17))
        self.nzone = self.zone_count()

    # -- checkpointed scalars ------------------------------------------------------------------
    def state(self):
        return {"next_id": self.next_id, "low_order": self.low_order, **self.counts}

    def load_state(self, d):
        self.next_id = int(d["next_id"])
        self.low_order = int(d.get("low_order", 0))
        for k in self.COUNTERS:
            self.counts[k] = int(d.get(k, 0))

    def zone_count(self):
        return int(np.count_nonzero(self.fluid.zone >= 0))

    # -- per interaction --------------------------------------------------------------------------
    def _profile(self, t):
        """Per zone, the imposed normal velocity as ``a + b z + c z^2`` at time ``t``."""
        for k, z in enumerate(self.io.zones):
            if z.vel_mode == 2:
                continue
            zz = np.array([0.0, 1.0, 2.0])
            v = z.velocity(t, zz)         # exact for polynomials up to degree 2
            c2 = (v[2] - 2.0 * v[1] + v[0]) / 2.0
            self.vcoef[k] = (v[0], v[1] - v[0] - c2, c2)
            if z.has_zsurf:
                self.zsurf[k] = z.zsurf(t)

    def impose(self, t, fcellstart):
        f, g = self.fluid, self.grid
        self._rows = np.nonzero(f.zone >= 0)[0]
        self._profile(t)
        kc = self.kc
        nlow = np.zeros(len(self._rows), dtype=np.int8)
        if self._work.shape[0] < len(self._rows):
            self._work = np.empty((int(1.5 * len(self._rows)) + 16, 4, 17))
        _impose(self.kernel, self.dim, self._rows, f.pos, f.vel, f.rho, f.zone, fcellstart, g.origin,
                1.0 / g.cell, int(g.n[0]), int(g.n[1]), int(g.n[2]), g.reach, self.zn, self.zo, self.vmode,
                self.vcoef, self.rmode, self.zsurf, self.hydro, 1.0 / self.case.constants.gamma, self.rho0, self.case.constants.massfluid,
                1.0 / self.h, kc["alpha"], kc["bfac"], 4.0 * self.h * self.h, float(self.io.determlimit), nlow,
                self._work)
        self.low_order += int(nlow.sum())

    def zero(self, t):
        f = self.fluid
        _zero_rows(np.nonzero(f.zone >= 0)[0], f.ace, f.drho)

    # -- per step -----------------------------------------------------------------------------------
    def step(self, t):
        """Release, remove, convert and refill (see the module text); returns the number of
        particles made less the number removed."""
        f = self.fluid
        if not f.n:
            return 0
        n0 = f.n
        action = np.empty(f.n, dtype=np.int8)
        _classify(f.pos, f.zone, self.zn, self.zo, self.zdepth, self.zt, self.ze1, self.ze2, action)
        c = self.counts
        if action.any():
            rel = action == 1
            if rel.any():
                f.zone[rel] = -1
                f.col[rel] = -1
                c["released"] += int(rel.sum())
            remove = action == 2
            c["removed_back"] += int(remove.sum())
            for k, z in enumerate(self.io.zones):
                into = np.nonzero(action == 3 + k)[0]
                if not len(into):
                    continue
                if z.treatment == 1:
                    cols = np.empty(len(into), dtype=np.int64)
                    _nearest_seed(f.pos, into, z.seeds, cols)
                    f.zone[into] = k
                    f.col[into] = cols
                    c["converted"] += len(into)
                elif z.treatment == 2:
                    remove[into] = True
                    c["removed_input"] += len(into)
            if remove.any():
                f.keep(~remove)
        zrows = np.nonzero(f.zone >= 0)[0]
        for k, z in enumerate(self.io.zones):
            if z.zsurf_remove and z.has_zsurf:
                zs = z.zsurf(t)
                above = (f.zone == k) & (f.pos[:, 2] >= zs)
                if above.any():
                    c["removed_zsurf"] += int(above.sum())
                    f.keep(~above)
                    zrows = np.nonzero(f.zone >= 0)[0]
            self._refill(k, z, t, zrows)
        return f.n - n0

    def _refill(self, k, z, t, zrows):
        f = self.fluid
        ns = len(z.seeds)
        back_s = np.empty(ns)
        back_row = np.empty(ns, dtype=np.int64)
        _column_backs(f.pos, f.zone, f.col, zrows, k, self.zn[k], self.zo[k], back_s, back_row)
        has = back_row >= 0
        n = self.zn[k]
        dp = self.dp
        vn = np.zeros(ns)
        vn[has] = f.vel[back_row[has]].astype(np.float64) @ n
        need = has & (back_s - dp > -z.depth) & (vn > 0.0)
        new_s = back_s - dp
        if z.vel_mode != 2:
            v0 = z.velocity(t, z.seeds[:, 2])
            empty = ~has & (v0 > 0.0)
            if empty.any() and f.n:
                need |= empty
                new_s = np.where(empty, -z.depth + 0.5 * dp, new_s)
                # an empty column copies the zone's first particle (its arrays are overwritten below)
                anyrow = np.nonzero(f.zone == k)[0]
                tmpl = anyrow[0] if len(anyrow) else 0
                back_row = np.where(empty, tmpl, back_row)
        if z.refilling == 1 and z.has_zsurf:
            need &= z.seeds[:, 2] < z.zsurf(t)
        cols = np.nonzero(need)[0]
        if not len(cols):
            return
        start = f.append(back_row[cols])
        new = slice(start, f.n)
        # the seeds are first-layer points, half a dp behind the interface
        f.pos[new] = z.seeds[cols] + (new_s[cols] + 0.5 * dp)[:, None] * n[None, :]
        if z.vel_mode != 2:
            f.vel[new] = (z.velocity(t, f.pos[new][:, 2].astype(np.float64))[:, None] * n[None, :])
        f.zone[new] = k
        f.col[new] = cols
        f.mk[new] = z.mk
        f.id[new] = np.arange(self.next_id, self.next_id + len(cols))
        self.next_id += len(cols)
        self.counts["created"] += len(cols)

    def describe(self):
        return "; ".join(z.describe() for z in self.io.zones)
