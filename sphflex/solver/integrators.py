"""Time integration schemes: a registry of small classes (``StepAlgorithm`` 1 and 2).

An integrator advances a *system* (the :class:`~sphflex.solver.driver.Driver`, or the
oscillator of the tests) that offers:

* ``interact()``: accelerations and density rates of the current state;
* ``dt_variable()``: the stable time step for the current forces;
* ``verlet_start()``, ``verlet_update(dt, dtv, euler)``, ``symplectic_predict(dt)``,
  ``symplectic_correct(dt)``: the schemes' updates of the particles (on the backend);
* ``advance_bodies(dt, predictor)``: the flexible structures over the same step;
* ``dt_ini``, ``dt_min``, ``dt_fixed``.

The compiled update loops below are the CPU backend's (:mod:`sphflex.solver.cpu_state`).
"""
from __future__ import annotations

from numba import prange

from ._numba import njit

SCHEMES = {}


def register(key, name):
    def deco(cls):
        cls.key = key
        cls.name = name
        SCHEMES[key] = cls
        SCHEMES[name] = cls
        return cls
    return deco


def make_integrator(step_algorithm, system, **kw):
    try:
        cls = SCHEMES[step_algorithm]
    except KeyError:
        raise ValueError(f"unknown StepAlgorithm {step_algorithm!r}; known: verlet (1), symplectic (2)") from None
    return cls(system, **kw)


# -- compiled updates --------------------------------------------------------------------------
@njit(parallel=True)
def _verlet_fluid(pos, vel, rho, vel_m1, rho_m1, ace, drho, dt, dtv, half_dt2):
    """Verlet (DualSPHysics): x += v dt + a dt^2/2; v_new = v_old2 + a dtv; rho likewise.

    ``dtv = 2 dt`` with ``v_old2 = v^{n-1}`` (leapfrog), or ``dt`` with ``v_old2 = v^n`` (Euler),
    selected by the caller through the arrays passed as ``vel_m1``/``rho_m1``.
    """
    for i in prange(pos.shape[0]):
        for k in range(3):
            v = vel[i, k]
            a = ace[i, k]
            pos[i, k] += v * dt + a * half_dt2
            vnew = vel_m1[i, k] + a * dtv
            vel_m1[i, k] = v
            vel[i, k] = vnew
        r = rho[i]
        rho[i] = rho_m1[i] + drho[i] * dtv
        rho_m1[i] = r


@njit(parallel=True)
def _verlet_bound(rho, rho_m1, drho, dtv, rho0):
    for i in prange(rho.shape[0]):
        r = rho[i]
        rn = rho_m1[i] + drho[i] * dtv
        rho[i] = rn if rn > rho0 else rho0   # DBC: no suction below rho0
        rho_m1[i] = r


@njit(parallel=True)
def _copy_vec(src, dst):
    for i in prange(src.shape[0]):
        dst[i] = src[i]


@njit(parallel=True)
def _copy_rows(src, dst):
    for i in prange(src.shape[0]):
        for k in range(src.shape[1]):
            dst[i, k] = src[i, k]


@njit(parallel=True)
def _sym_pre_fluid(pos, vel, rho, pos_pre, vel_pre, rho_pre, ace, drho, dt05):
    for i in prange(pos.shape[0]):
        for k in range(3):
            pos_pre[i, k] = pos[i, k]
            vel_pre[i, k] = vel[i, k]
            pos[i, k] = pos[i, k] + vel[i, k] * dt05
            vel[i, k] = vel[i, k] + ace[i, k] * dt05
        rho_pre[i] = rho[i]
        rho[i] = rho[i] + drho[i] * dt05


@njit(parallel=True)
def _sym_pre_bound(rho, rho_pre, drho, dt05, rho0):
    for i in prange(rho.shape[0]):
        rho_pre[i] = rho[i]
        rn = rho[i] + drho[i] * dt05
        rho[i] = rn if rn > rho0 else rho0


@njit(parallel=True)
def _sym_corr_fluid(pos, vel, rho, pos_pre, vel_pre, rho_pre, ace, drho, dt, dt05, two):
    """Symplectic corrector: rho from the exact exponential-like update of DualSPHysics,
    ``rho = rho_pre (2 - eps) / (2 + eps)`` with ``eps = -drho/rho dt``."""
    for i in prange(pos.shape[0]):
        eps = -drho[i] / rho[i] * dt
        rho[i] = rho_pre[i] * (two - eps) / (two + eps)
        for k in range(3):
            vn = vel_pre[i, k] + ace[i, k] * dt
            pos[i, k] = pos_pre[i, k] + (vel_pre[i, k] + vn) * dt05
            vel[i, k] = vn


@njit(parallel=True)
def _sym_corr_bound(rho, rho_pre, drho, dt, two, rho0):
    for i in prange(rho.shape[0]):
        eps = -drho[i] / rho[i] * dt
        rn = rho_pre[i] * (two - eps) / (two + eps)
        rho[i] = rn if rn > rho0 else rho0


class Integrator:
    """Base class: holds the system and the dt bookkeeping."""

    fluid_arrays: tuple = ()
    bound_arrays: tuple = ()
    interactions_per_step = 1

    def __init__(self, system):
        self.sys = system
        self.dt_next = system.dt_ini
        self.dt_min_hits = 0

    def clamp(self, dt):
        if self.sys.dt_fixed:
            return self.sys.dt_fixed
        if dt < self.sys.dt_min:
            self.dt_min_hits += 1
            return self.sys.dt_min
        return dt

    def step(self) -> float:
        raise NotImplementedError


@register(1, "verlet")
class Verlet(Integrator):
    """Verlet with an Euler step every ``VerletSteps`` steps (DualSPHysics ``StepAlgorithm=1``).

    ``v^{n+1} = v^{n-1} + 2 dt a^n``, ``x^{n+1} = x^n + dt v^n + dt^2/2 a^n``,
    ``rho^{n+1} = rho^{n-1} + 2 dt D^n``; every ``VerletSteps``-th step uses ``v^n`` and ``dt``
    instead (an Euler step), to damp the decoupling of the leapfrog sequences. The first step is
    an Euler step too (DualSPHysics starts with ``v^{-1} = v^0``, a first-order start).
    Measured second order, with and without the periodic Euler steps
    (``tests/unit/solver/test_integrators.py``).
    """

    fluid_arrays = ("vel_m1", "rho_m1")
    bound_arrays = ("rho_m1",)

    def __init__(self, system, verlet_steps=40):
        super().__init__(system)
        self.verlet_steps = max(int(verlet_steps), 1)
        self.count = self.verlet_steps - 1   # the first step is an Euler step

    def start(self):
        self.sys.verlet_start()

    def step(self):
        s = self.sys
        s.interact()
        dt = self.clamp(s.dt_variable())
        self.count += 1
        euler = self.count >= self.verlet_steps
        if euler:
            self.count = 0
        s.verlet_update(dt, dt if euler else dt * 2.0, euler)
        s.advance_bodies(dt, euler=euler)
        return dt


@register(2, "symplectic")
class Symplectic(Integrator):
    """Symplectic position Verlet (Leimkuhler, DualSPHysics ``StepAlgorithm=2``).

    Predictor: half step with the forces at ``n``; corrector: forces at ``n+1/2``,
    ``v^{n+1} = v^n + dt a^{n+1/2}``, ``x^{n+1} = x^n + dt (v^n + v^{n+1})/2``,
    ``rho^{n+1} = rho^n (2 - eps)/(2 + eps)``, ``eps = -dt D^{n+1/2}/rho^{n+1/2}``.
    The step uses the dt chosen at the end of the previous step, then sets the next one to
    ``min(dt_predictor, dt_corrector)``.
    """

    fluid_arrays = ("pos_pre", "vel_pre", "rho_pre")
    bound_arrays = ("rho_pre",)
    interactions_per_step = 2

    def start(self):
        pass

    def step(self):
        s = self.sys
        dt = self.clamp(self.dt_next)
        s.interact()
        dtp = s.dt_variable()
        s.symplectic_predict(dt)
        s.advance_bodies(0.5 * dt, predictor=True)
        s.interact()
        dtc = s.dt_variable()
        s.symplectic_correct(dt)
        s.advance_bodies(dt, predictor=False)
        self.dt_next = min(dtp, dtc)
        return dt


def names():
    return sorted(k for k in SCHEMES if isinstance(k, str))


def scheme_key(value) -> int:
    return SCHEMES[value].key if value in SCHEMES else int(value)

