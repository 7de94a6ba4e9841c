"""The CPU backend: the particle state in numpy arrays and the protocol's operations as numba
loops (:mod:`sphflex.solver.protocol`).

Every operation is a handful of compiled calls; no Python code touches individual particles.
"""
from __future__ import annotations

import math
from collections.abc import Mapping

import numba
import numpy as np
from numba import prange

from ..cases.model import TYPE_FLUID, TYPE_STRUCTURE
from . import integrators as it
from . import interactions as ia
from ._numba import LiteralCall, njit
from .neighbours import Grid, cell_list
from .physics.kernels import kernel_constants
from .protocol import Backend, CheckResult
from .state import Group


@njit()
def _maxima(ace, vel, viscdt):
    a2 = 0.0
    v2 = 0.0
    vd = 0.0
    for i in range(ace.shape[0]):
        x = ace[i, 0] * ace[i, 0] + ace[i, 1] * ace[i, 1] + ace[i, 2] * ace[i, 2]
        if x > a2:
            a2 = x
        y = vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2]
        if y > v2:
            v2 = y
        if viscdt[i] > vd:
            vd = viscdt[i]
    return math.sqrt(a2), math.sqrt(v2), vd


@njit()
def _vmax(vel):
    v2 = 0.0
    for i in range(vel.shape[0]):
        y = vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2]
        if y > v2:
            v2 = y
    return math.sqrt(v2)


@njit(parallel=True)
def _check_fluid(pos, rho, vel, lo, hi, rmin, rmax, vlim2, code):
    """Per particle: 0 fine, 1 out of the domain, 2 density out of range, 3 NaN/inf, 4 too fast."""
    for i in prange(pos.shape[0]):
        c = 0
        x = pos[i, 0]
        y = pos[i, 1]
        z = pos[i, 2]
        r = rho[i]
        v2 = vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2]
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z) and math.isfinite(r)
                and math.isfinite(v2)):
            c = 3
        elif v2 > vlim2:
            c = 4
        elif x < lo[0] or y < lo[1] or z < lo[2] or x > hi[0] or y > hi[1] or z > hi[2]:
            c = 1
        elif r < rmin or r > rmax:
            c = 2
        code[i] = c


def build_groups(case, dtype, scene, bodies, coupled):
    """The fluid and boundary groups of ``case`` (host arrays, initial order) and the boundary
    rows' driver; shared by both backends (a GPU copies these to the device)."""
    from .coupling import BoundaryDriver

    ps = case.particles
    fl = ps.type == TYPE_FLUID
    st = ps.type == TYPE_STRUCTURE
    f = Group("fluid", int(fl.sum()), dtype)
    f.add("pos", (3,), values=ps.pos[fl])
    f.add("vel", (3,), values=ps.vel[fl])
    f.add("rho", values=ps.rho[fl])
    for name in ("press", "drho", "viscdt"):
        f.add(name, scratch=True)
    f.add("ace", (3,), scratch=True)
    f.add("id", dtype=np.int64, values=np.nonzero(fl)[0])
    if scene.visc == 2:
        f.add("tau", (6,))
        f.add("gradvel", (6,), scratch=True)
    # the particles of a structure (and those of its block drawn inside its clamps) are boundary
    # rows only in a coupled scene; clamps always are
    integrated = np.zeros(len(st), dtype=bool)
    for body in bodies:
        integrated[body.idx[:body.ns]] = True
    bd = ~fl if coupled else ~fl & ~integrated
    b = Group("bound", int(bd.sum()), dtype)
    b.add("pos", (3,), values=ps.pos[bd])
    b.add("vel", (3,), values=ps.vel[bd])
    b.add("rho", values=ps.rho[bd])
    b.add("press", scratch=True)
    b.add("drho", scratch=True)
    b.add("id", dtype=np.int64, values=np.nonzero(bd)[0])
    b.add("mk", dtype=np.int32, values=ps.mk[bd])
    b.add("type", dtype=np.int8, values=ps.type[bd])
    drv = BoundaryDriver(case, b.id, bodies, dtype, mirror_bodies=coupled)
    b.add("drive", dtype=np.int64, values=drv.drive)
    b.add("fsirow", dtype=np.int64, values=drv.fsirow)
    return f, b, drv


def body_rows(body, gravity, time, nstep, dp):
    """Energies and stability measures of one host body whose state arrays are current."""
    body.compute(gravity)   # F, stresses and energies of the current positions
    ke, se, pe = body.energies(gravity)
    fl = body.fields()
    i = np.repeat(np.arange(body.nb), np.diff(body.nstart.astype(np.int64)))
    j = body.nidx.astype(np.int64)
    sel = (i < body.ns) & (j < body.ns)
    d = np.linalg.norm(body.pos[i[sel]].astype(np.float64) - body.pos[j[sel]], axis=1)
    return {"mk": body.mk, "time": time, "step": nstep, "kinetic": ke, "strain": se,
            "potential": pe, "total": ke + se + pe, "min_detF": float(fl["detF"].min()),
            "max_detF": float(fl["detF"].max()), "max_hgerror": float(fl["hgerror"].max()),
            "rms_hgerror": float(np.sqrt(np.mean(fl["hgerror"] ** 2))),
            "min_distance_dp": float(d.min() / dp) if len(d) else float("nan")}


class Snapshot(Mapping):
    """Every particle in case order from host groups and bodies (the snapshot of both backends).

    A read-only mapping of field name to array: ``pos``, ``vel``, ``rho``, ``press``, ``mass``,
    ``mk``, ``type``, ``id`` and, with flexible bodies, ``disp``, ``detF``, ``vonmises``,
    ``hgerror`` and ``strain_energy``. Each field is built when it is read and not kept, so a
    writer that takes one field at a time holds one field beside the state, not all of them
    (measured, docs/performance.md "Memory per particle in 3-D": the 2.5 M-particle 3-D FSI dam
    break's peak fell from the output to the stepping state). It reads the state as it is when
    the field is read: read it before the next step (``valid``, set by the driver, checks that),
    or take ``dict(snapshot)`` for a copy that stays.
    """

    CORE = ("pos", "vel", "rho", "press", "mass", "mk", "type", "id")
    BODY = ("disp", "detF", "vonmises", "hgerror", "strain_energy")

    def __init__(self, case, fluid, bound, bodies, coupled):
        self.case = case
        self.bodies = list(bodies)
        own = [] if coupled else self.bodies      # bodies not already among the boundary rows
        self._parts = [(bound.id, bound.pos, bound.vel, bound.rho), (fluid.id, fluid.pos, fluid.vel, fluid.rho)] + [
            (bd.idx[:bd.ns], bd.pos[:bd.ns], bd.vel[:bd.ns], None) for bd in own]
        ids = [p[0] for p in self._parts]
        self.id = np.sort(np.concatenate(ids)).astype(np.int64, copy=False)   # each particle once: case order
        n = len(self.id)
        rtype = np.int32 if n < 2 ** 31 else np.int64
        # the row of each group's particles in case order (4 B per particle, kept for all fields)
        self._rows = [np.searchsorted(self.id, i).astype(rtype) for i in ids]
        self._body_rows = [np.searchsorted(self.id, bd.idx[:bd.ns]) for bd in self.bodies]
        self._body_fields = None
        self.valid = lambda: True
        # inlet/outlet zones: particles made during the run (ids past the case's) and the zone field
        self._fluid = fluid
        self._zones = fluid.has("zone")
        self._ncase = len(case.particles.mk)

    def __len__(self):
        return len(self.CORE) + (len(self.BODY) if self.bodies else 0) + int(self._zones)

    def __iter__(self):
        yield from self.CORE
        if self.bodies:
            yield from self.BODY
        if self._zones:
            yield "zone"

    def _case_field(self, arr, new_value):
        """A per-particle field of the case (mk, type, mass); particles made by inlet zones
        (ids past the case's) take ``new_value`` (an array over the fluid group's rows, or a
        scalar)."""
        ids = self.id
        if not len(ids) or ids[-1] < self._ncase:
            return arr[ids]
        old = ids < self._ncase
        out = np.empty(len(ids), dtype=arr.dtype)
        out[old] = arr[ids[old]]
        f = self._fluid
        sel = f.id >= self._ncase
        rows = self._rows[1][sel]
        out[rows] = new_value[sel] if isinstance(new_value, np.ndarray) else new_value
        return out

    def __getitem__(self, name):
        if name not in self.CORE and not (self.bodies and name in self.BODY) and not (
                self._zones and name == "zone"):
            raise KeyError(name)
        if not self.valid():
            raise RuntimeError("this snapshot was taken before the last step: take a new one")
        ps, c, n = self.case.particles, self.case.constants, len(self.id)
        if name == "id":
            return self.id
        if name in ("pos", "vel"):
            out = np.empty((n, 3))
            for rows, part in zip(self._rows, self._parts):
                out[rows] = part[1 if name == "pos" else 2]
            return out
        if name in ("rho", "press"):
            out = np.empty(n)
            for rows, part in zip(self._rows, self._parts):
                out[rows] = c.rhop0 if part[3] is None else part[3]
            if name == "press":
                out = c.b * ((out / c.rhop0) ** c.gamma - 1.0)
            return out
        if name == "zone":      # the inlet/outlet zone of each particle (-1: none)
            out = np.full(n, -1, dtype=np.int32)
            out[self._rows[1]] = self._fluid.zone
            return out
        if name == "mk":
            return self._case_field(ps.mk, self._fluid.mk if self._zones else 0)
        if name == "type":
            return self._case_field(ps.type, TYPE_FLUID)
        if name == "mass":
            out = self._case_field(ps.mass, c.massfluid)
            for rows, bd in zip(self._body_rows, self.bodies):
                out[rows] = bd.mass
            return out
        # a structure field: the bodies' own values (structure particles only) in their rows
        if self._body_fields is None:
            self._body_fields = [dict(bd.fields(), strain_energy=bd.sed[:bd.ns]) for bd in self.bodies]
        out = np.zeros((n, 3)) if name == "disp" else (np.ones(n) if name == "detF" else np.zeros(n))
        for rows, fl in zip(self._body_rows, self._body_fields):
            out[rows] = fl[name]
        return out


def snapshot_arrays(case, fluid, bound, bodies, coupled):
    """The :class:`Snapshot` of host groups and bodies."""
    return Snapshot(case, fluid, bound, bodies, coupled)


def positions_in(ids, bodies, groups):
    """Positions of the case particles ``ids`` among host bodies and groups (NaN where gone)."""
    out = np.full((len(ids), 3), np.nan)
    for k, pid in enumerate(np.asarray(ids)):
        for bd in bodies:
            w = np.nonzero(bd.idx[:bd.ns] == pid)[0]
            if len(w):
                out[k] = bd.pos[w[0]]
                break
        else:
            for g in groups:
                w = np.nonzero(g.id == pid)[0]
                if len(w):
                    out[k] = g.pos[w[0]]
                    break
    return out


def host_checkpoint(fluid, bound, bodies):
    """The checkpoint arrays of host groups and bodies (:meth:`Backend.checkpoint_arrays`)."""
    groups = {g.name: (g.n, {name: getattr(g, name) for name in g.names}) for g in (fluid, bound)}
    groups["bodies"] = [{k: v for k, v in vars(b).items() if isinstance(v, np.ndarray)} for b in bodies]
    return groups


def host_restore(arrays, fluid, bound, bodies):
    """Put checkpoint arrays back into host groups and bodies."""
    for g in (fluid, bound):
        n, arrs = arrays[g.name]
        g.restore(arrs, n)
    for b, d in zip(bodies, arrays["bodies"]):
        for name, v in d.items():
            cur = getattr(b, name, None)
            if isinstance(cur, np.ndarray):
                cur[...] = v


class FluidView:
    """What the gauges measure on: host groups with the grid and the pair constants."""

    def __init__(self, fluid, bound, grid, C, kc, scene, case):
        self.fluid, self.bound, self.grid, self.C, self.kc, self.scene, self.case = \
            fluid, bound, grid, C, kc, scene, case


class GroupUpdates:
    """The integrators' updates on host groups: ``self.fluid`` (a :class:`Group` with the
    scheme's arrays), ``self._bound_sets()`` (boundary groups whose density evolves) and
    ``self.rho0``. The CPU backend's, and the integrator tests' oscillator's."""

    def verlet_start(self):
        f = self.fluid
        f.vel_m1[:] = f.vel
        f.rho_m1[:] = f.rho
        for b in self._bound_sets():
            b.rho_m1[:] = b.rho

    def verlet_update(self, dt, dtv, euler):
        f = self.fluid
        t = f.pos.dtype.type
        if euler:   # the "previous" values are the current ones
            it._copy_rows(f.vel, f.vel_m1)
            it._copy_vec(f.rho, f.rho_m1)
        it._verlet_fluid(f.pos, f.vel, f.rho, f.vel_m1, f.rho_m1, f.ace, f.drho, t(dt), t(dtv), t(0.5 * dt * dt))
        for b in self._bound_sets():
            if euler:
                it._copy_vec(b.rho, b.rho_m1)
            it._verlet_bound(b.rho, b.rho_m1, b.drho, t(dtv), t(self.rho0))

    def symplectic_predict(self, dt):
        f = self.fluid
        t = f.pos.dtype.type
        it._sym_pre_fluid(f.pos, f.vel, f.rho, f.pos_pre, f.vel_pre, f.rho_pre, f.ace, f.drho, t(0.5 * dt))
        for b in self._bound_sets():
            it._sym_pre_bound(b.rho, b.rho_pre, b.drho, t(0.5 * dt), t(self.rho0))

    def symplectic_correct(self, dt):
        f = self.fluid
        t = f.pos.dtype.type
        it._sym_corr_fluid(f.pos, f.vel, f.rho, f.pos_pre, f.vel_pre, f.rho_pre, f.ace, f.drho,
                           t(dt), t(0.5 * dt), t(2.0))
        for b in self._bound_sets():
            it._sym_corr_bound(b.rho, b.rho_pre, b.drho, t(dt), t(2.0), t(self.rho0))



class CPUState(GroupUpdates, Backend):
    """A case's particles on the numba CPU backend.

    Parameters
    ----------
    case : Case with its particles
    scene : its :class:`~sphflex.solver.scene.Scene`
    precision : "float64" or "float32" (positions included)
    """

    name = "cpu"

    def __init__(self, case, scene, precision="float64", threads=None, reach=1):
        from ._numba import set_threads
        from .structure import Body

        self.case = case
        self.scene = scene
        self.threads = set_threads(threads)
        if str(precision) == "mixed":
            from ..errors import CaseError

            raise CaseError("--precision mixed (float32 with float64 positions) is a GPU mode; the CPU backend "
                            "runs float64 or float32")
        self.dtype = dt = np.dtype(precision)
        if self.dtype not in (np.float32, np.float64):
            raise ValueError("precision must be float32 or float64")
        c = case.constants
        self.rho0 = c.rhop0
        self.coupled = scene.coupled
        self.bodies = [Body(case, fx, dt) for fx in case.flexstrucs]
        self.fluid, self.bound, self.motion = build_groups(case, dt, scene, self.bodies, self.coupled)
        f, b = self.fluid, self.bound
        self._nosps = np.zeros((0, 6), dtype=dt)
        for body in self.bodies:
            body.pos_pre = body.pos.copy()
            body.vel_pre = body.vel.copy()
            body.pos_n = body.pos.copy()      # state at the start of a coupled step
            body.vel_n = body.vel.copy()
            body.ext_prev = np.zeros_like(body.ext)   # Verlet: the fluid acceleration last applied
            body.dt_pre = case.parameters["DtIni"] or c.cflnumber * c.h / max(c.cs0, body.cs)
            body.compute(c.gravity)     # F, stresses and energies of the initial state
        self.bound_moves = self.motion.moves and b.n > 0
        self.vbar = np.zeros((self.motion.nstruct, 3), dtype=dt)   # structure velocity over the last step
        self.fsi_acc = np.zeros((self.motion.nstruct, 6), dtype=dt)   # force per unit mass, density-rate coefficient
        self.nfluid0 = f.n
        # grid over the simulation domain, cells of the kernel support
        self.grid = Grid(case.domain.posmin, case.domain.posmax, 2.0 * c.h, case.dim, reach=reach)
        self.kc = kernel_constants(scene.kernel, case.dim, c.h, c.dp)
        self.C = ia.pair_constants(case, self.kc, dt)
        self._sort_bound()
        self._fluid_forces = LiteralCall(ia.fluid_forces, 5)
        self._bound_interaction = LiteralCall(ia.bound_interaction, 4)
        self.vw = ia.vector_width(dt)
        self._bufs = np.zeros((0, 0, 0), dtype=dt)
        self._bufb = np.zeros((0, 0, 0), dtype=dt)
        self.vq_scale = dt.type(1e6 * c.h / c.cs0)
        self.fcellstart = None
        self.inout = None
        if scene.inout is not None:
            from .openbc import InOutRuntime

            self.inout = InOutRuntime(case, scene.inout, f, self.grid, self.kc, scene, dt)
        if scene.shifting:
            f.add("shiftgrad", (3,), scratch=True)
            f.add("divr", scratch=True)
            f.add("shiftlen", scratch=True)
            self._noz = np.zeros(0, dtype=np.int32)

    @property
    def motion_clamps(self):
        """Some body has clamp rows on a block with prescribed motion."""
        return bool(self.motion.clamps)

    def body_row(self, k, i):
        """Position and velocity of row ``i`` of body ``k`` (host arrays, for a diagnostic)."""
        b = self.bodies[k]
        return np.array(b.pos[i], dtype=np.float64), np.array(b.vel[i], dtype=np.float64)

    # -- the integrator's arrays -------------------------------------------------------------------
    def add_integrator_arrays(self, fluid_arrays, bound_arrays):
        f, b = self.fluid, self.bound
        for name in fluid_arrays:
            f.add(name, (3,) if name.startswith(("pos", "vel")) else ())
        for name in bound_arrays:
            b.add(name)

    def _bound_sets(self):
        return [self.bound] if self.bound.n and self.fluid.n else []

    # -- interaction ---------------------------------------------------------------------------------
    def _sort_bound(self):
        b = self.bound
        if b.n:
            cl = cell_list(self.grid, b.pos)
            b.permute(cl.order)
            self.bcellstart, self.bocc, self.bmost = cl.cellstart, cl.occupied, cl.most
        else:
            self.bcellstart = np.zeros(self.grid.ncells + 1, dtype=np.int64)
            self.bocc = np.zeros(0, dtype=np.int64)
            self.bmost = 0

    def move_boundaries(self, t):
        if not self.bound_moves:
            return
        self.motion.drive_bound(t, self.bound)
        self._sort_bound()

    def sort_fluid(self, t):
        cl = cell_list(self.grid, self.fluid.pos)
        self.fluid.permute(cl.order)
        self.fcellstart = cl.cellstart
        self._focc = cl.occupied
        self._fmost = cl.most

    def fluid_forces(self, t):
        f, b, g, C, sc = self.fluid, self.bound, self.grid, self.C, self.scene
        ia.pressure(f.rho, C, f.press)
        if b.n:
            ia.pressure(b.rho, C, b.press)
        tau = f.tau if sc.visc == 2 else self._nosps
        grad = f.gradvel if sc.visc == 2 else self._nosps
        ncx, ncy, ncz = int(g.n[0]), int(g.n[1]), int(g.n[2])
        R = g.reach
        self._ensure_buffers()
        self._fluid_forces(sc.kernel, sc.visc, sc.ddt, sc.dim, self.vw,
                           f.pos, f.vel, f.rho, f.press, tau, self.fcellstart, self._focc,
                           b.pos, b.vel, b.rho, b.press, self.bcellstart,
                           ncx, ncy, ncz, R, C, self._bufs, self._bufb, self.vq_scale,
                           f.ace, f.drho, f.viscdt, grad)

    def _ensure_buffers(self):
        """The per-thread candidate buffers of the cell-buffered pair loops, large enough for
        the current sort (the fluid pair loop's; the shifting loop borrows them)."""
        f, g, sc = self.fluid, self.grid, self.scene
        ncell = (2 * g.reach + 1) ** sc.dim      # a bound on the candidates of any cell
        mf = ncell * self._fmost
        mb = ncell * self.bmost
        nthr = numba.config.NUMBA_NUM_THREADS
        nfields = 15 if sc.visc == 2 else 9
        if self._bufs.shape[0] < nthr or self._bufs.shape[1] != nfields or self._bufs.shape[2] < mf + self.vw:
            self._bufs = np.zeros((nthr, nfields, ia.buffer_len(int(mf * 1.25), self.vw)), dtype=f.dtype)
        if self._bufb.shape[0] < nthr or self._bufb.shape[2] < mb + self.vw:
            self._bufb = np.zeros((nthr, 9, ia.buffer_len(int(mb * 1.25), self.vw)), dtype=f.dtype)

    def boundary_density(self, t):
        f, b, g, C, sc = self.fluid, self.bound, self.grid, self.C, self.scene
        if not (b.n and f.n):
            return
        tau = f.tau if sc.visc == 2 else self._nosps
        self._bound_interaction(sc.kernel, sc.visc, sc.dim, self.coupled, b.pos, b.vel, b.rho, b.press,
                                self.bcellstart, self.bocc, b.fsirow, f.pos, f.vel, f.rho, f.press, tau,
                                self.fcellstart, int(g.n[0]), int(g.n[1]), int(g.n[2]), g.reach, C, b.drho,
                                self.fsi_acc)

    def fsi_forces(self, t):
        # force on a structure particle = massbound x (acceleration per unit boundary mass)
        k = 0
        for bd_ in self.bodies:
            np.multiply(self.fsi_acc[k:k + bd_.ns, :3], bd_.inv_mass_ratio, out=bd_.ext)
            k += bd_.ns

    def sps_stress(self, t):
        f = self.fluid
        ia.sps_update(f.rho, f.gradvel, self.C, f.tau)

    # -- inlet/outlet zones and shifting (only a scene that asks for them calls these) ----------------
    def inout_impose(self, t):
        self.inout.impose(t, self.fcellstart)

    def inout_zero(self, t):
        self.inout.zero(t)

    def inout_step(self, t):
        return self.inout.step(t)

    def shifting_gradient(self, t):
        f, b, g, sc = self.fluid, self.bound, self.grid, self.scene
        if getattr(self, "_concentration", None) is None:
            from .shifting import concentration

            self._concentration = LiteralCall(concentration, 4)
            self._bmask = np.zeros(0, dtype=f.dtype)
        mode = sc.shifting
        bound = 0 if mode == 1 or not b.n else (1 if mode == 2 else 2)
        if bound == 1 and len(self._bmask) != b.n or self.bound_moves:
            self._bmask = (b.type != 0).astype(f.dtype)     # 1 for moving and structure rows
        # the fluid pair loop's buffers serve here too
        self._ensure_buffers()
        self._concentration(sc.kernel, sc.dim, bound, self.vw, f.pos, f.rho, self.fcellstart, self._focc,
                            b.pos, b.rho, self.bcellstart, self._bmask, int(g.n[0]), int(g.n[1]), int(g.n[2]),
                            g.reach, self.C, self._bufs, self._bufb, f.shiftgrad, f.divr)

    def shift(self, dt):
        """Apply the shift of the step (``dt``); returns the largest shift length."""
        from .shifting import apply_shift

        f, p = self.fluid, self.case.parameters
        if not f.n:
            return 0.0
        tfs = float(p["ShiftTFS"])
        surface = 0 if tfs <= 0 else 1
        apply_shift(f.pos, f.vel, f.shiftgrad, f.divr, f.zone if f.has("zone") else self._noz,
                    float(p["ShiftCoef"]) * self.case.constants.h * dt, tfs, surface, f.shiftlen)
        return float(f.shiftlen.max())

    def clamp_motion(self, t):
        self.motion.clamp_motion(t)

    def bodies_predict(self, half):
        from .structure import predict_body

        g = self.case.constants.gravity
        for k, b in enumerate(self.bodies):
            b.pos_n[:] = b.pos
            b.vel_n[:] = b.vel
            status, bad = predict_body(b.dim, b.ns, b.pos, b.vel, b.nstart, b.nidx, b.g, b.gr, b.w0, b.Xij,
                                       b.xlen2, b.V0, b.plane_stress, b.consts(g), b.ext, b.F, b.B,
                                       b.sed, b.acc, b.hgerr, half)
            if status:
                return status, k, bad
        return 0, 0, 0

    def bodies_advance(self, integ, dt, nsub, restart, impulse, vbar, vlim_mach):
        from .structure import advance_body

        c = self.case.constants
        stats = np.array([np.inf, 0.0, 0.0])
        for k, (b, off) in enumerate(zip(self.bodies, self.motion.body_offset)):
            if restart:
                b.pos[:] = b.pos_n
                b.vel[:] = b.vel_n
            else:
                b.pos_n[:] = b.pos
                # Verlet: the fluid force acts on the structure as a leapfrog impulse,
                # v^{n+1} - v^{n-1} = 2 dt a_fluid^n, like the fluid's own forces (a forward-Euler
                # impulse beside the fluid's leapfrog density is an unstable pair; docs/fsi.md);
                # plain on the scheme's Euler steps. Held over the sub-steps when sub-stepped.
                if impulse:
                    np.subtract(2.0 * b.ext, b.ext_prev, out=b.ext)
                b.ext_prev[:] = b.ext
            _, n, b.dt_pre, status, bad = advance_body(
                integ, 0.0, dt, nsub, b.dt_pre, c.cflnumber, c.h, b.cs,
                0.0, dt / nsub, (vlim_mach * b.cs) ** 2, c.dim, b.ns, b.pos, b.vel, b.pos_pre, b.vel_pre,
                b.nstart, b.nidx, b.g, b.gr, b.w0, b.Xij, b.xlen2, b.V0, b.plane_stress,
                b.consts(c.gravity), b.ext, b.F, b.B, b.sed, b.acc, b.hgerr, stats, True)
            if status:
                return status, k, bad
            if vbar:
                r = off - self.motion.nmov      # this body's rows in the stacked structure arrays
                np.multiply(b.pos[:b.ns] - b.pos_n[:b.ns], 1.0 / dt, out=self.vbar[r:r + b.ns])
        return 0, 0, 0

    def structure_density(self, dt):
        if self.bound.n and self.fluid.n:
            b = self.bound
            ia.structure_density(b.rho, b.rho_m1, b.drho, b.vel, b.fsirow, self.vbar, self.fsi_acc,
                                 b.dtype.type(dt), b.dtype.type(self.rho0))

    def advance_structure(self, integ, t, t_stop, max_steps, dtmin, dtfixed, vlim_mach, move_clamps):
        from .structure import advance_body

        b = self.bodies[0]
        c = self.case.constants
        stats = np.array([np.inf, 0.0, 0.0])
        t, n, b.dt_pre, status, bad = advance_body(
            integ, t, float(t_stop), int(min(max_steps, 1 << 62)), b.dt_pre,
            c.cflnumber, c.h, b.cs, dtmin, dtfixed,
            (vlim_mach * b.cs) ** 2, c.dim, b.ns, b.pos, b.vel, b.pos_pre, b.vel_pre, b.nstart, b.nidx,
            b.g, b.gr, b.w0, b.Xij, b.xlen2, b.V0, b.plane_stress, b.consts(c.gravity), b.ext, b.F, b.B, b.sed,
            b.acc, b.hgerr, stats, move_clamps)
        return t, n, stats, status, bad

    # -- reductions ------------------------------------------------------------------------------------
    def maxima(self, with_bound):
        f = self.fluid
        acemax, velmax, viscmax = _maxima(f.ace, f.vel, f.viscdt)
        if with_bound and self.bound.n:
            velmax = max(velmax, _vmax(self.bound.vel))
        return acemax, velmax, viscmax

    def body_dt(self, cfl, h):
        from .structure import dt_body

        return min(dt_body(cfl, h, b.cs, b.ns, b.acc, b.vel) for b in self.bodies)

    def check(self, lo, hi, rmin, rmax, vlim2):
        f = self.fluid
        res = CheckResult()
        if not f.n:
            return res
        code = np.empty(f.n, dtype=np.int8)
        t = f.dtype.type
        if getattr(self, "_box", None) is None:      # the domain in the working precision, once
            self._box = (lo.astype(f.dtype), hi.astype(f.dtype))
        _check_fluid(f.pos, f.rho, f.vel, self._box[0], self._box[1], t(rmin), t(rmax), t(vlim2), code)
        res.worst = int(code.max())
        if res.worst == 0:
            return res
        if res.worst >= 3:
            bad = np.nonzero(code >= 3)[0]
            i = bad[0]
            res.bad = len(bad)
            res.first = {"code": int(code[i]), "id": int(f.id[i]), "pos": f.pos[i].tolist(),
                         "vel": f.vel[i].tolist(), "rho": float(f.rho[i])}
            return res
        res.out_pos = int(np.sum(code == 1))
        res.out_rho = int(np.sum(code == 2))
        f.keep(code == 0)
        return res

    # -- copy-out ----------------------------------------------------------------------------------------
    @property
    def nfluid(self):
        return self.fluid.n

    def snapshot(self, t):
        if self.bound_moves:     # boundary rows at the current time (a coupled scene: with the bodies)
            self.motion.drive_bound(t, self.bound)
        return snapshot_arrays(self.case, self.fluid, self.bound, self.bodies, self.coupled)

    def positions_of(self, ids):
        return positions_in(ids, self.bodies, (self.fluid, self.bound))

    def fluid_force_on(self, mk, center, t):
        from .gauges import fluid_force

        f, b = self.fluid, self.bound
        if self.bound_moves:
            self.motion.drive_bound(t, b)
        sel = np.nonzero(b.mk == mk)[0]
        if not len(sel) or not f.n:
            return np.zeros(3), np.zeros(3)
        sc = self.scene
        tau = f.tau if sc.visc == 2 else np.zeros((0, 6), dtype=f.dtype)
        force, moment, _ = fluid_force(sc.kernel, sc.visc, sc.dim, self.C, self.grid, f.pos, f.vel, f.rho, tau,
                                       b.pos[sel], b.vel[sel], b.rho[sel], self.case.constants.massbound, center)
        return force, moment

    def structure_rows(self, t, nstep):
        c = self.case.constants
        return [body_rows(bd, c.gravity, t, nstep, c.dp) for bd in self.bodies if bd.ns]

    def fluid_view(self):
        return FluidView(self.fluid, self.bound, self.grid, self.C, self.kc, self.scene, self.case)

    # -- checkpoints ---------------------------------------------------------------------------------------
    def checkpoint_arrays(self):
        return host_checkpoint(self.fluid, self.bound, self.bodies)

    def load_checkpoint(self, arrays):
        host_restore(arrays, self.fluid, self.bound, self.bodies)
        self._sort_bound()
        self.motion.time = None

