"""DualSPHysics ``*_Def.xml`` -> :class:`~sphflex.cases.model.Case` with its particles.

Sections are read in document order (``constantsdef``, ``mkconfig``, ``geometry``, ``initials``,
``motion`` ... then ``execution``), so a ``#`` expression sees the built-in variables once they
exist (``Gravity_x`` after the constants, ``Dp`` and ``PosMin_x`` after ``<definition>``) and
the user variables defined before it.
"""
from __future__ import annotations

import math
import os
import re

import numpy as np

from ..errors import CaseError, Where
from . import motion as motion_mod
from .commands import Drawer
from .gauges import read_gauges
from .lattice import Lattice
from .model import (TYPE_FLOATING, TYPE_FLUID, TYPE_STRUCTURE, Block, Case,
                    Constants, Definition, Domain, FlexStrucBody, ParticleSet)
from .parameters import DOMAIN_FIXED_KEYS, PARAMETER_RANGES, SPECS, defaults
from .probes import read_probes
from .xmlread import INT32_MAX, Reader, parse_file

CASEDEF_CHILDREN = {"constantsdef", "mkconfig", "geometry", "initials", "floatings", "motion",
                    "normals", "properties"}
#: ``<special>`` elements kept in ``Case.special``: gauges and probes are checked here (cases/gauges.py,
#: cases/probes.py) and run; the others are refused by a run when they ask for anything (cases/runnable.py)
SPECIAL_KEPT = {"inout", "initialize", "gauges", "savedt", "damping", "outputparts", "timeout",
                "shifting", "probes"}
SPECIAL_CHILDREN = {"flexstrucs"} | SPECIAL_KEPT


def case_name(path: str) -> str:
    base = os.path.basename(path)
    for suffix in ("_Def.xml", ".xml"):
        if base.endswith(suffix):
            return base[: -len(suffix)]
    return base


def parse_var_overrides(items) -> dict:
    """``["NAME=VALUE", ...]`` from the command line into a dict of floats."""
    out = {}
    for item in items or ():
        if isinstance(item, tuple):
            name, value = item
        else:
            if "=" not in item:
                raise CaseError(f"--var {item!r}: expected NAME=VALUE")
            name, value = item.split("=", 1)
        name = name.strip()
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
            raise CaseError(f"--var {item!r}: {name!r} is not a variable name")
        text = str(value).strip().lower()
        if text in ("true", "false"):
            out[name] = 1.0 if text == "true" else 0.0
            continue
        try:
            out[name] = float(value)
        except ValueError:
            raise CaseError(f"--var {item!r}: {value!r} is not a number") from None
    return out


def load_case(path: str, dp: float | None = None, variables=None) -> Case:
    """Read a case file, draw its particles and resolve every constant and parameter.

    Parameters
    ----------
    path : the ``*_Def.xml`` file
    dp : replaces the resolution of ``<definition dp>`` (GenCase ``-dp:``)
    variables : ``{name: value}`` or ``["name=value"]`` replacing variables of the case
        (GenCase ``-evars:``)
    """
    overrides = parse_var_overrides(variables.items() if isinstance(variables, dict) else variables)
    root, text = parse_file(path)
    r = Reader(path, {})
    if root.tag != "case":
        raise r.error(root, "the root element must be <case>")
    r.check_attrs(root, ("app", "date"))
    sections = {el.tag: el for el in r.children(root, {"casedef", "execution"})}
    casedef = sections.get("casedef")
    if casedef is None:
        raise r.error(root, "missing <casedef>")
    r.check_attrs(casedef, ("requiredversion",))
    parts = {}
    for el in r.children(casedef, CASEDEF_CHILDREN):
        if el.tag in parts:
            raise r.error(el, f"<{el.tag}> is given more than once")
        parts[el.tag] = el
    for tag in ("constantsdef", "mkconfig", "geometry"):
        if tag not in parts:
            raise r.error(casedef, f"missing <{tag}>")

    cst = _read_constants(r, parts["constantsdef"])
    mkconfig = _read_mkconfig(r, parts["mkconfig"])
    geom = parts["geometry"]
    r.check_attrs(geom)
    gparts = {el.tag: el for el in r.children(geom, {"predefinition", "definition", "commands"})}
    for tag in ("definition", "commands"):
        if tag not in gparts:
            raise r.error(geom, f"missing <{tag}>")
    drawer_vars = overrides
    if "predefinition" in gparts:
        pre = gparts["predefinition"]
        r.check_attrs(pre)
        tmp = Drawer(r, None, mkconfig, overrides)
        for el in r.children(pre, {"newvarcte", "newvar", "setvar"}):
            getattr(tmp, "cmd_" + el.tag)(el)
    definition = _read_definition(r, gparts["definition"], dp)
    replaced = _builtin_variables(r, cst, definition)
    lat = _lattice(r, gparts["definition"], definition)
    drawer = Drawer(r, lat, mkconfig, drawer_vars)
    drawer.warnings.extend(replaced)
    canvas = drawer.run_commands(gparts["commands"])
    unknown = sorted(set(overrides) - set(r.variables))
    if unknown:
        raise CaseError(f"--var names variable(s) {unknown} that the case does not define",
                        Where(file=path))

    floatings = _read_floatings(r, parts.get("floatings"))
    motions = motion_mod.read_motion(r, parts.get("motion"), os.path.dirname(os.path.abspath(path)))
    pos, labels = canvas.points()
    if len(labels) == 0:
        why = "".join(f"; {w}" for w in drawer.warnings)
        raise r.error(gparts["commands"], "the case yields no particles" + why)

    execution = sections.get("execution")
    special_el, params_el = None, None
    if execution is not None:
        r.check_attrs(execution)
        ex = {el.tag: el for el in r.children(execution, {"special", "parameters"})}
        special_el, params_el = ex.get("special"), ex.get("parameters")
    flex_el = None
    special = {}
    checked_later = []     # gauges and probes: checked once the particles exist
    if special_el is not None:
        r.check_attrs(special_el)
        for el in r.children(special_el, SPECIAL_CHILDREN):
            if el.tag == "flexstrucs":
                if flex_el is not None:
                    raise r.error(el, "<flexstrucs> is given more than once")
                flex_el = el
            elif el.tag in ("gauges", "probes"):
                special.setdefault(el.tag, [])
                checked_later.append(el)
            else:
                special.setdefault(el.tag, []).append(r.raw_tree(el))
    flexstrucs = _read_flexstrucs(r, flex_el)

    blocks, order = _make_blocks(r, canvas, labels, mkconfig, motions, floatings, flexstrucs, pos,
                                 parts["geometry"])
    pos = pos[order]
    labels = labels[order]
    _check_flexstrucs(r, flex_el, flexstrucs, blocks, mkconfig)
    types = np.empty(len(labels), dtype=np.int8)
    for b in blocks:
        types[b.begin:b.end] = b.type_code
    fluid = types == TYPE_FLUID

    # constants that need the particles
    g = float(np.linalg.norm(cst["gravity"]))
    if cst["hswl_auto"]:
        # floating bodies count as fluid here (GenCase's depth runs through them), other
        # boundaries are lids; no fluid at all: 0 (GenCase warns so)
        wet = fluid | (types == TYPE_FLOATING)
        hswl = (_tallest_fluid_column(pos[wet], pos[~wet], definition.dp, lat.pmin, lat.dim)
                if fluid.any() else 0.0)
    else:
        hswl = cst["hswl"]
    dim = lat.dim
    dpv = definition.dp
    h = _smoothing_length(cst, dim, dpv)
    speedsystem = math.sqrt(g * hswl) if cst["speedsystem_auto"] else cst["speedsystem"]
    if cst["speedsound_auto"]:
        cs0 = max(cst["coefsound"] * speedsystem, 10.0 * math.sqrt(g * hswl))
    else:
        cs0 = cst["speedsound"]
    b = cst["b"] if cst["b"] is not None else cs0 * cs0 * cst["rhop0"] / cst["gamma"]
    massbound = cst["massbound"] if cst["massbound"] is not None else cst["rhop0"] * dpv ** dim
    massfluid = cst["massfluid"] if cst["massfluid"] is not None else cst["rhop0"] * dpv ** dim
    for what, v in (("h", h), ("speedsystem", speedsystem), ("speedsound", cs0), ("b", b),
                    ("massbound", massbound), ("massfluid", massfluid)):
        # each input is finite, but products of extreme ones may not be
        # (a case without fluid and automatic values has speedsystem = speedsound = b = 0)
        if not (math.isfinite(v) and (v > 0 or (v == 0 and what in ("speedsystem", "speedsound", "b")))):
            raise r.error(parts["constantsdef"], f"the derived constant {what} = {v:g} is out of range "
                                                 "(check the values of <constantsdef> and dp)")
    constants = Constants(
        dim=dim, dp=dpv, lattice_bound=cst["lattice_bound"], lattice_fluid=cst["lattice_fluid"],
        gravity=tuple(cst["gravity"]), rhop0=cst["rhop0"], rhopgradient=cst["rhopgradient"],
        hswl=hswl, hswl_auto=cst["hswl_auto"], gamma=cst["gamma"], speedsystem=speedsystem,
        speedsystem_auto=cst["speedsystem_auto"], coefsound=cst["coefsound"],
        speedsound_auto=cst["speedsound_auto"], coefh=cst["coefh"], hdp=cst["hdp"],
        cflnumber=cst["cflnumber"], h=h, cs0=cs0, b=b, massbound=massbound, massfluid=massfluid)

    rho = np.full(len(labels), cst["rhop0"], dtype=np.float64)
    vel = np.zeros((len(labels), 3), dtype=np.float64)
    if fluid.any():
        floating = types == TYPE_FLOATING
        rho[fluid] = _initial_density(constants, lat, pos[fluid], cst["rhopgradient"], pos[~fluid & ~floating],
                                      pos[floating])
    initials = _apply_initials(r, parts.get("initials"), pos, labels, vel, rho, mkconfig, constants, lat)
    mass = np.where(fluid, massfluid, massbound).astype(np.float64)
    particles = ParticleSet(pos=pos, vel=vel, rho=rho, mass=mass, mk=labels.astype(np.int32), type=types,
                            drawn=_drawn_info(canvas, order, types))

    probe_names = {}
    boundary_mkbounds = {b.mkbound for b in blocks if b.mkbound is not None}
    for el in checked_later:
        special[el.tag].append(read_gauges(r, el, dpv, boundary_mkbounds) if el.tag == "gauges"
                               else read_probes(r, el, particles, probe_names))
    params, given, domain_spec, param_lines = _read_parameters(r, params_el)
    domain = _resolve_domain(domain_spec, pos, dim, params)
    normals = r.raw_tree(parts["normals"]) if "normals" in parts else None
    if "properties" in parts:
        special["properties"] = [r.raw_tree(parts["properties"])]
    case = Case(
        name=case_name(path), source=os.path.basename(path), dim=dim, constants=constants,
        definition=definition, mkconfig=mkconfig, parameters=params, parameters_given=tuple(given),
        domain=domain, blocks=tuple(blocks), motion=tuple(motions), flexstrucs=tuple(flexstrucs),
        initials=tuple(initials), floatings=tuple(floatings), special=special, normals=normals,
        variables={k: v for k, v in r.variables.items()}, effects=(), xml=text, particles=particles,
        parameter_lines=param_lines, warnings=tuple(drawer.warnings))
    from .effects import scene_effects

    return _replace(case, effects=tuple(scene_effects(case)))


def _replace(case, **kw):
    import dataclasses

    return dataclasses.replace(case, **kw)


# -- sections ----------------------------------------------------------------------------------
def _grid_cells(pos, dp, origin, plane2d):
    """The lattice points a set of particles stands for in GenCase's grid: a lattice particle its
    own point, a free-drawn (off-lattice) one every lattice point closer than the conflict
    distance to it (the points it holds, as in fills)."""
    from .lattice import FREE_CONFLICT

    rel = (pos - origin) / dp
    ijk = np.floor(rel + 0.5).astype(np.int64)
    free = np.any(np.abs(rel - ijk) > 1e-6, axis=1)
    if not free.any():
        return ijk                  # one particle per lattice point
    from scipy.spatial import cKDTree

    offs = np.array([(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)], dtype=np.int64)
    if plane2d:
        offs = offs[offs[:, 1] == 0]
    cand = (ijk[free][:, None, :] + offs[None, :, :]).reshape(-1, 3)
    # the distance in metres from the lattice point pointmin + k dp: in lattice units, points at
    # exactly 0.75 dp (free_disc-over-box_2d_dp0.008: 3 column tops under the disc's rim) come out
    # at 0.7500000000000036 and are not held, where GenCase holds them
    d, _ = cKDTree(pos[free]).query(origin + cand.astype(np.float64) * dp)
    out = np.concatenate([ijk[~free], cand[d < FREE_CONFLICT * dp]])
    # unique rows through one integer key per point (np.unique(axis=0) is slow on millions)
    low = out.min(axis=0)
    span = out.max(axis=0) - low + 1
    key = ((out[:, 2] - low[2]) * span[1] + (out[:, 1] - low[1])) * span[0] + (out[:, 0] - low[0])
    _, first = np.unique(key, return_index=True)
    return out[first]


def _tallest_fluid_column(pos, bound_pos, dp, origin, dim=3):
    """GenCase's automatic hswl ("Maximum depth"): the tallest unbroken vertical run of fluid.

    In each lattice column (the same x, y) the fluid points form runs of consecutive points; a
    run's depth is its top minus its bottom point, one dp more when the point just above its top
    holds a boundary particle (a lid; a boundary below does not count). The largest run wins.
    Measured (docs/gencase-probes.md, Speed of sound): a column of fluid, a void point, fluid
    counts its longer run only; fluid filled up to an enclosure's top wall, or drawn under a
    boundary box one dp above it, is one dp deeper; a lid one void point higher adds nothing.
    The caller passes floating particles with the fluid (a floating box on, under or inside a
    fluid column lengthens its run; alone it is a run of its own) and fixed and moving ones as
    lids (a moving lid adds one dp, as a fixed one).

    Free-drawn particles stand for the lattice points they hold (:func:`_grid_cells`). Measured:
    the depths of 10 free-drawn fluid discs (radius 2.5 to 6.3 dp) fit a hold radius of
    0.74-0.76 dp and no other rule tried; a free-drawn boundary disc over a fluid box is its lid
    when one of its points is within 0.731 dp of the point over the box's top, not at 0.768 dp."""
    if not len(pos):
        return 0.0
    _, _, bottom, top, _ = _wet_runs(pos, bound_pos, dp, origin, dim == 2)
    return float((top - bottom).max() * dp)


def _cell_key(*arrays):
    """One integer per lattice point, the same for equal points of any of ``arrays`` (N, 3) and
    ordered as (x, y, z): for membership tests and searches on sets of lattice points."""
    low = np.min([a.min(axis=0) for a in arrays if len(a)], axis=0)
    span = np.max([a.max(axis=0) for a in arrays if len(a)], axis=0) - low + 2
    return lambda a: ((a[:, 0] - low[0]) * span[1] + (a[:, 1] - low[1])) * span[2] + (a[:, 2] - low[2])


def _wet_runs(wet_pos, lid_pos, dp, origin, plane2d, extra=()):
    """GenCase's vertical runs of wet points (fluid, floating) in each lattice column, over the
    lattice points the particles stand for (:func:`_grid_cells`): returns the points sorted as
    (x, y, z), the run of each, each run's bottom and top in lattice units along z (the top one
    higher when the point just above it holds a particle of ``lid_pos``, a boundary lid) and the
    :func:`_cell_key` of these points, ``extra`` lattice points (the caller's lookups) covered too."""
    origin = np.asarray(origin, dtype=np.float64)
    s = _grid_cells(wet_pos, dp, origin, plane2d)
    s = s[np.lexsort((s[:, 2], s[:, 1], s[:, 0]))]
    start = np.ones(len(s), dtype=bool)
    start[1:] = (s[1:, 0] != s[:-1, 0]) | (s[1:, 1] != s[:-1, 1]) | (s[1:, 2] != s[:-1, 2] + 1)
    run = np.cumsum(start) - 1
    first = np.flatnonzero(start)
    last = np.append(first[1:], len(s)) - 1
    bottom = s[first, 2].astype(np.float64)
    top = s[last, 2].astype(np.float64)
    lids = _grid_cells(np.asarray(lid_pos, float), dp, origin, plane2d) if len(lid_pos) else np.zeros((0, 3), np.int64)
    key = _cell_key(s, lids, *extra)
    if len(lids):
        top = top + np.isin(key(s[last] + np.array([0, 0, 1])), key(lids))
    return s, run, bottom, top, key


CONSTANT_TAGS = {"lattice", "gravity", "rhop0", "rhopgradient", "hswl", "gamma", "speedsystem",
                 "coefsound", "speedsound", "coefh", "hdp", "cflnumber", "h", "b", "massbound",
                 "massfluid"}


def _read_constants(r: Reader, el):
    r.check_attrs(el)
    c = {}
    seen = {}
    for ch in r.children(el, CONSTANT_TAGS):
        if ch.tag in seen:
            raise r.error(ch, f"<{ch.tag}> is given more than once")
        seen[ch.tag] = ch
    def val(tag, default, auto_default=None):
        ch = seen.get(tag)
        if ch is None:
            return default, auto_default
        if auto_default is None:
            r.check_attrs(ch, ("value",))
            return r.num(ch, "value", required=True), None
        r.check_attrs(ch, ("value", "auto"))
        auto = r.bool_(ch, "auto", auto_default)
        return r.num(ch, "value", 0.0 if auto else None, required=not auto), auto

    lat_el = seen.get("lattice")
    c["lattice_bound"], c["lattice_fluid"] = 1, 1
    if lat_el is not None:
        r.check_attrs(lat_el, ("bound", "fluid"))
        c["lattice_bound"] = r.int_(lat_el, "bound", 1, choices=(1, 2))
        c["lattice_fluid"] = r.int_(lat_el, "fluid", 1, choices=(1, 2))
        if c["lattice_bound"] != 1 or c["lattice_fluid"] != 1:
            raise r.error(lat_el, "only lattice type 1 (one particle per lattice point) is supported", [1])
    g_el = seen.get("gravity")
    c["gravity"] = (0.0, 0.0, -9.81) if g_el is None else r.xyz(g_el)
    c["rhop0"], _ = val("rhop0", 1000.0)
    c["rhopgradient"], _ = val("rhopgradient", 2)
    if c["rhopgradient"] not in (1, 2, 3):
        raise r.error(seen["rhopgradient"], f"rhopgradient = {c['rhopgradient']} is not a valid choice", [1, 2, 3])
    c["rhopgradient"] = int(c["rhopgradient"])
    c["hswl"], c["hswl_auto"] = val("hswl", 0.0, True)
    c["gamma"], _ = val("gamma", 7.0)
    c["speedsystem"], c["speedsystem_auto"] = val("speedsystem", 0.0, True)
    c["coefsound"], _ = val("coefsound", 20.0)
    c["speedsound"], c["speedsound_auto"] = val("speedsound", 0.0, True)
    c["coefh"], _ = val("coefh", None)
    c["hdp"], _ = val("hdp", None)
    if c["coefh"] is None and c["hdp"] is None:
        c["coefh"] = 1.0
    c["cflnumber"], _ = val("cflnumber", 0.2)
    for tag in ("h", "b", "massbound", "massfluid"):
        v, auto = val(tag, None, True)
        c[tag] = None if (auto or auto is None) else v
    for tag in ("rhop0", "gamma", "cflnumber", "coefsound", "coefh", "hdp", "speedsound", "h", "b", "massbound",
                "massfluid"):
        # None (h, b, masses) and an automatic speedsound are resolved later, from positive inputs
        if tag in seen and c[tag] is not None and not c.get(tag + "_auto") and c[tag] <= 0:
            raise r.error(seen[tag], f"<{tag}> must be positive, got {c[tag]:g}")
    for tag in ("hswl", "speedsystem"):
        if not c[tag + "_auto"] and c[tag] < 0:
            raise r.error(seen[tag], f"<{tag}> must not be negative, got {c[tag]:g}")
    r.variables.update({"Gravity_x": c["gravity"][0], "Gravity_y": c["gravity"][1],
                        "Gravity_z": c["gravity"][2], "Rhop0": c["rhop0"], "Gamma": c["gamma"]})
    r.constant_names |= {"Gravity_x", "Gravity_y", "Gravity_z", "Rhop0"}
    return c


def _read_mkconfig(r: Reader, el):
    r.check_attrs(el, ("boundcount", "fluidcount"))
    r.children(el, set())
    # labels are int32: boundcount + fluidcount must stay below 2^31
    bc = r.int_(el, "boundcount", 240, high=2 ** 30)
    fc = r.int_(el, "fluidcount", 10, high=2 ** 30)
    if bc <= 0 or fc <= 0:
        raise r.error(el, "boundcount and fluidcount must be positive")
    return {"boundcount": bc, "fluidcount": fc, "mkfluidfirst": 1, "mkboundfirst": fc + 1}


def _read_definition(r: Reader, el, dp_override):
    r.check_attrs(el, ("dp",))
    kids = {c.tag: c for c in r.children(el, {"pointref", "pointmin", "pointmax"})}
    dp = r.num(el, "dp", required=True)
    if dp_override is not None:
        dp = float(dp_override)
    if not (dp > 0 and math.isfinite(dp)):
        raise r.error(el, f"dp must be a positive number, got {dp}" + (" (from --dp)" if dp_override is not None else ""))
    r.variables["Dp"] = dp
    for tag in ("pointmin", "pointmax"):
        if tag not in kids:
            raise r.error(el, f"missing <{tag}>")
    pref = r.xyz(kids["pointref"]) if "pointref" in kids else (0.0, 0.0, 0.0)
    pmin = r.xyz(kids["pointmin"], required=True)
    pmax = r.xyz(kids["pointmax"], required=True)
    for a in range(3):
        if pmax[a] < pmin[a]:
            raise r.error(kids["pointmax"], f"pointmax.{'xyz'[a]} = {pmax[a]} is below pointmin.{'xyz'[a]} = {pmin[a]}")
    if pmax[0] == pmin[0] or pmax[2] == pmin[2]:
        raise r.error(el, "the domain must have an extent in x and z (2-D cases lie in the x-z plane)")
    for a, ax in enumerate("xyz"):
        r.variables[f"PosMin_{ax}"] = pmin[a]
        r.variables[f"PosMax_{ax}"] = pmax[a]
    return Definition(dp=dp, pointref=pref, pointmin=pmin, pointmax=pmax)


def _smoothing_length(cst, dim, dp):
    """h: ``<h>`` when given, else ``hdp*dp`` (which wins over ``coefh``), else ``coefh*sqrt(dim dp^2)``."""
    if cst["h"] is not None:
        return cst["h"]
    if cst["hdp"] is not None:
        return cst["hdp"] * dp
    return cst["coefh"] * math.sqrt(dim * dp * dp)


def _builtin_variables(r: Reader, cst, d: Definition):
    """The variables GenCase defines once ``<definition>`` is read: ``Dp``, ``PosMin_*``,
    ``PosMax_*`` (set by :func:`_read_definition`), ``H`` (h), ``MassBound``, ``MassFluid``,
    ``Data2D`` (1 in 2-D) and ``Data2DPosy`` (measured: probe newvar_builtin-mass, docs/gencase-probes.md).
    GenCase's replace a ``<predefinition>`` variable of the same name (probe ``newvar_builtin-H``),
    and so do sphflex's; returns a warning for each user variable so replaced."""
    dim = 2 if d.pointmin[1] == d.pointmax[1] else 3
    dp = d.dp
    replaced = []
    for name, value in (
            ("Data2D", 1.0 if dim == 2 else 0.0), ("Data2DPosy", d.pointmin[1] if dim == 2 else 0.0),
            ("H", _smoothing_length(cst, dim, dp)),
            ("MassBound", cst["massbound"] if cst["massbound"] is not None else cst["rhop0"] * dp ** dim),
            ("MassFluid", cst["massfluid"] if cst["massfluid"] is not None else cst["rhop0"] * dp ** dim)):
        if name in r.variables and r.variables[name] != value:
            replaced.append(f"{r.path}: <predefinition>: the variable {name} (= {r.variables[name]}) is replaced by "
                            f"GenCase's own {name} ({value:g}) once <definition> is read, as GenCase does: "
                            "give yours another name")
        r.variables[name] = value
    r.constant_names |= {"Dp", "H", "MassBound", "MassFluid", "Data2D", "Data2DPosy",
                         *(f"Pos{m}_{a}" for m in ("Min", "Max") for a in "xyz")}
    return replaced


#: lattice points of pointmin..pointmax a case may span (drawn points are limited separately, by memory)
MAX_LATTICE = 2_000_000_000_000


def _lattice(r: Reader, el, d: Definition) -> Lattice:
    """The lattice of ``<definition>``, refused before any array exists when it is too large."""
    spans = [(hi - lo) / d.dp for lo, hi in zip(d.pointmin, d.pointmax)]
    count = 1.0
    for a, sp in enumerate(spans):
        if not (math.isfinite(sp) and sp < 1e15):
            raise r.error(el, f"pointmin..pointmax spans {sp:.4g} dp along {'xyz'[a]}: too many lattice points "
                              "(use a coarser dp or a smaller domain)")
        if not (d.pointmin[1] == d.pointmax[1] and a == 1):
            count *= max(math.floor(sp), 1)
    if count > MAX_LATTICE:
        raise r.error(el, f"pointmin..pointmax holds {count:.4g} lattice points at dp = {d.dp:g}: more than "
                          f"{MAX_LATTICE:.0e} (use a coarser dp or a smaller domain)")
    return Lattice(d.pointmin, d.pointmax, d.dp)


def _read_floatings(r: Reader, el):
    if el is None:
        return []
    r.check_attrs(el)
    out = []
    for f in r.children(el, {"floating"}):
        r.check_attrs(f, ("mkbound", "rhopbody", "property"))
        tree = r.raw_tree(f)
        tree["mkbound"] = r.int_(f, "mkbound", required=True)
        out.append(tree)
    return out


def _mk_list(r: Reader, el, name):
    """``"0,2-4"`` -> (0, 2, 3, 4)."""
    raw = r.str_(el, name, required=True)
    out = []
    for part in raw.split(","):
        p = part.strip()
        if not p:
            continue
        m = re.fullmatch(r"(\d+)\s*-\s*(\d+)", p)
        try:
            if m:
                out.extend(range(int(m.group(1)), int(m.group(2)) + 1))
            else:
                out.append(int(r.value(el, p, f"attribute {name!r}")))
        except (ValueError, CaseError):
            raise r.error(el, f"attribute {name!r} = {raw!r} is not a list of mk numbers like '0,2-3'") from None
    if not out:
        raise r.error(el, f"attribute {name!r} is empty")
    return tuple(out)


#: sphflex extension <gradient value=...> of <flexstrucbody>: the order of the deformation gradient
#: (2: exact for quadratic fields, the default; 1: DualSPHysics' first-order corrected kernel gradient)
DEFAULT_GRADIENT = 2

FLEX_VALUES = ("density", "youngmod", "poissratio", "constitmodel", "hgfactor", "damping", "gradient")
#: sphflex extension <bodyshape value=...> of <flexstrucbody> (docs/structures.md, "The drawn body"):
#: "drawn" (default with the second-order gradient): particle volumes integrate the drawn shape and
#: particles drawn inside a clamp belong to it; "particles" (default with gradient 1, as
#: DualSPHysics): every particle is a dp^dim cell of the body
BODYSHAPES = ("drawn", "particles")


def _read_flexstrucs(r: Reader, el):
    if el is None:
        return []
    r.check_attrs(el)
    out = []
    for body in r.children(el, {"flexstrucbody"}):
        r.check_attrs(body, ("mkbound", "mkclamp"))
        vals = {}
        shape = None
        for ch in r.children(body, set(FLEX_VALUES) | {"bodyshape"}):
            if ch.tag in vals or (ch.tag == "bodyshape" and shape is not None):
                raise r.error(ch, f"<{ch.tag}> is given more than once")
            r.check_attrs(ch, ("value",))
            if ch.tag == "bodyshape":
                shape = r.str_(ch, "value", required=True).strip().lower()
                if shape not in BODYSHAPES:
                    raise r.error(ch, f"bodyshape = {shape!r} is not a valid choice", list(BODYSHAPES))
                continue
            vals[ch.tag] = r.num(ch, "value", required=True)
        for req in ("density", "youngmod", "poissratio", "constitmodel"):
            if req not in vals:
                raise r.error(body, f"missing <{req} value=...>")
        cm = vals["constitmodel"]
        if cm not in (1, 2, 3):
            raise r.error(body, f"constitmodel = {cm:g} is not a valid choice (1 plane strain, 2 plane stress, "
                                "3 St Venant-Kirchhoff)", [1, 2, 3])
        if vals["density"] <= 0 or vals["youngmod"] <= 0:
            raise r.error(body, "density and youngmod must be positive")
        if not -1.0 < vals["poissratio"] < 0.5:
            raise r.error(body, f"poissratio = {vals['poissratio']} must lie in (-1, 0.5)")
        hg = vals.get("hgfactor", 0.0)
        if hg < 0:
            raise r.error(body, "hgfactor must not be negative")
        if vals.get("damping", 0.0) < 0:
            raise r.error(body, "damping must not be negative")
        grad = vals.get("gradient", DEFAULT_GRADIENT)
        if grad not in (1, 2):
            raise r.error(body, f"gradient = {grad:g} is not a valid choice (1 first-order corrected kernel "
                                "gradient, as DualSPHysics; 2 second-order)", [1, 2])
        out.append(FlexStrucBody(
            mkbound=r.int_(body, "mkbound", required=True), mkclamp=_mk_list(r, body, "mkclamp"),
            density=vals["density"], youngmod=vals["youngmod"], poissratio=vals["poissratio"],
            constitmodel=int(cm), hgfactor=hg, line=body.sourceline, damping=vals.get("damping", 0.0),
            gradient=int(grad), bodyshape=shape or ("drawn" if grad == 2 else "particles")))
    return out


def _make_blocks(r, canvas, labels, mkconfig, motions, floatings, flexstrucs, pos, geom_el):
    fluid_first, bound_first = mkconfig["mkfluidfirst"], mkconfig["mkboundfirst"]
    moving = {m.ref for m in motions if m.ref >= 0}
    floating = {f["mkbound"] for f in floatings}
    flex = {f.mkbound for f in flexstrucs}
    kinds = []
    for mk in np.unique(labels):
        mk = int(mk)
        if mk < bound_first:
            kinds.append((3, mk, "fluid", None, mk - fluid_first))
            continue
        mkb = mk - bound_first
        if mkb in floating:
            kinds.append((2, mk, "floating", mkb, None))
        elif mkb in moving:
            kinds.append((1, mk, "moving", mkb, None))
        else:
            kinds.append((0, mk, "fixed", mkb, None))
    kinds.sort()
    # GenCase's particle order (its ids): lattice points first, z varying fastest, then y, x
    # slowest (measured on the 1,000 probe cases: every block without free points); free points
    # after them, ordered the same way
    n_lat = len(canvas.labels)
    key_z = np.round(pos[:, 2] / canvas.lat.dp, 6)
    key_y = np.round(pos[:, 1] / canvas.lat.dp, 6)
    key_x = np.round(pos[:, 0] / canvas.lat.dp, 6)
    is_free = np.arange(len(labels)) >= n_lat
    blocks, order, begin = [], [], 0
    for _, mk, kind, mkb, mkf in kinds:
        idx = np.nonzero(labels == mk)[0]
        sub = np.lexsort((key_z[idx], key_y[idx], key_x[idx], is_free[idx]))
        idx = idx[sub]
        order.append(idx)
        blocks.append(Block(mk=mk, kind=kind, begin=begin, count=len(idx), mkbound=mkb, mkfluid=mkf,
                            structure=mkb in flex if mkb is not None else False))
        begin += len(idx)
    for m in motions:
        if m.ref >= 0 and m.ref + bound_first not in {b.mk for b in blocks}:
            raise CaseError(f"<objreal ref=\"{m.ref}\"> moves mkbound {m.ref}, which has no particles",
                            Where(file=r.path, line=m.line, element="objreal"),
                            sorted(b.mkbound for b in blocks if b.mkbound is not None))
    return blocks, np.concatenate(order)


def _drawn_info(canvas, order, types):
    """What the drawing says of the structure particles (:class:`ParticleSet` ``drawn``)."""
    idx = np.nonzero(types == TYPE_STRUCTURE)[0]
    if not len(idx):
        return None
    src = order[idx]                     # index in canvas.points(): lattice points first
    lattice = src < len(canvas.cells)
    under = np.full(len(idx), -1, dtype=np.int32)
    gaps = np.full((len(idx), 6), np.nan)
    u, g = canvas.drawn_info(canvas.cells[src[lattice]])
    under[lattice], gaps[lattice] = u, g
    return {"idx": idx.astype(np.int64), "under": under, "gaps": gaps}


def _check_flexstrucs(r, flex_el, flexstrucs, blocks, mkconfig):
    by_mkb = {b.mkbound: b for b in blocks if b.mkbound is not None}
    used = {}
    for f in flexstrucs:
        where = Where(file=r.path, line=f.line, element="flexstrucbody")
        accepted = sorted(k for k, b in by_mkb.items() if b.kind == "moving")
        b = by_mkb.get(f.mkbound)
        if b is None:
            raise CaseError(f"mkbound={f.mkbound} has no particles", where, accepted or ["(no moving blocks)"])
        if b.kind != "moving":
            raise CaseError(f"mkbound={f.mkbound} is a {b.kind} boundary; a flexible structure must be a "
                            f"moving boundary block (give it an <objreal ref=\"{f.mkbound}\"> with <mvnull>)",
                            where, accepted or ["(no moving blocks)"])
        if f.mkbound in used:
            raise CaseError(f"mkbound={f.mkbound} is already a flexible structure (line {used[f.mkbound]})", where)
        used[f.mkbound] = f.line
        for c in f.mkclamp:
            if c not in by_mkb:
                raise CaseError(f"mkclamp={c} has no particles", where, sorted(by_mkb))
            if c == f.mkbound:
                raise CaseError("a structure cannot clamp itself (mkclamp = mkbound)", where)
            if c in {g.mkbound for g in flexstrucs}:
                raise CaseError(f"mkclamp={c} is itself a flexible structure", where)


def _initial_density(c: Constants, lat: Lattice, pos, mode: int, lid_pos=None, wet_pos=None):
    """Hydrostatic initial density of the fluid (``rhopgradient``).

    1: ``rhop0``; 2: the water column above each particle: in its lattice column, up to the top
    of its unbroken run of fluid points (a void or boundary point ends the run: a fluid layer
    under a falling drop, or under an obstacle, has its own surface; measured on the held-out
    probe cases' densities, docs/gencase-conventions.md), one dp deeper when the point just above that top
    holds a particle of ``lid_pos`` (a boundary: the lid rule of :func:`_tallest_fluid_column`);
    the particles of ``wet_pos`` (floating bodies) continue a run as fluid does, as for hswl;
    free-drawn particles stand for the lattice points they hold (:func:`_grid_cells`), and a
    free-drawn fluid particle keeps ``rhop0``; 3: the depth below the highest fluid particle.
    ``rho = rhop0 (1 + rhop0 g depth / B)^(1/gamma)``, the inverse of Tait's equation.
    """
    gz = -c.gravity[2]
    if mode == 1 or gz <= 0 or c.b <= 0:
        # b = 0: no fluid column is taller than one particle (hswl = 0, as GenCase gives then)
        return np.full(len(pos), c.rhop0)
    if mode == 3:
        top = np.full(len(pos), pos[:, 2].max())
    else:
        # runs over the lattice points the wet particles stand for (a free-drawn particle: the
        # points it holds, as for hswl); each particle takes the run of its own point
        allwet = pos if wet_pos is None or not len(wet_pos) else np.concatenate([pos, np.asarray(wet_pos, float)])
        lids = np.zeros((0, 3)) if lid_pos is None else lid_pos
        own = np.floor((pos - lat.pmin) / lat.dp + 0.5).astype(np.int64)
        s, run, _, topk, key = _wet_runs(allwet, lids, lat.dp, lat.pmin, lat.dim == 2, extra=(own,))
        ks = key(s)                                   # sorted: s is in (x, y, z) order, and so is the key
        at = np.clip(np.searchsorted(ks, key(own)), 0, len(ks) - 1)
        found = ks[at] == key(own)
        top = np.where(found, lat.pmin[2] + topk[run[at]] * lat.dp, pos[:, 2])
        # a free-drawn (off-lattice) fluid particle keeps rhop0 (GenCase: probe cases
        # free_disc-fluid*, their densities)
        rel = (pos - lat.pmin) / lat.dp
        top = np.where(np.any(np.abs(rel - own) > 1e-6, axis=1), pos[:, 2], top)
    depth = np.maximum(top - pos[:, 2], 0.0)
    return c.rhop0 * np.power(1.0 + c.rhop0 * gz * depth / c.b, 1.0 / c.gamma)


INITIAL_TAGS = {"velocity", "densityuniform", "densitygradient", "densitydepth"}


def _apply_initials(r, el, pos, labels, vel, rho, mkconfig, c, lat):
    if el is None:
        return []
    r.check_attrs(el)
    out = []
    for ch in r.children(el, INITIAL_TAGS):
        r.check_attrs(ch, ("mkfluid", "x", "y", "z", "rhop", "active"))
        if not r.bool_(ch, "active", True):
            continue
        mkf = r.int_(ch, "mkfluid", required=True)
        if not 0 <= mkf < mkconfig["fluidcount"]:
            raise r.error(ch, f"mkfluid={mkf} is outside 0..{mkconfig['fluidcount'] - 1}")
        sel = labels == mkf + mkconfig["mkfluidfirst"]
        kids = {k.tag: k for k in r.children(ch, {"onlypos", "direction", "velocity", "velocity2", "velocity3",
                                                  "pos1", "pos2", "posswl"})}
        if "onlypos" in kids:
            op = kids["onlypos"]
            r.check_attrs(op)
            box = {k.tag: k for k in r.children(op, {"posmin", "posmax"})}
            for tag, cmp in (("posmin", np.greater_equal), ("posmax", np.less_equal)):
                if tag in box:
                    r.check_attrs(box[tag], ("x", "y", "z"))
                    for a, ax in enumerate("xyz"):
                        v = r.num(box[tag], ax, None, required=False)
                        if v is not None:
                            sel &= cmp(pos[:, a], v)
        rec = {"tag": ch.tag, "mkfluid": mkf, "count": int(sel.sum()), "line": ch.sourceline}
        if ch.tag == "velocity":
            if "direction" in kids:
                d = np.array(r.xyz(kids["direction"]))
                nd = np.linalg.norm(d)
                if nd == 0:
                    raise r.error(kids["direction"], "direction is zero")
                d = d / nd
                prof = [k for k in ("velocity", "velocity2", "velocity3") if k in kids]
                if len(prof) != 1:
                    raise r.error(ch, "give one of <velocity>, <velocity2>, <velocity3> with <direction>")
                pe = kids[prof[0]]
                z = pos[sel, 2]
                if prof[0] == "velocity":
                    r.check_attrs(pe, ("v",))
                    mag = np.full(z.shape, r.num(pe, "v", required=True))
                elif prof[0] == "velocity2":
                    r.check_attrs(pe, ("v", "v2", "z", "z2"))
                    v1, v2, z1, z2 = (r.num(pe, k, required=True) for k in ("v", "v2", "z", "z2"))
                    if z1 == z2:
                        raise r.error(pe, "z and z2 of a linear velocity profile must differ")
                    mag = v1 + (v2 - v1) * (z - z1) / (z2 - z1)
                else:
                    r.check_attrs(pe, ("v", "v2", "v3", "z", "z2", "z3"))
                    v = [r.num(pe, k, required=True) for k in ("v", "v2", "v3")]
                    zz = [r.num(pe, k, required=True) for k in ("z", "z2", "z3")]
                    if len(set(zz)) != 3:
                        raise r.error(pe, "z, z2 and z3 of a parabolic velocity profile must all differ")
                    coef = np.polyfit(zz, v, 2)
                    mag = np.polyval(coef, z)
                vel[sel] = mag[:, None] * d[None, :]
                rec["profile"] = prof[0]
            else:
                v = np.array([r.num(ch, k, 0.0) for k in "xyz"])
                vel[sel] = v
                rec["velocity"] = tuple(v)
        elif ch.tag == "densityuniform":
            rho[sel] = r.num(ch, "rhop", required=True)
            if not rho[sel].min(initial=1.0) > 0:
                raise r.error(ch, "rhop must be positive")
        elif ch.tag == "densitygradient":
            for t in ("pos1", "pos2"):
                if t not in kids:
                    raise r.error(ch, f"missing <{t}>")
                r.check_attrs(kids[t], ("x", "y", "z", "rhop"))
            p1 = np.array([r.num(kids["pos1"], k, 0.0) for k in "xyz"])
            p2 = np.array([r.num(kids["pos2"], k, 0.0) for k in "xyz"])
            r1, r2 = r.num(kids["pos1"], "rhop", required=True), r.num(kids["pos2"], "rhop", required=True)
            if r1 <= 0 or r2 <= 0:
                raise r.error(ch, "the densities of <pos1> and <pos2> must be positive")
            d = p2 - p1
            if not d @ d > 0:
                raise r.error(ch, "<pos1> and <pos2> coincide: the density gradient has no direction")
            t = ((pos[sel] - p1) @ d) / (d @ d)
            rho[sel] = r1 + np.clip(t, 0, 1) * (r2 - r1)
        elif ch.tag == "densitydepth":
            gz = -c.gravity[2]
            if "posswl" in kids:
                zs = r.num(kids["posswl"], "z", required=True)
            else:
                zs = pos[sel, 2].max() if sel.any() else 0.0
            depth = np.maximum(zs - pos[sel, 2], 0.0)
            rho[sel] = c.rhop0 * np.power(1.0 + c.rhop0 * max(gz, 0) * depth / c.b, 1.0 / c.gamma)
        if not (np.isfinite(vel[sel]).all() and np.isfinite(rho[sel]).all() and rho[sel].min(initial=1.0) > 0):
            raise r.error(ch, "the initial values it gives are out of range (not finite, or a density not positive)")
        out.append(rec)
    return out


def _read_parameters(r: Reader, el):
    params = defaults()
    given = []
    lines = {}
    domain = {"posmin": (("default", 0.0, False),) * 3, "posmax": (("default", 0.0, False),) * 3}
    if el is None:
        return params, given, domain, lines
    r.check_attrs(el)
    for ch in r.children(el, {"parameter", "simulationdomain"}):
        if ch.tag == "simulationdomain":
            r.check_attrs(ch)
            for lim in r.children(ch, {"posmin", "posmax"}):
                r.check_attrs(lim, ("x", "y", "z"))
                domain[lim.tag] = tuple(_domain_spec(r, lim, ax) for ax in "xyz")
            continue
        r.check_attrs(ch, ("key", "value", "active"))
        key = r.str_(ch, "key", required=True)
        if key not in SPECS:
            raise r.error(ch, f"unknown parameter key {key!r}", sorted(SPECS))
        if not r.bool_(ch, "active", True):
            continue
        if key in DOMAIN_FIXED_KEYS:
            # the domain is resolved here, so a limit sphflex would not apply must not pass silently
            raise r.error(ch, f"parameter {key!r} (deprecated in DualSPHysics) is not supported by sphflex: give "
                              "the domain limits in <parameters><simulationdomain><posmin x=... /><posmax ... />"
                              "</simulationdomain> instead, and remove it")
        spec = SPECS[key]
        raw = ch.get("value")
        if raw is None:
            raise r.error(ch, f"parameter {key!r} has no value")
        if spec.type is str:
            v = raw.strip()
        else:
            v = r.value(ch, raw, f"parameter {key!r}")
            if spec.type is int:
                if v != int(v):
                    raise r.error(ch, f"parameter {key!r} must be an integer, got {raw!r}")
                v = int(v)
                if abs(v) > INT32_MAX:
                    raise r.error(ch, f"parameter {key!r} = {v} is out of range")
            if spec.choices is not None and v not in spec.choices:
                raise r.error(ch, f"parameter {key!r} = {v} is not a valid choice", spec.choices)
        if key in given:
            raise r.error(ch, f"parameter {key!r} is given more than once")
        params[key] = v
        given.append(key)
        lines[key] = ch.sourceline
    for key in ("TimeMax", "TimeOut"):
        if params[key] is not None and params[key] <= 0:
            raise CaseError(f"parameter {key} must be positive",
                            Where(file=r.path, line=lines.get(key), element="parameter"))
    # numeric parameters with a physical range; the switches are checked by their choices
    for key, (ok, why) in PARAMETER_RANGES.items():
        if key in given and not ok(params[key]):
            raise CaseError(f"parameter {key} = {params[key]!r} {why}",
                            Where(file=r.path, line=lines.get(key), element="parameter"))
    if params["RhopOutMin"] >= params["RhopOutMax"]:
        key = "RhopOutMin" if "RhopOutMin" in given else "RhopOutMax"
        raise CaseError(f"RhopOutMin = {params['RhopOutMin']:g} must be below RhopOutMax = {params['RhopOutMax']:g}",
                        Where(file=r.path, line=lines.get(key), element="parameter"))
    return params, given, domain, lines


_DOM_RE = re.compile(r"^\s*default\s*(?:([+-])\s*([0-9.eE+-]+)\s*(%)?)?\s*$", re.IGNORECASE)


def _domain_spec(r, el, ax):
    raw = el.get(ax, "default")
    m = _DOM_RE.match(raw)
    if m:
        if m.group(1) is None:
            return ("default", 0.0, False)
        try:
            amount = float(m.group(2))
        except ValueError:
            raise r.error(el, f"{ax}={raw!r}: bad number") from None
        return ("default", amount if m.group(1) == "+" else -amount, bool(m.group(3)))
    return ("value", r.value(el, raw, f"attribute {ax!r} (a number, 'default', 'default + 10%' "
                                     "or 'default - 0.5')"), False)


def _resolve_domain(spec, pos, dim, params):
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    size = hi - lo
    out = {}
    for which, base in (("posmin", lo), ("posmax", hi)):
        vals = []
        for a, s in enumerate(spec[which]):
            if s[0] == "value":
                vals.append(float(s[1]))
                continue
            amount, pct = s[1], s[2]
            if dim == 2 and a == 1:
                vals.append(float(base[a]))
                continue
            vals.append(float(base[a] + (amount * size[a] / 100.0 if pct else amount)))
        out[which] = tuple(vals)
    if params.get("IncZ"):
        out["posmax"] = (out["posmax"][0], out["posmax"][1], out["posmax"][2] + params["IncZ"] * size[2])
    return Domain(out["posmin"], out["posmax"])
