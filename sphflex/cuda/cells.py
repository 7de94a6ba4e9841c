"""The cell sort on the device: cell indices, a stable counting sort, permutation and compaction.

The result equals the CPU's (:func:`sphflex.solver.neighbours.cell_list`, ``Group.permute``,
``Group.keep``) exactly: the same ``order`` (particles listed by cell, those of one cell in
increasing index order), ``cellstart`` (``ncells + 1`` entries), largest cell population
``most`` and occupied-cell list.

How the sort stays deterministic (no result depends on the order in which atomics run):

1. ``cells[i]``: the formula of ``compute_cells``, in the position dtype. (The float-to-integer
   conversion differs only beyond the int64 range: the GPU saturates, x86 gives INT64_MIN, so a
   particle at +inf would land in the last cell of a row here and the first on the CPU; the
   checks exclude non-finite particles before the next sort.)
2. Histogram: ``slot[i] = atomic.add(cellstart, cells[i] + 1, 1)``. The *counts* are
   order-free integers; the *slots* (the order of arrival) are not, and are used only to find a
   free place in step 4.
3. Inclusive scan of the counts in place (``cellstart[1:]``), a multi-block scan: each block
   scans ``THREADS * ITEMS`` entries (each thread its ``ITEMS`` consecutive ones, the thread
   totals in shared memory) and writes its total; the block totals are scanned by the same
   kernel (one level per factor 1024 at 128 threads x 8 items: 3 levels up to a billion
   cells), and each entry gets the scanned total of the blocks before its own. The largest
   count goes to ``most`` by integer ``atomic.max`` (shared memory, then one per block).
4. Scatter: ``tmp[cellstart[c] + slot[i]] = i`` puts each cell's particles into its segment,
   in arrival order.
5. Stable rank: the thread of segment entry ``k`` (particle ``p``) counts the entries of its
   segment with a smaller particle index, ``r``, and writes ``order[cellstart[c] + r] = p``.
   This is the arrival-order-free placement: a segment's final order is increasing index
   whatever order step 2 saw. Work per particle is the length of its cell (~10-60 particles
   for cells of 2h); a crowded cell costs ``m^2`` reads in all but spread over its ``m``
   threads (an insertion sort per cell would serialise them in one thread).
6. Occupied cells (optional): the flags ``cellstart[c+1] != cellstart[c]`` scanned, each
   occupied cell written at its rank; their number comes back with ``most``.

Compaction (``Group.keep`` after ``_check_fluid``) is a stream compaction by the same scan:
the flags ``code == 0`` scanned, each survivor copied to its rank, so survivors keep their
order and the new count is the last scan entry (the one host read of a compaction; a sort
reads two integers, ``most`` and the number of occupied cells).

Arrays of a group are permuted and compacted by gathers into spare arrays whose references are
then swapped (double buffering, nothing goes through the host). Integer index arrays are int64,
as the CPU's.
"""
from __future__ import annotations

import numpy as np
from numba import cuda, int64, types

from . import _cuda

#: scan modes: the scanned value is the entry itself, ``entry == 0`` (survivors of a check),
#: or ``entry[i+1] != entry[i]`` (occupied cells of a ``cellstart`` array)
VALUE, ZERO, STEP = 0, 1, 2


# -- kernels --------------------------------------------------------------------------------
def make_cells(PT):
    """``compute_cells``: the clamped cell ``cx + ncx (cy + ncy cz)`` of each particle, in the
    position type ``PT``."""

    def cells_k(pos, origin, inv_cell, ncx, ncy, ncz, out):
        i = cuda.grid(1)
        if i < pos.shape[0]:
            cx = int((pos[i, 0] - origin[0]) * inv_cell)
            cy = int((pos[i, 1] - origin[1]) * inv_cell)
            cz = int((pos[i, 2] - origin[2]) * inv_cell)
            cx = min(max(cx, 0), ncx - 1)
            cy = min(max(cy, 0), ncy - 1)
            cz = min(max(cz, 0), ncz - 1)
            out[i] = cx + ncx * (cy + ncy * cz)

    return cells_k


def make_clear():
    """Zero ``cellstart`` (``n`` entries) and the two sort statistics (``most``, ``nocc``)."""

    def clear_k(cellstart, n, stats):
        i = cuda.grid(1)
        if i < n:
            cellstart[i] = 0
        if i < 2:
            stats[i] = 0

    return clear_k


def make_histogram():
    """Count the particles of each cell into ``cellstart[c + 1]``; ``slot[i]`` is the count
    before particle ``i`` arrived (its free place within the cell, in arrival order)."""

    def histogram_k(cells, n, cellstart, slot):
        i = cuda.grid(1)
        if i < n:
            slot[i] = cuda.atomic.add(cellstart, cells[i] + 1, 1)

    return histogram_k


#: entries scanned per thread: a block scans ``THREADS * ITEMS`` entries
ITEMS = 8


def make_scan_block(MODE, WITH_MAX, TPB, NI):
    """One level of the inclusive scan: block ``b`` scans the ``TPB * NI`` entries from
    ``b TPB NI`` of the value ``MODE`` makes of ``src`` into ``dst`` (which may be ``src``) and
    writes its total to ``sums[b]``; with ``WITH_MAX`` the largest value goes to ``most[0]``
    (``atomic.max`` of integers).

    Each thread sums its ``NI`` consecutive entries, the block scans the ``TPB`` thread totals
    in shared memory (Hillis-Steele, double-buffered: ``log2 TPB`` steps of one barrier), and
    each thread writes its running sums from its exclusive prefix (re-reading its entries: no
    local array). ``TPB`` is a power of two."""
    if TPB & (TPB - 1):
        raise ValueError("the scan needs a power-of-two block size")

    def value(src, i):
        if MODE == VALUE:
            return src[i]
        if MODE == ZERO:
            return 1 if src[i] == 0 else 0
        return 1 if src[i + 1] != src[i] else 0

    val = cuda.jit(device=True)(value)

    def scan_block_k(src, n, dst, sums, most):
        t = cuda.threadIdx.x
        b = cuda.blockIdx.x
        base = (b * TPB + t) * NI
        sh = cuda.shared.array((2, TPB), int64)
        mx = cuda.shared.array(1, int64)
        if WITH_MAX and t == 0:
            mx[0] = 0
        acc = 0
        m = 0
        for j in range(NI):
            if base + j < n:
                v = val(src, base + j)
                acc += v
                if v > m:
                    m = v
        sh[0, t] = acc
        cuda.syncthreads()
        if WITH_MAX:
            cuda.atomic.max(mx, 0, m)      # shared-memory integer maximum: order-free
        p = 0
        off = 1
        while off < TPB:
            u = sh[p, t]
            if t >= off:
                u += sh[p, t - off]
            sh[1 - p, t] = u
            cuda.syncthreads()
            p = 1 - p
            off *= 2
        run = sh[p, t] - acc                # the sum of the entries before this thread's
        for j in range(NI):
            i = base + j
            if i < n:
                run += val(src, i)
                dst[i] = run
        if t == TPB - 1:
            sums[b] = sh[p, t]
        if WITH_MAX and t == 0:
            cuda.atomic.max(most, 0, mx[0])

    return scan_block_k


def make_add_back(TPB, NI):
    """Add the scanned total of the blocks before scan block ``i // (TPB NI)`` to entry ``i``
    (one thread per entry, any launch shape)."""

    def add_back_k(dst, n, sums):
        i = cuda.grid(1)
        if i < n:
            b = i // (TPB * NI)
            if b > 0:
                dst[i] += sums[b - 1]

    return add_back_k


def make_scatter():
    """``tmp[cellstart[c] + slot[i]] = i``: each particle into its cell's segment."""

    def scatter_k(cells, slot, cellstart, n, tmp):
        i = cuda.grid(1)
        if i < n:
            tmp[cellstart[cells[i]] + slot[i]] = i

    return scatter_k


def make_rank():
    """The stable placement: particle ``p = tmp[k]`` goes to the start of its cell plus the
    number of particles of the cell with a smaller index."""

    def rank_k(tmp, cells, cellstart, n, order):
        k = cuda.grid(1)
        if k < n:
            p = tmp[k]
            c = cells[p]
            s = cellstart[c]
            e = cellstart[c + 1]
            r = 0
            for q in range(s, e):
                if tmp[q] < p:
                    r += 1
            order[s + r] = p

    return rank_k


def make_occupied():
    """The occupied cells in increasing order (``incl``: inclusive scan of the occupied flags);
    their number goes to ``stats[1]``."""

    def occupied_k(cellstart, incl, ncells, occupied, stats):
        c = cuda.grid(1)
        if c < ncells:
            if cellstart[c + 1] != cellstart[c]:
                occupied[incl[c] - 1] = c
            if c == ncells - 1:
                stats[1] = incl[c]

    return occupied_k


def make_gather_vec():
    """``dst[i] = src[order[i]]`` (any dtype)."""

    def gather_vec_k(src, order, dst):
        i = cuda.grid(1)
        if i < order.shape[0]:
            dst[i] = src[order[i]]

    return gather_vec_k


def make_gather_rows():
    """``dst[i, :] = src[order[i], :]`` (any dtype)."""

    def gather_rows_k(src, order, dst):
        i = cuda.grid(1)
        if i < order.shape[0]:
            j = order[i]
            for k in range(src.shape[1]):
                dst[i, k] = src[j, k]

    return gather_rows_k


def make_keep_vec():
    """Stream compaction: survivor ``i`` (``code[i] == 0``) goes to its rank ``incl[i] - 1``."""

    def keep_vec_k(src, code, incl, dst):
        i = cuda.grid(1)
        if i < code.shape[0] and code[i] == 0:
            dst[incl[i] - 1] = src[i]

    return keep_vec_k


def make_keep_rows():
    def keep_rows_k(src, code, incl, dst):
        i = cuda.grid(1)
        if i < code.shape[0] and code[i] == 0:
            r = incl[i] - 1
            for k in range(src.shape[1]):
                dst[r, k] = src[i, k]

    return keep_rows_k


# -- launchers --------------------------------------------------------------------------------
def _launch(factory, n, *args, key=()):
    _cuda.kernel(factory, *key)[_cuda.blocks(n), _cuda.THREADS](*args)


def _grow(arr, n, dtype=np.int64, extra=1.25):
    """``arr`` if it holds ``n`` entries, else a new device array with some room to grow."""
    if arr is not None and arr.shape[0] >= n:
        return arr
    return cuda.device_array(max(int(n * extra), n, 1), dtype=dtype)


class ScanScratch:
    """The block totals of every level of a scan of up to ``n`` entries (grown on demand), for
    blocks of ``tpb`` threads scanning ``items`` entries each."""

    def __init__(self, tpb=None, items=None):
        self.tpb = int(tpb or _cuda.THREADS)
        self.items = int(items or ITEMS)
        self.levels = []

    def nblocks(self, n):
        return _cuda.blocks(n, self.tpb * self.items)

    def get(self, n):
        out = []
        k = 0
        while True:
            nb = self.nblocks(n)
            if k == len(self.levels):
                self.levels.append(None)
            self.levels[k] = _grow(self.levels[k], nb)
            out.append(self.levels[k])
            if nb == 1:
                return out
            n = nb
            k += 1


def scan(src, n, dst, mode=VALUE, most=None, scratch=None):
    """Inclusive scan of the value ``mode`` makes of ``src`` (``VALUE``: the entry, ``ZERO``:
    ``entry == 0``, ``STEP``: ``entry[i+1] != entry[i]``) over ``n`` entries into the int64
    device array ``dst`` (may be ``src`` for ``VALUE``). With ``most`` (an int64 device array),
    ``most[0]`` is raised to the largest value (``most[0]`` must hold a lower bound, e.g. 0).
    Multi-level: the block totals are scanned by the same kernel until one block holds them
    all, then added back level by level. Deterministic (integer sums) for any block size."""
    if n <= 0:
        return
    scratch = scratch or ScanScratch()
    _scan_level(src, n, dst, mode, most, scratch.get(n), 0, scratch)


def _scan_level(src, n, dst, mode, most, sums, level, sc):
    nb = sc.nblocks(n)
    part = sums[level]
    mx = most if most is not None else part
    _cuda.kernel(make_scan_block, mode, most is not None, sc.tpb, sc.items)[nb, sc.tpb](src, n, dst, part, mx)
    if nb > 1:
        _scan_level(part, nb, part, VALUE, None, sums, level + 1, sc)
        _cuda.kernel(make_add_back, sc.tpb, sc.items)[_cuda.blocks(n), _cuda.THREADS](dst, n, part)


def gather(src, order, dst):
    """``dst[:] = src[order]`` on the device, for 1-D (any dtype) and 2-D (rows) arrays
    (``neighbours.permute``)."""
    n = order.shape[0]
    if n == 0:
        return dst
    f = make_gather_vec if len(src.shape) == 1 else make_gather_rows
    _launch(f, n, src, order, dst)
    return dst


def keep_into(src, code, incl, dst):
    """Copy the survivors (``code == 0``) of ``src`` to ``dst`` in their order; ``incl`` is the
    inclusive scan of the survivor flags (:func:`survivors`)."""
    n = code.shape[0]
    if n == 0:
        return dst
    f = make_keep_vec if len(src.shape) == 1 else make_keep_rows
    _launch(f, n, src, code, incl, dst)
    return dst


def survivors(code, incl, scratch=None) -> int:
    """Scan the flags ``code == 0`` into ``incl`` (int64, ``len(code)`` entries) and return the
    number of survivors (one integer read by the host)."""
    n = code.shape[0]
    if n == 0:
        return 0
    scan(code, n, incl, ZERO, scratch=scratch)
    return int(incl[n - 1:n].copy_to_host()[0])


class DeviceCells:
    """The cell sort of one particle set on the device (``neighbours.cell_list``).

    Holds its scratch arrays between calls (allocated once, grown when the set grows) and the
    result of the last sort: ``order`` and ``cellstart`` are overwritten by the next
    :meth:`sort`, so each set that must keep its cell list (fluid, boundary) has its own
    ``DeviceCells``.
    """

    def __init__(self, grid, threads=None):
        self.grid = grid
        self.ncells = int(grid.ncells)
        self.shape = tuple(int(v) for v in grid.n)
        self.inv_cell = 1.0 / grid.cell
        self._origin = {}
        self.scratch = ScanScratch(threads)
        self.cellstart = cuda.device_array(self.ncells + 1, dtype=np.int64)
        self.stats = cuda.device_array(2, dtype=np.int64)   # most, number of occupied cells
        self._cells = self._slot = self._tmp = self._order = None
        self._incl = None
        self._occ = None

    def origin(self, dtype):
        dt = np.dtype(dtype)
        if dt not in self._origin:
            self._origin[dt] = cuda.to_device(np.ascontiguousarray(self.grid.origin, dtype=dt))
        return self._origin[dt]

    def cells(self, pos, out):
        """Cell index of each particle into the int64 device array ``out``."""
        n = pos.shape[0]
        if n:
            dt = np.dtype(pos.dtype)
            nx, ny, nz = self.shape
            _launch(make_cells, n, pos, self.origin(dt), dt.type(self.inv_cell), nx, ny, nz, out,
                    key=(_cuda.numba_type(dt),))
        return out

    def sort(self, pos, occupied=False, stats=True):
        """Sort the device positions ``pos`` (n x 3) into cells.

        Returns ``(order, cellstart, most, occupied)``: device int64 arrays ``order`` (n:
        sorted position -> particle) and ``cellstart`` (ncells + 1), the host integer ``most``
        (the largest cell population) and, when ``occupied`` is true, the device int64 array of
        the non-empty cells in increasing order (else ``None``) -- the CPU's ``CellList``.
        One host read (two integers) per call, none with ``stats=False`` (``most`` is then None).
        """
        n = int(pos.shape[0])
        nc = self.ncells
        self._cells = _grow(self._cells, n)
        self._slot = _grow(self._slot, n)
        self._tmp = _grow(self._tmp, n)
        self._order = _grow(self._order, n)
        cells, slot, tmp, order = (a[:n] for a in (self._cells, self._slot, self._tmp, self._order))
        cs = self.cellstart
        _launch(make_clear, nc + 1, cs, nc + 1, self.stats)
        if n:
            self.cells(pos, cells)
            _launch(make_histogram, n, cells, n, cs, slot)
            scan(cs[1:], nc, cs[1:], VALUE, most=self.stats, scratch=self.scratch)
            _launch(make_scatter, n, cells, slot, cs, n, tmp)
            _launch(make_rank, n, tmp, cells, cs, n, order)
        occ = None
        if occupied:
            self._incl = _grow(self._incl, nc, extra=1.0)
            self._occ = _grow(self._occ, min(n, nc), extra=1.0)
            if n:
                scan(cs, nc, self._incl, STEP, scratch=self.scratch)
                _launch(make_occupied, nc, cs, self._incl, nc, self._occ, self.stats)
        if not (stats or occupied):     # the GPU pair kernels need neither: no host read in a step
            return order, cs, None, None
        most, nocc = (int(v) for v in self.stats.copy_to_host())
        if occupied:
            occ = self._occ[:nocc]
        return order, cs, most, occ


class DeviceGroup:
    """A particle set's device arrays (the device side of :class:`sphflex.solver.state.Group`).

    Carried arrays follow the particles through :meth:`permute` and :meth:`keep`; scratch
    arrays (recomputed before each use) are only resized. Each carried array has a spare of the
    same shape and dtype: a permutation gathers into the spares and swaps the references.
    Arrays are attributes (``g.pos``), as on the host.
    """

    def __init__(self, name, n):
        self.name = name
        self.n = int(n)
        self._names = []
        self._scratch = []
        self._spare = {}
        self._incl = None
        self._scan = ScanScratch()

    @classmethod
    def from_group(cls, group, dtypes=None):
        """Upload a host :class:`Group` (``dtypes``: name -> dtype overrides, e.g. float32 for
        everything but ``pos`` in mixed precision)."""
        dtypes = dtypes or {}
        g = cls(group.name, group.n)
        for name in group.names:
            g.add(name, cuda.to_device(np.ascontiguousarray(getattr(group, name), dtype=dtypes.get(name))))
        for name in sorted(group._scratch):
            a = getattr(group, name)
            g.add(name, cuda.device_array(a.shape, dtype=dtypes.get(name, a.dtype)), scratch=True)
        return g

    def add(self, name, arr, scratch=False):
        if arr.shape[0] != self.n:
            raise ValueError(f"{self.name}.{name}: {arr.shape[0]} rows for {self.n} particles")
        setattr(self, name, arr)
        lst = self._scratch if scratch else self._names
        if name not in lst:
            lst.append(name)
        return arr

    @property
    def names(self):
        return tuple(self._names)

    def to_host(self, name):
        return getattr(self, name).copy_to_host()

    def _spare_for(self, name, a, n):
        s = self._spare.get(name)
        if s is None or s.shape[0] < n or tuple(s.shape[1:]) != tuple(a.shape[1:]) or s.dtype != a.dtype:
            s = cuda.device_array((max(n, a.shape[0]),) + tuple(a.shape[1:]), dtype=a.dtype)
        return s

    def permute(self, order):
        """Reorder every carried array by the device permutation ``order`` (``Group.permute``)."""
        n = self.n
        for name in self._names:
            a = getattr(self, name)
            s = self._spare_for(name, a, n)[:n]
            gather(a, order, s)
            setattr(self, name, s)
            self._spare[name] = a

    def keep(self, code) -> int:
        """Drop the particles with a nonzero ``code`` (int8 device array of the check), keeping
        the survivors' order (``Group.keep(code == 0)``); returns the new count."""
        n = self.n
        self._incl = _grow(self._incl, n)
        incl = self._incl[:n]
        m = survivors(code, incl, self._scan)
        if m == n:
            return n
        for name in self._names:
            a = getattr(self, name)
            s = self._spare_for(name, a, m)[:m]
            keep_into(a, code, incl, s)
            setattr(self, name, s)
            self._spare[name] = a
        for name in self._scratch:
            setattr(self, name, getattr(self, name)[:m])
        self.n = m
        return m

    compact = keep


# -- PTX cases --------------------------------------------------------------------------------
def _arr(t, nd=1):
    return types.Array(t, nd, "C")


def ptx_cases():
    """``(name, pyfunc, argtypes)`` of every kernel of this module: both position types, every
    scan mode, the dtypes the groups carry."""
    f32, f64, i64 = types.float32, types.float64, types.int64
    tpb = _cuda.THREADS
    for PT in (f32, f64):
        yield (f"cells[{PT}]", make_cells(PT),
               (_arr(PT, 2), _arr(PT), PT, i64, i64, i64, _arr(i64)))
    yield "clear", make_clear(), (_arr(i64), i64, _arr(i64))
    yield "histogram", make_histogram(), (_arr(i64), i64, _arr(i64), _arr(i64))
    for mode, src, mx in ((VALUE, i64, True), (VALUE, i64, False), (ZERO, types.int8, False), (STEP, i64, False)):
        yield (f"scan_block[{mode},{mx}]", make_scan_block(mode, mx, tpb, ITEMS),
               (_arr(src), i64, _arr(i64), _arr(i64), _arr(i64)))
    yield "add_back", make_add_back(tpb, ITEMS), (_arr(i64), i64, _arr(i64))
    yield "scatter", make_scatter(), (_arr(i64), _arr(i64), _arr(i64), i64, _arr(i64))
    yield "rank", make_rank(), (_arr(i64), _arr(i64), _arr(i64), i64, _arr(i64))
    yield "occupied", make_occupied(), (_arr(i64), _arr(i64), i64, _arr(i64), _arr(i64))
    for t in (f32, f64, i64, types.int32, types.int8):
        yield f"gather_vec[{t}]", make_gather_vec(), (_arr(t), _arr(i64), _arr(t))
        yield f"keep_vec[{t}]", make_keep_vec(), (_arr(t), _arr(types.int8), _arr(i64), _arr(t))
    for t in (f32, f64):
        yield f"gather_rows[{t}]", make_gather_rows(), (_arr(t, 2), _arr(i64), _arr(t, 2))
        yield f"keep_rows[{t}]", make_keep_rows(), (_arr(t, 2), _arr(types.int8), _arr(i64), _arr(t, 2))
