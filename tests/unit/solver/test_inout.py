"""Inlet/outlet zones (sphflex/cases/inout.py, sphflex/solver/openbc.py): the zones of the
channel case, particle creation and removal with unique ids and consistent counts, imposed
velocity and density, resume bit for bit (the channel's flux and profile: test_shifting.py)."""
import os

import h5py
import numpy as np
import pytest

from sphflex.cases.inout import read_inout
from sphflex.post import channel as ch
from sphflex.runner import open_case
from sphflex.solver.simulation import Simulation

from ...conftest import CASES, weightless_head
from ..io.test_resume import resumed, same_run

CHANNEL = os.path.join(CASES, "channel_inout2d.xml")


@pytest.fixture(scope="module")
def coarse():
    return open_case(CHANNEL, dp=0.1)


def test_zones_of_the_channel(coarse):
    io = read_inout(coarse)
    dp = 0.1
    inlet, outlet = io.zones
    assert io.determlimit == 1e-3 and io.extrapolatemode == 3
    np.testing.assert_allclose(inlet.normal, [1, 0, 0])
    np.testing.assert_allclose(outlet.normal, [-1, 0, 0])
    # the mkfluid particles are the first layer; the interface lies dp/2 ahead of them
    assert inlet.origin[0] == pytest.approx(0.5 * dp) and outlet.origin[0] == pytest.approx(3.0 - 0.5 * dp)
    assert len(inlet.seeds) == len(outlet.seeds) == 9          # z = dp .. H - dp
    assert inlet.layers == 4 and inlet.depth == pytest.approx(4 * dp)
    assert (inlet.vel_mode, inlet.profile, inlet.rhop_mode, inlet.refilling, inlet.treatment) == (1, 3, 2, 0, 2)
    assert (outlet.vel_mode, outlet.rhop_mode, outlet.refilling, outlet.treatment) == (2, 0, 2, 1)
    # the parabola through (0, 0), (H/2, Umax), (H, 0), ramped over 0.5 s
    z = np.array([0.0, 0.25, 0.5, 1.0])
    np.testing.assert_allclose(inlet.velocity(1.0, z), [0, 0.75, 1.0, 0], atol=1e-12)
    np.testing.assert_allclose(inlet.velocity(0.25, z), [0, 0.375, 0.5, 0], atol=1e-12)


def test_layers_made_at_the_start_and_ids_unique(coarse):
    sim = Simulation(coarse)
    f = sim.backend.fluid
    nfluid = sum(b.count for b in coarse.blocks if b.kind == "fluid")
    assert f.n == nfluid + 2 * 9 * 3                # 3 more layers behind each zone's first
    assert np.count_nonzero(f.zone == 0) == np.count_nonzero(f.zone == 1) == 9 * 4
    assert len(np.unique(f.id)) == f.n
    new = f.id >= len(coarse.particles.mk)
    assert new.sum() == 2 * 9 * 3 and np.all(f.zone[new] >= 0)
    # behind the interface, on the lattice
    x = f.pos[f.zone == 0, 0]
    np.testing.assert_allclose(np.unique(np.round(x, 9)), [-0.3, -0.2, -0.1, 0.0])


def test_counts_stay_consistent_and_velocities_are_imposed(coarse):
    sim = Simulation(coarse)
    f = sim.backend.fluid
    n0 = f.n
    ids_seen = set(f.id.tolist())
    io = sim.backend.inout
    for _ in range(6):
        sim.advance(sim.time + 0.25)
        c = io.counts
        assert f.n == n0 + c["created"] - c["removed_back"] - c["removed_input"] - c["removed_zsurf"] \
            - sim.excluded["pos"] - sim.excluded["rho"]
        assert len(np.unique(f.id)) == f.n
        # ids of particles made during the run are new ones, never reused
        made = set(f.id.tolist()) - ids_seen
        assert all(i >= len(coarse.particles.mk) for i in made)
        ids_seen |= made
        # every inlet column is full (no void at the zone): 4 particles each
        cols = np.bincount(f.col[f.zone == 0], minlength=9)
        assert cols.min() >= 3 and cols.max() <= 5, cols
    assert c["created"] > 0 and c["released"] > 0 and c["converted"] > 0 and c["removed_back"] > 0
    # the inlet's particles move with the imposed parabola (t > 0.5 s: steady)
    z0 = f.zone == 0
    u = ch.poiseuille(f.pos[z0, 2], 1.0, 0.0, 1.0)
    np.testing.assert_allclose(f.vel[z0, 0], u, atol=1e-12)
    assert np.all(f.vel[z0, 2] == 0)
    # the outlet's density is imposed (rhop0), its velocity extrapolated (outflow)
    z1 = f.zone == 1
    assert np.all(f.rho[z1] == 1000.0)
    assert np.mean(f.vel[z1, 0]) > 0.3
    # snapshots carry the particles made during the run
    snap = sim.snapshot()
    assert len(snap["id"]) == f.n + sim.backend.bound.n
    assert set(np.unique(snap["zone"])) == {-1, 0, 1}
    assert np.all(snap["mass"][snap["type"] == 3] == coarse.constants.massfluid)
    assert {1, 2} <= set(np.unique(snap["mk"][snap["type"] == 3]).tolist()) <= {1, 2, 3}


@pytest.mark.parametrize("scheme", [2, 1])
def test_resume_bit_for_bit(tmp_path, scheme):
    text = open(CHANNEL).read()
    old = '<parameter key="StepAlgorithm" value="2"'
    assert old in text
    xml = tmp_path / "chan.xml"
    xml.write_text(text.replace(old, f'<parameter key="StepAlgorithm" value="{scheme}"'))
    case = open_case(str(xml), dp=0.1)
    whole, part = resumed(case, tmp_path, 0.4, 0.8, 0.2)
    same_run(whole, part)
    with h5py.File(os.path.join(part, "restart.h5")) as f:
        assert f["fluid"].attrs["n"] == len(f["fluid/id"])


# the Poiseuille channel's flux and profile (the quick version of the validation): with and
# without shifting in test_shifting.py


def test_gauges_and_probes_work_with_zones(tmp_path):
    """A velocity gauge at the channel's centre reads the parabola's peak, and a force gauge on the
    wall runs, while the zones make and remove particles (20 across, to t = 2.5 s)."""
    text = open(CHANNEL).read()
    gauges = """<gauges><default><output value="true" /><computedt value="0.05" /><outputdt value="0.05" /></default>
        <velocity name="centre"><point x="1.5" y="0" z="0.5" /></velocity>
        <force name="wall"><target mkbound="0" /></force></gauges>
        <inout>"""
    xml = tmp_path / "chan.xml"
    xml.write_text(text.replace("<inout>", gauges, 1))
    out = tmp_path / "run"
    from sphflex.runner import run

    info = run(open_case(str(xml), dp=0.05), str(out), tmax=2.5, tout=0.5, vtk=False, echo=lambda s: None)
    assert info["status"] == "finished" and info["inout"]["created"] > 0
    g = np.genfromtxt(out / "GaugesVel_centre.csv", delimiter=";", names=True)
    late = g[g[g.dtype.names[0]] > 2.0]
    assert len(late) > 5
    ux = late[[n for n in g.dtype.names if n.lower().startswith("velx")][0]]
    np.testing.assert_allclose(ux, 1.0, atol=0.05)
    assert os.path.exists(out / "GaugesForce_wall.csv")


CHANNEL_3D = weightless_head(20) + """<geometry><definition dp="0.05"><pointmin x="-0.5" y="-0.3" z="-0.3" /><pointmax x="1.5" y="0.7" z="0.7" /></definition>
<commands><mainlist>
<setmkfluid mk="0" /><drawbox><boxfill>solid</boxfill><point x="0" y="0" z="0" /><size x="1" y="0.4" z="0.4" /></drawbox>
<setmkfluid mk="1" /><drawbox><boxfill>left</boxfill><point x="0" y="0" z="0" /><size x="1" y="0.4" z="0.4" /></drawbox>
<setmkfluid mk="2" /><drawbox><boxfill>right</boxfill><point x="0" y="0" z="0" /><size x="1" y="0.4" z="0.4" /></drawbox>
<setmkbound mk="0" /><drawbox><boxfill>top | bottom | front | back</boxfill><point x="-0.4" y="0" z="0" />
<size x="1.8" y="0.4" z="0.4" /><layers vdp="0,1,2" /></drawbox>
</mainlist></commands></geometry></casedef>
<execution><special><inout><determlimit value="1e-3" />
<inoutzone><refilling value="0" /><inputtreatment value="2" /><layers value="4" />
<zone3d><particles mkfluid="1" direction="right" /></zone3d>
<imposevelocity mode="0"><velocity v="0.5" /></imposevelocity><imposerhop mode="2" /></inoutzone>
<inoutzone><refilling value="2" /><inputtreatment value="1" /><layers value="4" />
<zone3d><particles mkfluid="2" direction="left" /></zone3d>
<imposevelocity mode="2" /><imposerhop mode="0" /></inoutzone>
</inout></special>
<parameters><parameter key="StepAlgorithm" value="2" /><parameter key="Kernel" value="2" />
<parameter key="ViscoTreatment" value="2" /><parameter key="Visco" value="0.01" />
<parameter key="DensityDT" value="1" /><parameter key="DensityDTvalue" value="0.1" />
<parameter key="TimeMax" value="0.4" /><parameter key="TimeOut" value="0.1" /></parameters></execution></case>"""


def test_zones_in_3d(tmp_path):
    """A square duct in 3-D, a uniform inlet (velocity 0.5 m/s) and an extrapolated outlet: the
    zones' layers are made, particles are released, converted and removed, the counts add up and
    the flow through the middle is the inlet's (0.4 s, 7 x 7 columns)."""
    xml = tmp_path / "duct.xml"
    xml.write_text(CHANNEL_3D)
    case = open_case(str(xml))
    sim = Simulation(case, threads=1)
    f = sim.backend.fluid
    io = sim.backend.inout
    assert [len(z.seeds) for z in io.io.zones] == [49, 49]
    n0 = f.n
    sim.advance(0.4)
    c = io.counts
    assert c["released"] > 0 and c["created"] > 0 and c["converted"] > 0
    assert f.n == n0 + c["created"] - c["removed_back"] - c["removed_input"] - sim.excluded["pos"] \
        - sim.excluded["rho"]
    assert len(np.unique(f.id)) == f.n
    inlet = f.zone == 0
    np.testing.assert_allclose(f.vel[inlet], np.tile([0.5, 0, 0], (inlet.sum(), 1)), atol=1e-12)
    mid = (f.zone < 0) & (np.abs(f.pos[:, 0] - 0.5) < 0.1)
    assert 0.35 < np.mean(f.vel[mid, 0]) < 0.65


def test_ghost_node_extrapolation_is_exact_for_linear_fields(coarse):
    """First order (determlimit 1e-3): with the fluid's density and velocity linear in x and z,
    a zone particle takes the field's value at its own position (the ghost node's value plus
    the gradient times the offset; a sign error there would not show in a uniform channel).
    Zeroth order (determlimit 1e+3) gives the Shepard mean at the ghost node instead."""
    case = open_case(CHANNEL, dp=0.05)
    sim = Simulation(case)
    b = sim.backend
    f, io = b.fluid, b.inout
    rho = lambda x, z: 1000.0 + 2.0 * x + 3.0 * z          # noqa: E731
    ux = lambda x, z: 1.0 + 0.5 * x + 0.2 * z               # noqa: E731
    uz = lambda x, z: 0.1 * x - 0.3 * z                     # noqa: E731
    fl = f.zone < 0
    x, z = f.pos[fl, 0].astype(float), f.pos[fl, 2].astype(float)
    f.rho[fl], f.vel[fl, 0], f.vel[fl, 2] = rho(x, z), ux(x, z), uz(x, z)
    for zone in io.io.zones:                 # both extrapolated, to test the two sides at once
        zone.vel_mode = zone.rhop_mode = 2
    io.vmode[:] = 2
    io.rmode[:] = 2
    b.sort_fluid(0.0)
    f, io = b.fluid, b.inout                 # the sort may reorder the group in place
    b.inout_impose(0.0)
    zrows = np.nonzero(f.zone >= 0)[0]
    xz, zz = f.pos[zrows, 0].astype(float), f.pos[zrows, 2].astype(float)
    # rows whose ghost node has the full kernel support inside the fluid (away from the walls)
    inner = (zz > 0.15) & (zz < 0.85)
    assert inner.sum() > 40
    np.testing.assert_allclose(f.rho[zrows][inner], rho(xz, zz)[inner], rtol=0, atol=1e-6)
    np.testing.assert_allclose(f.vel[zrows, 0][inner], ux(xz, zz)[inner], rtol=0, atol=1e-8)
    np.testing.assert_allclose(f.vel[zrows, 2][inner], uz(xz, zz)[inner], rtol=0, atol=1e-8)
