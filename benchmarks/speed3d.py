"""Speed in 3-D: DualSPHysics' CaseDambreak and the 3-D FSI dam break (issue: three dimensions).

    python benchmarks/speed3d.py [--no-write] [--only dambreak3d|dambreak_fsi3d] [--reach 1 2]

* ``dambreak3d``: DualSPHysics' 3-D ``CaseDambreak`` (``benchmarks/cases/CaseDambreak_Def.xml``,
  171,496 particles), 231 steps to t = 0.02 s, as the issue measured DualSPHysics v5.4's CPU
  solver on this machine (121.3 s on 2 threads, 0.33 M particle-steps/s);
* ``dambreak_fsi3d``: ``cases/dambreak_fsi3d.xml`` (DualSPHysics' CaseDambreak3D_FSI, 2,503,102
  particles at its own dp), a short window of 3e-5 s (10 steps).

Every run in its own process (cache loaded), 1 and 2 threads, float64 and float32, HDF5 output
only at the end; the step loop's wall time (the first step, compilation or cache loading,
separately), M particle-steps/s and the operators' shares of the loop (run.json). ``--reach``
also times cells of 2h/R with R x R x R blocks of them around each cell (1: 27 cells of 2h, the
default; 2: 125 cells of h). Writes the table into docs/performance.md (section "speed3d").
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _report import ROOT, machine, replace_section  # noqa: E402

CASES = {
    "dambreak3d": (os.path.join(HERE, "cases", "CaseDambreak_Def.xml"), 0.02),
    "dambreak_fsi3d": (os.path.join(ROOT, "cases", "dambreak_fsi3d.xml"), 3e-5),
}

ONE = r"""
import json, sys, tempfile, os
from sphflex.runner import open_case, run
case = open_case(sys.argv[1])
reach = int(sys.argv[5])
if reach != 1:                      # the CPU backend's cell size: support / reach
    from sphflex.solver import simulation
    orig = simulation.Simulation
    simulation.Simulation = lambda c, precision="float64", threads=None, reach_=reach: orig(
        c, precision=precision, threads=threads, reach=reach_)
with tempfile.TemporaryDirectory() as tmp:
    info = run(case, os.path.join(tmp, "run"), tmax=float(sys.argv[2]), tout=float(sys.argv[2]),
               threads=int(sys.argv[3]), precision=sys.argv[4], vtk=False, echo=lambda s: None)
print("JSON" + json.dumps(info, default=str))
"""


def one(case, tmax, threads, precision, reach):
    res = subprocess.run([sys.executable, "-c", ONE, case, repr(tmax), str(threads), precision, str(reach)],
                         capture_output=True, text=True, cwd=ROOT)
    if res.returncode:
        raise RuntimeError(res.stderr[-3000:])
    return json.loads([x for x in res.stdout.splitlines() if x.startswith("JSON")][-1][4:])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--only", choices=sorted(CASES))
    ap.add_argument("--reach", type=int, nargs="+", default=[1])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args(argv)
    rows = []
    for name, (case, tmax) in CASES.items():
        if args.only and name != args.only:
            continue
        for precision in ("float64", "float32"):
            for threads in args.threads:
                for reach in args.reach:
                    info = one(case, tmax, threads, precision, reach)
                    tm = info["timings"]
                    steps = int(info["steps"])
                    loop = float(tm["loop_s"])
                    first = float(tm.get("first_step_s", 0.0))
                    rate = info["particles"] * max(steps - 1, 1) / max(loop - first, 1e-9) / 1e6
                    ops = tm.get("operators_s", {})
                    tot = sum(ops.values()) or 1.0
                    top = ", ".join(f"{k} {100 * v / tot:.0f} %" for k, v in
                                    sorted(ops.items(), key=lambda kv: -kv[1])[:3])
                    rows.append((name, info["particles"], precision, threads, reach, steps, loop, first, rate, top))
                    print(f"{name} {precision} {threads} thr reach {reach}: {steps} steps, loop {loop:.1f} s "
                          f"(first step {first:.1f} s), {rate:.2f} M particle-steps/s; {top}", flush=True)
    lines = ["| case | particles | precision | threads | cells | steps | loop [s] | first step [s] | "
             "M particle-steps/s (after the first step) | largest operators |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, n, precision, threads, reach, steps, loop, first, rate, top in rows:
        cells = "27 of 2h" if reach == 1 else f"{(2 * reach + 1) ** 3} of 2h/{reach}"
        lines.append(f"| {name} | {n:,} | {precision} | {threads} | {cells} | {steps} | {loop:.1f} | {first:.1f} | "
                     f"{rate:.2f} | {top} |")
    text = "\n".join(lines)
    print(text)
    if not args.no_write and rows:
        replace_section("performance.md", "speed3d", "## Speed in 3-D\n\n" + text + "\n\n"
                        "`python benchmarks/speed3d.py` on " + machine() + ". DualSPHysics v5.4's CPU solver "
                        "on this machine (from the issue): CaseDambreak, 231 steps to t = 0.02 s, 2 threads, "
                        "121.3 s (0.33 M particle-steps/s); the target is >= 1.0 M particle-steps/s in float64 "
                        "on 2 threads.")


if __name__ == "__main__":
    main()
