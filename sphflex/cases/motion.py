"""``<casedef><motion>``: prescribed motion of boundary blocks, parsed for the solver.

Every motion type of DualSPHysics' format is read into a :class:`MotionSegment` with SI units
and angles in radians; motion files (``mvfile``, ``mvrotfile``) are read here, so a generated
case carries its motion data and no longer depends on the CSV next to the XML.
"""
from __future__ import annotations

import math
import os

import numpy as np

from .model import MotionObject, MotionSegment

XYZ_KINDS = {
    "mvrect": {"vel": "xyz"},
    "mvrectace": {"ace": "xyz", "velini": "xyz?"},
    "mvrot": {"vel": "ang", "axisp1": "xyz", "axisp2": "xyz"},
    "mvrotace": {"ace": "ang", "velini": "ang?", "axisp1": "xyz", "axisp2": "xyz"},
    "mvcir": {"vel": "ang", "ref": "xyz", "axisp1": "xyz", "axisp2": "xyz"},
    "mvcirace": {"ace": "ang", "velini": "ang?", "ref": "xyz", "axisp1": "xyz", "axisp2": "xyz"},
    "mvrectsinu": {"freq": "xyz", "ampl": "xyz", "phase": "xyzang?"},
    "mvrotsinu": {"freq": "v", "ampl": "vang", "phase": "vang?", "axisp1": "xyz", "axisp2": "xyz"},
    "mvcirsinu": {"freq": "v", "ampl": "vang", "phase": "vang?", "ref": "xyz", "axisp1": "xyz", "axisp2": "xyz"},
    "mvfile": {"file": "file"},
    "mvrectfile": {"file": "file"},
    "mvrotfile": {"file": "rotfile", "axisp1": "xyz", "axisp2": "xyz"},
    "mvnull": {},
    "wait": {},
}
SEGMENT_KINDS = tuple(XYZ_KINDS)


def read_motion(r, el, basedir):
    """All ``<objreal>`` of ``<motion>`` (also inside ``<obj>`` groups) as :class:`MotionObject`."""
    if el is None:
        return []
    r.check_attrs(el)
    out = []
    _read_group(r, el, basedir, out, parent=None, counter=[0])
    refs = {}
    for m in out:
        if m.ref < 0:
            continue
        if m.ref in refs:
            from ..errors import CaseError, Where
            raise CaseError(f"mkbound {m.ref} has two <objreal> motions (lines {refs[m.ref]} and {m.line})",
                            Where(file=r.path, line=m.line, element="objreal"))
        refs[m.ref] = m.line
    return out


def _read_group(r, el, basedir, out, parent, counter):
    """Objects of ``<motion>`` or of an ``<obj>`` group (whose own motion carries its children)."""
    allowed = {"objreal", "obj"} if parent is None else {"objreal", "obj", "begin", *SEGMENT_KINDS}
    for ch in r.children(el, allowed):
        if ch.tag == "objreal":
            r.check_attrs(ch, ("ref",))
            ref = r.int_(ch, "ref", required=True)
            if ref < 0:
                raise r.error(ch, "ref must be a mkbound number (0 or more)")
            begin, segs = _read_motions(r, ch, basedir)
            out.append(MotionObject(ref=ref, begin_mov=begin[0], start=begin[1], finish=begin[2],
                                    segments=tuple(segs), parent=parent, line=ch.sourceline))
        elif ch.tag == "obj":
            r.check_attrs(ch)
            counter[0] += 1
            gid = counter[0]
            begin, segs = _read_motions(r, ch, basedir)
            # the group's own motion, applied to every object inside it: kept with ref = -gid
            out.append(MotionObject(ref=-gid, begin_mov=begin[0], start=begin[1], finish=begin[2],
                                    segments=tuple(segs), parent=parent, line=ch.sourceline))
            _read_group(r, ch, basedir, out, parent=gid, counter=counter)


def _read_motions(r, el, basedir):
    begin = None
    segs = []
    for ch in r.children(el, {"begin", "objreal", "obj", *SEGMENT_KINDS}):
        if ch.tag in ("objreal", "obj"):
            if el.tag == "objreal":
                raise r.error(ch, f"<{ch.tag}> cannot be nested in <objreal>; use an <obj> group")
            continue
        if ch.tag == "begin":
            if begin is not None:
                raise r.error(ch, "<begin> is given more than once")
            r.check_attrs(ch, ("mov", "start", "finish"))
            begin = (r.int_(ch, "mov", required=True), r.num(ch, "start", 0.0),
                     r.num(ch, "finish", None, required=False))
            continue
        segs.append(_read_segment(r, ch, basedir))
    if begin is None:
        begin = (segs[0].id if segs else 0, 0.0, None)
    if segs and begin[0] not in {s.id for s in segs}:
        raise r.error(el, f"<begin mov=\"{begin[0]}\"> names no motion of this object",
                      sorted(s.id for s in segs))
    ids = {s.id for s in segs}
    for s in segs:
        if s.next is not None and s.next not in ids:
            raise r.error(el, f"motion id {s.id} continues with next={s.next}, which does not exist", sorted(ids))
    return begin, segs


def _angle_factor(r, el):
    units = r.str_(el, "anglesunits", "degrees", choices={"degrees", "radians"}).lower()
    return math.pi / 180.0 if units == "degrees" else 1.0


def _read_segment(r, el, basedir):
    kind = el.tag
    spec = XYZ_KINDS[kind]
    r.check_attrs(el, ("id", "duration", "next", "anglesunits"))
    seg_id = r.int_(el, "id", 0, required=kind != "mvnull")
    duration = r.num(el, "duration", -1.0 if kind == "mvnull" else None,
                     required=kind not in ("mvnull",))
    nxt = r.int_(el, "next", None, required=False)
    f = _angle_factor(r, el)
    kids = {c.tag: c for c in r.children(el, set(spec))}
    params = {}
    for name, form in spec.items():
        optional = form.endswith("?")
        form = form.rstrip("?")
        ch = kids.get(name)
        if ch is None:
            if optional:
                continue
            raise r.error(el, f"<{kind}> needs a <{name}> element")
        if form == "xyz":
            params[name] = list(r.xyz(ch))
        elif form == "xyzang":
            params[name] = [v * f for v in r.xyz(ch)]
        elif form == "ang":
            r.check_attrs(ch, ("ang",))
            params[name] = r.num(ch, "ang", required=True) * f
        elif form == "v":
            r.check_attrs(ch, ("v",))
            params[name] = r.num(ch, "v", required=True)
        elif form == "vang":
            r.check_attrs(ch, ("v",))
            params[name] = r.num(ch, "v", required=True) * f
        elif form in ("file", "rotfile"):
            params.update(_read_file(r, ch, basedir, kind, f))
    if "axisp1" in params and np.allclose(params["axisp1"], params["axisp2"]):
        raise r.error(el, "axisp1 and axisp2 coincide: the rotation axis is undefined")
    return MotionSegment(kind=kind, id=seg_id, duration=duration, next=nxt, params=params, line=el.sourceline)


def _read_file(r, el, basedir, kind, angle_factor):
    attrs = ("name", "fields", "fieldtime", "fieldx", "fieldy", "fieldz")
    r.check_attrs(el, attrs)
    name = r.str_(el, "name", required=True)
    path = name if os.path.isabs(name) else os.path.join(basedir, name)
    if not os.path.exists(path):
        raise r.error(el, f"motion file {name!r} not found (looked in {os.path.dirname(path) or '.'})")
    rows = []
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            parts = line.replace(";", " ").replace(",", " ").split()
            if not parts:
                continue
            try:
                rows.append([float(p) for p in parts])
            except ValueError:
                if rows:
                    raise r.error(el, f"motion file {name!r}: non-numeric line {line.strip()!r}") from None
                continue   # a header line
    if not rows:
        raise r.error(el, f"motion file {name!r} holds no data")
    width = min(len(x) for x in rows)
    data = np.array([x[:width] for x in rows])
    if not np.isfinite(data).all():
        bad = int(np.argwhere(~np.isfinite(data))[0][0])
        raise r.error(el, f"motion file {name!r}: data row {bad + 1} holds a value that is not a finite number")
    if kind == "mvrotfile":
        if width < 2:
            raise r.error(el, f"motion file {name!r} needs two columns: time and angle")
        t, ang = data[:, 0], data[:, 1] * angle_factor
        if np.any(np.diff(t) <= 0):
            raise r.error(el, f"motion file {name!r}: times must increase")
        return {"file": name, "time": t.tolist(), "angle": ang.tolist()}
    fields = r.int_(el, "fields", width)
    ft = r.int_(el, "fieldtime", 0)
    if not 0 <= ft < min(fields, width):
        raise r.error(el, f"fieldtime={ft} is outside the {min(fields, width)} columns of {name!r}")
    cols = {}
    for ax in "xyz":
        c = r.int_(el, "field" + ax, None, required=False)
        if c is not None:
            if not 0 <= c < min(fields, width):
                raise r.error(el, f"field{ax}={c} is outside the {min(fields, width)} columns of {name!r}")
            cols[ax] = c
    if not cols:
        raise r.error(el, f"motion file {name!r}: give at least one of fieldx, fieldy, fieldz")
    t = data[:, ft]
    if np.any(np.diff(t) <= 0):
        raise r.error(el, f"motion file {name!r}: times must increase")
    out = {"file": name, "time": t.tolist()}
    for ax in "xyz":
        out["pos" + ax] = data[:, cols[ax]].tolist() if ax in cols else None
    return out
