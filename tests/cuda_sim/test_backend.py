"""Whole small cases on both backends, step for step with a fixed dt: the CUDA backend (in the
simulator, or on a device) gives the CPU backend's particles, to 1e-12 relative in float64 and
to float32 rounding in float32 (issue 19's acceptance list: a 2-D and a 3-D dam break, CSM3 at 2
across, a coupled plate, a moving boundary)."""
import os


import numpy as np
import pytest

from sphflex import load_case
from sphflex.cuda.state import CUDAState
from sphflex.solver.driver import Driver
from sphflex.solver.scene import Scene
from sphflex.solver.simulation import Simulation

from ..conftest import CASES, make_case
from ..fsi_cases import hydro_vars, hydrostatic_plate

#: whole cases in the simulator take minutes: the validation tier
pytestmark = pytest.mark.validation

DAMBREAK3D = """
    <setmkfluid mk="0" />
    <drawbox>
        <boxfill>solid</boxfill>
        <point x="0.05" y="0.05" z="0.05" />
        <size x="0.2" y="0.15" z="0.2" />
    </drawbox>
    <setmkbound mk="0" />
    <drawbox>
        <boxfill>bottom | left | right | front | back</boxfill>
        <point x="0" y="0" z="0" />
        <size x="0.6" y="0.25" z="0.4" />
    </drawbox>
"""


def _cuda_driver(case, precision):
    return Driver(case, CUDAState(case, Scene.from_case(case), precision=precision))


def _fixed_dt(case, dt):
    case.parameters["DtFixed"] = dt
    return case


def _kick(case, amp):
    """Give the structure particles a bending velocity ``amp * s^2`` (``s`` their distance along
    the body, 0 to 1): a body released from rest moves at ~g t, so its velocity after a few steps
    is far below the resolution of its stress (one rounding of F, 1e-16, is E 1e-16 of stress),
    and the two backends' velocities differ by ~1e-10 of that tiny speed (different but equally
    rounded F: fused multiply-adds on the CPU, none in the simulator). Moving at a speed of its
    own, the body's velocities are compared at the resolution that matters."""
    from sphflex.cases.model import TYPE_STRUCTURE

    ps = case.particles
    st = ps.type == TYPE_STRUCTURE
    x = ps.pos[st, 0]
    s = (x - x.min()) / max(np.ptp(x), 1e-300)
    ps.vel[st, 2] += amp * s * s
    return case


def _compare(case, steps, precision, rtol):
    cpu = Simulation(case, precision=precision, threads=1)
    gpu = _cuda_driver(case, precision)
    for _ in range(steps):
        cpu.step() if cpu.backend.nfluid else cpu.advance(1e9, max_steps=1)
        gpu.step() if gpu.backend.nfluid else gpu.advance(1e9, max_steps=1)
    assert cpu.nstep == gpu.nstep and cpu.time == pytest.approx(gpu.time, rel=1e-12)
    a, b = cpu.snapshot(), gpu.snapshot()
    np.testing.assert_array_equal(a["id"], b["id"])
    worst = {}
    for k in ("pos", "vel", "rho") + (("disp", "detF") if "disp" in a else ()):
        scale = max(np.abs(a[k]).max(), 1e-300)
        if k == "pos":      # positions: relative to the extent of the particles
            scale = max(np.ptp(a[k], axis=0).max(), 1e-300)
        err = np.abs(a[k] - b[k]).max() / scale
        worst[k] = err
        assert err <= rtol, (k, err, worst)
    return worst


@pytest.fixture(scope="module")
def dambreak2d():
    return lambda: _fixed_dt(load_case(os.path.join(CASES, "dambreak2d.xml"), dp=0.1), 2e-4)


@pytest.mark.parametrize("precision,rtol", [("float64", 1e-12), ("float32", 2e-5)])
def test_dambreak_2d(dambreak2d, precision, rtol):
    _compare(dambreak2d(), 2, precision, rtol)


def test_dambreak_3d(tmp_path):
    path = make_case(tmp_path, DAMBREAK3D, dp=0.05, pmin=(-0.1, -0.1, -0.1), pmax=(0.7, 0.35, 0.5))
    case = _fixed_dt(load_case(path), 2e-4)
    assert case.dim == 3 and case.np < 800
    _compare(case, 2, "float64", 1e-12)


def test_csm3_two_across():
    case = _kick(_fixed_dt(load_case(os.path.join(CASES, "csm3.xml"), dp=0.01), 2e-5), 0.05)
    _compare(case, 3, "float64", 1e-12)


def test_coupled_plate(tmp_path):
    xml = hydrostatic_plate(tmp_path / "h_Def.xml")
    case = _kick(_fixed_dt(load_case(xml, variables=hydro_vars(across=2)), 1e-5), 0.05)
    _compare(case, 2, "float64", 1e-12)


def test_moving_boundary():
    case = _fixed_dt(load_case(os.path.join(CASES, "rollingtank_hanging.xml"), dp=0.008), 1e-5)
    _compare(case, 2, "float64", 1e-12)
