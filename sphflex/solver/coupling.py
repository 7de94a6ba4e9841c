"""What drives the boundary particles the fluid sees: prescribed motion and flexible structures.

The fluid sees one boundary set (:class:`~sphflex.solver.state.Group` ``bound``): fixed walls,
blocks with a prescribed ``<motion>`` and, in a coupled scene, the particles of the flexible
structures, as dynamic-boundary (DBC) particles. Each boundary row carries

* ``drive``: ``-1`` for a fixed particle, else its row in the *driven table* of this module:
  first the particles of the moving blocks (their pose at the time of the interaction applied to
  their position at t = 0), then the particles of each structure (copied from the body);
* ``fsirow``: ``-1``, or the row of a structure particle in the stacked structure arrays, where
  :func:`~sphflex.solver.interactions.bound_interaction` writes the fluid's force on it.

Clamp particles of a body that belong to a moving block follow that block: their rows of the
body are set from the same poses.
"""
from __future__ import annotations

import numpy as np
from numba import prange

from ._numba import njit
from .motion import BlockMotion


@njit(parallel=True)
def _drive_rows(drive, dpos, dvel, bpos, bvel):
    for i in prange(drive.shape[0]):
        k = drive[i]
        if k >= 0:
            for c in range(3):
                bpos[i, c] = dpos[k, c]
                bvel[i, c] = dvel[k, c]


class BoundaryDriver:
    """Positions and velocities of the moving boundary rows at a given time.

    Parameters
    ----------
    case : the case (its particles at t = 0 and its motion)
    bound_ids : case indices of the boundary rows, in their initial order
    bodies : the flexible bodies whose particles are boundary rows (coupled scene), else ``[]``
    dtype : working precision
    """

    def __init__(self, case, bound_ids, bodies, dtype, mirror_bodies):
        ps = case.particles
        first = case.mkconfig["mkboundfirst"]
        body_mk = {b.mk for b in bodies}
        # the particles of a structure's block drawn inside one of its clamps move with that clamp
        block_mk = ps.mk.astype(np.int64).copy()
        for b in bodies:
            block_mk[b.to_clamp] = b.to_clamp_mk
        self.motions = []
        rows = []
        for obj in case.motion:
            if obj.ref < 0:
                continue
            mk = obj.ref + first
            if mk in body_mk:       # a structure is driven by its clamps, not by <motion>
                continue
            sel = np.nonzero(block_mk == mk)[0]
            if not len(sel):
                continue
            self.motions.append((BlockMotion(obj), sel))
            rows.append(sel)
        self.moving_ids = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
        self.nmov = len(self.moving_ids)
        self.X0 = ps.pos[self.moving_ids].astype(np.float64)
        self.bodies = bodies if mirror_bodies else []
        offs = [self.nmov]
        for b in self.bodies:
            offs.append(offs[-1] + b.ns)
        self.body_offset = offs[:-1]
        self.nstruct = offs[-1] - self.nmov
        n = offs[-1]
        self.dpos = np.zeros((n, 3), dtype=dtype)
        self.dvel = np.zeros((n, 3), dtype=dtype)
        # table row of every case particle that is driven
        lookup = np.full(len(ps.pos), -1, dtype=np.int64)
        lookup[self.moving_ids] = np.arange(self.nmov)
        for b, off in zip(self.bodies, self.body_offset):
            lookup[b.idx[:b.ns]] = off + np.arange(b.ns)
        self.drive = lookup[bound_ids]
        self.fsirow = np.where(self.drive >= self.nmov, self.drive - self.nmov, -1).astype(np.int64)
        # clamp rows of the bodies that sit on moving blocks: (body, rows in the body, table rows)
        self.clamps = []
        for b in bodies:
            t = lookup[b.idx[b.ns:]]
            k = np.nonzero((t >= 0) & (t < self.nmov))[0]
            if len(k):
                self.clamps.append((b, b.ns + k, t[k]))
        self.moves = bool(self.nmov or self.bodies)
        self.time = None

    def _moving(self, t):
        pos = np.empty((self.nmov, 3))
        vel = np.empty((self.nmov, 3))
        k = 0
        for m, sel in self.motions:
            n = len(sel)
            pose = m.pose(t)
            x = pose.apply(self.X0[k:k + n])
            pos[k:k + n] = x
            vel[k:k + n] = pose.velocity(x)
            k += n
        return pos, vel

    def clamp_motion(self, t):
        """Put the clamp rows of the bodies on their blocks' pose at ``t``."""
        if not self.clamps:
            return
        pos, vel = self._moving(t)
        for b, rows, trow in self.clamps:
            b.pos[rows] = pos[trow]
            b.vel[rows] = vel[trow]

    def drive_bound(self, t, bound):
        """Move the driven rows of ``bound`` (permuted since: ``bound.drive`` follows them)."""
        if self.nmov:
            pos, vel = self._moving(t)
            self.dpos[:self.nmov] = pos
            self.dvel[:self.nmov] = vel
        for b, off in zip(self.bodies, self.body_offset):
            self.dpos[off:off + b.ns] = b.pos[:b.ns]
            self.dvel[off:off + b.ns] = b.vel[:b.ns]
        if len(self.dpos):
            _drive_rows(bound.drive, self.dpos, self.dvel, bound.pos, bound.vel)
        self.time = t
