"""Point sets of the GenCase drawing primitives on a :class:`~sphflex.cases.lattice.Lattice`.

Each function returns the linear indices of the lattice cells a shape covers (sorted, unique),
or positions for free-drawn shapes. All work is vectorised over candidate cells; nothing loops
over particles in Python.

Inclusion rules (see ``docs/gencase-conventions.md``):

* boxes and their faces take every cell they touch (``cell_of`` rounding of their limits);
* spheres and cylinders take the points within ``radius + dp/2`` (GenCase's CSM3 disk of radius
  10 dp holds exactly the points with ``i^2 + j^2 <= 10.5^2``);
* planar polygons (drawpolygon, drawextrude faces, rotated box faces) take the cells that
  contain a sample of the polygon, sampled at dp/4 including its edges.
"""
from __future__ import annotations

import math

import numpy as np

from .lattice import EPS, Lattice, cell_of, check_count

FACES = ("bottom", "top", "left", "right", "front", "back")
# face -> (axis, side) with side 0 = the lower limit, 1 = the upper limit
FACE_AXIS = {"left": (0, 0), "right": (0, 1), "front": (1, 0), "back": (1, 1),
             "bottom": (2, 0), "top": (2, 1)}


def _empty():
    return np.empty(0, dtype=np.int64)


def box_aligned(lat: Lattice, pmin, pmax, faces, solid: bool, interior_only=False, layers=(0.0,)):
    """Cells of an axis-aligned box ``[pmin, pmax]``.

    ``solid``: all cells of the box (grown by each layer offset); otherwise, for every layer,
    the selected ``faces`` of the box grown by ``layer * dp`` on each side that has a selected
    face (GenCase: the layers of two faces meet at their corner; probe family ``layers`` of
    docs/gencase-probes.md).
    ``interior_only``: the solid box without its outer cell layer (draw mode ``solid``).
    """
    pmin = np.asarray(pmin, float)
    pmax = np.asarray(pmax, float)
    out = []
    for v in layers:
        off = v * lat.dp
        if solid:
            lo, hi = [], []
            for a in range(3):
                l_, h_ = _range(lat, pmin[a] - off, pmax[a] + off, a)
                if interior_only:
                    l_, h_ = l_ + 1, h_ - 1
                lo.append(l_)
                hi.append(h_)
            out.append(_block(lat, lo, hi))
            continue
        # the box grown by the layer's offset on each side whose face is drawn (so that the
        # layers of two drawn faces meet at their corner), then those faces of the grown box
        gmin, gmax = pmin.copy(), pmax.copy()
        for face in faces:
            axis, side = FACE_AXIS[face]
            if side:
                gmax[axis] = pmax[axis] + off
            else:
                gmin[axis] = pmin[axis] - off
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
#: centre (ties up), with the radius rounded to whole dp, R (halves up); measured on the probe
#: cases (docs/gencase-probes.md, "Spheres and circles"), in dp from that point:
#: full mode, the points at d < R + SPHERE_REACH (every value in [0.583, 0.606) fits);
#: face mode and each layer of a layered sphere, the shell R - SPHERE_INNER < d < R + SPHERE_REACH
#: (inner values in (0.597, 0.641) fit); solid mode, d <= r + SPHERE_SOLID with the exact radius r
#: in dp (values in (-0.014, 0.045) fit)
SPHERE_REACH = 0.6
SPHERE_INNER = 0.62
SPHERE_SOLID = 0.015


def sphere_lattice(lat: Lattice, center, radius: float, mode="full"):
    """GenCase's sphere of ``radius`` about ``center`` in draw mode ``mode`` (``full``, ``face``
    (also each layer of a layered sphere) or ``solid``): see :data:`SPHERE_REACH`."""
    span = 2.0 * radius / lat.dp + 5.0
    check_count(span ** lat.dim if span < 1e100 else math.inf, "the sphere")
    k0 = cell_of(lat.coord(center))
    R = math.floor(radius / lat.dp + 0.5 + EPS)
    if mode == "solid":
        inner, outer = None, radius / lat.dp + SPHERE_SOLID
    elif mode == "face":
        inner, outer = R - SPHERE_INNER, R + SPHERE_REACH
    else:
        inner, outer = None, R + SPHERE_REACH
    n = int(math.ceil(outer))
    ax = [np.arange(-n, n + 1) for _ in range(3)]
    if lat.dim == 2:
        ax[1] = np.zeros(1, dtype=np.int64)
        k0 = k0.copy()
        k0[1] = 0
    i, j, k = np.meshgrid(*ax, indexing="ij")
    off = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1)
    d2 = np.sum(off * off, axis=1)
    keep = d2 < outer * outer if mode != "solid" else d2 <= outer * outer
    if inner is not None and inner > 0:
        keep &= d2 > inner * inner
    ijk = k0[None, :] + off[keep]
    ijk = ijk[lat.inside(ijk)]
    return np.unique(lat.linear(ijk))


def cylinder_aligned(lat: Lattice, p1, p2, radius: float):
    """GenCase's full-mode cylinder whose axis runs along a lattice axis: the layers of the cells
    the axis touches (box rule), each a disc about the lattice line nearest the axis (ties up);
    the middle layers hold the points at ``d < (R + 0.6) dp`` as a full-mode sphere, the two end
    layers (covers) those at ``d <= r`` as a solid-mode one (probe cases ``cyl_z``, ``cyl_x``,
    ``cyl_disc``, ``cyl_axisx``: docs/gencase-probes.md)."""
    p1 = np.asarray(p1, float)
    p2 = np.asarray(p2, float)
    ax = int(np.argmax(np.abs(p2 - p1)))
    span = 2.0 * radius / lat.dp + 5.0
    check_count(span ** 2 if span < 1e100 else math.inf, "the cylinder's cross-section")
    c1, c2 = lat.coord(p1), lat.coord(p2)
    ka, kb = sorted((int(cell_of(c1[ax])), int(cell_of(c2[ax]))))
    k0 = cell_of(c1)
    R = math.floor(radius / lat.dp + 0.5 + EPS)
    others = [a for a in range(3) if a != ax and not (lat.dim == 2 and a == 1)]
    n = int(math.ceil(max(R + SPHERE_REACH, radius / lat.dp + SPHERE_SOLID)))
    grids = np.meshgrid(*[np.arange(-n, n + 1)] * len(others), indexing="ij")
    off = np.stack([g.ravel() for g in grids], axis=1)
    d2 = np.sum(off * off, axis=1)
    mid = off[d2 < (R + SPHERE_REACH) ** 2]
    end = off[d2 <= (radius / lat.dp + SPHERE_SOLID) ** 2]
    lo = max(ka, 0)
    hi = min(kb, int(lat.n[ax]) - 1)
    out = []
    base = k0.copy()
    if lat.dim == 2:
        base[1] = 0
    for L in range(lo, hi + 1):
        disc = end if L in (ka, kb) else mid
        ijk = np.repeat(base[None, :], len(disc), axis=0)
        ijk[:, others] += disc
        ijk[:, ax] = L
        out.append(ijk)
    if not out:
        return np.empty(0, dtype=np.int64)
    ijk = np.concatenate(out)
    ijk = ijk[lat.inside(ijk)]
    return np.unique(lat.linear(ijk))


def _axis_frame(p1, p2):
    p1 = np.asarray(p1, float)
    p2 = np.asarray(p2, float)
    ax = p2 - p1
    length = float(np.linalg.norm(ax))
    if length == 0:
        raise ValueError("the two points of the cylinder axis coincide")
    return p1, ax / length, length


def cylinder(lat: Lattice, p1, p2, radius: float, shell=None, covers=(True, True), solid=True, tube=True):
    """Points of a cylinder of axis ``p1 -> p2``: radial distance ``<= radius + dp/2`` and
    axial position within the covers (touching-cell rule along the axis).

    ``shell`` (inner radius) keeps a tube; with ``solid=False`` only the tube shell and the
    selected covers are kept (draw mode ``face``).
    """
    o, u, length = _axis_frame(p1, p2)
    rmax = radius + 0.5 * lat.dp
    half = 0.5 * lat.dp
    corners = np.array([o, o + u * length])
    lo = corners.min(axis=0) - rmax
    hi = corners.max(axis=0) + rmax

    def keep(pos):
        rel = pos - o
        t = rel @ u
        radial = np.linalg.norm(rel - t[:, None] * u, axis=1)
        m = (radial <= rmax * (1 + EPS)) & (t >= -half * (1 - EPS)) & (t < length + half * (1 - EPS))
        if shell is not None:
            m &= radial > shell * (1 + EPS)
        if not solid:
            on_tube = (radial > radius - half) & tube
            on_c1 = covers[0] & (t < half)
            on_c2 = covers[1] & (t >= length - half)
            m &= on_tube | on_c1 | on_c2
        return m

    return _chunked(lat, lo, hi, keep)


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
