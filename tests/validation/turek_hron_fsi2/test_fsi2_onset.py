"""A CI-sized Turek-Hron FSI2: DualSPHysics' case file (cases/turekhron_fsi2.xml) at t/dp = 2
(dp 0.01, 13,349 particles) to t = 3.5 s, with a tip probe added (measurement only).

- The zones make and take particles as DualSPHysics does on the same file: the total particle
  count every 0.5 s within 0.1 % of DualSPHysics v5.4's (CPU, GenCase v5.0.185, the beam made a
  fixed body, which it all but is before 2 s; measured 2026-12-25: 13,367 at 0.25 s, 13,345,
  13,339, 13,301, 13,194 at 0.5, 1.0, 1.5, 2.0 s). Both lose about 1.5 % of the fluid by 2 s:
  it pulls off the DBC surfaces of the cylinder, the beam and the walls beside them, where the
  flow is fastest and the pressure negative (docs/validation.md, FSI2).
- The beam starts to flap: over 2-3.5 s the tip's vertical displacement crosses its mean upwards
  at least twice, at 1.5-2.5 Hz (measured 1.96 Hz; Turek & Hron: 2.0 Hz in the developed state;
  this run goes on at 1.74-1.80 Hz from 5 to 8.5 s), with an amplitude of a few mm (6.8 mm; it
  grows to 55 mm by 8 s).
- No particle lost, none inside the beam, det F > 0.5.

About 12 minutes on one core (201 s per simulated second alone; measured 1,307 s, passed, on
2026-12-25 beside two other runs): too long for the validation tier's 40 minutes beside the
rest, so it is marked ``extended`` (``pytest -q -m extended``, by hand)."""
import json
import os

import numpy as np
import pytest

from sphflex.post.fsi import fsi_report
from sphflex.post.periodic import upward_crossings
from sphflex.runner import open_case, run

from ...conftest import CASES

pytestmark = pytest.mark.extended

DSPH_COUNT = {0.5: 13345, 1.0: 13339, 1.5: 13301, 2.0: 13194}


def test_fsi2_beam_starts_to_flap(tmp_path):
    text = open(os.path.join(CASES, "turekhron_fsi2.xml")).read()
    probe = '<special><probes><probe name="tip" dt="0.002"><point x="0.6" y="0" z="0.2" /></probe></probes>'
    assert text.count("<special>") == 1
    xml = tmp_path / "fsi2.xml"
    xml.write_text(text.replace("<special>", probe, 1))
    out = tmp_path / "run"
    info = run(open_case(str(xml), dp=0.01), str(out), tmax=3.5, vtk=False, echo=lambda s: None)
    assert info["status"] == "finished"
    assert info["excluded"] == {"pos": 0, "rho": 0}, "particles lost"
    summ = np.genfromtxt(out / "summary.csv", delimiter=";", skip_header=1)
    for t, n in DSPH_COUNT.items():
        k = int(np.argmin(np.abs(summ[:, 1] - t)))
        assert abs(summ[k, 1] - t) < 0.01
        assert abs(summ[k, 3] / n - 1) < 1e-3, (t, summ[k, 3], n)
    io = json.load(open(out / "run.json"))["inout"]
    assert io["fluid_now"] == io["fluid_start"] + io["created"] - io["removed_back"] - io["removed_input"] \
        - io["removed_zsurf"]
    tip = np.genfromtxt(out / "probes" / "tip.csv", delimiter=";", skip_header=1)
    t, uy = tip[:, 0], tip[:, 7]
    w = t >= 2.0
    up = upward_crossings(t[w], uy[w], uy[w].mean())
    assert len(up) >= 2, "the beam does not flap"
    f = (len(up) - 1) / (up[-1] - up[0])
    assert 1.5 < f < 2.5, f
    assert 0.002 < 0.5 * (uy[w].max() - uy[w].min()) < 0.05
    rep = fsi_report(str(out), 13, tip=(0.6, 0, 0.2))
    assert rep["max_inside"] == 0, "fluid particles inside the beam"
    assert rep["min_detF"] > 0.5
