"""DualSPHysics' 2-D dam break on an elastic plate, unmodified but coarsened to dp = 0.005 (the plate
two particles thick, 4,629 particles), at the start: the gate follows its mvfile CSV, the fixed walls
stay, the coupled scene runs sub-stepped and one-rate alike."""
import numpy as np
import pytest

from sphflex.runner import open_case, run

from ..conftest import CASES


@pytest.fixture(scope="module")
def gate_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("fsi_gate")
    case = open_case(f"{CASES}/dambreak_fsi2d.xml", dp=0.005)
    info = run(case, str(d / "run"), tmax=0.006, tout=0.003, vtk=False, echo=lambda s: None, substeps=0)
    return d / "run", case, info


def test_gate_follows_its_motion_file(gate_run):
    import h5py

    out, case, info = gate_run
    assert info["status"] == "finished" and info["excluded"] == {"pos": 0, "rho": 0}
    csv = np.loadtxt(f"{CASES}/DambreakGateTimeSeries.csv")
    with h5py.File(out / "hdf5" / "Part_0002.h5") as h:
        g = h["particles"]
        t = float(h.attrs["time"])
        pos, mk, ids = g["pos"][...], g["mk"][...], g["id"][...]
    X = case.particles.pos[ids]
    gate = mk == 12
    dz = np.interp(t, csv[:, 0], csv[:, 1]) - csv[0, 1]
    assert dz > 1e-3                                          # it really moved up
    np.testing.assert_allclose(pos[gate, 2] - X[gate, 2], dz, atol=1e-12)
    np.testing.assert_allclose(pos[gate, 0], X[gate, 0], atol=1e-12)
    walls = mk == 11
    np.testing.assert_array_equal(pos[walls], X[walls])
    assert info["structure_substeps"]["mean"] >= 3            # c_s = 113 m/s against c0 = 28 m/s


def test_one_rate_and_sub_stepped_agree_on_the_plate(gate_run, tmp_path):
    """Over the first steps the plate only sags under its weight: both schemes give the same."""
    out, case, info = gate_run
    from sphflex.post.fsi import fsi_report

    one = run(case, str(tmp_path / "one"), tmax=0.003, tout=0.003, vtk=False, echo=lambda s: None, substeps=1)
    assert one["steps"] > 3 * info["steps"] / 2 * 0.9       # one rate: the structure's dt for everyone
    a = fsi_report(str(out), 13)
    b = fsi_report(str(tmp_path / "one"), 13)
    assert a["series"]["time"][1] == pytest.approx(b["series"]["time"][1], abs=2e-5)     # steps may overshoot tout
    assert a["series"]["uz"][1] == pytest.approx(b["series"]["uz"][1], rel=0.05, abs=1e-9)
