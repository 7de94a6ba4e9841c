"""Messages a user can act on (issue 16): bad times, unwritable or full output folders, a closed
stdout pipe, resuming a finished run, Ctrl-C, an occupied output folder, and the run's timings.

Every test runs the command (``CliRunner`` in-process, or the venv's ``sphflex`` through a shell
pipe) on one tiny case: the dam break at dp = 0.05 (1,001 particles), float64, a few steps, so
that no new numba specialisation is compiled.
"""
import errno
import json
import os
import shlex
import subprocess
import sys

import h5py
import pytest


from ..conftest import CASES, one_line_error, sphflex

DAMBREAK = os.path.join(CASES, "dambreak2d.xml")
TINY = ["--dp", "0.05", "--tmax", "0.002", "--tout", "0.001"]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A finished tiny run (three snapshots), shared by the tests that only read it."""
    out = tmp_path_factory.mktemp("tiny") / "run"
    res = sphflex("run", DAMBREAK, *TINY, "--out", out)
    assert res.exit_code == 0, res.output
    return out, res.output


# -- 1. --tmax / --tout ---------------------------------------------------------------------------
@pytest.mark.parametrize("opt, value", [("--tmax", "-1"), ("--tmax", "0"), ("--tout", "0"), ("--tout", "-0.5")])
def test_times_must_be_positive(tmp_path, opt, value):
    out = tmp_path / "run"
    line = one_line_error(sphflex("run", DAMBREAK, "--dp", "0.05", opt, value, "--out", out))
    assert f"{opt} must be positive, got {float(value):g}" in line and "TimeMax" not in line
    assert not out.exists()         # nothing written


# -- 2. unwritable and full output folders ---------------------------------------------------------
def test_output_under_a_regular_file(tmp_path):
    """Root passes permission checks, so the unwritable place is a path under a regular file."""
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    line = one_line_error(sphflex("run", DAMBREAK, *TINY, "--out", blocker / "run"))
    assert f"cannot write to {blocker / 'run'}" in line and "not a directory" in line
    line = one_line_error(sphflex("gencase", DAMBREAK, blocker / "g", "--dp", "0.05", "--no-vtk"))
    assert "cannot write to" in line and "not a directory" in line


def test_post_output_permission_denied(tiny_run, monkeypatch, tmp_path):
    out, _ = tiny_run

    def deny(src, dst):
        raise PermissionError(errno.EACCES, "Permission denied", dst)

    monkeypatch.setattr(os, "replace", deny)
    target = tmp_path / "m.csv"
    line = one_line_error(sphflex("post", "measure", out, "--point", "0.5,0,0.2", "--out", target))
    assert line == f"sphflex: error: cannot write to {target}: Permission denied"
    assert os.listdir(tmp_path) == []           # neither the file nor its temporary


def test_full_disk_midway_leaves_a_resumable_run(tmp_path, monkeypatch):
    """ENOSPC on the second snapshot: one line naming the file and the resume command; the run
    directory keeps the whole files written before, run.json says "failed", and --resume
    finishes the run."""
    out = tmp_path / "run"
    real = os.replace

    def full(src, dst):
        if os.path.basename(dst) == "Part_0001.h5":
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", full)
    res = sphflex("run", DAMBREAK, *TINY, "--out", out, "--no-vtk")
    line = one_line_error(res)
    assert f"no space left on device writing {out / 'hdf5' / 'Part_0001.h5'}" in line
    assert f"resume with: sphflex run {DAMBREAK} --out {out} --resume --dp 0.05 --tmax 0.002 --tout 0.001" in line
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and "no space left" in info["error"]
    assert sorted(os.listdir(out / "hdf5")) == ["Part_0000.h5"]
    assert not [n for n in os.listdir(out) + os.listdir(out / "hdf5") if n.endswith(".tmp")]
    with h5py.File(out / "restart.h5") as f:
        assert int(f.attrs["part"]) == 0
    monkeypatch.setattr(os, "replace", real)
    again = shlex.split(line.split("resume with: ")[1])[2:]        # the printed command, less "sphflex run"
    res = sphflex("run", *again)
    assert res.exit_code == 0, res.output
    assert json.loads((out / "run.json").read_text())["status"] == "finished"
    assert sorted(os.listdir(out / "hdf5")) == ["Part_0000.h5", "Part_0001.h5", "Part_0002.h5"]


# -- 3. a closed stdout pipe ------------------------------------------------------------------------
def test_run_goes_on_when_stdout_is_closed(tmp_path):
    exe = os.path.join(os.path.dirname(sys.executable), "sphflex")
    if not os.path.exists(exe):
        pytest.skip("no sphflex script next to the test's python")
    out = tmp_path / "run"
    cmd = (f"set -o pipefail; {shlex.quote(exe)} run {shlex.quote(DAMBREAK)} {' '.join(TINY)} "
           f"--out {shlex.quote(str(out))} --no-vtk | head -1")
    p = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("dambreak2d: 1001 particles") and len(p.stdout.splitlines()) == 1
    assert "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "finished"
    assert "finished" in (out / "run.log").read_text().splitlines()[-1]


# -- 4. resume, Ctrl-C, an occupied output folder ---------------------------------------------------
def test_resume_of_a_finished_run_has_nothing_to_do(tiny_run):
    out, _ = tiny_run
    before = (out / "run.json").read_text()
    res = sphflex("run", DAMBREAK, "--dp", "0.05", "--tmax", "0.002", "--out", out, "--resume")
    assert res.exit_code == 0, res.output
    assert "nothing to do: the run in" in res.output and "give a larger --tmax" in res.output
    assert "0.00 s" not in res.output and "Part" not in res.output
    assert (out / "run.json").read_text() == before        # untouched


def test_occupied_output_folder_says_what_to_do(tiny_run):
    out, _ = tiny_run
    line = one_line_error(sphflex("run", DAMBREAK, "--dp", "0.05", "--tmax", "0.001", "--out", out))
    assert f"output directory {out} is not empty (a finished run of dambreak2d" in line
    for word in ("--resume", "--overwrite", "--out"):
        assert word in line


def test_interrupt_prints_the_resume_command(tmp_path, monkeypatch):
    """Ctrl-C (SIGTERM arrives the same way) after the second output: exit 130, run.json
    "interrupted", and the printed command continues the run to its end."""
    from sphflex.io import runio

    out = tmp_path / "run"
    real = runio.RunWriter.part

    def part(self, k, *a, **kw):
        if k == 2:
            raise KeyboardInterrupt
        return real(self, k, *a, **kw)

    monkeypatch.setattr(runio.RunWriter, "part", part)
    res = sphflex("run", DAMBREAK, *TINY, "--out", out, "--no-vtk", "--compress", "lzf")
    assert res.exit_code == 130, res.output
    hint = [ln for ln in res.output.splitlines() if ln.startswith("sphflex: interrupted; resume with: ")]
    assert len(hint) == 1, res.output
    cmd = hint[0].split("resume with: ")[1]
    assert cmd == (f"sphflex run {DAMBREAK} --out {out} --resume --dp 0.05 --tmax 0.002 --tout 0.001 "
                   "--no-vtk --compress lzf")
    assert json.loads((out / "run.json").read_text())["status"] == "interrupted"
    monkeypatch.setattr(runio.RunWriter, "part", real)
    res = sphflex("run", *shlex.split(cmd)[2:])
    assert res.exit_code == 0, res.output
    assert json.loads((out / "run.json").read_text())["status"] == "finished"


def test_interrupt_before_any_output_says_start_again(tmp_path, monkeypatch):
    from sphflex.io import runio

    def part(self, k, *a, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(runio.RunWriter, "part", part)
    res = sphflex("run", DAMBREAK, *TINY, "--out", tmp_path / "run", "--no-vtk")
    assert res.exit_code == 130
    assert "no output was written yet; start again with --overwrite" in res.output


# -- 8. compilation apart from the ETA, sections within the loop ------------------------------------
def test_compile_time_reported_apart(tiny_run):
    out, text = tiny_run
    assert "compiling kernels (or loading them from the cache) ..." in text and "kernels ready in" in text
    t = json.loads((out / "run.json").read_text())["timings"]
    # 0 when an earlier test of this process already loaded the kernels
    assert t["first_step_s"] > 0 and 0 <= t["compile_s"] <= t["first_step_s"]
    assert sum(t["sections_s"].values()) <= t["loop_s"]
    assert t["wall_per_sim_s"] > 0
    log = (out / "run.log").read_text()
    assert "left out of wall/sim-s and ETA" in log
    rows = (out / "summary.csv").read_text().splitlines()
    header = rows[0].split(";")
    rate = [r.split(";")[header.index("wall_per_sim_s")] for r in rows[1:]]
    assert rate[0] == "nan" and float(rate[-1]) > 0        # part 0: no rate yet



def test_no_temporary_files_left(tiny_run):
    out, _ = tiny_run
    for folder, _, names in os.walk(out):
        assert not [n for n in names if n.endswith(".tmp")], folder


def test_structure_too_thin_for_its_dp_is_refused_with_its_line(tmp_path):
    """One particle through the thickness: the kernel-gradient correction has no inverse. The
    run says which body, where and what to do instead of a linear-algebra traceback."""
    res = sphflex("run", os.path.join(CASES, "cantilever3d.xml"), "--var", "across=1", "--tmax", "0.001",
                  "--out", tmp_path / "run", "--no-vtk")
    line = one_line_error(res)
    assert "cantilever3d.xml:" in line and "<flexstrucbody>" in line
    assert "too thin for dp = 0.02" in line and "use a smaller dp" in line
