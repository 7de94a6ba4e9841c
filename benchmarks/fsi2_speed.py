"""Speed of the Turek-Hron FSI2 case (cases/turekhron_fsi2.xml, unmodified but for --dp) and the
share of its time in the inlet/outlet zones and shifting.

    python benchmarks/fsi2_speed.py [--dp 0.005 0.0025] [--threads 1 2] [--steps 200]

For each dp and thread count: the case built, 20 steps to warm up (compilation, caches), then
``--steps`` steps timed; the operators' times from the driver's timers over those steps. Prints
a table and writes docs/performance.md (section ``fsi2-speed``). Time side by side on a quiet
machine.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from _report import ROOT, machine, replace_section  # noqa: E402


def measure(dp, threads, steps):
    from sphflex.runner import open_case
    from sphflex.solver.simulation import Simulation

    case = open_case(os.path.join(ROOT, "cases", "turekhron_fsi2.xml"), dp=dp)
    sim = Simulation(case, threads=threads)
    t0 = time.perf_counter()
    sim.advance(1e9, max_steps=20)
    warm = time.perf_counter() - t0
    ops0 = dict(sim.op_timers)
    t_sim0 = sim.time
    t0 = time.perf_counter()
    sim.advance(1e9, max_steps=steps)
    wall = time.perf_counter() - t0
    ops = {k: v - ops0.get(k, 0.0) for k, v in sim.op_timers.items()}
    dt = (sim.time - t_sim0) / steps
    return {"dp": dp, "threads": sim.threads, "particles": int(sim.nfluid + sim.backend.bound.n), "warm": warm,
            "step": wall / steps, "wall_per_sim_s": wall / (sim.time - t_sim0), "dt": dt,
            "inout": ops.get("inout zones", 0.0) / wall, "shifting": ops.get("shifting", 0.0) / wall,
            "forces": ops.get("fluid forces", 0.0) / wall}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--dp", type=float, nargs="+", default=[0.005, 0.0025])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=200)
    a = ap.parse_args(argv)
    rows = []
    for dp in a.dp:
        for th in a.threads:
            r = measure(dp, th, a.steps)
            rows.append(r)
            print(r, flush=True)
    lines = ["| dp (t/dp) | particles | threads | s per step | dt [s] | wall per simulated s | 15 s would take | "
             "inout zones | shifting | inout + shifting | fluid forces |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['dp']:g} ({0.02 / r['dp']:.0f}) | {r['particles']:,} | {r['threads']} | {r['step']:.4f} | "
                     f"{r['dt']:.3g} | {r['wall_per_sim_s']:,.0f} s | {15 * r['wall_per_sim_s'] / 3600:.1f} h | "
                     f"{100 * r['inout']:.1f} % | {100 * r['shifting']:.1f} % | "
                     f"**{100 * (r['inout'] + r['shifting']):.1f} %** | {100 * r['forces']:.1f} % |")
    table = "\n".join(lines)
    print(table)
    body = f"""## Turek-Hron FSI2: speed, and the share of the inlet/outlet zones and shifting

`cases/turekhron_fsi2.xml` (DualSPHysics' CaseTurekHronFSI2_DBC, unmodified but for `--dp`):
{a.steps} steps timed after 20 warm-up steps, float64 (`python benchmarks/fsi2_speed.py`;
{machine()}). The shares are of the step's wall time, from the driver's operator timers: "inout
zones" is the zones' imposition (ghost-node extrapolation included) and their once-per-step
bookkeeping, "shifting" the concentration-gradient loop and the shift. Target: at most 25 %
together.

{table}
"""
    replace_section("performance.md", "fsi2-speed", body)


if __name__ == "__main__":
    main()
