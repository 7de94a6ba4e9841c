"""The fluid pair loops against a slow all-pairs numpy reference on random particle sets."""
import math
from types import SimpleNamespace

import numba
import numpy as np
import pytest

from sphflex.solver import interactions as ia
from sphflex.solver._numba import LiteralCall
from sphflex.solver.neighbours import Grid, sort_by_cell
from sphflex.solver.physics.kernels import kernel_constants


def make_case(dim, h, dp, visc_treatment, visco):
    cs0 = 30.0
    const = SimpleNamespace(h=h, dp=dp, cs0=cs0, massfluid=1000 * dp ** dim, massbound=1000 * dp ** dim * 1.1,
                            rhop0=1000.0, b=cs0 ** 2 * 1000 / 7, gamma=7.0, gravity=(0.3, -0.2 if dim == 3 else 0, -9.81))
    params = {"Visco": visco, "ViscoTreatment": visc_treatment, "ViscoBoundFactor": 0.7, "DensityDTvalue": 0.1}
    return SimpleNamespace(constants=const, parameters=params)


def random_set(rng, dim, n, dp, box):
    k = int(math.ceil(n ** (1 / dim))) + 1
    axes = [np.arange(k) * dp] * dim
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)[:n]
    pos = np.zeros((n, 3))
    cols = [0, 2] if dim == 2 else [0, 1, 2]
    pos[:, cols] = grid + box + rng.uniform(-0.3, 0.3, size=(n, dim)) * dp
    return pos


def reference(KER, VISC, DDT, dim, C, kc, fp, fv, fr, ftau, bp, bv, br, massf, massb):
    """Direct evaluation of the formulas of docs/physics.md over all pairs."""
    h, eta2 = C.h, C.eta2
    tait = lambda r: C.cteb * ((r / C.rho0) ** C.gamma - 1)
    fpress, bpress = tait(fr), tait(br)

    def kern(r2):
        q = np.sqrt(r2) / h
        if KER == 2:
            fac = kc["bfac"] * np.maximum(1 - q / 2, 0) ** 3
            w = kc["alpha"] * np.maximum(1 - q / 2, 0) ** 4 * (2 * q + 1)
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                fac = np.where(q <= 1, kc["bfac"] * (2.25 * q - 3),
                               -0.75 * kc["bfac"] * np.maximum(2 - q, 0) ** 2 / q)
            w = kc["alpha"] * np.where(q <= 1, 1 - 1.5 * q * q + 0.75 * q ** 3, 0.25 * np.maximum(2 - q, 0) ** 3)
        return fac, w

    n = len(fp)
    ace = np.zeros((n, 3))
    drho = np.zeros(n)
    vdt = np.zeros(n)
    grad = np.zeros((n, 6))
    g = np.array([C.gx, C.gy, C.gz])
    for i in range(n):
        ti = fpress[i] / fr[i] ** 2 * (0.01 if fpress[i] > 0 else -0.2)
        acc = np.zeros(3)
        ar = 0.0
        dd = 0.0
        vmax = 0.0
        nbound = 0
        gv = np.zeros(6)
        for (P, V, R, PR, m, is_b) in ((fp, fv, fr, fpress, massf, False), (bp, bv, br, bpress, massb, True)):
            d = fp[i] - P
            r2 = (d * d).sum(1)
            fac, w = kern(r2)
            fac = np.where(r2 > 0, fac, 0.0)
            frv = fac[:, None] * d
            dv = fv[i] - V
            prs = (fpress[i] + PR) / (fr[i] * R)
            if KER == 1:
                wd = (w / kc["wdp"]) ** 4
                tj = PR / R ** 2 * np.where(PR > 0, 0.01, -0.2)
                prs = prs + wd * (ti + tj)
            acc -= (prs * m) @ frv
            ar += m * np.sum(dv * frv)
            dot = np.sum(d * dv, 1)
            inside = r2 <= 4 * h * h
            if inside.any():
                vmax = max(vmax, (np.maximum(dot, 0) / (r2 + eta2))[inside].max())
            if is_b:
                nbound += int(inside.sum())
            visco = C.visc_fb if is_b else C.visc_ff
            if VISC == 1:
                pv = -visco * h * np.minimum(dot, 0) / (r2 + eta2) / ((fr[i] + R) / 2) * m
                acc -= pv @ frv
            elif VISC >= 2:
                kv = m * visco * np.sum(d * frv, 1) / ((r2 + eta2) * (fr[i] + R))
                acc += kv @ dv
            if VISC == 2:
                tj = np.zeros((len(P), 6)) if is_b else ftau
                s = ftau[i] + tj
                sxx, sxy, sxz, syy, syz, szz = s.T
                acc[0] += np.sum(m * (sxx * frv[:, 0] + sxy * frv[:, 1] + sxz * frv[:, 2]))
                acc[1] += np.sum(m * (sxy * frv[:, 0] + syy * frv[:, 1] + syz * frv[:, 2]))
                acc[2] += np.sum(m * (sxz * frv[:, 0] + syz * frv[:, 1] + szz * frv[:, 2]))
                vol = -m / R
                gv[0] += np.sum(dv[:, 0] * vol * frv[:, 0])
                gv[1] += np.sum(dv[:, 0] * vol * frv[:, 1] + dv[:, 1] * vol * frv[:, 0])
                gv[2] += np.sum(dv[:, 0] * vol * frv[:, 2] + dv[:, 2] * vol * frv[:, 0])
                gv[3] += np.sum(dv[:, 1] * vol * frv[:, 1])
                gv[4] += np.sum(dv[:, 1] * vol * frv[:, 2] + dv[:, 2] * vol * frv[:, 1])
                gv[5] += np.sum(dv[:, 2] * vol * frv[:, 2])
            if not is_b and DDT:
                rgw = np.sum(d * frv, 1)
                if DDT == 1:
                    psi = fr[i] - R
                else:
                    x = C.rho0 / C.cteb * (d @ g)
                    psi = (fr[i] - R) - C.rho0 * ((1 + x) ** (1 / C.gamma) - 1)
                dd += np.sum(C.dkc * 2 * psi * rgw / (r2 + eta2) * m / R)
        if DDT in (1, 2) and nbound:
            dd = 0.0
        ace[i] = acc + g
        drho[i] = ar + dd
        vdt[i] = vmax
        grad[i] = gv
    return ace, drho, vdt, grad


#: every model choice at least once. Each (KER, VISC, DDT, dim, precision) is its own compiled
#: specialisation of the fluid loop (20-40 s each on a cold cache), so the quick tier checks
#: the choices of the example cases and one 3-D cubic laminar set; the validation tier (-m
#: validation) every set in float64 and, in float32, the sets of F32 (both kernels, both
#: dimensions, every viscosity: the float32 build of a set differs only in its types; all
#: seven in float32 cost the validation tier about 2 min of compilation more than it has).
CASES = [(2, 2, 1, 2), (2, 1, 3, 1), (2, 3, 2, 3), (2, 0, 0, 2), (1, 2, 1, 3), (1, 1, 2, 2), (2, 2, 2, 3)]
QUICK = {(2, 1, 2, 2, "float64"),      # dam break, hydrostatic plate
         (2, 1, 2, 2, "float32"),      # the dam break in float32
         (2, 2, 3, 2, "float64"),      # dam break on an elastic plate (laminar+SPS, Fourtakas full)
         (2, 2, 1, 2, "float64"),      # rolling tanks (laminar+SPS, Molteni)
         (1, 3, 0, 3, "float64")}      # cubic, laminar, no diffusion, 3-D
F32 = [(2, 1, 3, 1), (1, 2, 1, 3), (2, 3, 2, 3)]
MATRIX = sorted({c + ("float64",) for c in CASES} | {c + ("float32",) for c in F32} | QUICK)


def _tier(combos, quick):
    return [pytest.param(*c, marks=() if c in quick else pytest.mark.validation) for c in combos]


@pytest.mark.parametrize("KER,VISC,DDT,dim,precision", _tier(MATRIX, QUICK))
def test_fluid_forces_match_all_pairs(KER, VISC, DDT, dim, precision):
    rng = np.random.default_rng(7 + KER + 3 * VISC + 11 * DDT + dim)
    dp = 0.01
    h = 1.3 * dp * math.sqrt(dim)
    nf, nb = (260, 90) if dim == 2 else (340, 120)
    fp = random_set(rng, dim, nf, dp, 0.0)
    bp = random_set(rng, dim, nb, dp, 0.0)
    bp[:, 2] -= 0.06 if dim == 2 else 0.04
    fv = rng.normal(0, 0.5, (nf, 3))
    bv = rng.normal(0, 0.2, (nb, 3))
    if dim == 2:
        fv[:, 1] = 0
        bv[:, 1] = 0
        fp[:, 1] = bp[:, 1] = 0.0
    fr = 1000 + rng.uniform(-8, 12, nf)
    br = 1000 + rng.uniform(0, 10, nb)
    ftau = rng.normal(0, 1e-3, (nf, 6))
    case = make_case(dim, h, dp, max(VISC, 1), 0.05 if VISC == 1 else 1e-3)
    kc = kernel_constants(KER, dim, h, dp)
    dt = np.dtype(precision)
    C = ia.pair_constants(case, kc, dt)
    lo = np.minimum(fp.min(0), bp.min(0)) - 2 * h
    hi = np.maximum(fp.max(0), bp.max(0)) + 2 * h
    grid = Grid(lo, hi, 2 * h, dim)
    of, fcs = sort_by_cell(grid, fp.astype(dt))
    ob, bcs = sort_by_cell(grid, bp.astype(dt))
    F = lambda a, o: np.ascontiguousarray(a[o], dtype=dt)
    args_f = [F(fp, of), F(fv, of), F(fr, of)]
    press = np.empty(nf, dtype=dt)
    ia.pressure(args_f[2], C, press)
    bpress = np.empty(nb, dtype=dt)
    ia.pressure(F(br, ob), C, bpress)
    focc = ia.occupied(fcs)
    ncx, ncy, ncz = (int(x) for x in grid.n)
    nthr = numba.config.NUMBA_NUM_THREADS
    mf = ia.max_candidates(fcs, focc, ncx, ncy, ncz, 1, dim, fcs)
    mb = ia.max_candidates(fcs, focc, ncx, ncy, ncz, 1, dim, bcs)
    vw = ia.vector_width(dt)
    bufs = np.zeros((nthr, 15, ia.buffer_len(mf, vw)), dtype=dt)
    bufb = np.zeros((nthr, 9, ia.buffer_len(mb, vw)), dtype=dt)
    ace = np.zeros((nf, 3), dtype=dt)
    drho = np.zeros(nf, dtype=dt)
    vdt = np.zeros(nf, dtype=dt)
    grad = np.zeros((nf, 6), dtype=dt)
    tau = F(ftau, of)
    scale = dt.type(1e9 * h / 30.0)
    LiteralCall(ia.fluid_forces, 5)(KER, VISC, DDT, dim, vw, args_f[0], args_f[1], args_f[2], press, tau, fcs, focc,
                                    F(bp, ob), F(bv, ob), F(br, ob), bpress, bcs, ncx, ncy, ncz, 1, C,
                                    bufs, bufb, scale, ace, drho, vdt, grad)
    Cd = ia.pair_constants(case, kc, np.dtype(np.float64))
    ra, rd, rv, rg = reference(KER, VISC, DDT, dim, Cd, kc, fp[of], fv[of], fr[of], ftau[of], bp[ob], bv[ob], br[ob],
                               Cd.massf, Cd.massb)
    tol = 1e-9 if precision == "float64" else 2e-4
    scale_a = np.abs(ra - np.asarray(Cd[14:17])).max() + 1e-30
    np.testing.assert_allclose(ace, ra, atol=tol * scale_a, rtol=0)
    np.testing.assert_allclose(drho, rd, atol=tol * np.abs(rd).max(), rtol=0)
    np.testing.assert_allclose(vdt, rv, atol=max(2 / float(scale), tol * rv.max()), rtol=0)
    if VISC == 2:
        np.testing.assert_allclose(grad, rg, atol=tol * np.abs(rg).max(), rtol=0)
    assert np.abs(ra).max() > 1.0     # a real test: the pair forces are not negligible


def _bound_run(KER, VISC, dim, fsi, seed=3, DDT=0):
    """Random fluid above a random boundary set; runs fluid_forces and bound_interaction."""
    rng = np.random.default_rng(seed)
    dp = 0.01
    h = 1.3 * dp * math.sqrt(dim)
    nf, nb = (200, 80) if dim == 2 else (300, 110)
    fp = random_set(rng, dim, nf, dp, 0.0)
    bp = random_set(rng, dim, nb, dp, 0.0)
    bp[:, 2] -= 0.05 if dim == 2 else 0.035
    fv = rng.normal(0, 0.5, (nf, 3))
    bv = rng.normal(0, 0.2, (nb, 3))
    if dim == 2:
        fv[:, 1] = bv[:, 1] = 0
        fp[:, 1] = bp[:, 1] = 0.0
    fr = 1000 + rng.uniform(-8, 12, nf)
    br = 1000 + rng.uniform(0, 10, nb)
    ftau = rng.normal(0, 1e-3, (nf, 6))
    case = make_case(dim, h, dp, max(VISC, 1), 0.05 if VISC == 1 else 1e-3)
    kc = kernel_constants(KER, dim, h, dp)
    C = ia.pair_constants(case, kc, np.dtype(np.float64))
    grid = Grid(np.minimum(fp.min(0), bp.min(0)) - 2 * h, np.maximum(fp.max(0), bp.max(0)) + 2 * h, 2 * h, dim)
    of, fcs = sort_by_cell(grid, fp)
    ob, bcs = sort_by_cell(grid, bp)
    fp, fv, fr, ftau = (np.ascontiguousarray(a[of]) for a in (fp, fv, fr, ftau))
    bp, bv, br = (np.ascontiguousarray(a[ob]) for a in (bp, bv, br))
    fpress, bpress = np.empty(nf), np.empty(nb)
    ia.pressure(fr, C, fpress)
    ia.pressure(br, C, bpress)
    ncx, ncy, ncz = (int(x) for x in grid.n)
    drho = np.zeros(nb)
    facc = np.zeros((nb, 6))          # force per unit boundary mass, density-rate coefficient G
    rows = np.arange(nb, dtype=np.int64) if fsi else np.full(nb, -1, dtype=np.int64)
    tau = ftau if VISC == 2 else np.zeros((0, 6))
    LiteralCall(ia.bound_interaction, 4)(KER, VISC, dim, fsi, bp, bv, br, bpress, bcs, ia.occupied(bcs), rows,
                                         fp, fv, fr, fpress, tau, fcs, ncx, ncy, ncz, 1, C, drho, facc)
    out = SimpleNamespace(fp=fp, fv=fv, bp=bp, bv=bv, C=C, kc=kc, h=h, drho=drho, facc=facc)
    if fsi:   # what the fluid feels from the boundary alone: the fluid-fluid pairs cancel in the sum
        focc = ia.occupied(fcs)
        nthr = numba.config.NUMBA_NUM_THREADS
        mf = ia.max_candidates(fcs, focc, ncx, ncy, ncz, 1, dim, fcs)
        mb = ia.max_candidates(fcs, focc, ncx, ncy, ncz, 1, dim, bcs)
        ace = np.zeros((nf, 3))
        grad = np.zeros((nf, 6))
        vw = ia.vector_width(np.float64)
        LiteralCall(ia.fluid_forces, 5)(KER, VISC, DDT, dim, vw, fp, fv, fr, fpress, ftau if VISC == 2 else np.zeros((0, 6)),
                                        fcs, focc, bp, bv, br, bpress, bcs, ncx, ncy, ncz, 1, C,
                                        np.zeros((nthr, 15, ia.buffer_len(mf, vw))), np.zeros((nthr, 9, ia.buffer_len(mb, vw))), 1e6,
                                        ace, np.zeros(nf), np.zeros(nf), grad)
        out.ace = ace
    return out


def test_bound_density_matches_all_pairs():
    r = _bound_run(2, 1, 2, False)
    ref = np.zeros(len(r.bp))
    for i in range(len(r.bp)):
        d = r.bp[i] - r.fp
        q = np.sqrt((d * d).sum(1)) / r.h
        fac = r.kc["bfac"] * np.maximum(1 - q / 2, 0) ** 3
        ref[i] = r.C.massf * np.sum(((r.bv[i] - r.fv) * d).sum(1) * fac)
    np.testing.assert_allclose(r.drho, ref, atol=1e-10 * np.abs(ref).max())
    assert not r.facc.any()          # no coupling asked: no forces computed


#: (KER, VISC, DDT, dim): density diffusion changes only drho, not the forces summed here, so the
#: quick ones take the example cases' diffusion and share their compiled fluid loop
FSI_SETS = [(2, 1, 2, 2), (2, 2, 3, 2), (1, 3, 0, 2), (2, 2, 0, 3), (1, 1, 0, 3), (1, 3, 0, 3)]
FSI_QUICK = {(2, 1, 2, 2), (2, 2, 3, 2), (1, 3, 0, 3)}


@pytest.mark.parametrize("KER,VISC,DDT,dim", _tier(FSI_SETS, FSI_QUICK))
def test_fluid_structure_forces_are_equal_and_opposite(KER, VISC, DDT, dim):
    """Sum over the fluid of m_f (a - g) (fluid-fluid pairs cancel) = - sum over the boundary of
    m_b a_b: the structure gets exactly the reaction of what the fluid feels from it."""
    r = _bound_run(KER, VISC, dim, True, seed=11 + KER + VISC + dim, DDT=DDT)
    g = np.array([r.C.gx, r.C.gy, r.C.gz])
    on_fluid = r.C.massf * (r.ace - g).sum(0)
    on_bound = r.C.massb * r.facc[:, :3].sum(0)
    scale = r.C.massf * np.abs(r.ace - g).sum()
    np.testing.assert_allclose(on_fluid, -on_bound, atol=1e-11 * scale)
    assert np.abs(on_bound).max() > 1e-3 * scale      # the boundary really is loaded
    # and the density rate is the same as without coupling
    other = _bound_run(KER, VISC, dim, False, seed=11 + KER + VISC + dim).drho
    np.testing.assert_allclose(r.drho, other, rtol=1e-12, atol=1e-12 * np.abs(other).max())
