"""The accuracy-against-cost tables of docs/accuracy.md, made by ``sphflex study``.

    python benchmarks/accuracy_studies.py [NAME ...] [--keep DIR] [--jobs N] [--no-write]

Runs ``sphflex study cases/studies/NAME.toml`` for each NAME (default: all the full studies
below), one after the other, each run on one thread and ``--jobs`` (default 1) at a time,
and writes each study's table into its section of docs/accuracy.md and its error-against-wall-
time plot into docs/figures/. ``--keep DIR`` keeps the study folders there and continues them
with ``--resume`` (run in legs: an interrupted study picks up where it stopped).
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _report import ROOT, machine, replace_section  # noqa: E402

DSPH_NOTE = ("DualSPHysics v5.4's CPU solver: 4 across (699 particles, CFL 0.1) takes 15.9 s for 0.5 s of simulated "
             "time with 2 threads (31.8 s per simulated second); DualSPHysics gives uy -62.3 +- 62.2 mm at 1.111 Hz "
             "there.")
#: name -> (docs section, title, figure, text after the table)
STUDIES = {
    "csm3": ("csm3", "Turek & Hron CSM3: accuracy against cost (DualSPHysics' case file, default settings)",
             "csm3_accuracy.png",
             "Tip of the beam (point A): mean, amplitude (REFERENCE_DATA.md 1.1) and frequency over the 5 s "
             "record against the Turek-Hron series over the same record. DualSPHysics' file unmodified, with "
             "sphflex's default structure settings (second-order gradient, the drawn body). " + DSPH_NOTE),
    "csm3_dualsphysics": ("csm3_dualsphysics", "CSM3, DualSPHysics' case file with DualSPHysics' structure model",
                          None, "As above with `<gradient value=\"1\"/>` (first-order gradient, every particle "
                          "a dp x dp cell): DualSPHysics' own results."),
    "csm3_particles": ("csm3_particles", "CSM3, DualSPHysics' case file, second-order gradient on particle cells",
                       None, "As above with `<gradient value=\"2\"/>` and `<bodyshape value=\"particles\"/>`: "
                       "the second-order gradient without the drawn body."),
    "csm3_native_first_order": ("csm3_native_first_order", "CSM3 drawn the sphflex way, first-order gradient", None,
                                "cases/csm3_native.xml with `<gradient value=\"1\"/>`."),
    "hydrostatic_plate_gencase": ("hydrostatic_gencase", "Hydrostatic plate drawn the DualSPHysics way, default settings",
                                  "hydrostatic_gencase_accuracy.png",
                                  "cases/hydrostatic_plate_gencase.xml: the CI-scaled plate of the next section drawn "
                                  "with box faces carrying particles (T/dp + 1 layers), walls touching the plate's "
                                  "ends, water drawn first, default structure settings (second-order gradient, the "
                                  "drawn body); `across` = T/dp. Metrics as in the next section."),
    "hydrostatic_plate_gencase_dualsphysics": ("hydrostatic_gencase_dualsphysics",
                                               "Hydrostatic plate drawn the DualSPHysics way, DualSPHysics' model",
                                               None, "As above with `<gradient value=\"1\"/>`."),
    "hydrostatic_plate_gencase_particles": ("hydrostatic_gencase_particles",
                                            "Hydrostatic plate drawn the DualSPHysics way, second order on particle "
                                            "cells", None, "As above with `<gradient value=\"2\"/>` and "
                                            "`<bodyshape value=\"particles\"/>`."),
    "hydrostatic_plate_first_order": ("hydrostatic_first_order", "Hydrostatic plate drawn the sphflex way, first-order "
                                      "gradient", None, "cases/hydrostatic_plate.xml (T/dp layers) with the variable "
                                      "gradient = 1."),
    "csm3_native": ("csm3_native", "Turek & Hron CSM3 drawn the sphflex way (cases/csm3_native.xml)",
                    "csm3_native_accuracy.png",
                    "As above, for the beam drawn with one particle per dp x dp of its section. " + DSPH_NOTE),
    "hydrostatic_plate": ("hydrostatic", "Hydrostatic water column on an elastic plate", "hydrostatic_accuracy.png",
                          "The CI-scaled plate (L = 0.2 m, T = 0.01 m, H = 0.05 m, E = 3e7 Pa, rho_s = 1000, nu = "
                          "0.3, c0 = 10 m/s, 0.21 s), second-order gradient, structure sub-stepped (auto); `across` = "
                          "particle layers across the plate (dp = T/across). Mid-span, mid-thickness deflection "
                          "averaged over whole oscillation periods after 0.02 s (the plate starts flat under the "
                          "full column and oscillates about its static shape), against the plane-strain "
                          "elasticity value by finite elements (`w_fe`: the continuum answer, section *plate_fe* "
                          "above), Euler-Bernoulli (`w_eb`) and Euler-Bernoulli with the Timoshenko shear term "
                          "(`w_eb_shear`). O'Connor & Rogers (2021) report errors of about 14 %, 9 % and 1 % "
                          "against Euler-Bernoulli at 5, 10 and 20 across (REFERENCE_DATA.md 4.3; TrixiParticles "
                          "15 % and 10 % at 5 and 11 layers)."),
    "hydrostatic_plate_options": ("hydrostatic_options", "Hydrostatic plate: first-order gradient, single-rate scheme",
                                  None, "The same plate with the first-order deformation gradient at 10 across, and "
                                  "with every particle at the structure's time step (substeps = 1) at 5 across."),
    "hydrostatic_plate_standard": ("hydrostatic_standard", "Hydrostatic plate at its standard size", None,
                                   "cases/hydrostatic_plate.xml as shipped: L = 1 m, T = 0.05 m, H = 2 m, aluminium "
                                   "(67.5 GPa, 2700 kg/m^3), c0 = 50 m/s, 0.5 s, periods after 0.1 s."),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("names", nargs="*", default=list(STUDIES), help=f"studies (default: {' '.join(STUDIES)})")
    ap.add_argument("--keep", help="keep (and resume) the study folders in this folder")
    ap.add_argument("--jobs", type=int, default=1,
                    help="runs at a time in a study (default 1; with one thread per run, 2 uses both cores)")
    ap.add_argument("--no-write", action="store_true", help="do not update docs/accuracy.md")
    args = ap.parse_args()
    unknown = [n for n in args.names if n not in STUDIES]
    if unknown:
        raise SystemExit(f"unknown studies {unknown}: choose from {list(STUDIES)}")
    work = args.keep or tempfile.mkdtemp(prefix="sphflex_studies_")
    try:
        for name in args.names:
            section, title, figure, text = STUDIES[name]
            path = os.path.join(ROOT, "cases", "studies", name + ".toml")
            out = os.path.join(work, name)
            cmd = [sys.executable, "-m", "sphflex.cli", "study", path, "--out", out, "--jobs", str(args.jobs)]
            if os.path.exists(os.path.join(out, "study.json")):
                cmd.append("--resume")
            print(" ".join(["sphflex"] + cmd[3:]), flush=True)
            p = subprocess.run(cmd)
            if p.returncode not in (0, 1):
                raise SystemExit(f"study {name} failed (exit {p.returncode})")
            md = open(os.path.join(out, "study.md"), encoding="utf-8").read().splitlines()
            body = [ln for ln in md[2:] if not ln.startswith("![")]
            lines = [f"## {title}", "", f"`sphflex study cases/studies/{name}.toml` on {machine()}.", "", text, ""]
            lines += body
            if figure and os.path.exists(os.path.join(out, "study_error.png")):
                dst = os.path.join(ROOT, "docs", "figures", figure)
                shutil.copyfile(os.path.join(out, "study_error.png"), dst + ".tmp")
                os.replace(dst + ".tmp", dst)
                lines += ["", f"![{title}: error against wall time](figures/{figure})"]
            block = "\n".join(lines)
            print(block, flush=True)
            if not args.no_write:
                print("wrote", replace_section("accuracy.md", section, block), flush=True)
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
