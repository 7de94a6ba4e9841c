"""``sphflex post track``: follow one particle through the snapshots of a run."""
from __future__ import annotations

import h5py
import numpy as np

from ..cases.model import TYPE_STRUCTURE
from ..errors import CaseError
from ..io.atomic import write_text
from .measure import snapshots


def track_run(run_dir, point, mk=None, out_path=None, max_distance=None):
    """The particle nearest to ``point`` at t = 0 (among ``mk``, else the structure particles,
    else all), its position and displacement at every snapshot. Returns (path, id, rows).

    A particle farther than ``max_distance`` (default 2h, the kernel support) from ``point`` is
    refused: the point is then a typo or meant another body, and following it would be silent."""
    files = snapshots(run_dir)
    with h5py.File(files[0], "r") as f:
        g = f["particles"]
        pos0, ids, types, mks = g["pos"][...], g["id"][...], g["type"][...], g["mk"][...]
        h = float(f.attrs["h"])
    if mk is not None:
        cand = np.nonzero(mks == mk)[0]
        if not len(cand):
            raise CaseError(f"--mk {mk}: no particles of that mk (mk present: {sorted(set(mks.tolist()))})")
    else:
        cand = np.nonzero(types == TYPE_STRUCTURE)[0]
        if not len(cand):
            cand = np.arange(len(ids))
    dist = np.linalg.norm(pos0[cand] - np.asarray(point), axis=1)
    k = cand[np.argmin(dist)]
    limit = 2.0 * h if max_distance is None else float(max_distance)
    if dist.min() > limit:
        among = f"particle of mk {mk}" if mk is not None else ("structure particle" if (types == TYPE_STRUCTURE).any()
                                                      else "particle")
        p = pos0[k]
        raise CaseError(f"--point {point[0]:g},{point[1]:g},{point[2]:g}: the nearest {among} (id {int(ids[k])}, "
                        f"mk {int(mks[k])}, at {p[0]:.4g},{p[1]:.4g},{p[2]:.4g}) is {dist.min():.4g} m away, "
                        f"farther than {'2h = ' if max_distance is None else ''}{limit:.4g} m; give a point on the "
                        "body, or --max-distance D to follow it anyway")
    pid, x0 = int(ids[k]), pos0[k].copy()
    rows = []
    for path in files:
        with h5py.File(path, "r") as f:
            g = f["particles"]
            sid = g["id"][...]
            w = np.nonzero(sid == pid)[0]
            if not len(w):      # an excluded fluid particle
                continue
            p = g["pos"][w[0]]
            rows.append((float(f.attrs["time"]), *p, *(p - x0)))
    lines = ["time [s];x [m];y [m];z [m];ux [m];uy [m];uz [m]"] + [";".join(f"{v:.10g}" for v in r) for r in rows]
    if out_path:
        write_text(out_path, "\n".join(lines) + "\n")
    return out_path, pid, rows
