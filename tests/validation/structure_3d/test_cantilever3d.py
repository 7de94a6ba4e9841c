"""Constitutive model 3 (Saint Venant-Kirchhoff 3-D) on its own: ``cases/cantilever3d.xml``.

A cantilever of square section (t = b = 0.02 m) clamped at x = 0 by a block of boundary
particles, under its own weight, free side faces. The references are 3-D linear elasticity with
the end face fixed (``benchmarks/cantilever3d_fe_reference.py``, scikit-fem, triquadratic
hexahedra; docs/accuracy.md "cantilever3d_fe") and Timoshenko beam theory
(``sphflex.post.analytic``). Measured (docs/structures.md, "3-D"): the SPH beam is soft by an
amount that scales with h / L (the clamp's kernel-wide root zone): +2.1 % against the FE value at
L/t = 20 and 4 across, +4.3 % at L/t = 10, falling with resolution (3.9 % at 6 across, 3.4 % at 8:
``sphflex run cases/cantilever3d.xml --var across=N --tmax 0.1``, docs/structures.md; not a test
here, the validation tier has no room for the 6- and 8-across runs).
"""
import math
import os

import numpy as np
import pytest

from sphflex.post.analytic import cantilever_tip_deflection
from sphflex.post.periodic import mean_amplitude_frequency
from sphflex.runner import open_case, run

from ...conftest import CASES

#: 3-D elasticity (FE) tip deflection [m] and first bending frequency [Hz] of the case at E = 5e7 Pa,
#: docs/accuracy.md "cantilever3d_fe" (6 Q2 elements across; converged to 0.03 %)
FE = {0.2: (1.17825e-3, 18.004), 0.4: (18.7943e-3, 4.517)}


def run_beam(tmp_path, name, tmax, **variables):
    case = open_case(os.path.join(CASES, "cantilever3d.xml"), variables={k: str(v) for k, v in variables.items()})
    assert case.constants.dim == 3
    out = tmp_path / name
    info = run(case, str(out), tmax=tmax, tout=tmax / 4, vtk=False, hdf5=False, echo=lambda s: None)
    tip = np.genfromtxt(out / "probes" / "tip.csv", delimiter=";", names=True)
    rows = np.genfromtxt(out / "structure_mk12.csv", delimiter=";", names=True)
    return info, tip, rows


def settled(tip, t_last):
    """The tip deflection at the end, and its change over the last ``t_last`` seconds."""
    t, u = tip["time_s"], -tip["uz_0_m"]
    return u[-1], abs(u[-1] - u[t >= t[-1] - t_last][0])


def assert_sound(info, rows):
    assert info["status"] == "finished"
    assert np.isfinite(rows["total"]).all()
    assert rows["min_detF"].min() > 0.5
    assert rows["min_distance_dp"].min() > 0.4


@pytest.mark.validation
def test_static_deflection_within_3_percent_at_4_across(tmp_path):
    """L/t = 20, 4 particles' spacings through the thickness, damped to rest: within 3 % of 3-D
    elasticity (measured +2.1 %) and of Timoshenko's beam (+1.6 %)."""
    info, tip, rows = run_beam(tmp_path, "L04", 0.4, L=0.4)
    assert_sound(info, rows)
    w, change = settled(tip, 0.05)
    assert change < 1e-3 * w
    assert abs(w / FE[0.4][0] - 1) < 0.03
    timo = cantilever_tip_deflection(5e7, 0.3, 0.4, 0.02, 0.02, 1000.0, 9.81)
    assert abs(w / timo - 1) < 0.03


@pytest.mark.validation
def test_first_bending_frequency_within_2_percent(tmp_path):
    """L/t = 20, undamped (zeta = 0), released from rest under its weight: the tip swings about its
    static deflection at the first bending frequency, within 2 % of 3-D elasticity (4.517 Hz;
    measured -0.8 %; at L/t = 10 -2.1 %, the static softness above)."""
    info, tip, rows = run_beam(tmp_path, "free", 0.45, L=0.4, zeta=0)
    assert_sound(info, rows)
    mean, amp, freq, _ = mean_amplitude_frequency(tip["time_s"], -tip["uz_0_m"])
    assert abs(freq / FE[0.4][1] - 1) < 0.02
    assert abs(mean / FE[0.4][0] - 1) < 0.04                   # about the static deflection
    assert 0.9 < amp / mean < 1.1                              # released from rest: swings to ~2x static
    # no damping: the total energy stays bounded, within 5 % of the energy exchanged (measured
    # 3.1 %: the Symplectic scheme's bounded energy error at the case's CFL 0.2)
    exchanged = np.max(rows["kinetic"] + rows["strain"])
    assert np.abs(rows["total"] - rows["total"][0]).max() < 0.05 * exchanged


@pytest.mark.validation
def test_large_rotation_stays_sound(tmp_path):
    """E = 2.5e5 Pa (200 times softer): the tip turns by more than 45 degrees and settles; det F > 0.5,
    no two structure neighbours closer than 0.4 dp, no hourglass growth."""
    info, tip, rows = run_beam(tmp_path, "soft", 1.5, E=2.5e5)
    assert_sound(info, rows)
    dx = tip["x_0_m"][-1] - tip["x_1_m"][-1]
    dz = tip["z_0_m"][-1] - tip["z_1_m"][-1]
    rot = math.degrees(math.atan2(-dz, dx))
    assert rot > 45.0
    w, change = settled(tip, 0.1)
    assert change < 2e-3 * w
    assert rows["max_hgerror"].max() < 0.3
