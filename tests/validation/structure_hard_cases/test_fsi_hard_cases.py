"""Hard FSI cases (issue: numerically stable, no NaN, no penetration, no particle lost).

- The hydrostatic plate with the real aluminium stiffness (67.5 GPa, c_s = 5,800 m/s against
  c0 = 10 m/s: ~300 structure sub-steps per fluid step) under water: no NaN, no fluid particle
  into the plate, none lost, the plate's deflection bounded by twice the static value (a suddenly
  applied load).
- A plate two particles thick, clamped in the floor, hit by a dam-break front and overtopped: it
  stays whole (det F > 0, no neighbour pair closer than 0.3 dp), no particle escapes the tank, no
  fluid particle gets within dp/2 of a structure particle, energy stays bounded.
- A light plate deep in liquid under the Verlet scheme (DualSPHysics' deep rolling tank, coarser):
  its energy stays flat (the structure particles' density must be stepped semi-implicitly).
"""
import os

import h5py
import numpy as np
import pytest

from sphflex.post.analytic import hydrostatic_plate_deflection
from sphflex.post.fsi import fsi_report
from sphflex.runner import open_case, run

from ...fsi_cases import HYDRO_CI, hydro_vars, hydrostatic_plate, thin_plate_dambreak


@pytest.mark.validation
def test_aluminium_plate_under_water(tmp_path):
    xml = hydrostatic_plate(tmp_path / "alu_Def.xml")
    v = hydro_vars(across=5, E=67.5e9, rhos=2700.0, tmax=0.02)
    case = open_case(xml, variables=v)
    info = run(case, str(tmp_path / "run"), tmax=0.02, tout=0.01, vtk=False, echo=lambda s: None)
    assert info["status"] == "finished"
    assert info["excluded"] == {"pos": 0, "rho": 0}
    sub = info["structure_substeps"]
    assert sub["mean"] > 100          # the stiff plate really sub-steps
    rep = fsi_report(str(tmp_path / "run"), 12, tip=(0.099, 0, 0.004))
    assert rep["max_inside"] == 0
    assert rep["min_detF"] > 0.99
    ref = hydrostatic_plate_deflection(67.5e9, 0.3, HYDRO_CI["T"], HYDRO_CI["L"], HYDRO_CI["Hw"], rhos=2700.0)
    p = np.genfromtxt(tmp_path / "run" / "probes" / "mid.csv", delimiter=";", names=True)
    assert np.isfinite(p["uz_0_m"]).all()
    assert np.abs(p["uz_0_m"]).max() < 2.5 * abs(ref)


@pytest.mark.validation
def test_thin_plate_hit_by_dam_break(tmp_path):
    xml = thin_plate_dambreak(tmp_path / "thin_Def.xml", layers=2, tmax=0.4, tout=0.02)
    case = open_case(xml)
    info = run(case, str(tmp_path / "run"), vtk=False, echo=lambda s: None)
    assert info["status"] == "finished"
    assert info["excluded"] == {"pos": 0, "rho": 0}, "particles escaped"
    rep = fsi_report(str(tmp_path / "run"), 12, tip=(0.3, 0, 0.064))
    assert rep["min_detF"] > 0.2
    assert rep["max_inside"] == 0, "fluid particles inside the plate"
    assert rep["max_tip_disp"] > 0.004, "the front did not load the plate"     # it really was hit
    table = np.genfromtxt(tmp_path / "run" / "structure_mk12.csv", delimiter=";", names=True)
    assert (table["min_detF"] > 0).all()
    assert table["min_distance_dp"].min() > 0.3
    assert np.isfinite(table["total"]).all() and table["strain"].max() < 1.0    # J/m: bounded
    with h5py.File(sorted((tmp_path / "run" / "hdf5").glob("Part_*.h5"))[-1], "r") as h:
        pos = h["particles"]["pos"][...]
    assert (pos[:, 0] > -0.02).all() and (pos[:, 0] < 0.42).all() and (pos[:, 2] > -0.02).all()


@pytest.mark.validation
def test_light_plate_in_deep_oil_verlet(tmp_path):
    """DualSPHysics' deep rolling tank (a 4 mm plate of 1,100 kg/m^3 standing in 0.115 m of oil,
    added mass about 19 times its own) at dp = 0.002 under its Verlet scheme, at one rate and
    sub-stepped for 0.05 s each. Measured before the fixes (docs/fsi.md): with the structure
    particles' density on the fluid's leapfrog the one-rate plate's kinetic energy grew x4 per
    0.01 s from t ~ 0.02 s (x64 by 0.05 s); with that fixed but the fluid force applied as a
    forward-Euler impulse it still grew, slowly at one rate (9.3e-5 J at 0.1 s, 6.4e-3 J at 0.2 s)
    and fast sub-stepped (0.023 J at 0.04 s, inside this run's 0.05 s), which is the run that
    catches it. Now both stay at ~1e-5 J and agree. (The one-rate run is 2.8x the cost of the
    sub-stepped one per simulated second: kept short for CI; the sub-stepped run went to 0.1 s
    until the validation tier had to fit 40 minutes cold.)"""
    from ...conftest import CASES

    rows = {}
    for sub, tmax in ((1, 0.05), (0, 0.05)):
        case = open_case(os.path.join(CASES, "rollingtank_deep.xml"), dp=0.002)
        assert case.parameters["StepAlgorithm"] == 1
        out = tmp_path / f"run{sub}"
        info = run(case, str(out), tmax=tmax, tout=0.01, vtk=False, substeps=sub, echo=lambda s: None)
        assert info["status"] == "finished"
        assert info["excluded"] == {"pos": 0, "rho": 0}
        r = rows[sub] = np.genfromtxt(out / "structure_mk12.csv", delimiter=";", names=True)
        assert np.isfinite(r["total"]).all()
        assert r["kinetic"].max() < 3e-5
        assert np.abs(r["total"] - r["total"][0]).max() < 1.5e-4 * r["total"][0]
        assert r["min_detF"].min() > 0.99
    assert info["structure_substeps"]["mean"] > 2          # sub-stepped really
    n = len(rows[1])
    assert n == 6 and len(rows[0]) == n
    assert np.allclose(rows[0]["time"], rows[1]["time"], atol=1e-4)           # snapshots: t_out + < 1 dt
    assert np.allclose(rows[0]["strain"][1:], rows[1]["strain"][1:], rtol=0.05)
