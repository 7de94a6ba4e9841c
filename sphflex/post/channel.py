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
