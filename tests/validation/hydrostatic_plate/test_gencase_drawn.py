"""The hydrostatic plate drawn the way a DualSPHysics user draws it, with default settings
(issue 23): ``cases/hydrostatic_plate_gencase.xml`` with the CI sizes of
``tests/fsi_cases.HYDRO_CI`` at 10 across (dp = T/10: T/dp + 1 = 11 particle layers, the plate box
overlapping the walls at its ends, water drawn first). The mid-span deflection, averaged over
whole periods after 0.02 s, within 5 % of the plane-strain continuum value of the drawn plate
(-9.1916e-4 m: ``benchmarks/plate_fe_reference.py``, scikit-fem, docs/accuracy.md "plate_fe");
the run also checks: no fluid particle in or through the plate, none lost, no NaN, the plate's
ends held where the walls were drawn.
"""
import numpy as np
import pytest

from sphflex.runner import open_case, run

from ...conftest import CASES
from ...fsi_cases import HYDRO_CI, HYDRO_CI_C0, hydro_vars, mid_deflection

TMAX = 0.21
W_FE = -9.1916e-4          # plane-strain FE, L = 0.2 m, T = 0.01 m, H = 0.05 m, E = 3e7 Pa, nu = 0.3


@pytest.fixture(scope="module")
def gencase_plate_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("hydro_gencase")
    text = open(f"{CASES}/hydrostatic_plate_gencase.xml").read()
    old = '<speedsound value="50"'
    assert old in text
    path = d / "hydro_gencase_Def.xml"
    path.write_text(text.replace(old, f'<speedsound value="{HYDRO_CI_C0:g}"'))
    case = open_case(str(path), variables=hydro_vars(across=10, tmax=TMAX))
    fx = case.flexstrucs[0]
    assert (fx.gradient, fx.bodyshape) == (2, "drawn")          # nothing set: the defaults
    info = run(case, str(d / "run"), tmax=TMAX, tout=TMAX, vtk=False, echo=lambda s: None)
    return d / "run", case, info


@pytest.mark.validation
def test_mid_span_deflection_within_5_percent_of_the_continuum(gencase_plate_run):
    out, case, info = gencase_plate_run
    w, periods = mid_deflection(out)
    err = w / W_FE - 1
    print(f"GenCase-drawn plate, 10 across, default settings: {w:.5e} m over {periods} periods, "
          f"plane-strain FE {W_FE:.5e} m: {100 * err:+.2f} %")
    assert periods >= 2
    assert abs(err) < 0.05


@pytest.mark.validation
def test_gencase_drawn_coupling_is_sound(gencase_plate_run):
    import h5py

    out, case, info = gencase_plate_run
    assert info["status"] == "finished" and info["excluded"] == {"pos": 0, "rho": 0}
    with h5py.File(sorted((out / "hdf5").glob("Part_*.h5"))[-1], "r") as h:
        g = h["particles"]
        pos, typ, mk, ids = g["pos"][...], g["type"][...], g["mk"][...], g["id"][...]
    assert np.isfinite(pos).all()
    fluid = pos[typ == 3]
    assert len(fluid) == int((case.particles.type == 3).sum())
    plate = mk == 12
    dp = case.constants.dp
    # the plate's end columns (drawn over the walls) belong to the walls: they have not moved
    x0 = case.particles.pos[ids[plate]]
    ends = (np.abs(x0[:, 0]) < 1e-9) | (np.abs(x0[:, 0] - HYDRO_CI["L"]) < 1e-9)
    assert ends.sum() == 2 * 11
    np.testing.assert_allclose(pos[plate][ends], x0[ends], atol=1e-12)
    # no fluid particle at or below the plate's deformed top layer, column by column
    pp = pos[plate]
    col = np.rint(pp[:, 0] / dp).astype(int)
    top = np.full(col.max() + 1, -np.inf)
    np.maximum.at(top, col, pp[:, 2])
    fcol = np.clip(np.rint(fluid[:, 0] / dp).astype(int), 0, col.max())
    assert (fluid[:, 2] > top[fcol]).all(), "fluid particles got into or through the plate"

