"""The simulation: particle groups, the scene's operators and the time loop.

The loop between two outputs calls a handful of compiled functions per step (sort, pressure,
pair loops, update); no Python code touches individual particles.
"""
from __future__ import annotations

import math
import time

import numba
import numpy as np
from numba import prange

from ..cases.model import TYPE_FLUID, TYPE_STRUCTURE
from ..errors import CaseError, RunUnstable, Where
from . import interactions as ia
from ._numba import LiteralCall, njit
from .integrators import make_integrator
from .neighbours import Grid, cell_list
from .physics.kernels import kernel_constants
from .scene import Scene
from .state import Group

#: a particle faster than this many times the speed of sound means the run blew up
BLOWUP_MACH = 10.0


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


class Simulation:
    """A case ready to run on the numba CPU backend.

    Parameters
    ----------
    case : Case with its particles
    precision : "float64" (default) or "float32" (positions included)
    """

    def __init__(self, case, precision="float64", threads=None, reach=1):
        from ._numba import set_threads

        self.case = case
        self.threads = set_threads(threads)
        self.dtype = np.dtype(precision)
        if self.dtype not in (np.float32, np.float64):
            raise ValueError("precision must be float32 or float64")
        self.scene = Scene.from_case(case)
        c, p = case.constants, case.parameters
        self.rho0 = c.rhop0
        ps = case.particles
        fl = ps.type == TYPE_FLUID
        st = ps.type == TYPE_STRUCTURE
        dt = self.dtype
        f = self.fluid = Group("fluid", int(fl.sum()), dt)
        f.add("pos", (3,), values=ps.pos[fl])
        f.add("vel", (3,), values=ps.vel[fl])
        f.add("rho", values=ps.rho[fl])
        for name in ("press", "drho", "viscdt"):
            f.add(name, scratch=True)
        f.add("ace", (3,), scratch=True)
        f.add("id", dtype=np.int64, values=np.nonzero(fl)[0])
        if self.scene.visc == 2:
            f.add("tau", (6,))
            f.add("gradvel", (6,), scratch=True)
        else:
            self._nosps = np.zeros((0, 6), dtype=dt)
        # a coupled scene: the fluid sees the structure particles as boundary particles
        self.coupled = bool(self.scene.has_fluid and case.flexstrucs)
        # flexible structures: Total-Lagrangian bodies (their clamps stay in the boundary group;
        # so do the particles of a structure's block drawn inside its clamps)
        from .structure import Body

        self.bodies = [Body(case, fx, dt) for fx in case.flexstrucs]
        integrated = np.zeros(len(st), dtype=bool)
        for body in self.bodies:
            integrated[body.idx[:body.ns]] = True
        bd = ~fl if self.coupled else ~fl & ~integrated
        b = self.bound = Group("bound", int(bd.sum()), dt)
        b.add("pos", (3,), values=ps.pos[bd])
        b.add("vel", (3,), values=ps.vel[bd])
        b.add("rho", values=ps.rho[bd])
        b.add("press", scratch=True)
        b.add("drho", scratch=True)
        b.add("id", dtype=np.int64, values=np.nonzero(bd)[0])
        b.add("mk", dtype=np.int32, values=ps.mk[bd])
        b.add("type", dtype=np.int8, values=ps.type[bd])
        for body in self.bodies:
            body.pos_pre = body.pos.copy()
            body.vel_pre = body.vel.copy()
            body.pos_n = body.pos.copy()      # state at the start of a coupled step
            body.vel_n = body.vel.copy()
            body.ext_prev = np.zeros_like(body.ext)   # Verlet: the fluid acceleration last applied
            body.dt_pre = p["DtIni"] or c.cflnumber * c.h / max(c.cs0, body.cs)
            body.compute(c.gravity)     # F, stresses and energies of the initial state
        # prescribed motion and structures move boundary rows: a driver sets them each interaction
        from .coupling import BoundaryDriver

        self.driver = BoundaryDriver(case, b.id, self.bodies, dt, mirror_bodies=self.coupled)
        self.bound_moves = self.driver.moves and b.n > 0
        b.add("drive", dtype=np.int64, values=self.driver.drive)
        b.add("fsirow", dtype=np.int64, values=self.driver.fsirow)
        self.vbar = np.zeros((self.driver.nstruct, 3), dtype=dt)   # structure velocity over the last step
        self.fsi_acc = np.zeros((self.driver.nstruct, 6), dtype=dt)   # force per unit mass, density-rate coefficient
        self.verlet_euler = True          # set by the Verlet integrator: this step is its Euler step
        self.substeps = int(p["FlexStrucSubsteps"])
        if self.substeps < 0:
            raise CaseError(f"FlexStrucSubsteps must be 0 (automatic) or a positive count, not {self.substeps}",
                            Where(file=case.source, element="parameter"))
        self.dt_struct = math.inf
        self.substep_stats = [0, 0]       # structure sub-steps taken, fluid steps
        self.state_time = 0.0
        self.body_stats = np.array([np.inf, 0.0, 0.0])
        self.nfluid0 = f.n
        # grid over the simulation domain, cells of the kernel support
        self.grid = Grid(case.domain.posmin, case.domain.posmax, 2.0 * c.h, case.dim, reach=reach)
        self.kc = kernel_constants(self.scene.kernel, case.dim, c.h, c.dp)
        self.C = ia.pair_constants(case, self.kc, dt)
        # integrator and its arrays
        cmax = max([c.cs0] + [bd_.cs for bd_ in self.bodies])
        # DualSPHysics starts with h/c; with the CFL factor too, the first step cannot be ten
        # times the stable one (it would kick a stiff structure's high modes)
        self.dt_ini = p["DtIni"] or c.cflnumber * c.h / cmax
        self.dt_min = p["DtMin"] or p["CoefDtMin"] * c.h / cmax
        self.dt_fixed = p["DtFixed"] or 0.0
        if p["DtFixedFile"] not in ("NONE", "", None):
            raise CaseError("parameter DtFixedFile is not supported; use DtFixed",
                            Where(file=case.source, element="parameter"))
        self.dt_all = bool(p["DtAllParticles"])
        self.cfl = c.cflnumber
        self.integrator = make_integrator(p["StepAlgorithm"], self, **(
            {"verlet_steps": p["VerletSteps"]} if p["StepAlgorithm"] == 1 else {}))
        for name in self.integrator.fluid_arrays:
            f.add(name, (3,) if name.startswith(("pos", "vel")) else ())
        for name in self.integrator.bound_arrays:
            b.add(name)
        self.integrator.start()
        # boundaries do not move (yet): sort them once
        self._sort_bound()
        self.lo = np.asarray(case.domain.posmin, dtype=dt)
        self.hi = np.asarray(case.domain.posmax, dtype=dt)
        if case.dim == 2:   # the 2-D plane has no extent in y
            self.lo[1] = -np.inf
            self.hi[1] = np.inf
        self.excluded = {"pos": 0, "rho": 0}
        self.time = 0.0
        self.nstep = 0
        self.timers = {"sort": 0.0, "forces": 0.0, "update": 0.0}
        self._fluid_forces = LiteralCall(ia.fluid_forces, 5)
        self.vw = ia.vector_width(dt)
        self._bufs = np.zeros((0, 0, 0), dtype=dt)
        self._bufb = np.zeros((0, 0, 0), dtype=dt)
        self.vq_scale = dt.type(1e6 * c.h / c.cs0)
        self._bound_interaction = LiteralCall(ia.bound_interaction, 4)

    # -- system protocol for the integrators -----------------------------------------------
    def bound_sets(self):
        return [self.bound] if self.bound.n and self.fluid.n else []

    def advance_bodies(self, dt, predictor=None):
        """Move the structures over ``dt`` (the integrator has just moved the fluid over it).

        ``predictor`` True: the first half step of the symplectic scheme, ``x += v dt/2``,
        ``v += a dt/2`` with the acceleration of the state at the start of the step (saved here);
        False: its full step, again from that state, with the fluid forces of the half step;
        None: a Verlet step. The full steps run ``FlexStrucSubsteps`` structure sub-steps with the
        fluid forces held."""
        self.state_time = self.time + dt
        if not self.coupled:
            return
        from .structure import advance_body, predict_body

        c, p = self.case.constants, self.case.parameters
        t0 = time.perf_counter()
        if predictor is not False:
            self.driver.clamp_motion(self.time)     # clamps on moving blocks, at the start of the step
        if predictor is True:
            for b in self.bodies:
                b.pos_n[:] = b.pos
                b.vel_n[:] = b.vel
                status, bad = predict_body(c.dim, b.ns, b.pos, b.vel, b.nstart, b.nidx, b.g, b.gr, b.w0, b.Xij,
                                           b.xlen2, b.V0, b.plane_stress, b.consts(c.gravity), b.ext, b.F, b.B,
                                           b.sed, b.acc, b.hgerr, dt)
                if status:
                    self._body_unstable(b, status, bad)
            self.timers["structure"] = self.timers.get("structure", 0.0) + time.perf_counter() - t0
            return
        nsub = self._substeps(dt)
        integ = 1 if predictor is None else 2
        stats = np.array([np.inf, 0.0, 0.0])
        for b, off in zip(self.bodies, self.driver.body_offset):
            if predictor is False:
                b.pos[:] = b.pos_n
                b.vel[:] = b.vel_n
            else:
                b.pos_n[:] = b.pos
                # Verlet: the fluid force acts on the structure as a leapfrog impulse,
                # v^{n+1} - v^{n-1} = 2 dt a_fluid^n, like the fluid's own forces (a forward-Euler
                # impulse beside the fluid's leapfrog density is an unstable pair; docs/fsi.md);
                # plain on the scheme's Euler steps. Held over the sub-steps when sub-stepped.
                if not self.verlet_euler:
                    np.subtract(2.0 * b.ext, b.ext_prev, out=b.ext)
                b.ext_prev[:] = b.ext
            _, n, b.dt_pre, status, bad = advance_body(
                integ, 0.0, dt, nsub, b.dt_pre, c.cflnumber, c.h, b.cs,
                0.0, dt / nsub, (BLOWUP_MACH * b.cs) ** 2, c.dim, b.ns, b.pos, b.vel, b.pos_pre, b.vel_pre,
                b.nstart, b.nidx, b.g, b.gr, b.w0, b.Xij, b.xlen2, b.V0, b.plane_stress,
                b.consts(c.gravity), b.ext, b.F, b.B, b.sed, b.acc, b.hgerr, stats, True)
            if status:
                self._body_unstable(b, status, bad)
            if predictor is None:
                k = off - self.driver.nmov      # this body's rows in the stacked structure arrays
                np.multiply(b.pos[:b.ns] - b.pos_n[:b.ns], 1.0 / dt, out=self.vbar[k:k + b.ns])
        if predictor is None:
            self.structure_density(dt)
        self.substep_stats[0] += nsub
        self.substep_stats[1] += 1
        self.timers["structure"] = self.timers.get("structure", 0.0) + time.perf_counter() - t0

    def structure_density(self, dt):
        """Verlet: the structure particles' density over the step, ``rho^n + dt D``, with ``D``
        their continuity rate taken at the velocity they moved at over the step (semi-implicit,
        like their positions) instead of the fluid's leapfrog ``rho^{n-1} + 2 dt D^n``. The leapfrog
        density beside a semi-implicit-Euler velocity is an unstable pair (amplification
        ``1 + (omega dt)^2/4`` per step for the acoustic spring between a structure particle and
        the fluid); see docs/fsi.md and :func:`~sphflex.solver.interactions.structure_density`."""
        if self.coupled and self.bound.n and self.fluid.n:
            b = self.bound
            ia.structure_density(b.rho, b.rho_m1, b.drho, b.vel, b.fsirow, self.vbar, self.fsi_acc,
                                 b.dtype.type(dt), b.dtype.type(self.rho0))

    def _substeps(self, dt):
        """Structure sub-steps in a fluid step of ``dt``."""
        if self.substeps == 1 or not math.isfinite(self.dt_struct):
            return 1
        n = max(1, int(math.ceil(dt / self.dt_struct * (1.0 - 1e-9))))
        return n if self.substeps == 0 else min(n, self.substeps)

    def after_restore(self):
        """Rebuild what is derived from the state after a checkpoint was loaded into it."""
        self._sort_bound()
        self.driver.time = None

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

    def interact(self):
        f, b, g, C = self.fluid, self.bound, self.grid, self.C
        t0 = time.perf_counter()
        if self.bound_moves:
            self.driver.drive_bound(self.state_time, b)
            self._sort_bound()
        cl = cell_list(g, f.pos)
        f.permute(cl.order)
        fcs = cl.cellstart
        self.fcellstart = fcs
        focc = cl.occupied
        t1 = time.perf_counter()
        ia.pressure(f.rho, C, f.press)
        if b.n:
            ia.pressure(b.rho, C, b.press)
        sc = self.scene
        tau = f.tau if sc.visc == 2 else self._nosps
        grad = f.gradvel if sc.visc == 2 else self._nosps
        ncx, ncy, ncz = int(g.n[0]), int(g.n[1]), int(g.n[2])
        R = g.reach
        ncell = (2 * R + 1) ** sc.dim      # a bound on the candidates of any cell
        mf = ncell * cl.most
        mb = ncell * self.bmost
        nthr = numba.config.NUMBA_NUM_THREADS
        nfields = 15 if sc.visc == 2 else 9
        if self._bufs.shape[0] < nthr or self._bufs.shape[1] != nfields or self._bufs.shape[2] < mf + self.vw:
            self._bufs = np.zeros((nthr, nfields, ia.buffer_len(int(mf * 1.25), self.vw)), dtype=f.dtype)
        if self._bufb.shape[0] < nthr or self._bufb.shape[2] < mb + self.vw:
            self._bufb = np.zeros((nthr, 9, ia.buffer_len(int(mb * 1.25), self.vw)), dtype=f.dtype)
        self._fluid_forces(sc.kernel, sc.visc, sc.ddt, sc.dim, self.vw,
                           f.pos, f.vel, f.rho, f.press, tau, fcs, focc,
                           b.pos, b.vel, b.rho, b.press, self.bcellstart,
                           ncx, ncy, ncz, R, C, self._bufs, self._bufb, self.vq_scale,
                           f.ace, f.drho, f.viscdt, grad)
        if b.n and f.n:
            self._bound_interaction(sc.kernel, sc.visc, sc.dim, self.coupled, b.pos, b.vel, b.rho, b.press,
                                    self.bcellstart, self.bocc, b.fsirow, f.pos, f.vel, f.rho, f.press, tau,
                                    fcs, ncx, ncy, ncz, R, C, b.drho, self.fsi_acc)
            if self.coupled:
                # force on a structure particle = massbound x (acceleration per unit boundary mass)
                k = 0
                for bd_ in self.bodies:
                    np.multiply(self.fsi_acc[k:k + bd_.ns, :3], bd_.inv_mass_ratio, out=bd_.ext)
                    k += bd_.ns
        if sc.visc == 2:
            ia.sps_update(f.rho, f.gradvel, C, f.tau)
        t2 = time.perf_counter()
        self.timers["sort"] += t1 - t0
        self.timers["forces"] += t2 - t1

    def dt_variable(self):
        """DualSPHysics' variable time step: ``CFL * min(sqrt(h/|a|max), h/(max(c0, 10 |v|max) + h visc_max))``."""
        f = self.fluid
        h = self.case.constants.h
        acemax, velmax, viscmax = _maxima(f.ace, f.vel, f.viscdt)
        if self.dt_all and self.bound.n:
            velmax = max(velmax, _vmax(self.bound.vel))
        self.last_maxima = (acemax, velmax, viscmax)
        dt1 = math.sqrt(h / acemax) if acemax > 0 else math.inf
        dt2 = h / (max(self.case.constants.cs0, velmax * 10.0) + h * viscmax)
        dt = self.cfl * min(dt1, dt2)
        if self.coupled:
            from .structure import dt_body

            self.dt_struct = min(dt_body(self.cfl, h, bd_.cs, bd_.ns, bd_.acc, bd_.vel) for bd_ in self.bodies)
            if self.substeps:
                dt = min(dt, self.substeps * self.dt_struct)
        return dt

    # -- stepping --------------------------------------------------------------------------
    def advance(self, t_stop, max_steps=1 << 62):
        """Advance until ``t >= t_stop`` (or ``max_steps`` steps); returns the dts taken as
        (count, smallest, largest). A structure-only scene runs its whole loop compiled."""
        if not self.fluid.n and len(self.bodies) == 1:
            if not self.driver.clamps:
                return self._advance_body(t_stop, max_steps)
            # clamps on a moving block: short compiled stretches, the clamps put on their pose
            # at the start of each and moved with its velocity within
            n, lo, hi = 0, math.inf, 0.0
            eps = 1e-12 * max(abs(t_stop), 1.0)
            while self.time < t_stop - eps and n < max_steps:
                self.driver.clamp_motion(self.time)
                k, a, z = self._advance_body(t_stop, min(max_steps - n, 16), move_clamps=True)
                n, lo, hi = n + k, min(lo, a), max(hi, z)
            return n, lo, hi
        n, lo, hi = 0, math.inf, 0.0
        eps = 1e-12 * max(abs(t_stop), 1.0)
        while self.time < t_stop - eps and n < max_steps:
            dt = self.step()
            n += 1
            lo, hi = min(lo, dt), max(hi, dt)
        return n, lo, hi

    def _advance_body(self, t_stop, max_steps, move_clamps=False):
        from .structure import advance_body

        b = self.bodies[0]
        c, p = self.case.constants, self.case.parameters
        stats = np.array([np.inf, 0.0, 0.0])
        t0 = time.perf_counter()
        t, n, b.dt_pre, status, bad = advance_body(
            int(p["StepAlgorithm"]), self.time, float(t_stop), int(min(max_steps, 1 << 62)), b.dt_pre,
            c.cflnumber, c.h, b.cs, self.dt_min, self.dt_fixed,
            (BLOWUP_MACH * b.cs) ** 2, c.dim, b.ns, b.pos, b.vel, b.pos_pre, b.vel_pre, b.nstart, b.nidx,
            b.g, b.gr, b.w0, b.Xij, b.xlen2, b.V0, b.plane_stress, b.consts(c.gravity), b.ext, b.F, b.B, b.sed,
            b.acc, b.hgerr, stats, move_clamps)
        self.timers["structure"] = self.timers.get("structure", 0.0) + time.perf_counter() - t0
        self.time = t
        self.nstep += n
        self.integrator.dt_min_hits += int(stats[2])
        if status:
            self._body_unstable(b, status, bad)
        return n, stats[0], stats[1]

    def _body_unstable(self, b, status, i):
        what = {1: "NaN or infinite values", 2: f"a speed above {BLOWUP_MACH:g} x its sound speed",
                3: "an inverted particle (det F <= 0)"}[status]
        pid = int(b.idx[i])
        self.unstable = {"reason": what, "structure_mk": b.mk, "first_id": pid, "pos": b.pos[i].tolist(),
                         "vel": b.vel[i].tolist()}
        raise RunUnstable(f"the structure mk {b.mk} became unstable at t = {self.time:.6g} s (step {self.nstep}): "
                          f"{what}; particle id {pid} at {np.array2string(b.pos[i], precision=4)}")

    def step(self):
        """Advance one time step; returns dt. Raises :class:`RunUnstable` on NaN or blow-up."""
        t0 = time.perf_counter()
        inner = self.timers["sort"] + self.timers["forces"] + self.timers.get("structure", 0.0)
        self.state_time = self.time
        dt = self.integrator.step()
        self.time += dt
        self.state_time = self.time
        self.nstep += 1
        self._checks()
        # "update" is the rest of the step: the sections timed inside it are not counted twice
        inner = self.timers["sort"] + self.timers["forces"] + self.timers.get("structure", 0.0) - inner
        self.timers["update"] += time.perf_counter() - t0 - inner
        return dt

    def _checks(self):
        f = self.fluid
        if not f.n:
            return
        code = np.empty(f.n, dtype=np.int8)
        cs0 = self.case.constants.cs0
        p = self.case.parameters
        _check_fluid(f.pos, f.rho, f.vel, self.lo, self.hi, f.dtype.type(p["RhopOutMin"]),
                     f.dtype.type(p["RhopOutMax"]), f.dtype.type((BLOWUP_MACH * cs0) ** 2), code)
        worst = int(code.max())
        if worst == 0:
            return
        if worst >= 3:
            bad = np.nonzero(code >= 3)[0]
            i = bad[0]
            what = "NaN or infinite values" if code[i] == 3 else f"a speed above {BLOWUP_MACH:g} x the speed of sound"
            self.unstable = {"reason": what, "particles": int(len(bad)), "first_id": int(f.id[i]),
                             "pos": f.pos[i].tolist(), "vel": f.vel[i].tolist(), "rho": float(f.rho[i])}
            raise RunUnstable(
                f"the simulation became unstable at t = {self.time:.6g} s (step {self.nstep}): "
                f"{len(bad)} fluid particle(s) with {what}; first: id {int(f.id[i])} at "
                f"{np.array2string(f.pos[i], precision=4)}")
        self.excluded["pos"] += int(np.sum(code == 1))
        self.excluded["rho"] += int(np.sum(code == 2))
        f.keep(code == 0)
        mfs = p["MinFluidStop"]
        if mfs and f.n < mfs * self.nfluid0:
            self.unstable = {"reason": "fluid lost", "particles": f.n}
            raise RunUnstable(f"only {f.n} of {self.nfluid0} fluid particles are left at t = {self.time:.6g} s "
                              f"(MinFluidStop = {mfs:g})")

    # -- output ------------------------------------------------------------------------------
    def positions_of(self, ids):
        """Current positions of particles given by their case index."""
        out = np.full((len(ids), 3), np.nan)
        for k, pid in enumerate(np.asarray(ids)):
            for bd in self.bodies:
                w = np.nonzero(bd.idx[:bd.ns] == pid)[0]
                if len(w):
                    out[k] = bd.pos[w[0]]
                    break
            else:
                for g in (self.fluid, self.bound):
                    w = np.nonzero(g.id == pid)[0]
                    if len(w):
                        out[k] = g.pos[w[0]]
                        break
        return out

    def fluid_force_on(self, mk, center):
        """Force and moment of the fluid on the boundary (or structure) particles of ``mk`` now."""
        from .gauges import fluid_force

        f, b = self.fluid, self.bound
        if self.bound_moves:
            self.driver.drive_bound(self.time, b)
        sel = np.nonzero(b.mk == mk)[0]
        if not len(sel) or not f.n:
            return np.zeros(3), np.zeros(3)
        tau = f.tau if self.scene.visc == 2 else np.zeros((0, 6), dtype=f.dtype)
        force, moment, _ = fluid_force(self.scene.kernel, self.scene.visc, self.scene.dim, self.C, self.grid, f.pos,
                                       f.vel, f.rho, tau, b.pos[sel], b.vel[sel], b.rho[sel],
                                       self.case.constants.massbound, center)
        return force, moment

    def structure_rows(self):
        """Per body: energies and stability measures of its current state."""
        rows = []
        c = self.case.constants
        for bd in self.bodies:
            if not bd.ns:
                continue
            bd.compute(c.gravity)   # F, stresses and energies of the current positions
            ke, se, pe = bd.energies(c.gravity)
            fl = bd.fields()
            i = np.repeat(np.arange(bd.nb), np.diff(bd.nstart.astype(np.int64)))
            j = bd.nidx.astype(np.int64)
            sel = (i < bd.ns) & (j < bd.ns)
            d = np.linalg.norm(bd.pos[i[sel]].astype(np.float64) - bd.pos[j[sel]], axis=1)
            rows.append({"mk": bd.mk, "time": self.time, "step": self.nstep, "kinetic": ke, "strain": se,
                         "potential": pe, "total": ke + se + pe, "min_detF": float(fl["detF"].min()),
                         "max_detF": float(fl["detF"].max()), "max_hgerror": float(fl["hgerror"].max()),
                         "rms_hgerror": float(np.sqrt(np.mean(fl["hgerror"] ** 2))),
                         "min_distance_dp": float(d.min() / c.dp) if len(d) else float("nan")})
        return rows

    def snapshot(self):
        """Current particles in their original order (excluded fluid particles omitted), with
        the structure fields (displacement, det F, von Mises stress, hourglass error)."""
        f, b = self.fluid, self.bound
        if self.bound_moves:     # boundary rows at the current time (a coupled scene: with the bodies)
            self.driver.drive_bound(self.time, b)
        own = [] if self.coupled else self.bodies      # bodies not already among the boundary rows
        parts_id = [b.id, f.id] + [bd.idx[:bd.ns] for bd in own]
        ids = np.concatenate(parts_id)
        order = np.argsort(ids, kind="stable")
        ps = self.case.particles
        c = self.case.constants
        pos = np.concatenate([b.pos, f.pos] + [bd.pos[:bd.ns] for bd in own]).astype(np.float64)[order]
        vel = np.concatenate([b.vel, f.vel] + [bd.vel[:bd.ns] for bd in own]).astype(np.float64)[order]
        rho = np.concatenate([b.rho, f.rho] + [np.full(bd.ns, c.rhop0) for bd in own]).astype(np.float64)[order]
        press = c.b * ((rho / c.rhop0) ** c.gamma - 1.0)
        idx = ids[order]
        out = {"pos": pos, "vel": vel, "rho": rho, "press": press, "mass": ps.mass[idx],
               "mk": ps.mk[idx], "type": ps.type[idx], "id": idx.astype(np.int64)}
        if self.bodies:
            n = len(idx)
            where = np.searchsorted(idx, np.concatenate([bd.idx[:bd.ns] for bd in self.bodies]))
            extra = {"disp": np.zeros((n, 3)), "detF": np.ones(n), "vonmises": np.zeros(n), "hgerror": np.zeros(n),
                     "strain_energy": np.zeros(n)}
            k = 0
            for bd in self.bodies:
                fl_ = bd.fields()
                sel = where[k:k + bd.ns]
                for name in ("disp", "detF", "vonmises", "hgerror"):
                    extra[name][sel] = fl_[name]
                extra["strain_energy"][sel] = bd.sed[:bd.ns]
                out["mass"][sel] = bd.mass
                k += bd.ns
            out.update(extra)
        return out
