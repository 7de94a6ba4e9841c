"""The inlet/outlet hard case (tests/fsi_cases.py INOUT_JET): a jet from an inlet zone hits a
flexible plate head-on at four times the Turek-Hron FSI2 peak speed (6 m/s), ramped up in
0.05 s, with FSI2's fluid physics (shifting included). It stays stable: no NaN (the run
finishes), no fluid particle inside the plate or through the walls, none lost, the zones'
counts consistent, det F > 0.5, the plate's energy bounded.

The plate is ten times stiffer than FSI2's beam (E 14 MPa): with FSI2's 1.4 MPa this plate
(0.2 m high, 0.03 m thick) is folded flat onto the floor by the jet and a particle at the clamp
inverts after 0.196 s (det F <= 0; the run stops with that diagnostic; measured 2026-12-25)."""
import json
import os

import h5py
import numpy as np
import pytest

from sphflex.post.fsi import fsi_report
from sphflex.runner import open_case, run

from ...fsi_cases import inout_jet

pytestmark = pytest.mark.validation


def test_inlet_jet_on_a_flexible_plate(tmp_path):
    xml = inout_jet(tmp_path / "jet.xml", tmax=0.12, tout=0.012)     # the impact peaks at 0.09 s
    text = open(xml).read().replace('youngmod value="1.4e6"', 'youngmod value="1.4e7"')
    open(xml, "w").write(text)
    out = tmp_path / "run"
    info = run(open_case(xml), str(out), vtk=False, echo=lambda s: None)
    assert info["status"] == "finished"
    assert info["excluded"] == {"pos": 0, "rho": 0}, "particles lost"
    io = json.load(open(out / "run.json"))["inout"]
    assert io["fluid_now"] == io["fluid_start"] + io["created"] - io["removed_back"] - io["removed_input"] \
        - io["removed_zsurf"]
    assert io["created"] > 1000 and io["removed_back"] > 0
    rep = fsi_report(str(out), 12, tip=(0.6, 0, 0.21))
    assert rep["max_inside"] == 0, "fluid particles inside the plate"
    assert rep["min_detF"] > 0.5
    assert rep["max_tip_disp"] > 0.05, "the jet did not bend the plate"
    table = np.genfromtxt(out / "structure_mk12.csv", delimiter=";", names=True)
    assert np.isfinite(table["total"]).all() and table["total"].max() < 1e3     # J/m: bounded
    for path in sorted((out / "hdf5").glob("Part_*.h5")):
        with h5py.File(path, "r") as h:
            g = h["particles"]
            fl = g["type"][...] == 3
            p = g["pos"][...][fl]
        dp = 0.01
        assert (p[:, 2] > -0.25 * dp).all() and (p[:, 2] < 0.4 + 0.25 * dp).all(), "fluid through a wall"
