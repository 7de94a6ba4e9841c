"""``sphflex run --resume``: a run continued from its checkpoint takes the same steps as one
uninterrupted run, bit for bit, for the fluid (Verlet, gauges), the coupled scene (symplectic,
structure sub-stepped, probes) and a structure alone; bad resumes are refused with a message."""
import os

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from sphflex.cli import main
from sphflex.errors import CaseError
from sphflex.runner import open_case, run

from ...conftest import CASES
from ...fsi_cases import thin_plate_dambreak
from ...structure_cases import cantilever

QUIET = {"vtk": False, "echo": lambda s: None}


def last_part(out):
    names = sorted(n for n in os.listdir(os.path.join(out, "hdf5")) if n.endswith(".h5"))
    with h5py.File(os.path.join(out, "hdf5", names[-1])) as f:
        return names[-1], {k: f["particles"][k][...] for k in f["particles"]}, dict(f.attrs)


def same_run(a, b, files=()):
    na, pa, aa = last_part(a)
    nb, pb, ab = last_part(b)
    assert na == nb and aa["time"] == ab["time"] and aa["step"] == ab["step"]
    for k in pa:
        np.testing.assert_array_equal(pa[k], pb[k], err_msg=k)
    for name in files:
        if name == "structure":
            name = next(n for n in os.listdir(a) if n.startswith("structure_mk"))
        assert open(os.path.join(a, name)).read() == open(os.path.join(b, name)).read(), name
    sa = open(os.path.join(a, "summary.csv")).read().splitlines()
    sb = open(os.path.join(b, "summary.csv")).read().splitlines()
    cut = lambda rows: [";".join(r.split(";")[:6]) for r in rows]     # noqa: E731  (wall-time columns differ)
    assert cut(sa) == cut(sb)


def resumed(case, tmp_path, t1, t2, tout, **kw):
    whole = str(tmp_path / "whole")
    run(case, whole, tmax=t2, tout=tout, **QUIET, **kw)
    part = str(tmp_path / "part")
    first = run(case, part, tmax=t1, tout=tout, **QUIET, **kw)
    assert first["time"] < t2 and os.path.exists(os.path.join(part, "restart.h5"))
    info = run(case, part, tmax=t2, tout=tout, resume=True, **QUIET, **kw)
    assert info["resumed_from"]["time"] == pytest.approx(first["time"])
    assert info["status"] == "finished"
    return whole, part


def test_fluid_verlet_with_gauges(tmp_path):
    case = open_case(f"{CASES}/dambreak2d.xml", dp=0.05)
    assert case.parameters["StepAlgorithm"] == 1
    whole, part = resumed(case, tmp_path, 0.03, 0.06, 0.01)
    same_run(whole, part, ["GaugesSwl_Swl_z003.csv", "GaugesSwl_Swl_x02.csv"])
    log = open(os.path.join(part, "run.log")).read()
    assert "RESUMED from restart.h5: part 3" in log


@pytest.mark.parametrize("scheme", [2, 1])
def test_coupled_substepped_with_probes(tmp_path, scheme):
    """Symplectic, and Verlet (whose coupling carries the last fluid impulse between steps)."""
    xml = thin_plate_dambreak(tmp_path / "plate.xml", dp=0.008, tmax=0.02, tout=0.005)
    text = open(xml).read()
    old = '<parameter key="StepAlgorithm" value="2" />'
    assert old in text
    open(xml, "w").write(text.replace(old, f'<parameter key="StepAlgorithm" value="{scheme}" />'))
    case = open_case(xml)
    assert case.parameters["StepAlgorithm"] == scheme
    whole, part = resumed(case, tmp_path, 0.01, 0.02, 0.005)
    same_run(whole, part, ["probes/tip.csv", "structure"])


def test_carried_run_resumes_on_a_fresh_directory(tmp_path):
    """pack -> unpack -> resume: only the (compressed) checkpoint, the first snapshot and the small
    reports travel, and the run goes on bit for bit; the FSI report of the carried run keeps the
    rows of the snapshots left behind and equals the report of the uninterrupted run."""
    from sphflex.io import checkpoint
    from sphflex.post.fsi import fsi_report

    case = open_case(thin_plate_dambreak(tmp_path / "plate.xml", dp=0.008, tmax=0.02, tout=0.005))
    whole = str(tmp_path / "whole")
    run(case, whole, tmax=0.02, tout=0.005, **QUIET)
    here = str(tmp_path / "here")
    run(case, here, tmax=0.01, tout=0.005, **QUIET)
    before = fsi_report(here, 12)
    assert before["snapshots"] == 3
    files = checkpoint.pack(here, str(tmp_path / "carried"))
    names = sorted(os.path.basename(f) for f in files)
    assert names == ["Part_0000.h5", "fsi_mk12.json", "restart.h5", "run.json"]
    assert os.path.getsize(tmp_path / "carried" / "restart.h5") < os.path.getsize(os.path.join(here, "restart.h5"))
    there = str(tmp_path / "there")
    checkpoint.unpack(str(tmp_path / "carried"), there)
    with pytest.raises(CaseError, match="already holds a run"):
        checkpoint.unpack(str(tmp_path / "carried"), there)
    info = run(case, there, tmax=0.02, tout=0.005, resume=True, **QUIET)
    assert info["status"] == "finished"
    same_run(whole, there, ["structure"])
    a, b = fsi_report(whole, 12), fsi_report(there, 12)
    assert a["snapshots"] == b["snapshots"] == 5 and len(os.listdir(os.path.join(there, "hdf5"))) == 3
    for name in ("time", "ux", "uz", "inside", "min_detF", "outside"):
        assert a["series"][name] == b["series"][name], name


def test_structure_alone(tmp_path):
    case = open_case(cantilever(tmp_path / "beam.xml", dp=0.01, tmax=0.02, tout=0.005))
    whole, part = resumed(case, tmp_path, 0.01, 0.02, 0.005)
    same_run(whole, part, ["probes/tip.csv"])


def test_bad_resumes_are_refused(tmp_path):
    out = str(tmp_path / "r")
    with pytest.raises(CaseError, match="nothing to resume"):
        run(open_case(f"{CASES}/dambreak2d.xml", dp=0.05), out, tmax=0.01, resume=True, **QUIET)
    run(open_case(f"{CASES}/dambreak2d.xml", dp=0.05), out, tmax=0.01, tout=0.01, **QUIET)
    with pytest.raises(CaseError, match="another case or other case settings"):
        run(open_case(f"{CASES}/dambreak2d.xml", dp=0.04), out, tmax=0.02, resume=True, **QUIET)
    res = CliRunner().invoke(main, ["run", f"{CASES}/dambreak2d.xml", "--dp", "0.05", "--out", out, "--tmax",
                                    "0.02", "--resume", "--precision", "float32", "--no-vtk"])
    assert res.exit_code != 0 and "resume with --precision float64" in res.output
    assert "Traceback" not in res.output


def test_sigterm_stops_a_run_that_then_resumes(tmp_path):
    """``kill`` (or a batch system's time limit) stops the CLI run like Ctrl-C: exit code 130,
    run.json says "interrupted", and --resume finishes it from the last output."""
    import json
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "sphflex.cli", "run", f"{CASES}/dambreak2d.xml", "--dp", "0.05", "--out", str(out),
           "--tmax", "3", "--tout", "0.01", "--no-vtk"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    restart = out / "restart.h5"
    t0 = time.time()
    while time.time() - t0 < 120:
        time.sleep(0.2)
        if restart.exists():
            with h5py.File(restart) as f:
                if int(f.attrs["part"]) >= 2:
                    break
    proc.send_signal(signal.SIGTERM)
    text, _ = proc.communicate(timeout=120)
    assert proc.returncode == 130, text
    info = json.load(open(out / "run.json"))
    assert info["status"] == "interrupted" and 0 < info["time"] < 3
    with h5py.File(restart) as f:
        t_ckpt = float(f.attrs["time"])
    done = run(open_case(f"{CASES}/dambreak2d.xml", dp=0.05), str(out), tmax=t_ckpt + 0.02, tout=0.01,
               resume=True, **QUIET)
    assert done["status"] == "finished" and done["time"] >= t_ckpt + 0.02 - 1e-9
    assert done["resumed_from"]["time"] == pytest.approx(t_ckpt)
