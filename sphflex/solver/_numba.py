"""numba settings shared by every compiled loop of the CPU backend.

* ``FASTMATH``: the explicit flag set that vectorises (``reassoc``) without ``nnan``/``ninf``,
  so NaN checks keep working (plain ``fastmath=True`` would delete them);
* ``error_model='numpy'``: no zero-division checks in float divisions (they block SIMD);
* ``cache=True``: a second process loads the compiled code instead of compiling it;
* the OpenMP threading layer: its loop start costs microseconds, TBB's hundreds here;
* OpenMP threads that wait passively (``OMP_WAIT_POLICY=PASSIVE``) unless the user chose a
  policy: threads that spin at every barrier collapse as soon as another process wants a core
  (measured with ``benchmarks/threads_busy.py``, table in docs/performance.md).
"""
from __future__ import annotations

import os

import numba

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}

#: the wait policy sphflex sets when the environment names none; libgomp reads it when numba
#: first starts its thread pool, so it must be set before the first parallel loop runs
DEFAULT_WAIT_POLICY = "PASSIVE"
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ["OMP_WAIT_POLICY"] = DEFAULT_WAIT_POLICY

if "NUMBA_THREADING_LAYER" not in os.environ:
    try:
        numba.config.THREADING_LAYER = "omp"
    except Exception:  # pragma: no cover - keep numba's default
        pass


def njit(**kw):
    """``numba.njit`` with the project defaults (override any of them with keywords)."""
    opts = {"cache": True, "fastmath": set(FASTMATH), "error_model": "numpy", "nogil": True}
    opts.update(kw)
    return numba.njit(**opts)


def device(fn):
    """Compile a scalar physics function for the CPU (inlined into the loops that call it)."""
    return njit(inline="always")(fn)


def threading_layer() -> str:
    try:
        return numba.threading_layer()
    except ValueError:
        return str(numba.config.THREADING_LAYER)


def wait_policy() -> str:
    """The OpenMP wait policy in force (the user's ``OMP_WAIT_POLICY`` or sphflex's default)."""
    return os.environ.get("OMP_WAIT_POLICY", DEFAULT_WAIT_POLICY).upper()


def set_threads(n: int | None):
    if n:
        numba.set_num_threads(min(int(n), numba.config.NUMBA_NUM_THREADS))
    return numba.get_num_threads()


class LiteralCall:
    """Call a dispatcher whose first ``nlit`` arguments are ``numba.literally`` model flags.

    The specialisation for the flag values and argument types is compiled (or loaded from the
    on-disk cache) once through ``dispatcher.compile`` with an explicit literal signature; later
    calls jump straight to its entry point. Calling the dispatcher itself would re-type the
    function on every call (milliseconds), since its non-literal signature never compiles.
    """

    def __init__(self, dispatcher, nlit: int):
        self.disp = dispatcher
        self.nlit = nlit
        self.entry = None
        self.key = None

    def __call__(self, *args):
        flags = args[: self.nlit]
        if self.entry is None or flags != self.key:
            from numba.core import types

            sig = tuple(types.literal(v) for v in flags) + tuple(numba.typeof(a) for a in args[self.nlit:])
            self.entry = self.disp.compile(sig)
            self.key = flags
        return self.entry(*args)
