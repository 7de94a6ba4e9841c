"""Inlet/outlet zones of a case (DualSPHysics' ``<special><inout>``, after Tafuni et al., CMAME 2018).

:func:`read_inout` turns the raw ``<inout>`` tree of a loaded case into :class:`Zone` s: where
each zone lies (its interface plane, inward normal, depth and the transverse lattice of its
columns), what it imposes (velocity, density, free-surface height) and how it treats particles.
Every option of DualSPHysics' format that sphflex simulates is read with DualSPHysics' meaning
and default; the others are refused with the file, the line, the element and the accepted
values. The solver side is :mod:`sphflex.solver.openbc`.

Geometry. A zone is a slab ``layers * dp`` deep behind an *interface* plane, with the inward
unit normal ``n`` (the ``direction`` in which fluid enters the domain):

* ``<particles mkfluid=.. direction=..>``: the particles of that fluid mk are the zone's first
  layer; the interface lies ``dp/2`` ahead of them (``+n``), so the zone continues the fluid
  lattice without a gap; the other ``layers - 1`` layers are made behind them at the start;
* ``<line>`` (2-D) / ``<box>`` (3-D, one side of zero size): the interface is the line (the
  rectangle) itself; all ``layers`` layers are made at the start, lattice points ``dp/2, 3dp/2,
  ...`` along it and behind it.

Each lattice point of the first layer starts a *column* (along ``-n``): new particles are made
at the back of a column when a gap of ``dp`` opens there (``refilling``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import CaseError, Where

DIRECTIONS = {"left": (-1, 0, 0), "right": (1, 0, 0), "front": (0, -1, 0), "back": (0, 1, 0),
              "bottom": (0, 0, -1), "top": (0, 0, 1)}
REFILLING = {0: "simple full", 1: "simple below zsurf", 2: "advanced (reverse flows)"}
TREATMENT = {0: "no changes", 1: "convert fluid", 2: "remove fluid"}
VELOCITY = {0: "fixed", 1: "variable in time", 2: "extrapolated"}
RHOP = {0: "fixed rhop0", 1: "hydrostatic", 2: "extrapolated"}
ZSURF = {0: "fixed", 1: "variable in time"}
EXTRAPOLATE = {1: "fast-single", 2: "single", 3: "double"}
#: elements of <inout> that are accepted without acting on sphflex's zones (why)
INOUT_NOTED = {
    "memoryresize": "sphflex grows its particle arrays by half as needed",
    "useboxlimit": "sphflex tests every zone's exact slab",
    "refillingrate": "sphflex refills every step",
}


@dataclass
class Zone:
    """One inlet/outlet zone (see the module text for its geometry)."""

    index: int
    line: int
    mk: int                          # the mk its particles get (and keep when they become fluid)
    normal: np.ndarray               # inward unit normal (the direction fluid enters with)
    origin: np.ndarray               # a point of the interface plane
    layers: int
    depth: float                     # layers * dp
    seeds: np.ndarray                # (nseed, 3): first-layer lattice points (column starts)
    from_mk: bool                    # its first layer are case particles of ``mk``
    refilling: int = 1
    treatment: int = 0
    vel_mode: int = 0
    #: velocity of modes 0 and 1: rows (time, v, v2, v3, z, z2, z3); ``profile`` 1 uniform, 2 linear
    #: in z, 3 parabolic in z (through the three points)
    vel_table: np.ndarray = field(default_factory=lambda: np.zeros((1, 7)))
    profile: int = 1
    rhop_mode: int = 0
    zsurf_mode: int = 0
    zsurf_table: np.ndarray = field(default_factory=lambda: np.zeros((1, 2)))   # rows (time, zsurf)
    zsurf_remove: bool = False
    has_zsurf: bool = False

    def velocity(self, t: float, z):
        """Imposed normal velocity at time ``t`` and heights ``z`` (modes 0 and 1)."""
        tab = self.vel_table
        if len(tab) == 1 or t <= tab[0, 0]:
            row = tab[0]
        elif t >= tab[-1, 0]:
            row = tab[-1]
        else:
            k = int(np.searchsorted(tab[:, 0], t, side="right")) - 1
            a = (t - tab[k, 0]) / (tab[k + 1, 0] - tab[k, 0])
            row = tab[k] * (1.0 - a) + tab[k + 1] * a
        v1, v2, v3, z1, z2, z3 = row[1:]
        z = np.asarray(z, dtype=np.float64)
        if self.profile == 1:
            return np.full(z.shape, v1)
        if self.profile == 2:
            return v1 + (v2 - v1) * (z - z1) / (z2 - z1)
        # Lagrange parabola through (z1, v1), (z2, v2), (z3, v3)
        return (v1 * (z - z2) * (z - z3) / ((z1 - z2) * (z1 - z3))
                + v2 * (z - z1) * (z - z3) / ((z2 - z1) * (z2 - z3))
                + v3 * (z - z1) * (z - z2) / ((z3 - z1) * (z3 - z2)))

    def zsurf(self, t: float) -> float:
        tab = self.zsurf_table
        return float(np.interp(t, tab[:, 0], tab[:, 1]))

    def describe(self) -> str:
        n = ", ".join(f"{x:g}" for x in self.normal)
        v = VELOCITY[self.vel_mode] + ("" if self.vel_mode == 2 else
                                       " " + {1: "uniform", 2: "linear", 3: "parabolic"}[self.profile])
        return (f"zone {self.index} (mk {self.mk}, direction ({n}), {self.layers} layers, {len(self.seeds)} "
                f"columns): velocity {v}, rhop {RHOP[self.rhop_mode]}, refilling {self.refilling}, "
                f"input {TREATMENT[self.treatment]}")


@dataclass
class InOut:
    zones: list
    determlimit: float = 1e3
    extrapolatemode: int = 1
    line: int = 0
    notes: list = field(default_factory=list)

    @property
    def extrapolates(self) -> bool:
        return any(z.vel_mode == 2 or z.rhop_mode == 2 for z in self.zones)


def _truthy(v) -> bool:
    if isinstance(v, str):
        return v.strip().lower() in ("true", "1", "yes")
    return bool(v)


class _Reader:
    def __init__(self, case):
        self.case = case

    def err(self, node, msg, accepted=None):
        return CaseError(msg, Where(file=self.case.source, line=node.get("line"), element=node["tag"]), accepted)

    def kids(self, node, allowed):
        out = {}
        for c in node["children"]:
            if c["attrs"].get("active", True) in (False, "false", "0", 0.0):
                continue
            if c["tag"] not in allowed:
                raise self.err(c, f"<{c['tag']}> is not an element of <{node['tag']}> that sphflex reads",
                               sorted(allowed))
            out.setdefault(c["tag"], []).append(c)
        return out

    def num(self, node, key, default=None, kind=float):
        v = node["attrs"].get(key, default)
        if v is None:
            raise self.err(node, f"attribute {key!r} is missing")
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise self.err(node, f"attribute {key!r} = {v!r} is not a number") from None
        if kind is int:
            if x != int(x):
                raise self.err(node, f"attribute {key!r} = {v!r} is not a whole number")
            return int(x)
        return x

    def choice(self, node, key, table, default):
        v = self.num(node, key, default, int) if node is not None else default
        if v not in table:
            raise self.err(node, f"{key}={v} is not an option sphflex runs",
                           [f"{k} ({w})" for k, w in table.items()])
        return v

    def vec(self, node, dim):
        x = self.num(node, "x", 0.0)
        y = self.num(node, "y", 0.0) if dim == 3 else 0.0
        z = self.num(node, "z", 0.0)
        return np.array([x, y, z])


def read_inout(case) -> InOut | None:
    """The zones of ``case``'s ``<inout>`` (None without one, or when it is inactive)."""
    trees = [t for t in case.special.get("inout", []) if _truthy(t["attrs"].get("active", True))]
    if not trees:
        return None
    r = _Reader(case)
    top = trees[0]
    if len(trees) > 1:
        raise r.err(trees[1], "<inout> is given more than once; give every <inoutzone> in one <inout>")
    allowed = {"inoutzone", "determlimit", "extrapolatemode", *INOUT_NOTED}
    kids = r.kids(top, allowed)
    io = InOut(zones=[], line=top["line"])
    if "determlimit" in kids:
        io.determlimit = r.num(kids["determlimit"][0], "value")
    if "extrapolatemode" in kids:
        io.extrapolatemode = r.choice(kids["extrapolatemode"][0], "value", EXTRAPOLATE, 1)
    for tag, why in INOUT_NOTED.items():
        if tag in kids:
            io.notes.append(f"line {kids[tag][0]['line']}: <{tag}>: accepted, no effect ({why})")
    for node in kids.get("inoutzone", []):
        io.zones.append(_read_zone(r, case, node, len(io.zones)))
    if not io.zones:
        raise r.err(top, "<inout> has no <inoutzone>")
    return io


def _read_zone(r, case, node, index):
    dim = case.dim
    zone_tag = "zone2d" if dim == 2 else "zone3d"
    kids = r.kids(node, {"refilling", "inputtreatment", "layers", "zone2d", "zone3d", "imposevelocity",
                         "imposerhop", "imposezsurf"})
    if zone_tag not in kids:
        other = "zone3d" if dim == 2 else "zone2d"
        if other in kids:
            raise r.err(kids[other][0], f"a {dim}-D case needs <{zone_tag}>, not <{other}>")
        raise r.err(node, f"<inoutzone> has no <{zone_tag}>")
    zt = kids[zone_tag][0]
    refill = r.choice(kids["refilling"][0], "value", REFILLING, 1) if "refilling" in kids else 1
    treat = r.choice(kids["inputtreatment"][0], "value", TREATMENT, 0) if "inputtreatment" in kids else 0
    layers = r.num(kids["layers"][0], "value", None, int) if "layers" in kids else 4
    if layers < 1:
        raise r.err(kids["layers"][0], f"layers = {layers}: a zone needs at least one layer")
    dp = case.constants.dp
    shape = r.kids(zt, {"particles", "line", "box", "circle"})
    if "circle" in shape:
        raise r.err(shape["circle"][0], "circular inlet zones are not supported", ["particles", "line", "box"])
    if not shape:
        raise r.err(zt, f"<{zone_tag}> has no zone shape", ["particles", "line" if dim == 2 else "box"])
    tag, sn = next(iter(shape.items()))
    sn = sn[0]
    for c in sn["children"]:
        if c["tag"] in ("rotate", "rotateaxis", "rotateadv"):
            raise r.err(c, "a rotated inlet zone is not supported; draw the zone's particles (or line) "
                           "where it is and give its direction")
    if tag == "particles":
        mkf = r.num(sn, "mkfluid", None, int)
        d = str(sn["attrs"].get("direction", "")).strip().lower()
        if d == "custom":
            dn = [c for c in sn["children"] if c["tag"] == "direction"]
            if not dn:
                raise r.err(sn, "direction=\"custom\" needs a <direction x=.. z=..> child")
            n = r.vec(dn[0], dim)
        elif d in DIRECTIONS:
            n = np.array(DIRECTIONS[d], dtype=np.float64)
        else:
            raise r.err(sn, f"direction={d!r} is not a direction", list(DIRECTIONS) + ["custom"])
        mk = mkf + case.mkconfig["mkfluidfirst"]
        blk = [b for b in case.blocks if b.kind == "fluid" and b.mkfluid == mkf]
        if not blk:
            raise r.err(sn, f"no fluid particles of mkfluid {mkf}: draw the zone's first layer with "
                            f"<setmkfluid mk=\"{mkf}\"> (DualSPHysics' way) or use a <line>/<box> zone")
        ps = case.particles
        seeds = np.concatenate([ps.pos[b.begin:b.end] for b in blk]).astype(np.float64)
        from_mk = True
    elif tag == "line":
        if dim != 2:
            raise r.err(sn, "<line> zones are 2-D; a 3-D zone is a <box> (or particles)")
        pts = {c["tag"]: c for c in sn["children"]}
        if "point" not in pts or "point2" not in pts:
            raise r.err(sn, "<line> needs <point> and <point2>")
        a, b = r.vec(pts["point"], 2), r.vec(pts["point2"], 2)
        t = b - a
        length = float(np.linalg.norm(t))
        if length < dp:
            raise r.err(sn, f"the line is shorter than dp ({length:g} m)")
        t /= length
        if "direction" in pts:
            n = r.vec(pts["direction"], 2)
        else:   # the normal of the line that points to the fluid side: the left of point -> point2
            n = np.array([-t[2], 0.0, t[0]])
        m = max(int(round(length / dp)), 1)
        seeds = a + np.outer((np.arange(m) + 0.5) * (length / m), t)
        mk, mkf, from_mk = _first_fluid_mk(case), None, False
    else:  # box (3-D)
        if dim != 3:
            raise r.err(sn, "<box> zones are 3-D; a 2-D zone is a <line> (or particles)")
        pts = {c["tag"]: c for c in sn["children"]}
        if "point" not in pts or "size" not in pts or "direction" not in pts:
            raise r.err(sn, "<box> needs <point>, <size> and <direction>")
        a, size = r.vec(pts["point"], 3), r.vec(pts["size"], 3)
        n = r.vec(pts["direction"], 3)
        axes = [k for k in range(3) if abs(size[k]) > 0]
        if len(axes) != 2:
            raise r.err(pts["size"], "a <box> zone is a rectangle: exactly one of its sizes is 0")
        grids = []
        for k in axes:
            m = max(int(round(abs(size[k]) / dp)), 1)
            grids.append((np.arange(m) + 0.5) * (size[k] / m))
        g0, g1 = np.meshgrid(*grids, indexing="ij")
        seeds = np.tile(a, (g0.size, 1))
        seeds[:, axes[0]] += g0.ravel()
        seeds[:, axes[1]] += g1.ravel()
        mk, mkf, from_mk = _first_fluid_mk(case), None, False
    nn = float(np.linalg.norm(n))
    if nn == 0:
        raise r.err(sn, "the zone's direction is the zero vector")
    n = n / nn
    if dim == 2 and abs(n[1]) > 0:
        raise r.err(sn, "a 2-D zone's direction lies in the x-z plane (y = 0)")
    if from_mk:
        # the first layer's particles must lie in one plane normal to the direction
        s = seeds @ n
        if float(s.max() - s.min()) > 1e-6 * max(1.0, abs(float(s.max()))) + 1e-3 * dp:
            raise r.err(sn, f"the particles of mkfluid {mkf} do not lie in one plane normal to the direction "
                            f"(they spread {float(s.max() - s.min()):g} m along it)")
        origin = seeds.mean(axis=0) + 0.5 * dp * n
    else:
        origin = seeds.mean(axis=0)
        seeds = seeds - 0.5 * dp * n        # the first layer, half a dp behind the interface
    z = Zone(index=index, line=node["line"], mk=mk, normal=n, origin=origin, layers=layers, depth=layers * dp,
             seeds=seeds, from_mk=from_mk, refilling=refill, treatment=treat)
    _read_velocity(r, z, kids.get("imposevelocity", [None])[0])
    z.rhop_mode = r.choice(kids["imposerhop"][0], "mode", RHOP, 0) if "imposerhop" in kids else 0
    _read_zsurf(r, z, kids.get("imposezsurf", [None])[0])
    if z.refilling == 1 and not z.has_zsurf:
        raise r.err(node, "refilling 1 (simple below zsurf) needs <imposezsurf>; give one or use refilling 0")
    if z.rhop_mode == 1 and not z.has_zsurf:
        raise r.err(kids["imposerhop"][0], "a hydrostatic density (mode 1) needs <imposezsurf>")
    if z.rhop_mode == 1 and case.constants.gravity[2] == 0:
        raise r.err(kids["imposerhop"][0], "a hydrostatic density (mode 1) needs gravity in z")
    return z


def _first_fluid_mk(case):
    fl = [b for b in case.blocks if b.kind == "fluid"]
    return fl[0].mk if fl else case.mkconfig["mkfluidfirst"]


def _read_velocity(r, z, node):
    if node is None:
        z.vel_mode = 0
        z.vel_table = np.zeros((1, 7))
        return
    z.vel_mode = r.choice(node, "mode", VELOCITY, 0)
    kids = r.kids(node, {"velocity", "velocity2", "velocity3", "velocitytimes", "velocitytimes2",
                         "velocitytimes3", "velocityfile", "velocityfile2", "velocityfile3", "flowvelocity",
                         "jetcircle", "gridveldata", "gridresetvelz", "gridposzero"})
    for bad in ("velocityfile", "velocityfile2", "velocityfile3", "flowvelocity", "jetcircle", "gridveldata"):
        if bad in kids:
            raise r.err(kids[bad][0], f"<{bad}> is not supported; give the velocity in the XML",
                        ["velocity", "velocity2", "velocity3", "velocitytimes", "velocitytimes2",
                         "velocitytimes3"])
    if z.vel_mode == 2:
        return
    fixed = {"velocity": 1, "velocity2": 2, "velocity3": 3}
    timed = {"velocitytimes": 1, "velocitytimes2": 2, "velocitytimes3": 3}
    want = fixed if z.vel_mode == 0 else timed
    given = [k for k in want if k in kids]
    if not given:
        raise r.err(node, f"imposevelocity mode {z.vel_mode} needs one of " + ", ".join(f"<{k}>" for k in want))
    tag = given[0]
    z.profile = want[tag]
    keys = {1: ("v",), 2: ("v", "v2", "z", "z2"), 3: ("v", "v2", "v3", "z", "z2", "z3")}[z.profile]

    def row(el, t):
        vals = {k: r.num(el, k) for k in keys}
        out = [t, vals["v"], vals.get("v2", 0.0), vals.get("v3", 0.0), vals.get("z", 0.0), vals.get("z2", 1.0),
               vals.get("z3", 2.0)]
        zz = out[4:4 + z.profile] if z.profile > 1 else []
        if len(set(zz)) < len(zz):
            raise r.err(el, "the heights z, z2 (, z3) of a velocity profile must differ")
        return out

    el = kids[tag][0]
    if z.vel_mode == 0:
        z.vel_table = np.array([row(el, 0.0)])
    else:
        rows = [row(tv, r.num(tv, "time")) for tv in el["children"] if tv["tag"] == "timevalue"]
        if not rows:
            raise r.err(el, f"<{tag}> has no <timevalue>")
        tab = np.array(rows)
        if np.any(np.diff(tab[:, 0]) <= 0):
            raise r.err(el, f"the times of <{tag}> must increase")
        z.vel_table = tab


def _read_zsurf(r, z, node):
    if node is None:
        return
    z.zsurf_mode = r.choice(node, "mode", {**ZSURF, 2: "calculated from the fluid"}, 0)
    if z.zsurf_mode == 2:
        raise r.err(node, "imposezsurf mode 2 (calculated from the fluid domain) is not supported",
                    [f"{k} ({w})" for k, w in ZSURF.items()])
    kids = r.kids(node, {"zsurf", "remove", "zsurftimes", "zsurffile", "savevtk"})
    if "zsurffile" in kids:
        raise r.err(kids["zsurffile"][0], "<zsurffile> is not supported; give <zsurftimes>")
    if "remove" in kids:
        z.zsurf_remove = _truthy(kids["remove"][0]["attrs"].get("value", False))
    if z.zsurf_mode == 0:
        if "zsurf" not in kids:
            raise r.err(node, "imposezsurf mode 0 needs <zsurf value=..>")
        z.zsurf_table = np.array([[0.0, r.num(kids["zsurf"][0], "value")]])
    else:
        if "zsurftimes" not in kids:
            raise r.err(node, "imposezsurf mode 1 needs <zsurftimes>")
        el = kids["zsurftimes"][0]
        rows = [(r.num(tv, "time"), r.num(tv, "zsurf")) for tv in el["children"] if tv["tag"] == "timevalue"]
        if not rows or any(b[0] <= a[0] for a, b in zip(rows, rows[1:])):
            raise r.err(el, "<zsurftimes> needs <timevalue time=.. zsurf=..> rows with increasing times")
        z.zsurf_table = np.array(rows, dtype=np.float64)
    z.has_zsurf = True


def transverse_basis(n):
    """Two unit vectors normal to ``n`` and to each other (the first in the x-z plane for a 2-D
    normal)."""
    n = np.asarray(n, dtype=np.float64)
    e1 = np.array([-n[2], 0.0, n[0]])
    if np.linalg.norm(e1) < 1e-8:        # n along y
        e1 = np.array([1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    return e1, e2 / max(np.linalg.norm(e2), 1e-300)


def initial_layers(zone, dp):
    """Positions and column of every zone particle made at the start: all layers of a
    line/box zone, layers 2.. of a particle zone (its first layer are case particles)."""
    first = 1 if zone.from_mk else 0
    k = np.arange(first, zone.layers)
    pos = (zone.seeds[None, :, :] - (k * dp)[:, None, None] * zone.normal[None, None, :]).reshape(-1, 3)
    col = np.tile(np.arange(len(zone.seeds)), len(k))
    return pos, col


def check_inside(zone, domain, source):
    """A zone must lie inside the simulation domain (its particles would be excluded at once)."""
    lo = np.asarray(domain.posmin, dtype=np.float64)
    hi = np.asarray(domain.posmax, dtype=np.float64)
    back = zone.seeds - (zone.layers - 0.5) * zone.depth / zone.layers * zone.normal
    pts = np.concatenate([zone.seeds, back])
    dims = [0, 2] if np.all(lo[1] == hi[1]) or not math.isfinite(lo[1]) else [0, 1, 2]
    out = np.any((pts[:, dims] < lo[dims]) | (pts[:, dims] > hi[dims]), axis=1)
    if np.any(out):
        p = pts[np.argmax(out)]
        raise CaseError(f"inlet/outlet zone {zone.index} reaches outside the simulation domain (e.g. at "
                        f"{np.array2string(p, precision=4)}); widen <simulationdomain>",
                        Where(file=source, line=zone.line, element="inoutzone"))
