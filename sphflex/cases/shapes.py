"""Point sets of the GenCase drawing primitives on a :class:`~sphflex.cases.lattice.Lattice`.

Each function returns the linear indices of the lattice cells a shape covers (sorted, unique),
or positions for free-drawn shapes. All work is vectorised over candidate cells; nothing loops
over particles in Python.

Inclusion rules (see ``docs/gencase-conventions.md``):

* boxes and their faces take every cell they touch (``cell_of`` rounding of their limits);
* spheres and cylinders take the points within ``radius + dp/2`` (GenCase's CSM3 disk of radius
  10 dp holds exactly the points with ``i^2 + j^2 <= 10.5^2``);
* faceted shapes (drawpolygon, drawtriangle, drawquadri, drawline, drawprism, drawbeach,
  drawextrude, rotated boxes) are triangles with their vertices moved to the nearest lattice
  point; they take the points closer than 0.6 dp to a triangle (:data:`TRI_REACH`).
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


def cylinder_free(lat: Lattice, p1, p2, radius: float):
    """Free-drawn cylinder (``setfrdrawmode auto="true"``): concentric rings of points.

    Per axial layer (every dp from ``p1``; in 2-D only the plane of the case): the centre and
    rings of radius ``k*dp`` (``k = 1 .. radius/dp``) with ``ceil(2*pi*k)`` equal arcs, starting
    on the ``e2`` direction (``+z`` for an axis along ``+y``) and closing on the start point,
    which GenCase writes twice.
    """
    o, u, length = _axis_frame(p1, p2)
    dp = lat.dp
    ref = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    e1 = ref - (ref @ u) * u
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(e1, u)
    nlayer = 1 if lat.dim == 2 else math.floor(length / dp + EPS) + 1
    check_count(math.pi * (radius / dp + 1) ** 2 * nlayer, "the free-drawn cylinder")
    nring = int(np.floor(radius / dp + EPS))
    disk = [np.zeros((1, 2))]
    for k in range(1, nring + 1):
        n = int(np.ceil(2 * np.pi * k - EPS))
        th = np.pi / 2 + np.arange(n + 1) * (2 * np.pi / n)
        disk.append(k * dp * np.stack([np.cos(th), np.sin(th)], axis=1))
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
        ts = np.arange(int(np.floor(length / dp + EPS)) + 1) * dp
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


def _tri_reach(lat: Lattice, q, a, b, c, reach):
    """Which lattice points ``q`` (N, 3, lattice coordinates) GenCase's triangle ``abc``
    (snapped, lattice coordinates) takes: less than ``reach`` dp from the triangle's plane, and
    their projection on it less than ``reach`` dp from the triangle (edges and corners rounded);
    a degenerate triangle (a segment or a point): less than ``reach`` dp from it.

    The distance to the plane is computed in metres as ``|n.P - n.A| / |n|`` with
    ``n = (B - A) x (C - A)`` (the vertices and points at ``pointmin + k dp``): of the
    arithmetic tried, this is the one that decides the points at exactly ``reach`` dp from the
    plane as GenCase does (45 of the 46 such probe points)."""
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
    hw = np.abs(pw @ nw - nw @ aw) / math.sqrt(nw @ nw)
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
    ex = k if exact is None else np.asarray(exact, float)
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

    idx = list(range(len(k)))
    tris = []
    while len(idx) > 3:
        m = len(idx)
        best, best_area = None, None
        for j in range(m):
            i, l = idx[j - 1], idx[(j + 1) % m]
            a, b, c = q[i], q[idx[j]], q[l]
            if turn(a, b, c) <= 0:
                continue
            if any(turn(a, b, q[o]) >= 0 and turn(b, c, q[o]) >= 0 and turn(c, a, q[o]) >= 0
                   for o in idx if o not in (i, idx[j], l)):
                continue
            area = np.linalg.norm(np.cross(ex[idx[j]] - ex[i], ex[l] - ex[i]))
            if best is None or area < best_area * (1 - 1e-12):
                best, best_area = j, area
        if best is None:                       # degenerate: the fan of what is left
            break
        i, l = idx[best - 1], idx[(best + 1) % m]
        tris.append(np.stack([k[i], k[idx[best]], k[l]]))
        del idx[best]
    for t in range(1, len(idx) - 1):
        tris.append(np.stack([k[idx[0]], k[idx[t]], k[idx[t + 1]]]))
    return np.stack(tris)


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
    three side quadrilaterals (:func:`closed_extrusion`; probe cases ``refused_drawprism_*``,
    ``polygon_prism-*``)."""
    k = np.asarray(pts, float)
    return closed_extrusion(lat, k[0:3], k[3:6], surface=surface, inside=inside)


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


def box_turned(lat: Lattice, corners, faces, solid):
    """A box under a rotation, as GenCase draws it, from its 8 transformed ``corners``:
    a solid box is the closed solid between its bottom face (corners 0, 1, 3, 2) and its top
    face (:func:`closed_extrusion`); the faces of a box drawn by faces are each triangulated
    as a polygon (:func:`fan`, snapped vertices). Probe cases ``matrix_rotate*`` and
    ``polygon_turned-box-faces_3d`` match; ``polygon_turned-box-solid_3d`` differs by 1-2 points."""
    c = np.asarray(corners, float)
    if solid:
        return closed_extrusion(lat, c[[0, 1, 3, 2]], c[[4, 5, 7, 6]])
    k = snap_vertices(lat, c)
    out = [triangles(lat, fan(k[list(q)], c[list(q)])) for f, q in BOX_QUADS.items() if f in faces]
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
