"""``sphflex post measure``: fluid quantities at points, from the snapshots of a run.

Shepard-normalised SPH interpolation over the fluid particles within 2h, as DualSPHysics'
MeasureTool: ``A(x) = sum_j A_j W_j V_j / sum_j W_j V_j``, with ``V_j = m_j / rho_j``. Where the
kernel sum ``sum_j W_j V_j`` is below 0.5 (a point outside the fluid) the value is the dry value,
0 by default, as MeasureTool's default ``-kclimit:0.5 -kcdummy:0``; a point no fluid reached in
any snapshot is named in a warning, and a point outside the simulation domain (where no fluid can
be) or a run without fluid is refused.
"""
from __future__ import annotations

import glob
import json
import os
import re

import h5py
import numpy as np

from ..errors import CaseError, Where
from ..io.atomic import write_text
from .sph import kernel_w

KCLIMIT = 0.5
VARS = {"press": ("press", "Pa", 1), "rho": ("rho", "kg/m^3", 1), "vel": ("vel", "m/s", 3)}


def parse_points(path=None, points=()):
    """Points from a MeasureTool points file, then ``"x,y,z"`` strings."""
    out = []
    if path:
        out.extend(read_points_file(path))
    for p in points or ():
        try:
            xyz = [float(v) for v in p.replace(":", ",").split(",")]
        except ValueError:
            xyz = []
        if len(xyz) != 3:
            raise CaseError(f"--point {p!r}: expected X,Y,Z")
        out.append(xyz)
    if not out:
        raise CaseError("no points: give --points FILE or --point X,Y,Z")
    return np.array(out, dtype=np.float64)


def read_points_file(path):
    """MeasureTool's format: blocks ``POINTS`` (one x y z per line), ``POINTSLIST`` (begin,
    step, count lines) and ``POINTSENDLIST`` (begin, step, end lines); ``#`` starts a comment."""
    if not os.path.exists(path):
        raise CaseError("points file not found", Where(file=path))
    pts = []
    mode, rows, start = None, [], 0

    def flush(line_no):
        if mode == "POINTS":
            for r in rows:
                if len(r) != 3:
                    raise CaseError(f"POINTS needs 3 values per line, got {r}", Where(file=path, line=line_no))
                pts.append(r)
        elif mode in ("POINTSLIST", "POINTSENDLIST"):
            if len(rows) != 3 or any(len(r) != 3 for r in rows):
                raise CaseError(f"{mode} needs three lines of 3 values (begin, step, "
                                f"{'count' if mode == 'POINTSLIST' else 'end'})", Where(file=path, line=start))
            b, s, c = (np.array(r) for r in rows)
            if mode == "POINTSLIST":
                n = c.astype(int)
            else:
                n = np.where(s != 0, np.floor((c - b) / np.where(s != 0, s, 1) + 1e-9).astype(int) + 1, 1)
            if np.any(n < 1):
                raise CaseError(f"{mode}: counts must be at least 1", Where(file=path, line=start))
            for k in range(n[2]):
                for j in range(n[1]):
                    for i in range(n[0]):
                        pts.append([b[0] + i * s[0], b[1] + j * s[1], b[2] + k * s[2]])

    with open(path, encoding="utf-8", errors="replace") as fh:
        for no, raw in enumerate(fh, 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            key = line.upper()
            if key in ("POINTS", "POINTSLIST", "POINTSENDLIST"):
                flush(no)
                mode, rows, start = key, [], no
                continue
            if mode is None:
                raise CaseError(f"expected POINTS, POINTSLIST or POINTSENDLIST, found {line!r}",
                                Where(file=path, line=no))
            try:
                rows.append([float(v) for v in re.split(r"[\s;,]+", line)])
            except ValueError:
                raise CaseError(f"not a list of numbers: {line!r}", Where(file=path, line=no)) from None
        flush(no if "no" in dir() else 0)
    return pts


def snapshots(run_dir):
    files = sorted(glob.glob(os.path.join(run_dir, "hdf5", "Part_[0-9][0-9][0-9][0-9].h5")))
    if not files:
        raise CaseError(f"no snapshots in {run_dir}/hdf5 (is it a sphflex run directory?)")
    return files


def interpolate(pos, mass, rho, fields, points, kind, dim, h, dry_value=0.0, wet=None):
    """Shepard interpolation of ``fields`` (name -> (N,) or (N,3)) at ``points``.

    Points where the kernel sum stays below :data:`KCLIMIT` get ``dry_value``; ``wet``, a
    boolean array of one entry per point if given, is set True at the others."""
    from scipy.spatial import cKDTree

    out = {k: np.full((len(points),) + v.shape[1:], dry_value, dtype=np.float64) for k, v in fields.items()}
    if wet is None:
        wet = np.zeros(len(points), dtype=bool)
    if not len(pos):
        return out
    tree = cKDTree(pos)
    for p, nb in enumerate(tree.query_ball_point(points, 2.0 * h)):
        if not nb:
            continue
        nb = np.asarray(nb)
        w = kernel_w(kind, dim, h, np.linalg.norm(pos[nb] - points[p], axis=1)) * mass[nb] / rho[nb]
        s = w.sum()
        if s < KCLIMIT:
            continue
        wet[p] = True
        for k, v in fields.items():
            out[k][p] = np.tensordot(w, v[nb], axes=(0, 0)) / s
    return out


def point_label(k, xyz):
    """``p<k>(x=..,y=..,z=..)``: the point's number and coordinates, for the CSV header."""
    return f"p{k}(x={xyz[0]:.6g},y={xyz[1]:.6g},z={xyz[2]:.6g})"


def header(points, variables):
    """The measure.csv header: ``time [s]``, then per variable and point e.g.
    ``press_p0(x=0.5,y=0,z=0.2) [Pa]`` or ``vel.x_p0(...) [m/s]``."""
    cols = ["time [s]"]
    for v in variables:
        name, unit, ncomp = VARS[v]
        for k, xyz in enumerate(points):
            if ncomp == 1:
                cols.append(f"{name}_{point_label(k, xyz)} [{unit}]")
            else:
                cols += [f"{name}.{a}_{point_label(k, xyz)} [{unit}]" for a in "xyz"]
    return cols


def _outside(points, lo, hi):
    """Distance [m] of each point from the box ``lo``..``hi`` (0 inside)."""
    d = np.maximum(np.maximum(lo - points, points - hi), 0.0)
    return np.linalg.norm(d, axis=1)


def measure_run(run_dir, points, variables, out_path, max_distance=None, dry_value=0.0, warn=None):
    """Write ``measure.csv`` for ``points`` (M, 3) and ``variables`` (keys of :data:`VARS`);
    returns (path, number of snapshots).

    Refused: a run without fluid, and a point farther than ``max_distance`` (default 2h, the
    kernel support) outside the simulation domain, where no fluid can ever be. A point that no
    fluid reached in any snapshot is written with ``dry_value`` throughout and named through
    ``warn`` (a function of one line of text)."""
    bad = [v for v in variables if v not in VARS]
    if bad:
        raise CaseError(f"unknown variable(s) {bad} (accepted: {', '.join(VARS)})")
    files = snapshots(run_dir)
    points = np.asarray(points, dtype=np.float64)
    with h5py.File(files[0], "r") as h:
        hh = float(h.attrs["h"])
        case = json.loads(h["case"]["json"][()])
        if not (h["particles"]["type"][...] == 3).any():
            raise CaseError(f"{run_dir} has no fluid particles: post measure interpolates the fluid "
                            "(for a structure use post track)")
    limit = 2.0 * hh if max_distance is None else float(max_distance)
    far = _outside(points, np.asarray(case["domain"]["posmin"]), np.asarray(case["domain"]["posmax"]))
    for k in np.nonzero(far > limit)[0]:
        raise CaseError(f"point {point_label(k, points[k])} is {far[k]:.4g} m outside the simulation domain "
                        f"{tuple(case['domain']['posmin'])}..{tuple(case['domain']['posmax'])}, farther than "
                        f"{'2h = ' if max_distance is None else ''}{limit:.4g} m: no fluid can reach it "
                        "(give --max-distance D to measure there anyway)")
    lines = [";".join(header(points, variables))]
    ever_wet = np.zeros(len(points), dtype=bool)
    for f in files:
        with h5py.File(f, "r") as h:
            g = h["particles"]
            fl = g["type"][...] == 3
            pos, mass, rho = g["pos"][...][fl], g["mass"][...][fl], g["rho"][...][fl]
            fields = {"press": g["press"][...][fl] if "press" in g else None, "rho": rho, "vel": g["vel"][...][fl]}
            t = float(h.attrs["time"])
            dim = int(h.attrs["dim"])
        if fields["press"] is None:
            c = case["constants"]
            fields["press"] = c["b"] * ((rho / c["rhop0"]) ** c["gamma"] - 1.0)
        wet = np.zeros(len(points), dtype=bool)
        res = interpolate(pos, mass, rho, {v: fields[v] for v in variables}, points,
                          case["parameters"]["Kernel"], dim, hh, dry_value, wet)
        ever_wet |= wet
        row = [f"{t:.9g}"]
        for v in variables:
            vals = res[v]
            row += [f"{x:.9g}" for x in np.asarray(vals).reshape(len(points), -1).ravel()]
        lines.append(";".join(row))
    write_text(out_path, "\n".join(lines) + "\n")
    dry = np.nonzero(~ever_wet)[0]
    if len(dry) and warn is not None:
        names = ", ".join(point_label(k, points[k]) for k in dry[:5]) + (f" and {len(dry) - 5} more" if len(dry) > 5
                                                                          else "")
        warn(f"no fluid reached {names} in any of the {len(files)} snapshots: "
             f"{'its' if len(dry) == 1 else 'their'} columns hold the dry value {dry_value:g} "
             "(MeasureTool's -kcdummy; --dry-value nan marks them)")
    return out_path, len(files)
