"""Every kernel of the CUDA backend compiles to PTX for sm_80 and sm_90: the backend state's own
motion kernels here; and the registry below holds every kernel module, so a module without a PTX
test cannot be added unnoticed."""
import importlib
import pkgutil

import pytest

pytest.importorskip("numba_cuda")

import sphflex.cuda  # noqa: E402
from sphflex.cuda import _cuda, state  # noqa: E402

#: the kernel modules of sphflex.cuda and the PTX test that compiles their ptx_cases()
TESTED = {"cells": "test_cells_ptx.py", "update": "test_cells_ptx.py", "fluid": "test_fluid_ptx.py",
          "structure": "test_structure_ptx.py", "state": "test_state_ptx.py"}


def test_every_kernel_module_has_a_ptx_test():
    import os

    here = os.path.dirname(__file__)
    mods = [m.name for m in pkgutil.iter_modules(sphflex.cuda.__path__) if not m.name.startswith("_")]
    for name in mods:
        mod = importlib.import_module(f"sphflex.cuda.{name}")
        if hasattr(mod, "ptx_cases"):
            assert name in TESTED, f"sphflex.cuda.{name} has kernels but no PTX test listed here"
            assert os.path.exists(os.path.join(here, TESTED[name])), TESTED[name]
            src = open(os.path.join(here, TESTED[name])).read()
            assert name in src


@pytest.mark.parametrize("cc", [(8, 0), (9, 0)], ids=["sm80", "sm90"])
@pytest.mark.parametrize("name,pyfunc,argtypes", list(state.ptx_cases()), ids=[c[0] for c in state.ptx_cases()])
def test_ptx(name, pyfunc, argtypes, cc):
    """(The poses are applied in float64 in every precision, as the CPU backend applies them.)"""
    ptx = _cuda.compile_ptx(pyfunc, argtypes, cc=cc)
    assert ".entry" in ptx and f".target sm_{cc[0]}{cc[1]}" in ptx
