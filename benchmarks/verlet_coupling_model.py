"""Growth per step of the acoustic spring between a structure particle and the fluid under the
Verlet scheme, for the ways of stepping its two halves (docs/fsi.md, "Verlet").

A two-variable linear model: a density perturbation ``r`` (of the structure particle, or of the
fluid beside it) with ``dr/dt = -a u`` and the structure particle's velocity ``u`` with
``du/dt = b r``; ``theta = sqrt(a b) dt``. The velocity always gets its internal forces by
semi-implicit Euler; what differs is how the fluid force reaches it (``euler``: ``u += dt b r^n``;
``leapfrog``: ``u^{n+1} - u^{n-1} = 2 dt b r^n``) and how the density is stepped (``leapfrog``:
``r^{n+1} = r^{n-1} - 2 dt a u^n``; ``semi``: ``r^{n+1} = r^n - dt a u^{n+1}``, the fluid's own
density cannot do this, only the structure particle's). Every ``VerletSteps`` (40) steps is an
Euler step, as in the solver. Prints max |eigenvalue|^(1/40) - 1 of the 40-step map.

    python benchmarks/verlet_coupling_model.py
"""
import numpy as np


def growth(theta, density, impulse, verlet_steps=40):
    b = theta * theta          # a = 1, dt = 1
    m = np.eye(4)              # state: r^n, r^{n-1}, u^n, impulse^{n-1}
    for k in range(verlet_steps):
        euler = k == 0
        imp = np.array([b, 0, 0, 0.0]) if (impulse == "euler" or euler) else np.array([2 * b, 0, 0, -1.0])
        u_new = np.array([0, 0, 1.0, 0]) + imp
        u_now = np.array([0, 0, 1.0, 0])
        if density == "semi":
            r_new = np.array([1.0, 0, 0, 0]) - u_new
        elif euler:
            r_new = np.array([1.0, 0, 0, 0]) - u_now
        else:
            r_new = np.array([0, 1.0, 0, 0]) - 2 * u_now
        m = np.array([r_new, [1.0, 0, 0, 0], u_new, imp]) @ m
    return max(abs(np.linalg.eigvals(m))) ** (1.0 / verlet_steps) - 1.0


def main():
    combos = [("leapfrog", "euler", "DualSPHysics (structure density and fluid density)"),
              ("leapfrog", "leapfrog", "sphflex, the fluid's density beside the structure"),
              ("semi", "leapfrog", "sphflex, the structure particle's own density"),
              ("semi", "euler", "density fix alone")]
    thetas = (0.02, 0.05, 0.1, 0.2, 0.3)
    print("| density | fluid impulse | case | " + " | ".join(f"theta {t:g}" for t in thetas) + " |")
    print("|---|---|---|" + "---|" * len(thetas))
    for d, i, what in combos:
        print(f"| {d} | {i} | {what} | " + " | ".join(f"{growth(t, d, i):+.1e}" for t in thetas) + " |")


if __name__ == "__main__":
    main()
