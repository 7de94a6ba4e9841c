"""Plane strain against 3-D: Turek & Hron CSM3 extruded in y (``cases/csm3_3d.xml``) at 4 across.

The 2-D case (``cases/csm3.xml``, plane strain, constitmodel 1) bends a strip of infinite width:
its modulus in bending is ``E / (1 - nu^2)``. The 3-D beam of square section with free side
faces (constitmodel 3) bends with ``E``: for small deflections its displacements are
``1 / (1 - nu^2) = 1.190`` times larger and its period ``1 / sqrt(1 - nu^2) = 1.091`` times longer
(nu = 0.4). Plane stress (constitmodel 2) is the 2-D model of that beam: the 3-D result should
match it. Compared on the first swing (released from rest, the tip's lowest point and its time):
measured 3-D / plane strain 1.198 and 1.098, 3-D / plane stress 1.023 and 1.010 (the 3-D kernel's
larger h/dp makes the beam a little softer, docs/structures.md "3-D").
"""
import os

import numpy as np
import pytest

from sphflex.runner import open_case, run

from ...conftest import CASES

PROBE = '<special><probes><probe name="A" dt="0.002"><point x="0.6" y="0" z="0.2" /></probe></probes>'
TMAX = 0.6


def first_trough(tmp_path, name, text):
    path = tmp_path / f"{name}_Def.xml"
    path.write_text(text.replace("<special>", PROBE, 1))
    out = tmp_path / name
    info = run(open_case(str(path)), str(out), tmax=TMAX, tout=0.3, vtk=False, hdf5=False, echo=lambda s: None)
    assert info["status"] == "finished"
    p = np.genfromtxt(out / "probes" / "A.csv", delimiter=";", names=True)
    k = int(np.argmin(p["uz_0_m"]))
    assert 0 < k < len(p) - 1, "no trough inside the run"
    rows = np.genfromtxt(out / "structure_mk12.csv", delimiter=";", names=True)
    return -p["uz_0_m"][k], p["time_s"][k], rows


@pytest.mark.validation
def test_3d_beam_bends_as_plane_stress_not_plane_strain(tmp_path):
    strain_2d = open(os.path.join(CASES, "csm3.xml")).read()
    three_d = open(os.path.join(CASES, "csm3_3d.xml")).read()
    assert '<constitmodel value="1"' in strain_2d and '<constitmodel value="3"' in three_d
    stress_2d = strain_2d.replace('<constitmodel value="1"', '<constitmodel value="2"')
    w1, t1, _ = first_trough(tmp_path, "strain", strain_2d)
    w2, t2, _ = first_trough(tmp_path, "stress", stress_2d)
    w3, t3, rows = first_trough(tmp_path, "three_d", three_d)
    nu = 0.4
    assert abs((w3 / w1) / (1 / (1 - nu * nu)) - 1) < 0.03
    assert abs((t3 / t1) / (1 / np.sqrt(1 - nu * nu)) - 1) < 0.02
    assert abs(w3 / w2 - 1) < 0.04 and abs(t3 / t2 - 1) < 0.02
    assert rows["min_detF"].min() > 0.5 and rows["min_distance_dp"].min() > 0.5
