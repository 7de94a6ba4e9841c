"""The fluid kernels of sphflex.cuda.fluid in numba's CUDA simulator against the CPU functions of
sphflex.solver.interactions, on small jittered-lattice states (fluid above a boundary layer,
random velocities, densities and SPS stresses), sorted by cell as Simulation.interact does.

Tolerances, relative to each field's largest value: 1e-12 in float64; 2e-5 in float32 (both
sides float32) and in mixed precision (positions float64, the rest float32 on the GPU, against
the CPU in float64 on the same float32-representable inputs). The viscous dt term is an integer
count of ``1 / vq_scale`` quanta on both sides: in float32 it may differ by one quantum.
"""
from types import SimpleNamespace

import numba
import numpy as np
import pytest
from numba import cuda

from sphflex.cuda import fluid as gf
from sphflex.solver import interactions as ia
from sphflex.solver._numba import LiteralCall
from sphflex.solver.neighbours import Grid, cell_list
from sphflex.solver.physics.kernels import kernel_constants
from sphflex.solver.state import Group

CS0 = 30.0
TOL = {"f64": 1e-12, "f32": 2e-5, "mixed": 2e-5}


def _case(dim, h, dp, visc_treatment, visco):
    const = SimpleNamespace(h=h, dp=dp, cs0=CS0, massfluid=1000 * dp ** dim, massbound=1000 * dp ** dim * 1.1,
                            rhop0=1000.0, b=CS0 ** 2 * 1000 / 7, gamma=7.0,
                            gravity=(0.3, -0.2 if dim == 3 else 0.0, -9.81))
    params = {"Visco": visco, "ViscoTreatment": visc_treatment, "ViscoBoundFactor": 0.7, "DensityDTvalue": 0.1}
    return SimpleNamespace(constants=const, parameters=params)


def _lattice(rng, dim, shape, dp, z0):
    axes = [np.arange(k) * dp for k in shape]
    g = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    pos = np.zeros((len(g), 3))
    pos[:, [0, 2] if dim == 2 else [0, 1, 2]] = g + rng.uniform(-0.3, 0.3, size=g.shape) * dp
    pos[:, 2] += z0
    return pos


def scene(dim, KER, VISC, prec, seed):
    """A fluid block on a two-layer boundary: CPU groups (sorted by cell) and the GPU's copies."""
    rng = np.random.default_rng(seed)
    dp = 0.01
    h = (1.5 if dim == 2 else 1.2) * dp
    if dim == 2:
        fp = _lattice(rng, 2, (15, 11), dp, 0.0)
        bp = _lattice(rng, 2, (19, 2), dp, -0.025)
        bp[:, 0] -= 0.02
    else:
        fp = _lattice(rng, 3, (6, 5, 5), dp, 0.0)
        bp = _lattice(rng, 3, (8, 7, 2), dp, -0.025)
        bp[:, :2] -= 0.01
    nf, nb = len(fp), len(bp)
    fv = rng.normal(0, 0.5, (nf, 3))
    bv = rng.normal(0, 0.2, (nb, 3))
    if dim == 2:
        fv[:, 1] = bv[:, 1] = 0.0
    fr = 1000 + rng.uniform(-8, 12, nf)
    br = 1000 + rng.uniform(0, 10, nb)
    ftau = rng.normal(0, 1e-3, (nf, 6))
    if prec == "mixed":      # the GPU's float32 values, exactly, for the float64 CPU reference
        fv, bv, fr, br, ftau = (a.astype(np.float32).astype(np.float64) for a in (fv, bv, fr, br, ftau))
    cpu_dt = np.dtype(np.float32 if prec == "f32" else np.float64)
    gpu_dt = np.dtype(np.float64 if prec == "f64" else np.float32)
    f = Group("fluid", nf, cpu_dt)
    f.add("pos", (3,), values=fp)
    f.add("vel", (3,), values=fv)
    f.add("rho", values=fr)
    f.add("tau", (6,), values=ftau)
    f.add("id", dtype=np.int64, values=np.arange(nf))
    b = Group("bound", nb, cpu_dt)
    b.add("pos", (3,), values=bp)
    b.add("vel", (3,), values=bv)
    b.add("rho", values=br)
    b.add("id", dtype=np.int64, values=np.arange(nb))
    fsirow = np.full(nb, -1, dtype=np.int64)
    sel = rng.choice(nb, nb // 3, replace=False)
    fsirow[np.sort(sel)] = np.arange(len(sel))
    b.add("fsirow", dtype=np.int64, values=fsirow)
    lo = np.minimum(fp.min(0), bp.min(0)) - 2 * h
    hi = np.maximum(fp.max(0), bp.max(0)) + 2 * h
    grid = Grid(lo, hi, 2 * h, dim)
    clf = cell_list(grid, f.pos)
    f.permute(clf.order)
    clb = cell_list(grid, b.pos)
    b.permute(clb.order)
    case = _case(dim, h, dp, max(VISC, 1), 0.05 if VISC == 1 else 1e-3)
    kc = kernel_constants(KER, dim, h, dp)
    C = ia.pair_constants(case, kc, cpu_dt)
    f.add("press", scratch=True)
    b.add("press", scratch=True)
    ia.pressure(f.rho, C, f.press)
    ia.pressure(b.rho, C, b.press)
    return SimpleNamespace(dim=dim, h=h, f=f, b=b, grid=grid, fcs=clf.cellstart, focc=clf.occupied,
                           bcs=clb.cellstart, bocc=clb.occupied, C=C, Cg=ia.pair_constants(case, kc, gpu_dt),
                           cpu_dt=cpu_dt, gpu_dt=gpu_dt, pos_dt=cpu_dt if prec == "f32" else np.dtype(np.float64),
                           nstruct=len(sel), ncell=tuple(int(x) for x in grid.n))


def dev(a, dtype=None):
    return cuda.to_device(np.ascontiguousarray(a if dtype is None else a.astype(dtype)))


def check(name, want, got, tol, slack=0.0):
    want = np.asarray(want, dtype=np.float64)
    got = np.asarray(got, dtype=np.float64)
    assert want.shape == got.shape, name
    err = float(np.max(np.abs(want - got))) if want.size else 0.0
    scale = max(float(np.max(np.abs(want))) if want.size else 0.0, 1e-300)
    assert err <= tol * scale + slack, f"{name}: max |diff| {err:.3g}, {err / scale:.3g} of the field's max {scale:.3g}"
    return err / scale


def _gpu_state(s):
    g, f, b = s.gpu_dt, s.f, s.b
    return SimpleNamespace(fpos=dev(f.pos, s.pos_dt), fvel=dev(f.vel, g), frho=dev(f.rho, g), fpress=dev(f.press, g),
                           bpos=dev(b.pos, s.pos_dt), bvel=dev(b.vel, g), brho=dev(b.rho, g), bpress=dev(b.press, g),
                           fcs=dev(s.fcs), bcs=dev(s.bcs), fsirow=dev(b.fsirow))


#: (KER, VISC, DDT, DIM, precision): both kernels, VISC 0/1/3, DDT 0/1/2, 2-D and 3-D, the three
#: precisions, in few CPU specialisations (each costs ~50 s of numba compilation on a cold cache,
#: and the simulator minutes): the quick tier runs the dam break's (compiled there anyway), the
#: validation tier two more. VISC 2 (laminar + SPS) is compared in the rolling tank's whole case
#: (test_backend.py) and in the boundary loop below; DDT 3 only compiles to PTX here.
_V = pytest.mark.validation
FLUID = [(2, 1, 2, 2, "f64"), pytest.param(1, 3, 0, 3, "mixed", marks=_V), pytest.param(1, 0, 1, 3, "f32", marks=_V),
         (2, 1, 2, 2, "f32")]


@pytest.mark.parametrize("KER,VISC,DDT,DIM,prec", FLUID)
def test_fluid_forces_match_cpu(KER, VISC, DDT, DIM, prec):
    s = scene(DIM, KER, VISC, prec, 3 + KER + 5 * VISC + 7 * DDT + DIM)
    f, b, C = s.f, s.b, s.C
    ncx, ncy, ncz = s.ncell
    nf, dt = f.n, s.cpu_dt
    sps = VISC == 2
    tau = f.tau if sps else np.zeros((0, 6), dt)
    vw = ia.vector_width(dt)
    mf = ia.max_candidates(s.fcs, s.focc, ncx, ncy, ncz, 1, DIM, s.fcs)
    mb = ia.max_candidates(s.fcs, s.focc, ncx, ncy, ncz, 1, DIM, s.bcs)
    nthr = numba.config.NUMBA_NUM_THREADS
    bufs = np.zeros((nthr, 15 if sps else 9, ia.buffer_len(mf, vw)), dtype=dt)
    bufb = np.zeros((nthr, 9, ia.buffer_len(mb, vw)), dtype=dt)
    ace, drho, vdt = np.zeros((nf, 3), dt), np.zeros(nf, dt), np.zeros(nf, dt)
    grad = np.zeros((nf, 6) if sps else (0, 6), dt)
    vq = 1e6 * s.h / CS0
    LiteralCall(ia.fluid_forces, 5)(KER, VISC, DDT, DIM, vw, f.pos, f.vel, f.rho, f.press, tau, s.fcs, s.focc,
                                    b.pos, b.vel, b.rho, b.press, s.bcs, ncx, ncy, ncz, 1, C, bufs, bufb,
                                    dt.type(vq), ace, drho, vdt, grad)
    g = _gpu_state(s)
    gt = s.gpu_dt
    out = [cuda.to_device(np.zeros(a.shape, gt)) for a in (ace, drho, vdt, grad)]
    gf.fluid_forces(KER, VISC, DDT, DIM, g.fpos, g.fvel, g.frho, g.fpress, dev(tau, gt), g.fcs, g.bpos, g.bvel,
                    g.brho, g.bpress, g.bcs, ncx, ncy, ncz, 1, s.Cg, gt.type(vq), *out)
    ga, gd, gv, gg = (o.copy_to_host() for o in out)
    tol = TOL[prec]
    check("ace", ace, ga, tol)
    check("drho", drho, gd, tol)
    check("viscdt", vdt, gv, tol, slack=0.0 if prec == "f64" else 1.01 / vq)
    if sps:
        check("gradvel", grad, gg, tol)
    assert np.abs(ace).max() > 1.0 and np.abs(drho).max() > 0.0 and vdt.max() > 0.0   # not a test of zeros


#: (KER, VISC, DIM, FSI, precision): as FLUID
BOUND = [(2, 1, 2, False, "f64"), pytest.param(2, 2, 2, True, "mixed", marks=_V),
         pytest.param(1, 3, 3, True, "f64", marks=_V)]


@pytest.mark.parametrize("KER,VISC,DIM,FSI,prec", BOUND)
def test_bound_interaction_matches_cpu(KER, VISC, DIM, FSI, prec):
    s = scene(DIM, KER, VISC, prec, 17 + KER + 5 * VISC + DIM)
    f, b, C = s.f, s.b, s.C
    ncx, ncy, ncz = s.ncell
    dt, gt = s.cpu_dt, s.gpu_dt
    tau = f.tau if VISC == 2 else np.zeros((0, 6), dt)
    drho, facc = np.zeros(b.n, dt), np.zeros((s.nstruct, 6), dt)
    LiteralCall(ia.bound_interaction, 4)(KER, VISC, DIM, FSI, b.pos, b.vel, b.rho, b.press, s.bcs, s.bocc, b.fsirow,
                                         f.pos, f.vel, f.rho, f.press, tau, s.fcs, ncx, ncy, ncz, 1, C, drho, facc)
    g = _gpu_state(s)
    gd, ga = cuda.to_device(np.zeros(b.n, gt)), cuda.to_device(np.zeros((s.nstruct, 6), gt))
    gf.bound_interaction(KER, VISC, DIM, FSI, g.bpos, g.bvel, g.brho, g.bpress, g.bcs, g.fsirow, g.fpos, g.fvel,
                         g.frho, g.fpress, dev(tau, gt), g.fcs, ncx, ncy, ncz, 1, s.Cg, gd, ga)
    tol = TOL[prec]
    check("drho", drho, gd.copy_to_host(), tol)
    ga = ga.copy_to_host()
    check("facc[:, :3]", facc[:, :3], ga[:, :3], tol)
    check("facc[:, 3:]", facc[:, 3:], ga[:, 3:], tol)
    assert np.abs(drho).max() > 0.0
    if FSI:
        assert np.abs(facc[:, :3]).max() > 0.0 and np.abs(facc[:, 3:]).max() > 0.0
    else:
        assert not ga.any()


@pytest.mark.parametrize("prec", ["f64", "f32", "mixed"])
def test_pressure_sps_and_structure_density_match_cpu(prec):
    s = scene(3, 2, 2, prec, 5)
    f, b, C = s.f, s.b, s.C
    dt, gt = s.cpu_dt, s.gpu_dt
    rng = np.random.default_rng(9)
    tol = TOL[prec]
    # equation of state: gamma 7 by multiplications, any other gamma by the power
    for Cc, Cg in ((C, s.Cg), (C._replace(gamma=dt.type(3.0)), s.Cg._replace(gamma=gt.type(3.0)))):
        want = np.empty(f.n, dt)
        ia.pressure(f.rho, Cc, want)
        out = cuda.to_device(np.zeros(f.n, gt))
        gf.pressure(dev(f.rho, gt), Cg, out)
        # (p = B (x^7 - 1) loses two digits to the cancellation near rho0: 1e-5 of the field's
        # max in float32 against the float64 CPU)
        check(f"pressure (gamma {float(Cc.gamma):g})", want, out.copy_to_host(), 1e-12 if prec == "f64" else 5e-5)
    # SPS stress from a velocity gradient
    grad = rng.normal(0, 30.0, (f.n, 6))
    if prec == "mixed":
        grad = grad.astype(np.float32).astype(np.float64)
    want = np.zeros((f.n, 6), dt)
    ia.sps_update(f.rho, grad.astype(dt), C, want)
    out = cuda.to_device(np.zeros((f.n, 6), gt))
    gf.sps_update(dev(f.rho, gt), dev(grad, gt), s.Cg, out)
    check("tau", want, out.copy_to_host(), tol)
    # structure rows' density over a Verlet step (floored at rho0; other rows untouched)
    n, ns = b.n, s.nstruct
    rho_m1 = (1000.0 + rng.uniform(-2, 6, n)).astype(dt)
    drho = rng.normal(0, 50.0, n).astype(dt)
    vbar = rng.normal(0, 0.3, (ns, 3)).astype(dt)
    facc = rng.normal(0, 40.0, (ns, 6)).astype(dt)
    want = b.rho.copy()
    ia.structure_density(want, rho_m1, drho, b.vel, b.fsirow, vbar, facc, dt.type(1e-3), dt.type(1000.0))
    out = dev(b.rho, gt)
    gf.structure_density(out, dev(rho_m1, gt), dev(drho, gt), dev(b.vel, gt), dev(b.fsirow), dev(vbar, gt),
                         dev(facc, gt), gt.type(1e-3), gt.type(1000.0))
    got = out.copy_to_host()
    check("rho (structure rows)", want, got, tol)
    assert np.array_equal(want[b.fsirow < 0], b.rho[b.fsirow < 0].astype(got.dtype) if prec == "f64" else
                          want[b.fsirow < 0])
    assert (want[b.fsirow >= 0] == 1000.0).any() and (want[b.fsirow >= 0] > 1000.0).any()
