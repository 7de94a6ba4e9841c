"""Speed on a machine that is doing something else: threading layers and wait policies.

    python benchmarks/threads_busy.py [--tmax 0.05] [--timeout 200] [--no-write] [--only "NAME;NAME"]
                                      [--threads 1,2] [--loads 0,1,2,S]

Runs the quick-start case (``cases/dambreak2d.xml``, 21,001 particles, to ``--tmax``) in its own
process for every threading set-up below, with 1 and 2 threads, on an idle machine, beside one
and two busy processes (each a single-threaded Python loop that never sleeps, as another user's
job would be) and beside a second sphflex run of the same case with the same set-up and two
threads (load ``S``: two jobs on one node). The time is the run's time loop less its first step (which holds the
compilation or the cache load), from ``run.json``. A run that passes ``--timeout`` is stopped and
reported as ``>timeout``. Prints the table and writes it into docs/performance.md
("busy-machine" section). Run it on an otherwise quiet machine.

Set-ups: the numba threading layer (``omp``: GNU OpenMP; ``workqueue``: numba's own;
``tbb``: Intel TBB, only if ``pip install tbb`` gave a usable libtbb) and for OpenMP the wait
policy (``OMP_WAIT_POLICY``: ``active`` spins at every barrier, ``passive`` sleeps at once; unset
is libgomp's default: spin up to ``GOMP_SPINCOUNT`` iterations, then sleep).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from _report import ROOT, machine, replace_section  # noqa: E402

CASE = os.path.join(ROOT, "cases", "dambreak2d.xml")

#: name -> environment; "sphflex default" is what a user gets with no variable set
SETUPS = {
    "sphflex default": {},
    "omp, libgomp default wait": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": None},
    "omp, OMP_WAIT_POLICY=active": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": "active"},
    "omp, OMP_WAIT_POLICY=passive": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": "passive"},
    "omp, GOMP_SPINCOUNT=10000": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": None,
                                  "GOMP_SPINCOUNT": "10000"},
    "workqueue": {"NUMBA_THREADING_LAYER": "workqueue"},
    "tbb": {"NUMBA_THREADING_LAYER": "tbb"},
}

BUSY = "while True:\n    pass\n"


def start_sphflex_beside(env_over, tmp):
    """A second run of the same case with the same set-up and 2 threads (two jobs on one node)."""
    env = _env(env_over)
    cmd = [sys.executable, "-m", "sphflex.cli", "run", CASE, "--out", os.path.join(tmp, "beside"), "--tmax", "10",
           "--no-vtk", "--threads", "2", "--overwrite"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp)
    time.sleep(4.0)         # past its cache load, into its time loop
    return proc


def _env(env_over):
    env = dict(os.environ)
    for k in ("NUMBA_THREADING_LAYER", "OMP_WAIT_POLICY", "GOMP_SPINCOUNT", "SPHFLEX_WAIT_POLICY"):
        env.pop(k, None)
    for k, v in env_over.items():
        if v is not None:
            env[k] = v
    return env


def tbb_usable() -> bool:
    out = subprocess.run([sys.executable, "-c", "from numba.np.ufunc import tbbpool"], capture_output=True)
    return out.returncode == 0


def one_run(env_over, threads, tmax, timeout):
    """Loop time less the first step [s] of one run in its own process, or None past the timeout."""
    env = _env(env_over)
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        cmd = [sys.executable, "-m", "sphflex.cli", "run", CASE, "--out", out, "--tmax", str(tmax),
               "--no-vtk", "--threads", str(threads)]
        try:
            subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=timeout,
                           check=True, cwd=tmp)
        except subprocess.TimeoutExpired:
            return None, None, None
        info = json.load(open(os.path.join(out, "run.json")))
    tm = info["timings"]
    first = tm.get("compile_s", tm.get("first_step_s")) or 0.0
    return tm["loop_s"] - (tm.get("first_step_s") or 0.0), info.get("threading_layer"), first


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tmax", type=float, default=0.05)
    ap.add_argument("--timeout", type=float, default=200.0)
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--only", default=None, help="set-up names separated by ';' (default: all)")
    ap.add_argument("--threads", default="1,2", help="thread counts to measure (default: 1,2)")
    ap.add_argument("--loads", default="0,1,2,S",
                    help="loads: 0, 1, 2 busy loops, S another sphflex run beside (default: 0,1,2,S)")
    a = ap.parse_args(argv)
    a.loads = [x if x == "S" else int(x) for x in a.loads.split(",")]
    setups = dict(SETUPS)
    if not tbb_usable():
        setups.pop("tbb")
        print("tbb: no usable libtbb (pip install tbb), not measured")
    if a.only:
        keep = [s.strip() for s in a.only.split(";")]
        setups = {k: v for k, v in setups.items() if k in keep}
    # warm the cache once, so no run below compiles
    one_run({}, 1, 0.002, a.timeout)
    rows = []
    for name, env in setups.items():
        for threads in [int(x) for x in a.threads.split(",")]:
            res = {}
            for nbusy in a.loads:
                with tempfile.TemporaryDirectory() as side:
                    if nbusy == "S":
                        hogs = [start_sphflex_beside(env, side)]
                    else:
                        hogs = [subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(nbusy)]
                    try:
                        time.sleep(0.5)
                        r = one_run(env, threads, a.tmax, a.timeout)
                    finally:
                        for h in hogs:
                            h.kill()
                            h.wait()
                res[nbusy] = r[0]
                layer = r[1] or res.get("layer")
                res["layer"] = layer
                print(f"{name:32s} threads {threads} load {nbusy}: "
                      + (f"{r[0]:8.2f} s" if r[0] is not None else f">{a.timeout:.0f} s"), flush=True)
            rows.append((name, threads, res))
    ref = {t: res.get(0) for n, t, res in rows if n == "sphflex default"}

    def cell(x, base):
        if x == "-":
            return "-"
        if x is None:
            return f"> {a.timeout:.0f}"
        return f"{x:.2f} ({x / base:.1f}x)" if base else f"{x:.2f}"

    lines = [f"Machine: {machine()}. `cases/dambreak2d.xml` (21,001 particles) to t = {a.tmax:g} s, "
             "`--no-vtk`, every run in its own process; time loop less the first step (compile / cache "
             "load), in s, and in brackets against the same set-up idle. Busy process: a single-threaded "
             "Python loop that never sleeps. Produced by `python benchmarks/threads_busy.py`.", "",
             "| set-up | layer | threads | idle | beside 1 busy loop | beside 2 busy loops | beside a 2nd sphflex run (same set-up, 2 threads) |",
             "|---|---|---|---|---|---|---|"]
    for name, threads, res in rows:
        base = res.get(0)
        lines.append(f"| {name} | {res.get('layer') or '-'} | {threads} | {cell(res.get(0, '-'), None)} | "
                     f"{cell(res.get(1, '-'), base)} | {cell(res.get(2, '-'), base)} | {cell(res.get('S', '-'), base)} |")
    if ref:
        best_idle = min([v for n, t, r in rows for v in [r.get(0)] if isinstance(v, float)] or [float("nan")])
        lines += ["", f"Fastest idle run of any set-up: {best_idle:.2f} s; sphflex's default (2 threads) idle "
                      f"{ref.get(2, float('nan')):.2f} s."]
    text = "\n".join(lines)
    print()
    print(text)
    if not a.no_write:
        print("wrote", replace_section("performance.md", "busy-machine", text))


if __name__ == "__main__":
    main()
