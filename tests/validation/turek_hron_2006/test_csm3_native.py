"""Turek & Hron CSM3 drawn the sphflex way (``cases/csm3_native.xml``) at 8 particles across.

The issue's target: at 8 particles across the beam, the uy amplitude of point A within 3 % and
the frequency within 1.5 % of TH06. The run covers the first 2 s (two and a half periods); the
reference is TH06's Featflow series evaluated on the same record (REFERENCE_DATA.md 1.1:
window-matched values for short runs). ``sphflex study cases/studies/csm3_native.toml`` gives the 5 s
numbers at 4, 8 and 16 across in docs/accuracy.md.
"""
import os

import numpy as np
import pytest

from sphflex.post.periodic import mean_amplitude_frequency
from sphflex.runner import open_case, run

from ...conftest import CASES, shared_path

PROBE = '<probes><probe name="A" dt="0.005"><point x="0.6" y="0" z="0.2" /></probe></probes>'
TMAX = 2.0


def reference():
    lines = [ln for ln in open(shared_path("reference", "csm3_turek_featflow.csv")) if not ln.startswith("#")]
    r = np.genfromtxt(lines, delimiter=",", names=True)
    sel = r["time"] <= TMAX + 1e-9
    return mean_amplitude_frequency(r["time"][sel], r["uy"][sel], 0.2)[:3]


@pytest.mark.validation
@pytest.mark.slow
def test_eight_across_meets_the_target(tmp_path):
    text = open(os.path.join(CASES, "csm3_native.xml")).read().replace("<special>", "<special>" + PROBE, 1)
    path = tmp_path / "csm3_native_Def.xml"
    path.write_text(text)
    case = open_case(str(path), variables={"across": 8})
    structure = case.particles.mk == 12
    assert structure.sum() == 8 * 140            # one particle per dp x dp of the 0.35 x 0.02 m beam
    out = tmp_path / "run"
    run(case, str(out), tmax=TMAX, tout=0.5, vtk=False, hdf5=False, echo=lambda s: None)
    p = np.genfromtxt(out / "probes" / "A.csv", delimiter=";", names=True)
    mean, amp, freq = mean_amplitude_frequency(p["time_s"], p["uz_0_m"], 0.2)[:3]
    rmean, ramp, rfreq = reference()
    assert amp == pytest.approx(ramp, rel=0.03)
    assert freq == pytest.approx(rfreq, rel=0.015)
    assert mean == pytest.approx(rmean, rel=0.03)
