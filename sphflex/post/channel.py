"""A channel's velocity profile and volume flux from snapshots (the inlet/outlet validation).

``section(snap, x0, width)``: the fluid particles (not in an inlet/outlet zone) of the slab
``|x - x0| < width/2``; :func:`flux` is ``(1/width) sum_j V_j u_j`` over it (``V = m/rho``), the
volume flux per unit span through ``x0``; :func:`profile` the mean ``u`` in rows ``dp`` high.
"""
from __future__ import annotations

import numpy as np

from ..cases.model import TYPE_FLUID


def _slab(snap, x0, width):
    pos = np.asarray(snap["pos"])
    sel = (np.asarray(snap["type"]) == TYPE_FLUID) & (np.abs(pos[:, 0] - x0) < 0.5 * width)
    if "zone" in snap:
        sel &= np.asarray(snap["zone"]) < 0
    return sel


def flux(snap, x0, width):
    """Volume flux per unit span through the plane ``x = x0`` [m^2/s]."""
    sel = _slab(snap, x0, width)
    vol = np.asarray(snap["mass"])[sel] / np.asarray(snap["rho"])[sel]
    return float(np.sum(vol * np.asarray(snap["vel"])[sel, 0]) / width)


def profile(snap, x0, width, dp, z0, z1):
    """Row heights and mean u of the slab's particles, in rows of ``dp`` between ``z0`` and ``z1``."""
    sel = _slab(snap, x0, width)
    z = np.asarray(snap["pos"])[sel, 2]
    u = np.asarray(snap["vel"])[sel, 0]
    edges = np.arange(z0, z1 + 0.5 * dp, dp)
    k = np.clip(np.digitize(z, edges) - 1, 0, len(edges) - 2)
    cnt = np.bincount(k, minlength=len(edges) - 1)
    su = np.bincount(k, weights=u, minlength=len(edges) - 1)
    zc = 0.5 * (edges[1:] + edges[:-1])
    ok = cnt > 0
    return zc[ok], su[ok] / cnt[ok], cnt[ok]


def poiseuille(z, umax, z0, z1):
    """The parabola with its zeros at ``z0``, ``z1`` and ``umax`` between them."""
    return 4.0 * umax * (z - z0) * (z1 - z) / (z1 - z0) ** 2


def _read(path):
    import h5py

    with h5py.File(path, "r") as f:
        g = f["particles"]
        snap = {k: g[k][...] for k in g}
        return float(f.attrs["time"]), float(f.attrs["dp"]), snap


def channel_errors(run_dir, t_from, umax=1.0, z0=0.0, z1=1.0, length=3.0, x_profile=None, sections=None,
                   frames=None):
    """Flux and profile errors of a channel run (``cases/channel_inout2d.xml`` by default:
    ``H = z1 - z0``, the inlet at x = 0, the outlet at ``length``), averaged over the snapshots
    from ``t_from`` on.

    * ``flux_error``: the mean flux through ``sections`` (``length`` x 1/6, 1/2, 5/6) against the
      imposed one, ``2/3 umax H``, relative;
    * ``core_error``: the largest ``|u - u_parabola| / umax`` over the rows of the core
      ``|z - H/2| < H/4`` at ``x_profile`` (the middle), the profile averaged over the snapshots;
      ``centre_error`` the same at the centre row, signed;
    * ``zone_band_ratio``: the fewest and most particles, over the snapshots, in the band ``4 dp``
      deep ahead of each zone's interface, against the lattice's count there (a void or a clump
      next to a zone moves it away from 1); ``min_distance``: the closest two fluid particles
      there, in dp; ``min_count_ratio``: fewest fluid particles in the channel against the first
      snapshot; ``lost``: excluded particles (run.json).

    ``frames``: instead of the run's HDF5 snapshots, an iterable of ``(time, dp, snap)`` with
    ``snap`` a dict of ``pos``, ``vel``, ``rho``, ``mass``, ``type`` (and ``zone``) arrays: another
    code's output (``benchmarks/channel_dualsphysics.py`` reads DualSPHysics' CSV parts so).
    """
    import json
    import os

    from scipy.spatial import cKDTree

    from ..post.measure import snapshots

    height = z1 - z0
    x_profile = 0.5 * length if x_profile is None else x_profile
    sections = (length / 6, length / 2, 5 * length / 6) if sections is None else sections
    q_in = 2.0 / 3.0 * umax * height
    fluxes, profs, counts, bands, dmin = [], [], [], [], np.inf
    zc = None
    if frames is None:
        frames = (_read(path) for path in snapshots(run_dir))
    for t, dp, snap in frames:
        inside = (snap["type"] == TYPE_FLUID) & (snap["pos"][:, 0] > 0) & (snap["pos"][:, 0] < length)
        if "zone" in snap:
            inside &= snap["zone"] < 0
        counts.append(int(inside.sum()))
        if t < t_from - 1e-9:
            continue
        fluxes.append([flux(snap, x, 2 * dp) for x in sections])
        zc_t, u, _ = profile(snap, x_profile, 2 * dp, dp, z0 + 0.5 * dp, z1 - 0.5 * dp)
        if zc is None:
            zc = zc_t
        if len(zc_t) == len(zc):
            profs.append(u)
        ncol = int(round(height / dp)) - 1
        p = snap["pos"][inside]
        for lo, hi in ((0.5 * dp, 4.5 * dp), (length - 4.5 * dp, length - 0.5 * dp)):
            sel = (p[:, 0] >= lo) & (p[:, 0] < hi)
            bands.append(sel.sum() / (4 * ncol))
            if sel.sum() > 1:
                d, _ = cKDTree(p[sel]).query(p[sel], k=2)
                dmin = min(dmin, float(d[:, 1].min() / dp))
    if not fluxes:
        raise ValueError(f"no snapshot of {run_dir} at t >= {t_from}")
    q = float(np.mean(fluxes))
    u = np.mean(profs, axis=0)
    ua = poiseuille(zc, umax, z0, z1)
    core = np.abs(zc - 0.5 * (z0 + z1)) < 0.25 * height
    mid = int(np.argmin(np.abs(zc - 0.5 * (z0 + z1))))
    info = {}
    rj = os.path.join(run_dir, "run.json") if run_dir else ""
    if rj and os.path.exists(rj):
        info = json.load(open(rj))
    exc = info.get("excluded", {})
    return {"flux": q, "flux_in": q_in, "flux_error": q / q_in - 1.0,
            "flux_sections": np.mean(fluxes, axis=0).tolist(),
            "core_error": float(np.max(np.abs(u[core] - ua[core])) / umax),
            "centre_error": float((u[mid] - ua[mid]) / umax),
            "profile_z": zc.tolist(), "profile_u": u.tolist(),
            "zone_band_ratio": (float(min(bands)), float(max(bands))), "min_distance": dmin,
            "min_count_ratio": min(counts) / counts[0] if counts and counts[0] else float("nan"),
            "lost": int(sum(exc.values())) if exc else 0,
            "samples": len(fluxes), "dp": dp}


def disorder(snap, dp, box):
    """Particle disorder of the fluid inside ``box`` = (xmin, xmax, zmin, zmax): the standard
    deviation of the nearest-neighbour distance and its smallest value, in dp (0 and 1 on the
    initial lattice)."""
    from scipy.spatial import cKDTree

    p = np.asarray(snap["pos"])[:, [0, 2]]
    fl = np.asarray(snap["type"]) == TYPE_FLUID
    p = p[fl]
    inner = (p[:, 0] > box[0]) & (p[:, 0] < box[1]) & (p[:, 1] > box[2]) & (p[:, 1] < box[3])
    d, _ = cKDTree(p).query(p[inner], k=2)
    nn = d[:, 1] / dp
    return float(np.std(nn)), float(nn.min())
