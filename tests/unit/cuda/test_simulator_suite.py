"""Runs tests/cuda_sim (the CUDA kernels in numba's simulator against the CPU backend) in a
process of its own: the simulator must be on before numba.cuda is first imported, and this
process compiles real PTX."""
import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT

pytest.importorskip("numba.cuda")


def test_cuda_simulator_suite():
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1")
    res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/cuda_sim"],
                         cwd=ROOT, env=env, capture_output=True, text=True)
    tail = "\n".join((res.stdout + res.stderr).splitlines()[-40:])
    assert res.returncode == 0, tail
    assert " passed" in res.stdout, tail
