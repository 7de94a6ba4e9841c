"""Make the pictures of docs/post.md with ``sphflex post plot`` and ``sphflex post render``.

    python benchmarks/post_pictures.py [--db-run DIR] [--fsi-run DIR] [--keep DIR]

- the 2-D dam break (``cases/dambreak2d.xml`` to 0.4 s, an output every 0.01 s): a frame
  coloured by speed at t = 0.3 s;
- the CSM3 beam: the stored 5 s run in ``tests/data/runs/csm3_native_across4`` plotted against
  the Turek-Hron series (``../shared/reference/csm3_turek_featflow.csv``, read only here, to
  make the picture);
- the FSI dam break (``cases/dambreak_fsi2d.xml`` at dp = 0.004 m to 0.4 s, an output every
  0.02 s): frames by speed and by the plate's von Mises stress, the plate's record plot, and a
  small GIF of the whole run.

The runs take about 1.5 + 8 minutes on 2 cores unless given. The PNGs go into docs/figures/post
quantised to 256 colours (a few tens of kB each), so that all of them stay well under 1 MB.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from _report import ROOT  # noqa: E402

OUT = os.path.join(ROOT, "docs", "figures", "post")
SPHFLEX = [sys.executable, "-c", "from sphflex.cli import main; main()"]


def sphflex(*args):
    print("sphflex", " ".join(str(a) for a in args), flush=True)
    subprocess.run(SPHFLEX + [str(a) for a in args], check=True)


def small_png(src, name):
    """``src`` as a 256-colour PNG in docs/figures/post/NAME."""
    from PIL import Image

    os.makedirs(OUT, exist_ok=True)
    dst = os.path.join(OUT, name)
    with Image.open(src) as im:
        im.convert("RGB").quantize(256, method=Image.Quantize.MEDIANCUT).save(dst + ".tmp", format="PNG",
                                                                            optimize=True)
    os.replace(dst + ".tmp", dst)
    print(f"  {os.path.relpath(dst, ROOT)}: {os.path.getsize(dst) / 1024:.0f} kB", flush=True)
    return dst


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--db-run", help="an existing run of cases/dambreak2d.xml (outputs every 0.01 s)")
    ap.add_argument("--fsi-run", help="an existing run of cases/dambreak_fsi2d.xml --dp 0.004 (outputs every 0.02 s)")
    ap.add_argument("--keep", help="keep the runs in this folder")
    args = ap.parse_args()
    work = args.keep or tempfile.mkdtemp(prefix="sphflex_pictures_")
    try:
        db = args.db_run
        if db is None:
            db = os.path.join(work, "dambreak2d")
            sphflex("run", os.path.join(ROOT, "cases", "dambreak2d.xml"), "--out", db, "--tmax", 0.4, "--tout", 0.01,
                    "--no-vtk", "--overwrite")
        fsi = args.fsi_run
        if fsi is None:
            fsi = os.path.join(work, "dambreak_fsi2d")
            sphflex("run", os.path.join(ROOT, "cases", "dambreak_fsi2d.xml"), "--out", fsi, "--dp", 0.004, "--tmax",
                    0.4, "--tout", 0.02, "--no-vtk", "--overwrite")
        fr = os.path.join(work, "frames")

        sphflex("post", "render", db, "--window", "0.3,0.3", "--size", "960x540", "--out", fr)
        small_png(os.path.join(fr, "speed_0030.png"), "dambreak2d_speed.png")

        csm3 = os.path.join(work, "csm3")
        shutil.copytree(os.path.join(ROOT, "tests", "data", "runs", "csm3_native_across4"), csm3, dirs_exist_ok=True)
        ref = os.path.join(os.path.dirname(ROOT), "shared", "reference", "csm3_turek_featflow.csv")
        sphflex("post", "plot", csm3, "--reference", ref)
        small_png(os.path.join(csm3, "plots", "probe_A.png"), "csm3_probe_A.png")

        sphflex("post", "render", fsi, "--window", "0.3,0.3", "--size", "960x540", "--out", fr)
        small_png(os.path.join(fr, "speed_0015.png"), "dambreak_fsi2d_speed.png")
        sphflex("post", "render", fsi, "--field", "vonmises", "--window", "0.3,0.3", "--size", "960x540",
                "--view", "0.4,0.8,-0.02,0.3", "--out", fr)
        small_png(os.path.join(fr, "vonmises_0015.png"), "dambreak_fsi2d_vonmises.png")
        sphflex("post", "plot", fsi)
        plots = sorted(f for f in os.listdir(os.path.join(fsi, "plots")) if f.startswith("structure_mk"))
        small_png(os.path.join(fsi, "plots", plots[0]), "dambreak_fsi2d_structure.png")
        sphflex("post", "render", fsi, "--size", "480x270", "--format", "none", "--fps", "8",
                "--movie", os.path.join(OUT, "dambreak_fsi2d_speed.gif"))
        gif = os.path.join(OUT, "dambreak_fsi2d_speed.gif")
        print(f"  {os.path.relpath(gif, ROOT)}: {os.path.getsize(gif) / 1024:.0f} kB")
        total = sum(os.path.getsize(os.path.join(OUT, f)) for f in os.listdir(OUT))
        print(f"docs/figures/post: {total / 1024:.0f} kB in all")
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
