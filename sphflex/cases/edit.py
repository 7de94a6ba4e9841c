"""Edits of a case file that a study makes on a copy: constants replaced, probes added.

The only change to the XML is what is asked; everything else (comments, order, the other
attributes) is kept, so that the copy is the same case but for those values.
"""
from __future__ import annotations

from lxml import etree

from ..errors import CaseError


def edited_case(path, constants=None, probes=None, origin=None, flexstruc=None) -> str:
    """The text of the case ``path`` with ``constants`` (element name of ``<constantsdef>`` ->
    value; ``auto="false"`` set where the element has ``auto``) and ``probes`` (a list of
    ``{"name", "dt" (optional), "points": [[x, y, z], ...]}``, added to
    ``<execution><special><probes>``) and ``flexstruc`` (``<flexstrucbody>`` child -> value, e.g.
    ``{"gradient": 1}``, set in every body). ``origin`` names who asked, for the error messages."""
    who = f"{origin}: " if origin else ""
    try:
        tree = etree.parse(path)
    except (OSError, etree.XMLSyntaxError) as exc:
        raise CaseError(f"{who}cannot read the case {path}: {exc}") from None
    root = tree.getroot()
    for name, value in (constants or {}).items():
        el = root.find(f"casedef/constantsdef/{name}")
        if el is None:
            have = [c.tag for c in root.findall("casedef/constantsdef/*") if isinstance(c.tag, str)]
            raise CaseError(f"{who}the case {path} has no <constantsdef><{name}>", accepted=have)
        el.set("value", repr(float(value)) if isinstance(value, float) else str(value))
        if "auto" in el.attrib:
            el.set("auto", "false")
    if flexstruc:
        bodies = root.findall("execution/special/flexstrucs/flexstrucbody")
        if not bodies:
            raise CaseError(f"{who}the case {path} has no <flexstrucbody> to set {sorted(flexstruc)} in")
        for body in bodies:
            for name, value in flexstruc.items():
                el = body.find(name)
                if el is None:
                    el = etree.SubElement(body, name)
                el.set("value", str(value))
    if probes:
        execution = root.find("execution")
        if execution is None:
            execution = etree.SubElement(root, "execution")
        special = execution.find("special")
        if special is None:
            special = etree.Element("special")
            execution.insert(0, special)
        group = special.find("probes")
        if group is None:
            group = etree.SubElement(special, "probes")
        for p in probes:
            el = etree.SubElement(group, "probe", name=str(p["name"]))
            if "dt" in p:
                el.set("dt", repr(float(p["dt"])))
            for x, y, z in p["points"]:
                etree.SubElement(el, "point", x=repr(float(x)), y=repr(float(y)), z=repr(float(z)))
    return etree.tostring(tree, xml_declaration=True, encoding="UTF-8").decode()
