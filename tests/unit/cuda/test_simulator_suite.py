"""Runs tests/cuda_sim (the CUDA kernels in numba's simulator against the CPU backend) in a
process of its own: the simulator must be on before numba.cuda is first imported, and a quick-
tier process compiles real PTX. Both parts are in the ``cudasim`` tier (``pytest -q -m
cudasim``): the kernel-level files here (about 6 min on one core), the whole small cases in
tests/validation/cuda_simulator (about 18 min). They were in the quick tier and pushed it past
its 10 minutes (CI, 2026-12-25: 1,430 s). ``.ci/run`` runs tests/cuda_sim directly under
``NUMBA_ENABLE_CUDASIM=1`` instead, in one process."""
import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT


def _suite(marker):
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1")
    res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", marker,
                          "tests/cuda_sim"], cwd=ROOT, env=env, capture_output=True, text=True)
    tail = "\n".join((res.stdout + res.stderr).splitlines()[-40:])
    assert res.returncode == 0, tail
    assert " passed" in res.stdout, tail
    return res.stdout


@pytest.mark.cudasim
def test_cuda_kernels_in_the_simulator():
    _suite("not validation")
