"""Hard structure cases stay numerically stable (issue: flexible structures).

Each asserts numbers: no NaN, det F > 0 everywhere, no tensile clumping (minimum distance between
structure neighbours above 0.5 dp), bounded hourglass error, and the run reaching its end.
"""
import math
import os

import numpy as np
import pytest

from sphflex.runner import open_case, run

from ...structure_cases import cantilever, clamped_plate


def run_case(path, tmp_path, **kw):
    out = tmp_path / "run"
    info = run(open_case(path), str(out), vtk=False, echo=lambda s: None, **kw)
    rows = np.genfromtxt(out / "structure_mk12.csv", delimiter=";", names=True)
    probe = next(iter(sorted((out / "probes").iterdir())))
    return info, rows, np.genfromtxt(probe, delimiter=";", names=True)


def assert_stable(info, rows, min_distance=0.5):
    assert info["status"] == "finished"
    assert np.isfinite(rows["total"]).all()
    assert rows["min_detF"].min() > 0
    assert rows["min_distance_dp"].min() > min_distance


@pytest.mark.validation
def test_large_rotation_under_strong_gravity(tmp_path):
    """CSM1 geometry under 10 g: the tip turns by more than 60 degrees and settles."""
    path = cantilever(tmp_path / "big_Def.xml", g=-20.0, damping=6.0, tmax=1.5, tout=0.25)
    info, rows, tip = run_case(path, tmp_path)
    # the beam's root carries ~34 % bending strain (M = rho g A L^2 / 2 = 32 N m/m, 6 M / (E t^2));
    # the closest pair is the bottom fibre at the clamp's corner (a stress singularity), in
    # compression: 0.45 dp with the default drawn body (0.61 with DualSPHysics' model, where the
    # beam's first column is free and the corner sits a dp further in; 0.49 with hgfactor 0.1)
    assert_stable(info, rows, min_distance=0.4)
    rot = math.degrees(math.atan2(-(tip["z_0_m"][-1] - tip["z_1_m"][-1]), tip["x_0_m"][-1] - tip["x_1_m"][-1]))
    assert rot > 60.0
    assert rows["max_hgerror"].max() < 0.3
    assert abs(tip["uz_0_m"][-1] - tip["uz_0_m"][-20]) < 2e-3            # settled


@pytest.mark.validation
@pytest.mark.parametrize("layers", [2, 3])
def test_thin_beams_need_hourglass_control(tmp_path, layers):
    """Beams 2 and 3 particles thick vibrating under gravity, with hgfactor 0 and 0.1.

    Measured (docs/structures.md): without hourglass control the zero-energy modes grow
    (hourglass error several times larger); with hgfactor = 0.1, the recommended setting, the
    beams stay stable and smooth.
    """
    dp = 0.01
    res = {}
    for hg in (0.0, 0.1):
        d = tmp_path / f"hg{hg}"
        d.mkdir()
        path = cantilever(d / "thin_Def.xml", length=0.3, thick=(layers - 1) * dp, dp=dp, g=-2.0, hg=hg,
                          tmax=1.0, tout=0.1)
        try:
            info, rows, _ = run_case(path, d)
            res[hg] = (info["status"], rows)
        except Exception as exc:          # an unstable run stops with RunUnstable: record it
            res[hg] = ("unstable", str(exc))
    status, rows = res[0.1]
    assert status == "finished"
    assert_stable({"status": status}, rows)
    assert rows["max_hgerror"].max() < 0.2
    if res[0.0][0] == "finished":
        assert res[0.0][1]["max_hgerror"].max() > rows["max_hgerror"].max()


def test_stiff_aluminium_plate(tmp_path):
    """E = 67.5 GPa plate clamped at both ends under its weight: the structure's sound speed
    (~6,200 m/s) sets dt; the mid-span deflection oscillates about the static value.

    The quick tier's hard case (about 10 s); the others here are in the validation tier."""
    path = clamped_plate(tmp_path / "alu_Def.xml", tmax=0.004, tout=0.001)
    info, rows, mid = run_case(path, tmp_path)
    assert_stable(info, rows)
    assert info["timings"]["dt_min_clamped"] == 0
    E, nu, t, L, rho, g = 67.5e9, 0.34, 0.05, 1.0, 2700.0, 9.81
    D = E * t ** 3 / (12 * (1 - nu ** 2))
    w_static = rho * g * t * L ** 4 / (384 * D)          # clamped-clamped beam under its weight
    w = -mid["uz_0_m"]
    assert 1.4 * w_static < w.max() < 2.6 * w_static      # dynamic overshoot from rest: about twice
    # energy: kinetic + strain + gravity is conserved to a few % of the energy that oscillates
    exchanged = np.max(rows["kinetic"] + rows["strain"])
    assert np.abs(rows["total"] - rows["total"][0]).max() < 0.05 * exchanged


@pytest.mark.validation
def test_verlet_beam_on_a_rolling_clamp(tmp_path):
    """DualSPHysics' hanging-beam rolling tank without its water (dp = 0.002): the beam hangs from
    the lid of the rolling tank, the case's Verlet scheme, no hourglass control. The structure's
    step must not amplify its elastic modes: the fluid's leapfrog Verlet did (total energy +13 %
    by t = 0.3 s here, the kinetic energy growing exponentially from the clamp; the case with water
    blew up at dp = 0.001); semi-implicit Euler keeps it within 0.1 %."""
    from ...conftest import CASES

    text = open(os.path.join(CASES, "rollingtank_hanging.xml")).read()
    a, b = text.index('<setmkfluid mk="0" />'), text.index('<setmkbound mk="0" />')
    path = tmp_path / "hanging_dry_Def.xml"
    path.write_text(text[:a] + text[b:])
    import shutil

    shutil.copy(os.path.join(CASES, "RollingTankHangingTimeSeries.csv"), tmp_path)
    case = open_case(str(path), dp=0.002)
    assert case.parameters["StepAlgorithm"] == 1 and not (case.particles.type == 3).any()
    info = run(case, str(tmp_path / "run"), tmax=0.3, tout=0.02, vtk=False, echo=lambda s: None)
    rows = np.genfromtxt(tmp_path / "run" / "structure_mk12.csv", delimiter=";", names=True)
    assert_stable(info, rows)
    assert np.abs(rows["total"] - rows["total"][0]).max() < 1e-3 * abs(rows["total"][0])
    assert rows["kinetic"].max() < 0.01
    assert rows["min_detF"].min() > 0.99
