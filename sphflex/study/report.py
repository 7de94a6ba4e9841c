"""A study's table (``study.csv``, ``study.md``) and its error-against-wall-time plot.

One row per run: the grid's parameters, status, dp, particles, steps, wall time (the sum over
the run's legs of its time-stepping loop, from its summary.csv; compilation left out and given
apart),
and per metric its value, its reference, the relative error [%] and the observed order of
convergence against the next coarser run of the same other parameters.
"""
from __future__ import annotations

import json
import math
import os

import numpy as np

from ..errors import CaseError
from ..io.atomic import atomic_path, write_text
from ..post.records import read_csv
from .metrics import orders, reference_value, relative_error, run_value
from .spec import OPTIONS


def read_run_json(run_dir):
    """A run folder's run.json, or None where it is missing or unreadable."""
    try:
        with open(os.path.join(run_dir, "run.json"), encoding="utf-8") as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


def _summary_walls(run_dir):
    path = os.path.join(run_dir, "summary.csv")
    if not os.path.exists(path):
        return None
    try:
        col = read_csv(path, "run", "summary").column("wall_s")
    except CaseError:
        return None
    return None if col is None else col.values


def summary_rows(run_dir):
    """The number of rows of a run's summary.csv (0 without one)."""
    w = _summary_walls(run_dir)
    return 0 if w is None else len(w)


def leg_walls(run_dir, starts=()):
    """The wall time of each leg of a run, from its ``summary.csv``: the ``wall_s`` of a leg's
    last output. A leg starts at the rows in ``starts`` (recorded by the study when it started
    the leg) and wherever the clock drops (a leg's clock starts again at 0). A leg killed after
    its last output loses the time since then, as the run does."""
    w = _summary_walls(run_dir)
    if w is None:
        return []
    starts = set(starts)
    legs, prev = [], None
    for i, x in enumerate(w):
        if not np.isfinite(x):
            continue
        if prev is None or x < prev or i in starts:
            legs.append(float(x))
        else:
            legs[-1] = float(x)
        prev = x
    return legs


def collect(study, out_dir, points, meta):
    """The rows of the table (dicts), in grid order."""
    rows = []
    for p in points:
        run_dir = os.path.join(out_dir, "runs", p.name)
        info = read_run_json(run_dir) or {}
        legs = meta.get("legs", {}).get(p.name, [])
        row = {"run": p.name, **{k: v for k, v in p.params.items()}}
        status = info.get("status")
        if legs and legs[-1]["returncode"] != 0:
            status, row["error"] = "failed", legs[-1]["error"]
        elif status is None:
            status = "not run"
        elif status == "finished" and abs(float(info.get("tmax", -1)) - study.tmax) > 1e-9 * max(1.0, study.tmax):
            status = f"finished to {info.get('tmax')} s"
        elif status not in ("finished",):
            row["error"] = info.get("message") or info.get("reason") or status
        row["status"] = status
        row["dp"] = info.get("dp")
        row["particles"] = info.get("particles")
        row["steps"] = info.get("steps")
        tm = info.get("timings", {})
        walls = leg_walls(run_dir, meta.get("starts", {}).get(p.name, ())) or ([tm["loop_s"]] if tm.get("loop_s") is not None else [])
        if walls and status != "not run":       # every leg's time to its last output, compilation apart
            row["compile_s"] = tm.get("compile_s") or 0.0
            row["wall_s"] = sum(walls) - row["compile_s"]
            row["legs"] = len(walls)
        else:
            row["wall_s"] = row["compile_s"] = row["legs"] = None
        for m in study.metrics:
            val = ref = None
            if status == "finished":
                try:
                    val, t_end, unit = run_value(m, run_dir, dim=info.get("dim"))
                    ref = reference_value(m, t_end)
                except CaseError as exc:
                    row.setdefault("error", str(exc))
            row[m.name] = val
            row[f"{m.name}_ref"] = ref
            row[f"{m.name}_error"] = relative_error(val, ref) if ref is not None else None
        rows.append(row)
    # observed orders: runs that differ in resolution only (dp, or the grid key that sets it)
    others = [k for k in study.grid if k not in ("dp",) and k not in _resolution_keys(study, rows)]
    for m in study.metrics:
        groups = {}
        for i, r in enumerate(rows):
            if r["status"] == "finished" and r.get("dp"):
                groups.setdefault(tuple(repr(r.get(k)) for k in others), []).append(i)
        for idx in groups.values():
            o = orders([rows[i]["dp"] for i in idx], [rows[i][f"{m.name}_error"] for i in idx])
            for i, v in zip(idx, o):
                rows[i][f"{m.name}_order"] = None if math.isnan(v) else float(v)
        for r in rows:
            r.setdefault(f"{m.name}_order", None)
    return rows


def _resolution_keys(study, rows):
    """Grid keys whose value changes dp (e.g. ``across`` for a case that sets dp from it)."""
    keys = []
    for k in study.grid:
        if k in OPTIONS:
            continue
        by = {}
        for r in rows:
            if r.get("dp"):
                by.setdefault(repr(r.get(k)), set()).add(r["dp"])
        if len(by) > 1 and all(len(v) == 1 for v in by.values()) and len({next(iter(v)) for v in by.values()}) == len(by):
            keys.append(k)
    return keys


def columns(study):
    cols = ["run"] + list(study.grid) + ["status", "dp", "particles", "steps", "wall_s", "compile_s", "legs"]
    for m in study.metrics:
        cols += [m.name, f"{m.name}_ref", f"{m.name}_error", f"{m.name}_order"]
    return cols + ["error"]


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.9g}"
    return str(v).replace(";", ",").replace("\n", " ")


def _md(v, kind=None):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if kind == "pct":
        return f"{v:+.2f} %"
    if kind == "order":
        return f"{v:.2f}"
    if kind == "int":
        return f"{int(v):,d}"
    if kind == "s":
        return f"{v:.1f}"
    if isinstance(v, float):
        return f"{v:.5g}"
    return str(v).replace("|", "\\|")


def write_report(study, out_dir, points, meta, echo=None):
    say = echo or (lambda text: None)
    rows = collect(study, out_dir, points, meta)
    cols = columns(study)
    header = []
    for c in cols:
        header.append({"wall_s": "wall_s [s]", "compile_s": "compile_s [s]", "dp": "dp [m]"}.get(c, c)
                      if not c.endswith("_error") else f"{c} [%]")
    write_text(os.path.join(out_dir, "study.csv"),
               ";".join(header) + "\n" + "".join(";".join(_cell(r.get(c)) for c in cols) + "\n" for r in rows))
    md = [f"# Study {study.name}", "",
          f"Case `{study.case_given or os.path.basename(study.case)}` (as the study file names it)"
          + (" with the study's edits" if study.constants or study.probes or study.flexstruc else "") + f", tmax {study.tmax:g} s, "
          f"{study.threads} thread(s) per run. Wall time: the runs' time-stepping loops, set-up and compilation apart. "
          "Error: 100 (value / reference - 1); order: ln(|e_coarse| / |e_fine|) / ln(dp_coarse / dp_fine) "
          "against the next coarser run.", ""]
    # a reference that is the same for every run goes in a line under the table, not a column
    common = {}
    for m in study.metrics:
        refs = {_md(r.get(f"{m.name}_ref")) for r in rows if r.get(f"{m.name}_ref") is not None}
        if len(refs) == 1:
            common[m.name] = refs.pop()
    head = list(study.grid) + ["status", "particles", "steps", "wall [s]"]
    for m in study.metrics:
        head += [f"{m.name}"] + ([] if m.name in common else [f"{m.name} ref"]) + [f"{m.name} error",
                                                                                  f"{m.name} order"]
    md.append("| " + " | ".join(head) + " |")
    md.append("|" + "---|" * len(head))
    for r in rows:
        cells = [_md(r.get(k)) for k in study.grid] + [_md(r["status"]), _md(r.get("particles"), "int"),
                                                        _md(r.get("steps"), "int"), _md(r.get("wall_s"), "s")]
        for m in study.metrics:
            cells += [_md(r.get(m.name))] + ([] if m.name in common else [_md(r.get(f"{m.name}_ref"))])
            cells += [_md(r.get(f"{m.name}_error"), "pct"), _md(r.get(f"{m.name}_order"), "order")]
        md.append("| " + " | ".join(cells) + " |")
    if common:
        md += ["", "References: " + ", ".join(f"{k} {v}" for k, v in common.items()) + "."]
    failed = [r for r in rows if r.get("error")]
    if failed:
        md += ["", "Runs that did not give every metric:", ""]
        md += [f"- `{r['run']}` ({r['status']}): {r['error']}" for r in failed]
    plot = _plot(study, rows, os.path.join(out_dir, "study_error.png"))
    if plot:
        md += ["", "![error against wall time](study_error.png)"]
    write_text(os.path.join(out_dir, "study.md"), "\n".join(md) + "\n")
    say("\n".join(md[4:4 + 2 + len(rows)]))
    say(f"wrote {os.path.join(out_dir, 'study.csv')}, study.md" + (", study_error.png" if plot else ""))
    return {"rows": rows, "columns": cols, "csv": os.path.join(out_dir, "study.csv"),
            "md": os.path.join(out_dir, "study.md"), "plot": plot}


def _plot(study, rows, path):
    """|error| against wall time, log-log, one line per metric; None without matplotlib or data."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return None
    fig = Figure(figsize=(6.4, 4.4), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(111)
    drawn = 0
    for m in study.metrics:
        pts = [(r["wall_s"], abs(r[f"{m.name}_error"])) for r in rows
               if r.get("wall_s") and r.get(f"{m.name}_error") is not None
               and math.isfinite(r[f"{m.name}_error"]) and r[f"{m.name}_error"] != 0]
        if not pts:
            continue
        pts.sort()
        x, y = np.array(pts).T
        ax.plot(x, y, "o-", label=m.name)
        drawn += 1
    if not drawn:
        return None
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("|error| [%]")
    ax.set_title(f"study {study.name}: error against cost")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    return path
