"""Turek-Hron FSI2 (cases/turekhron_fsi2.xml, DualSPHysics' CaseTurekHronFSI2_DBC) at several
resolutions t/dp (beam thickness over dp), against Turek & Hron (2006), with the cost of each.

    python benchmarks/fsi2_study.py [--tdp 2 4 8] [--runs DIR] [--run] [--tmax 15] [--threads 1]
                                    [--from T] [--docs]

With ``--run`` each resolution is run (or resumed, ``sphflex run --resume``) into DIR/tdp<N> to
``--tmax``; without it only the runs already in DIR are reported. The case is the shipped file
with three probes added and nothing else changed (measurement only): the beam tip A (0.6, 0.2)
and the fluid force on the cylinder (mk 12) and on the beam (mk 13), every 2 ms, so that the
tip and the forces are resolved between the case's 0.05 s snapshots. ``--dp`` sets the
resolution (the file's own is dp 0.0025, t/dp = 8).

The tip's ux and uy (uy: the vertical, sphflex's z) and drag and lift (the x and z force on
cylinder + beam, per metre of depth; averaged over 0.05 s against the SPH pressure noise, which
takes at most 6.5 % off a 4 Hz amplitude and 1.3 % off a 2 Hz one) are given as mean +-
amplitude [frequency] over the last
complete period of the developed part (t >= ``--from``, default ``tmax - 5 s``;
:func:`sphflex.post.periodic.mean_amplitude_frequency`, the procedure of REFERENCE_DATA.md 1.1).
Reference (REFERENCE_DATA.md 3.3, Turek & Hron 2006): ux -14.58 +- 12.44 mm [3.8 Hz],
uy 1.23 +- 80.6 mm [2.0 Hz], drag 208.83 +- 73.75 N/m [3.8], lift 0.88 +- 234.2 N/m [2.0].
With ``--docs`` the table goes into docs/accuracy.md (section ``fsi2-accuracy``) and
docs/validation.md (section ``fsi2``) with the figures docs/figures/fsi2_tip.png and
docs/figures/fsi2_fluid.png (the fluid's speed at the last snapshot of the finest run).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from _report import ROOT, machine, replace_section  # noqa: E402

THICKNESS = 0.02
FORCE_WINDOW = 25   # samples of 2 ms: the forces are averaged over 0.05 s (a tenth of a lift period)
REF = {"ux": (-14.58e-3, 12.44e-3, 3.8), "uy": (1.23e-3, 80.6e-3, 2.0),
       "drag": (208.83, 73.75, 3.8), "lift": (0.88, 234.2, 2.0)}
PROBES = """<special>
            <probes>
                <probe name="tip" dt="0.002"><point x="0.6" y="0" z="0.2" /></probe>
                <probe name="cyl" dt="0.002"><force mk="12" /></probe>
                <probe name="beam" dt="0.002"><force mk="13" /></probe>
            </probes>"""


def probe_case(runs):
    """The shipped case with the three measuring probes added (nothing else changed)."""
    src = open(os.path.join(ROOT, "cases", "turekhron_fsi2.xml")).read()
    assert src.count("<special>") == 1
    path = os.path.join(runs, "turekhron_fsi2_probes.xml")
    os.makedirs(runs, exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write(src.replace("<special>", PROBES, 1))
    os.replace(tmp, path)
    return path


def read_csv(path):
    return np.genfromtxt(path, delimiter=";", skip_header=1)


def run_one(case, d, tdp, tmax, threads):
    rj = os.path.join(d, "run.json")
    info = json.load(open(rj)) if os.path.exists(rj) else {}
    if info.get("status") == "finished" and info.get("time", 0) >= tmax - 1e-6:
        return
    cmd = ["sphflex", "run", case, "--dp", repr(THICKNESS / tdp), "--tmax", repr(tmax), "--threads", str(threads),
           "--no-vtk", "--out", d]
    cmd += ["--resume"] if os.path.exists(os.path.join(d, "restart.h5")) else ["--overwrite"]
    subprocess.run(cmd, check=True)


def periodic(t, y, t_from):
    from sphflex.post.periodic import mean_amplitude_frequency

    try:
        m, a, f, _ = mean_amplitude_frequency(t, y, t_start=t_from)
    except ValueError:
        return float("nan"), float("nan"), float("nan")
    return m, a, f


def smooth(y, k=FORCE_WINDOW):
    """Centred moving mean over ``k`` samples (the ends, where the window does not fit, dropped;
    applied to the times too): the SPH pressure noise on the body forces (tens of Hz) would
    otherwise cross the mean many times a period."""
    return np.convolve(y, np.ones(k) / k, mode="valid")


def run_info(d, s):
    """run.json of a finished run; of one still going (or cut off), the same keys from its
    summary.csv rows ``s`` (one row a snapshot)."""
    rj = os.path.join(d, "run.json")
    if os.path.exists(rj):
        return json.load(open(rj))
    return {"status": "unfinished", "particles": int(s[0, 3]), "steps": int(s[-1, 2]), "time": float(s[-1, 1]),
            "timings": {"loop_s": float(s[-1, 9])}, "threads": "-",
            "excluded": {"pos": int(s[-1, 5]), "rho": int(s[-1, 6])}}


def wall_of_legs(s):
    """Wall time of the whole run from its summary.csv rows ``s``: wall_s starts again at every
    leg (--resume)."""
    w = s[:, 9]
    ends = np.nonzero(w[1:] < w[:-1])[0]            # last rows of the legs before a resume
    return float(w[ends].sum() + w[-1]), len(ends) + 1


def analyse(d, t_from):
    summ = np.atleast_2d(read_csv(os.path.join(d, "summary.csv")))
    info = run_info(d, summ)
    info["wall_total"], info["legs"] = wall_of_legs(summ)
    tip = read_csv(os.path.join(d, "probes", "tip.csv"))
    cyl = read_csv(os.path.join(d, "probes", "cyl.csv"))
    beam = read_csv(os.path.join(d, "probes", "beam.csv"))
    n = min(len(cyl), len(beam))
    series = {"t_tip": tip[:, 0], "ux": tip[:, 5], "uy": tip[:, 7],
              "t_f": smooth(cyl[:n, 0]), "drag": smooth(cyl[:n, 2] + beam[:n, 2]), "lift": smooth(cyl[:n, 4] + beam[:n, 4])}
    t_end = float(tip[-1, 0])
    t_from = t_end - 5.0 if t_from is None else t_from
    res = {"info": info, "series": series, "t_end": t_end, "t_from": t_from}
    for k, t in (("ux", "t_tip"), ("uy", "t_tip"), ("drag", "t_f"), ("lift", "t_f")):
        res[k] = periodic(series[t], series[k], t_from)
    st = read_csv(os.path.join(d, "structure_mk13.csv"))
    res["min_detF"] = float(np.nanmin(st[:, 6]))
    try:
        from sphflex.post.fsi import fsi_report

        res["inside"] = int(fsi_report(d, 13, tip=(0.6, 0.0, 0.2))["max_inside"])
    except Exception as exc:  # a report is still useful without this column
        print(f"{d}: fluid-inside check failed: {exc}", file=sys.stderr)
        res["inside"] = None
    return res


def fmt(v, scale=1.0):
    m, a, f = v
    if not np.isfinite(a):
        return "no period"
    return f"{m * scale:.2f} ± {a * scale:.2f} [{f:.2f} Hz]"


def err(v, key, part):
    m, a, f = v
    rm, ra, rf = REF[key]
    if not np.isfinite(a):
        return "-"
    if part == "amp":
        return f"{100 * (a / ra - 1):+.1f} %"
    if part == "freq":
        return f"{100 * (f / rf - 1):+.1f} %"
    return f"{100 * (m / rm - 1):+.1f} %"


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--tdp", type=int, nargs="+", default=[2, 4, 8])
    ap.add_argument("--runs", default="fsi2_runs")
    ap.add_argument("--run", action="store_true", help="run or resume each resolution to --tmax")
    ap.add_argument("--tmax", type=float, default=15.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--from", dest="t_from", type=float, default=None)
    ap.add_argument("--docs", action="store_true", help="write docs/accuracy.md, docs/validation.md and figures")
    ap.add_argument("--busy", action="store_true",
                    help="say in the docs that other runs shared the machine (the walls are upper bounds)")
    a = ap.parse_args(argv)
    case = probe_case(a.runs)
    results = {}
    for tdp in a.tdp:
        d = os.path.join(a.runs, f"tdp{tdp}")
        if a.run:
            run_one(case, d, tdp, a.tmax, a.threads)
        if os.path.exists(os.path.join(d, "probes", "tip.csv")) and os.path.exists(os.path.join(d, "summary.csv")):
            results[tdp] = analyse(d, a.t_from)
    if not results:
        print("no runs to report")
        return 1
    head = ("| t/dp (dp) | particles | simulated [s] | steps | wall [s] (legs) | wall per sim. s | threads | "
            "tip ux [mm] | tip uy [mm] | drag [N/m] | lift [N/m] | uy amplitude | uy frequency | ux mean | "
            "min det F | fluid in beam | lost |\n|" + "---|" * 17)
    lines = [head, f"| Turek & Hron (2006) | | | | | | | {fmt(REF['ux'], 1e3)} | {fmt(REF['uy'], 1e3)} | "
                   f"{fmt(REF['drag'])} | {fmt(REF['lift'])} | | | | | | |"]
    for tdp, r in results.items():
        info = r["info"]
        lost = sum(info.get("excluded", {}).values()) if isinstance(info.get("excluded"), dict) else 0
        loop = info["wall_total"]
        lines.append(
            f"| {tdp} ({THICKNESS / tdp:g}) | {info['particles']:,} | {r['t_end']:.2f} | {info['steps']:,} | "
            f"{loop:,.0f} ({info['legs']}) | {loop / max(info['time'], 1e-12):,.0f} | {info['threads']} | "
            f"{fmt(r['ux'], 1e3)} | {fmt(r['uy'], 1e3)} | {fmt(r['drag'])} | {fmt(r['lift'])} | "
            f"{err(r['uy'], 'uy', 'amp')} | {err(r['uy'], 'uy', 'freq')} | {err(r['ux'], 'ux', 'mean')} | "
            f"{r['min_detF']:.3f} | {r['inside'] if r['inside'] is not None else '-'} | {lost} |")
    table = "\n".join(lines)
    print(table)
    if not a.docs:
        return 0
    figs = os.path.join(ROOT, "docs", "figures")
    os.makedirs(figs, exist_ok=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for tdp, r in results.items():
        s = r["series"]
        axs[0].plot(s["t_tip"], 1e3 * s["uy"], lw=0.8, label=f"sphflex t/dp = {tdp}")
        axs[1].plot(s["t_tip"], 1e3 * s["ux"], lw=0.8, label=f"sphflex t/dp = {tdp}")
    for ax, key in ((axs[0], "uy"), (axs[1], "ux")):
        m, amp, _ = REF[key]
        for v in (m - amp, m + amp):
            ax.axhline(1e3 * v, color="k", ls="--", lw=0.7)
        ax.set_ylabel(f"tip {key} [mm]")
        ax.grid(alpha=0.3)
    axs[0].plot([], [], "k--", lw=0.7, label="Turek & Hron: mean ± amplitude")
    axs[0].legend(fontsize=8, loc="upper left")
    axs[1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(figs, "fsi2_tip.png"), dpi=110)
    plt.close(fig)
    finest = max(results)
    d = os.path.join(a.runs, f"tdp{finest}")
    from sphflex.post.render import render_run

    t_end = results[finest]["info"]["time"]
    out = os.path.join(a.runs, "frames")
    res = render_run(d, field="speed", window=(t_end - 0.03, t_end + 1.0), view=(0.0, 1.2, 0.0, 0.41),
                     value_range=(0.0, 2.0), size=(1200, 440), out_dir=out, fmt="png", cmap="viridis",
                     echo=lambda s: None)
    if res["files"]:
        os.replace(res["files"][-1], os.path.join(figs, "fsi2_fluid.png"))
    flags = (" --run" if a.run else "") + " --docs" + (" --busy" if a.busy else "")
    note = (f"`python benchmarks/fsi2_study.py --tdp {' '.join(map(str, a.tdp))}{flags}` (runs made with "
            "`sphflex run` into the runs folder, one leg resumed); "
            f"{machine()}. Periods taken from t >= {results[finest]['t_from']:.1f} s; the forces averaged "
            "over 0.05 s (at most 6.5 % off a 4 Hz amplitude).")
    if a.busy:
        note += (" Other runs shared the two cores for much of the time: the wall times are upper bounds "
                 "(t/dp = 2 alone: about 200 s per simulated second, docs/performance.md).")
    missing = [t for t in a.tdp if t not in results]
    if missing:
        note += " Not run: " + ", ".join(f"t/dp = {t}" for t in missing) + " (docs/validation.md, FSI2: why)."
    replace_section("accuracy.md", "fsi2-accuracy", "## Turek-Hron FSI2: error and cost against resolution\n\n"
                    + note + "\n\n" + table)
    replace_section("validation.md", "fsi2", note + "\n\n" + table
                    + "\n\n![FSI2 tip](figures/fsi2_tip.png)\n\n![FSI2 fluid](figures/fsi2_fluid.png)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
