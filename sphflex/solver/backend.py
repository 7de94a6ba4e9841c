"""Backends, chosen once: ``get_backend("auto" | "cpu" | "cuda")``.

Precedence: the ``--backend`` flag, then the ``SPHFLEX_BACKEND`` environment variable, then
``auto``: the GPU when a CUDA device is present (numba-cuda installed: ``pip install
".[gpu]"``), else the CPU. The resolved name is logged and stored in ``run.json``. The driver
(:mod:`sphflex.solver.driver`) never asks which backend it runs on; a backend builds the state
of :mod:`sphflex.solver.protocol` for it.
"""
from __future__ import annotations

import os

from ..errors import SphflexError


class BackendUnavailable(SphflexError):
    pass


class CPUBackend:
    name = "cpu"

    def simulation(self, case, precision="float64", threads=None):
        from .simulation import Simulation

        return Simulation(case, precision=precision, threads=threads)


class CUDABackend:
    name = "cuda"

    def simulation(self, case, precision="float64", threads=None):
        from ..cuda.state import CUDAState
        from .driver import Driver
        from .scene import Scene

        return Driver(case, CUDAState(case, Scene.from_case(case), precision=precision))


BACKENDS = {"cpu": CPUBackend, "cuda": CUDABackend}


def cuda_device() -> bool:
    """A real CUDA device is present (numba-cuda installed, a driver, a GPU)."""
    if os.environ.get("NUMBA_ENABLE_CUDASIM", "0") not in ("", "0"):
        return False
    try:
        from numba import cuda

        return bool(cuda.is_available())
    except Exception:
        return False


def get_backend(choice=None):
    choice = (choice or os.environ.get("SPHFLEX_BACKEND") or "auto").lower()
    if choice == "auto":
        choice = "cuda" if cuda_device() else "cpu"
    if choice not in BACKENDS:
        raise BackendUnavailable(f"unknown backend {choice!r} (accepted: auto, cpu, cuda)")
    if choice == "cuda" and not (cuda_device() or os.environ.get("NUMBA_ENABLE_CUDASIM", "0") not in ("", "0")):
        raise BackendUnavailable("--backend cuda: no CUDA device found (it needs an NVIDIA GPU with its driver and "
                                 "the [gpu] extra: pip install \".[gpu]\"; NUMBA_ENABLE_CUDASIM=1 runs numba's "
                                 "simulator instead, slowly); use --backend cpu or auto")
    return BACKENDS[choice]()
