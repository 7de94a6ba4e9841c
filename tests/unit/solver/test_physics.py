"""Kernels and pair physics: normalisation, gradients, float32 typing, CUDA compilation."""
import math

import numpy as np
import pytest

from sphflex.solver.physics import cpu, density_diffusion, eos, kernels, shifting, sps, tlsph, viscosity
from sphflex.solver.physics.kernels import CUBIC, WENDLAND, kernel_constants


@pytest.mark.parametrize("kind", [WENDLAND, CUBIC])
@pytest.mark.parametrize("dim", [2, 3])
def test_kernel_integrates_to_one(kind, dim):
    h = 0.37
    c = kernel_constants(kind, dim, h, h / 1.3)
    w = cpu.wendland_w if kind == WENDLAND else cpu.cubic_w
    r = np.linspace(0.0, 2.0 * h, 20001)
    vals = np.array([w(x * x, 1.0 / h, c["alpha"]) for x in r])
    shell = 2 * math.pi * r if dim == 2 else 4 * math.pi * r * r
    assert np.trapezoid(vals * shell, r) == pytest.approx(1.0, abs=1e-6)
    assert w((2.0 * h) ** 2 * 1.0001, 1.0 / h, c["alpha"]) == 0.0


@pytest.mark.parametrize("kind", [WENDLAND, CUBIC])
def test_gradient_factor_matches_finite_differences(kind):
    h = 0.5
    c = kernel_constants(kind, 3, h, h)
    w = cpu.wendland_w if kind == WENDLAND else cpu.cubic_w
    fac = cpu.wendland_fac if kind == WENDLAND else cpu.cubic_fac
    for r in np.linspace(0.05, 0.99, 17):
        e = 1e-6
        dwdr = (w((r + e) ** 2, 1 / h, c["alpha"]) - w((r - e) ** 2, 1 / h, c["alpha"])) / (2 * e)
        assert fac(r * r, 1 / h, c["bfac"]) * r == pytest.approx(dwdr, rel=1e-6, abs=1e-9)
    assert fac(4.01 * h * h, 1 / h, c["bfac"]) == 0.0


def test_float32_stays_float32():
    from numba import float32

    for fn, args in [(cpu.wendland_fac, 3), (cpu.cubic_fac, 3), (cpu.wendland_w, 3), (cpu.cubic_w, 3),
                     (cpu.tait_pressure, 5), (cpu.visc_artificial, 6), (cpu.visc_laminar, 5),
                     (cpu.ddt_molteni, 6), (cpu.ddt_fourtakas, 11), (cpu.wendland_shape, 2),
                     (cpu.cubic_shape, 2), (cpu.visc_artificial_unit, 3), (cpu.ddt_fourtakas_psi, 7)]:
        sig = (float32,) * args
        fn.compile(sig)
        res = fn.overloads[sig].signature.return_type
        assert str(res) == "float32", (fn, res)
    t = (float32,) * 10
    cpu.sps_tau.compile(t)
    assert all(str(x) == "float32" for x in cpu.sps_tau.overloads[t].signature.return_type)


def test_fourtakas_series_matches_pow():
    rho0, b, gamma = 1000.0, 1.1e6, 7.0
    a = 1 / gamma
    h1, h2, h3 = rho0 * a, rho0 * a * (a - 1) / 2, rho0 * a * (a - 1) * (a - 2) / 6
    for gdr in (-0.3, -0.01, 0.02, 0.3):     # g . r_ab in m^2/s^2 (|r| up to 3 cm)
        exact = rho0 * ((1 + rho0 / b * gdr) ** a - 1)
        d = density_diffusion.fourtakas(0.0, 0.0, gdr, 1.0, 1.0, 1.0, 1.0, rho0 / b, h1, h2, h3)
        assert -d / 2 == pytest.approx(exact, rel=1e-9)


def test_shifting_pair_term():
    """One pair's share of grad C and div r: V F r_ab and -V F |r_ab|^2."""
    a, b, c, d = shifting.concentration_terms(0.3, 0.0, -0.4, 0.25, -2.0, 0.5)
    assert (a, b, c, d) == pytest.approx((-0.3, 0.0, 0.4, 0.25))


def test_tait_and_laminar_values():
    assert eos.tait_pressure(1010.0, 1e5, 1e-3, 7.0, 1.0) == pytest.approx(1e5 * (1.01 ** 7 - 1))
    # k = m 4 nu (r . gradW) / ((rho_a + rho_b) (r^2 + eta^2))
    k = viscosity.laminar(1 / 2.0, 4e-6, 1 / 2000.0, 0.1, -3.0)
    assert k == pytest.approx(0.1 * 4e-6 * -3.0 / (2000.0 * 2.0))
    assert viscosity.artificial(+1.0, 1.0, 0.1, 1.0, 1.0, 1.0) == 0.0      # receding pairs: none
    txx, *_ = sps.sps_tau(1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.01, 0.0, 1.0, 2 / 3)
    assert txx == pytest.approx(2 * 0.01 * math.sqrt(4.0) * 1.0)


PHYSICS = [
    (kernels.wendland_fac, 3), (kernels.wendland_w, 3), (kernels.cubic_fac, 3), (kernels.cubic_w, 3),
    (eos.tait_pressure, 5), (viscosity.artificial, 6), (viscosity.laminar, 5),
    (density_diffusion.molteni, 6), (density_diffusion.fourtakas, 11), (sps.sps_tau, 10),
    (tlsph.svk_pk2, 11), (tlsph.pk1, 15), (tlsph.strain_energy_density, 4), (tlsph.hourglass_factor, 12),
    (tlsph.von_mises, 6), (kernels.wendland_shape, 2), (kernels.cubic_shape, 2), (viscosity.artificial_unit, 3),
    (density_diffusion.fourtakas_psi, 7), (shifting.concentration_terms, 6),
]


def _nvvm_or_skip():
    """Skip only when the CUDA compiler itself (NVVM) is missing; any other failure is a test failure."""
    cuda = pytest.importorskip("numba.cuda")
    try:
        from numba.cuda.cudadrv import nvvm
    except ImportError as exc:       # pragma: no cover - a numba without its CUDA driver module
        pytest.skip(f"numba.cuda's NVVM bindings not importable: {exc}")
    if not nvvm.is_available():
        pytest.skip("CUDA toolkit (NVVM library) not found: PTX cannot be compiled on this machine")
    return cuda


@pytest.mark.parametrize("fn,nargs", PHYSICS, ids=[f.__name__ for f, _ in PHYSICS])
@pytest.mark.parametrize("prec", ["float32", "float64"])
def test_physics_compiles_for_cuda(fn, nargs, prec):
    """The same source compiles to PTX as a CUDA device function (no GPU needed)."""
    cuda = _nvvm_or_skip()
    from numba import float32, float64

    t = float32 if prec == "float32" else float64
    ptx, res = cuda.compile_ptx(fn, (t,) * nargs, device=True, cc=(8, 0))
    assert ".visible .func" in ptx
    assert ("f32" in ptx) if prec == "float32" else ("f64" in ptx)


def test_ptx_compile_reports_a_typing_error():
    """A device function with a typing error fails to compile to PTX: the compile check above
    would catch a real error in a physics function instead of skipping it."""
    cuda = _nvvm_or_skip()
    from numba import float64
    from numba.core.errors import TypingError

    errors = (TypingError,)
    try:    # numba-cuda (the [gpu] extra) has its own copy of numba's error classes
        from numba.cuda.core.errors import TypingError as CudaTypingError

        errors += (CudaTypingError,)
    except ImportError:
        pass

    def broken(x):
        return x.no_such_attribute + 1.0

    with pytest.raises(errors):
        cuda.compile_ptx(broken, (float64,), device=True, cc=(8, 0))


def test_pair_loop_forms_match_the_full_terms():
    """The factored forms the fluid loop sums (constants applied once per particle) equal the
    documented pair terms (to float32 rounding: the module constants are float32, so plain Python
    evaluates these in single precision)."""
    h, dp = 0.02, 0.01
    for kind in (WENDLAND, CUBIC):
        kc = kernel_constants(kind, 2, h, dp)
        shape = kernels.wendland_shape if kind == WENDLAND else kernels.cubic_shape
        arg = 0.5 / h if kind == WENDLAND else 1 / h
        fac = kernels.wendland_fac if kind == WENDLAND else kernels.cubic_fac
        for r in (0.1 * h, 0.9 * h, 1.5 * h, 2.5 * h):
            assert kc["bfac"] * shape(r * r, arg) == pytest.approx(fac(r * r, 1 / h, kc["bfac"]), rel=1e-6, abs=0)
    dot, inv_re, inv_rsum, alpha_c0, m = -0.3, 1 / 5e-4, 1 / 2003.0, 0.02 * 30.0, 4e-2
    full = viscosity.artificial(dot, inv_re, h, alpha_c0, inv_rsum, m)
    assert m * viscosity.artificial_unit(dot, inv_re * inv_rsum, -2 * h * alpha_c0) == pytest.approx(full, rel=1e-6)
    b, rho0, gamma = 1.2e5, 1000.0, 7.0
    h1, h2, h3 = rho0 / gamma, rho0 / gamma * (1 / gamma - 1) / 2, rho0 / gamma * (1 / gamma - 1) * (1 / gamma - 2) / 6
    psi = density_diffusion.fourtakas_psi(1003.0, 1001.0, 0.05, rho0 / b, h1, h2, h3)
    full = density_diffusion.fourtakas(1003.0, 1001.0, 0.05, 2.0, 3.0, 0.5, 0.7, rho0 / b, h1, h2, h3)
    assert 0.7 * 2 * psi * 3.0 * 2.0 * 0.5 == pytest.approx(full, rel=1e-6)
