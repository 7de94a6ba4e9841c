"""Total-Lagrangian SPH structures on the GPU: the kernels of :mod:`sphflex.solver.structure`
(and the structure rows of :mod:`sphflex.solver.coupling` / ``Simulation``) as numba.cuda kernels.

Each CPU loop has a kernel here with the same sums in the same order, one thread per particle:

* :func:`deform` (``_deform_impl``): F, P (into ``B``) and the strain energy density of every body
  particle (clamps included), over the reference neighbour lists ``nstart``/``nidx``;
* :func:`forces` (``_forces_impl``): the acceleration and hourglass error of the structure
  particles (the first ``ns`` rows); :func:`compute` = deform then forces (``compute_body``);
* the updates of :func:`advance_body` / :func:`predict_body`: :func:`predict` (symplectic half
  step), :func:`correct` (symplectic corrector), :func:`euler` (the Verlet scheme's semi-implicit
  Euler step), :func:`drift` (clamp rows ``ns..nb``);
* the reductions the host reads: :func:`maxima` (``body_maxima``), :func:`check` (``body_ok``);
* the coupling rows: :func:`drive_rows` (``coupling._drive_rows``), :func:`table_rows` (a body's
  rows of the driven table, ``BoundaryDriver.drive_bound``), :func:`fsi_ext` (the fluid force on a
  body, ``CPUState.fsi_forces``), :func:`verlet_ext` (the Verlet impulse of
  ``CPUState.bodies_advance``), :func:`vbar` (the structure velocity over a step);
* :func:`advance` (``advance_body``): a host loop of the kernels above that reads back only the
  reductions each step.

Conventions
-----------
* Launchers take device arrays with the CPU's shapes (``Body`` fields). The compute type ``FT`` is
  the dtype of the non-position arrays (``V0``, ``vel``, ...): float64, float32, or *mixed*
  (positions float64, everything else float32): position differences are taken in the position
  type and cast to ``FT``; position updates add an ``FT`` increment to the position.
* ``nstart`` / ``nidx``: the CSR neighbour lists of ``Body``, uint64 as on the CPU (int64 works too,
  each integer type compiles its own specialisation).
* ``K``: the tuple ``Body.consts(gravity)`` = (lambda, mu, E, hgfactor, 1/rho_s, damping, gx, gy,
  gz); the launchers pass it to the kernel as a tuple of ``FT`` scalars.
* Model flags are compile-time constants of the factories: ``DIM`` (2/3), ``PS`` (plane stress:
  S_yy = 0), ``HG`` (hourglass control, ``K[3] > 0``), ``SAVE`` (the predictor saves the state),
  ``IMPULSE`` (the Verlet leapfrog impulse of the fluid force).
* Reductions are two-level: a shared-memory tree per block writes one partial per block, a
  one-warp second pass reduces the partials into a tiny array that the host copies back (a body
  of one block skips the second pass). The
  maxima reduce squares of non-negative (NaN-free) floats and the check reduces integer keys
  ``4 i + code`` with a minimum: both are independent of order, so results are deterministic.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import cuda

from . import _cuda
from ._cuda import THREADS, blocks, phys

I64 = numba.int64
#: key of a particle that passes every check (larger than any ``4 i + code``)
NO_KEY = 1 << 62


# -- TLSPH operators ------------------------------------------------------------------------
def make_deform(DIM, PS, FT):
    """F, P = F S (SVK) and the strain energy density of every body particle (``_deform_impl``).
    ``PS``: plane stress (``S_yy = 0``)."""
    p = phys()
    svk_pk2 = p.svk_pk2
    pk1 = p.pk1
    energy = p.strain_energy_density

    def deform(pos, nstart, nidx, g, V0, lam, mu, F, B, sed):
        i = cuda.grid(1)
        if i < pos.shape[0]:
            lam_ = FT(lam)
            mu_ = FT(mu)
            zero = FT(0.0)
            one = FT(1.0)
            xi = pos[i, 0]
            yi = pos[i, 1]
            zi = pos[i, 2]
            f00 = zero
            f01 = zero
            f02 = zero
            f10 = zero
            f11 = one
            f12 = zero
            f20 = zero
            f21 = zero
            f22 = zero
            if DIM == 2:
                for k in range(nstart[i], nstart[i + 1]):
                    j = nidx[k]
                    v = V0[j]
                    dx = FT(pos[j, 0] - xi) * v
                    dz = FT(pos[j, 2] - zi) * v
                    f00 += dx * g[k, 0]
                    f02 += dx * g[k, 2]
                    f20 += dz * g[k, 0]
                    f22 += dz * g[k, 2]
            else:
                f11 = zero
                for k in range(nstart[i], nstart[i + 1]):
                    j = nidx[k]
                    v = V0[j]
                    dx = FT(pos[j, 0] - xi) * v
                    dy = FT(pos[j, 1] - yi) * v
                    dz = FT(pos[j, 2] - zi) * v
                    f00 += dx * g[k, 0]
                    f01 += dx * g[k, 1]
                    f02 += dx * g[k, 2]
                    f10 += dy * g[k, 0]
                    f11 += dy * g[k, 1]
                    f12 += dy * g[k, 2]
                    f20 += dz * g[k, 0]
                    f21 += dz * g[k, 1]
                    f22 += dz * g[k, 2]
            s = svk_pk2(f00, f01, f02, f10, f11, f12, f20, f21, f22, lam_, mu_)
            s11 = s[3]
            if PS:
                s11 = zero
            q = pk1(f00, f01, f02, f10, f11, f12, f20, f21, f22, s[0], s[1], s[2], s11, s[4], s[5])
            F[i, 0] = f00
            F[i, 1] = f01
            F[i, 2] = f02
            F[i, 3] = f10
            F[i, 4] = f11
            F[i, 5] = f12
            F[i, 6] = f20
            F[i, 7] = f21
            F[i, 8] = f22
            B[i, 0] = q[0]
            B[i, 1] = q[1]
            B[i, 2] = q[2]
            B[i, 3] = q[3]
            B[i, 4] = q[4]
            B[i, 5] = q[5]
            B[i, 6] = q[6]
            B[i, 7] = q[7]
            B[i, 8] = q[8]
            sed[i] = energy(s[6], s[7], lam_, mu_)

    return deform


def make_forces(DIM, HG, FT):
    """Acceleration and hourglass error of the structure particles (``_forces_impl``); ``HG``: the
    hourglass force (the CPU's ``alpha > 0``)."""
    hourglass = phys().hourglass_factor

    def forces(ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, F, B, K, ext, acc, hgerr):
        i = cuda.grid(1)
        if i < ns:
            young = FT(K[2])
            alpha = FT(K[3])
            inv_rho = FT(K[4])
            zero = FT(0.0)
            ax = zero
            ay = zero
            az = zero
            hx = zero
            hy = zero
            hz = zero
            err = zero
            xi = pos[i, 0]
            yi = pos[i, 1]
            zi = pos[i, 2]
            b00 = B[i, 0]
            b01 = B[i, 1]
            b02 = B[i, 2]
            b10 = B[i, 3]
            b11 = B[i, 4]
            b12 = B[i, 5]
            b20 = B[i, 6]
            b21 = B[i, 7]
            b22 = B[i, 8]
            fi0 = F[i, 0]
            fi1 = F[i, 1]
            fi2 = F[i, 2]
            fi3 = F[i, 3]
            fi4 = F[i, 4]
            fi5 = F[i, 5]
            fi6 = F[i, 6]
            fi7 = F[i, 7]
            fi8 = F[i, 8]
            vi = V0[i]
            for k in range(nstart[i], nstart[i + 1]):
                j = nidx[k]
                v = V0[j]
                w0x = g[k, 0]
                w0y = g[k, 1]
                w0z = g[k, 2]
                r0x = gr[k, 0]
                r0y = gr[k, 1]
                r0z = gr[k, 2]
                X0 = Xij[k, 0]
                X1 = Xij[k, 1]
                X2 = Xij[k, 2]
                x0 = FT(pos[j, 0] - xi)
                x1 = FT(pos[j, 1] - yi)
                x2 = FT(pos[j, 2] - zi)
                if DIM == 2:
                    ax += (b00 * w0x + b02 * w0z + B[j, 0] * r0x + B[j, 2] * r0z) * v
                    az += (b20 * w0x + b22 * w0z + B[j, 6] * r0x + B[j, 8] * r0z) * v
                    p0 = fi0 * X0 + fi2 * X2
                    p1 = X1
                    p2 = fi6 * X0 + fi8 * X2
                else:
                    ax += (b00 * w0x + b01 * w0y + b02 * w0z + B[j, 0] * r0x + B[j, 1] * r0y + B[j, 2] * r0z) * v
                    ay += (b10 * w0x + b11 * w0y + b12 * w0z + B[j, 3] * r0x + B[j, 4] * r0y + B[j, 5] * r0z) * v
                    az += (b20 * w0x + b21 * w0y + b22 * w0z + B[j, 6] * r0x + B[j, 7] * r0y + B[j, 8] * r0z) * v
                    p0 = fi0 * X0 + fi1 * X1 + fi2 * X2
                    p1 = fi3 * X0 + fi4 * X1 + fi5 * X2
                    p2 = fi6 * X0 + fi7 * X1 + fi8 * X2
                # hourglass: the error of the linear prediction of x_ij
                e0 = p0 - x0
                e1 = p1 - x1
                e2 = p2 - x2
                err += (e0 * e0 + e1 * e1 + e2 * e2) / xlen2[k]
                if HG:
                    if DIM == 2:
                        q0 = p0 + F[j, 0] * X0 + F[j, 2] * X2
                        q1 = p1 + X1
                        q2 = p2 + F[j, 6] * X0 + F[j, 8] * X2
                    else:
                        q0 = p0 + F[j, 0] * X0 + F[j, 1] * X1 + F[j, 2] * X2
                        q1 = p1 + F[j, 3] * X0 + F[j, 4] * X1 + F[j, 5] * X2
                        q2 = p2 + F[j, 6] * X0 + F[j, 7] * X1 + F[j, 8] * X2
                    cf = hourglass(vi, v, w0[k], xlen2[k], young, alpha, q0, q1, q2, x0, x1, x2)
                    hx += cf * x0
                    hy += cf * x1
                    hz += cf * x2
            k0 = nstart[i]
            k1 = nstart[i + 1]
            if k1 > k0:
                hgerr[i] = math.sqrt(err / FT(k1 - k0))
            else:
                hgerr[i] = zero
            im = inv_rho / vi            # 1 / m_i
            acc[i, 0] = ax * inv_rho + hx * im + FT(K[6]) + ext[i, 0] - FT(K[5]) * vel[i, 0]
            acc[i, 1] = ay * inv_rho + hy * im + FT(K[7]) + ext[i, 1] - FT(K[5]) * vel[i, 1]
            acc[i, 2] = az * inv_rho + hz * im + FT(K[8]) + ext[i, 2] - FT(K[5]) * vel[i, 2]

    return forces


# -- updates --------------------------------------------------------------------------------
def make_predict(SAVE, FT):
    """Symplectic predictor of the structure rows: (``SAVE``: ``pos_pre = pos``, ``vel_pre = vel``),
    ``x += v dt/2``, ``v += a dt/2`` (``advance_body``; without SAVE, ``predict_body``)."""

    def predict(ns, pos, vel, acc, pos_pre, vel_pre, half):
        i = cuda.grid(1)
        if i < ns:
            hf = FT(half)
            for c in range(3):
                if SAVE:
                    pos_pre[i, c] = pos[i, c]
                    vel_pre[i, c] = vel[i, c]
                pos[i, c] += vel[i, c] * hf
                vel[i, c] += acc[i, c] * hf

    return predict


def make_correct(FT):
    """Symplectic corrector: ``v = v_pre + a dt``, ``x = x_pre + (v_pre + v) dt/2``."""

    def correct(ns, pos, vel, acc, pos_pre, vel_pre, dt):
        i = cuda.grid(1)
        if i < ns:
            d = FT(dt)
            hf = d * FT(0.5)
            for c in range(3):
                vn = vel_pre[i, c] + acc[i, c] * d
                pos[i, c] = pos_pre[i, c] + (vel_pre[i, c] + vn) * hf
                vel[i, c] = vn

    return correct


def make_euler(FT):
    """The Verlet scheme's structure step, semi-implicit Euler: ``v += a dt; x += v dt``."""

    def euler(ns, pos, vel, acc, dt):
        i = cuda.grid(1)
        if i < ns:
            d = FT(dt)
            for c in range(3):
                vn = vel[i, c] + acc[i, c] * d
                vel[i, c] = vn
                pos[i, c] += vn * d

    return euler


def make_drift(FT):
    """Clamp rows ``ns..nb`` move with their velocity: ``x += v dt`` (``_drift``)."""

    def drift(ns, nb, pos, vel, dt):
        i = ns + cuda.grid(1)
        if i < nb:
            d = FT(dt)
            for c in range(3):
                pos[i, c] += vel[i, c] * d

    return drift


# -- reductions -----------------------------------------------------------------------------
#: threads of the second pass, one warp: a block's tree stops at this many values, which its
#: thread 0 then scans (fewer barriers: each is costly in the simulator, and no faster on a GPU)
WARP = 32
assert THREADS >= WARP and THREADS & (THREADS - 1) == 0, "the block trees need a power of two >= WARP"


def make_maxima(FT):
    """Per block: the largest ``|a|^2`` and ``|v|^2`` of its structure rows into ``part[block]``
    (a NaN counts as 0, as the CPU's ``if x > a2`` skips it)."""

    def maxima(ns, acc, vel, part):
        sa = cuda.shared.array(THREADS, FT)
        sv = cuda.shared.array(THREADS, FT)
        i = cuda.grid(1)
        t = cuda.threadIdx.x
        zero = FT(0.0)
        x = zero
        y = zero
        if i < ns:
            x = acc[i, 0] * acc[i, 0] + acc[i, 1] * acc[i, 1] + acc[i, 2] * acc[i, 2]
            y = vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2]
            if not x > zero:
                x = zero
            if not y > zero:
                y = zero
        sa[t] = x
        sv[t] = y
        cuda.syncthreads()
        s = THREADS // 2
        while s >= WARP:
            if t < s:
                if sa[t + s] > sa[t]:
                    sa[t] = sa[t + s]
                if sv[t + s] > sv[t]:
                    sv[t] = sv[t + s]
            cuda.syncthreads()
            s //= 2
        if t == 0:
            x = sa[0]
            y = sv[0]
            for r in range(1, WARP):
                if sa[r] > x:
                    x = sa[r]
                if sv[r] > y:
                    y = sv[r]
            part[cuda.blockIdx.x, 0] = x
            part[cuda.blockIdx.x, 1] = y

    return maxima


def make_max_finish(FT):
    """Second pass (one block of :data:`WARP` threads): the column maxima of ``part[:nblk]``
    into ``out[slot]``."""

    def max_finish(nblk, part, out, slot):
        sa = cuda.shared.array(WARP, FT)
        sv = cuda.shared.array(WARP, FT)
        t = cuda.threadIdx.x
        x = FT(0.0)
        y = FT(0.0)
        for b in range(t, nblk, WARP):
            if part[b, 0] > x:
                x = part[b, 0]
            if part[b, 1] > y:
                y = part[b, 1]
        sa[t] = x
        sv[t] = y
        cuda.syncthreads()
        if t == 0:
            for r in range(1, WARP):
                if sa[r] > x:
                    x = sa[r]
                if sv[r] > y:
                    y = sv[r]
            out[slot, 0] = x
            out[slot, 1] = y

    return max_finish


def make_check(FT):
    """Per block: the smallest key ``4 i + code`` of its structure rows that fail ``body_ok``'s
    tests (code 1 NaN/inf in x or v, 2 ``|v|^2 > vlim2``, 3 ``det F <= 0``, the first failing test
    of the particle), :data:`NO_KEY` if none, into ``part[block]``."""

    def check(ns, pos, vel, F, vlim2, part):
        sk = cuda.shared.array(THREADS, I64)
        i = cuda.grid(1)
        t = cuda.threadIdx.x
        key = I64(NO_KEY)
        if i < ns:
            code = 0
            fin = True
            for c in range(3):
                if not (math.isfinite(pos[i, c]) and math.isfinite(vel[i, c])):
                    fin = False
            if not fin:
                code = 1
            elif vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2] > FT(vlim2):
                code = 2
            else:
                det = (F[i, 0] * (F[i, 4] * F[i, 8] - F[i, 5] * F[i, 7])
                       - F[i, 1] * (F[i, 3] * F[i, 8] - F[i, 5] * F[i, 6])
                       + F[i, 2] * (F[i, 3] * F[i, 7] - F[i, 4] * F[i, 6]))
                if not det > FT(0.0):
                    code = 3
            if code != 0:
                key = I64(i) * I64(4) + I64(code)
        sk[t] = key
        cuda.syncthreads()
        s = THREADS // 2
        while s >= WARP:
            if t < s:
                if sk[t + s] < sk[t]:
                    sk[t] = sk[t + s]
            cuda.syncthreads()
            s //= 2
        if t == 0:
            key = sk[0]
            for r in range(1, WARP):
                if sk[r] < key:
                    key = sk[r]
            part[cuda.blockIdx.x] = key

    return check


def make_min_finish():
    """Second pass (one block of :data:`WARP` threads): the smallest key of ``part[:nblk]`` into
    ``out[0]``."""

    def min_finish(nblk, part, out):
        sk = cuda.shared.array(WARP, I64)
        t = cuda.threadIdx.x
        key = I64(NO_KEY)
        for b in range(t, nblk, WARP):
            if part[b] < key:
                key = part[b]
        sk[t] = key
        cuda.syncthreads()
        if t == 0:
            for r in range(1, WARP):
                if sk[r] < key:
                    key = sk[r]
            out[0] = key

    return min_finish


# -- coupling rows --------------------------------------------------------------------------
def make_drive_rows():
    """Boundary row ``i`` with ``drive[i] = k >= 0`` takes row ``k`` of the driven table."""

    def drive_rows(drive, dpos, dvel, bpos, bvel):
        i = cuda.grid(1)
        if i < drive.shape[0]:
            k = drive[i]
            if k >= 0:
                for c in range(3):
                    bpos[i, c] = dpos[k, c]
                    bvel[i, c] = dvel[k, c]

    return drive_rows


def make_table_rows():
    """A body's structure rows into the driven table: ``dpos[off + k] = pos[k]`` (same for vel)."""

    def table_rows(ns, off, pos, vel, dpos, dvel):
        k = cuda.grid(1)
        if k < ns:
            for c in range(3):
                dpos[off + k, c] = pos[k, c]
                dvel[off + k, c] = vel[k, c]

    return table_rows


def make_fsi_ext(FT):
    """The fluid's force per unit mass on a body: ``ext[k] = fsi_acc[off + k, :3] inv_mass_ratio[k]``."""

    def fsi_ext(ns, off, fsi_acc, inv_mass_ratio, ext):
        k = cuda.grid(1)
        if k < ns:
            r = inv_mass_ratio[k, 0]
            for c in range(3):
                ext[k, c] = fsi_acc[off + k, c] * r

    return fsi_ext


def make_verlet_ext(IMPULSE, FT):
    """Verlet: (``IMPULSE``: ``ext = 2 ext - ext_prev``), then ``ext_prev = ext``."""

    def verlet_ext(ns, ext, ext_prev):
        k = cuda.grid(1)
        if k < ns:
            for c in range(3):
                e = ext[k, c]
                if IMPULSE:
                    e = FT(2.0) * e - ext_prev[k, c]
                    ext[k, c] = e
                ext_prev[k, c] = e

    return verlet_ext


def make_vbar(FT):
    """The structure velocity over a step: ``vbar[off + i] = (pos[i] - pos_n[i]) (1/dt)``."""

    def vbar(ns, off, pos, pos_n, inv_dt, out):
        i = cuda.grid(1)
        if i < ns:
            r = FT(inv_dt)
            for c in range(3):
                out[off + i, c] = FT(pos[i, c] - pos_n[i, c]) * r

    return vbar


# -- launchers ------------------------------------------------------------------------------
def _ft(a):
    """The compute type of a launch: that of its non-position array ``a``."""
    return _cuda.numba_type(a.dtype)


def _scalar(FT):
    return np.float32 if FT == numba.float32 else np.float64


def _consts(FT, K):
    s = _scalar(FT)
    return tuple(s(x) for x in K)


def deform(DIM, pos, nstart, nidx, g, V0, lam, mu, plane_stress, F, B, sed):
    """``_deform_impl`` for all ``nb = pos.shape[0]`` body particles: F and P (``B``), ``(nb, 9)``,
    and ``sed`` ``(nb,)``; ``lam``, ``mu`` the Lame constants, ``plane_stress`` (constitmodel 2)."""
    FT = _ft(V0)
    s = _scalar(FT)
    nb = pos.shape[0]
    k = _cuda.kernel(make_deform, int(DIM), bool(plane_stress), FT)
    k[blocks(nb), THREADS](pos, nstart, nidx, g, V0, s(lam), s(mu), F, B, sed)


def forces(DIM, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, F, B, K, ext, acc, hgerr):
    """``_forces_impl``: ``acc`` ``(ns, 3)`` and ``hgerr`` ``(ns,)`` of the structure rows from F and
    P (``B``) of every body row; ``K`` = ``Body.consts(gravity)``; hourglass control if ``K[3] > 0``."""
    FT = _ft(V0)
    k = _cuda.kernel(make_forces, int(DIM), bool(K[3] > 0), FT)
    k[blocks(ns), THREADS](ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, F, B, _consts(FT, K), ext, acc,
                           hgerr)


def compute(DIM, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, plane_stress, K, ext, F, B, sed, acc,
            hgerr):
    """``compute_body``: :func:`deform` then :func:`forces` (two launches)."""
    deform(DIM, pos, nstart, nidx, g, V0, K[0], K[1], plane_stress, F, B, sed)
    forces(DIM, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, F, B, K, ext, acc, hgerr)


def predict(ns, pos, vel, acc, half, pos_pre=None, vel_pre=None):
    """Symplectic predictor of rows ``< ns``: with ``pos_pre``/``vel_pre`` the state is saved there
    first (``advance_body``); ``x += v half``, ``v += a half``."""
    FT = _ft(vel)
    save = pos_pre is not None
    k = _cuda.kernel(make_predict, save, FT)
    k[blocks(ns), THREADS](ns, pos, vel, acc, pos_pre if save else pos, vel_pre if save else vel,
                           _scalar(FT)(half))


def correct(ns, pos, vel, acc, pos_pre, vel_pre, dt):
    """Symplectic corrector of rows ``< ns``: ``v = v_pre + a dt``, ``x = x_pre + (v_pre + v) dt/2``."""
    FT = _ft(vel)
    _cuda.kernel(make_correct, FT)[blocks(ns), THREADS](ns, pos, vel, acc, pos_pre, vel_pre, _scalar(FT)(dt))


def euler(ns, pos, vel, acc, dt):
    """Semi-implicit Euler of rows ``< ns`` (the Verlet scheme's structure step)."""
    FT = _ft(vel)
    _cuda.kernel(make_euler, FT)[blocks(ns), THREADS](ns, pos, vel, acc, _scalar(FT)(dt))


def drift(ns, nb, pos, vel, dt):
    """``_drift``: rows ``ns..nb`` (clamps) ``x += v dt``."""
    if nb > ns:
        FT = _ft(vel)
        _cuda.kernel(make_drift, FT)[blocks(nb - ns), THREADS](ns, nb, pos, vel, _scalar(FT)(dt))


class Scratch:
    """Device buffers of the reductions of a body with ``ns`` structure rows (compute type of ``dtype``):
    the per-block partials and the tiny arrays the host copies back."""

    def __init__(self, ns, dtype):
        c = cuda
        self.ns = int(ns)
        self.nblk = blocks(ns)
        self.dtype = np.dtype(dtype)
        self.part_f = c.device_array((self.nblk, 2), dtype=self.dtype)
        self.out_f = c.device_array((2, 2), dtype=self.dtype)
        self.part_k = c.device_array(self.nblk, dtype=np.int64)
        self.out_k = c.device_array(1, dtype=np.int64)


def _scratch(ns, like, scratch):
    if scratch is None or scratch.nblk < blocks(ns) or scratch.dtype != np.dtype(like.dtype):
        return Scratch(ns, like.dtype)
    return scratch


def maxima_launch(ns, acc, vel, sc, slot=0):
    """:func:`maxima` without the read: ``|a|^2max``, ``|v|^2max`` into ``sc.out_f[slot]`` (device)."""
    FT = _ft(vel)
    nblk = blocks(ns)
    if nblk == 1:          # one block: its partial is the result
        _cuda.kernel(make_maxima, FT)[1, THREADS](ns, acc, vel, sc.out_f[slot:slot + 1])
        return
    _cuda.kernel(make_maxima, FT)[nblk, THREADS](ns, acc, vel, sc.part_f)
    _cuda.kernel(make_max_finish, FT)[1, WARP](nblk, sc.part_f, sc.out_f, slot)


def read_maxima(sc, slot=0):
    """``(|a|max, |v|max)`` of the reductions in ``sc.out_f`` (all slots when ``slot`` is None)."""
    m = sc.out_f.copy_to_host().astype(np.float64)
    if slot is None:
        return [(math.sqrt(m[s, 0]), math.sqrt(m[s, 1])) for s in range(m.shape[0])]
    return math.sqrt(m[slot, 0]), math.sqrt(m[slot, 1])


def maxima(ns, acc, vel, scratch=None):
    """``body_maxima``: ``(|a|max, |v|max)`` over the structure rows (host floats)."""
    sc = _scratch(ns, vel, scratch)
    maxima_launch(ns, acc, vel, sc)
    return read_maxima(sc)


def check_launch(ns, pos, vel, F, vlim2, sc):
    """:func:`check` without the read: the smallest failing key into ``sc.out_k[0]`` (device)."""
    FT = _ft(vel)
    nblk = blocks(ns)
    top = float(np.finfo(vel.dtype).max)
    if math.isfinite(vlim2) and vlim2 > top:
        # a finite limit beyond the compute type (predict_body's 1e300 in float32): the largest
        # finite value, so that an overflowed |v|^2 (inf) still fails, as against the CPU's float64 limit
        vlim2 = top
    if nblk == 1:          # one block: its partial is the result
        _cuda.kernel(make_check, FT)[1, THREADS](ns, pos, vel, F, _scalar(FT)(vlim2), sc.out_k)
        return
    _cuda.kernel(make_check, FT)[nblk, THREADS](ns, pos, vel, F, _scalar(FT)(vlim2), sc.part_k)
    _cuda.kernel(make_min_finish)[1, WARP](nblk, sc.part_k, sc.out_k)


def read_check(sc):
    key = int(sc.out_k.copy_to_host()[0])
    if key >= NO_KEY:
        return 0, 0
    return key % 4, key // 4


def check(ns, pos, vel, F, DIM=None, vlim2=math.inf, scratch=None):
    """``body_ok``: ``(status, first bad row)``: 0 fine; 1 NaN/inf; 2 faster than ``sqrt(vlim2)``;
    3 an inverted particle (det F <= 0); the first row in index order that fails a test, with the
    first test it fails. ``DIM`` is unused (as on the CPU: F_yy = 1 in 2-D)."""
    sc = _scratch(ns, vel, scratch)
    check_launch(ns, pos, vel, F, vlim2, sc)
    return read_check(sc)


def drive_rows(drive, dpos, dvel, bpos, bvel):
    """``coupling._drive_rows``: boundary rows with ``drive >= 0`` take their driven-table row."""
    n = drive.shape[0]
    if n:
        _cuda.kernel(make_drive_rows)[blocks(n), THREADS](drive, dpos, dvel, bpos, bvel)


def table_rows(ns, off, pos, vel, dpos, dvel):
    """``drive_bound``'s body rows: ``dpos[off:off + ns] = pos[:ns]``, same for the velocities."""
    if ns:
        _cuda.kernel(make_table_rows)[blocks(ns), THREADS](ns, off, pos, vel, dpos, dvel)


def fsi_ext(ns, off, fsi_acc, inv_mass_ratio, ext):
    """``CPUState.fsi_forces`` (coupled): ``ext = fsi_acc[off:off + ns, :3] * inv_mass_ratio``."""
    FT = _ft(ext)
    _cuda.kernel(make_fsi_ext, FT)[blocks(ns), THREADS](ns, off, fsi_acc, inv_mass_ratio, ext)


def verlet_ext(ns, ext, ext_prev, impulse):
    """``CPUState.bodies_advance`` (Verlet): ``ext = 2 ext - ext_prev`` if ``impulse`` (not the
    scheme's Euler step), then ``ext_prev = ext``."""
    FT = _ft(ext)
    _cuda.kernel(make_verlet_ext, bool(impulse), FT)[blocks(ns), THREADS](ns, ext, ext_prev)


def vbar(ns, off, pos, pos_n, dt, out):
    """``CPUState.bodies_advance`` (Verlet): ``out[off:off + ns] = (pos - pos_n)[:ns] * (1/dt)``."""
    FT = _ft(out)
    _cuda.kernel(make_vbar, FT)[blocks(ns), THREADS](ns, off, pos, pos_n, _scalar(FT)(1.0 / dt), out)


def predict_body(DIM2, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, plane_stress, K, ext, F, B, sed,
                 acc, hgerr, half, scratch=None):
    """``predict_body``: compute, ``x += v half`` then ``v += a half`` (no save), the clamp rows
    drift, and returns :func:`check` with no speed limit."""
    compute(DIM2, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, plane_stress, K, ext, F, B, sed, acc,
            hgerr)
    predict(ns, pos, vel, acc, half)
    drift(ns, pos.shape[0], pos, vel, half)
    return check(ns, pos, vel, F, DIM2, 1e300, scratch)


def advance(INTEG, t, t_stop, max_steps, dt_pre, cfl, h, cs, dtmin, dtfixed, vlim2,
            DIM2, ns, pos, vel, pos_pre, vel_pre, nstart, nidx, g, gr, w0, Xij, xlen2, V0,
            plane_stress, K, ext, F, B, sed, acc, hgerr, stats, move_clamps=False, scratch=None):
    """``advance_body`` on the device: steps one body until ``t >= t_stop`` or ``max_steps`` steps.

    Same arguments (device arrays for the particle fields, ``stats`` a host array [smallest dt,
    largest dt, dtmin clamps] updated in place) and returns ``(t, steps, dt_pre, status, bad)``.
    ``INTEG`` 1 (Verlet: semi-implicit Euler) or 2 (symplectic). The time and dt logic runs on the
    host (the CPU's ``_dt_body``); per step the host reads back only the reductions: for the
    symplectic scheme the two pairs of maxima and the check after the step (two small copies); for
    Verlet the check, and the maxima before the update only when ``dtfixed <= 0``. ``scratch``: a
    :class:`Scratch` of the body to reuse (a coupled scene calls this every fluid step).
    """
    from ..solver.structure import _dt_body

    nb = pos.shape[0]
    sc = _scratch(ns, vel, scratch)
    eps = 1e-12 * max(abs(t_stop), 1.0)
    nsteps = 0
    status = 0
    bad = 0
    args = (nstart, nidx, g, gr, w0, Xij, xlen2, V0, plane_stress, K, ext, F, B, sed, acc, hgerr)

    def comp():
        compute(DIM2, ns, pos, vel, *args)

    while nsteps < max_steps and t < t_stop - eps:
        if INTEG == 2:
            dt = dtfixed if dtfixed > 0 else dt_pre
            if dt < dtmin:
                dt = dtmin
                stats[2] += 1
            comp()
            maxima_launch(ns, acc, vel, sc, 0)
            half = dt * 0.5
            predict(ns, pos, vel, acc, half, pos_pre, vel_pre)
            if move_clamps:
                drift(ns, nb, pos, vel, half)
            comp()
            maxima_launch(ns, acc, vel, sc, 1)
            correct(ns, pos, vel, acc, pos_pre, vel_pre, dt)
            if move_clamps:
                drift(ns, nb, pos, vel, half)
            check_launch(ns, pos, vel, F, vlim2, sc)
            (ap, vp), (ac, vc) = read_maxima(sc, None)
            dtp = _dt_body(cfl, h, cs, ap, vp)
            dtc = _dt_body(cfl, h, cs, ac, vc)
            dt_pre = dtp if dtp < dtc else dtc
        else:
            comp()
            if dtfixed > 0:
                dt = dtfixed
            else:
                maxima_launch(ns, acc, vel, sc, 0)
                am, vm = read_maxima(sc, 0)
                dt = _dt_body(cfl, h, cs, am, vm)
            if dt < dtmin:
                dt = dtmin
                stats[2] += 1
            euler(ns, pos, vel, acc, dt)
            if move_clamps:
                drift(ns, nb, pos, vel, dt)
            check_launch(ns, pos, vel, F, vlim2, sc)
        t += dt
        nsteps += 1
        if dt < stats[0]:
            stats[0] = dt
        if dt > stats[1]:
            stats[1] = dt
        status, bad = read_check(sc)
        if status != 0:
            break
    return t, nsteps, dt_pre, status, bad


# -- PTX cases ------------------------------------------------------------------------------
#: (name, compute type, position type) of the three precisions
PRECISIONS = (("f64", numba.float64, numba.float64), ("f32", numba.float32, numba.float32),
              ("mixed", numba.float32, numba.float64))


def ptx_cases():
    """``(name, pyfunc, argtypes)`` of every kernel: each flag value at least once, each precision
    (kernels without a position array: float64 and float32, mixed being float32 there)."""
    from numba import types

    i64 = types.int64
    u64v = types.Array(types.uint64, 1, "C")
    i64v = types.Array(types.int64, 1, "C")

    def a1(t):
        return types.Array(t, 1, "C")

    def a2(t):
        return types.Array(t, 2, "C")

    out = []
    for n, (pname, FT, PT) in enumerate(PRECISIONS):
        P, V, V1 = a2(PT), a2(FT), a1(FT)
        K = types.UniTuple(FT, 9)
        for DIM in (2, 3):
            ps = bool((n + DIM) % 2)          # each flag value with each dimension and precision spread
            hg = not ps
            out.append((f"deform_{DIM}d_ps{int(ps)}_{pname}", make_deform(DIM, ps, FT),
                        (P, u64v, u64v, V, V1, FT, FT, V, V, V1)))
            out.append((f"forces_{DIM}d_hg{int(hg)}_{pname}", make_forces(DIM, hg, FT),
                        (i64, P, V, u64v, u64v, V, V, V1, V, V1, V1, V, V, K, V, V, V1)))
        save = n != 1
        out.append((f"predict_save{int(save)}_{pname}", make_predict(save, FT), (i64, P, V, V, P, V, FT)))
        out.append((f"correct_{pname}", make_correct(FT), (i64, P, V, V, P, V, FT)))
        out.append((f"euler_{pname}", make_euler(FT), (i64, P, V, V, FT)))
        out.append((f"drift_{pname}", make_drift(FT), (i64, i64, P, V, FT)))
        out.append((f"check_{pname}", make_check(FT), (i64, P, V, V, FT, i64v)))
        out.append((f"table_rows_{pname}", make_table_rows(), (i64, i64, P, V, P, V)))
        out.append((f"drive_rows_{pname}", make_drive_rows(), (i64v, P, V, P, V)))
        out.append((f"vbar_{pname}", make_vbar(FT), (i64, i64, P, P, FT, V)))
        if pname != "mixed":
            out.append((f"maxima_{pname}", make_maxima(FT), (i64, V, V, V)))
            out.append((f"max_finish_{pname}", make_max_finish(FT), (i64, V, V, i64)))
            out.append((f"fsi_ext_{pname}", make_fsi_ext(FT), (i64, i64, V, V, V)))
            out.append((f"verlet_ext_imp{int(n == 0)}_{pname}", make_verlet_ext(n == 0, FT), (i64, V, V)))
    out.append(("min_finish", make_min_finish(), (i64, i64v, i64v)))
    return out
