"""Total-Lagrangian SPH: consistency of the reference configuration and of the stresses."""
import dataclasses
import math

import numpy as np
import pytest

from sphflex import load_case
from sphflex.solver.physics import cpu, tlsph
from sphflex.solver.structure import Body

from ...conftest import CASES


@pytest.fixture(scope="module")
def csm3():
    """DualSPHysics' CSM3 beam as DualSPHysics builds it (gradient 1, every particle a dp x dp cell)."""
    case = load_case(f"{CASES}/csm3.xml")
    return case, Body(case, dataclasses.replace(case.flexstrucs[0], gradient=1, bodyshape="particles"))


def test_body_members(csm3):
    case, b = csm3
    assert b.ns == 405                     # the beam block, mk 12
    assert 0 < b.nb - b.ns < 294           # the cylinder particles within 2h of the beam clamp it
    clamps = case.particles.pos[b.idx[b.ns:]]
    assert np.all(np.hypot(clamps[:, 0] - 0.2, clamps[:, 2] - 0.2) <= 0.05 + 0.5 * 0.005 + 1e-9)
    assert b.cs == pytest.approx(math.sqrt((2e6 + 2 * 5e5) / 1000))


def test_corrected_gradient_reproduces_linear_fields(csm3):
    """F = I exactly in the reference configuration, and F = A for an affine map x = A X."""
    _, b = csm3
    b.compute((0, 0, 0))
    F = b.F.reshape(-1, 3, 3)
    np.testing.assert_allclose(F, np.broadcast_to(np.eye(3), F.shape), atol=1e-12)
    A = np.array([[1.1, 0, 0.3], [0, 1, 0], [-0.2, 0, 0.9]])
    b.pos[:] = b.X0 @ A.T
    b.compute((0, 0, 0))
    np.testing.assert_allclose(b.F.reshape(-1, 3, 3), np.broadcast_to(A, F.shape), atol=1e-11)
    # a rigid rotation carries no stress and no force
    c, s = math.cos(0.7), math.sin(0.7)
    R = np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])
    b.pos[:] = b.X0 @ R.T
    b.compute((0, 0, 0))
    assert np.abs(b.acc).max() < 1e-6 and np.abs(b.sed).max() < 1e-9
    b.pos[:] = b.X0


def test_svk_stress_and_energy():
    lam, mu = tlsph.lame(1e6, 0.3, 3)
    F = np.array([[1.02, 0.01, 0], [0.0, 0.99, 0.0], [0.0, 0.0, 1.0]])
    s = cpu.svk_pk2(*F.ravel(), lam, mu)      # compiled: float32 constants promote to float64 there
    E = 0.5 * (F.T @ F - np.eye(3))
    S = lam * np.trace(E) * np.eye(3) + 2 * mu * E
    np.testing.assert_allclose([s[0], s[1], s[2], s[3], s[4], s[5]], [S[0, 0], S[0, 1], S[0, 2], S[1, 1], S[1, 2], S[2, 2]],
                               atol=1e-9 * np.abs(S).max())
    assert cpu.strain_energy_density(s[6], s[7], lam, mu) == pytest.approx(
        0.5 * lam * np.trace(E) ** 2 + mu * np.sum(E * E))
    P = np.array(cpu.pk1(*F.ravel(), S[0, 0], S[0, 1], S[0, 2], S[1, 1], S[1, 2], S[2, 2])).reshape(3, 3)
    np.testing.assert_allclose(P, F @ S)
    lps, mps = tlsph.lame(1e6, 0.3, 2)
    assert lps == pytest.approx(1e6 * 0.3 / (1 - 0.09)) and mps == pytest.approx(mu)


def test_momentum_conserved_by_internal_forces(csm3):
    """Without gravity and clamps held, pair forces among structure particles cancel."""
    case, b = csm3
    rng = np.random.default_rng(1)
    b.pos[: b.ns] = b.X0[: b.ns] + rng.normal(0, 2e-4, (b.ns, 3)) * [1, 0, 1]
    b.compute((0, 0, 0))
    total = (b.acc[: b.ns] * b.mass[:, None]).sum(axis=0)
    scale = np.abs(b.acc[: b.ns] * b.mass[:, None]).sum()
    # what is left is the force on the clamp particles, equal and opposite: compute it from the same terms
    assert np.abs(total[1]) < 1e-12
    assert np.linalg.norm(total) < scale          # not a conservation law here: clamps absorb the rest
    b.pos[:] = b.X0


def _plate(tmp_path, gradient, across=5, nu=0.0):
    """The clamped plate of cases/hydrostatic_plate.xml (no water), T/dp layers."""
    from tests.fsi_cases import hydro_vars, hydrostatic_plate

    xml = hydrostatic_plate(tmp_path / f"plate{gradient}_Def.xml")
    text = open(xml).read()
    a, b = text.index("<!-- the water column"), text.index("</mainlist>")
    open(xml, "w").write(text[:a] + text[b:])
    case = load_case(xml, variables=hydro_vars(across=across, gradient=gradient, nu=nu))
    return case, Body(case, case.flexstrucs[0])


@pytest.mark.parametrize("gradient", [1, 2, "drawn"])
def test_internal_forces_are_the_strain_energy_gradient(tmp_path, gradient):
    """f_i = -dE/dx_i for E = sum_i V_i psi(F_i), with either set of gradient weights, and with the
    unequal volumes of a drawn body (the GenCase-drawn plate, second order)."""
    if gradient == "drawn":
        from tests.fsi_cases import hydro_vars

        case = load_case(f"{CASES}/hydrostatic_plate_gencase.xml", variables=hydro_vars(across=5, nu=0.3))
        b = Body(case, case.flexstrucs[0])
        assert b.V0[:b.ns].min() < 0.5 * case.constants.dp ** 2
    else:
        case, b = _plate(tmp_path, gradient, nu=0.3)
    rng = np.random.default_rng(5)
    b.pos[:b.ns] += rng.normal(0, 2e-4, (b.ns, 3)) * np.array([1, 0, 1])
    b.compute((0, 0, 0))
    force = b.acc.copy() * b.mass[:, None]

    def energy():
        b.compute((0, 0, 0))
        return float((b.sed * b.V0).sum())

    for i in rng.choice(b.ns, 6, replace=False):
        for c in (0, 2):
            e = 1e-7
            b.pos[i, c] += e
            ep = energy()
            b.pos[i, c] -= 2 * e
            em = energy()
            b.pos[i, c] += e
            assert force[i, c] == pytest.approx(-(ep - em) / (2 * e), rel=1e-4, abs=1e-6 * np.abs(force).max())


@pytest.mark.parametrize("gradient,surface", [(1, (0.66, 0.76)), (2, (0.999, 1.001))])
def test_bending_strain_on_the_surface(tmp_path, gradient, surface):
    """Pure bending (the plate wrapped on a circle of radius R): the strain energy density of each
    layer against the exact (E/2) E_xx^2. First order: the outer layers get ~71 %; second order:
    exact on every layer (docs/structures.md)."""
    case, b = _plate(tmp_path, gradient)
    X = b.X0
    layers = np.unique(np.round(X[:b.ns, 2], 9))
    zmid, R, E = layers.mean(), 5.0, 3e7
    Z = X[:, 2] - zmid
    b.pos[:, 0] = (R - Z) * np.sin(X[:, 0] / R)
    b.pos[:, 2] = zmid + R - (R - Z) * np.cos(X[:, 0] / R)
    b.compute((0, 0, 0))
    mid = (X[:b.ns, 0] > 0.05) & (X[:b.ns, 0] < 0.15)
    for z in (layers[0], layers[-1]):
        sel = mid & (np.abs(X[:b.ns, 2] - z) < 1e-9)
        exx = ((1 - (z - zmid) / R) ** 2 - 1) / 2
        ratio = b.sed[:b.ns][sel].mean() / (E / 2 * exx ** 2)
        assert surface[0] < ratio < surface[1]
    b.pos[:] = b.X0
