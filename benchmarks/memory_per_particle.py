"""Peak memory per particle of ``sphflex run`` in 3-D (issue: three dimensions).

Each measurement is one child process running ``sphflex run CASE --dp DP --tmax T`` (case
generation, the first snapshot, the first steps); its peak resident set size (``ru_maxrss``)
minus that of a *bare* child (the same command on the same case at a coarse ``--dp``, a few
thousand particles: Python, numba's compiled kernels loaded from the cache, h5py and VTK; a first
coarse child fills the cache so that no child compiles), divided by the
particle count, is the memory per particle. Prints a table and writes it into
docs/performance.md (section "memory3d").

    python benchmarks/memory_per_particle.py                  # both cases below, float64 and float32
    python benchmarks/memory_per_particle.py --only dambreak3d
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from _report import ROOT, machine, replace_section  # noqa: E402

#: name -> (case, dp of the measurement, coarse dp of the bare process, simulated time of the run)
CASES = {
    "dambreak3d": (os.path.join(HERE, "cases", "CaseDambreak_Def.xml"), None, 0.05, 7e-4),
    "dambreak_fsi3d": (os.path.join(ROOT, "cases", "dambreak_fsi3d.xml"), None, 0.012, 6e-5),
}


def child_peak(case, dp, tmax, precision, threads, vtk=False):
    """Peak RSS [MiB] of one ``sphflex run`` child (its own ``ru_maxrss``), its particle count, steps
    and the wall time of its step loop [s]."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        args = ["run", case, "--out", out, "--tmax", repr(tmax), "--tout", repr(tmax), "--precision", precision,
                "--threads", str(threads), "--compress", "none"] + ([] if vtk else ["--no-vtk"])
        if dp is not None:
            args += ["--dp", repr(dp)]
        code = ("import resource, sys\nfrom sphflex.cli import main\nsys.argv = ['sphflex'] + sys.argv[1:]\n"
                "try:\n    main()\nexcept SystemExit as e:\n    code = e.code\nelse:\n    code = 0\n"
                "print('PEAK_RSS_KIB', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, code)\n")
        proc = subprocess.run([sys.executable, "-c", code] + args, capture_output=True, text=True, cwd=tmp)
        n = steps = peak = loop = None
        for line in proc.stdout.splitlines():
            if " particles, " in line and n is None:
                n = int(line.split(":", 1)[1].split("particles")[0].replace(",", "").strip())
            if line.startswith("finished:"):
                steps = int(line.split()[1])
                loop = float(line.split(" steps in ")[1].split()[0])
            if line.startswith("PEAK_RSS_KIB"):
                _, kib, rc = line.split()
                peak = int(kib)
        if peak is None or rc not in ("0", "None") or n is None:
            raise SystemExit(f"sphflex {' '.join(args)} failed:\n{proc.stdout}\n{proc.stderr}")
        return peak / 1024.0, n, steps, loop


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", choices=sorted(CASES))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--vtk", action="store_true", help="write VTK files too (as a default sphflex run does)")
    ap.add_argument("--precision", choices=["float64", "float32"], action="append",
                    help="only this precision (repeat for both; default both)")
    args = ap.parse_args(argv)
    rows = []
    for name, (case, dp, coarse, tmax) in CASES.items():
        if args.only and name != args.only:
            continue
        if not os.path.exists(case):
            print(f"{name}: {case} not found, skipped")
            continue
        for precision in args.precision or ("float64", "float32"):
            child_peak(case, coarse, tmax, precision, args.threads, args.vtk)   # fills numba's cache: no compiling below
            bare, nb, _, _ = child_peak(case, coarse, tmax, precision, args.threads, args.vtk)
            peak, n, steps, loop = child_peak(case, dp, tmax, precision, args.threads, args.vtk)
            per = (peak - bare) * 2 ** 20 / (n - nb)
            rows.append((name, precision, n, steps, loop, bare, peak, per))
            print(f"{name} {precision}: {n:,} particles, {steps} steps in {loop:.1f} s, bare {bare:.0f} MiB, "
                  f"peak {peak:.0f} MiB, {per:.0f} B/particle", flush=True)
    lines = ["| case | precision | particles | steps | s per step | bare process [MiB] | peak RSS [MiB] | B per particle |",
             "|---|---|---|---|---|---|---|---|"]
    for name, precision, n, steps, loop, bare, peak, per in rows:
        lines.append(f"| {name} | {precision} | {n:,} | {steps} | {loop / max(steps, 1):.2f} | {bare:.0f} | {peak:.0f} | "
                     f"{per:.0f} |")
    text = "\n".join(lines)
    print(text)
    if not args.no_write and rows:
        replace_section("performance.md", "memory3d", "## Memory per particle in 3-D\n\n" + text + "\n\n"
                        "Peak resident memory of `sphflex run` (case generation, the first snapshot and "
                        "the first steps, HDF5 only, no compression) above a bare run of the same case at a "
                        "coarse dp, per particle. `python benchmarks/memory_per_particle.py` on " + machine() + ".")


if __name__ == "__main__":
    main()
