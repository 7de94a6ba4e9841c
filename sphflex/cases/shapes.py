"""Point sets of the GenCase drawing primitives on a :class:`~sphflex.cases.lattice.Lattice`.

Each function returns the linear indices of the lattice cells a shape covers (sorted, unique),
or positions for free-drawn shapes. All work is vectorised over candidate cells; nothing loops
over particles in Python.

Inclusion rules (see ``docs/gencase-conventions.md``):

* boxes and their faces take every cell they touch (``cell_of`` rounding of their limits);
* spheres and cylinders are drawn about lattice points (the one nearest a sphere's centre, those
  nearest a cylinder's axis ends) with the radius rounded to whole dp: see :data:`SPHERE_REACH`
  and :data:`CYL_REACH`;
* faceted shapes (drawpolygon, drawtriangle, drawquadri, drawline, drawprism, drawbeach,
  drawextrude, rotated boxes) are triangles with their vertices moved to the nearest lattice
  point; they take the points closer than 0.6 dp to a triangle (:data:`TRI_REACH`).
"""
from __future__ import annotations

import math

import numpy as np

from .lattice import EPS, FREE_CONFLICT, Lattice, cell_of, check_count, face_cell

FACES = ("bottom", "top", "left", "right", "front", "back")
# face -> (axis, side) with side 0 = the lower limit, 1 = the upper limit
FACE_AXIS = {"left": (0, 0), "right": (0, 1), "front": (1, 0), "back": (1, 1),
             "bottom": (2, 0), "top": (2, 1)}


def _empty():
    return np.empty(0, dtype=np.int64)


def box_aligned(lat: Lattice, pmin, pmax, faces, solid: bool, interior_only=False, layers=(0.0,), size=None,
                lsign=(1.0, 1.0, 1.0)):
    """Cells of an axis-aligned box ``[pmin, pmax]``.

    ``solid``: all cells of the box (grown by each layer offset); otherwise, for every layer,
    the selected ``faces`` of the box grown by ``layer * dp`` on each side that has a selected
    face (GenCase: the layers of two faces meet at their corner; probe family ``layers`` of
    docs/gencase-probes.md).
    ``interior_only``: the solid box without its outer cell layer (draw mode ``solid``).
    ``size``: the box's size as the case gives it (``pmax - pmin`` when None): a layer's upper
    faces are computed from it as GenCase does (:func:`_layer_limits`).
    ``lsign``: per axis, -1 where the case's size (or endpoint - point) is negative: GenCase moves a
    layer's faces from the point by ``-v dp`` and from the far end by ``+v dp`` along the signed
    size, so there the layers of the faces grow inwards (probe cases heldout_negative-size_*).
    """
    pmin = np.asarray(pmin, float)
    pmax = np.asarray(pmax, float)
    size = pmax - pmin if size is None else np.asarray(size, float)
    out = []
    for v in layers:
        glo, ghi = _layer_limits(pmin, pmax, size, v, lat.dp)
        if any(x < 0 for x in lsign) and v != 0:
            glo, ghi = _layer_limits(pmin, pmax, size, v * np.asarray(lsign, float), lat.dp)
        if solid:
            lo, hi = [], []
            for a in range(3):
                l_, h_ = _range(lat, glo[a], ghi[a], a)
                lo.append(l_)
                hi.append(h_)
            if interior_only:
                out.append(_block(lat, [x + 1 for x in lo], [x - 1 for x in hi]))
                # GenCase also keeps the cells of its triangulation's inner face (the diagonal
                # plane between its two prisms, BOX_PRISMS) through the inside layers of z:
                # box_inner_wall_cells; not when the box is one cell across in x or y (probe
                # drawmode_box-thin-solid_3d)
                if hi[0] > lo[0] and hi[1] > lo[1]:
                    out.append(box_inner_wall_cells(lat, lo, hi, range(lo[2] + 1, hi[2])))
            else:
                out.append(_block(lat, lo, hi))
            continue
        # the box grown by the layer's offset on each side whose face is drawn (so that the
        # layers of two drawn faces meet at their corner), then those faces of the grown box
        gmin, gmax = pmin.copy(), pmax.copy()
        for face in faces:
            axis, side = FACE_AXIS[face]
            if side:
                gmax[axis] = ghi[axis]
            else:
                gmin[axis] = glo[axis]
        # a face one lattice plane thin along exactly one of the two axes it spans (a segment,
        # not a rectangle nor a point) draws nothing: the left face of a 2-D box drawn with
        # y = 0 and size y = 0, the front face of a 3-D plate of size z = 0 (probe cases
        # heldout_flat-y_2d, heldout_thin-plates_*; exploration cases of docs/gencase-conventions.md)
        flat = [_range(lat, gmin[a], gmax[a], a) for a in range(3)]
        flat = [l_ == h_ for l_, h_ in flat]
        for face in faces:
            axis, side = FACE_AXIS[face]
            if sum(flat[a] for a in range(3) if a != axis) == 1:
                continue
            lo, hi = [], []
            for a in range(3):
                if a == axis:
                    c = gmax[a] if side else gmin[a]
                    l_, h_ = _range(lat, c, c, a)
                else:
                    l_, h_ = _range(lat, gmin[a], gmax[a], a)
                lo.append(l_)
                hi.append(h_)
            out.append(_block(lat, lo, hi))
    return _union(out)


def box_line_solid(lat: Lattice, pmin, pmax):
    """A solid box (full or face draw mode) one lattice plane thin on exactly two axes, a line of
    points: GenCase draws its two end points when it runs along x or y, nothing when it runs
    along z (exploration cases of docs/gencase-conventions.md, 2-D and 3-D; probe cases
    heldout_thin-plates_*). None for any other box (drawn as usual)."""
    rng = [_range(lat, pmin[a], pmax[a], a) for a in range(3)]
    flat = [l_ == h_ for l_, h_ in rng]
    if sum(flat) != 2:
        return None
    axis = flat.index(False)
    if axis == 2:
        return _empty()
    out = []
    for end in rng[axis]:
        lo = [l_ for l_, _ in rng]
        hi = [h_ for _, h_ in rng]
        lo[axis] = hi[axis] = end
        out.append(_block(lat, lo, hi))
    return _union(out)


def _layer_limits(pmin, pmax, size, v: float, dp: float):
    """The limits of a box grown by the layer offset ``v * dp``, in GenCase's arithmetic: the
    point moves by ``-v dp`` and the size grows by ``2 v dp``, the upper limit being their sum
    in double precision. This decides its half-dp ties: the 'top' layer vdp 0.5 of the
    ``layers_top-half_3d_dp0.01`` probe case (0.06 + 0.005 is a tie that GenCase puts on the
    lower plane) and 123 single-face tie decisions measured (docs/gencase-conventions.md), where
    ``pmax + v dp`` gets 7 wrong. ``v = 0`` keeps ``pmin`` and ``pmax``."""
    if np.all(np.asarray(v) == 0):
        return pmin, pmax
    lo = pmin - v * dp
    return lo, lo + (size + 2 * v * dp)


def box_edges(lat: Lattice, pmin, pmax):
    """Cells on the 12 edges of an axis-aligned box (draw mode ``wire``)."""
    out = []
    pmin = np.asarray(pmin, float)
    pmax = np.asarray(pmax, float)
    for a in range(3):
        b, c = [x for x in range(3) if x != a]
        for vb in (pmin[b], pmax[b]):
            for vc in (pmin[c], pmax[c]):
                lo, hi = [0] * 3, [0] * 3
                lo[a], hi[a] = _range(lat, pmin[a], pmax[a], a)
                lo[b], hi[b] = _range(lat, vb, vb, b)
                lo[c], hi[c] = _range(lat, vc, vc, c)
                out.append(_block(lat, lo, hi))
    return _union(out)


#: GenCase draws a box as triangles: its bottom and top faces are split by the diagonal from
#: (xmin, ymax) to (xmax, ymin) of the box's cell range, and a triangle edge takes the cells whose
#: point lies at most BOX_DIAGONAL_REACH dp from that line (in lattice indices). Measured on the
#: probe cases drawmode_box-wire (the diagonals of wire mode, 2-D and 3-D), drawmode_box-solid_3d
#: and default_box-solid_3d (solid mode keeps the diagonal plane through the inside layers of z) and
#: on 200 exploration boxes (docs/gencase-probes.md): every cell at 0.6 dp is taken (a diagonal
#: with normal (3, 4)), none at 0.6054 or more, so values in [0.6, 0.6054) fit. The cells at
#: exactly 0.6 dp are decided by GenCase's arithmetic: wire mode draws each diagonal as a
#: segment in metres, once in each direction (:func:`box_wire_diagonal_cells`), solid mode the
#: diagonal plane as triangles (:func:`box_inner_wall_cells`); :func:`box_diagonal_cells` (the
#: band in lattice indices, ties included) gives their candidate cells.
BOX_DIAGONAL_REACH = 0.6


def box_diagonal_cells(lat: Lattice, lo, hi, ks, reach=None):
    """Cells at most :data:`BOX_DIAGONAL_REACH` from the diagonal from ``(lo[0], hi[1])`` to
    ``(hi[0], lo[1])`` (the box's cell range, unclipped), in the layers ``ks`` of z, inside the box
    and the lattice."""
    reach = BOX_DIAGONAL_REACH if reach is None else reach
    ks = np.asarray([k for k in ks if 0 <= k < lat.n[2] and lo[2] <= k <= hi[2]], dtype=np.int64)
    if ks.size == 0:
        return _empty()
    a = np.array([lo[0], hi[1]], float)          # the diagonal's ends, (i, j)
    d = np.array([hi[0] - lo[0], lo[1] - hi[1]], float)
    length = float(np.hypot(*d))
    # walk along the longer axis u; on the other, v, the band is |v - v_line| * |d_u| / L < reach
    u = 0 if abs(d[0]) >= abs(d[1]) else 1
    v = 1 - u
    lim = [(max(lo[0], 0), min(hi[0], int(lat.n[0]) - 1)), (max(lo[1], 0), min(hi[1], int(lat.n[1]) - 1))]
    if lim[0][0] > lim[0][1] or lim[1][0] > lim[1][1]:
        return _empty()
    us = np.arange(lim[u][0], lim[u][1] + 1, dtype=np.int64)
    if length == 0:
        vline = np.full(len(us), a[v])
        width = reach
    else:
        vline = a[v] + (us - a[u]) * (d[v] / d[u])
        width = reach * length / abs(d[u])
    out = []
    for dv in range(-int(math.ceil(width)) - 1, int(math.ceil(width)) + 2):
        vs = np.round(vline).astype(np.int64) + dv
        m = (np.abs(vs - vline) <= width * (1 + 1e-9)) & (vs >= lim[v][0]) & (vs <= lim[v][1])
        ij = np.zeros((int(m.sum()), 2), dtype=np.int64)
        ij[:, u], ij[:, v] = us[m], vs[m]
        out.append(ij)
    ij = np.unique(np.concatenate(out), axis=0)
    if not len(ij):
        return _empty()
    ijk = np.concatenate([np.c_[ij, np.full(len(ij), k)] for k in ks])
    return np.unique(lat.linear(ijk))


def box_inner_wall_cells(lat: Lattice, lo, hi, ks):
    """Cells of the inner wall of GenCase's two prisms (:data:`BOX_PRISMS`) of a box with the
    cell range ``lo``..``hi`` (unclipped), in the layers ``ks`` of z, inside the box: the wall
    through the corners 1, 2, 5, 6 (the diagonal from ``(lo[0], hi[1])`` to ``(hi[0], lo[1])``)
    drawn as the triangles of both prisms, (1, 2, 6), (1, 6, 5) and (2, 1, 5), (2, 5, 6)
    (:func:`_tri_reach`). For an axis-aligned box this is the band of cells within 0.6 dp of the
    diagonal (:func:`box_diagonal_cells`, which gives the candidates), except at exactly 0.6 dp,
    where the triangles' arithmetic decides as GenCase does in all 24 exploration boxes tie_*
    (every cell at 0.6 dp of a (3, 4) or (4, 3) diagonal; taking them all matches 4)."""
    cells = box_diagonal_cells(lat, lo, hi, ks, reach=BOX_DIAGONAL_REACH + 0.05)
    if not cells.size:
        return cells
    q = lat.unlinear(cells).astype(np.float64)
    c = {1: (hi[0], lo[1], lo[2]), 2: (lo[0], hi[1], lo[2]), 5: (hi[0], lo[1], hi[2]), 6: (lo[0], hi[1], hi[2])}
    keep = np.zeros(len(cells), bool)
    for t in ((1, 2, 6), (1, 6, 5), (2, 1, 5), (2, 5, 6)):
        keep |= _tri_reach(lat, q, *(np.array(c[i], float) for i in t), TRI_REACH)
    return cells[keep]


def _seg_reach_m(lat: Lattice, q, a, b, reach):
    """Which lattice points ``q`` (N, 3, lattice coordinates) lie less than ``reach`` dp from the
    segment from ``a`` to ``b`` (lattice coordinates), computed in metres (points at
    ``pointmin + k dp``) as GenCase appears to: ``t = (AQ.AB) / (AB.AB)`` clipped to [0, 1],
    ``r = AQ - t AB``, ``r.r < (reach dp)^2``, each dot product summed x, y, z (:func:`_dot3`).
    The result depends on the direction (A to B or B to A) only for points at exactly ``reach``."""
    dp = lat.dp
    aw, bw = lat.pmin + np.asarray(a, float) * dp, lat.pmin + np.asarray(b, float) * dp
    ab = bw - aw
    aq = lat.pmin + np.asarray(q, float) * dp - aw
    ll = _dot3(ab, ab)
    t = np.clip(_dot3(aq, ab) / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
    r = aq - t[:, None] * ab
    return _dot3(r, r) < (reach * dp) ** 2


def box_wire_diagonal_cells(lat: Lattice, lo, hi, ks):
    """The diagonals of wire mode: in each layer ``ks`` of z, the cells inside the box's cell
    range ``lo``..``hi`` (unclipped) less than :data:`BOX_DIAGONAL_REACH` dp from the segment
    from ``(lo[0], hi[1])`` to ``(hi[0], lo[1])``, taken when either direction of the segment
    takes them (:func:`_seg_reach_m`: the edge shared by the face's two triangles, drawn once
    for each). This decides the cells at exactly 0.6 dp as GenCase on all 48 such cells of the
    exploration wire boxes wtie_* (4x3, 3x4, 8x6, 6x8 cells at 3 dp and 2 offsets); taking them
    all (:func:`box_diagonal_cells`) matches 16 of them."""
    cells = box_diagonal_cells(lat, lo, hi, ks, reach=BOX_DIAGONAL_REACH + 0.05)    # candidates
    if not cells.size:
        return cells
    q = lat.unlinear(cells).astype(np.float64)
    a = np.stack([np.full(len(q), lo[0]), np.full(len(q), hi[1]), q[:, 2]], axis=1)
    b = np.stack([np.full(len(q), hi[0]), np.full(len(q), lo[1]), q[:, 2]], axis=1)
    keep = _seg_reach_m(lat, q, a, b, BOX_DIAGONAL_REACH) | _seg_reach_m(lat, q, b, a, BOX_DIAGONAL_REACH)
    return cells[keep]


def box_wire(lat: Lattice, pmin, pmax):
    """Draw mode ``wire``: the 12 edges and the diagonals of the bottom and top faces
    (:func:`box_wire_diagonal_cells`)."""
    lo, hi = [], []
    for a in range(3):
        l_, h_ = _range(lat, pmin[a], pmax[a], a)
        lo.append(l_)
        hi.append(h_)
    return _union([box_edges(lat, pmin, pmax), box_wire_diagonal_cells(lat, lo, hi, sorted({lo[2], hi[2]}))])


def _range(lat: Lattice, a: float, b: float, axis: int):
    lo = int(face_cell((min(a, b) - lat.pmin[axis]) / lat.dp))
    hi = int(face_cell((max(a, b) - lat.pmin[axis]) / lat.dp))
    return lo, hi


def _block(lat: Lattice, lo, hi):
    lo = np.maximum(np.asarray(lo, dtype=np.int64), 0)
    hi = np.minimum(np.asarray(hi, dtype=np.int64), lat.n - 1)
    return lat.block_cells(lo, hi)


def _union(parts):
    parts = [p for p in parts if p.size]
    if not parts:
        return _empty()
    if len(parts) == 1:
        return parts[0]
    return np.unique(np.concatenate(parts))


def _chunked(lat, lo_pos, hi_pos, keep_fn, chunk=4_000_000):
    """Apply ``keep_fn(positions) -> mask`` over the candidate cells of a bounding box in chunks."""
    lo = np.maximum(cell_of(lat.coord(lo_pos)) - 1, 0)
    hi = np.minimum(cell_of(lat.coord(hi_pos)) + 1, lat.n - 1)
    if np.any(hi < lo):
        return _empty()
    nz = hi[2] - lo[2] + 1
    per_z = max(int((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1)), 1)
    # chunking bounds the memory, not the time: refuse a bounding box no machine would finish
    check_count(per_z * int(nz), "the shape's bounding box")
    step = max(chunk // per_z, 1)
    out = []
    for z0 in range(int(lo[2]), int(lo[2] + nz), step):
        z1 = min(z0 + step - 1, int(hi[2]))
        lin = lat.block_cells((lo[0], lo[1], z0), (hi[0], hi[1], z1))
        pos = lat.position(lin)
        if lat.dim == 2:
            pos[:, 1] = lat.pmin[1]
        out.append(lin[keep_fn(pos)])
    return np.concatenate(out) if out else _empty()


def sphere(lat: Lattice, center, radius: float, shell=None):
    """Points within ``radius + dp/2`` of ``center``; ``shell`` (r_in) keeps only those beyond ``r_in``."""
    c = np.asarray(center, float)
    rmax = radius + 0.5 * lat.dp
    r2max = rmax * rmax * (1 + EPS)

    def keep(pos):
        d2 = np.sum((pos - c) ** 2, axis=1)
        m = d2 <= r2max
        if shell is not None:
            m &= d2 > shell * shell * (1 + EPS)
        return m

    return _chunked(lat, c - rmax, c + rmax, keep)


#: GenCase's spheres (and their circles in 2-D) are drawn around the lattice point nearest the
#: centre (:func:`nearest_point`; in 2-D the circle the sphere cuts from the plane), with the
#: radius rounded to whole dp, R (halves up, exactly); measured on the probe
#: cases (docs/gencase-probes.md, "Spheres and circles"), in dp from that point:
#: full mode, the points at d < R + SPHERE_REACH (every value in [0.583, 0.606) fits);
#: face mode and each layer of a layered sphere, the shell R - SPHERE_INNER < d < R + SPHERE_REACH
#: (inner values in (0.597, 0.615) fit: circle_layers-neg_2d_dp0.01, whose inner layer of
#: R = 6 leaves out the points at d = sqrt(29) = 5.385 dp, sets the upper end; 0.6, the same
#: half-width as the outer side and as a cylinder's tube, is the value used); solid mode,
#: d <= r + SPHERE_SOLID with the exact radius r in dp (values in (-0.014, 0.045) fit)
SPHERE_REACH = 0.6
SPHERE_INNER = 0.6
SPHERE_SOLID = 0.015


def nearest_point(lat: Lattice, pos):
    """Lattice indices of the point nearest ``pos``, as GenCase snaps a sphere's centre and a
    cylinder's axis ends: halves away from zero in lattice coordinates (up above ``pointmin``,
    down below it: a centre at -1.5 dp snaps to -2, exploration cases in docs/gencase-probes.md)."""
    c = np.clip(lat.coord(pos), -2.0 ** 62, 2.0 ** 62)
    return (np.sign(c) * np.floor(np.abs(c) + 0.5)).astype(np.int64)


def sphere_lattice(lat: Lattice, center, radius: float, mode="full", half=None):
    """GenCase's sphere of ``radius`` about ``center`` in draw mode ``mode`` (``full``, ``face``
    (also each layer of a layered sphere) or ``solid``): see :data:`SPHERE_REACH`. ``half``: the
    half extents (x, y, z) of the box GenCase keeps the points in, about the exact ``center``
    (see :func:`sphere_box_half`); None keeps them all."""
    span = 2.0 * radius / lat.dp + 5.0
    check_count(span ** lat.dim if span < 1e100 else math.inf, "the sphere")
    k0 = nearest_point(lat, center)
    # exact halves-up rounding in double precision, no tolerance: r = 0.02055 at dp = 0.0137
    # (r/dp = 1.4999999999999998) gives GenCase R = 1 (exploration cases, docs/gencase-probes.md)
    R = math.floor(radius / lat.dp + 0.5)
    if mode == "solid":
        inner, outer = None, radius / lat.dp + SPHERE_SOLID
    elif mode == "face":
        inner, outer = R - SPHERE_INNER, R + SPHERE_REACH
    else:
        inner, outer = None, R + SPHERE_REACH
    n = int(math.ceil(outer))
    ax = [np.arange(-n, n + 1) for _ in range(3)]
    if lat.dim == 2:
        # the circle the sphere cuts from the plane of the case (row j = 0): the centre keeps its
        # own lattice y, so a centre snapped 2 dp off the plane cuts a smaller circle
        ax[1] = np.array([-k0[1]], dtype=np.int64)
    i, j, k = np.meshgrid(*ax, indexing="ij")
    off = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1)
    d2 = np.sum(off * off, axis=1)
    keep = d2 < outer * outer if mode != "solid" else d2 <= outer * outer
    if inner is not None and inner > 0:
        keep &= d2 > inner * inner
    ijk = k0[None, :] + off[keep]
    if half is not None:
        c = (np.asarray(center, float) - lat.pmin) / lat.dp
        h = np.asarray(half, float) / lat.dp
        lo, hi = np.floor(c - h + 0.5), np.floor(c + h + 0.5)
        axes = (0, 2) if lat.dim == 2 else (0, 1, 2)
        for a in axes:
            ijk = ijk[(ijk[:, a] >= lo[a]) & (ijk[:, a] <= hi[a])]
    ijk = ijk[lat.inside(ijk)]
    return np.unique(lat.linear(ijk))


def sphere_box_half(matrix, radius: float, dp: float):
    """The half extents of the box GenCase keeps a sphere's points in: the sphere's own box
    (centre +- radius) carried by the linear part of the draw matrix, plus one dp on each axis.
    It cuts the sphere's caps only under a <scale> below 1 (measured on exploration cases with
    z scales 0.3 to 0.75 and radii 4.37 and 6.1 dp: a cap survives up to floor(s r / dp + 1.5)
    dp from the centre, the offset's fitting interval [1.47, 1.56); probe cases
    heldout_scaled-sphere_*)."""
    m = np.abs(np.asarray(matrix, float)[:3, :3])
    return radius * m.sum(axis=1) + dp


#: GenCase's cylinders, measured on the ``cyl`` probe cases and on oblique, off-lattice exploration
#: cases (docs/gencase-probes.md, "Cylinders"): the axis runs between the
#: lattice points nearest its two ends (:func:`nearest_point`), a and b; with R the radius rounded
#: to whole dp (halves up, exactly, as spheres) and, for a lattice point p, t its signed distance
#: from the plane through a normal to the axis and d its distance from the axis line, the parts are
#:   the tube:      0 < t < |b - a| and |d - R dp| < CYL_REACH dp,
#:   the inside:    0 < t < |b - a| and d <= r (the exact radius),
#:   two covers:    |t| < CYL_REACH dp (or |t - |b - a|| < ...) and d <= r;
#: full mode draws them all, solid mode the inside, face mode (and any cylinder with a mask or
#: layers, whatever the mode) the tube and the covers not masked (commands.Drawer.cmd_drawcylinder)
CYL_REACH = 0.6


def _cyl_line_dist(pos, a, b):
    """Distance of points ``pos`` (n, 3) from the line through ``a`` and ``b``: twice the area of
    the triangle (p, a, b) over |a - b|, in the order of operations that reproduces every
    float-noise tie at d = r measured (497 tie-rich exploration cases; |(p - a) - t u| and
    |(p - a) x (b - a)| / |b - a| miss 82 and 39 of them: docs/gencase-probes.md)."""
    qa = a[None, :] - pos
    qb = b[None, :] - pos
    ci = qa[:, 1] * qb[:, 2] - qb[:, 1] * qa[:, 2]
    cj = -(qa[:, 0] * qb[:, 2] - qb[:, 0] * qa[:, 2])
    ck = qa[:, 0] * qb[:, 1] - qb[:, 0] * qa[:, 1]
    area = 0.5 * np.sqrt(ci * ci + cj * cj + ck * ck)
    v = a - b
    return (area * 2.0) / math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def cylinder_lattice(lat: Lattice, p1, p2, radius: float, tube=True, covers=(True, True), inside=True):
    """GenCase's cylinder of axis ``p1 -> p2`` on the lattice: the parts of :data:`CYL_REACH`
    asked for (``tube``, the two ``covers``, the ``inside``)."""
    dp = lat.dp
    p1 = np.asarray(p1, float)
    p2 = np.asarray(p2, float)
    span = 2.0 * radius / dp + 5.0
    check_count(span ** 2 if span < 1e100 else math.inf, "the cylinder's cross-section")
    ka = nearest_point(lat, p1)
    kb = nearest_point(lat, p2)
    a = lat.pmin + ka * dp
    b = lat.pmin + kb * dp
    n = b - a
    n2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2]
    if n2 == 0:        # GenCase draws nothing when both ends fall on one lattice point
        return _empty()
    nlen = math.sqrt(n2)
    d1 = -(n[0] * a[0] + n[1] * a[1] + n[2] * a[2])
    d2 = -(n[0] * b[0] + n[1] * b[1] + n[2] * b[2])
    R = math.floor(radius / dp + 0.5)      # exact, as spheres
    reach = CYL_REACH * dp
    rout = max(R * dp + reach, radius) + dp
    lo = np.minimum(a, b) - rout
    hi = np.maximum(a, b) + rout

    def keep(pos):
        s1 = n[0] * pos[:, 0] + n[1] * pos[:, 1] + n[2] * pos[:, 2] + d1
        s2 = n[0] * pos[:, 0] + n[1] * pos[:, 1] + n[2] * pos[:, 2] + d2
        d = _cyl_line_dist(pos, a, b)
        within = (s1 > 0) & (s2 < 0)
        disc = d <= radius
        m = np.zeros(len(pos), dtype=bool)
        if tube:
            m |= within & (np.abs(d - R * dp) < reach)
        if inside:
            m |= within & disc
        if covers[0]:
            m |= (np.abs(s1) / nlen < reach) & disc
        if covers[1]:
            m |= (np.abs(s2) / nlen < reach) & disc
        return m

    return _chunked(lat, lo, hi, keep)


def _axis_frame(p1, p2):
    p1 = np.asarray(p1, float)
    p2 = np.asarray(p2, float)
    ax = p2 - p1
    length = float(np.linalg.norm(ax))
    if not math.isfinite(length):
        raise ValueError(f"the cylinder axis is not finite (points {p1.tolist()}, {p2.tolist()})")
    if length == 0:
        raise ValueError("the two points of the cylinder axis coincide")
    return p1, ax / length, length


#: a free-drawn cylinder's radius (length) of at most this many dp draws no ring (one layer)
FREE_MIN = 0.75


def cylinder_free(lat: Lattice, p1, p2, radius: float):
    """Free-drawn cylinder (``setfrdrawmode auto="true"``): concentric rings of points.

    Per axial layer (``ceil(length/dp)`` equal steps from ``p1`` to ``p2``, both ends included;
    in 2-D only the plane of the case): the centre and
    ``n = ceil(radius/dp)`` rings spaced ``s = radius/n`` apart (the outer one on the radius),
    ring ``k`` with ``ceil(2*pi*k*s/dp)`` equal arcs, starting on the ``e2`` direction (``+z`` for
    an axis along ``+y``) and closing on the start point, which GenCase writes twice. When the
    radius is a whole number of dp the rings are ``k*dp`` with ``ceil(2*pi*k)`` arcs (FSI2's
    cylinder). Measured: the ``free_disc`` probe cases (r = 6.25 dp: 7 rings of 7, 13, 18, 24,
    30, 35, 41 points; r = 3.65 dp: 4 rings of 7, 13, 19, 24).
    """
    o, u, length = _axis_frame(p1, p2)
    dp = lat.dp
    if not math.isfinite(radius):
        raise ValueError(f"the cylinder radius is not finite ({radius})")
    # where the rings start (e2): (-uz, 0, ux) when ux != 0, else (0, -uz, uy) when uy != 0,
    # else (uz, 0, 0); measured on 30 axis directions (exploration cases, docs/gencase-probes.md)
    if u[0] != 0:
        e2 = np.array([-u[2], 0.0, u[0]])
    elif u[1] != 0:
        e2 = np.array([0.0, -u[2], u[1]])
    else:
        e2 = np.array([u[2], 0.0, 0.0])
    e2 /= np.linalg.norm(e2)
    e1 = np.cross(u, e2)
    # axial layers: ceil(length/dp) equal steps from p1 to p2, both ends included; a length of
    # at most 0.75 dp gives the one layer at p1 (measured: 0.74 dp one layer, 0.76 dp two)
    nstep = int(math.ceil(length / dp)) if length > FREE_MIN * dp else 0
    nlayer = 1 if lat.dim == 2 else nstep + 1
    check_count(math.pi * (radius / dp + 1) ** 2 * nlayer, "the free-drawn cylinder")
    # a radius of at most 0.75 dp gives the centre only (measured: 0.75 dp none, 0.751 dp a ring)
    nring = int(np.ceil(radius / dp - EPS)) if radius > FREE_MIN * dp else 0
    step = radius / nring if nring else 0.0
    disk = [np.zeros((1, 2))]
    for k in range(1, nring + 1):
        n = int(np.ceil(2 * np.pi * k * step / dp - EPS))
        th = np.pi / 2 + np.arange(n + 1) * (2 * np.pi / n)
        disk.append(k * step * np.stack([np.cos(th), np.sin(th)], axis=1))
    disk = np.concatenate(disk)
    if lat.dim == 2:
        if abs(u[1]) < 1 - 1e-12:
            raise ValueError("a free-drawn cylinder in a 2-D case needs its axis along y")
        y0 = lat.pmin[1]
        t = (y0 - o[1]) / u[1]
        if t < -EPS * dp or t > length + EPS * dp:
            return np.empty((0, 3))
        ts = np.array([t])
    else:
        ts = np.arange(nstep + 1) * (length / nstep) if nstep else np.zeros(1)
    pts = (o[None, None, :] + ts[:, None, None] * u[None, None, :]
           + disk[None, :, 0:1] * e1[None, None, :] + disk[None, :, 1:2] * e2[None, None, :])
    pts = pts.reshape(-1, 3)
    if lat.dim == 2:
        pts[:, 1] = lat.pmin[1]
    return pts


#: GenCase draws planar and faceted shapes (polygons, triangles, quadrilaterals, lines, prisms,
#: beaches, extrusions, rotated boxes) as triangles whose vertices it first moves to the nearest
#: lattice point (halves up, as :func:`~.lattice.cell_of`), and takes the lattice points less
#: than TRI_REACH dp from the triangle's plane whose projection on it lies less than TRI_REACH dp
#: from the triangle (a segment for a line: the distance to it): measured on all the
#: ``polygon``, ``extrude``, rotated-box ``matrix`` and ``refused_draw*`` probe cases
#: (docs/gencase-probes.md): included points reach up to 0.599987 dp, excluded ones start at
#: 0.600114 dp; points at exactly 0.6 dp go either way by float noise, which
#: :func:`_tri_reach` reproduces for the distance to the plane (not for the in-plane distance).
TRI_REACH = 0.6


def snap_vertices(lat: Lattice, pts):
    """The lattice coordinates (units of dp from pointmin, whole numbers) of the lattice points
    nearest ``pts`` (GenCase moves a triangle's vertices there before drawing it)."""
    return cell_of(lat.coord(np.asarray(pts, float).reshape(-1, 3))).astype(np.float64)


def _seg_d2(p, a, b):
    ab = b - a
    den = ab @ ab
    if den == 0:
        r = p - a
        return np.einsum("ij,ij->i", r, r)
    t = np.clip(((p - a) @ ab) / den, 0.0, 1.0)
    r = p - (a + t[:, None] * ab)
    return np.einsum("ij,ij->i", r, r)


def _dot3(p, n):
    """``p . n`` summed as x, then y, then z, element by element (a matrix product may round
    differently, which decides the points lying exactly on a plane)."""
    p = np.asarray(p, float)
    n = np.asarray(n, float)
    return (p[..., 0] * n[..., 0] + p[..., 1] * n[..., 1]) + p[..., 2] * n[..., 2]


def _tri_reach(lat: Lattice, q, a, b, c, reach):
    """Which lattice points ``q`` (N, 3, lattice coordinates) GenCase's triangle ``abc``
    (snapped, lattice coordinates) takes: less than ``reach`` dp from the triangle's plane, and
    their projection on it less than ``reach`` dp from the triangle (edges and corners rounded);
    a degenerate triangle (a segment or a point): less than ``reach`` dp from it.

    The distance to the plane is computed in metres as ``|n.P - n.A| / |n|`` with
    ``n = (B - A) x (C - A)`` (the vertices and points at ``pointmin + k dp``), each dot
    product summed x, then y, then z (:func:`_dot3`): of the arithmetic tried, this is the one
    that decides the points at exactly ``reach`` dp from the plane as GenCase does (45 of the
    46 such probe points; with the dot products as matrix products, which round differently,
    the solid-mode tie boxes tie_* and 3 of 120 random turned boxes differ)."""
    r2 = reach * reach
    n = np.cross(b - a, c - a)
    nn = n @ n
    if nn == 0:
        d2 = np.minimum(np.minimum(_seg_d2(q, a, b), _seg_d2(q, b, c)), _seg_d2(q, c, a))
        return d2 < r2
    h = (q - a) @ n
    p = q - (h / nn)[:, None] * n          # the projection on the triangle's plane
    s1 = np.cross(b - a, p - a) @ n
    s2 = np.cross(c - b, p - b) @ n
    s3 = np.cross(a - c, p - c) @ n
    inner = (s1 >= 0) & (s2 >= 0) & (s3 >= 0)
    din = np.where(inner, 0.0, np.minimum(np.minimum(_seg_d2(p, a, b), _seg_d2(p, b, c)),
                                           _seg_d2(p, c, a)))
    dp = lat.dp
    aw, bw, cw = (lat.pmin + v * dp for v in (a, b, c))
    nw = np.cross(bw - aw, cw - aw)
    pw = lat.pmin + q * dp
    hw = np.abs(_dot3(pw, nw) - _dot3(aw, nw)) / math.sqrt(_dot3(nw, nw))
    return (hw < reach * dp) & (din < r2)


def _tri_blocks(lat: Lattice, kmin, kmax, margin, chunk=2_000_000):
    """The lattice cells of the box ``[kmin - margin, kmax + margin]`` (lattice coordinates),
    in slabs along z of at most about ``chunk`` cells (bounded memory for big shapes)."""
    lo = np.maximum(np.floor(kmin - margin).astype(np.int64), 0)
    hi = np.minimum(np.ceil(kmax + margin).astype(np.int64), lat.n - 1)
    if lat.dim == 2:
        lo[1], hi[1] = 0, 0
        if kmin[1] - margin > 0 or kmax[1] + margin < 0:
            return
    if np.any(hi < lo):
        return
    per_z = int((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1))
    check_count(per_z * int(hi[2] - lo[2] + 1), "the shape's bounding box")
    step = max(chunk // per_z, 1)
    for z0 in range(int(lo[2]), int(hi[2]) + 1, step):
        z1 = min(z0 + step - 1, int(hi[2]))
        yield lat.block_cells((lo[0], lo[1], z0), (hi[0], hi[1], z1))


def triangles(lat: Lattice, tris):
    """Cells of GenCase's triangles ``tris`` (M, 3, 3) given in snapped lattice coordinates
    (:func:`snap_vertices`): the points closer than :data:`TRI_REACH` dp to one of them."""
    out = []
    for a, b, c in np.asarray(tris, float).reshape(-1, 3, 3):
        kmin = np.minimum(np.minimum(a, b), c)
        kmax = np.maximum(np.maximum(a, b), c)
        for lin in _tri_blocks(lat, kmin, kmax, TRI_REACH):
            q = lat.unlinear(lin).astype(np.float64)
            out.append(lin[_tri_reach(lat, q, a, b, c, TRI_REACH)])
    return _union(out)


def mesh_inside(lat: Lattice, tris):
    """Lattice points inside the closed triangle mesh ``tris`` (snapped lattice coordinates):
    odd number of crossings of a ray in a direction no lattice line follows."""
    tris = np.asarray(tris, float).reshape(-1, 3, 3)
    if not len(tris):
        return _empty()
    ray = np.array([1.0, 0.0001234567, 0.0002345678])
    out = []
    for lin in _tri_blocks(lat, tris.reshape(-1, 3).min(axis=0), tris.reshape(-1, 3).max(axis=0), 0.0):
        q = lat.unlinear(lin).astype(np.float64)
        count = np.zeros(len(q), dtype=np.int64)
        for a, b, c in tris:
            e1, e2 = b - a, c - a
            h = np.cross(ray, e2)
            det = e1 @ h
            if det == 0:
                continue
            s = q - a
            u = (s @ h) / det
            w = np.cross(s, e1)
            v = (w @ ray) / det
            t = (w @ e2) / det
            count += (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
        out.append(lin[count % 2 == 1])
    return _union(out)


def _ear_clip(ex, rank, better):
    """Index triples of the polygon ``ex`` (M, 3) cut by ear clipping: of the ears (a vertex whose
    triangle with its two neighbours turns the polygon's way, in the plane of its largest
    projection, and holds no other vertex) the one of lowest ``rank(i, j, l)`` (``better(a, b)``:
    a ranks before b) is cut first, the earliest on a tie; what is left when no ear is found
    (degenerate) is fanned from its first vertex."""
    ex = np.asarray(ex, float)
    # Newell's normal: the plane to work in
    nrm = np.sum(np.cross(ex, np.roll(ex, -1, axis=0)), axis=0)
    drop = int(np.argmax(np.abs(nrm)))
    u, w = [a for a in range(3) if a != drop]
    sign = 1.0 if nrm[drop] >= 0 else -1.0
    if drop == 1:
        sign = -sign                      # (z, x) is the right-handed pair about y
    q = ex[:, [u, w]] * np.array([1.0, sign])

    def turn(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    idx = list(range(len(ex)))
    tris = []
    while len(idx) > 3:
        m = len(idx)
        best, best_key = None, None
        for j in range(m):
            i, l = idx[j - 1], idx[(j + 1) % m]
            a, b, c = q[i], q[idx[j]], q[l]
            if turn(a, b, c) <= 0:
                continue
            if any(turn(a, b, q[o]) >= 0 and turn(b, c, q[o]) >= 0 and turn(c, a, q[o]) >= 0
                   for o in idx if o not in (i, idx[j], l)):
                continue
            key = rank(i, idx[j], l)
            if best is None or better(key, best_key):
                best, best_key = j, key
        if best is None:
            break
        tris.append((idx[best - 1], idx[best], idx[(best + 1) % m]))
        del idx[best]
    for t in range(1, len(idx) - 1):
        tris.append((idx[0], idx[t], idx[t + 1]))
    return tris


def _area_ears(k, exact=None):
    """:func:`fan`'s index triples: the ear of smallest area, measured on ``exact`` (default ``k``)."""
    ex = np.asarray(k if exact is None else exact, float)
    return _ear_clip(ex, lambda i, j, l: np.linalg.norm(np.cross(ex[j] - ex[i], ex[l] - ex[i])),
                     lambda a, b: a < b * (1 - 1e-12))


def fan(k, exact=None):
    """Triangles of a polygon's snapped vertices ``k`` (M, 3) by ear clipping as GenCase: of the
    ears (a vertex whose triangle with its two neighbours turns the polygon's way and holds no
    other vertex), the one whose triangle has the smallest area, measured on the unsnapped
    vertices ``exact`` (default ``k``), is cut off first (the earliest on a tie), and so on.
    Measured on non-planar polygons and beach caps (probe cases polygon_nonplanar-pentagon_3d,
    polygon_nonplanar-hexagon_3d, polygon_beach*); a concave polygon is not filled across its
    notch (polygon_concave_2d). The turning is judged in the plane of the polygon's largest
    projection."""
    k = np.asarray(k, float)
    if len(k) < 3:
        return np.stack([k[0], k[-1], k[-1]])[None]
    return np.stack([k[list(t)] for t in _area_ears(k, exact)])


def polygon(lat: Lattice, vertices):
    """GenCase's ``drawpolygon``: the triangles of its snapped vertices (:func:`fan`); with 4
    points, the triangles (0, 1, 2) and (0, 2, 3) as ``drawquadri`` (probe case
    polygon_nonplanar-quad_3d, where the smallest-ear rule would split it the other way)."""
    v = np.asarray(vertices, float)
    k = snap_vertices(lat, v)
    if len(k) == 4:
        return triangles(lat, np.stack([k[[0, 1, 2]], k[[0, 2, 3]]]))
    return triangles(lat, fan(k, v))


def segments(lat: Lattice, pts, closed=False):
    """GenCase's lines between consecutive points (snapped): points closer than TRI_REACH dp."""
    k = snap_vertices(lat, pts)
    n = len(k) if closed else len(k) - 1
    tris = [np.stack([k[i], k[(i + 1) % len(k)], k[(i + 1) % len(k)]]) for i in range(n)]
    return triangles(lat, np.array(tris)) if tris else _empty()


def quads(lat: Lattice, quad_list):
    """Triangles ``(q0, q1, q2)``, ``(q0, q2, q3)`` of each quadrilateral (snapped vertices)."""
    tris = []
    for q in quad_list:
        k = snap_vertices(lat, q)
        tris += [np.stack([k[0], k[1], k[2]]), np.stack([k[0], k[2], k[3]])]
    return np.array(tris).reshape(-1, 3, 3)


def prism(lat: Lattice, pts, surface=True, inside=True):
    """GenCase's ``drawprism``: the triangle of points 0-2, the triangle of points 3-5 and the
    three side quadrilaterals (the surface of :func:`closed_extrusion`; probe cases
    ``refused_drawprism_*``, ``polygon_prism-*``), filled (when the first triangle's normal
    points towards the second) with the points strictly inside its five planes, as a solid
    turned box's prisms (:func:`_prism_planes_inside`; exploration prism3_rot, a prism turned
    about (1, 1, 0), where the inside of the snapped mesh misses 1-3 points)."""
    k = np.asarray(pts, float)
    skin = closed_extrusion(lat, k[0:3], k[3:6], surface=True, inside=False)
    if not inside:
        return skin if surface else _empty()
    kb, kt = snap_vertices(lat, k[0:3]), snap_vertices(lat, k[3:6])
    n = np.cross(kb[1] - kb[0], kb[2] - kb[0])
    if n @ (kt.mean(axis=0) - kb.mean(axis=0)) <= 0:
        return skin if surface else _empty()
    inner = _prism_planes_inside(lat, kb, kt)
    return _union([skin, inner]) if surface else np.setdiff1d(inner, skin)


def closed_extrusion(lat: Lattice, base, top, skip=(), surface=True, inside=True):
    """A closed solid between the polygon ``base`` and the polygon ``top`` (the same number of
    points, in the same order): the two caps (triangulated as :func:`fan`) and one wall (two
    triangles) between each pair of consecutive points, the last back to the first, all with
    snapped vertices. ``skip``: parts left out (0: the base cap, 1: the top cap, 2 + i: the wall
    from point i to point i + 1), as GenCase's ``mask``. The inside is drawn only when nothing is
    left out and the base's normal (right hand, in the order of its points) points towards the
    top, as GenCase fills it (probe cases ``refused_drawprism_*``, ``polygon_prism-reversed_3d``,
    ``polygon_beach*``); draw mode ``solid`` (``surface`` False) draws the inside without the
    points the surface takes (``polygon_prism-solid_3d``)."""
    kb = snap_vertices(lat, base)
    kt = snap_vertices(lat, top)
    m = len(kb)
    parts = []
    if 0 not in skip:
        parts.append(fan(kb, base))
    if 1 not in skip:
        parts.append(fan(kt, top))
    for i in range(m):
        if 2 + i in skip:
            continue
        j = (i + 1) % m
        parts.append(np.stack([np.stack([kb[i], kb[j], kt[j]]), np.stack([kb[i], kt[j], kt[i]])]))
    if not parts:
        return _empty()
    tris = np.concatenate(parts)
    skin = triangles(lat, tris)
    out = [skin] if surface else []
    if inside and not skip:
        n = np.sum(np.cross(kb, np.roll(kb, -1, axis=0)), axis=0)      # the base's normal
        if n @ (kt.mean(axis=0) - kb.mean(axis=0)) > 0:
            inner = mesh_inside(lat, tris)
            out.append(inner if surface else np.setdiff1d(inner, skin))
    return _union(out)


#: the quadrilateral faces of a box given by its 8 corners ``p + s * (x, y, z)``, corner
#: index ``x + 2 y + 4 z`` (the order in which :func:`fan` meets their vertices)
BOX_QUADS = {"bottom": (1, 3, 2, 0), "top": (5, 7, 6, 4), "front": (1, 5, 4, 0),
             "back": (3, 7, 6, 2), "left": (2, 6, 4, 0), "right": (3, 7, 5, 1)}


#: GenCase draws a solid turned box as two triangular prisms, split by the plane through the
#: corners 1, 2, 5 and 6 (the diagonal from (xmax, ymin) to (xmin, ymax) of the bottom and top
#: faces, as for the aligned box: box_inner_wall_cells): the bottom triangles of each, as corner
#: indices (the top ones are the same + 4). Measured on polygon_turned-box-solid_3d, the
#: matrix_rotate* probe cases and 70 random turned boxes (exploration, docs/gencase-conventions.md).
BOX_PRISMS = ((0, 1, 2), (1, 3, 2))


def _plane_normals(lat, planes, centre):
    """For each plane (V0, V1, V2) (lattice coordinates), ``(n, n.V1)`` in metres (vertices at
    ``pointmin + k dp``) with ``n = (V2 - V1) x (V0 - V1)`` turned towards ``centre``: a point
    ``P`` (metres) is strictly inside when ``n.P - n.V1 > 0``. Of the arithmetic tried, this
    decides the points lying exactly on a plane as GenCase does (24 of 25 such points)."""
    out = []
    cw = lat.pmin + np.asarray(centre, float) * lat.dp
    for v0, v1, v2 in planes:
        a0, a1, a2 = (lat.pmin + np.asarray(v, float) * lat.dp for v in (v0, v1, v2))
        n = np.cross(a2 - a1, a0 - a1)
        if n @ (cw - a1) < 0:
            n = -n
        out.append((n, _dot3(a1, n)))
    return out


def _strictly_inside(lat, cells, normals):
    pw = lat.pmin + lat.unlinear(cells).astype(np.float64) * lat.dp
    keep = np.ones(len(cells), bool)
    for n, d in normals:
        keep &= _dot3(pw, n) - d > 0
    return cells[keep]


def _prism_planes_inside(lat, kb, kt, bounds=None):
    """Lattice points strictly inside the five planes of a prism with snapped vertices ``kb``
    (bottom) and ``kt`` (top), as GenCase fills a solid turned box: its two caps (B0, B1, B2),
    (T0, T1, T2) and, for each wall from point i to point j, the plane (B_i, B_j, T_i) (which is
    not one of the wall's two drawn triangles when the snapped wall is not planar), tested as
    :func:`_plane_normals`. Such a plane can leave the prism's bounding box by a fraction of a
    cell: the points tested are those of ``bounds`` (lattice coordinates (lo, hi); default the
    prism's bounding box). For a turned box GenCase tests the bounding box of all its 8 snapped
    corners: exploration rb14 keeps a point outside its prism's box but inside the whole box's;
    rb38 and polygon_turned-box-solid_3d_dp0.008 leave out a point on a plane just outside the
    whole box's."""
    planes = [(kb[0], kb[1], kb[2]), (kt[0], kt[1], kt[2])]
    planes += [(kb[i], kb[(i + 1) % 3], kt[i]) for i in range(3)]
    normals = _plane_normals(lat, planes, np.concatenate([kb, kt]).mean(axis=0))
    if bounds is None:
        allk = np.concatenate([kb, kt])
        bounds = (allk.min(axis=0), allk.max(axis=0))
    out = [_strictly_inside(lat, lin, normals) for lin in _tri_blocks(lat, bounds[0], bounds[1], 0.0)]
    return _union(out)


def box_solid_turned(lat: Lattice, corners):
    """A solid box under a rotation, from its 8 transformed ``corners`` (index ``x + 2 y + 4 z``):
    the two prisms of :data:`BOX_PRISMS`, each
    - drawn as its surface: the two caps and the two outer walls, each wall as the triangles
      (B_i, B_j, T_j), (B_i, T_j, T_i) (:func:`triangles`);
    - and its inner wall (corners 1, 2, 5, 6) in the same way but only the cells strictly
      between its two cap planes (so the inner wall is drawn with both diagonals, one from
      each prism, and does not reach past the bottom and top faces);
    - filled with the points of the box's bounding box (snapped corners) strictly inside its
      five planes (:func:`_prism_planes_inside`).
    The same holds in 2-D (the box's y range is then the -1..1 of the case)."""
    k = snap_vertices(lat, corners)
    out = []
    for b in BOX_PRISMS:
        kb, kt = k[list(b)], k[[i + 4 for i in b]]
        # the caps as (P1, P2, P0): only the points exactly 0.6 dp from a cap's plane depend on
        # which vertex comes first (_tri_reach); P1 or P2 first fits all 120 random 3-D
        # exploration boxes, P0 first misses 2 such points (rb29)
        outer, inner = [np.roll(kb, -1, axis=0), np.roll(kt, -1, axis=0)], []
        for i in range(3):
            j = (i + 1) % 3
            wall = [np.stack([kb[i], kb[j], kt[j]]), np.stack([kb[i], kt[j], kt[i]])]
            (inner if {b[i], b[j]} == {1, 2} else outer).extend(wall)
        out.append(triangles(lat, np.array(outer)))
        caps = _plane_normals(lat, [(kb[0], kb[1], kb[2]), (kt[0], kt[1], kt[2])],
                              np.concatenate([kb, kt]).mean(axis=0))
        out.append(_strictly_inside(lat, triangles(lat, np.array(inner)), caps))
        out.append(_prism_planes_inside(lat, kb, kt, (k.min(axis=0), k.max(axis=0))))
    return _union(out)


def box_turned(lat: Lattice, corners, faces, solid):
    """A box under a rotation, as GenCase draws it, from its 8 transformed ``corners``:
    a solid box is :func:`box_solid_turned`; each face of a box drawn by faces, ``q`` =
    :data:`BOX_QUADS` ``[face]``, is the two snapped triangles ``(q1, q2, q3)`` and ``(q1, q3, q0)``
    (a fixed diagonal q1-q3: an ear-clipping split, whose four ears tie in area on a rectangle,
    misses GenCase by 2 points on a layered turned box at dp 0.0137, exploration notes of issue
    17). Probe cases ``matrix_rotate*``, ``matrix_rotate*-layers``, ``polygon_turned-box-faces_3d``
    and ``polygon_turned-box-solid_3d`` match."""
    c = np.asarray(corners, float)
    if solid:
        return box_solid_turned(lat, c)
    k = snap_vertices(lat, c)
    out = []
    for f, q in BOX_QUADS.items():
        if f in faces:
            kq = k[list(q)]
            out.append(triangles(lat, np.stack([kq[[1, 2, 3]], kq[[1, 3, 0]]])))
    return _union(out)


def extrusion(lat: Lattice, base, extrude, closed, offsets=(0.0,)):
    """GenCase's ``drawextrude``: one wall (two triangles, snapped vertices) per segment of the
    profile ``base`` along ``extrude`` (the closing segment too when ``closed``), never filled
    (probe cases ``extrude_closed_3d``); a layer offset ``v`` draws the profile moved ``v`` dp
    along the walls' normals (mitre joints) in the same way."""
    base = np.asarray(base, float)
    e = np.asarray(extrude, float)
    m = len(base)
    nseg = m if closed else m - 1
    nrm = []
    for i in range(nseg):
        n = np.cross(base[(i + 1) % m] - base[i], e)
        ln = np.linalg.norm(n)
        nrm.append(n / ln if ln > 0 else np.zeros(3))
    out = []
    for v in offsets:
        # the layer's profile: each vertex moved so that every segment lies v dp off its own
        # (mitre joints; the ends of an open profile along their segment's normal), then
        # snapped as any vertex (probe cases extrude_profile-layers_2d)
        prof = base.copy()
        if v:
            for i in range(m):
                before = nrm[i - 1] if (i > 0 or closed) else None
                after = nrm[i] if i < nseg else None
                if before is None or after is None:
                    n = after if before is None else before
                    off = n
                else:
                    s_ = before + after
                    den = s_ @ before
                    off = s_ / den if den > 1e-12 else after
                prof[i] = base[i] + off * v * lat.dp
        k = snap_vertices(lat, prof)
        ke = snap_vertices(lat, prof + e)
        tris = []
        for i in range(nseg):
            j = (i + 1) % m
            tris += [np.stack([k[i], k[j], ke[j]]), np.stack([k[i], ke[j], ke[i]])]
        if tris:
            out.append(triangles(lat, np.array(tris)))
    return _union(out)



def flat(a, b, c):
    """True when the triangle ``abc`` (unsnapped, after the matrix) has no area: GenCase draws
    nothing for it (``drawtriangle`` / ``drawtriangles`` with two equal or three exactly
    collinear points, probe cases ``more_degenerate*``); a segment is ``flat(a, b, b)``."""
    return not np.any(np.cross(np.asarray(b, float) - a, np.asarray(c, float) - a))


def _seg_reach_world(lat: Lattice, q, a, b, reach):
    """Lattice points ``q`` (lattice coordinates) closer than ``reach`` dp to the segment ``ab``
    (snapped ends, lattice coordinates), the distance computed in metres with positions
    ``pointmin + k dp`` as ``|(P - A) - t (B - A)|`` (t clamped to 0..1): this decides the points
    at exactly 0.6 dp as GenCase does (probe cases ``more_lines_2d_dp0.01`` and
    ``more_lineto_2d_dp0.01``: two such points each, in; ``more_wire-extrude-closed_3d_dp0.0137``:
    one, out). The same test in lattice units gets all 5 wrong, ``|P - (A + t (B - A))|`` in
    metres the last one; the cross-product distance fits them too."""
    aw, bw = lat.pmin + a * lat.dp, lat.pmin + b * lat.dp
    ap = (lat.pmin + q * lat.dp) - aw
    ab = bw - aw
    den = ab @ ab
    if den == 0:
        r = ap
    else:
        t = np.clip((ap @ ab) / den, 0.0, 1.0)
        r = ap - t[:, None] * ab
    return np.einsum("ij,ij->i", r, r) < (reach * lat.dp) ** 2


def lines(lat: Lattice, ends):
    """Cells of GenCase's segments ``ends`` (M, 2, 3; unsnapped, after the matrix): each with its
    ends snapped, the points closer than :data:`TRI_REACH` dp (:func:`_seg_reach_world`); a
    segment of length zero (unsnapped) draws nothing (probe case ``more_degenerate-line_3d``)."""
    out = []
    for a, b in np.asarray(ends, float).reshape(-1, 2, 3):
        if not np.any(a != b):
            continue
        ka, kb = snap_vertices(lat, np.stack([a, b]))
        for lin in _tri_blocks(lat, np.minimum(ka, kb), np.maximum(ka, kb), TRI_REACH):
            q = lat.unlinear(lin).astype(np.float64)
            out.append(lin[_seg_reach_world(lat, q, ka, kb, TRI_REACH)])
    return _union(out)


def ring(pts):
    """The closed outline of ``pts`` as segment ends (M, 2, 3)."""
    p = np.asarray(pts, float)
    return np.stack([p, np.roll(p, -1, axis=0)], axis=1)


def polygon_wire(lat: Lattice, pts):
    """Draw mode wire of a polygon (``drawpolygon``, a cap of ``drawbeach``): with 3 or 4 points
    its outline (no diagonal for 4: probe cases ``more_wire-quadri_3d``, exploration
    b27_poly4_wire), with more the edges of its :func:`fan` triangles (``more_wire-hexagon_3d``),
    as :func:`lines`."""
    p = np.asarray(pts, float)
    return lines(lat, ring(p) if len(p) <= 4 else fan_edges(lat, p))


def fan_edges(lat: Lattice, pts):
    """The edges of the :func:`fan` triangles of the polygon ``pts``, as segment ends in metres
    at the snapped corners (for :func:`lines`, which snaps them to themselves)."""
    p = np.asarray(pts, float)
    k = snap_vertices(lat, p)
    ends = [np.stack([t[i], t[(i + 1) % 3]]) for t in fan(k, p) for i in range(3)]
    return lat.pmin + np.stack(ends) * lat.dp

def triangle_set(lat: Lattice, corners, wire=False):
    """Cells of GenCase's independent triangles ``corners`` (M, 3, 3), unsnapped, after the
    matrix (``drawtriangles``, ``drawtrianglesfan``, ``drawtrianglesstrip``): each one with its
    vertices snapped (:func:`triangles`), or in draw mode ``wire`` its three edges
    (:func:`lines`); triangles without area (:func:`flat`) draw nothing. Never filled, in
    any draw mode (probe cases ``more_triangles*``, ``more_fan*``, ``more_strip*``)."""
    c = np.asarray(corners, float).reshape(-1, 3, 3)
    keep = [t for t in c if not flat(*t)]
    if not keep:
        return _empty()
    if wire:
        return lines(lat, np.stack([t[[i, (i + 1) % 3]] for t in keep for i in range(3)]))
    return triangles(lat, snap_vertices(lat, np.concatenate(keep)).reshape(-1, 3, 3))


def _plane_side(lat: Lattice, a, b, c, q):
    """``n.P - n.A`` in metres, ``n = (B - A) x (C - A)``, for lattice points ``q`` (N, 3) and
    the triangle ``abc`` (lattice coordinates), summed component by component in x, y, z order
    (points on the plane are then decided by GenCase's rounding: probe case
    ``more_pyramid-solid-pentagon_3d``, whose point (18, 9, 9) at dp 0.01 lies on a wall and is
    in)."""
    aw, bw, cw = (lat.pmin + v * lat.dp for v in (a, b, c))
    n = np.cross(bw - aw, cw - aw)
    pw = lat.pmin + q * lat.dp
    return (pw[:, 0] * n[0] + pw[:, 1] * n[1] + pw[:, 2] * n[2]) - (n[0] * aw[0] + n[1] * aw[1] + n[2] * aw[2])


def _tetra_inside(lat: Lattice, verts, q):
    """Lattice points ``q`` strictly inside the tetrahedron ``verts`` (4, 3; lattice coordinates),
    each face's side computed by :func:`_plane_side`."""
    ok = np.ones(len(q), bool)
    for a, b, c, o in ((1, 2, 3, 0), (0, 1, 2, 3), (0, 2, 3, 1), (0, 3, 1, 2)):
        side = np.sign(_plane_side(lat, verts[a], verts[b], verts[c], verts[o][None])[0])
        if side == 0:
            return np.zeros(len(q), bool)
        ok &= side * _plane_side(lat, verts[a], verts[b], verts[c], q) > 0
    return ok


def prism_interior(lat: Lattice, pts):
    """The lattice points strictly inside the prism of ``pts`` (6, 3; after the matrix) as
    GenCase's ``fillprism`` takes them, with its vertices snapped: within the bounding box of the
    snapped vertices and on the inner side of the planes of its two triangles (0-2, 3-5) and of
    one plane per side wall, the one through (B_i, B_i+1, T_i+1) even when the snapped wall is
    not planar (probe case ``more_fillprism-nonplanar_3d``: the true polyhedron, both triangles
    of each wall, misses 123 points at dp 0.01, this rule none). Each side is computed by
    :func:`_plane_side` (points on a slanted wall are then decided by GenCase's rounding: probe
    case ``more_fillprism_3d``, whose points on the slanted wall are in). Empty when the first
    triangle's normal (right hand) does not point towards the second
    (``more_fillprism-reversed_3d``)."""
    k = snap_vertices(lat, pts)
    kb, kt = k[:3], k[3:]
    walls = []
    for i in range(3):
        j = (i + 1) % 3
        walls.append((kb[i], kb[j], kt[j]) if np.any(kb[i] != kb[j]) else (kb[i], kt[j], kt[i]))
    n = np.cross(kb[1] - kb[0], kb[2] - kb[0])
    if n @ (kt.mean(axis=0) - kb.mean(axis=0)) <= 0:
        return _empty()
    planes = [tuple(kb), tuple(kt)] + walls
    c = k.mean(axis=0)[None]
    out = []
    for lin in _tri_blocks(lat, k.min(axis=0), k.max(axis=0), 0.0):
        q = lat.unlinear(lin).astype(np.float64)
        ok = np.ones(len(q), bool)
        for a, b, cc in planes:
            side = np.sign(_plane_side(lat, a, b, cc, c)[0])
            if side == 0:
                return _empty()
            ok &= side * _plane_side(lat, a, b, cc, q) > 0
        out.append(lin[ok])
    return _union(out)

def pyramid(lat: Lattice, pts, skip=(), mode="full", masked=None):
    """GenCase's ``drawpyramid``: point 0 is the apex, points 1.. the base polygon (measured on
    the probe cases ``more_pyramid*``):

    * surface: the base triangulated and one wall triangle (apex, B_i, B_i+1) per base edge, the
      last back to B_0, all with snapped vertices; ``skip`` (GenCase's ``mask``) leaves out
      parts: 0 the base, 1 + i the wall from B_i. A flat convex base (:func:`_flat_convex`, on
      the points as given) is triangulated as :func:`fan`; any other base by
      :func:`_pyramid_base` (smallest vertex angle of the snapped base first: fits probes
      more_pyramid-nonplanar_3d and more_pyramid-concave-nonplanar_3d and 7 of 11 exploration
      bases at dp 0.01, docs/gencase-conventions.md; GenCase's own rule is not known);
    * inside: only when no ``mask`` is given (``masked``, default: ``skip`` not empty; a mask bit
      beyond the last wall draws every part but still leaves the pyramid unfilled) and the base's normal (right hand, in the order of
      its points) points towards the apex; the lattice points strictly inside one of the
      tetrahedra (apex, base triangle) (:func:`_tetra_inside`: points on the base plane and on
      the walls are out, but for GenCase's rounding); a flat convex base instead gives one solid,
      the points strictly inside the wall planes and the plane of the snapped B_0, B_1, B_2
      (exploration e4_tp, docs/gencase-conventions.md); any other base (not flat, or concave), also
      each tetrahedron's inner faces (apex, B_i, B_j) on a base diagonal, drawn as triangles, only
      their cells strictly on the apex's side of that tetrahedron's base triangle (probe
      more_pyramid-nonplanar_3d, exploration np/c5/tilt4/cp/sp in solid mode: 0 off but float
      ties; a flat convex base has no such band: more_pyramid-solid-pentagon_3d);
    * draw modes: ``full`` surface and inside, ``face`` the surface, ``solid`` the inside alone
      (the surface is not taken away, unlike drawprism; a masked pyramid draws its surface, a
      reversed one nothing), ``wire`` the edges of the walls and of the base fanned from B_0
      (not the :func:`fan` of the surface), the base's fan left out by the mask.
    """
    p = np.asarray(pts, float)
    k = snap_vertices(lat, p)
    apex, kb = k[0], k[1:]
    m = len(kb)
    walls = [np.stack([apex, kb[i], kb[(i + 1) % m]]) for i in range(m) if 1 + i not in skip]
    if mode == "wire":
        base0 = [np.stack([p[1], p[i], p[i + 1]]) for i in range(2, m)] if 0 not in skip else []
        wl = [np.stack([p[0], p[1 + i], p[1 + (i + 1) % m]]) for i in range(m) if 1 + i not in skip]
        segs = [t[[i, (i + 1) % 3]] for t in wl + base0 for i in range(3)]
        return lines(lat, np.stack(segs)) if segs else _empty()
    planar = _flat_convex(p[1:])
    order = _area_ears(kb, p[1:]) if planar else _pyramid_base(kb)
    base = [kb[list(t)] for t in order] if 0 not in skip else []
    tris = walls + base
    skin = triangles(lat, np.stack(tris)) if tris else _empty()
    nrm = np.sum(np.cross(kb, np.roll(kb, -1, axis=0)), axis=0)
    masked = bool(skip) if masked is None else masked
    fill = not masked and nrm @ (apex - kb.mean(axis=0)) > 0
    if mode == "face" or (mode == "solid" and masked):
        return skin
    out = [] if mode == "solid" else [skin]
    if fill:
        lo = np.minimum(kb.min(axis=0), apex)
        hi = np.maximum(kb.max(axis=0), apex)
        # a flat convex base: one solid, strictly inside the wall planes and the plane of the
        # snapped B_0, B_1, B_2 (exploration e4_tp: a tilted flat base whose snapped points are not
        # coplanar, 0 off; the planes of the other three corners 22-70 off)
        centre = np.concatenate([apex[None], kb]).mean(axis=0)
        one = planar and m > 3 and np.any(np.cross(kb[1] - kb[0], kb[2] - kb[0]) != 0)
        planes = [(apex, kb[i], kb[(i + 1) % m], centre) for i in range(m)] + [(kb[0], kb[1], kb[2], apex)]
        for lin in _tri_blocks(lat, lo, hi, 0.0):
            q = lat.unlinear(lin).astype(np.float64)
            if one:
                ok = np.ones(len(q), bool)
                for a, b, c, o in planes:
                    sgn = np.sign(_plane_side(lat, a, b, c, o[None])[0])
                    ok &= sgn * _plane_side(lat, a, b, c, q) > 0
            else:
                ok = np.zeros(len(q), bool)
                for t in order:
                    ok |= _tetra_inside(lat, np.stack([apex, kb[t[0]], kb[t[1]], kb[t[2]]]), q)
            out.append(lin[ok])
        # each tetrahedron draws its inner faces (apex, B_i, B_j), a diagonal B_i-B_j of the base,
        # keeping the cells strictly on the apex's side of its own base triangle's plane
        for t in (() if planar else order):
            for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
                if (b - a) % m in (1, m - 1):
                    continue
                il = triangles(lat, np.stack([apex, kb[a], kb[b]])[None])
                if not len(il):
                    continue
                qq = lat.unlinear(il).astype(np.float64)
                bt = [kb[j] for j in t]
                sgn = np.sign(_plane_side(lat, bt[0], bt[1], bt[2], apex[None])[0])
                out.append(il[sgn * _plane_side(lat, bt[0], bt[1], bt[2], qq) > 0])
    return _union(out)


def _flat_convex(ex, tol=1e-5):
    """Whether the polygon ``ex`` (M, 3; unsnapped) is planar (every point within ``tol`` times
    its size of the plane of Newell's normal through the mean) and convex (every vertex turns the
    same way about that normal)."""
    ex = np.asarray(ex, float)
    nrm = np.sum(np.cross(ex, np.roll(ex, -1, axis=0)), axis=0)
    size = float(np.max(np.ptp(ex, axis=0)))
    ln = float(np.linalg.norm(nrm))
    if ln == 0 or size == 0:
        return True
    n = nrm / ln
    if np.max(np.abs((ex - ex.mean(axis=0)) @ n)) > tol * size:
        return False
    turns = np.cross(ex - np.roll(ex, 1, axis=0), np.roll(ex, -1, axis=0) - ex) @ n
    return bool(np.all(turns > 0))


def _pyramid_base(ex):
    """The triangles (index triples) of a drawpyramid's base polygon ``ex`` (M, 3; snapped):
    ear clipping (:func:`_ear_clip`), the ear with the smallest angle at its vertex cut first."""
    ex = np.asarray(ex, float)

    def angle(i, j, l):
        e1, e2 = ex[i] - ex[j], ex[l] - ex[j]
        cosv = (e1 @ e2) / (np.linalg.norm(e1) * np.linalg.norm(e2))
        return math.acos(min(1.0, max(-1.0, cosv)))

    return _ear_clip(ex, angle, lambda a, b: a < b - 1e-12)


#: GenCase's ellipsoid (``drawellipsoid``): the two points are its foci and ``radius`` the sum of
#: the distances from a point of its surface to them (so its semi-axis along the foci is
#: radius/2). Drawn about the foci moved to their nearest lattice points (halves up; in 2-D the
#: y coordinate too, on the lattice of pitch dp through pointmin), with S the sum of the distances
#: from a lattice point to them and R the radius rounded to whole dp (halves up), in dp: full
#: mode, S < R + ELLIPSOID_REACH (values in (0.5952, 0.6015) fit); face mode,
#: R - ELLIPSOID_INNER < S < R + ELLIPSOID_REACH (inner values in [0.5969, 0.6064) fit); solid mode,
#: S <= r with the exact radius r, in metres (GenCase's float-noise ties at S = r are reproduced
#: with positions pointmin + k dp and Euclidean norms in double precision). Measured on the
#: ``ellipsoid_*`` probe cases and about 70 exploration cases (docs/gencase-conventions.md).
ELLIPSOID_REACH = 0.6
ELLIPSOID_INNER = 0.6


def ellipsoid_lattice(lat: Lattice, f1, f2, radius: float, mode="full"):
    """GenCase's ellipsoid of foci ``f1``, ``f2`` whose points sum ``radius`` of distance to them,
    in draw mode ``mode`` (``full``, ``face`` or ``solid``): see :data:`ELLIPSOID_REACH`."""
    dp = lat.dp
    span = radius / dp + 5.0
    check_count(span ** lat.dim if span < 1e100 else math.inf, "the ellipsoid")
    # the foci on the nearest lattice points (an unbounded lattice: in 2-D also along y)
    g1 = lat.pmin + cell_of(lat.coord(f1)) * dp
    g2 = lat.pmin + cell_of(lat.coord(f2)) * dp
    R = math.floor(radius / dp + 0.5 + EPS)
    if mode == "solid":
        inner, outer = None, radius
    elif mode == "face":
        inner, outer = (R - ELLIPSOID_INNER) * dp, (R + ELLIPSOID_REACH) * dp
    else:
        inner, outer = None, (R + ELLIPSOID_REACH) * dp
    if np.linalg.norm(g2 - g1) > outer:
        return _empty()
    centre = 0.5 * (g1 + g2)
    half = 0.5 * outer          # no point of the ellipsoid is further than this from its centre

    def keep(pos):
        s = np.linalg.norm(pos - g1, axis=1) + np.linalg.norm(pos - g2, axis=1)
        m = s <= outer if mode == "solid" else s < outer
        if inner is not None:
            m &= s > inner
        return m

    return _chunked(lat, centre - half, centre + half, keep)


def points_lattice(lat: Lattice, pts):
    """GenCase's ``drawpoint`` / ``drawpoints``: each point takes the lattice point whose cell holds
    it (halves up); points outside the domain are left out, and in 2-D those a half dp or more off
    the case plane (strictly within: y = +-dp/2 is left out, measured)."""
    pts = np.asarray(pts, float).reshape(-1, 3)
    if lat.dim == 2:
        pts = pts[np.abs(pts[:, 1] - lat.pmin[1]) < 0.5 * lat.dp]
    ijk = cell_of(lat.coord(pts))
    if lat.dim == 2:
        ijk[:, 1] = 0
    ijk = ijk[lat.inside(ijk)]
    return np.unique(lat.linear(ijk))


#: in 2-D a free-drawn point within this many dp of the case plane is put on it, others are left out
FREE_POINT_PLANE = 0.1


def points_free(lat: Lattice, pts):
    """Positions GenCase keeps of free-drawn points (``drawpoints`` under ``setfrdrawmode
    auto="true"``); duplicates stay. A point is kept when it is not below pointmin on any axis and
    either the cell that holds it is in the domain or a lattice point of the domain is closer
    than FREE_CONFLICT dp (beyond the last lattice point: kept up to 0.75 dp from it on its row,
    0.71 dp when 0.24 dp off the row, measured); in 2-D see :data:`FREE_POINT_PLANE`."""
    pts = np.asarray(pts, float).reshape(-1, 3).copy()
    if lat.dim == 2:
        pts = pts[np.abs(pts[:, 1] - lat.pmin[1]) <= FREE_POINT_PLANE * lat.dp * (1 + EPS)]
        pts[:, 1] = lat.pmin[1]
    k = lat.coord(pts)
    ijk = cell_of(k)
    if lat.dim == 2:
        ijk[:, 1] = 0
    nearest = np.clip(ijk, 0, lat.n - 1)
    near = np.linalg.norm(lat.pmin + nearest * lat.dp - pts, axis=1) < FREE_CONFLICT * lat.dp
    keep = np.all(pts >= lat.pmin, axis=1) & (lat.inside(ijk) | near)
    return pts[keep]
