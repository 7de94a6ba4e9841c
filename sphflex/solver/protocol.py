"""The backend protocol: what a time step asks of the machine the particles live on.

The driver (:class:`sphflex.solver.driver.Driver`) owns the time loop, dt control, motion
schedule, the structure sub-step count, output and checkpoint scheduling, and the stop rules.
It holds no particle arrays and never asks which backend it runs on: it calls the operations
below on a *backend state*, which owns the particles in its own memory (numpy arrays on the
CPU, device arrays on a GPU). Two implementations exist:

* :class:`sphflex.solver.cpu_state.CPUState`: numba ``@njit(parallel=True)`` loops;
* :class:`sphflex.cuda.state.CUDAState`: numba.cuda kernels, one launch per operation.

Both compile only what the case's scene (:class:`sphflex.solver.scene.Scene`) asks for: the
interaction operations are called through ``scene.interaction`` (operator name, operation), so
the plan that ``sphflex check --json`` and ``sphflex run`` print is the list of operations
the driver calls.

Operations inside a step read nothing back to the host except the reductions
(:meth:`Backend.maxima`, :meth:`Backend.body_dt`, :meth:`Backend.check`, the body status
codes). Everything else stays where the particles are until an output asks for it
(:meth:`Backend.snapshot` and the other copy-out operations).
"""
from __future__ import annotations

import abc
from dataclasses import dataclass, field


@dataclass
class CheckResult:
    """What :meth:`Backend.check` found among the fluid particles (already compacted)."""

    worst: int = 0                 # 0 fine, 1 out of the domain, 2 density out of range, 3 NaN/inf, 4 too fast
    out_pos: int = 0               # particles dropped because they left the domain
    out_rho: int = 0               # particles dropped because their density left [RhopOutMin, RhopOutMax]
    bad: int = 0                   # particles with code >= 3 (the run stops)
    first: dict = field(default_factory=dict)   # the first bad particle: code, id, pos, vel, rho


class Backend(abc.ABC):
    """The operations of a step, implemented once per backend. ``t`` is the state time of the
    interaction (the time the particles' positions belong to)."""

    #: ``"cpu"`` or ``"cuda"``
    name: str
    #: working precision of the state (numpy dtype); ``mixed`` keeps positions in float64
    dtype = None
    #: the host-side flexible bodies (:class:`~sphflex.solver.structure.Body`): metadata, reference
    #: pairs and their scalars (``dt_pre``); their arrays are the backend's to keep current
    bodies: list

    @abc.abstractmethod
    def add_integrator_arrays(self, fluid_arrays, bound_arrays):
        """The integrator's own carried arrays (e.g. ``vel_m1``), zero-initialised."""

    #: some body has clamp rows on a block with prescribed motion
    motion_clamps: bool

    # -- interaction (called through scene.interaction, in its order) -------------------------
    @abc.abstractmethod
    def move_boundaries(self, t):
        """Boundary rows driven by prescribed motion and (coupled scene) by the structures, at
        ``t``; the boundary group is re-sorted into cells."""

    @abc.abstractmethod
    def sort_fluid(self, t):
        """Fluid particles into cells (every carried array permuted)."""

    @abc.abstractmethod
    def fluid_forces(self, t):
        """Equation of state of fluid and boundary, then the fluid pair loop: acceleration,
        density rate, viscous dt term (and the velocity gradient for SPS)."""

    @abc.abstractmethod
    def boundary_density(self, t):
        """DBC: the boundary particles' density rate from the fluid (and, coupled, the fluid's
        force on each structure particle, per unit boundary mass)."""

    @abc.abstractmethod
    def fsi_forces(self, t):
        """Coupled scene: the fluid's force on each body as its external acceleration."""

    @abc.abstractmethod
    def sps_stress(self, t):
        """Smagorinsky SPS stress from the velocity gradient of the last pair loop."""

    # -- integrator updates ----------------------------------------------------------------------
    @abc.abstractmethod
    def verlet_start(self):
        """Verlet: the previous-step arrays start as the current ones."""

    @abc.abstractmethod
    def verlet_update(self, dt, dtv, euler):
        """Verlet update of fluid and boundary densities (``euler``: this step is the scheme's
        Euler step, ``dtv = dt``; else the leapfrog, ``dtv = 2 dt``)."""

    @abc.abstractmethod
    def symplectic_predict(self, dt):
        """Symplectic predictor over ``dt/2`` of fluid and boundary densities."""

    @abc.abstractmethod
    def symplectic_correct(self, dt):
        """Symplectic corrector over ``dt`` of fluid and boundary densities."""

    @abc.abstractmethod
    def clamp_motion(self, t):
        """Clamps on moving blocks: their rows of each body at the blocks' pose at ``t``."""

    @abc.abstractmethod
    def bodies_predict(self, half):
        """Coupled symplectic predictor of every body over ``half``; returns ``(status, body,
        row)`` of the first failure (status 0: fine; codes of :func:`~sphflex.solver.structure.body_ok`)."""

    @abc.abstractmethod
    def bodies_advance(self, integ, dt, nsub, restart, impulse, vbar, vlim_mach):
        """Every body over ``dt`` in ``nsub`` structure sub-steps with the fluid force held
        (``integ`` 1 semi-implicit Euler, 2 symplectic); ``restart``: from the state saved by
        :meth:`bodies_predict`; ``impulse``: the Verlet leapfrog impulse of the fluid force
        (``ext = 2 ext - ext_prev``); ``vbar``: store each structure particle's mean velocity over
        the step; a particle faster than ``vlim_mach`` times the body's sound speed fails.
        Returns ``(status, body, row)``."""

    @abc.abstractmethod
    def structure_density(self, dt):
        """Coupled Verlet: the structure rows' density over the step (see
        :func:`~sphflex.solver.interactions.structure_density`)."""

    @abc.abstractmethod
    def advance_structure(self, integ, t, t_stop, max_steps, dtmin, dtfixed, vlim_mach, move_clamps):
        """A structure-only scene (one body): steps until ``t_stop`` or ``max_steps``; returns
        ``(t, steps, stats, status, row)``, stats = [smallest dt, largest dt, dt clamps]."""

    # -- reductions (the only reads inside a step) ------------------------------------------------
    @abc.abstractmethod
    def maxima(self, with_bound):
        """``(|a|max, |v|max, viscous max)`` of the fluid (``with_bound``: |v|max over the
        boundary too)."""

    @abc.abstractmethod
    def body_dt(self, cfl, h):
        """The smallest stable structure step of the bodies for their current accelerations."""

    @abc.abstractmethod
    def check(self, lo, hi, rmin, rmax, vlim2) -> CheckResult:
        """Per fluid particle: NaN/inf, too fast, out of the domain, density out of range;
        particles out of the domain or of the density range are dropped (order kept)."""

    # -- copy-out --------------------------------------------------------------------------------
    @abc.abstractmethod
    def body_row(self, k, i):
        """Position and velocity of row ``i`` of body ``k`` (host arrays, for a diagnostic)."""

    @property
    @abc.abstractmethod
    def nfluid(self) -> int:
        """Fluid particles in the state now."""

    @abc.abstractmethod
    def snapshot(self, t) -> dict:
        """Every particle in case order (host arrays): pos, vel, rho, press, mass, mk, type, id,
        and the structure fields."""

    @abc.abstractmethod
    def positions_of(self, ids):
        """Current positions of the particles with case indices ``ids`` (NaN where gone)."""

    @abc.abstractmethod
    def fluid_force_on(self, mk, center, t):
        """Force and moment of the fluid on the boundary or structure particles of ``mk``."""

    @abc.abstractmethod
    def structure_rows(self, t, nstep):
        """Per body: energies and stability measures of the current state."""

    @abc.abstractmethod
    def fluid_view(self):
        """The fluid and boundary groups as host arrays (the CPU's own, a GPU's copy) with the
        grid and pair constants: what the gauges measure on."""

    # -- checkpoints -----------------------------------------------------------------------------
    @abc.abstractmethod
    def checkpoint_arrays(self) -> dict:
        """``{"fluid": (n, {name: array}), "bound": (n, {...}), "bodies": [{name: array}]}``
        as host arrays, in the state's current order."""

    @abc.abstractmethod
    def load_checkpoint(self, arrays):
        """Put :meth:`checkpoint_arrays`' content back into the state."""
