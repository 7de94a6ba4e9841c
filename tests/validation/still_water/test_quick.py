"""Quick tier: the still-water tank over its first 0.5 s (of the 2.5 s the validation tier runs).

From rest with the initial density profile of the case, the water is already close to
hydrostatic; asserted: nothing escapes or goes NaN, every particle stays in the tank, the
gauges see the column's weight on the tank (within 3 % on average over 0.25-0.5 s) and the
level at the initial surface (half a dp above the top row, within a third of a dp).
"""
import os

import numpy as np
import pytest

from sphflex.runner import open_case, run

from .test_still_water import HERE, read_gauge, snapshots


def test_first_half_second_of_still_water(tmp_path):
    out = tmp_path / "run"
    info = run(open_case(os.path.join(HERE, "still_water_Def.xml")), str(out), tmax=0.5, tout=0.25, vtk=False,
               echo=lambda s: None)
    assert info["status"] == "finished" and info["excluded"] == {"pos": 0, "rho": 0}
    snaps = snapshots(out)
    for s in snaps:
        assert len(s["pos"]) == len(snaps[0]["pos"]) and np.isfinite(s["rho"]).all()
        x, z = s["pos"][:, 0], s["pos"][:, 2]
        assert x.min() > 0.0 and x.max() < 0.405 and z.min() > 0.0 and z.max() < 0.32
    weight = np.sum(snaps[0]["mass"]) * 9.81
    force = read_gauge(out, "GaugesForce_Tank.csv")
    late = force["time_s"] >= 0.25
    assert np.mean(force["forcez_N"][late]) == pytest.approx(-weight, rel=0.03)
    swl = read_gauge(out, "GaugesSwl_Level.csv")
    assert swl["swlz_m"][-1] == pytest.approx(0.3 + 0.015 / 2, abs=0.005)
