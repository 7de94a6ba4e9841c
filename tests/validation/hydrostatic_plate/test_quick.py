"""Quick tier: the CI-scaled hydrostatic plate (tests/fsi_cases.HYDRO_CI) at 5 particles across,
over about one oscillation period.

The full study (docs/accuracy.md) gives +6.4 % against Euler-Bernoulli at 5 across; asserted
within 10 % here (one period is averaged, not two), with the coupling checks of the
validation tier: no fluid particle lost, and the fluid's force on the plate balancing the
water's weight within 5 % on average.
"""
import numpy as np
import pytest

from sphflex.post.analytic import hydrostatic_plate_deflection, whole_period_mean
from sphflex.runner import open_case, run

from ...fsi_cases import HYDRO_CI, hydro_vars, hydrostatic_plate

TMAX = 0.1


def test_coarse_plate_deflection_and_force(tmp_path):
    xml = hydrostatic_plate(tmp_path / "hydro_Def.xml")
    text = open(xml).read().replace(
        '</probes>', '<probe name="force" everysteps="5"><force mk="12" /></probe></probes>')
    open(xml, "w").write(text)
    case = open_case(xml, variables=hydro_vars(across=5, ddt=2, tmax=TMAX))
    info = run(case, str(tmp_path / "run"), tmax=TMAX, tout=TMAX, vtk=False, echo=lambda s: None)
    assert info["status"] == "finished" and info["excluded"] == {"pos": 0, "rho": 0}
    p = np.genfromtxt(tmp_path / "run" / "probes" / "mid.csv", delimiter=";", names=True)
    w, periods = whole_period_mean(p["time_s"], p["uz_0_m"], t_start=0.02)
    ref = hydrostatic_plate_deflection(HYDRO_CI["E"], HYDRO_CI["nu"], HYDRO_CI["T"], HYDRO_CI["L"], HYDRO_CI["Hw"],
                                       rhos=HYDRO_CI["rhos"])
    assert periods >= 1
    assert w / ref - 1 == pytest.approx(0.064, abs=0.036)        # 2.8 .. 10 % above Euler-Bernoulli
    f = np.genfromtxt(tmp_path / "run" / "probes" / "force.csv", delimiter=";", names=True)
    fz, _ = whole_period_mean(f["time_s"], f["fz_0_Nm"], t_start=0.02)
    nfluid = int((case.particles.type == 3).sum())
    weight = 1000 * 9.81 * nfluid * case.constants.dp ** 2
    assert abs(-fz / weight - 1) < 0.05
