"""GenCase drawing conventions on small hand-checked cases."""
import math

import numpy as np
import pytest

from sphflex import load_case
from sphflex.errors import CaseError


def box(fill, p, s, layers=None, tag="size"):
    lay = f'<layers vdp="{layers}" />' if layers else ""
    return (f'<drawbox><boxfill>{fill}</boxfill><point x="{p[0]}" y="{p[1]}" z="{p[2]}" />'
            f'<{tag} x="{s[0]}" y="{s[1]}" z="{s[2]}" />{lay}</drawbox>')


def ij(case, mk=None):
    p = case.particles
    sel = slice(None) if mk is None else p.mk == mk
    lat = (p.pos[sel] - np.array(case.definition.pointmin)) / case.constants.dp
    return np.round(lat).astype(int)


def test_solid_box_includes_both_faces(case_file):
    c = load_case(case_file('<setmkfluid mk="0" />' + box("solid", (0, -1, 0), (1, 2, 1))))
    assert c.np == 11 * 11
    p = c.particles.pos
    assert p[:, 0].min() == pytest.approx(0) and p[:, 0].max() == pytest.approx(1)
    assert np.all(p[:, 1] == 0)
    assert c.dim == 2


def test_endpoint_same_as_size(case_file):
    a = load_case(case_file('<setmkfluid mk="0" />' + box("solid", (0, -1, 0), (1, 2, 1))))
    b = load_case(case_file('<setmkfluid mk="0" />' + box("solid", (0, -1, 0), (1, 1, 1), tag="endpoint")))
    np.testing.assert_array_equal(a.particles.pos, b.particles.pos)


@pytest.mark.parametrize("fill,count", [("bottom | left | right", 31), ("all^top", 31), ("all", 40),
                                        ("top", 11), ("left|right", 22)])
def test_box_faces(case_file, fill, count):
    c = load_case(case_file('<setmkbound mk="0" />' + box(fill, (0, -1, 0), (1, 2, 1))))
    assert c.np == count


def test_face_layers_move_outwards_keep_extent(case_file):
    c = load_case(case_file('<setmkbound mk="0" />' + box("bottom", (0, -1, 0), (1, 2, 1), layers="0,1,2")))
    k = ij(c)
    assert c.np == 33
    assert sorted(set(k[:, 2])) == [8, 9, 10]            # z = -0.2, -0.1, 0
    assert k[:, 0].min() == 10 and k[:, 0].max() == 20   # x extent unchanged


def test_later_draw_replaces_earlier(case_file):
    cmds = ('<setmkfluid mk="0" />' + box("solid", (0, -1, 0), (1, 2, 1))
            + '<setmkbound mk="0" />' + box("bottom | left | right", (0, -1, 0), (1, 2, 1)))
    c = load_case(case_file(cmds))
    counts = {b.kind: b.count for b in c.blocks}
    assert counts == {"fixed": 31, "fluid": 121 - 31}
    assert [b.kind for b in c.blocks] == ["fixed", "fluid"]     # boundaries come first
    assert c.blocks[0].mk == 10 and c.blocks[1].mk == 1           # mkbound + fluidcount + 1


def test_half_dp_ties_round_up(case_file):
    c = load_case(case_file('<setmkfluid mk="0" />' + box("solid", (0.05, -1, 0.05), (0.4, 2, 0.4)),
                            pmin=(0, 0, 0)))
    k = ij(c)
    assert (k[:, 0].min(), k[:, 0].max()) == (1, 5)


def test_domain_excludes_points_on_pointmax(case_file):
    c = load_case(case_file('<setmkfluid mk="0" />' + box("solid", (0, -1, 0), (1, 2, 1)),
                            pmin=(0, 0, 0), pmax=(1, 0, 1)))
    assert c.np == 10 * 10
    assert c.particles.pos[:, 0].max() == pytest.approx(0.9)


def test_disk_takes_points_within_r_plus_half_dp(case_file):
    c = load_case(case_file('<setmkbound mk="0" /><drawsphere radius="0.5"><point x="1" y="0" z="1" /></drawsphere>'))
    i, j = np.meshgrid(np.arange(-8, 9), np.arange(-8, 9))
    assert c.np == int(np.sum(i * i + j * j <= 5.5 ** 2))
    r = np.hypot(c.particles.pos[:, 0] - 1, c.particles.pos[:, 2] - 1)
    assert r.max() <= 0.55 + 1e-12


def test_cylinder_3d(case_file):
    cmds = ('<setmkbound mk="0" /><drawcylinder radius="0.3"><point x="1" y="1" z="0" />'
            '<point x="1" y="1" z="0.5" /></drawcylinder>')
    c = load_case(case_file(cmds, pmin=(-1, -1, -1), pmax=(3, 3, 3)))
    i, j = np.meshgrid(np.arange(-5, 6), np.arange(-5, 6))
    assert c.dim == 3
    # GenCase's rule (docs/gencase-conventions.md): 6 layers (z = 0 .. 0.5); the 4 middle ones
    # d < (R + 0.6) dp with R = 3, the two covers d <= r = 3 dp, where float noise leaves out 2 of
    # the 4 points at exactly d = r in each cover: GenCase v5.0.185 draws 202 points for this case
    # (run by hand with <setdrawmode mode="full" />)
    d2 = i * i + j * j
    assert c.np == 4 * int(np.sum(d2 < 3.6 ** 2)) + 2 * (int(np.sum(d2 <= 3 ** 2)) - 2) == 202


def test_free_drawn_cylinder_rings(case_file):
    cmds = ('<setfrdrawmode auto="true" /><setmkbound mk="0" /><drawcylinder radius="0.5">'
            '<point x="1" y="-1" z="1" /><point x="1" y="1" z="1" /></drawcylinder><setfrdrawmode auto="false" />')
    c = load_case(case_file(cmds))
    # centre + rings k = 1..5 of ceil(2 pi k) arcs, each ring closing on its start point (written twice)
    assert c.np == 1 + sum(math.ceil(2 * math.pi * k) + 1 for k in range(1, 6))
    r = np.hypot(c.particles.pos[:, 0] - 1, c.particles.pos[:, 2] - 1) / 0.1
    np.testing.assert_allclose(r, np.round(r), atol=1e-9)
    top = c.particles.pos[np.isclose(r, 5)]
    assert np.any(np.isclose(top[:, 0], 1) & np.isclose(top[:, 2], 1.5))   # rings start at +z



def test_free_drawn_cylinder_rings_off_whole_dp(case_file):
    # r = 0.33 = 3.3 dp: ceil(3.3) = 4 rings at k * 0.0825, ring k with ceil(2 pi k 0.825) arcs
    # (GenCase v5.0's rule, measured on the free_disc probe cases and exploration radii)
    cmds = ('<setfrdrawmode auto="true" /><setmkbound mk="0" /><drawcylinder radius="0.33">'
            '<point x="1.03" y="-1" z="1.07" /><point x="1.03" y="1" z="1.07" /></drawcylinder>')
    c = load_case(case_file(cmds))
    assert c.np == 1 + sum(math.ceil(2 * math.pi * k * 0.825) + 1 for k in range(1, 5))
    r = np.hypot(c.particles.pos[:, 0] - 1.03, c.particles.pos[:, 2] - 1.07)
    np.testing.assert_allclose(np.unique(np.round(r, 9)), [0, 0.0825, 0.165, 0.2475, 0.33])


def test_free_drawn_cylinder_3d_layers_and_start(case_file):
    # along z: ceil(0.25 / 0.1) = 3 equal steps, 4 layers from z = 1 to 1.25; the rings start on +x
    cmds = ('<setfrdrawmode auto="true" /><setmkbound mk="0" /><drawcylinder radius="0.2">'
            '<point x="1" y="1" z="1" /><point x="1" y="1" z="1.25" /></drawcylinder>')
    c = load_case(case_file(cmds, pmin=(-1, -1, -1), pmax=(3, 3, 3)))
    p = c.particles.pos
    np.testing.assert_allclose(np.unique(np.round(p[:, 2], 9)), 1 + np.arange(4) * 0.25 / 3)
    per_layer = 1 + sum(math.ceil(2 * math.pi * k) + 1 for k in (1, 2))
    assert c.np == 4 * per_layer
    start = p[np.isclose(p[:, 2], 1) & np.isclose(p[:, 0], 1.2) & np.isclose(p[:, 1], 1)]
    assert len(start) == 2                                # +x, written twice (start and close)


def test_free_drawn_cylinder_tiny_radius_is_its_centre(case_file):
    # a radius of at most 0.75 dp draws the centre only (GenCase: 0.75 dp one point, 0.751 dp a ring)
    cmds = ('<setfrdrawmode auto="true" /><setmkbound mk="0" /><drawcylinder radius="0.07">'
            '<point x="1.03" y="-1" z="1.07" /><point x="1.03" y="1" z="1.07" /></drawcylinder>')
    assert load_case(case_file(cmds)).np == 1

def test_free_points_replace_lattice_points_nearby(case_file):
    cmds = ('<setmkfluid mk="0" />' + box("solid", (0, -1, 0), (2, 2, 2))
            + '<setfrdrawmode auto="true" /><setmkbound mk="0" /><drawcylinder radius="0.5">'
              '<point x="1" y="-1" z="1" /><point x="1" y="1" z="1" /></drawcylinder>')
    c = load_case(case_file(cmds))
    p = c.particles
    fluid = p.pos[p.mk == 1]
    bound = p.pos[p.mk == 10]
    d = np.min(np.linalg.norm(fluid[:, None, :] - bound[None, :, :], axis=2), axis=1)
    assert d.min() >= 0.75 * 0.1 - 1e-12


def fill_walls(fill_box):
    return ('<setmkbound mk="0" />' + box("bottom | left | right", (0, -1, 0), (1, 2, 1))
            + '<setmkfluid mk="0" /><fillbox x="0.5" y="0" z="0.5"><modefill>void</modefill>'
            + fill_box + '</fillbox>')


def test_fillbox_floods_inside_walls(case_file):
    c = load_case(case_file(fill_walls('<point x="-0.5" y="-1" z="-0.5" /><size x="2" y="2" z="1.2" />')))
    fluid = ij(c, mk=1)
    # the points strictly inside the fill box: x 0.1..0.9, z 0.1..0.6 (z = 0.7 is on its top
    # face); GenCase v5.0 fills these 54 (checked with the same case plus setdrawmode full)
    assert len(fluid) == 9 * 6
    assert fluid[:, 0].min() == 11 and fluid[:, 2].max() == 16


def test_fillbox_leaks_over_open_walls(case_file):
    c = load_case(case_file(fill_walls('<point x="-0.5" y="-1" z="-0.5" /><size x="2" y="2" z="2" />')))
    fluid = ij(c, mk=1)
    assert fluid[:, 0].min() == 6                        # went over the wall tops, outside the tank
    assert len(fluid) == 19 * 19 - 31                    # strictly inside the box (GenCase: 330)


def test_fill_seed_on_wall_fills_nothing(case_file):
    # GenCase v5.0 draws nothing when the seed is on a point the fill mode does not fill (here a
    # wall, mode void), and gives no error: exploration cases of docs/gencase-probes.md, "Fills"
    cmds = fill_walls('<point x="-0.5" y="-1" z="-0.5" /><size x="2" y="2" z="1" />').replace(
        'fillbox x="0.5" y="0" z="0.5"', 'fillbox x="0.5" y="0" z="0"')
    assert len(ij(load_case(case_file(cmds)), mk=1)) == 0


def test_fill_border_turns_the_modes_round(case_file):
    # 'border' alone fills every point inside the fill box; 'void | border' fills the points
    # that are not void (GenCase's rule: the kinds listed with border are where the fill stops)
    box_el = '<point x="-0.5" y="-1" z="-0.5" /><size x="2" y="2" z="1.2" />'
    every = load_case(case_file(fill_walls(box_el).replace("<modefill>void", "<modefill>border")))
    assert len(ij(every, mk=1)) == 19 * 11                 # the walls inside the box too (GenCase: 209)
    none = load_case(case_file(fill_walls(box_el).replace("<modefill>void", "<modefill>void | border")))
    assert len(ij(none, mk=1)) == 0                          # the seed is on a void point



def test_fill_keeps_off_free_points(case_file):
    # a void fill leaves out the lattice points within 0.75 dp of free points (they hold them)
    cmds = ('<setmkbound mk="0" />' + box("all", (0, -1, 0), (1, 2, 1))
            + '<setfrdrawmode auto="true" /><setmkbound mk="1" /><drawcylinder radius="0.2">'
              '<point x="0.5" y="-1" z="0.5" /><point x="0.5" y="1" z="0.5" /></drawcylinder>'
              '<setfrdrawmode auto="false" />'
            + '<setmkfluid mk="0" /><fillpoint x="0.2" y="0" z="0.2"><modefill>void</modefill></fillpoint>')
    c = load_case(case_file(cmds))
    p = c.particles
    disc, fluid = p.pos[p.mk == 11], p.pos[p.mk == 1]
    assert len(disc) == 1 + sum(math.ceil(2 * math.pi * k) + 1 for k in (1, 2))    # all kept
    d = np.min(np.linalg.norm(fluid[:, None, :] - disc[None, :, :], axis=2), axis=1)
    assert d.min() >= 0.75 * 0.1 - 1e-12
    # the interior points within 0.75 dp of a disc point are not filled (GenCase v5.0 agrees)
    ik = np.array([(i, k) for i in range(1, 10) for k in range(1, 10)]) * 0.1
    dd = np.min(np.hypot(ik[:, None, 0] - disc[None, :, 0], ik[:, None, 1] - disc[None, :, 2]), axis=1)
    held = int(np.sum(dd < 0.075))
    assert len(fluid) == 81 - held

def test_extrude_2d_diagonal_line(case_file):
    cmds = ('<setmkbound mk="0" /><drawextrude closed="false"><point x="0" y="-1" z="0" />'
            '<point x="1" y="-1" z="1" /><extrude x="0" y="2" z="0" /></drawextrude>')
    k = ij(load_case(case_file(cmds)))
    assert len(k) == 11 and np.all(k[:, 0] == k[:, 2])


def test_polygon_2d_triangle(case_file):
    cmds = ('<setmkbound mk="0" /><drawpolygon><point x="0" y="0" z="0" /><point x="1" y="0" z="0" />'
            '<point x="0" y="0" z="1" /></drawpolygon>')
    k = ij(load_case(case_file(cmds))) - 10
    s = k[:, 0] + k[:, 2]
    assert np.sum(s <= 10) == 66 and s.max() <= 11 and k[:, [0, 2]].min() >= 0


def test_void_removes_points(case_file):
    cmds = ('<setmkfluid mk="0" />' + box("solid", (0, -1, 0), (1, 2, 1))
            + '<setmkvoid />' + box("solid", (0, -1, 0), (0.45, 2, 1)))
    assert load_case(case_file(cmds)).np == 121 - 5 * 11


def test_lists_variables_and_times(case_file):
    lists = ('<list name="Col"><drawbox><boxfill>solid</boxfill><point x="#X" y="-1" z="0" />'
             '<size x="0" y="2" z="0.5" /></drawbox><setvar X="X+0.5" /></list>')
    cmds = '<newvar X="0" /><setmkfluid mk="0" /><runlist name="Col" times="3" />'
    k = ij(load_case(case_file(cmds, lists=lists)))
    assert sorted(set(k[:, 0])) == [10, 15, 20] and len(k) == 18


def test_matrix_move_and_rotate(case_file):
    moved = load_case(case_file('<move x="0.5" y="0" z="0" /><setmkfluid mk="0" />'
                                + box("solid", (0, -1, 0), (0.2, 2, 0.2))))
    assert moved.particles.pos[:, 0].min() == pytest.approx(0.5)
    rot = load_case(case_file('<rotate ang="90" x="0" y="1" z="0" /><setmkfluid mk="0" />'
                              + box("solid", (0, -1, 0), (1, 2, 0.0))))
    # a horizontal line of 11 points becomes a vertical one; GenCase turns by -ang (probe cases
    # matrix_rotate90-box_*: tests/regression/test_gencase_probes.py), so x -> +z about +y
    k = ij(rot)
    assert len(k) == 11 and len(set(k[:, 0])) == 1 and len(set(k[:, 2])) == 11
    assert rot.particles.pos[:, 2].min() == pytest.approx(0.0, abs=1e-12) and rot.particles.pos[:, 2].max() > 0.9


def test_inactive_points_then_reset(case_file):
    # GenCase's <resetdraw> (probes state_resetdraw, state_resetdraw-matrix, state_resetdraw-mk) restores its starting
    # state: points drawn again, draw mode solid (a 6 x 6 box keeps its 4 x 4 inside), no mk
    lists = '<list name="Shapes"><setactive drawpoints="0" />' + box("solid", (0, -1, 0), (1, 2, 1)) + '<resetdraw /></list>'
    cmds = '<setmkfluid mk="0" /><runlist name="Shapes" /><setmkfluid mk="0" />' + box("solid", (0, -1, 0), (0.5, 2, 0.5))
    assert load_case(case_file(cmds, lists=lists)).np == 16
    # the mk is forgotten too: GenCase then skips the next draw silently; sphflex skips it and warns
    cmds = ('<setmkfluid mk="0" /><runlist name="Shapes" />' + box("solid", (0, -1, 0), (0.5, 2, 0.5))
            + '<setmkbound mk="0" />' + box("solid", (0, -1, 0), (0.3, 2, 0.3)))
    case = load_case(case_file(cmds, lists=lists))
    assert case.np == 4 and set(case.particles.type) == {0}
    assert len(case.warnings) == 1 and "<drawbox>: draws nothing: no <setmkfluid>" in case.warnings[0]
    assert case.warnings[0].split(":")[1].isdigit()     # file:line: <drawbox>: ...


def test_resetdraw_erases_the_points_and_the_matrix(case_file):
    # GenCase (probes state_resetdraw, state_resetdraw-matrix): the points drawn
    # before <resetdraw> are gone, and the matrix (saved ones too) is the identity again
    cmds = ('<setmkbound mk="1" />' + box("solid", (1, -1, 1), (0.5, 2, 0.5))
            + '<move x="0.5" y="0" z="0.5" /><matrixsave /><resetdraw /><setdrawmode mode="full" />'
            + '<setmkfluid mk="0" />' + box("solid", (0, -1, 0), (0.5, 2, 0.5)))
    case = load_case(case_file(cmds))
    assert case.np == 36 and case.particles.pos[:, 0].min() == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(CaseError, match="no matrix was saved"):
        load_case(case_file(cmds.replace("<setdrawmode", "<matrixload /><setdrawmode")))


def test_dp_and_var_overrides(case_file):
    pre = '<predefinition><newvarcte W="1" /></predefinition>'
    cmds = '<setmkfluid mk="0" />' + box("solid", (0, -1, 0), ("#W", 2, 1))
    p = case_file(cmds, predefinition=pre)
    assert load_case(p).np == 121
    assert load_case(p, variables=["W=0.5"]).np == 6 * 11
    fine = load_case(p, dp=0.05)
    assert fine.np == 21 * 21 and fine.constants.dp == 0.05 and fine.variables["Dp"] == 0.05


def test_builtin_variables(case_file):
    cmds = '<setmkfluid mk="0" />' + box("solid", ("#PosMin_x+Dp", -1, 0), ("#2*Dp", 2, "#-Gravity_z/9.81"))
    k = ij(load_case(case_file(cmds)))
    assert (k[:, 0].min(), k[:, 0].max()) == (1, 3) and (k[:, 2].min(), k[:, 2].max()) == (10, 20)


def test_default_draw_mode_is_solid(case_file):
    # GenCase draws in solid mode until a <setdrawmode> (probe family default), also inside a
    # named list: an 11 x 11 box keeps its 9 x 9 inside
    cmds = '<setmkfluid mk="0" />' + box("solid", (0, -1, 0), (1, 2, 1))
    assert load_case(case_file(cmds, drawmode=None)).np == 81
    lists = '<list name="L">' + cmds + '</list>'
    assert load_case(case_file('<runlist name="L" />', lists=lists, drawmode=None)).np == 81
    assert load_case(case_file('<runlist name="L" />', lists=lists)).np == 121


#: the cells of the diagonal from (xmin, ymax) to (xmax, ymin) of a 10 x 8 dp face, from its
#: (xmin, ymin) corner (GenCase: probe case drawmode_box-wire_3d_dp0.01, the same box in dp)
DIAGONAL_10x8 = {(1, 7), (2, 6), (2, 7), (3, 5), (3, 6), (4, 5), (5, 4), (6, 3), (7, 2), (7, 3), (8, 1), (8, 2), (9, 1)}


def test_wire_box_has_the_diagonals_of_its_bottom_and_top(case_file):
    cmds = '<setdrawmode mode="wire" /><setmkfluid mk="0" />' + box("solid", (0, 0, 0), (1, 0.8, 0.6))
    c = load_case(case_file(cmds, pmin=(-0.5, -0.5, -0.5), pmax=(1.7, 1.7, 1.7)))
    k = ij(c) - 5
    assert c.np == 92 + 2 * len(DIAGONAL_10x8)          # the 12 edges of 11 x 9 x 7 points + 2 diagonals
    for z in (0, 6):
        face = {(i, j) for i, j, kk in k if kk == z and 0 < i < 10 and 0 < j < 8}
        assert face == DIAGONAL_10x8
    assert not any(0 < kk < 6 and 0 < i < 10 for i, j, kk in k)     # no diagonal on the sides


def test_solid_3d_box_keeps_its_diagonal_plane(case_file):
    # GenCase (probe drawmode_box-solid_3d): the inside of the box and, through its inside layers
    # of z, the cells of the diagonal plane, which reach the outer layer at (xmin, ymax), (xmax, ymin)
    cmds = '<setdrawmode mode="solid" /><setmkfluid mk="0" />' + box("solid", (0, 0, 0), (1, 0.8, 0.6))
    c = load_case(case_file(cmds, pmin=(-0.5, -0.5, -0.5), pmax=(1.7, 1.7, 1.7)))
    k = ij(c) - 5
    assert c.np == 9 * 7 * 5 + 2 * 5
    outer = {tuple(x) for x in k if x[0] in (0, 10) or x[1] in (0, 8)}
    assert outer == {(0, 8, z) for z in range(1, 6)} | {(10, 0, z) for z in range(1, 6)}


def test_box_without_boxfill_is_refused(case_file):
    # GenCase: "Some element is missing 'boxfill'" (probe cases heldout_no-boxfill_2d)
    with pytest.raises(CaseError, match="needs a <boxfill>"):
        load_case(case_file('<setmkfluid mk="0" /><drawbox><point x="0" y="-1" z="0" />'
                            '<size x="1" y="2" z="1" /></drawbox>'))


def test_thin_box_faces(case_file):
    # a 2-D box at y = 0 of size y = 0 is one plane thin in y: its bottom / left / right faces are
    # segments of that plane and draw nothing, its front face is the whole rectangle (probe cases
    # heldout_flat-y_2d, heldout_thin-plates_*)
    tank = '<setmkbound mk="0" />' + box("bottom | left | right", (0, 0, 0), (1, 0, 1))
    assert load_case(case_file('<setmkfluid mk="0" />' + box("solid", (2, -1, 2), (0.5, 2, 0.5)) + tank)).np == 36
    c = load_case(case_file('<setmkfluid mk="0" />' + box("front", (0, 0, 0), (1, 0, 1))))
    assert c.np == 121
    # a solid line of points (thin in y and z): its two ends along x, nothing along z
    line_x = '<setmkbound mk="0" />' + box("solid", (0, 0, 0.5), (1, 0, 0))
    line_z = '<setmkbound mk="0" />' + box("solid", (0.5, 0, 0), (0, 0, 1))
    fluid = '<setmkfluid mk="0" />' + box("solid", (2, -1, 2), (0.5, 2, 0.5))
    assert load_case(case_file(fluid + line_x)).np == 36 + 2
    assert load_case(case_file(fluid + line_z)).np == 36


def test_sphere_under_scale_keeps_radius_and_its_box(case_file):
    # the centre moves with the matrix, the radius stays; points are kept in the sphere's box
    # (centre +- r) carried by the matrix, plus 1 dp: a scale below 1 cuts the caps
    # (probe cases heldout_scaled-sphere_*, heldout_scaled-circle_2d)
    plain = load_case(case_file('<setmkbound mk="0" /><drawsphere radius="0.44"><point x="1" y="0" z="1" /></drawsphere>'))
    wide = load_case(case_file('<setmkbound mk="0" /><scale x="2" y="1" z="1" />'
                               '<drawsphere radius="0.44"><point x="0.5" y="0" z="1" /></drawsphere>'))
    np.testing.assert_allclose(np.sort(wide.particles.pos, axis=0), np.sort(plain.particles.pos, axis=0))
    flat = load_case(case_file('<setmkbound mk="0" /><scale x="1" y="1" z="0.5" />'
                               '<drawsphere radius="0.44"><point x="1" y="0" z="2" /></drawsphere>'))
    z = np.round((flat.particles.pos[:, 2] - 1) / 0.1).astype(int)
    assert z.min() == -3 and z.max() == 3          # floor(0.5 * 4.4 + 1.5) = 3, not R = 4
    assert flat.np == plain.np - 10                # the rows at +-4 dp: |dx| <= 2 (d < 4.6 dp)
