"""The CUDA backend: the particle state in device memory and the protocol's operations as
numba.cuda kernels (:mod:`sphflex.solver.protocol`).

The state is built from the same host groups and bodies as the CPU backend's
(:func:`sphflex.solver.cpu_state.build_groups`, :class:`~sphflex.solver.structure.Body`: the
reference neighbour lists and gradient weights of a body are computed once on the host) and
uploaded once. Inside a step nothing crosses to the host but the reductions the driver reads
(the dt maxima, the check counts, the structure status) and, per interaction with prescribed
motion, the poses of the moving blocks (27 numbers each). Outputs, gauges, probes and
checkpoints copy what they need to the host and use the CPU backend's host-side code.

Precisions: ``float64``; ``float32``; ``mixed`` (float32 with float64 positions, as
DualSPHysics' GPU solver: position differences are taken in float64 and rounded to float32,
position updates add a float32 increment to the float64 position).

The kernels: :mod:`sphflex.cuda.cells` (cell sort, permutation, compaction),
:mod:`sphflex.cuda.fluid` (equation of state, the fluid and boundary pair loops, SPS),
:mod:`sphflex.cuda.update` (integrator updates, dt maxima, checks),
:mod:`sphflex.cuda.structure` (TLSPH bodies, their coupling rows and sub-steps) and the two
motion kernels below.
"""
from __future__ import annotations

import numpy as np
from numba import cuda

from ..errors import CaseError
from ..solver import interactions as ia
from ..solver.cpu_state import (FluidView, body_rows, build_groups, host_checkpoint, host_restore, positions_in,
                                snapshot_arrays)
from ..solver.neighbours import Grid
from ..solver.physics.kernels import kernel_constants
from ..solver.protocol import Backend, CheckResult
from . import _cuda
from . import cells as cl
from . import fluid as fl
from . import structure as st
from . import update as up

#: per-particle arrays of a body that live on the device (the rest of a Body is reference data
#: uploaded once, or host metadata)
BODY_STATE = ("pos", "vel", "pos_pre", "vel_pre", "pos_n", "vel_n", "acc", "ext", "ext_prev", "F", "B", "sed",
              "hgerr")
BODY_REF = ("nstart", "nidx", "g", "gr", "w0", "Xij", "xlen2", "V0", "inv_mass_ratio")
#: arrays that stay in the position type in mixed precision
POSITION_ARRAYS = ("pos", "pos_pre", "pos_n")


# -- motion kernels ------------------------------------------------------------------------------
def make_apply_pose(PT):
    def apply_pose(X0, k0, n, pose, dpos, dvel):
        """Rows ``k0 .. k0+n`` of the driven table: ``x = R X0 + t``, ``v = W (x - c) + e`` with
        ``pose = (R, t, W, c, e)`` flattened (27 float64)."""
        k = cuda.grid(1)
        if k < n:
            r = k0 + k
            X = X0[r, 0]
            Y = X0[r, 1]
            Z = X0[r, 2]
            x = pose[0] * X + pose[1] * Y + pose[2] * Z + pose[9]
            y = pose[3] * X + pose[4] * Y + pose[5] * Z + pose[10]
            z = pose[6] * X + pose[7] * Y + pose[8] * Z + pose[11]
            dx = x - pose[21]
            dy = y - pose[22]
            dz = z - pose[23]
            dpos[r, 0] = x
            dpos[r, 1] = y
            dpos[r, 2] = z
            dvel[r, 0] = pose[12] * dx + pose[13] * dy + pose[14] * dz + pose[24]
            dvel[r, 1] = pose[15] * dx + pose[16] * dy + pose[17] * dz + pose[25]
            dvel[r, 2] = pose[18] * dx + pose[19] * dy + pose[20] * dz + pose[26]
    return apply_pose


def make_rows_from_table():
    def rows_from_table(trow, rows, dpos, dvel, pos, vel):
        """``pos[rows[k]] = dpos[trow[k]]`` (and the velocities): clamp rows on moving blocks."""
        k = cuda.grid(1)
        if k < trow.shape[0]:
            r = rows[k]
            s = trow[k]
            for c in range(3):
                pos[r, c] = dpos[s, c]
                vel[r, c] = dvel[s, c]
    return rows_from_table


def _pose_vector(pose):
    return np.concatenate([np.asarray(pose.R, float).ravel(), np.asarray(pose.t, float).ravel(),
                           np.asarray(pose.W, float).ravel(), np.asarray(pose.c, float).ravel(),
                           np.asarray(pose.e, float).ravel()])


class _DeviceBody:
    """The device arrays of one body (state and reference data)."""

    def __init__(self, body, ft, pt):
        for name in BODY_STATE + BODY_REF:
            a = getattr(body, name)
            dt = a.dtype if a.dtype.kind in "iu" else (pt if name in POSITION_ARRAYS else ft)
            setattr(self, name, cuda.to_device(np.ascontiguousarray(a, dtype=dt)))

    def upload(self, body, names=BODY_STATE):
        for name in names:
            d = getattr(self, name)
            d.copy_to_device(np.ascontiguousarray(getattr(body, name), dtype=d.dtype))

    def download(self, body, names=BODY_STATE):
        for name in names:
            a = getattr(self, name).copy_to_host()
            cur = getattr(body, name)
            setattr(body, name, a.astype(cur.dtype, copy=False))


class CUDAState(Backend):
    """A case's particles on the GPU (or in numba's CUDA simulator).

    Parameters
    ----------
    case : Case with its particles
    scene : its :class:`~sphflex.solver.scene.Scene`
    precision : "float64", "float32" or "mixed"
    """

    name = "cuda"

    def __init__(self, case, scene, precision="float64", threads=None, reach=1):
        from ..solver.structure import Body

        precision = str(precision)
        if precision not in ("float64", "float32", "mixed"):
            raise CaseError(f"precision {precision!r} is not one of float64, float32, mixed")
        if scene.inout is not None or scene.shifting:
            what = "inlet/outlet zones" if scene.inout is not None else "particle shifting"
            raise CaseError(f"{what} run on the CPU backend only (the CUDA backend has no kernels for them "
                            "yet); run without --backend cuda")
        self.case = case
        self.scene = scene
        self.precision = precision
        self.threads = 1
        ft = np.dtype(np.float64 if precision == "float64" else np.float32)
        pt = np.dtype(np.float32 if precision == "float32" else np.float64)
        self.dtype, self.ptype = ft, pt
        c = case.constants
        self.rho0 = c.rhop0
        self.coupled = scene.coupled
        # host side: the same groups and bodies as the CPU backend's, in the position type
        self.bodies = [Body(case, fx, pt) for fx in case.flexstrucs]
        for body in self.bodies:
            body.pos_pre = body.pos.copy()
            body.vel_pre = body.vel.copy()
            body.pos_n = body.pos.copy()
            body.vel_n = body.vel.copy()
            body.ext_prev = np.zeros_like(body.ext)
            body.dt_pre = case.parameters["DtIni"] or c.cflnumber * c.h / max(c.cs0, body.cs)
            body.compute(c.gravity)
        self.hf, self.hb, self.motion = build_groups(case, pt, scene, self.bodies, self.coupled)
        self.bound_moves = self.motion.moves and self.hb.n > 0
        self.grid = Grid(case.domain.posmin, case.domain.posmax, 2.0 * c.h, case.dim, reach=reach)
        self.kc = kernel_constants(scene.kernel, case.dim, c.h, c.dp)
        self.C = ia.pair_constants(case, self.kc, ft)
        self.C_host = ia.pair_constants(case, self.kc, pt)     # for the host-side gauges and forces
        self.vq_scale = ft.type(1e6 * c.h / c.cs0)
        # device side
        self.f = cl.DeviceGroup.from_group(self.hf, self._group_dtypes(self.hf))
        self.b = cl.DeviceGroup.from_group(self.hb, self._group_dtypes(self.hb))
        self.dbodies = [_DeviceBody(b, ft, pt) for b in self.bodies]
        self.ns_total = self.motion.nstruct
        self.vbar = cuda.to_device(np.zeros((max(self.ns_total, 1), 3), dtype=ft))
        self.fsi_acc = cuda.to_device(np.zeros((max(self.ns_total, 1), 6), dtype=ft))
        ntab = len(self.motion.dpos)
        self.dpos = cuda.to_device(np.zeros((max(ntab, 1), 3), dtype=pt))
        self.dvel = cuda.to_device(np.zeros((max(ntab, 1), 3), dtype=ft))
        self.X0 = cuda.to_device(np.ascontiguousarray(self.motion.X0 if self.motion.nmov else np.zeros((1, 3))))
        self._clamp_rows = [(k, cuda.to_device(np.ascontiguousarray(trow, dtype=np.int64)),
                             cuda.to_device(np.ascontiguousarray(rows, dtype=np.int64)))
                            for k, b in enumerate(self.bodies) for (bb, rows, trow) in self.motion.clamps if bb is b]
        self.nosps = cuda.to_device(np.zeros((1, 6), dtype=ft))
        self.fcells = cl.DeviceCells(self.grid)
        self.bcells = cl.DeviceCells(self.grid)
        self.fcellstart = None
        self.code = None
        self.body_scratch = [st.Scratch(b.ns, ft) for b in self.bodies]
        self._sort_bound()

    def _group_dtypes(self, group):
        out = {}
        for name in group.names + tuple(group._scratch):
            a = getattr(group, name)
            if a.dtype.kind == "f":
                out[name] = self.ptype if name in POSITION_ARRAYS else self.dtype
        return out

    # -- set-up ---------------------------------------------------------------------------------
    @property
    def motion_clamps(self):
        return bool(self.motion.clamps)

    def add_integrator_arrays(self, fluid_arrays, bound_arrays):
        for host, dev, names in ((self.hf, self.f, fluid_arrays), (self.hb, self.b, bound_arrays)):
            for name in names:
                host.add(name, (3,) if name.startswith(("pos", "vel")) else ())
                a = getattr(host, name)
                dt = self.ptype if name in POSITION_ARRAYS else self.dtype
                dev.add(name, cuda.to_device(np.zeros(a.shape, dtype=dt)))

    def _bound_sets(self):
        return [self.b] if self.b.n and self.f.n else []

    # -- interaction ------------------------------------------------------------------------------
    def _sort_bound(self):
        b = self.b
        if b.n:
            order, cs, _, _ = self.bcells.sort(b.pos, stats=False)
            b.permute(order)
            self.bcellstart = cs
        else:
            self.bcellstart = cuda.to_device(np.zeros(self.grid.ncells + 1, dtype=np.int64))

    def _apply_motion(self, t):
        """The moving blocks' rows of the driven table at ``t`` (one pose upload and launch per block)."""
        k0 = 0
        for motion, sel in self.motion.motions:
            n = len(sel)
            pose = cuda.to_device(_pose_vector(motion.pose(t)))
            _cuda.kernel(make_apply_pose, str(self.ptype))[_cuda.blocks(n), _cuda.THREADS](
                self.X0, k0, n, pose, self.dpos, self.dvel)
            k0 += n

    def _drive(self, t):
        """The driven table at ``t`` and the boundary rows from it (no re-sort)."""
        m = self.motion
        self._apply_motion(t)
        if self.coupled:
            for b, db, off in zip(self.bodies, self.dbodies, m.body_offset):
                st.table_rows(b.ns, off, db.pos, db.vel, self.dpos, self.dvel)
        st.drive_rows(self.b.drive, self.dpos, self.dvel, self.b.pos, self.b.vel)
        m.time = t

    def move_boundaries(self, t):
        if not self.bound_moves:
            return
        self._drive(t)
        self._sort_bound()

    def sort_fluid(self, t):
        f = self.f
        order, cs, _, _ = self.fcells.sort(f.pos, stats=False)
        f.permute(order)
        self.fcellstart = cs

    def _tau(self):
        return self.f.tau if self.scene.visc == 2 else self.nosps

    def _gradvel(self):
        return self.f.gradvel if self.scene.visc == 2 else self.nosps

    def fluid_forces(self, t):
        f, b, g, sc, C = self.f, self.b, self.grid, self.scene, self.C
        fl.pressure(f.rho, C, f.press)
        if b.n:
            fl.pressure(b.rho, C, b.press)
        fl.fluid_forces(sc.kernel, sc.visc, sc.ddt, sc.dim, f.pos, f.vel, f.rho, f.press, self._tau(),
                        self.fcellstart, b.pos, b.vel, b.rho, b.press, self.bcellstart,
                        int(g.n[0]), int(g.n[1]), int(g.n[2]), g.reach, C, self.vq_scale,
                        f.ace, f.drho, f.viscdt, self._gradvel())

    def boundary_density(self, t):
        f, b, g, sc, C = self.f, self.b, self.grid, self.scene, self.C
        if not (b.n and f.n):
            return
        fl.bound_interaction(sc.kernel, sc.visc, sc.dim, self.coupled, b.pos, b.vel, b.rho, b.press,
                             self.bcellstart, b.fsirow, f.pos, f.vel, f.rho, f.press, self._tau(), self.fcellstart,
                             int(g.n[0]), int(g.n[1]), int(g.n[2]), g.reach, C, b.drho, self.fsi_acc)

    def fsi_forces(self, t):
        k = 0
        for b, db in zip(self.bodies, self.dbodies):
            st.fsi_ext(b.ns, k, self.fsi_acc, db.inv_mass_ratio, db.ext)
            k += b.ns

    def sps_stress(self, t):
        fl.sps_update(self.f.rho, self.f.gradvel, self.C, self.f.tau)

    # -- integrator updates ---------------------------------------------------------------------------
    def verlet_start(self):
        f = self.f
        up.copy_rows(f.vel, f.vel_m1)
        up.copy_vec(f.rho, f.rho_m1)
        for b in self._bound_sets():
            up.copy_vec(b.rho, b.rho_m1)

    def verlet_update(self, dt, dtv, euler):
        f = self.f
        if euler:
            up.copy_rows(f.vel, f.vel_m1)
            up.copy_vec(f.rho, f.rho_m1)
        up.verlet_fluid(f.pos, f.vel, f.rho, f.vel_m1, f.rho_m1, f.ace, f.drho, dt, dtv, 0.5 * dt * dt)
        for b in self._bound_sets():
            if euler:
                up.copy_vec(b.rho, b.rho_m1)
            up.verlet_bound(b.rho, b.rho_m1, b.drho, dtv, self.rho0)

    def symplectic_predict(self, dt):
        f = self.f
        up.sym_pre_fluid(f.pos, f.vel, f.rho, f.pos_pre, f.vel_pre, f.rho_pre, f.ace, f.drho, 0.5 * dt)
        for b in self._bound_sets():
            up.sym_pre_bound(b.rho, b.rho_pre, b.drho, 0.5 * dt, self.rho0)

    def symplectic_correct(self, dt):
        f = self.f
        up.sym_corr_fluid(f.pos, f.vel, f.rho, f.pos_pre, f.vel_pre, f.rho_pre, f.ace, f.drho, dt, 0.5 * dt, 2.0)
        for b in self._bound_sets():
            up.sym_corr_bound(b.rho, b.rho_pre, b.drho, dt, 2.0, self.rho0)

    def clamp_motion(self, t):
        if not self._clamp_rows:
            return
        self._apply_motion(t)
        for k, trow, rows in self._clamp_rows:
            db = self.dbodies[k]
            _cuda.kernel(make_rows_from_table)[_cuda.blocks(trow.shape[0]), _cuda.THREADS](
                trow, rows, self.dpos, self.dvel, db.pos, db.vel)

    def _body_args(self, b, db):
        g = self.case.constants.gravity
        return (db.nstart, db.nidx, db.g, db.gr, db.w0, db.Xij, db.xlen2, db.V0, b.plane_stress, b.consts(g), db.ext,
                db.F, db.B, db.sed, db.acc, db.hgerr)

    def bodies_predict(self, half):
        c = self.case.constants
        for k, (b, db) in enumerate(zip(self.bodies, self.dbodies)):
            db.pos_n.copy_to_device(db.pos)
            db.vel_n.copy_to_device(db.vel)
            status, bad = st.predict_body(c.dim, b.ns, db.pos, db.vel, *self._body_args(b, db), half,
                                          scratch=self.body_scratch[k])
            if status:
                return status, k, bad
        return 0, 0, 0

    def bodies_advance(self, integ, dt, nsub, restart, impulse, vbar, vlim_mach):
        c = self.case.constants
        stats = np.array([np.inf, 0.0, 0.0])
        for k, (b, db, off) in enumerate(zip(self.bodies, self.dbodies, self.motion.body_offset)):
            if restart:
                db.pos.copy_to_device(db.pos_n)
                db.vel.copy_to_device(db.vel_n)
            else:
                db.pos_n.copy_to_device(db.pos)
                st.verlet_ext(b.ns, db.ext, db.ext_prev, impulse)
            _, n, b.dt_pre, status, bad = st.advance(
                integ, 0.0, dt, nsub, b.dt_pre, c.cflnumber, c.h, b.cs, 0.0, dt / nsub, (vlim_mach * b.cs) ** 2,
                c.dim, b.ns, db.pos, db.vel, db.pos_pre, db.vel_pre, *self._body_args(b, db), stats, True)
            if status:
                return status, k, bad
            if vbar:
                st.vbar(b.ns, off - self.motion.nmov, db.pos, db.pos_n, dt, self.vbar)
        return 0, 0, 0

    def structure_density(self, dt):
        b = self.b
        if b.n and self.f.n:
            fl.structure_density(b.rho, b.rho_m1, b.drho, b.vel, b.fsirow, self.vbar, self.fsi_acc, self.dtype.type(dt),
                                 self.dtype.type(self.rho0))

    def advance_structure(self, integ, t, t_stop, max_steps, dtmin, dtfixed, vlim_mach, move_clamps):
        b, db = self.bodies[0], self.dbodies[0]
        c = self.case.constants
        stats = np.array([np.inf, 0.0, 0.0])
        t, n, b.dt_pre, status, bad = st.advance(
            integ, t, float(t_stop), int(min(max_steps, 1 << 62)), b.dt_pre, c.cflnumber, c.h, b.cs, dtmin, dtfixed,
            (vlim_mach * b.cs) ** 2, c.dim, b.ns, db.pos, db.vel, db.pos_pre, db.vel_pre, *self._body_args(b, db),
            stats, move_clamps)
        return t, n, stats, status, bad

    # -- reductions -------------------------------------------------------------------------------------
    def maxima(self, with_bound):
        f = self.f
        acemax, velmax, viscmax = up.maxima(f.ace, f.vel, f.viscdt)
        if with_bound and self.b.n:
            velmax = max(velmax, up.vmax(self.b.vel))
        return acemax, velmax, viscmax

    def body_dt(self, cfl, h):
        from ..solver.structure import _dt_body

        out = []
        for k, (b, db) in enumerate(zip(self.bodies, self.dbodies)):
            am, vm = st.maxima(b.ns, db.acc, db.vel, self.body_scratch[k])
            out.append(_dt_body(cfl, h, b.cs, am, vm))
        return min(out)

    def check(self, lo, hi, rmin, rmax, vlim2):
        f = self.f
        res = CheckResult()
        if not f.n:
            return res
        if self.code is None or self.code.shape[0] < f.n:
            self.code = cuda.device_array(f.n, dtype=np.int8)
            self._lo = cuda.to_device(np.asarray(lo, dtype=self.ptype))
            self._hi = cuda.to_device(np.asarray(hi, dtype=self.ptype))
        code = self.code[:f.n]
        worst, n1, n2, nbad, first = up.check_fluid(f.pos, f.rho, f.vel, self._lo, self._hi, rmin, rmax, vlim2, code)
        res.worst = worst
        if worst == 0:
            return res
        if worst >= 3:
            i = first
            res.bad = nbad
            cd = int(code[i:i + 1].copy_to_host()[0])
            res.first = {"code": cd, "id": int(f.id[i:i + 1].copy_to_host()[0]),
                         "pos": f.pos[i:i + 1].copy_to_host()[0].astype(float).tolist(),
                         "vel": f.vel[i:i + 1].copy_to_host()[0].astype(float).tolist(),
                         "rho": float(f.rho[i:i + 1].copy_to_host()[0])}
            return res
        res.out_pos, res.out_rho = n1, n2
        f.keep(code)
        return res

    # -- copy-out ------------------------------------------------------------------------------------------
    @property
    def nfluid(self):
        return self.f.n

    def _pull_groups(self):
        """The device groups into the host groups (every array, scratch included)."""
        for host, dev in ((self.hf, self.f), (self.hb, self.b)):
            n = dev.n
            for name in dev.names + tuple(dev._scratch):
                a = getattr(dev, name)[:n].copy_to_host()
                cur = getattr(host, name)
                setattr(host, name, np.ascontiguousarray(a, dtype=cur.dtype))
            host.n = n
            host._spare.clear()

    def _pull_bodies(self):
        for b, db in zip(self.bodies, self.dbodies):
            db.download(b)

    def body_row(self, k, i):
        db = self.dbodies[k]
        return (db.pos[i:i + 1].copy_to_host()[0].astype(np.float64),
                db.vel[i:i + 1].copy_to_host()[0].astype(np.float64))

    def snapshot(self, t):
        if self.bound_moves:
            self._drive(t)
        self._pull_groups()
        self._pull_bodies()
        return snapshot_arrays(self.case, self.hf, self.hb, self.bodies, self.coupled)

    def positions_of(self, ids):
        # a probe on a structure (the usual tip probe) needs the bodies' rows only
        self._pull_bodies()
        in_bodies = np.isin(np.asarray(ids), np.concatenate([b.idx[:b.ns] for b in self.bodies] or [[]]))
        if not in_bodies.all():
            self._pull_groups()
        return positions_in(ids, self.bodies, (self.hf, self.hb))

    def fluid_force_on(self, mk, center, t):
        from ..solver.gauges import fluid_force

        if self.bound_moves:
            self._drive(t)
        self._pull_groups()
        f, b = self.hf, self.hb
        sel = np.nonzero(b.mk == mk)[0]
        if not len(sel) or not f.n:
            return np.zeros(3), np.zeros(3)
        sc = self.scene
        C = self.C_host
        tau = f.tau if sc.visc == 2 else np.zeros((0, 6), dtype=f.dtype)
        force, moment, _ = fluid_force(sc.kernel, sc.visc, sc.dim, C, self.grid, f.pos, f.vel, f.rho, tau,
                                       b.pos[sel], b.vel[sel], b.rho[sel], self.case.constants.massbound, center)
        return force, moment

    def structure_rows(self, t, nstep):
        self._pull_bodies()
        c = self.case.constants
        return [body_rows(b, c.gravity, t, nstep, c.dp) for b in self.bodies if b.ns]

    def fluid_view(self):
        self._pull_groups()
        return FluidView(self.hf, self.hb, self.grid, self.C_host, self.kc, self.scene, self.case)

    # -- checkpoints -------------------------------------------------------------------------------------------
    def checkpoint_arrays(self):
        self._pull_groups()
        self._pull_bodies()
        return host_checkpoint(self.hf, self.hb, self.bodies)

    def load_checkpoint(self, arrays):
        host_restore(arrays, self.hf, self.hb, self.bodies)
        self.f = cl.DeviceGroup.from_group(self.hf, self._group_dtypes(self.hf))
        self.b = cl.DeviceGroup.from_group(self.hb, self._group_dtypes(self.hb))
        for b, db in zip(self.bodies, self.dbodies):
            db.upload(b)
        self.code = None
        self._sort_bound()
        self.motion.time = None


#: the operations that wait for the device when ``CUDAState.profile`` is set (the per-operator
#: times of benchmarks/gpu_check.py; kernel launches are asynchronous otherwise)
_PROFILED = ("move_boundaries", "sort_fluid", "fluid_forces", "boundary_density", "fsi_forces", "sps_stress",
             "verlet_update", "symplectic_predict", "symplectic_correct", "bodies_predict", "bodies_advance",
             "structure_density", "advance_structure")


def _synchronised(fn):
    def op(self, *args):
        out = fn(self, *args)
        if self.profile:
            cuda.synchronize()
        return out
    op.__name__ = fn.__name__
    op.__doc__ = fn.__doc__
    return op


CUDAState.profile = False
for _name in _PROFILED:
    setattr(CUDAState, _name, _synchronised(getattr(CUDAState, _name)))


def ptx_cases():
    """The motion kernels of this module for :func:`sphflex.cuda._cuda.compile_ptx`."""
    from numba import types

    i64 = types.int64
    for name, pt in (("f64", types.float64), ("f32", types.float32)):
        a2 = types.Array(pt, 2, "C")
        yield (f"apply_pose_{name}", make_apply_pose(str(pt)),
               (types.Array(types.float64, 2, "C"), i64, i64, types.Array(types.float64, 1, "C"), a2,
                a2))
        yield (f"rows_from_table_{name}", make_rows_from_table(),
               (types.Array(i64, 1, "C"), types.Array(i64, 1, "C"), a2, a2, a2, a2))
