"""Checks of a finished FSI run: tip history, inverted particles, fluid inside the structure."""
from __future__ import annotations

import json
import os

import h5py
import numpy as np

from ..cases.model import TYPE_FLUID
from ..errors import CaseError
from ..io.atomic import write_text
from .measure import snapshots

#: the per-snapshot rows of :func:`fsi_report`, kept in the run directory (``fsi_mk<MK>.json``)
CACHE = "fsi_mk{mk}.json"


def _rigid_fit(X, x):
    """Rotation R and translation c with x ~ R X + c (least squares, Kabsch)."""
    X0, x0 = X.mean(axis=0), x.mean(axis=0)
    H = (X - X0).T @ (x - x0)
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
    R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    return R, x0 - R @ X0


def fsi_report(run_dir, mk, tip=None, frame_mk=None):
    """Per snapshot of ``run_dir``: displacement of the tip of structure ``mk`` (the particle
    nearest ``tip`` at t = 0, else the one farthest from its clamps), min det F, and the number of
    fluid particles closer than dp/2 to a structure particle (inside the structure). With
    ``frame_mk`` (a moving rigid block, e.g. a rolling tank) the tip displacement is taken in
    that block's frame, and the fluid particles outside the block's initial bounding box (in its
    frame: lost through its walls) are counted. Returns a summary dict with the ``series``.

    The rows are kept in ``RUN_DIR/fsi_mk<MK>.json``: a snapshot no longer on disk (a long run
    whose snapshots were removed, or one carried to another machine by its checkpoint and first
    snapshot, :func:`sphflex.io.checkpoint.pack`) keeps its row from there; a snapshot on disk is
    always read again. Rows for another tip or frame are not used."""
    from scipy.spatial import cKDTree

    files = snapshots(run_dir)
    with h5py.File(files[0], "r") as h:
        g = h["particles"]
        case = json.loads(h["case"]["json"][()])
        ids, pos0, mks = g["id"][...], g["pos"][...], g["mk"][...]
    first = case["mkconfig"]["mkboundfirst"]
    body = [f for f in case["flexstrucs"] if f["mkbound"] + first == mk]
    if not body:
        raise CaseError(f"mk {mk} is not a flexible structure of this run")
    sel = np.nonzero(mks == mk)[0]
    if tip is not None:
        k = sel[np.argmin(np.linalg.norm(pos0[sel] - np.asarray(tip), axis=1))]
    else:
        clamps = np.isin(mks, [c + first for c in body[0]["mkclamp"]])
        d, _ = cKDTree(pos0[clamps]).query(pos0[sel])
        k = sel[np.argmax(d)]
    tip_id, x0 = int(ids[k]), pos0[k].copy()
    dp = float(case["constants"]["dp"])
    series = {"time": [], "ux": [], "uz": [], "inside": [], "min_detF": [], "outside": []}
    if frame_mk is not None:
        fsel = mks == frame_mk
        if not fsel.any():
            raise CaseError(f"mk {frame_mk} has no particles in this run")
        fid, F0 = ids[fsel], pos0[fsel]
        lo, hi = F0.min(axis=0) - 0.5 * dp, F0.max(axis=0) + 0.5 * dp
    key = {"tip_id": tip_id, "tip_x0": x0.tolist(), "frame_mk": frame_mk}
    cache = os.path.join(run_dir, CACHE.format(mk=mk))
    rows = {}
    if os.path.exists(cache):
        with open(cache, encoding="utf-8") as fh:
            kept = json.load(fh)
        if kept.get("key") == key:
            rows = {r["snapshot"]: r for r in kept["rows"]}
    for path in files:
        with h5py.File(path, "r") as h:
            g = h["particles"]
            t = float(h.attrs["time"])
            pid, pos, typ, m = g["id"][...], g["pos"][...], g["type"][...], g["mk"][...]
            detf = g["detF"][...] if "detF" in g else None
        w = np.nonzero(pid == tip_id)[0]
        if not len(w):
            continue
        s = m == mk
        outside = 0
        if frame_mk is not None:     # everything into the block's frame at t = 0
            order = np.argsort(pid)
            cur = pos[order[np.searchsorted(pid[order], fid)]]
            R, c = _rigid_fit(F0, cur)
            pos = (pos - c) @ R                                  # R^T (x - c), row-wise
            axes = [0, 2] if case.get("dim", 2) == 2 else [0, 1, 2]
            flf = pos[typ == TYPE_FLUID][:, axes]
            outside = int(((flf < lo[axes]) | (flf > hi[axes])).any(axis=1).sum())
        fl = pos[typ == TYPE_FLUID]
        inside = 0
        if len(fl):
            d, _ = cKDTree(pos[s]).query(fl, distance_upper_bound=0.5 * dp)
            inside = int(np.isfinite(d).sum())
        rows[os.path.basename(path)] = {
            "snapshot": os.path.basename(path), "time": t, "ux": float(pos[w[0], 0] - x0[0]),
            "uz": float(pos[w[0], 2] - x0[2]), "inside": inside,
            "min_detF": float(detf[s].min()) if detf is not None else None, "outside": outside}
    ordered = sorted(rows.values(), key=lambda r: (r["time"], r["snapshot"]))
    try:
        write_text(cache, json.dumps({"key": key, "rows": ordered}, indent=0))
    except OSError:      # a read-only run directory: report without keeping the rows
        pass
    for r in ordered:
        for name in series:
            v = r[name]
            series[name].append(float("nan") if v is None else v)
    run = {}
    rj = os.path.join(run_dir, "run.json")
    if os.path.exists(rj):
        run = json.load(open(rj))
    disp = np.hypot(series["ux"], series["uz"])
    j = int(np.argmax(disp)) if len(disp) else 0
    return {"tip_id": tip_id, "tip_x0": x0.tolist(), "snapshots": len(series["time"]),
            "min_detF": float(np.nanmin(series["min_detF"])) if series["min_detF"] else float("nan"),
            "max_tip_disp": float(disp[j]) if len(disp) else 0.0,
            "t_max_tip": series["time"][j] if len(disp) else 0.0,
            "max_inside": int(max(series["inside"])) if series["inside"] else 0,
            "outside_tank": int(max(series["outside"])) if frame_mk is not None and series["outside"] else None,
            "excluded": run.get("excluded"), "status": run.get("status"), "series": series}
