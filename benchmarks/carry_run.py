"""Carry a long run from one machine (or session) to the next by its checkpoint.

    python benchmarks/carry_run.py pack RUN_DIR DEST       # after stopping the run (Ctrl-C / SIGTERM)
    python benchmarks/carry_run.py unpack DEST RUN_DIR     # on the next machine, then:
    sphflex run CASE.xml --out RUN_DIR --resume [same options as the first leg]

``pack`` writes into DEST the compressed checkpoint (restart.h5), the compressed first snapshot
(the reference state of ``sphflex.post.fsi.fsi_report``), run.json and the per-snapshot FSI rows
(fsi_mk*.json; run ``benchmarks/fsi_study.py ... --report-only`` before packing so that they
hold every snapshot of the leg). The other snapshots stay behind. The resumed run takes the same
steps as an uninterrupted one (tests/unit/io/test_resume.py).

The rolling tanks of docs/validation.md need 5 to 16 hours of this 2-core machine, more than one
working session: their legs travelled this way. DEST is any storage outside the repository
(checkpoints and run folders never go into git; .gitignore keeps benchmarks/carried/ out).
"""
from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from sphflex.io import checkpoint  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    p = sub.add_parser("pack")
    p.add_argument("run_dir")
    p.add_argument("dest")
    u = sub.add_parser("unpack")
    u.add_argument("src")
    u.add_argument("run_dir")
    a = ap.parse_args()
    if a.what == "pack":
        for f in checkpoint.pack(a.run_dir, a.dest):
            print(f"{f}: {os.path.getsize(f) / 1e6:.2f} MB")
    else:
        checkpoint.unpack(a.src, a.run_dir)
        print(f"{a.run_dir} is ready for --resume")


if __name__ == "__main__":
    main()
