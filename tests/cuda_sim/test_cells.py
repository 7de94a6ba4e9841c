"""The device cell sort (sphflex.cuda.cells) against the CPU's (neighbours.cell_list,
Group.permute, Group.keep), in numba's CUDA simulator: the same order, cellstart, largest cell
and occupied cells exactly, the same arrays after a permutation or a compaction."""
import numpy as np
import pytest
from numba import cuda

from sphflex.cuda import _cuda
from sphflex.cuda import cells as dc
from sphflex.solver.neighbours import Grid, cell_list
from sphflex.solver.state import Group

DP = 0.01
H = 1.5 * DP


def lattice(dim, shape, rng, lo=0.0, jitter=0.3):
    """A jittered lattice of ``shape`` points spaced DP from ``lo`` (y = 0 in 2-D)."""
    axes = [lo + DP * np.arange(k) for k in shape]
    if dim == 2:
        x, z = np.meshgrid(axes[0], axes[1], indexing="ij")
        pos = np.stack([x.ravel(), np.zeros(x.size), z.ravel()], axis=1)
    else:
        x, y, z = np.meshgrid(*axes, indexing="ij")
        pos = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    pos = pos + jitter * DP * rng.uniform(-1, 1, pos.shape)
    if dim == 2:
        pos[:, 1] = 0.0
    return pos[rng.permutation(len(pos))]


def domain(dim, lo, hi):
    lo = np.array(lo, dtype=float)
    hi = np.array(hi, dtype=float)
    if dim == 2:
        lo[1] = hi[1] = 0.0
    return lo, hi


def on_borders(grid, rng, k):
    """``k`` points exactly on cell borders (multiples of the cell size from the origin)."""
    ix = rng.integers(0, grid.n, size=(k, 3))
    pos = grid.origin + ix * grid.cell
    if grid.dim == 2:
        pos[:, 1] = 0.0
    return pos


def check_sort(grid, pos, dcells=None):
    d = dcells or dc.DeviceCells(grid)
    order, cellstart, most, occ = d.sort(cuda.to_device(pos), occupied=True)
    ref = cell_list(grid, pos)
    np.testing.assert_array_equal(order.copy_to_host(), ref.order)
    np.testing.assert_array_equal(cellstart.copy_to_host(), ref.cellstart)
    assert most == ref.most
    np.testing.assert_array_equal(occ.copy_to_host(), ref.occupied)
    o2, c2, m2, none = d.sort(cuda.to_device(pos))          # occupied is optional
    assert none is None and m2 == ref.most
    np.testing.assert_array_equal(o2.copy_to_host(), ref.order)
    return ref


def test_sort_2d_random_with_borders_and_outside():
    rng = np.random.default_rng(11)
    lo, hi = domain(2, (0, 0, 0), (0.6, 0, 0.4))
    g = Grid(lo, hi, 2 * H, 2)
    assert 150 < g.ncells < 400
    pos = np.concatenate([rng.uniform(lo, hi, (120, 3)), lattice(2, (12, 12), rng, lo=0.2), on_borders(g, rng, 60),
                          [[-0.05, 0, 0.1], [0.4, 0, 0.5], [0.1, 0, -1.0]]])   # clamped into the grid
    pos[:, 1] = 0.0
    pos = pos[rng.permutation(len(pos))]
    ref = check_sort(g, pos)
    assert len(ref.occupied) < g.ncells                   # some cells are empty


def test_sort_3d_lattice_and_float32():
    rng = np.random.default_rng(12)
    pos = lattice(3, (7, 6, 7), rng, lo=0.005)
    lo, hi = domain(3, (0, 0, 0), (0.21, 0.15, 0.18))
    g = Grid(lo, hi, 2 * H, 3)
    assert 100 < g.ncells < 400
    check_sort(g, pos)
    check_sort(g, pos.astype(np.float32))                # cells in the position dtype


def test_sort_empty_cells_crowded_cell_and_growth():
    rng = np.random.default_rng(13)
    lo, hi = domain(2, (0, 0, 0), (0.4, 0, 0.3))
    g = Grid(lo, hi, 2 * H, 2)
    d = dc.DeviceCells(g)
    sparse = rng.uniform((0.1, 0, 0.1), (0.15, 0, 0.14), (40, 3))       # most cells empty
    sparse[:, 1] = 0
    check_sort(g, sparse, d)
    crowd = np.concatenate([np.tile([[0.2, 0.0, 0.2]], (150, 1)), rng.uniform(lo, hi, (90, 3))])
    crowd[:, 1] = 0
    crowd = crowd[rng.permutation(len(crowd))]
    ref = check_sort(g, crowd, d)                         # the same scratch, grown
    assert ref.most >= 150
    check_sort(g, sparse[:0], d)                          # no particles
    check_sort(g, sparse[:1], d)


def test_scan_multi_block():
    """~5,000 entries at the production block size (several blocks and two levels), and every
    mode through a deep recursion (five levels) with tiny blocks."""
    rng = np.random.default_rng(14)
    n = 5000
    vals = rng.integers(0, 7, n).astype(np.int64)
    vals[rng.random(n) < 0.4] = 0
    sc = dc.ScanScratch()
    assert sc.tpb == _cuda.THREADS and len(sc.get(n)) == 2
    src = cuda.to_device(vals)
    most = cuda.to_device(np.zeros(1, dtype=np.int64))
    dc.scan(src, n, src, dc.VALUE, most=most, scratch=sc)          # in place, with the maximum
    np.testing.assert_array_equal(src.copy_to_host(), np.cumsum(vals))
    assert most.copy_to_host()[0] == vals.max()
    tiny = dc.ScanScratch(tpb=2, items=2)
    m = 301
    v = vals[:m]
    assert len(tiny.get(m)) == 5                          # 301 -> 76 -> 19 -> 5 -> 2 -> 1 blocks
    out = cuda.device_array(m, dtype=np.int64)
    most = cuda.to_device(np.zeros(1, dtype=np.int64))
    dc.scan(cuda.to_device(v), m, out, dc.VALUE, most=most, scratch=tiny)
    np.testing.assert_array_equal(out.copy_to_host(), np.cumsum(v))
    assert most.copy_to_host()[0] == v.max()
    dc.scan(cuda.to_device(v.astype(np.int8)), m, out, dc.ZERO, scratch=tiny)
    np.testing.assert_array_equal(out.copy_to_host(), np.cumsum(v == 0))
    steps = np.concatenate([[0], np.cumsum(v)])
    dc.scan(cuda.to_device(steps), m, out, dc.STEP, scratch=tiny)
    np.testing.assert_array_equal(out.copy_to_host(), np.cumsum(v != 0))


def host_group(n, rng, dtype=np.float64):
    g = Group("fluid", n, dtype)
    g.add("pos", (3,), values=rng.uniform(0, 0.2, (n, 3)))
    g.add("vel", (3,), values=rng.normal(size=(n, 3)))
    g.add("rho", values=1000 + rng.normal(size=n))
    g.add("tau", (6,), values=rng.normal(size=(n, 6)))
    g.add("id", dtype=np.int64, values=rng.permutation(n))
    g.add("mk", dtype=np.int32, values=rng.integers(0, 9, n))
    g.add("type", dtype=np.int8, values=rng.integers(0, 3, n))
    g.add("press", scratch=True)
    g.add("ace", (3,), scratch=True)
    return g


def assert_same(dg, hg):
    assert dg.n == hg.n and dg.names == hg.names
    for name in hg.names:
        ref = getattr(hg, name)
        got = dg.to_host(name)
        assert got.dtype == ref.dtype and got.shape == ref.shape, name
        np.testing.assert_array_equal(got, ref, err_msg=name)
    for name in ("press", "ace"):
        assert getattr(dg, name).shape == getattr(hg, name).shape


@pytest.mark.parametrize("mixed", [False, True])
def test_permute_and_compact_equal_group(mixed):
    rng = np.random.default_rng(15 + mixed)
    n = 257
    hg = host_group(n, rng, np.float32 if mixed else np.float64)
    if mixed:           # float64 positions, float32 otherwise
        hg.add("pos", (3,), dtype=np.float64, values=rng.uniform(0, 0.2, (n, 3)))
    dg = dc.DeviceGroup.from_group(hg)
    lo, hi = domain(3, (0, 0, 0), (0.2, 0.2, 0.2))
    grid = Grid(lo, hi, 0.04, 3)
    cells = dc.DeviceCells(grid)
    order, _, _, _ = cells.sort(dg.pos)
    ref = cell_list(grid, hg.pos)
    np.testing.assert_array_equal(order.copy_to_host(), ref.order)
    hg.permute(ref.order)
    dg.permute(order)
    assert_same(dg, hg)
    code = np.zeros(n, dtype=np.int8)
    code[rng.choice(n, 40, replace=False)] = rng.integers(1, 5, 40)
    m = dg.keep(cuda.to_device(code))
    hg.keep(code == 0)
    assert m == n - 40 == hg.n
    assert_same(dg, hg)
    # a permutation after the compaction reuses the larger spares
    order, _, _, _ = cells.sort(dg.pos)
    ref = cell_list(grid, hg.pos)
    hg.permute(ref.order)
    dg.permute(order)
    assert_same(dg, hg)
    assert dg.keep(cuda.to_device(np.zeros(m, dtype=np.int8))) == m     # nothing to drop
    assert_same(dg, hg)
