"""Point sets of the GenCase drawing primitives on a :class:`~sphflex.cases.lattice.Lattice`.

Each function returns the linear indices of the lattice cells a shape covers (sorted, unique),
or positions for free-drawn shapes. All work is vectorised over candidate cells; nothing loops
over particles in Python.

Inclusion rules (see ``docs/gencase-conventions.md``):

* boxes and their faces take every cell they touch (``cell_of`` rounding of their limits);
* spheres and cylinders are drawn about lattice points (the one nearest a sphere's centre, those
  nearest a cylinder's axis ends) with the radius rounded to whole dp: see :data:`SPHERE_REACH`
  and :data:`CYL_REACH`;
* planar polygons (drawpolygon, drawextrude faces, rotated box faces) take the cells that
  contain a sample of the polygon, sampled at dp/4 including its edges.
"""
from __future__ import annotations

import math

import numpy as np

from .lattice import EPS, FREE_CONFLICT, Lattice, cell_of, check_count

FACES = ("bottom", "top", "left", "right", "front", "back")
# face -> (axis, side) with side 0 = the lower limit, 1 = the upper limit
FACE_AXIS = {"left": (0, 0), "right": (0, 1), "front": (1, 0), "back": (1, 1),
             "bottom": (2, 0), "top": (2, 1)}


def _empty():
    return np.empty(0, dtype=np.int64)


def box_aligned(lat: Lattice, pmin, pmax, faces, solid: bool, interior_only=False, layers=(0.0,), size=None):
    """Cells of an axis-aligned box ``[pmin, pmax]``.

    ``solid``: all cells of the box (grown by each layer offset); otherwise, for every layer,
    the selected ``faces`` of the box grown by ``layer * dp`` on each side that has a selected
    face (GenCase: the layers of two faces meet at their corner; probe family ``layers`` of
    docs/gencase-probes.md).
    ``interior_only``: the solid box without its outer cell layer (draw mode ``solid``).
    ``size``: the box's size as the case gives it (``pmax - pmin`` when None): a layer's upper
    faces are computed from it as GenCase does (:func:`_layer_limits`).
    """
    pmin = np.asarray(pmin, float)
    pmax = np.asarray(pmax, float)
    size = pmax - pmin if size is None else np.asarray(size, float)
    out = []
    for v in layers:
        glo, ghi = _layer_limits(pmin, pmax, size, v, lat.dp)
        if solid:
            lo, hi = [], []
            for a in range(3):
                l_, h_ = _range(lat, glo[a], ghi[a], a)
                lo.append(l_)
                hi.append(h_)
            if interior_only:
                out.append(_block(lat, [x + 1 for x in lo], [x - 1 for x in hi]))
                # GenCase also keeps the cells of its triangulation's inner face (the diagonal
                # plane) through the inside layers of z: box_diagonal_cells; not when the box is
                # one cell across in x or y (probe drawmode_box-thin-solid_3d)
                if hi[0] > lo[0] and hi[1] > lo[1]:
                    out.append(box_diagonal_cells(lat, lo, hi, range(lo[2] + 1, hi[2])))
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
        for face in faces:
            axis, side = FACE_AXIS[face]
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


def _layer_limits(pmin, pmax, size, v: float, dp: float):
    """The limits of a box grown by the layer offset ``v * dp``, in GenCase's arithmetic: the
    point moves by ``-v dp`` and the size grows by ``2 v dp``, the upper limit being their sum
    in double precision. This decides its half-dp ties: the 'top' layer vdp 0.5 of the
    ``layers_top-half_3d_dp0.01`` probe case (0.06 + 0.005 is a tie that GenCase puts on the
    lower plane) and 123 single-face tie decisions measured (notes/cmds.md), where
    ``pmax + v dp`` gets 7 wrong. ``v = 0`` keeps ``pmin`` and ``pmax``."""
    if v == 0:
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
#: with normal (3, 4)), none at 0.6054 or more, so values in [0.6, 0.6054) fit.
BOX_DIAGONAL_REACH = 0.6


def box_diagonal_cells(lat: Lattice, lo, hi, ks):
    """Cells at most :data:`BOX_DIAGONAL_REACH` from the diagonal from ``(lo[0], hi[1])`` to
    ``(hi[0], lo[1])`` (the box's cell range, unclipped), in the layers ``ks`` of z, inside the box
    and the lattice."""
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
        width = BOX_DIAGONAL_REACH
    else:
        vline = a[v] + (us - a[u]) * (d[v] / d[u])
        width = BOX_DIAGONAL_REACH * length / abs(d[u])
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


def box_wire(lat: Lattice, pmin, pmax):
    """Draw mode ``wire``: the 12 edges and the diagonals of the bottom and top faces
    (:data:`BOX_DIAGONAL_REACH`)."""
    lo, hi = [], []
    for a in range(3):
        l_, h_ = _range(lat, pmin[a], pmax[a], a)
        lo.append(l_)
        hi.append(h_)
    return _union([box_edges(lat, pmin, pmax), box_diagonal_cells(lat, lo, hi, sorted({lo[2], hi[2]}))])


def _range(lat: Lattice, a: float, b: float, axis: int):
    lo = int(cell_of((min(a, b) - lat.pmin[axis]) / lat.dp))
    hi = int(cell_of((max(a, b) - lat.pmin[axis]) / lat.dp))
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


def _candidates(lat: Lattice, lo_pos, hi_pos):
    """Lattice points (ijk, positions) inside the bounding box ``[lo_pos, hi_pos]`` (+1 cell)."""
    lo = np.maximum(cell_of(lat.coord(lo_pos)) - 1, 0)
    hi = np.minimum(cell_of(lat.coord(hi_pos)) + 1, lat.n - 1)
    lin = lat.block_cells(lo, hi)
    return lin, lat.position(lin)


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


def sphere_lattice(lat: Lattice, center, radius: float, mode="full"):
    """GenCase's sphere of ``radius`` about ``center`` in draw mode ``mode`` (``full``, ``face``
    (also each layer of a layered sphere) or ``solid``): see :data:`SPHERE_REACH`."""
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
    ijk = ijk[lat.inside(ijk)]
    return np.unique(lat.linear(ijk))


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


def polygon_samples(vertices, step: float):
    """Points sampling a planar polygon (fan-triangulated from vertex 0) and its edges at ``step``."""
    v = np.asarray(vertices, float)
    out = [v]
    m = len(v)
    # samples of the fan triangles and edges, counted before they are made
    edge = np.linalg.norm(v - v[0], axis=1) / step
    check_count(sum((edge[i] + 2) * (edge[i + 1] + 2) for i in range(1, m - 1))
                + np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1).sum() / step + m, "the polygon")
    for i in range(m):
        a, b = v[i], v[(i + 1) % m]
        n = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
        s = np.linspace(0.0, 1.0, n + 1)[:, None]
        out.append(a + s * (b - a))
    for i in range(1, m - 1):
        a, b, c = v[0], v[i], v[i + 1]
        la, lb = np.linalg.norm(b - a), np.linalg.norm(c - a)
        na = max(int(np.ceil(la / step)), 1)
        nb = max(int(np.ceil(lb / step)), 1)
        s, t = np.meshgrid(np.linspace(0, 1, na + 1), np.linspace(0, 1, nb + 1), indexing="ij")
        keep = (s + t) <= 1 + 1e-12
        s, t = s[keep][:, None], t[keep][:, None]
        out.append(a + s * (b - a) + t * (c - a))
    return np.concatenate(out)


def polygon(lat: Lattice, vertices):
    """Cells touched by a planar polygon (sampled at dp/4; in 2-D cut by the case plane)."""
    v = np.asarray(vertices, float)
    if lat.dim == 2:
        v2 = _cut_plane(v, lat.pmin[1], lat.dp)
        if v2 is None:
            return _empty()
        if v2.ndim == 2 and len(v2) == 2:   # the polygon crosses the plane: a segment
            pts = polygon_samples(v2, lat.dp / 4)
        else:
            pts = polygon_samples(v2, lat.dp / 4)
        pts[:, 1] = lat.pmin[1]
        return lat.cells_of_points(pts)
    return lat.cells_of_points(polygon_samples(v, lat.dp / 4))


def _cut_plane(v, y0, dp):
    """Intersection of a planar polygon with the 2-D case plane ``y = y0``.

    Returns the polygon itself when it lies in the plane's slab, the segment where it crosses
    the plane, or ``None``.
    """
    y = v[:, 1]
    if np.all(np.abs(y - y0) < 0.5 * dp):
        return v.copy()
    pts = []
    m = len(v)
    for i in range(m):
        a, b = v[i], v[(i + 1) % m]
        da, db = a[1] - y0, b[1] - y0
        if da == 0:
            pts.append(a)
        if (da < 0 < db) or (db < 0 < da):
            t = da / (da - db)
            pts.append(a + t * (b - a))
    if not pts:
        return None
    pts = np.unique(np.round(np.array(pts), 12), axis=0)
    if len(pts) == 1:
        return pts
    # the extreme points of the crossing give the segment
    d = pts - pts[0]
    axis = np.argmax(np.ptp(pts, axis=0))
    return np.array([pts[np.argmin(d[:, axis])], pts[np.argmax(d[:, axis])]])


def prism_solid(lat: Lattice, base, extrude):
    """Cells of the solid extrusion of the closed polygon ``base`` along ``extrude``.

    A cell is inside when its point, projected along the extrusion, falls inside the polygon
    (even-odd rule in the polygon's plane, with a dp/2 margin for the touching rule) and its
    axial coordinate lies within ``[-dp/2, L + dp/2)``.
    """
    base = np.asarray(base, float)
    e = np.asarray(extrude, float)
    length = float(np.linalg.norm(e))
    u = e / length
    e1 = base[1] - base[0]
    e1 -= (e1 @ u) * u
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    o = base[0]
    poly2 = np.stack([(base - o) @ e1, (base - o) @ e2], axis=1)
    allp = np.concatenate([base, base + e])
    half = 0.5 * lat.dp

    def keep(pos):
        rel = pos - o
        t = rel @ u
        q = np.stack([rel @ e1, rel @ e2], axis=1)
        m = (t >= -half) & (t < length + half)
        m &= _inside_polygon(q, poly2) | (_dist_polygon(q, poly2) <= half)
        return m

    return _chunked(lat, allp.min(axis=0) - half, allp.max(axis=0) + half, keep)


def _inside_polygon(q, poly):
    x, y = q[:, 0], q[:, 1]
    inside = np.zeros(len(q), dtype=bool)
    m = len(poly)
    for i in range(m):
        x1, y1 = poly[i]
        x2, y2 = poly[(i + 1) % m]
        cross = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xi = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= cross & (x < xi)
    return inside


def _dist_polygon(q, poly):
    d = np.full(len(q), np.inf)
    m = len(poly)
    for i in range(m):
        a, b = poly[i], poly[(i + 1) % m]
        ab = b - a
        den = ab @ ab
        t = np.clip(((q - a) @ ab) / den if den > 0 else 0.0, 0, 1)
        p = a + t[:, None] * ab if np.ndim(t) else a
        d = np.minimum(d, np.linalg.norm(q - p, axis=1))
    return d


#: GenCase's ellipsoid (``drawellipsoid``): the two points are its foci and ``radius`` the sum of
#: the distances from a point of its surface to them (so its semi-axis along the foci is
#: radius/2). Drawn about the foci moved to their nearest lattice points (halves up; in 2-D the
#: y coordinate too, on the lattice of pitch dp through pointmin), with S the sum of the distances
#: from a lattice point to them and R the radius rounded to whole dp (halves up), in dp: full
#: mode, S < R + ELLIPSOID_REACH (values in (0.5952, 0.6015) fit); face mode,
#: R - ELLIPSOID_INNER < S < R + ELLIPSOID_REACH (inner values in [0.5969, 0.6064) fit); solid mode,
#: S <= r with the exact radius r, in metres (GenCase's float-noise ties at S = r are reproduced
#: with positions pointmin + k dp and Euclidean norms in double precision). Measured on the
#: ``ellipsoid_*`` probe cases and about 70 exploration cases (notes/cmds.md).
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
