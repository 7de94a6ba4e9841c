"""Quick tier: CSM3 (DualSPHysics' case file, 4 across) over its first half swing.

The beam starts straight and unloaded under suddenly applied gravity, so its tip first swings
down to about mean - amplitude of the periodic state (TH06, REFERENCE_DATA.md section 2:
-63.607 - 65.160 = -128.8 mm) at half a period (1 / (2 x 1.0941 Hz) = 0.457 s). At this
resolution the full validation run (test_csm3.py) gives 3.3 % less (DualSPHysics v5.4 too):
asserted within 5 % in depth and 4 % in time. Energy is conserved within 2 % without damping.
"""
import os

import numpy as np
import pytest

from sphflex.runner import open_case, run

from ...conftest import CASES

PROBE = '<probes><probe name="A" dt="0.002"><point x="0.6" y="0" z="0.2" /></probe></probes>'


def test_first_swing_of_csm3(tmp_path):
    text = open(os.path.join(CASES, "csm3.xml")).read().replace("<special>", "<special>" + PROBE, 1)
    path = tmp_path / "csm3_Def.xml"
    path.write_text(text)
    out = tmp_path / "run"
    info = run(open_case(str(path)), str(out), tmax=0.56, tout=0.14, vtk=False, echo=lambda s: None)
    assert info["status"] == "finished"
    p = np.genfromtxt(out / "probes" / "A.csv", delimiter=";", names=True)
    k = int(np.argmin(p["uz_0_m"]))
    assert p["uz_0_m"][k] * 1e3 == pytest.approx(-63.607 - 65.160, rel=0.05)
    assert p["time_s"][k] == pytest.approx(0.5 / 1.0941, rel=0.04)
    rows = np.genfromtxt(out / "structure_mk12.csv", delimiter=";", names=True)
    assert np.abs(rows["total"] / rows["total"][0] - 1).max() < 0.02
    assert rows["min_detF"].min() > 0.9
