"""``<special><probes>`` (a sphflex extension) checked when the case is read.

The format is described in :mod:`sphflex.solver.probes`, which records the probes during a
run. Everything a run would refuse is refused here, with the line of the offending element:
unknown elements and attributes, a missing name, ``dt`` and ``everysteps`` both or neither,
numbers out of range, mk numbers without particles, duplicate names. The result is the plain
tree of the element (:meth:`~sphflex.cases.xmlread.Reader.raw_tree`).
"""
from __future__ import annotations

from .gauges import names_as_text
from .model import TYPE_FLUID, TYPE_STRUCTURE

PROBE_ATTRS = ("name", "dt", "everysteps", "mk")
PROBE_CHILDREN = ("force", "point")


def read_probes(r, el, particles, names: dict) -> dict:
    """Check one ``<probes>`` element and return its plain tree.

    Parameters
    ----------
    r : Reader of the case file
    el : the ``<probes>`` element
    particles : ParticleSet of the case (``mk`` and ``type``: which mk a probe may follow)
    names : probe name -> line, shared by all ``<probes>`` elements of the case (names are unique)
    """
    r.check_attrs(el)
    for ch in r.children(el):
        if ch.tag != "probe":
            raise r.error(ch, f"unknown element <{ch.tag}> in <probes>", ["probe"])
        _probe(r, ch, particles, names)
    return names_as_text(r.raw_tree(el), r.children(el))


def _probe(r, el, ps, names):
    bad = sorted(a for a in el.attrib if a not in PROBE_ATTRS and a not in ("comment", "units_comment")
                 and not a.startswith("_"))
    if bad:
        raise r.error(el, f"unknown attribute(s) {bad} of <probe>", sorted(PROBE_ATTRS))
    kids = r.children(el)
    for ch in kids:
        if ch.tag not in PROBE_CHILDREN:
            raise r.error(ch, f"unknown element <{ch.tag}> in <probe>", list(PROBE_CHILDREN))
    if len({ch.tag for ch in kids}) > 1:
        raise r.error(el, "a <probe> holds <point> or <force> elements, not both")
    name = r.str_(el, "name")
    if name is None:
        raise r.error(el, "a <probe> needs a name")
    if not name or not name.replace("_", "").replace("-", "").isalnum():
        raise r.error(el, f"probe name {name!r}: use letters, digits, '_' and '-' only")
    if name in names:
        raise r.error(el, f"probe names must be unique: {name!r} is also the probe of line {names[name]}")
    names[name] = el.sourceline
    has_dt, has_n = el.get("dt") is not None, el.get("everysteps") is not None
    if has_dt == has_n:
        raise r.error(el, "a <probe> needs exactly one of dt=\"seconds\" or everysteps=\"n\"")
    if has_dt and not r.num(el, "dt", required=True) > 0:
        raise r.error(el, "probe dt must be positive and everysteps at least 1")
    if has_n:
        every = r.num(el, "everysteps", required=True)
        if not 1 <= every <= 2 ** 31 - 1 or every != int(every):
            raise r.error(el, "probe dt must be positive and everysteps at least 1 (an integer)")
    boundary_mk = sorted(set(ps.mk[ps.type != TYPE_FLUID].tolist()))
    if kids and kids[0].tag == "force":
        for ch in kids:
            r.check_attrs(ch, ("mk", "x", "y", "z"))
            r.children(ch, set())
            if ch.get("mk") is None:
                raise r.error(ch, "a <force> needs mk=\"number\" (a boundary or structure mk)", boundary_mk)
            mk = r.int_(ch, "mk", required=True)
            sel = ps.mk == mk
            if not sel.any() or (ps.type[sel] == TYPE_FLUID).any():
                raise r.error(ch, f"<force mk={mk}>: no boundary or structure particles of that mk", boundary_mk)
            given = [k for k in "xyz" if ch.get(k) is not None]
            if given and len(given) != 3:
                raise r.error(ch, "<force> x, y, z (the moment centre) must all be numbers: give all three or none")
            for k in given:
                r.num(ch, k, required=True)
        return
    if not kids:
        raise r.error(el, "a <probe> needs at least one <point x y z>")
    for ch in kids:
        r.check_attrs(ch, ("x", "y", "z"))
        r.children(ch, set())
        r.xyz(ch)
    if el.get("mk") is not None:
        mk = r.int_(el, "mk", required=True)
        if not (ps.mk == mk).any():
            raise r.error(el, f"probe mk={mk} has no particles", sorted(set(ps.mk.tolist())))
    elif not (ps.type == TYPE_STRUCTURE).any():
        raise r.error(el, "the case has no flexible structure for this probe to follow; give mk=...")
