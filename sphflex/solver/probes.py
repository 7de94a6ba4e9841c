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

from ..cases.model import TYPE_FLUID, TYPE_STRUCTURE
from ..errors import CaseError, Where
from ..io.atomic import write_text


class Probe:
    def __init__(self, node, case):
        self.where = Where(file=case.source, line=node["line"], element="probe")
        self.dim = case.dim
        attrs = node["attrs"]
        allowed = {"name", "dt", "everysteps", "mk"}
        bad = sorted(set(attrs) - allowed)
        if bad:
            raise CaseError(f"unknown attribute(s) {bad} of <probe>", self.where, sorted(allowed))
        for ch in node["children"]:
            if ch["tag"] not in ("point", "force"):
                raise CaseError(f"unknown element <{ch['tag']}> in <probe>", self.where, ["force", "point"])
        tags = {ch["tag"] for ch in node["children"]}
        if len(tags) > 1:
            raise CaseError("a <probe> holds <point> or <force> elements, not both", self.where)
        self.kind = "force" if tags == {"force"} else "point"
        if "name" not in attrs:
            raise CaseError("a <probe> needs a name", self.where)
        self.name = str(attrs["name"])
        if not self.name.replace("_", "").replace("-", "").isalnum():
            raise CaseError(f"probe name {self.name!r}: use letters, digits, '_' and '-' only", self.where)
        has_dt, has_n = "dt" in attrs, "everysteps" in attrs
        if has_dt == has_n:
            raise CaseError("a <probe> needs exactly one of dt=\"seconds\" or everysteps=\"n\"", self.where)
        try:
            self.dt = float(attrs["dt"]) if has_dt else None
            self.every = int(float(attrs["everysteps"])) if has_n else None
        except (TypeError, ValueError):
            raise CaseError("probe dt / everysteps must be numbers", self.where) from None
        if (self.dt is not None and not self.dt > 0) or (self.every is not None and self.every < 1):
            raise CaseError("probe dt must be positive and everysteps at least 1", self.where)
        ps = case.particles
        self.rows = []
        self.next_t = 0.0
        self.next_step = 0
        if self.kind == "force":
            self.forces = []
            for ch in node["children"]:
                a = ch["attrs"]
                try:
                    mk = int(float(a["mk"]))
                except (KeyError, TypeError, ValueError):
                    raise CaseError("a <force> needs mk=\"number\" (a boundary or structure mk)", self.where) from None
                sel = np.nonzero(ps.mk == mk)[0]
                if not len(sel) or (ps.type[sel] == TYPE_FLUID).any():
                    raise CaseError(f"<force mk={mk}>: no boundary or structure particles of that mk", self.where,
                                    sorted(set(ps.mk[ps.type != TYPE_FLUID].tolist())))
                try:
                    center = (np.array([float(a[k]) for k in "xyz"]) if any(k in a for k in "xyz")
                              else ps.pos[sel].mean(axis=0))
                except (KeyError, TypeError, ValueError):
                    raise CaseError("<force> x, y, z (the moment centre) must all be numbers", self.where) from None
                self.forces.append((mk, center))
            return
        pts = []
        for ch in node["children"]:
            try:
                pts.append([float(ch["attrs"].get(k, 0.0)) for k in "xyz"])
            except (TypeError, ValueError):
                raise CaseError("probe <point> needs numeric x, y, z", self.where) from None
        if not pts:
            raise CaseError("a <probe> needs at least one <point x y z>", self.where)
        self.points = np.array(pts)
        if "mk" in attrs:
            mk = int(float(attrs["mk"]))
            cand = np.nonzero(ps.mk == mk)[0]
            if not len(cand):
                raise CaseError(f"probe mk={mk} has no particles", self.where, sorted(set(ps.mk.tolist())))
        else:
            cand = np.nonzero(ps.type == TYPE_STRUCTURE)[0]
            if not len(cand):
                raise CaseError("the case has no flexible structure for this probe to follow; give mk=...",
                                self.where)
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
            for ch in top["children"]:
                if ch["tag"] != "probe":
                    raise CaseError(f"unknown element <{ch['tag']}> in <probes>",
                                    Where(file=case.source, line=ch["line"], element=ch["tag"]), ["probe"])
                self.probes.append(Probe(ch, case))
        names = [p.name for p in self.probes]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise CaseError(f"probe names must be unique: {dup}", Where(file=case.source, element="probes"))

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
