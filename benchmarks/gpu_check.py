"""The GPU check: one script to run on a machine with an NVIDIA GPU, in at most 8 minutes.

    python benchmarks/gpu_check.py [--budget 480] [--out DIR] [--sizes 1,4,16] [--smoke]

1. environment: numba / numba-cuda versions, the card, its compute capability and memory;
2. the CUDA tests on the real device: ``tests/unit/cuda`` (PTX for sm_80/sm_90) and
   ``tests/cuda_sim`` (every kernel and the small whole cases against the CPU backend), with
   ``SPHFLEX_CUDA_DEVICE_TESTS=1`` so that the latter run on the device instead of the simulator;
3. timings, each case on the GPU in float32 and float64 (and the CPU backend on the small ones
   for the side-by-side check): DualSPHysics' 3-D ``CaseDambreak`` (``benchmarks/cases``) at
   about 1 M, 4 M and 16 M particles (``--dp``), CaseDambreakVal2D (``cases/dambreak2d.xml``),
   CSM3 (``cases/csm3.xml``) and the 2-D FSI dam break (``cases/dambreak_fsi2d.xml``): M
   particle-steps/s, the first step (compilation) apart, time per step by operator (a second,
   synchronised run: every operation waits for the device before the next is timed), device
   memory per particle (free memory before and after the state is built).

The table is printed and written to ``DIR/gpu_check.md`` and ``DIR/gpu_check.json`` (``DIR``:
``$OUT`` when set, else ``docs/runs/gpu_check``); copy the table into docs/performance.md with
the card named. ``--smoke`` runs a few steps of tiny versions (also under
``NUMBA_ENABLE_CUDASIM=1``, to check the script itself on a machine without a GPU).

Targets (issue 19, on an H100): fluid force >= 300 M particles/s in 3-D float32, whole step
>= 100 M particle-steps/s in 3-D float32, <= 250 B of device memory per particle.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

DAMBREAK3D = os.path.join(ROOT, "benchmarks", "cases", "CaseDambreak_Def.xml")
#: dp of DualSPHysics' CaseDambreak (171,496 particles) and the dp for about N M particles
DP3D = 0.0085
NP3D = 171496


def dp_for(millions):
    return DP3D * (NP3D / (millions * 1e6)) ** (1.0 / 3.0)


def environment():
    import numba
    import numpy

    info = {"python": sys.version.split()[0], "numba": numba.__version__, "numpy": numpy.__version__,
            "simulator": os.environ.get("NUMBA_ENABLE_CUDASIM", "0") not in ("", "0")}
    try:
        import numba_cuda

        info["numba_cuda"] = getattr(numba_cuda, "__version__", "?")
    except ImportError:
        info["numba_cuda"] = None
    from numba import cuda

    info["cuda_available"] = bool(cuda.is_available())
    if info["cuda_available"] and not info["simulator"]:
        dev = cuda.get_current_device()
        free, total = cuda.current_context().get_memory_info()
        name = dev.name.decode() if isinstance(dev.name, bytes) else str(dev.name)
        info.update(card=name, compute_capability=list(dev.compute_capability), memory_gib=total / 2 ** 30,
                    free_gib=free / 2 ** 30)
    else:
        info["card"] = "CUDA simulator" if info["simulator"] else None
    return info


def run_tests(budget_s):
    env = dict(os.environ, SPHFLEX_CUDA_DEVICE_TESTS="1")
    t0 = time.perf_counter()
    try:
        res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-x",
                              "tests/unit/cuda", "tests/cuda_sim"], cwd=ROOT, env=env, capture_output=True, text=True,
                             timeout=budget_s)
        tail = (res.stdout + res.stderr).strip().splitlines()[-15:]
        return {"rc": res.returncode, "seconds": time.perf_counter() - t0, "tail": tail}
    except subprocess.TimeoutExpired:
        return {"rc": None, "seconds": time.perf_counter() - t0, "tail": ["timed out"]}


def _sync():
    from numba import cuda

    if os.environ.get("NUMBA_ENABLE_CUDASIM", "0") in ("", "0"):
        cuda.synchronize()


def time_case(label, path, dp=None, precision="float32", backend="cuda", steps=20, profile_steps=5):
    """One case: build, one first step (compilation), ``steps`` timed steps, then
    ``profile_steps`` synchronised steps for the time per operator."""
    from sphflex import load_case
    from sphflex.solver.backend import get_backend

    t0 = time.perf_counter()
    case = load_case(path, dp=dp) if dp else load_case(path)
    t_gen = time.perf_counter() - t0
    mem0 = _free_memory() if backend == "cuda" else None
    t0 = time.perf_counter()
    sim = get_backend(backend).simulation(case, precision=precision)
    t_build = time.perf_counter() - t0
    mem1 = _free_memory() if backend == "cuda" else None
    t0 = time.perf_counter()
    sim.advance(1e9, max_steps=1)
    _sync()
    t_first = time.perf_counter() - t0
    t0 = time.perf_counter()
    n, _, _ = sim.advance(1e9, max_steps=steps)
    _sync()
    t_steps = time.perf_counter() - t0
    # per operator: synchronise after every operation (the CPU backend's operations are synchronous)
    be = sim.backend
    ops = {}
    if profile_steps:
        be.profile = True
        sim.op_timers.clear()
        sim.advance(1e9, max_steps=profile_steps)
        _sync()
        be.profile = False
        ops = {k: v / profile_steps for k, v in sim.op_timers.items()}
    npart = case.np
    row = {"case": label, "particles": npart, "dp": case.constants.dp, "backend": backend, "precision": precision,
           "gencase_s": t_gen, "build_s": t_build, "first_step_s": t_first, "steps": n,
           "step_s": t_steps / max(n, 1), "M_particle_steps_per_s": npart * n / t_steps / 1e6 if t_steps > 0 else 0.0,
           "ops_s_per_step": ops}
    if mem0 is not None and mem1 is not None:
        row["device_bytes_per_particle"] = (mem0 - mem1) / npart
    ff = ops.get("fluid forces")
    if ff:
        row["fluid_force_M_particles_per_s"] = npart / ff / 1e6
    return row


def _free_memory():
    from numba import cuda

    if os.environ.get("NUMBA_ENABLE_CUDASIM", "0") not in ("", "0"):
        return None
    import gc

    gc.collect()
    return cuda.current_context().get_memory_info()[0]


def table(rows):
    head = ("| case | particles | backend | precision | step [ms] | M particle-steps/s | fluid forces [M particles/s] "
            "| first step [s] | device B/particle |")
    out = [head, "|" + "---|" * 9]
    for r in rows:
        if "error" in r:
            out.append(f"| {r['case']} | | {r.get('backend', '')} | {r.get('precision', '')} | error: {r['error']} | | | | |")
            continue
        out.append(f"| {r['case']} | {r['particles']:,} | {r['backend']} | {r['precision']} | {1e3 * r['step_s']:.3f} | "
                   f"{r['M_particle_steps_per_s']:.2f} | {r.get('fluid_force_M_particles_per_s', float('nan')):.1f} | "
                   f"{r['first_step_s']:.1f} | {r.get('device_bytes_per_particle', float('nan')):.0f} |")
    ops = [r for r in rows if r.get("ops_s_per_step")]
    if ops:
        out += ["", "Time per step by operator [ms] (synchronised runs):", ""]
        names = sorted({k for r in ops for k in r["ops_s_per_step"]})
        out.append("| case | precision | " + " | ".join(names) + " |")
        out.append("|" + "---|" * (len(names) + 2))
        for r in ops:
            out.append(f"| {r['case']} | {r['precision']} | " + " | ".join(
                f"{1e3 * r['ops_s_per_step'].get(k, 0.0):.3f}" for k in names) + " |")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budget", type=float, default=480.0, help="seconds for everything (default 480)")
    ap.add_argument("--out", default=os.environ.get("OUT") or os.path.join(ROOT, "docs", "runs", "gpu_check"))
    ap.add_argument("--sizes", default="1,4,16", help="3-D dam break sizes in M particles")
    ap.add_argument("--smoke", action="store_true", help="tiny cases, a few steps (checks the script)")
    ap.add_argument("--no-tests", action="store_true")
    a = ap.parse_args(argv)
    t_start = time.perf_counter()
    left = lambda: a.budget - (time.perf_counter() - t_start)   # noqa: E731
    os.makedirs(a.out, exist_ok=True)
    report = {"environment": environment()}
    print(json.dumps(report["environment"], indent=1), flush=True)
    if not a.no_tests:
        report["tests"] = run_tests(min(150.0, max(left() * 0.35, 30.0)))
        print("tests:", report["tests"]["rc"], "\n".join(report["tests"]["tail"]), flush=True)
    rows = []
    steps, prof = (3, 1) if a.smoke else (20, 5)
    plan = []
    if a.smoke:
        plan += [("CaseDambreak 3-D (smoke)", DAMBREAK3D, 0.04, "float32", "cuda"),
                 ("CaseDambreakVal2D (smoke)", os.path.join(ROOT, "cases", "dambreak2d.xml"), 0.1, "float64", "cuda"),
                 ("CSM3", os.path.join(ROOT, "cases", "csm3.xml"), None, "float64", "cuda")]
    else:
        for prec in ("float32", "float64"):
            plan += [("CaseDambreakVal2D", os.path.join(ROOT, "cases", "dambreak2d.xml"), None, prec, "cuda"),
                     ("CSM3", os.path.join(ROOT, "cases", "csm3.xml"), None, prec, "cuda"),
                     ("FSI dam break 2-D", os.path.join(ROOT, "cases", "dambreak_fsi2d.xml"), None, prec, "cuda"),
                     ("CaseDambreak 3-D", DAMBREAK3D, None, prec, "cuda")]
        plan += [("CaseDambreak 3-D", DAMBREAK3D, None, "float64", "cpu")]
        for m in (float(s) for s in a.sizes.split(",") if s):
            for prec in ("float32", "float64"):
                plan.append((f"CaseDambreak 3-D ~{m:g} M", DAMBREAK3D, dp_for(m), prec, "cuda"))
    for label, path, dp, prec, be in plan:
        if left() < 30:
            rows.append({"case": label, "backend": be, "precision": prec, "error": "skipped: time budget spent"})
            continue
        try:
            rows.append(time_case(label, path, dp=dp, precision=prec, backend=be, steps=steps, profile_steps=prof))
        except Exception as exc:   # one failing case must not lose the others' numbers
            rows.append({"case": label, "backend": be, "precision": prec, "error": f"{type(exc).__name__}: {exc}"[:200]})
        print(table(rows[-1:]).splitlines()[2], flush=True)
        report["rows"] = rows
        with open(os.path.join(a.out, "gpu_check.json"), "w") as fh:
            json.dump(report, fh, indent=1, default=str)
    text = table(rows)
    card = report["environment"].get("card")
    md = f"# GPU check on {card}\n\n{text}\n"
    with open(os.path.join(a.out, "gpu_check.md"), "w") as fh:
        fh.write(md)
    print(md)
    return 0 if not any("error" in r and "skipped" not in r["error"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
