"""drawlines, setlinebegin / drawlineto, drawtriangles, drawtrianglesfan / strip, drawpyramid,
setmknext*, text variables and printf on small hand-checked cases.

The rules are GenCase v5.0's as measured (probe family ``more`` of tests/tools/gencase_probes.py
and the exploration cases of docs/gencase-conventions.md). The cases use dp = 0.1 with pointmin (-1, 0, -1)
(2-D) or (-1, -1, -1) (3-D), so lattice index k sits at -1 + 0.1 k; each starts with
``<setdrawmode mode="full" />``.
"""
import numpy as np
import pytest

from sphflex import load_case
from sphflex.errors import CaseError

B = '<setmkbound mk="0" />'
P3 = {"pmin": (-1, -1, -1), "pmax": (1, 1, 1)}


def pts(tag, points, attrs=""):
    inner = "".join(f'<point x="{p[0]}" y="{p[1]}" z="{p[2]}" />' for p in points)
    return f"<{tag}{attrs}>{inner}</{tag}>"


def tris(points, idx):
    p = "".join(f'<point x="{q[0]}" y="{q[1]}" z="{q[2]}" />' for q in points)
    t = "".join(f'<triangle x="{a}" y="{b}" z="{c}" />' for a, b, c in idx)
    return f"<drawtriangles><points>{p}</points><triangles>{t}</triangles></drawtriangles>"


def cells(case, mk=None, dim=2):
    """Lattice indices of the particles of ``mk`` (all when None): (i, k) in 2-D, (i, j, k) in 3-D."""
    p = case.particles
    sel = np.ones(len(p.mk), bool) if mk is None else p.mk == mk
    lat = np.round((p.pos[sel] - np.array(case.definition.pointmin)) / case.constants.dp).astype(int)
    if dim == 2:
        return {(int(i), int(k)) for i, _, k in lat}
    return {tuple(int(v) for v in q) for q in lat}


# -- lines ------------------------------------------------------------------------------------


def test_drawlines_is_an_open_polyline(case_file):
    c = load_case(case_file(B + pts("drawlines", [(0, 0, 0), (0.3, 0, 0), (0.3, 0, 0.3)])))
    # (10, 10) -> (13, 10) -> (13, 13); the closing diagonal back to (10, 10) is not drawn
    assert cells(c) == {(10, 10), (11, 10), (12, 10), (13, 10), (13, 11), (13, 12), (13, 13)}


def test_drawlines_needs_two_points(case_file):
    with pytest.raises(CaseError, match="at least 2"):
        load_case(case_file(B + pts("drawlines", [(0, 0, 0)])))


def test_drawlineto_chains_from_setlinebegin(case_file):
    c = load_case(case_file(B + '<setlinebegin x="0" y="0" z="0" /><drawlineto x="0.3" y="0" z="0" />'
                            '<drawlineto x="0.3" y="0" z="0.3" />'))
    assert cells(c) == {(10, 10), (11, 10), (12, 10), (13, 10), (13, 11), (13, 12), (13, 13)}


def test_drawlineto_ends_go_through_the_matrix_of_the_draw(case_file):
    # the begin is kept as written: the <move> after setlinebegin moves both ends
    c = load_case(case_file(B + '<setlinebegin x="0" y="0" z="0" /><move x="0.1" y="0" z="0" />'
                            '<drawlineto x="0.2" y="0" z="0" />'))
    assert cells(c) == {(11, 10), (12, 10), (13, 10)}


def test_drawlineto_without_begin_starts_at_pointmin(case_file):
    c = load_case(case_file(B + '<drawlineto x="-0.7" y="0" z="-1" />'))
    assert cells(c) == {(0, 0), (1, 0), (2, 0), (3, 0)}


def test_resetdraw_forgets_the_line_begin(case_file):
    c = load_case(case_file(B + '<setlinebegin x="0" y="0" z="0" /><resetdraw />' + B
                            + '<drawlineto x="-0.8" y="0" z="-1" />'))
    assert cells(c) == {(0, 0), (1, 0), (2, 0)}


def test_setlinebegin_needs_xyz(case_file):
    with pytest.raises(CaseError, match="'y'"):
        load_case(case_file(B + '<setlinebegin x="0" z="0" /><drawlineto x="0.3" y="0" z="0" />'))


def test_a_line_of_length_zero_draws_nothing(case_file):
    c = load_case(case_file(B + pts("drawline", [(0.2, 0, 0.2), (0.2, 0, 0.2)])
                            + pts("drawlines", [(0, 0, 0), (0, 0, 0), (0.1, 0, 0)])))
    assert cells(c) == {(10, 10), (11, 10)}


# -- triangle lists ---------------------------------------------------------------------------

TET = [(0, 0, 0), (0.6, 0, 0), (0, 0.6, 0), (0, 0, 0.6)]      # lattice (10, 10, 10) + 6 on each axis


def test_drawtriangles_are_never_filled(case_file):
    c = load_case(case_file(B + tris(TET, [(0, 2, 1), (0, 1, 3), (1, 2, 3), (2, 0, 3)]), **P3))
    s = cells(c, dim=3)
    assert (10, 10, 10) in s and (16, 10, 10) in s and (13, 10, 13) in s
    assert (11, 11, 11) not in s       # 1 dp from three faces and 1.7 dp from the fourth


def test_drawtriangles_index_checks(case_file):
    with pytest.raises(CaseError, match="refers to point 4"):
        load_case(case_file(B + tris(TET, [(0, 1, 4)]), **P3))
    with pytest.raises(CaseError, match="no <triangle>"):
        load_case(case_file(B + tris(TET, []), **P3))
    with pytest.raises(CaseError, match="integer"):
        load_case(case_file(B + tris(TET, [(0, 1.5, 2)]), **P3))
    with pytest.raises(CaseError, match="missing required element <points>"):
        load_case(case_file(B + '<drawtriangles><triangles><triangle x="0" y="1" z="2" /></triangles>'
                                '</drawtriangles>', **P3))


def test_triangles_without_area_draw_nothing(case_file):
    # two equal points, three exactly collinear ones: nothing; the last triangle is drawn
    c = load_case(case_file(B + tris([(0, 0, 0), (0.2, 0, 0), (0.4, 0, 0), (0, 0, 0.2)],
                                     [(0, 1, 1), (0, 1, 2)])
                            + pts("drawtriangle", [(0, 0, 0.5), (0.2, 0, 0.5), (0.4, 0, 0.5)])
                            + tris([(0, 0, 1), (0.2, 0, 1), (0, 0, 1.2)], [(0, 1, 2)])))
    assert cells(c) == {(10, 20), (11, 20), (12, 20), (10, 21), (11, 21), (10, 22)}


def test_fan_and_strip_are_their_triangles(case_file):
    p = [(0, 0, 0), (0.5, 0, 0.1), (0.6, 0, 0.5), (0.2, 0, 0.7), (-0.2, 0, 0.4)]
    fan = cells(load_case(case_file(B + pts("drawtrianglesfan", p))))
    fan_t = cells(load_case(case_file(B + "".join(pts("drawtriangle", [p[0], p[i], p[i + 1]]) for i in (1, 2, 3)))))
    assert fan == fan_t
    strip = cells(load_case(case_file(B + pts("drawtrianglesstrip", p))))
    strip_t = cells(load_case(case_file(B + "".join(pts("drawtriangle", p[i:i + 3]) for i in (0, 1, 2)))))
    assert strip == strip_t
    with pytest.raises(CaseError, match="at least 3"):
        load_case(case_file(B + pts("drawtrianglesfan", p[:2])))


def test_wire_mode_draws_the_edges_of_triangles(case_file):
    tri = [(0, 0, 0), (0.4, 0, 0), (0, 0, 0.4)]
    full = cells(load_case(case_file(B + pts("drawtriangle", tri))))
    for cmd in (pts("drawtriangle", tri), pts("drawtrianglesfan", tri), tris(tri, [(0, 1, 2)])):
        wire = cells(load_case(case_file('<setdrawmode mode="wire" />' + B + cmd)))
        assert (11, 11) in full and (11, 11) not in wire
        assert {(10, 10), (14, 10), (10, 14), (12, 12), (12, 10), (10, 12)} <= wire


# -- pyramids ---------------------------------------------------------------------------------

PYR = [TET[3], TET[0], TET[1], TET[2]]       # apex first; the base's normal (right hand) points up to it


def test_pyramid_filled_when_the_base_faces_the_apex(case_file):
    s = cells(load_case(case_file(B + pts("drawpyramid", PYR), **P3)), dim=3)
    assert (11, 11, 11) in s
    rev = cells(load_case(case_file(B + pts("drawpyramid", [PYR[0], PYR[1], PYR[3], PYR[2]]), **P3)), dim=3)
    assert (11, 11, 11) not in rev and (10, 10, 16) in rev


def test_pyramid_mask_and_modes(case_file):
    masked = cells(load_case(case_file(B + pts("drawpyramid", PYR, ' mask="1"'), **P3)), dim=3)
    assert (11, 11, 10) not in masked         # only on the base, which bit 1 leaves out
    assert (11, 11, 11) not in masked         # a masked pyramid is not filled
    assert (10, 10, 16) in masked
    extra_bit = cells(load_case(case_file(B + pts("drawpyramid", PYR, ' mask="16"'), **P3)), dim=3)
    assert (11, 11, 10) in extra_bit and (11, 11, 11) not in extra_bit
    solid = cells(load_case(case_file('<setdrawmode mode="solid" />' + B + pts("drawpyramid", PYR), **P3)), dim=3)
    assert (11, 11, 11) in solid
    assert (11, 11, 10) not in solid and (13, 10, 10) not in solid   # on the base / a wall: out
    face = cells(load_case(case_file('<setdrawmode mode="face" />' + B + pts("drawpyramid", PYR), **P3)), dim=3)
    assert (11, 11, 11) not in face and (11, 11, 10) in face


def test_pyramid_base_not_flat_and_convex_warns(case_file):
    # a flat convex base is drawn by the measured rule, silently; a base whose points are not in
    # one plane is drawn by the partly known split, with a warning (docs/gencase-conventions.md)
    apex, flat = (0.1, 0.1, 0.25), [(0.0, 0.0, 0.0), (0.2, 0.0, 0.0), (0.2, 0.2, 0.0), (0.0, 0.2, 0.0)]
    assert load_case(case_file(B + pts("drawpyramid", [apex] + flat), **P3)).warnings == ()
    bent = flat[:2] + [(0.2, 0.2, 0.05)] + flat[3:]
    w = load_case(case_file(B + pts("drawpyramid", [apex] + bent), **P3)).warnings
    assert len(w) == 1 and "the base is not flat and convex" in w[0]


def test_pyramid_needs_four_points(case_file):
    with pytest.raises(CaseError, match="at least 4"):
        load_case(case_file(B + pts("drawpyramid", PYR[:3]), **P3))


# -- mk -----------------------------------------------------------------------------------------

BOXES = [f'<drawbox><boxfill>solid</boxfill><point x="{x}" y="-1" z="0" /><size x="0.1" y="2" z="0.1" /></drawbox>'
         for x in (0, 0.5, 1, 1.5)]


def test_setmknextbound_steps_the_current_mk(case_file):
    c = load_case(case_file('<setmknextbound next="true" />' + BOXES[0]          # none set: bound 0
                            + '<setmkbound mk="5" /><setmknextbound next="true" />' + BOXES[1]   # 6
                            + '<setmknextbound next="false" /><setmknextbound next="false" />' + BOXES[2]  # 4
                            + '<setmkfluid mk="3" /><setmknextbound next="true" />' + BOXES[3]))  # other kind: 0
    first = 10                                    # fluidcount 9: the bound mk start at 10
    assert len(cells(c, first + 0)) == 8        # boxes 0 and 3
    assert len(cells(c, first + 6)) == 4 and len(cells(c, first + 4)) == 4


def test_setmknextfluid_and_range(case_file):
    c = load_case(case_file('<setmkfluid mk="3" /><setmknextfluid next="true" />' + BOXES[0]
                            + '<setmkbound mk="1" /><setmknextfluid next="false" />' + BOXES[1]))
    assert len(cells(c, 1 + 4)) == 4 and len(cells(c, 1 + 0)) == 4
    with pytest.raises(CaseError, match="outside 0..239"):
        load_case(case_file('<setmkbound mk="0" /><setmknextbound next="false" />' + BOXES[0]))
    with pytest.raises(CaseError, match="'next'"):
        load_case(case_file('<setmknextbound />' + BOXES[0]))


def test_setmknextauto(case_file):
    c = load_case(case_file('<setmkbound mk="2" /><setmknextauto auto="false" />' + BOXES[0]))
    assert len(cells(c, 12)) == 4
    with pytest.raises(CaseError, match="not supported"):
        load_case(case_file('<setmkbound mk="2" /><setmknextauto auto="true" />' + BOXES[0]))


# -- text variables, printf -----------------------------------------------------------------------


def test_text_variables_and_printf(case_file):
    c = load_case(case_file('<newvarstrcte T1="Hello" T2="bye" _print="1" /><newvar a="3" />'
                            '<newvarstr T3="[T1][T2]_[Dp]_[a]" /><setvarstr T3="[T1]x" />'
                            '<printf text="T3 is [T3]\\n" /><printf if="Dp&gt;1" text="no" />' + B + BOXES[0]))
    assert len(cells(c)) == 4


@pytest.mark.parametrize("cmds, msg", [
    ('<newvarstr T1="a" /><newvarstr T1="b" />', "already defined"),
    ('<newvar a="1" /><newvarstr a="b" />', "already defined"),
    ('<newvarstr T1="a" /><newvar T1="1" />', "text variable"),
    ('<newvarstrcte T1="a" /><setvarstr T1="b" />', "constant"),
    ('<newvar a="1" /><setvarstr a="b" />', "number variable"),
    ('<setvarstr T1="b" />', "not defined"),
    ('<newvarstr T1="[Dp*100]" />', "names no variable"),
    ('<newvarstr T1="0.05" /><newvar a="T1" />', "T1"),
    ('<printf />', "'text'"),
    ('<printf text="x" if="zz&gt;1" />', "zz"),
    ('<printf text="x" foo="1" />', "unknown attribute 'foo'"),
    ('<newvar a="1" /><delvar vars="a" />', r"a GenCase command that sphflex does not support \(GenCase v5.0.185 refuses it too"),
])
def test_text_variable_and_printf_refusals(case_file, cmds, msg):
    with pytest.raises(CaseError, match=msg):
        load_case(case_file(cmds + B + BOXES[0]))


@pytest.mark.parametrize("cmd", [
    pts("drawlines", [(0, 0, 0), (0.3, 0, 0)], ' foo="1"'),
    '<setlinebegin x="0" y="0" z="0" w="1" />',
    '<drawlineto x="0" y="0" z="0" w="1" />',
    pts("drawtrianglesfan", [(0, 0, 0), (0.3, 0, 0), (0, 0, 0.3)], ' foo="1"'),
    pts("drawtrianglesstrip", [(0, 0, 0), (0.3, 0, 0), (0, 0, 0.3)], ' foo="1"'),
    pts("drawpyramid", [(0, 0, 0.3), (0, 0, 0), (0.3, 0, 0), (0, 0, 0.3)], ' foo="1"'),
    tris([(0, 0, 0), (0.3, 0, 0), (0, 0, 0.3)], [(0, 1, 2)]).replace("<drawtriangles>", '<drawtriangles foo="1">'),
    '<setmknextbound next="true" foo="1" />',
])
def test_unknown_attributes_are_refused(case_file, cmd):
    with pytest.raises(CaseError, match="unknown attribute"):
        load_case(case_file(B + cmd + BOXES[0]))


# -- fillprism --------------------------------------------------------------------------------

PRISM = [(0, 0, 0), (0.6, 0, 0), (0, 0.6, 0), (0, 0, 0.4), (0.6, 0, 0.4), (0, 0.6, 0.4)]   # (10, 10, 10) + 6, 6, 4


def fillprism(p, seed=(0.1, 0.1, 0.2), mode="void"):
    inner = "".join(f'<point x="{q[0]}" y="{q[1]}" z="{q[2]}" />' for q in p)
    return (f'<fillprism x="{seed[0]}" y="{seed[1]}" z="{seed[2]}">{inner}'
            f"<modefill>{mode}</modefill></fillprism>")


def test_fillprism_fills_strictly_inside(case_file):
    s = cells(load_case(case_file('<setmkfluid mk="0" />' + fillprism(PRISM), **P3)), dim=3)
    # strictly inside: 11 <= i, 11 <= j, i + j < 26 (the slanted wall i + j = 26 is in, by
    # GenCase's rounding, or out: keep away from it), 11 <= k <= 13
    assert (11, 11, 11) in s and (11, 11, 13) in s and (14, 11, 12) in s
    assert (10, 11, 11) not in s and (11, 10, 11) not in s and (11, 11, 10) not in s and (11, 11, 14) not in s
    assert all(11 <= i and 11 <= j and 11 <= k <= 13 and i + j <= 26 for i, j, k in s)


def test_fillprism_reversed_or_seed_outside_fills_nothing(case_file):
    keep = '<setmkbound mk="0" /><drawpoint x="0.9" y="0.9" z="0.9" /><setmkfluid mk="0" />'
    rev = [PRISM[i] for i in (2, 1, 0, 5, 4, 3)]
    for cmd in (fillprism(rev), fillprism(PRISM, seed=(0.5, 0.5, 0.2))):
        c = load_case(case_file(keep + cmd, **P3))
        assert c.np == 1


def test_fillprism_needs_modefill(case_file):
    with pytest.raises(CaseError, match="modefill"):
        load_case(case_file('<setmkfluid mk="0" />' + fillprism(PRISM).replace("<modefill>void</modefill>", ""), **P3))


def test_fillprism_twisted_wall_uses_one_plane(case_file):
    # top corner 1 moved to y = 0.1: the wall B0 B1 T1 T0 is not planar; GenCase keeps the
    # points on the inner side of the plane (B0, B1, T1) only, within the vertices' box
    twisted = PRISM[:3] + [(0, 0, 0.4), (0.6, 0.1, 0.4), (0, 0.6, 0.4)]
    s = cells(load_case(case_file('<setmkfluid mk="0" />' + fillprism(twisted), **P3)), dim=3)
    # plane through (10,10,10), (16,10,10), (16,11,14): 4 (j - 10) > (k - 10), inside above it
    assert (12, 11, 13) in s and (12, 11, 14) not in s       # 4 > 3 in; k = 14 is the top cap
    assert (12, 11, 11) in s and all(4 * (j - 10) > k - 10 for i, j, k in s)


# -- draw mode wire of the older faceted commands ---------------------------------------------


def test_wire_quadri_and_prism_are_their_edges(case_file):
    quad = [(0, 0, 0), (0.4, 0, 0), (0.4, 0, 0.4), (0, 0, 0.4)]
    s = cells(load_case(case_file('<setdrawmode mode="wire" />' + B + pts("drawquadri", quad))))
    assert s == {(i, k) for i in range(10, 15) for k in range(10, 15) if i in (10, 14) or k in (10, 14)}
    s = cells(load_case(case_file('<setdrawmode mode="wire" />' + B + pts("drawpolygon", quad))))
    assert (12, 12) not in s and (11, 11) not in s          # 4 points: no diagonal
    prism = cells(load_case(case_file('<setdrawmode mode="wire" />' + B + pts("drawprism", PRISM), **P3)), dim=3)
    assert (16, 10, 12) in prism and (10, 10, 12) in prism   # the vertical edges of the wall y = 0
    assert (13, 10, 10) in prism and (13, 10, 14) in prism   # its bottom and top edges
    assert (13, 10, 12) not in prism and (11, 10, 13) not in prism  # no diagonal across it


def test_wire_extrude_with_layers_is_refused(case_file):
    cmd = ('<setdrawmode mode="wire" />' + B + '<drawextrude closed="false"><point x="0" y="0" z="0" />'
           '<point x="0.3" y="0" z="0" /><extrude x="0" y="0" z="0.3" /><layers vdp="0,1" /></drawextrude>')
    with pytest.raises(CaseError, match="wire"):
        load_case(case_file(cmd, **P3))
