"""The fluid pair terms of sphflex.solver.physics.fluid: float32 stays float32, the factored forms
equal the documented terms, and a boundary particle's reaction is exactly the opposite of what the
fluid feels from it. (Called through their CPU builds: plain Python would evaluate them in single
precision, the module constants being float32.)"""
import math

import numpy as np
import pytest
from numba import float32, int64

from sphflex.solver.physics import cpu
from sphflex.solver.physics.kernels import CUBIC, WENDLAND, kernel_constants

#: (CPU dispatcher, number of leading int flags, number of float arguments)
FUNCTIONS = [(cpu.fluid_vel_dot_r, 0, 6), (cpu.fluid_tensile, 1, 4), (cpu.fluid_reciprocals, 1, 4),
             (cpu.fluid_visc_dt_quantum, 0, 6), (cpu.fluid_force_unit, 2, 24), (cpu.fluid_velgrad_unit, 0, 7),
             (cpu.fluid_ddt_unit, 0, 5), (cpu.fluid_reaction_unit, 2, 25)]


@pytest.mark.parametrize("fn,nflags,nargs", FUNCTIONS, ids=[f.py_func.__name__ for f, _, _ in FUNCTIONS])
def test_float32_stays_float32(fn, nflags, nargs):
    sig = (int64,) * nflags + (float32,) * nargs
    fn.compile(sig)
    res = fn.overloads[sig].signature.return_type
    types = getattr(res, "types", (res,))
    assert all(str(t) == "float32" for t in types), res


def _pair(rng, h):
    d = rng.uniform(-1.2 * h, 1.2 * h, 3)
    dv = rng.normal(0, 0.5, 3)
    return d, dv


@pytest.mark.parametrize("KER", [WENDLAND, CUBIC])
@pytest.mark.parametrize("VISC", [0, 1, 2, 3])
def test_reaction_is_the_opposite_of_the_fluid_force(KER, VISC):
    """Fluid particle f next to boundary particle b: ``m_f a_f`` from the fluid loop's factored
    form (``bfac m_b shape * force_unit``) plus ``m_b`` times the reaction vanish."""
    rng = np.random.default_rng(KER + 4 * VISC)
    h, dp, m_f, m_b = 0.013, 0.01, 0.1, 0.11
    kc = kernel_constants(KER, 3, h, dp)
    nu4, alpha_c0, eta2 = 4e-3, 0.05 * 30.0, 0.01 * h * h
    shape = (lambda r2: fluid_shape_w(r2, h)) if KER == WENDLAND else (lambda r2: fluid_shape_c(r2, h))
    fac_fn = cpu.wendland_fac if KER == WENDLAND else cpu.cubic_fac
    for _ in range(20):
        d, dv = _pair(rng, h)          # r_f - r_b, v_f - v_b
        r2 = float(d @ d)
        rho_f, rho_b = 1000 + rng.uniform(-5, 5), 1000 + rng.uniform(0, 8)
        p_f, p_b = rng.uniform(-300, 2000), rng.uniform(0, 2000)
        tau = rng.normal(0, 1e-3, 6) if VISC == 2 else np.zeros(6)
        wr = cpu.cubic_w(r2, 1 / h, kc["alpha"]) / kc["wdp"] if KER == CUBIC else 0.0
        t_f = cpu.fluid_tensile(KER, p_f, rho_f, 0.01, -0.2)
        t_b = cpu.fluid_tensile(KER, p_b, rho_b, 0.01, -0.2)
        # the fluid particle's view (target f, neighbour b)
        inv_re, inv_both = cpu.fluid_reciprocals(VISC, r2, rho_f, rho_b, eta2)
        dot = cpu.fluid_vel_dot_r(*d, *dv)
        pav = cpu.visc_artificial_unit(dot, inv_both, -2 * h * alpha_c0) if VISC == 1 else 0.0
        fx, fy, fz = cpu.fluid_force_unit(KER, VISC, *d, *dv, r2, p_f, p_b, 1 / rho_f, 1 / rho_b, t_f, wr, pav,
                                          inv_both, nu4, *tau, 0.01, -0.2)
        a_f = kc["bfac"] * m_b * shape(r2) * np.array([fx, fy, fz])
        # the boundary particle's view (target b, neighbour f): d and dv change sign, v . r does not
        fac = fac_fn(r2, 1 / h, kc["bfac"])
        inv_re_b = 1 / (r2 + eta2)
        inv_rsum = 1 / (rho_b + rho_f)
        pav_b = cpu.visc_artificial(dot, inv_re_b, h, alpha_c0, inv_rsum, m_f) if VISC == 1 else 0.0
        kv = cpu.visc_laminar(inv_re_b, nu4, inv_rsum, m_f, fac * r2) if VISC >= 2 else 0.0
        a_b = np.array(cpu.fluid_reaction_unit(KER, VISC, *(-d), *(-dv), r2, fac, wr, rho_b, p_b, t_b, rho_f, p_f,
                                               pav_b, kv, *tau, m_f, 0.01, -0.2))
        scale = np.abs(m_f * a_f).max() + 1e-300
        assert np.abs(m_f * a_f + m_b * a_b).max() <= 1e-12 * scale
        if r2 < 4 * h * h:
            assert scale > 1e-12


def fluid_shape_w(r2, h):
    return cpu.wendland_shape(r2, 0.5 / h)


def fluid_shape_c(r2, h):
    return cpu.cubic_shape(r2, 1 / h)


def test_pair_forms_match_the_documented_terms():
    """Laminar, SPS, velocity gradient and diffusion per unit of their factored constants."""
    h, dp = 0.02, 0.01
    kc = kernel_constants(WENDLAND, 2, h, dp)
    d = np.array([0.011, 0.0, -0.007])
    dv = np.array([0.3, 0.0, 0.2])
    r2 = float(d @ d)
    rho_a, rho_b, eta2, nu = 1003.0, 998.0, 0.01 * h * h, 1e-6
    sh = cpu.wendland_shape(r2, 0.5 / h)
    F = kc["bfac"] * sh                                # (1/r) dW/dr
    inv_re, inv_both = cpu.fluid_reciprocals(3, r2, rho_a, rho_b, eta2)
    assert inv_re == pytest.approx(1 / (r2 + eta2), rel=1e-14)
    assert inv_both == pytest.approx(1 / ((r2 + eta2) * (rho_a + rho_b)), rel=1e-14)
    f = np.array(cpu.fluid_force_unit(WENDLAND, 3, *d, *dv, r2, 0.0, 0.0, 1 / rho_a, 1 / rho_b, 0.0, 0.0, 0.0,
                                      inv_both, 4 * nu, *np.zeros(6), 0.01, -0.2))
    lo_shao = 4 * nu * (F * r2) / ((rho_a + rho_b) * (r2 + eta2)) * dv     # per unit m_b
    np.testing.assert_allclose(kc["bfac"] * sh * f, lo_shao, rtol=1e-12)
    s = np.array([1e-3, 2e-4, -3e-4, 5e-4, 1e-4, -2e-3])  # xx xy xz yy yz zz
    f = np.array(cpu.fluid_force_unit(WENDLAND, 2, *d, *dv, r2, 0.0, 0.0, 1 / rho_a, 1 / rho_b, 0.0, 0.0, 0.0,
                                      inv_both, 0.0, *s, 0.01, -0.2))
    S = np.array([[s[0], s[1], s[2]], [s[1], s[3], s[4]], [s[2], s[4], s[5]]])
    np.testing.assert_allclose(kc["bfac"] * sh * f, S @ (F * d), rtol=1e-12)
    g = np.array(cpu.fluid_velgrad_unit(*d, *dv, sh / rho_b)) * -kc["bfac"]     # per unit m_b
    grad = -np.outer(dv, F * d) / rho_b        # (du_i/dx_j) from -m_b/rho_b v_ab (x) grad W
    want = [grad[0, 0], grad[0, 1] + grad[1, 0], grad[0, 2] + grad[2, 0], grad[1, 1], grad[1, 2] + grad[2, 1],
            grad[2, 2]]
    np.testing.assert_allclose(g, want, rtol=1e-12, atol=1e-15)
    dkc = 0.1 * h * 30.0
    full = cpu.ddt_molteni(rho_a, rho_b, inv_re, F * r2, 1 / rho_b, dkc)     # per unit m_b
    unit = cpu.fluid_ddt_unit(rho_a - rho_b, sh, r2, inv_re, 1 / rho_b)
    assert 2 * dkc * kc["bfac"] * unit == pytest.approx(full, rel=1e-12)
    q = cpu.fluid_visc_dt_quantum(float(d @ dv), inv_re, r2, 4 * h * h, 1e3, 2e9)
    assert q == pytest.approx(max(float(d @ dv), 0.0) / (r2 + eta2) * 1e3, rel=1e-14)
    assert cpu.fluid_visc_dt_quantum(1.0, 1.0, 4.01 * h * h, 4 * h * h, 1e3, 2e9) == 0.0
    assert cpu.fluid_visc_dt_quantum(1e9, 1.0, 0.0, 4 * h * h, 1e3, 2e9) == 2e9
    assert cpu.fluid_tensile(WENDLAND, 5e3, 1000.0, 0.01, -0.2) == 0.0
    assert cpu.fluid_tensile(CUBIC, -5e3, 1000.0, 0.01, -0.2) == pytest.approx(-0.2 * -5e3 / 1e6)
    assert math.isclose(cpu.fluid_vel_dot_r(*d, *dv), float(d @ dv), rel_tol=1e-15)
