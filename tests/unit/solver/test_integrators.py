"""Time integrators reach their order of accuracy on a harmonic oscillator, x'' = -w^2 x."""
import math

import numpy as np
import pytest

from sphflex.solver.cpu_state import GroupUpdates
from sphflex.solver.integrators import SCHEMES, make_integrator, names
from sphflex.solver.state import Group

W = 2.0 * math.pi


class Oscillator(GroupUpdates):
    """A system of independent oscillators in the integrators' protocol (fixed dt), updated by
    the CPU backend's update loops."""

    def __init__(self, dt, n=3):
        self.fluid = Group("fluid", n, np.float64)
        f = self.fluid
        f.add("pos", (3,), values=np.tile([1.0, 0.5, -0.25], (n, 1)) * np.arange(1, n + 1)[:, None])
        f.add("vel", (3,))
        f.add("rho", fill=1000.0)
        f.add("ace", (3,))
        f.add("drho")
        self.dt_ini = dt
        self.dt_min = 0.0
        self.dt_fixed = dt
        self.rho0 = 1000.0
        self.calls = 0

    def _bound_sets(self):
        return []

    def advance_bodies(self, dt, predictor=None, euler=True):
        pass

    def interact(self):
        self.calls += 1
        self.fluid.ace[:] = -W * W * self.fluid.pos
        self.fluid.drho[:] = 0.0

    def dt_variable(self):
        return self.dt_fixed


def error(scheme, dt, tend=0.7, **kw):
    sys = Oscillator(dt)
    x0 = sys.fluid.pos.copy()
    integ = make_integrator(scheme, sys, **kw)
    for name in integ.fluid_arrays:
        sys.fluid.add(name, (3,) if name.startswith(("pos", "vel")) else ())
    integ.start()
    t = 0.0
    for _ in range(int(round(tend / dt))):
        t += integ.step()
    exact_x = x0 * math.cos(W * t)
    exact_v = -x0 * W * math.sin(W * t)
    err = max(np.abs(sys.fluid.pos - exact_x).max(), np.abs(sys.fluid.vel - exact_v).max() / W)
    return err, sys.calls


def order(scheme, **kw):
    dts = [2e-3, 1e-3, 5e-4]
    errs = [error(scheme, dt, **kw)[0] for dt in dts]
    return np.polyfit(np.log(dts), np.log(errs), 1)[0], errs


def test_registry():
    assert set(names()) == {"verlet", "symplectic"}
    assert SCHEMES[1] is SCHEMES["verlet"] and SCHEMES[2] is SCHEMES["symplectic"]
    with pytest.raises(ValueError):
        make_integrator(3, Oscillator(1e-3))


def test_symplectic_second_order():
    p, errs = order("symplectic")
    assert 1.9 < p < 2.1, (p, errs)
    assert error("symplectic", 1e-3)[1] == 2 * 700       # two force evaluations per step


def test_verlet_second_order_between_euler_steps():
    p, errs = order("verlet", verlet_steps=10 ** 9)
    assert 1.9 < p < 2.1, (p, errs)


def test_verlet_with_euler_steps_stays_second_order():
    p, errs = order("verlet", verlet_steps=40)
    assert 1.8 < p < 2.2, (p, errs)
