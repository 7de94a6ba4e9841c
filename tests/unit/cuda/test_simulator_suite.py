"""Runs tests/cuda_sim (the CUDA kernels in numba's simulator against the CPU backend) in a
process of its own: the simulator must be on before numba.cuda is first imported, and this
process compiles real PTX. The kernel-level files run in the quick tier; the whole small cases
(tests/cuda_sim/test_backend.py, test_runner.py: minutes in the simulator) in the validation tier
(tests/validation/cuda_simulator)."""
import os
import subprocess
import sys

from tests.conftest import ROOT


def _suite(marker):
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1")
    res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", marker,
                          "tests/cuda_sim"], cwd=ROOT, env=env, capture_output=True, text=True)
    tail = "\n".join((res.stdout + res.stderr).splitlines()[-40:])
    assert res.returncode == 0, tail
    assert " passed" in res.stdout, tail
    return res.stdout


def test_cuda_kernels_in_the_simulator():
    _suite("not validation")
