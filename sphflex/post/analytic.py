"""Closed-form reference solutions used by the validation tests and benchmarks."""
from __future__ import annotations


def plate_rigidity(E, nu, T, model="plane_strain"):
    """Bending rigidity per unit width: ``E T^3 / (12 (1 - nu^2))`` (plane strain, cylindrical
    bending) or ``E T^3 / 12`` (plane stress)."""
    if model == "plane_stress":
        return E * T ** 3 / 12.0
    return E * T ** 3 / (12.0 * (1.0 - nu * nu))


def hydrostatic_plate_deflection(E, nu, T, L, H, rhof=1000.0, rhos=2700.0, g=9.81, plate_weight=True,
                                 model="plane_strain", shear=False):
    """Mid-span deflection (negative: downwards) of a clamped-clamped plate of span ``L`` and
    thickness ``T`` under a water column ``H`` (and its own weight): Euler-Bernoulli
    ``-q L^4 / (384 D)``, ``q = g (rhof H + rhos T)``. With ``shear`` the Timoshenko term
    ``-q L^2 / (8 kappa G T)``, ``kappa = 5/6``, is added (``../shared/REFERENCE_DATA.md`` section 4.2)."""
    q = g * (rhof * H + (rhos * T if plate_weight else 0.0))
    w = -q * L ** 4 / (384.0 * plate_rigidity(E, nu, T, model))
    if shear:
        G = E / (2.0 * (1.0 + nu))
        w -= q * L * L / (8.0 * (5.0 / 6.0) * G * T)
    return w


def whole_period_mean(t, y, t_start=0.0):
    """Mean of ``y`` over the whole oscillation periods after ``t_start`` (between the first and
    the last upward crossing of the mean); the plain mean if fewer than one period is seen.
    Returns (mean, periods)."""
    import numpy as np

    from .periodic import upward_crossings

    t = np.asarray(t, float)
    y = np.asarray(y, float)
    s = t >= t_start
    t, y = t[s], y[s]
    m = y.mean()
    for _ in range(3):     # the crossing level converges to the whole-period mean
        c = upward_crossings(t, y, m)
        if len(c) < 2:
            return float(m), 0
        w = (t >= c[0]) & (t < c[-1])
        m = np.trapezoid(y[w], t[w]) / (t[w][-1] - t[w][0])
    return float(m), len(c) - 1


def cowper_kappa(nu, section="rectangle"):
    """Timoshenko shear coefficient of Cowper (J. Appl. Mech. 1966): ``10 (1 + nu) / (12 + 11 nu)``
    for a rectangle, ``6 (1 + nu) / (7 + 6 nu)`` for a circle."""
    if section == "circle":
        return 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)
    return 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)


def cantilever_tip_deflection(E, nu, L, b, t, rho, g, shear=True):
    """Tip deflection (positive along the load) of a cantilever of rectangular section ``b x t``
    (t along the load) under its own weight ``q = rho g b t`` per length: Euler-Bernoulli
    ``q L^4 / (8 E I)`` plus, with ``shear``, Timoshenko's ``q L^2 / (2 kappa G A)`` (Cowper's kappa).
    A 3-D beam with free side faces: the modulus is E (a plane-strain strip would have
    ``E / (1 - nu^2)``)."""
    A, I = b * t, b * t ** 3 / 12.0
    q = rho * g * A
    w = q * L ** 4 / (8.0 * E * I)
    if shear:
        G = E / (2.0 * (1.0 + nu))
        w += q * L * L / (2.0 * cowper_kappa(nu) * G * A)
    return w


def timoshenko_cantilever_frequencies(E, nu, L, b, t, rho, modes=3, elements=400):
    """Bending frequencies [Hz] of a cantilever of rectangular section ``b x t`` (bending across t).

    Timoshenko beam (shear with Cowper's kappa, rotary inertia) by finite elements: ``elements``
    two-node elements with linear interpolation of deflection and rotation, one-point integration
    of the shear energy (no locking), consistent mass; converged to better than 1e-5 at the
    default 400 elements. Euler-Bernoulli's values are ``(beta_n L)^2 / (2 pi L^2)
    sqrt(E I / (rho A))``, ``beta_1 L = 1.8751``: 0.8 % above these at L/t = 10, nu = 0.3."""
    import numpy as np

    A, I = b * t, b * t ** 3 / 12.0
    G = E / (2.0 * (1.0 + nu))
    kga = cowper_kappa(nu) * G * A
    n = elements
    le = L / n
    ndof = 2 * (n + 1)                     # (w, theta) at each node
    K = np.zeros((ndof, ndof))
    M = np.zeros((ndof, ndof))
    kb = E * I / le * np.array([[0, 0, 0, 0], [0, 1, 0, -1], [0, 0, 0, 0], [0, -1, 0, 1]], float)
    bs = np.array([-1.0 / le, -0.5, 1.0 / le, -0.5])          # gamma = w' - theta at the midpoint
    ks = kga * le * np.outer(bs, bs)
    m2 = le / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    for e in range(n):
        d = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3]
        K[np.ix_(d, d)] += kb + ks
        w, r = [2 * e, 2 * e + 2], [2 * e + 1, 2 * e + 3]
        M[np.ix_(w, w)] += rho * A * m2
        M[np.ix_(r, r)] += rho * I * m2
    free = np.arange(2, ndof)              # node 0 clamped
    Kf, Mf = K[np.ix_(free, free)], M[np.ix_(free, free)]
    Lc = np.linalg.cholesky(Mf)
    Li = np.linalg.inv(Lc)
    w2 = np.linalg.eigvalsh(Li @ Kf @ Li.T)
    return np.sqrt(np.sort(w2)[:modes]) / (2.0 * np.pi)
