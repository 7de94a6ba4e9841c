"""Run-time probes: a sphflex extension of DualSPHysics' ``<execution><special>``.

::

    <special>
        <probes>
            <probe name="tipA" dt="0.001">          <!-- or everysteps="50"; one of the two -->
                <point x="0.6" y="0" z="0.2" />     <!-- one or more points -->
            </probe>
            <probe name="plate" everysteps="20">
                <force mk="13" />                   <!-- fluid force on a boundary mk -->
            </probe>
        </probes>
    </special>

A probe follows, for each ``point``, the structure particle nearest to it at t = 0 (``mk="..."``
on the probe restricts the search to that mk, any particle type), and writes
``RUN_DIR/probes/<name>.csv``: ``time [s];step;x_k [m];y_k [m];z_k [m];ux_k [m];uy_k [m];uz_k [m]``
per point k, every ``dt`` seconds or every ``everysteps`` steps. Structures move in their
compiled loop between probe times, so a tip history needs no snapshots.

A ``<force mk="..." [x y z]>`` element records the force and moment (about ``x y z``, default the
mk's centroid at t = 0) of the fluid on the particles of a boundary or structure mk, as
``fx_k [N];fy_k;fz_k;mx_k [N m];my_k;mz_k`` in 3-D, ``[N/m]`` and ``[N m/m]`` in 2-D (per metre of depth): the reactions of the fluid's
pair forces, as ``sphflex post forces``. A probe holds points or forces, not both. A malformed
probe is refused with file, line and the accepted names when the case is read
(:mod:`sphflex.cases.probes`); the checks left here guard trees from older particle files.
"""
from __future__ import annotations

import math
import os

import numpy as np

from ..cases.model import TYPE_STRUCTURE
from ..io.atomic import write_text


class Probe:
    """One probe of the case: what to record and its rows. The ``<probe>`` tree was checked
    when the case was read (:mod:`sphflex.cases.probes`), so it is taken as valid here."""

    def __init__(self, node, case):
        self.dim = case.dim
        attrs = node["attrs"]
        self.kind = "force" if any(ch["tag"] == "force" for ch in node["children"]) else "point"
        self.name = str(attrs["name"])
        self.dt = float(attrs["dt"]) if "dt" in attrs else None
        self.every = int(float(attrs["everysteps"])) if "everysteps" in attrs else None
        ps = case.particles
        self.rows = []
        self.next_t = 0.0
        self.next_step = 0
        if self.kind == "force":
            self.forces = []
            for ch in node["children"]:
                a = ch["attrs"]
                mk = int(float(a["mk"]))
                sel = np.nonzero(ps.mk == mk)[0]
                center = (np.array([float(a[k]) for k in "xyz"]) if any(k in a for k in "xyz")
                          else ps.pos[sel].mean(axis=0))
                self.forces.append((mk, center))
            return
        self.points = np.array([[float(ch["attrs"].get(k, 0.0)) for k in "xyz"] for ch in node["children"]])
        if "mk" in attrs:
            cand = np.nonzero(ps.mk == int(float(attrs["mk"])))[0]
        else:
            cand = np.nonzero(ps.type == TYPE_STRUCTURE)[0]
        d = np.linalg.norm(ps.pos[cand][None, :, :] - self.points[:, None, :], axis=2)
        self.ids = cand[np.argmin(d, axis=1)]
        self.x0 = ps.pos[self.ids].copy()

    def record(self, t, step, values):
        """``values``: positions of the followed particles, or (force, moment) per <force>."""
        row = [t, step]
        if self.kind == "force":
            for f, m in values:
                row += list(f) + list(m)
        else:
            for k in range(len(self.ids)):
                p = values[k]
                row += list(p) + list(p - self.x0[k])
        self.rows.append(row)
        if self.dt:
            eps = 1e-9 * self.dt
            while self.next_t <= t + eps:
                self.next_t += self.dt
        else:
            self.next_step = step + self.every

    def write(self, out_dir):
        cols = ["time [s]", "step"]
        if self.kind == "force":
            # a 2-D case is a slice of unit depth: forces per metre (N/m), moments N m/m
            fu, mu = ("N/m", "N m/m") if self.dim == 2 else ("N", "N m")
            for k in range(len(self.forces)):
                cols += [f"fx_{k} [{fu}]", f"fy_{k} [{fu}]", f"fz_{k} [{fu}]",
                         f"mx_{k} [{mu}]", f"my_{k} [{mu}]", f"mz_{k} [{mu}]"]
        for k in range(len(self.ids) if self.kind == "point" else 0):
            cols += [f"x_{k} [m]", f"y_{k} [m]", f"z_{k} [m]", f"ux_{k} [m]", f"uy_{k} [m]", f"uz_{k} [m]"]
        lines = [";".join(cols)] + [";".join(f"{v:.10g}" if i != 1 else str(int(v)) for i, v in enumerate(r))
                                    for r in self.rows]
        os.makedirs(os.path.join(out_dir, "probes"), exist_ok=True)
        path = os.path.join(out_dir, "probes", f"{self.name}.csv")
        write_text(path, "\n".join(lines) + "\n")
        return path


class ProbeSystem:
    def __init__(self, case, sim):
        self.sim = sim
        self.probes = []
        for top in case.special.get("probes", []):
            self.probes += [Probe(ch, case) for ch in top["children"]]

    def __len__(self):
        return len(self.probes)

    def next_time(self):
        ts = [p.next_t for p in self.probes if p.dt]
        return min(ts) if ts else math.inf

    def steps_to_next(self, step):
        ns = [p.next_step - step for p in self.probes if p.every]
        return max(min(ns), 1) if ns else 1 << 62

    def record(self, t, step, force=False):
        eps = 1e-9 * max(abs(t), 1.0)
        due = [p for p in self.probes if (force and not (p.rows and p.rows[-1][1] == step))
               or (p.dt and t >= p.next_t - eps) or (p.every and step >= p.next_step)]
        if not due:
            return
        sim = self.sim
        for p in due:
            if p.kind == "force":
                p.record(t, step, [sim.fluid_force_on(mk, c) for mk, c in p.forces])
            else:
                p.record(t, step, sim.positions_of(p.ids))

    def write(self, out_dir):
        return [p.write(out_dir) for p in self.probes]
