"""Golden runs: every shipped example case, coarse and short, reduced to a few numbers.

``python -m tests.regression.golden`` (from the repository root) reruns them and rewrites
``golden.json``; do that only for a change that is meant to alter results, and say so in the
commit. ``test_golden.py`` compares a fresh run with the stored numbers.

The numbers: step count to the end time, the fluid front (largest fluid x) and mean fluid height,
the largest structure displacement and the mean vertical displacement of the structure, and the
last value of the case's first gauge or probe where it has one.
"""
from __future__ import annotations

import glob
import json
import os
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CASES = os.path.join(ROOT, "cases")
GOLDEN = os.path.join(HERE, "golden.json")

#: case -> how it is run: coarse --dp / --var values, end time; the same model choices as the
#: case (so the quick tier compiles nothing that the example cases would not)
RUNS = {
    "dambreak2d": {"dp": 0.04, "tmax": 0.1},
    "csm3": {"tmax": 0.05},
    "csm3_native": {"tmax": 0.05},
    "csm1_static": {"tmax": 0.05},
    "dambreak_fsi2d": {"dp": 0.005, "tmax": 0.01, "substeps": 0},
    "hydrostatic_plate": {"variables": {"L": "0.2", "T": "0.01", "Hw": "0.05", "E": "3e7", "rhos": "1000",
                                        "across": "4", "freeboard": "0.02", "tmax": "0.01"}, "tmax": 0.01},
    "hydrostatic_plate_gencase": {"variables": {"L": "0.2", "T": "0.01", "Hw": "0.05", "E": "3e7", "rhos": "1000",
                                                "across": "4", "freeboard": "0.02", "tmax": "0.01"}, "tmax": 0.01},
    "rollingtank_deep": {"dp": 0.004, "tmax": 0.01, "substeps": 0},
    "rollingtank_hanging": {"dp": 0.004, "tmax": 0.01, "substeps": 0},
    "cantilever3d": {"tmax": 0.005},
    "csm3_3d": {"tmax": 0.005},
    "dambreak_fsi3d": {"dp": 0.006, "tmax": 0.0006},
    "turekhron_fsi2": {"dp": 0.005, "tmax": 0.001},
    "channel_inout2d": {"dp": 0.1, "tmax": 0.1},
}

#: cases that ``sphflex run`` refuses, with a piece of the message it gives
REFUSED = {}


def golden_numbers(name: str) -> dict:
    """Run example case ``name`` as :data:`RUNS` says and reduce it to its golden numbers."""
    import h5py

    from sphflex.runner import open_case, run

    spec = RUNS[name]
    case = open_case(os.path.join(CASES, f"{name}.xml"), dp=spec.get("dp"), variables=spec.get("variables"))
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        info = run(case, out, tmax=spec["tmax"], tout=spec["tmax"], vtk=False, echo=lambda s: None,
                   substeps=spec.get("substeps"))
        last = sorted(glob.glob(os.path.join(out, "hdf5", "Part_*.h5")))[-1]
        with h5py.File(last) as h:
            g = h["particles"]
            pos, typ, ids = g["pos"][...], g["type"][...], g["id"][...]
        known = ids < len(case.particles.mk)     # inlet zones make particles with new ids
        x0 = np.full((len(ids), 3), np.nan)
        x0[known] = case.particles.pos[ids[known]]
        res = {"status": info["status"], "steps": int(info["steps"]), "particles": int(len(ids))}
        fl = typ == 3
        if fl.any():
            res["fluid_front_x"] = float(pos[fl, 0].max())
            res["fluid_mean_z"] = float(pos[fl, 2].mean())
        st = typ == 4
        if st.any():
            d = pos[st] - x0[st]
            res["structure_max_disp"] = float(np.sqrt((d * d).sum(axis=1)).max())
            res["structure_mean_uz"] = float(d[:, 2].mean())
        series = sorted(glob.glob(os.path.join(out, "Gauges*.csv"))) + sorted(glob.glob(os.path.join(out, "probes", "*.csv")))
        if series:
            rows = np.genfromtxt(series[0], delimiter=";", skip_header=1)
            rows = np.atleast_2d(rows)
            res["series"] = os.path.basename(series[0])
            res["series_last"] = float(rows[-1, -1])
    return res


#: relative tolerances (steps: a processor that rounds the compiled loops differently may take a
#: step more or less; positions: the runs are short, so rounding differences stay small)
TOLERANCE = {"steps": 0.01, "fluid_front_x": 1e-3, "fluid_mean_z": 1e-4, "structure_max_disp": 0.02,
             "structure_mean_uz": 0.02, "series_last": 0.02}
#: absolute floors for numbers that may be near zero [m]
FLOOR = {"structure_max_disp": 1e-7, "structure_mean_uz": 1e-7, "series_last": 1e-6, "fluid_front_x": 1e-4,
         "fluid_mean_z": 1e-5, "steps": 1.0}


def load() -> dict:
    with open(GOLDEN) as fh:
        return json.load(fh)


def main():
    data = {name: golden_numbers(name) for name in RUNS}
    tmp = GOLDEN + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(data, fh, indent=1, sort_keys=True)
        fh.write("\n")
    os.replace(tmp, GOLDEN)
    print(json.dumps(data, indent=1))


if __name__ == "__main__":
    main()
