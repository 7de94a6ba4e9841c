"""Run-time gauges of DualSPHysics' ``<special><gauges>``: swl, velocity, maxz and force.

Timing follows DualSPHysics: a gauge measures when the simulated time has reached its next
``computedt`` instant inside ``computetime`` (``computedt = 0``: every step), keeps the
measurements at ``outputdt`` intervals inside ``outputtime`` (``0``: all), and writes
``Gauges<Kind>_<name>.csv`` (``;``-separated, units in the header) when ``output`` is true.
Defaults come from ``<default>``, then from DualSPHysics (computedt and outputdt = TimeOut,
output false).

* ``swl``: free-surface level along a line: points every ``pointdp`` from ``point0`` to
  ``point2``; the mass of each point, ``dp^dim sum_j m_j W(x - x_j)`` over the fluid (about one
  particle mass inside the fluid, half of it at the free surface); the level is
  where it first falls below ``masslimit`` (default ``coef * massfluid``, coef 0.4 in 2-D and
  0.5 in 3-D) after having been above it, interpolated between the last point above and the
  first point below (``point2`` if it never falls).
* ``velocity``: fluid velocity at a point, Shepard-normalised SPH interpolation.
* ``maxz``: highest fluid particle within ``distlimit`` (horizontal distance) of the vertical
  line from ``point0`` up to ``height``.
* ``force``: the force of the fluid on the boundary particles of ``mkbound`` (pressure and
  viscous pair forces, DBC).

The elements are checked when the case is read (:mod:`sphflex.cases.gauges`: names, numbers,
required values, file and line); the checks left here guard trees from older particle files.
"""
from __future__ import annotations

import math
import os

import numpy as np
from numba import literally, prange

from ..errors import CaseError, Where
from ..io.atomic import write_text
from . import interactions as ia
from ._numba import LiteralCall, njit
from .neighbours import sort_by_cell
from .physics import cpu as phys

KINDS = {"swl": "Swl", "velocity": "Vel", "maxz": "MaxZ", "force": "Force"}


@njit(parallel=True)
def point_sums(KER, DIM, pts, fpos, fvel, frho, fpress, mass, order, cellstart, origin, inv_cell,
               ncx, ncy, ncz, R, inv_h, alpha, out):
    """Per point: sum m W, sum W V, sum v W V (3), sum rho W V, sum p W V over fluid particles."""
    literally(KER)
    literally(DIM)
    for p in prange(pts.shape[0]):
        x = pts[p, 0]
        y = pts[p, 1]
        z = pts[p, 2]
        cx = min(max(int((x - origin[0]) * inv_cell), 0), ncx - 1)
        cy = min(max(int((y - origin[1]) * inv_cell), 0), ncy - 1)
        cz = min(max(int((z - origin[2]) * inv_cell), 0), ncz - 1)
        c = cx + ncx * (cy + ncy * cz)
        x0, x1, y0, y1, z0, z1 = ia._ranges(c, ncx, ncy, ncz, DIM, R)
        s = np.zeros(7)
        for zz in range(z0, z1 + 1):
            for yy in range(y0, y1 + 1):
                base = ncx * (yy + ncy * zz)
                for k in range(cellstart[base + x0], cellstart[base + x1 + 1]):
                    j = order[k]
                    dx = x - fpos[j, 0]
                    dy = y - fpos[j, 1]
                    dz = z - fpos[j, 2]
                    rr2 = dx * dx + dy * dy + dz * dz
                    if KER == 2:
                        w = phys.wendland_w(rr2, inv_h, alpha)
                    else:
                        w = phys.cubic_w(rr2, inv_h, alpha)
                    vol = mass / frho[j]
                    s[0] += mass * w
                    s[1] += w * vol
                    s[2] += fvel[j, 0] * w * vol
                    s[3] += fvel[j, 1] * w * vol
                    s[4] += fvel[j, 2] * w * vol
                    s[5] += frho[j] * w * vol
                    s[6] += fpress[j] * w * vol
        for k in range(7):
            out[p, k] = s[k]


@njit(parallel=True)
def bound_forces(KER, VISC, DIM, bpos, bvel, brho, bpress, sel, fpos, fvel, frho, fpress, ftau, order, cellstart,
                 origin, inv_cell, ncx, ncy, ncz, R, C, out):
    """Acceleration of the boundary particles ``sel`` from the fluid: the reaction of the pressure
    and viscous pair terms the fluid feels from them (:func:`~sphflex.solver.interactions.reaction`)."""
    literally(KER)
    literally(VISC)
    literally(DIM)
    zero = C.one - C.one
    for q in prange(sel.shape[0]):
        i = sel[q]
        xi = bpos[i, 0]
        yi = bpos[i, 1]
        zi = bpos[i, 2]
        rhoi = brho[i]
        pi_ = bpress[i]
        tensi = zero
        if KER == 1:
            tensi = pi_ / (rhoi * rhoi) * (C.tens_pos if pi_ > zero else C.tens_neg)
        cx = min(max(int((xi - origin[0]) * inv_cell), 0), ncx - 1)
        cy = min(max(int((yi - origin[1]) * inv_cell), 0), ncy - 1)
        cz = min(max(int((zi - origin[2]) * inv_cell), 0), ncz - 1)
        c = cx + ncx * (cy + ncy * cz)
        x0, x1, y0, y1, z0, z1 = ia._ranges(c, ncx, ncy, ncz, DIM, R)
        ax = zero
        ay = zero
        az = zero
        for zz in range(z0, z1 + 1):
            for yy in range(y0, y1 + 1):
                base = ncx * (yy + ncy * zz)
                for k in range(cellstart[base + x0], cellstart[base + x1 + 1]):
                    j = order[k]
                    dx = xi - fpos[j, 0]
                    dy = yi - fpos[j, 1]
                    dz = zi - fpos[j, 2]
                    rr2 = dx * dx + dy * dy + dz * dz
                    if rr2 >= C.fourh2:
                        continue
                    t0 = t1 = t2 = t3 = t4 = t5 = zero
                    if VISC == 2:
                        t0 = ftau[j, 0]
                        t1 = ftau[j, 1]
                        t2 = ftau[j, 2]
                        t3 = ftau[j, 3]
                        t4 = ftau[j, 4]
                        t5 = ftau[j, 5]
                    rx, ry, rz = ia.reaction(KER, VISC, dx, dy, dz, rr2, rhoi, pi_, tensi, frho[j], fpress[j],
                                             bvel[i, 0] - fvel[j, 0], bvel[i, 1] - fvel[j, 1],
                                             bvel[i, 2] - fvel[j, 2], t0, t1, t2, t3, t4, t5, C)
                    ax += rx
                    ay += ry
                    az += rz
        out[q, 0] = ax
        out[q, 1] = ay
        out[q, 2] = az


_FORCES = LiteralCall(bound_forces, 3)


def fluid_force(kernel, visc, dim, C, grid, fpos, fvel, frho, ftau, bpos, bvel, brho, massb, center):
    """Force and moment (about ``center``) of the fluid on a set of boundary particles: the sum of
    the reactions of the pair forces (DualSPHysics' ComputeForces; SPS stresses enter with
    ``ftau`` when ``visc == 2``, else pass an empty array). Returns (F, M, per-particle forces)."""
    dt = fpos.dtype
    order, cs = sort_by_cell(grid, fpos)
    fpress = np.empty(len(frho), dtype=dt)
    ia.pressure(frho, C, fpress)
    bpress = np.empty(len(brho), dtype=dt)
    ia.pressure(brho, C, bpress)
    acc = np.zeros((len(bpos), 3), dtype=dt)
    if visc == 2 and len(ftau) != len(fpos):
        visc = 3       # no SPS stresses at hand: laminar only
    tau = ftau if visc == 2 else np.zeros((0, 6), dtype=dt)
    _FORCES(kernel, visc, dim, bpos, bvel, brho, bpress, np.arange(len(bpos), dtype=np.int64), fpos, fvel, frho,
            fpress, tau, order, cs, grid.origin.astype(dt), dt.type(1.0 / grid.cell), int(grid.n[0]), int(grid.n[1]),
            int(grid.n[2]), grid.reach, C, acc)
    f = acc.astype(np.float64) * massb
    arm = bpos.astype(np.float64) - np.asarray(center, dtype=np.float64)
    return f.sum(axis=0), np.cross(arm, f).sum(axis=0), f


def _raw_value(node, tag, attr="value"):
    for ch in node["children"]:
        if ch["tag"] == tag:
            return ch["attrs"].get(attr)
    return None


def _child(node, tag):
    for ch in node["children"]:
        if ch["tag"] == tag:
            return ch
    return None


def _xyz(node, tag, where):
    ch = _child(node, tag)
    if ch is None:
        raise CaseError(f"gauge needs <{tag} x y z>", where)
    return np.array([float(ch["attrs"].get(k, 0.0)) for k in "xyz"])


def _truthy(v):
    if isinstance(v, str):
        return v.strip().lower() in ("true", "1", "yes")
    return bool(v)


class Gauge:
    def __init__(self, kind, node, defaults, case, source):
        self.kind = kind
        self.name = str(node["attrs"].get("name", f"{kind}{node['line']}"))
        self.where = Where(file=source, line=node["line"], element=kind)
        tout = case.parameters["TimeOut"] or 0.0
        tmax = math.inf       # "default: the whole simulation", including its last step past TimeMax
        # the elements and their numbers were checked when the case was read (sphflex.cases.gauges)

        def get(tag, attr="value", default=None):
            v = _raw_value(node, tag, attr)
            if v is None:
                v = defaults.get((tag, attr))
            return default if v is None else v

        self.compute_dt = float(get("computedt", default=tout))
        self.compute_start = float(get("computetime", "start", 0.0))
        self.compute_end = float(get("computetime", "end", tmax))
        self.output = _truthy(get("output", default=False))
        self.output_dt = float(get("outputdt", default=tout))
        self.output_start = float(get("outputtime", "start", 0.0))
        self.output_end = float(get("outputtime", "end", tmax))
        self.next_compute = self.compute_start
        self.next_output = self.output_start
        self.rows = []
        c = case.constants
        dp = c.dp
        if kind == "swl":
            self.p0 = _xyz(node, "point0", self.where)
            self.p2 = _xyz(node, "point2", self.where)
            pd = _child(node, "pointdp")
            if pd is None:
                step = dp
            elif "coefdp" in pd["attrs"]:
                step = float(pd["attrs"]["coefdp"]) * dp
            else:
                step = float(pd["attrs"]["value"])
            length = float(np.linalg.norm(self.p2 - self.p0))
            n = int(math.floor(length / step + 1e-9))
            d = (self.p2 - self.p0) / length if length > 0 else np.zeros(3)
            self.points = self.p0 + np.outer(np.arange(n + 1) * step, d)
            ml = _child(node, "masslimit")
            coef = 0.4 if c.dim == 2 else 0.5
            if ml is None:
                self.masslimit = coef * c.massfluid
            elif "coef" in ml["attrs"]:
                self.masslimit = float(ml["attrs"]["coef"]) * c.massfluid
            else:
                self.masslimit = float(ml["attrs"]["value"])
            self.columns = ["time [s]", "swl.x [m]", "swl.y [m]", "swl.z [m]"]
        elif kind == "velocity":
            self.points = _xyz(node, "point", self.where)[None, :]
            self.columns = ["time [s]", "vel.x [m/s]", "vel.y [m/s]", "vel.z [m/s]",
                            "pos.x [m]", "pos.y [m]", "pos.z [m]"]
        elif kind == "maxz":
            self.p0 = _xyz(node, "point0", self.where)
            self.height = float(get("height", default=math.inf))
            dl = _child(node, "distlimit")
            if dl is None:
                self.distlimit = 2 * c.h
            elif "coefdp" in dl["attrs"]:
                self.distlimit = float(dl["attrs"]["coefdp"]) * dp
            elif "coefh" in dl["attrs"]:
                self.distlimit = float(dl["attrs"]["coefh"]) * c.h
            else:
                self.distlimit = float(dl["attrs"]["value"])
            self.columns = ["time [s]", "zmax [m]", "pos.x [m]", "pos.y [m]"]
        elif kind == "force":
            t = _child(node, "target")
            if t is None or "mkbound" not in t["attrs"]:
                raise CaseError("force gauge needs <target mkbound=...>", self.where)
            self.mkbound = int(float(t["attrs"]["mkbound"]))
            self.mk = self.mkbound + case.mkconfig["mkboundfirst"]
            if self.mk not in {b.mk for b in case.blocks if b.kind != "fluid"}:
                raise CaseError(f"force gauge: mkbound {self.mkbound} has no boundary particles", self.where)
            self.columns = ["time [s]", "force.x [N]", "force.y [N]", "force.z [N]"]
        self.file = f"Gauges{KINDS[kind]}_{self.name}.csv"

    def due(self, t, eps):
        return self.compute_start - eps <= t <= self.compute_end + eps and t >= self.next_compute - eps

    def record(self, t, values, eps):
        if self.compute_dt > 0:
            while self.next_compute <= t + eps:
                self.next_compute += self.compute_dt
        keep = self.output_start - eps <= t <= self.output_end + eps and (
            self.output_dt <= 0 or t >= self.next_output - eps)
        if keep:
            self.rows.append([t, *values])
            if self.output_dt > 0:
                while self.next_output <= t + eps:
                    self.next_output += self.output_dt

    def write(self, out_dir):
        if not self.output:
            return None
        lines = [";".join(self.columns)]
        lines += [";".join(f"{v:.9g}" for v in r) for r in self.rows]
        path = os.path.join(out_dir, self.file)
        write_text(path, "\n".join(lines) + "\n")
        return path


class GaugeSystem:
    """All gauges of a case, measured on a run's :class:`~sphflex.solver.driver.Driver` (on the
    host arrays its backend's ``fluid_view`` gives: the CPU's own, a GPU's copy)."""

    def __init__(self, case, sim):
        self.sim = sim
        self.gauges = []
        for top in case.special.get("gauges", []):
            if not _truthy(top["attrs"].get("active", True)):
                continue
            defaults = {}
            for ch in top["children"]:
                if ch["tag"] == "default":
                    for d in ch["children"]:
                        for k, v in d["attrs"].items():
                            defaults[(d["tag"], k)] = v
            for ch in top["children"]:
                if ch["tag"] == "default":
                    continue
                if not _truthy(ch["attrs"].get("active", True)):
                    continue
                self.gauges.append(Gauge(ch["tag"], ch, defaults, case, case.source))
        self._sums = LiteralCall(point_sums, 2)

    def __len__(self):
        return len(self.gauges)

    @property
    def every_step(self):
        return any(g.compute_dt <= 0 for g in self.gauges)

    def next_time(self):
        ts = [g.next_compute for g in self.gauges if g.compute_dt > 0 and g.next_compute <= g.compute_end]
        return min(ts) if ts else math.inf

    def measure(self, t, force=False):
        eps = 1e-9 * max(1.0, abs(t))
        due = [g for g in self.gauges if force or g.due(t, eps)]
        if not due:
            return
        sim = self.sim.fluid_view()
        f = sim.fluid
        g = sim.grid
        order, cs = sort_by_cell(g, f.pos)
        f.press[:] = 0
        ia.pressure(f.rho, sim.C, f.press)
        for gauge in due:
            gauge.record(t, self._values(sim, gauge, order, cs), eps)

    def _values(self, sim, gauge, order, cs):
        f, b, g = sim.fluid, sim.bound, sim.grid
        c = sim.case.constants
        if gauge.kind in ("swl", "velocity"):
            pts = gauge.points.astype(f.dtype)
            out = np.zeros((len(pts), 7), dtype=np.float64)
            self._sums(sim.scene.kernel, sim.scene.dim, pts, f.pos, f.vel, f.rho, f.press,
                       f.dtype.type(c.massfluid), order, cs, g.origin.astype(f.dtype), f.dtype.type(1.0 / g.cell),
                       int(g.n[0]), int(g.n[1]), int(g.n[2]), g.reach, f.dtype.type(1.0 / c.h),
                       f.dtype.type(sim.kc["alpha"]), out)
            if gauge.kind == "velocity":
                s = out[0]
                vel = s[2:5] / s[1] if s[1] > 0.5 else np.zeros(3)
                return [*vel, *gauge.points[0]]
            # mass of a point = sum_j m_j W_ij dp^dim: the mass of a particle inside the fluid,
            # about 0.5 of it at the free surface (DualSPHysics compares it with coef * massfluid)
            mass = out[:, 0] * c.dp ** c.dim
            lim = gauge.masslimit
            # the first drop below the limit after the line has entered the fluid
            res = gauge.points[-1]
            mpre, ppre = None, None
            for k, m in enumerate(mass):
                if m > lim:
                    mpre, ppre = m, gauge.points[k]
                elif mpre is not None:
                    res = ppre + (gauge.points[k] - ppre) * ((mpre - lim) / (mpre - m))
                    break
            return list(res)
        if gauge.kind == "maxz":
            p = f.pos
            d = p[:, 0] - gauge.p0[0]
            if c.dim == 3:
                d = np.hypot(d, p[:, 1] - gauge.p0[1])
            sel = (np.abs(d) <= gauge.distlimit) & (p[:, 2] >= gauge.p0[2]) & (p[:, 2] <= gauge.p0[2] + gauge.height)
            z = float(p[sel, 2].max()) if sel.any() else float(gauge.p0[2])
            return [z, gauge.p0[0], gauge.p0[1]]
        # force on a boundary mk
        sel = np.nonzero(b.mk == gauge.mk)[0]
        tau = f.tau if sim.scene.visc == 2 else np.zeros((0, 6), dtype=f.dtype)
        force, _, _ = fluid_force(sim.scene.kernel, sim.scene.visc, sim.scene.dim, sim.C, g, f.pos, f.vel, f.rho, tau,
                                  b.pos[sel], b.vel[sel], b.rho[sel], c.massbound, np.zeros(3))
        return list(force)

    def write(self, out_dir):
        return [p for p in (g.write(out_dir) for g in self.gauges) if p]
