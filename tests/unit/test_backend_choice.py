"""Choosing a backend: auto takes the CPU here (no GPU), --backend cuda without a device and
--precision mixed on the CPU stop with one message, no traceback."""
import os

import pytest

from sphflex.solver.backend import get_backend

from ..conftest import CASES, one_line_error, sphflex


def test_auto_is_the_cpu_without_a_device(monkeypatch):
    monkeypatch.delenv("SPHFLEX_BACKEND", raising=False)
    monkeypatch.setenv("NUMBA_ENABLE_CUDASIM", "0")
    assert get_backend("auto").name == "cpu"
    assert get_backend(None).name == "cpu"


def test_cuda_without_a_device_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_ENABLE_CUDASIM", "0")
    from sphflex.solver.backend import cuda_device

    if cuda_device():
        pytest.skip("this machine has a CUDA device")
    res = sphflex("run", os.path.join(CASES, "dambreak2d.xml"), "--dp", 0.1, "--backend", "cuda",
                  "--out", tmp_path / "o", "--tmax", 0.001)
    line = one_line_error(res)
    assert "no CUDA device" in line and "--backend cpu" in line


def test_mixed_precision_is_a_gpu_mode(tmp_path):
    res = sphflex("run", os.path.join(CASES, "dambreak2d.xml"), "--dp", 0.1, "--backend", "cpu",
                  "--precision", "mixed", "--out", tmp_path / "o", "--tmax", 0.001)
    line = one_line_error(res)
    assert "mixed" in line and "GPU" in line
