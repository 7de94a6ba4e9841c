"""``sphflex gencase`` and ``sphflex check`` as plain functions (the CLI is a thin layer on top).

``sphflex check`` answers "would ``sphflex run`` take this case?": it prints the resolved case
and, when the run would refuse it (:mod:`sphflex.cases.runnable`), ends with the same one-line
error as the run, so the command exits 2.
"""
from __future__ import annotations

import json
import os

import numpy as np

from .cases import load_case
from .cases.model import TYPE_FLUID, TYPE_NAMES
from .cases.runnable import run_notes, run_problems
from .io.hdf5 import particle_arrays, write_particles
from .io.vtk import write_vtp


def generate(path, outdir, dp=None, variables=None, vtk=True):
    """Generate the particles of a case and write ``<Case>.h5`` (+ VTK files) into ``outdir``.

    Nothing is written unless the whole case is valid. Returns ``(case, [files written])``.
    """
    case = load_case(path, dp=dp, variables=variables)
    files = write_generated(case, outdir, vtk=vtk)
    return case, files


def write_generated(case, outdir, vtk=True):
    ps = case.particles
    os.makedirs(outdir, exist_ok=True)
    files = []
    h5 = os.path.join(outdir, f"{case.name}.h5")
    write_particles(h5, case, particle_arrays(ps))
    files.append(h5)
    if vtk:
        fields = {"vel": ps.vel, "rho": ps.rho, "mass": ps.mass, "mk": ps.mk, "type": ps.type}
        fluid = ps.type == TYPE_FLUID
        for suffix, sel in (("All", slice(None)), ("Fluid", fluid), ("Bound", ~fluid)):
            f = os.path.join(outdir, f"{case.name}_{suffix}.vtp")
            write_vtp(f, ps.pos[sel], {k: v[sel] for k, v in fields.items()})
            files.append(f)
    return files


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.10g}"
    if isinstance(v, (tuple, list)):
        return "(" + ", ".join(_fmt(x) for x in v) + ")"
    return str(v)


def summary_table(case) -> str:
    """The table ``gencase`` prints: blocks, then the constants that matter for a run."""
    c = case.constants
    rows = [f"Case {case.name}: {'2-D' if c.dim == 2 else '3-D'}, {case.np} particles",
            "",
            f"  {'mk':>5} {'type':<10} {'mkbound/fluid':>13} {'count':>10} {'begin':>10}",
            f"  {'-' * 5} {'-' * 10} {'-' * 13} {'-' * 10} {'-' * 10}"]
    for b in case.blocks:
        kind = "structure" if b.structure else b.kind
        sub = f"fluid {b.mkfluid}" if b.kind == "fluid" else f"bound {b.mkbound}"
        rows.append(f"  {b.mk:>5} {kind:<10} {sub:>13} {b.count:>10} {b.begin:>10}")
    d = case.domain
    rows += ["",
             f"  dp          {c.dp:.10g} m",
             f"  h           {c.h:.10g} m",
             f"  speedsound  {c.cs0:.10g} m/s",
             f"  b           {c.b:.10g} Pa",
             f"  gamma       {c.gamma:.10g}",
             f"  rhop0       {c.rhop0:.10g} kg/m^3",
             f"  massfluid   {c.massfluid:.10g} kg",
             f"  massbound   {c.massbound:.10g} kg",
             f"  gravity     {_fmt(c.gravity)} m/s^2",
             f"  domain      {_fmt(d.posmin)} .. {_fmt(d.posmax)} m"]
    return "\n".join(rows)


def check_report(case) -> dict:
    """The resolved case as one JSON-able dict (``sphflex check --json``)."""
    d = case.to_dict()
    return {
        "case": case.name,
        "dim": case.dim,
        "np": case.np,
        "constants": d["constants"],
        "definition": d["definition"],
        "mkconfig": d["mkconfig"],
        "parameters": {k: {"value": v, "given": k in case.parameters_given} for k, v in case.parameters.items()},
        "domain": d["domain"],
        "blocks": [{**b, "type": "structure" if b["structure"] else b["kind"]} for b in d["blocks"]],
        "bodies": bodies(case),
        "motion": d["motion"] and [{k: v for k, v in m.items() if k != "segments"} |
                                   {"segments": [{"kind": s["kind"], "id": s["id"], "duration": s["duration"]}
                                                 for s in m["segments"]]} for m in d["motion"]],
        "flexstrucs": d["flexstrucs"],
        "initials": d["initials"],
        "special": sorted(case.special),
        "variables": d["variables"],
        "effects": d["effects"],
        "warnings": list(case.warnings),
        "accepted_without_effect": run_notes(case),
        "cannot_run": [str(e) for e in run_problems(case)],
        "operators": _operators(case),
    }


def _operators(case) -> list:
    """The scene plan ``sphflex run`` would execute (empty when the case cannot run)."""
    from .errors import SphflexError
    from .solver.scene import Scene

    if run_problems(case):
        return []
    try:
        return Scene.from_case(case).to_list()
    except SphflexError:
        return []


def bodies(case) -> dict:
    first = case.mkconfig["mkboundfirst"]
    out = {"fluid": [], "fixed": [], "moving": [], "floating": [], "structure": []}
    clamps = {}
    for f in case.flexstrucs:
        clamps[f.mkbound] = [c + first for c in f.mkclamp]
    for b in case.blocks:
        if b.structure:
            f = next(x for x in case.flexstrucs if x.mkbound == b.mkbound)
            out["structure"].append({"mk": b.mk, "count": b.count, "clamp_mk": clamps[b.mkbound],
                                     "density": f.density, "youngmod": f.youngmod, "poissratio": f.poissratio,
                                     "constitmodel": f.constitmodel, "hgfactor": f.hgfactor})
        else:
            out[b.kind].append({"mk": b.mk, "count": b.count})
    return out


def report_text(case) -> str:
    """The resolved case as text (what ``sphflex check`` prints), including what a run refuses."""
    rep = check_report(case)
    lines = [summary_table(case), "", "Constants (resolved):"]
    for k, v in rep["constants"].items():
        lines.append(f"  {k:<18} {_fmt(v)}")
    lines += ["", "Parameters (* = given in the case, others are DualSPHysics defaults):"]
    for k, v in rep["parameters"].items():
        lines.append(f"  {'*' if v['given'] else ' '} {k:<18} {_fmt(v['value'])}")
    lines += ["", "Bodies:"]
    for kind, items in rep["bodies"].items():
        for it in items:
            extra = ""
            if kind == "structure":
                extra = (f" clamped to mk {it['clamp_mk']}, E={it['youngmod']:g} Pa, nu={it['poissratio']:g}, "
                         f"rho={it['density']:g}, model {it['constitmodel']}, hgfactor {it['hgfactor']:g}")
            lines.append(f"  {kind:<9} mk {it['mk']:>4}: {it['count']} particles{extra}")
            if kind == "structure":
                from .solver.structure import describe_layout

                first = case.mkconfig["mkboundfirst"]
                fx = next(f for f in case.flexstrucs if f.mkbound + first == it["mk"])
                lines.append(f"                  {describe_layout(case, fx)}")
    if case.motion:
        lines += ["", "Motion:"]
        for m in case.motion:
            segs = ", ".join(f"{s.kind}#{s.id}" for s in m.segments)
            who = f"mkbound {m.ref}" if m.ref >= 0 else f"group {-m.ref}"
            lines.append(f"  {who}: start {m.start:g} s, finish {m.finish if m.finish is not None else '-'}: {segs}")
    lines += ["", "Effects the scene needs:"]
    for e in rep["effects"]:
        detail = ", ".join(f"{k}={_fmt(v)}" for k, v in e.items() if k != "name")
        lines.append(f"  {e['name']:<20} {detail}")
    if rep["special"]:
        lines += ["", "Other sections kept: " + ", ".join(rep["special"])]
    if rep["accepted_without_effect"]:
        lines += ["", "Accepted, without effect in sphflex:"] + [f"  {n}" for n in rep["accepted_without_effect"]]
    if rep["cannot_run"]:
        lines += ["", "sphflex run would refuse this case:"] + [f"  {m}" for m in rep["cannot_run"]]
    return "\n".join(lines)


def report_json(case) -> str:
    """The resolved case as one JSON object (what ``sphflex check --json`` prints)."""
    return json.dumps(check_report(case), indent=1, default=lambda o: o.tolist() if isinstance(o, np.ndarray) else str(o))


def type_name(code: int) -> str:
    return TYPE_NAMES[int(code)]
