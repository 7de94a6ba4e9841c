"""The inlet/outlet channel (cases/channel_inout2d.xml) in DualSPHysics, measured as sphflex's own
runs are: flux and profile against the analytic parabola, side by side with sphflex.

    python benchmarks/channel_dualsphysics.py --gencase PATH --dualsphysics PATH
                                              [--across 20 40] [--tmax 5] [--from 4] [--threads 2]
                                              [--runs DIR] [--docs]

DualSPHysics is not shipped: build its CPU solver from its public sources (``make -f
Makefile_cpu`` in ``src/source``) and take GenCase from a DualSPHysics release. For each
resolution the same XML file (only ``dp`` changed, as ``sphflex run --dp`` does) goes through
GenCase and ``DualSPHysics -cpu -sv:csv``; the CSV parts are read into the arrays
:func:`sphflex.post.channel.channel_errors` measures (``frames=``), with the same sections,
rows, window and band checks as ``benchmarks/inout_channel.py``. sphflex's runs of the same
resolutions are run (or reused from DIR/r<N>) alongside. With ``--docs`` the table goes into
docs/validation.md, section ``inout-channel-dsph``.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from _report import ROOT, machine, replace_section  # noqa: E402

RHO0 = 1000.0


def read_part_csv(path, dp):
    """One DualSPHysics CSV part as (time, dp, snap): pos, vel, rho, mass (dp^2 rho0 in 2-D, as
    GenCase gives every particle), type (sphflex's codes: fluid for DualSPHysics' type 3)."""
    from sphflex.cases.model import TYPE_FLUID

    with open(path) as fh:
        lines = fh.read().splitlines()
    t = float("nan")
    head = None
    for k, line in enumerate(lines):
        m = re.search(r"TimeStep[^0-9\-]*([-0-9.eE+]+)", line)
        if m and not np.isfinite(t):
            t = float(m.group(1))
        if line.startswith("Pos.x"):
            head = k
            break
    if head is None:
        raise ValueError(f"{path}: no 'Pos.x' header line")
    cols = [c.split(" [")[0].strip() for c in lines[head].split(";")]
    data = np.genfromtxt(lines[head + 1:], delimiter=";")
    data = np.atleast_2d(data)
    c = {name: i for i, name in enumerate(cols)}
    pos = data[:, [c["Pos.x"], c["Pos.y"], c["Pos.z"]]]
    vel = data[:, [c["Vel.x"], c["Vel.y"], c["Vel.z"]]]
    rho = data[:, c["Rho"] if "Rho" in c else c["Rhop"]]
    typ = np.where(data[:, c["Type"]] == 3, TYPE_FLUID, -1)
    return t, dp, {"pos": pos, "vel": vel, "rho": rho, "mass": np.full(len(rho), dp * dp * RHO0), "type": typ}


def run_dsph(gencase, dsph, d, dp, tmax, tout, threads):
    os.makedirs(d, exist_ok=True)
    src = open(os.path.join(ROOT, "cases", "channel_inout2d.xml")).read()
    src, n = re.subn(r'<definition dp="[^"]+"', f'<definition dp="{dp!r}"', src)
    assert n == 1
    # GenCase v5.0 leaves "#expressions" in <execution> unevaluated (DualSPHysics' solver then
    # refuses them): give it their values, from the file's own <newvarcte> constants
    names = dict((k, float(v)) for k, v in re.findall(r'(\w+)="([-0-9.eE+]+)"',
                                                      " ".join(re.findall(r"<newvarcte([^>]*)>", src))))
    head, sep, tail = src.partition("<execution>")
    tail = re.sub(r'"#([^"]+)"', lambda m: f'"{eval(m.group(1), {"__builtins__": {}}, names)!r}"', tail)
    src = head + sep + tail
    with open(os.path.join(d, "Channel_Def.xml"), "w") as fh:
        fh.write(src)
    out = os.path.join(d, "out")
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([gencase, "Channel_Def", "out/Channel", "-save:all"], cwd=d, check=True,
                   stdout=subprocess.DEVNULL)
    t0 = time.perf_counter()
    subprocess.run([dsph, "-cpu", f"-ompthreads:{threads}", "out/Channel", "out", "-dirdataout", "data",
                    "-svres", "-sv:csv", f"-tmax:{tmax}", f"-tout:{tout}"], cwd=d, check=True,
                   stdout=open(os.path.join(d, "dsph.log"), "w"))
    wall = time.perf_counter() - t0
    return wall


def main(argv=None):
    from sphflex.post import channel as ch
    from sphflex.runner import open_case, run

    ap = argparse.ArgumentParser()
    ap.add_argument("--gencase", required=True)
    ap.add_argument("--dualsphysics", required=True)
    ap.add_argument("--across", type=int, nargs="+", default=[20, 40])
    ap.add_argument("--tmax", type=float, default=5.0)
    ap.add_argument("--from", dest="t_from", type=float, default=4.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--runs", default="channel_runs")
    ap.add_argument("--docs", action="store_true")
    ap.add_argument("--busy", action="store_true",
                    help="say in the docs that the machine ran other work beside (the walls are no timings)")
    a = ap.parse_args(argv)
    gencase, dsph = os.path.abspath(a.gencase), os.path.abspath(a.dualsphysics)
    case_path = os.path.join(ROOT, "cases", "channel_inout2d.xml")
    rows = []
    for n in a.across:
        dp = 1.0 / n
        dd = os.path.join(a.runs, f"dsph_r{n}")
        stamp = os.path.join(dd, "wall.json")
        prev = json.load(open(stamp)) if os.path.exists(stamp) else {}
        if prev.get("tmax") == a.tmax and prev.get("threads") == a.threads:
            wall = prev["wall"]              # a finished DualSPHysics run of the same settings
        else:
            wall = run_dsph(gencase, dsph, dd, dp, a.tmax, 0.25, a.threads)
            with open(stamp, "w") as fh:
                json.dump({"tmax": a.tmax, "threads": a.threads, "wall": wall}, fh)
        parts = sorted(glob.glob(os.path.join(dd, "out", "data", "PartCsv_*.csv")))
        if not parts:
            raise SystemExit(f"{dd}: DualSPHysics wrote no CSV part")
        times = np.arange(len(parts)) * 0.25  # parts every tout from t = 0

        def frames():
            for k, p in enumerate(parts):
                t, _, snap = read_part_csv(p, dp)
                yield (t if np.isfinite(t) else times[k]), dp, snap

        r_ds = ch.channel_errors(None, t_from=a.t_from, frames=frames())
        d = os.path.join(a.runs, f"r{n}")
        rj = os.path.join(d, "run.json")
        done = os.path.exists(rj) and json.load(open(rj)).get("status") == "finished" and \
            abs(json.load(open(rj)).get("time", 0) - a.tmax) < 1e-3
        if not done:
            run(open_case(case_path, dp=dp), d, tmax=a.tmax, tout=0.25, threads=a.threads, vtk=False,
                overwrite=True, echo=lambda s: None)
        info = json.load(open(rj))
        r_sf = ch.channel_errors(d, t_from=a.t_from)
        rows.append((n, "DualSPHysics v5.4 (CPU)", r_ds, wall))
        rows.append((n, "sphflex", r_sf, info["timings"]["loop_s"] + info["timings"].get("compile_s", 0.0)))
    head = ("| across | code | flux vs inflow | core max error | centre | band ratio at zones | "
            "closest pair at zones | wall [s] |\n|---|---|---|---|---|---|---|---|")
    lines = [head]
    for n, code, r, wall in rows:
        lo, hi = r["zone_band_ratio"]
        lines.append(f"| {n} | {code} | {100 * r['flux_error']:+.2f} % | {100 * r['core_error']:.2f} % | "
                     f"{100 * r['centre_error']:+.2f} % | {lo:.3f}-{hi:.3f} | {r['min_distance']:.2f} dp | "
                     f"{wall:.1f} |")
    table = "\n".join(lines)
    print(table)
    if a.docs:
        note = (f"The same file in both codes (only dp changed), measured the same way over t = {a.t_from:g}-"
                f"{a.tmax:g} s (`python benchmarks/channel_dualsphysics.py --gencase ... --dualsphysics ... "
                f"--across {' '.join(map(str, a.across))} --docs`; {machine()}; threads: {a.threads}; "
                "DualSPHysics' wall time includes writing its CSV parts, sphflex's its JIT compilation or "
                "cache loading)." + (" The machine ran other work beside these runs: the wall times show the "
                                     "order of cost, they are not timings." if a.busy else ""))
        replace_section("validation.md", "inout-channel-dsph", "### The same channel in DualSPHysics\n\n"
                        + note + "\n\n" + table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
