"""The particle file: ``<Case>.h5`` from ``gencase`` and the solver's snapshots.

Layout (documented in ``docs/file-formats.md``)::

    /                       attributes: dp, h, b, cs0, rhop0, gamma, dim, massbound, massfluid,
                            cflnumber, gravity, case, sphflex_version (+ time, step in snapshots)
    /particles/pos          (N, 3) float64   positions [m]
    /particles/vel          (N, 3) float64   velocities [m/s]
    /particles/rho          (N,)   float64   densities [kg/m^3]
    /particles/mass         (N,)   float64   masses [kg]
    /particles/mk           (N,)   int32     mk label
    /particles/type         (N,)   int8      0 fixed, 1 moving, 2 floating, 3 fluid, 4 structure
    /particles/<extra>      optional per-particle fields of snapshots (press, ...)
    /case/xml               the original case file (text)
    /case/json              the resolved case (JSON text, ``Case.to_dict``)
"""
from __future__ import annotations

import json

import h5py
import numpy as np

from .. import __version__
from .atomic import atomic_path

CORE = ("pos", "vel", "rho", "mass", "mk", "type")
DTYPES = {"pos": np.float64, "vel": np.float64, "rho": np.float64, "mass": np.float64,
          "mk": np.int32, "type": np.int8}


#: ``--compress`` choices: h5py filter and its options (shuffle first: it groups the bytes of
#: the floats, which gzip and lzf then find repeated)
COMPRESSION = {"none": {}, "gzip": {"compression": "gzip", "compression_opts": 1, "shuffle": True},
               "lzf": {"compression": "lzf", "shuffle": True}}


def write_particles(path, case, arrays: dict, attrs: dict | None = None, include_case=True, compress="none"):
    """Write a particle file atomically.

    ``arrays`` holds at least the :data:`CORE` datasets; other entries become extra datasets.
    ``compress``: a key of :data:`COMPRESSION`; h5py reads every choice back transparently.
    """
    c = case.constants
    opts = COMPRESSION[compress or "none"]

    def dataset(g, name, data):
        g.create_dataset(name, data=data, **(opts if data.size > 1 else {}))

    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            for k, v in (("dp", c.dp), ("h", c.h), ("b", c.b), ("cs0", c.cs0), ("rhop0", c.rhop0),
                         ("gamma", c.gamma), ("dim", c.dim), ("massbound", c.massbound),
                         ("massfluid", c.massfluid), ("cflnumber", c.cflnumber)):
                f.attrs[k] = v
            f.attrs["gravity"] = np.asarray(c.gravity, dtype=np.float64)
            f.attrs["case"] = case.name
            f.attrs["sphflex_version"] = __version__
            for k, v in (attrs or {}).items():
                f.attrs[k] = v
            g = f.create_group("particles")
            # one field at a time: ``arrays`` may build each as it is read (a solver snapshot)
            for name in CORE:
                dataset(g, name, np.asarray(arrays[name], dtype=DTYPES[name]))
            for name in arrays:
                if name not in CORE:
                    dataset(g, name, np.asarray(arrays[name]))
            if include_case:
                cg = f.create_group("case")
                cg.create_dataset("xml", data=case.xml or "")
                cg.create_dataset("json", data=json.dumps(case.to_dict()))


def particle_arrays(ps) -> dict:
    out = {"pos": ps.pos, "vel": ps.vel, "rho": ps.rho, "mass": ps.mass, "mk": ps.mk, "type": ps.type}
    if getattr(ps, "drawn", None) is not None:      # the drawn shape of the structures (gencase output)
        out.update({f"drawn_{k}": v for k, v in ps.drawn.items()})
    return out


def drawn_of(arrays):
    """The ``drawn`` entry of a ParticleSet from arrays read back (None when absent)."""
    if "drawn_idx" not in arrays:
        return None
    return {k: arrays[f"drawn_{k}"] for k in ("idx", "under", "gaps")}


def read_particles(path):
    """Return ``(attrs, arrays, case_json, case_xml)`` of a particle file."""
    with h5py.File(path, "r") as f:
        attrs = {k: (v.item() if hasattr(v, "item") and np.ndim(v) == 0 else v) for k, v in f.attrs.items()}
        arrays = {k: f["particles"][k][...] for k in f["particles"]}
        cj = cx = None
        if "case" in f:
            cj = json.loads(f["case"]["json"][()].decode() if isinstance(f["case"]["json"][()], bytes)
                            else f["case"]["json"][()])
            raw = f["case"]["xml"][()]
            cx = raw.decode() if isinstance(raw, bytes) else raw
    return attrs, arrays, cj, cx
