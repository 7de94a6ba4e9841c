"""The ``sphflex`` command: thin click commands over plain functions.

Errors in the input print one message (file, line, element, what is accepted) and exit with a
non-zero code; no Python traceback reaches the user. ``SPHFLEX_DEBUG=1`` shows tracebacks of
unexpected internal errors.
"""
from __future__ import annotations

import errno
import functools
import os
import shlex
import sys

import click

from . import __version__
from .errors import EXIT_INPUT, CaseError, OutputError, RunUnstable, SphflexError

EXIT_INTERNAL = 70
#: system errors that are about the machine (a full or read-only disk, a path under a file),
#: not a bug in sphflex: reported in one line like a SphflexError
ENVIRONMENT_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.ENOTDIR}


def _silence_stdout():
    """Point stdout at /dev/null after its reader went away (``sphflex run ... | head``), so that
    later output, and Python's flush at exit, do not fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):       # no real file descriptor (an embedding application)
        pass


def _guard(fn):
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except SphflexError as exc:
            click.echo(f"sphflex: error: {exc}", err=True)
            sys.exit(exc.exit_code)
        except KeyboardInterrupt:
            click.echo("sphflex: interrupted", err=True)
            sys.exit(130)
        except BrokenPipeError:     # the reader of stdout went away (``| head``): not an error
            _silence_stdout()
            sys.exit(0)
        except OSError as exc:
            if exc.errno not in ENVIRONMENT_ERRNOS or os.environ.get("SPHFLEX_DEBUG"):
                raise
            where = f"{exc.filename}: " if isinstance(exc.filename, str) else ""
            click.echo(f"sphflex: error: {where}{os.strerror(exc.errno)}", err=True)
            sys.exit(EXIT_INPUT)
        except click.exceptions.Exit:
            raise
        except (click.ClickException, click.Abort):
            raise
        except Exception as exc:  # a bug: say so plainly, keep the traceback for developers
            if os.environ.get("SPHFLEX_DEBUG"):
                raise
            click.echo(f"sphflex: internal error: {type(exc).__name__}: {exc}\n"
                       "  (this is a bug in sphflex; run with SPHFLEX_DEBUG=1 for the traceback)", err=True)
            sys.exit(EXIT_INTERNAL)
    return wrapper


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="sphflex")
def main():
    """sphflex: flexible fluid-structure interaction with SPH, for DualSPHysics-style cases."""


case_arg = click.argument("case", type=click.Path(dir_okay=False))
dp_opt = click.option("--dp", type=float, default=None, help="particle spacing; replaces <definition dp> (GenCase -dp:)")
var_opt = click.option("--var", "variables", multiple=True, metavar="NAME=VALUE",
                       help="replace a case variable (GenCase -evars:); repeat for several")


@main.command()
@case_arg
@click.argument("outdir", type=click.Path(file_okay=False))
@dp_opt
@var_opt
@click.option("--no-vtk", is_flag=True, help="write only the HDF5 particle file")
@_guard
def gencase(case, outdir, dp, variables, no_vtk):
    """Generate the particles of CASE (a *_Def.xml) into OUTDIR: <Case>.h5 and VTK files."""
    import time

    from .gencase import generate, summary_table
    from .io.atomic import output_errors, writable_dir

    writable_dir(outdir)
    t0 = time.perf_counter()
    with output_errors(outdir, within=outdir):
        c, files = generate(case, outdir, dp=dp, variables=list(variables), vtk=not no_vtk)
    for w in c.warnings:
        click.echo(f"sphflex: warning: {w}", err=True)
    click.echo(summary_table(c))
    click.echo("")
    for f in files:
        click.echo(f"  wrote {f}")
    click.echo(f"  done in {time.perf_counter() - t0:.2f} s")


@main.command()
@case_arg
@dp_opt
@var_opt
@click.option("--json", "as_json", is_flag=True, help="print the resolved case as one JSON object")
@_guard
def check(case, dp, variables, as_json):
    """Validate CASE and print the resolved case: constants, parameters, bodies, effects."""
    from .cases import load_case
    from .cases.runnable import check_runnable
    from .gencase import report_json, report_text

    c = load_case(case, dp=dp, variables=list(variables))
    for w in c.warnings:
        click.echo(f"sphflex: warning: {w}", err=True)
    click.echo(report_json(c) if as_json else report_text(c))
    check_runnable(c)       # what `sphflex run` would refuse: one line, exit 2, after the report


def _default_out(case):
    base = os.path.basename(case)
    for suffix in ("_Def.xml", ".xml", ".h5", ".hdf5"):
        if base.endswith(suffix):
            base = base[: -len(suffix)]
            break
    return f"{base}_out"


@main.command()
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--out", "out", type=click.Path(file_okay=False), default=None,
              help="run directory (default: ./<Case>_out)")
@click.option("--tmax", type=float, default=None, help="simulated time [s] (default: TimeMax of the case)")
@click.option("--tout", type=float, default=None, help="time between outputs [s] (default: TimeOut)")
@click.option("--threads", type=int, default=None, help="CPU threads (default: all cores)")
@click.option("--backend", type=click.Choice(["auto", "cpu", "cuda"]), default=None,
              help="compute backend (default: $SPHFLEX_BACKEND or auto)")
@click.option("--precision", type=click.Choice(["float64", "float32", "mixed"]), default="float64", show_default=True,
              help="float64, float32, or mixed: float32 with float64 positions (GPU only, as DualSPHysics' GPU solver)")
@dp_opt
@var_opt
@click.option("--overwrite", is_flag=True, help="replace an existing, non-empty run directory")
@click.option("--no-vtk", is_flag=True, help="write no VTK snapshots (HDF5 only)")
@click.option("--vtk-every", type=int, default=1, show_default=True, metavar="N",
              help="a VTK file for every Nth output only (parts 0, N, 2N, ...); HDF5 for every output")
@click.option("--vtk-only", "vtk_only", multiple=True, metavar="fluid|bound|structure|mk=LIST",
              help="VTK files of only these particles (PartVTK -onlytype/-onlymk); repeat for a union")
@click.option("--compress", type=click.Choice(["gzip", "lzf", "none"]), default="gzip", show_default=True,
              help="compression of the snapshots: HDF5 gzip and VTK zlib, or HDF5 lzf and VTK LZ4, or none "
                   "(read back by post, --resume and ParaView either way)")
@click.option("--substeps", type=int, default=None,
              help="structure sub-steps per fluid step (replaces FlexStrucSubsteps: 1 one rate, N at most N, 0 auto)")
@click.option("--resume", is_flag=True,
              help="continue the run in --out from its last output (restart.h5), e.g. with a larger --tmax")
@click.option("--plot", "plot_records", is_flag=True,
              help="at the end of the run, write the figures of its records (as `sphflex post plot`)")
@_guard
def run(case, out, tmax, tout, threads, backend, precision, dp, variables, overwrite, no_vtk, vtk_every, vtk_only,
        compress, substeps, resume, plot_records):
    """Run CASE (a *_Def.xml, or a gencase .h5) and write a run directory.

    The run directory holds run.log, summary.csv, run.json, vtk/ (.vtp + .pvd) and hdf5/
    snapshots, and the gauge CSV files. A run that goes unstable stops with exit code 3 and
    keeps every snapshot written so far, plus one of the offending state.

    After every output the run writes a checkpoint (restart.h5): `--resume` continues an
    interrupted or finished run from it, taking the same steps as one uninterrupted run.
    """
    from .runner import check_times, open_case
    from .runner import run as run_case

    check_times(tmax, tout)     # before the particles are generated
    if plot_records:
        from .post.plot import _matplotlib

        _matplotlib()           # a missing [plot] extra is said before the run, not after it
    c = open_case(case, dp=dp, variables=list(variables))
    out = out or _default_out(case)
    _terminate_as_interrupt()
    progress = _progress_bar() if sys.stderr.isatty() else None
    again = _resume_command(case, out, dp=dp, variables=variables, tmax=tmax, tout=tout, precision=precision,
                            substeps=substeps, no_vtk=no_vtk, vtk_every=vtk_every, vtk_only=vtk_only,
                            compress=compress)
    try:
        try:
            run_case(c, out, tmax=tmax, tout=tout, threads=threads, precision=precision, backend=backend,
                     overwrite=overwrite, vtk=not no_vtk, echo=_PipeEcho(), progress=progress, substeps=substeps,
                     resume=resume, vtk_every=vtk_every, vtk_only=vtk_only, compress=compress,
                     release_particles=True)
        except RunUnstable:
            if plot_records:     # the records up to the instability are what a user looks at first
                _plot_after_run(out)
            raise
        if plot_records:
            _plot_after_run(out)
    except KeyboardInterrupt:
        click.echo(f"sphflex: interrupted; {_continue_hint(out, again)}", err=True)
        sys.exit(130)
    except OutputError as exc:
        if not os.path.isdir(out):
            raise
        raise OutputError(f"{exc}; {_continue_hint(out, again, 'after freeing space or fixing the folder, ')}") \
            from None


def _plot_after_run(out):
    """``run --plot``: the record figures, named in the run's last lines and in run.json."""
    import json

    from .io.atomic import write_text
    from .post.plot import plot_run

    res = plot_run(out)
    path = os.path.join(out, "run.json")
    try:
        with open(path, encoding="utf-8") as fh:
            meta = json.load(fh)
        meta["plots"] = [os.path.relpath(f, out) for f in res["files"]]
        write_text(path, json.dumps(meta, indent=1, default=str) + "\n")
    except (OSError, ValueError):
        pass
    click.echo("plots: " + ", ".join(os.path.relpath(f, out) for f in res["files"]))


def _resume_command(case, out, dp=None, variables=(), tmax=None, tout=None, precision="float64", substeps=None,
                    no_vtk=False, vtk_every=1, vtk_only=(), compress="gzip"):
    """The command that continues the run in ``out``: the options that decide the case (its
    fingerprint), the precision, the end time and how the output is written."""
    words = ["sphflex", "run", case, "--out", out, "--resume"]
    if dp is not None:
        words += ["--dp", repr(dp)]         # repr: the same float, so the same particles
    for v in variables or ():
        words += ["--var", v]
    for name, v in (("--tmax", tmax), ("--tout", tout), ("--substeps", substeps)):
        if v is not None:
            words += [name, repr(v)]
    if precision != "float64":
        words += ["--precision", precision]
    if no_vtk:
        words.append("--no-vtk")
    if vtk_every != 1:
        words += ["--vtk-every", str(vtk_every)]
    for t in vtk_only or ():
        words += ["--vtk-only", t]
    if compress != "gzip":
        words += ["--compress", compress]
    return " ".join(shlex.quote(w) for w in words)


def _continue_hint(out, command, before=""):
    from .io.checkpoint import NAME

    if os.path.exists(os.path.join(out, NAME)):
        return f"{before}resume with: {command}"
    return f"no output was written yet; {before}start again with --overwrite"


class _PipeEcho:
    """Echo the run's lines to stdout until its reader goes away (``sphflex run ... | head``):
    then the run goes on silently, writing its run directory and log."""

    def __init__(self):
        self.open = True

    def __call__(self, text):
        if not self.open:
            return
        try:
            _echo_clear(text)
        except BrokenPipeError:
            self.open = False
            _silence_stdout()


def _terminate_as_interrupt():
    """SIGTERM (``kill``, a batch system's time limit) stops a run like Ctrl-C: the run directory
    gets its run.json with status "interrupted"; restart.h5 holds the last output's state."""
    import signal

    def stop(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        signal.signal(signal.SIGTERM, stop)
    except ValueError:      # not the main thread (an embedding application): leave it be
        pass


def _echo_clear(text):
    if sys.stderr.isatty():
        sys.stderr.write("\r\033[K")
    click.echo(text)


def _progress_bar():
    import time

    state = {"last": 0.0}

    def show(t, tmax):
        now = time.monotonic()
        if now - state["last"] < 0.2:
            return
        state["last"] = now
        frac = min(max(t / tmax, 0.0), 1.0)
        n = int(30 * frac)
        sys.stderr.write(f"\r  [{'#' * n}{'.' * (30 - n)}] {100 * frac:5.1f} %  t = {t:.5g} s")
        sys.stderr.flush()

    return show


@main.command()
@click.argument("study_file", type=click.Path(dir_okay=False))
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="study folder (default: ./<name>_study): runs/, logs/, study.csv, study.md, study_error.png")
@click.option("--executor", type=click.Choice(["local", "dask", "slurm"]), default="local", show_default=True,
              help="local: a process per run on this machine; dask: dask.distributed (a LocalCluster, "
                   "--scheduler, or [dask.jobqueue]); slurm: a job array through sbatch")
@click.option("--jobs", type=int, default=None, metavar="N",
              help="runs at a time (default: cores / threads per run)")
@click.option("--resume", is_flag=True, help="keep finished runs, resume interrupted ones, start the rest")
@click.option("--overwrite", is_flag=True, help="remove the study folder's runs and start again")
@click.option("--report", "report_only", is_flag=True, help="run nothing: tabulate the runs in --out")
@click.option("--dry-run", is_flag=True, help="print the run commands (slurm: the job script) and run nothing")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="dask: a running scheduler, e.g. tcp://host:8786")
@_guard
def study(study_file, out, executor, jobs, resume, overwrite, report_only, dry_run, scheduler):
    """Run a grid of runs of one case (STUDY_FILE, TOML) and tabulate error against wall time.

    See docs/study.md for the file format. Each run is an ordinary `sphflex run` in
    OUT/runs/; a failed run is reported in the table and does not stop the others.
    """
    from .study import load_study, run_study

    if resume and overwrite:
        raise CaseError("--resume and --overwrite: choose one")
    spec = load_study(study_file)
    res = run_study(spec, out_dir=out, executor=executor, jobs=jobs, resume=resume, overwrite=overwrite,
                    report_only=report_only, dry_run=dry_run, scheduler=scheduler, echo=click.echo)
    rows = res.get("rows")
    if rows is not None and any(r["status"] != "finished" for r in rows):
        bad = [r["run"] for r in rows if r["status"] != "finished"]
        click.echo(f"{len(bad)} of {len(rows)} run(s) not finished: {', '.join(bad)}", err=True)
        sys.exit(1)


@main.group()
def post():
    """Post-processing of a finished run directory."""


@post.command()
@click.argument("run_dir", type=click.Path(file_okay=False))
@click.option("--points", "points_file", type=click.Path(dir_okay=False), default=None,
              help="points file (MeasureTool format: POINTS / POINTSLIST / POINTSENDLIST)")
@click.option("--point", "points", multiple=True, metavar="X,Y,Z", help="a measurement point; repeat for several")
@click.option("--vars", "variables", default="press,vel,rho", show_default=True,
              help="comma-separated: press, vel, rho")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None,
              help="CSV file to write (default: RUN_DIR/measure.csv)")
@click.option("--max-distance", type=float, default=None, metavar="D",
              help="accept points up to D [m] outside the simulation domain (default: 2h)")
@click.option("--dry-value", default="0", show_default=True, metavar="VALUE",
              help="value where no fluid is within reach (MeasureTool's -kcdummy); 'nan' to tell them apart")
@_guard
def measure(run_dir, points_file, points, variables, out, max_distance, dry_value):
    """Interpolate fluid quantities at points for every snapshot of RUN_DIR (one CSV row per time)."""
    from .post.measure import measure_run, parse_points

    try:
        dry = float(dry_value)
    except ValueError:
        raise CaseError(f"--dry-value {dry_value!r}: expected a number or nan") from None
    pts = parse_points(points_file, points)
    path, n = measure_run(run_dir, pts, [v.strip() for v in variables.split(",") if v.strip()],
                          out or os.path.join(run_dir, "measure.csv"), max_distance=max_distance, dry_value=dry,
                          warn=lambda text: click.echo(f"sphflex: warning: {text}", err=True))
    click.echo(f"wrote {path}: {n} times x {len(pts)} points")


@post.command()
@click.argument("run_dir", type=click.Path(file_okay=False))
@click.option("--point", "point", required=True, metavar="X,Y,Z", help="start position of the particle to follow")
@click.option("--mk", type=int, default=None, help="only particles of this mk (default: the structure particles)")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None,
              help="CSV file (default: RUN_DIR/track.csv)")
@click.option("--max-distance", type=float, default=None, metavar="D",
              help="farthest the particle may be from --point [m] (default: 2h)")
@_guard
def track(run_dir, point, mk, out, max_distance):
    """Follow the particle nearest to --point at t = 0: position and displacement per snapshot."""
    from .post.measure import parse_points
    from .post.track import track_run

    pt = parse_points(None, [point])[0]
    path, pid, rows = track_run(run_dir, pt, mk=mk, out_path=out or os.path.join(run_dir, "track.csv"),
                                max_distance=max_distance)
    click.echo(f"wrote {path}: particle id {pid}, {len(rows)} times")


@post.command()
@click.argument("run_dir", type=click.Path(file_okay=False))
@click.option("--mk", type=int, required=True, help="the body: a boundary or structure mk")
@click.option("--center", default=None, metavar="X,Y,Z", help="moment centre (default: the mk's centroid at t = 0)")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None,
              help="CSV file (default: RUN_DIR/forces_mk<MK>.csv)")
@_guard
def forces(run_dir, mk, center, out):
    """Fluid force and moment on the particles of --mk at every snapshot (DualSPHysics' ComputeForces)."""
    from .post.forces import forces_run
    from .post.measure import parse_points

    ctr = parse_points(None, [center])[0] if center else None
    path, rows = forces_run(run_dir, mk, out or os.path.join(run_dir, f"forces_mk{mk}.csv"), center=ctr)
    click.echo(f"wrote {path}: {len(rows)} times")


def _pairs(text, option, kind=float, count=2):
    """``"A,B"`` as a tuple of ``count`` values, or a one-line error naming the option."""
    try:
        vals = tuple(kind(v) for v in text.replace(":", ",").split(","))
    except ValueError:
        vals = ()
    if len(vals) != count:
        raise CaseError(f"{option} {text!r}: expected {count} comma-separated numbers")
    return vals


@post.command()
@click.argument("run_dir", type=click.Path(file_okay=False))
@click.option("--out", "out", type=click.Path(file_okay=False), default=None,
              help="folder for the figures (default: RUN_DIR/plots)")
@click.option("--format", "fmt", type=click.Choice(["png", "svg"]), default="png", show_default=True)
@click.option("--reference", type=click.Path(dir_okay=False), default=None, metavar="FILE",
              help="reference series (CSV: time, then columns; # comments) to overlay and compare as "
                   "mean +- amplitude [frequency]")
@click.option("--compare", "compare", multiple=True, metavar="REF=COLUMN",
              help="pair a reference column with a record column by hand (e.g. uy=uz_0); repeat for several")
@click.option("--from", "t_start", type=float, default=0.0, show_default=True, metavar="T",
              help="compare from time T [s] on (drop the start-up)")
@_guard
def plot(run_dir, out, fmt, reference, compare, t_start):
    """Figures of every record of RUN_DIR: the run table, gauges, probes, flexible bodies."""
    from .post.plot import plot_run

    pairs = {}
    for item in compare:
        ref, sep, col = item.partition("=")
        if not sep or not ref or not col:
            raise CaseError(f"--compare {item!r}: expected REF=COLUMN, e.g. uy=uz_0")
        pairs[ref.strip()] = col.strip()
    if compare and not reference:
        raise CaseError("--compare needs --reference FILE")
    res = plot_run(run_dir, out_dir=out, fmt=fmt, reference=reference, compare=pairs or None, t_start=t_start,
                   echo=click.echo)
    click.echo(f"{len(res['files'])} figure(s) in {os.path.dirname(res['files'][0]) if res['files'] else out}")


@post.command()
@click.argument("run_dir", type=click.Path(file_okay=False))
@click.option("--field", default="speed", show_default=True,
              help="colour by: speed, velx, vely, velz, press, rho (the fluid); vonmises, disp, dispx, dispy, "
                   "dispz, detF (the structure)")
@click.option("--range", "value_range", default=None, metavar="LO,HI",
              help="colour range (default: the field's range over all the rendered snapshots)")
@click.option("--every", type=int, default=1, show_default=True, metavar="N", help="every Nth snapshot")
@click.option("--window", default=None, metavar="T0,T1", help="only snapshots with T0 <= t <= T1 [s]")
@click.option("--size", default="1280x720", show_default=True, metavar="WxH", help="frame size in pixels")
@click.option("--out", "out", type=click.Path(file_okay=False), default=None,
              help="folder for the frames (default: RUN_DIR/frames)")
@click.option("--format", "fmt", type=click.Choice(["png", "jpg", "none"]), default="png", show_default=True,
              help="frame files; none: a movie only")
@click.option("--movie", default=None, type=click.Path(dir_okay=False), metavar="FILE.mp4|FILE.gif",
              help="also write the frames as a movie")
@click.option("--fps", type=float, default=10.0, show_default=True, help="movie frames per second")
@click.option("--cmap", default="viridis", show_default=True, help="matplotlib colormap (turbo, plasma, coolwarm, ...)")
@click.option("--view", default=None, metavar="XMIN,XMAX,ZMIN,ZMAX", help="2-D: the part of the domain to show [m]")
@click.option("--slice", "slice_", default=None, metavar="AXIS=VALUE|AXIS=LO,HI",
              help="3-D: the particles beyond the plane AXIS=VALUE (x, y: above it; z: below it), or in the "
                   "slab LO <= AXIS <= HI (e.g. y=0.3 or y=0.28,0.32)")
@_guard
def render(run_dir, field, value_range, every, window, size, out, fmt, movie, fps, cmap, view, slice_):
    """Frames of the particles of RUN_DIR coloured by a field, and a movie (needs the [plot] extra)."""
    from .post.render import render_run

    rng = _pairs(value_range, "--range") if value_range else None
    win = _pairs(window, "--window") if window else None
    box = _pairs(view, "--view", count=4) if view else None
    try:
        w, h = (int(v) for v in size.lower().split("x"))
    except ValueError:
        raise CaseError(f"--size {size!r}: expected WIDTHxHEIGHT, e.g. 1280x720") from None
    axis = at = None
    if slice_:
        axis, sep, val = slice_.partition("=")
        axis = axis.strip().lower()
        if not sep or axis not in ("x", "y", "z"):
            raise CaseError(f"--slice {slice_!r}: expected x=VALUE, y=VALUE or z=VALUE, or AXIS=LO,HI")
        at = _pairs(val, "--slice", count=2) if "," in val else _pairs(val, "--slice", count=1)[0]
    res = render_run(run_dir, field=field, every=every, window=win, view=box, value_range=rng, size=(w, h),
                     out_dir=out, movie=movie, fps=fps, fmt=None if fmt == "none" else fmt, slice_axis=axis,
                     slice_at=at, cmap=cmap, echo=click.echo)
    lo, hi = res["range"]
    where = f" in {os.path.dirname(res['files'][0])}" if res["files"] else ""
    click.echo(f"{res['frames']} frame(s) of {res['field']} [{res['units']}] in range {lo:.4g}..{hi:.4g}{where}, "
               f"{res['seconds']:.1f} s ({res['fps']:.1f} frames/s)" + (f"; movie {res['movie']}" if res["movie"] else ""))


if __name__ == "__main__":  # pragma: no cover
    main()
