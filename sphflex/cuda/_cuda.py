"""numba.cuda settings shared by every GPU kernel of sphflex.

* Kernels are built by *factories*: ``make_x(FLAG, ..., FT)`` returns a plain Python function
  whose model flags and compute type ``FT`` (``numba.float32`` or ``float64``) are closure
  constants; numba freezes them at compile time, so each combination compiles into its own
  kernel without the branches of the absent effects (as the CPU backend's literal arguments).
  :func:`kernel` turns such a function into a launchable ``cuda.jit`` kernel (cached per key),
  :func:`compile_ptx` into PTX for a given compute capability without a GPU.
* ``fastmath`` stays off: numba-cuda maps any fastmath request to LLVM's ``fast`` flags,
  which include ``nnan`` and would delete the NaN checks (the CPU backend's explicit flag set
  has no CUDA equivalent). Divisions and square roots are IEEE-rounded.
* Pair physics comes from :mod:`sphflex.solver.physics`, compiled here as device functions
  (:data:`phys`): the CPU loops and the CUDA kernels call the same source.
* Under ``NUMBA_ENABLE_CUDASIM=1`` the same kernels run in numba's CUDA simulator (the CI path).

Two rules for kernel code, both from how numba-cuda compiles and simulates it:

* thread indices, atomics and shared memory go through the *module global* ``cuda``
  (``from numba import cuda`` at the top of the kernel module): the simulator swaps that
  global for its fake module, not closure variables;
* device functions are *closure variables* bound to local names in the factory
  (``wfac = phys().wendland_fac``), never attributes looked up inside the kernel.
"""
from __future__ import annotations

import contextlib
import os
import types

#: threads per block of every particle kernel
THREADS = 128


def simulator() -> bool:
    return os.environ.get("NUMBA_ENABLE_CUDASIM", "0") not in ("", "0")


def cuda():
    """The ``numba.cuda`` module (imported on first use: the CPU backend never imports it)."""
    from numba import cuda as _c

    return _c


def available() -> bool:
    """A CUDA device (or the simulator) can run kernels."""
    try:
        return bool(cuda().is_available())
    except Exception:   # pragma: no cover - no driver, no toolkit
        return False


def blocks(n: int, threads: int = THREADS) -> int:
    return max(1, (int(n) + threads - 1) // threads)


_DEVICE = {}


def _numba_math():
    """``math`` with numba's typing of its functions: ``sqrt`` etc. keep the argument's float type."""
    import math

    import numpy as np

    shim = types.SimpleNamespace(**{n: getattr(math, n) for n in dir(math) if not n.startswith("_")})
    for name in ("sqrt", "exp", "log", "sin", "cos", "tan", "fabs", "floor", "ceil"):
        setattr(shim, name, getattr(np, {"fabs": "abs"}.get(name, name)))
    shim.isfinite = np.isfinite
    shim.isnan = np.isnan
    return shim


def device(fn):
    """``fn`` (a scalar physics function) as a CUDA device function, compiled once per function.

    In the simulator the function runs as Python, where ``math.sqrt`` returns a Python float that
    NumPy 2 (NEP 50) demotes to float32 beside a float32 constant (``F1 / math.sqrt(x)`` would be
    a float32 division in a float64 kernel); there ``fn`` runs with a ``math`` whose functions keep
    the argument's type, as numba types them."""
    key = (fn.__module__, fn.__qualname__)
    if key not in _DEVICE:
        if simulator() and "math" in fn.__globals__:
            fn = types.FunctionType(fn.__code__, dict(fn.__globals__, math=_numba_math()), fn.__name__,
                                    fn.__defaults__, fn.__closure__)
        _DEVICE[key] = cuda().jit(device=True)(fn)
    return _DEVICE[key]


class _Physics(types.SimpleNamespace):
    """The physics functions of :mod:`sphflex.solver.physics.cpu`, as CUDA device functions."""


def _physics():
    from ..solver.physics import density_diffusion, eos, kernels, sps, tlsph, viscosity

    names = dict(
        wendland_shape=kernels.wendland_shape, wendland_fac=kernels.wendland_fac, wendland_w=kernels.wendland_w,
        cubic_shape=kernels.cubic_shape, cubic_fac=kernels.cubic_fac, cubic_w=kernels.cubic_w,
        tait_pressure=eos.tait_pressure, visc_artificial_unit=viscosity.artificial_unit,
        visc_artificial=viscosity.artificial, visc_laminar=viscosity.laminar,
        ddt_molteni=density_diffusion.molteni, ddt_fourtakas_psi=density_diffusion.fourtakas_psi,
        ddt_fourtakas=density_diffusion.fourtakas, sps_tau=sps.sps_tau, svk_pk2=tlsph.svk_pk2, pk1=tlsph.pk1,
        strain_energy_density=tlsph.strain_energy_density, hourglass_factor=tlsph.hourglass_factor,
        von_mises=tlsph.von_mises)
    return _Physics(**{k: device(v) for k, v in names.items()})


_PHYS = None


def phys():
    """Namespace of the physics device functions (built on first use)."""
    global _PHYS
    if _PHYS is None:
        _PHYS = _physics()
    return _PHYS


_KERNELS = {}


def kernel(factory, *key):
    """The launchable kernel ``cuda.jit(factory(*key))``, built once per ``(factory, key)``."""
    k = (factory.__module__, factory.__qualname__) + key
    if k not in _KERNELS:
        _KERNELS[k] = cuda().jit(factory(*key))
    return _KERNELS[k]


@contextlib.contextmanager
def target_cc(cc):
    """Compile device functions for compute capability ``cc`` without a GPU: numba-cuda asks the
    current device for its capability when it compiles a device function called by a kernel."""
    import numba.cuda.dispatcher as disp

    class _Device:
        compute_capability = tuple(cc)

    old = disp.get_current_device
    disp.get_current_device = lambda: _Device()
    try:
        yield
    finally:
        disp.get_current_device = old


def compile_ptx(pyfunc, argtypes, cc=(8, 0)):
    """PTX of the kernel ``pyfunc`` (a factory's function) for the argument types ``argtypes``
    and compute capability ``cc``; works on a machine without a GPU."""
    with target_cc(cc):
        ptx, _ = cuda().compile_ptx(pyfunc, tuple(argtypes), cc=tuple(cc))
    return ptx


def numba_type(dtype):
    """``numba.float32`` / ``numba.float64`` for a numpy dtype."""
    import numba
    import numpy as np

    return numba.float32 if np.dtype(dtype) == np.float32 else numba.float64
