"""The CUDA backend's whole small cases in numba's simulator against the CPU backend (the
validation-marked part of tests/cuda_sim: test_backend.py, test_runner.py and the wider flag
matrix of test_fluid.py), in a process of its own. It sits in tests/validation so that it runs
after the fluid-loop operator matrix of tests/unit/solver, whose CPU kernels it reuses from the
numba cache."""
import pytest

from tests.unit.cuda.test_simulator_suite import _suite

pytest.importorskip("numba_cuda")


@pytest.mark.validation
def test_cuda_whole_cases_in_the_simulator():
    out = _suite("validation")
    assert " passed" in out
