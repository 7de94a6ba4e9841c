"""What a sphflex run refuses in a loaded case, and what it accepts without acting on it.

A case can be valid DualSPHysics input (it loads, ``sphflex gencase`` writes its particles) and
still ask for something sphflex does not simulate: floating bodies, inlet/outlet zones,
shifting, periodic boundaries, mDBC, damping zones ... These rules say so *before* a run,
from the :class:`~sphflex.cases.model.Case` alone (a case read back from a particle file
included), so that ``sphflex check`` and ``sphflex run`` give the same one-line message::

    case.xml:121: <inout>: cannot run this case: inlet/outlet zones are not supported yet ...

:func:`run_problems` lists them all, :func:`check_runnable` raises the first one (what the run
does), :func:`run_notes` lists what is accepted but has no effect in sphflex (printed by
``sphflex check``, never silent).
"""
from __future__ import annotations

from ..errors import CaseError, Where
from .parameters import HANDLING, PERIODIC_KEYS, SPECS

PREFIX = "cannot run this case: "

#: effects of :func:`~sphflex.cases.effects.scene_effects` the solver has no operator for
UNSUPPORTED_EFFECTS = {
    "floating": "floating bodies are not supported",
    "periodic": "periodic boundaries are not supported",
}

#: ``<special>`` elements sphflex reads but does not act on: a non-empty, active one is refused
SPECIAL_UNSUPPORTED = {
    "damping": "damping zones are not supported by sphflex; remove <damping> (or set active=\"false\")",
    "outputparts": "output particle filters are not supported: sphflex writes every particle; remove "
                   "<outputparts>",
    "timeout": "a variable output interval is not supported: sphflex writes every TimeOut; remove <timeout> "
               "and set the TimeOut parameter",
    "initialize": "<special><initialize> is not supported; give initial velocities in <casedef><initials> "
                  "and remove it",
    "shifting": "particle shifting (and its zones) is not supported; remove <special><shifting>",
    "savedt": "the options of <savedt> are not supported: sphflex writes the dt range of every output "
              "interval in summary.csv; leave <savedt/> empty or remove it",
}


def _truthy(v) -> bool:
    if isinstance(v, str):
        return v.strip().lower() in ("true", "1", "yes")
    return bool(v)


def _active(tree) -> bool:
    return _truthy(tree["attrs"].get("active", True))


def _changed(key, value) -> bool:
    """A parameter given with another value than its default (``DtFixedFile``: any file name)."""
    if key == "DtFixedFile":
        return str(value).strip().upper() not in ("NONE", "")
    return value != SPECS[key].default


def _param_where(case, key):
    return Where(file=case.source, line=case.parameter_lines.get(key), element="parameter")


def run_problems(case) -> list:
    """Every reason a run would refuse ``case``, as :class:`CaseError` s in document order of
    importance (the first is what ``sphflex run`` reports)."""
    eff = {e["name"]: e for e in case.effects}
    p = case.parameters
    out = []

    def add(why, where):
        out.append(CaseError(PREFIX + why, where))

    for name, why in UNSUPPORTED_EFFECTS.items():
        if name not in eff:
            continue
        where = Where(file=case.source, element="case")
        if name == "floating" and case.floatings:
            where = Where(file=case.source, line=case.floatings[0].get("line"), element="floating")
        elif name == "inout" and case.special.get("inout"):
            where = Where(file=case.source, line=case.special["inout"][0]["line"], element="inout")
        elif name == "shifting":
            where = _param_where(case, "Shifting")
        elif name == "periodic":
            where = _param_where(case, next(k for k in PERIODIC_KEYS if k in case.parameters_given))
        add(f"{why} (the case asks for '{name}')", where)
    if "shifting" in eff and p["Shifting"] == 4:
        add("Shifting = 4 (DualSPHysics' advanced shifting, with ShiftAdvCoef) is not supported; use 3 (full "
            "shifting, Lind et al. 2012) with ShiftTFS for the free surface", _param_where(case, "Shifting"))
    if "inout" in eff:
        from .inout import read_inout

        try:
            read_inout(case)
        except CaseError as exc:
            out.append(CaseError(PREFIX + exc.message, exc.where, exc.accepted))
    nested = [m for m in case.motion if m.parent is not None or m.ref < 0]
    if nested:
        add("hierarchical motion (<obj> groups inside <motion>) is not supported; give each <objreal> its own "
            "motion", Where(file=case.source, line=nested[0].line, element="obj"))
    if "boundary" in eff and eff["boundary"]["method"] != "dbc":
        add("only the dynamic boundary condition (Boundary=1, DBC) is implemented; mDBC (Boundary=2) is not",
            _param_where(case, "Boundary"))
    for key, (status, why) in HANDLING.items():
        if status == "refused_changed" and key in case.parameters_given and _changed(key, p[key]):
            add(f"parameter {key} = {p[key]!r}: {why} (remove it)", _param_where(case, key))
    for tag, why in SPECIAL_UNSUPPORTED.items():
        for tree in case.special.get(tag, []):
            if _active(tree) and tree["children"]:
                add(why, Where(file=case.source, line=tree["line"], element=tag))
    return out


def check_runnable(case) -> None:
    """Raise the first of :func:`run_problems` (what ``sphflex run`` refuses), if any."""
    problems = run_problems(case)
    if problems:
        raise problems[0]


def run_notes(case) -> list:
    """What the case gives that sphflex accepts without acting on it, one line each, with why."""
    notes = []
    for tree in case.special.get("savedt", []):
        if _active(tree) and not tree["children"]:
            notes.append(f"line {tree['line']}: <savedt/>: no DtInfo file; summary.csv holds the dt range of every "
                         "output interval")
    for top in case.special.get("gauges", []):
        for g in [top] + top["children"]:
            for ch in g["children"]:
                if ch["tag"] == "savevtkpart" and _truthy(ch["attrs"].get("value", False)):
                    notes.append(f"line {ch['line']}: <savevtkpart>: gauges write no VTK files of their points "
                                 "(their CSV files are written)")
    if case.special.get("inout"):
        from .inout import read_inout

        try:
            io = read_inout(case)
        except CaseError:
            io = None          # reported by run_problems
        if io is not None:
            notes += io.notes
            if io.extrapolatemode != 3:
                notes.append(f"line {io.line}: <extrapolatemode> {io.extrapolatemode}: sphflex extrapolates in "
                             "float64 always (the modes choose GPU float precisions in DualSPHysics)")
    if case.normals is not None:
        notes.append(f"line {case.normals.get('line')}: <normals>: boundary normals are used by mDBC only, "
                     "which sphflex does not run")
    if "properties" in case.special:
        notes.append(f"line {case.special['properties'][0]['line']}: <properties>: material properties act on "
                     "floating bodies (DEM, Chrono) only, which sphflex does not run")
    for key in case.parameters_given:
        status, why = HANDLING[key]
        if status == "harmless" and _changed(key, case.parameters[key]):
            notes.append(f"parameter {key} = {case.parameters[key]!r}: {why}")
    return notes
