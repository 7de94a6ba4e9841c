"""The repository stays lean: no tracked file over 1 MB, run outputs ignored by git."""
import os
import shutil
import subprocess

import pytest

from ..conftest import ROOT

LIMIT = 1_000_000       # bytes


def _git(*args):
    if shutil.which("git") is None or not os.path.isdir(os.path.join(ROOT, ".git")):
        pytest.skip("not a git checkout")
    return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=False)


def test_no_tracked_file_over_1_mb():
    files = _git("ls-files", "-z").stdout.split("\0")
    big = [(f, os.path.getsize(os.path.join(ROOT, f))) for f in files
           if f and os.path.isfile(os.path.join(ROOT, f)) and os.path.getsize(os.path.join(ROOT, f)) > LIMIT]
    assert not big, f"tracked files over 1 MB: {big}"


@pytest.mark.parametrize("path", ["dambreak2d_out/run.json", "runs/deep/restart.h5", "out/Case.h5",
                                  "benchmarks/carried/rollingtank_deep/restart.h5", "cases/x_out/vtk/Part.pvd"])
def test_run_outputs_are_ignored(path):
    res = _git("check-ignore", "-q", "--no-index", path)
    assert res.returncode == 0, f"{path} is not ignored by .gitignore"
