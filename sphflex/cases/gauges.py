"""``<special><gauges>`` checked when the case is read, so ``sphflex check`` sees their typos.

The format is DualSPHysics' (``_FmtXML_Gauges.xml``): a ``<default>`` block of timing settings
and one element per gauge (``swl``, ``velocity``, ``maxz``, ``force``). Every element and
attribute is checked here (unknown names, numbers, required values, a force gauge's mkbound);
the result is the element's plain tree (:meth:`~sphflex.cases.xmlread.Reader.raw_tree`),
which :mod:`sphflex.solver.gauges` turns into measurements when a run starts.
"""
from __future__ import annotations

import math
import re

#: gauge kinds sphflex measures (DualSPHysics' ``mesh`` gauge is not one of them)
KINDS = ("swl", "velocity", "maxz", "force")
#: timing elements every gauge (and ``<default>``) may hold, with their attributes
COMMON = {"savevtkpart": ("value",), "computedt": ("value",), "computetime": ("start", "end"),
          "output": ("value",), "outputdt": ("value",), "outputtime": ("start", "end")}
#: elements of each kind, with their attributes
SPECIFIC = {
    "swl": {"masslimit": ("value", "coef"), "pointdp": ("value", "coefdp"), "point0": ("x", "y", "z"),
            "point2": ("x", "y", "z")},
    "velocity": {"point": ("x", "y", "z")},
    "maxz": {"point0": ("x", "y", "z"), "height": ("value",), "distlimit": ("value", "coefdp", "coefh")},
    "force": {"target": ("mkbound",)},
}
#: elements a gauge cannot do without
REQUIRED = {"swl": ("point0", "point2"), "velocity": ("point",), "maxz": ("point0",), "force": ("target",)}
#: points of one swl line: more is a typo in pointdp, not a measurement
MAX_SWL_POINTS = 10_000_000
_NAME = re.compile(r"[A-Za-z0-9_.\-]+")


def read_gauges(r, el, dp: float, boundary_mkbounds) -> dict:
    """Check one ``<gauges>`` element and return its plain tree.

    Parameters
    ----------
    r : Reader of the case file
    el : the ``<gauges>`` element
    dp : particle spacing [m] (``coefdp`` values are multiples of it)
    boundary_mkbounds : mkbound numbers that have boundary particles (force gauge targets)
    """
    r.check_attrs(el, ("active",))
    r.bool_(el, "active", True)
    seen = {}
    for g in r.children(el, {"default", *KINDS, "mesh"}):
        if g.tag == "mesh":
            raise r.error(g, "gauge <mesh> is not supported by sphflex; remove it", list(KINDS))
        if g.tag == "default":
            r.check_attrs(g)
            _elements(r, g, COMMON, "<default>")
            continue
        r.check_attrs(g, ("name", "active"))
        r.bool_(g, "active", True)
        name = r.str_(g, "name")
        if name is not None:
            if not _NAME.fullmatch(name):
                raise r.error(g, f"gauge name {name!r}: use letters, digits, '_', '-' and '.' only (it names "
                                 "the gauge's CSV file)")
            if (g.tag, name) in seen:
                raise r.error(g, f"a <{g.tag}> gauge named {name!r} is already defined (line {seen[g.tag, name]}); "
                                 "its CSV file would be overwritten")
            seen[g.tag, name] = g.sourceline
        kids = _elements(r, g, {**COMMON, **SPECIFIC[g.tag]}, f"gauge <{g.tag}>")
        for tag in REQUIRED[g.tag]:
            if tag not in kids:
                raise r.error(g, f"gauge <{g.tag}> needs <{tag}{' x y z' if tag != 'target' else ' mkbound=...'}>")
        _check_kind(r, g, kids, dp, boundary_mkbounds)
    return names_as_text(r.raw_tree(el), r.children(el))


def _elements(r, g, allowed: dict, what: str) -> dict:
    """The children of gauge ``g`` by tag, each checked for its attributes and numbers."""
    kids = {}
    for ch in r.children(g):
        if ch.tag not in allowed:
            raise r.error(ch, f"unknown element <{ch.tag}> in {what}", sorted(allowed))
        if ch.tag in kids:
            raise r.error(ch, f"<{ch.tag}> is given more than once in {what}")
        r.check_attrs(ch, allowed[ch.tag])
        r.children(ch, set())
        kids[ch.tag] = ch
        tag = ch.tag
        if tag in ("savevtkpart", "output"):
            r.bool_(ch, "value", required=True)
        elif tag in ("computedt", "outputdt"):
            if r.num(ch, "value", required=True) < 0:
                raise r.error(ch, f"<{tag}> must not be negative (0: every step)")
        elif tag in ("computetime", "outputtime"):
            start, end = r.num(ch, "start", 0.0), r.num(ch, "end", math.inf)
            if start < 0 or end < start:
                raise r.error(ch, f"<{tag} start={start:g} end={end:g}>: need 0 <= start <= end")
        elif tag in ("point", "point0", "point2"):
            r.xyz(ch)
    return kids


def _one_positive(r, ch, names):
    """Exactly one of the attributes ``names`` of ``ch``, positive."""
    given = [n for n in names if ch.get(n) is not None]
    if len(given) != 1:
        raise r.error(ch, f"<{ch.tag}> needs exactly one of " + ", ".join(f"{n}=..." for n in names))
    v = r.num(ch, given[0], required=True)
    if not v > 0:
        raise r.error(ch, f"<{ch.tag} {given[0]}={v:g}> must be positive")
    return given[0], v


def _check_kind(r, g, kids, dp, boundary_mkbounds):
    if g.tag == "swl":
        step = dp
        if "pointdp" in kids:
            which, v = _one_positive(r, kids["pointdp"], ("value", "coefdp"))
            step = v * dp if which == "coefdp" else v
        if "masslimit" in kids:
            _one_positive(r, kids["masslimit"], ("value", "coef"))
        p0, p2 = (r.xyz(kids[t]) for t in ("point0", "point2"))
        n = math.dist(p0, p2) / step + 1
        if n > MAX_SWL_POINTS:
            raise r.error(kids.get("pointdp", g), f"the swl line holds {n:.4g} points at a spacing of {step:g} m: "
                                                  f"more than {MAX_SWL_POINTS:.0e} (check <pointdp>)")
    elif g.tag == "maxz":
        if "height" in kids and not r.num(kids["height"], "value", required=True) > 0:
            raise r.error(kids["height"], "<height> must be positive")
        if "distlimit" in kids:
            _one_positive(r, kids["distlimit"], ("value", "coefdp", "coefh"))
    elif g.tag == "force":
        t = kids["target"]
        mkb = r.int_(t, "mkbound", required=True, low=0)
        if mkb not in boundary_mkbounds:
            raise r.error(t, f"force gauge: mkbound {mkb} has no boundary particles", sorted(boundary_mkbounds))


def names_as_text(tree: dict, elements) -> dict:
    """Keep each child's ``name`` as written (the plain tree reads ``name="1"`` as the number 1.0,
    which would name the file ``1.0.csv``)."""
    for node, el in zip(tree["children"], elements):
        if el.get("name") is not None:
            node["attrs"]["name"] = el.get("name").strip()
    return tree
