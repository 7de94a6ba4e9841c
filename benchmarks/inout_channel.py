"""Inlet/outlet validation: the Poiseuille channel (cases/channel_inout2d.xml) at 20, 40 and 80
particles across, against the analytic parabola, with its cost.

    python benchmarks/inout_channel.py [--across 20 40 80] [--tmax 5] [--from 4] [--threads 2]
                                       [--runs DIR]

Runs each resolution (or reuses DIR/r<N> when it holds a finished run of the same settings),
prints a table and writes docs/validation.md (section ``inout-channel``) and
docs/figures/channel_profile.png. The flux is ``(1/w) sum V u`` through three sections, the
profile the row-mean u at mid-channel, both averaged over the snapshots from ``--from`` on.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from _report import ROOT, machine, replace_section  # noqa: E402


def main(argv=None):
    from sphflex.post import channel as ch
    from sphflex.runner import open_case, run

    ap = argparse.ArgumentParser()
    ap.add_argument("--across", type=int, nargs="+", default=[20, 40, 80])
    ap.add_argument("--tmax", type=float, default=5.0)
    ap.add_argument("--from", dest="t_from", type=float, default=4.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--runs", default="channel_runs")
    a = ap.parse_args(argv)
    case_path = os.path.join(ROOT, "cases", "channel_inout2d.xml")
    rows, profiles = [], {}
    for n in a.across:
        d = os.path.join(a.runs, f"r{n}")
        rj = os.path.join(d, "run.json")
        done = os.path.exists(rj) and json.load(open(rj)).get("status") == "finished" and \
            abs(json.load(open(rj)).get("time", 0) - a.tmax) < 1e-3
        if not done:
            run(open_case(case_path, dp=1.0 / n), d, tmax=a.tmax, tout=0.25, threads=a.threads, vtk=False,
                overwrite=True, echo=lambda s: None)
        info = json.load(open(rj))
        r = ch.channel_errors(d, t_from=a.t_from)
        t = info["timings"]
        rows.append((n, info["particles"], info["steps"], r, t["loop_s"], t.get("compile_s", 0.0),
                     t["loop_s"] / info["time"], info["threads"]))
        profiles[n] = (np.array(r["profile_z"]), np.array(r["profile_u"]))
    head = ("| across | particles (start) | steps to 5 s | flux vs inflow | core max error | centre | "
            "band ratio at zones | closest pair at zones | wall [s] | wall per sim. s | threads |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for n, npart, steps, r, loop, comp, wps, thr in rows:
        lo, hi = r["zone_band_ratio"]
        lines.append(f"| {n} | {npart:,} | {steps:,} | {100 * r['flux_error']:+.2f} % | "
                     f"{100 * r['core_error']:.2f} % | {100 * r['centre_error']:+.2f} % | {lo:.3f}-{hi:.3f} | "
                     f"{r['min_distance']:.2f} dp | {loop:.1f} | {wps:.1f} | {thr} |")
    table = "\n".join(lines)
    print(table)
    fig = os.path.join(ROOT, "docs", "figures", "channel_profile.png")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig_, ax = plt.subplots(1, 2, figsize=(9, 3.6))
        zz = np.linspace(0, 1, 201)
        ax[0].plot(ch.poiseuille(zz, 1.0, 0.0, 1.0), zz, "k--", label="parabola")
        for n, (z, u) in profiles.items():
            ax[0].plot(u, z, "o-", ms=2, label=f"{n} across")
            ax[1].plot(100 * (u - ch.poiseuille(z, 1.0, 0.0, 1.0)), z, "o-", ms=2, label=f"{n} across")
        ax[0].set_xlabel("u [m/s]")
        ax[0].set_ylabel("z [m]")
        ax[1].set_xlabel("u - parabola [% of Umax]")
        ax[1].axvspan(-3, 3, color="0.9")
        for x in ax:
            x.legend(fontsize=7)
        fig_.suptitle(f"channel_inout2d: mid-channel profile, mean over t = {a.t_from:g}-{a.tmax:g} s")
        fig_.tight_layout()
        tmp = fig + ".tmp.png"
        fig_.savefig(tmp, dpi=110)
        os.replace(tmp, fig)
    except ImportError:
        fig = None
    body = f"""## Inlet/outlet channel (Poiseuille)

`cases/channel_inout2d.xml`: a 2-D channel H = 1 m high and 3 m long between an inlet zone
(`velocitytimes3`: the parabola with its zeros at the wall particles' lines z = 0 and z = H and
Umax = 1 m/s, ramped over 0.5 s, density extrapolated from ghost nodes) and an outlet zone
(velocity extrapolated, density rhop0), 4 layers each, DBC walls (3 layers), laminar+SPS
viscosity nu = 0.1 m^2/s (Re = U_mean H / nu = 6.7), no gravity, c0 = 20 m/s. The steady solution
is the inlet's parabola everywhere. Run to t = {a.tmax:g} s, measured over t = {a.t_from:g}-{a.tmax:g} s
(`python benchmarks/inout_channel.py`; {machine()}):

{table}

- The flux is the volume flux `(1/w) sum_j V_j u_j` through x = 0.5, 1.5 and 2.5 m (slabs 2 dp
  wide), against the inflow `2/3 Umax H`. The inlet's particles themselves carry `(1 - 1/N^2)` of
  it (N particles across: -0.25 % at 20).
- Core: the largest deviation from the parabola over the rows with |z - H/2| < H/4, in % of
  Umax; centre: the centre row's, signed.
- Zones: the number of fluid particles in the 4-dp band ahead of each zone's interface against
  the lattice's (a void or a clump there moves it away from 1), and the closest pair there.
- The targets of the issue: flux within 2 % of the inflow and the core within 3 % at 40 across.
- DualSPHysics v5.4 on this same file, measured the same way: the next section
  (`benchmarks/channel_dualsphysics.py`). The issue that asked for this validation reported, for
  DualSPHysics with DBC walls on "such a channel" at 20 across, 23-26 % slow at the centre and
  about 11 % less flux; on this file DualSPHysics is within 1 % of the parabola too, so that
  report was of another set-up, and sphflex is as good as DualSPHysics here, not better (its flux
  is closer to the inflow, the core errors are alike).
- Checked in CI: 20 across in the quick tier (`tests/unit/solver/test_shifting.py`, with and
  without shifting), 40 across in the validation tier (`tests/validation/inout_channel/`).
"""
    if fig:
        body += "\n![channel profiles](figures/channel_profile.png)\n"
    replace_section("validation.md", "inout-channel", body)


if __name__ == "__main__":
    main()
