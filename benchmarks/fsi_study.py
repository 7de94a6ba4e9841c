"""Fluid-structure interaction studies: engine speed and long FSI runs (the accuracy-against-cost
studies are study files now: cases/studies/, run by benchmarks/accuracy_studies.py).

    python benchmarks/fsi_study.py speed [--tmax 0.004]
    python benchmarks/fsi_study.py dambreak [--tmax 1.0] [--substeps 0]
    python benchmarks/fsi_study.py rollingtank deep|hanging [--tmax 5] [--substeps 0] [--dp D]
    (dambreak / rollingtank: --out DIR keeps the run; --report-only reports on a run in DIR;
     --resume continues the run in DIR from its last output, e.g. in legs over several sessions)

``speed``: DualSPHysics' CaseDambreak2D_FSI_DBC (29,001 particles) for ``--tmax`` seconds with 1 and
2 threads, one rate and sub-stepped -> docs/performance.md.
``dambreak`` / ``rollingtank``: the DualSPHysics cases unmodified to the end: tip displacement
history (plot), stability, fluid particles inside the plate or lost -> docs/validation.md.
Every run is a separate process; wall times exclude the first step (compilation).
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
sys.path.insert(0, os.path.dirname(HERE))
from _report import ROOT, machine, replace_section  # noqa: E402

CASES = os.path.join(ROOT, "cases")      # DualSPHysics' FSI examples, copied unmodified

ONE = r"""
import json, sys
from sphflex.runner import open_case, run
args = json.loads(sys.argv[1])
case = open_case(args["xml"], dp=args.get("dp"), variables=args.get("vars"))
warm = None
if args.get("warmup"):   # compile (or load the cache) in a short run of the same process first
    warm = run(case, args["out"] + "_warmup", tmax=args["warmup"], tout=args["warmup"], threads=args.get("threads"),
               vtk=False, hdf5=False, echo=lambda s: None, substeps=args.get("substeps"))
info = run(case, args["out"], tmax=args["tmax"], tout=args.get("tout"), threads=args.get("threads"),
           vtk=False, echo=lambda s: None, substeps=args.get("substeps"), resume=args.get("resume", False))
info["warmup_total_s"] = warm["timings"]["total_s"] if warm else None
print("JSON" + json.dumps(info, default=str))
"""


def one(**args):
    res = subprocess.run([sys.executable, "-c", ONE, json.dumps(args)], capture_output=True, text=True, cwd=ROOT)
    if res.returncode:
        print(res.stdout[-3000:], res.stderr[-3000:])
        raise SystemExit(f"run failed: {args}")
    info = json.loads([x for x in res.stdout.splitlines() if x.startswith("JSON")][-1][4:])
    t = info["timings"]
    # with a warm-up run the whole loop is compiled code; otherwise drop the first call
    info["wall"] = t["loop_s"] if args.get("warmup") else t["loop_s"] - (t["first_step_s"] or 0.0)
    return info


def speed(args):
    xml = os.path.join(CASES, "dambreak_fsi2d.xml")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for sub in (1, 0):
            for thr in (1, 2):
                out = os.path.join(tmp, f"s{sub}t{thr}")
                info = one(xml=xml, tmax=args.tmax, tout=args.tmax, out=out, threads=thr, substeps=sub, warmup=2e-5)
                per = info["wall"] / args.tmax
                rows.append(dict(sub=sub, thr=thr, steps=info["steps"], wall=info["wall"], per=per,
                                 compile=info["warmup_total_s"],
                                 sections=info["timings"]["sections_s"]))
                print(f"substeps {'auto' if sub == 0 else sub}, {thr} thread(s): {info['steps']} steps, "
                      f"{info['wall']:.1f} s for {args.tmax:g} s -> {per:.0f} s per simulated second", flush=True)
    ds_per = 158.5 / 0.02
    lines = [f"`python benchmarks/fsi_study.py speed --tmax {args.tmax:g}` on {machine()}.", "",
             "DualSPHysics' `CaseDambreak2D_FSI_DBC` (29,001 particles: 20,100 fluid, 300 structure), unmodified "
             f"but for the sub-stepping switch, first {args.tmax:g} s (the plate's sound speed, 113 m/s, sets dt "
             "in the one-rate scheme). Wall time: the run's step loop after a short warm-up run in the same "
             "process (compilation or cache loading, in the last column).", "",
             "| structure | threads | steps | wall [s] | wall per simulated s | vs DualSPHysics (2 threads) | "
             "sort / forces / structure [s] | warm-up [s] |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        s = r["sections"]
        lines.append(f"| {'sub-stepped (auto)' if r['sub'] == 0 else 'one rate'} | {r['thr']} | {r['steps']:,d} | "
                     f"{r['wall']:.1f} | {r['per']:.0f} s | {ds_per / r['per']:.1f}x | "
                     f"{s.get('sort', 0):.1f} / {s.get('forces', 0):.1f} / {s.get('structure', 0):.1f} | "
                     f"{r['compile']:.1f} |")
    lines += ["", f"DualSPHysics v5.4's CPU solver: 158.5 s for the first 0.02 s with 2 threads (8,020 steps), "
                  f"{ds_per:.0f} s per simulated second (about 2.2 hours for the 1 s case). Target: 3x faster."]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        replace_section("performance.md", "fsi", "## FSI engine: dam break on an elastic plate\n\n" + body)


# -- long runs of the DualSPHysics FSI cases ------------------------------------------------------
LONG = {   # case file in cases/, DualSPHysics' name, tip point, structure mk
    "dambreak": ("dambreak_fsi2d.xml", "CaseDambreak2D_FSI_DBC_Def.xml", (0.606, 0.0, 0.09), 13),
    "deep": ("rollingtank_deep.xml", "CaseRollingTankDeep_Def.xml", None, 12),
    "hanging": ("rollingtank_hanging.xml", "CaseRollingTankHanging_Def.xml", None, 12),
}


def long_run(name, args):
    from sphflex.post.fsi import fsi_report

    rel, dsname, tip, mk = LONG[name]
    xml = os.path.join(CASES, rel)
    out = args.out or os.path.join(tempfile.gettempdir(), f"sphflex_{name}")
    if args.report_only:     # a run already in --out (finished, or stopped with Ctrl-C)
        info = json.load(open(os.path.join(out, "run.json")))
        t = info["timings"]
        info["wall"] = t["loop_s"] - (t["first_step_s"] or 0.0)
    else:
        info = one(xml=xml, tmax=args.tmax, out=out, substeps=args.substeps, dp=args.dp, resume=args.resume)
    # the rolling tanks: tip and fluid in the tank's frame (the tank, mk 11, is the beam's clamp)
    rep = fsi_report(out, mk, tip=tip, frame_mk=None if name == "dambreak" else 11)
    print(json.dumps({k: v for k, v in rep.items() if k != "series"}, indent=1))
    fig = os.path.join(ROOT, "docs", "figures", f"{name}_fsi_tip.png")
    _plot_tip(rep, fig, name)
    body = [f"`python benchmarks/fsi_study.py {name if name == 'dambreak' else 'rollingtank ' + name} "
            f"--tmax {args.tmax:g}" + (f" --substeps {args.substeps}" if args.substeps is not None else "")
            + (f" --dp {args.dp:g}" if args.dp else "") + f"` on {machine()}.", "",
            f"`{dsname}` from DualSPHysics' examples (`cases/{rel}`), unmodified"
            + (f" but for dp = {args.dp:g}" if args.dp else "") + f": {info['particles']:,d} particles, "
            f"{info['steps']:,d} steps to t = {info['time']:.3f} s "
            + ("(wall time not reported: the run shared the machine with other jobs; speed: performance.md)"
               if args.shared else f"in {info['wall']:.0f} s ({info['wall'] / max(info['time'], 1e-12):.0f} s per "
                                   "simulated second)") + f", status {info['status']}"
            + (f" (stopped at t = {info['time']:.3f} s of {args.tmax:g} s)" if info["status"] != "finished" else "")
            + ".", "",
            f"- structure mk {mk}: min det F over the snapshots {rep['min_detF']:.3f}, largest tip displacement "
            f"{rep['max_tip_disp'] * 1e3:.2f} mm (at t = {rep['t_max_tip']:.3f} s)" + _energy_line(out, mk) + ";",
            f"- fluid particles excluded (left the domain or out of density range): {rep['excluded']}; "
            f"fluid particles closer than dp/2 to a structure particle, largest count over the snapshots: "
            f"{rep['max_inside']};"
            + (f" fluid particles on the wrong side of the tank walls: {rep['outside_tank']}" if
               rep.get("outside_tank") is not None else ""),
            "", f"![tip displacement]({os.path.relpath(fig, os.path.join(ROOT, 'docs'))})"]
    if not args.no_write:
        replace_section("validation.md", f"fsi_{name}", f"## FSI: {dsname}\n\n" + "\n".join(body))
    print("\n".join(body))


def _energy_line(out, mk):
    """The body's energy over the run, from its structure_mk<MK>.csv table."""
    path = os.path.join(out, f"structure_mk{mk}.csv")
    if not os.path.exists(path):
        return ""
    t = np.genfromtxt(path, delimiter=";", names=True)
    drift = np.abs(t["total"] - t["total"][0]).max() / abs(t["total"][0])
    return (f"; its total energy (kinetic + strain + gravity) departs from its start value by at most "
            f"{100 * drift:.2f} % (not a conservation check: the fluid, and any moving clamp, do work on it), "
            f"kinetic energy at most {t['kinetic'].max():.3g} J")


def _plot_tip(rep, path, name):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = rep["series"]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(s["time"], np.asarray(s["ux"]) * 1e3, label="ux")
    ax.plot(s["time"], np.asarray(s["uz"]) * 1e3, label="uz")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tip displacement [mm]")
    ax.set_title(name)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    s = sub.add_parser("speed")
    s.add_argument("--tmax", type=float, default=0.004)
    for name in ("dambreak", "rollingtank"):
        p = sub.add_parser(name)
        if name == "rollingtank":
            p.add_argument("which", choices=["deep", "hanging"])
        p.add_argument("--tmax", type=float, default=1.0 if name == "dambreak" else 5.0)
        p.add_argument("--substeps", type=int, default=None)
        p.add_argument("--dp", type=float, default=None)
        p.add_argument("--out", default=None)
        p.add_argument("--shared", action="store_true", help="say that the wall time is not a speed measurement")
        p.add_argument("--resume", action="store_true", help="continue the run in --out from its checkpoint")
        p.add_argument("--report-only", action="store_true",
                       help="report on the run already in --out (e.g. one stopped early) without running")
    for p in sub.choices.values():
        p.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    if args.what == "speed":
        speed(args)
    else:
        long_run("dambreak" if args.what == "dambreak" else args.which, args)


if __name__ == "__main__":
    main()
