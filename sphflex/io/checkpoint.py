"""Checkpoints: the whole state of a run, so that ``sphflex run --resume`` continues it.

``RUN_DIR/restart.h5`` is rewritten (atomically) after every output. It holds what the next
step reads and the snapshots do not: the integrator's arrays and scalars (the symplectic
``dt`` chosen for the next step, the Verlet step count and previous-step values), the
particle order of each group (the cell sort is stable, so the order decides the summation
order), every per-particle array of each flexible body (current and start-of-step
positions and velocities, the fluid forces last applied) and its own dt, the excluded-particle counts, and the rows the gauges, probes and run tables have
collected. A resumed run therefore takes the same steps as an uninterrupted one, bit for bit
(``tests/unit/io/test_resume.py``).

Layout::

    /                    attributes: format, case, fingerprint, precision, time, step, part, next_out
    /fluid/<name>        every carried array of the fluid group (in its current order)
    /bound/<name>        the same for the boundary group
    /body<k>/<name>      every array of flexible body k
    /host                JSON text: simulation, integrator and body scalars, gauge, probe and table rows
"""
from __future__ import annotations

import glob
import hashlib
import json
import numbers
import os
import shutil

import h5py
import numpy as np

from ..errors import CaseError, Where
from .atomic import atomic_path

FORMAT = 1
NAME = "restart.h5"
#: parameters a resumed run may change: how long it runs and how often it writes
FREE_PARAMETERS = ("TimeMax", "TimeOut")
_SIM_SCALARS = ("time", "nstep", "state_time", "dt_struct", "substep_stats", "excluded", "body_stats",
                "inout_state", "shift_max")


def case_fingerprint(case) -> str:
    """A hash of the resolved case and its particles, less what a resumed run may change."""
    d = case.to_dict()
    d["parameters"] = {k: v for k, v in d.get("parameters", {}).items() if k not in FREE_PARAMETERS}
    h = hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode())
    ps = case.particles
    for a in (ps.pos, ps.mass, ps.mk, ps.type):
        h.update(memoryview(np.ascontiguousarray(a)))      # the bytes, without a copy
    return h.hexdigest()


def _scalars(obj):
    out = {}
    for k, v in vars(obj).items():
        if isinstance(v, (bool, numbers.Integral, numbers.Real)) and not isinstance(v, np.ndarray):
            out[k] = v.item() if hasattr(v, "item") else v
    return out


def _jsonable(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        return v.item()
    raise TypeError(type(v))


def save(path, sim, gauges, probes, writer, part, next_out, fingerprint):
    """Write the checkpoint of ``sim`` (and of the run's collectors) to ``path``."""
    host = {
        "sim": {k: getattr(sim, k) for k in _SIM_SCALARS},
        "integrator": _scalars(sim.integrator),
        "bodies": [_scalars(b) for b in sim.bodies],
        "gauges": [{"next_compute": g.next_compute, "next_output": g.next_output, "rows": g.rows}
                   for g in gauges.gauges],
        "probes": [{"next_t": p.next_t, "next_step": p.next_step, "rows": p.rows} for p in probes.probes],
        "writer": {"rows": writer.rows, "header": writer.header, "pvd": writer.pvd,
                   "tables": getattr(writer, "_tables", {})},
    }
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs.update({"format": FORMAT, "case": sim.case.name, "fingerprint": fingerprint,
                            "precision": sim.precision, "time": float(sim.time), "step": int(sim.nstep),
                            "part": int(part), "next_out": float(next_out)})
            arrays = sim.checkpoint_arrays()
            for gname in ("fluid", "bound"):
                n, arrs = arrays[gname]
                g = f.create_group(gname)
                g.attrs["n"] = n
                for name, v in arrs.items():
                    g.create_dataset(name, data=v)
            for k, d in enumerate(arrays["bodies"]):
                g = f.create_group(f"body{k}")
                for name, v in d.items():
                    g.create_dataset(name, data=v)
            f.create_dataset("host", data=json.dumps(host, default=_jsonable))


def load(path, sim, gauges, probes, writer, fingerprint):
    """Put the state of the checkpoint at ``path`` into a freshly built ``sim`` (and collectors).

    Returns ``(part, next_out)``: the last output written and the time of the next one."""
    where = Where(file=path)
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise CaseError(f"cannot read the checkpoint: {exc}", where) from None
    with f:
        if int(f.attrs.get("format", -1)) != FORMAT:
            raise CaseError(f"checkpoint format {f.attrs.get('format')} is not {FORMAT}", where)
        if f.attrs["fingerprint"] != fingerprint:
            raise CaseError(f"the checkpoint was written by another case or other case settings than "
                            f"{sim.case.name} now has: give the same case file, --dp, --var and --substeps as "
                            f"the run that wrote it (only {', '.join(FREE_PARAMETERS)} and --tmax/--tout may "
                            "change between the runs)", where)
        if f.attrs["precision"] != sim.precision:
            raise CaseError(f"the checkpoint is {f.attrs['precision']}; resume with --precision "
                            f"{f.attrs['precision']}", where)
        arrays = {gname: (int(f[gname].attrs["n"]), {name: f[gname][name][...] for name in f[gname]})
                  for gname in ("fluid", "bound")}
        arrays["bodies"] = [{name: f[f"body{k}"][name][...] for name in f[f"body{k}"]}
                            for k in range(len(sim.bodies))]
        host = json.loads(f["host"][()])
        part, next_out = int(f.attrs["part"]), float(f.attrs["next_out"])
    for k, v in host["sim"].items():
        if k == "body_stats":
            v = np.asarray(v, dtype=np.float64)
        setattr(sim, k, v)
    for k, v in host["integrator"].items():
        setattr(sim.integrator, k, v)
    for b, d in zip(sim.bodies, host["bodies"]):
        for k, v in d.items():
            setattr(b, k, v)
    sim.load_checkpoint(arrays)
    for g, d in zip(gauges.gauges, host["gauges"]):
        g.next_compute, g.next_output, g.rows = d["next_compute"], d["next_output"], d["rows"]
    for p, d in zip(probes.probes, host["probes"]):
        p.next_t, p.next_step, p.rows = d["next_t"], d["next_step"], d["rows"]
    w = host["writer"]
    writer.rows, writer.header = w["rows"], w["header"]
    writer.pvd = [tuple(x) for x in w["pvd"]]
    writer._tables = w["tables"]
    return part, next_out


# -- carrying a run to another machine ------------------------------------------------------------
#: what :func:`pack` takes of a run directory besides its checkpoint (small tables and reports)
PACKED_GLOBS = ("run.json", "fsi_mk*.json")


def compact_copy(src, dst, level=4):
    """Copy the HDF5 file ``src`` to ``dst`` (atomically) with every array gzip-compressed
    (byte shuffle first): a checkpoint of a 2D run shrinks several times, and h5py reads it
    back unchanged."""
    with h5py.File(src, "r") as f, atomic_path(dst) as tmp:
        with h5py.File(tmp, "w") as g:
            g.attrs.update(dict(f.attrs))

            def copy(name, obj):
                if isinstance(obj, h5py.Group):
                    g.require_group(name).attrs.update(dict(obj.attrs))
                    return
                # small arrays stay contiguous: a chunked, compressed dataset costs a few kB of
                # index, more than it saves below about a thousand values
                if obj.shape == () or obj.dtype.kind in "OSU" or obj.size < 1024:
                    d = g.create_dataset(name, data=obj[()])
                else:
                    d = g.create_dataset(name, data=obj[...], compression="gzip", compression_opts=level,
                                         shuffle=True)
                d.attrs.update(dict(obj.attrs))

            f.visititems(copy)


def pack(run_dir, dest):
    """Put what ``sphflex run --resume`` needs to continue ``run_dir`` elsewhere into the folder
    ``dest``: the checkpoint and the first snapshot (the reference state of the post-processing),
    both compressed, and the run's small reports (``run.json``, ``fsi_mk*.json``: the rows of
    the snapshots that are not carried). Returns the files written."""
    src = os.path.join(run_dir, NAME)
    if not os.path.exists(src):
        raise CaseError(f"nothing to pack: {run_dir} has no {NAME}", Where(file=src))
    os.makedirs(dest, exist_ok=True)
    out = [os.path.join(dest, NAME)]
    compact_copy(src, out[0])
    first = sorted(glob.glob(os.path.join(run_dir, "hdf5", "Part_[0-9][0-9][0-9][0-9].h5")))[:1]
    if first:
        out.append(os.path.join(dest, os.path.basename(first[0])))
        compact_copy(first[0], out[-1])
    for pattern in PACKED_GLOBS:
        for path in sorted(glob.glob(os.path.join(run_dir, pattern))):
            out.append(os.path.join(dest, os.path.basename(path)))
            with atomic_path(out[-1]) as tmp:
                shutil.copyfile(path, tmp)
    return out


def unpack(src, run_dir):
    """The inverse of :func:`pack`: lay the folder ``src`` out as the run directory ``run_dir``
    (which must not hold a run), ready for ``sphflex run CASE --out RUN_DIR --resume``."""
    if os.path.exists(os.path.join(run_dir, NAME)) or glob.glob(os.path.join(run_dir, "hdf5", "*.h5")):
        raise CaseError(f"{run_dir} already holds a run: unpack into a new directory", Where(file=run_dir))
    if not os.path.exists(os.path.join(src, NAME)):
        raise CaseError(f"{src} holds no packed run (no {NAME})", Where(file=src))
    os.makedirs(os.path.join(run_dir, "hdf5"), exist_ok=True)
    for path in sorted(glob.glob(os.path.join(src, "*"))):
        name = os.path.basename(path)
        target = os.path.join(run_dir, "hdf5", name) if name.startswith("Part_") else os.path.join(run_dir, name)
        with atomic_path(target) as tmp:
            shutil.copyfile(path, tmp)
