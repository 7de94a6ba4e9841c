"""What keeps the output and the cell sort from holding a second copy of the state: snapshots
built one field at a time, and sort spares lent by scratch arrays (docs/performance.md "Memory
per particle in 3-D")."""
import numpy as np
import pytest

from sphflex.cases.model import TYPE_STRUCTURE
from sphflex.runner import open_case
from sphflex.solver.simulation import Simulation
from sphflex.solver.state import Group

from ...fsi_cases import thin_plate_dambreak


def test_sort_borrows_a_scratch_array_of_the_same_shape_as_its_spare():
    n = 7
    g = Group("g", n, np.float64)
    pos = np.arange(3 * n, dtype=np.float64).reshape(n, 3)
    rho = 1000.0 + np.arange(n)
    g.add("pos", (3,), values=pos.copy())   # a group takes its values' buffers as they are
    g.add("vel", (3,), values=-pos)
    g.add("rho", values=rho.copy())
    g.add("id", dtype=np.int64, values=np.arange(n))
    g.add("ace", (3,), scratch=True)        # lends its buffer to the (n, 3) class
    g.add("press", scratch=True)            # ... and this one to the (n,) float64 class
    buffers = {id(g.pos), id(g.vel), id(g.ace)}
    order = np.array([3, 0, 6, 1, 5, 2, 4])
    for _ in range(3):                      # the same buffers go round, nothing new per sort
        g.permute(order)
        pos, rho = pos[order], rho[order]
        np.testing.assert_array_equal(g.pos, pos)
        np.testing.assert_array_equal(g.vel, -pos)
        np.testing.assert_array_equal(g.rho, rho)
        assert {id(g.pos), id(g.vel), id(g.ace)} == buffers
        assert g.ace.shape == (n, 3) and g.press.shape == (n,)
    # only the int64 class (ids) has no scratch array of its shape: it alone keeps a spare
    assert [k[1] for k in g._spare] == ["<i8"]
    np.testing.assert_array_equal(g.id, np.arange(n)[order][order][order])


@pytest.fixture(scope="module")
def plate_sim(tmp_path_factory):
    path = thin_plate_dambreak(tmp_path_factory.mktemp("plate") / "plate_Def.xml", dp=0.01, tmax=0.02)
    sim = Simulation(open_case(path), threads=1)
    for _ in range(5):
        sim.step()
    return sim


def test_snapshot_builds_each_field_when_read_and_refuses_a_stale_read(plate_sim):
    sim = plate_sim
    snap = sim.snapshot()
    assert list(snap) == ["pos", "vel", "rho", "press", "mass", "mk", "type", "id",
                          "disp", "detF", "vonmises", "hgerror", "strain_energy"]
    a, b = snap["pos"], snap["pos"]
    assert a is not b                                  # built on every read, not kept
    np.testing.assert_array_equal(a, b)
    copy = dict(snap)
    ids = copy["id"]
    assert np.all(np.diff(ids) > 0) and len(ids) == len(copy["rho"]) == len(copy["detF"])
    # every particle of the case, each once, in case order; structure fields only on the plate
    st = copy["type"] == TYPE_STRUCTURE
    assert st.any() and np.all(copy["detF"][~st] == 1.0) and np.all(copy["disp"][~st] == 0.0)
    body = sim.bodies[0] if hasattr(sim, "bodies") else sim.backend.bodies[0]
    fields = body.fields()
    rows = np.searchsorted(ids, body.idx[:body.ns])
    np.testing.assert_array_equal(copy["detF"][rows], fields["detF"])
    np.testing.assert_array_equal(copy["disp"][rows], fields["disp"])
    c = sim.case.constants
    np.testing.assert_allclose(copy["press"], c.b * ((copy["rho"] / c.rhop0) ** c.gamma - 1.0))
    sim.step()
    with pytest.raises(RuntimeError, match="before the last step"):
        snap["rho"]
    assert copy["rho"] is not None                     # the dict copy stays
    fresh = sim.snapshot()
    assert not np.array_equal(fresh["pos"], copy["pos"])
