"""Turek & Hron CSM3: DualSPHysics' own case file, unmodified, at its resolution (4 particles
across the beam), for 10 s, with a run-time probe at point A.

Against TH06 (REFERENCE_DATA.md section 2): uy mean and amplitude within 5 %, ux within 8 %,
frequency (zero crossings, 1.0941 Hz) within 2 % (the proposed tolerances of section 8), and the
same as DualSPHysics v5.4 at this resolution (uy -62.3 +- 62.2 mm at 1.111 Hz) within 1 %.
The run also checks the hard-case criteria: total energy (kinetic + strain + gravity) within 2 %
of its initial value without damping, no inverted particle, hourglass error bounded.
"""
import os

import numpy as np
import pytest

from sphflex.post.periodic import mean_amplitude_frequency
from sphflex.runner import open_case, run

from ...conftest import CASES

PROBE = '<probes><probe name="A" dt="0.005"><point x="0.6" y="0" z="0.2" /></probe></probes>'


@pytest.fixture(scope="module")
def csm3_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("csm3")
    text = open(os.path.join(CASES, "csm3.xml")).read().replace("<special>", "<special>" + PROBE, 1)
    path = d / "csm3_Def.xml"
    path.write_text(text)
    out = d / "run"
    run(open_case(str(path)), str(out), tmax=10.0, tout=0.5, vtk=False, hdf5=False, echo=lambda s: None)
    return out


def signals(out):
    p = np.genfromtxt(out / "probes" / "A.csv", delimiter=";", names=True)
    return p["time_s"], p["ux_0_m"], p["uz_0_m"]     # the 2-D case lies in x-z: Turek's uy is our uz


@pytest.mark.validation
@pytest.mark.slow
def test_tip_displacement_against_turek_hron(csm3_run):
    t, ux, uy = signals(csm3_run)
    my, ay, fy = mean_amplitude_frequency(t, uy, 0.2)[:3]
    mx, ax, fx = mean_amplitude_frequency(t, ux, 0.2)[:3]
    assert my * 1e3 == pytest.approx(-63.607, rel=0.05)
    assert ay * 1e3 == pytest.approx(65.160, rel=0.05)
    assert mx * 1e3 == pytest.approx(-14.305, rel=0.08)
    assert ax * 1e3 == pytest.approx(14.305, rel=0.08)
    assert fy == pytest.approx(1.0941, rel=0.02)
    # DualSPHysics v5.4 at the same resolution: -62.3 +- 62.2 mm at 1.111 Hz
    assert my * 1e3 == pytest.approx(-62.3, rel=0.01) and ay * 1e3 == pytest.approx(62.2, rel=0.01)
    assert fy == pytest.approx(1.111, rel=0.01)


@pytest.mark.validation
@pytest.mark.slow
def test_ten_seconds_stay_stable(csm3_run):
    rows = np.genfromtxt(csm3_run / "structure_mk12.csv", delimiter=";", names=True)
    assert rows["time"][-1] == pytest.approx(10.0, abs=1e-3)
    total = rows["total"]
    assert np.isfinite(total).all()
    assert np.abs(total / total[0] - 1).max() < 0.02
    assert rows["min_detF"].min() > 0.9
    assert rows["max_hgerror"].max() < 0.1                  # |F X - x| / |X| stays small
    assert rows["min_distance_dp"].min() > 0.9
    t, ux, uy = signals(csm3_run)
    first = np.abs(uy[t < 2]).max()
    last = np.abs(uy[t > 8]).max()
    assert last == pytest.approx(first, rel=0.03)          # no growth, no decay of the oscillation
