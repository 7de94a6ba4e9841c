"""The CUDA backend's whole small cases in numba's simulator against the CPU backend (the
validation-marked part of tests/cuda_sim: test_backend.py, test_runner.py and the wider flag
matrix of test_fluid.py), in a process of its own.

A tier of its own (``pytest -q -m cudasim``, the third step of ``.ci/run``): the simulator runs
every GPU thread as a Python thread on one core, about 17 minutes for these cases, which put the
validation tier over its 40 minutes (measured 2026-12-20). ``.ci/run`` runs it after the
validation tier, whose CPU kernels it reuses from the numba cache."""
import pytest

from tests.unit.cuda.test_simulator_suite import _suite

pytest.importorskip("numba_cuda")


@pytest.mark.cudasim
def test_cuda_whole_cases_in_the_simulator():
    out = _suite("validation")
    assert " passed" in out
