"""The 3-D dam break on an elastic plate to t = 1 s against the 2-D case (issue: three dimensions).

Reports on two finished runs (run them first; run folders stay out of git):

    sphflex run cases/dambreak_fsi3d.xml --dp 0.006 --out RUN3D --vtk-every 10
    sphflex run cases/dambreak_fsi2d.xml --out RUN2D --substeps 0 --no-vtk
    python benchmarks/fsi3d_study.py RUN3D RUN2D

Per snapshot it takes the horizontal (ux) and vertical (uz) displacement of the plate tip (the
particle nearest the top of the downstream face: mid-width in 3-D), min det F of the plate, the
fluid particles closer than dp/2 to a plate particle (inside the plate) and, in 3-D, the fluid
particles beyond the inner faces of the tank walls (through a wall). Prints a table, draws
docs/figures/dambreak_fsi3d_tip.png (both tips, and Liao et al.'s order of magnitude, which has no
public digitised record) and writes the section "fsi3d" of docs/validation.md.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(HERE))
from _report import ROOT, machine, replace_section  # noqa: E402

MK = 13     # the plate (mkbound 2) in both DualSPHysics files
#: the tip: top of the downstream face (2-D plate x in [0.596, 0.606], 3-D [0.596, 0.604]; top z = 0.09)
TIP2D = (0.606, 0.0, 0.09)
TIP3D = (0.604, 0.05, 0.09)
#: the tank's inner faces in 3-D (x, y, z lower; x, y upper): fluid beyond them went through a wall
INNER_LO = (0.0, 0.0, 0.0)
INNER_HI = (0.8, 0.1)


def through_walls(run_dir):
    """Largest count over the snapshots of fluid particles more than dp/4 beyond the tank's inner faces."""
    from sphflex.post.measure import snapshots

    worst = 0
    for path in snapshots(run_dir):
        with h5py.File(path, "r") as h:
            g = h["particles"]
            dp = float(h.attrs["dp"])
            fl = g["type"][...] == 3
            p = g["pos"][...][fl]
        tol = 0.25 * dp
        out = ((p[:, 0] < INNER_LO[0] - tol) | (p[:, 1] < INNER_LO[1] - tol) | (p[:, 2] < INNER_LO[2] - tol)
               | (p[:, 0] > INNER_HI[0] + tol) | (p[:, 1] > INNER_HI[1] + tol))
        worst = max(worst, int(out.sum()))
    return worst


def features(series):
    """Arrival (tip ux first above 1 mm), the largest downstream ux and its time, the largest
    upstream ux after it and its time."""
    t = np.asarray(series["time"])
    ux = np.asarray(series["ux"])
    k = np.nonzero(ux > 1e-3)[0]
    arrive = float(t[k[0]]) if len(k) else float("nan")
    j = int(np.argmax(ux))
    m = j + int(np.argmin(ux[j:]))
    return {"arrival_s": arrive, "max_ux_mm": 1e3 * float(ux[j]), "t_max_ux": float(t[j]),
            "min_ux_after_mm": 1e3 * float(ux[m]), "t_min_ux": float(t[m]),
            "final_ux_mm": 1e3 * float(ux[-1]), "t_end": float(t[-1])}


def run_info(run_dir):
    """run.json (written when the run ends; a run still going has none) and the last row of summary.csv."""
    path = os.path.join(run_dir, "run.json")
    info = json.load(open(path)) if os.path.exists(path) else {"status": "still running"}
    with open(os.path.join(run_dir, "summary.csv")) as fh:
        rows = [r.strip().split(";") for r in fh if r.strip()]
    head = rows[0]
    last = dict(zip(head, rows[-1]))
    return info, last


def plot(s3, s2, path, label3):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.4))
    ax.plot(s3["time"], np.asarray(s3["ux"]) * 1e3, "C0-", label=f"3-D ux ({label3})")
    ax.plot(s3["time"], np.asarray(s3["uz"]) * 1e3, "C0:", label="3-D uz")
    ax.plot(s2["time"], np.asarray(s2["ux"]) * 1e3, "C1-", label="2-D ux (cases/dambreak_fsi2d.xml)")
    ax.plot(s2["time"], np.asarray(s2["uz"]) * 1e3, "C1:", label="2-D uz")
    # Liao et al. 2015 as REFERENCE_DATA.md 6.1 states it: a peak of order 30-40 mm about 0.3 s
    # after release, no public digitised record; their plate is 0.004 m thick, E 3.5e6 Pa
    ax.errorbar([0.3], [35.0], yerr=[5.0], fmt="ks", ms=4, capsize=3,
                label="Liao et al. 2015, order of magnitude (no digitised record)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("plate tip displacement [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, frameon=False)
    fig.tight_layout()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, path)


def main(argv=None):
    from sphflex.post.fsi import fsi_report

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run3d")
    ap.add_argument("run2d")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    r3 = fsi_report(args.run3d, MK, tip=TIP3D)
    r2 = fsi_report(args.run2d, MK, tip=TIP2D)
    walls = through_walls(args.run3d)
    f3, f2 = features(r3["series"]), features(r2["series"])
    (i3, l3), (i2, l2) = run_info(args.run3d), run_info(args.run2d)
    with h5py.File(os.path.join(args.run3d, "hdf5", "Part_0000.h5"), "r") as h:
        dp3 = float(h.attrs["dp"])
        n3 = len(h["particles"]["id"])
        nplate = int((h["particles"]["mk"][...] == MK).sum())
    with h5py.File(os.path.join(args.run2d, "hdf5", "Part_0000.h5"), "r") as h:
        n2 = len(h["particles"]["id"])
        nplate2 = int((h["particles"]["mk"][...] == MK).sum())
    fig = os.path.join(ROOT, "docs", "figures", "dambreak_fsi3d_tip.png")
    plot(r3["series"], r2["series"], fig, f"dp {dp3:g}")
    rows = [("tip ux first above 1 mm [s]", "arrival_s", "{:.3f}"), ("largest downstream ux [mm]", "max_ux_mm", "{:.1f}"),
            ("at t [s]", "t_max_ux", "{:.3f}"), ("largest upstream ux after it [mm]", "min_ux_after_mm", "{:.1f}"),
            ("at t [s]", "t_min_ux", "{:.3f}"), ("ux at the end [mm]", "final_ux_mm", "{:.1f}"),
            ("end of the run [s]", "t_end", "{:.3f}")]
    table = ["| | 3-D (`cases/dambreak_fsi3d.xml`, dp %g) | 2-D (`cases/dambreak_fsi2d.xml`, dp 0.002) |" % dp3,
             "|---|---|---|"]
    for label, key, fmt in rows:
        table.append(f"| {label} | {fmt.format(f3[key])} | {fmt.format(f2[key])} |")
    table += [f"| particles at the start (of them in the plate) | {n3:,d} ({nplate}) | {n2:,d} ({nplate2}) |",
              f"| steps | {int(l3['steps']):,d} | {int(l2['steps']):,d} |",
              f"| min det F of the plate | {r3['min_detF']:.3f} | {r2['min_detF']:.3f} |",
              f"| fluid inside the plate (most over the snapshots) | {r3['max_inside']} | {r2['max_inside']} |",
              f"| fluid through a tank wall (most over the snapshots) | {walls} | - |",
              f"| fluid excluded (left the domain; out of density range) | {l3['excluded_pos']}; {l3['excluded_rho']} | "
              f"{l2['excluded_pos']}; {l2['excluded_rho']} |",
              f"| status | {i3.get('status')} | {i2.get('status')} |"]
    text = "\n".join(table)
    print(text)
    body = ("`python benchmarks/fsi3d_study.py RUN3D RUN2D` on " + machine() + ", on the runs\n"
            f"`sphflex run cases/dambreak_fsi3d.xml --dp {dp3:g} --vtk-every 10` and "
            "`sphflex run cases/dambreak_fsi2d.xml --substeps 0 --no-vtk`.\n\n" + text + "\n\n"
            "![3-D and 2-D plate tip](figures/dambreak_fsi3d_tip.png)\n")
    if not args.no_write:
        replace_section("validation.md", "fsi3d", "### The 3-D case to t = 1 s against the 2-D case\n\n" + body)
    return r3, r2


if __name__ == "__main__":
    main()
