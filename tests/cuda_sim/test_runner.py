"""``sphflex run --backend cuda`` end to end (in the simulator, or on a device): the run writes its
outputs, run.json records the backend, the particles equal the CPU run's, and a run resumed
from its checkpoint takes the same steps bit for bit."""
import json
import os

import numpy as np
import pytest

from sphflex.runner import open_case, run

from ..conftest import CASES
from ..unit.io.test_resume import last_part, same_run

#: whole cases in the simulator take minutes: the validation tier
pytestmark = pytest.mark.validation

QUIET = {"vtk": False, "echo": lambda s: None}


def _case():
    case = open_case(os.path.join(CASES, "dambreak2d.xml"), dp=0.1)
    case.parameters["DtFixed"] = 2e-4
    return case


def test_cuda_run_matches_the_cpu_run(tmp_path):
    cpu, gpu = str(tmp_path / "cpu"), str(tmp_path / "gpu")
    run(_case(), cpu, tmax=0.0008, tout=0.0004, backend="cpu", threads=1, **QUIET)
    info = run(_case(), gpu, tmax=0.0008, tout=0.0004, backend="cuda", **QUIET)
    assert info["status"] == "finished" and info["backend"] == "cuda"
    assert json.load(open(os.path.join(gpu, "run.json")))["backend"] == "cuda"
    na, a, aa = last_part(cpu)
    nb, b, ab = last_part(gpu)
    assert na == nb and aa["step"] == ab["step"] == 4
    np.testing.assert_array_equal(a["id"], b["id"])
    for k in ("pos", "vel", "rho"):
        assert np.abs(a[k] - b[k]).max() <= 1e-12 * max(np.abs(a[k]).max(), 1.0), k


def test_cuda_resume_is_bit_for_bit(tmp_path):
    whole, part = str(tmp_path / "whole"), str(tmp_path / "part")
    run(_case(), whole, tmax=0.0008, tout=0.0004, backend="cuda", **QUIET)
    run(_case(), part, tmax=0.0004, tout=0.0004, backend="cuda", **QUIET)
    info = run(_case(), part, tmax=0.0008, tout=0.0004, backend="cuda", resume=True, **QUIET)
    assert info["status"] == "finished"
    same_run(whole, part)
