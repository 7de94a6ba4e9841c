"""``sphflex post plot``: a figure of every record family of a run, and a reference overlay.

One figure per record family (:mod:`sphflex.post.records`): the run's table (particle count and
excluded particles, the time-step range, wall time per simulated second), each gauge kind (one
line per gauge), each probe (tip displacements or forces, one line per point or force) and each
flexible body (energies, det F range, hourglass error). Axes carry the units of the record's
header, titles the case name and the particle spacing.

``reference=FILE`` overlays a reference series (``#`` comments, a header row, the time first) on
the subplots whose columns it matches and compares both as mean +- amplitude [frequency]
(:func:`sphflex.post.periodic.mean_amplitude_frequency`, the convention of REFERENCE_DATA.md
section 1) over the same record: the reference is cut to the run's time span, and both start at
``t_start``. A reference column ``c`` matches the record columns ``c`` or ``c_<k>`` (point k);
in a 2-D run (the x-z plane) a name ending in ``y`` matches the run's ``z`` first, since 2-D
references (Turek & Hron) are drawn in the x-y plane. ``compare={"uy": "uz_0"}`` pairs columns
by hand.
"""
from __future__ import annotations

import os
import re

import numpy as np

from ..errors import CaseError
from ..io.atomic import atomic_path
from .periodic import mean_amplitude_frequency
from .records import Record, read_reference, run_info, run_records

FORMATS = ("png", "svg")
_POINT = re.compile(r"^(?P<base>.+?)_(?P<k>\d+)$")


def _matplotlib():
    try:
        import matplotlib
    except ImportError:
        raise CaseError('plots need matplotlib: pip install "sphflex[plot]"') from None
    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    return Figure, FigureCanvasAgg


def _base(name):
    m = _POINT.match(name)
    return (m.group("base"), m.group("k")) if m else (name, None)


def panels(rec: Record):
    """The subplots of a record: ``[(title, [columns], log_y)]``; constant columns are left out."""
    var = [c for c in rec.columns if c.varies]
    if rec.family == "run":
        by = {c.name: c for c in rec.columns}
        out = [("particles", [by[n] for n in ("particles", "fluid") if n in by], False)]
        exc = [by[n] for n in ("excluded_pos", "excluded_rho") if n in by]
        if exc:
            out.append(("excluded particles", exc, False))
        dts = [by[n] for n in ("dt_min", "dt_max") if n in by]
        if dts:
            out.append(("time step", dts, True))
        if "wall_per_sim_s" in by:
            out.append(("wall time per simulated second", [by["wall_per_sim_s"]], False))
        return [p for p in out if p[1]]
    if rec.family == "structure":
        by = {c.name: c for c in rec.columns}
        groups = [("kinetic and strain energy", ("kinetic", "strain"), False),
                  ("potential and total energy", ("potential", "total"), False),
                  ("det F range", ("min_detF", "max_detF"), False),
                  ("hourglass error", ("max_hgerror", "rms_hgerror"), False),
                  ("closest structure particles", ("min_distance_dp",), False)]
        out = [(t, [by[n] for n in names if n in by], lg) for t, names, lg in groups]
        return [p for p in out if p[1]]
    # gauges and probes: one subplot per quantity (its points or gauges as lines)
    skip = {"step", "part"}
    if rec.family == "probes" and any(_base(c.name)[0] in ("ux", "uy", "uz") for c in rec.columns):
        skip |= {"x", "y", "z"}     # positions: the displacements say the same, relative to t = 0
    groups = {}
    for c in var:
        b = _base(c.name)[0]
        if b not in skip:
            groups.setdefault(b, []).append(c)
    if not groups and rec.columns:   # nothing moves: show the first quantity flat rather than nothing
        c = next((c for c in rec.columns if _base(c.name)[0] not in skip), None)
        if c is not None:
            groups[_base(c.name)[0]] = [c]
    order = list(dict.fromkeys(_base(c.name)[0] for c in rec.columns))     # as the header lists them
    return [(b, groups[b], False) for b in order if b in groups]


def _title(rec: Record):
    if rec.family == "run":
        return "run"
    if rec.family == "gauges":     # Gauges<Kind>_<name>
        kind, _, name = rec.name[len("Gauges"):].partition("_")
        return f"{kind} gauge {name}"
    if rec.family == "probes":
        return "probe " + rec.name.split("/", 1)[1]
    return "flexible body mk " + rec.name[len("structure_mk"):] if rec.name.startswith("structure_mk") else rec.name


def match_reference(records, ref_names, dim, compare=None):
    """Pairs ``(reference column, record, record column)`` to compare."""
    pairs = []
    if compare:
        for rname, cname in compare.items():
            if rname not in ref_names:
                raise CaseError(f"--compare {rname}={cname}: the reference has no column {rname!r}",
                                accepted=ref_names)
            hits = [(r, c) for r in records for c in r.columns if c.name == cname]
            if not hits:
                raise CaseError(f"--compare {rname}={cname}: no record of this run has a column {cname!r}",
                                accepted=sorted({c.name for r in records for c in r.columns if c.varies}))
            pairs += [(rname, r, c) for r, c in hits]
        return pairs
    for rname in ref_names:
        cands = [rname]
        if dim == 2 and rname.endswith("y"):
            cands.insert(0, rname[:-1] + "z")
        for cand in cands:
            hits = [(r, c) for r in records if r.family in ("probes", "gauges", "structure") for c in r.columns
                    if c.varies and (c.name == cand or _base(c.name)[0] == cand)]
            if hits:
                pairs += [(rname, r, c) for r, c in hits]
                break
    return pairs


def periodic_stats(t, y, t_start=0.0):
    """mean, amplitude, frequency of ``y(t)``, or None when it holds fewer than two periods."""
    ok = np.isfinite(y)
    try:
        m, a, f, _ = mean_amplitude_frequency(t[ok], y[ok], t_start)
    except ValueError:
        return None
    return float(m), float(a), float(f)


def _rel(got, ref):
    return 100.0 * (got / ref - 1.0) if ref not in (0.0,) and np.isfinite(ref) else float("nan")


def compare_series(t, y, tr, yr, t_start=0.0):
    """Run and reference statistics over the same record, with the relative errors [%]."""
    t_end = float(np.nanmax(t))
    sel = (tr >= float(np.nanmin(t)) - 1e-9) & (tr <= t_end + 1e-9)
    run = periodic_stats(t, y, t_start)
    ref = periodic_stats(tr[sel], yr[sel], t_start)
    err = None
    if run and ref:
        err = {"mean": _rel(run[0], ref[0]), "amplitude": _rel(run[1], ref[1]), "frequency": _rel(run[2], ref[2])}
    return {"run": run, "reference": ref, "error": err, "window": (t_start, t_end)}


def _fmt_stats(s, unit):
    if s is None:
        return "fewer than two periods"
    m, a, f = s
    if unit == "m" and max(abs(m), abs(a)) < 1.0:
        return f"{m * 1e3:.2f} +- {a * 1e3:.2f} mm [{f:.4f} Hz]"
    return f"{m:.5g} +- {a:.5g} {unit} [{f:.4f} Hz]"


def comparison_text(c):
    head = (f"{c['record']} {c['column']} vs reference {c['reference_column']} "
            f"({c['window'][0]:.4g}-{c['window'][1]:.4g} s)")
    body = f"run {_fmt_stats(c['run'], c['unit'])}; reference {_fmt_stats(c['reference'], c['unit'])}"
    if c["error"]:
        e = c["error"]
        body += (f"; error mean {e['mean']:+.2f} %, amplitude {e['amplitude']:+.2f} %, "
                 f"frequency {e['frequency']:+.2f} %")
    return head + ": " + body


def plot_run(run_dir, out_dir=None, fmt="png", reference=None, compare=None, t_start=0.0, dpi=100, echo=None):
    """Write one figure per record family of ``run_dir``; returns ``{"files": [...], "comparisons": [...]}``.

    ``out_dir`` defaults to ``RUN_DIR/plots``; a figure is named after its record file:
    ``summary.png``, ``GaugesSwl_<name>.png``, ``probe_<name>.png``, ``structure_mk<MK>.png``.
    """
    if fmt not in FORMATS:
        raise CaseError(f"--format {fmt!r}", accepted=FORMATS)
    Figure, Canvas = _matplotlib()
    info = run_info(run_dir)
    records = run_records(run_dir, info.dim)
    if not records:
        raise CaseError(f"{run_dir}: no records to plot (summary.csv, Gauges*.csv, probes/*.csv, structure_mk*.csv)")
    out_dir = out_dir or os.path.join(run_dir, "plots")
    comps, overlay = [], {}
    if reference:
        tr, ref = read_reference(reference)
        pairs = match_reference(records, list(ref), info.dim, compare)
        if not pairs:
            raise CaseError(f"--reference {reference}: none of its columns ({', '.join(ref)}) matches a varying "
                            "column of this run's records; pair them with --compare REF=COLUMN",
                            accepted=sorted({c.name for r in records for c in r.columns if c.varies}))
        for rname, rec, col in pairs:
            c = compare_series(rec.time, col.values, tr, ref[rname], t_start)
            c.update(record=rec.name, column=col.name, reference_column=rname, unit=col.unit)
            comps.append(c)
            overlay.setdefault((rec.name, col.name), (rname, tr, ref[rname]))
    files = []
    for rec in records:
        pans = panels(rec)
        if not pans:
            continue
        fig = Figure(figsize=(8.0, 1.2 + 2.3 * len(pans)), dpi=dpi)
        Canvas(fig)
        axes = fig.subplots(len(pans), 1, sharex=True, squeeze=False)[:, 0]
        notes = []
        for ax, (title, cols, logy) in zip(axes, pans):
            units = sorted({c.unit for c in cols})
            for c in cols:
                ax.plot(rec.time, c.values, lw=1.2, label=c.name)
                if (rec.name, c.name) in overlay:
                    rname, tr, yr = overlay[(rec.name, c.name)]
                    sel = tr <= np.nanmax(rec.time) + 1e-9
                    ax.plot(tr[sel], yr[sel], "k--", lw=1.0, label=f"reference {rname}")
                    comp = next(x for x in comps if x["record"] == rec.name and x["column"] == c.name)
                    notes.append(f"{c.name}: run {_fmt_stats(comp['run'], c.unit)}, reference "
                                 f"{_fmt_stats(comp['reference'], c.unit)}" +
                                 (f"\nerror: mean {comp['error']['mean']:+.2f} %, amplitude "
                                  f"{comp['error']['amplitude']:+.2f} %, frequency {comp['error']['frequency']:+.2f} %"
                                  if comp["error"] else ""))
            if notes:
                ax.set_title("\n".join(notes), fontsize=7, loc="left")
                notes.clear()
            if logy and all(np.nanmin(c.values) > 0 for c in cols if np.isfinite(c.values).any()):
                ax.set_yscale("log")
            ax.set_ylabel(f"{title} [{', '.join(units)}]" if len(units) == 1 else title)
            ax.grid(True, alpha=0.3)
            if len(cols) > 1 or any((rec.name, c.name) in overlay for c in cols):
                ax.legend(fontsize=8, loc="best")
        axes[-1].set_xlabel("time [s]")
        fig.suptitle(f"{info.case}: {_title(rec)} ({info.resolution})")
        fig.tight_layout()
        stem = os.path.basename(rec.path)[:-4]
        path = os.path.join(out_dir, f"{'probe_' if rec.family == 'probes' else ''}{stem}.{fmt}")
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt)
        files.append(path)
        if echo:
            echo(f"wrote {path}")
    for c in comps:
        if echo:
            echo(comparison_text(c))
    return {"files": files, "comparisons": comps}
