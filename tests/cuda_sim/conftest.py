"""The CUDA tier: kernels of sphflex.cuda and small whole cases run by numba's simulator (or a real
GPU with SPHFLEX_CUDA_DEVICE_TESTS=1) and compared with the CPU backend. Collected only then
(see tests/conftest.py)."""
import os

import pytest

if not (os.environ.get("NUMBA_ENABLE_CUDASIM", "0") not in ("", "0")
        or os.environ.get("SPHFLEX_CUDA_DEVICE_TESTS", "0") not in ("", "0")):   # pragma: no cover
    pytest.skip("neither the CUDA simulator nor a device run is on", allow_module_level=True)
