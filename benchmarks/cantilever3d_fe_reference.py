"""Continuum reference for the 3-D cantilever (cases/cantilever3d.xml): linear elasticity by FE.

Beam theory leaves out what a fully clamped end face does in 3-D (it holds the section's Poisson
contraction and warping). This script solves the 3-D problem itself: the beam [0, L] x [-b/2, b/2]
x [0, t], the face x = 0 fixed (u = 0), its own weight as a body force, with triquadratic (Q2)
hexahedra refined until the tip deflection stops changing, and the first bending frequencies of
the same mesh (consistent mass). It prints them beside Euler-Bernoulli and Timoshenko
(sphflex.post.analytic) and writes the table into docs/accuracy.md (section "cantilever3d_fe").

It needs scikit-fem (pip install ".[bench]"); nothing in sphflex depends on it.

    python benchmarks/cantilever3d_fe_reference.py
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from sphflex.post.analytic import cantilever_tip_deflection, timoshenko_cantilever_frequencies  # noqa: E402

from _report import machine, replace_section  # noqa: E402

#: cases/cantilever3d.xml: E = 5e7 Pa, nu = 0.3, rho = 1000, g = 9.81, square section 0.02 m
BEAM = dict(E=5e7, nu=0.3, rho=1000.0, g=9.81, b=0.02, t=0.02)


def fe_cantilever(L, n, E, nu, rho, g, b, t, modes=2):
    """Tip deflection (at (L, 0, t/2), along -z, positive) and the lowest frequencies [Hz] with
    ``n`` Q2 elements through the thickness and width, ``n L / t`` along the beam."""
    from scipy.sparse.linalg import eigsh
    from skfem import (Basis, BilinearForm, ElementHex2, ElementVector, LinearForm, MeshHex, asm,
                       condense, solve)
    from skfem.helpers import dot
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    nx = int(round(n * L / t))
    mesh = MeshHex.init_tensor(np.linspace(0.0, L, nx + 1), np.linspace(-b / 2, b / 2, n + 1),
                               np.linspace(0.0, t, n + 1))
    e = ElementVector(ElementHex2())
    basis = Basis(mesh, e, intorder=4)
    lam, mu = lame_parameters(E, nu)
    K = asm(linear_elasticity(lam, mu), basis)

    @LinearForm
    def weight(v, w):
        return -rho * g * v.value[2]

    @BilinearForm
    def mass(u, v, w):
        return rho * dot(u, v)

    fixed = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all()
    u = solve(*condense(K, asm(weight, basis), D=fixed))
    tip = -float((basis.probes(np.array([[L], [0.0], [t / 2]])) @ u)[2])
    free = basis.complement_dofs(fixed)
    M = asm(mass, basis)
    vals = eigsh(K[free][:, free], k=2 * modes, M=M[free][:, free], sigma=0.0, return_eigenvectors=False)
    freqs = np.unique(np.round(np.sqrt(np.sort(vals)) / (2 * math.pi), 6))   # the square section: pairs
    return tip, freqs[:modes]


def reference(L, tol=3e-4):
    """Refine until the tip deflection changes by less than ``tol``; returns (tip, f1, n)."""
    prev = None
    for n in (2, 4, 6):
        tip, f = fe_cantilever(L, n, **BEAM)
        print(f"L = {L}: {n} Q2 elements across, tip {tip * 1e3:.5f} mm, f1 {f[0]:.4f} Hz", flush=True)
        if prev is not None and abs(tip / prev - 1) < tol:
            break
        prev = tip
    return tip, f[0], n


def main():
    c = BEAM
    lines = ["| L/t | Euler-Bernoulli tip [mm] | Timoshenko tip [mm] | 3-D elasticity, FE tip [mm] | "
             "f1 Euler-Bernoulli [Hz] | f1 Timoshenko [Hz] | f1 FE [Hz] |", "|---|---|---|---|---|---|---|"]
    for L in (0.2, 0.4):
        eb = cantilever_tip_deflection(c["E"], c["nu"], L, c["b"], c["t"], c["rho"], c["g"], shear=False)
        ti = cantilever_tip_deflection(c["E"], c["nu"], L, c["b"], c["t"], c["rho"], c["g"])
        I, A = c["b"] * c["t"] ** 3 / 12, c["b"] * c["t"]
        f_eb = 1.87510407 ** 2 / (2 * math.pi * L * L) * math.sqrt(c["E"] * I / (c["rho"] * A))
        f_ti = timoshenko_cantilever_frequencies(c["E"], c["nu"], L, c["b"], c["t"], c["rho"])[0]
        tip, f1, n = reference(L)
        lines.append(f"| {L / c['t']:.0f} | {eb * 1e3:.4f} | {ti * 1e3:.4f} | {tip * 1e3:.4f} ({n} Q2 across) | "
                     f"{f_eb:.3f} | {f_ti:.3f} | {f1:.3f} |")
    text = "\n".join(lines)
    print(text)
    replace_section("accuracy.md", "cantilever3d_fe", "## 3-D cantilever: the continuum answer\n\n" + text + "\n\n"
                    "`cases/cantilever3d.xml` (E = 5e7 Pa, nu = 0.3, square section 0.02 m, its own weight): tip "
                    "deflection at the centre of the free end face and the first bending frequency, 3-D linear "
                    "elasticity with the end face fixed (scikit-fem, triquadratic hexahedra, refined until the tip "
                    "changes by less than 0.03 %), beside the beam formulas (Timoshenko with Cowper's shear "
                    "coefficient). The fully fixed face makes the 3-D beam a little stiffer than Timoshenko's "
                    "(it holds the section's Poisson contraction). `python benchmarks/cantilever3d_fe_reference.py` "
                    "on " + machine() + ".")


if __name__ == "__main__":
    main()
