"""Turek & Hron CSM3: DualSPHysics' own case file, unmodified, at its resolution (4 particles
across the beam), for 10 s, with a run-time probe at point A; with sphflex's default structure
settings (second-order gradient, the drawn body; validation tier) and with DualSPHysics' model
(<gradient value="1"/>; ``-m extended``, by hand: the validation tier has no room for both).

Against TH06 (REFERENCE_DATA.md section 2): default settings: uy mean and amplitude within 3 %,
ux within 8 %, frequency (zero crossings, 1.0941 Hz) within 1.5 % (issue 23's target); DualSPHysics'
model: within the proposed tolerances of section 8 (5 %, 8 %, 2 %) and the same as DualSPHysics
v5.4 at this resolution (uy -62.3 +- 62.2 mm at 1.111 Hz) within 1 %. Both runs also check the
hard-case criteria: total energy (kinetic + strain + gravity) within 2 % of its initial value
without damping, no inverted particle, hourglass error bounded. And issue 23's acceptance: the
file at --dp 0.0025 (8 across) with default settings, 2 s, against TH06 on the same record:
amplitude and mean within 3 %, frequency within 1.5 %.
"""
import os

import numpy as np
import pytest

from sphflex.post.periodic import mean_amplitude_frequency
from sphflex.runner import open_case, run

from ...conftest import CASES, shared_path

PROBE = '<probes><probe name="A" dt="0.005"><point x="0.6" y="0" z="0.2" /></probe></probes>'


FIRST_ORDER = '<hgfactor value="0.0"'


def _case(d, model, dp=None):
    text = open(os.path.join(CASES, "csm3.xml")).read().replace("<special>", "<special>" + PROBE, 1)
    if model == "dualsphysics":
        i = text.index(FIRST_ORDER)
        text = text[:i] + '<gradient value="1" />' + text[i:]
    path = d / "csm3_Def.xml"
    path.write_text(text)
    return open_case(str(path), dp=dp)


#: sphflex's default settings in the validation tier; DualSPHysics' model (84 s) in the extended
#: tier (``pytest -m extended``, by hand): the validation tier has no room for both
@pytest.fixture(scope="module", params=[pytest.param("default", marks=pytest.mark.validation),
                                        pytest.param("dualsphysics", marks=pytest.mark.extended)])
def csm3_run(request, tmp_path_factory):
    d = tmp_path_factory.mktemp(f"csm3_{request.param}")
    case = _case(d, request.param)
    assert case.flexstrucs[0].gradient == (1 if request.param == "dualsphysics" else 2)
    out = d / "run"
    run(case, str(out), tmax=10.0, tout=0.5, vtk=False, hdf5=False, echo=lambda s: None)
    return out, request.param


def signals(out):
    p = np.genfromtxt(out / "probes" / "A.csv", delimiter=";", names=True)
    return p["time_s"], p["ux_0_m"], p["uz_0_m"]     # the 2-D case lies in x-z: Turek's uy is our uz


@pytest.mark.slow
def test_tip_displacement_against_turek_hron(csm3_run):
    out, model = csm3_run
    t, ux, uy = signals(out)
    my, ay, fy = mean_amplitude_frequency(t, uy, 0.2)[:3]
    mx, ax, fx = mean_amplitude_frequency(t, ux, 0.2)[:3]
    tol_y, tol_f = (0.05, 0.02) if model == "dualsphysics" else (0.03, 0.015)
    assert my * 1e3 == pytest.approx(-63.607, rel=tol_y)
    assert ay * 1e3 == pytest.approx(65.160, rel=tol_y)
    assert mx * 1e3 == pytest.approx(-14.305, rel=0.08)
    assert ax * 1e3 == pytest.approx(14.305, rel=0.08)
    assert fy == pytest.approx(1.0941, rel=tol_f)
    if model == "dualsphysics":
        # DualSPHysics v5.4 at the same resolution: -62.3 +- 62.2 mm at 1.111 Hz
        assert my * 1e3 == pytest.approx(-62.3, rel=0.01) and ay * 1e3 == pytest.approx(62.2, rel=0.01)
        assert fy == pytest.approx(1.111, rel=0.01)


TMAX8 = 2.0


@pytest.mark.validation
@pytest.mark.slow
def test_eight_across_with_default_settings_meets_the_target(tmp_path):
    """Issue 23: DualSPHysics' file unmodified at --dp 0.0025, default settings, 2 s."""
    case = _case(tmp_path, "default", dp=0.0025)
    out = tmp_path / "run"
    run(case, str(out), tmax=TMAX8, tout=0.5, vtk=False, hdf5=False, echo=lambda s: None)
    t, ux, uy = signals(out)
    mean, amp, freq = mean_amplitude_frequency(t, uy, 0.2)[:3]
    lines = [ln for ln in open(shared_path("reference", "csm3_turek_featflow.csv")) if not ln.startswith("#")]
    r = np.genfromtxt(lines, delimiter=",", names=True)
    sel = r["time"] <= TMAX8 + 1e-9
    rmean, ramp, rfreq = mean_amplitude_frequency(r["time"][sel], r["uy"][sel], 0.2)[:3]
    print(f"8 across, 2 s: mean {100 * (mean / rmean - 1):+.2f} %, amplitude {100 * (amp / ramp - 1):+.2f} %, "
          f"frequency {100 * (freq / rfreq - 1):+.2f} %")
    assert amp == pytest.approx(ramp, rel=0.03)
    assert mean == pytest.approx(rmean, rel=0.03)
    assert freq == pytest.approx(rfreq, rel=0.015)


@pytest.mark.slow
def test_ten_seconds_stay_stable(csm3_run):
    out, model = csm3_run
    rows = np.genfromtxt(out / "structure_mk12.csv", delimiter=";", names=True)
    assert rows["time"][-1] == pytest.approx(10.0, abs=1e-3)
    total = rows["total"]
    assert np.isfinite(total).all()
    assert np.abs(total / total[0] - 1).max() < 0.02
    assert rows["min_detF"].min() > 0.9
    assert rows["max_hgerror"].max() < 0.1                  # |F X - x| / |X| stays small
    # the closest neighbour pair: with DualSPHysics' model > 0.9 dp; with the drawn body the beam
    # meets the cylinder at a sharp corner, where the bottom fibre next to the clamp is compressed
    # ~11 % at each lowest point (0.89 dp in the first 2 s, 0.90 in the last 2 s: no drift)
    d = rows["min_distance_dp"]
    assert d.min() > (0.9 if model == "dualsphysics" else 0.85)
    tt = rows["time"]
    assert d[tt > 8].min() > d[tt < 2].min() - 0.01       # (sampled every 0.5 s: not at the exact lowest points)
    t, ux, uy = signals(out)
    first = np.abs(uy[t < 2]).max()
    last = np.abs(uy[t > 8]).max()
    assert last == pytest.approx(first, rel=0.03)          # no growth, no decay of the oscillation
