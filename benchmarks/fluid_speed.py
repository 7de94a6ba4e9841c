"""Speed of the fluid engine on DualSPHysics' 2-D validation dam break (CaseDambreakVal2D).

    python benchmarks/fluid_speed.py [--repeat 2] [--no-write] [--quick]

Runs ``cases/dambreak2d.xml`` (unmodified, 21,001 particles at dp = 0.01) to t = 0.1 s with the
full engine (variable dt, exclusion checks, the case's gauges, VTK + HDF5 outputs every
TimeOut), at three resolutions, for 1 and 2 threads, in float64 and float32; every run in its
own process. Prints wall time, steps, particle-steps per second, first-step (compile or cache
load) time, peak memory and bytes per particle, and writes the table into docs/performance.md.
Cold compilation (empty numba cache) is measured once, separately.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _report import ROOT, machine, replace_section  # noqa: E402

ONE = r"""
import json, resource, sys, time, tempfile, os
t0 = time.perf_counter()
from sphflex.runner import open_case, run
case = open_case(sys.argv[1], dp=float(sys.argv[2]))
with tempfile.TemporaryDirectory() as tmp:
    info = run(case, os.path.join(tmp, "run"), tmax=0.1, threads=int(sys.argv[3]), precision=sys.argv[4],
               echo=lambda s: None)
info["process_s"] = time.perf_counter() - t0
info["maxrss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print("JSON" + json.dumps(info, default=str))
"""

DP = {0.02: "coarse", 0.014: "medium", 0.01: "case"}


def one(dp, threads, precision, env=None):
    res = subprocess.run([sys.executable, "-c", ONE, os.path.join(ROOT, "cases", "dambreak2d.xml"), str(dp),
                          str(threads), precision], capture_output=True, text=True, env=env, cwd=ROOT)
    if res.returncode:
        raise RuntimeError(res.stderr[-3000:])
    line = [x for x in res.stdout.splitlines() if x.startswith("JSON")][-1]
    return json.loads(line[4:])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=2, help="runs per configuration; the fastest is kept")
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--quick", action="store_true", help="only the case resolution, 2 threads")
    args = ap.parse_args()
    # cold compile: an empty cache directory
    with tempfile.TemporaryDirectory() as cache:
        cold = one(0.02, 2, "float64", env=dict(os.environ, NUMBA_CACHE_DIR=cache))
    print(f"cold start (empty numba cache): first step {cold['timings']['first_step_s']:.1f} s, "
          f"process {cold['process_s']:.1f} s", flush=True)
    rows = []
    configs = [(dp, th, pr) for pr in ("float64", "float32") for dp in DP for th in (1, 2)]
    if args.quick:
        configs = [(0.01, 2, "float64"), (0.01, 2, "float32")]
    for dp, th, pr in configs:
        runs = [one(dp, th, pr) for _ in range(args.repeat)]
        best = min(runs, key=lambda r: r["timings"]["loop_s"])
        t = best["timings"]
        n = best["particles"]
        sec = t["sections_s"]
        rows.append(dict(dp=dp, threads=th, precision=pr, n=n, steps=best["steps"], loop=t["loop_s"],
                         all_loops=[r["timings"]["loop_s"] for r in runs], mps=t["particle_steps_per_s"] / 1e6,
                         first=t["first_step_s"], rss=best["maxrss_mb"], forces=sec["forces"], sort=sec["sort"],
                         update=sec["update"]))     # the rest of the step (sort and forces are timed apart)
        print(f"dp {dp:<6} {th} thr {pr:<8} N {n:>6} steps {best['steps']:>5} wall {t['loop_s']:6.2f} s "
              f"({', '.join(f'{x:.2f}' for x in rows[-1]['all_loops'])})  {rows[-1]['mps']:5.2f} M p-steps/s  "
              f"first step {t['first_step_s']:.2f} s  peak {best['maxrss_mb']:.0f} MiB", flush=True)
    # bytes per particle from the memory growth between the coarsest and the finest resolution
    lines = [f"Measured on {machine()} with `python benchmarks/fluid_speed.py` "
             f"(best of {args.repeat} runs per row; the machine's speed varies by 10-30 % between runs).", "",
             f"Cold start with an empty numba cache: {cold['timings']['first_step_s']:.1f} s of compilation before "
             f"the first step (whole process {cold['process_s']:.1f} s). With the cache the first step of a new "
             "process takes the time in the `first step` column (cache loading plus one step).", "",
             "`cases/dambreak2d.xml` (DualSPHysics' CaseDambreakVal2D) to t = 0.1 s, full engine "
             "(variable dt, exclusion checks, the two swl gauges, VTK + HDF5 output every 0.01 s).", "",
             "| dp | particles | precision | threads | steps | wall [s] | M particle-steps/s | pair loops [s] | sort [s] | rest [s] | first step [s] | peak RSS [MiB] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['dp']} | {r['n']:,d} | {r['precision']} | {r['threads']} | {r['steps']} | {r['loop']:.2f} | "
                     f"{r['mps']:.2f} | {r['forces']:.2f} | {r['sort']:.2f} | {r['update']:.2f} | {r['first']:.2f} | "
                     f"{r['rss']:.0f} |")
    by = {(r["dp"], r["threads"], r["precision"]): r for r in rows}
    if (0.02, 2, "float64") in by and (0.01, 2, "float64") in by:
        a, b = by[(0.02, 2, "float64")], by[(0.01, 2, "float64")]
        bpp = (b["rss"] - a["rss"]) * 2 ** 20 / (b["n"] - a["n"])
        lines += ["", f"Memory: about {bpp:.0f} bytes per particle in float64 (peak RSS growth from "
                      f"{a['n']:,d} to {b['n']:,d} particles; the rest is the Python/numba/VTK process)."]
    ref = by.get((0.01, 2, "float64"))
    if ref:
        lines += ["", "DualSPHysics v5.4's CPU solver on this machine (from the issue): 30 s with 2 threads, "
                      "45 s with 1 (3,149 steps, 2.2 M particle-steps/s). Target for sphflex: 10 s or less in float64, "
                      "6 s or less in float32 (2 threads)."]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        print("updated", os.path.relpath(replace_section("performance.md", "fluid",
                                                             "## Fluid engine (`sphflex run`)\n\n" + body), ROOT))


if __name__ == "__main__":
    main()
