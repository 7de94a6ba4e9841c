"""A study file (TOML): the case, the grid of parameters to vary, the run options and the metrics.

::

    [study]
    name = "csm3_native"                 # default: the file's name
    case = "../csm3_native.xml"          # relative to the study file

    [case]                               # optional: edits of the case, made on a copy
    constants = { speedsound = 10 }      # <constantsdef> values (auto="false" where it has auto)
    probes = [ { name = "A", dt = 0.005, points = [[0.6, 0.0, 0.2]] } ]
    flexstruc = { gradient = 1 }         # <flexstrucbody> settings (gradient, bodyshape) of every body

    [run]
    tmax = 5.0                           # simulated time [s]
    tout = 0.5                           # time between outputs [s]
    threads = 1                          # per run
    vtk = false                          # VTK snapshots (default false: HDF5 only)
    vars = { gradient = 2 }              # fixed --var values

    [grid]                               # each key a list of values; every combination is a run
    across = [4, 8, 16]                  # a case variable (--var across=...)
    # dp, precision, substeps are run options, not variables
    # mode = "zip"                       # pair the lists instead of combining them

    [[metric]]
    name = "uy_amp"
    record = "probes/A.csv"              # a record of the run folder
    column = "uz_0"
    stat = "amplitude"                   # mean, amplitude, frequency (REFERENCE_DATA.md 1.1),
                                         # period_mean (the mean over whole oscillation periods),
                                         # value_at (at = T), time_average (window = [T0, T1]),
                                         # min, max, final
    reference = { file = "csm3_turek_featflow.csv", column = "uy" }   # the same statistic of a
                                         # series over the same record, or a number
    from = 0.0                           # periodic statistics: leave out t < from

Every error names the file and the table and key, and what is accepted.
"""
from __future__ import annotations

import itertools
import math
import os
import re
from dataclasses import dataclass, field

from ..errors import CaseError, Where

try:
    import tomllib
except ImportError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

STATS = ("mean", "amplitude", "frequency", "period_mean", "value_at", "time_average", "min", "max", "final")
OPTIONS = ("dp", "precision", "substeps")       # grid keys that are `sphflex run` options
PRECISIONS = ("float64", "float32")
NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class Metric:
    name: str
    record: str
    column: str
    stat: str
    at: float | None = None
    window: tuple | None = None
    t_from: float = 0.0
    ref_value: float | None = None
    ref_file: str | None = None
    ref_column: str | None = None


@dataclass(frozen=True)
class Point:
    """One run of the study: its parameters (grid values) and its folder name."""

    index: int
    params: dict
    name: str

    def var_items(self):
        return [(k, v) for k, v in self.params.items() if k not in OPTIONS]


@dataclass
class Study:
    path: str
    name: str
    case: str
    tmax: float
    tout: float
    threads: int
    vtk: bool
    fixed_vars: dict
    grid: dict
    mode: str
    metrics: list
    constants: dict = field(default_factory=dict)
    probes: list = field(default_factory=list)
    flexstruc: dict = field(default_factory=dict)
    dask: dict = field(default_factory=dict)
    slurm: dict = field(default_factory=dict)
    case_given: str = ""        # the case as the study file names it


    def points(self):
        keys = list(self.grid)
        if not keys:
            combos = [()]
        elif self.mode == "zip":
            combos = list(zip(*(self.grid[k] for k in keys)))
        else:
            combos = list(itertools.product(*(self.grid[k] for k in keys)))
        out = []
        for i, combo in enumerate(combos):
            params = dict(zip(keys, combo))
            label = "_".join(f"{k}{_label(v)}" for k, v in params.items()) or "run"
            out.append(Point(i, params, f"{i:03d}_{label}"))
        return out


def _label(v):
    s = f"{v:g}" if isinstance(v, float) else str(v)
    return re.sub(r"[^A-Za-z0-9.+-]", "-", s)


class _Reader:
    def __init__(self, path):
        self.path = path

    def error(self, table, message, accepted=None):
        return CaseError(f"[{table}]: {message}", Where(self.path), accepted)

    def table(self, data, name, required=False):
        v = data.get(name)
        if v is None:
            if required:
                raise self.error(name, f"missing table [{name}]")
            return {}
        if not isinstance(v, dict):
            raise self.error(name, f"[{name}] must be a table")
        return v

    def keys(self, tab, name, allowed):
        for k in tab:
            if k not in allowed:
                raise self.error(name, f"unknown key {k!r}", sorted(allowed))

    def number(self, tab, table, key, default=None, positive=False, integer=False):
        v = tab.get(key, default)
        if v is None:
            raise self.error(table, f"missing key {key!r}")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.error(table, f"{key} = {v!r}: expected a number")
        if integer and (not isinstance(v, int) or v < 0):
            raise self.error(table, f"{key} = {v!r}: expected a whole number")
        if positive and not v > 0:
            raise self.error(table, f"{key} = {v!r}: must be above 0")
        return v


def load_study(path) -> Study:
    """Read and check a study file; every problem is a :class:`CaseError` naming the file."""
    if not os.path.isfile(path):
        raise CaseError(f"{path}: no such study file")
    r = _Reader(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: not valid TOML: {exc}") from None
    allowed = {"study", "case", "run", "grid", "metric", "dask", "slurm"}
    for k in data:
        if k not in allowed:
            raise r.error(k, f"unknown table [{k}]", sorted(allowed))
    st = r.table(data, "study", required=True)
    r.keys(st, "study", {"name", "case"})
    name = st.get("name", os.path.splitext(os.path.basename(path))[0])
    if not isinstance(name, str) or not re.match(r"^[A-Za-z0-9_.+-]+$", name):
        raise r.error("study", f"name = {name!r}: letters, digits and _ . + - only")
    case = st.get("case")
    if not isinstance(case, str):
        raise r.error("study", "missing key 'case' (the case file, relative to the study file)")
    case_path = case if os.path.isabs(case) else os.path.join(os.path.dirname(os.path.abspath(path)), case)
    if not os.path.isfile(case_path):
        raise r.error("study", f"case = {case!r}: no such file ({os.path.normpath(case_path)})")

    cs = r.table(data, "case")
    r.keys(cs, "case", {"constants", "probes", "flexstruc"})
    flexstruc = cs.get("flexstruc", {})
    if not isinstance(flexstruc, dict) or set(flexstruc) - {"gradient", "bodyshape"}:
        raise r.error("case", f"flexstruc = {flexstruc!r}: a table of gradient = 1 | 2, bodyshape = "
                              "\"drawn\" | \"particles\"", ["gradient", "bodyshape"])
    if flexstruc.get("gradient", 2) not in (1, 2) or flexstruc.get("bodyshape", "drawn") not in ("drawn", "particles"):
        raise r.error("case.flexstruc", f"{flexstruc!r}: gradient is 1 or 2, bodyshape \"drawn\" or \"particles\"")
    constants = cs.get("constants", {})
    if not isinstance(constants, dict):
        raise r.error("case", "constants must be a table of <constantsdef> element = value")
    for k, v in constants.items():
        r.number(constants, "case.constants", k)
    probes = cs.get("probes", [])
    if not isinstance(probes, list):
        raise r.error("case", "probes must be a list of { name, dt, points = [[x, y, z], ...] }")
    for p in probes:
        if not isinstance(p, dict) or set(p) - {"name", "dt", "points"} or "name" not in p or "points" not in p:
            raise r.error("case.probes", f"{p!r}: expected {{ name = ..., dt = ..., points = [[x, y, z], ...] }}")
        pts = p["points"]
        if not (isinstance(pts, list) and pts and all(isinstance(q, list) and len(q) == 3 and
                                                       all(isinstance(c, (int, float)) for c in q) for q in pts)):
            raise r.error("case.probes", f"probe {p['name']!r}: points must be a list of [x, y, z]")
        if "dt" in p:
            r.number(p, "case.probes", "dt", positive=True)

    run = r.table(data, "run", required=True)
    r.keys(run, "run", {"tmax", "tout", "threads", "vtk", "vars"})
    tmax = float(r.number(run, "run", "tmax", positive=True))
    tout = float(r.number(run, "run", "tout", default=tmax, positive=True))
    threads = int(r.number(run, "run", "threads", default=1, positive=True, integer=True))
    vtk = run.get("vtk", False)
    if not isinstance(vtk, bool):
        raise r.error("run", f"vtk = {vtk!r}: expected true or false")
    fixed = run.get("vars", {})
    if not isinstance(fixed, dict):
        raise r.error("run", "vars must be a table of case variable = value")
    for k, v in fixed.items():
        _check_value(r, "run.vars", k, v)

    grid = dict(r.table(data, "grid"))
    mode = grid.pop("mode", "product")
    if mode not in ("product", "zip"):
        raise r.error("grid", f"mode = {mode!r}", ["product", "zip"])
    for k, vals in grid.items():
        if not NAME_RE.match(k):
            raise r.error("grid", f"{k!r}: not a variable or option name")
        if not isinstance(vals, list) or not vals:
            raise r.error("grid", f"{k} must be a non-empty list of values, e.g. {k} = [4, 8, 16]")
        if mode != "zip" and len(set(map(repr, vals))) != len(vals):
            raise r.error("grid", f"{k} = {vals!r}: a value is repeated")
        for v in vals:
            _check_value(r, "grid", k, v)
            if k == "dp" and not (isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0):
                raise r.error("grid", f"dp = {v!r}: the particle spacing must be a number above 0")
            if k == "precision" and v not in PRECISIONS:
                raise r.error("grid", f"precision = {v!r}", PRECISIONS)
            if k == "substeps" and not (isinstance(v, int) and not isinstance(v, bool) and v >= 0):
                raise r.error("grid", f"substeps = {v!r}: 0 (auto) or a whole number of sub-steps")
        if k in fixed:
            raise r.error("grid", f"{k} is both in [grid] and in [run] vars")
    if mode == "zip" and len({len(v) for v in grid.values()}) > 1:
        raise r.error("grid", "mode = \"zip\" pairs the lists: they must have the same length "
                      f"({', '.join(f'{k}: {len(v)}' for k, v in grid.items())})")
    if mode == "zip" and grid:
        rows = list(zip(*grid.values()))
        if len(set(map(repr, rows))) != len(rows):
            raise r.error("grid", "mode = \"zip\": two runs have the same values")

    metrics = []
    raw = data.get("metric", [])
    if not isinstance(raw, list):
        raise r.error("metric", "metrics are [[metric]] tables")
    seen = set()
    for i, m in enumerate(raw):
        t = f"metric {i + 1}"
        r.keys(m, t, {"name", "record", "column", "stat", "at", "window", "from", "reference"})
        for k in ("name", "record", "column", "stat"):
            if not isinstance(m.get(k), str):
                raise r.error(t, f"missing key {k!r} (a string)")
        if not NAME_RE.match(m["name"]) or m["name"] in seen:
            raise r.error(t, f"name = {m['name']!r}: a new name of letters, digits and _")
        seen.add(m["name"])
        if m["stat"] not in STATS:
            raise r.error(t, f"stat = {m['stat']!r}", STATS)
        at = window = None
        if m["stat"] == "value_at":
            at = float(r.number(m, t, "at"))
        elif "at" in m:
            raise r.error(t, "at is for stat = \"value_at\"")
        if m["stat"] == "time_average":
            w = m.get("window")
            if not (isinstance(w, list) and len(w) == 2 and all(isinstance(x, (int, float)) for x in w) and w[0] < w[1]):
                raise r.error(t, f"window = {w!r}: time_average needs window = [t0, t1] with t0 < t1")
            window = (float(w[0]), float(w[1]))
        elif "window" in m:
            raise r.error(t, "window is for stat = \"time_average\"")
        t_from = float(r.number(m, t, "from", default=0.0))
        ref = m.get("reference")
        ref_value = ref_file = ref_col = None
        if isinstance(ref, (int, float)) and not isinstance(ref, bool):
            ref_value = float(ref)
        elif isinstance(ref, dict):
            if set(ref) != {"file", "column"}:
                raise r.error(t, "reference = { file = \"series.csv\", column = \"uy\" } or a number")
            ref_file = ref["file"] if os.path.isabs(ref["file"]) else os.path.join(os.path.dirname(os.path.abspath(path)),
                                                                                  ref["file"])
            if not os.path.isfile(ref_file):
                raise r.error(t, f"reference file {ref['file']!r}: no such file ({os.path.normpath(ref_file)})")
            ref_col = ref["column"]
        elif ref is not None:
            raise r.error(t, f"reference = {ref!r}: a number or {{ file = ..., column = ... }}")
        metrics.append(Metric(m["name"], m["record"], m["column"], m["stat"], at, window, t_from, ref_value, ref_file,
                              ref_col))

    dask = r.table(data, "dask")
    r.keys(dask, "dask", {"scheduler", "jobqueue"})
    if "jobqueue" in dask:
        jq = dask["jobqueue"]
        if not isinstance(jq, dict) or jq.get("kind") not in ("slurm", "pbs", "sge", "lsf"):
            raise r.error("dask.jobqueue", "needs kind = \"slurm\" (or pbs, sge, lsf) and the cluster's "
                          "keywords (cores, memory, walltime, queue, account, ...)")
    slurm = r.table(data, "slurm")
    r.keys(slurm, "slurm", {"time", "partition", "account", "mem", "qos", "extra", "max_parallel"})
    return Study(path=path, name=name, case=case_path, tmax=tmax, tout=tout, threads=threads, vtk=vtk,
                 fixed_vars={k: v for k, v in fixed.items()}, grid=grid, mode=mode, metrics=metrics,
                 constants=constants, probes=probes, flexstruc=flexstruc, dask=dask, slurm=slurm, case_given=case)


def _check_value(r, table, key, v):
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise r.error(table, f"{key} = {v!r}: a number or a string")
    if isinstance(v, float) and not math.isfinite(v):
        raise r.error(table, f"{key} = {v!r}: not a finite number")
