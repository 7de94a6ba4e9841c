"""The records of a run directory, read as series: what ``sphflex post plot`` draws.

A run writes its time series as ``;``-separated CSV files with one header line:

============================  ==========  ===========================================================
file                          family      columns
============================  ==========  ===========================================================
``summary.csv``               run         per output: particles, fluid, excluded, dt range, wall time
``Gauges<Kind>_<name>.csv``   gauges      the case's DualSPHysics gauges (units in the header)
``probes/<name>.csv``         probes      tip displacements or forces (units in the header)
``structure_mk<MK>.csv``      structure   energies, det F range, hourglass error of a flexible body
============================  ==========  ===========================================================

Headers either carry units in brackets (``time [s];swl.z [m]``) or are bare names whose units
this module knows (``summary.csv``, ``structure_mk*.csv``). Every series is float64; a column
that holds no number anywhere (an empty ``dt_min`` at part 0 reads as NaN) is kept as NaN.
"""
from __future__ import annotations

import glob
import json
import os
import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import CaseError

#: units of the bare-name columns (energies per metre of depth in 2-D: see :func:`units_for`)
BARE_UNITS = {
    "time": "s", "part": "-", "step": "-", "steps": "-", "particles": "-", "fluid": "-",
    "excluded_pos": "-", "excluded_rho": "-", "dt_min": "s", "dt_max": "s", "wall_s": "s",
    "wall_per_sim_s": "s/s", "kinetic": "J", "strain": "J", "potential": "J", "total": "J",
    "min_detF": "-", "max_detF": "-", "max_hgerror": "-", "rms_hgerror": "-", "min_distance_dp": "dp",
}
_HEADER = re.compile(r"^\s*(?P<name>.*?)\s*(\[(?P<unit>[^\]]*)\])?\s*$")


@dataclass
class Column:
    name: str               # as in the header, less the unit
    unit: str               # "-" when dimensionless or unknown
    values: np.ndarray

    @property
    def label(self) -> str:
        return f"{self.name} [{self.unit}]"

    @property
    def varies(self) -> bool:
        v = self.values[np.isfinite(self.values)]
        return v.size > 1 and float(v.max() - v.min()) > 1e-12 * max(1.0, float(np.abs(v).max()))


@dataclass
class Record:
    family: str             # run, gauges, probes, structure
    name: str               # file name less .csv (probes: "probes/<name>")
    path: str
    time: np.ndarray
    columns: list[Column] = field(default_factory=list)

    def column(self, name) -> Column | None:
        return next((c for c in self.columns if c.name == name), None)


@dataclass
class RunInfo:
    """What a plot title needs: the case name, dimension and resolution."""

    case: str
    dim: int | None
    dp: float | None
    status: str | None

    @property
    def resolution(self) -> str:
        return f"dp = {self.dp:g} m" if self.dp else "dp unknown"


def run_info(run_dir) -> RunInfo:
    meta = {}
    path = os.path.join(run_dir, "run.json")
    if os.path.exists(path):
        try:
            with open(path, encoding="utf-8") as fh:
                meta = json.load(fh)
        except (OSError, ValueError):
            meta = {}
    case, dim, dp = meta.get("case"), meta.get("dim"), meta.get("dp")
    if dim is None or dp is None or case is None:
        first = sorted(glob.glob(os.path.join(run_dir, "hdf5", "Part_*.h5")))[:1]
        if first:
            import h5py

            try:
                with h5py.File(first[0], "r") as f:
                    dim = dim if dim is not None else int(f.attrs.get("dim", 0)) or None
                    dp = dp if dp is not None else float(f.attrs.get("dp", 0.0)) or None
                    case = case or (f.attrs.get("case").decode() if isinstance(f.attrs.get("case"), bytes)
                                    else f.attrs.get("case"))
            except OSError:
                pass
    return RunInfo(case=case or os.path.basename(os.path.normpath(run_dir)), dim=dim, dp=dp,
                   status=meta.get("status"))


def units_for(name, unit, dim):
    """2-D energies are per metre of depth, as 2-D forces (``N/m``)."""
    if dim == 2 and unit == "J":
        return "J/m"
    return unit


def read_csv(path, family, name, dim=None) -> Record:
    """One record file. The time column is ``time`` (with or without a unit)."""
    try:
        with open(path, encoding="utf-8") as fh:
            lines = [ln.rstrip("\n") for ln in fh if ln.strip()]
    except OSError as exc:
        raise CaseError(f"{path}: cannot read ({exc.strerror})") from None
    if not lines:
        raise CaseError(f"{path}: empty record file")
    heads = []
    for h in lines[0].split(";"):
        m = _HEADER.match(h)
        n, u = m.group("name"), m.group("unit")
        heads.append((n, units_for(n, u if u is not None else BARE_UNITS.get(n, "-"), dim)))
    rows = []
    for ln in lines[1:]:
        cells = ln.split(";")
        row = []
        for c in cells[:len(heads)]:
            try:
                row.append(float(c) if c.strip() else np.nan)
            except ValueError:
                row.append(np.nan)
        row += [np.nan] * (len(heads) - len(row))
        rows.append(row)
    data = np.array(rows, dtype=np.float64).reshape(len(rows), len(heads))
    names = [n for n, _ in heads]
    if "time" not in names:
        raise CaseError(f"{path}: no time column in its header ({lines[0][:80]})")
    k = names.index("time")
    cols = [Column(n, u, data[:, i]) for i, (n, u) in enumerate(heads) if i != k]
    return Record(family=family, name=name, path=path, time=data[:, k], columns=cols)


def run_records(run_dir, dim=None) -> list[Record]:
    """Every record of ``run_dir``, in the order run, gauges, probes, structure."""
    if not os.path.isdir(run_dir):
        raise CaseError(f"{run_dir}: no such run directory")
    found = []
    summary = os.path.join(run_dir, "summary.csv")
    if os.path.exists(summary):
        found.append(("run", "summary", summary))
    for p in sorted(glob.glob(os.path.join(run_dir, "Gauges*.csv"))):
        found.append(("gauges", os.path.basename(p)[:-4], p))
    for p in sorted(glob.glob(os.path.join(run_dir, "probes", "*.csv"))):
        found.append(("probes", "probes/" + os.path.basename(p)[:-4], p))
    for p in sorted(glob.glob(os.path.join(run_dir, "structure_mk*.csv"))):
        found.append(("structure", os.path.basename(p)[:-4], p))
    return [read_csv(p, fam, name, dim) for fam, name, p in found]


def read_reference(path):
    """A reference series: ``#`` comment lines, one header row, comma- or ``;``-separated values;
    the first column (or the one named ``time``) is the time [s]. Returns ``(time, {name: values})``."""
    if not os.path.exists(path):
        raise CaseError(f"--reference {path}: no such file")
    with open(path, encoding="utf-8") as fh:
        lines = [ln.strip() for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    if len(lines) < 3:
        raise CaseError(f"--reference {path}: expected a header row and at least two rows of numbers")
    sep = ";" if lines[0].count(";") > lines[0].count(",") else ","
    names = [_HEADER.match(h).group("name") for h in lines[0].split(sep)]
    try:
        data = np.array([[float(c) if c.strip() else np.nan for c in ln.split(sep)] for ln in lines[1:]])
    except ValueError:
        raise CaseError(f"--reference {path}: the rows after the header must be numbers "
                        f"(a series column of text is not supported; split the file per series)") from None
    if data.ndim != 2 or data.shape[1] != len(names):
        raise CaseError(f"--reference {path}: every row needs {len(names)} values as the header")
    k = names.index("time") if "time" in names else 0
    return data[:, k], {n: data[:, i] for i, n in enumerate(names) if i != k}
