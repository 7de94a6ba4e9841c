"""The drawn body (``<bodyshape value="drawn"/>``): particle volumes from the drawn faces, and the
particles of a structure drawn inside its clamps belonging to the clamps (docs/structures.md)."""
import dataclasses
import re

import numpy as np
import pytest

from sphflex import load_case
from sphflex.cases.model import TYPE_STRUCTURE
from sphflex.errors import CaseError
from sphflex.solver.structure import Body, _run_weights, drawn_layout

from ...conftest import CASES
from ...fsi_cases import hydro_vars

GENCASE_PLATE = f"{CASES}/hydrostatic_plate_gencase.xml"


@pytest.mark.parametrize("m", [1, 2, 3, 4, 5, 9, 21])
@pytest.mark.parametrize("gaps", [(0.0, 0.0), (0.5, 0.5), (0.0, 0.5), (0.3, -0.2), (-0.4, 0.45)])
def test_run_weights_integrate_the_drawn_interval(m, gaps):
    """Two faces known: the run integrates 1, x, x^2, x^3 over [-g_lo, m - 1 + g_hi] exactly (as
    many of them as there are free weights), with every weight positive."""
    g_lo, g_hi = gaps
    if m - 1 + g_lo + g_hi < 0.5:
        pytest.skip("a drawn interval under half a dp: no body")
    w = _run_weights(m, g_lo, g_hi)
    assert np.all(w > 0)
    x = np.arange(m)
    a, b = -g_lo, m - 1 + g_hi
    for p in range(min(4, m)):
        assert np.dot(w, x ** p) == pytest.approx((b ** (p + 1) - a ** (p + 1)) / (p + 1), rel=1e-12, abs=1e-12)


def test_run_weights_limits():
    """Faces on the end particles: Simpson for three particles, Gregory's 5/12, 13/12 for many; the
    section of a plate n dp thick gets its exact second moment n^3/12 (trapezoid: + n/6)."""
    np.testing.assert_allclose(_run_weights(3, 0.0, 0.0), [1 / 3, 4 / 3, 1 / 3])
    w = _run_weights(401, 0.0, 0.0)
    assert w[0] == pytest.approx(5 / 12, abs=3e-4) and w[1] == pytest.approx(13 / 12, abs=3e-4)
    for n in (4, 8, 10):
        y = np.arange(n + 1) - n / 2
        assert np.dot(_run_weights(n + 1, 0.0, 0.0), y * y) == pytest.approx(n ** 3 / 12)
    # one face known, the other end going on into a clamp (the body taken to end half a dp beyond
    # its particle): exact for 1 and x over [-1/2, m - 1 + g]
    for m, g in ((50, 0.0), (7, 0.3), (3, -0.2)):
        w = _run_weights(m, None, g)
        x = np.arange(m)
        b = m - 1 + g
        assert w.sum() == pytest.approx(b + 0.5)
        assert np.dot(w, x) == pytest.approx((b * b - 0.25) / 2)
        np.testing.assert_allclose(_run_weights(m, g, None), w[::-1])
    np.testing.assert_allclose(_run_weights(5, None, 0.5), np.ones(5))
    np.testing.assert_allclose(_run_weights(6, None, None), np.ones(6))


def _gencase_plate(tmp_path, order="plate last", across=5, **flex):
    text = open(GENCASE_PLATE).read()
    if order == "walls last":        # draw the plate before the walls: the walls take its end columns
        plate = re.search(r'\s*<setmkbound mk="1" />\s*<drawbox>.*?</drawbox>', text, flags=re.S).group(0)
        text = text.replace(plate, "")
        text = text.replace('<!-- tank walls', plate.strip() + '\n                    <!-- tank walls')
    if flex:
        extra = "".join(f'<{k} value="{v}" />' for k, v in flex.items())
        text = text.replace('<hgfactor value="0.0" />', '<hgfactor value="0.0" />' + extra)
    path = tmp_path / f"plate_{order.replace(' ', '_')}_Def.xml"
    path.write_text(text)
    return load_case(str(path), variables=hydro_vars(across=across))


def test_gencase_plate_is_the_drawn_box(tmp_path):
    """The plate box z = 0 .. T, x = 0 .. L drawn over the walls: its columns on x = 0 and x = L
    belong to the walls (the clamps), and the volumes integrate the T-thick section exactly."""
    across = 5
    case = _gencase_plate(tmp_path, across=across)
    fx = case.flexstrucs[0]
    assert (fx.gradient, fx.bodyshape) == (2, "drawn")       # the defaults
    dp = case.constants.dp
    keep, (conv, conv_mk), w = drawn_layout(case, fx)
    ps = case.particles
    assert len(conv) == 2 * (across + 1)                    # the two end columns, T/dp + 1 layers each
    assert np.all(conv_mk == case.mkconfig["mkboundfirst"])        # the walls, mkbound 0
    xs = np.round(ps.pos[conv, 0] / dp).astype(int)
    assert set(xs.tolist()) == {0, round(0.2 / dp)}
    x = ps.pos[keep]
    assert x[:, 0].min() == pytest.approx(dp) and x[:, 0].max() == pytest.approx(0.2 - dp)
    # each column: T/dp + 1 layers integrating [0, T] exactly (area and second moment)
    col = np.abs(x[:, 0] - 0.1) < 1e-9
    z = x[col, 2]
    assert len(z) == across + 1
    assert w[col].sum() * dp == pytest.approx(0.01)
    zc = z - 0.005
    assert np.dot(w[col] * dp, zc ** 2) == pytest.approx(0.01 ** 3 / 12, rel=1e-9)
    b = Body(case, fx)
    assert b.ns == len(keep)
    assert b.mass.sum() == pytest.approx(1000 * 0.01 * (0.2 - dp), rel=1e-9)     # rho_s x drawn area (L - dp between the supports)
    assert set(conv.tolist()) <= set(b.idx[b.ns:].tolist())                     # clamp rows of the body


def test_drawing_order_does_not_move_the_support(tmp_path):
    """Plate over the walls or walls over the plate: the same body, the same volumes, the same clamps."""
    a = _gencase_plate(tmp_path, "plate last")
    b = _gencase_plate(tmp_path, "walls last")
    ba, bb = Body(a, a.flexstrucs[0]), Body(b, b.flexstrucs[0])
    assert ba.ns == bb.ns and ba.nb == bb.nb
    oa = np.lexsort(ba.X0[:ba.ns].T)
    ob = np.lexsort(bb.X0[:bb.ns].T)
    np.testing.assert_allclose(ba.X0[:ba.ns][oa], bb.X0[:bb.ns][ob])
    np.testing.assert_allclose(ba.V0[:ba.ns][oa], bb.V0[:bb.ns][ob])
    ca = ba.X0[ba.ns:][np.lexsort(ba.X0[ba.ns:].T)]
    cb = bb.X0[bb.ns:][np.lexsort(bb.X0[bb.ns:].T)]
    np.testing.assert_allclose(ca, cb)


def test_particles_bodyshape_is_dualsphysics(tmp_path):
    """gradient 1 (and bodyshape "particles" by default with it): every plate particle is
    integrated, each a dp x dp cell, as DualSPHysics."""
    case = _gencase_plate(tmp_path, gradient=1)
    fx = case.flexstrucs[0]
    assert fx.bodyshape == "particles"
    b = Body(case, fx)
    ps = case.particles
    assert b.ns == int((ps.type == TYPE_STRUCTURE).sum())
    assert len(b.to_clamp) == 0
    np.testing.assert_allclose(b.V0, case.constants.dp ** 2)
    # and a drawn body with the first-order gradient: possible, both are independent settings
    case = _gencase_plate(tmp_path, gradient=1, bodyshape="drawn")
    assert Body(case, case.flexstrucs[0]).V0.min() < case.constants.dp ** 2


def test_native_layout_keeps_cell_volumes():
    """cases/csm3_native.xml and hydrostatic_plate.xml draw the particles' extent and say so
    (bodyshape "particles"): their bodies are unchanged."""
    for name, var in (("csm3_native.xml", {}), ("hydrostatic_plate.xml", {"across": "5"})):
        case = load_case(f"{CASES}/{name}", variables=var)
        fx = case.flexstrucs[0]
        assert (fx.gradient, fx.bodyshape) == (2, "particles")
        b = Body(case, fx)
        np.testing.assert_allclose(b.V0, case.constants.dp ** 2)


def test_csm3_beam_inside_the_cylinder_is_clamp():
    """DualSPHysics' CSM3 draws the beam from the cylinder's centre: with the defaults the beam
    particles drawn inside the cylinder belong to it, the body starts at its surface."""
    case = load_case(f"{CASES}/csm3.xml")
    fx = case.flexstrucs[0]
    b = Body(case, fx)
    ps = case.particles
    inside = ps.pos[b.to_clamp]
    assert len(inside) == 55
    assert np.all(np.hypot(inside[:, 0] - 0.2, inside[:, 2] - 0.2) < 0.05 + 0.6 * case.constants.dp)
    assert ps.pos[b.idx[:b.ns], 0].min() == pytest.approx(0.255)
    b1 = Body(case, dataclasses.replace(fx, gradient=1, bodyshape="particles"))
    assert b1.ns == 405 and len(b1.to_clamp) == 0


def test_bodyshape_values_are_checked(tmp_path):
    with pytest.raises(CaseError, match="bodyshape"):
        _gencase_plate(tmp_path, bodyshape="cells")


def test_a_body_all_inside_its_clamp_is_refused(tmp_path):
    text = open(GENCASE_PLATE).read()
    # a wall box drawn over the whole plate, after it
    text = text.replace('</mainlist>', '<setmkbound mk="0" /><drawbox><boxfill>solid</boxfill>'
                        '<point x="0" y="-0.1" z="0" /><size x="#L" y="0.2" z="#T" /></drawbox>'
                        '<setmkbound mk="1" /><drawbox><boxfill>solid</boxfill>'
                        '<point x="#L/2" y="-0.1" z="0" /><size x="0" y="0.2" z="#T" /></drawbox></mainlist>')
    path = tmp_path / "inside_Def.xml"
    path.write_text(text)
    case = load_case(str(path), variables=hydro_vars(across=5))
    with pytest.raises(CaseError, match="no particle outside its clamps"):
        Body(case, case.flexstrucs[0])


def test_gencase_h5_carries_the_drawn_body(tmp_path):
    """A run from a gencase .h5 builds the same body as one from the XML."""
    from sphflex.gencase import generate
    from sphflex.runner import open_case

    case, files = generate(GENCASE_PLATE, str(tmp_path / "out"), variables=hydro_vars(across=5), vtk=False)
    again = open_case(files[0])
    a, b = Body(case, case.flexstrucs[0]), Body(again, again.flexstrucs[0])
    assert a.ns == b.ns and len(a.to_clamp) == len(b.to_clamp) > 0
    np.testing.assert_array_equal(a.idx, b.idx)
    np.testing.assert_allclose(a.V0, b.V0)
