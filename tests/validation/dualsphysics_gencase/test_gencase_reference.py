"""sphflex gencase against DualSPHysics GenCase v5.0.185 on its own example cases.

For every case: the same blocks (mk, type, count, in order), the same positions (1e-6 m),
the same initial densities (1e-4 relative) and the same constants (h, b, masses, 1e-9
relative). The reference is ``../shared/dsph/gencase/<Case>/``. No solver runs here: all ten
cases take about 13 s, so they are in the quick tier.
"""
import gzip
import json

import numpy as np
import pytest

from sphflex import load_case

from ...conftest import shared_path

CASES = {
    "CaseDambreak": "main/01_DamBreak/CaseDambreak_Def.xml",
    "CaseDambreakVal2D": "main/01_DamBreak/CaseDambreakVal2D_Def.xml",
    "CaseDambreak2D_FSI_DBC": "flexstruc/01_DamBreak/CaseDambreak2D_FSI_DBC_Def.xml",
    "CaseDambreak2D_FSI_mDBC": "flexstruc/01_DamBreak/CaseDambreak2D_FSI_mDBC_Def.xml",
    "CaseDambreak3D_FSI": "flexstruc/01_DamBreak/CaseDambreak3D_FSI_Def.xml",
    "CaseTurekHronCSM3": "flexstruc/02_TurekHron/CaseTurekHronCSM3_Def.xml",
    "CaseTurekHronFSI2_DBC": "flexstruc/02_TurekHron/CaseTurekHronFSI2_DBC_Def.xml",
    "CaseTurekHronFSI2_mDBC": "flexstruc/02_TurekHron/CaseTurekHronFSI2_mDBC_Def.xml",
    "CaseRollingTankDeep": "flexstruc/03_RollingTank/CaseRollingTankDeep_Def.xml",
    "CaseRollingTankHanging": "flexstruc/03_RollingTank/CaseRollingTankHanging_Def.xml",
}


def _reference(name):
    summary = json.load(open(shared_path("dsph", "gencase", name, "summary.json")))
    try:
        path = shared_path("dsph", "gencase", name, "particles.csv.gz")
    except pytest.skip.Exception:
        return summary, None
    with gzip.open(path, "rt") as fh:
        data = np.genfromtxt(fh, delimiter=",", names=True)
    return summary, data


@pytest.mark.parametrize("name", sorted(CASES))
def test_same_particles_as_gencase(name):
    case = load_case(shared_path("dsph", "examples", CASES[name]))
    summary, ref = _reference(name)

    got_blocks = [(b.mk, b.kind, b.count, b.begin) for b in case.blocks]
    want_blocks = [(b["mk"], b["type"], b["count"], b["begin"]) for b in summary["blocks"]]
    assert got_blocks == want_blocks

    rc, c = summary["constants"], case.constants
    for key in ("h", "b", "massbound", "massfluid", "dp", "rhop0", "gamma", "cflnumber"):
        assert getattr(c, key) == pytest.approx(rc[key], rel=1e-9), key
    assert list(c.gravity) == pytest.approx(rc["gravity"])
    assert (c.dim == 2) == rc["data2d"]
    assert case.mkconfig["mkboundfirst"] == summary["mkboundfirst"]

    if ref is None:   # the 3-D case keeps only its summary (2.5 million particles)
        return
    p = case.particles
    assert p.n == len(ref)
    # both sorted by mk, z, y, x (the reference file's order), positions compared point by point
    ours = np.lexsort((np.round(p.pos[:, 0], 6), np.round(p.pos[:, 1], 6), np.round(p.pos[:, 2], 6), p.mk))
    theirs = np.lexsort((np.round(ref["x"], 6), np.round(ref["y"], 6), np.round(ref["z"], 6), ref["mk"]))
    pos_ref = np.c_[ref["x"], ref["y"], ref["z"]][theirs]
    np.testing.assert_array_equal(p.mk[ours], ref["mk"][theirs].astype(int))
    np.testing.assert_array_equal(_gencase_type(p.type[ours]), ref["type"][theirs].astype(int))
    assert np.abs(p.pos[ours] - pos_ref).max() < 1e-6
    np.testing.assert_allclose(p.rho[ours], ref["rhop"][theirs], rtol=1e-4)


def _gencase_type(types):
    # sphflex marks flexible structures with their own code (4); GenCase calls them moving (1)
    t = np.asarray(types).astype(int).copy()
    t[t == 4] = 1
    return t
