"""Whether the CUDA tests of this folder run: they need the [gpu] extra (numba-cuda)."""
import importlib.util

import pytest


def test_gpu_extra_installed():
    if not importlib.util.find_spec("numba_cuda"):
        pytest.skip('numba-cuda is not installed: pip install ".[test,gpu]" to compile and simulate the CUDA kernels')
    from sphflex.cuda import _cuda

    assert _cuda.compile_ptx   # the infrastructure imports
