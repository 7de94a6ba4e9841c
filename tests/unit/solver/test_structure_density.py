"""The Verlet scheme's structure-particle density (semi-implicit, docs/fsi.md).

``bound_interaction`` writes, beside the fluid force on each structure particle, the coefficient
``G = sum_j m_j grad_i W_ij`` of the particle's own velocity in its continuity rate, so that the
rate at the velocity the structure moved at over the step is ``D + (vbar - v) . G`` without a
second pair loop. Checked here against a second interaction at the new velocity, and through the
whole step against the continuity equation.
"""
import numpy as np

from sphflex.runner import open_case
from sphflex.solver import interactions as ia
from sphflex.solver.simulation import Simulation

from ...fsi_cases import hydro_vars, hydrostatic_plate


def _coupled(tmp_path):
    xml = hydrostatic_plate(tmp_path / "h_Def.xml")
    case = open_case(xml, variables=hydro_vars(across=3))
    sim = Simulation(case, threads=1)
    assert sim.coupled and sim.backend.motion.nstruct > 0
    return sim


def test_density_rate_is_linear_in_the_particle_velocity(tmp_path):
    sim = _coupled(tmp_path)
    sim.interact()
    be = sim.backend
    b = be.bound
    rows = np.nonzero(b.fsirow >= 0)[0]
    near = rows[np.abs(be.fsi_acc[b.fsirow[rows], 3:]).sum(axis=1) > 0]
    assert len(near) > 10               # structure particles with fluid neighbours
    d0 = b.drho.copy()
    g = be.fsi_acc[b.fsirow, 3:].copy()
    rng = np.random.default_rng(3)
    dv = np.zeros_like(b.vel)
    dv[rows] = rng.normal(0.0, 0.05, size=(len(rows), 3))
    dv[:, 1] = 0.0
    b.vel[:] += dv
    # the same interaction at the new structure velocity (positions unchanged)
    be.bound_moves = False
    sim.interact()
    want = b.drho[rows]
    got = d0[rows] + np.einsum("ij,ij->i", dv[rows], g[rows])
    assert np.allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())
    assert np.abs(want - d0[rows]).max() > 1e-3 * np.abs(want).max()     # the change is not nil


def test_structure_density_update(tmp_path):
    n = 4
    rho = np.full(n, 1000.0)
    rho_m1 = np.array([1001.0, 1002.0, 999.0, 1000.5])     # rho^n
    drho = np.array([10.0, -5.0, -100.0, 3.0])
    vel = np.zeros((n, 3))
    fsirow = np.array([0, -1, 1, 2])
    vbar = np.array([[0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -0.2]])
    facc = np.zeros((3, 6))
    facc[:, 3:] = [[20.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 50.0]]
    ia.structure_density(rho, rho_m1, drho, vel, fsirow, vbar, facc, 1e-3, 1000.0)
    assert np.allclose(rho, [1001.0 + 1e-3 * (10.0 + 2.0), 1000.0,     # row 1 (a wall) untouched
                             1000.0,                                  # 999 - 0.1: floored at rho0
                             1000.5 + 1e-3 * (3.0 - 10.0)])
