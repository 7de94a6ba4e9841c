"""Integrator updates, dt maxima and the fluid checks on the device.

Each kernel mirrors a CPU function of :mod:`sphflex.solver.integrators` (``_verlet_fluid``,
``_verlet_bound``, ``_copy_vec``, ``_copy_rows``, ``_sym_pre_fluid``, ``_sym_pre_bound``,
``_sym_corr_fluid``, ``_sym_corr_bound``) or :mod:`sphflex.solver.simulation` (``_maxima``,
``_vmax``, ``_check_fluid``): the same arguments, the same arithmetic in the same order, one
thread per particle. The launchers (same names without the underscore) take device arrays and
round their scalar arguments to the compute type of the arrays.

Precision. ``PT`` is the type of the positions (``pos``, ``pos_pre``), ``FT`` that of every
other array and of the scalars. With ``PT == FT`` the kernels are the CPU's loops. In mixed
precision (``PT = float64``, ``FT = float32``, DualSPHysics' GPU double-position mode) a
position update is ``pos = pos + PT(increment)``: the increment (``v dt + a dt^2/2``,
``v dt/2``, ``(v_pre + v) dt/2``) is computed in ``FT`` from the ``FT`` velocities,
accelerations and time steps, and only the final addition is in float64. So the positions keep
the digits of a large coordinate while the increments carry float32's relative error (~6e-8 of a
step's displacement, as the velocities themselves), and the kernels do no float64 arithmetic but
that one addition per component.

Bits. The GPU compiler (NVVM) contracts ``a * b + c`` into fused multiply-adds, and the CPU
backend's flag set includes ``contract`` too, so a GPU and a CPU result can differ in the last
bit even where the source operations are the same; numba's simulator rounds every operation.

Reductions. ``maxima``/``vmax`` are two-level: each block reduces its particles in shared memory
to one partial maximum per quantity, one block reduces the partials, the host reads the three
(one) numbers. The maximum of non-negative values does not depend on the order of the
comparisons; values that are NaN or negative count as 0, as in the CPU's ``if x > m: m = x``
starting at 0. ``check_fluid`` writes the per-particle code as the CPU and gathers its summary
with integer atomics (the maximum code, the counts of codes 1, 2 and >= 3, the smallest index
with a code >= 3), which run only for flagged particles: order-free and contention-free in a
healthy run. Scratch arrays of the reductions are allocated once per dtype and grown when
needed.
"""
from __future__ import annotations

import math

import numpy as np
from numba import cuda, int64, types

from . import _cuda


# -- integrator updates ---------------------------------------------------------------------
def make_verlet_fluid(PT, FT):
    """``_verlet_fluid``: ``x += v dt + a dt^2/2``, ``v_new = v_old2 + a dtv``, rho likewise."""

    def verlet_fluid_k(pos, vel, rho, vel_m1, rho_m1, ace, drho, dt, dtv, half_dt2):
        i = cuda.grid(1)
        if i < pos.shape[0]:
            for k in range(3):
                v = vel[i, k]
                a = ace[i, k]
                pos[i, k] = pos[i, k] + PT(v * dt + a * half_dt2)
                vnew = vel_m1[i, k] + a * dtv
                vel_m1[i, k] = v
                vel[i, k] = vnew
            r = rho[i]
            rho[i] = rho_m1[i] + drho[i] * dtv
            rho_m1[i] = r

    return verlet_fluid_k


def make_verlet_bound(FT):
    """``_verlet_bound``: DBC density, not below ``rho0``."""

    def verlet_bound_k(rho, rho_m1, drho, dtv, rho0):
        i = cuda.grid(1)
        if i < rho.shape[0]:
            r = rho[i]
            rn = rho_m1[i] + drho[i] * dtv
            rho[i] = rn if rn > rho0 else rho0
            rho_m1[i] = r

    return verlet_bound_k


def make_copy_vec():
    def copy_vec_k(src, dst):
        i = cuda.grid(1)
        if i < src.shape[0]:
            dst[i] = src[i]

    return copy_vec_k


def make_copy_rows():
    def copy_rows_k(src, dst):
        i = cuda.grid(1)
        if i < src.shape[0]:
            for k in range(src.shape[1]):
                dst[i, k] = src[i, k]

    return copy_rows_k


def make_sym_pre_fluid(PT, FT):
    """``_sym_pre_fluid``: keep the state at ``n``, advance half a step."""

    def sym_pre_fluid_k(pos, vel, rho, pos_pre, vel_pre, rho_pre, ace, drho, dt05):
        i = cuda.grid(1)
        if i < pos.shape[0]:
            for k in range(3):
                pos_pre[i, k] = pos[i, k]
                vel_pre[i, k] = vel[i, k]
                pos[i, k] = pos[i, k] + PT(vel[i, k] * dt05)
                vel[i, k] = vel[i, k] + ace[i, k] * dt05
            rho_pre[i] = rho[i]
            rho[i] = rho[i] + drho[i] * dt05

    return sym_pre_fluid_k


def make_sym_pre_bound(FT):
    def sym_pre_bound_k(rho, rho_pre, drho, dt05, rho0):
        i = cuda.grid(1)
        if i < rho.shape[0]:
            rho_pre[i] = rho[i]
            rn = rho[i] + drho[i] * dt05
            rho[i] = rn if rn > rho0 else rho0

    return sym_pre_bound_k


def make_sym_corr_fluid(PT, FT):
    """``_sym_corr_fluid``: ``rho = rho_pre (2 - eps)/(2 + eps)``, ``eps = -drho/rho dt``;
    ``v = v_pre + a dt``, ``x = x_pre + (v_pre + v) dt/2``."""

    def sym_corr_fluid_k(pos, vel, rho, pos_pre, vel_pre, rho_pre, ace, drho, dt, dt05, two):
        i = cuda.grid(1)
        if i < pos.shape[0]:
            eps = -drho[i] / rho[i] * dt
            rho[i] = rho_pre[i] * (two - eps) / (two + eps)
            for k in range(3):
                vn = vel_pre[i, k] + ace[i, k] * dt
                pos[i, k] = pos_pre[i, k] + PT((vel_pre[i, k] + vn) * dt05)
                vel[i, k] = vn

    return sym_corr_fluid_k


def make_sym_corr_bound(FT):
    def sym_corr_bound_k(rho, rho_pre, drho, dt, two, rho0):
        i = cuda.grid(1)
        if i < rho.shape[0]:
            eps = -drho[i] / rho[i] * dt
            rn = rho_pre[i] * (two - eps) / (two + eps)
            rho[i] = rn if rn > rho0 else rho0

    return sym_corr_bound_k


# -- reductions -----------------------------------------------------------------------------
def _pow2(TPB):
    if TPB & (TPB - 1):
        raise ValueError("the reductions need a power-of-two block size")


def make_max_fluid(FT, TPB):
    """First level of ``_maxima``: block ``b`` writes the largest ``|a|^2``, ``|v|^2`` and
    ``viscdt`` of its particles to ``part[0..2, b]``."""
    _pow2(TPB)

    def max_fluid_k(ace, vel, viscdt, part):
        t = cuda.threadIdx.x
        b = cuda.blockIdx.x
        i = b * TPB + t
        sa = cuda.shared.array(TPB, FT)
        sv = cuda.shared.array(TPB, FT)
        sd = cuda.shared.array(TPB, FT)
        zero = FT(0.0)
        x = zero
        y = zero
        d = zero
        if i < ace.shape[0]:
            x = ace[i, 0] * ace[i, 0] + ace[i, 1] * ace[i, 1] + ace[i, 2] * ace[i, 2]
            y = vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2]
            d = viscdt[i]
        sa[t] = x if x > zero else zero      # NaN and negatives count as 0, as on the CPU
        sv[t] = y if y > zero else zero
        sd[t] = d if d > zero else zero
        cuda.syncthreads()
        half = TPB // 2
        while half > 0:
            if t < half:
                if sa[t + half] > sa[t]:
                    sa[t] = sa[t + half]
                if sv[t + half] > sv[t]:
                    sv[t] = sv[t + half]
                if sd[t + half] > sd[t]:
                    sd[t] = sd[t + half]
            cuda.syncthreads()
            half //= 2
        if t == 0:
            part[0, b] = sa[0]
            part[1, b] = sv[0]
            part[2, b] = sd[0]

    return max_fluid_k


def make_max_vel(FT, TPB):
    """First level of ``_vmax``: the largest ``|v|^2`` of block ``b`` to ``part[0, b]``."""
    _pow2(TPB)

    def max_vel_k(vel, part):
        t = cuda.threadIdx.x
        b = cuda.blockIdx.x
        i = b * TPB + t
        sv = cuda.shared.array(TPB, FT)
        zero = FT(0.0)
        y = zero
        if i < vel.shape[0]:
            y = vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2]
        sv[t] = y if y > zero else zero
        cuda.syncthreads()
        half = TPB // 2
        while half > 0:
            if t < half and sv[t + half] > sv[t]:
                sv[t] = sv[t + half]
            cuda.syncthreads()
            half //= 2
        if t == 0:
            part[0, b] = sv[0]

    return max_vel_k


def make_max_final(K, FT, TPB):
    """Second level: one block reduces ``part[k, :nb]`` to ``out[k]`` for ``k < K``."""
    _pow2(TPB)

    def max_final_k(part, nb, out):
        t = cuda.threadIdx.x
        sh = cuda.shared.array((K, TPB), FT)
        zero = FT(0.0)
        for k in range(K):
            m = zero
            j = t
            while j < nb:
                v = part[k, j]
                if v > m:
                    m = v
                j += TPB
            sh[k, t] = m
        cuda.syncthreads()
        half = TPB // 2
        while half > 0:
            if t < half:
                for k in range(K):
                    if sh[k, t + half] > sh[k, t]:
                        sh[k, t] = sh[k, t + half]
            cuda.syncthreads()
            half //= 2
        if t == 0:
            for k in range(K):
                out[k] = sh[k, 0]

    return max_final_k


# -- checks ---------------------------------------------------------------------------------
def make_check_init():
    """Reset the check summary: worst code, counts of codes 1, 2, >= 3, first index >= 3."""

    def check_init_k(stats, n):
        if cuda.grid(1) == 0:
            stats[0] = 0
            stats[1] = 0
            stats[2] = 0
            stats[3] = 0
            stats[4] = n

    return check_init_k


def make_check_fluid(PT, FT):
    """``_check_fluid``: per particle 0 fine, 1 out of the domain, 2 density out of range,
    3 NaN/inf, 4 too fast; flagged particles update the summary ``stats`` (integer atomics)."""

    def check_fluid_k(pos, rho, vel, lo, hi, rmin, rmax, vlim2, code, stats):
        i = cuda.grid(1)
        if i < pos.shape[0]:
            c = 0
            x = pos[i, 0]
            y = pos[i, 1]
            z = pos[i, 2]
            r = rho[i]
            v2 = vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2]
            if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z) and math.isfinite(r)
                    and math.isfinite(v2)):
                c = 3
            elif v2 > vlim2:
                c = 4
            elif x < lo[0] or y < lo[1] or z < lo[2] or x > hi[0] or y > hi[1] or z > hi[2]:
                c = 1
            elif r < rmin or r > rmax:
                c = 2
            code[i] = c
            if c != 0:
                cuda.atomic.max(stats, 0, c)
                if c == 1:
                    cuda.atomic.add(stats, 1, 1)
                elif c == 2:
                    cuda.atomic.add(stats, 2, 1)
                else:
                    cuda.atomic.add(stats, 3, 1)
                    cuda.atomic.min(stats, 4, i)

    return check_fluid_k


# -- launchers ------------------------------------------------------------------------------
def _ft(arr):
    return _cuda.numba_type(arr.dtype)


def _launch(n, factory, *key):
    return _cuda.kernel(factory, *key)[_cuda.blocks(n), _cuda.THREADS]


def verlet_fluid(pos, vel, rho, vel_m1, rho_m1, ace, drho, dt, dtv, half_dt2):
    """``integrators._verlet_fluid`` on device arrays (``pos`` of type PT, the rest FT); the
    scalars are rounded to FT."""
    n = pos.shape[0]
    if n:
        t = np.dtype(vel.dtype).type
        _launch(n, make_verlet_fluid, _ft(pos), _ft(vel))(
            pos, vel, rho, vel_m1, rho_m1, ace, drho, t(dt), t(dtv), t(half_dt2))


def verlet_bound(rho, rho_m1, drho, dtv, rho0):
    """``integrators._verlet_bound``."""
    n = rho.shape[0]
    if n:
        t = np.dtype(rho.dtype).type
        _launch(n, make_verlet_bound, _ft(rho))(rho, rho_m1, drho, t(dtv), t(rho0))


def copy_vec(src, dst):
    """``integrators._copy_vec`` (any dtype)."""
    if src.shape[0]:
        _launch(src.shape[0], make_copy_vec)(src, dst)


def copy_rows(src, dst):
    """``integrators._copy_rows`` (any dtype)."""
    if src.shape[0]:
        _launch(src.shape[0], make_copy_rows)(src, dst)


def sym_pre_fluid(pos, vel, rho, pos_pre, vel_pre, rho_pre, ace, drho, dt05):
    """``integrators._sym_pre_fluid`` (``pos``, ``pos_pre`` of type PT)."""
    n = pos.shape[0]
    if n:
        t = np.dtype(vel.dtype).type
        _launch(n, make_sym_pre_fluid, _ft(pos), _ft(vel))(
            pos, vel, rho, pos_pre, vel_pre, rho_pre, ace, drho, t(dt05))


def sym_pre_bound(rho, rho_pre, drho, dt05, rho0):
    """``integrators._sym_pre_bound``."""
    n = rho.shape[0]
    if n:
        t = np.dtype(rho.dtype).type
        _launch(n, make_sym_pre_bound, _ft(rho))(rho, rho_pre, drho, t(dt05), t(rho0))


def sym_corr_fluid(pos, vel, rho, pos_pre, vel_pre, rho_pre, ace, drho, dt, dt05, two):
    """``integrators._sym_corr_fluid`` (``pos``, ``pos_pre`` of type PT)."""
    n = pos.shape[0]
    if n:
        t = np.dtype(vel.dtype).type
        _launch(n, make_sym_corr_fluid, _ft(pos), _ft(vel))(
            pos, vel, rho, pos_pre, vel_pre, rho_pre, ace, drho, t(dt), t(dt05), t(two))


def sym_corr_bound(rho, rho_pre, drho, dt, two, rho0):
    """``integrators._sym_corr_bound``."""
    n = rho.shape[0]
    if n:
        t = np.dtype(rho.dtype).type
        _launch(n, make_sym_corr_bound, _ft(rho))(rho, rho_pre, drho, t(dt), t(two), t(rho0))


_SCRATCH = {}


def _scratch(name, shape, dtype):
    """A device array of at least ``shape`` (grown on demand, kept between calls)."""
    key = (name, np.dtype(dtype))
    a = _SCRATCH.get(key)
    if a is None or any(s < w for s, w in zip(a.shape, shape)):
        shape = tuple(max(s, w) for s, w in zip(a.shape, shape)) if a is not None else tuple(shape)
        a = _SCRATCH[key] = cuda.device_array(shape, dtype=dtype)
    return a


def _reduce(first, K, dtype, args, n, threads):
    tpb = int(threads or _cuda.THREADS)
    ft = _cuda.numba_type(dtype)
    nb = _cuda.blocks(n, tpb)
    part = _scratch("part", (3, nb), dtype)
    out = _scratch(f"max{K}", (K,), dtype)
    _cuda.kernel(first, ft, tpb)[nb, tpb](*args, part)
    _cuda.kernel(make_max_final, K, ft, tpb)[1, tpb](part, nb, out)
    return out.copy_to_host()[:K]


def maxima(ace, vel, viscdt, threads=None):
    """``cpu_state._maxima``: ``(|a|max, |v|max, viscdt max)`` as host floats (one read of
    three numbers); the square roots are taken on the host in float64, as the CPU's."""
    n = ace.shape[0]
    if not n:
        return 0.0, 0.0, 0.0
    a2, v2, vd = _reduce(make_max_fluid, 3, ace.dtype, (ace, vel, viscdt), n, threads)
    return math.sqrt(float(a2)), math.sqrt(float(v2)), float(vd)


def vmax(vel, threads=None):
    """``cpu_state._vmax``: the largest ``|v|`` as a host float."""
    n = vel.shape[0]
    if not n:
        return 0.0
    (v2,) = _reduce(make_max_vel, 1, vel.dtype, (vel,), n, threads)
    return math.sqrt(float(v2))


def check_fluid(pos, rho, vel, lo, hi, rmin, rmax, vlim2, code):
    """``cpu_state._check_fluid``: fills the int8 device array ``code`` as the CPU and returns
    ``(worst, n_out, n_rho, n_bad, first_bad)``: the largest code, the counts of codes 1 (out of
    the domain) and 2 (density out of range), the count of codes >= 3 (NaN/inf, too fast) and
    the smallest index with a code >= 3 (-1 if none): one read of five integers. ``lo``/``hi``
    are device arrays of the position type; ``rmin``, ``rmax``, ``vlim2`` are rounded to FT."""
    n = pos.shape[0]
    if not n:
        return 0, 0, 0, 0, -1
    t = np.dtype(rho.dtype).type
    stats = _scratch("check", (5,), np.int64)
    _cuda.kernel(make_check_init)[1, 1](stats, n)
    _launch(n, make_check_fluid, _ft(pos), _ft(rho))(pos, rho, vel, lo, hi, t(rmin), t(rmax), t(vlim2), code, stats)
    worst, n1, n2, nbad, first = (int(v) for v in stats.copy_to_host()[:5])
    return worst, n1, n2, nbad, (first if nbad else -1)


# -- PTX cases --------------------------------------------------------------------------------
def _arr(t, nd=1):
    return types.Array(t, nd, "C")


PRECISIONS = ((types.float64, types.float64), (types.float32, types.float32), (types.float64, types.float32))


def ptx_cases():
    """``(name, pyfunc, argtypes)`` of every kernel of this module in the three precisions
    (float64, float32, mixed: float64 positions and float32 otherwise)."""
    tpb = _cuda.THREADS
    i8 = types.int8
    for PT, FT in PRECISIONS:
        tag = f"{PT},{FT}"
        P2, F2, F1 = _arr(PT, 2), _arr(FT, 2), _arr(FT)
        yield (f"verlet_fluid[{tag}]", make_verlet_fluid(PT, FT), (P2, F2, F1, F2, F1, F2, F1, FT, FT, FT))
        yield (f"sym_pre_fluid[{tag}]", make_sym_pre_fluid(PT, FT), (P2, F2, F1, P2, F2, F1, F2, F1, FT))
        yield (f"sym_corr_fluid[{tag}]", make_sym_corr_fluid(PT, FT), (P2, F2, F1, P2, F2, F1, F2, F1, FT, FT, FT))
        yield (f"check_fluid[{tag}]", make_check_fluid(PT, FT),
               (P2, F1, F2, _arr(PT), _arr(PT), FT, FT, FT, _arr(i8), _arr(int64)))
    for FT in (types.float64, types.float32):
        F1 = _arr(FT)
        yield f"verlet_bound[{FT}]", make_verlet_bound(FT), (F1, F1, F1, FT, FT)
        yield f"sym_pre_bound[{FT}]", make_sym_pre_bound(FT), (F1, F1, F1, FT, FT)
        yield f"sym_corr_bound[{FT}]", make_sym_corr_bound(FT), (F1, F1, F1, FT, FT, FT)
        yield f"copy_vec[{FT}]", make_copy_vec(), (F1, F1)
        yield f"copy_rows[{FT}]", make_copy_rows(), (_arr(FT, 2), _arr(FT, 2))
        yield f"max_fluid[{FT}]", make_max_fluid(FT, tpb), (_arr(FT, 2), _arr(FT, 2), F1, _arr(FT, 2))
        yield f"max_vel[{FT}]", make_max_vel(FT, tpb), (_arr(FT, 2), _arr(FT, 2))
        for K in (3, 1):
            yield f"max_final[{K},{FT}]", make_max_final(K, FT, tpb), (_arr(FT, 2), int64, F1)
    yield "check_init", make_check_init(), (_arr(int64), int64)
