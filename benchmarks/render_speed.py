"""Time ``sphflex post render`` on the 21,001-particle 2-D dam break at 1280x720.

    python benchmarks/render_speed.py [--run DIR] [--no-write]

Without ``--run`` it first runs ``cases/dambreak2d.xml`` to t = 0.4 s with an output every
0.01 s (41 snapshots, about 1.5 min on 2 cores) into a temporary folder. Then it renders those
snapshots, each way in turn, in one process on the same machine: PNG frames, an mp4 only, PNG
frames and an mp4, a GIF only. Each way is rendered twice and the second is reported (the
first warms the file cache). Frames/s counts the whole call (reading the snapshots, the colour
range pass, drawing, encoding); the one-off set-up (matplotlib's import and the fixed layout)
is given apart. Prints a table and writes it into docs/performance.md (section "render").
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from _report import ROOT, machine, replace_section  # noqa: E402

TARGET_FPS = 10.0
WAYS = [("PNG frames", dict(fmt="png")), ("mp4 only", dict(fmt=None, movie="m.mp4")),
        ("PNG frames + mp4", dict(fmt="png", movie="m.mp4")), ("GIF only", dict(fmt=None, movie="m.gif"))]


def make_run(dest):
    cmd = [sys.executable, "-c", "from sphflex.cli import main; main()", "run", os.path.join(ROOT, "cases", "dambreak2d.xml"), "--out", dest,
           "--tmax", "0.4", "--tout", "0.01", "--no-vtk", "--overwrite"]
    print("making the run: sphflex", " ".join(cmd[3:]), flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", help="an existing run directory of cases/dambreak2d.xml")
    ap.add_argument("--no-write", action="store_true", help="do not update docs/performance.md")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="sphflex_render_")
    try:
        run = args.run
        if run is None:
            run = os.path.join(tmp, "run")
            make_run(run)
        t0 = time.perf_counter()
        from sphflex.post.render import render_run

        t_import = time.perf_counter() - t0
        rows = []
        for name, kw in WAYS:
            kw = dict(kw)
            if "movie" in kw:
                kw["movie"] = os.path.join(tmp, kw["movie"])
            first = None
            for _ in range(2):
                out = os.path.join(tmp, "frames")
                shutil.rmtree(out, ignore_errors=True)
                res = render_run(run, out_dir=out, size=(1280, 720), **kw)
                first = res["seconds"] if first is None else first
            t = res["timings"]
            n = res["frames"]
            size_kb = (sum(os.path.getsize(f) for f in res["files"]) / n / 1024) if res["files"] else None
            movie_kb = os.path.getsize(res["movie"]) / 1024 if res["movie"] else None
            rows.append((name, n, first, res["seconds"], n / res["seconds"], t["setup"], t["read"], t["raster"],
                         t["decorate"], t["encode"] + t["movie"], size_kb, movie_kb))
            print(f"{name:<18} {n} frames in {res['seconds']:.2f} s = {n / res['seconds']:.1f} frames/s "
                  f"(set-up {t['setup']:.2f} s, read {t['read']:.2f}, raster {t['raster']:.2f}, "
                  f"decorate {t['decorate']:.2f}, encode {t['encode'] + t['movie']:.2f})", flush=True)
        import h5py

        with h5py.File(os.path.join(run, "hdf5", "Part_0000.h5"), "r") as f:
            npart = len(f["particles"]["type"])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    ok = all(r[4] >= TARGET_FPS for r in rows if r[0] != "GIF only")
    lines = [f"Measured on {machine()} with `python benchmarks/render_speed.py`: "
             f"`sphflex post render` of the 2-D dam break (`cases/dambreak2d.xml`, {npart:,d} particles, "
             f"{rows[0][1]} snapshots t = 0 .. 0.4 s), field speed, 1280x720, one process. "
             f"Importing sphflex.post.render took {t_import:.2f} s. Each output was rendered twice: the "
             "first call (with matplotlib's import in the first row, and the file cache cold) is given, the "
             "other columns are the second; its set-up (the frame's fixed layout, once per call) is inside "
             "the total.", "",
             "| output | frames | first call [s] | total [s] | frames/s | set-up [s] | read [s] | raster [s] | axes + time [s] "
             "| encode [s] | kB/frame | movie [kB] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, n, cold, sec, fps, setup, read, rast, deco, enc, kb, mkb in rows:
        lines.append(f"| {name} | {n} | {cold:.2f} | {sec:.2f} | {fps:.1f} | {setup:.2f} | {read:.2f} | {rast:.2f} | {deco:.2f} "
                     f"| {enc:.2f} | {'-' if kb is None else f'{kb:.0f}'} | {'-' if mkb is None else f'{mkb:.0f}'} |")
    lines += ["", f"Target: at least {TARGET_FPS:g} frames/s for PNG frames and mp4 "
              f"({'met' if ok else 'NOT met'}). A GIF quantises each frame to 256 colours in Pillow, "
              "which is slower; use mp4 for long movies."]
    text = "\n".join(lines)
    print()
    print(text)
    if not args.no_write:
        print("wrote", replace_section("performance.md", "render", text))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
