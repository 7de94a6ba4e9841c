"""The particle lattice of a case and the canvas that drawing commands paint on.

Conventions (read off DualSPHysics GenCase v5.0 output, see ``docs/gencase-conventions.md``):

* lattice points sit at ``pointmin + k * dp`` on every axis (``pointref`` does not move them);
* point ``k`` owns the cell ``[k - 1/2, k + 1/2) * dp`` around it; a coordinate ``x`` falls in
  cell ``floor((x - pointmin) / dp + 1/2)``, so a box spanning ``[a, b]`` takes every point whose
  cell it touches, a lattice-aligned box includes the points on both its faces, and a face half
  way between two points takes the upper one;
* the domain holds the points ``0 <= k <= floor((pointmax - pointmin) / dp) - 1``;
* a 2-D case (``pointmin.y == pointmax.y``) has one row of points at ``y = pointmin.y``;
* later drawing commands replace the points of earlier ones (the canvas keeps one label per
  point); free-drawn points (not on the lattice) and lattice points replace each other when
  closer than :data:`FREE_CONFLICT` * dp.
"""
from __future__ import annotations

import math
import os

import numpy as np

#: free-drawn and lattice points closer than this many dp replace each other (GenCase: 0.744-0.762)
FREE_CONFLICT = 0.75
#: tolerance (in lattice units) for rounding coordinates that are meant to be on a cell boundary
EPS = 1e-9
#: the most points one case may hold, whatever the memory (int32 counts downstream, 2e9 as GenCase)
MAX_POINTS = 2_000_000_000
#: bytes of memory per generated point: cells, labels, positions and their sorted copies (peak of
#: ``load_case`` under tracemalloc: 157-170 B per particle on dambreak2d at dp 0.002, hydrostatic_plate
#: and rollingtank_deep; 200 leaves a margin)
BYTES_PER_POINT = 200
#: lattice coordinates beyond this are clipped before casting to int64 (they lie far off any domain)
_COORD_CLIP = float(2 ** 62)


class DrawError(ValueError):
    """A drawing step cannot be carried out (too many points, coordinates out of range).

    Raised below the reader; :class:`~sphflex.cases.commands.Drawer` adds the file, line and
    element of the command that asked for it.
    """


def memory_bytes() -> int | None:
    """Physical memory of this machine in bytes (``None`` where the system does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def max_points() -> int:
    """The most lattice points a case may generate here: :data:`MAX_POINTS`, or fewer where
    :data:`BYTES_PER_POINT` times that exceeds this machine's memory."""
    mem = memory_bytes()
    return MAX_POINTS if mem is None else max(min(MAX_POINTS, mem // BYTES_PER_POINT), 1)


def check_count(count, what: str) -> None:
    """Refuse ``count`` points before anything of that size is allocated."""
    limit = max_points()
    if not count <= limit:
        mem = memory_bytes()
        why = (f"{limit:.3g} points at {BYTES_PER_POINT} bytes each fit in this machine's "
               f"{mem / 2 ** 30:.0f} GiB" if mem is not None and limit < MAX_POINTS
               else f"the limit is {MAX_POINTS:.0e} points")
        raise DrawError(f"{what} would hold {float(count):.4g} lattice points: too many ({why}); "
                        "use a coarser dp or a smaller shape")


def cell_of(r):
    """Index of the cell that holds lattice coordinate ``r`` (in units of dp from pointmin).

    Exact round-half-up in double precision, with ``r = (x - pointmin) / dp``: this is the only
    arithmetic (of those tried: float32, other orders, tolerances, half-even) that reproduces
    GenCase on all reference cases, including its float-noise ties.
    """
    r = np.clip(np.asarray(r, dtype=np.float64), -_COORD_CLIP, _COORD_CLIP)
    return np.floor(r + 0.5).astype(np.int64)


def face_cell(r):
    """Index of the lattice plane a box face at lattice coordinate ``r`` falls on: the nearest,
    halves away from zero (up above ``pointmin``, down below it), as C's ``round``: a box whose
    upper face is half a dp below ``pointmin`` draws nothing, one 0.45 dp below draws the first
    plane (probe cases heldout_face-halves-below-pmin_*)."""
    r = np.clip(np.asarray(r, dtype=np.float64), -_COORD_CLIP, _COORD_CLIP)
    return (np.sign(r) * np.floor(np.abs(r) + 0.5)).astype(np.int64)


def axis_count(span_dp: float) -> int:
    """Number of lattice points along an axis whose extent is ``span_dp = (pmax - pmin) / dp``.

    GenCase keeps ``floor(span_dp)`` points, ``k = 0 .. floor(span_dp) - 1``: a point on
    ``pointmax`` itself, or one less than a full dp below it, is not generated (the rolling
    tanks' lid loses its top row this way).
    """
    return int(np.floor(span_dp))


class Lattice:
    """Geometry of the lattice: origin ``pmin``, spacing ``dp``, counts ``n`` per axis."""

    def __init__(self, pmin, pmax, dp: float):
        self.pmin = np.asarray(pmin, dtype=np.float64)
        self.pmax = np.asarray(pmax, dtype=np.float64)
        self.dp = float(dp)
        self.dim = 2 if self.pmin[1] == self.pmax[1] else 3
        span = (self.pmax - self.pmin) / self.dp
        n = [max(axis_count(s), 1) for s in span]
        if self.dim == 2:
            n[1] = 1
        self.n = np.array(n, dtype=np.int64)

    @property
    def ncells(self) -> int:
        return int(np.prod(self.n))

    # -- conversions -----------------------------------------------------------------------
    def coord(self, pos):
        """Lattice coordinates (float, units of dp) of positions ``pos`` (..., 3)."""
        return (np.asarray(pos, dtype=np.float64) - self.pmin) / self.dp

    def cell_range(self, a: float, b: float, axis: int):
        """Inclusive cell index range of the interval ``[a, b]`` on ``axis``, clipped to the domain."""
        lo = int(face_cell((min(a, b) - self.pmin[axis]) / self.dp))
        hi = int(face_cell((max(a, b) - self.pmin[axis]) / self.dp))
        return max(lo, 0), min(hi, int(self.n[axis]) - 1)

    def linear(self, ijk):
        """Linear index ``i + nx * (j + ny * k)``: sorting by it orders points by z, y, x."""
        ijk = np.asarray(ijk, dtype=np.int64)
        return ijk[..., 0] + self.n[0] * (ijk[..., 1] + self.n[1] * ijk[..., 2])

    def unlinear(self, lin):
        lin = np.asarray(lin, dtype=np.int64)
        i = lin % self.n[0]
        rest = lin // self.n[0]
        j = rest % self.n[1]
        k = rest // self.n[1]
        return np.stack([i, j, k], axis=-1)

    def position(self, lin):
        return self.pmin + self.unlinear(lin) * self.dp

    def inside(self, ijk):
        ijk = np.asarray(ijk)
        return np.all((ijk >= 0) & (ijk < self.n), axis=-1)

    def block_cells(self, lo, hi):
        """Linear indices of all cells with ``lo <= ijk <= hi`` (inclusive, already clipped)."""
        lo = np.asarray(lo, dtype=np.int64)
        hi = np.asarray(hi, dtype=np.int64)
        if np.any(hi < lo):
            return np.empty(0, dtype=np.int64)
        check_count(math.prod(int(h - l + 1) for l, h in zip(lo, hi)), "the shape")
        ax = [np.arange(lo[a], hi[a] + 1, dtype=np.int64) for a in range(3)]
        # z slowest, x fastest: the result is sorted
        lin = (ax[0][None, None, :]
               + self.n[0] * (ax[1][None, :, None] + self.n[1] * ax[2][:, None, None]))
        return lin.ravel()

    def cells_of_points(self, pos):
        """Cells holding arbitrary points; points outside the domain are dropped."""
        ijk = cell_of(self.coord(pos))
        ok = self.inside(ijk)
        return np.unique(self.linear(ijk[ok]))


class Canvas:
    """The state of drawing: one label per lattice point, plus free-drawn points.

    Labels are final mk numbers (fluid ``mkfluid + 1``, boundary ``mkbound + mkboundfirst``).
    """

    def __init__(self, lattice: Lattice, track_from=None):
        self.lat = lattice
        #: boundary labels (``>= track_from``) keep what they replaced and their face gaps: only
        #: a boundary can be a structure (None: every label)
        self.track_from = track_from
        self.cells = np.empty(0, dtype=np.int64)   # sorted linear indices
        self.labels = np.empty(0, dtype=np.int32)
        self.free_pos = np.empty((0, 3), dtype=np.float64)
        self.free_lab = np.empty(0, dtype=np.int32)
        # what a flexible structure needs to know of the drawing (docs/structures.md, "The drawn
        # body"), kept sparse: the label a point had before a later command replaced it, and, for
        # points of solid axis-aligned boxes less than a dp from a face, the gaps from the point to
        # the box's six faces (-x, +x, -y, +y, -z, +z) in dp
        self.prev_cells = np.empty(0, dtype=np.int64)
        self.prev_labels = np.empty(0, dtype=np.int32)
        self.gap_cells = np.empty(0, dtype=np.int64)
        self.gap_vals = np.empty((0, 6), dtype=np.float32)

    # -- lattice points --------------------------------------------------------------------
    def paint(self, cells, label: int | None, box=None):
        """Give ``cells`` the label ``label`` (``None`` removes them: void).

        ``box`` (lo, hi): the cells are those of this solid axis-aligned box; their gaps to its
        faces are kept for the points near them (:meth:`drawn_info`)."""
        cells = np.unique(np.asarray(cells, dtype=np.int64))
        if cells.size == 0:
            return
        keep = ~np.isin(self.cells, cells, assume_unique=True)
        old_c, old_l = self.cells[keep], self.labels[keep]
        self._track(cells, self.cells[~keep], self.labels[~keep], label, box)
        if len(self.free_lab):
            self._drop_free_near(self.lat.position(cells))
        if label is None:
            self.cells, self.labels = old_c, old_l
            return
        check_count(old_c.size + cells.size + self.free_lab.size, "the case")
        allc = np.concatenate([old_c, cells])
        alll = np.concatenate([old_l, np.full(cells.size, label, dtype=np.int32)])
        order = np.argsort(allc, kind="stable")
        self.cells, self.labels = allc[order], alll[order]

    def _track(self, cells, over_c, over_l, label, box):
        """Keep the replaced labels and the face gaps of the newly painted ``cells`` (boundary
        labels only: what fluid or void paints over is never a structure, and a later boundary
        paint of a point replaces its entries)."""
        if label is None or (self.track_from is not None and label < self.track_from):
            return
        drop = np.isin(self.prev_cells, cells)
        pc, pl = self.prev_cells[~drop], self.prev_labels[~drop]
        ch = over_l != label
        pc = np.concatenate([pc, over_c[ch]])
        pl = np.concatenate([pl, over_l[ch]])
        o = np.argsort(pc, kind="stable")
        self.prev_cells, self.prev_labels = pc[o], pl[o]
        drop = np.isin(self.gap_cells, cells)
        gc, gv = self.gap_cells[~drop], self.gap_vals[~drop]
        if box is not None:
            lat = self.lat
            k = self.lat.unlinear(cells).astype(np.float64)
            a = (np.asarray(box[0], float) - lat.pmin) / lat.dp
            b = (np.asarray(box[1], float) - lat.pmin) / lat.dp
            gaps = np.empty((len(cells), 6))
            gaps[:, 0::2] = k - a
            gaps[:, 1::2] = b - k
            if lat.dim == 2:
                gaps[:, 2:4] = np.inf
            near = np.min(gaps, axis=1) < 1.0 - EPS
            gc = np.concatenate([gc, cells[near]])
            gv = np.concatenate([gv, gaps[near].astype(np.float32)])
        o = np.argsort(gc, kind="stable")
        self.gap_cells, self.gap_vals = gc[o], gv[o]

    def drawn_info(self, cells):
        """For lattice ``cells``: the label each had before a later command replaced it (-1:
        none) and its gaps to the faces of the solid box that drew it, in dp (NaN: not drawn by
        a solid axis-aligned box, or a dp or more from every face; inf: the 2-D y axis)."""
        cells = np.asarray(cells, dtype=np.int64)
        prev = np.full(len(cells), -1, dtype=np.int32)
        gaps = np.full((len(cells), 6), np.nan)
        for src_c, src_v, out in ((self.prev_cells, self.prev_labels, prev), (self.gap_cells, self.gap_vals, gaps)):
            if len(src_c):
                i = np.minimum(np.searchsorted(src_c, cells), len(src_c) - 1)
                hit = src_c[i] == cells
                out[hit] = src_v[i[hit]]
        return prev, gaps

    def label_of(self, cells):
        """Labels of ``cells`` (-1 where empty)."""
        cells = np.asarray(cells, dtype=np.int64)
        idx = np.searchsorted(self.cells, cells)
        idx_c = np.minimum(idx, max(len(self.cells) - 1, 0))
        hit = (idx < len(self.cells)) & (self.cells[idx_c] == cells) if len(self.cells) else np.zeros(cells.shape, bool)
        out = np.full(cells.shape, -1, dtype=np.int32)
        out[hit] = self.labels[idx_c[hit]]
        return out

    # -- free points -----------------------------------------------------------------------
    def paint_free(self, pos, label: int | None):
        """Add free-drawn points; they replace lattice and free points closer than the conflict distance."""
        pos = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
        if pos.size == 0:
            return
        lat = self.lat
        r = FREE_CONFLICT * lat.dp
        # lattice points near the new points
        base = cell_of(lat.coord(pos))
        offs = np.array([(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)
                         if lat.dim == 3 or j == 0], dtype=np.int64)
        cand = (base[:, None, :] + offs[None, :, :]).reshape(-1, 3)
        ok = lat.inside(cand)
        cand = cand[ok]
        src = np.repeat(np.arange(len(pos)), len(offs))[ok]
        d = np.linalg.norm(lat.pmin + cand * lat.dp - pos[src], axis=1)
        near = np.unique(lat.linear(cand[d < r]))
        if near.size:
            keep = ~np.isin(self.cells, near)
            self.cells, self.labels = self.cells[keep], self.labels[keep]
        if len(self.free_lab):
            self._drop_free_near(pos)
        if label is None:
            return
        check_count(self.cells.size + self.free_lab.size + len(pos), "the case")
        self.free_pos = np.concatenate([self.free_pos, pos])
        self.free_lab = np.concatenate([self.free_lab, np.full(len(pos), label, dtype=np.int32)])

    def _drop_free_near(self, pos):
        from scipy.spatial import cKDTree

        tree = cKDTree(pos)
        d, _ = tree.query(self.free_pos, k=1, distance_upper_bound=FREE_CONFLICT * self.lat.dp)
        keep = ~(d < FREE_CONFLICT * self.lat.dp)
        self.free_pos, self.free_lab = self.free_pos[keep], self.free_lab[keep]

    # -- results ---------------------------------------------------------------------------
    def free_claims(self):
        """The lattice points that free points hold (for flood fills): those closer than the
        conflict distance to a free point, each with the label of the nearest one. GenCase's
        fills see them as points of that type (measured: a fill over a free-drawn disc leaves
        out exactly the points within 0.749-0.752 dp of its points, and a ``bound`` fill seeded
        in the disc turns these points into lattice points of the fill's mk)."""
        if not len(self.free_lab):
            return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int32)
        from scipy.spatial import cKDTree

        lat = self.lat
        r = FREE_CONFLICT * lat.dp
        base = cell_of(lat.coord(self.free_pos))
        offs = np.array([(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)
                         if lat.dim == 3 or j == 0], dtype=np.int64)
        cand = (base[:, None, :] + offs[None, :, :]).reshape(-1, 3)
        cand = np.unique(cand[lat.inside(cand)], axis=0)
        pos = lat.pmin + cand * lat.dp
        if lat.dim == 2:
            pos[:, 1] = lat.pmin[1]
        d, j = cKDTree(self.free_pos).query(pos, k=1)
        near = d < r
        cells = lat.linear(cand[near])
        order = np.argsort(cells)
        return cells[order], self.free_lab[j[near]][order]

    def points(self):
        """All points: positions (N, 3) and labels (N,), lattice points first in z, y, x order."""
        pos = self.lat.position(self.cells)
        if self.lat.dim == 2:
            pos[:, 1] = self.lat.pmin[1]
        return (np.concatenate([pos, self.free_pos]),
                np.concatenate([self.labels, self.free_lab]))
