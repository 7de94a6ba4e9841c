"""Turek-Hron CSM3: accuracy against cost, at 4, 8 and 16 (optionally 32) particles across the beam.

    python benchmarks/csm3_study.py [--across 4 8 16] [--tmax 5] [--native] [--no-write]

Runs DualSPHysics' CSM3 case (``cases/csm3.xml``, unmodified but for ``--dp`` and a probe at
point A), or with ``--native`` the same beam drawn the sphflex way (``cases/csm3_native.xml``:
one particle per dp x dp of the section, the clamp's last column on the cylinder surface, the
second-order deformation gradient; its variable ``across`` set per run), for ``--tmax`` seconds,
measures mean +- amplitude [frequency] of the tip displacement over the last period
(REFERENCE_DATA.md section 1.1) and compares with TH06 evaluated on the same record length (the
5 s window values of section 1.2). Writes a table and a plot (error against wall time) into
docs/accuracy.md (section csm3 or csm3_native) and docs/figures/csm3[_native]_accuracy.png.
Each run is a separate process; wall time excludes compilation (the first call), which is
reported apart.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _report import ROOT, machine, replace_section, save_error_plot  # noqa: E402

REF = os.path.join(os.path.dirname(ROOT), "shared", "reference", "csm3_turek_featflow.csv")
PROBE = '<probes><probe name="A" dt="0.005"><point x="0.6" y="0" z="0.2" /></probe></probes>'

ONE = r"""
import json, sys, time, numpy as np
from sphflex.runner import open_case, run
dp, var = sys.argv[2].split(":") if ":" in sys.argv[2] else (sys.argv[2], None)
case = open_case(sys.argv[1], dp=None if var else float(dp), variables={"across": var} if var else None)
info = run(case, sys.argv[3], tmax=float(sys.argv[4]), tout=1.0, vtk=False, hdf5=False, echo=lambda s: None)
print("JSON" + json.dumps(info, default=str))
"""


def reference(tmax):
    from sphflex.post.periodic import mean_amplitude_frequency

    lines = [ln for ln in open(REF) if not ln.startswith("#")]
    r = np.genfromtxt(lines, delimiter=",", names=True)
    sel = r["time"] <= tmax + 1e-9
    t = r["time"][sel]
    uy = mean_amplitude_frequency(t, r["uy"][sel], 0.2)
    ux = mean_amplitude_frequency(t, r["ux"][sel], 0.2)
    return {"uy_mean": uy[0], "uy_amp": uy[1], "ux_mean": ux[0], "ux_amp": ux[1], "freq": uy[2]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--across", type=int, nargs="+", default=[4, 8, 16])
    ap.add_argument("--tmax", type=float, default=5.0)
    ap.add_argument("--native", action="store_true", help="cases/csm3_native.xml instead of DualSPHysics' case")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    name = "csm3_native" if args.native else "csm3"
    from sphflex.post.periodic import mean_amplitude_frequency

    ref = reference(args.tmax)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        src = open(os.path.join(ROOT, "cases", name + ".xml")).read().replace("<special>", "<special>" + PROBE, 1)
        path = os.path.join(tmp, "csm3_Def.xml")
        open(path, "w").write(src)
        for n in args.across:
            dp = 0.02 / n
            out = os.path.join(tmp, f"run{n}")
            res = subprocess.run([sys.executable, "-c", ONE, path, f"{dp}:{n}" if args.native else str(dp), out,
                                  str(args.tmax)],
                                 capture_output=True, text=True, cwd=ROOT)
            if res.returncode:
                print(res.stderr[-2000:])
                raise SystemExit(f"run with {n} across failed")
            info = json.loads([x for x in res.stdout.splitlines() if x.startswith("JSON")][-1][4:])
            p = np.genfromtxt(os.path.join(out, "probes", "A.csv"), delimiter=";", names=True)
            uy = mean_amplitude_frequency(p["time_s"], p["uz_0_m"], 0.2)
            ux = mean_amplitude_frequency(p["time_s"], p["ux_0_m"], 0.2)
            got = {"uy_mean": uy[0], "uy_amp": uy[1], "ux_mean": ux[0], "ux_amp": ux[1], "freq": uy[2]}
            err = {k: 100 * (got[k] / ref[k] - 1) for k in got}
            t = info["timings"]
            loop = t["loop_s"] - (t["first_step_s"] or 0)
            rows.append(dict(n=n, dp=dp, particles=info["particles"], steps=info["steps"], wall=loop,
                             per_s=loop / args.tmax, compile=t["first_step_s"], got=got, err=err))
            print(f"{n:>3} across: {info['particles']:>6} particles {info['steps']:>8} steps {loop:8.1f} s "
                  f"uy {got['uy_mean'] * 1e3:.2f} +- {got['uy_amp'] * 1e3:.2f} mm [{got['freq']:.4f} Hz]  "
                  f"errors: amp {err['uy_amp']:+.2f} %, f {err['freq']:+.2f} %", flush=True)
    lines = [f"`python benchmarks/csm3_study.py --across {' '.join(map(str, args.across))} --tmax {args.tmax:g}"
             f"{' --native' if args.native else ''}` "
             f"on {machine()}.", "",
             f"Reference: TH06 (Featflow series) evaluated on the same {args.tmax:g} s record: uy "
             f"{ref['uy_mean'] * 1e3:.3f} +- {ref['uy_amp'] * 1e3:.3f} mm, ux {ref['ux_mean'] * 1e3:.3f} +- "
             f"{ref['ux_amp'] * 1e3:.3f} mm, {ref['freq']:.4f} Hz (zero crossings).", "",
             "| across | particles | steps | wall [s] | wall / simulated s | uy mean [mm] | uy amp [mm] | ux mean [mm] | ux amp [mm] | f [Hz] | err uy mean | err uy amp | err ux mean | err ux amp | err f |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        g, e = r["got"], r["err"]
        lines.append(f"| {r['n']} | {r['particles']:,d} | {r['steps']:,d} | {r['wall']:.1f} | {r['per_s']:.2f} | "
                     f"{g['uy_mean'] * 1e3:.2f} | {g['uy_amp'] * 1e3:.2f} | {g['ux_mean'] * 1e3:.2f} | "
                     f"{g['ux_amp'] * 1e3:.2f} | {g['freq']:.4f} | {e['uy_mean']:+.2f} % | {e['uy_amp']:+.2f} % | "
                     f"{e['ux_mean']:+.2f} % | {e['ux_amp']:+.2f} % | {e['freq']:+.2f} % |")
    compiles = ", ".join(f"{r['compile']:.1f} s" for r in rows)
    lines += ["", f"Wall time excludes the first call (compilation or cache loading, {compiles}). "
                  "DualSPHysics v5.4's CPU solver: 4 across "
                  "(699 particles, CFL 0.1) takes 15.9 s for 0.5 s of simulated time with 2 threads "
                  "(31.8 s per simulated second); DualSPHysics gives uy -62.3 +- 62.2 mm at 1.111 Hz there.",
              "", f"![CSM3 error against wall time](figures/{name}_accuracy.png)"]
    body = "\n".join(lines)
    print(body)
    if args.no_write:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for key, label in (("uy_amp", "uy amplitude"), ("freq", "frequency"), ("uy_mean", "uy mean"), ("ux_amp", "ux amplitude")):
        ax.loglog([r["wall"] for r in rows], [abs(r["err"][key]) for r in rows], "o-", label=label)
    for r in rows:
        ax.annotate(f"{r['n']}", (r["wall"], abs(r["err"]["uy_amp"])), textcoords="offset points", xytext=(4, 4))
    save_error_plot(fig, ax, "|error| against TH06 [%]", f"{name}_accuracy.png")
    title = ("Turek & Hron CSM3 drawn the sphflex way (cases/csm3_native.xml)" if args.native else
             "Turek & Hron CSM3: accuracy against cost")
    replace_section("accuracy.md", name, f"## {title}\n\n" + body)


if __name__ == "__main__":
    main()
