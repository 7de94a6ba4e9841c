"""A CI-sized 3-D dam break on an elastic plate (issue: three dimensions).

``tests.fsi_cases.DAMBREAK_3D_CI``: the physics of DualSPHysics' CaseDambreak3D_FSI
(``cases/dambreak_fsi3d.xml``: Verlet, laminar+SPS, Molteni diffusion, the plate's material as
Saint Venant-Kirchhoff 3-D with hgfactor 0.1, the plate clamped by the floor it is drawn into) in a
narrow closed tank at dp = 0.004 (15,886 particles, the plate 3 particles thick), sub-stepped.
Measured: the front reaches the plate at ~0.085 s and bends it downstream by 2.85 mm at 0.10 s;
no particle lost, no fluid inside the plate, min det F 0.998.
"""
import numpy as np
import pytest

from sphflex.post.fsi import fsi_report
from sphflex.runner import open_case, run

from ...fsi_cases import dambreak_3d_ci


@pytest.mark.validation
def test_plate_bends_downstream_when_the_front_arrives(tmp_path):
    case = open_case(dambreak_3d_ci(tmp_path / "ci3d_Def.xml"))
    assert case.constants.dim == 3
    out = tmp_path / "run"
    info = run(case, str(out), vtk=False, echo=lambda s: None)
    assert info["status"] == "finished"
    assert info["excluded"] == {"pos": 0, "rho": 0}, "particles lost"
    rep = fsi_report(str(out), 13, tip=(0.14, 0.016, 0.04))
    assert rep["max_inside"] == 0, "fluid inside the plate"
    assert rep["min_detF"] > 0.5
    tip = np.genfromtxt(out / "probes" / "tip.csv", delimiter=";", names=True)
    t, ux = tip["time_s"], tip["ux_0_m"]
    assert np.abs(ux[t < 0.06]).max() < 2e-4                  # still before the front arrives
    assert ux.max() > 1e-3 and 0.07 < t[np.argmax(ux)] < 0.15  # then pushed downstream (+x)
    table = np.genfromtxt(out / "structure_mk13.csv", delimiter=";", names=True)
    assert np.isfinite(table["total"]).all() and table["min_distance_dp"].min() > 0.5
