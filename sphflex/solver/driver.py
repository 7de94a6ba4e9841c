"""The driver: time loop, dt control, structure sub-steps, checks and stop rules, for any backend.

The driver holds no particle arrays and never asks which backend it runs on: it calls the
operations of :mod:`sphflex.solver.protocol` on a backend state (``self.backend``). The
interaction runs the scene's plan as written: ``scene.interaction`` lists (operator name,
operation) pairs, and :meth:`Driver.interact` calls exactly those, in that order, recording
the operator names it ran (``executed``), so a test can check that the printed plan is the
executed one.
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..errors import CaseError, RunUnstable, Where
from .integrators import make_integrator

#: a particle faster than this many times the speed of sound means the run blew up
BLOWUP_MACH = 10.0

#: the timer each interaction operation counts towards (the rest of a step is "update")
TIMER_OF = {"move_boundaries": "sort", "sort_fluid": "sort"}
#: operations needed only in the last interaction of a step (the shift is applied after it)
FINAL_ONLY = {"shifting_gradient"}
#: operations of the first interaction of a step only: the inlet/outlet zones' velocity and
#: density are imposed once, at the start of the step, and held over it (the integrator moves
#: the zone particles with them)
FIRST_ONLY = {"inout_impose"}


class Driver:
    """Advances a case's particles held by ``backend`` (a :class:`~sphflex.solver.protocol.Backend`).

    Attributes the runner, gauges, probes and checkpoints use: ``case``, ``scene``, ``time``,
    ``nstep``, ``timers``, ``integrator``, ``excluded``, ``unstable``, ``substep_stats`` and the
    copy-out methods, which ask the backend.
    """

    def __init__(self, case, backend):
        self.case = case
        self.backend = backend
        self.scene = backend.scene
        self.dtype = backend.dtype
        #: "float64", "float32", or "mixed" (float32 with float64 positions, a GPU mode)
        self.precision = getattr(backend, "precision", str(backend.dtype))
        self.threads = backend.threads
        self.coupled = self.scene.coupled
        self.bodies = backend.bodies
        c, p = case.constants, case.parameters
        self.substeps = int(p["FlexStrucSubsteps"])
        if self.substeps < 0:
            raise CaseError(f"FlexStrucSubsteps must be 0 (automatic) or a positive count, not {self.substeps}",
                            Where(file=case.source, element="parameter"))
        self.dt_struct = math.inf
        self.substep_stats = [0, 0]       # structure sub-steps taken, fluid steps
        self.state_time = 0.0
        self.body_stats = np.array([np.inf, 0.0, 0.0])
        cmax = max([c.cs0] + [b.cs for b in self.bodies])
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
        self.rho0 = c.rhop0
        self.integrator = make_integrator(p["StepAlgorithm"], self, **(
            {"verlet_steps": p["VerletSteps"]} if p["StepAlgorithm"] == 1 else {}))
        backend.add_integrator_arrays(self.integrator.fluid_arrays, self.integrator.bound_arrays)
        self.integrator.start()
        lo = np.asarray(case.domain.posmin, dtype=np.float64)
        hi = np.asarray(case.domain.posmax, dtype=np.float64)
        if case.dim == 2:   # the 2-D plane has no extent in y
            lo[1] = -np.inf
            hi[1] = np.inf
        self.lo, self.hi = lo, hi
        self.nfluid0 = backend.nfluid
        self.excluded = {"pos": 0, "rho": 0}
        self.time = 0.0
        self.nstep = 0
        self.timers = {"sort": 0.0, "forces": 0.0, "update": 0.0}
        #: seconds per operator name of the plan (interaction operators and the structure)
        self.op_timers = {}
        #: operator names of the plan that ran since the last reset (a set)
        self.executed = set()
        self.unstable = None
        self._inter_count = 0
        #: the largest particle shift of the run, in dp (shifting scenes)
        self.shift_max = 0.0

    # -- inlet/outlet zones: their counters and next id are checkpointed --------------------------
    @property
    def inout_state(self):
        io = getattr(self.backend, "inout", None)
        return io.state() if io is not None else {}

    @inout_state.setter
    def inout_state(self, d):
        io = getattr(self.backend, "inout", None)
        if io is not None and d:
            io.load_state(d)

    # -- the system protocol of the integrators ---------------------------------------------------
    def interact(self):
        """One interaction: the scene's plan, operation by operation."""
        be, t = self.backend, self.state_time
        self._inter_count += 1
        final = self._inter_count >= self.integrator.interactions_per_step
        for name, call in self.scene.interaction:
            if call in FINAL_ONLY and not final or call in FIRST_ONLY and self._inter_count > 1:
                continue
            t0 = time.perf_counter()
            getattr(be, call)(t)
            dt = time.perf_counter() - t0
            self.timers[TIMER_OF.get(call, "forces")] += dt
            self.op_timers[name] = self.op_timers.get(name, 0.0) + dt
            self.executed.add(name)

    def verlet_start(self):
        self.backend.verlet_start()

    def verlet_update(self, dt, dtv, euler):
        t0 = time.perf_counter()
        self.backend.verlet_update(dt, dtv, euler)
        self._op_time("time step", t0)

    def symplectic_predict(self, dt):
        t0 = time.perf_counter()
        self.backend.symplectic_predict(dt)
        self._op_time("time step", t0)

    def symplectic_correct(self, dt):
        t0 = time.perf_counter()
        self.backend.symplectic_correct(dt)
        self._op_time("time step", t0)

    def _op_time(self, name, t0):
        self.op_timers[name] = self.op_timers.get(name, 0.0) + time.perf_counter() - t0

    def dt_variable(self):
        """DualSPHysics' variable time step: ``CFL * min(sqrt(h/|a|max), h/(max(c0, 10 |v|max) + h visc_max))``."""
        h = self.case.constants.h
        t0 = time.perf_counter()
        acemax, velmax, viscmax = self.backend.maxima(self.dt_all)
        self._op_time("dt maxima", t0)
        self.last_maxima = (acemax, velmax, viscmax)
        dt1 = math.sqrt(h / acemax) if acemax > 0 else math.inf
        dt2 = h / (max(self.case.constants.cs0, velmax * 10.0) + h * viscmax)
        dt = self.cfl * min(dt1, dt2)
        if self.coupled:
            self.dt_struct = self.backend.body_dt(self.cfl, h)
            if self.substeps:
                dt = min(dt, self.substeps * self.dt_struct)
        return dt

    def advance_bodies(self, dt, predictor=None, euler=True):
        """Move the structures over ``dt`` (the integrator has just moved the fluid over it).

        ``predictor`` True: the first half step of the symplectic scheme, ``x += v dt/2``,
        ``v += a dt/2`` with the acceleration of the state at the start of the step (saved by the
        backend); False: its full step, again from that state, with the fluid forces of the half
        step; None: a Verlet step (``euler``: the scheme's Euler step, no leapfrog impulse). The
        full steps run ``FlexStrucSubsteps`` structure sub-steps with the fluid forces held."""
        self.state_time = self.time + dt
        if not self.coupled:
            return
        be = self.backend
        t0 = time.perf_counter()
        if predictor is not False:
            be.clamp_motion(self.time)     # clamps on moving blocks, at the start of the step
        if predictor is True:
            status, k, bad = be.bodies_predict(dt)
        else:
            nsub = self._substeps(dt)
            status, k, bad = be.bodies_advance(1 if predictor is None else 2, dt, nsub, predictor is False,
                                               predictor is None and not euler, predictor is None, BLOWUP_MACH)
            if not status:
                self.substep_stats[0] += nsub
                self.substep_stats[1] += 1
        if status:
            self._body_unstable(k, status, bad)
        self.executed.add("structure")
        if predictor is None:
            be.structure_density(dt)
        self._add_time("structure", time.perf_counter() - t0)

    def _add_time(self, name, dt):
        self.timers[name] = self.timers.get(name, 0.0) + dt
        self.op_timers[name] = self.op_timers.get(name, 0.0) + dt

    def _substeps(self, dt):
        """Structure sub-steps in a fluid step of ``dt``."""
        if self.substeps == 1 or not math.isfinite(self.dt_struct):
            return 1
        n = max(1, int(math.ceil(dt / self.dt_struct * (1.0 - 1e-9))))
        return n if self.substeps == 0 else min(n, self.substeps)

    # -- stepping --------------------------------------------------------------------------------------
    def advance(self, t_stop, max_steps=1 << 62):
        """Advance until ``t >= t_stop`` (or ``max_steps`` steps); returns the dts taken as
        (count, smallest, largest). A structure-only scene runs its whole loop in the backend."""
        be = self.backend
        if not be.nfluid and len(self.bodies) == 1:
            if not be.motion_clamps:
                return self._advance_structure(t_stop, max_steps)
            # clamps on a moving block: short stretches, the clamps put on their pose at the
            # start of each and moved with its velocity within
            n, lo, hi = 0, math.inf, 0.0
            eps = 1e-12 * max(abs(t_stop), 1.0)
            while self.time < t_stop - eps and n < max_steps:
                be.clamp_motion(self.time)
                k, a, z = self._advance_structure(t_stop, min(max_steps - n, 16), move_clamps=True)
                n, lo, hi = n + k, min(lo, a), max(hi, z)
            return n, lo, hi
        n, lo, hi = 0, math.inf, 0.0
        eps = 1e-12 * max(abs(t_stop), 1.0)
        while self.time < t_stop - eps and n < max_steps:
            dt = self.step()
            n += 1
            lo, hi = min(lo, dt), max(hi, dt)
        return n, lo, hi

    def _advance_structure(self, t_stop, max_steps, move_clamps=False):
        p = self.case.parameters
        t0 = time.perf_counter()
        t, n, stats, status, bad = self.backend.advance_structure(
            int(p["StepAlgorithm"]), self.time, t_stop, max_steps, self.dt_min, self.dt_fixed, BLOWUP_MACH,
            move_clamps)
        self._add_time("structure", time.perf_counter() - t0)
        self.executed.update(("structure", "time step"))
        self.time = t
        self.nstep += n
        self.integrator.dt_min_hits += int(stats[2])
        if status:
            self._body_unstable(0, status, bad)
        return n, stats[0], stats[1]

    def _body_unstable(self, k, status, i):
        b = self.bodies[k]
        pos, vel = self.backend.body_row(k, i)
        what = {1: "NaN or infinite values", 2: f"a speed above {BLOWUP_MACH:g} x its sound speed",
                3: "an inverted particle (det F <= 0)"}[status]
        pid = int(b.idx[i])
        self.unstable = {"reason": what, "structure_mk": b.mk, "first_id": pid, "pos": pos.tolist(),
                         "vel": vel.tolist()}
        raise RunUnstable(f"the structure mk {b.mk} became unstable at t = {self.time:.6g} s (step {self.nstep}): "
                          f"{what}; particle id {pid} at {np.array2string(pos, precision=4)}")

    def step(self):
        """Advance one time step; returns dt. Raises :class:`RunUnstable` on NaN or blow-up."""
        t0 = time.perf_counter()
        inner = self.timers["sort"] + self.timers["forces"] + self.timers.get("structure", 0.0)
        self.state_time = self.time
        self._inter_count = 0
        dt = self.integrator.step()
        self.executed.add("time step")
        if self.scene.shifting:
            t1 = time.perf_counter()
            self.shift_max = max(self.shift_max, self.backend.shift(dt) / self.case.constants.dp)
            self._op_time("shifting", t1)
        self.time += dt
        self.state_time = self.time
        self.nstep += 1
        self._checks()
        if self.scene.inout is not None:
            t1 = time.perf_counter()
            self.backend.inout_step(self.time)
            self._op_time("inout zones", t1)
        # "update" is the rest of the step: the sections timed inside it are not counted twice
        inner = self.timers["sort"] + self.timers["forces"] + self.timers.get("structure", 0.0) - inner
        self.timers["update"] += time.perf_counter() - t0 - inner
        return dt

    def _checks(self):
        if not self.backend.nfluid:
            return
        cs0 = self.case.constants.cs0
        p = self.case.parameters
        t0 = time.perf_counter()
        res = self.backend.check(self.lo, self.hi, p["RhopOutMin"], p["RhopOutMax"], (BLOWUP_MACH * cs0) ** 2)
        self._op_time("checks", t0)
        if res.worst == 0:
            return
        if res.worst >= 3:
            fst = res.first
            what = "NaN or infinite values" if fst["code"] == 3 else f"a speed above {BLOWUP_MACH:g} x the speed of sound"
            self.unstable = {"reason": what, "particles": res.bad, "first_id": fst["id"], "pos": fst["pos"],
                             "vel": fst["vel"], "rho": fst["rho"]}
            raise RunUnstable(
                f"the simulation became unstable at t = {self.time:.6g} s (step {self.nstep}): "
                f"{res.bad} fluid particle(s) with {what}; first: id {fst['id']} at "
                f"{np.array2string(np.asarray(fst['pos']), precision=4)}")
        self.excluded["pos"] += res.out_pos
        self.excluded["rho"] += res.out_rho
        mfs = p["MinFluidStop"]
        n = self.backend.nfluid
        if mfs and n < mfs * self.nfluid0:
            self.unstable = {"reason": "fluid lost", "particles": n}
            raise RunUnstable(f"only {n} of {self.nfluid0} fluid particles are left at t = {self.time:.6g} s "
                              f"(MinFluidStop = {mfs:g})")

    # -- output (copy-out from the backend) ---------------------------------------------------------------
    @property
    def nfluid(self):
        return self.backend.nfluid

    def snapshot(self):
        """Current particles in their original order (excluded fluid particles omitted), with
        the structure fields (displacement, det F, von Mises stress, hourglass error): a mapping
        whose fields are built as they are read, valid until the next step (``dict()`` of it
        keeps a copy)."""
        snap = self.backend.snapshot(self.time)
        step, t = self.nstep, self.time
        snap.valid = lambda: self.nstep == step and self.time == t
        return snap

    def positions_of(self, ids):
        """Current positions of particles given by their case index."""
        return self.backend.positions_of(ids)

    def fluid_force_on(self, mk, center):
        """Force and moment of the fluid on the boundary (or structure) particles of ``mk`` now."""
        return self.backend.fluid_force_on(mk, center, self.time)

    def structure_rows(self):
        """Per body: energies and stability measures of its current state."""
        return self.backend.structure_rows(self.time, self.nstep)

    def fluid_view(self):
        return self.backend.fluid_view()

    # -- checkpoints -----------------------------------------------------------------------------------------
    def checkpoint_arrays(self):
        return self.backend.checkpoint_arrays()

    def load_checkpoint(self, arrays):
        self.backend.load_checkpoint(arrays)
