"""Quick tier: DualSPHysics' 2-D validation dam break at dp = 0.02 (as the validation tier runs
it) over the first part of the run: the Swl_z003 front against Martin & Moyce (1952,
a = 2.25 in) up to T = t sqrt(2g/L) = 1.8 (the validation tier goes to the wall impact).

Asserted as in test_dambreak_front.py: the front starts at the column, leads the experiment
(the column is released at once, the experiment lifts a gate) by less than 15 %. At dp = 0.04
the gauge's 3 cm height holds too few particles to see a front, so this check is not coarser.
"""
import os

import numpy as np
import pytest

from sphflex.runner import open_case, run

from ...conftest import CASES
from .test_dambreak_front import G, L, read_reference


def test_coarse_front_against_martin_moyce(tmp_path):
    out = tmp_path / "run"
    t_end = 1.8 / np.sqrt(2 * G / L)
    info = run(open_case(os.path.join(CASES, "dambreak2d.xml"), dp=0.02), str(out), tmax=t_end, tout=t_end / 2,
               vtk=False, echo=lambda s: None)
    assert info["status"] == "finished" and info["excluded"] == {"pos": 0, "rho": 0}
    d = np.genfromtxt(out / "GaugesSwl_Swl_z003.csv", delimiter=";", names=True)
    T, Z = d["time_s"] * np.sqrt(2 * G / L), d["swlx_m"] / L
    assert Z[0] == pytest.approx(1.0, abs=0.03)
    ref = read_reference()["mm1952_a2.25in"]
    sel = (ref[:, 0] >= 0.5) & (ref[:, 0] <= 1.8)
    err = np.interp(ref[sel, 0], T, Z) / ref[sel, 1] - 1
    assert sel.sum() >= 2 and np.all(err > 0) and err.max() < 0.15, err
