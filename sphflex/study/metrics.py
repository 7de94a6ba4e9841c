"""The value of a study metric on a finished run, its reference, the relative error, and the
observed order of convergence between resolutions."""
from __future__ import annotations

import math
import os

import numpy as np

from ..errors import CaseError
from ..post.analytic import whole_period_mean
from ..post.periodic import mean_amplitude_frequency
from ..post.records import read_csv, read_reference

PERIODIC_INDEX = {"mean": 0, "amplitude": 1, "frequency": 2}
_trapezoid = getattr(np, "trapezoid", None) or np.trapz       # numpy < 2 has only trapz


def statistic(metric, t, y, t_end=None):
    """The metric's statistic of the series ``y(t)``; NaN where it is not defined (a periodic
    statistic of fewer than two periods, a time outside the record). ``t_end`` cuts the series
    (a reference is judged on the run's record length)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(t) & np.isfinite(y)
    if t_end is not None:
        ok &= t <= t_end + 1e-9
    t, y = t[ok], y[ok]
    if not len(t):
        return math.nan
    s = metric.stat
    if s in PERIODIC_INDEX:
        try:
            return float(mean_amplitude_frequency(t, y, metric.t_from)[PERIODIC_INDEX[s]])
        except ValueError:
            return math.nan
    if s == "period_mean":      # over whole periods after t_from; the plain mean below one period
        return float(whole_period_mean(t, y, metric.t_from)[0])
    if s == "value_at":
        if metric.at < t[0] - 1e-9 or metric.at > t[-1] + 1e-9:
            return math.nan
        return float(np.interp(metric.at, t, y))
    if s == "time_average":
        t0, t1 = metric.window
        if t0 < t[0] - 1e-9 or t1 > t[-1] + 1e-9:
            return math.nan
        grid = np.union1d(t[(t > t0) & (t < t1)], [t0, t1])
        return float(_trapezoid(np.interp(grid, t, y), grid) / (t1 - t0))
    sel = t >= metric.t_from
    if not sel.any():
        return math.nan
    if s == "min":
        return float(y[sel].min())
    if s == "max":
        return float(y[sel].max())
    return float(y[-1])        # final


def run_value(metric, run_dir, dim=None):
    """``(value, t_end, unit)`` of the metric on the run (``t_end``: the record's last time); raises CaseError when the record or column is missing."""
    path = os.path.join(run_dir, metric.record)
    if not os.path.exists(path):
        raise CaseError(f"metric {metric.name}: the run has no record {metric.record}")
    family = "probes" if metric.record.startswith("probes") else "record"
    rec = read_csv(path, family, metric.record, dim=dim)
    col = rec.column(metric.column)
    if col is None:
        raise CaseError(f"metric {metric.name}: {metric.record} has no column {metric.column!r}",
                        accepted=[c.name for c in rec.columns])
    return statistic(metric, rec.time, col.values), float(np.nanmax(rec.time)) if len(rec.time) else None, col.unit


_series_cache = {}


def reference_value(metric, t_end):
    """The metric's reference: the number given, or the statistic of the reference series over
    the run's record (t <= ``t_end``)."""
    if metric.ref_value is not None:
        return metric.ref_value
    if metric.ref_file is None:
        return None
    if metric.ref_file not in _series_cache:
        _series_cache[metric.ref_file] = read_reference(metric.ref_file)
    tr, cols = _series_cache[metric.ref_file]
    if metric.ref_column not in cols:
        raise CaseError(f"metric {metric.name}: reference {metric.ref_file} has no column {metric.ref_column!r}",
                        accepted=list(cols))
    return statistic(metric, tr, cols[metric.ref_column], t_end=t_end)


def relative_error(value, ref):
    """``100 (value / ref - 1)`` [%]; NaN where either is missing or the reference is 0."""
    if value is None or ref is None or not (math.isfinite(value) and math.isfinite(ref)) or ref == 0.0:
        return math.nan
    return 100.0 * (value / ref - 1.0)


def orders(h, err):
    """Observed orders of convergence between successive resolutions: ``h`` the spacings (any
    order), ``err`` the errors; returns one value per entry, NaN for the coarsest and where an
    error is missing or zero, ``ln(|e_coarse| / |e_fine|) / ln(h_coarse / h_fine)`` else."""
    h = np.asarray(h, dtype=float)
    e = np.abs(np.asarray(err, dtype=float))
    out = np.full(len(h), np.nan)
    idx = np.argsort(-h, kind="stable")
    for a, b in zip(idx[:-1], idx[1:]):
        if h[a] > h[b] and e[a] > 0 and e[b] > 0 and np.isfinite(e[a]) and np.isfinite(e[b]):
            out[b] = math.log(e[a] / e[b]) / math.log(h[a] / h[b])
    return out
