"""The run directory: log, per-output summary, run.json, VTK and HDF5 snapshots.

::

    RUN_DIR/run.log          resolved case, scene plan, one PART line per output
    RUN_DIR/summary.csv      the PART table as CSV (``;``-separated)
    RUN_DIR/run.json         versions, backend, threads, git revision, timings, outcome
    RUN_DIR/vtk/Part_NNNN.vtp  + vtk/Part.pvd   (ParaView; every ``vtk_every``-th output, ``vtk_only`` particles)
    RUN_DIR/hdf5/Part_NNNN.h5                  (particle file layout + time, step)
    RUN_DIR/Gauges*_<name>.csv                 (run-time gauges)
    RUN_DIR/restart.h5       the checkpoint ``sphflex run --resume`` continues from

Every file but the log is written to a temporary name and renamed.
"""
from __future__ import annotations

import json
import os
import shutil

import numpy as np

from ..cases.model import TYPE_FIXED, TYPE_FLOATING, TYPE_FLUID, TYPE_MOVING, TYPE_STRUCTURE
from ..errors import CaseError, SphflexError
from .atomic import output_errors, writable_dir, write_text
from .hdf5 import COMPRESSION, write_particles
from .vtk import write_pvd, write_vtp

KNOWN = ("run.log", "summary.csv", "run.json", "vtk", "hdf5", "probes", "restart.h5")


class OutputExists(SphflexError):
    pass


def _existing_run(out_dir):
    """A few words on the run already in ``out_dir`` (from its run.json), or ''."""
    try:
        with open(os.path.join(out_dir, "run.json"), encoding="utf-8") as fh:
            info = json.load(fh)
        return f" (a {info['status']} run of {info['case']}, t = {float(info['time']):.6g} s)"
    except (OSError, ValueError, KeyError, TypeError):
        return ""


def check_out_dir(out_dir, overwrite=False, append=False):
    """Refuse, before anything is computed, an output directory that holds something (unless
    ``overwrite`` or ``append``) or that cannot be written to."""
    if os.path.exists(out_dir) and not append:
        if not os.path.isdir(out_dir):
            raise OutputExists(f"{out_dir} exists and is not a directory; give --out DIR for the run directory")
        if os.listdir(out_dir) and not overwrite:
            raise OutputExists(f"output directory {out_dir} is not empty{_existing_run(out_dir)}; use --resume to "
                               "continue its run, --overwrite to replace it, or --out DIR to write elsewhere")
    writable_dir(out_dir)


def vtk_selection(terms, mks=None):
    """The particles ``--vtk-only`` keeps, as PartVTK's ``-onlytype`` / ``-onlymk``: a function
    of a snapshot's arrays that returns the boolean mask of the particles to write, or None
    (every particle) when ``terms`` is empty. ``terms``: ``fluid``, ``bound`` (fixed, moving and
    floating boundaries), ``structure``, ``mk=LIST`` (``1,2,5-7``); the union of all given."""
    terms = [t.strip() for t in (terms or ()) if t and t.strip()]
    if not terms:
        return None
    types, mklist = set(), set()
    for t in terms:
        key = t.lower()
        if key in _TYPE_GROUPS:
            types |= _TYPE_GROUPS[key]
        elif key.startswith("mk="):
            try:
                for item in key[3:].split(","):
                    lo, _, hi = item.partition("-")
                    mklist.update(range(int(lo), int(hi or lo) + 1))
            except ValueError:
                raise CaseError(f"--vtk-only {t!r}: mk=LIST takes integers and ranges, e.g. mk=1,2,5-7") from None
            if mks is not None and not mklist & set(mks):
                raise CaseError(f"--vtk-only {t!r}: the case has no particles of those mk "
                                f"(mk present: {', '.join(str(m) for m in sorted(set(mks)))})")
        else:
            raise CaseError(f"--vtk-only {t!r}: expected fluid, bound, structure or mk=LIST")
    types_a = np.array(sorted(types), dtype=np.int64)
    mks_a = np.array(sorted(mklist), dtype=np.int64)

    def select(arrays):
        return np.isin(arrays["type"], types_a) | np.isin(arrays["mk"], mks_a)

    return select


def check_options(case, vtk_every=1, vtk_only=None, compress="none"):
    """Refuse bad output options before anything runs; returns the ``--vtk-only`` selection."""
    if int(vtk_every) < 1:
        raise CaseError(f"--vtk-every must be a positive count, got {vtk_every}")
    if compress not in COMPRESSION:
        raise CaseError(f"--compress {compress!r}: expected {', '.join(COMPRESSION)}")
    return vtk_selection(vtk_only, case.particles.mk if case.particles is not None else None)


_TYPE_GROUPS = {"fluid": {TYPE_FLUID}, "bound": {TYPE_FIXED, TYPE_MOVING, TYPE_FLOATING},
                "structure": {TYPE_STRUCTURE}}


class RunWriter:
    def __init__(self, out_dir, case, overwrite=False, vtk=True, hdf5=True, append=False, vtk_every=1,
                 vtk_only=None, compress="none"):
        """``append``: continue the run directory of a resumed run (nothing is cleared).
        ``vtk_every``: VTK files of every Nth output only (parts 0, N, 2N, ...; HDF5 of every
        output); ``vtk_only``: the ``--vtk-only`` terms (:func:`vtk_selection`); ``compress``:
        the HDF5 snapshots' filter (:data:`~sphflex.io.hdf5.COMPRESSION`)."""
        self.vtk_select = check_options(case, vtk_every, vtk_only, compress)
        self.dir = out_dir
        self.case = case
        self.vtk = vtk
        self.hdf5 = hdf5
        self.vtk_every = int(vtk_every)
        self.compress = compress
        check_out_dir(out_dir, overwrite, append)
        with output_errors(out_dir):
            if os.path.exists(out_dir) and not append and os.listdir(out_dir):
                _clear(out_dir)
            os.makedirs(out_dir, exist_ok=True)
            if vtk:
                os.makedirs(os.path.join(out_dir, "vtk"), exist_ok=True)
            if hdf5:
                os.makedirs(os.path.join(out_dir, "hdf5"), exist_ok=True)
            self._log_path = os.path.join(out_dir, "run.log")
            self._log = open(self._log_path, "a" if append else "w", encoding="utf-8", buffering=1)
        self.pvd = []
        self.rows = []
        self.header = None

    # -- log ---------------------------------------------------------------------------------
    def log(self, text=""):
        with output_errors(self._log_path):
            self._log.write(text + "\n")

    def close(self):
        if not self._log.closed:
            try:
                self._log.close()
            except OSError:     # a full disk: the lines that did not fit are lost, the rest is there
                pass

    # -- snapshots ---------------------------------------------------------------------------
    def part(self, k: int, time: float, step: int, arrays: dict, suffix=""):
        name = f"Part_{k:04d}{suffix}"
        files = []
        if self.vtk and (suffix or k % self.vtk_every == 0):
            sel = self.vtk_select(arrays) if self.vtk_select is not None else slice(None)
            fields = {n: arrays[n][sel] for n in ("vel", "rho", "press", "mass", "mk", "type", "id") if n in arrays}
            for n in arrays:        # keys: a snapshot builds a field each time it is read
                if n not in fields and n != "pos":
                    fields[n] = arrays[n][sel]
            path = os.path.join(self.dir, "vtk", name + ".vtp")
            write_vtp(path, arrays["pos"][sel], fields, compress=self.compress)
            del fields      # the HDF5 file below takes one field at a time
            files.append(path)
            if not suffix:
                self.pvd.append((time, name + ".vtp"))
                write_pvd(os.path.join(self.dir, "vtk", "Part.pvd"), self.pvd)
        if self.hdf5:
            path = os.path.join(self.dir, "hdf5", name + ".h5")
            write_particles(path, self.case, arrays, attrs={"time": float(time), "step": int(step), "part": k},
                            compress=self.compress)
            files.append(path)
        return files

    # -- tables ------------------------------------------------------------------------------
    def summary(self, row: dict):
        if self.header is None:
            self.header = list(row)
        self.rows.append(row)
        lines = [";".join(self.header)]
        for r in self.rows:
            lines.append(";".join(_fmt(r.get(h, "")) for h in self.header))
        write_text(os.path.join(self.dir, "summary.csv"), "\n".join(lines) + "\n")

    def table(self, name, row: dict):
        """Append a row to a ``;``-separated table of the run directory (rewritten atomically)."""
        tables = self.__dict__.setdefault("_tables", {})
        rows = tables.setdefault(name, [])
        rows.append(row)
        header = list(rows[0])
        lines = [";".join(header)] + [";".join(_fmt(r.get(h, "")) for h in header) for r in rows]
        write_text(os.path.join(self.dir, name), "\n".join(lines) + "\n")

    def run_json(self, info: dict):
        write_text(os.path.join(self.dir, "run.json"), json.dumps(info, indent=1, default=str) + "\n")


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.9g}"
    return str(v)


def _clear(out_dir):
    for name in os.listdir(out_dir):
        p = os.path.join(out_dir, name)
        if os.path.isdir(p) and not os.path.islink(p):
            shutil.rmtree(p)
        else:
            os.remove(p)
