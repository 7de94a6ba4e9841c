"""Probe cases: small DualSPHysics cases that measure GenCase's drawing rules one at a time.

Three commands (run from the repository root; GenCase itself is never called by sphflex or
its tests, only by ``oracle`` here, by hand)::

    python tests/tools/gencase_probes.py write DIR
        writes every probe case as DIR/<name>/Case_Def.xml

    python tests/tools/gencase_probes.py oracle DIR --gencase PATH [--only SUBSTR] [--out FILE]
        writes each case into DIR/<name>, runs GenCase there (``nice -n 19 PATH Case_Def out/Case
        -save:all``), reads its particles from out/Case.bi4 (ids, double positions, constants)
        and out/Case.xml (blocks: mk, type, begin, count) and stores them, compact, in
        tests/data/gencase_probes/reference.json.gz (merged into the file with --only)

    python tests/tools/gencase_probes.py compare [DIR] [--only SUBSTR] [--verbose] [--known]
        runs sphflex's generator in-process on every stored case and prints, per case, match /
        mismatch with the counts of missing, extra and wrong-mk/type particles, per family and a
        total (DIR only receives the XML files; a temporary folder by default); --known lists the
        entries of the test's KNOWN_MISMATCHES to add or remove

The reference file holds, per case: the case's XML text, GenCase's particle blocks (mk, type,
count, begin, in GenCase's order), each block's particles as runs along x of lattice indices
``(i, j, k)`` relative to ``pointmin`` in units of ``dp`` (particles off the lattice as float32
``x, y, z``), and the constants GenCase stored in ``Case.bi4`` (double precision). A case GenCase
refused keeps the last lines of its log instead.

Every case starts with ``<setdrawmode mode="full" />`` as DualSPHysics' examples do (GenCase's
default without it is another mode: the ``default`` family measures it), draws one small fluid box
away from the probed shape (its faces a quarter dp off lattice points, so that no face rule decides
it; GenCase needs fluid for the speed of sound), then the probed commands. Names read
``<family>_<variant>_<2d|3d>_dp<dp>``; :func:`family_of` gives the family of a name. The
``refused`` family holds commands sphflex does not support (kept to measure them later).
"""
from __future__ import annotations

import argparse
import gzip
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import textwrap
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
REFERENCE = os.path.join(ROOT, "tests", "data", "gencase_probes", "reference.json.gz")

#: the dp values every family is drawn at: 0.01 and 0.008 divide the sizes only in exact
#: arithmetic (float noise decides), 0.0137 divides none of them
DPS = (0.01, 0.0137, 0.008)

TYPE_CODES = {"fixed": 0, "moving": 1, "floating": 2, "fluid": 3}

# -- XML building ----------------------------------------------------------------------------


def num(v) -> str:
    """A number as the XML attribute text: short when that is exact, else repr (round-trips)."""
    if isinstance(v, str):
        return v
    v = float(v)
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    for digits in range(1, 18):
        s = f"{v:.{digits}g}"
        if float(s) == v:
            return s
    return repr(v)


def xyz(tag, p):
    return f'<{tag} x="{num(p[0])}" y="{num(p[1])}" z="{num(p[2])}" />'


def box(fill, p, s, layers=None, tag="size"):
    lay = f'\n    <layers vdp="{layers}" />' if layers is not None else ""
    return (f"<drawbox>\n    <boxfill>{fill}</boxfill>{lay}\n    {xyz('point', p)}\n    {xyz(tag, s)}\n"
            f"</drawbox>")


def sphere(c, r, layers=None):
    lay = f'\n    <layers vdp="{layers}" />' if layers is not None else ""
    return f'<drawsphere radius="{num(r)}">\n    {xyz("point", c)}{lay}\n</drawsphere>'


def cylinder(p1, p2, r, mask=None, layers=None):
    m = f' mask="{mask}"' if mask is not None else ""
    lay = f'\n    <layers vdp="{layers}" />' if layers is not None else ""
    return (f'<drawcylinder radius="{num(r)}"{m}>\n    {xyz("point", p1)}\n    {xyz("point", p2)}{lay}\n'
            f"</drawcylinder>")


def points_el(tag, pts, attrs="", extra=""):
    inner = "\n".join("    " + xyz("point", p) for p in pts)
    return f"<{tag}{attrs}>\n{inner}{extra}\n</{tag}>"


CONSTANTS = """<constantsdef>
    <gravity x="0" y="0" z="{g}" />
    <rhop0 value="{rhop0}" />
    <hswl value="0" auto="true" />
    <gamma value="{gamma}" />
    <speedsystem value="0" auto="true" />
    <coefsound value="{coefsound}" />
    <speedsound value="{speedsound}" auto="{ssauto}" />
    {hline}
    <cflnumber value="0.2" />
</constantsdef>"""


def constants(dim, *, g=-9.81, rhop0=1000, gamma=7, coefsound=20, speedsound=None, coefh=None, hdp=None):
    if hdp is not None:
        hline = f'<hdp value="{num(hdp)}" />'
    else:
        hline = f'<coefh value="{num(coefh if coefh is not None else (1.0 if dim == 2 else 0.866025))}" />'
    return CONSTANTS.format(g=num(g), rhop0=num(rhop0), gamma=num(gamma), coefsound=num(coefsound),
                            speedsound=num(speedsound or 0), ssauto="false" if speedsound else "true",
                            hline=hline)


PMIN = {2: (-0.1, 0, -0.1), 3: (-0.05, -0.05, -0.05)}
PMAX = {2: (0.4, 0, 0.4), 3: (0.22, 0.22, 0.22)}


def fluid_block(dim, dp, pmin):
    """The small fluid box each case holds, away from the probed shapes: its faces sit a quarter
    of dp outside lattice points, so that no rule about faces near points decides its particles
    (4 x 4 points in 2-D, 3 x 3 x 3 in 3-D)."""
    n = 4 if dim == 2 else 3
    base = 0.3 if dim == 2 else 0.17
    p, s = [], []
    for a in range(3):
        k0 = math.ceil((base - pmin[a]) / dp)
        p.append(pmin[a] + (k0 - 0.25) * dp)
        s.append((n - 0.5) * dp)
    if dim == 2:
        p[1], s[1] = -1, 2
    return '<setmkfluid mk="0" />\n' + box("solid", p, s)


def case_xml(commands, *, dim, dp, pmin=None, pmax=None, predefinition="", lists="", consts=None,
             mkconfig='<mkconfig boundcount="240" fluidcount="9" />', fluid=True, pointref=False,
             drawmode="full"):
    """A whole case file. ``drawmode``: the ``<setdrawmode>`` the main list starts with, as
    DualSPHysics' examples do (GenCase v5.0's default without one is *not* ``full``: see the
    ``default`` family); ``None`` leaves it out."""
    pmin = PMIN[dim] if pmin is None else pmin
    pmax = PMAX[dim] if pmax is None else pmax
    body = (fluid_block(dim, dp, pmin) + "\n" if fluid else "") + commands
    if drawmode:
        body = f'<setdrawmode mode="{drawmode}" />\n' + body
    pre = f"<predefinition>\n{textwrap.indent(predefinition, '    ')}\n</predefinition>\n" if predefinition else ""
    pref = f"\n    {xyz('pointref', (0, 0, 0))}" if pointref else ""
    geometry = (f"{pre}<definition dp=\"{num(dp)}\">{pref}\n    {xyz('pointmin', pmin)}\n    {xyz('pointmax', pmax)}\n"
                f"</definition>\n<commands>\n{textwrap.indent(lists, '    ') + chr(10) if lists else ''}"
                f"    <mainlist>\n{textwrap.indent(body, '        ')}\n    </mainlist>\n</commands>")
    casedef = (f"{consts or constants(dim)}\n{mkconfig}\n<geometry>\n{textwrap.indent(geometry, '    ')}\n"
               f"</geometry>")
    return f"""<?xml version="1.0" encoding="UTF-8" ?>
<case>
    <casedef>
{textwrap.indent(casedef, '        ')}
    </casedef>
    <execution>
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="1" />
            <parameter key="Visco" value="0.01" />
            <parameter key="TimeMax" value="0.1" />
            <parameter key="TimeOut" value="0.01" />
        </parameters>
    </execution>
</case>
"""


# -- the probe families -------------------------------------------------------------------------


def slug(text):
    s = text.lower().replace("^", " not ").replace("|", " ")
    return "-".join(s.split())


def name_of(family, variant, dim, dp):
    return f"{family}_{variant}_{dim}d_dp{num(dp)}"


#: 2-D boxes span y = -1..1 (as DualSPHysics' 2-D examples); 3-D ones sit at the origin
BOX2 = ((0, -1, 0), (0.2, 2, 0.15))
BOX3 = ((0, 0, 0), (0.1, 0.08, 0.06))


def fam_box():
    fills2 = ["solid", "all", "bottom", "top", "left", "right", "front", "back", "bottom | left | right",
              "all^top", "left | right", "top | bottom", "bottom | left | right | front | back"]
    fills3 = ["solid", "all", "bottom", "top", "left", "right", "front", "back",
              "bottom | left | right | front | back", "all^top", "front | back", "left | right | top"]
    for dim, fills, (p, s) in ((2, fills2, BOX2), (3, fills3, BOX3)):
        for fill in fills:
            for dp in DPS:
                yield name_of("box", slug(fill), dim, dp), dim, dp, case_xml(
                    '<setmkbound mk="0" />\n' + box(fill, p, s), dim=dim, dp=dp)
    # endpoint instead of size; a 2-D box of zero thickness in y on the plane
    for dp in DPS:
        p, s = BOX2
        end = (p[0] + s[0], p[1] + s[1], p[2] + s[2])
        yield name_of("box", "endpoint", 2, dp), 2, dp, case_xml(
            '<setmkbound mk="0" />\n' + box("solid", p, end, tag="endpoint"), dim=2, dp=dp)
        yield name_of("box", "y0-plane", 2, dp), 2, dp, case_xml(
            '<setmkbound mk="0" />\n' + box("solid", (0, 0, 0), (0.2, 0, 0.15)), dim=2, dp=dp)


def fam_boxoff():
    """Boxes whose faces fall off the lattice, and faces exactly half way between points."""
    for dp in DPS:
        for fill in ("solid", "all"):
            yield name_of("boxoff", fill, 2, dp), 2, dp, case_xml(
                '<setmkbound mk="0" />\n' + box(fill, (0.0031, -1, 0.0177), (0.1234, 2, 0.0987)), dim=2, dp=dp)
            yield name_of("boxoff", fill, 3, dp), 3, dp, case_xml(
                '<setmkbound mk="0" />\n' + box(fill, (0.0031, 0.0113, 0.0177), (0.0734, 0.0655, 0.0587)),
                dim=3, dp=dp)
            # pointmin half a dp off the box: every face is a tie between two points
            pmin2 = (PMIN[2][0] - dp / 2, 0, PMIN[2][2] - dp / 2)
            yield name_of("boxtie", fill, 2, dp), 2, dp, case_xml(
                '<setmkbound mk="0" />\n' + box(fill, *BOX2), dim=2, dp=dp, pmin=pmin2, pmax=PMAX[2])
            pmin3 = tuple(c - dp / 2 for c in PMIN[3])
            yield name_of("boxtie", fill, 3, dp), 3, dp, case_xml(
                '<setmkbound mk="0" />\n' + box(fill, *BOX3), dim=3, dp=dp, pmin=pmin3)


LAYERS = {"pos": "0,1,2", "neg": "-1,0", "mixed": "-2,-1,0,1", "one": "1", "minus1": "-1", "half": "0,0.5"}


def fam_layers():
    fills = ((2, "bottom | left | right", BOX2), (2, "solid", BOX2),
             (3, "bottom | left | right | front | back", BOX3), (3, "top", BOX3))
    for dim, fill, (p, s) in fills:
        for lname, vdp in LAYERS.items():
            for dp in DPS:
                yield name_of("layers", f"{slug(fill)}-{lname}", dim, dp), dim, dp, case_xml(
                    '<setmkbound mk="0" />\n' + box(fill, p, s, layers=vdp), dim=dim, dp=dp)


def _centre(dim, base, dp, off):
    """A centre on the lattice point nearest ``base`` plus ``off`` dp on x and z (and y in 3-D)."""
    pmin = PMIN[dim]
    c = [pmin[a] + round((base[a] - pmin[a]) / dp) * dp + off * dp for a in range(3)]
    if dim == 2:
        c[1] = 0
    return tuple(c)


def fam_sphere():
    for dp in DPS:
        for r in (0.03, 0.0417):
            for oname, off in (("on", 0.0), ("off03", 0.3), ("off05", 0.5)):
                c = _centre(3, (0.06, 0.06, 0.06), dp, off)
                yield name_of("sphere", f"r{num(r)}-{oname}", 3, dp), 3, dp, case_xml(
                    '<setmkbound mk="0" />\n' + sphere(c, r), dim=3, dp=dp)
        for r in (0.05, 0.0731):
            for oname, off in (("on", 0.0), ("off03", 0.3), ("off05", 0.5)):
                c = _centre(2, (0.12, 0, 0.12), dp, off)
                yield name_of("circle", f"r{num(r)}-{oname}", 2, dp), 2, dp, case_xml(
                    '<setmkbound mk="0" />\n' + sphere(c, r), dim=2, dp=dp)
        for dim, base, r in ((3, (0.06, 0.06, 0.06), 0.0417), (2, (0.12, 0, 0.12), 0.0731)):
            fam = "sphere" if dim == 3 else "circle"
            c = _centre(dim, base, dp, 0.3)
            for mode in ("face", "solid"):
                yield name_of(fam, f"mode-{mode}", dim, dp), dim, dp, case_xml(
                    f'<setdrawmode mode="{mode}" />\n<setmkbound mk="0" />\n' + sphere(c, r), dim=dim, dp=dp)
            for lname, vdp in (("pos", "0,1"), ("neg", "-1,0")):
                yield name_of(fam, f"layers-{lname}", dim, dp), dim, dp, case_xml(
                    '<setmkbound mk="0" />\n' + sphere(c, r, layers=vdp), dim=dim, dp=dp)


#: the oblique cylinder of the ``cyl`` family: axis ends and radius
OBLIQUE = ((0.03, 0.03, 0.02), (0.1, 0.09, 0.08), 0.025)


def fam_cylinder():
    for dp in DPS:
        c = _centre(3, (0.06, 0.06, 0.0), dp, 0.0)
        co = _centre(3, (0.06, 0.06, 0.0), dp, 0.3)
        z0, z1 = 0.0, 0.1
        obl = cylinder(*OBLIQUE)
        cases3 = {
            "z-r0.03": cylinder((c[0], c[1], z0), (c[0], c[1], z1), 0.03),
            "z-r0.0417-off": cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417),
            "x-r0.03": cylinder((0.0, c[1], c[0]), (0.1, c[1], c[0]), 0.03),
            "oblique": cylinder(*OBLIQUE),
            "mode-face": '<setdrawmode mode="face" />\n<setmkbound mk="0" />\n'
                         + cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417),
            "mode-solid": '<setdrawmode mode="solid" />\n<setmkbound mk="0" />\n'
                          + cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417),
            "mask1": cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417, mask="1"),
            "mask2": cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417, mask="2"),
            "mask3": cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417, mask="3"),
            "mask1-2": cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417, mask="1 | 2"),
            "layers-pos": cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417, layers="0,1"),
            # measured while fixing the rule (issue 17): oblique axes in every mode, a layers
            # element in full mode (vdp="0" too), masks with layers, solid mode with a mask, scale
            "oblique-face": '<setdrawmode mode="face" />\n<setmkbound mk="0" />\n' + obl,
            "oblique-solid": '<setdrawmode mode="solid" />\n<setmkbound mk="0" />\n' + obl,
            "oblique-layers": cylinder(*OBLIQUE, layers="0,1"),
            "oblique-mask1-layers": cylinder(*OBLIQUE, mask="1", layers="-1,0,1"),
            "oblique-scale": '<scale x="1.5" y="1.5" z="1.5" />\n<setmkbound mk="0" />\n' + obl,
            "layers-zero": cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417, layers="0"),
            "mask4-layers": cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417, mask="4", layers="0,1"),
            "mode-solid-mask1": '<setdrawmode mode="solid" />\n<setmkbound mk="0" />\n'
                                + cylinder((co[0], co[1], z0), (co[0], co[1], z1), 0.0417, mask="1"),
        }
        for v, cmd in cases3.items():
            if not cmd.startswith("<setdrawmode"):
                cmd = '<setmkbound mk="0" />\n' + cmd
            yield name_of("cyl", v, 3, dp), 3, dp, case_xml(cmd, dim=3, dp=dp)
        d = _centre(2, (0.12, 0, 0.12), dp, 0.0)
        do = _centre(2, (0.12, 0, 0.12), dp, 0.3)
        cases2 = {
            "disc-r0.05": cylinder((d[0], -1, d[2]), (d[0], 1, d[2]), 0.05),
            "disc-r0.0731-off": cylinder((do[0], -1, do[2]), (do[0], 1, do[2]), 0.0731),
            "axisx-r0.03": cylinder((0.0, 0, d[2]), (0.2, 0, d[2]), 0.03),
            "disc-mode-face": '<setdrawmode mode="face" />\n<setmkbound mk="0" />\n'
                              + cylinder((do[0], -1, do[2]), (do[0], 1, do[2]), 0.0731),
            "disc-layers-pos": cylinder((do[0], -1, do[2]), (do[0], 1, do[2]), 0.0731, layers="0,1"),
            # an oblique axis crossing the plane of the case, and one lying in it (face mode)
            "crossing": cylinder((0.05, -0.05, 0.06), (0.2, 0.04, 0.15), 0.04),
            "inplane-oblique-face": '<setdrawmode mode="face" />\n<setmkbound mk="0" />\n'
                                    + cylinder((0.05, 0, 0.05), (0.25, 0, 0.18), 0.03),
        }
        for v, cmd in cases2.items():
            if not cmd.startswith("<setdrawmode"):
                cmd = '<setmkbound mk="0" />\n' + cmd
            yield name_of("cyl", v, 2, dp), 2, dp, case_xml(cmd, dim=2, dp=dp)


def fill_el(tag, seed, mode, limits=None, attrs=""):
    """A <fillbox> / <fillpoint> element: seed attributes, <modefill>, the box's point and size."""
    inner = f"\n    <modefill>{mode}</modefill>" + (f"\n    {limits}" if limits else "")
    return f"<{tag} {seed}{attrs}>{inner}\n</{tag}>"


def fam_fill():
    for dp in DPS:
        p, s = BOX2
        encl = '<setmkbound mk="0" />\n' + box("all", p, s) + "\n"
        seed = 'x="0.1" y="0" z="0.07"'
        fb = xyz("point", (0, -1, 0)) + "\n    " + xyz("size", (0.2, 2, 0.15))
        fbs = xyz("point", (0.02, -1, 0.03)) + "\n    " + xyz("size", (0.1, 2, 0.08))
        fl1, bd1 = '<setmkfluid mk="1" />\n', '<setmkbound mk="1" />\n'
        cases2 = {
            "fillbox-void": encl + fl1 + fill_el("fillbox", seed, "void", fb),
            "fillbox-small": encl + fl1 + fill_el("fillbox", seed, "void", fbs),
            "fillbox-border": encl + '<setmkbound mk="2" />\n' + fill_el("fillbox", seed, "border", fb),
            "fillpoint-void": encl + fl1 + fill_el("fillpoint", seed, "void"),
            "fillvoidpoint": encl + fl1 + f"<fillvoidpoint {seed} />",
            "fillpoint-fluid": '<setmkfluid mk="0" />\n' + box("solid", p, s) + "\n" + fl1
                               + fill_el("fillpoint", seed, "fluid", attrs=' mkfluid="0"'),
            "fillpoint-bound": '<setmkbound mk="0" />\n' + box("solid", p, s) + "\n" + bd1
                               + fill_el("fillpoint", seed, "bound", attrs=' mkbound="0"'),
            "fillpoint-circle": '<setdrawmode mode="face" />\n<setmkbound mk="0" />\n'
                                + sphere(_centre(2, (0.12, 0, 0.12), dp, 0.3), 0.0731) + "\n"
                                + '<setdrawmode mode="full" />\n' + fl1
                                + fill_el("fillpoint", 'x="0.12" y="0" z="0.12"', "void"),
        }
        # inside the enclosure: a fluid box (mk 0) and a boundary box (mk 1) for the mode rules
        inner = ('<setmkfluid mk="0" />\n' + box("solid", (0.02, -1, 0.02), (0.05, 2, 0.04)) + "\n"
                 + '<setmkbound mk="1" />\n' + box("solid", (0.12, -1, 0.02), (0.04, 2, 0.04)) + "\n")
        bd3 = '<setmkbound mk="3" />\n'
        seedv = 'x="0.1" y="0" z="0.1"'
        fboff = xyz("point", (0.027, -1, 0.033)) + "\n    " + xyz("size", (0.086, 2, 0.064))
        fboff2 = xyz("point", (0.023, -1, 0.037)) + "\n    " + xyz("size", (0.094, 2, 0.056))
        freedisc = ('<setmkbound mk="1" />\n<setfrdrawmode auto="true" />\n'
                    + cylinder((0.1, -1, 0.07), (0.1, 1, 0.07), 0.0333) + '\n<setfrdrawmode auto="false" />\n')
        col = lambda z0, h: box("solid", (0, -1, z0), (0.05, 2, h)) + "\n"   # noqa: E731
        cases2.update({
            # faces 0.3 / 0.7 dp off points at dp 0.01 (other offsets at the other dp)
            "fillbox-offfaces": encl + fl1 + fill_el("fillbox", 'x="0.07" y="0" z="0.07"', "void", fboff),
            "fillbox-offfaces2": encl + fl1 + fill_el("fillbox", 'x="0.07" y="0" z="0.07"', "void", fboff2),
            "fillbox-border-inner": encl + inner + bd3 + fill_el("fillbox", seedv, "border", fb),
            "fillpoint-border-fluid": encl + inner + bd3 + fill_el("fillpoint", seedv, "border | fluid"),
            "fillpoint-void-bound": encl + inner + bd3 + fill_el("fillpoint", seedv, "void | bound"),
            "fillpoint-fluid-seedfluid": encl + inner + bd3 + fill_el("fillpoint", 'x="0.04" y="0" z="0.04"',
                                                                      "void | fluid"),
            "fillpoint-seed-on-wall": encl + fl1 + fill_el("fillpoint", 'x="0" y="0" z="0.07"', "void"),
            # a free-drawn disc inside: a void fill leaves out the points within 0.75 dp of its
            # points, a bound fill seeded in it turns those into lattice points of the new mk
            "fillpoint-around-free": encl + freedisc + fl1 + fill_el("fillpoint", 'x="0.02" y="0" z="0.02"', "void"),
            "fillpoint-bound-free": encl + freedisc + fl1 + fill_el("fillpoint", 'x="0.1" y="0" z="0.07"', "bound"),
            # hswl: a boundary lid right above a fluid column adds one dp, a lid a point higher none;
            # a void point splits a column into two runs
            "hswl-lid": fl1 + col(0, 0.1) + '<setmkbound mk="1" />\n' + col(0.11, 0.02),
            "hswl-lid-gap": fl1 + col(0, 0.1) + '<setmkbound mk="1" />\n' + col(0.12, 0.02),
            "hswl-split-column": fl1 + col(0, 0.05) + col(0.08, 0.03),
        })
        for v, cmd in cases2.items():
            yield name_of("fill", v, 2, dp), 2, dp, case_xml(cmd, dim=2, dp=dp)
        # hswl with floating and moving bodies (mk 1): a floating body counts as fluid, a moving
        # one is a lid as a fixed one
        floating = ('<floatings>\n    <floating mkbound="1">\n        <massbody value="0.5" />\n'
                    '    </floating>\n</floatings>')
        motion = ('<motion>\n    <objreal ref="1">\n        <begin mov="1" start="0" />\n'
                  '        <mvrect id="1" duration="1">\n            <vel x="0" y="0" z="0" />\n'
                  '        </mvrect>\n    </objreal>\n</motion>')
        bodies = {
            "hswl-floating-on-fluid": (fl1 + col(0, 0.1) + '<setmkbound mk="1" />\n' + col(0.11, 0.02), floating),
            "hswl-floating-alone": ('<setmkbound mk="1" />\n' + col(0, 0.1), floating),
            "hswl-moving-lid": (fl1 + col(0, 0.1) + '<setmkbound mk="1" />\n' + col(0.11, 0.02), motion),
        }
        for v, (cmd, extra) in bodies.items():
            xml = case_xml(cmd, dim=2, dp=dp).replace("    </casedef>",
                                                      textwrap.indent(extra, " " * 8) + "\n    </casedef>")
            yield name_of("fill", v, 2, dp), 2, dp, xml
        p3, s3 = BOX3
        encl3 = '<setmkbound mk="0" />\n' + box("all", p3, s3) + "\n"
        seed3 = 'x="0.05" y="0.04" z="0.03"'
        fb3 = xyz("point", (0, 0, 0)) + "\n    " + xyz("size", (0.1, 0.08, 0.06))
        cases3 = {
            "fillbox-void": encl3 + fl1 + fill_el("fillbox", seed3, "void", fb3),
            "fillpoint-void": encl3 + fl1 + fill_el("fillpoint", seed3, "void"),
            "fillpoint-border": encl3 + '<setmkbound mk="3" />\n' + fill_el("fillpoint", seed3, "void | border"),
        }
        for v, cmd in cases3.items():
            yield name_of("fill", v, 3, dp), 3, dp, case_xml(cmd, dim=3, dp=dp)


def fam_matrix():
    for dp in DPS:
        p, s = BOX2
        sp = ((0, -1, 0), (0.1, 2, 0.06))
        c2 = (0.05, 0, 0.05)
        rot30 = '<move x="0.1" y="0" z="0.05" />\n<rotate ang="30" x="0" y="1" z="0" />\n<setmkbound mk="0" />\n'
        cases2 = {
            "move-box": '<move x="0.0123" y="0" z="0.0211" />\n<setmkbound mk="0" />\n' + box("solid", *sp),
            "scale-box": '<scale x="1.5" y="1" z="1.3" />\n<setmkbound mk="0" />\n' + box("all", *sp),
            "rotate30-box": '<move x="0.1" y="0" z="0.05" />\n<rotate ang="30" x="0" y="1" z="0" />\n'
                            '<setmkbound mk="0" />\n' + box("solid", *sp),
            "rotate45-faces": '<move x="0.1" y="0" z="0.05" />\n<rotate ang="45" x="0" y="1" z="0" />\n'
                              '<setmkbound mk="0" />\n' + box("all", *sp),
            "rotate90-box": '<move x="0.15" y="0" z="0.02" />\n<rotate ang="90" x="0" y="1" z="0" />\n'
                            '<setmkbound mk="0" />\n' + box("solid", *sp),
            "rotate-move-order": '<rotate ang="20" x="0" y="1" z="0" />\n<move x="0.05" y="0" z="0.1" />\n'
                                 '<setmkbound mk="0" />\n' + box("solid", *sp),
            # layers of a turned box: the box grown by v dp on its drawn sides, then turned
            "rotate30-layers-faces": rot30 + box("bottom | left | right", *sp, layers="0,1,2"),
            "rotate30-layers-neg": rot30 + box("bottom | left | right", *sp, layers="-1,0"),
            "rotate30-layers-solid": rot30 + box("solid", *sp, layers="1"),
            "rotate30-layers-all": rot30 + box("all", *sp, layers="0,1"),
            "rotate30-layers-solid-face": '<setdrawmode mode="face" />\n' + rot30 + box("solid", *sp, layers="0,1"),
            "matrixreset": '<move x="0.5" y="0" z="0.5" />\n<matrixreset />\n<setmkbound mk="0" />\n'
                           + box("solid", *sp),
            "matrixsave-load": '<move x="0.02" y="0" z="0.01" />\n<matrixsave />\n<move x="0.1" y="0" z="0.1" />\n'
                               '<setmkbound mk="0" />\n' + box("solid", *sp) + '\n<matrixload />\n<setmkbound mk="1" />\n'
                               + box("all", (0, -1, 0), (0.05, 2, 0.05)),
            "move-circle": '<move x="0.0311" y="0" z="0.0427" />\n<setmkbound mk="0" />\n' + sphere(c2, 0.04),
            "scale-circle": '<scale x="1.5" y="1.5" z="1.5" />\n<setmkbound mk="0" />\n' + sphere(c2, 0.03),
        }
        for v, cmd in cases2.items():
            yield name_of("matrix", v, 2, dp), 2, dp, case_xml(cmd, dim=2, dp=dp)
        sp3 = ((0, 0, 0), (0.06, 0.04, 0.03))
        cases3 = {
            "rotatez30-box": '<move x="0.05" y="0.02" z="0.03" />\n<rotate ang="30" x="0" y="0" z="1" />\n'
                             '<setmkbound mk="0" />\n' + box("solid", *sp3),
            "rotatex45-faces": '<move x="0.02" y="0.05" z="0.02" />\n<rotate ang="45" x="1" y="0" z="0" />\n'
                               '<setmkbound mk="0" />\n' + box("all", *sp3),
            "rotatez30-layers-solid-face": '<setdrawmode mode="face" />\n<move x="0.05" y="0.02" z="0.03" />\n'
                                           '<rotate ang="30" x="0" y="0" z="1" />\n<setmkbound mk="0" />\n'
                                           + box("solid", *sp3, layers="0,1"),
            "rotatez30-layers-faces": '<move x="0.05" y="0.02" z="0.03" />\n<rotate ang="30" x="0" y="0" z="1" />\n'
                                      '<setmkbound mk="0" />\n' + box("bottom | left | right | front | back", *sp3,
                                                                       layers="0,1"),
            "move-cyl": '<move x="0.0123" y="0.0234" z="0.0111" />\n<setmkbound mk="0" />\n'
                        + cylinder((0.04, 0.04, 0), (0.04, 0.04, 0.08), 0.03),
        }
        for v, cmd in cases3.items():
            yield name_of("matrix", v, 3, dp), 3, dp, case_xml(cmd, dim=3, dp=dp)


def fam_drawmode():
    for dp in DPS:
        for dim, (p, s) in ((2, BOX2), (3, BOX3)):
            for mode in ("face", "solid", "wire"):
                yield name_of("drawmode", f"box-{mode}", dim, dp), dim, dp, case_xml(
                    f'<setdrawmode mode="{mode}" />\n<setmkbound mk="0" />\n' + box("solid", p, s), dim=dim, dp=dp)
        # GenCase's box triangles: a long low box (the diagonal runs near its long sides), and a
        # box one cell across in x (no diagonal plane in solid mode)
        for mode in ("solid", "wire"):
            yield name_of("drawmode", f"box-long-{mode}", 3, dp), 3, dp, case_xml(
                f'<setdrawmode mode="{mode}" />\n<setmkbound mk="0" />\n'
                + box("solid", (0.0021, 0.0033, 0), (0.16, 0.04, 0.05)), dim=3, dp=dp)
        yield name_of("drawmode", "box-thin-solid", 3, dp), 3, dp, case_xml(
            '<setdrawmode mode="solid" />\n<setmkbound mk="0" />\n'
            + box("solid", (0.02, 0, 0), (0.002, 0.08, 0.06)), dim=3, dp=dp)


def fam_redraw():
    for dp in DPS:
        p, s = BOX2
        cases2 = {
            "fluid-then-tank": '<setmkfluid mk="0" />\n' + box("solid", (0, -1, 0), (0.1, 2, 0.1)) + "\n"
                               + '<setmkbound mk="0" />\n' + box("bottom | left | right", p, s),
            "void-cut": '<setmkbound mk="0" />\n' + box("solid", p, s) + "\n<setmkvoid />\n"
                        + box("solid", (0.05, -1, 0.04), (0.08, 2, 0.2)),
            "fluid-over-fluid": '<setmkfluid mk="0" />\n' + box("solid", (0, -1, 0), (0.12, 2, 0.1)) + "\n"
                                + '<setmkfluid mk="1" />\n' + box("solid", (0.06, -1, 0.05), (0.12, 2, 0.1)),
            "bound-over-bound": '<setmkbound mk="0" />\n' + box("solid", (0, -1, 0), (0.12, 2, 0.1)) + "\n"
                                + '<setmkbound mk="1" />\n' + box("all", (0.06, -1, 0.05), (0.12, 2, 0.1)),
            "circle-over-box": '<setmkbound mk="0" />\n' + box("solid", p, s) + "\n" + '<setmkfluid mk="2" />\n'
                               + sphere((0.1, 0, 0.1), 0.05),
        }
        for v, cmd in cases2.items():
            yield name_of("redraw", v, 2, dp), 2, dp, case_xml(cmd, dim=2, dp=dp)
        p3, s3 = BOX3
        yield name_of("redraw", "fluid-then-tank", 3, dp), 3, dp, case_xml(
            '<setmkfluid mk="0" />\n' + box("solid", (0, 0, 0), (0.05, 0.08, 0.04)) + "\n"
            + '<setmkbound mk="0" />\n' + box("bottom | left | right | front | back", p3, s3), dim=3, dp=dp)


def fam_mk():
    for dp in DPS:
        a = box("solid", (0, -1, 0), (0.05, 2, 0.05))
        b = box("solid", (0.1, -1, 0), (0.05, 2, 0.05))
        c = box("all", (0, -1, 0.1), (0.15, 2, 0.05))
        d = box("solid", (0.1, -1, 0.2), (0.05, 2, 0.05))
        yield name_of("mk", "several", 2, dp), 2, dp, case_xml(
            f'<setmkbound mk="2" />\n{a}\n<setmkbound mk="0" />\n{b}\n<setmkfluid mk="3" />\n{c}\n'
            f'<setmkbound mk="1" />\n{d}', dim=2, dp=dp)
        yield name_of("mk", "mkconfig", 2, dp), 2, dp, case_xml(
            f'<setmkbound mk="7" />\n{a}\n<setmkfluid mk="4" />\n{c}', dim=2, dp=dp,
            mkconfig='<mkconfig boundcount="50" fluidcount="5" />')
        yield name_of("mk", "high", 2, dp), 2, dp, case_xml(
            f'<setmkbound mk="239" />\n{a}\n<setmkfluid mk="8" />\n{c}', dim=2, dp=dp)


def fam_newvar():
    for dp in DPS:
        pre = '<newvarcte L="0.2" HT="0.15" />'
        yield name_of("newvar", "predef", 2, dp), 2, dp, case_xml(
            '<newvar W="L*0.5" />\n<setmkbound mk="0" />\n'
            + box("all", (0, -1, 0), ("#W", 2, "#HT")), dim=2, dp=dp, predefinition=pre)
        # a user variable named like one GenCase defines itself (H: the smoothing length)
        yield name_of("newvar", "builtin-H", 2, dp), 2, dp, case_xml(
            '<newvar W="L*0.5" />\n<setmkbound mk="0" />\n'
            + box("all", (0, -1, 0), ("#W", 2, "#H")), dim=2, dp=dp,
            predefinition='<newvarcte L="0.2" H="0.15" />')
        # GenCase's own variables after <definition>, no user variable of the same name
        yield name_of("newvar", "builtin-mass", 2, dp), 2, dp, case_xml(
            '<setmkbound mk="0" />\n'
            + box("all", (0, -1, 0), ("#MassBound*2+Data2D*0.01", 2, "#MassFluid+H*3+Data2DPosy")), dim=2, dp=dp)
        # a variable defined twice: GenCase refuses the case ("The variable 'W' already exists")
        yield name_of("newvar", "redefine", 2, dp), 2, dp, case_xml(
            '<newvar W="0.1" />\n<newvar W="0.2" />\n<setmkbound mk="0" />\n'
            + box("all", (0, -1, 0), ("#W", 2, 0.1)), dim=2, dp=dp)
        yield name_of("newvar", "dp-expr", 2, dp), 2, dp, case_xml(
            '<newvar n="7" />\n<setvar n="n+3" />\n<setmkbound mk="0" />\n'
            + box("bottom | left | right", ("#2*Dp", -1, "#Dp/2"), ("#n*Dp+0.001", 2, "#sqrt(2)*0.1")), dim=2, dp=dp)
        yield name_of("newvar", "posmin", 3, dp), 3, dp, case_xml(
            '<newvar a="PosMin_x+0.05" b="max(0.03,Dp*4)" />\n<setmkbound mk="0" />\n'
            + box("solid", ("#a", "#a", "#a"), ("#b", "#b*1.5", "#pow(b,1)")), dim=3, dp=dp)


def fam_shapeonly():
    for dp in DPS:
        yield name_of("shapeonly", "setshapemode", 2, dp), 2, dp, case_xml(
            '<setshapemode>actual | dp | bound</setshapemode>\n<setmkbound mk="0" />\n'
            + box("bottom | left | right", *BOX2), dim=2, dp=dp)
        yield name_of("shapeonly", "shapeout", 2, dp), 2, dp, case_xml(
            '<setmkbound mk="0" />\n' + box("bottom | left | right", *BOX2) + '\n<shapeout file="shape" />',
            dim=2, dp=dp)


def fam_polygon():
    for dp in DPS:
        tri = [(0.01, 0, 0.01), (0.15, 0, 0.02), (0.06, 0, 0.14)]
        quad = [(0.1, 0, 0.0), (0.2, 0, 0.1), (0.1, 0, 0.2), (0.0, 0, 0.1)]
        pent = [(0.1 + 0.08 * math.cos(math.radians(90 + 72 * k)), 0,
                 0.1 + 0.08 * math.sin(math.radians(90 + 72 * k))) for k in range(5)]
        for v, pts in (("triangle", tri), ("diamond", quad), ("pentagon", pent)):
            yield name_of("polygon", v, 2, dp), 2, dp, case_xml(
                '<setmkbound mk="0" />\n' + points_el("drawpolygon", pts), dim=2, dp=dp)
        base = [(0.01, 0.01, 0.0), (0.09, 0.02, 0.0), (0.04, 0.08, 0.0)]
        ex = '\n    <extrude x="0" y="0" z="0.06" />'
        yield name_of("extrude", "closed", 3, dp), 3, dp, case_xml(
            '<setmkbound mk="0" />\n' + points_el("drawextrude", base, ' closed="true"', ex), dim=3, dp=dp)
        yield name_of("extrude", "open", 3, dp), 3, dp, case_xml(
            '<setmkbound mk="0" />\n' + points_el("drawextrude", base, ' closed="false"', ex), dim=3, dp=dp)
        ex2 = '\n    <extrude x="0" y="2" z="0" />\n    <layers vdp="0,1" />'
        prof = [(0.0, -1, 0.15), (0.0, -1, 0.0), (0.1, -1, 0.0), (0.2, -1, 0.08)]
        yield name_of("extrude", "profile-layers", 2, dp), 2, dp, case_xml(
            '<setmkbound mk="0" />\n' + points_el("drawextrude", prof, ' closed="false"', ex2), dim=2, dp=dp)
        # triangle-based commands off the lattice planes (GenCase's snapped-triangle rule), a
        # concave and non-planar polygons (its triangulation), prisms and beaches (their fill)
        for v, dim, cmd in _polygon_more():
            yield name_of(v.split("_")[0], v.split("_")[1], dim, dp), dim, dp, case_xml(
                '<setmkbound mk="0" />\n' + cmd, dim=dim, dp=dp)


def _polygon_more():
    """(family_variant, dim, commands) of the extra polygon / extrude cases."""
    prism = [(0, 0, 0), (0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.05), (0.1, 0, 0.05), (0, 0.1, 0.05)]
    beach = [(0.0, 0.03, 0.1), (0.0, 0.03, 0.0), (0.1, 0.03, 0.0), (0.15, 0.03, 0.05)]
    below = [(x, -0.03, z) for x, _, z in beach]
    turn = '<move x="0.06" y="0.03" z="0.02" />\n<rotate ang="25" x="1" y="1" z="0.5" />\n'
    return [
        ("polygon_concave", 2, points_el("drawpolygon", [(0.0, 0, 0.0), (0.2, 0, 0.0), (0.2, 0, 0.15),
                                                         (0.1, 0, 0.04), (0.0, 0, 0.15)])),
        ("polygon_nonplanar-pentagon", 3, points_el("drawpolygon", [
            (0.0, 0.0, 0.0), (0.12, 0.02, 0.03), (0.14, 0.1, 0.06), (0.05, 0.13, 0.08), (-0.01, 0.07, 0.03)])),
        ("polygon_nonplanar-hexagon", 3, points_el("drawpolygon", [
            (0.0, 0.0, 0.02), (0.1, -0.01, 0.0), (0.16, 0.05, 0.05), (0.13, 0.12, 0.01), (0.05, 0.14, 0.07),
            (-0.02, 0.08, 0.03)])),
        ("polygon_tilted-triangle", 3, points_el("drawtriangle", [
            (0.01, 0.0, 0.01), (0.13, 0.03, 0.02), (0.04, 0.12, 0.09)])),
        ("polygon_nonplanar-quadri", 3, points_el("drawquadri", [
            (0.0, 0.0, 0.0), (0.12, 0.0, 0.03), (0.12, 0.1, 0.0), (0.0, 0.1, 0.05)])),
        ("polygon_line", 3, points_el("drawline", [(0.011, 0.023, 0.0), (0.15, 0.1, 0.13)])),
        ("polygon_prism-reversed", 3, points_el("drawprism", [prism[i] for i in (2, 1, 0, 5, 4, 3)])),
        ("polygon_prism-face", 3, '<setdrawmode mode="face" />\n' + points_el("drawprism", prism)),
        ("polygon_prism-solid", 3, '<setdrawmode mode="solid" />\n' + points_el("drawprism", prism)),
        # filled with the points strictly inside its five planes (not the snapped mesh's inside)
        ("polygon_prism-turned", 3, '<move x="0.05" y="0.05" z="0.02" />\n<rotate ang="25" x="1" y="1" z="0" />\n'
         + points_el("drawprism", prism)),
        ("polygon_beach", 3, points_el("drawbeach", beach)),
        ("polygon_beach-below", 3, points_el("drawbeach", below)),
        ("polygon_beach-mask5", 3, points_el("drawbeach", beach, ' mask="5"')),
        ("polygon_beach-mask1", 2, points_el("drawbeach", [(0, -1, 0.1), (0, -1, 0), (0.1, -1, 0), (0.2, -1, 0.05)],
                                             ' mask="1"')),
        ("polygon_nonplanar-quad", 3, points_el("drawpolygon", [
            (0.0, 0.0, 0.0), (0.13, 0.01, 0.05), (0.14, 0.12, 0.0), (0.01, 0.11, 0.06)])),
        ("polygon_turned-box-faces", 3, turn + box("left | top | front", (0, 0, 0), (0.07, 0.05, 0.04))),
        ("polygon_turned-box-solid", 3, turn + box("solid", (0, 0, 0), (0.07, 0.05, 0.04))),
        # a solid turned box is two prisms split by the plane of corners 1, 2, 5, 6 (its band
        # reaches past the box near edges 1-5 and 2-6, not past the bottom and top faces)
        ("polygon_turned-box-solid-b", 3, '<move x="0.0623" y="0.0777" z="0.0521" />\n'
         '<rotate ang="61.994" x="0.161" y="-0.147" z="1" />\n'
         + box("solid", (0, 0, 0), (0.0515, 0.056, 0.0775))),
        ("polygon_turned-box-solid-c", 3, '<move x="0.0727" y="0.0557" z="0.058" />\n'
         '<rotate ang="57.194" x="-0.259" y="1" z="0.038" />\n'
         + box("solid", (0, 0, 0), (0.0568, 0.0674, 0.0748))),
        ("polygon_turned-box-solid", 2, '<move x="0.0539" y="0" z="0.0583" />\n<rotate ang="74.387" x="0" y="1" z="0" />\n'
         + box("solid", (0, -1, 0), (0.035, 2, 0.0558))),
        ("extrude_closed-turned-layers", 3, '<move x="0.05" y="0.02" z="0.03" />\n'
         '<rotate ang="35" x="1" y="0" z="0" />\n'
         + points_el("drawextrude", [(0.01, 0.01, 0.0), (0.09, 0.02, 0.0), (0.04, 0.08, 0.0)], ' closed="true"',
                     '\n    <extrude x="0" y="0" z="0.06" />\n    <layers vdp="0,1,-1" />')),
    ]


def fam_state():
    for dp in DPS:
        b0 = box("solid", (0, -1, 0), (0.05, 2, 0.05))
        yield name_of("state", "setactive", 2, dp), 2, dp, case_xml(
            '<setmkbound mk="0" />\n<setactive drawpoints="false" />\n' + box("all", *BOX2)
            + '\n<setactive drawpoints="true" />\n' + b0, dim=2, dp=dp)
        lists = ('<list name="step">\n    <move x="0.06" y="0" z="0.03" />\n    '
                 + box("solid", (0, -1, 0), (0.04, 2, 0.02)).replace("\n", "\n    ") + "\n</list>")
        yield name_of("state", "runlist-times", 2, dp), 2, dp, case_xml(
            '<setmkbound mk="0" />\n<runlist name="step" times="3" />', dim=2, dp=dp, lists=lists)
        yield name_of("state", "resetdraw", 2, dp), 2, dp, case_xml(
            '<setdrawmode mode="face" />\n<resetdraw />\n<setmkbound mk="0" />\n' + box("solid", *BOX2),
            dim=2, dp=dp)
        # <resetdraw /> also resets the matrix and forgets the mk
        yield name_of("state", "resetdraw-matrix", 2, dp), 2, dp, case_xml(
            '<move x="0.05" y="0" z="0.05" />\n<resetdraw />\n'
            '<setdrawmode mode="full" />\n<setmkbound mk="0" />\n' + box("solid", *BOX2) + "\n"
            + fluid_block(2, dp, PMIN[2]), dim=2, dp=dp, fluid=False)
        yield name_of("state", "resetdraw-mk", 2, dp), 2, dp, case_xml(
            '<setmkbound mk="0" />\n<resetdraw />\n' + box("solid", *BOX2) + "\n" + fluid_block(2, dp, PMIN[2]),
            dim=2, dp=dp, fluid=False)


def fam_constants():
    variants = {
        "hdp": dict(hdp=1.5),
        "speedsound": dict(speedsound=50),
        "coefsound": dict(coefsound=10),
        "gravity": dict(g=-5),
        "rhop0-gamma-coefh": dict(rhop0=1025, gamma=5, coefh=1.2),
    }
    for dp in DPS:
        for v, kw in variants.items():
            for dim, (p, s) in ((2, BOX2), (3, BOX3)):
                if dim == 3 and v not in ("hdp", "rhop0-gamma-coefh"):
                    continue
                yield name_of("constants", v, dim, dp), dim, dp, case_xml(
                    '<setmkbound mk="0" />\n' + box("bottom | left | right", p, s), dim=dim, dp=dp,
                    consts=constants(dim, **kw))


def fam_free():
    """Free drawing (``setfrdrawmode auto="true"``): points off the lattice (FSI2's cylinder)."""
    for dp in DPS:
        disc = cylinder((0.1, -1, 0.1), (0.1, 1, 0.1), 0.05)
        yield name_of("free", "disc", 2, dp), 2, dp, case_xml(
            '<setmkbound mk="0" />\n<setfrdrawmode auto="true" />\n' + disc + '\n<setfrdrawmode auto="false" />',
            dim=2, dp=dp)
        yield name_of("free", "disc-over-box", 2, dp), 2, dp, case_xml(
            '<setmkfluid mk="1" />\n' + box("solid", (0, -1, 0), (0.2, 2, 0.2)) + '\n<setmkbound mk="0" />\n'
            '<setfrdrawmode auto="true" />\n' + disc + '\n<setfrdrawmode auto="false" />', dim=2, dp=dp)
        def fr(c):
            return '<setmkbound mk="0" />\n<setfrdrawmode auto="true" />\n' + c + '\n<setfrdrawmode auto="false" />'
        # a radius of at most 0.75 dp draws the centre only (0.7 dp at dp 0.01)
        yield name_of("free", "disc-tiny", 2, dp), 2, dp, case_xml(
            fr(cylinder((0.1234, -1, 0.1111), (0.1234, 1, 0.1111), 0.007)), dim=2, dp=dp)
        # hswl: a free disc just above a fluid box's top is its lid when its lowest point's nearest
        # lattice point is the one over the top (0.45 dp above it at dp 0.01), not at 0.67 dp
        for v, zc in (("disc-lid-near", 0.1478), ("disc-lid-half", 0.1483), ("disc-lid-far", 0.15)):
            yield name_of("free", v, 2, dp), 2, dp, case_xml(
                '<setmkfluid mk="1" />\n' + box("solid", (0, -1, 0), (0.2, 2, 0.1)) + "\n<setmkbound mk=\"1\" />\n"
                + fr(cylinder((0.1, -1, zc), (0.1, 1, zc), 0.0333)), dim=2, dp=dp)
        # hswl of free-drawn fluid: each free point stands for the lattice points within 0.75 dp
        for v, r in (("disc-fluid", 0.0333), ("disc-fluid-wide", 0.034)):
            yield name_of("free", v, 2, dp), 2, dp, case_xml(
                '<setmkfluid mk="1" />\n<setfrdrawmode auto="true" />\n'
                + cylinder((0.1234, -1, 0.1), (0.1234, 1, 0.1), r) + '\n<setfrdrawmode auto="false" />', dim=2, dp=dp)
        # 3-D: equal axial steps (a length of no whole dp), where the rings start (axis z, oblique)
        for v, (p1, p2, r) in {"cyl3d-z": ((0.1, 0.1, 0.02), (0.1, 0.1, 0.075), 0.0333),
                               "cyl3d-x-reversed": ((0.075, 0.1, 0.1), (0.02, 0.1, 0.1), 0.0333),
                               "cyl3d-oblique": ((0.05, 0.06, 0.07), (0.1, 0.09, 0.12), 0.0233)}.items():
            yield name_of("free", v, 3, dp), 3, dp, case_xml(fr(cylinder(p1, p2, r)), dim=3, dp=dp)


def fam_refused():
    """Commands or forms sphflex does not support (it refuses the case): kept to measure them."""
    for dp in DPS:
        cases2 = {
            "drawbeach": points_el("drawbeach", [(0, -1, 0.1), (0, -1, 0), (0.1, -1, 0), (0.2, -1, 0.05)]),
            "drawprism": points_el("drawprism", [(0, -1, 0), (0.1, -1, 0), (0, -1, 0.1),
                                                 (0, 1, 0), (0.1, 1, 0), (0, 1, 0.1)]),
            "drawline": points_el("drawline", [(0.01, 0, 0.02), (0.17, 0, 0.11)]),
            "drawpoints": points_el("drawpoints", [(0.01, 0, 0.02), (0.05, 0, 0.05), (0.1234, 0, 0.0987)]),
            "drawtriangle": points_el("drawtriangle", [(0.01, 0, 0.01), (0.15, 0, 0.02), (0.06, 0, 0.14)]),
            "drawquadri": points_el("drawquadri", [(0.1, 0, 0.0), (0.2, 0, 0.1), (0.1, 0, 0.2), (0.0, 0, 0.1)]),
            "drawcircle": '<drawcircle radius="0.05">\n    <point x="0.1" y="0" z="0.1" />\n</drawcircle>',
            "layers-star": box("bottom | left | right", *BOX2, layers="1,-1*,2*"),
            "redraw": box("solid", *BOX2) + '\n<setmkbound mk="1" />\n<redraw mkbound="0" />',
            "redrawbox": box("solid", *BOX2) + '\n<setmkbound mk="1" />\n<redrawbox>\n    '
                         '<point x="0.05" y="-1" z="0.05" />\n    <size x="0.05" y="2" z="0.05" />\n</redrawbox>',
        }
        for v, cmd in cases2.items():
            yield name_of("refused", v, 2, dp), 2, dp, case_xml('<setmkbound mk="0" />\n' + cmd, dim=2, dp=dp)
        cases3 = {
            "drawprism": points_el("drawprism", [(0, 0, 0), (0.1, 0, 0), (0, 0.1, 0),
                                                 (0, 0, 0.05), (0.1, 0, 0.05), (0, 0.1, 0.05)]),
            "drawellipsoid": '<drawellipsoid radius="0.04">\n    <point x="0.06" y="0.06" z="0.06" />\n'
                             '    <point x="0.04" y="0.03" z="0.02" />\n</drawellipsoid>',
        }
        for v, cmd in cases3.items():
            yield name_of("refused", v, 3, dp), 3, dp, case_xml('<setmkbound mk="0" />\n' + cmd, dim=3, dp=dp)


def ellipsoid(f1, f2, r):
    return f'<drawellipsoid radius="{num(r)}">\n    {xyz("point", f1)}\n    {xyz("point", f2)}\n</drawellipsoid>'


def fam_cmds():
    """Commands supported since the ``refused`` family measured them: drawellipsoid (foci and the
    sum of distances), drawpoint(s) (lattice and free), redraw / redrawbox filters, and layer
    offsets whose faces fall half way between lattice planes (GenCase's arithmetic decides)."""
    for dp in DPS:
        e_full = ellipsoid((0.06, 0.06, 0.02), (0.1, 0.06, 0.1), 0.13)
        e_off = ellipsoid((0.0613, 0.0571, 0.0234), (0.0813, 0.0771, 0.1017), 0.1334)
        cases3 = {
            ("ellipsoid", "full"): e_full,
            ("ellipsoid", "face"): '<setdrawmode mode="face" />\n' + e_full,
            ("ellipsoid", "solid"): '<setdrawmode mode="solid" />\n' + e_off,
            ("ellipsoid", "wire"): '<setdrawmode mode="wire" />\n' + e_full,
            ("ellipsoid", "off"): e_off,
            ("ellipsoid", "rotate"): '<rotate ang="30" x="0" y="0" z="1" />\n' + e_off,
            ("points", "lattice"): points_el("drawpoints", [(0.01, 0.02, 0.03), (0.0234, 0.0456, 0.0789),
                                                            (0.12, 0.11, 0.1), (0.4, 0.1, 0.1)]),
            ("layers", "tie-top-1.5"): box("top", *BOX3, layers="1.5"),
            ("layers", "tie-right-minus0.5"): box("right", *BOX3, layers="-0.5"),
            ("layers", "tie-back-2.5"): box("back", *BOX3, layers="2.5"),
            ("layers", "tie-all-half"): box("all", *BOX3, layers="0.5,1.5"),
        }
        for (fam, v), cmd in cases3.items():
            yield name_of(fam, v, 3, dp), 3, dp, case_xml('<setmkbound mk="0" />\n' + cmd, dim=3, dp=dp)
        p, s = BOX2
        fluid_box = '<setmkfluid mk="3" />\n' + box("solid", (0, -1, 0.17), (0.2, 2, 0.06)) + "\n"
        rbox = ('<redrawbox{a}>\n    <point x="0.0531" y="-1" z="0.0467" />\n'
                '    <size x="0.0823" y="2" z="0.1611" />\n</redrawbox>')
        free = ('<setmkbound mk="7" />\n<setfrdrawmode auto="true" />\n'
                + points_el("drawpoints", [(0.2534, 0, 0.2511), (0.2034, 0.0004, 0.2011)])
                + '\n<setfrdrawmode auto="false" />\n')
        cases2 = {
            ("ellipsoid", "ellipse"): '<setmkbound mk="0" />\n' + ellipsoid((0.0612, 0.0037, 0.0231),
                                                                              (0.1834, -0.0021, 0.1523), 0.2112),
            ("points", "lattice"): '<setmkbound mk="0" />\n' + points_el(
                "drawpoints", [(0.01, 0, 0.02), (0.05, 0, 0.25), (0.01, 0, 0.02), (0.1234, 0.003, 0.0987),
                               (0.15, 0.006, 0.15), (-0.2, 0, 0.1)]),
            ("points", "free"): free,
            ("redraw", "cmd-none"): '<setmkbound mk="0" />\n' + box("solid", p, s) + '\n<setmkbound mk="1" />\n<redraw />',
            ("redraw", "cmd-mkfluid"): '<setmkbound mk="0" />\n' + box("solid", p, s) + "\n" + fluid_box
                                       + '<setmkbound mk="1" />\n<redraw mkfluid="3" />',
            ("redraw", "cmd-void"): '<setmkbound mk="0" />\n' + box("solid", p, s) + "\n" + fluid_box
                                    + '<setmkvoid />\n<redraw mkbound="0" />',
            ("redraw", "box-none"): '<setmkbound mk="0" />\n' + box("solid", p, (0.1, 2, 0.1)) + "\n" + fluid_box
                                    + '<setmkbound mk="1" />\n' + rbox.format(a=""),
            ("redraw", "box-mkbound"): '<setmkbound mk="0" />\n' + box("solid", p, s) + "\n" + fluid_box
                                       + '<setmkbound mk="1" />\n' + rbox.format(a=' mkbound="0"'),
            ("redraw", "cmd-free"): free + '<setmkbound mk="1" />\n<redraw mkbound="7" />',
        }
        for (fam, v), cmd in cases2.items():
            yield name_of(fam, v, 2, dp), 2, dp, case_xml(cmd, dim=2, dp=dp)


def _tris_el(pts, idx):
    pe = "\n".join("        " + xyz("point", q) for q in pts)
    te = "\n".join(f'        <triangle x="{a}" y="{b}" z="{c}" />' for a, b, c in idx)
    return f"<drawtriangles>\n    <points>\n{pe}\n    </points>\n    <triangles>\n{te}\n    </triangles>\n</drawtriangles>"


def fam_more():
    """Commands measured by helper ``more``: drawlines, setlinebegin / drawlineto,
    drawtriangles, drawtrianglesfan / strip, drawpyramid (fill, draw modes, mask),
    setmknextbound / setmknextfluid, text variables, printf, and degenerate lines and triangles;
    <delvar> (GenCase v5.0 refuses it) and a text-variable refusal."""
    poly = [(0.011, 0.023, 0.0), (0.15, 0.1, 0.13), (0.02, 0.14, 0.05), (0.12, 0.01, 0.15)]
    tet = [(0.011, 0.013, 0.012), (0.15, 0.02, 0.013), (0.03, 0.14, 0.02), (0.05, 0.06, 0.15)]
    tet_out = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (2, 0, 3)]
    apex_first = [tet[3], tet[0], tet[1], tet[2]]
    pent = [(0.07, 0.05, 0.14), (0.0, 0.0, 0.0), (0.15, 0.02, 0.0), (0.16, 0.1, 0.0), (0.1, 0.16, 0.0),
            (0.01, 0.12, 0.0)]
    quad_off = [(0.0512, 0.0634, 0.1523), (0.0033, 0.0021, 0.0044), (0.1517, 0.0234, 0.0044),
                (0.1426, 0.1537, 0.0044), (0.0219, 0.1613, 0.0044)]
    nonplanar = [tet[3], tet[0], tet[1], (0.14, 0.15, 0.0), tet[2]]
    concave_np = [(0.06, 0.07, 0.16), (0.0, 0.0, 0.01), (0.15, 0.02, 0.0), (0.06, 0.04, 0.02), (0.13, 0.15, 0.0),
                  (0.01, 0.12, 0.02)]
    # a flat base on the tilted plane z = 0.02 + 0.3 x + 0.2 y whose snapped points are not coplanar
    tilted = [(0.06, 0.05, 0.19), (0.003, 0.004, 0.0217), (0.153, 0.012, 0.0683), (0.147, 0.148, 0.0937),
              (0.011, 0.137, 0.0507)]
    fan5 = [(0.02, 0.02, 0.03), (0.15, 0.03, 0.01), (0.13, 0.09, 0.06), (0.08, 0.14, 0.1), (0.01, 0.12, 0.12)]
    strip6 = [(0.0, 0.02, 0.0), (0.01, 0.12, 0.02), (0.07, 0.01, 0.05), (0.08, 0.13, 0.06), (0.15, 0.02, 0.1),
              (0.14, 0.14, 0.12)]
    wire, face, solid = ('<setdrawmode mode="%s" />\n' % m for m in ("wire", "face", "solid"))
    lineto = ('<setlinebegin x="0.011" y="0.023" z="0" />\n<move x="0.02" y="0" z="0" />\n'
              '<drawlineto x="0.15" y="0.1" z="0.13" />\n<move x="0" y="0.01" z="0" />\n'
              '<drawlineto x="0.02" y="0.14" z="0.05" />')
    cases3 = {
        "lines": points_el("drawlines", poly),
        "lines-repeated-point": points_el("drawlines", [poly[0], poly[0], poly[1], poly[2]]),
        "lineto": lineto,
        "lineto-nobegin": '<rotate ang="30" x="0" y="0" z="1" />\n<drawlineto x="0.15" y="0.1" z="0.13" />',
        "triangles": _tris_el(tet, tet_out),
        "triangles-wire": wire + _tris_el(tet, tet_out),
        "triangles-degenerate": _tris_el([(0.0, 0.01, 0.02), (0.05, 0.01, 0.02), (0.1, 0.01, 0.02), (0.03, 0.1, 0.1)],
                                         [(0, 1, 2), (0, 3, 3), (0, 1, 3)]),
        "fan": points_el("drawtrianglesfan", fan5),
        "fan-wire": wire + points_el("drawtrianglesfan", fan5),
        "strip": points_el("drawtrianglesstrip", strip6),
        "strip-solid": solid + points_el("drawtrianglesstrip", strip6),
        "pyramid": points_el("drawpyramid", apex_first),
        "pyramid-reversed": points_el("drawpyramid", [tet[3], tet[0], tet[2], tet[1]]),
        "pyramid-face": face + points_el("drawpyramid", apex_first),
        "pyramid-solid": solid + points_el("drawpyramid", apex_first),
        "pyramid-mask": points_el("drawpyramid", apex_first, ' mask="1 | 3"'),
        "pyramid-mask16": points_el("drawpyramid", apex_first, ' mask="16"'),
        "pyramid-solid-mask": solid + points_el("drawpyramid", apex_first, ' mask="2"'),
        "pyramid-pentagon": points_el("drawpyramid", pent),
        "pyramid-solid-pentagon": solid + points_el("drawpyramid", pent),
        "pyramid-wire-pentagon": wire + points_el("drawpyramid", pent),
        "pyramid-quad-off": points_el("drawpyramid", quad_off),
        "pyramid-nonplanar": points_el("drawpyramid", nonplanar),
        "pyramid-concave-nonplanar": points_el("drawpyramid", concave_np),
        "pyramid-solid-tilted": solid + points_el("drawpyramid", tilted),
        "triangle-wire": wire + points_el("drawtriangle", tet[:3]),
        "degenerate-triangle": points_el("drawtriangle", [(0.0, 0.01, 0.02), (0.05, 0.01, 0.02), (0.1, 0.01, 0.02)]),
        "degenerate-line": points_el("drawline", [poly[1], poly[1]]),
    }
    # fillprism: on-lattice prism, an off-lattice one with vertical walls, reversed, seed outside,
    # a bound wall across it, filling the void inside a drawn prism, non-planar snapped walls
    pr_on = [(0.0, 0.0, 0.0), (0.15, 0.0, 0.0), (0.0, 0.12, 0.0), (0.0, 0.0, 0.1), (0.15, 0.0, 0.1), (0.0, 0.12, 0.1)]
    tri = [(0.0033, 0.0021), (0.1517, 0.0234), (0.0219, 0.1613)]
    pr_off = [(x, y, 0.0044) for x, y in tri] + [(x, y, 0.1044) for x, y in tri]
    pr_np = [(0.003, 0.002, 0.004), (0.153, 0.006, 0.002), (0.004, 0.124, 0.006), (0.003, 0.004, 0.104),
             (0.154, 0.003, 0.103), (0.002, 0.125, 0.105)]

    def fillprism(p, seed=(0.03, 0.03, 0.05), mode="void"):
        return (f'<setmkfluid mk="1" />\n<fillprism x="{num(seed[0])}" y="{num(seed[1])}" z="{num(seed[2])}">\n'
                + "\n".join("    " + xyz("point", q) for q in p) + f"\n    <modefill>{mode}</modefill>\n</fillprism>")
    cases3.update({
        "fillprism": fillprism(pr_on),
        "fillprism-off": fillprism(pr_off),
        "fillprism-reversed": fillprism([pr_off[i] for i in (2, 1, 0, 5, 4, 3)]),
        "fillprism-seed-outside": fillprism(pr_off, seed=(0.13, 0.1, 0.05)),
        "fillprism-wall": box("solid", (0.06, -0.05, -0.05), (0.01, 0.3, 0.3)) + "\n" + fillprism(pr_off),
        "fillprism-in-drawn": face + points_el("drawprism", pr_off) + "\n" + fillprism(pr_off),
        "fillprism-nonplanar": fillprism(pr_np),
        # draw mode wire of the older faceted commands: their edges
        "wire-quadri": wire + '<rotate ang="20" x="1" y="1" z="0" />\n' + points_el(
            "drawquadri", [(0.0, 0.0, 0.0), (0.12, 0.0, 0.03), (0.12, 0.1, 0.0), (0.0, 0.1, 0.05)]),
        "wire-hexagon": wire + points_el("drawpolygon", [(0.0, 0.0, 0.02), (0.1, -0.01, 0.0), (0.16, 0.05, 0.05),
                                                         (0.13, 0.12, 0.01), (0.05, 0.14, 0.07), (-0.02, 0.08, 0.03)]),
        "wire-prism": wire + points_el("drawprism", pr_off),
        "wire-extrude-closed": wire + points_el("drawextrude", [(0.01, 0.01, 0.0), (0.09, 0.02, 0.0), (0.04, 0.08, 0.0)],
                                                ' closed="true"', '\n    <extrude x="0" y="0.01" z="0.06" />'),
        "wire-beach": wire + points_el("drawbeach", [(0.0, 0.03, 0.1), (0.0, 0.03, 0.0), (0.1, 0.03, 0.0),
                                                     (0.15, 0.03, 0.05)]),
    })
    b2 = [box("solid", (x, -1, 0.0), (0.03, 2, 0.03)) for x in (0.0, 0.06, 0.12, 0.18, 0.24)]
    prof = [(0.01, 0, 0.02), (0.15, 0, 0.11), (0.21, 0, 0.03), (0.27, 0, 0.2)]
    cases2 = {
        "lines": '<setmkbound mk="0" />\n' + points_el("drawlines", prof),
        "lineto": '<setmkbound mk="0" />\n<setlinebegin x="0.01" y="0" z="0.02" />\n'
                  '<drawlineto x="0.15" y="0" z="0.11" />\n<drawlineto x="0.21" y="0" z="0.03" />',
        "fan": '<setmkbound mk="0" />\n' + points_el("drawtrianglesfan", prof),
        "mknext": '<setmknextbound next="true" />\n' + b2[0] + '\n<setmkbound mk="5" />\n'
                  '<setmknextbound next="true" />\n' + b2[1] + '\n<setmknextbound next="false" />\n'
                  '<setmknextbound next="false" />\n' + b2[2] + '\n<setmkfluid mk="3" />\n'
                  '<setmknextfluid next="true" />\n' + b2[3] + '\n<setmknextbound next="true" />\n' + b2[4],
        "mknext-void": '<setmkbound mk="4" />\n<setmkvoid />\n<setmknextbound next="true" />\n' + b2[0]
                       + '\n<setmknextauto auto="false" />\n' + b2[1],
        "mknext-range": '<setmkbound mk="0" />\n<setmknextbound next="false" />\n' + b2[0],
        "strvar": '<newvarstrcte T1="Hello" T2="bye" _print="1" />\n<newvar a="3" />\n'
                  '<newvarstr T3="[T1][T2]_[Dp]_[a]" _rem="text" />\n<setvarstr T3="[T1]x" />\n'
                  '<printf text="T3 is [T3]\\n next line" />\n<printf if="Dp>1" text="not printed" />\n'
                  '<setmkbound mk="0" />\n' + b2[0],
        "strvar-constant": '<newvarstrcte T1="Hello" />\n<setvarstr T1="x" />\n<setmkbound mk="0" />\n' + b2[0],
        "strvar-number": '<newvarstr T1="0.05" />\n<newvar a="T1" />\n<setmkbound mk="0" />\n' + b2[0],
        "delvar": '<newvar a="0.02" />\n<delvar vars="a" />\n<setmkbound mk="0" />\n' + b2[0],
    }
    for dp in DPS:
        for v, cmd in cases3.items():
            yield name_of("more", v, 3, dp), 3, dp, case_xml('<setmkbound mk="0" />\n' + cmd, dim=3, dp=dp)
        for v, cmd in cases2.items():
            yield name_of("more", v, 2, dp), 2, dp, case_xml(cmd, dim=2, dp=dp)

def fam_default():
    """No <setdrawmode> at all: GenCase's default draw mode."""
    for dp in DPS:
        cases = {
            (2, "box-solid"): box("solid", *BOX2),
            (2, "box-all"): box("all", *BOX2),
            (3, "box-solid"): box("solid", *BOX3),
            (3, "sphere"): sphere(_centre(3, (0.06, 0.06, 0.06), dp, 0.3), 0.0417),
            (2, "circle"): sphere(_centre(2, (0.12, 0, 0.12), dp, 0.3), 0.0731),
            (3, "cyl"): cylinder((0.06, 0.06, 0), (0.06, 0.06, 0.1), 0.03),
        }
        for (dim, v), cmd in cases.items():
            yield name_of("default", v, dim, dp), dim, dp, case_xml(
                '<setmkbound mk="0" />\n' + cmd, dim=dim, dp=dp, drawmode=None)
        # the default holds inside a named <list> too
        lists = '<list name="shapes">\n    <setmkbound mk="0" />\n    ' + box("solid", *BOX2).replace("\n", "\n    ") + "\n</list>"
        yield name_of("default", "list-box-solid", 2, dp), 2, dp, case_xml(
            '<runlist name="shapes" />', dim=2, dp=dp, drawmode=None, lists=lists)


# -- held-out cases: whole cases of the kind users write (issue 17's "further held-out cases") --

def _hcase(geometry, *, dp, pmin, pmax, consts=None, mkconfig='<mkconfig boundcount="240" fluidcount="9" />',
           predefinition="", pointref=True, extra_casedef="", special=""):
    """A user-style case: the geometry text (lists and the main list) as written, the definition
    with ``pointmin`` / ``pointmax`` given as XML text, optional motion / floatings / initials
    (``extra_casedef``) and ``<special>`` (flexstrucs)."""
    pre = f"<predefinition>\n{textwrap.indent(predefinition, '    ')}\n</predefinition>\n" if predefinition else ""
    pref = "\n    <pointref x=\"0\" y=\"0\" z=\"0\" />" if pointref else ""
    geom = (f"{pre}<definition dp=\"{dp}\">{pref}\n    <pointmin {pmin} />\n    <pointmax {pmax} />\n</definition>\n"
            f"<commands>\n{textwrap.indent(geometry.strip(), '    ')}\n</commands>")
    casedef = (f"{consts or _hconsts()}\n{mkconfig}\n<geometry>\n{textwrap.indent(geom, '    ')}\n</geometry>"
               + (f"\n{extra_casedef.strip()}" if extra_casedef else ""))
    spec = f"\n        <special>\n{textwrap.indent(special.strip(), '            ')}\n        </special>" if special else ""
    return f"""<?xml version="1.0" encoding="UTF-8" ?>
<case>
    <casedef>
{textwrap.indent(casedef, '        ')}
    </casedef>
    <execution>{spec}
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="1" />
            <parameter key="Visco" value="0.01" />
            <parameter key="TimeMax" value="1" />
            <parameter key="TimeOut" value="0.01" />
        </parameters>
    </execution>
</case>
"""


def _hconsts(coefh="1.0", rhopgradient=None, hswl=None, speedsystem=None, rhop0="1000", hdp=None, coefsound="20",
             speedsound=None, gamma="7"):
    lines = ['<gravity x="0" y="0" z="-9.81" />', f'<rhop0 value="{rhop0}" />']
    if rhopgradient is not None:
        lines.append(f'<rhopgradient value="{rhopgradient}" />')
    lines.append(f'<hswl value="{hswl}" auto="false" />' if hswl is not None else '<hswl value="0" auto="true" />')
    lines.append(f'<gamma value="{gamma}" />')
    lines.append(f'<speedsystem value="{speedsystem}" auto="false" />' if speedsystem is not None
                 else '<speedsystem value="0" auto="true" />')
    lines.append(f'<coefsound value="{coefsound}" />')
    lines.append(f'<speedsound value="{speedsound}" auto="false" />' if speedsound is not None
                 else '<speedsound value="0" auto="true" />')
    lines.append(f'<hdp value="{hdp}" />' if hdp is not None else f'<coefh value="{coefh}" />')
    lines.append('<cflnumber value="0.2" />')
    return "<constantsdef>\n" + "\n".join("    " + ln for ln in lines) + "\n</constantsdef>"


def _hbox(fill, p, s=None, e=None, layers=None):
    """A <drawbox> as users write it: ``size`` or ``endpoint``; coordinates as text or numbers."""
    def t(v):
        return v if isinstance(v, str) else num(v)
    lay = f'\n    <layers vdp="{layers}" />' if layers is not None else ""
    tag, q = ("size", s) if s is not None else ("endpoint", e)
    return (f"<drawbox>\n    <boxfill>{fill}</boxfill>\n"
            f'    <point x="{t(p[0])}" y="{t(p[1])}" z="{t(p[2])}" />\n'
            f'    <{tag} x="{t(q[0])}" y="{t(q[1])}" z="{t(q[2])}" />{lay}\n</drawbox>')


def _main(body, drawmode="full"):
    dm = f'<setdrawmode mode="{drawmode}" />\n' if drawmode else ""
    return f"<mainlist>\n{textwrap.indent(dm + body.strip(), '    ')}\n</mainlist>"


def _motion(ref, mv):
    return (f'<motion>\n    <objreal ref="{ref}">\n        <begin mov="1" start="0" />\n'
            f"{textwrap.indent(mv.strip(), '        ')}\n    </objreal>\n</motion>")


FLEX_BODY = """<flexstrucs>
    <flexstrucbody mkbound="{mkb}" mkclamp="{mkc}">
        <density value="1000" />
        <youngmod value="1.4e6" />
        <poissratio value="0.4" />
        <constitmodel value="{cm}" />
        <hgfactor value="0.1" />
    </flexstrucbody>
</flexstrucs>"""


def fam_heldout():
    """Whole cases of the kinds users write (the issue's held-out test), each at one dp: tanks with
    layered walls, pools with obstacles, wave tanks with beaches, wavemakers, sloshing, dam breaks,
    fills inside drawn containers, moved / rotated / scaled shapes, domains off the lattice,
    several mk blocks, constants in their auto / given forms, initials, floatings, flexstrucs."""
    P2 = 'x="{0}" y="0" z="{1}"'
    cases = []

    def add(v, dim, dp, xml):
        cases.append((name_of("heldout", v, dim, dp), dim, dp, xml))

    # 1 2-D tank with layered walls, fluid column, endpoint style
    dp = 0.01
    add("tank-layers", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), e=(0.3, 1, 0.25)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), e=(0.8, 1, 0.5), layers="0,1,2")),
        dp=dp, pmin=P2.format(-0.1, -0.1), pmax=P2.format(0.9, 0.6)))
    # 2 3-D tank with two layers, dp 0.0137
    dp = 0.0137
    add("tank-layers", 3, dp, _hcase(_main(
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.3, 0.2, 0.2),
                                           layers="0,1") + "\n"
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.12, 0.2, 0.1))),
        dp=dp, pmin='x="-0.05" y="-0.05" z="-0.05"', pmax='x="0.35" y="0.25" z="0.3"', consts=_hconsts("0.866025")))
    # 3 3-D pool with a cylinder and a sphere standing in the water
    dp = 0.02
    add("pool-cyl-sphere", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.6, 0.4, 0.2)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.6, 0.4, 0.3)) + "\n"
        '<setmkbound mk="1" />\n<drawcylinder radius="0.05">\n    <point x="0.2" y="0.2" z="0" />\n'
        '    <point x="0.2" y="0.2" z="0.25" />\n</drawcylinder>\n'
        '<setmkbound mk="2" />\n<drawsphere radius="0.06">\n    <point x="0.42" y="0.17" z="0.1" />\n</drawsphere>'),
        dp=dp, pmin='x="-0.1" y="-0.1" z="-0.1"', pmax='x="0.7" y="0.5" z="0.4"', consts=_hconsts("1.2")))
    # 4 2-D flag behind a cylinder (Turek-Hron like), the plate a flexible structure clamped to it
    dp = 0.008
    add("flag-cylinder", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.8, 2, 0.41)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("top | bottom", (-0.05, -1, 0), s=(0.9, 2, 0.41), layers="0,1,2") + "\n"
        '<setmkbound mk="1" />\n<drawcylinder radius="0.05">\n    <point x="0.2" y="-1" z="0.2" />\n'
        '    <point x="0.2" y="1" z="0.2" />\n</drawcylinder>\n'
        '<setmkbound mk="2" />\n' + _hbox("solid", (0.24, -1, 0.19), s=(0.35, 2, 0.02))),
        dp=dp, pmin=P2.format(-0.1, -0.05), pmax=P2.format(0.9, 0.46),
        extra_casedef=_motion(2, '<mvnull id="1" />'), special=FLEX_BODY.format(mkb=2, mkc=1, cm=1)))
    # 5 3-D bars in a box (several mk blocks)
    dp = 0.0137
    bars = "".join(f'<setmkbound mk="{k + 1}" />\n' + _hbox("solid", (0.05 + 0.07 * k, 0.04, 0), s=(0.03, 0.12, 0.15))
                   + "\n" for k in range(3))
    add("bars-box", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.25, 0.2, 0.1)) + "\n" + bars
        + '<setmkbound mk="0" />\n' + _hbox("all", (0, 0, 0), s=(0.25, 0.2, 0.2))),
        dp=dp, pmin='x="-0.02" y="-0.02" z="-0.02"', pmax='x="0.27" y="0.22" z="0.22"', consts=_hconsts("0.866025")))
    # 6 2-D wave tank with a drawbeach
    dp = 0.01
    add("wavetank-beach", 2, dp, _hcase(_main(
        '<setmkbound mk="0" />\n<drawbeach>\n    <point x="0" y="-1" z="0.3" />\n    <point x="0" y="-1" z="0" />\n'
        '    <point x="1.2" y="-1" z="0" />\n    <point x="2" y="-1" z="0.25" />\n    <point x="2" y="-1" z="0.4" />\n'
        '</drawbeach>\n<setmkfluid mk="0" />\n<fillbox x="0.5" y="0" z="0.1">\n    <modefill>void</modefill>\n'
        '    <point x="0.01" y="-1" z="0.005" />\n    <size x="1.98" y="2" z="0.2" />\n</fillbox>'),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(2.05, 0.45)))
    # 7 3-D wave tank with a drawprism slope
    dp = 0.02
    add("wavetank-prism", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(1.0, 0.2, 0.12)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(1.0, 0.2, 0.25)) + "\n"
        '<drawprism>\n    <point x="0.5" y="0" z="0" />\n    <point x="1" y="0" z="0" />\n    <point x="1" y="0" z="0.2" />\n'
        '    <point x="0.5" y="0.2" z="0" />\n    <point x="1" y="0.2" z="0" />\n    <point x="1" y="0.2" z="0.2" />\n'
        '</drawprism>'),
        dp=dp, pmin='x="-0.05" y="-0.05" z="-0.05"', pmax='x="1.05" y="0.25" z="0.3"', consts=_hconsts("0.866025")))
    # 8 2-D wave tank with a drawpolygon slope, dp 0.0137
    dp = 0.0137
    add("wavetank-polygon", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(1.0, 2, 0.15)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left", (0, -1, 0), s=(1.2, 2, 0.3), layers="0,1") + "\n"
        '<drawpolygon>\n    <point x="0.6" y="0" z="0" />\n    <point x="1.2" y="0" z="0" />\n'
        '    <point x="1.2" y="0" z="0.25" />\n</drawpolygon>'),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(1.25, 0.35)))
    # 9 2-D piston wavemaker (moving mk 10)
    dp = 0.01
    add("piston", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0.05, -1, 0), s=(1.5, 2, 0.2)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | right", (0, -1, 0), s=(1.6, 2, 0.35)) + "\n"
        '<setmkbound mk="10" />\n' + _hbox("solid", (0.02, -1, 0.01), s=(0.02, 2, 0.33))),
        dp=dp, pmin=P2.format(-0.2, -0.05), pmax=P2.format(1.65, 0.4),
        mkconfig='<mkconfig boundcount="240" fluidcount="9" />',
        extra_casedef=_motion(10, '<mvrectsinu id="1" duration="10">\n    <freq x="1" y="0" z="0" />\n'
                                  '    <ampl x="0.05" y="0" z="0" />\n    <phase x="0" y="0" z="0" />\n</mvrectsinu>')))
    # 10 2-D sloshing tank (the whole tank rotates)
    dp = 0.008
    add("sloshing", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.6, 2, 0.093)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("all", (0, -1, 0), s=(0.6, 2, 0.3), layers="0,1")),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.65, 0.35),
        extra_casedef=_motion(0, '<mvrotsinu id="1" duration="10" anglesunits="degrees">\n'
                                 '    <axisp1 x="0.3" y="-1" z="0.15" />\n    <axisp2 x="0.3" y="1" z="0.15" />\n'
                                 '    <freq v="0.6" />\n    <ampl v="4" />\n    <phase v="0" />\n</mvrotsinu>')))
    # 11 3-D dam break with an obstacle
    dp = 0.02
    add("dambreak-obstacle", 3, dp, _hcase(_main(
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(1.6, 0.67, 0.4)) + "\n"
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0.0, 0, 0), s=(0.4, 0.67, 0.3)) + "\n"
        '<setmkbound mk="1" />\n' + _hbox("solid", (0.9, 0.24, 0), s=(0.12, 0.12, 0.45))),
        dp=dp, pmin='x="-0.05" y="-0.05" z="-0.05"', pmax='x="1.65" y="0.72" z="0.6"', consts=_hconsts("1.0")))
    # 12 2-D fillbox of fluid inside a drawn container with an inner wall
    dp = 0.01
    add("fillbox-container", 2, dp, _hcase(_main(
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.5, 2, 0.4)) + "\n"
        + _hbox("solid", (0.25, -1, 0), s=(0.02, 2, 0.15)) + "\n"
        '<setmkfluid mk="1" />\n<fillbox x="0.1" y="0" z="0.05">\n    <modefill>void</modefill>\n'
        '    <point x="0" y="-1" z="0" />\n    <size x="0.5" y="2" z="0.2" />\n</fillbox>'),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.55, 0.45)))
    # 13 3-D fillpoint inside a drawn cylinder (a can)
    dp = 0.0137
    add("fillpoint-can", 3, dp, _hcase(_main(
        '<setmkbound mk="0" />\n<drawcylinder radius="0.08" mask="2">\n    <point x="0.1" y="0.1" z="0" />\n'
        '    <point x="0.1" y="0.1" z="0.15" />\n</drawcylinder>\n'
        '<setmkfluid mk="0" />\n<fillpoint x="0.1" y="0.1" z="0.05">\n    <modefill>void</modefill>\n</fillpoint>'),
        dp=dp, pmin='x="0" y="0" z="-0.02"', pmax='x="0.2" y="0.2" z="0.2"', consts=_hconsts("0.866025")))
    # 14 2-D shapes under move / rotate / scale (the matrix), with matrixreset
    dp = 0.01
    add("matrix-shapes", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.2, 2, 0.1)) + "\n"
        '<setmkbound mk="1" />\n<move x="0.3" y="0" z="0.05" />\n' + _hbox("solid", (0, -1, 0), s=(0.1, 2, 0.05)) + "\n"
        '<scale x="1.5" y="1" z="2" />\n<drawsphere radius="0.03">\n    <point x="0.05" y="0" z="0.08" />\n</drawsphere>\n'
        '<matrixreset />\n<setmkbound mk="2" />\n<rotate ang="90" x="0" y="1" z="0" />\n'
        + _hbox("solid", (0.3, -1, 0.05), s=(0.1, 2, 0.02)) + "\n<matrixreset />\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.6, 2, 0.4))),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.65, 0.45)))
    # 15-18 negative coordinates: pointmin below zero, boxes whose faces sit half a dp
    # below / above lattice points (the cylinder helper's suspicion about halves below zero)
    for dp, v in ((0.01, "negative-halves"), (0.008, "negative-halves"), (0.0137, "negative-halves")):
        h = dp / 2
        add(v, 2, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (-0.3 + 3 * dp + h, -1, -0.2 + 3 * dp + h), s=(0.1, 2, 0.1)) + "\n"
            '<setmkbound mk="0" />\n' + _hbox("solid", (-0.3 - h, -1, -0.2 - h), s=(0.05, 2, 0.03)) + "\n"
            '<setmkbound mk="1" />\n' + _hbox("solid", (-0.3 + 20 * dp - h, -1, -0.2 + 20 * dp - h), e=(-0.3 + 25 * dp + h, 1, -0.2 + 24 * dp + h)) + "\n"
            '<setmkbound mk="2" />\n' + _hbox("left | bottom", (-0.3 - 1.5 * dp, -1, -0.2 - 1.5 * dp), s=(0.2, 2, 0.15))),
            dp=num(dp), pmin=P2.format(-0.3, -0.2), pmax=P2.format(0.1, 0.2)))
    dp = 0.01
    add("negative-halves", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (-0.15, -0.15, -0.15), s=(0.06, 0.06, 0.06)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("solid", (-0.205, -0.205, -0.205), s=(0.03, 0.03, 0.03)) + "\n"
        '<setmkbound mk="1" />\n' + _hbox("solid", (-0.085, -0.095, -0.105), e=(-0.045, -0.055, -0.065))),
        dp=dp, pmin='x="-0.2" y="-0.2" z="-0.2"', pmax='x="0" y="0" z="0"', consts=_hconsts("0.866025")))
    # 19 pointmax not a multiple of dp, shapes running past it, pointmin off zero
    dp = 0.0137
    add("pmax-off", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0.013, -1, 0.013), s=(0.25, 2, 0.2)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.4173, 2, 0.3)) + "\n"
        '<setmkbound mk="1" />\n' + _hbox("solid", (0.35, -1, 0.2), s=(0.3, 2, 0.3))),
        dp=dp, pmin=P2.format(-0.0231, -0.0172), pmax=P2.format(0.4173, 0.3111)))
    # 20 small dp 0.0033: a 2-D column against a wall
    dp = 0.0033
    add("small-dp", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.1, 2, 0.12)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.3, 2, 0.2), layers="0,1")),
        dp=dp, pmin=P2.format(-0.01, -0.01), pmax=P2.format(0.31, 0.21)))
    # 21 several mk blocks drawn out of order (block order), fluid in two mk
    dp = 0.01
    add("mk-order", 2, dp, _hcase(_main(
        '<setmkbound mk="5" />\n' + _hbox("solid", (0.3, -1, 0), s=(0.05, 2, 0.05)) + "\n"
        '<setmkfluid mk="2" />\n' + _hbox("solid", (0.0, -1, 0.0), s=(0.1, 2, 0.1)) + "\n"
        '<setmkbound mk="1" />\n' + _hbox("solid", (0.2, -1, 0), s=(0.05, 2, 0.08)) + "\n"
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0.11, -1, 0.0), s=(0.07, 2, 0.1)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.5, 2, 0.3))),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.55, 0.35)))
    # 22-23 rhopgradient 3 and 2, hswl / speedsystem given or auto, coefsound, hdp
    dp = 0.01
    tank = ('<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.2, 2, 0.15)) + "\n"
            + _hbox("solid", (0.3, -1, 0), s=(0.1, 2, 0.05)) + "\n"
            '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.5, 2, 0.3)))
    add("rhopgradient3", 2, dp, _hcase(_main(tank), dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.55, 0.35),
                                       consts=_hconsts(rhopgradient=3, coefsound="15", hdp="1.3")))
    add("rhopgradient2-given", 2, dp, _hcase(_main(tank), dp=dp, pmin=P2.format(-0.05, -0.05),
                                             pmax=P2.format(0.55, 0.35),
                                             consts=_hconsts(rhopgradient=2, hswl="0.2", speedsystem="2.5",
                                                             rhop0="997", gamma="7.2")))
    # 24 initials: a velocity of the fluid
    add("initials", 2, dp, _hcase(_main(tank), dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.55, 0.35),
                                  extra_casedef='<initials>\n    <velocity mkfluid="0" x="0.5" y="0" z="0" />\n'
                                                '</initials>'))
    # 25 3-D flexible plate clamped to the floor in a tank
    dp = 0.02
    add("flexstruc-plate", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.3, 0.3, 0.25)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.8, 0.3, 0.4), layers="0,1") + "\n"
        '<setmkbound mk="1" />\n' + _hbox("solid", (0.5, 0.05, -0.04), s=(0.04, 0.2, 0.04)) + "\n"
        '<setmkbound mk="2" />\n' + _hbox("solid", (0.5, 0.05, 0.0), s=(0.04, 0.2, 0.2))),
        dp=dp, pmin='x="-0.06" y="-0.06" z="-0.06"', pmax='x="0.86" y="0.36" z="0.5"', consts=_hconsts("0.866025"),
        extra_casedef=_motion(2, '<mvnull id="1" />'), special=FLEX_BODY.format(mkb=2, mkc=1, cm=3)))
    # 26 named lists, runlist, newvar expressions, no setdrawmode (default mode)
    dp = 0.01
    lists = ('<list name="walls">\n    <setmkbound mk="0" />\n    <drawbox>\n        <boxfill>bottom | left | right</boxfill>\n'
             '        <point x="0" y="-1" z="0" />\n        <size x="#L" y="2" z="#HT" />\n    </drawbox>\n</list>\n'
             '<list name="water">\n    <setmkfluid mk="0" />\n    <drawbox>\n        <boxfill>solid</boxfill>\n'
             '        <point x="#Dp" y="-1" z="#Dp" />\n        <size x="#L/3" y="2" z="#HT*0.6" />\n    </drawbox>\n</list>\n')
    add("lists-newvar-default", 2, dp, _hcase(
        lists + '<mainlist>\n    <newvar L="0.45" HT="0.25" />\n    <runlist name="water" />\n    <runlist name="walls" />\n'
        '    <newvar L2="#L/2" />\n    <setmkbound mk="1" />\n    <move x="#L+L2" y="0" z="0" />\n    <runlist name="walls" />\n'
        '</mainlist>', dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.75, 0.35), pointref=False))
    # 27 a floating box in a tank
    dp = 0.01
    add("floating-box", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.6, 2, 0.2)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.6, 2, 0.4)) + "\n"
        '<setmkbound mk="5" />\n' + _hbox("solid", (0.25, -1, 0.17), s=(0.1, 2, 0.06))),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.65, 0.45),
        extra_casedef='<floatings>\n    <floating mkbound="5" rhopbody="500" />\n</floatings>'))
    # 28 3-D tank of ~20,000 particles with a pipe (masked cylinder)
    dp = 0.015
    add("big-pipe", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.45, 0.3, 0.1)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.45, 0.3, 0.2)) + "\n"
        '<setmkbound mk="3" />\n<drawcylinder radius="0.06" mask="1">\n    <point x="0" y="0.15" z="0.14" />\n'
        '    <point x="0.45" y="0.15" z="0.14" />\n</drawcylinder>'),
        dp=dp, pmin='x="-0.03" y="-0.03" z="-0.03"', pmax='x="0.48" y="0.33" z="0.25"', consts=_hconsts("0.866025")))
    # 29 a falling drop (a fluid sphere in 2-D) over a shallow layer
    dp = 0.008
    add("drop", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.4, 2, 0.05)) + "\n"
        '<setmkfluid mk="1" />\n<drawsphere radius="0.04">\n    <point x="0.2" y="0" z="0.2" />\n</drawsphere>\n'
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.4, 2, 0.3), layers="0,1,2")),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.45, 0.35)))
    # 30 2-D dam break with a layered obstacle box and face mode drawing
    dp = 0.0137
    add("dambreak-layered-obstacle", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), e=(0.3, 1, 0.3)) + "\n"
        '<setmkbound mk="1" />\n' + _hbox("all", (0.6, -1, 0), e=(0.7, 1, 0.1), layers="0,1") + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), e=(1.0, 1, 0.5), layers="0,-1")),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(1.05, 0.55)))
    # 31 2-D wave tank: piston + drawbeach + fillbox, mk-numbered motion, speedsystem given
    dp = 0.008
    add("piston-beach", 2, dp, _hcase(_main(
        '<setmkbound mk="0" />\n<drawbeach>\n    <point x="0" y="-1" z="0.25" />\n    <point x="0" y="-1" z="0" />\n'
        '    <point x="0.7" y="-1" z="0" />\n    <point x="1.2" y="-1" z="0.2" />\n    <point x="1.2" y="-1" z="0.3" />\n'
        '</drawbeach>\n<setmkbound mk="1" />\n' + _hbox("solid", (0.05, -1, 0.01), s=(0.016, 2, 0.24)) + "\n"
        '<setmkfluid mk="0" />\n<fillbox x="0.4" y="0" z="0.05">\n    <modefill>void</modefill>\n'
        '    <point x="0.07" y="-1" z="0.004" />\n    <size x="1.1" y="2" z="0.12" />\n</fillbox>'),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(1.25, 0.35),
        consts=_hconsts(speedsystem="1.5"),
        extra_casedef=_motion(1, '<mvrectsinu id="1" duration="10">\n    <freq x="1.2" y="0" z="0" />\n'
                                 '    <ampl x="0.03" y="0" z="0" />\n    <phase x="0" y="0" z="0" />\n</mvrectsinu>')))
    # 32 3-D sphere scaled into an ellipsoid, a rotated cylinder in a box
    dp = 0.0137
    add("matrix-3d", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.2, 0.2, 0.06)) + "\n"
        '<setmkbound mk="1" />\n<move x="0.1" y="0.1" z="0.12" />\n<scale x="1.5" y="1" z="0.8" />\n'
        '<drawsphere radius="0.04">\n    <point x="0" y="0" z="0" />\n</drawsphere>\n<matrixreset />\n'
        '<setmkbound mk="2" />\n<move x="0.05" y="0.05" z="0.15" />\n<rotate ang="30" x="0" y="0" z="1" />\n'
        '<drawcylinder radius="0.02">\n    <point x="0" y="0" z="0" />\n    <point x="0.1" y="0" z="0" />\n</drawcylinder>\n'
        '<matrixreset />\n<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.2, 0.2, 0.22))),
        dp=dp, pmin='x="-0.02" y="-0.02" z="-0.02"', pmax='x="0.22" y="0.22" z="0.24"', consts=_hconsts("0.866025")))
    # 33 3-D sloshing tank with a baffle, rotating motion about y, dp 0.008
    dp = 0.008
    add("sloshing-baffle", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.2, 0.05, 0.06)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("all", (0, 0, 0), s=(0.2, 0.05, 0.12)) + "\n"
        + _hbox("solid", (0.096, 0, 0), s=(0.008, 0.05, 0.04))),
        dp=dp, pmin='x="-0.01" y="-0.01" z="-0.01"', pmax='x="0.21" y="0.06" z="0.13"', consts=_hconsts("0.866025"),
        extra_casedef=_motion(0, '<mvrotsinu id="1" duration="10" anglesunits="degrees">\n'
                                 '    <axisp1 x="0.1" y="0" z="0.06" />\n    <axisp2 x="0.1" y="1" z="0.06" />\n'
                                 '    <freq v="1" />\n    <ampl v="5" />\n    <phase v="0" />\n</mvrotsinu>')))
    # 34 2-D flexible flap clamped on a floor, dp 0.0033 region-limited
    dp = 0.005
    add("flexstruc-flap", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.1, 2, 0.14)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.4, 2, 0.2), layers="0,1,2") + "\n"
        '<setmkbound mk="1" />\n' + _hbox("solid", (0.2, -1, -0.015), s=(0.01, 2, 0.015)) + "\n"
        '<setmkbound mk="2" />\n' + _hbox("solid", (0.2, -1, 0.0), s=(0.01, 2, 0.08))),
        dp=dp, pmin=P2.format(-0.02, -0.02), pmax=P2.format(0.42, 0.25),
        extra_casedef=_motion(2, '<mvnull id="1" />'), special=FLEX_BODY.format(mkb=2, mkc=1, cm=1)))
    # 35-36 spheres under a non-uniform scale (the centre moves, the radius stays)
    for dp in (0.01, 0.008):
        add("scaled-sphere", 3, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.2, 0.2, 0.05)) + "\n"
            '<setmkbound mk="1" />\n<move x="0.02" y="0.01" z="0.03" />\n<scale x="2" y="1.3" z="0.5" />\n'
            '<drawsphere radius="0.0437">\n    <point x="0.04" y="0.07" z="0.2" />\n</drawsphere>\n'
            '<setdrawmode mode="face" />\n<drawsphere radius="0.031">\n    <point x="0.06" y="0.1" z="0.08" />\n'
            '</drawsphere>\n<matrixreset />\n<setdrawmode mode="full" />\n'
            '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.2, 0.2, 0.2))),
            dp=dp, pmin='x="-0.02" y="-0.02" z="-0.02"', pmax='x="0.22" y="0.22" z="0.22"', consts=_hconsts("0.866025")))
    # 37 a circle under a scale below 1 about an off-lattice centre, layered, dp 0.0137
    dp = 0.0137
    add("scaled-circle", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.3, 2, 0.08)) + "\n"
        '<setmkbound mk="1" />\n<scale x="0.6" y="1" z="0.45" />\n<drawsphere radius="0.0611">\n'
        '    <point x="0.2533" y="0" z="0.3717" />\n</drawsphere>\n<scale x="1.2" y="1" z="0.7" />\n'
        '<setmkbound mk="2" />\n<drawsphere radius="0.05">\n    <point x="0.5" y="0" z="0.3" />\n    <layers vdp="0,1" />\n'
        '</drawsphere>\n<matrixreset />\n<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.5, 2, 0.3))),
        dp=dp, pmin=P2.format(-0.03, -0.03), pmax=P2.format(0.53, 0.33)))
    # 38-39 box faces half a dp (exactly, binary dp) below pointmin: halves away from zero there
    for dp in (0.125, 0.0625):
        body = '<setmkfluid mk="0" />\n' + _hbox("solid", (0.5, -1, 0.5), e=(0.8, 1, 0.8)) + "\n"
        for k, (t, fill) in enumerate(((-0.4, "solid"), (-0.45, "solid"), (-0.5, "solid"), (0.0, "solid"),
                                       (-0.5, "right | top"), (-0.45, "right | bottom"))):
            z0 = -0.75 + 0.25 * k
            body += f'<setmkbound mk="{k}" />\n' + _hbox(fill, (-1 - 3 * dp, -1, z0), e=(-1 + t * dp, 1, z0 + 0.125)) + "\n"
        for k, t in enumerate((-0.5, -0.45, 0.5)):
            body += f'<setmkbound mk="{k + 6}" />\n' + _hbox("left | top", (-1 + t * dp, -1, 0.25 * k - 0.5), s=(0.25, 2, 0.2)) + "\n"
        add("face-halves-below-pmin", 2, dp, _hcase(_main(body), dp=num(dp), pmin=P2.format(-1, -1), pmax=P2.format(1, 1)))
    # 40-41 shapes wholly outside the domain (a cropped domain): GenCase skips them silently
    dp = 0.01
    add("outside-shapes", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.2, 2, 0.1)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.5, 2, 0.3)) + "\n"
        '<setmkbound mk="1" />\n' + _hbox("solid", (0.7, -1, 0), s=(0.1, 2, 0.1)) + "\n"
        '<setmkbound mk="2" />\n<drawsphere radius="0.04">\n    <point x="0.2" y="0" z="-0.2" />\n</drawsphere>\n'
        '<setmkbound mk="3" />\n<drawpolygon>\n    <point x="-0.3" y="0" z="0" />\n    <point x="-0.2" y="0" z="0" />\n'
        '    <point x="-0.2" y="0" z="0.1" />\n</drawpolygon>\n'
        '<setmkbound mk="4" />\n' + _hbox("solid", (0.3, -1, 0.0), s=(0.05, 2, 0.05))),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.55, 0.35)))
    dp = 0.02
    add("outside-shapes", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.2, 0.2, 0.1)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.3, 0.2, 0.2)) + "\n"
        '<setmkbound mk="1" />\n<drawcylinder radius="0.03">\n    <point x="0.1" y="0.5" z="0" />\n'
        '    <point x="0.1" y="0.5" z="0.2" />\n</drawcylinder>\n'
        '<setmkbound mk="2" />\n<drawsphere radius="0.05">\n    <point x="0.15" y="0.1" z="0.1" />\n</drawsphere>'),
        dp=dp, pmin='x="-0.04" y="-0.04" z="-0.04"', pmax='x="0.34" y="0.24" z="0.24"', consts=_hconsts("0.866025")))
    # second batch
    # 42 2-D tank drawn as an open extrusion (as the FSI examples), a gate, fluid behind it
    dp = 0.01
    add("extrude-tank-gate", 2, dp, _hcase(_main(
        '<setmkbound mk="0" />\n<drawextrude closed="false">\n    <point x="0" y="-1" z="0.4" />\n'
        '    <point x="0" y="-1" z="0" />\n    <point x="0.8" y="-1" z="0" />\n    <point x="0.8" y="-1" z="0.4" />\n'
        '    <extrude x="0" y="2" z="0" />\n    <layers vdp="0,1" />\n</drawextrude>\n'
        '<setmkbound mk="1" />\n' + _hbox("solid", (0.3, -1, 0.01), s=(0.03, 2, 0.35)) + "\n"
        '<setmkfluid mk="0" />\n<fillbox x="0.1" y="0" z="0.1">\n    <modefill>void</modefill>\n'
        '    <point x="0" y="-1" z="0" />\n    <size x="0.3" y="2" z="0.25" />\n</fillbox>'),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.85, 0.45),
        extra_casedef=_motion(1, '<mvrect id="1" duration="0.2">\n    <vel x="0" y="0" z="1" />\n</mvrect>')))
    # 43 3-D cylindrical tank (mask hides the lid) with layers, fillpoint fluid inside
    dp = 0.0137
    add("cylinder-tank-fill", 3, dp, _hcase(_main(
        '<setmkbound mk="0" />\n<drawcylinder radius="0.1" mask="2">\n    <point x="0" y="0" z="0" />\n'
        '    <point x="0" y="0" z="0.15" />\n    <layers vdp="0,1" />\n</drawcylinder>\n'
        '<setmkfluid mk="0" />\n<fillbox x="0" y="0" z="0.03">\n    <modefill>void</modefill>\n'
        '    <point x="-0.12" y="-0.12" z="0" />\n    <size x="0.24" y="0.24" z="0.08" />\n</fillbox>'),
        dp=dp, pmin='x="-0.14" y="-0.14" z="-0.03"', pmax='x="0.14" y="0.14" z="0.2"', consts=_hconsts("0.866025")))
    # 44 2-D hollow ball (layered circle) full of fluid, a drop hitting a wall
    dp = 0.008
    add("hollow-ball", 2, dp, _hcase(_main(
        '<setmkbound mk="0" />\n' + _hbox("bottom", (-0.2, -1, -0.1), s=(0.4, 2, 0.3), layers="0,1") + "\n"
        '<setmkbound mk="1" />\n<drawsphere radius="0.06">\n    <point x="0" y="0" z="0.08" />\n    <layers vdp="0,1" />\n'
        '</drawsphere>\n<setmkfluid mk="0" />\n<fillpoint x="0" y="0" z="0.08">\n    <modefill>void</modefill>\n</fillpoint>'),
        dp=dp, pmin=P2.format(-0.22, -0.12), pmax=P2.format(0.22, 0.22)))
    # 45 3-D hollow sphere with fluid inside, face draw mode
    dp = 0.01
    add("hollow-sphere", 3, dp, _hcase(_main(
        '<setmkbound mk="0" />\n<setdrawmode mode="face" />\n<drawsphere radius="0.07">\n    <point x="0.1" y="0.1" z="0.1" />\n'
        '</drawsphere>\n<setmkfluid mk="0" />\n<fillpoint x="0.1" y="0.1" z="0.1">\n    <modefill>void</modefill>\n</fillpoint>',
        drawmode=None),
        dp=dp, pmin='x="0" y="0" z="0"', pmax='x="0.2" y="0.2" z="0.2"', consts=_hconsts("0.866025")))
    # 46 matrixsave / matrixload, a row of piles by runlist, redraw of part of the fluid
    dp = 0.01
    lists = ('<list name="pile">\n    ' + _hbox("solid", (0, -1, 0), s=(0.02, 2, 0.2)).replace("\n", "\n    ")
             + '\n    <move x="0.07" y="0" z="0" />\n</list>')
    add("piles-redraw", 2, dp, _hcase(
        lists + "\n" + _main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.6, 2, 0.12)) + "\n"
            '<setmkbound mk="1" />\n<matrixsave />\n<move x="0.2" y="0" z="0" />\n<runlist name="pile" times="4" />\n'
            '<matrixload />\n<setmkfluid mk="2" />\n<redrawbox mkfluid="0">\n    <point x="0" y="-1" z="0" />\n'
            '    <size x="0.1" y="2" z="0.2" />\n</redrawbox>\n'
            '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.6, 2, 0.3))),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.65, 0.35)))
    # 47 predefinition newvarcte with expressions and Dp, reversed endpoint, speedsound given
    dp = 0.0137
    add("newvarcte-reversed", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", ("#L*0.5", -1, "#TH*0.5"), e=("#Dp", 1, "#Dp")) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=("#L", 2, "#TH"), layers="0,1,2")),
        dp=dp, pmin=P2.format(-0.0411, -0.0411), pmax=P2.format(0.6611, 0.3511),
        predefinition='<newvarcte L="0.62" TH="0.31" />', consts=_hconsts(speedsound="40")))
    # 48 2-D boxes with y = 0 and size y = 0 (2-D users' other style), solid draw mode
    dp = 0.01
    add("flat-y", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0.01, 0, 0.01), s=(0.2, 0, 0.15)) + "\n"
        '<setmkbound mk="0" />\n<setdrawmode mode="solid" />\n' + _hbox("solid", (0.3, 0, 0), s=(0.05, 0, 0.1)) + "\n"
        '<setdrawmode mode="full" />\n' + _hbox("bottom | left | right", (0, 0, 0), s=(0.4, 0, 0.3))),
        dp=dp, pmin=P2.format(-0.02, -0.02), pmax=P2.format(0.42, 0.32)))
    # 49 3-D fine dp 0.0033 corner of a tank
    dp = 0.0033
    add("small-dp", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.04, 0.03, 0.04)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | front", (0, 0, 0), s=(0.08, 0.05, 0.06), layers="0,1")),
        dp=dp, pmin='x="-0.01" y="-0.01" z="-0.01"', pmax='x="0.09" y="0.06" z="0.07"', consts=_hconsts("0.866025")))
    # 50 3-D tank turned 90 degrees about z, a floating sphere
    dp = 0.02
    add("turned90-floating", 3, dp, _hcase(_main(
        '<setmkbound mk="0" />\n<move x="0.3" y="0" z="0" />\n<rotate ang="-90" x="0" y="0" z="1" />\n'
        + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.4, 0.3, 0.2)) + "\n"
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.4, 0.3, 0.1)) + "\n<matrixreset />\n"
        '<setmkbound mk="3" />\n<drawsphere radius="0.04">\n    <point x="0.15" y="0.2" z="0.12" />\n</drawsphere>'),
        dp=dp, pmin='x="-0.05" y="-0.05" z="-0.05"', pmax='x="0.35" y="0.45" z="0.25"', consts=_hconsts("0.866025"),
        extra_casedef='<floatings>\n    <floating mkbound="3">\n        <massbody value="0.1" />\n    </floating>\n</floatings>'))
    # 51 fillbox modes: full and border, two seeds, rhopgradient 3
    dp = 0.01
    add("fillbox-modes", 2, dp, _hcase(_main(
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.6, 2, 0.3)) + "\n"
        + _hbox("solid", (0.28, -1, 0), s=(0.04, 2, 0.2)) + "\n"
        '<setmkfluid mk="0" />\n<fillbox x="0.1" y="0" z="0.05">\n    <modefill>void</modefill>\n'
        '    <point x="0" y="-1" z="0" />\n    <size x="0.3" y="2" z="0.15" />\n</fillbox>\n'
        '<setmkbound mk="2" />\n<fillbox x="0.45" y="0" z="0.05">\n    <modefill>border</modefill>\n'
        '    <point x="0.32" y="-1" z="0" />\n    <size x="0.28" y="2" z="0.1" />\n</fillbox>'),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.65, 0.35), consts=_hconsts(rhopgradient=3)))
    # 52 3-D drawpoints of fluid and a drawline of boundary, a wall with negative layers
    dp = 0.02
    add("points-line-neglayers", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0.02, 0.02, 0.02), s=(0.1, 0.1, 0.1)) + "\n"
        '<setmkfluid mk="1" />\n<drawpoints>\n    <point x="0.3" y="0.1" z="0.2" />\n    <point x="0.31" y="0.1" z="0.25" />\n'
        '</drawpoints>\n<setmkbound mk="1" />\n<drawline>\n    <point x="0.05" y="0.2" z="0.3" />\n    <point x="0.35" y="0.05" z="0.3" />\n'
        '</drawline>\n<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.4, 0.3, 0.35), layers="0,-1")),
        dp=dp, pmin='x="-0.03" y="-0.03" z="-0.03"', pmax='x="0.43" y="0.33" z="0.4"', consts=_hconsts("0.866025")))
    # 53 wave tank with a realistic beach profile (drawbeach along the floor) and fluid above
    dp = 0.01
    add("beach-profile", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(1.5, 2, 0.2)) + "\n"
        '<setmkbound mk="0" />\n<drawbeach>\n    <point x="0" y="0" z="0" />\n    <point x="0.8" y="0" z="0" />\n'
        '    <point x="1.5" y="0" z="0.3" />\n</drawbeach>\n' + _hbox("bottom | left", (0, -1, 0), s=(1.5, 2, 0.35))),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(1.55, 0.4)))
    # 54-57 thin walls and plates: boxes one lattice plane thin (2-D boxes at y = 0 of size y = 0,
    # 3-D plates of size 0), their faces and solid lines
    for dp in (0.01, 0.0137):
        add("thin-plates", 2, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0.02, 0, 0.02), s=(0.2, 0, 0.15)) + "\n"
            '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, 0, 0), s=(0.5, 0, 0.3)) + "\n"
            + _hbox("all", (0, 0, 0), s=(0.5, 0, 0.3)) + "\n"
            '<setmkbound mk="1" />\n' + _hbox("solid", (0.3, 0, 0), s=(0, 0, 0.15)) + "\n"
            '<setmkbound mk="2" />\n' + _hbox("solid", (0.32, 0, 0.2), s=(0.12, 0, 0)) + "\n"
            '<setmkbound mk="3" />\n' + _hbox("left | top", (0.4, -1, 0.05), s=(0, 2, 0.1)) + "\n"
            '<setmkbound mk="4" />\n<setdrawmode mode="face" />\n' + _hbox("solid", (0.45, 0, 0.05), s=(0.03, 0, 0)) + "\n"),
            dp=num(dp), pmin=P2.format(-0.02, -0.02), pmax=P2.format(0.52, 0.32)))
        add("thin-plates", 3, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0.02, 0.02, 0.02), s=(0.06, 0.06, 0.06)) + "\n"
            '<setmkbound mk="0" />\n' + _hbox("bottom | left | front", (0, 0, 0), s=(0.2, 0.2, 0)) + "\n"
            '<setmkbound mk="1" />\n' + _hbox("solid", (0.1, 0.02, 0.02), s=(0, 0.1, 0.1)) + "\n"
            + _hbox("left | right | bottom", (0.15, 0.02, 0.02), s=(0.001, 0.1, 0.1)) + "\n"
            '<setmkbound mk="2" />\n' + _hbox("solid", (0.12, 0.15, 0.1), s=(0, 0, 0.08)) + "\n"
            + _hbox("solid", (0.12, 0.15, 0.05), s=(0.06, 0, 0)) + "\n"
            + _hbox("all", (0.02, 0.15, 0.12), s=(0, 0.05, 0)) + "\n"
            '<setmkbound mk="3" />\n<setdrawmode mode="face" />\n' + _hbox("solid", (0.02, 0.1, 0.15), s=(0.06, 0.002, 0.003)) + "\n"),
            dp=num(dp), pmin='x="-0.02" y="-0.02" z="-0.02"', pmax='x="0.22" y="0.22" z="0.22"', consts=_hconsts("0.866025")))
    # third batch
    # 58 mkconfig with other counts, setmkvoid carving fluid, half-dp layers
    dp = 0.01
    add("mkconfig-void-halflayers", 2, dp, _hcase(_main(
        '<setmkfluid mk="3" />\n' + _hbox("solid", (0, -1, 0), s=(0.4, 2, 0.2)) + "\n"
        '<setmkvoid />\n<drawsphere radius="0.05">\n    <point x="0.2" y="0" z="0.1" />\n</drawsphere>\n'
        + _hbox("solid", (0.3, -1, 0.15), s=(0.05, 2, 0.1)) + "\n"
        '<setmkbound mk="7" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.4, 2, 0.3), layers="0.5,1.5")),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.45, 0.35),
        mkconfig='<mkconfig boundcount="50" fluidcount="20" />'))
    # 59 3-D cylinder turned 90 degrees about x (a horizontal pipe), layered, in a channel
    dp = 0.0137
    add("pipe-turned", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.3, 0.2, 0.1)) + "\n"
        '<setmkbound mk="1" />\n<move x="0.15" y="0" z="0.1" />\n<rotate ang="90" x="1" y="0" z="0" />\n'
        '<drawcylinder radius="0.03">\n    <point x="0" y="0" z="0" />\n    <point x="0" y="0" z="-0.2" />\n'
        '    <layers vdp="0,1" />\n</drawcylinder>\n<matrixreset />\n'
        '<setmkbound mk="0" />\n' + _hbox("bottom | front | back", (0, 0, 0), s=(0.3, 0.2, 0.2))),
        dp=dp, pmin='x="-0.03" y="-0.03" z="-0.03"', pmax='x="0.33" y="0.23" z="0.23"', consts=_hconsts("0.866025")))
    # 60 3-D box tank of ~20,000 particles, two layers, an ellipsoid rock, hswl auto
    dp = 0.015
    add("big-tank-rock", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.4, 0.4, 0.12)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.4, 0.4, 0.25), layers="0,1") + "\n"
        '<setmkbound mk="1" />\n<drawellipsoid radius="0.12">\n    <point x="0.18" y="0.2" z="0.05" />\n'
        '    <point x="0.24" y="0.22" z="0.05" />\n</drawellipsoid>'),
        dp=dp, pmin='x="-0.04" y="-0.04" z="-0.04"', pmax='x="0.44" y="0.44" z="0.3"', consts=_hconsts("0.866025")))
    # 61 2-D layered disc (cylinder along y) with a mask-free layer set and a fillpoint ring of fluid
    dp = 0.008
    add("disc-ring-fill", 2, dp, _hcase(_main(
        '<setmkbound mk="0" />\n<drawcylinder radius="0.12">\n    <point x="0" y="-1" z="0" />\n    <point x="0" y="1" z="0" />\n'
        '    <layers vdp="0,1" />\n</drawcylinder>\n<setmkbound mk="1" />\n<drawcylinder radius="0.04">\n'
        '    <point x="0" y="-1" z="0" />\n    <point x="0" y="1" z="0" />\n</drawcylinder>\n'
        '<setmkfluid mk="0" />\n<fillpoint x="0.08" y="0" z="0">\n    <modefill>void</modefill>\n</fillpoint>'),
        dp=dp, pmin=P2.format(-0.15, -0.15), pmax=P2.format(0.15, 0.15)))
    # 62 pointref off zero, a moving gate lifted by mvrectace, two fluid blocks at different heights
    dp = 0.01
    add("gate-two-levels", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.3, 2, 0.25)) + "\n"
        '<setmkfluid mk="1" />\n' + _hbox("solid", (0.33, -1, 0), s=(0.47, 2, 0.05)) + "\n"
        '<setmkbound mk="2" />\n' + _hbox("solid", (0.305, -1, 0.005), s=(0.02, 2, 0.3)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.8, 2, 0.35), layers="0,1,2")),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.85, 0.45),
        extra_casedef=_motion(2, '<mvrectace id="1" duration="1">\n    <ace x="0" y="0" z="2" />\n'
                                 '    <velini x="0" y="0" z="0" />\n</mvrectace>')))
    # 63 3-D shapes clipped by the domain (walls outside pointmin, a sphere through pointmax)
    dp = 0.02
    add("clipped-3d", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.3, 0.3, 0.15)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("all", (-0.1, -0.1, -0.1), e=(0.4, 0.4, 0.3), layers="0,1,2") + "\n"
        '<setmkbound mk="1" />\n<drawsphere radius="0.08">\n    <point x="0.3" y="0.3" z="0.25" />\n</drawsphere>'),
        dp=dp, pmin='x="-0.07" y="-0.07" z="-0.07"', pmax='x="0.33" y="0.33" z="0.27"', consts=_hconsts("0.866025")))
    # 64 2-D rocking tank: a moving mk drawn with layers, mvrot about a point, rhopgradient 1
    dp = 0.0137
    add("rocking-tank", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (-0.2, -1, 0), s=(0.4, 2, 0.12)) + "\n"
        '<setmkbound mk="4" />\n' + _hbox("bottom | left | right", (-0.2, -1, 0), s=(0.4, 2, 0.3), layers="0,1,2")),
        dp=dp, pmin=P2.format(-0.26, -0.06), pmax=P2.format(0.26, 0.36), consts=_hconsts(rhopgradient=1),
        extra_casedef=_motion(4, '<mvrot id="1" duration="10" anglesunits="degrees">\n    <vel ang="5" />\n'
                                 '    <axisp1 x="0" y="-1" z="0.15" />\n    <axisp2 x="0" y="1" z="0.15" />\n</mvrot>')))
    # fourth batch
    # 65 2-D discs with a mask / layers, negative sphere layers, dp 0.0071
    dp = 0.0071
    add("discs-layers", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.4, 2, 0.1)) + "\n"
        '<setmkbound mk="1" />\n<drawcylinder radius="0.04">\n    <point x="0.1" y="-1" z="0.2" />\n    <point x="0.1" y="1" z="0.2" />\n'
        '    <layers vdp="0,1,2" />\n</drawcylinder>\n'
        '<setmkbound mk="2" />\n<drawsphere radius="0.05">\n    <point x="0.3" y="0" z="0.2" />\n    <layers vdp="0,-1,-2" />\n</drawsphere>\n'
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.4, 2, 0.3), layers="0,1")),
        dp=dp, pmin=P2.format(-0.03, -0.03), pmax=P2.format(0.43, 0.33)))
    # 66 3-D oblique cylinder with layers and a mask, a translated layered box
    dp = 0.0123
    add("oblique-cyl-layers", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.1, 0.1, 0.05)) + "\n"
        '<setmkbound mk="1" />\n<drawcylinder radius="0.03" mask="1">\n    <point x="0.05" y="0.05" z="0.06" />\n'
        '    <point x="0.15" y="0.12" z="0.16" />\n    <layers vdp="0,1" />\n</drawcylinder>\n'
        '<setmkbound mk="2" />\n<move x="0.1" y="0.1" z="0" />\n' + _hbox("top | left", (0, 0, 0), s=(0.08, 0.06, 0.05), layers="0,1,2")
        + "\n<matrixreset />\n"),
        dp=dp, pmin='x="-0.03" y="-0.03" z="-0.03"', pmax='x="0.25" y="0.22" z="0.22"', consts=_hconsts("0.866025")))
    # 67 3-D closed extrusion (a hexagonal column) and a prism ramp, face mode
    dp = 0.01
    add("extrude-closed-3d", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.05, 0.05, 0.05)) + "\n"
        '<setmkbound mk="1" />\n<drawextrude closed="true">\n    <point x="0.15" y="0.1" z="0" />\n'
        '    <point x="0.13" y="0.135" z="0" />\n    <point x="0.09" y="0.135" z="0" />\n    <point x="0.07" y="0.1" z="0" />\n'
        '    <point x="0.09" y="0.065" z="0" />\n    <point x="0.13" y="0.065" z="0" />\n'
        '    <extrude x="0" y="0" z="0.12" />\n</drawextrude>\n'
        '<setmkbound mk="2" />\n<setdrawmode mode="face" />\n<drawprism>\n    <point x="0" y="0.15" z="0" />\n    <point x="0.1" y="0.15" z="0" />\n'
        '    <point x="0.1" y="0.15" z="0.05" />\n    <point x="0" y="0.2" z="0" />\n    <point x="0.1" y="0.2" z="0" />\n'
        '    <point x="0.1" y="0.2" z="0.05" />\n</drawprism>'),
        dp=dp, pmin='x="-0.01" y="-0.01" z="-0.01"', pmax='x="0.21" y="0.21" z="0.15"', consts=_hconsts("0.866025")))
    # 68 pointmax on the lattice (a multiple of dp): boxes reaching it lose that plane
    dp = 0.02
    add("pmax-on-lattice", 3, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), e=(0.2, 0.2, 0.1)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("all", (0, 0, 0), e=(0.4, 0.3, 0.2))),
        dp=dp, pmin='x="0" y="0" z="0"', pmax='x="0.4" y="0.3" z="0.2"', consts=_hconsts("0.866025")))
    # 69 fluid under a floating lid and a fixed roof, hswl auto, rhopgradient 2
    dp = 0.01
    add("lid-floating", 2, dp, _hcase(_main(
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.4, 2, 0.2)) + "\n"
        '<setmkbound mk="3" />\n' + _hbox("solid", (0.1, -1, 0.21), s=(0.1, 2, 0.03)) + "\n"
        '<setmkbound mk="1" />\n' + _hbox("solid", (0.25, -1, 0.21), s=(0.1, 2, 0.02)) + "\n"
        '<setmkfluid mk="0" />\n' + _hbox("solid", (0.1, -1, 0.25), s=(0.05, 2, 0.05)) + "\n"
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.4, 2, 0.35))),
        dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.45, 0.4), consts=_hconsts(rhopgradient=2),
        extra_casedef='<floatings>\n    <floating mkbound="3" rhopbody="800" />\n</floatings>'))
    # 70 3-D fillbox around obstacles (a sphere and a bar), several seeds
    dp = 0.0137
    add("fill-3d-obstacles", 3, dp, _hcase(_main(
        '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.3, 0.2, 0.2)) + "\n"
        '<setmkbound mk="1" />\n<drawsphere radius="0.05">\n    <point x="0.1" y="0.1" z="0.05" />\n</drawsphere>\n'
        + _hbox("solid", (0.2, 0, 0), s=(0.02, 0.2, 0.15)) + "\n"
        '<setmkfluid mk="0" />\n<fillbox x="0.03" y="0.03" z="0.03">\n    <modefill>void</modefill>\n'
        '    <point x="0" y="0" z="0" />\n    <size x="0.3" y="0.2" z="0.12" />\n</fillbox>'),
        dp=dp, pmin='x="-0.02" y="-0.02" z="-0.02"', pmax='x="0.32" y="0.22" z="0.22"', consts=_hconsts("0.866025")))
    # 71-76 a tilted tank and a ramp (2-D, rotations about a moved point), a bar turned 30 degrees
    # in a 3-D tank, a box with no <boxfill>
    for dp in (0.01, 0.0137):
        add("tilted-tank-ramp", 2, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.3, 2, 0.1)) + "\n"
            '<setmkbound mk="1" />\n<move x="0.35" y="0" z="0" />\n<rotate ang="20" x="0" y="1" z="0" />\n'
            + _hbox("solid", (0, -1, 0), s=(0.3, 2, 0.03)) + "\n<matrixreset />\n"
            '<setmkbound mk="0" />\n<move x="0.4" y="0" z="0" />\n<rotate ang="5" x="0" y="1" z="0" />\n'
            '<move x="-0.4" y="0" z="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.8, 2, 0.3)) + "\n<matrixreset />\n"
            '<setmkbound mk="2" />\n' + _hbox("solid", (0.6, -1, 0.2), s=(0.05, 2, 0.05))),
            dp=num(dp), pmin=P2.format(-0.1, -0.1), pmax=P2.format(0.9, 0.5)))
        # a <drawbox> without <boxfill>: GenCase refuses the case ("Some element is missing 'boxfill'")
        add("no-boxfill", 2, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.3, 2, 0.1)) + "\n"
            '<setmkbound mk="2" />\n<drawbox>\n    <point x="0.6" y="-1" z="0.2" />\n    <size x="0.05" y="2" z="0.05" />\n</drawbox>'),
            dp=num(dp), pmin=P2.format(-0.1, -0.1), pmax=P2.format(0.9, 0.5)))
        add("turned-bar", 3, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.1, 0.2, 0.05)) + "\n"
            '<setmkbound mk="1" />\n<move x="0.15" y="0.1" z="0" />\n<rotate ang="30" x="0" y="0" z="1" />\n'
            + _hbox("solid", (-0.05, -0.01, 0), s=(0.1, 0.02, 0.08)) + "\n<matrixreset />\n"
            '<setmkbound mk="0" />\n' + _hbox("bottom | left | right | front | back", (0, 0, 0), s=(0.25, 0.2, 0.12))),
            dp=num(dp), pmin='x="-0.02" y="-0.02" z="-0.02"', pmax='x="0.27" y="0.22" z="0.15"', consts=_hconsts("0.866025")))
    # 77-80 boxes of negative size (faces named from the point, layers inwards), layered solid
    # boxes in face mode (the largest layer's faces only)
    for dp in (0.01, 0.0137):
        add("negative-size", 2, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0.01, -1, 0.01), s=(0.1, 2, 0.1)) + "\n"
            '<setmkbound mk="0" />\n' + _hbox("bottom | left", (0.3, -1, 0.2), s=(-0.1, 2, -0.1)) + "\n"
            '<setmkbound mk="1" />\n' + _hbox("top | right", (0.5, 1, 0.3), s=(-0.12, -2, -0.08), layers="0,1,2") + "\n"
            '<setmkbound mk="2" />\n' + _hbox("bottom | left | right", (0.8, -1, 0.25), e=(0.6, 1, 0.05), layers="0,1")),
            dp=num(dp), pmin=P2.format(-0.03, -0.03), pmax=P2.format(0.83, 0.33)))
        add("face-solid-layers", 3, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0.05, 0.05, 0.05), s=(0.05, 0.05, 0.05)) + "\n"
            '<setdrawmode mode="face" />\n<setmkbound mk="0" />\n' + _hbox("solid", (0, 0, 0), s=(0.15, 0.15, 0.12), layers="0,1,2")
            + "\n" + '<setmkbound mk="1" />\n' + _hbox("solid", (0.2, 0.02, 0.02), s=(0.05, 0.06, 0.07), layers="0,-1")),
            dp=num(dp), pmin='x="-0.03" y="-0.03" z="-0.03"', pmax='x="0.28" y="0.2" z="0.17"', consts=_hconsts("0.866025")))
    # 81-84 solid boxes of negative size: inside out (faces only) when negative on an odd number
    # of axes, solid when even; layers grow inwards on negative axes, the largest layer only
    for dp in (0.01, 0.0137):
        add("negative-size-solid", 2, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0.01, -1, 0.01), s=(0.05, 2, 0.05)) + "\n"
            '<setmkbound mk="0" />\n' + _hbox("solid", (0.3, -1, 0.13), s=(-0.15, 2, 0.12)) + "\n"
            '<setmkbound mk="1" />\n' + _hbox("solid", (0.6, -1, 0.25), s=(-0.15, 2, -0.12), layers="0,1") + "\n"
            '<setmkbound mk="2" />\n' + _hbox("solid", (0.7, 1, 0.05), e=(0.8, -1, 0.2), layers="0,1") + "\n"
            '<setdrawmode mode="solid" />\n<setmkbound mk="3" />\n' + _hbox("solid", (0.3, -1, 0.3), s=(-0.1, 2, -0.08)) + "\n"
            + _hbox("solid", (0.5, -1, 0.3), s=(0.15, 2, -0.08), layers="1,2")),
            dp=num(dp), pmin=P2.format(-0.03, -0.03), pmax=P2.format(0.83, 0.33)))
        add("negative-size-solid", 3, dp, _hcase(_main(
            '<setmkfluid mk="0" />\n' + _hbox("solid", (0.17, 0.17, 0.17), s=(0.02, 0.02, 0.02)) + "\n"
            '<setmkbound mk="0" />\n' + _hbox("solid", (0.02, 0.02, 0.1), s=(0.08, 0.06, -0.06)) + "\n"
            '<setmkbound mk="1" />\n' + _hbox("solid", (0.2, 0.15, 0.02), s=(-0.08, -0.08, 0.06), layers="0,1")),
            dp=num(dp), pmin='x="-0.02" y="-0.02" z="-0.02"', pmax='x="0.22" y="0.22" z="0.22"', consts=_hconsts("0.866025")))
    # 85-86 initial velocities: a profile (velocity2 / velocity3 with a direction), onlypos limits
    dp = 0.01
    tank2 = ('<setmkfluid mk="0" />\n' + _hbox("solid", (0, -1, 0), s=(0.3, 2, 0.2)) + "\n"
             '<setmkfluid mk="1" />\n' + _hbox("solid", (0.32, -1, 0), s=(0.2, 2, 0.1)) + "\n"
             '<setmkbound mk="0" />\n' + _hbox("bottom | left | right", (0, -1, 0), s=(0.6, 2, 0.3)))
    add("initials-profiles", 2, dp, _hcase(_main(tank2), dp=dp, pmin=P2.format(-0.05, -0.05), pmax=P2.format(0.65, 0.35),
        extra_casedef='<initials>\n    <velocity mkfluid="0">\n        <direction x="1" y="0" z="0.5" />\n'
                      '        <velocity2 v="0.2" v2="1.2" z="0" z2="0.2" />\n    </velocity>\n'
                      '    <velocity mkfluid="1">\n        <direction x="-1" y="0" z="0" />\n'
                      '        <velocity3 v="0.1" v2="0.5" v3="0.3" z="0" z2="0.05" z3="0.1" />\n'
                      '        <onlypos>\n            <posmin x="0.4" />\n            <posmax z="0.08" />\n        </onlypos>\n'
                      '    </velocity>\n</initials>'))
    yield from cases


FAMILIES = (fam_default, fam_box, fam_boxoff, fam_layers, fam_sphere, fam_cylinder, fam_fill, fam_matrix, fam_drawmode,
            fam_redraw, fam_mk, fam_newvar, fam_shapeonly, fam_polygon, fam_state, fam_constants, fam_free,
            fam_refused, fam_cmds, fam_more, fam_heldout)


def all_cases():
    """Every probe case: ``{name: (dim, dp, xml)}`` in a fixed order."""
    out = {}
    for fam in FAMILIES:
        for name, dim, dp, xml in fam():
            if name in out:
                raise ValueError(f"duplicate probe name {name}")
            out[name] = (dim, dp, xml)
    return out


def family_of(name):
    """``box_solid_2d_dp0.01`` -> ``box``; the families the doc's table counts."""
    return name.split("_", 1)[0]


def variant_of(name):
    """``box_solid_2d_dp0.01`` -> ``box_solid_2d`` (the case without its dp)."""
    return re.sub(r"_dp[0-9.e-]+$", "", name)


# -- GenCase output ---------------------------------------------------------------------------


def _bi4_values(data):
    """The scalar values of a JPartDataBi4 file's first item (name -> number or tuple)."""
    out = {}
    i = data.find(b"VALUES")
    u32 = lambda o: struct.unpack_from("<I", data, o)[0]  # noqa: E731
    # the VALUES block: u32 count, then (u32 len, name, u32 type, payload) per value
    count = u32(i + 6)
    pos = i + 6 + 4
    sizes = {2: 4, 7: 4, 8: 4, 10: 8, 12: 8, 23: 24}
    for _ in range(count):
        ln = u32(pos)
        if ln <= 0 or ln > 64:
            break
        name = data[pos + 4:pos + 4 + ln].decode("ascii", "replace")
        pos += 4 + ln
        tp = u32(pos)
        pos += 4
        if tp == 1:                                   # text
            n = u32(pos)
            out[name] = data[pos + 4:pos + 4 + n].decode("ascii", "replace")
            pos += 4 + n
        elif tp in sizes:
            raw = data[pos:pos + sizes[tp]]
            if tp == 12:
                out[name] = struct.unpack("<d", raw)[0]
            elif tp == 23:
                out[name] = struct.unpack("<3d", raw)
            elif tp == 10:
                out[name] = struct.unpack("<q", raw)[0]
            else:
                out[name] = struct.unpack("<i", raw)[0]
            pos += sizes[tp]
        else:
            break
    return out


def _bi4_array(data, name):
    key = b"ARRAY" + struct.pack("<I", len(name)) + name.encode()
    i = data.find(key)
    if i < 0:
        raise ValueError(f"array {name} not in the .bi4 file")
    pos = i + len(key)
    _hide, tp, count, size = struct.unpack_from("<4I", data, pos)
    pos += 16
    if tp == 8:
        return np.frombuffer(data, "<u4", count, pos).copy()
    if tp == 23:
        return np.frombuffer(data, "<f8", count * 3, pos).reshape(count, 3).copy()
    if tp == 22:
        return np.frombuffer(data, "<f4", count * 3, pos).reshape(count, 3).astype(float)
    if tp == 11:
        return np.frombuffer(data, "<f4", count, pos).astype(float)
    raise ValueError(f"array {name}: type {tp} not read")


def read_gencase(outdir, case="Case"):
    """GenCase's particles and constants from ``outdir/Case.bi4`` and ``outdir/Case.xml``."""
    from lxml import etree

    data = open(os.path.join(outdir, case + ".bi4"), "rb").read()
    vals = _bi4_values(data)
    idp = _bi4_array(data, "Idp")
    pos = _bi4_array(data, "Posd")
    rho = _bi4_array(data, "Rhop")
    order = np.argsort(idp, kind="stable")
    idp, pos, rho = idp[order], pos[order], rho[order]
    tree = etree.parse(os.path.join(outdir, case + ".xml"))
    parts = tree.find(".//execution/particles")
    blocks = []
    for el in parts:
        if not isinstance(el.tag, str) or el.tag not in TYPE_CODES:
            continue
        blocks.append({"mk": int(el.get("mk")), "type": TYPE_CODES[el.tag], "begin": int(el.get("begin")),
                       "count": int(el.get("count"))})
    consts = {}
    for k, tag in (("dp", "dp"), ("h", "h"), ("b", "b"), ("massbound", "massbound"), ("massfluid", "massfluid"),
                   ("gamma", "gamma"), ("rhop0", "rhop0"), ("cflnumber", "cflnumber")):
        el = tree.find(f".//execution/constants/{tag}")
        consts[k] = float(el.get("value"))
    # the .bi4 holds them in double precision: prefer those
    for k, key in (("dp", "Dp"), ("h", "H"), ("b", "B"), ("massbound", "MassBound"), ("massfluid", "MassFluid"),
                   ("gamma", "Gamma"), ("rhop0", "Rhop0")):
        if isinstance(vals.get(key), float):
            consts[k] = vals[key]
    g = tree.find(".//execution/constants/gravity")
    consts["gravity"] = [float(g.get(a)) for a in "xyz"]
    consts["cs0"] = math.sqrt(consts["b"] * consts["gamma"] / consts["rhop0"])
    d2 = tree.find(".//execution/constants/data2d")
    consts["data2d"] = d2 is not None and d2.get("value") == "true"
    if len(idp) != sum(b["count"] for b in blocks) or not np.array_equal(idp, np.arange(len(idp))):
        raise ValueError("GenCase's .bi4 ids do not match its particle blocks")
    consts["_rho"] = rho          # taken out by encode_reference (per-block density multisets)
    return pos, blocks, consts


# -- compact encoding ----------------------------------------------------------------------------

LATTICE_TOL = 1e-6   # in dp: a particle this close to a lattice point is on the lattice


def lattice_split(pos, pmin, dp, dim):
    """(on-lattice mask, integer indices) of positions relative to ``pmin`` in units of ``dp``."""
    rel = (np.asarray(pos, float) - np.asarray(pmin, float)) / dp
    idx = np.rint(rel)
    on = np.all(np.abs(rel - idx) < LATTICE_TOL, axis=1)
    if dim == 2:
        on &= np.abs(pos[:, 1] - pmin[1]) < 1e-12 + LATTICE_TOL * dp
    return on, idx.astype(np.int64)


def encode_runs(ijk):
    """Lattice indices -> flat list of runs ``[i0, j, k, length, ...]`` along x (sorted k, j, i)."""
    if len(ijk) == 0:
        return []
    ijk = np.asarray(ijk, np.int64)
    o = np.lexsort((ijk[:, 0], ijk[:, 1], ijk[:, 2]))
    s = ijk[o]
    brk = np.ones(len(s), bool)
    brk[1:] = ~((s[1:, 1] == s[:-1, 1]) & (s[1:, 2] == s[:-1, 2]) & (s[1:, 0] == s[:-1, 0] + 1))
    starts = np.flatnonzero(brk)
    lens = np.diff(np.append(starts, len(s)))
    runs = np.c_[s[starts], lens]
    return runs.ravel().tolist()


def decode_runs(runs):
    r = np.asarray(runs, np.int64).reshape(-1, 4)
    if not len(r):
        return np.zeros((0, 3), np.int64)
    total = int(r[:, 3].sum())
    rep = np.repeat(np.arange(len(r)), r[:, 3])
    first = np.repeat(np.cumsum(r[:, 3]) - r[:, 3], r[:, 3])
    out = np.empty((total, 3), np.int64)
    out[:, 0] = r[rep, 0] + (np.arange(total) - first)
    out[:, 1] = r[rep, 1]
    out[:, 2] = r[rep, 2]
    return out


def case_geometry(xml):
    """(dim, dp, pointmin) read from a probe case's XML (as GenCase reads it: plain numbers)."""
    from lxml import etree

    root = etree.fromstring(xml.encode())
    d = root.find(".//geometry/definition")
    pmin = [float(d.find("pointmin").get(a)) for a in "xyz"]
    pmax = [float(d.find("pointmax").get(a)) for a in "xyz"]
    return (2 if pmin[1] == pmax[1] else 3), float(d.get("dp")), pmin


def order_of(on, idx):
    """How a block's particles are ordered (``on``: on-lattice mask, ``idx``: lattice indices, in
    the block's order): ``"x-slowest"`` when its lattice points run with z fastest, then y, x
    slowest (GenCase's order), ``"z-slowest"`` for the reverse, else ``"other"``; and whether every
    free (off-lattice) point comes after the lattice points."""
    lat = np.asarray(idx, np.int64)[on]
    seq = np.arange(len(lat))
    if np.array_equal(np.lexsort((lat[:, 2], lat[:, 1], lat[:, 0])), seq):
        kind = "x-slowest"
    elif np.array_equal(np.lexsort((lat[:, 0], lat[:, 1], lat[:, 2])), seq):
        kind = "z-slowest"
    else:
        kind = "other"
    on = np.asarray(on, bool)
    return kind, bool(np.all(on[:on.sum()]))


def density_multiset(rho):
    """A block's initial densities as sorted ``[value, count]`` pairs of float32 values (compact:
    the water column gives one value per depth); None when any is not finite (GenCase writes NaN
    when b = 0)."""
    rho = np.asarray(rho, np.float32)
    if not np.all(np.isfinite(rho)):
        return None
    vals, counts = np.unique(rho, return_counts=True)
    return [[float(v), int(c)] for v, c in zip(vals, counts)]


def _expand(ms):
    return np.repeat(np.array([v for v, _ in ms], float), [c for _, c in ms])


def encode_reference(xml, pos, blocks, consts):
    dim, dp, pmin = case_geometry(xml)
    consts = dict(consts)
    rho = consts.pop("_rho", None)
    out_blocks = []
    for b in blocks:
        p = pos[b["begin"]:b["begin"] + b["count"]]
        on, idx = lattice_split(p, pmin, dp, dim)
        kind, free_last = order_of(on, idx)
        out_blocks.append({**b, "runs": encode_runs(idx[on]),
                           "free": np.asarray(p[~on], np.float32).round(7).tolist(),
                           "order": kind, "free_last": free_last,
                           "rho": None if rho is None else density_multiset(rho[b["begin"]:b["begin"] + b["count"]])})
    return {"xml": xml, "dim": dim, "dp": dp, "pointmin": pmin, "blocks": out_blocks, "constants": consts}


def load_reference(path=REFERENCE):
    with gzip.open(path, "rt") as fh:
        return json.load(fh)


def save_reference(ref, path=REFERENCE):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    text = json.dumps(ref, separators=(",", ":"), sort_keys=True)
    with gzip.GzipFile(path, "wb", mtime=0, compresslevel=9) as fh:
        fh.write(text.encode())


# -- comparison -----------------------------------------------------------------------------

CONST_KEYS = ("dp", "h", "b", "cs0", "massbound", "massfluid", "gamma", "rhop0")
CONST_RTOL = 1e-9
FREE_TOL = 1e-6   # metres: free particles match within this distance


def _gencase_type(t):
    t = np.asarray(t).astype(int).copy()
    t[t == 4] = 1          # sphflex's structure code; GenCase calls them moving
    return t


def compare_case(entry, workdir):
    """Run sphflex on one stored case; returns a dict of differences (``ok`` when none)."""
    from sphflex.cases import load_case

    res = {"ok": False, "missing": 0, "extra": 0, "wrong": 0, "blocks": True, "constants": [], "error": None,
           "gencase_error": entry.get("gencase_error")}
    os.makedirs(workdir, exist_ok=True)
    path = os.path.join(workdir, "Case_Def.xml")
    with open(path, "w") as fh:
        fh.write(entry["xml"])
    try:
        case = load_case(path)
        ps = case.particles
    except Exception as exc:          # noqa: BLE001 - a refusal is a result here
        text = str(exc).splitlines()[0] if str(exc) else ""
        text = re.sub(r"^.*?Case_Def\.xml:\d+: ", "", text)        # the temporary path
        text = re.sub(r" \(accepted: [^)]*\)", "", text)          # the list of known commands
        res["error"] = f"{type(exc).__name__}: {text}"
        if entry.get("gencase_error"):
            res["ok"] = True          # both refuse the case
        return res
    if entry.get("gencase_error"):
        res["error"] = "sphflex accepts a case GenCase refused"
        return res
    dim, dp, pmin = entry["dim"], entry["dp"], entry["pointmin"]
    # reference: cell -> (mk, type); free points with labels
    ref_cells, ref_lab, ref_free, ref_free_lab = [], [], [], []
    for b in entry["blocks"]:
        c = decode_runs(b["runs"])
        ref_cells.append(c)
        ref_lab.append(np.tile([b["mk"], b["type"]], (len(c), 1)))
        if b["free"]:
            f = np.asarray(b["free"], float).reshape(-1, 3)
            ref_free.append(f)
            ref_free_lab.append(np.tile([b["mk"], b["type"]], (len(f), 1)))
    ref_cells = np.concatenate(ref_cells) if ref_cells else np.zeros((0, 3), np.int64)
    ref_lab = np.concatenate(ref_lab) if ref_lab else np.zeros((0, 2), np.int64)
    pos = np.asarray(ps.pos, float)
    lab = np.c_[np.asarray(ps.mk, int), _gencase_type(ps.type)]
    on, idx = lattice_split(pos, pmin, dp, dim)
    m, e, w = _diff_cells(ref_cells, ref_lab, idx[on], lab[on])
    res["missing"], res["extra"], res["wrong"] = m, e, w
    res["cells"] = _diff_detail(ref_cells, ref_lab, idx[on], lab[on])
    # free points
    rf = np.concatenate(ref_free) if ref_free else np.zeros((0, 3))
    rfl = np.concatenate(ref_free_lab) if ref_free_lab else np.zeros((0, 2), int)
    of, ofl = pos[~on], lab[~on]
    fm, fe, fw = _diff_free(rf, rfl, of, ofl)
    res["missing"] += fm
    res["extra"] += fe
    res["wrong"] += fw
    res["free"] = (len(rf), len(of))
    got_blocks = [(int(b.mk), int(_gencase_type([b.type_code])[0]), int(b.count)) for b in case.blocks]
    want_blocks = [(b["mk"], b["type"], b["count"]) for b in entry["blocks"]]
    res["blocks"] = got_blocks == want_blocks
    res["got_blocks"], res["want_blocks"] = got_blocks, want_blocks
    # the order of the particles within each block (particle ids), where GenCase's is a lattice
    # order (blocks holding free points are written in drawing order: not compared)
    res["order"] = []
    if res["blocks"]:
        for b, want in zip(case.blocks, entry["blocks"]):
            sl = slice(b.begin, b.begin + b.count)
            kind, free_last = order_of(on[sl], idx[sl])
            if want.get("order", "other") != "other" and (kind, free_last) != (want["order"], want["free_last"]):
                res["order"].append(f"mk {b.mk}: sphflex {kind}, GenCase {want['order']}")
    c = case.constants
    for k in CONST_KEYS:
        want, got = entry["constants"][k], float(getattr(c, k))
        if not math.isclose(got, want, rel_tol=CONST_RTOL, abs_tol=0.0):
            res["constants"].append(f"{k}: sphflex {got!r}, GenCase {want!r}")
    if list(c.gravity) != entry["constants"]["gravity"]:
        res["constants"].append(f"gravity: sphflex {list(c.gravity)}, GenCase {entry['constants']['gravity']}")
    if (c.dim == 2) != entry["constants"]["data2d"]:
        res["constants"].append(f"dim: sphflex {c.dim}, GenCase data2d={entry['constants']['data2d']}")
    # initial densities, as multisets per block (float32, 2e-6 relative): GenCase v5.0.185 always
    # uses the water column (rhopgradient 2), so cases giving another rhopgradient are not compared
    res["density"] = []
    grad = re.search(r'<rhopgradient\s+value="([^"]*)"', entry["xml"])
    if res["blocks"] and (grad is None or grad.group(1).strip() == "2"):
        for b, want in zip(case.blocks, entry["blocks"]):
            if want.get("rho") is None:
                continue
            got = np.sort(np.asarray(ps.rho[b.begin:b.begin + b.count], np.float32).astype(float))
            ref = _expand(want["rho"])
            if len(got) != len(ref) or (len(got) and np.max(np.abs(got / ref - 1)) > 2e-6):
                worst = np.max(np.abs(got / ref - 1)) if len(got) == len(ref) else float("nan")
                res["density"].append(f"mk {b.mk}: densities differ (max rel {worst:.2g})")
    res["ok"] = (res["missing"] == res["extra"] == res["wrong"] == 0 and res["blocks"] and not res["constants"]
                 and not res["order"] and not res["density"])
    return res


def _keys(cells):
    cells = np.asarray(cells, np.int64).reshape(-1, 3)
    off = 1 << 20
    return ((cells[:, 2] + off) << 42) | ((cells[:, 1] + off) << 21) | (cells[:, 0] + off)


def _diff_cells(rc, rl, oc, ol):
    """(missing, extra, wrong label) between two multisets of labelled lattice cells."""
    rk, ok_ = _keys(rc), _keys(oc)
    ru, rcount = np.unique(rk, return_counts=True)
    ou, ocount = np.unique(ok_, return_counts=True)
    common, ri, oi = np.intersect1d(ru, ou, return_indices=True)
    both = np.minimum(rcount[ri], ocount[oi]).sum() if len(common) else 0
    missing = int(len(rk) - both)
    extra = int(len(ok_) - both)
    # labels: compare the first label found for each common cell
    rfirst = dict(zip(rk[::-1].tolist(), map(tuple, np.asarray(rl)[::-1].tolist())))
    ofirst = dict(zip(ok_[::-1].tolist(), map(tuple, np.asarray(ol)[::-1].tolist())))
    wrong = sum(rfirst[k] != ofirst[k] for k in common.tolist())
    return missing, extra, int(wrong)


def _diff_detail(rc, rl, oc, ol, limit=12):
    """A few of the differing cells (for --verbose and for the doc)."""
    rk, ok_ = _keys(rc), _keys(oc)
    rmap = dict(zip(rk.tolist(), map(tuple, rl.tolist())))
    omap = dict(zip(ok_.tolist(), map(tuple, ol.tolist())))
    rcell = dict(zip(rk.tolist(), map(tuple, np.asarray(rc).reshape(-1, 3).tolist())))
    ocell = dict(zip(ok_.tolist(), map(tuple, np.asarray(oc).reshape(-1, 3).tolist())))
    miss = sorted(rcell[k] for k in set(rmap) - set(omap))
    extra = sorted(ocell[k] for k in set(omap) - set(rmap))
    wrong = sorted((rcell[k], rmap[k], omap[k]) for k in set(rmap) & set(omap) if rmap[k] != omap[k])
    return {"missing": miss[:limit], "extra": extra[:limit], "wrong": wrong[:limit],
            "missing_all": miss, "extra_all": extra}


def _diff_free(rf, rfl, of, ofl):
    if not len(rf) and not len(of):
        return 0, 0, 0
    if not len(rf) or not len(of):
        return len(rf), len(of), 0
    from scipy.spatial import cKDTree

    t = cKDTree(of)
    # a few candidates per point: free drawing writes some points twice (a ring's closing point),
    # and each copy must pair with its own copy
    k = min(8, len(of))
    d, j = t.query(rf, k=k, distance_upper_bound=FREE_TOL)
    d, j = np.asarray(d).reshape(len(rf), k), np.asarray(j).reshape(len(rf), k)
    used = set()
    missing = wrong = 0
    for a in range(len(rf)):
        b = next((int(jb) for db, jb in zip(d[a], j[a]) if np.isfinite(db) and int(jb) not in used), None)
        if b is None:
            missing += 1
            continue
        used.add(b)
        if np.any(rfl[a] != ofl[b]):
            wrong += 1
    return missing, len(of) - len(used), wrong


def describe(res):
    if res["ok"]:
        return "match" + (" (both refuse)" if res.get("gencase_error") else "")
    if res["error"]:
        return f"refused by sphflex: {res['error']}" if not res.get("gencase_error") or "accepts" not in res["error"] \
            else res["error"]
    bits = [f"missing {res['missing']}", f"extra {res['extra']}", f"wrong mk/type {res['wrong']}"]
    if not res["blocks"]:
        bits.append(f"blocks {res['got_blocks']} vs GenCase {res['want_blocks']}")
    if res["constants"]:
        bits.append("constants " + "; ".join(res["constants"]))
    if res.get("order"):
        bits.append("particle order " + "; ".join(res["order"]))
    if res.get("density"):
        bits.append("; ".join(res["density"]))
    return "mismatch: " + ", ".join(bits)


# -- commands -----------------------------------------------------------------------------------


def write_case(root, name, xml):
    """Write one case as ``root/<name>/Case_Def.xml``; returns its folder."""
    d = os.path.join(root, name)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "Case_Def.xml"), "w") as fh:
        fh.write(xml)
    return d


def cmd_write(args):
    cases = all_cases()
    for name, (dim, dp, xml) in cases.items():
        if args.only and args.only not in name:
            continue
        write_case(args.dir, name, xml)
    print(f"wrote {len(cases)} cases under {args.dir}")


def cmd_oracle(args):
    cases = all_cases()
    ref = {"gencase": None, "cases": {}}
    if os.path.exists(args.out):
        ref = load_reference(args.out)
    if not args.only:
        ref["cases"] = {}
    done = refused = 0
    for name, (dim, dp, xml) in cases.items():
        if args.only and args.only not in name:
            continue
        d = write_case(args.dir, name, xml)
        out = os.path.join(d, "out")
        shutil.rmtree(out, ignore_errors=True)
        proc = subprocess.run(["nice", "-n", "19", os.path.abspath(args.gencase), "Case_Def", "out/Case",
                               "-save:all"], cwd=d, capture_output=True, text=True, timeout=300)
        log = proc.stdout + proc.stderr
        m = re.search(r"GenCase v[0-9.]+", log)
        if m and not ref.get("gencase"):
            ref["gencase"] = m.group(0)
        ok = proc.returncode == 0 and os.path.exists(os.path.join(out, "Case.bi4"))
        if ok:
            try:
                pos, blocks, consts = read_gencase(out)
                ref["cases"][name] = encode_reference(xml, pos, blocks, consts)
                done += 1
                continue
            except Exception as exc:      # noqa: BLE001
                log += f"\n(reading the output failed: {exc})"
        tail = [ln for ln in log.strip().splitlines() if ln.strip()][-6:]
        ref["cases"][name] = {"xml": xml, "gencase_error": "\n".join(tail)}
        refused += 1
        print(f"{name}: GenCase refused (rc={proc.returncode}): {tail[-3:]}")
    ref["cases"] = dict(sorted(ref["cases"].items()))
    save_reference(ref, args.out)
    print(f"{done} cases stored, {refused} refused by GenCase -> {args.out} ({os.path.getsize(args.out)} bytes)")


def cmd_compare(args):
    ref = load_reference(args.ref)
    workdir = args.dir or tempfile.mkdtemp(prefix="gencase_probes_")
    fams = {}
    n = matched = 0
    mismatched = []
    t0 = time.time()
    for name, entry in ref["cases"].items():
        if args.only and args.only not in name:
            continue
        res = compare_case(entry, os.path.join(workdir, name))
        n += 1
        if not res["ok"]:
            mismatched.append((name, describe(res)))
        matched += res["ok"]
        f = fams.setdefault(family_of(name), [0, 0])
        f[0] += res["ok"]
        f[1] += 1
        print(f"{name}: {describe(res)}")
        if args.verbose and not res["ok"] and "cells" in res:
            cd = res["cells"]
            for k in ("missing", "extra", "wrong"):
                if cd[k]:
                    print(f"    {k}: {cd[k]}")
    print()
    for f, (a, b) in fams.items():
        print(f"  {f:<12} {a:>4} / {b}")
    print(f"total: {matched} of {n} cases match ({time.time() - t0:.1f} s)")
    if args.known:
        import importlib

        known = importlib.import_module("tests.regression.test_gencase_probes").KNOWN_MISMATCHES
        add = [x for x in mismatched if x[0] not in known]
        gone = [x for x in known if x not in dict(mismatched) and (not args.only or args.only in x)]
        print(f"\nKNOWN_MISMATCHES: {len(add)} to add, {len(gone)} to remove")
        for name, text in add:
            print(f'    "{name}":\n        "<what differs>: {text}",')
        for name in gone:
            print(f"    remove {name!r} (matches now)")
    if not args.dir:
        shutil.rmtree(workdir, ignore_errors=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    w = sub.add_parser("write", help="write the probe cases as DIR/<name>/Case_Def.xml")
    w.add_argument("dir")
    w.add_argument("--only", help="only the cases whose name contains this")
    o = sub.add_parser("oracle", help="run GenCase on each case and store the reference data")
    o.add_argument("dir")
    o.add_argument("--gencase", required=True, help="path of the GenCase binary (v5.0.185)")
    o.add_argument("--only", help="only the cases whose name contains this (merged into the file)")
    o.add_argument("--out", default=REFERENCE)
    c = sub.add_parser("compare", help="run sphflex on every stored case and compare")
    c.add_argument("dir", nargs="?")
    c.add_argument("--only")
    c.add_argument("--ref", default=REFERENCE)
    c.add_argument("--verbose", "-v", action="store_true", help="also print some of the differing cells")
    c.add_argument("--known", action="store_true",
                   help="list the KNOWN_MISMATCHES entries of tests/regression/test_gencase_probes.py to add / remove")
    args = ap.parse_args(argv)
    {"write": cmd_write, "oracle": cmd_oracle, "compare": cmd_compare}[args.cmd](args)


if __name__ == "__main__":
    sys.path.insert(0, ROOT)
    main()
