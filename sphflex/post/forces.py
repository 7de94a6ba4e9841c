"""``sphflex post forces``: the fluid's force and moment on a body at every snapshot.

As DualSPHysics' ComputeForces: for the particles of one mk (a boundary block or a flexible
structure), the sum of the reactions of the pressure and viscous pair forces the fluid feels
from them (``sphflex.solver.gauges.fluid_force``, the same function the run-time ``<force>``
probes use). Snapshots do not store the SPS stresses: with laminar+SPS viscosity the SPS part of
the force is left out here (run-time probes include it).
"""
from __future__ import annotations

import json
from types import SimpleNamespace

import h5py
import numpy as np

from ..cases.model import TYPE_FLUID
from ..errors import CaseError
from ..io.atomic import write_text
from ..solver import interactions as ia
from ..solver.gauges import fluid_force
from ..solver.neighbours import Grid
from ..solver.physics.kernels import kernel_constants
from .measure import snapshots

HEADER = "time [s];fx [N];fy [N];fz [N];mx [N m];my [N m];mz [N m];particles"


def header(dim):
    """The CSV header: in 2-D the forces are per metre of depth (N/m, moments N m/m)."""
    if dim == 3:
        return HEADER
    return "time [s];fx [N/m];fy [N/m];fz [N/m];mx [N m/m];my [N m/m];mz [N m/m];particles"


def _case_of(h5):
    d = json.loads(h5["case"]["json"][()])
    return SimpleNamespace(constants=SimpleNamespace(**d["constants"]), parameters=d["parameters"],
                           domain=d["domain"], raw=d)


def forces_run(run_dir, mk, out_path, center=None):
    """Write the force history on ``mk``; returns (path, rows)."""
    files = snapshots(run_dir)
    with h5py.File(files[0], "r") as h:
        case = _case_of(h)
        g = h["particles"]
        mks, types, pos0 = g["mk"][...], g["type"][...], g["pos"][...]
    sel0 = mks == mk
    if not sel0.any() or (types[sel0] == TYPE_FLUID).any():
        raise CaseError(f"--mk {mk}: no boundary or structure particles of that mk "
                        f"(boundary mk present: {sorted(set(mks[types != TYPE_FLUID].tolist()))})")
    c, p = case.constants, case.parameters
    ctr = pos0[sel0].mean(axis=0) if center is None else np.asarray(center, dtype=np.float64)
    kc = kernel_constants(p["Kernel"], c.dim, c.h, c.dp)
    C = ia.pair_constants(case, kc, np.dtype(np.float64))
    visc = {1: 1, 2: 2, 3: 3}[p["ViscoTreatment"]] if p["Visco"] > 0 else 0
    rows = []
    for path in files:
        with h5py.File(path, "r") as h:
            g = h["particles"]
            t = float(h.attrs["time"])
            pos, vel, rho = g["pos"][...], g["vel"][...], g["rho"][...]
            m, ty = g["mk"][...], g["type"][...]
        fl = ty == TYPE_FLUID
        sel = m == mk
        grid = Grid(pos.min(axis=0) - 4 * c.h, pos.max(axis=0) + 4 * c.h, 2 * c.h, c.dim)
        if fl.any():
            F, M, _ = fluid_force(p["Kernel"], visc, c.dim, C, grid, np.ascontiguousarray(pos[fl]),
                                  np.ascontiguousarray(vel[fl]), np.ascontiguousarray(rho[fl]), np.zeros((0, 6)),
                                  np.ascontiguousarray(pos[sel]), np.ascontiguousarray(vel[sel]),
                                  np.ascontiguousarray(rho[sel]), c.massbound, ctr)
        else:
            F, M = np.zeros(3), np.zeros(3)
        rows.append((t, *F, *M, int(sel.sum())))
    lines = [header(c.dim)] + [";".join(f"{v:.10g}" for v in r[:-1]) + f";{r[-1]}" for r in rows]
    write_text(out_path, "\n".join(lines) + "\n")
    return out_path, rows
