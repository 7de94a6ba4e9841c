"""``sphflex study``: run every point of a study's grid as an ordinary ``sphflex run``, then
tabulate and plot what each metric's accuracy cost.

Each run is one ``sphflex run`` process (the same command whichever executor runs it, and the
line a SLURM array task executes), in ``OUT/runs/<NNN>_<params>``. A run is skipped when its
``run.json`` says it finished to the study's ``tmax``, continued with ``--resume`` when it has a
checkpoint, and started afresh otherwise. ``OUT/study.json`` keeps, per run, the wall time of
every leg the study ran, so that a resumed run's cost is the sum of its legs.
"""
from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
import sys
import time
import warnings
from concurrent.futures import ThreadPoolExecutor, as_completed

from ..errors import CaseError
from ..io.atomic import write_text, writable_dir
from .report import read_run_json, summary_rows, write_report
from .spec import OPTIONS

EXECUTORS = ("local", "dask", "slurm")
CLUSTER_HINT = 'install the cluster extras: pip install "sphflex[cluster]"'


# ------------------------------------------------------------------------------------ the case


def prepare_case(study, out_dir, write=True):
    """The case file the runs use: the study's case, or an edited copy in ``OUT/case/`` when the
    study sets constants or adds probes (:func:`sphflex.cases.edit.edited_case`, written atomically; with
    ``write=False`` only checked and named)."""
    if not study.constants and not study.probes and not study.flexstruc:
        return study.case
    from ..cases.edit import edited_case

    text = edited_case(study.case, study.constants, study.probes, origin=f"{study.path}: [case]",
                       flexstruc=study.flexstruc)
    folder = os.path.join(out_dir, "case")
    path = os.path.join(folder, os.path.basename(study.case))
    if write:
        os.makedirs(folder, exist_ok=True)
        write_text(path, text)
    return path


# ------------------------------------------------------------------------------------ the runs


def _state(run_dir, tmax):
    """"finished", "unstable", "interrupted" (a checkpoint to resume from), "failed", or "new"."""
    meta = os.path.join(run_dir, "run.json")
    info = None
    if os.path.exists(meta):
        try:
            with open(meta, encoding="utf-8") as fh:
                info = json.load(fh)
        except (OSError, ValueError):
            info = None
    if info and info.get("status") == "finished" and abs(float(info.get("tmax", -1)) - tmax) <= 1e-9 * max(1, tmax):
        return "finished"
    if info and info.get("status") == "unstable":
        return "unstable"       # it would go unstable again: reported, not rerun (--overwrite reruns it)
    if os.path.exists(os.path.join(run_dir, "restart.h5")):
        return "interrupted"
    if os.path.isdir(run_dir) and os.listdir(run_dir):
        return "failed"
    return "new"


def run_words(study, case_path, point, run_dir, resume):
    """The ``sphflex run`` arguments of one point (without the program)."""
    words = ["run", case_path, "--out", run_dir, "--tmax", repr(study.tmax), "--tout", repr(study.tout),
             "--threads", str(study.threads)]
    if not study.vtk:
        words.append("--no-vtk")
    variables = dict(study.fixed_vars)
    variables.update(point.var_items())
    for k, v in variables.items():
        words += ["--var", f"{k}={v}"]
    for k in OPTIONS:
        if k in point.params:
            words += [f"--{k}", str(point.params[k])]
    words.append("--resume" if resume else "--overwrite")
    return words


def _program():
    """How this Python runs ``sphflex`` (the same interpreter and package as the study)."""
    return [sys.executable, "-m", "sphflex.cli"]


def execute(task):
    """Run one task (a dict: ``words``, ``log``); returns ``{returncode, seconds, error}``.
    A top-level function, so that a Dask worker can run it too."""
    t0 = time.perf_counter()
    os.makedirs(os.path.dirname(task["log"]), exist_ok=True)
    with open(task["log"], "w", encoding="utf-8") as log:
        p = subprocess.run(_program() + task["words"], stdout=log, stderr=subprocess.PIPE, text=True)
        log.write(p.stderr)
    err = [ln for ln in p.stderr.splitlines() if ln.startswith("sphflex: error:")]
    return {"returncode": p.returncode, "seconds": time.perf_counter() - t0,
            "error": err[-1][len("sphflex: error: "):] if err else (p.stderr.strip().splitlines() or [""])[-1]}


def _local(tasks, jobs, done):
    with ThreadPoolExecutor(max_workers=jobs) as pool:      # each thread waits on its run's process
        futures = {pool.submit(execute, t): t for t in tasks}
        for fut in as_completed(futures):
            done(futures[fut], fut.result())


def _dask(tasks, jobs, study, scheduler, done):
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise CaseError(f"--executor dask needs dask.distributed: {CLUSTER_HINT}") from None
    cluster = None
    if scheduler:
        client = Client(scheduler)
    elif "jobqueue" in study.dask:
        cluster = jobqueue_cluster(study.dask["jobqueue"])
        cluster.scale(jobs)
        client = Client(cluster)
    else:
        cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        futures = {client.submit(execute, t, key=f"sphflex-{study.name}-{t['name']}", pure=False): t for t in tasks}
        for fut in as_completed(list(futures)):
            done(futures[fut], fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def jobqueue_cluster(section):
    """A dask-jobqueue cluster from a study file's ``[dask.jobqueue]`` (``kind`` and its keywords)."""
    try:
        import dask_jobqueue
    except ImportError:
        raise CaseError(f"[dask.jobqueue] needs dask-jobqueue: {CLUSTER_HINT}") from None
    kw = dict(section)
    kind = kw.pop("kind")
    cls = {"slurm": "SLURMCluster", "pbs": "PBSCluster", "sge": "SGECluster", "lsf": "LSFCluster"}[kind]
    return getattr(dask_jobqueue, cls)(**kw)


def _done_line(task, res):
    if res["returncode"] == 0:
        return f"  done   {task['name']}  ({res['seconds']:.1f} s)"
    return f"  FAILED {task['name']}  (exit {res['returncode']}): {res['error']}"


def slurm_script(study, tasks, out_dir, jobs=None):
    """The text of a SLURM job array script: one array task per run, each line of ``tasks.txt``
    a ``sphflex run`` command."""
    s = study.slurm
    lines = ["#!/bin/bash", f"#SBATCH --job-name=sphflex-{study.name}",
             f"#SBATCH --array=0-{len(tasks) - 1}" + (f"%{s.get('max_parallel', jobs)}" if s.get("max_parallel", jobs)
                                                       else ""),
             f"#SBATCH --cpus-per-task={study.threads}", "#SBATCH --ntasks=1",
             f"#SBATCH --output={os.path.join(out_dir, 'logs', 'slurm_%a.log')}"]
    for key, flag in (("time", "time"), ("partition", "partition"), ("account", "account"), ("mem", "mem"),
                      ("qos", "qos")):
        if key in s:
            lines.append(f"#SBATCH --{flag}={s[key]}")
    for extra in s.get("extra", []):
        lines.append(f"#SBATCH {extra}")
    tasks_file = os.path.join(out_dir, "slurm", "tasks.txt")
    lines += ["set -euo pipefail", f"export OMP_NUM_THREADS={study.threads}",
              f"line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {shlex.quote(tasks_file)})",
              "eval \"$line\"", ""]
    return "\n".join(lines), "".join(" ".join(shlex.quote(w) for w in ["sphflex"] + t["words"]) + "\n" for t in tasks)


# ------------------------------------------------------------------------------------ the study


def run_study(study, out_dir=None, executor="local", jobs=None, resume=False, overwrite=False, report_only=False,
              dry_run=False, scheduler=None, echo=None):
    """Run (or continue, or only report) a study; returns the report (see :mod:`.report`)."""
    say = echo or (lambda text: None)
    if executor not in EXECUTORS:
        raise CaseError(f"--executor {executor!r}", accepted=EXECUTORS)
    out_dir = out_dir or f"{study.name}_study"
    points = study.points()
    cores = os.cpu_count() or 1
    if jobs is None:
        jobs = max(1, cores // study.threads)
    if jobs < 1:
        raise CaseError(f"--jobs {jobs}: expected 1 or more")
    meta_path = os.path.join(out_dir, "study.json")
    exists = os.path.isdir(out_dir) and bool(os.listdir(out_dir))
    if exists and not (resume or overwrite or report_only or dry_run):
        raise CaseError(f"{out_dir} holds a study already: --resume continues it (finished runs are kept), "
                        "--overwrite starts it again, --report only tabulates it")
    if report_only and not os.path.isdir(out_dir):
        raise CaseError(f"--report: no study in {out_dir}")
    if overwrite and exists and not report_only and not dry_run:
        if not os.path.exists(meta_path):
            raise CaseError(f"--overwrite: {out_dir} is not a study folder (no study.json); not removing it")
        shutil.rmtree(out_dir)
    if not dry_run:
        writable_dir(out_dir)
    meta = {"study": study.name, "file": os.path.abspath(study.path), "legs": {}}
    if os.path.exists(meta_path):
        with open(meta_path, encoding="utf-8") as fh:
            old = json.load(fh)
        meta["legs"] = old.get("legs", {})
        meta["starts"] = old.get("starts", {})
    case_path = prepare_case(study, out_dir, write=not dry_run)

    tasks, skipped = [], []
    for p in points:
        run_dir = os.path.join(out_dir, "runs", p.name)
        state = _state(run_dir, study.tmax)
        if report_only:
            continue
        if state in ("finished", "unstable"):
            skipped.append((p.name, state))
            continue
        words = run_words(study, case_path, p, run_dir, resume=(state == "interrupted"))
        tasks.append({"name": p.name, "words": words, "log": os.path.join(out_dir, "logs", f"{p.name}.log"),
                      "state": state})
        if not dry_run and executor != "slurm":
            # where this leg's rows will start in the run's summary.csv (the report splits the legs there)
            meta.setdefault("starts", {}).setdefault(p.name, [])
            start = summary_rows(run_dir) if state == "interrupted" else 0
            meta["starts"][p.name] = [x for x in meta["starts"][p.name] if x < start] + [start]
    if not report_only:
        n_busy = min(jobs, max(1, len(tasks))) * study.threads
        if executor == "local" and n_busy > cores:
            warnings.warn(f"--jobs {jobs} x {study.threads} thread(s) per run = {n_busy} > {cores} cores: the runs "
                          "will slow each other down and their wall times will not be comparable", stacklevel=2)
            say(f"warning: --jobs {jobs} x {study.threads} thread(s) per run = {n_busy} > {cores} cores")
        say(f"study {study.name}: {len(points)} run(s); {sum(st == 'finished' for _, st in skipped)} finished already, "
            + (f"{sum(st == 'unstable' for _, st in skipped)} unstable (not rerun; --overwrite reruns them), "
               if any(st == "unstable" for _, st in skipped) else "")
            + f"{sum(t['state'] == 'interrupted' for t in tasks)} to resume, "
            f"{sum(t['state'] != 'interrupted' for t in tasks)} to start; executor {executor}, {jobs} at a time")

    if executor == "slurm" and tasks and not report_only:
        script, lines = slurm_script(study, tasks, os.path.abspath(out_dir), jobs)
        if dry_run:
            say(script)
            say("# tasks.txt:\n" + lines)
            return {"script": script, "tasks": lines}
        os.makedirs(os.path.join(out_dir, "slurm"), exist_ok=True)
        os.makedirs(os.path.join(out_dir, "logs"), exist_ok=True)
        write_text(os.path.join(out_dir, "slurm", "tasks.txt"), lines)
        write_text(os.path.join(out_dir, "slurm", "array.sh"), script)
        _save_meta(meta_path, meta)
        sbatch = shutil.which("sbatch")
        if sbatch is None:
            raise CaseError(f"--executor slurm: no sbatch on this machine; the job script is "
                            f"{os.path.join(out_dir, 'slurm', 'array.sh')} (submit it on the cluster, then "
                            f"`sphflex study {study.path} --out {out_dir} --report`)")
        p = subprocess.run([sbatch, os.path.join(out_dir, "slurm", "array.sh")], capture_output=True, text=True)
        if p.returncode:
            raise CaseError(f"sbatch failed: {p.stderr.strip() or p.stdout.strip()}")
        say(p.stdout.strip())
        say(f"when the array has finished: sphflex study {study.path} --out {out_dir} --report")
        return {"submitted": p.stdout.strip(), "tasks": lines}
    if dry_run:
        for t in tasks:
            say(" ".join(shlex.quote(w) for w in ["sphflex"] + t["words"]))
        return {"tasks": tasks}

    def done(task, res):
        """A run ended: say so and record the leg in study.json at once (a killed study keeps it)."""
        say(_done_line(task, res))
        leg = {"seconds": res["seconds"], "returncode": res["returncode"],
               "error": res["error"] if res["returncode"] else None}
        info = read_run_json(os.path.join(out_dir, "runs", task["name"]))
        if res["returncode"] == 0 and info:
            tm = info.get("timings", {})
            leg.update(loop_s=tm.get("loop_s"), compile_s=tm.get("compile_s"), total_s=tm.get("total_s"))
        meta["legs"].setdefault(task["name"], []).append(leg)
        _save_meta(meta_path, meta)

    if not report_only:
        _save_meta(meta_path, meta)
        if tasks:
            (_local(tasks, jobs, done) if executor == "local" else _dask(tasks, jobs, study, scheduler, done))
    return write_report(study, out_dir, points, meta, echo=say)


def _save_meta(path, meta):
    write_text(path, json.dumps(meta, indent=1))
