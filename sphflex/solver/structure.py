"""Flexible structures: Total-Lagrangian SPH bodies (O'Connor & Rogers 2021; Ganzenmueller 2015).

A body is the particles of a ``<flexstrucbody>`` block plus the *clamp* particles: boundary
particles of its ``mkclamp`` blocks within the kernel support of the structure. In the reference
configuration (t = 0) the neighbour pairs of every body particle are found once, with the kernel
gradients and the correction matrices ``L0``; each step then computes

* ``F_i = sum_j V_j (x_j - x_i) (x) L_i grad W0_ij`` (``F_yy = 1`` in 2-D),
* ``E = (F^T F - I)/2``, ``S = lambda tr(E) I + 2 mu E`` (plane strain / plane stress / SVK 3-D),
  ``P = F S``,
* ``dv_i/dt = 1/rho_i sum_j V_j (P_i L_i + P_j L_j) grad W0_ij + f_HG/m_i + g (+ fluid forces)``,
* the hourglass force ``f_HG`` of Ganzenmueller (2015) scaled by ``hgfactor``.

Clamp particles belong to the body (their F and P enter the sums) but follow their own block and
are never integrated. Choices where DualSPHysics' description is silent are in
``docs/structures.md``.
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from ..cases.model import TYPE_STRUCTURE
from ..errors import CaseError, Where
from ._numba import njit
from .physics import cpu as phys
from .physics.kernels import WENDLAND, kernel_constants
from .physics.tlsph import lame


#: pairs per block in the reference-configuration set-up (bounds its temporaries)
_PAIR_BLOCK = 1 << 16


def second_order_weights(ii, Xij, w, L, gradw, n, dim, dp, vol=None, max_cond=1e10):
    """Gradient weights exact for quadratic fields: moving least squares with a quadratic Taylor
    basis, weighted with the kernel.

    For particle i and its neighbours j (pairs ``ii``, ``Xij = X_j - X_i``, kernel ``w``), the
    gradient of a field f is ``sum_j V_j (f_j - f_i) g_ij`` with
    ``g_ij = W_ij [M_i^-1 q(X_ij)]_grad / dp``, ``q`` the basis (linear and quadratic monomials of
    ``X_ij / dp``) and ``M_i = sum_j V_j W_ij q q^T`` (``vol``: V_j of each pair, default ``dp^dim``). A first-order corrected gradient
    (``L_i grad W_ij``, exact for linear fields only) makes the strain of a bent plate ~30 % too
    small on its surface layers, and the plate too soft (docs/structures.md); these weights make
    it exact. Particles whose neighbourhood cannot carry a quadratic fit (``cond(M) > max_cond``,
    e.g. a plate two particles thick) keep the first-order weights; returns (g, first_order mask).
    """
    s = Xij / dp
    if dim == 2:
        x, z = s[:, 0], s[:, 2]
        q = np.stack([x, z, x * x, x * z, z * z], axis=1)
        grad_rows, comps = (0, 1), (0, 2)
    else:
        x, y, z = s[:, 0], s[:, 1], s[:, 2]
        q = np.stack([x, y, z, x * x, y * y, z * z, x * y, x * z, y * z], axis=1)
        grad_rows, comps = (0, 1, 2), (0, 1, 2)
    m = q.shape[1]
    M = np.zeros((n, m, m))
    if vol is None:
        vol = dp ** dim
    vw = np.broadcast_to(vol * w, w.shape)
    # in blocks of pairs: a (pairs, m, m) temporary would be 648 B per pair in 3-D (900 MiB for
    # the 2.5 M-particle FSI dam break's plate); the sums are the same, in the same order
    for a in range(0, len(ii), _PAIR_BLOCK):
        k = slice(a, a + _PAIR_BLOCK)
        np.add.at(M, ii[k], vw[k][:, None, None] * q[k][:, :, None] * q[k][:, None, :])
    count = np.bincount(ii, minlength=n)
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(M)
    ok = (count > m) & np.isfinite(cond) & (cond < max_cond)
    Mi = np.zeros_like(M)
    Mi[ok] = np.linalg.inv(M[ok])
    rows = Mi[:, :len(grad_rows), :]                  # the gradient rows of M_i^-1
    g = np.zeros((len(ii), 3))
    for a in range(0, len(ii), _PAIR_BLOCK):
        k = slice(a, a + _PAIR_BLOCK)
        coef = np.einsum("kab,kb->ka", rows[ii[k]], q[k])        # (M_i^-1 q_j) for the gradient rows
        for r, c in zip(range(len(grad_rows)), comps):
            g[k, c] = w[k] * coef[:, r] / dp
    first = ~ok
    if first.any():
        sel = first[ii]
        g[sel] = np.einsum("kab,kb->ka", L[ii[sel]], gradw[sel])
    return g, first


class Body:
    """Host-side description and state of one flexible body."""

    def __init__(self, case, flex, dtype=np.float64):
        from scipy.spatial import cKDTree

        ps = case.particles
        c = case.constants
        first = case.mkconfig["mkboundfirst"]
        self.flex = flex
        self.mk = flex.mkbound + first
        self.clamp_mk = tuple(m + first for m in flex.mkclamp)
        self.dim = c.dim
        dt = np.dtype(dtype)
        self.dtype = dt
        self.bodyshape = getattr(flex, "bodyshape", "particles")
        if self.bodyshape == "drawn":
            sidx, (conv, conv_mk), weights = drawn_layout(case, flex)
        else:
            sidx = np.nonzero((ps.mk == self.mk) & (ps.type == TYPE_STRUCTURE))[0]
            conv, conv_mk, weights = np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int32), np.ones(len(sidx))
        #: particles of the body's block that belong to a clamp (drawn inside it), and that clamp's mk
        self.to_clamp, self.to_clamp_mk = conv, conv_mk
        if not len(sidx):
            raise CaseError(f"the flexible structure mk {self.mk} has no particle outside its clamps "
                            f"(mkclamp {list(flex.mkclamp)})", Where(file=case.source, line=flex.line,
                                                                     element="flexstrucbody"))
        cand = np.concatenate([np.nonzero(np.isin(ps.mk, self.clamp_mk))[0], conv])
        h = c.h
        support = 2.0 * h
        if len(cand):
            tree = cKDTree(ps.pos[sidx])
            d, _ = tree.query(ps.pos[cand], k=1, distance_upper_bound=support * (1 + 1e-12))
            cidx = cand[d < support]
        else:
            cidx = cand
        self.idx = np.concatenate([sidx, cidx]).astype(np.int64)     # case particle indices: structure, clamps
        self.ns = len(sidx)
        self.nb = len(self.idx)
        X = ps.pos[self.idx].astype(np.float64)
        vol0 = c.dp ** c.dim
        self.V0 = np.full(self.nb, vol0)
        self.V0[:self.ns] *= weights
        self.rho_s = float(flex.density)
        #: mass of each structure particle
        self.mass = self.rho_s * self.V0[:self.ns].copy()
        lam, mu = lame(flex.youngmod, flex.poissratio, flex.constitmodel)
        self.lam, self.mu = lam, mu
        self.young = float(flex.youngmod)
        self.alpha = float(flex.hgfactor)
        self.plane_stress = flex.constitmodel == 2
        #: p-wave speed of the material: enters the time step
        self.cs = math.sqrt((lam + 2.0 * mu) / self.rho_s)
        # reference neighbour pairs (both directions), sorted by i then j
        kind = case.parameters["Kernel"]
        kc = kernel_constants(kind, c.dim, h, c.dp)
        tree = cKDTree(X)
        pairs = tree.query_pairs(support * (1 - 1e-12), output_type="ndarray")
        ii = np.concatenate([pairs[:, 0], pairs[:, 1]])
        jj = np.concatenate([pairs[:, 1], pairs[:, 0]])
        o = np.lexsort((jj, ii))
        ii, jj = ii[o], jj[o]
        dX = X[ii] - X[jj]                                # X_i - X_j
        r = np.linalg.norm(dX, axis=1)
        q = r / h
        if kind == WENDLAND:
            t = np.maximum(1 - q / 2, 0)
            fac = kc["bfac"] * t ** 3
            w0 = kc["alpha"] * t ** 4 * (2 * q + 1)
        else:
            fac = np.where(q <= 1, kc["bfac"] * (2.25 * q - 3), -0.75 * kc["bfac"] * np.maximum(2 - q, 0) ** 2 / q)
            w0 = kc["alpha"] * np.where(q <= 1, 1 - 1.5 * q * q + 0.75 * q ** 3, 0.25 * np.maximum(2 - q, 0) ** 3)
        gradw = fac[:, None] * dX                         # grad_i W(X_i - X_j)
        # correction matrices: A_i = sum_j V_j X_ji (x) grad W0_ij, L_i = A_i^-T
        A = np.zeros((self.nb, 3, 3))
        np.add.at(A, ii, self.V0[jj][:, None, None] * (-dX)[:, :, None] * gradw[:, None, :])
        L = np.zeros_like(A)
        axes = [0, 2] if c.dim == 2 else [0, 1, 2]
        sub = A[:, axes][:, :, axes]
        # a particle whose reference neighbours do not span the space (a body one particle thin
        # for this dp and kernel) has no correction matrix: refuse the case, naming the particle
        sv = np.linalg.svd(sub, compute_uv=False)
        bad = np.nonzero(~(sv[:, -1] > 1e-10 * np.maximum(sv[:, 0], 1e-300)))[0]
        if len(bad):
            k = int(bad[0])
            raise CaseError(
                f"the flexible structure mk {self.mk} is too thin for dp = {c.dp:g}: {len(bad)} of its particles "
                f"(the first at {tuple(round(float(v), 6) for v in X[k])}) have reference neighbours that do "
                f"not span {c.dim}-D space, so the kernel-gradient correction has no inverse; use a smaller dp "
                "(at least two particles through the thickness)",
                Where(file=case.source, line=flex.line, element="flexstrucbody"))
        for k in range(self.nb):
            if c.dim == 2:
                inv = np.linalg.inv(sub[k]).T
                L[k][np.ix_([0, 2], [0, 2])] = inv
                L[k][1, 1] = 1.0
            else:
                L[k] = np.linalg.inv(sub[k]).T
        # unsigned: numba then skips its negative-index handling in the pair loops
        self.nstart = np.searchsorted(ii, np.arange(self.nb + 1)).astype(np.uint64)
        self.nidx = jj.astype(np.uint64)
        self.L = L.reshape(self.nb, 9)                    # first-order correction matrix of each particle
        self.gradient = int(getattr(flex, "gradient", 1))
        if self.gradient == 2:
            g, self.first_order = second_order_weights(ii, -dX, w0, L, gradw, self.nb, c.dim, c.dp, self.V0[jj])
        else:
            g = np.einsum("kab,kb->ka", L[ii], gradw)     # L_i grad W0_ij
            self.first_order = np.ones(self.nb, dtype=bool)
        # per pair: the gradient weight g_ij (F_i = sum_j V_j (x_j - x_i) (x) g_ij) and the
        # reverse pair's -g_ji, which the momentum sum needs
        # the pairs are sorted by (i, j): the reverse pair (j, i) is found by bisection on i nb + j
        key = ii.astype(np.int64) * self.nb + jj
        rev = np.searchsorted(key, jj.astype(np.int64) * self.nb + ii)
        self.g = g
        self.gr = -g[rev]
        self.w0 = w0
        self.Xij = -dX                                    # X_j - X_i
        self.xlen2 = r * r
        self.npairs = len(ii)
        self.X0 = X
        self.cond = float(np.max(np.abs(L)))              # large: a badly supported particle
        # state (working precision)
        self.pos = X.astype(dt)
        self.vel = ps.vel[self.idx].astype(dt)
        self.acc = np.zeros((self.ns, 3), dtype=dt)
        self.ext = np.zeros((self.ns, 3), dtype=dt)      # external (fluid) forces per unit mass
        self.F = np.zeros((self.nb, 9), dtype=dt)
        self.B = np.zeros((self.nb, 9), dtype=dt)         # P, the first Piola-Kirchhoff stress
        self.sed = np.zeros(self.nb, dtype=dt)           # strain energy density
        self.hgerr = np.zeros(self.ns, dtype=dt)
        self.damping = float(getattr(flex, "damping", 0.0) or 0.0)
        #: massbound / m_i per structure particle: turns the fluid's force per unit boundary mass
        #: into the acceleration of the structure particle
        self.inv_mass_ratio = (c.massbound / self.mass).astype(dt)[:, None]
        for name in ("g", "gr", "L", "w0", "Xij", "xlen2", "V0"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=dt))

    # -- physics -----------------------------------------------------------------------------
    def consts(self, gravity):
        t = self.dtype.type
        return (t(self.lam), t(self.mu), t(self.young), t(self.alpha), t(1.0 / self.rho_s), t(self.damping),
                t(gravity[0]), t(gravity[1]), t(gravity[2]))

    def compute(self, gravity):
        """Deformation, stresses and accelerations of the structure particles."""
        compute_body(self.dim, self.ns, self.pos, self.vel, self.nstart, self.nidx, self.g, self.gr, self.w0,
                     self.Xij, self.xlen2, self.V0, self.plane_stress, self.consts(gravity), self.ext,
                     self.F, self.B, self.sed, self.acc, self.hgerr)

    def energies(self, gravity):
        """Kinetic, strain and potential (gravity) energy of the structure particles [J, J/m in 2-D]."""
        n = self.ns
        v = self.vel[:n].astype(np.float64)
        ke = 0.5 * float(np.sum(self.mass[:, None] * v * v))
        se = float(np.sum(self.sed[:n].astype(np.float64) * self.V0[:n]))
        pe = -float(np.sum(self.mass * (self.pos[:n].astype(np.float64) @ np.asarray(gravity))))
        return ke, se, pe

    def fields(self):
        """Per structure particle: displacement, det F, von Mises stress, hourglass error."""
        n = self.ns
        F = self.F[:n].astype(np.float64).reshape(n, 3, 3)
        J = np.linalg.det(F)
        P = self.B[:n].astype(np.float64).reshape(n, 3, 3)
        sig = np.einsum("kab,kcb->kac", P, F) / J[:, None, None]     # Cauchy: P F^T / J
        vm = np.sqrt(0.5 * ((sig[:, 0, 0] - sig[:, 1, 1]) ** 2 + (sig[:, 1, 1] - sig[:, 2, 2]) ** 2
                            + (sig[:, 2, 2] - sig[:, 0, 0]) ** 2)
                     + 3 * (sig[:, 0, 1] ** 2 + sig[:, 1, 2] ** 2 + sig[:, 0, 2] ** 2))
        return {"disp": self.pos[:n].astype(np.float64) - self.X0[:n], "detF": J, "vonmises": vm,
                "hgerror": self.hgerr.astype(np.float64)}


def _deform_impl(pos, nstart, nidx, g, V0, lam, mu, plane_stress, F, B, sed):
    """F, the first Piola-Kirchhoff stress P (into ``B``) and the strain energy density of every
    body particle: ``F_i = sum_j V_j (x_j - x_i) (x) g_ij`` with the reference gradient weights
    ``g_ij`` (:class:`Body`). In 2-D only the x-z components exist (``F_yy = 1``).
    """
    zero = lam - lam
    one = mu / mu
    for i in prange(pos.shape[0]):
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
                dx = (pos[j, 0] - xi) * v
                dz = (pos[j, 2] - zi) * v
                f00 += dx * g[k, 0]
                f02 += dx * g[k, 2]
                f20 += dz * g[k, 0]
                f22 += dz * g[k, 2]
        else:
            f11 = zero
            for k in range(nstart[i], nstart[i + 1]):
                j = nidx[k]
                v = V0[j]
                dx = (pos[j, 0] - xi) * v
                dy = (pos[j, 1] - yi) * v
                dz = (pos[j, 2] - zi) * v
                f00 += dx * g[k, 0]
                f01 += dx * g[k, 1]
                f02 += dx * g[k, 2]
                f10 += dy * g[k, 0]
                f11 += dy * g[k, 1]
                f12 += dy * g[k, 2]
                f20 += dz * g[k, 0]
                f21 += dz * g[k, 1]
                f22 += dz * g[k, 2]
        s = phys.svk_pk2(f00, f01, f02, f10, f11, f12, f20, f21, f22, lam, mu)
        s11 = s[3]
        if plane_stress:
            s11 = zero
        p = phys.pk1(f00, f01, f02, f10, f11, f12, f20, f21, f22, s[0], s[1], s[2], s11, s[4], s[5])
        F[i, 0] = f00
        F[i, 1] = f01
        F[i, 2] = f02
        F[i, 3] = f10
        F[i, 4] = f11
        F[i, 5] = f12
        F[i, 6] = f20
        F[i, 7] = f21
        F[i, 8] = f22
        for c in range(9):
            B[i, c] = p[c]
        sed[i] = phys.strain_energy_density(s[6], s[7], lam, mu)


def _forces_impl(ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, F, B, K, ext, acc, hgerr):
    """Acceleration of the structure particles (the first ``ns`` body particles).

    ``dv_i/dt = 1/rho sum_j V_j (P_i g_ij - P_j g_ji) + f_HG / m_i + g + ext - damping v`` (``B``
    holds P, ``gr_ij = -g_ji``): minus the derivative of the strain energy sum_i V_i psi(F_i);
    ``K`` = (lambda, mu, E, hgfactor, 1/rho_s, damping, gx, gy, gz); ``ext`` the external force
    per unit mass (the fluid's, in FSI). ``hgerr`` gets the RMS of ``|F_i X_ij - x_ij| / |X_ij|``.
    """
    young = K[2]
    alpha = K[3]
    inv_rho = K[4]
    zero = young - young
    for i in prange(ns):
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
            x0 = pos[j, 0] - xi
            x1 = pos[j, 1] - yi
            x2 = pos[j, 2] - zi
            if DIM == 2:
                ax += (b00 * w0x + b02 * w0z + B[j, 0] * r0x + B[j, 2] * r0z) * v
                az += (b20 * w0x + b22 * w0z + B[j, 6] * r0x + B[j, 8] * r0z) * v
                p0 = F[i, 0] * X0 + F[i, 2] * X2
                p1 = X1
                p2 = F[i, 6] * X0 + F[i, 8] * X2
            else:
                ax += (b00 * w0x + b01 * w0y + b02 * w0z + B[j, 0] * r0x + B[j, 1] * r0y + B[j, 2] * r0z) * v
                ay += (b10 * w0x + b11 * w0y + b12 * w0z + B[j, 3] * r0x + B[j, 4] * r0y + B[j, 5] * r0z) * v
                az += (b20 * w0x + b21 * w0y + b22 * w0z + B[j, 6] * r0x + B[j, 7] * r0y + B[j, 8] * r0z) * v
                p0 = F[i, 0] * X0 + F[i, 1] * X1 + F[i, 2] * X2
                p1 = F[i, 3] * X0 + F[i, 4] * X1 + F[i, 5] * X2
                p2 = F[i, 6] * X0 + F[i, 7] * X1 + F[i, 8] * X2
            # hourglass: the error of the linear prediction of x_ij
            e0 = p0 - x0
            e1 = p1 - x1
            e2 = p2 - x2
            err += (e0 * e0 + e1 * e1 + e2 * e2) / xlen2[k]
            if alpha > zero:
                if DIM == 2:
                    q0 = p0 + F[j, 0] * X0 + F[j, 2] * X2
                    q1 = p1 + X1
                    q2 = p2 + F[j, 6] * X0 + F[j, 8] * X2
                else:
                    q0 = p0 + F[j, 0] * X0 + F[j, 1] * X1 + F[j, 2] * X2
                    q1 = p1 + F[j, 3] * X0 + F[j, 4] * X1 + F[j, 5] * X2
                    q2 = p2 + F[j, 6] * X0 + F[j, 7] * X1 + F[j, 8] * X2
                cf = phys.hourglass_factor(V0[i], v, w0[k], xlen2[k], young, alpha, q0, q1, q2, x0, x1, x2)
                hx += cf * x0
                hy += cf * x1
                hz += cf * x2
        nn = nstart[i + 1] - nstart[i]
        hgerr[i] = math.sqrt(err / (young - young + nn)) if nn > 0 else zero
        im = inv_rho / V0[i]            # 1 / m_i
        acc[i, 0] = ax * inv_rho + hx * im + K[6] + ext[i, 0] - K[5] * vel[i, 0]
        acc[i, 1] = ay * inv_rho + hy * im + K[7] + ext[i, 1] - K[5] * vel[i, 1]
        acc[i, 2] = az * inv_rho + hz * im + K[8] + ext[i, 2] - K[5] * vel[i, 2]


#: the dimension, a compile-time constant of each variant below (2-D bodies skip every y term)
DIM = 3


def _variant(fn, name, dim):
    """A copy of ``fn`` named ``name`` whose global ``DIM`` is ``dim``: numba freezes globals as
    constants, so each copy compiles without the other dimension's code, and has its own cache."""
    import types

    out = types.FunctionType(fn.__code__, dict(fn.__globals__, DIM=dim), name, fn.__defaults__, fn.__closure__)
    out.__qualname__ = name
    out.__doc__ = fn.__doc__
    return out


# for each dimension: parallel kernels for large bodies, serial ones (no thread start-up) for small
_K = {}
for _d in (2, 3):
    _K[(_d, True)] = (njit(parallel=True)(_variant(_deform_impl, f"deform{_d}d_par", _d)),
                      njit(parallel=True)(_variant(_forces_impl, f"forces{_d}d_par", _d)))
    _K[(_d, False)] = (njit()(_variant(_deform_impl, f"deform{_d}d_ser", _d)),
                       njit()(_variant(_forces_impl, f"forces{_d}d_ser", _d)))
deform2_par, forces2_par = _K[(2, True)]
deform2_ser, forces2_ser = _K[(2, False)]
deform3_par, forces3_par = _K[(3, True)]
deform3_ser, forces3_ser = _K[(3, False)]

#: bodies with fewer particles than this run the serial kernels
PARALLEL_FROM = 1500


@njit()
def compute_body(DIM2, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, plane_stress, K, ext, F, B, sed,
                 acc, hgerr):
    """Deformation, stresses and accelerations of one body (``DIM2``: 2 or 3)."""
    big = pos.shape[0] >= PARALLEL_FROM
    if DIM2 == 2:
        if big:
            deform2_par(pos, nstart, nidx, g, V0, K[0], K[1], plane_stress, F, B, sed)
            forces2_par(ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, F, B, K, ext, acc, hgerr)
        else:
            deform2_ser(pos, nstart, nidx, g, V0, K[0], K[1], plane_stress, F, B, sed)
            forces2_ser(ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, F, B, K, ext, acc, hgerr)
    else:
        if big:
            deform3_par(pos, nstart, nidx, g, V0, K[0], K[1], plane_stress, F, B, sed)
            forces3_par(ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, F, B, K, ext, acc, hgerr)
        else:
            deform3_ser(pos, nstart, nidx, g, V0, K[0], K[1], plane_stress, F, B, sed)
            forces3_ser(ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, F, B, K, ext, acc, hgerr)


@njit()
def body_maxima(ns, acc, vel):
    a2 = 0.0
    v2 = 0.0
    for i in range(ns):
        x = acc[i, 0] * acc[i, 0] + acc[i, 1] * acc[i, 1] + acc[i, 2] * acc[i, 2]
        y = vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2]
        if x > a2:
            a2 = x
        if y > v2:
            v2 = y
    return math.sqrt(a2), math.sqrt(v2)


@njit()
def body_ok(ns, pos, vel, F, DIM2, vlim2):
    """0 fine; 1 NaN/inf; 2 a particle faster than the limit; 3 an inverted particle (det F <= 0)."""
    for i in range(ns):
        for c in range(3):
            if not (math.isfinite(pos[i, c]) and math.isfinite(vel[i, c])):
                return 1, i
        if vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2] > vlim2:
            return 2, i
        det = (F[i, 0] * (F[i, 4] * F[i, 8] - F[i, 5] * F[i, 7]) - F[i, 1] * (F[i, 3] * F[i, 8] - F[i, 5] * F[i, 6])
               + F[i, 2] * (F[i, 3] * F[i, 7] - F[i, 4] * F[i, 6]))
        if not det > 0:
            return 3, i
    return 0, 0


@njit()
def _dt_body(cfl, h, cs, amax, vmax):
    """The structure's time step: ``CFL min(sqrt(h / |a|max), h / (c_s + |v|max))``."""
    dt2 = h / (cs + vmax)
    if amax > 0:
        dt1 = math.sqrt(h / amax)
        if dt1 < dt2:
            dt2 = dt1
    return cfl * dt2


@njit()
def _drift(ns, nb, pos, vel, dt):
    for i in range(ns, nb):
        for c in range(3):
            pos[i, c] += vel[i, c] * dt


@njit()
def dt_body(cfl, h, cs, ns, acc, vel):
    """Stable step of a body from its current accelerations and velocities."""
    am, vm = body_maxima(ns, acc, vel)
    return _dt_body(cfl, h, cs, am, vm)


@njit()
def predict_body(DIM2, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, plane_stress, K, ext, F, B, sed,
                 acc, hgerr, half):
    """Symplectic predictor of a coupled body: ``x += v dt/2``, ``v += a dt/2`` with the
    acceleration of the current state (one force evaluation); clamp rows drift with their
    velocity. Returns the status of :func:`body_ok`."""
    compute_body(DIM2, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, plane_stress, K, ext, F, B, sed,
                 acc, hgerr)
    for i in range(ns):
        for c in range(3):
            pos[i, c] += vel[i, c] * half
            vel[i, c] += acc[i, c] * half
    _drift(ns, pos.shape[0], pos, vel, half)
    return body_ok(ns, pos, vel, F, DIM2, 1e300)


@njit()
def advance_body(INTEG, t, t_stop, max_steps, dt_pre, cfl, h, cs, dtmin, dtfixed, vlim2,
                 DIM2, ns, pos, vel, pos_pre, vel_pre, nstart, nidx, g, gr, w0, Xij, xlen2, V0,
                 plane_stress, K, ext, F, B, sed, acc, hgerr, stats, move_clamps=False):
    """Advance a structure-only scene (one body) until ``t >= t_stop`` or ``max_steps`` steps.

    The whole step loop is compiled: a 700-particle beam needs ~80,000 steps per simulated
    second, which a Python loop would dominate. ``INTEG`` 1: the Verlet scheme, whose structure
    step is semi-implicit Euler (``v += a dt; x += v dt``, as DualSPHysics' FlexStruc), 2 Symplectic (as the
    fluid's). ``stats`` accumulates [smallest dt, largest dt,
    dt clamps]. Returns (t, steps, dt_pre, status, bad particle) with status from
    :func:`body_ok` (0 fine). With ``move_clamps`` the clamp rows (``ns:``) move with their
    velocity (a clamp on a moving block, inside one fluid step).
    """
    nb = pos.shape[0]
    eps = 1e-12 * max(abs(t_stop), 1.0)
    nsteps = 0
    status = 0
    bad = 0
    while nsteps < max_steps and t < t_stop - eps:
        if INTEG == 2:
            dt = dtfixed if dtfixed > 0 else dt_pre
            if dt < dtmin:
                dt = dtmin
                stats[2] += 1
            compute_body(DIM2, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, plane_stress, K, ext,
                         F, B, sed, acc, hgerr)
            am, vm = body_maxima(ns, acc, vel)
            dtp = _dt_body(cfl, h, cs, am, vm)
            half = dt * 0.5
            for i in range(ns):
                for c in range(3):
                    pos_pre[i, c] = pos[i, c]
                    vel_pre[i, c] = vel[i, c]
                    pos[i, c] += vel[i, c] * half
                    vel[i, c] += acc[i, c] * half
            if move_clamps:
                _drift(ns, nb, pos, vel, half)
            compute_body(DIM2, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, plane_stress, K, ext,
                         F, B, sed, acc, hgerr)
            am, vm = body_maxima(ns, acc, vel)
            dtc = _dt_body(cfl, h, cs, am, vm)
            for i in range(ns):
                for c in range(3):
                    vn = vel_pre[i, c] + acc[i, c] * dt
                    pos[i, c] = pos_pre[i, c] + (vel_pre[i, c] + vn) * half
                    vel[i, c] = vn
            if move_clamps:
                _drift(ns, nb, pos, vel, half)
            dt_pre = dtp if dtp < dtc else dtc
        else:
            compute_body(DIM2, ns, pos, vel, nstart, nidx, g, gr, w0, Xij, xlen2, V0, plane_stress, K, ext,
                         F, B, sed, acc, hgerr)
            am, vm = body_maxima(ns, acc, vel)
            dt = dtfixed if dtfixed > 0 else _dt_body(cfl, h, cs, am, vm)
            if dt < dtmin:
                dt = dtmin
                stats[2] += 1
            # the Verlet scheme's structure step is semi-implicit (symplectic) Euler, as in
            # DualSPHysics' FlexStruc: the fluid's leapfrog (v^{n+1} = v^{n-1} + 2 dt a^n with
            # x^{n+1} = x^n + dt v^n + dt^2/2 a^n) amplifies every undamped elastic mode a little
            # each step, which an elastic body, having no density diffusion or viscosity, does not survive
            for i in range(ns):
                for c in range(3):
                    vn = vel[i, c] + acc[i, c] * dt
                    vel[i, c] = vn
                    pos[i, c] += vn * dt
            if move_clamps:
                _drift(ns, nb, pos, vel, dt)
        t += dt
        nsteps += 1
        if dt < stats[0]:
            stats[0] = dt
        if dt > stats[1]:
            stats[1] = dt
        status, bad = body_ok(ns, pos, vel, F, DIM2, vlim2)
        if status != 0:
            break
    return t, nsteps, dt_pre, status, bad


# -- the drawn body ---------------------------------------------------------------------------
#: a weight below this (a face far inside its particle) falls back to the share of the cell
MIN_WEIGHT = 0.02


def _run_weights(m, g_lo, g_hi):
    """Volume weights (in dp) of a run of ``m`` particles at ``x = 0 .. m-1`` along one axis.

    ``g_lo`` / ``g_hi``: the gap from the end particle out to the drawn face (dp), or None where
    the body goes on (into a clamp) or the face is not known; those ends keep weight 1. With both
    faces known the outer two weights at each end are set so that the particles integrate
    ``1, x, x^2, x^3`` over ``[-g_lo, m - 1 + g_hi]`` exactly (so the section's area and second
    moment are exact: for a face on the end particle and many layers the weights tend to
    Gregory's 5/12, 13/12). With one face known, the other end going on with weight 1 (the body
    taken to end half a dp beyond that particle), the end pair makes the run exact for ``1, x``:
    ``w_1 = 9/8 - g^2/2``, ``w_0 + w_1 = 3/2 + g`` (3/8, 9/8 for a face on the end particle; 1, 1
    for a face half a dp beyond it).
    """
    w = np.ones(m)
    if g_lo is None and g_hi is None:
        return w
    x = np.arange(m, dtype=np.float64)
    if g_lo is not None and g_hi is not None:
        unknown = sorted({0, 1, m - 2, m - 1} & set(range(m)))
        a, b = -g_lo, m - 1 + g_hi
        known = np.setdiff1d(np.arange(m), unknown)
        p = np.arange(len(unknown))
        rhs = (b ** (p + 1) - a ** (p + 1)) / (p + 1) - (x[known][None, :] ** p[:, None]).sum(axis=1)
        A = x[unknown][None, :] ** p[:, None]
        try:
            w[unknown] = np.linalg.solve(A, rhs)
        except np.linalg.LinAlgError:
            w[:] = np.nan
    else:
        g = g_lo if g_lo is not None else g_hi
        e0, e1 = (0, 1) if g_lo is not None else (m - 1, m - 2)
        if m == 1:
            w[0] = 0.5 + g
        else:
            d1 = 0.125 - 0.5 * g * g
            w[e1] = 1.0 + d1
            w[e0] = 1.0 + (g - 0.5 - d1)
    if not np.all(np.isfinite(w) & (w >= MIN_WEIGHT)):
        # the share of each end particle's cell that lies inside the drawn face
        w = np.ones(m)
        if g_lo is not None:
            w[0] = 0.5 + g_lo
        if g_hi is not None:
            w[-1] = (0.5 + g_hi) if m > 1 else w[0] + g_hi - 0.5
        w = np.maximum(w, MIN_WEIGHT)
    return w


def drawn_layout(case, flex):
    """How a body is made of the drawn shapes (``<bodyshape value="drawn"/>``).

    Returns ``(structure, to_clamp, weights)``: the case indices of the particles the body
    integrates, those of its block drawn inside (or over) one of its clamps with that clamp's
    mk (they belong to the clamp: the body is supported where the clamp was drawn, whatever the
    drawing order), and the volume of each integrated particle in units of ``dp^dim``: per axis,
    the weights of :func:`_run_weights` along the line of body particles through it, the faces
    being those of the solid box that drew it (docs/structures.md, "The drawn body")."""
    ps = case.particles
    c = case.constants
    first = case.mkconfig["mkboundfirst"]
    mk = flex.mkbound + first
    clamp_mk = np.array([m + first for m in flex.mkclamp], dtype=np.int64)
    sidx = np.nonzero((ps.mk == mk) & (ps.type == TYPE_STRUCTURE))[0]
    info = ps.drawn
    under = np.full(len(sidx), -1, dtype=np.int64)
    gaps = np.full((len(sidx), 6), np.nan)
    if info is not None and len(info["idx"]):
        where = np.searchsorted(info["idx"], sidx)
        where = np.minimum(where, len(info["idx"]) - 1)
        hit = info["idx"][where] == sidx
        under[hit] = info["under"][where[hit]]
        gaps[hit] = info["gaps"][where[hit]]
    conv = np.isin(under, clamp_mk)
    to_clamp = (sidx[conv], under[conv].astype(np.int32))
    keep = sidx[~conv]
    gaps = gaps[~conv]
    weights = np.ones(len(keep))
    if not len(keep):
        return keep, to_clamp, weights
    # lattice indices of the body and of every clamp particle (the body goes on into its clamps)
    dp = c.dp
    pmin = np.asarray(case.definition.pointmin, dtype=np.float64)
    clamp_rows = np.concatenate([np.nonzero(np.isin(ps.mk, clamp_mk))[0], to_clamp[0]])

    def lattice(idx):
        r = (ps.pos[idx] - pmin) / dp
        k = np.rint(r)
        return k.astype(np.int64), np.all(np.abs(r - k) < 1e-6, axis=1)

    kb, onb = lattice(keep)
    kc, onc = lattice(clamp_rows)
    kc = kc[onc]
    allk = np.concatenate([kb, kc])
    lo = allk.min(axis=0) - 1
    span = allk.max(axis=0) - lo + 2

    def code(k):
        k = k - lo
        return k[:, 0] + span[0] * (k[:, 1] + span[1] * k[:, 2])

    clamp_codes = np.unique(code(kc)) if len(kc) else np.zeros(0, dtype=np.int64)

    def is_clamp(k):
        if not len(clamp_codes):
            return np.zeros(len(k), dtype=bool)
        cd = code(k)
        i = np.minimum(np.searchsorted(clamp_codes, cd), len(clamp_codes) - 1)
        return clamp_codes[i] == cd

    on = np.nonzero(onb)[0]
    axes = (0, 2) if c.dim == 2 else (0, 1, 2)
    for a in axes:
        o1, o2 = [x for x in range(3) if x != a]
        k = kb[on]
        order = np.lexsort((k[:, a], k[:, o2], k[:, o1]))
        ks = k[order]
        # runs: same line (o1, o2) and consecutive along a
        brk = np.ones(len(ks), dtype=bool)
        brk[1:] = (ks[1:, o1] != ks[:-1, o1]) | (ks[1:, o2] != ks[:-1, o2]) | (ks[1:, a] != ks[:-1, a] + 1)
        starts = np.nonzero(brk)[0]
        ends = np.append(starts[1:], len(ks))
        step = np.zeros(3, dtype=np.int64)
        step[a] = 1
        beyond_lo = is_clamp(ks[starts] - step)
        beyond_hi = is_clamp(ks[ends - 1] + step)
        for r_, (s, e) in enumerate(zip(starts, ends)):
            rows = on[order[s:e]]
            gl = None if beyond_lo[r_] else gaps[rows[0], 2 * a]
            gh = None if beyond_hi[r_] else gaps[rows[-1], 2 * a + 1]
            # a face inside the end particle's position (GenCase takes every point whose cell the
            # box touches, a face half way between two points the upper one) is moved out to the
            # particle: the body reaches at least the centres of the particles drawn
            gl = None if gl is None or not np.isfinite(gl) else max(float(gl), 0.0)
            gh = None if gh is None or not np.isfinite(gh) else max(float(gh), 0.0)
            if gl is not None or gh is not None:
                weights[rows] *= _run_weights(e - s, gl, gh)
    return keep, to_clamp, weights


def describe_layout(case, flex) -> str:
    """One line on how a body is made of its drawing (``sphflex check`` and the run's plan)."""
    grad = {1: "first-order gradient (as DualSPHysics)", 2: "second-order gradient"}[flex.gradient]
    if flex.bodyshape != "drawn":
        return f"{grad}; every particle a dp^{case.dim} cell"
    keep, (conv, conv_mk), w = drawn_layout(case, flex)
    out = f"{grad}; drawn body: {len(keep)} particles"
    if len(conv):
        mks = ", ".join(str(m) for m in np.unique(conv_mk))
        out += f", {len(conv)} more drawn inside clamp mk {mks} belong to it (supported where the clamp was drawn)"
    changed = np.abs(w - 1.0) > 1e-9
    if changed.any():
        out += (f"; {int(changed.sum())} particles next to drawn faces carry {w.min():.3g}-{w.max():.3g} "
                f"of a dp^{case.dim} cell (total {w.sum() * case.constants.dp ** case.dim:.6g} "
                f"m^{case.dim})")
    return out
