"""``sphflex run``: load a case, build its scene, advance it, write the run directory."""
from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

from . import __version__
from .cases import load_case
from .cases.model import Case, ParticleSet
from .errors import CaseError, RunUnstable, SphflexError, Where


def open_case(path, dp=None, variables=None) -> Case:
    """A ``*_Def.xml`` (particles generated now) or a ``gencase`` ``.h5`` output."""
    if path.endswith((".h5", ".hdf5")):
        from .io.hdf5 import drawn_of, read_particles

        if not os.path.exists(path):
            raise CaseError("particle file not found", Where(file=path))
        if dp is not None or variables:
            raise CaseError("--dp and --var apply to XML cases, not to generated .h5 files", Where(file=path))
        try:
            attrs, arrays, cj, cx = read_particles(path)
        except (OSError, KeyError) as exc:
            raise CaseError(f"not a sphflex particle file: {exc}", Where(file=path)) from None
        if cj is None:
            raise CaseError("the particle file holds no case (/case/json)", Where(file=path))
        ps = ParticleSet(pos=arrays["pos"], vel=arrays["vel"], rho=arrays["rho"], mass=arrays["mass"],
                         mk=arrays["mk"], type=arrays["type"], drawn=drawn_of(arrays))
        return Case.from_dict(cj, xml=cx or "", particles=ps)
    return load_case(path, dp=dp, variables=variables)


def _git_revision():
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=5)
        if out.returncode == 0:
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                                   capture_output=True, text=True, timeout=5).stdout.strip()
            return out.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return None


def _hms(seconds):
    if not np.isfinite(seconds):
        return "-"
    s = int(round(seconds))
    return f"{s // 3600:02d}:{s % 3600 // 60:02d}:{s % 60:02d}"


def check_times(tmax=None, tout=None):
    """Refuse a ``--tmax`` or ``--tout`` that is not a positive number of seconds."""
    for name, v in (("--tmax", tmax), ("--tout", tout)):
        if v is not None and not float(v) > 0:      # also NaN
            raise CaseError(f"{name} must be positive, got {v:g}")


def finished_time(out_dir):
    """The simulated time of the checkpoint in ``out_dir`` (None if it has none)."""
    import h5py

    from .io import checkpoint

    try:
        with h5py.File(os.path.join(out_dir, checkpoint.NAME), "r") as f:
            return float(f.attrs["time"])
    except (OSError, KeyError):
        return None


PART_HEADER = (f"{'Part':>5} {'Time [s]':>11} {'Steps':>9} {'Particles':>10} {'Excluded':>9} "
               f"{'dt min..max [s]':>21} {'wall/sim-s':>11} {'ETA':>9}")


def run(case, out_dir, tmax=None, tout=None, threads=None, precision="float64", backend="cpu",
        overwrite=False, vtk=True, hdf5=True, echo=print, progress=None, substeps=None, resume=False,
        vtk_every=1, vtk_only=None, compress="none", release_particles=False):
    """Run a case and write its run directory. Returns the run summary (also in run.json).

    ``release_particles``: once the simulation is built, drop the case's generated positions,
    velocities and densities (``case.particles.pos``, ``vel``, ``rho`` become None; the run
    needs only their masses, mk and types after that): 56 B per particle less for the whole run.
    For callers that do not use the case afterwards (``sphflex run``).

    ``resume`` continues the run in ``out_dir`` from its checkpoint (``restart.h5``, written
    after every output) up to ``tmax``: the same steps as an uninterrupted run, appended to
    its log, tables, gauges, probes and snapshots.

    ``substeps`` replaces the case's ``FlexStrucSubsteps`` (structure sub-steps per fluid step:
    1 one rate, N at most N, 0 as many as needed).

    ``vtk_every``, ``vtk_only`` and ``compress`` choose which snapshots get a VTK file, which
    particles it holds and the HDF5 snapshots' compression (:class:`~sphflex.io.runio.RunWriter`).

    A resumed run that already reached ``tmax`` does nothing: it says so through ``echo`` and
    returns the run's ``run.json`` content with ``"nothing_to_do": True``.

    Raises :class:`~sphflex.errors.RunUnstable` (after writing the offending state) when the
    simulation blows up.
    """
    from .gencase import report_text
    from .io import checkpoint
    from .io.runio import RunWriter, check_options, check_out_dir
    from .solver.backend import get_backend

    be = get_backend(backend)
    if substeps is not None:
        if int(substeps) < 0:
            raise CaseError(f"--substeps must be 0 (automatic) or a positive count, not {substeps}")
        import dataclasses

        case = dataclasses.replace(case, parameters={**case.parameters, "FlexStrucSubsteps": int(substeps)})
    p = case.parameters
    check_times(tmax, tout)
    tmax_from = "--tmax" if tmax is not None else "TimeMax"
    tmax = float(tmax if tmax is not None else (p["TimeMax"] or 0.0))
    tout = float(tout if tout is not None else (p["TimeOut"] or tmax))
    if not tmax > 0:
        what = "has no TimeMax" if not p["TimeMax"] else f"has TimeMax {p['TimeMax']:g}"
        raise CaseError(f"no simulated time: the case {what}; give --tmax", Where(file=case.source))
    if not tout > 0:
        raise CaseError(f"TimeOut must be positive, got {tout:g}; give --tout", Where(file=case.source))
    restart = os.path.join(out_dir, checkpoint.NAME)
    if resume and not os.path.exists(restart):
        raise CaseError(f"nothing to resume: {out_dir} has no {checkpoint.NAME} (written after every output "
                        "of a run)", Where(file=restart))
    if resume and overwrite:
        raise CaseError("--resume continues a run directory; --overwrite would clear it")
    if resume:
        t_done = finished_time(out_dir)
        if t_done is not None and t_done >= tmax * (1.0 - 1e-9):
            echo(f"nothing to do: the run in {out_dir} already reached t = {t_done:.6g} s ({tmax_from} "
                 f"{tmax:g} s); give a larger --tmax to continue it")
            try:
                done = summary_json(os.path.join(out_dir, "run.json"))
            except (OSError, ValueError):
                done = {"time": t_done}
            return {**done, "nothing_to_do": True}
    # the output is checked before the (slow) simulation is built; nothing is written yet
    check_out_dir(out_dir, overwrite, resume)
    check_options(case, vtk_every, vtk_only, compress)
    fingerprint = checkpoint.case_fingerprint(case)
    t_start = time.perf_counter()
    sim = be.simulation(case, precision=precision, threads=threads)
    from .solver.gauges import GaugeSystem
    from .solver.probes import ProbeSystem

    gauges = GaugeSystem(case, sim)
    probes = ProbeSystem(case, sim)
    w = RunWriter(out_dir, case, overwrite=overwrite, vtk=vtk, hdf5=hdf5, append=resume, vtk_every=vtk_every,
                  vtk_only=vtk_only, compress=compress)
    info = {
        "sphflex": __version__, "case": case.name, "source": case.source, "backend": be.name,
        "precision": sim.precision, "threads": sim.threads, "threading_layer": None,
        "git_revision": _git_revision(), "python": sys.version.split()[0], "platform": platform.platform(),
        "versions": _versions(), "tmax": tmax, "tout": tout, "particles": case.np,
        "dim": int(case.constants.dim), "dp": float(case.constants.dp),
        "scene": [o.name for o in sim.scene.operators], "status": "running",
        "output": {"vtk": vtk, "vtk_every": int(vtk_every), "vtk_only": list(vtk_only or ()), "compress": compress},
    }
    if resume:
        part0, next_out0 = checkpoint.load(restart, sim, gauges, probes, w, fingerprint)
        info["resumed_from"] = {"time": sim.time, "step": sim.nstep, "part": part0}
        w.log("")
        w.log(f"RESUMED from {checkpoint.NAME}: part {part0}, t = {sim.time:.9g} s, step {sim.nstep}")
    w.log(f"sphflex {__version__} run of {case.name} ({case.source})")
    w.log(f"backend {be.name}, {sim.threads} thread(s), {sim.precision}, TimeMax {tmax:g} s, TimeOut {tout:g} s")
    w.log("")
    w.log(report_text(case))
    w.log("")
    w.log("Scene plan:")
    w.log(sim.scene.plan())
    w.log("")
    w.log(PART_HEADER)
    echo(f"{case.name}: {case.np} particles, {be.name} backend, {sim.threads} thread(s), {sim.precision}")
    echo("Scene plan:\n" + sim.scene.plan())
    echo(PART_HEADER)
    if release_particles:
        ps = case.particles
        ps.pos = ps.vel = ps.rho = None
    part = part0 if resume else 0
    t_leg = sim.time        # 0, or where a resumed run starts
    info["t_leg_start"] = t_leg
    dts = []
    wall_parts = []
    t_loop = time.perf_counter()
    first_step_s = None
    step_times = []
    after_first = None      # (wall, sim time) once the first (compiling) step is done

    def emit_part(k, t, suffix=""):
        arrays = sim.snapshot()
        w.part(k, t, sim.nstep, arrays, suffix=suffix)
        gauges_files = gauges.write(out_dir)
        probes.write(out_dir)
        for row in sim.structure_rows():
            w.table(f"structure_mk{row.pop('mk')}.csv", row)
        now = time.perf_counter()
        wall = now - t_loop
        # this run's (leg's) rate, without the first step: it holds the compilation
        per = ((now - after_first[0]) / (t - after_first[1]) if after_first is not None and t > after_first[1]
               else float("nan"))
        dtr = f"{min(dts):.3e}..{max(dts):.3e}" if dts else "-"
        excl = sim.excluded["pos"] + sim.excluded["rho"]
        line = (f"{k:>5d} {t:>11.6f} {sim.nstep:>9d} {len(arrays['id']):>10d} {excl:>9d} {dtr:>21} "
                f"{per:>11.4g} {_hms((tmax - t) * per):>9}")
        w.log(line + suffix)
        echo(line + suffix)
        w.summary({"part": k, "time": t, "steps": sim.nstep, "particles": len(arrays["id"]),
                   "fluid": sim.nfluid, "excluded_pos": sim.excluded["pos"],
                   "excluded_rho": sim.excluded["rho"], "dt_min": min(dts) if dts else "",
                   "dt_max": max(dts) if dts else "", "wall_s": wall, "wall_per_sim_s": per})
        wall_parts.append(wall)
        dts.clear()
        return gauges_files

    try:
        if resume:
            next_out = next_out0
        else:
            gauges.measure(0.0)
            probes.record(0.0, 0, force=True)
            emit_part(0, 0.0)
            next_out = tout
            checkpoint.save(restart, sim, gauges, probes, w, 0, next_out, fingerprint)
        eps = 1e-9 * tmax
        while sim.time < tmax - eps:
            t_stop = min(next_out, tmax, gauges.next_time(), probes.next_time())
            max_steps = 1 if gauges.every_step else probes.steps_to_next(sim.nstep)
            if first_step_s is None:
                max_steps = 1       # the first call is one step: it holds the compilation, timed apart
                echo("compiling kernels (or loading them from the cache) ...")
            ts = time.perf_counter()
            n, lo, hi = sim.advance(t_stop, max_steps)
            te = time.perf_counter() - ts
            if n:
                if first_step_s is None:
                    first_step_s = te
                    after_first = (time.perf_counter(), sim.time)
                    echo(f"kernels ready in {te:.2f} s (first step: compilation or cache loading)")
                    w.log(f"first step {te:.3f} s: compilation or cache loading, left out of wall/sim-s and ETA")
                else:
                    step_times.append(te / n)
                dts.extend((lo, hi))
            if len(gauges):
                gauges.measure(sim.time)
            if len(probes):
                probes.record(sim.time, sim.nstep)
            if progress is not None:
                progress(sim.time, tmax)
            if sim.time >= next_out - eps or sim.time >= tmax - eps:
                part += 1
                emit_part(part, sim.time)
                while next_out <= sim.time + eps:
                    next_out += tout
                checkpoint.save(restart, sim, gauges, probes, w, part, next_out, fingerprint)
        if len(probes):
            probes.record(sim.time, sim.nstep, force=True)     # every probe ends at the end of the run
            probes.write(out_dir)
        status = "finished"
    except RunUnstable as exc:
        status = "unstable"
        part += 1
        try:
            emit_part(part, sim.time, suffix="_unstable")
        finally:
            w.log("")
            w.log(f"STOPPED: {exc}")
            info.update(status=status, error=str(exc), unstable=getattr(sim, "unstable", None))
            _finish(w, info, sim, t_start, t_loop, first_step_s, step_times, part)
        raise
    except BaseException as exc:
        info.update(status="interrupted" if isinstance(exc, KeyboardInterrupt) else "failed",
                    error=str(exc) if isinstance(exc, SphflexError) else repr(exc))
        try:
            w.log(f"STOPPED: {info['error']}")
            ck = _checkpoint_part(restart)
            w.log(f"{checkpoint.NAME} holds the state of part {ck}: continue with --resume" if ck is not None
                  else f"no {checkpoint.NAME} was written: start again with --overwrite")
            _finish(w, info, sim, t_start, t_loop, first_step_s, step_times, part)
        except SphflexError:        # a full disk: what could be written is there, the first error counts
            w.close()
        raise
    info["status"] = status
    summary = _finish(w, info, sim, t_start, t_loop, first_step_s, step_times, part)
    echo(f"finished: {sim.nstep} steps in {summary['timings']['loop_s']:.2f} s "
         f"({summary['timings']['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s); output in {out_dir}")
    return summary


def _finish(w, info, sim, t_start, t_loop, first_step_s, step_times, parts):
    from .solver._numba import threading_layer, wait_policy

    now = time.perf_counter()
    loop = now - t_loop
    med = float(np.median(step_times)) if step_times else 0.0
    n = sim.case.np
    legsteps = sim.nstep - info.get("resumed_from", {}).get("step", 0)     # the steps this run took
    info["threading_layer"] = threading_layer()
    info["omp_wait_policy"] = wait_policy() if info["threading_layer"] == "omp" else None
    info["steps"] = sim.nstep
    info["time"] = sim.time
    info["parts"] = parts
    info["excluded"] = dict(sim.excluded)
    inout = getattr(sim, "inout_state", None)
    if inout:       # inlet/outlet zones: particles made, removed, released, converted; next id
        info["inout"] = dict(inout, fluid_now=int(sim.nfluid), fluid_start=int(sim.nfluid0))
    if getattr(sim, "scene", None) is not None and sim.scene.shifting:
        info["shifting"] = {"mode": sim.scene.shifting, "max_shift_dp": float(sim.shift_max)}
    if getattr(sim, "coupled", False):
        total, steps = sim.substep_stats
        info["structure_substeps"] = {"setting": sim.substeps, "total": total,
                                      "mean": total / steps if steps else 0.0}
    compile_s = max((first_step_s or 0.0) - med, 0.0)
    info["timings"] = {
        "total_s": now - t_start, "setup_s": t_loop - t_start, "loop_s": loop,
        "first_step_s": first_step_s,
        # the first step less a typical step: compilation (a cold numba cache) or cache loading
        "compile_s": compile_s,
        "compile_s_estimate": compile_s,
        "median_step_s": med,
        "particle_steps_per_s": n * legsteps / loop if loop > 0 else 0.0,
        # without the first step's compilation, as the PART lines' wall/sim-s
        "wall_per_sim_s": ((loop - (first_step_s or 0.0)) / (sim.time - info["t_leg_start"])
                           if sim.time > info["t_leg_start"] else None),
        "sections_s": dict(sim.timers),
        # seconds per operator of the scene plan (on a GPU: launch time unless synchronised)
        "operators_s": dict(sim.op_timers),
        "dt_min_clamped": sim.integrator.dt_min_hits,
    }
    w.log("")
    w.log(f"{info['status']}: {sim.nstep} steps, t = {sim.time:.6g} s, loop {loop:.3f} s, "
          f"first step {first_step_s or 0:.3f} s (includes compilation or cache loading: about {compile_s:.3f} s)")
    w.run_json(info)
    w.close()
    return info


def _versions():
    import numba

    import numpy

    out = {"numpy": numpy.__version__, "numba": numba.__version__}
    for mod in ("h5py", "vtk", "lxml", "scipy"):
        try:
            out[mod] = __import__(mod).__version__
        except Exception:  # pragma: no cover
            pass
    return out


def _checkpoint_part(path):
    import h5py

    try:
        with h5py.File(path, "r") as f:
            return int(f.attrs["part"])
    except (OSError, KeyError):
        return None


def summary_json(path):
    with open(path) as fh:
        return json.load(fh)
