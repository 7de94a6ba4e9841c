"""``Simulation(case)``: a case ready to run on the CPU backend (the driver over a
:class:`~sphflex.solver.cpu_state.CPUState`). The time loop lives in
:mod:`sphflex.solver.driver`, the operations in the backends (:mod:`sphflex.solver.protocol`)."""
from __future__ import annotations

from .driver import BLOWUP_MACH, Driver  # noqa: F401  (BLOWUP_MACH: part of this module's interface)
from .scene import Scene


def Simulation(case, precision="float64", threads=None, reach=1):   # noqa: N802 (a factory named as the class it was)
    """The driver of ``case`` on the numba CPU backend."""
    from .cpu_state import CPUState

    return Driver(case, CPUState(case, Scene.from_case(case), precision=precision, threads=threads, reach=reach))
