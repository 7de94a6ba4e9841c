"""sphflex's particles against GenCase v5.0.185's on the probe cases of ``tests/tools/gencase_probes.py``.

Each probe case is a small DualSPHysics case (a few hundred to a few thousand particles) that
exercises one drawing rule at several dp. ``tests/data/gencase_probes/reference.json.gz`` holds
each case's XML and what GenCase made of it (written by ``python tests/tools/gencase_probes.py
oracle``; the GenCase binary is not needed here). Per case: the same particle set on the lattice
(and off it, within 1e-6 m), the same mk and type per particle, the same blocks in order and the
same constants (dp, h, b, cs0, masses, gamma, rhop0; 1e-9 relative). See docs/gencase-probes.md.

The cases sphflex does not reproduce today are listed in :data:`KNOWN_MISMATCHES` with what
differs; they are strict xfails, so a fix that makes one match fails here until its entry goes.
``python tests/tools/gencase_probes.py compare --known`` lists the entries to add or remove.
All cases take a few seconds: quick tier.
"""
import os

import pytest

from ..tools import gencase_probes as gp

REFERENCE = gp.load_reference() if os.path.exists(gp.REFERENCE) else {"cases": {}}
CASES = REFERENCE["cases"]

#: probe case -> what differs from GenCase (from ``gencase_probes.py compare``; counts are sphflex's
#: particles missing / extra / with another mk or type than GenCase's). docs/gencase-probes.md
#: describes each family.
KNOWN_MISMATCHES = {
    "circle_layers-neg_2d_dp0.01":
        "sphere: centre snapped to the lattice, r rounded to whole dp; shells differ too: missing 0, extra 115, wrong 0",
    "cyl_disc-layers-pos_2d_dp0.008":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 19, extra 10, wrong 0",
    "cyl_disc-layers-pos_2d_dp0.01":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 20, extra 16, wrong 0",
    "cyl_disc-layers-pos_2d_dp0.0137":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 12, extra 13, wrong 0",
    "cyl_disc-mode-face_2d_dp0.008":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 21, extra 5, wrong 0",
    "cyl_disc-mode-face_2d_dp0.01":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 17, extra 18, wrong 0",
    "cyl_disc-mode-face_2d_dp0.0137":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 12, extra 11, wrong 0",
    "cyl_layers-pos_3d_dp0.008":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 390, extra 114, wrong 0",
    "cyl_layers-pos_3d_dp0.01":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 236, extra 41, wrong 0",
    "cyl_layers-pos_3d_dp0.0137":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 144, extra 28, wrong 0",
    "cyl_mask1-2_3d_dp0.008":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 24, extra 1020, wrong 0",
    "cyl_mask1-2_3d_dp0.01":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 18, extra 489, wrong 0",
    "cyl_mask1-2_3d_dp0.0137":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 12, extra 212, wrong 0",
    "cyl_mask1_3d_dp0.008":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 24, extra 931, wrong 0",
    "cyl_mask1_3d_dp0.01":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 18, extra 432, wrong 0",
    "cyl_mask1_3d_dp0.0137":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 12, extra 183, wrong 0",
    "cyl_mask2_3d_dp0.008":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 24, extra 931, wrong 0",
    "cyl_mask2_3d_dp0.01":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 18, extra 432, wrong 0",
    "cyl_mask2_3d_dp0.0137":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 12, extra 183, wrong 0",
    "cyl_mask3_3d_dp0.008":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 24, extra 1020, wrong 0",
    "cyl_mask3_3d_dp0.01":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 18, extra 489, wrong 0",
    "cyl_mask3_3d_dp0.0137":
        "mask in full mode: GenCase draws only the unmasked surfaces; sphflex ignores it: missing 12, extra 212, wrong 0",
    "cyl_mode-face_3d_dp0.008":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 144, extra 110, wrong 0",
    "cyl_mode-face_3d_dp0.01":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 54, extra 42, wrong 0",
    "cyl_mode-face_3d_dp0.0137":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 18, extra 40, wrong 0",
    "cyl_mode-solid_3d_dp0.008":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 216, extra 142, wrong 0",
    "cyl_mode-solid_3d_dp0.01":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 144, extra 82, wrong 0",
    "cyl_mode-solid_3d_dp0.0137":
        "cylinder r rounded to whole dp; face/solid/layer shells differ: missing 54, extra 40, wrong 0",
    "cyl_oblique_3d_dp0.008":
        "cylinder: r rounded to whole dp, covers one ring smaller than the tube: missing 26, extra 31, wrong 0",
    "cyl_oblique_3d_dp0.01":
        "cylinder: r rounded to whole dp, covers one ring smaller than the tube: missing 138, extra 11, wrong 0",
    "cyl_oblique_3d_dp0.0137":
        "cylinder: r rounded to whole dp, covers one ring smaller than the tube: missing 31, extra 11, wrong 0",
    "cyl_x-r0.03_3d_dp0.01":
        "cylinder: r rounded to whole dp, covers one ring smaller than the tube: missing 0, extra 20, wrong 0",
    "cyl_z-r0.03_3d_dp0.01":
        "cylinder: r rounded to whole dp, covers one ring smaller than the tube: missing 0, extra 20, wrong 0",
    "default_box-all_2d_dp0.008":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 12, wrong 0, constants",
    "default_box-all_2d_dp0.01":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 12, wrong 0, constants",
    "default_box-all_2d_dp0.0137":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 12, wrong 0, constants",
    "default_box-solid_2d_dp0.008":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 98, wrong 0, constants",
    "default_box-solid_2d_dp0.01":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 82, wrong 0, constants",
    "default_box-solid_2d_dp0.0137":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 64, wrong 0, constants",
    "default_box-solid_3d_dp0.008":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 640, wrong 0, constants",
    "default_box-solid_3d_dp0.01":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 392, wrong 0, constants",
    "default_box-solid_3d_dp0.0137":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 163, wrong 0, constants",
    "default_circle_2d_dp0.008":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 41, wrong 0, constants",
    "default_circle_2d_dp0.01":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 30, wrong 0, constants",
    "default_circle_2d_dp0.0137":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 31, wrong 0, constants",
    "default_cyl_3d_dp0.008":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 240, wrong 0, constants",
    "default_cyl_3d_dp0.01":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 192, wrong 0, constants",
    "default_cyl_3d_dp0.0137":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 97, wrong 0, constants",
    "default_sphere_3d_dp0.008":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 1, extra 174, wrong 0, constants",
    "default_sphere_3d_dp0.01":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 141, wrong 0, constants",
    "default_sphere_3d_dp0.0137":
        "GenCase's default draw mode is solid: solids (fluid box too) lose their outer layer"
        ": missing 0, extra 62, wrong 0, constants",
    "drawmode_box-solid_3d_dp0.008":
        "3-D solid mode: GenCase keeps the (xmin,ymax) and (xmax,ymin) vertical edges: missing 14, extra 0, wrong 0",
    "drawmode_box-solid_3d_dp0.01":
        "3-D solid mode: GenCase keeps the (xmin,ymax) and (xmax,ymin) vertical edges: missing 10, extra 0, wrong 0",
    "drawmode_box-solid_3d_dp0.0137":
        "3-D solid mode: GenCase keeps the (xmin,ymax) and (xmax,ymin) vertical edges: missing 12, extra 0, wrong 0",
    "drawmode_box-wire_2d_dp0.008":
        "wire mode: GenCase also draws a diagonal of each face: missing 4, extra 0, wrong 0",
    "drawmode_box-wire_2d_dp0.01":
        "wire mode: GenCase also draws a diagonal of each face: missing 2, extra 0, wrong 0",
    "drawmode_box-wire_2d_dp0.0137":
        "wire mode: GenCase also draws a diagonal of each face: missing 4, extra 0, wrong 0",
    "drawmode_box-wire_3d_dp0.008":
        "wire mode: GenCase also draws a diagonal of each face: missing 36, extra 0, wrong 0",
    "drawmode_box-wire_3d_dp0.01":
        "wire mode: GenCase also draws a diagonal of each face: missing 26, extra 0, wrong 0",
    "drawmode_box-wire_3d_dp0.0137":
        "wire mode: GenCase also draws a diagonal of each face: missing 16, extra 0, wrong 0",
    "fill_fillbox-border_2d_dp0.008":
        "border alone: GenCase fills the void, walls unchanged; sphflex refuses the seed",
    "fill_fillbox-border_2d_dp0.01":
        "border alone: GenCase fills the void, walls unchanged; sphflex refuses the seed",
    "fill_fillbox-border_2d_dp0.0137":
        "border alone: GenCase fills the void, walls unchanged; sphflex refuses the seed",
    "fill_fillbox-small_2d_dp0.008":
        "GenCase fills only points strictly inside the fill box; hswl: GenCase takes the tallest fluid column"
        ": missing 0, extra 46, wrong 0, constants",
    "fill_fillbox-small_2d_dp0.01":
        "GenCase fills only points strictly inside the fill box; hswl: GenCase takes the tallest fluid column"
        ": missing 0, extra 36, wrong 0, constants",
    "fill_fillbox-small_2d_dp0.0137":
        "GenCase fills only points strictly inside the fill box; hswl: GenCase takes the tallest fluid column"
        ": missing 0, extra 26, wrong 0, constants",
    "fill_fillbox-void_2d_dp0.008":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillbox-void_2d_dp0.01":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillbox-void_2d_dp0.0137":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillbox-void_3d_dp0.008":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillbox-void_3d_dp0.01":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillbox-void_3d_dp0.0137":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillpoint-border_3d_dp0.008":
        "fillpoint 'void | border': GenCase changes nothing: missing 0, extra 756, wrong 510",
    "fill_fillpoint-border_3d_dp0.01":
        "fillpoint 'void | border': GenCase changes nothing: missing 0, extra 315, wrong 286",
    "fill_fillpoint-border_3d_dp0.0137":
        "fillpoint 'void | border': GenCase changes nothing: missing 0, extra 72, wrong 108",
    "fill_fillpoint-circle_2d_dp0.008":
        "sphere: centre snapped to the lattice, r rounded to whole dp; hswl: GenCase takes the tallest fluid column"
        ": missing 8, extra 5, wrong 13, constants",
    "fill_fillpoint-circle_2d_dp0.01":
        "sphere: centre snapped to the lattice, r rounded to whole dp; hswl: GenCase takes the tallest fluid column"
        ": missing 0, extra 18, wrong 17, constants",
    "fill_fillpoint-circle_2d_dp0.0137":
        "sphere: centre snapped to the lattice, r rounded to whole dp; hswl: GenCase takes the tallest fluid column"
        ": missing 0, extra 11, wrong 12, constants",
    "fill_fillpoint-void_2d_dp0.008":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillpoint-void_2d_dp0.01":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillpoint-void_2d_dp0.0137":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillpoint-void_3d_dp0.008":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillpoint-void_3d_dp0.01":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillpoint-void_3d_dp0.0137":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillvoidpoint_2d_dp0.008":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillvoidpoint_2d_dp0.01":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "fill_fillvoidpoint_2d_dp0.0137":
        "particles match; hswl: GenCase takes the tallest fluid column (+1 dp when filled)"
        ": missing 0, extra 0, wrong 0, constants",
    "free_disc-over-box_2d_dp0.008":
        "free drawing: GenCase draws ceil(r/dp) rings spaced r/n apart, sphflex rings at k dp"
        ": missing 168, extra 149, wrong 0, constants",
    "free_disc-over-box_2d_dp0.0137":
        "free drawing: GenCase draws ceil(r/dp) rings spaced r/n apart, sphflex rings at k dp"
        ": missing 63, extra 54, wrong 0, constants",
    "free_disc_2d_dp0.008":
        "free drawing: GenCase draws ceil(r/dp) rings spaced r/n apart, sphflex rings at k dp"
        ": missing 168, extra 141, wrong 0",
    "free_disc_2d_dp0.0137":
        "free drawing: GenCase draws ceil(r/dp) rings spaced r/n apart, sphflex rings at k dp"
        ": missing 63, extra 42, wrong 0",
    "layers_top-half_3d_dp0.01":
        "layer v = faces of the box grown by v dp: corner/edge cells missing: missing 0, extra 99, wrong 0",
    "matrix_move-cyl_3d_dp0.01":
        "the sphere / cylinder rounding rule: missing 7, extra 43, wrong 0",
    "newvar_builtin-H_2d_dp0.008":
        "GenCase's own variable H (smoothing length) replaces the user's H: missing 11, extra 45, wrong 0",
    "newvar_builtin-H_2d_dp0.01":
        "GenCase's own variable H (smoothing length) replaces the user's H: missing 9, extra 37, wrong 0",
    "newvar_builtin-H_2d_dp0.0137":
        "GenCase's own variable H (smoothing length) replaces the user's H: missing 7, extra 25, wrong 0",
    "polygon_pentagon_2d_dp0.01":
        "a point exactly 0.6 dp from a snapped triangle's edge (in its plane), float noise: missing 1, extra 0, wrong 0",
    "polygon_turned-box-solid_3d_dp0.008":
        "a solid box turned about (1, 1, 0.5): GenCase's triangles of its faces are not known: missing 2, extra 0, wrong 0",
    "polygon_turned-box-solid_3d_dp0.01":
        "a solid box turned about (1, 1, 0.5): GenCase's triangles of its faces are not known: missing 1, extra 0, wrong 0",
    "refused_drawellipsoid_3d_dp0.008":
        "sphflex refuses <drawellipsoid>; GenCase draws it",
    "refused_drawellipsoid_3d_dp0.01":
        "sphflex refuses <drawellipsoid>; GenCase draws it",
    "refused_drawellipsoid_3d_dp0.0137":
        "sphflex refuses <drawellipsoid>; GenCase draws it",
    "refused_drawpoints_2d_dp0.008":
        "sphflex refuses <drawpoints>; GenCase draws it",
    "refused_drawpoints_2d_dp0.01":
        "sphflex refuses <drawpoints>; GenCase draws it",
    "refused_drawpoints_2d_dp0.0137":
        "sphflex refuses <drawpoints>; GenCase draws it",
    "refused_layers-star_2d_dp0.008":
        "sphflex refuses layer values with '*'",
    "refused_layers-star_2d_dp0.01":
        "sphflex refuses layer values with '*'",
    "refused_layers-star_2d_dp0.0137":
        "sphflex refuses layer values with '*'",
    "refused_redraw_2d_dp0.008":
        "sphflex refuses <redraw>; GenCase draws it",
    "refused_redraw_2d_dp0.01":
        "sphflex refuses <redraw>; GenCase draws it",
    "refused_redraw_2d_dp0.0137":
        "sphflex refuses <redraw>; GenCase draws it",
    "refused_redrawbox_2d_dp0.008":
        "sphflex refuses <redrawbox>; GenCase draws it",
    "refused_redrawbox_2d_dp0.01":
        "sphflex refuses <redrawbox>; GenCase draws it",
    "refused_redrawbox_2d_dp0.0137":
        "sphflex refuses <redrawbox>; GenCase draws it",
    "state_resetdraw_2d_dp0.008":
        "resetdraw erases the points drawn before, restores the solid default: missing 0, extra 102, wrong 0, constants",
    "state_resetdraw_2d_dp0.01":
        "resetdraw erases the points drawn before, restores the solid default: missing 0, extra 86, wrong 0, constants",
    "state_resetdraw_2d_dp0.0137":
        "resetdraw erases the points drawn before, restores the solid default: missing 0, extra 68, wrong 0, constants",
}


def _params():
    out = []
    for name in sorted(CASES):
        if name in KNOWN_MISMATCHES:
            out.append(pytest.param(name, marks=pytest.mark.xfail(strict=True, reason=KNOWN_MISMATCHES[name])))
        else:
            out.append(name)
    return out


@pytest.mark.parametrize("name", _params())
def test_probe_case_same_as_gencase(name, tmp_path):
    res = gp.compare_case(CASES[name], str(tmp_path))
    assert res["ok"], gp.describe(res)


def test_reference_data_present_and_small():
    assert os.path.exists(gp.REFERENCE), "run: python tests/tools/gencase_probes.py oracle DIR --gencase PATH"
    assert len(CASES) >= 200
    assert os.path.getsize(gp.REFERENCE) < 1_000_000


def test_known_mismatches_name_stored_cases():
    assert sorted(set(KNOWN_MISMATCHES) - set(CASES)) == []


def test_generator_still_writes_the_stored_cases():
    """The stored XML is what the generator writes today (else rerun ``oracle``)."""
    cases = gp.all_cases()
    assert sorted(cases) == sorted(CASES)
    changed = [n for n, (_dim, _dp, xml) in cases.items() if CASES[n]["xml"] != xml]
    assert changed == []
