"""Group.make_resizable / append (inlet/outlet zones): arrays as views of capacity buffers that
follow sorts, exclusions, appends beyond the capacity and checkpoint restores, with the values
a plain group would hold."""
import numpy as np

from sphflex.solver.state import Group


def make(n, resizable):
    g = Group("fluid", n, np.float64)
    rng = np.random.default_rng(3)
    g.add("pos", (3,), values=rng.random((n, 3)))
    g.add("rho", values=rng.random(n))
    g.add("id", dtype=np.int64, values=np.arange(n))
    g.add("ace", (3,), scratch=True)
    if resizable:
        g.make_resizable(n + 4)
    return g


def same(a, b):
    for name in ("pos", "rho", "id"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.n == b.n and a.ace.shape == b.ace.shape


def test_resizable_group_behaves_as_a_plain_one():
    plain, rs = make(10, False), make(10, True)
    base = rs.pos.base
    assert rs.capacity == 14 and base is not None and base.shape[0] == 14
    order = np.random.default_rng(1).permutation(10)
    for g in (plain, rs):
        g.permute(order)
        g.keep(np.arange(10) % 3 != 0)
    same(plain, rs)
    # append within the capacity: no buffer moves
    start = rs.append(np.array([0, 2]))
    assert start == 6 and rs.n == 8 and rs.resizes == 0
    np.testing.assert_array_equal(rs.pos[6:], rs.pos[[0, 2]])
    # beyond it: buffers half as large again, values kept
    before = rs.pos.copy()
    rs.append(np.arange(8))
    assert rs.n == 16 and rs.resizes == 1 and rs.capacity >= 16
    np.testing.assert_array_equal(rs.pos[:8], before)
    np.testing.assert_array_equal(rs.id[8:], rs.id[:8])
    assert rs.ace.shape == (16, 3) and rs.pos.flags.c_contiguous
    # a sort and an exclusion after the growth, then a restore of a checkpoint
    order = np.random.default_rng(2).permutation(16)
    rs.permute(order)
    rs.keep(np.arange(16) != 5)
    saved = {name: getattr(rs, name).copy() for name in rs.names}
    rs.append(np.arange(3))
    rs.restore(saved, 15)
    for name in rs.names:
        np.testing.assert_array_equal(getattr(rs, name), saved[name])
    assert rs.n == 15 and rs.ace.shape == (15, 3)
    # arrays added after the group became resizable are views with room too
    rs.add("vel_pre", (3,))
    assert rs.vel_pre.base is not None and rs.vel_pre.base.shape[0] == rs.capacity
