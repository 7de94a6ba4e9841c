"""Particle shifting (sphflex/solver/shifting.py, Lind et al. JCP 2012): the concentration
gradient and divergence of position on a lattice, the direction and size of a shift, the
free-surface rule of ShiftTFS, and the check the issue asks for: on the Poiseuille channel
(an exact steady solution) shifting reduces the particle disorder measurably while the flow
stays within 1.5 % of the parabola (closer to it than without shifting)."""
import glob
import os

import numpy as np
import pytest

from sphflex.post import channel as ch
from sphflex.runner import open_case, run
from sphflex.solver.simulation import Simulation

from ...conftest import CASES, weightless_head

BOX = weightless_head(10) + """<geometry><definition dp="0.05"><pointmin x="-0.5" y="0" z="-0.5" /><pointmax x="1.5" y="0" z="1.5" /></definition>
<commands><mainlist>
<setmkfluid mk="0" /><drawbox><boxfill>solid</boxfill><point x="0" y="-1" z="0" /><size x="1" y="2" z="1" /></drawbox>
</mainlist></commands></geometry></casedef>
<execution><parameters>
<parameter key="StepAlgorithm" value="2" /><parameter key="Visco" value="0" />
<parameter key="Shifting" value="{mode}" /><parameter key="ShiftCoef" value="-2" /><parameter key="ShiftTFS" value="{tfs}" />
<parameter key="TimeMax" value="1" /><parameter key="TimeOut" value="0.1" />
</parameters></execution></case>"""


def lattice_sim(tmp_path, mode=3, tfs=0.0):
    path = tmp_path / f"box{mode}_{tfs}.xml"
    path.write_text(BOX.format(mode=mode, tfs=tfs))
    sim = Simulation(open_case(str(path)), threads=1)
    be = sim.backend
    be.sort_fluid(0.0)
    return sim, be


def test_lattice_has_no_gradient_and_full_divergence(tmp_path):
    sim, be = lattice_sim(tmp_path)
    be.shifting_gradient(0.0)
    f = be.fluid
    h = sim.case.constants.h
    inner = np.all((f.pos[:, [0, 2]] > 0.15) & (f.pos[:, [0, 2]] < 0.85), axis=1)
    assert np.abs(f.shiftgrad[inner]).max() * h < 1e-12
    # div r = dim inside (Wendland on a dp lattice, h = sqrt(2) dp: within 1 %)
    np.testing.assert_allclose(f.divr[inner], 2.0, rtol=0.01)
    # at the free surface it falls to about half
    corner = np.argmin(f.pos[:, 0] + f.pos[:, 2])
    assert f.divr[corner] < 1.0


def test_a_displaced_particle_is_shifted_back(tmp_path):
    sim, be = lattice_sim(tmp_path)
    f = be.fluid
    dp = 0.05
    i = int(np.argmin(np.sum((f.pos - [0.5, 0, 0.5]) ** 2, axis=1)))
    f.pos[i, 0] += 0.3 * dp              # crowds its right-hand neighbour
    f.vel[:] = 0.0
    f.vel[i, 0] = 1.0                    # |v| scales the shift
    be.sort_fluid(0.0)
    i = int(np.argmin(np.sum((f.pos - [0.5 + 0.3 * dp, 0, 0.5]) ** 2, axis=1)))
    be.shifting_gradient(0.0)
    assert f.shiftgrad[i, 0] > 0 and abs(f.shiftgrad[i, 2]) < 1e-9 * abs(f.shiftgrad[i, 0])
    x0 = f.pos[i, 0]
    dt = 1e-3
    longest = be.shift(dt)
    h = sim.case.constants.h
    # dr = ShiftCoef h |v| dt grad C, ShiftCoef = -2: back to the left
    assert f.pos[i, 0] - x0 == pytest.approx(-2.0 * h * 1.0 * dt * f.shiftgrad[i, 0], rel=1e-12)
    assert longest == pytest.approx(abs(f.pos[i, 0] - x0), rel=1e-12)
    others = np.ones(f.n, dtype=bool)
    others[i] = False
    assert np.all(f.shiftlen[others] == 0.0)       # no velocity, no shift


def test_free_surface_particles_are_not_shifted(tmp_path):
    """ShiftTFS = 1.5: particles with div r < 1.5 (the free surface) stay; the others move."""
    sim, be = lattice_sim(tmp_path, mode=3, tfs=1.5)
    f = be.fluid
    f.vel[:] = [1.0, 0.0, 0.0]
    top = np.isclose(f.pos[:, 2], f.pos[:, 2].max()) & (f.pos[:, 0] > 0.2) & (f.pos[:, 0] < 0.8)
    j = np.nonzero(top)[0][3]
    f.pos[j, 0] += 0.2 * 0.05            # a surface particle out of place along the surface
    be.sort_fluid(0.0)
    be.shifting_gradient(0.0)
    surf = f.divr < 1.5
    assert 0 < surf.sum() < f.n
    before = f.pos.copy()
    be.shift(1e-3)
    d = f.pos - before
    assert np.all(d[surf] == 0.0)
    assert np.abs(d[~surf]).max() > 0


def test_advanced_shifting_is_refused(tmp_path):
    path = tmp_path / "box4.xml"
    path.write_text(BOX.format(mode=4, tfs=0))
    from sphflex.cases.runnable import run_problems

    msgs = [str(e) for e in run_problems(open_case(str(path)))]
    assert any("Shifting = 4" in m and "use 3" in m for m in msgs), msgs


@pytest.fixture(scope="module")
def channels(tmp_path_factory):
    """The Poiseuille channel at 20 across to t = 5 s, without and with shifting (mode 3)."""
    tmp = tmp_path_factory.mktemp("chan")
    text = open(os.path.join(CASES, "channel_inout2d.xml")).read()
    anchor = '<parameter key="DtAllParticles"'
    assert anchor in text
    out = {}
    for mode in (0, 3):
        xml = tmp / f"chan{mode}.xml"
        xml.write_text(text.replace(anchor, f'<parameter key="Shifting" value="{mode}" />'
                                            f'<parameter key="ShiftCoef" value="-2" />{anchor}'))
        d = str(tmp / f"run{mode}")
        run(open_case(str(xml), dp=0.05), d, tmax=5.0, tout=0.25, vtk=False, echo=lambda s: None)
        out[mode] = d
    return out


def test_channel_inout_flux_and_profile(channels):
    """The quick version of the inlet/outlet validation (20 across; the resolution study is in
    the validation tier): flux within 2 % of the imposed inflow, the core profile within 3 % of
    the parabola, no void or clump next to the zones, no particle lost."""
    res = ch.channel_errors(channels[0], t_from=3.0)
    assert abs(res["flux_error"]) < 0.02, res
    assert res["core_error"] < 0.03, res
    lo, hi = res["zone_band_ratio"]
    assert lo > 0.9 and hi < 1.1, res
    assert res["min_distance"] > 0.7, res
    assert res["lost"] == 0 and res["min_count_ratio"] > 0.97, res


def test_shifting_reduces_disorder_and_keeps_the_flow(channels):
    plain = ch.channel_errors(channels[0], t_from=3.0)
    shifted = ch.channel_errors(channels[3], t_from=3.0)
    # the flow: the flux within 1 % of the unshifted run's (the estimate is noisy to ~0.5 %); the
    # profile within 2.5 % of Umax of it everywhere and within 1.5 % of the parabola (measured:
    # at most 2.0 % apart, next to the walls, where the unshifted run is 3.0 % off the parabola
    # and the shifted one 1.05 %; core 0.43 % and 0.37 %)
    assert abs(shifted["flux_error"] - plain["flux_error"]) < 0.01
    np.testing.assert_allclose(shifted["profile_u"], plain["profile_u"], atol=0.025)
    z = np.asarray(shifted["profile_z"])
    np.testing.assert_allclose(shifted["profile_u"], ch.poiseuille(z, 1.0, 0.0, 1.0), atol=0.015)
    assert shifted["core_error"] < 0.01

    def last(d):
        t, dp, snap = ch._read(sorted(glob.glob(os.path.join(d, "hdf5", "Part_*.h5")))[-1])
        return ch.disorder(snap, dp, (0.3, 2.7, 0.15, 0.85))

    (s0, m0), (s1, m1) = last(channels[0]), last(channels[3])
    # measured at 20 across: std of the nearest-neighbour distance 0.0087 dp -> 0.0015 dp
    assert s1 < 0.5 * s0, (s0, s1)
    assert m1 >= m0


def test_channel_errors_of_frames_are_those_of_the_run(channels):
    """``frames=`` (another code's output, e.g. DualSPHysics' CSV parts) measures as the run's own
    snapshots do."""
    from sphflex.post.measure import snapshots

    own = ch.channel_errors(channels[0], t_from=3.0)
    given = ch.channel_errors(None, t_from=3.0, frames=(ch._read(p) for p in snapshots(channels[0])))
    for key in ("flux_error", "core_error", "centre_error", "zone_band_ratio", "min_distance", "samples"):
        assert given[key] == own[key], key
