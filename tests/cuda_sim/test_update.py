"""The device integrator updates, dt maxima and fluid checks (sphflex.cuda.update) against the
CPU functions (integrators._verlet_fluid ..., cpu_state._maxima, _vmax, _check_fluid), in
numba's CUDA simulator, on random states in float64, float32 and mixed precision (float64
positions, float32 otherwise: the CPU functions compiled for the same mixed arrays are the
reference, and the documented position rule is checked bit for bit)."""
import math

import numpy as np
import pytest
from numba import cuda

from sphflex.cuda import cells as dc
from sphflex.cuda import update as du
from sphflex.solver import integrators as it
from sphflex.solver import cpu_state as sim
from sphflex.solver.state import Group

N = 301                     # not a multiple of the block size: a partial last block
PRECISIONS = {"float64": (np.float64, np.float64), "float32": (np.float32, np.float32),
              "mixed": (np.float64, np.float32)}
RHO0 = 1000.0


def fluid_state(rng, PT, FT, n=N):
    s = dict(
        pos=rng.uniform(0.0, 0.3, (n, 3)) + 5.0,        # away from 0: position digits matter
        vel=rng.normal(0.0, 1.0, (n, 3)), rho=RHO0 + rng.normal(0.0, 3.0, n),
        vel_m1=rng.normal(0.0, 1.0, (n, 3)), rho_m1=RHO0 + rng.normal(0.0, 3.0, n),
        ace=rng.normal(0.0, 20.0, (n, 3)), drho=rng.normal(0.0, 300.0, n))
    s["pos_pre"] = s["pos"] + rng.normal(0.0, 1e-4, (n, 3))
    s["vel_pre"] = s["vel"] + rng.normal(0.0, 1e-2, (n, 3))
    s["rho_pre"] = s["rho"] + rng.normal(0.0, 1e-1, n)
    return {k: np.ascontiguousarray(v, dtype=PT if k.startswith("pos") else FT) for k, v in s.items()}


def bound_state(rng, FT, n=N):
    rho = RHO0 + rng.normal(0.0, 1.0, n)
    rho[::7] = RHO0 - 0.5          # some would fall below rho0 (DBC clamp)
    s = dict(rho=rho, rho_m1=RHO0 + rng.normal(0.0, 1.0, n), rho_pre=RHO0 + rng.normal(0.0, 1.0, n),
             drho=rng.normal(0.0, 300.0, n))
    return {k: np.ascontiguousarray(v, dtype=FT) for k, v in s.items()}


def assert_close(got, ref, name):
    """float64: 1e-15 relative to the field's largest value; float32: 1 ulp of that value.

    Not bits: the CPU loops contract ``a * b + c`` into fused multiply-adds (``contract`` in
    their flag set), as NVVM does on a GPU, and the simulator rounds every operation; where the
    terms of a sum cancel, the fused and unfused results differ by an ulp of the terms, not of
    the result."""
    assert got.dtype == ref.dtype, name
    scale = max(float(np.max(np.abs(ref))), 1e-30)
    err = float(np.max(np.abs(got.astype(np.float64) - ref)))
    tol = 1e-15 * scale if got.dtype == np.float64 else float(np.spacing(np.float32(scale)))
    assert err <= tol, (name, err, tol)
    WORST[got.dtype.name] = max(WORST.get(got.dtype.name, 0.0), err / scale)
    WORST[got.dtype.name + " / tol"] = max(WORST.get(got.dtype.name + " / tol", 0.0), err / tol)


def assert_pos(got, ref, old, name):
    """Positions in mixed precision: 1 float64 ulp of the largest position plus 1 float32 ulp
    of the largest (float32) increment."""
    tol = np.spacing(np.max(np.abs(ref))) + float(np.spacing(np.float32(np.max(np.abs(ref - old)))))
    err = float(np.max(np.abs(got - ref)))
    assert err <= tol, (name, err, tol)
    WORST["mixed pos / tol"] = max(WORST.get("mixed pos / tol", 0.0), err / tol)


#: worst relative differences seen (printed by the last test, for the record)
WORST = {}


def run_both(cpu_fn, gpu_fn, state, names, scalars, FT, PT):
    host = {k: state[k].copy() for k in names}
    dev = {k: cuda.to_device(state[k]) for k in names}
    t = np.dtype(FT).type
    cpu_fn(*[host[k] for k in names], *[t(s) for s in scalars])
    gpu_fn(*[dev[k] for k in names], *scalars)
    for k in names:
        got = dev[k].copy_to_host()
        if k.startswith("pos") and PT != FT:
            assert_pos(got, host[k], state[k], k)
        else:
            assert_close(got, host[k], k)
    return host, {k: dev[k].copy_to_host() for k in names}


FLUID = ("pos", "vel", "rho")
DT = 1.3e-4


@pytest.mark.parametrize("prec", PRECISIONS)
@pytest.mark.parametrize("euler", [False, True])
def test_verlet(prec, euler):
    PT, FT = PRECISIONS[prec]
    rng = np.random.default_rng(1 + euler)
    s = fluid_state(rng, PT, FT)
    dtv = DT if euler else 2.0 * DT
    if euler:           # the Euler step: the "previous" values are the current ones
        for k, src, dst, cpu, gpu in (("r", "vel", "vel_m1", it._copy_rows, du.copy_rows),
                                      ("v", "rho", "rho_m1", it._copy_vec, du.copy_vec)):
            d = cuda.to_device(s[dst])
            gpu(cuda.to_device(s[src]), d)
            cpu(s[src], s[dst])
            np.testing.assert_array_equal(d.copy_to_host(), s[dst])
    names = FLUID + ("vel_m1", "rho_m1", "ace", "drho")
    host, got = run_both(it._verlet_fluid, du.verlet_fluid, s, names, (DT, dtv, 0.5 * DT * DT), FT, PT)
    # the documented position rule, bit for bit: pos + PT(v dt + a dt^2/2 in FT)
    t = np.dtype(FT).type
    inc = s["vel"] * t(DT) + s["ace"] * t(0.5 * DT * DT)
    np.testing.assert_array_equal(got["pos"], s["pos"] + inc.astype(PT))
    b = bound_state(rng, FT)
    host, got = run_both(it._verlet_bound, du.verlet_bound, b, ("rho", "rho_m1", "drho"), (dtv, RHO0), FT, PT)
    assert np.min(got["rho"]) == np.dtype(FT).type(RHO0)      # the clamp acted


@pytest.mark.parametrize("prec", PRECISIONS)
def test_symplectic(prec):
    PT, FT = PRECISIONS[prec]
    rng = np.random.default_rng(3)
    s = fluid_state(rng, PT, FT)
    names = FLUID + ("pos_pre", "vel_pre", "rho_pre", "ace", "drho")
    run_both(it._sym_pre_fluid, du.sym_pre_fluid, s, names, (0.5 * DT,), FT, PT)
    run_both(it._sym_corr_fluid, du.sym_corr_fluid, s, names, (DT, 0.5 * DT, 2.0), FT, PT)
    b = bound_state(rng, FT)
    run_both(it._sym_pre_bound, du.sym_pre_bound, b, ("rho", "rho_pre", "drho"), (0.5 * DT, RHO0), FT, PT)
    run_both(it._sym_corr_bound, du.sym_corr_bound, b, ("rho", "rho_pre", "drho"), (DT, 2.0, RHO0), FT, PT)


def assert_max(got, ref, FT):
    rel = 1e-15 if FT == np.float64 else 2.0 ** -23
    assert abs(got - ref) <= rel * max(ref, 1e-300), (got, ref)


@pytest.mark.parametrize("prec", ["float64", "float32"])
@pytest.mark.parametrize("threads", [None, 8])
def test_maxima(prec, threads):
    """Several blocks (and, with 8 threads, more partials than threads in the final block);
    NaN and negative entries count as 0, as on the CPU."""
    FT = PRECISIONS[prec][1]
    rng = np.random.default_rng(4)
    ace = rng.normal(0, 20, (N, 3)).astype(FT)
    vel = rng.normal(0, 1, (N, 3)).astype(FT)
    visc = rng.normal(0, 1, N).astype(FT)
    ace[5, 1] = np.nan
    vel[N - 1, 2] = np.nan
    visc[17] = np.nan
    vel[200] = 7.0                 # the largest speed in the last block
    ref = sim._maxima(ace, vel, visc)
    got = du.maxima(cuda.to_device(ace), cuda.to_device(vel), cuda.to_device(visc), threads=threads)
    for g, r in zip(got, ref):
        assert_max(g, r, FT)
    assert_max(du.vmax(cuda.to_device(vel), threads=threads), sim._vmax(vel), FT)
    nan = cuda.to_device(np.full((3, 3), np.nan, dtype=FT))
    assert du.maxima(nan, nan, nan[0], threads=threads) == (0.0, 0.0, 0.0)
    assert du.maxima(cuda.to_device(ace[:0]), cuda.to_device(vel[:0]), cuda.to_device(visc[:0])) == (0.0, 0.0, 0.0)
    assert du.vmax(cuda.to_device(vel[:0])) == 0.0


def check_state(rng, dim, PT, FT):
    """A fluid with every check code: NaN/inf (3), too fast (4), out of the domain (1), density
    out of range (2), and particles with several faults (the first code in that order wins)."""
    n = N
    lo = np.array([0.0, 0.0, 0.0], dtype=PT)
    hi = np.array([1.0, 0.5, 0.8], dtype=PT)
    if dim == 2:
        lo[1], hi[1] = -np.inf, np.inf
    pos = rng.uniform(lo if dim == 3 else [0, 0, 0], hi if dim == 3 else [1, 0, 0.8], (n, 3))
    if dim == 2:
        pos[:, 1] = 0.0
    vel = rng.normal(0, 1, (n, 3))
    rho = RHO0 + rng.normal(0, 3, n)
    vlim2 = 30.0 ** 2
    pos[10, 0] = np.nan
    rho[20] = np.inf
    vel[30, 2] = -np.inf
    vel[40] = (25.0, 0, 25.0)                     # too fast
    pos[41, 2] = 0.8 + 1e-9                       # out of the domain (just)
    pos[42, 0] = -1.0
    pos[43, 1] = 3.0                              # out in y (3-D only; 2-D has no y extent)
    rho[50] = 699.0                               # density out of range
    rho[51] = 1301.0
    pos[60, 0], vel[60] = np.nan, (40.0, 0, 0)    # NaN wins over too fast
    vel[61], pos[61, 2] = (40.0, 0, 0), -2.0      # too fast wins over out of the domain
    pos[62, 2], rho[62] = 9.0, 10.0               # out of the domain wins over the density
    pos[0, :] = hi                                # on the border: fine
    pos[1, 0] = lo[0]
    if dim == 2:
        pos[:, 1] = 0.0
    return (pos.astype(PT), rho.astype(FT), vel.astype(FT), lo, hi), (700.0, 1300.0, vlim2)


@pytest.mark.parametrize("prec", PRECISIONS)
@pytest.mark.parametrize("dim", [2, 3])
def test_check_fluid_and_compaction(prec, dim):
    PT, FT = PRECISIONS[prec]
    rng = np.random.default_rng(5 + dim)
    arrays, scalars = check_state(rng, dim, PT, FT)
    t = np.dtype(FT).type
    code = np.empty(N, dtype=np.int8)
    sim._check_fluid(*arrays, *(t(s) for s in scalars), code)
    dcode = cuda.to_device(np.full(N, 99, dtype=np.int8))
    dev = [cuda.to_device(a) for a in arrays]
    summary = du.check_fluid(*dev, *scalars, dcode)
    got = dcode.copy_to_host()
    # The CPU loop, compiled with its fastmath flag set, folds math.isfinite(|v|^2) to True, so
    # an infinite (or overflowing) speed is its code 4 (too fast) instead of 3 (NaN/inf); the
    # kernel keeps the source's meaning. Both are >= 3: the run stops either way.
    vel = arrays[2].astype(np.float64)
    quirk = ~np.isfinite(np.sum(vel * vel, axis=1)) & (code == 4)
    assert set(np.nonzero(quirk)[0]) <= {30}
    expect = np.where(quirk, 3, code).astype(np.int8)
    np.testing.assert_array_equal(got, expect)
    code = expect
    bad = np.nonzero(code >= 3)[0]
    assert summary == (int(code.max()), int(np.sum(code == 1)), int(np.sum(code == 2)), len(bad), int(bad[0]))
    assert code[30] == 3 and code[60] == 3 and code[61] == 4 and code[62] == 1
    assert code[43] == (1 if dim == 3 else 0)
    assert set(code.tolist()) == {0, 1, 2, 3, 4}
    # a healthy fluid: nothing flagged, no first index
    ok = np.setdiff1d(np.arange(N), np.nonzero(code)[0])
    healthy = [cuda.to_device(np.ascontiguousarray(a[ok])) for a in arrays[:3]] + dev[3:]
    hcode = cuda.device_array(len(ok), dtype=np.int8)
    assert du.check_fluid(*healthy, *scalars, hcode) == (0, 0, 0, 0, -1)
    assert not hcode.copy_to_host().any()
    # the compaction after the checks (Simulation._checks: Group.keep(code == 0))
    g = Group("fluid", N, FT)
    g.add("pos", (3,), dtype=PT, values=arrays[0])
    g.add("vel", (3,), values=arrays[2])
    g.add("rho", values=arrays[1])
    g.add("id", dtype=np.int64, values=rng.permutation(N))
    g.add("ace", (3,), scratch=True)
    dg = dc.DeviceGroup.from_group(g)
    assert dg.keep(dcode) == N - np.count_nonzero(code)
    g.keep(code == 0)
    assert dg.n == g.n
    for name in g.names:
        np.testing.assert_array_equal(dg.to_host(name), getattr(g, name))
    assert dg.ace.shape == g.ace.shape


def test_scalars_rounded_to_the_compute_type():
    """Python floats passed to a float32 launcher are rounded to float32 first (the kernel sees
    no float64 scalar), as the CPU caller's ``t(dt)``."""
    rng = np.random.default_rng(6)
    b = bound_state(rng, np.float32, n=5)
    d = {k: cuda.to_device(v) for k, v in b.items()}
    du.sym_pre_bound(d["rho"], d["rho_pre"], d["drho"], math.pi * 1e-4, RHO0)
    ref = b["rho"] + b["drho"] * np.float32(math.pi * 1e-4)
    ref = np.where(ref > np.float32(RHO0), ref, np.float32(RHO0))
    np.testing.assert_array_equal(d["rho"].copy_to_host(), ref)


def test_zz_worst_differences():
    print("worst relative differences (simulator vs CPU):", WORST)
