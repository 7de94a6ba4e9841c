"""The TLSPH structure kernels of sphflex.cuda.structure in numba's CUDA simulator against the CPU
functions of sphflex.solver.structure (and the coupling rows of sphflex.solver.coupling /
Simulation), on small real bodies: the cantilever of tests/structure_cases.py in 2-D and a
3-D version of it, first- and second-order gradients, hourglass control on and off, plane strain,
plane stress and SVK 3-D, each deformed (an affine map with noise) and moving.

float64 agrees to 1e-12 of each field's largest value; float32 (every array float32) is compared
with the CPU in float32, mixed (float64 positions, float32 compute) with the CPU in float64, both to
2e-5 of the field scale.
"""
import contextlib
import dataclasses
import math
import re

import numpy as np
import pytest
from numba import cuda

from sphflex import load_case
from sphflex.cuda import _cuda
from sphflex.cuda import structure as G
from sphflex.solver import coupling
from sphflex.solver import structure as S
from tests.structure_cases import cantilever

MODES = ("f64", "f32", "mixed")
#: (compute dtype, position dtype) of each mode
TYPES = {"f64": (np.float64, np.float64), "f32": (np.float32, np.float32), "mixed": (np.float32, np.float64)}
TOL = {"f64": 1e-12, "f32": 2e-5, "mixed": 2e-5}
GRAVITY = (0.0, 0.0, -9.81)


@contextlib.contextmanager
def numba_math():
    """(Kept as a marker of the launches it wrapped.) The simulator's typing trap it worked around
    -- ``math.sqrt`` returning a Python float that NumPy 2 demotes to float32 beside a float32
    constant -- is handled for every physics device function by :func:`sphflex.cuda._cuda.device`."""
    yield


def rel(a, b):
    """Largest difference relative to the largest value of the reference ``b``."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


# -- bodies ---------------------------------------------------------------------------------
_CASES = {}


def _case(tmp_path_factory, dim, length):
    key = (dim, length)
    if key not in _CASES:
        d = tmp_path_factory.mktemp(f"struct{dim}d")
        if dim == 2:
            path = cantilever(d / "beam2_Def.xml", length=length, thick=0.02, dp=0.005, model=1)
        else:
            path = cantilever(d / "beam3_Def.xml", length=length, thick=0.01, dp=0.005, model=3)
            text = open(path).read()
            # a 3-D domain (y from -0.01 to 0.02) and boxes 0.01 deep in y: 3 particle layers
            text = re.sub(r'(<pointmin x="[^"]*") y="0"', r'\1 y="-0.01"', text)
            text = re.sub(r'(<pointmax x="[^"]*") y="0"', r'\1 y="0.02"', text)
            text = text.replace('y="-1"', 'y="0"').replace('y="2"', 'y="0.01"')
            open(path, "w").write(text)
        _CASES[key] = load_case(path)
        assert _CASES[key].dim == dim
    return _CASES[key]


#: (id, dim, flexstrucbody settings, plane-stress override): every flag value, both gradients
BODIES = [
    ("2d-grad1-hg-strain", 2, dict(gradient=1, hgfactor=0.1, constitmodel=1, damping=0.0), None),
    ("2d-grad2-nohg-stress", 2, dict(gradient=2, hgfactor=0.0, constitmodel=2, damping=0.5), None),
    ("2d-grad2-hg-stress", 2, dict(gradient=2, hgfactor=0.05, constitmodel=2, damping=0.0), None),
    ("3d-grad1-nohg", 3, dict(gradient=1, hgfactor=0.0, constitmodel=3, damping=0.0), None),
    ("3d-grad2-hg-ps", 3, dict(gradient=2, hgfactor=0.1, constitmodel=3, damping=0.5), True),
]


def make_body(tmp_path_factory, dim, settings, length=None, with_case=False):
    length = length or (0.14 if dim == 2 else 0.03)
    case = _case(tmp_path_factory, dim, length)
    fx = dataclasses.replace(case.flexstrucs[0], bodyshape="particles", **settings)
    b = S.Body(case, fx)
    return (case, b) if with_case else b


def deformed(b, seed=0):
    """An affine map (stretch, shear, rotation) with noise on every body row, random velocities
    and external accelerations."""
    rng = np.random.default_rng(seed)
    th = 0.05
    A = np.array([[1.01 * math.cos(th), 0.0, -math.sin(th)], [0.0, 1.0, 0.0],
                  [math.sin(th), 0.0, 0.98 * math.cos(th)]])
    mask = np.array([1.0, 0.0, 1.0])
    if b.dim == 3:
        A[1, 1], A[0, 1], A[1, 2] = 1.005, 0.01, -0.02
        mask[1] = 1.0
    pos = b.X0 @ A.T + rng.normal(0, 1e-4, b.X0.shape) * mask
    vel = rng.normal(0, 0.1, b.X0.shape) * mask
    ext = rng.normal(0, 1.0, (b.ns, 3)) * mask
    return pos, vel, ext


GEOMETRY = ("nstart", "nidx", "g", "gr", "w0", "Xij", "xlen2", "V0")


def host_state(b, mode, pos, vel, ext, reference=False):
    """The arrays of one body in ``mode`` (host): positions in the position type, the rest in the
    compute type; ``reference``: those of the CPU reference (mixed -> float64)."""
    ft, pt = TYPES["f64" if (reference and mode == "mixed") else mode]
    s = {"pos": pos.astype(pt), "vel": vel.astype(ft), "ext": ext.astype(ft),
         "nstart": b.nstart, "nidx": b.nidx}
    for n in GEOMETRY[2:]:
        s[n] = getattr(b, n).astype(ft)
    s["F"] = np.zeros((b.nb, 9), ft)
    s["B"] = np.zeros((b.nb, 9), ft)
    s["sed"] = np.zeros(b.nb, ft)
    s["acc"] = np.zeros((b.ns, 3), ft)
    s["hgerr"] = np.zeros(b.ns, ft)
    s["pos_pre"] = s["pos"].copy()
    s["vel_pre"] = s["vel"].copy()
    s["K"] = tuple(ft(x) for x in b.consts(GRAVITY))
    return s


def device_state(s):
    return {k: (cuda.to_device(v) if isinstance(v, np.ndarray) else v) for k, v in s.items()}


def cpu_compute(b, s, ps):
    S.compute_body(b.dim, b.ns, s["pos"], s["vel"], *(s[n] for n in GEOMETRY), ps, s["K"], s["ext"], s["F"], s["B"],
                   s["sed"], s["acc"], s["hgerr"])


def gpu_compute(b, d, ps):
    with numba_math():
        G.compute(b.dim, b.ns, d["pos"], d["vel"], *(d[n] for n in GEOMETRY), ps, d["K"], d["ext"], d["F"], d["B"],
                  d["sed"], d["acc"], d["hgerr"])


# -- TLSPH operators ------------------------------------------------------------------------
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("name,dim,settings,ps", BODIES, ids=[b[0] for b in BODIES])
def test_compute(tmp_path_factory, name, dim, settings, ps, mode):
    """F, P, strain energy density (every body row), acceleration and hourglass error (structure
    rows): deform then forces, as compute_body."""
    b = make_body(tmp_path_factory, dim, settings)
    ps = b.plane_stress if ps is None else ps
    assert (b.alpha > 0) == (settings["hgfactor"] > 0) and b.nb > _cuda.THREADS
    pos, vel, ext = deformed(b)
    ref = host_state(b, mode, pos, vel, ext, reference=True)
    cpu_compute(b, ref, ps)
    d = device_state(host_state(b, mode, pos, vel, ext))
    gpu_compute(b, d, ps)
    errs = {}
    for n in ("F", "B", "sed", "acc", "hgerr"):
        out = d[n].copy_to_host()
        assert out.dtype == TYPES[mode][0]
        errs[n] = rel(out, ref[n])
    print(name, mode, {k: f"{v:.1e}" for k, v in errs.items()})
    assert max(errs.values()) <= TOL[mode], errs
    assert np.abs(ref["acc"]).max() > 100 and np.abs(ref["sed"]).max() > 0   # really deformed


def test_deform_and_forces_alone(tmp_path_factory):
    """The two launchers of compute, separately (the forces from the CPU's F and P)."""
    b = make_body(tmp_path_factory, 2, BODIES[0][2])
    pos, vel, ext = deformed(b, seed=3)
    ref = host_state(b, "f64", pos, vel, ext)
    cpu_compute(b, ref, False)
    d = device_state(host_state(b, "f64", pos, vel, ext))
    G.deform(2, d["pos"], d["nstart"], d["nidx"], d["g"], d["V0"], b.lam, b.mu, False, d["F"], d["B"], d["sed"])
    for n in ("F", "B", "sed"):
        assert rel(d[n].copy_to_host(), ref[n]) <= 1e-12
    d["F"], d["B"] = cuda.to_device(ref["F"]), cuda.to_device(ref["B"])
    with numba_math():
        G.forces(2, b.ns, d["pos"], d["vel"], *(d[n] for n in GEOMETRY), d["F"], d["B"], d["K"], d["ext"], d["acc"],
                 d["hgerr"])
    for n in ("acc", "hgerr"):
        assert rel(d[n].copy_to_host(), ref[n]) <= 1e-12


# -- reductions -----------------------------------------------------------------------------
def _rows(mode, ns=201, seed=1):
    ft, pt = TYPES[mode]
    rng = np.random.default_rng(seed)
    pos = rng.normal(0, 0.1, (ns + 7, 3)).astype(pt)
    vel = rng.normal(0, 1.0, (ns + 7, 3)).astype(ft)
    acc = rng.normal(0, 100.0, (ns, 3)).astype(ft)
    F = np.tile(np.eye(3).ravel(), (ns + 7, 1)) + rng.normal(0, 0.05, (ns + 7, 9))
    return pos, vel, acc, F.astype(ft)


@pytest.mark.parametrize("mode", MODES)
def test_maxima(mode):
    """body_maxima over 2 blocks; a NaN row is skipped as on the CPU; the largest rows in any block."""
    pos, vel, acc, F = _rows(mode)
    ns = acc.shape[0]
    tol = 1e-15 if mode == "f64" else 1e-6
    sc = G.Scratch(ns, vel.dtype)
    for case in range(4):
        if case == 1:
            acc[200, 1] = np.nan
            vel[5, 0] = np.nan
        if case == 2:
            acc[ns - 1] = 1e4               # the last row, in the last (partial) block
            vel[130] = 40.0
        if case == 3:
            acc[:] = 0.0                     # nothing: 0, not -inf
            vel[:ns] = 0.0
        want = S.body_maxima(ns, acc, vel)
        got = G.maxima(ns, cuda.to_device(acc), cuda.to_device(vel), sc)
        assert got[0] == pytest.approx(want[0], rel=tol, abs=1e-300)
        assert got[1] == pytest.approx(want[1], rel=tol, abs=1e-300)
    # fewer rows than the arrays hold: only the first ns count
    vel[:] = 1.0
    vel[ns:] = 1e3
    assert G.maxima(10, cuda.to_device(acc), cuda.to_device(vel))[1] == pytest.approx(math.sqrt(3.0))


@pytest.mark.filterwarnings("ignore:overflow encountered")
@pytest.mark.parametrize("mode", MODES)
def test_check(mode):
    """body_ok: the first row in index order that fails a test, with its first failing test."""
    pos, vel, acc, F = _rows(mode)
    ns = acc.shape[0]
    vlim2 = 30.0 ** 2
    sc = G.Scratch(ns, vel.dtype)

    def both(pos, vel, F, vlim2=vlim2, n=ns):
        want = S.body_ok(n, pos, vel, F, 2, vlim2)
        got = G.check(n, cuda.to_device(pos), cuda.to_device(vel), cuda.to_device(F), 2, vlim2, sc)
        assert got == tuple(int(x) for x in want)
        return got

    assert both(pos, vel, F) == (0, 0)
    F1 = F.copy()
    F1[190] = [1, 0, 0, 0, 1, 0, 0, 0, -1]           # inverted (det F < 0), in the second block
    assert both(pos, vel, F1) == (3, 190)
    F1[140] = 0.0                                     # det F = 0, before it
    assert both(pos, vel, F1) == (3, 140)
    v1 = vel.copy()
    v1[195, 2] = np.nan                               # NaN after the inverted rows: they come first
    assert both(pos, v1, F1) == (3, 140)
    v1[100, 1] = 31.0                                 # too fast, before them (first block)
    assert both(pos, v1, F1) == (2, 100)
    p1 = pos.copy()
    p1[100, 0] = np.inf                               # the same row also non-finite: code 1 wins
    assert both(p1, v1, F1) == (1, 100)
    p1[3, 2] = np.nan
    assert both(p1, v1, F1) == (1, 3)
    F2 = F.copy()
    F2[0, 4] = -1.0                                   # row 0 inverted
    assert both(pos, vel, F2) == (3, 0)
    v2 = vel.copy()
    v2[ns - 1, 0] = 1e30                              # the last row (vel^2 inf in float32: still > vlim2)
    assert both(pos, v2, F) == (2, ns - 1)
    # predict_body's limit 1e300: beyond float32, where |v|^2 overflows to inf and still fails
    assert both(pos, v2, F, vlim2=1e300) == ((2, ns - 1) if vel.dtype == np.float32 else (0, 0))
    assert both(pos, v2, F, vlim2=np.inf) == (0, 0)
    v2[ns - 1] = vel[ns - 1]
    v2[ns + 3] = np.nan                               # beyond ns: not checked
    assert both(pos, v2, F) == (0, 0)
    assert both(p1, v1, F1, n=3) == (0, 0)


def test_check_inverted_body(tmp_path_factory):
    """Inverted particles from the kernels: the free end of the beam mirrored through its mid-plane."""
    b = make_body(tmp_path_factory, 2, BODIES[1][2])
    pos, vel, ext = deformed(b, seed=4)
    x, z = b.X0[:, 0], b.X0[:, 2]
    far = x > 0.5 * x.max()
    pos[far, 2] = z.max() - z[far]
    s = host_state(b, "f64", pos, vel, ext)
    cpu_compute(b, s, True)
    s = host_state(b, "f64", pos, vel, ext)
    cpu_compute(b, s, True)
    d = device_state(host_state(b, "f64", pos, vel, ext))
    gpu_compute(b, d, True)
    want = S.body_ok(b.ns, s["pos"], s["vel"], s["F"], 2, 1e300)
    assert want[0] == 3 and want[1] > 0
    assert G.check(b.ns, d["pos"], d["vel"], d["F"], 2, 1e300) == tuple(int(x) for x in want)


# -- updates --------------------------------------------------------------------------------
@pytest.mark.parametrize("mode", MODES)
def test_updates(mode):
    """The predictor (with and without the save), corrector, semi-implicit Euler and clamp drift,
    against the CPU's loops written out (advance_body, predict_body, _drift)."""
    ft, pt = TYPES[mode]
    rng = np.random.default_rng(7)
    ns, nb = 150, 171
    pos = (rng.normal(0, 0.1, (nb, 3)) + 0.3).astype(pt)
    vel = rng.normal(0, 1.0, (nb, 3)).astype(ft)
    acc = rng.normal(0, 1e3, (ns, 3)).astype(ft)
    pos_pre = (pos + rng.normal(0, 1e-3, (nb, 3))).astype(pt)
    vel_pre = rng.normal(0, 1.0, (nb, 3)).astype(ft)
    dt = 1.234567e-5
    half = dt * 0.5
    tol = 1e-15 if mode == "f64" else 2e-7
    slack = 2 * np.finfo(pt).eps * np.abs(pos).max() * 2     # an ulp or two of a position

    def run(fn, *arrays):
        dev = [cuda.to_device(a) for a in arrays]
        fn(*dev)
        return [x.copy_to_host() for x in dev]

    def close(got, want, step=None):
        """Velocities relative to their size; positions to the size of their step (and an ulp)."""
        for g_, w_ in zip(got, want):
            assert g_.dtype == w_.dtype
            err = np.max(np.abs(g_.astype(np.float64) - w_.astype(np.float64)))
            assert err <= (tol * np.max(np.abs(w_)) if step is None else tol * step + slack), err

    # the symplectic predictor of advance_body
    p, v, pp, vp = pos.copy(), vel.copy(), pos_pre.copy(), vel_pre.copy()
    pp[:ns], vp[:ns] = p[:ns], v[:ns]
    p[:ns] += v[:ns] * half
    v[:ns] += acc * half
    got = run(lambda a, b_, c, d_, e: G.predict(ns, a, b_, c, half, d_, e), pos, vel, acc, pos_pre, vel_pre)
    close([got[1], got[4]], [v, vp])
    close([got[0], got[3]], [p, pp], step=np.abs(vel).max() * half)
    assert np.array_equal(got[3][:ns], pos[:ns]) and np.array_equal(got[4][ns:], vel_pre[ns:])
    # predict_body's: no save
    p, v = pos.copy(), vel.copy()
    p[:ns] += v[:ns] * half
    v[:ns] += acc * half
    got = run(lambda a, b_, c: G.predict(ns, a, b_, c, half), pos, vel, acc)
    close([got[1]], [v])
    close([got[0]], [p], step=np.abs(vel).max() * half)
    # the corrector
    p, v = pos.copy(), vel.copy()
    vn = vel_pre[:ns] + acc * dt
    p[:ns] = pos_pre[:ns] + (vel_pre[:ns] + vn) * half
    v[:ns] = vn
    got = run(lambda a, b_, c, d_, e: G.correct(ns, a, b_, c, d_, e, dt), pos, vel, acc, pos_pre, vel_pre)
    close([got[1]], [v])
    close([got[0]], [p], step=np.abs(vel).max() * dt)
    # semi-implicit Euler (Verlet)
    p, v = pos.copy(), vel.copy()
    v[:ns] = vel[:ns] + acc * dt
    p[:ns] += v[:ns] * dt
    got = run(lambda a, b_, c: G.euler(ns, a, b_, c, dt), pos, vel, acc)
    close([got[1]], [v])
    close([got[0]], [p], step=np.abs(v).max() * dt)
    # clamp drift: rows ns..nb only
    p = pos.copy()
    S._drift(ns, nb, p, vel.copy(), dt)
    got = run(lambda a, b_: G.drift(ns, nb, a, b_, dt), pos, vel)
    close([got[0]], [p], step=np.abs(vel).max() * dt)
    assert np.array_equal(got[0][:ns], pos[:ns])


@pytest.mark.parametrize("mode", ["f64", "mixed"])
def test_predict_body(tmp_path_factory, mode):
    """predict_body (the coupled symplectic predictor): compute, x += v dt/2, v += a dt/2, the
    clamp rows drift, the check without a speed limit."""
    b = make_body(tmp_path_factory, 2, BODIES[0][2])
    pos, vel, ext = deformed(b, seed=5)
    ref = host_state(b, mode, pos, vel, ext, reference=True)
    half = 3e-6
    want = S.predict_body(2, b.ns, ref["pos"], ref["vel"], *(ref[n] for n in GEOMETRY), False, ref["K"],
                          ref["ext"], ref["F"], ref["B"], ref["sed"], ref["acc"], ref["hgerr"], half)
    d = device_state(host_state(b, mode, pos, vel, ext))
    with numba_math():
        got = G.predict_body(2, b.ns, d["pos"], d["vel"], *(d[n] for n in GEOMETRY), False, d["K"], d["ext"], d["F"],
                             d["B"], d["sed"], d["acc"], d["hgerr"], half)
    assert got == tuple(int(x) for x in want)
    X0 = b.X0
    assert rel(d["pos"].copy_to_host() - X0, ref["pos"] - X0) <= TOL[mode]
    for n in ("vel", "acc", "F"):
        assert rel(d[n].copy_to_host(), ref[n]) <= TOL[mode], n


# -- coupling rows --------------------------------------------------------------------------
@pytest.mark.parametrize("mode", MODES)
def test_coupling_rows(mode):
    """drive_rows (coupling._drive_rows), a body's rows of the driven table (drive_bound), the fluid
    force on a body (Simulation.interact), the Verlet impulse and vbar (Simulation.advance_bodies)."""
    ft, pt = TYPES[mode]
    rng = np.random.default_rng(11)
    nbound, ntab, ns, off = 300, 180, 90, 37
    drive = rng.integers(-1, ntab, nbound).astype(np.int64)
    drive[rng.random(nbound) < 0.3] = -1
    dpos = rng.normal(0, 1, (ntab, 3)).astype(pt)
    dvel = rng.normal(0, 1, (ntab, 3)).astype(ft)
    bpos = rng.normal(0, 1, (nbound, 3)).astype(pt)
    bvel = rng.normal(0, 1, (nbound, 3)).astype(ft)
    want_p, want_v = bpos.copy(), bvel.copy()
    coupling._drive_rows(drive, dpos, dvel, want_p, want_v)
    d = [cuda.to_device(a) for a in (drive, dpos, dvel, bpos, bvel)]
    G.drive_rows(*d)
    assert np.array_equal(d[3].copy_to_host(), want_p) and np.array_equal(d[4].copy_to_host(), want_v)
    # the body's rows into the table
    pos = rng.normal(0, 1, (ns + 20, 3)).astype(pt)
    vel = rng.normal(0, 1, (ns + 20, 3)).astype(ft)
    tp, tv = dpos.copy(), dvel.copy()
    tp[off:off + ns], tv[off:off + ns] = pos[:ns], vel[:ns]
    d = [cuda.to_device(a) for a in (pos, vel, dpos, dvel)]
    G.table_rows(ns, off, *d)
    assert np.array_equal(d[2].copy_to_host(), tp) and np.array_equal(d[3].copy_to_host(), tv)
    # ext = fsi_acc[off:off + ns, :3] * inv_mass_ratio (interact, coupled)
    fsi_acc = rng.normal(0, 10, (ntab, 6)).astype(ft)
    imr = rng.uniform(0.5, 2.0, (ns, 1)).astype(ft)
    ext = np.zeros((ns, 3), ft)
    want = np.empty_like(ext)
    np.multiply(fsi_acc[off:off + ns, :3], imr, out=want)
    d = [cuda.to_device(a) for a in (fsi_acc, imr, ext)]
    G.fsi_ext(ns, off, *d)
    assert np.array_equal(d[2].copy_to_host(), want)
    # the Verlet impulse: ext = 2 ext - ext_prev (not on the Euler steps); ext_prev = ext
    ext = rng.normal(0, 1, (ns, 3)).astype(ft)
    prev = rng.normal(0, 1, (ns, 3)).astype(ft)
    for impulse in (False, True):
        we, wp = ext.copy(), prev.copy()
        if impulse:
            np.subtract(2.0 * we, wp, out=we)
        wp[:] = we
        d = [cuda.to_device(a) for a in (ext, prev)]
        G.verlet_ext(ns, *d, impulse)
        assert np.array_equal(d[0].copy_to_host(), we) and np.array_equal(d[1].copy_to_host(), wp)
    # vbar = (pos - pos_n) / dt over the structure rows
    pos_n = (pos + rng.normal(0, 1e-4, pos.shape)).astype(pt)
    vbar = np.zeros((ntab, 3), ft)
    dt = 2.5e-5
    want = vbar.copy()
    np.multiply(pos[:ns] - pos_n[:ns], 1.0 / dt, out=want[off:off + ns])
    d = [cuda.to_device(a) for a in (pos, pos_n, vbar)]
    G.vbar(ns, off, d[0], d[1], dt, d[2])
    got = d[2].copy_to_host()
    if mode == "mixed":     # the CPU's float64 difference, once rounded to float32
        want = np.zeros((ntab, 3))
        np.multiply(pos[:ns] - pos_n[:ns], 1.0 / dt, out=want[off:off + ns])
        assert rel(got, want) <= 2e-7
    else:
        assert rel(got, want) <= (1e-15 if mode == "f64" else 2e-7)
    assert np.all(got[:off] == 0) and np.all(got[off + ns:] == 0)


# -- the advance loop -----------------------------------------------------------------------
ADVANCE = [
    # id, integ, dim, mode, max steps, options (the simulator takes ~1 s a step: few steps but the two)
    ("verlet-2d-f64", 1, 2, "f64", 20, {}),
    ("symplectic-2d-f64", 2, 2, "f64", 20, {}),
    ("verlet-2d-mixed", 1, 2, "mixed", 8, {}),
    ("symplectic-2d-mixed", 2, 2, "mixed", 8, {}),
    ("symplectic-2d-f32", 2, 2, "f32", 6, {}),
    ("verlet-2d-dtmin", 1, 2, "f64", 5, {"dtmin": 1.5}),
    ("symplectic-3d-fixed-clamps", 2, 3, "f64", 20, {"dtfixed": 4e-6, "move_clamps": True}),
    ("verlet-3d-fixed-clamps", 1, 3, "f64", 20, {"dtfixed": 4e-6, "move_clamps": True}),
    ("symplectic-2d-unstable", 2, 2, "f64", 5, {"vlim": 0.5}),
]


@pytest.mark.parametrize("name,integ,dim,mode,steps,opt", ADVANCE, ids=[a[0] for a in ADVANCE])
def test_advance(tmp_path_factory, name, integ, dim, mode, steps, opt):
    """advance vs advance_body: the same steps, times, dts, statistics and status, and the same
    positions, velocities and deformation after them."""
    settings = BODIES[0][2] if dim == 2 else BODIES[4][2]
    case, b = make_body(tmp_path_factory, dim, settings, length=0.08 if dim == 2 else 0.03, with_case=True)
    pos, vel, ext = deformed(b, seed=9)
    ref = host_state(b, mode, pos, vel, ext, reference=mode == "mixed")
    st = host_state(b, mode, pos, vel, ext)
    h = case.constants.h
    cfl = 0.1
    dt_pre = cfl * h / b.cs
    dtfixed = opt.get("dtfixed", 0.0)
    dtmin = opt.get("dtmin", 0.0) * dt_pre
    vlim2 = (opt["vlim"] * np.abs(vel).max()) ** 2 if "vlim" in opt else (10 * b.cs) ** 2
    t_stop = 3.5 * dtfixed if dtfixed else 1.0
    move = opt.get("move_clamps", False)
    if move:      # clamps moving with a velocity of their own
        for s in (ref, st):
            s["vel"][b.ns:] = np.array([0.05, 0.0, -0.02], dtype=s["vel"].dtype)
    common = (cfl, h, b.cs, dtmin, dtfixed, vlim2, dim, b.ns)
    stats_c = np.array([np.inf, 0.0, 0.0])
    want = S.advance_body(integ, 0.0, t_stop, steps, dt_pre, *common, ref["pos"], ref["vel"], ref["pos_pre"],
                          ref["vel_pre"], *(ref[n] for n in GEOMETRY), b.plane_stress, ref["K"], ref["ext"], ref["F"],
                          ref["B"], ref["sed"], ref["acc"], ref["hgerr"], stats_c, move)
    d = device_state(st)
    stats_g = np.array([np.inf, 0.0, 0.0])
    with numba_math():
        got = G.advance(integ, 0.0, t_stop, steps, dt_pre, *common, d["pos"], d["vel"], d["pos_pre"], d["vel_pre"],
                        *(d[n] for n in GEOMETRY), b.plane_stress, d["K"], d["ext"], d["F"], d["B"], d["sed"],
                        d["acc"], d["hgerr"], stats_g, move)
    tol = TOL[mode]
    t, n, dtp, status, bad = want
    assert got[1] == n and got[3:] == (status, bad)
    if "vlim" in opt:
        assert status == 2 and n == 1
    elif dtfixed:
        assert n == 4 and status == 0
    else:
        assert n == steps and status == 0
    if "dtmin" in opt:
        assert stats_c[2] == n
    assert got[0] == pytest.approx(t, rel=tol)
    assert got[2] == pytest.approx(dtp, rel=max(tol, 1e-12) * 10)
    assert stats_g[2] == stats_c[2]
    np.testing.assert_allclose(stats_g[:2], stats_c[:2], rtol=tol * 10)
    X0 = b.X0
    out = {k: d[k].copy_to_host() for k in ("pos", "vel", "F", "acc")}
    errs = {"disp": rel(out["pos"] - X0, ref["pos"] - X0), "vel": rel(out["vel"], ref["vel"]),
            "F": rel(out["F"], ref["F"]), "acc": rel(out["acc"], ref["acc"])}
    print(name, {k: f"{v:.1e}" for k, v in errs.items()})
    # float32: the CPU's float32 updates multiply in float64 (its dt is float64), the kernels in float32
    assert max(errs.values()) <= tol * (2 if mode == "f32" else 1), errs
    if move:
        assert np.abs(out["pos"][b.ns:] - X0[b.ns:]).max() > 0
