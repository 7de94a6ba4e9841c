"""Hydrostatic water column on an elastic plate (REFERENCE_DATA.md section 4), scaled for CI.

cases/hydrostatic_plate.xml with the sizes of ``tests/fsi_cases.HYDRO_CI`` at 10 particle
layers across the plate (dp = T/10), second-order deformation gradient: the mid-span,
mid-thickness deflection averaged over whole oscillation periods after the first is compared
with the Euler-Bernoulli clamped-clamped value for the nu (0.3, plane strain) and plate extent
used, with density diffusion (validation tier) and without it (``-m extended``, by hand: the
validation tier has no room for both): within 5 % (the issue's tolerance; O'Connor & Rogers
report 9 % at this resolution). Plane-strain elasticity itself gives 2.96 % more than
Euler-Bernoulli for this thick plate (shear deformation and end compliance;
benchmarks/plate_fe_reference.py), so the margin left to the discretisation is about 2 %. The
plate's span is the distance between the clamps' first particle layers (cases/hydrostatic_plate.xml).
The runs also check the coupling: no
fluid particle below the plate's top layer, no particle lost, no NaN, the fluid force on the
plate equal to the water's weight on average within 3 %.
"""
import numpy as np
import pytest

from sphflex.post.analytic import hydrostatic_plate_deflection, whole_period_mean
from sphflex.runner import open_case, run

from ...fsi_cases import HYDRO_CI, hydro_vars, hydrostatic_plate, mid_deflection

TMAX = 0.21


#: with Fourtakas diffusion in the validation tier; without it (a 6-minute run) in the extended
#: tier (``pytest -m extended``, by hand): the validation tier has no room for both
@pytest.fixture(scope="module", params=[pytest.param(2, marks=pytest.mark.validation),
                                        pytest.param(0, marks=pytest.mark.extended)], ids=["fourtakas", "no_ddt"])
def plate_run(request, tmp_path_factory):
    d = tmp_path_factory.mktemp(f"hydro{request.param}")
    xml = hydrostatic_plate(d / "hydro_Def.xml")
    text = open(xml).read().replace(
        '</probes>', '<probe name="force" everysteps="5"><force mk="12" /></probe></probes>')
    open(xml, "w").write(text)
    case = open_case(xml, variables=hydro_vars(across=10, ddt=request.param, tmax=TMAX))
    info = run(case, str(d / "run"), tmax=TMAX, tout=TMAX, vtk=False, echo=lambda s: None)
    return d / "run", case, info


def test_mid_span_deflection_within_5_percent(plate_run):
    out, case, info = plate_run
    w, periods = mid_deflection(out)
    ref = hydrostatic_plate_deflection(HYDRO_CI["E"], HYDRO_CI["nu"], HYDRO_CI["T"], HYDRO_CI["L"], HYDRO_CI["Hw"],
                                       rhos=HYDRO_CI["rhos"])
    err = w / ref - 1
    print(f"mid-span deflection {w:.5e} m over {periods} periods, Euler-Bernoulli {ref:.5e} m: {100 * err:+.2f} %")
    assert periods >= 2
    assert abs(err) < 0.05


def test_coupling_is_sound(plate_run):
    out, case, info = plate_run
    assert info["excluded"] == {"pos": 0, "rho": 0}
    import h5py

    with h5py.File(sorted((out / "hdf5").glob("Part_*.h5"))[-1], "r") as h:
        g = h["particles"]
        pos, typ, mk = g["pos"][...], g["type"][...], g["mk"][...]
    assert np.isfinite(pos).all()
    fluid = pos[typ == 3]
    plate = pos[mk == 12]
    assert len(fluid) == int((case.particles.type == 3).sum())
    # no fluid particle at or below the plate's deformed top layer, column by column
    dp = case.constants.dp
    col = np.rint(plate[:, 0] / dp).astype(int)
    top = np.full(col.max() + 1, -np.inf)
    np.maximum.at(top, col, plate[:, 2])
    fcol = np.clip(np.rint(fluid[:, 0] / dp).astype(int), 0, col.max())
    assert (fluid[:, 2] > top[fcol]).all(), "fluid particles got into or through the plate"
    # the fluid's force on the plate balances the water's weight on average
    f = np.genfromtxt(out / "probes" / "force.csv", delimiter=";", names=True)
    fz, _ = whole_period_mean(f["time_s"], f["fz_0_Nm"], t_start=0.02)
    weight = 1000 * 9.81 * len(fluid) * dp * dp        # the column is L - dp wide (between the walls)
    print(f"mean fluid force on the plate {fz:.3f} N/m, water weight {weight:.3f} N/m")
    assert abs(-fz / weight - 1) < 0.03


def test_post_forces_match_the_run_time_probe(plate_run):
    """``sphflex post forces`` on the snapshots gives the force the run-time probe recorded at the
    same instant (same function; artificial viscosity, no SPS part missing)."""
    from click.testing import CliRunner

    from sphflex.cli import main

    out, case, info = plate_run
    res = CliRunner().invoke(main, ["post", "forces", str(out), "--mk", "12"])
    assert res.exit_code == 0, res.output
    post = np.genfromtxt(out / "forces_mk12.csv", delimiter=";", names=True)
    probe = np.genfromtxt(out / "probes" / "force.csv", delimiter=";", names=True)
    k = np.argmin(np.abs(probe["time_s"] - post["time_s"][-1]))
    assert probe["time_s"][k] == pytest.approx(post["time_s"][-1], abs=1e-9)
    assert post["fz_Nm"][-1] == pytest.approx(probe["fz_0_Nm"][k], rel=1e-6)
    assert post["mx_N_mm"][-1] == pytest.approx(probe["mx_0_N_mm"][k], abs=1e-6 * abs(probe["fz_0_Nm"][k]))
    res = CliRunner().invoke(main, ["post", "forces", str(out), "--mk", "1"])
    assert res.exit_code == 2 and "no boundary or structure particles" in res.output
