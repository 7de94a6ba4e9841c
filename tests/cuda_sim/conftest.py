"""The CUDA simulator tier: kernels of sphflex.cuda run by numba's simulator and compared with
the CPU backend. Collected only under NUMBA_ENABLE_CUDASIM=1 (see tests/conftest.py)."""
import os

import pytest

if os.environ.get("NUMBA_ENABLE_CUDASIM", "0") in ("", "0"):   # pragma: no cover
    pytest.skip("the CUDA simulator is off", allow_module_level=True)
