"""drawpoint(s), drawellipsoid, redraw, redrawbox and the '*' layer form on small hand-checked cases.

The rules are GenCase v5.0's as measured (probe cases ``refused_*`` of docs/gencase-probes.md and
the exploration cases of docs/gencase-conventions.md). The cases use dp = 0.1 with pointmin (-1, 0, -1), so
lattice index k sits at -1 + 0.1 k; each starts with ``<setdrawmode mode="full" />``.
"""
import numpy as np
import pytest

from sphflex import load_case
from sphflex.errors import CaseError

FULL = '<setdrawmode mode="full" />'


def box(fill, p, s, layers=None):
    lay = f'<layers vdp="{layers}" />' if layers else ""
    return (f'<drawbox><boxfill>{fill}</boxfill><point x="{p[0]}" y="{p[1]}" z="{p[2]}" />'
            f'<size x="{s[0]}" y="{s[1]}" z="{s[2]}" />{lay}</drawbox>')


def pts(tag, points, attrs=""):
    inner = "".join(f'<point x="{p[0]}" y="{p[1]}" z="{p[2]}" />' for p in points)
    return f"<{tag}{attrs}>{inner}</{tag}>"


def cells(case, mk=None):
    """{(i, k)} (2-D) lattice indices of the particles of ``mk`` (all when None)."""
    p = case.particles
    sel = np.ones(len(p.mk), bool) if mk is None else p.mk == mk
    lat = np.round((p.pos[sel] - np.array(case.definition.pointmin)) / case.constants.dp).astype(int)
    return {(int(i), int(k)) for i, _, k in lat}


# -- drawpoint / drawpoints -----------------------------------------------------------------------


def test_drawpoints_snap_to_the_cell_that_holds_them(case_file):
    c = load_case(case_file(FULL + '<setmkbound mk="0" />' + pts("drawpoints", [
        (0.01, 0, 0.02),      # (10.1, 10.2) -> (10, 10)
        (0.05, 0, 0.25),      # (10.5, 12.5): halves go up -> (11, 13)
        (0.01, 0, 0.02),      # a duplicate: one particle
        (0.5, 0.04, 0.5),     # 0.4 dp off the plane: kept -> (15, 15)
        (0.5, 0.05, 0.7),     # half a dp off the plane: left out
        (-1.2, 0, 0.5),       # outside the domain: left out
    ])))
    assert cells(c) == {(10, 10), (11, 13), (15, 15)}
    assert c.np == 3


def test_drawpoint_single(case_file):
    c = load_case(case_file(FULL + '<setmkbound mk="0" /><drawpoint x="0.05" y="0" z="0.25" />'
                            '<drawpoint x="0.5" y="0" z="0.5" />'))
    assert cells(c) == {(11, 13), (15, 15)}


def test_drawpoints_free_mode_keeps_the_positions(case_file):
    c = load_case(case_file(FULL + '<setmkbound mk="0" /><setfrdrawmode auto="true" />' + pts("drawpoints", [
        (0.013, 0, 0.027), (0.5, 0.01, 0.5),   # 0.1 dp off the plane: put on it
        (0.7, 0.02, 0.7),                        # 0.2 dp off: left out
        (-1.01, 0, 0.5)]) + '<setfrdrawmode auto="false" />'))   # below pointmin: left out
    np.testing.assert_allclose(np.sort(c.particles.pos, axis=0), [[0.013, 0, 0.027], [0.5, 0, 0.5]])


def test_free_points_beyond_the_last_lattice_point(case_file):
    """Kept while a lattice point of the domain is closer than 0.75 dp: the last column is
    x = 2.9 (index 39); z = 0.5 is on a row, z = 0.55 half a dp off it."""
    c = load_case(case_file(FULL + '<setmkbound mk="0" /><setfrdrawmode auto="true" />' + pts("drawpoints", [
        (2.97, 0, 0.5),     # 0.7 dp from (2.9, 0.5): kept
        (2.98, 0, 0.5),     # 0.8 dp: left out
        (2.955, 0, 0.55),   # hypot(0.55, 0.5) = 0.74 dp: kept
        (2.96, 0, 0.55),    # hypot(0.6, 0.5) = 0.78 dp: left out
        (2.94, 0, 0.55)])))  # its cell (39, 16) is in the domain: kept
    np.testing.assert_allclose(np.sort(c.particles.pos[:, 0]), [2.94, 2.955, 2.97])


def test_drawpoints_needs_two_points_and_knows_its_attributes(case_file):
    with pytest.raises(CaseError, match="at least 2 <point>"):
        load_case(case_file(FULL + '<setmkbound mk="0" />' + pts("drawpoints", [(0, 0, 0)])))
    with pytest.raises(CaseError, match="unknown attribute 'size'") as e:
        load_case(case_file(FULL + '<setmkbound mk="0" />' + pts("drawpoints", [(0, 0, 0), (1, 0, 1)],
                                                                  ' size="2"')))
    assert "drawpoints" in str(e.value) and "Test_Def.xml:" in str(e.value)
    with pytest.raises(CaseError, match="missing required attribute 'y'"):
        load_case(case_file(FULL + '<setmkbound mk="0" /><drawpoint x="0" z="0" />'))


# -- drawellipsoid ---------------------------------------------------------------------------------


def ellipsoid(f1, f2, radius, extra="", attrs=""):
    return (f'<drawellipsoid radius="{radius}"{attrs}><point x="{f1[0]}" y="{f1[1]}" z="{f1[2]}" />'
            f'<point x="{f2[0]}" y="{f2[1]}" z="{f2[2]}" />{extra}</drawellipsoid>')


def sums(f1, f2, lo=-12, hi=12):
    """{(i, k): S} the sum of distances (in dp) from each lattice point near the foci to them."""
    out = {}
    for i in range(lo, hi):
        for k in range(lo, hi):
            out[(f1[0] + i, f1[1] + k)] = (np.hypot(i, k) + np.hypot(f1[0] + i - f2[0], f1[1] + k - f2[1]))
    return out


# foci at lattice (20, 20) and (24, 20): x = 1 and 1.4, z = 1; radius 0.66 -> R = 7 dp
F1, F2 = (1, 0, 1), (1.4, 0, 1)
S = sums((20, 20), (24, 20))


@pytest.mark.parametrize("mode,keep", [
    ("full", lambda s: s < 7.6),            # S < R + 0.6 with R the radius rounded to whole dp
    ("face", lambda s: 6.4 < s < 7.6),      # the shell R - 0.6 < S < R + 0.6
    ("solid", lambda s: s <= 6.6 + 1e-9),   # S <= the exact radius
])
def test_ellipsoid_modes(case_file, mode, keep):
    c = load_case(case_file(f'<setdrawmode mode="{mode}" /><setmkbound mk="0" />' + ellipsoid(F1, F2, 0.66)))
    want = {ik for ik, s in S.items() if keep(s)}
    assert cells(c) == want
    if mode == "full":
        # along the axis: semi-axis (7.6 / 2) dp about the centre (22, 20); across it at the centre
        assert {i for i, k in want if k == 20} == set(range(19, 26))
        assert {k for i, k in want if i == 22} == set(range(17, 24))


def test_ellipsoid_foci_snap_to_lattice_points(case_file):
    a = load_case(case_file(FULL + '<setmkbound mk="0" />' + ellipsoid(F1, F2, 0.66)))
    b = load_case(case_file(FULL + '<setmkbound mk="0" />' + ellipsoid((1.04, 0.03, 0.96), (1.37, -0.04, 1.02), 0.66)))
    np.testing.assert_array_equal(a.particles.pos, b.particles.pos)


def test_ellipsoid_with_foci_beyond_its_radius_draws_nothing(case_file):
    c = load_case(case_file(FULL + '<setmkfluid mk="0" />' + box("solid", (0, -1, 0), (0.2, 2, 0.2))
                            + '<setmkbound mk="0" />' + ellipsoid(F1, (2, 0, 1), 0.5)))
    assert c.np == 9 and {b.kind for b in c.blocks} == {"fluid"}


def test_ellipsoid_wire_mode_draws_nothing(case_file):
    c = load_case(case_file('<setmkfluid mk="0" />' + FULL + box("solid", (0, -1, 0), (0.2, 2, 0.2))
                            + '<setdrawmode mode="wire" /><setmkbound mk="0" />' + ellipsoid(F1, F2, 0.66)))
    assert c.np == 9


@pytest.mark.parametrize("body,message", [
    (ellipsoid(F1, F2, 0.66, attrs=' radius2="1"'), "unknown attribute 'radius2'"),
    (ellipsoid(F1, F2, 0.66, extra='<layers vdp="0,1" />'), "unknown element inside <drawellipsoid>"),
    (ellipsoid(F1, F1, 0.66), "coincide"),
    ('<drawellipsoid radius="0.5"><point x="1" y="0" z="1" /></drawellipsoid>', "at least 2 <point>"),
    ('<setfrdrawmode auto="true" />' + ellipsoid(F1, F2, 0.66), "free drawing"),
])
def test_ellipsoid_refusals(case_file, body, message):
    with pytest.raises(CaseError, match=message):
        load_case(case_file(FULL + '<setmkbound mk="0" />' + body))


# -- redraw / redrawbox ------------------------------------------------------------------------------

# bound mk 0 box: x 0..0.4 (10..14), z 0..0.4; fluid mk 3 box above it: z 0.6..0.8 (16..18)
BASE = (FULL + '<setmkbound mk="0" />' + box("solid", (0, -1, 0), (0.4, 2, 0.4))
        + '<setmkfluid mk="3" />' + box("solid", (0, -1, 0.6), (0.4, 2, 0.2)))
BOUND0 = {(i, k) for i in range(10, 15) for k in range(10, 15)}
FLUID3 = {(i, k) for i in range(10, 15) for k in range(16, 19)}


def test_redraw_changes_the_points_of_one_mk(case_file):
    c = load_case(case_file(BASE + '<setmkbound mk="5" /><redraw mkbound="0" />'))
    assert cells(c, 15) == BOUND0 and cells(c, 4) == FLUID3 and c.np == 25 + 15
    c = load_case(case_file(BASE + '<setmkbound mk="5" /><redraw mkfluid="3" />'))
    assert cells(c, 10) == BOUND0 and cells(c, 15) == FLUID3


def test_redraw_to_void_removes_them(case_file):
    c = load_case(case_file(BASE + '<setmkvoid /><redraw mkbound="0" />'))
    assert cells(c) == FLUID3


def test_redraw_without_filter_takes_every_point_of_the_domain(case_file):
    c = load_case(case_file(BASE + '<setmkbound mk="5" /><redraw />'))
    assert c.np == 40 * 40 and cells(c, 15) == {(i, k) for i in range(40) for k in range(40)}


def test_redrawbox_takes_the_box_less_its_outer_layer(case_file):
    # box x 0.2..0.6 (cells 12..16, less the outer layer 13..15), z 0.1..0.7 (11..17 -> 12..16)
    rb = '<redrawbox mkbound="0"><point x="0.2" y="-1" z="0.1" /><size x="0.4" y="2" z="0.6" /></redrawbox>'
    c = load_case(case_file(BASE + '<setmkbound mk="5" />' + rb))
    assert cells(c, 15) == {(i, k) for i in (13, 14) for k in (12, 13, 14)}
    # without a filter: only the empty points of that region (row z = 15 between the boxes, x < 16)
    c = load_case(case_file(BASE + '<setmkbound mk="5" />' + rb.replace(' mkbound="0"', "")))
    assert cells(c, 15) == {(13, 15), (14, 15), (15, 12), (15, 13), (15, 14), (15, 15), (15, 16)}
    # a box whose y range misses the 2-D plane's point row changes nothing
    c = load_case(case_file(BASE + '<setmkbound mk="5" />' + rb.replace('y="-1"', 'y="0"')))
    assert not cells(c, 15)


def test_redraw_filter_checks(case_file):
    with pytest.raises(CaseError, match="not both"):
        load_case(case_file(BASE + '<setmkbound mk="5" /><redraw mkbound="0" mkfluid="3" />'))
    with pytest.raises(CaseError, match="outside 0..239"):
        load_case(case_file(BASE + '<setmkbound mk="5" /><redraw mkbound="240" />'))
    with pytest.raises(CaseError, match="unknown attribute 'mk'") as e:
        load_case(case_file(BASE + '<setmkbound mk="5" /><redraw mk="0" />'))
    assert "mkbound" in str(e.value) and "mkfluid" in str(e.value)


# -- layers ---------------------------------------------------------------------------------------


def test_layer_star_form_draws_as_the_plain_value(case_file):
    a = load_case(case_file(FULL + '<setmkbound mk="0" />' + box("bottom | left | right", (0, -1, 0), (1, 2, 1),
                                                                    layers="1,-1,2")))
    b = load_case(case_file(FULL + '<setmkbound mk="0" />' + box("bottom | left | right", (0, -1, 0), (1, 2, 1),
                                                                    layers="1,-1*,2*")))
    np.testing.assert_array_equal(a.particles.pos, b.particles.pos)
    assert a.np > 0


def test_layer_half_dp_ties_follow_gencases_arithmetic(case_file):
    """A layer grows the box's point by -v dp and its size by 2 v dp (GenCase): the top face of
    size 0.06 grown by 0.5 dp lands on (-0.005 + 0.07 + 0.05) / 0.01 = 11.4999... -> plane 11,
    where 0.06 + 0.005 would give the tie 11.5 -> 12; the right face (0.1 + 0.005: 15.5) goes up."""
    kw = dict(dp=0.01, pmin=(-0.05, -0.05, -0.05), pmax=(0.22, 0.22, 0.22))
    size = (0.1, 0.08, 0.06)
    top = load_case(case_file(FULL + '<setmkbound mk="0" />' + box("top", (0, 0, 0), size, layers="0.5"), **kw))
    right = load_case(case_file(FULL + '<setmkbound mk="0" />' + box("right", (0, 0, 0), size, layers="0.5"), **kw))
    k_top = np.round((top.particles.pos + 0.05) / 0.01).astype(int)
    k_right = np.round((right.particles.pos + 0.05) / 0.01).astype(int)
    assert set(k_top[:, 2]) == {11} and top.np == 11 * 9
    assert set(k_right[:, 0]) == {16} and right.np == 9 * 7
